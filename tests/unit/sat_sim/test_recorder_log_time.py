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


def _recorder_order(deliveries):
    """What the recorder logs for a delivery order [(topic, source ns)]: every /clock k is
    published at 100 (k + 1) ns; each message goes through the recorder's hold
    (UntilNextClock) and log_time_ns as RecorderNode._writer_cb does."""
    from sat_sim.recorder_node import UntilNextClock
    node = SimpleNamespace(clock_ns=0, clock_sources=[])
    hold, logged = UntilNextClock(), []

    def record(topic, src):
        data = clock(src // 100 - 1) if topic == "/clock" else mode()
        logged.append((topic, src, log_time_ns(node, topic, data, topic == "/clock", src)))

    for topic, src in deliveries:
        if topic != "/clock" and hold.hold(topic, src, b""):
            continue
        record(topic, src)
        if topic == "/clock":
            for t, s, _ in hold.clock_taken(src):
                record(t, s)
    for t, s, _ in hold.release():
        record(t, s)
    return {src: t for topic, src, t in logged if topic != "/clock"}


def test_a_clock_delivered_after_the_mode_that_follows_it_still_logs_the_mode_at_its_tick():
    # modes of ticks 0, 1, 2 published at 150, 250, 350 ns; clock 1 (at 200) reaches the
    # recorder after the mode of tick 1, clock 2 (at 300) after the mode of tick 2
    late = [("/clock", 100), ("/controller/mode", 150), ("/controller/mode", 250), ("/clock", 200),
            ("/controller/mode", 350), ("/clock", 300)]
    assert _recorder_order(late) == {150: 0, 250: S, 350: 2 * S}
    # in order, the same; and a mode delivered after later clocks (the case above) too
    in_order = [("/clock", 100), ("/controller/mode", 150), ("/clock", 200), ("/controller/mode", 250),
                ("/clock", 300), ("/controller/mode", 350)]
    assert _recorder_order(in_order) == {150: 0, 250: S, 350: 2 * S}
    lagging = [("/clock", 100), ("/clock", 200), ("/clock", 300), ("/controller/mode", 150),
               ("/controller/mode", 250), ("/controller/mode", 350)]
    assert _recorder_order(lagging) == {150: 0, 250: S, 350: 2 * S}


def test_without_the_hold_the_late_clock_logged_the_mode_a_tick_early():
    """The case the hold exists for, straight through log_time_ns: the mode of tick 1 is taken
    before clock 1, so the last clock published before it that has been taken is clock 0."""
    node = SimpleNamespace(clock_ns=0, clock_sources=[])
    log_time_ns(node, "/clock", clock(0), True, 100)
    assert log_time_ns(node, "/controller/mode", mode(), False, 250) == 0     # one tick early
