"""Laws of the three-axis controller, with answers known by construction."""
import math

import numpy as np
import pytest

from satsim_testing import scenario_params
from sat_controller.attitude_controller import AttitudeController, DisturbanceEstimator
from sat_controller.factory import make_controller
from sat_controller.lqr_design import linear_model
from sat_controller.magnetic_laws import (ACQUIRE, DETUMBLE, HOLD, acquisition_torque,
                                          attitude_error, clamp_norm, dipole_for_torque,
                                          lqr_dipole_in_orbital_axes, residual_compensation)
from sat_controller.bdot import BdotController, bdot_dipole, saturate_dipole
from sat_dynamics.environment import body_magnetism_torque
from sat_dynamics.attitude import cross, quat_from_rotvec, quat_rotate, quat_rotate_inverse

RNG = np.random.default_rng(7)


def params(**kw):
    ov = [("mode", "auto"), ("saturation", "scale"), ("run.duration_s", 600.0)]
    ov += list(kw.items())
    return scenario_params("default", ov, node="controller")


def test_bdot_dissipates_against_field_change():
    """m . dB <= 0 for every sample: with a field frozen in inertial axes, dB/dt = -w x B, so
    the torque m x B does negative work on w (energy never increases)."""
    B0 = RNG.normal(size=(200, 3)) * 3e-5
    w = RNG.normal(size=(200, 3)) * 0.05
    B1 = B0 - cross(w, B0) * 1.0
    m = bdot_dipole(B1, B0, 1.0, 1e8)
    power = np.sum(cross(m, B1) * w, axis=1)
    assert np.all(power <= 1e-18)
    assert np.all(np.sum(m * (B1 - B0), axis=1) <= 0)


def test_saturation_scale_keeps_direction_and_limit():
    m = RNG.normal(size=(100, 3)) * 40
    s = saturate_dipole(m, 10.0, "scale")
    assert np.all(np.abs(s) <= 10.0 + 1e-12)
    big = np.abs(m).max(1) > 10
    assert np.allclose(np.abs(s[big]).max(1), 10.0)
    cos = np.sum(s * m, 1) / np.linalg.norm(s, axis=1) / np.linalg.norm(m, axis=1)
    assert np.allclose(cos, 1.0, atol=1e-14)
    # clipping does not keep it (the reference's semantics differ on purpose)
    c = saturate_dipole(m, 10.0, "clip")
    assert np.min(np.sum(c * m, 1) / np.linalg.norm(c, axis=1) / np.linalg.norm(m, axis=1)) < 0.999


def test_dipole_for_torque_gives_the_perpendicular_part():
    B = RNG.normal(size=(50, 3)) * 3e-5
    T = RNG.normal(size=(50, 3)) * 1e-5
    torque = cross(dipole_for_torque(B, T), B)
    b = B / np.linalg.norm(B, axis=1, keepdims=True)
    T_perp = T - np.sum(T * b, 1, keepdims=True) * b
    assert np.allclose(torque, T_perp, rtol=0, atol=1e-18)
    assert np.allclose(np.sum(torque * b, 1), 0.0, atol=1e-20)


def test_compensation_cancels_known_body_magnetism_exactly():
    B = RNG.normal(size=(20, 3)) * 3e-5
    m_res = np.array([0.3, -0.2, 0.25])
    K = np.array([[7000.0, 700, -300], [700, 6000, 100], [-300, 100, 5000]])
    comp = residual_compensation(B, m_res, K)
    bm = body_magnetism_torque(np.tile(m_res, (20, 1)), np.tile(K, (20, 1, 1)), B)
    total = bm + cross(comp, B)
    assert np.abs(total).max() <= 1e-12 * np.abs(bm).max()
    assert np.abs(bm).max() > 1e-6


