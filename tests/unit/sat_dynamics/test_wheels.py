"""Gyrostat (issue 7): total angular momentum R(q) (J omega + A h) conserved without external
torque for every wheel configuration, kinetic energy changed exactly by the motors' work,
limits, and configuration none identical to the rigid body."""
import numpy as np
import pytest

from satsim_testing import scenario_params
from sat_common.parameters import ParameterError
from sat_dynamics.attitude import quat_rotate
from sat_dynamics.plant import build_plant, initial_state
from sat_dynamics.rigid_body import propagate
from sat_dynamics.wheels import WheelSet, spin_axes, wheel_demand
from sat_sim.scenario import resolve_scenario
from satsim_testing import SCENARIOS

CONFIGS = ("pitch_bias", "orthogonal3", "pyramid4")


def free_plant(config, extra=()):
    """Default scenario (rates 4, 4, 2 deg/s, inertia spread drawn), no external torque."""
    p = scenario_params("default", [("wheels.configuration", config),
                                    ("wheels.initial_momentum_Nms", [0.3])] + list(extra))
    plant = build_plant(p, [1, 2], gravity_gradient=False)
    q, w = initial_state(p, plant)
    return plant, q, w, plant.wheels.initial_state(2)


def profile(k, n_w):
    """A varying wheel torque command, different per wheel and per run [N m]."""
    return 0.008 * np.sin(2 * np.pi * k / 700.0 + np.arange(n_w))[None, :] * np.array([[1.0], [-0.7]])


def eci_momentum(plant, q, w, h):
    return quat_rotate(q, plant.wheels.total_momentum_body(plant.inertia, w, h)).reshape(-1, 3)


