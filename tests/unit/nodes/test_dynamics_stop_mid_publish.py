"""A stop signal sent straight to the dynamics can land inside `publish_tick` (StopRequested is
raised by the signal handler at any Python line): before tick k's /clock and truth went out (at
tick 0 the first /clock even waits there for its subscriptions to match). Tick k must then not
count as published: the tick file's end line (what the launcher reports as "at tick K") and the
exit stats' `ticks` must say what the bag can hold, ticks 0 .. k-1, not one more."""
import os

import pytest
from rclpy.parameter import Parameter

from sat_common.node_support import StopRequested


@pytest.fixture
def dynamics(ros_context, tmp_path):
    from sat_dynamics.dynamics_node import DynamicsNode
    tick_file = tmp_path / "dynamics.tick"
    node = DynamicsNode(parameter_overrides=[Parameter("progress_file", value=str(tick_file)),
                                             Parameter("run.duration_s", value=60.0)])
    yield node, tick_file
    node.destroy_node()


def _stop_on(node, topic):
    """Let `node.publish` raise StopRequested (as the signal handler does) when it reaches
    `topic`, before the message goes out; returns the topics that went out."""
    sent = []
    real = node.publish

    def publish(t, msg):
        if t == topic:
            raise StopRequested()
        real(t, msg)
        sent.append(t)
    node.publish = publish
    return sent


@pytest.mark.parametrize("k", [0, 7])
@pytest.mark.parametrize("stopped_before", ["/clock", "/truth/odom"])
def test_a_stop_inside_publish_tick_does_not_count_the_tick_as_published(dynamics, k, stopped_before):
    node, tick_file = dynamics
    node.started = True
    node.k = k
    node.last_published = k - 1          # ticks 0 .. k-1 went out before
    _stop_on(node, stopped_before)
    with pytest.raises(StopRequested):
        node.publish_tick()
    node.on_exit()
    first, end = tick_file.read_text(encoding="ascii").splitlines()[:2]
    # tick k's truth never went out: the last tick published is k - 1 (the bag's truth holds k)
    assert int(first) == k - 1, (first, end)
    assert end == "stopped 60"
    assert node.stats()["ticks"] == k


def test_a_tick_published_whole_counts(dynamics):
    node, tick_file = dynamics
    node.started = True
    node.k = 3
    node.last_published = 2
    sent = _stop_on(node, "/nothing")
    node.publish_tick()
    assert sent == ["/clock", "/truth/odom"]
    assert node.last_published == 3 and node.stats()["ticks"] == 4


def test_a_stop_signal_once_the_truth_is_out_counts_the_tick_and_then_stops(dynamics):
    # the signal lands right after /truth/odom went out, before the count: the handler only
    # sets the flag there (STOP_DEFERRED), the tick counts (the bag holds it), then the stop
    import signal

    from sat_common import node_support
    node, tick_file = dynamics
    node.started = True
    node.k = 5
    node.last_published = 4
    real = node.publish

    def publish(t, msg):
        real(t, msg)
        if t == "/truth/odom":
            node_support._request_stop(signal.SIGTERM, None)
    node.publish = publish
    try:
        with pytest.raises(StopRequested):
            node.publish_tick()
        assert node_support.stop_requested()
    finally:
        node_support._STOP["flag"] = False
    node.on_exit()
    first, end = tick_file.read_text(encoding="ascii").splitlines()[:2]
    assert int(first) == 5 and end == "stopped 60"
    assert node.stats()["ticks"] == 6


def test_with_wheels_every_first_message_wait_comes_before_the_tick_goes_out(ros_context, tmp_path):
    # tick 0 with wheels: /truth/wheels' wait for its subscriptions used to come after /clock
    # and /truth/odom were out, so a stop there left a truth in the bag the tick file did not
    # count; now every wait comes first and a stop in any of them sends nothing
    from sat_dynamics.dynamics_node import DynamicsNode
    tick_file = tmp_path / "dynamics.tick"
    node = DynamicsNode(parameter_overrides=[Parameter("progress_file", value=str(tick_file)),
                                             Parameter("run.duration_s", value=60.0),
                                             Parameter("wheels.configuration", value="pitch_bias")])
    try:
        assert node.wheels.n == 1
        node.started = True
        sent = _stop_on(node, "/nothing")
        waited = []
        real_wait = node._wait_matched

        def wait(topic, pub):
            waited.append(topic)
            if topic == "/truth/wheels":
                raise StopRequested()
            real_wait(topic, pub)
        node._wait_matched = wait
        with pytest.raises(StopRequested):
            node.publish_tick()
        assert waited == ["/clock", "/truth/odom", "/truth/wheels"] and sent == []
        assert node.last_published == -1
    finally:
        node.destroy_node()