def test_linear_model_pitch_stiffness_is_the_gravity_gradient():
    """Pitch: theta'' = -3 n^2 (Jx - Jz) / Jy theta (textbook); yaw/roll coupling via n."""
    J = np.diag([14.151, 15.2, 12.454])
    n = math.radians(0.0612)
    A = linear_model(J, n)
    assert A[4, 1] == pytest.approx(-3 * n * n * (J[0, 0] - J[2, 2]) / J[1, 1], rel=1e-5)
    assert A[3, 0] == pytest.approx(-4 * n * n * (J[1, 1] - J[2, 2]) / J[0, 0], rel=1e-4)
    assert np.allclose(A[:3, 3:], np.eye(3))


def test_hold_dipole_is_perpendicular_to_the_field():
    c = AttitudeController(params(), 5)
    B = RNG.normal(size=(5, 3)) * 3e-5
    x = RNG.normal(size=(5, 6)) * np.r_[[0.02] * 3, [1e-4] * 3]
    m = c.hold.dipole(B, x, np.zeros(5), 100.0)
    assert np.allclose(np.sum(m * B, 1) / np.linalg.norm(m, axis=1) / np.linalg.norm(B, axis=1),
                       0, atol=1e-12)
    # and it opposes the error (negative-definite work on the Lyapunov function)
    assert np.all(np.linalg.norm(m, axis=1) > 0)


def test_estimator_recovers_a_constant_torque():
    """Synthetic rigid body J w' = T_known + d with a constant d: the estimate converges to d."""
    J = np.diag([14.0, 15.0, 12.0])
    d = np.array([[3e-6, -2e-6, 1e-6]])
    est = DisturbanceEstimator(1, J, 1.0, 100.0)
    w = np.array([[1e-3, 2e-3, -1e-3]])
    for k in range(2000):
        tk = np.array([[1e-6 * math.sin(k / 50), 0.0, 2e-6]])
        est.update(w, tk)
        # explicit Euler with the same model (gyroscopic term included)
        w = w + np.linalg.solve(J, (tk + d - np.cross(w, w @ J.T)).T).T
    assert np.allclose(est.d, d, rtol=1e-3, atol=1e-10)


def test_mode_switching_with_hysteresis():
    p = params(**{"detumble.dwell_s": 3.0, "hold.dwell_s": 2.0, "detumble.exit_rate_deg_s": 0.3,
                  "detumble.enter_rate_deg_s": 1.0, "hold.enter_angle_deg": 4.0,
                  "hold.enter_rate_deg_s": 0.01, "hold.exit_angle_deg": 12.0,
                  "hold.exit_rate_deg_s": 0.08})
    c = AttitudeController(p, 1)
    D = math.radians
    seq = [(D(2.0), D(2.0), 1.0, DETUMBLE),   # fast: stay
           (D(0.2), D(0.2), 1.0, DETUMBLE),   # slow 1 s
           (D(0.2), D(0.2), 1.0, DETUMBLE),   # slow 2 s
           (D(0.5), D(0.5), 1.0, DETUMBLE),   # 0.5 > 0.3: timer reset (no chatter)
           (D(0.2), D(0.2), 1.0, DETUMBLE), (D(0.2), D(0.2), 1.0, DETUMBLE),
           (D(0.2), D(0.2), 1.0, ACQUIRE),    # 3 s below: acquire
           (D(0.2), D(0.005), D(3.0), ACQUIRE), (D(0.2), D(0.005), D(3.0), HOLD),
           (D(0.2), D(0.005), D(8.0), HOLD),  # 8 deg: inside the 4..12 deg hysteresis band
           (D(0.2), D(0.005), D(13.0), ACQUIRE),  # beyond 12 deg: back to acquisition
           (D(0.2), D(1.5), D(13.0), DETUMBLE)]   # rate beyond 1 deg/s: back to detumble
    for rate, wrel, ang, expect in seq:
        c._switch(np.array([rate]), np.array([wrel]), np.array([ang]))
        assert c.mode[0] == expect, (rate, wrel, ang)


