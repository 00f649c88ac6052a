"""The bag's log time of a message without a header (/controller/mode): the sim time of the last
/clock published before it (by the source stamps), not of the last /clock taken: a reader's
delivery of one writer can lag behind another's (seen on a loaded machine: 32 modes in a row
delivered after the next 32 ticks' clocks, all logged at one tick)."""
from types import SimpleNamespace

from rclpy.serialization import serialize_message

from sat_common.node_support import msg_class
from sat_sim.recorder_node import log_time_ns

S = 1_000_000_000


def clock(k):
    Clock = msg_class("rosgraph_msgs/msg/Clock")
    m = Clock()
    m.clock.sec = k
    return serialize_message(m)


def mode():
    return serialize_message(msg_class("std_msgs/msg/String")(data="bdot"))


def test_a_late_mode_is_logged_at_the_clock_published_before_it():
    node = SimpleNamespace(clock_ns=0, clock_sources=[])
    # clocks of ticks 0..3 published at 100, 200, 300, 400 ns; the mode of tick 1 (at 250)
    # and of tick 3 (at 450) are taken after every clock
    assert [log_time_ns(node, "/clock", clock(k), True, 100 * (k + 1)) for k in range(4)] == \
        [0, S, 2 * S, 3 * S]
    assert log_time_ns(node, "/controller/mode", mode(), False, 250) == S
    assert log_time_ns(node, "/controller/mode", mode(), False, 450) == 3 * S
    # before any clock's publication, and without a source stamp: the last clock taken
    assert log_time_ns(node, "/controller/mode", mode(), False, 50) == 3 * S
    assert log_time_ns(node, "/controller/mode", mode(), False) == 3 * S


def test_without_source_stamps_the_last_clock_taken():
    """The live view's bridge (an EventsExecutor, no source stamps) keeps the last /clock taken."""
    node = SimpleNamespace(clock_ns=0)
    log_time_ns(node, "/clock", clock(5), True)
    assert log_time_ns(node, "/controller/mode", mode(), False) == 5 * S
