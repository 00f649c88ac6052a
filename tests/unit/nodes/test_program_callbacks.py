"""Issue 7: the wheel_track controller's /stereo/program and /stereo/timeline callbacks never
raise on fuzzed messages (any number of points, NaN/Inf, unordered times, missing fields, any
text), count what they reject, and still accept a valid program afterwards."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.parameter import Parameter

SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                   st.sampled_from([0.0, 1.0, -1.0, 0.5, 1e300]))
PARAMS = [Parameter("wheels.configuration", value="orthogonal3"), Parameter("mode", value="wheel_track")]


@pytest.fixture(scope="module")
def controller(ros_context, tmp_path_factory):
    from sat_controller.controller_node import ControllerNode
    node = ControllerNode(parameter_overrides=PARAMS)
    yield node
    node.destroy_node()


@st.composite
def programs(draw):
    from geometry_msgs.msg import Quaternion, Transform, Twist, Vector3
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
    msg = MultiDOFJointTrajectory()
    msg.header.stamp.sec = draw(st.integers(-100, 2000))
    for _ in range(draw(st.integers(0, 6))):
        pt = MultiDOFJointTrajectoryPoint()
        if draw(st.booleans()):
            pt.transforms = [Transform(rotation=Quaternion(x=draw(FLOATS), y=draw(FLOATS), z=draw(FLOATS), w=draw(FLOATS)))]
        if draw(st.booleans()):
            pt.velocities = [Twist(angular=Vector3(x=draw(FLOATS), y=draw(FLOATS), z=draw(FLOATS)))]
        if draw(st.booleans()):
            pt.accelerations = [Twist(angular=Vector3(x=draw(FLOATS), y=draw(FLOATS), z=draw(FLOATS)))]
        pt.time_from_start.sec = draw(st.integers(0, 100))
        msg.points.append(pt)
    return msg


@SETTINGS
@given(msg=programs(), text=st.one_of(st.text(max_size=40), st.sampled_from(
    ['{"t_n1": null}', '{"t_n1": 1, "t_k1": "x", "t_n2": 3, "t_k2": 4}', '[]', '{}',
     '{"t_n1": 1, "t_k1": 2, "t_n2": 3, "t_k2": 4}'])))
def test_program_callbacks_never_raise(controller, msg, text):
    from std_msgs.msg import String
    controller.on_program(msg)
    controller.on_timeline(String(data=text))
    p = controller.law.program
    if p is not None:                      # whatever was accepted is a usable reference
        import numpy as np
        q, w, dw, _ = p.at(float(p.t[0]) + 0.5)
        assert np.all(np.isfinite(q)) and np.all(np.isfinite(w)) and np.all(np.isfinite(dw))


def test_a_valid_program_is_accepted_after_the_fuzz(controller):
    from stereo_planner.planner import plan_stereo_pair
    from stereo_planner.messages import program_to_msg
    from stereo_planner.parameters import PARAMETERS, build_inputs
    task, options, table, step, t0 = build_inputs(dict(PARAMETERS))
    controller.on_program(program_to_msg(plan_stereo_pair(task, options, table), step, t0))
    assert controller.law.program is not None and controller.law.program.t.size == 204
    assert controller.faults.get("program:rejected_invalid", 0) > 0
