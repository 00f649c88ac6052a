"""Bag replay: republish a recorded bag's topics over DDS with /clock, in log-time order, as
fast as possible (lossless: it waits for acknowledgements every few hundred messages) or at a
real-time factor, with topic selection and remapping. Feeds a controller open-loop from
recorded sensor data."""
import time

from sat_common.interface import STREAM, TOPIC_BY_NAME
from sat_common.simtime import stamp_from_ns

from .bag import BagError, open_reader


def parse_remaps(remaps):
    out = {}
    for r in remaps:
        if ":=" not in r:
            raise BagError(f"--remap expects FROM:=TO, got {r!r}")
        a, b = r.split(":=", 1)
        out[a] = b
    return out


def plan_replay(bag, topics=None, remaps=()):
    """Check the bag and the selection; returns (connections, remap dict, has_clock)."""
    reader = open_reader(bag)
    try:
        conns = list(reader.connections)
        if not conns:
            raise BagError(f"{bag}: the bag has no topics")
        present = {c.topic for c in conns}
        if topics:
            missing = [t for t in topics if t not in present]
            if missing:
                raise BagError(f"{bag}: topic {missing[0]} is not in the bag")
            conns = [c for c in conns if c.topic in topics]
        for c in conns:
            pkg, _, name = c.msgtype.split("/")
            try:
                getattr(__import__(f"{pkg}.msg", fromlist=[name]), name)
            except (ImportError, AttributeError):
                raise BagError(f"{bag}: topic {c.topic} has type {c.msgtype}, unknown here") from None
        return conns, parse_remaps(remaps), "/clock" in {c.topic for c in conns}
    finally:
        reader.close()


def replay(bag, topics=None, remaps=(), rate=0.0, wait_s=10.0, node_name="bag_replay", log=print):
    """Republish the bag; returns {output topic: messages published}."""
    import rclpy
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    from sat_common.node_support import msg_class, qos_profile

    conns, remap, has_clock = plan_replay(bag, topics, remaps)
    node = rclpy.create_node(node_name)
    pubs = {}
    for c in conns:
        out = remap.get(c.topic, c.topic)
        contract = TOPIC_BY_NAME.get(c.topic)
        qos = contract.qos if contract else STREAM
        pubs[c.topic] = (out, node.create_publisher(msg_class(c.msgtype), out, qos_profile(qos)))
    clock_pub = None
    if not has_clock:
        clock_pub = node.create_publisher(Clock, remap.get("/clock", "/clock"), qos_profile(STREAM))
    all_pubs = [p for _, p in pubs.values()] + ([clock_pub] if clock_pub else [])
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline and any(p.get_subscription_count() == 0 for p in all_pubs):
        rclpy.spin_once(node, timeout_sec=0.05)
    unmatched = [p.topic_name for p in all_pubs if p.get_subscription_count() == 0]
    if unmatched:
        log(f"replay_bag: warning: no subscriber on {', '.join(unmatched)}")
    time.sleep(0.2)
    counts = {out: 0 for out, _ in pubs.values()}
    reader = open_reader(bag)   # connections belong to their reader: select them again
    selected = [c for c in reader.connections if c.topic in pubs]
    t_wall0, t_log0, last_clock = time.monotonic(), None, None
    try:
        for i, (conn, t_ns, raw) in enumerate(reader.messages(connections=selected)):
            if rate > 0:
                t_log0 = t_ns if t_log0 is None else t_log0
                target = t_wall0 + (t_ns - t_log0) / 1e9 / rate
                while time.monotonic() < target:
                    time.sleep(min(0.01, target - time.monotonic()))
            if clock_pub is not None and t_ns != last_clock:
                c = Clock()
                c.clock.sec, c.clock.nanosec = stamp_from_ns(t_ns)
                clock_pub.publish(serialize_message(c))
                last_clock = t_ns
            out, pub = pubs[conn.topic]
            pub.publish(bytes(raw))
            counts[out] += 1
            if i % 200 == 199:
                for p in all_pubs:
                    p.wait_for_all_acked(rclpy.duration.Duration(seconds=10.0))
        for p in all_pubs:
            p.wait_for_all_acked(rclpy.duration.Duration(seconds=10.0))
    finally:
        reader.close()
        node.destroy_node()
    return counts
