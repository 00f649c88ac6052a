"""sat_common.node_support.RawSubscriptionBatch (the recorder's take without an executor): it
hands on every message of its subscriptions in arrival order across topics, and a callback
that raises loses none of the messages taken with it (the rest are handed on later, at the
latest by `flush`, which the recorder's close calls)."""
import time

import pytest
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from sat_common.node_support import RawSubscriptionBatch, msg_class

String = msg_class("std_msgs/msg/String")
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.VOLATILE)


@pytest.fixture
def pair(ros_context, request):
    """A node with publishers on two topics and a raw subscription to each, matched."""
    node = Node(f"batch_test_{request.node.name.replace('[', '_').replace(']', '_')}"[:60])
    topics = [f"/batch_test/{request.node.name[:20]}/a", f"/batch_test/{request.node.name[:20]}/b"]
    pubs = [node.create_publisher(String, t, QOS) for t in topics]
    subs = [node.create_subscription(String, t, lambda _m: None, QOS, raw=True) for t in topics]
    deadline = time.monotonic() + 20.0
    while any(p.get_subscription_count() < 1 for p in pubs):
        assert time.monotonic() < deadline, "subscriptions not matched"
        time.sleep(0.005)
    yield node, pubs, subs
    node.destroy_node()


def text(data):
    return deserialize_message(bytes(data), String).data


def take_all(batch, handed, n, timeout_s=20.0):
    """Dispatch until `n` messages were handed on (bounded)."""
    deadline = time.monotonic() + timeout_s
    while len(handed) < n:
        assert time.monotonic() < deadline, handed
        batch.dispatch(0.05)


def test_messages_are_handed_on_in_arrival_order_across_topics(pair):
    node, (pa, pb), (sa, sb) = pair
    handed = []
    batch = RawSubscriptionBatch(node, [(sa, lambda d: handed.append(("a", text(d)))),
                                        (sb, lambda d: handed.append(("b", text(d))))])
    # published to b first: a take visiting a before b must not hand a's message on first
    for i, pub in enumerate([pb, pa, pb, pa, pb]):
        pub.publish(String(data=str(i)))
    take_all(batch, handed, 5)
    assert handed == [("b", "0"), ("a", "1"), ("b", "2"), ("a", "3"), ("b", "4")]


def test_a_raising_callback_loses_none_of_the_other_messages(pair):
    node, (pa, pb), (sa, sb) = pair
    handed = []

    def cb(data):
        handed.append(text(data))
        if handed[-1] == "1":
            raise OSError("disk full")      # e.g. the bag's write

    batch = RawSubscriptionBatch(node, [(sa, cb), (sb, cb)])
    for i, pub in enumerate([pa, pb, pa, pb, pa]):
        pub.publish(String(data=str(i)))
    # every message has been delivered to its subscription and is old enough to be handed on
    # in one round (the batch holds only what arrived within HOLD_NS of a round's start)
    deadline = time.monotonic() + 20.0
    with pytest.raises(OSError, match="disk full"):
        while time.monotonic() < deadline:
            time.sleep(4 * RawSubscriptionBatch.HOLD_NS / 1e9)   # older than HOLD_NS: one round
            batch.dispatch(0.05)
    # the messages taken in the round with the failing one are still handed on
    batch.flush()
    take_all(batch, handed, 5)
    assert handed == ["0", "1", "2", "3", "4"]


class _FakeHandle:
    """A subscription's handle that gives back (data, info) as rclpy's take_message does."""

    def __init__(self, taken):
        self.taken = list(taken)

    def take_message(self, _msg_type, _raw):
        return self.taken.pop(0) if self.taken else None


class _FakeWaitSet:
    def clear_entities(self):
        pass

    def add_subscription(self, _handle):
        pass

    def wait(self, _timeout_ns):
        pass


def test_a_starved_readers_bursts_are_handed_on_in_publication_order(pair):
    """A recorder starved of CPU gets its messages stamped on reception writer by writer (every
    /clock of the burst, then every /controller/mode): the bag stamps a mode with the last /clock
    handed on, so the batch must hand them on in the order they were published (tick k's mode
    before tick k + 1's clock), which their source stamps give (one host, one clock)."""
    node, _pubs, (sa, sb) = pair
    handed = []
    batch = RawSubscriptionBatch(node, [(sa, None), (sb, None)])
    now = time.time_ns()
    ms = 1_000_000

    def info(src, rcv):
        return {"source_timestamp": now - src * ms, "received_timestamp": now - rcv * ms}

    clock = _FakeHandle([(b"clock 1", info(10, 6)), (b"clock 2", info(8, 6))])
    mode = _FakeHandle([(b"mode 1", info(9, 5)), (b"mode 2", info(7, 5))])
    sub = type("Sub", (), {"msg_type": String})
    batch._wait_set = _FakeWaitSet()
    batch._entries = [(sub, clock, handed.append), (sub, mode, handed.append)]
    assert batch.dispatch(0.0) == 4
    assert handed == [b"clock 1", b"mode 1", b"clock 2", b"mode 2"]
