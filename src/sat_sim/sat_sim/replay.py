"""Bag replay: republish a recorded bag's topics over DDS with /clock, in log-time order, as
fast as possible or at a real-time factor, with topic selection and remapping. Feeds a
controller open-loop from recorded sensor data.

Nothing is lost silently:

- `wait_for` (``--wait-for /topic=N,...`` or node names) holds the first message until those
  subscriptions have matched at the DDS level (like ``ros2 bag play``'s start-paused plus
  resume, without a human in the loop); without it the replay starts once every topic has one
  subscription (or after `wait_s`, with a warning for the topics nobody reads).
- Publishers are reliable with a history deeper than the messages ever in flight: each waits
  for every matched reliable subscription to acknowledge before it has `min(depth, 200)`
  unacknowledged messages; an acknowledgement timeout stops the replay.
- A subscription that matches after a topic's first message (or goes away before its last)
  missed messages: it is reported with one line naming the topic, unless the topic is latched
  (transient local) and the history still held every message published so far.
- `replay` returns a per-topic report (published, matched subscriptions, acknowledged); the
  script prints it and exits 1 if anything may be missing.

Types: only the standard ROS message packages in `ALLOWED_PACKAGES`, whose definition in the
bag (its stored schema) equals the installed one, are replayed; anything else is a one-line
error before any import (a type name never selects a Python module). Without a topic selection
the recorder's derived topics (`Topic.derived_from`: /tf, the markers, the attitude topics) are
left out: a live graph does not publish them, its recorder computes them again.
"""
import os
import re
import time
from dataclasses import dataclass, field

from sat_common.interface import STREAM, TOPIC_BY_NAME, Qos
from sat_common.simtime import stamp_from_ns

from .bag import BagError, open_reader

# Message packages replay may publish: the standard interfaces installed with the project (the
# contract uses the first six). A bag type outside these is never imported.
ALLOWED_PACKAGES = frozenset({
    "std_msgs", "geometry_msgs", "sensor_msgs", "nav_msgs", "diagnostic_msgs", "rosgraph_msgs",
    "visualization_msgs", "trajectory_msgs", "shape_msgs", "stereo_msgs", "actionlib_msgs",
    "builtin_interfaces", "unique_identifier_msgs"})
_TYPE_NAME = re.compile(r"^([a-z][a-z0-9_]*)/msg/([A-Z][A-Za-z0-9]*)$")
ACK_BATCH = 200            # at most this many unacknowledged messages per publisher
# Test-only hook (tests/integration/test_replay.py): set to an output topic, the replay holds
# after that topic's first message until that topic's subscription count rises (bounded by wait_s), so a
# reader joins "late" deterministically. Never set it otherwise.
TEST_HOLD_ENV = "SATSIM_TEST_REPLAY_HOLD_AFTER_FIRST"


class DeliveryError(RuntimeError):
    """The replay could not assure delivery (wait condition unmet, acknowledgements timed out);
    str() is one line."""


def parse_remaps(remaps):
    """The --remap options as a dict.

    Parameters
    ----------
    remaps : iterable of str
        'FROM:=TO' topic remappings (BagError otherwise).

    Returns
    -------
    dict
        {from topic: to topic}.
    """
    out = {}
    for r in remaps:
        if ":=" not in r:
            raise BagError(f"--remap expects FROM:=TO, got {r!r}")
        a, b = r.split(":=", 1)
        out[a] = b
    return out


def parse_wait_for(spec):
    """``/topic=N,node_name,...`` -> ({topic: N}, [node names]); BagError on a bad item.

    Parameters
    ----------
    spec : str or None
        The --wait-for option.

    Returns
    -------
    counts : dict
        {topic: subscriptions to wait for}.
    nodes : list of str
        Node names to wait for.
    """
    counts, nodes = {}, []
    for item in (s.strip() for s in (spec or "").split(",")):
        if not item:
            continue
        if "=" in item:
            topic, _, n = item.partition("=")
            if not topic.startswith("/") or not n.strip().isdigit() or int(n) < 1:
                raise BagError(f"--wait-for expects /topic=N (N >= 1) or a node name, got {item!r}")
            counts[topic] = int(n)
        elif re.fullmatch(r"/?([A-Za-z_][A-Za-z0-9_]*/)*[A-Za-z_][A-Za-z0-9_]*", item):
            nodes.append(item)
        else:
            raise BagError(f"--wait-for expects /topic=N (N >= 1) or a node name, got {item!r}")
    return counts, nodes