def test_factory_keeps_reference_bdot():
    p = scenario_params("reference_bdot", node="controller")
    c = make_controller(p, 2)
    assert isinstance(c, BdotController)
    B = RNG.normal(size=(2, 3)) * 3e-5
    meas = {"magnetometer": B}
    ref = BdotController.from_parameters(p, 2)
    assert np.array_equal(c.step_measurements(meas), ref.step(B))
    B2 = B * 1.01
    assert np.array_equal(c.step_measurements({"magnetometer": B2}), ref.step(B2))


def test_capture_with_damping_only_dissipates_the_relative_energy():
    """kp = 0: the capture law is a pure damper of the rate relative to the orbital frame; the
    torque it produces (the part of -kd J w_rel perpendicular to B, scaled to the limit) does
    negative work on w_rel, so it can only lower the Jacobi integral of the relative motion
    (kinetic energy relative to the rotating orbital frame + gravity-gradient potential)."""
    J = np.diag([14.151, 15.2, 12.454])
    B = RNG.normal(size=(300, 3)) * 3e-5
    w_rel = RNG.normal(size=(300, 3)) * 0.02
    a = RNG.normal(size=(300, 3))
    T = acquisition_torque(a, w_rel, J, 0.0, 3.0 * math.radians(0.0612))
    m = saturate_dipole(dipole_for_torque(B, T), 10.0, "scale")
    power = np.sum(cross(m, B) * w_rel, axis=1)
    assert np.all(power <= 0.0) and np.min(power) < 0


def test_capture_torque_is_the_perpendicular_part_and_opposes_the_error():
    J = np.diag([14.151, 15.2, 12.454])
    n = math.radians(0.0612)
    B = RNG.normal(size=(100, 3)) * 3e-5
    a = RNG.normal(size=(100, 3)) * 0.5
    T = acquisition_torque(a, np.zeros_like(a), J, 0.5 * n * n, 3.0 * n)
    assert np.allclose(T, -0.5 * n * n * a @ J.T, rtol=1e-14, atol=0)
    got = cross(dipole_for_torque(B, T), B)
    assert np.allclose(np.sum(got * B, 1), 0.0, atol=1e-22)
    # the produced torque has a non-negative component along the demanded one (|T_perp|^2)
    assert np.all(np.sum(got * T, 1) >= 0.0)