def fly_one_orbit(plant, q, w, h, torque=True, substeps=1):
    """Ticks of one orbit with the torque profile; returns the motor work per run [J]
    (sum u_i * integral of Omega_i over each tick, Simpson on `substeps` = 2 half ticks)."""
    W = plant.wheels
    S = plant.steps_per_tick
    T = plant.tick_ns / 1e9
    zero = np.zeros((q.shape[0], 3))
    work = np.zeros(q.shape[0])
    for k in range(int(plant.orbital_period_s)):
        u = W.applied_torque(profile(k, W.n) if torque else np.zeros_like(h), h, T)
        a0 = w @ W.axes
        h0 = h.copy()
        propagate(q, w, k * S, S // 2, plant, zero, zero, wheel_torque_Nm=u, h_wheels=h)
        am = w @ W.axes
        propagate(q, w, k * S + S // 2, S - S // 2, plant, zero, zero, wheel_torque_Nm=u, h_wheels=h)
        a1 = w @ W.axes
        # no friction: h is linear over the tick; a . omega by Simpson
        int_omega = (h0 + h) / 2 / W.spin_inertia * T - (a0 + 4 * am + a1) * T / 6
        work += np.sum(u * int_omega, axis=1)
    return work


@pytest.mark.parametrize("config", CONFIGS)
def test_total_momentum_conserved_over_an_orbit_with_wheel_torques(config):
    plant, q, w, h = free_plant(config)
    H0 = eci_momentum(plant, q, w, h)
    E0 = plant.wheels.kinetic_energy(plant.inertia, w, h)
    work = fly_one_orbit(plant, q, w, h)
    H1 = eci_momentum(plant, q, w, h)
    rel = np.linalg.norm(H1 - H0, axis=1) / np.linalg.norm(H0, axis=1)
    assert np.all(rel < 1e-9), rel
    # the wheels did exchange a lot of momentum with the body (the test is not vacuous)
    assert np.max(np.abs(h - 0.3)) > 0.3
    dE = plant.wheels.kinetic_energy(plant.inertia, w, h) - E0
    assert np.all(np.abs(dE) > 1.0)   # the motors did work
    np.testing.assert_allclose(dE, work, rtol=1e-8)


@pytest.mark.parametrize("config", CONFIGS)
def test_energy_and_momentum_conserved_with_zero_wheel_torque(config):
    plant, q, w, h = free_plant(config)
    H0 = eci_momentum(plant, q, w, h)
    E0 = plant.wheels.kinetic_energy(plant.inertia, w, h)
    fly_one_orbit(plant, q, w, h, torque=False)
    rel = np.linalg.norm(eci_momentum(plant, q, w, h) - H0, axis=1) / np.linalg.norm(H0, axis=1)
    assert np.all(rel < 1e-9)
    np.testing.assert_allclose(plant.wheels.kinetic_energy(plant.inertia, w, h), E0, rtol=1e-9)
    np.testing.assert_allclose(h, 0.3, rtol=0, atol=1e-12)   # no torque, no friction: h constant


def test_momentum_conservation_error_is_rk4_truncation():
    """Halving the step divides the momentum drift by about 2^4 (a modelling error would not)."""
    drift = []
    for dt in (0.2, 0.1):
        plant, q, w, h = free_plant("pyramid4", [("time.integration_step_s", dt)])
        H0 = eci_momentum(plant, q, w, h)
        fly_one_orbit(plant, q, w, h)
        drift.append(np.max(np.linalg.norm(eci_momentum(plant, q, w, h) - H0, axis=1)))
    assert 10 < drift[0] / drift[1] < 40, drift


def test_friction_is_internal_momentum_still_conserved_and_wheels_slow_down():
    plant, q, w, h = free_plant("orthogonal3", [("wheels.friction_viscous_Nm_s", 1e-5)])
    H0 = eci_momentum(plant, q, w, h)
    s0 = np.abs(plant.wheels.speed(h, w))
    fly_one_orbit(plant, q, w, h, torque=False)
    rel = np.linalg.norm(eci_momentum(plant, q, w, h) - H0, axis=1) / np.linalg.norm(H0, axis=1)
    assert np.all(rel < 1e-9)
    assert np.all(np.abs(plant.wheels.speed(h, w)) < 0.2 * s0)   # tau = Is / c = 200 s


def test_limits_torque_and_momentum():
    W = WheelSet.from_parameters(scenario_params("default", [("wheels.configuration", "orthogonal3")]))
    h = np.array([[0.0, 0.995, -1.0]])
    u = W.applied_torque(np.array([[0.5, 0.5, -0.5]]), h, 1.0)
    # clipped to the torque limit; the speed limit leaves 0.005 N m s; at the limit: zero
    np.testing.assert_allclose(u, [[0.01, 0.005, 0.0]], rtol=0, atol=1e-15)
    u = W.applied_torque(np.array([[-0.5, -0.5, 0.5]]), h, 1.0)
    np.testing.assert_allclose(u, [[-0.01, -0.01, 0.01]], rtol=0, atol=1e-15)   # inward is free


def test_configurations_geometry():
    assert spin_axes("none").shape == (3, 0)
    np.testing.assert_array_equal(spin_axes("pitch_bias")[:, 0], [0, 1, 0])
    A = spin_axes("pyramid4", 30.0)
    np.testing.assert_allclose(np.linalg.norm(A, axis=0), 1.0)
    np.testing.assert_allclose(np.degrees(np.arcsin(A[2])), 30.0)
    np.testing.assert_allclose(np.degrees(np.arctan2(A[1], A[0])) % 360, [45, 135, 225, 315])
    assert np.linalg.matrix_rank(A) == 3


def test_configuration_none_is_the_rigid_body_bit_for_bit():
    p = scenario_params("default")
    plant = build_plant(p, [3])
    assert plant.wheels.n == 0
    q, w = initial_state(p, plant)
    q2, w2 = q.copy(), w.copy()
    m = np.array([[1.0, -2.0, 3.0]])
    held = np.array([[1e-6, 2e-6, -3e-6]])
    propagate(q, w, 0, 100, plant, m, held)
    propagate(q2, w2, 0, 100, plant, m, held, wheel_torque_Nm=np.zeros((1, 0)),
              h_wheels=np.zeros((1, 0)))
    assert np.array_equal(q, q2) and np.array_equal(w, w2)


def test_gyrostat_with_zero_wheel_momentum_and_torque_matches_the_rigid_body():
    """Zero spin momentum and zero motor torque: the gyrostat equations
    reduce to Euler's (same arithmetic up to rounding)."""
    p = scenario_params("default", [("wheels.configuration", "orthogonal3")])
    plant = build_plant(p, [3])
    q, w = initial_state(p, plant)
    q2, w2 = q.copy(), w.copy()
    m = np.array([[1.0, -2.0, 3.0]])
    held = np.array([[1e-6, 2e-6, -3e-6]])
    propagate(q, w, 0, 600, plant, m, held)       # h_wheels None: rigid body
    h = np.zeros((1, 3))
    propagate(q2, w2, 0, 600, plant, m, held, wheel_torque_Nm=np.zeros((1, 3)), h_wheels=h)
    np.testing.assert_allclose(q2, q, rtol=0, atol=1e-13)
    np.testing.assert_allclose(w2, w, rtol=0, atol=1e-15)


@pytest.mark.parametrize("over, text", [
    ([("wheels.configuration", "pyramid5")], "is not one of"),
    ([("wheels.configuration", "orthogonal3"), ("wheels.initial_momentum_Nms", [0.1, 0.2])], "1 or 3"),
    ([("wheels.configuration", "pitch_bias"), ("wheels.initial_momentum_Nms", [2.0])], "beyond"),
    ([("wheels.max_torque_Nm", 0.0)], "must be > 0"),
])
def test_bad_wheel_parameters_are_one_line_errors(over, text):
    import os
    with pytest.raises(ParameterError, match=text) as e:
        resolve_scenario(os.path.join(SCENARIOS, "default.yaml"), over)
    assert "\n" not in str(e.value)


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def test_wheel_demand_body_at_rest_holds_the_total_momentum():
    """Body still in inertial space: the wheels hold R^T H, and no torque is needed."""
    t = np.linspace(0.0, 10.0, 11)
    r = _rz(np.full(t.size, 0.3))
    h_w, tau = wheel_demand(r, np.zeros((t.size, 3)), np.diag([14.151, 15.2, 12.454]),
                            np.array([0.0, 0.5, 0.2]), t)
    c, s = np.cos(0.3), np.sin(0.3)
    np.testing.assert_allclose(h_w, np.tile([0.5 * s, 0.5 * c, 0.2], (t.size, 1)), atol=1e-15)
    np.testing.assert_allclose(tau, 0.0, atol=1e-15)


def test_wheel_demand_tumbling_body_balances_the_wheels_momentum():
    """R(t) = Rz(a t) Rx(b t): body rate by hand, w = Rx(b t)^T (0, 0, a) + (b, 0, 0); the total
    momentum R (J w + h_w) stays H, and the wheels' momentum changes by -tau (Euler's equation
    with the wheels, differentiated independently of the function's own gradient)."""
    a, b = 0.05, 0.03
    t = np.linspace(0.0, 60.0, 60001)
    j = np.array([[14.151, 0.2, -0.1], [0.2, 15.2, 0.3], [-0.1, 0.3, 12.454]])
    r = _rz(a * t) @ _rx(b * t)
    w = np.stack([np.full(t.size, b), a * np.sin(b * t), a * np.cos(b * t)], -1)
    h = np.array([0.1, -0.4, 0.25])
    h_w, tau = wheel_demand(r, w, j, h, t)
    np.testing.assert_allclose(np.einsum("mij,mj->mi", r, w @ j.T + h_w), np.tile(h, (t.size, 1)),
                               atol=1e-14)
    dh = (h_w[2:] - h_w[:-2]) / (t[2:] - t[:-2])[:, None]
    np.testing.assert_allclose(dh, -tau[1:-1], atol=1e-9)
    assert np.max(np.abs(tau)) > 1e-3                                  # a real demand