def check_type(bag, conn, bag_store, installed_store):
    """One-line BagError unless the connection's type is a standard interface this project
    replays, known to the rosbags type store with the same definition as stored in the bag.

    Parameters
    ----------
    bag : str
        The bag (named in the error).
    conn : rosbags connection
        The connection checked.
    bag_store : rosbags type store
        The types stored in the bag.
    installed_store : rosbags type store
        The Jazzy type store.
    """
    m = _TYPE_NAME.match(conn.msgtype)
    if m is None or m.group(1) not in ALLOWED_PACKAGES or conn.msgtype not in installed_store.fielddefs:
        raise BagError(f"{bag}: topic {conn.topic} has type {conn.msgtype}, unknown here (replay publishes "
                       "only standard ROS message types; leave the topic out with --topics)")
    if (conn.msgtype in bag_store.fielddefs
            and bag_store.hash_rihs01(conn.msgtype) != installed_store.hash_rihs01(conn.msgtype)):
        raise BagError(f"{bag}: topic {conn.topic}: the bag's definition of {conn.msgtype} differs from "
                       "the installed one")


def plan_replay(bag, topics=None, remaps=(), wait_for=""):
    """Check the bag, the selection and the wait condition without importing any message module;
    returns (connections, remap dict, has_clock, (wait counts, wait nodes)).

    Parameters
    ----------
    bag : str
        The bag folder.
    topics : sequence of str, optional
        Topics to replay (default: all).
    remaps : iterable of str, optional
        'FROM:=TO' remappings.
    wait_for : str, optional
        The wait condition (`parse_wait_for`).

    Returns
    -------
    tuple
        (connections, remap dict, has_clock, (wait counts, wait nodes)).
    """
    from rosbags.typesys import Stores, get_typestore
    installed = get_typestore(Stores.ROS2_JAZZY)
    remap = parse_remaps(remaps)
    waits = parse_wait_for(wait_for)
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
        else:   # the recorder's derived topics (/tf, markers, ...) are not on DDS in a live graph
            conns = [c for c in conns if not (c.topic in TOPIC_BY_NAME and TOPIC_BY_NAME[c.topic].derived_from)]
        for c in conns:
            check_type(bag, c, reader.typestore, installed)
        has_clock = "/clock" in {c.topic for c in conns}
        outputs = {remap.get(c.topic, c.topic) for c in conns} | {remap.get("/clock", "/clock")}
        unknown = [t for t in waits[0] if t not in outputs]
        if unknown:
            raise BagError(f"--wait-for: {unknown[0]} is not a replayed topic")
        return conns, remap, has_clock, waits
    finally:
        reader.close()


@dataclass
class TopicReport:
    """What one output topic's publisher did: `published` messages, `matched_at_first` matched
    subscriptions at its first message, `joined_late` / `left_early` counts seen during the replay,
    `acknowledged` (True/False; None if nothing was published).

    Parameters
    ----------
    topic : str
        Output topic.
    latched_depth : int, optional
        > 0: transient local with this history depth.
    published : int, optional
        Messages published.
    matched_at_first : int, optional
        Matched subscriptions at the first message (-1: none published yet).
    matched_max, matched_min : int, optional
        Extremes of the matched count seen.
    acknowledged : bool, optional
        Every message acknowledged.
    inflight : int, optional
        Messages published since the last acknowledgement wait.
    warnings : list of str, optional
        Warnings of the replay.
    """
    topic: str
    latched_depth: int = 0            # > 0: transient local with this history depth
    published: int = 0
    matched_at_first: int = -1
    matched_max: int = 0
    matched_min: int = 1 << 30
    acknowledged: bool = None
    inflight: int = 0
    warnings: list = field(default_factory=list)

    def observe(self, n):
        """Record a matched-subscription count read before the first message or after any.

        Parameters
        ----------
        n : int
            Matched subscriptions.
        """
        if self.matched_at_first < 0:
            self.matched_at_first = n
        self.matched_max = max(self.matched_max, n)
        self.matched_min = min(self.matched_min, n)

    def missed(self):
        """One-line reasons why a subscription may have missed messages (empty: none).

        Returns
        -------
        list of str
            The reasons.
        """
        out = list(self.warnings)
        if self.published and self.matched_max > self.matched_at_first:
            if not (self.latched_depth and self.published <= self.latched_depth):
                out.append(f"{self.topic}: {self.matched_max - self.matched_at_first} subscription(s) "
                           f"matched after the first message and missed earlier messages "
                           f"(use --wait-for {self.topic}={self.matched_max})")
        if self.published and self.matched_min < self.matched_at_first:
            out.append(f"{self.topic}: {self.matched_at_first - self.matched_min} subscription(s) went "
                       "away during the replay and missed later messages")
        if self.acknowledged is False:
            out.append(f"{self.topic}: not every matched subscription acknowledged every message")
        return out

    def line(self):
        """One summary line of the topic's replay.

        Returns
        -------
        str
            Published count, matched subscriptions, acknowledgement.
        """
        ack = {True: "all acknowledged", False: "NOT all acknowledged", None: "-"}[self.acknowledged]
        return (f"{self.topic}: {self.published} published, {max(self.matched_at_first, 0)} subscription(s) "
                f"matched at the first message, {ack}")