def test_attitude_error_takes_the_shortest_rotation():
    """q and -q are the same attitude: the error vector is the same (sign-corrected)."""
    q = RNG.normal(size=(50, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    a1, ang1 = attitude_error(q)
    a2, ang2 = attitude_error(-q)
    assert np.array_equal(a1, a2) and np.allclose(ang1, ang2)
    assert np.all(ang1 <= math.pi + 1e-12)


Q1 = np.array([[0.0, 0.0, 0.0, 1.0]])   # body = orbital frame (the pd law does not use q)


def _acquire_inputs(angle_deg, rate_deg_s):
    ax = np.array([[0.6, 0.0, 0.8]])
    a = 2.0 * math.sin(math.radians(angle_deg) / 2) * ax
    w = np.array([[0.0, 0.0, math.radians(rate_deg_s)]])
    return a, np.array([math.radians(angle_deg)]), w


def test_acquisition_capture_and_pull_in_switching_with_hysteresis():
    p = params(**{"acquire.law": "pd", "acquire.pull_in_angle_deg": 20.0, "acquire.pull_in_rate_deg_s": 0.03})
    c = AttitudeController(p, 1)
    c.mode[:] = ACQUIRE
    B = np.array([[2e-5, 1e-5, -3e-5]])
    n = np.array([math.radians(0.0612)])
    seq = [(40.0, 0.0, False),    # far: capture
           (15.0, 0.05, False),   # near but too fast: capture
           (15.0, 0.01, True),    # near and slow: pull-in
           (28.0, 0.05, True),    # 28 deg < 1.5 x 20 deg: stays in pull-in
           (31.0, 0.0, False)]    # beyond 30 deg: back to capture
    for ang, rate, expect in seq:
        a, angle, w = _acquire_inputs(ang, rate)
        m = c._acquire_dipole(B, Q1, a, angle, w, n, np.zeros(1), 0.0)
        assert bool(c.pull_in[0]) == expect, (ang, rate)
        if not expect:   # the capture law, as written
            kp, kd = p["acquire.stiffness_per_orbit_rate2"] * n[0] ** 2, p["acquire.damping_per_orbit_rate"] * n[0]
            a_cap = clamp_norm(a, math.radians(p["acquire.capture_error_limit_deg"]))
            ref = saturate_dipole(dipole_for_torque(B, acquisition_torque(a_cap, w, c.J, kp, kd)),
                                  p["acquire.dipole_limit_Am2"], "scale")
            assert np.allclose(m, ref, rtol=1e-13, atol=0)
    # leaving acquisition resets the stage
    c.mode[:] = HOLD
    c._acquire_dipole(B, Q1, *_acquire_inputs(5.0, 0.0)[:2], np.zeros((1, 3)), n, np.zeros(1), 0.0)
    assert not c.pull_in[0]


def test_pull_in_lqr_sees_the_clamped_error():
    p = params(**{"acquire.law": "pd", "acquire.pull_in_angle_deg": 50.0, "acquire.error_limit_deg": 10.0})
    c = AttitudeController(p, 1)
    c.mode[:] = ACQUIRE
    B = np.array([[2e-5, 1e-5, -3e-5]])
    n = np.array([math.radians(0.0612)])
    a, angle, w = _acquire_inputs(40.0, 0.0)
    m = c._acquire_dipole(B, Q1, a, angle, w, n, np.zeros(1), 100.0)
    assert c.pull_in[0]
    a_c = a * math.radians(10.0) / np.linalg.norm(a)
    ref = c.acquire.dipole(B, np.concatenate([a_c, w], 1), np.zeros(1), 100.0)
    assert np.allclose(m, ref, rtol=1e-14, atol=0)
    a_big = a * 2.0   # a larger error gives the same command: the LQR never sees beyond 10 deg
    m2 = c._acquire_dipole(B, Q1, a_big, angle, w, n, np.zeros(1), 100.0)
    assert np.allclose(m2, ref, rtol=1e-14, atol=0)


def test_capture_clamps_the_error_but_keeps_its_direction():
    v = RNG.normal(size=(40, 3))
    c = clamp_norm(v, 0.5)
    assert np.all(np.linalg.norm(c, axis=1) <= 0.5 + 1e-15)
    big = np.linalg.norm(v, axis=1) > 0.5
    assert np.allclose(np.linalg.norm(c[big], axis=1), 0.5)
    assert np.array_equal(c[~big], v[~big])
    assert np.allclose(np.cross(c, v), 0.0, atol=1e-15)


def test_preview_adjoint_reaches_the_constant_coefficient_solution():
    """Constant field, constant P and a stable A - S P: far from the end of the horizon the
    backward adjoint of the preview problem is the steady solution of 0 = (A - S P)' Gamma + P E
    (by hand: Gamma = -((A - S P)')^-1 P E), and the feed-forward is -R^-1 G' Gamma d."""
    from sat_controller.lqr_design import input_matrix, preview_adjoint_table
    J = np.diag([14.151, 15.2, 12.454])
    Jinv = np.linalg.inv(J)
    A = -0.01 * np.eye(6)
    R = np.eye(3) / 0.15 ** 2
    steps, h = 4000, 4.0
    B_half = np.tile([2e-5, -1e-5, 3e-5], (2 * steps + 1, 1))
    P = np.diag([3.0, 2.0, 1.0, 5e4, 4e4, 3e4])
    Gam = preview_adjoint_table(A, Jinv, R, B_half, np.tile(P, (steps + 1, 1, 1)), h)
    G = input_matrix(B_half[:1], Jinv)[0]
    Acl = A - G @ np.linalg.inv(R) @ G.T @ P
    assert np.max(np.linalg.eigvals(Acl).real) < 0
    E = np.zeros((6, 3))
    E[3:] = Jinv
    ref = -np.linalg.solve(Acl.T, P @ E)
    assert np.allclose(Gam[0], ref, rtol=1e-6, atol=1e-12 * np.abs(ref).max())
    assert np.array_equal(Gam[-1], np.zeros((6, 3)))     # Gamma = 0 at the end of the horizon


def test_hold_preview_feed_forward_is_perpendicular_to_the_field():
    c = AttitudeController(params(**{"hold.feed_forward": "preview"}), 4)
    assert c.hold.preview_table is not None
    B = RNG.normal(size=(4, 3)) * 3e-5
    d = RNG.normal(size=(4, 3)) * 5e-6
    m = c.hold.preview_dipole(B, d, 200.0)
    assert np.allclose(np.sum(m * B, 1), 0.0, atol=1e-12 * np.abs(m).max() * 3e-5)
    assert np.abs(m).max() > 0
    off = AttitudeController(params(**{"hold.feed_forward": "instantaneous"}), 1)
    assert off.hold.preview_table is None


def _random_attitudes(k, max_angle_rad):
    axis = RNG.normal(size=(k, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    return quat_from_rotvec(axis * RNG.uniform(0.0, max_angle_rad, (k, 1)))


def test_rotation_vector_error_has_the_same_components_in_body_and_orbital_axes():
    """What lqr_dipole_in_orbital_axes relies on: a rotation's axis is its own image."""
    q = _random_attitudes(50, math.pi)
    a, _ = attitude_error(q)
    assert np.allclose(quat_rotate(q, a).reshape(-1, 3), a, atol=1e-15)


def test_orbital_axes_lqr_is_the_body_axes_lqr_at_the_orbital_frame_and_covariant():
    c = AttitudeController(params(), 6)
    B_o = RNG.normal(size=(6, 3)) * 3e-5
    w_o = RNG.normal(size=(6, 3)) * 2e-4
    a0 = RNG.normal(size=(6, 3)) * 0.1
    u = np.zeros(6)
    ident = np.tile([0.0, 0.0, 0.0, 1.0], (6, 1))
    m_id = lqr_dipole_in_orbital_axes(c.acquire, ident, B_o, a0, w_o, u, 300.0)
    assert np.allclose(m_id, c.acquire.dipole(B_o, np.concatenate([a0, w_o], 1), u, 300.0), rtol=1e-14, atol=0)
    # any attitude: the same orbital-axes state (error, rate, field seen from the orbital frame)
    # gives the same orbital-axes dipole, hence the same torque in orbital axes; the body-axes
    # gain at that attitude does not (it reads the field turned by the error)
    q = _random_attitudes(6, math.pi)
    a, _ = attitude_error(q)
    B_b = quat_rotate_inverse(q, B_o).reshape(-1, 3)
    w_b = quat_rotate_inverse(q, w_o).reshape(-1, 3)
    m_b = lqr_dipole_in_orbital_axes(c.acquire, q, B_b, a, w_b, u, 300.0)
    m_ref = c.acquire.dipole(B_o, np.concatenate([a, w_o], 1), u, 300.0)
    assert np.allclose(quat_rotate(q, m_b).reshape(-1, 3), m_ref, rtol=1e-12, atol=0)
    torque_o = quat_rotate(q, cross(m_b, B_b)).reshape(-1, 3)
    assert np.allclose(torque_o, cross(m_ref, B_o), rtol=1e-11, atol=1e-20)
    m_body_law = c.acquire.dipole(B_b, np.concatenate([a, w_b], 1), u, 300.0)
    assert not np.allclose(m_body_law, m_b, rtol=1e-3, atol=0)
    # the torque it asks for is perpendicular to the field (m perpendicular to B)
    assert np.allclose(np.sum(m_b * B_b, 1), 0.0, atol=1e-12 * np.abs(m_b).max() * 3e-5)


def test_orbital_axes_acquisition_is_scaled_to_the_limit_with_its_direction():
    p = params(**{"acquire.dipole_limit_Am2": 0.5})
    c = AttitudeController(p, 8)
    c.mode[:] = ACQUIRE
    q = _random_attitudes(8, math.pi)
    a, angle = attitude_error(q)
    B = RNG.normal(size=(8, 3)) * 3e-5
    w = RNG.normal(size=(8, 3)) * 5e-3
    n = np.full(8, math.radians(0.0612))
    m = c._acquire_dipole(B, q, a, angle, w, n, np.zeros(8), 50.0)
    raw = lqr_dipole_in_orbital_axes(c.acquire, q, B, a, w, np.zeros(8), 50.0)
    assert np.all(np.abs(raw).max(1) > 0.5)        # the case tested: beyond the limit
    assert np.allclose(np.abs(m).max(1), 0.5)
    assert np.allclose(np.cross(m, raw), 0.0, atol=1e-12) and np.all(np.sum(m * raw, 1) > 0)


def test_time_varying_design_does_not_depend_on_the_other_runs_offsets():
    """A Monte Carlo run's result must not depend on which runs share its chunk: offsets within
    the same orbit give the same Riccati tables."""
    p = params()
    period = 360.0 / p["orbit.mean_motion_deg_s"]        # 5882 s
    assert 5000.0 < period < 7000.0
    a = AttitudeController(p, 2, time_offset_s=np.array([100.0, 200.0]))
    b = AttitudeController(p, 2, time_offset_s=np.array([100.0, 5000.0]))
    assert a.hold.table.shape == b.hold.table.shape
    assert np.array_equal(a.hold.table, b.hold.table) and np.array_equal(a.acquire.table, b.acquire.table)
    # a second orbit of offsets extends the design by one orbit
    c = AttitudeController(p, 2, time_offset_s=np.array([100.0, 7000.0]))
    assert c.hold.table.shape[0] > a.hold.table.shape[0]


def _synthetic_measurements(t_s, k):
    """A plausible tick near the orbital hold for run k (circular polar orbit, a field rotating
    twice per orbit, small attitude wobble): what the sensors node would publish."""
    n = math.radians(0.0612)
    u = n * t_s + 0.3 * k
    r = 7.043e6 * np.array([math.cos(u), 0.0, math.sin(u)])
    v = 7.043e6 * n * np.array([-math.sin(u), 0.0, math.cos(u)])
    half = 0.5 * math.radians(2.0 + k) * math.sin(3 * n * t_s)
    q = np.array([math.sin(half) * 0.6, 0.0, math.sin(half) * 0.8, math.cos(half)])
    B = 3e-5 * np.array([math.cos(2 * u), 0.3, math.sin(2 * u)])
    w = np.array([1e-5 * math.cos(n * t_s), n, 2e-5])
    return dict(t_s=t_s, magnetometer=B, gyro=w, attitude=q, orbit_position=r, orbit_velocity=v)


def test_a_runs_commands_do_not_depend_on_the_other_runs_of_its_batch():
    """Run x alone and run x beside run y (which is in hold from the start) get bit-identical
    dipoles through detumble, acquisition, hold and the model-preview feed-forward: the preview
    is recomputed on a fixed time grid, not from the first tick any run of the batch is in hold."""
    p = params(**{"run.duration_s": 2400.0, "hold.feed_forward": "model_preview",
                  "hold.model_preview_min_fit_s": 600.0})
    alone = AttitudeController(p, 1)
    pair = AttitudeController(p, 2)
    pair.mode[0] = HOLD
    seen_ready = False
    for t in np.arange(0.0, 1500.0, 1.0):
        mx = _synthetic_measurements(t, 1)
        my = _synthetic_measurements(t, 0)
        m1 = alone.step({k: (np.atleast_1d(v)[None] if k != "t_s" else v) for k, v in mx.items()})
        m2 = pair.step({k: (np.stack([my[k], mx[k]]) if k != "t_s" else t) for k in mx})
        assert np.array_equal(m1[0], m2[1]), t
        seen_ready |= bool(alone.mode[0] == HOLD and alone.fit.fitted_s[0] >= 600.0)
    assert seen_ready and pair.mode[0] == HOLD      # the case covered the preview branch
