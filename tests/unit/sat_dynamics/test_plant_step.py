"""Plant.step: the one tick both drivers integrate (issue 13, item 3). The actuator limits it
applies are checked against hand values (the magnetorquer per-axis clip, the wheels' torque and
momentum limits), and the state it leaves is the propagator's for the hand-limited actuation."""
import numpy as np

from satsim_testing import scenario_params
from sat_common.records import Command
from sat_dynamics.plant import build_plant, initial_state
from sat_dynamics.rigid_body import propagate


def _plant(**overrides):
    p = scenario_params("default", [("run.duration_s", 60.0)])
    p.update(overrides)
    plant = build_plant(p, [1, 2], gravity_gradient=True)
    q, w = initial_state(p, plant)
    return plant, q, w


def test_step_clips_the_dipole_per_axis_and_integrates_the_clipped_dipole():
    plant, q, w = _plant(**{"plant.magnetorquer_max_dipole_Am2": [10.0, 5.0, 2.0]})
    h = plant.wheels.initial_state(2)
    cmd = Command(dipole=np.array([[30.0, -1.0, -7.0], [0.5, 0.25, 1.0]]))
    held = np.array([[1e-6, 0.0, -2e-6], [0.0, 3e-6, 0.0]])
    q_ref, w_ref, q0 = q.copy(), w.copy(), q.copy()
    S = plant.steps_per_tick
    propagate(q_ref, w_ref, 3 * S, S, plant, np.array([[10.0, -1.0, -2.0], [0.5, 0.25, 1.0]]), held)
    res = plant.step(3, q, w, h, cmd, held)
    assert res.actuation.dipole.tolist() == [[10.0, -1.0, -2.0], [0.5, 0.25, 1.0]]
    assert res.actuation.dipole_saturated.tolist() == [[True, False, True], [False, False, False]]
    assert res.actuation.wheel_torque.shape == (2, 0) and res.nonfinite.size == 0
    assert np.array_equal(q, q_ref) and np.array_equal(w, w_ref)
    assert not np.array_equal(q, q0)


def test_step_limits_the_wheel_torques_and_advances_the_wheel_momenta():
    plant, q, w = _plant(**{"wheels.configuration": "orthogonal3", "wheels.max_torque_Nm": 0.01,
                            "wheels.max_momentum_Nms": 1.0})
    h = np.array([[0.0, 1.0, -0.9995], [0.2, 0.0, 0.0]])     # wheel y at its limit, z near it
    T = plant.tick_ns / 1e9
    cmd = Command(dipole=np.zeros((2, 3)), wheel_torque=np.array([[0.5, 0.005, -0.004],
                                                                  [-0.02, -0.001, 0.0]]))
    # hand limits: |u| <= 0.01; then (-1 - h)/T <= u <= (1 - h)/T (zero at the limit, outward)
    expected = np.array([[0.01, 0.0, -0.0005 / T], [-0.01, -0.001, 0.0]])
    h_ref, q_ref, w_ref = h.copy(), q.copy(), w.copy()
    res = plant.step(0, q, w, h, cmd, np.zeros((2, 3)))
    assert np.allclose(res.actuation.wheel_torque, expected, rtol=1e-12, atol=0)
    S = plant.steps_per_tick
    propagate(q_ref, w_ref, 0, S, plant, np.zeros((2, 3)), np.zeros((2, 3)),
              wheel_torque_Nm=expected, h_wheels=h_ref)
    assert np.allclose(h, h_ref, rtol=1e-12, atol=1e-15) and np.allclose(w, w_ref, rtol=1e-12, atol=1e-18)
    assert abs(h[0, 1]) <= 1.0 and h[0, 0] > 0.0          # the saturated wheel stays at its limit


def test_step_reports_the_runs_whose_state_became_non_finite():
    plant, q, w = _plant()
    w[1, 0] = np.nan
    res = plant.step(0, q, w, plant.wheels.initial_state(2), Command(dipole=np.zeros((2, 3))),
                     np.zeros((2, 3)))
    assert res.nonfinite.tolist() == [1]
    assert np.isfinite(q[0]).all() and np.isfinite(w[0]).all()
