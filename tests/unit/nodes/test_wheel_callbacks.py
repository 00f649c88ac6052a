"""Issue 7: the wheel subscriptions of dynamics, sensors and controller (a pyramid4 set) never
raise on fuzzed JointState messages (any length, NaN/Inf, any stamp), and the dynamics' wheel
command checks are counted: wrong length, non-finite, stale."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                   st.sampled_from([0.0, 1.0, -1.0, 1e300]))
WHEELS = [Parameter("wheels.configuration", value="pyramid4")]


@pytest.fixture(scope="module")
def nodes(ros_context, tmp_path_factory):
    from sat_controller.controller_node import ControllerNode
    from sat_dynamics.dynamics_node import DynamicsNode
    from sat_sensors.sensors_node import SensorsNode
    made = [SensorsNode(parameter_overrides=WHEELS),
            ControllerNode(parameter_overrides=WHEELS + [Parameter("mode", value="auto")]),
            DynamicsNode(parameter_overrides=WHEELS)]
    yield {n.get_name(): n for n in made}
    for n in made:
        n.destroy_node()


def joint_subscription(node):
    subs = [s for s in node.subscriptions if s.msg_type.__name__ == "JointState"]
    assert len(subs) == 1
    return subs[0]


def joint(sec, effort=(), velocity=()):
    from sensor_msgs.msg import JointState
    m = JointState()
    m.header.stamp.sec = sec
    m.header.frame_id = "body"
    m.effort = list(effort)
    m.velocity = list(velocity)
    return m


@pytest.mark.parametrize("name", ["sensors", "controller", "dynamics"])
@given(data=st.data())
@SETTINGS
def test_wheel_callbacks_never_raise(nodes, name, data):
    node = nodes[name]
    sub = joint_subscription(node)
    n = data.draw(st.integers(0, 6))
    m = joint(data.draw(st.integers(0, 100)), [data.draw(FLOATS) for _ in range(n)],
              [data.draw(FLOATS) for _ in range(n)])
    before = sum(node.published.values()) + sum(node.faults.values())
    sub.callback(serialize_message(m))
    assert sum(node.published.values()) + sum(node.faults.values()) >= before


def test_dynamics_wheel_command_checks_are_counted(nodes):
    dyn = nodes["dynamics"]
    assert "/actuators/wheel_torque_cmd" in dyn.inputs and dyn.wheels.n == 4
    raw_cb = joint_subscription(dyn).callback

    def cb(msg):
        raw_cb(serialize_message(msg))
    f = dict(dyn.faults)
    cb(joint(200, [0.0, 0.0, 0.0]))
    cb(joint(201, [0.0, float("nan"), 0.0, 0.0]))
    dyn.k = 300
    cb(joint(202, [0.0] * 4))
    cb(joint(301, [0.001, 0.0, 0.0, -0.002]))
    key = "/actuators/wheel_torque_cmd:rejected_"
    for kind in ("size", "nonfinite", "stale"):
        assert dyn.faults.get(key + kind, 0) == f.get(key + kind, 0) + 1, kind
    assert list(dyn.pending["/actuators/wheel_torque_cmd"][301]) == [0.001, 0.0, 0.0, -0.002]


def test_dynamics_holds_the_last_valid_wheel_command(nodes):
    """Policy 'hold' (default): a tick without a wheel command uses the last valid one."""
    import numpy as np
    dyn = nodes["dynamics"]
    W = "/actuators/wheel_torque_cmd"
    dyn.k = 400
    for t in dyn.inputs:
        dyn.pending[t][400] = np.array([1e-3, 2e-3, 3e-3, 4e-3]) if t == W else np.zeros(3)
    assert list(dyn.take_inputs()[W]) == [1e-3, 2e-3, 3e-3, 4e-3]
    dyn.k = 401
    for t in dyn.inputs:
        if t != W:
            dyn.pending[t][401] = np.zeros(3)
    assert list(dyn.take_inputs()[W]) == [1e-3, 2e-3, 3e-3, 4e-3]