def _wait_condition(node, pubs_by_out, counts, nodes):
    """Unmet parts of the wait condition (empty list: met)."""
    unmet = [f"{t} has {pubs_by_out[t].get_subscription_count()} of {n} subscriptions"
             for t, n in counts.items() if pubs_by_out[t].get_subscription_count() < n]
    if nodes:
        present = {(ns.rstrip("/") + "/" + n) for n, ns in node.get_node_names_and_namespaces()}
        for want in nodes:
            full = want if want.startswith("/") else "/" + want
            if full not in present:
                unmet.append(f"node {want} is not in the graph")
                continue
            subscribed = False
            for t, pub in pubs_by_out.items():
                infos = node.get_subscriptions_info_by_topic(t)
                mine = [i for i in infos if (i.node_namespace.rstrip("/") + "/" + i.node_name) == full]
                if mine:
                    subscribed = True
                    if pub.get_subscription_count() < len(infos):
                        unmet.append(f"{t} has {pub.get_subscription_count()} of {len(infos)} subscriptions")
            if not subscribed:
                unmet.append(f"node {want} has no subscription on a replayed topic")
    return unmet


def publisher_qos(connection):
    """The QoS a replayed topic is published with: the durability and history depth of the
    offered profile its bag recorded (`sat_sim.bag_qos.recorded_qos`: a latched topic is
    latched again), always reliable (the replay's delivery check counts acknowledgements); for
    a bag without profiles the contract's, else the per-tick stream's.

    Parameters
    ----------
    connection : object
        The bag's connection of the topic (its `topic` and offered QoS profiles).

    Returns
    -------
    Qos
        The QoS to publish the topic with.
    """
    from .bag_qos import recorded_qos
    recorded = recorded_qos(connection)
    if recorded is not None:
        return Qos(reliable=True, transient_local=recorded.transient_local, depth=recorded.depth)
    contract = TOPIC_BY_NAME.get(connection.topic)
    return contract.qos if contract else STREAM


