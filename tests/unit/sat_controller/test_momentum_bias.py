"""Momentum-bias controller (issue 7): signs of the wheel pitch loop, the spin-up, the
alignment (precession) term and the momentum management, and its parameter checks."""
import numpy as np
import pytest

from satsim_testing import scenario_params
from sat_controller.factory import make_controller
from sat_controller.magnetic_laws import ACQUIRE, DETUMBLE, HOLD
from sat_controller.momentum_bias import ALIGN
from sat_dynamics.attitude import quat_from_rotvec, quat_rotate_inverse

N = 1.0681e-3     # rad/s, the scenario's mean motion
R = 7.043e6


def meas_for(rotvec_body_to_orbital, w_rel=(0.0, 0.0, 0.0), h=0.3):
    """Measurements of a body rotated by `rotvec` from the orbital frame, with rate w_rel
    relative to it; orbit in the x-y plane of ECI (orbit normal +z_eci)."""
    q_bo = quat_from_rotvec(np.array([rotvec_body_to_orbital], dtype=float))
    y_body = quat_rotate_inverse(q_bo, np.array([[0.0, N, 0.0]])).reshape(1, 3)
    return {"magnetometer": np.array([[2e-5, -1e-5, 3e-5]]), "gyro": y_body + np.array([w_rel]),
            "attitude": q_bo, "orbit_position": np.array([[R, 0.0, 0.0]]),
            "orbit_velocity": np.array([[0.0, N * R, 0.0]]), "wheel_momentum": np.array([[h]]),
            "wheel_speed": np.array([[h / 2e-3]]), "t_s": 0.0}


@pytest.fixture
def ctrl():
    return make_controller(scenario_params("momentum_bias"), 1)


def test_pitch_loop_sign(ctrl):
    ctrl.mode[:] = ACQUIRE
    ctrl.step_measurements(meas_for([0.0, 0.02, 0.0]))
    # J w_dot = ... - a u: a positive pitch error needs u > 0 (the body turns back)
    assert ctrl.mode[0] in (ACQUIRE, HOLD) and ctrl.wheel_torque[0, 0] > 0
    ctrl.step_measurements(meas_for([0.0, 0.0, 0.0], w_rel=(0.0, -1e-3, 0.0)))
    assert ctrl.wheel_torque[0, 0] < 0
    # linear region: u = Iy (kp theta + kd w_rel)
    ctrl.step_measurements(meas_for([0.0, 1e-3, 0.0], w_rel=(0.0, 2e-5, 0.0)))
    Iy = 15.2
    assert ctrl.wheel_torque[0, 0] == pytest.approx(Iy * (0.05 ** 2 * 1e-3 + 0.08 * 2e-5), rel=1e-3)


def test_spin_up_while_detumbling(ctrl):
    ctrl.step_measurements(meas_for([0.3, -1.0, 2.0], w_rel=(0.05, 0.04, -0.03), h=0.0))
    assert ctrl.mode[0] == DETUMBLE
    assert ctrl.wheel_torque[0, 0] == pytest.approx(0.3 / 30.0)
    ctrl.step_measurements(meas_for([0.3, -1.0, 2.0], w_rel=(0.05, 0.04, -0.03), h=0.5))
    assert ctrl.wheel_torque[0, 0] < 0


def test_alignment_term_precesses_the_wheel_axis_towards_the_orbit_normal(ctrl):
    ctrl.mode[:] = ALIGN
    for roll, yaw in ((0.3, 0.0), (0.0, -0.3), (0.2, 0.2)):
        ctrl.step_measurements(meas_for([roll, 0.0, yaw]))
        q_bo = quat_from_rotvec(np.array([[roll, 0.0, yaw]]))
        Y = quat_rotate_inverse(q_bo, np.array([[0.0, 1.0, 0.0]])).reshape(3)
        a = np.array([0.0, 1.0, 0.0])
        T = ctrl.last["torque_demand"][0]
        # dH/dt = T with H ~ h0 a: the demand turns a towards Y
        assert T @ (Y - (Y @ a) * a) > 0
        assert ctrl.last["tilt"][0] == pytest.approx(np.arccos(Y[1]))


def test_momentum_management_sign(ctrl):
    """Wheel above h0 in the hold: the magnetic demand along the wheel axis is negative (an
    external torque -y, which the pitch loop passes to the wheel, unloads it)."""
    ctrl.mode[:] = ACQUIRE
    ctrl.step_measurements(meas_for([0.0, 0.0, 0.0], h=0.4))
    assert ctrl.last["torque_demand"][0, 1] == pytest.approx(-2e-3 * 0.1, rel=1e-6)


def test_mode_needs_the_pitch_bias_wheel():
    p = scenario_params("momentum_bias", [("wheels.configuration", "orthogonal3")])
    with pytest.raises(ValueError, match="pitch_bias"):
        make_controller(p, 1)
