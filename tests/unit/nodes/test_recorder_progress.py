"""The recorder's progress reports (the dynamics' back-pressure): every PROGRESS_EVERY_TICKS ticks
while ticks arrive, at once when nothing arrived during a step, never twice for one tick."""
import pytest
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter


@pytest.fixture(scope="module")
def recorder(ros_context, tmp_path_factory):
    from sat_sim.recorder_node import RecorderNode
    node = RecorderNode(parameter_overrides=[Parameter("output_dir", value=str(tmp_path_factory.mktemp("rec") / "bag"))])
    yield node
    node.destroy_node()


def reports(node):
    return node.published["/satsim/recorder_progress"]


def test_progress_every_25_ticks_and_when_idle(recorder):
    from sat_sim.recorder_node import PROGRESS_EVERY_TICKS
    assert PROGRESS_EVERY_TICKS == 25
    n0 = reports(recorder)
    for k in range(0, 60):                      # ticks arriving: one report per 25 ticks
        for t in recorder.last_tick or recorder.stream_topics:
            recorder.last_tick[t] = k
        recorder._report_progress(idle=False)
    assert recorder.progress_tick == 49 and reports(recorder) == n0 + 2      # at ticks 24 and 49
    recorder._report_progress(idle=True)        # nothing arrived: the last complete tick at once
    assert recorder.progress_tick == 59 and reports(recorder) == n0 + 3
    recorder._report_progress(idle=True)        # and not again for the same tick
    assert reports(recorder) == n0 + 3
    recorder.last_tick[next(iter(recorder.last_tick))] = 58   # a topic behind: min tick 58 < 59
    recorder._report_progress(idle=True)
    assert reports(recorder) == n0 + 3


def test_an_idle_step_reports(recorder):
    """`step` spins once and, when nothing arrived (this graph sends nothing but the nodes' own
    latched parameters, taken in the first steps), reports the tick it holds."""
    for t in recorder.last_tick:
        recorder.last_tick[t] = 70
    n0 = reports(recorder)
    ex = EventsExecutor()
    ex.add_node(recorder)
    try:
        for _ in range(20):
            recorder.step(ex)
            if reports(recorder) > n0:
                break
    finally:
        ex.remove_node(recorder)
    assert recorder.progress_tick == 70 and reports(recorder) == n0 + 1