def replay(bag, topics=None, remaps=(), rate=0.0, wait_s=10.0, node_name="bag_replay", log=print,
           wait_for="", ack_timeout_s=30.0):
    """Republish the bag; returns {output topic: TopicReport} (see the module docstring).

    Raises DeliveryError if `wait_for` is not met within `wait_s` (nothing published) or if an
    acknowledgement wait exceeds `ack_timeout_s` (the replay stops there).

    Parameters
    ----------
    bag : str
        The bag folder.
    topics : sequence of str, optional
        Topics to replay (default: all).
    remaps : iterable of str, optional
        'FROM:=TO' remappings.
    rate : float, optional
        Replay rate relative to the recorded log times (0: as fast as possible).
    wait_s : float, optional
        Wait for the wait condition [s].
    node_name : str, optional
        Name of the replay node.
    log : callable, optional
        log(line) for progress lines.
    wait_for : str, optional
        The wait condition (`parse_wait_for`).
    ack_timeout_s : float, optional
        Acknowledgement wait [s].

    Returns
    -------
    dict
        {output topic: TopicReport}.
    """
    import rclpy
    from rclpy.duration import Duration
    from rclpy.serialization import serialize_message

    from sat_common.node_support import msg_class, qos_profile

    conns, remap, has_clock, (wait_counts, wait_nodes) = plan_replay(bag, topics, remaps, wait_for)
    Clock = msg_class("rosgraph_msgs/msg/Clock")    # types checked by plan_replay: allow-listed
    node = rclpy.create_node(node_name)
    pubs, reports, depth = {}, {}, {}
    clock_pub = None
    try:
        for c in conns:
            out = remap.get(c.topic, c.topic)
            qos = publisher_qos(c)
            pubs[c.topic] = (out, node.create_publisher(msg_class(c.msgtype), out, qos_profile(qos)))
            reports[out] = TopicReport(out, qos.depth if qos.transient_local else 0)
            depth[out] = qos.depth
        if not has_clock:
            out = remap.get("/clock", "/clock")
            clock_pub = node.create_publisher(Clock, out, qos_profile(STREAM))
            reports[out] = TopicReport(out)
            depth[out] = STREAM.depth
        by_out = {out: p for out, p in pubs.values()}
        if clock_pub is not None:
            by_out[clock_pub.topic_name] = clock_pub
        deadline = time.monotonic() + wait_s
        if wait_counts or wait_nodes:
            log(f"replay_bag: waiting for {wait_for}")
            while unmet := _wait_condition(node, by_out, wait_counts, wait_nodes):
                if time.monotonic() > deadline:
                    raise DeliveryError(f"--wait-for not met after {wait_s:g} s: {unmet[0]}; nothing published")
                time.sleep(0.01)
        else:
            while time.monotonic() < deadline and any(p.get_subscription_count() == 0 for p in by_out.values()):
                time.sleep(0.01)
            unmatched = [t for t, p in by_out.items() if p.get_subscription_count() == 0]
            if unmatched:
                log(f"replay_bag: warning: no subscriber on {', '.join(unmatched)}")

        log("replay_bag: publishing")

        def send(out, pub, data):
            rep = reports[out]
            if rep.published == 0:
                rep.observe(pub.get_subscription_count())   # the baseline, read before publishing
            pub.publish(data)
            rep.published += 1
            rep.inflight += 1
            rep.observe(pub.get_subscription_count())
            if rep.inflight >= min(depth[out], ACK_BATCH):
                acked(out, pub)

        def acked(out, pub):
            rep = reports[out]
            ok = pub.wait_for_all_acked(Duration(seconds=ack_timeout_s))
            if rep.published:
                rep.observe(pub.get_subscription_count())
            rep.inflight = 0
            if not ok:
                rep.acknowledged = False
                raise DeliveryError(f"{out}: acknowledgements timed out after {ack_timeout_s:g} s "
                                    f"({rep.published} published); replay stopped")

        hold = os.environ.get(TEST_HOLD_ENV) in by_out and os.environ[TEST_HOLD_ENV]
        reader = open_reader(bag)   # connections belong to their reader: select them again
        selected = [c for c in reader.connections if c.topic in pubs]
        t_wall0, t_log0, last_clock = time.monotonic(), None, None
        try:
            for conn, t_ns, raw in reader.messages(connections=selected):
                if rate > 0:
                    t_log0 = t_ns if t_log0 is None else t_log0
                    target = t_wall0 + (t_ns - t_log0) / 1e9 / rate
                    while time.monotonic() < target:
                        time.sleep(min(0.01, target - time.monotonic()))
                if clock_pub is not None and t_ns != last_clock:
                    c = Clock()
                    c.clock.sec, c.clock.nanosec = stamp_from_ns(t_ns)
                    send(clock_pub.topic_name, clock_pub, serialize_message(c))
                    last_clock = t_ns
                out, pub = pubs[conn.topic]
                send(out, pub, bytes(raw))
                if hold == out:
                    _test_hold(by_out[hold], wait_s, log)
                    hold = None
            for out, pub in by_out.items():
                acked(out, pub)
                reports[out].acknowledged = True if reports[out].published else None
        finally:
            reader.close()
    finally:
        node.destroy_node()
    return reports


def _test_hold(pub, wait_s, log):
    """Test-only (TEST_HOLD_ENV): hold after the first message until `pub`'s subscription count
    rises."""
    before = pub.get_subscription_count()
    log("replay_bag: test hold after the first message")
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline and pub.get_subscription_count() <= before:
        time.sleep(0.01)
