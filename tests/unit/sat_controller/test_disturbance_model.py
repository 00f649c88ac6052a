"""On-board disturbance prediction of the model preview (hold.feed_forward: model_preview):
against the environment's physical models on a known case, the fit, the adjoint's sign and the
feed-forward dipole's direction."""
import math

import numpy as np

from satsim_testing import scenario_params
from sat_controller.attitude_controller import AttitudeController
from sat_controller.disturbance_model import (DisturbanceModelFit, adjoint_along_prediction,
                                              propagate_circular, regressors)
from sat_controller.lqr_design import input_matrix, linear_model
from sat_controller.magnetic_laws import HOLD
from sat_dynamics.attitude import orbital_frame, quat_from_matrix
from sat_dynamics.environment import EnvironmentModel, orbit_state, sun_direction_eci
from sat_dynamics.plant import build_plant

RNG = np.random.default_rng(11)


def physical_params(**kw):
    ov = [("aerodynamic.model", "physical"), ("solar.model", "physical"),
          ("aerodynamic.spread_distribution", "none"), ("solar.spread_distribution", "none")]
    return scenario_params("default", ov + list(kw.items()), node="environment")


def test_circular_propagation_follows_the_orbit():
    p = physical_params()
    plant = build_plant(p, [0])
    r0, v0 = orbit_state(plant, 0.0)
    dt = np.array([0.0, 600.0, 2900.0, 5000.0])
    r, v = propagate_circular(r0, v0, dt)
    for k, tk in enumerate(dt):
        rt, vt = orbit_state(plant, tk)
        assert np.linalg.norm(r[0, k] - rt[0]) < 1e-6 * np.linalg.norm(rt)
        assert np.linalg.norm(v[0, k] - vt[0]) < 1e-6 * np.linalg.norm(vt)


def test_regressors_span_the_physical_torques_along_the_hold():
    """Predicted d(t) = C phi(t) vs the environment's physical aero + solar torques in the
    orbital hold over one orbit (10:30 node, eclipse included): the least-squares C reproduces
    them to a few per cent of their peak (the rest: flow incidence and |v_rel| with the
    rotating atmosphere, which the on-board model leaves out)."""
    p = physical_params()
    plant = build_plant(p, [0])
    env = EnvironmentModel.from_parameters(p, plant, [0])
    ts = np.linspace(0.0, plant.orbital_period_s, 400, endpoint=False)
    d = np.zeros((len(ts), 3))
    phi = np.zeros((len(ts), 5))
    lit = []
    for k, tk in enumerate(ts):
        r, v = orbit_state(plant, tk)
        q = quat_from_matrix(np.transpose(orbital_frame(r, v), (0, 2, 1)))
        e = env.evaluate(tk, r, q)
        d[k] = (e["aerodynamic"] + e["solar_pressure"])[0]
        phi[k] = regressors(r, v, sun_direction_eci(p["epoch_utc"], tk)[None])[0]
        lit.append(phi[k, 2:].any())
    assert 0 < sum(lit) < len(ts)                       # the case has an eclipse
    C, *_ = np.linalg.lstsq(phi, d, rcond=None)
    err = np.abs(phi @ C - d).max(0)
    peak = np.abs(d).max(0)
    assert np.all(err < 0.05 * peak), (err, peak)
    # a constant-only prediction (the `preview` mode's) is much worse where the Sun matters
    err0 = np.abs(d - d.mean(0)).max(0)
    assert np.max(err0 / peak) > 5 * np.max(err / peak)


def test_fit_recovers_the_coefficients_through_the_low_pass():
    """d = C phi(t) passed through the estimator's low-pass: the fit on the equally filtered
    regressors recovers C."""
    n, T, tau = 2, 1.0, 600.0
    alpha = T / tau
    C = RNG.normal(size=(n, 3, 5)) * 1e-6
    fit = DisturbanceModelFit(n, T, alpha, 12000.0)
    d_hat = C[:, :, 0] + C[:, :, 1] + C[:, :, 4]          # consistent start: C phi(0)
    for k in range(12000):
        t = k * T
        phi = np.stack([np.ones(n), np.full(n, math.cos(1e-3 * t)), np.full(n, math.sin(1e-3 * t)),
                        np.full(n, float(math.sin(1e-3 * t) > 0)), np.full(n, math.cos(2.1e-3 * t))], -1)
        d_hat = d_hat + alpha * (np.einsum("nij,nj->ni", C, phi) - d_hat)
        fit.update(phi, d_hat, np.ones(n, dtype=bool))
    assert np.allclose(fit.coefficients(), C, rtol=0, atol=2e-3 * np.abs(C).max())
    assert np.all(fit.fitted_s > 5000.0)


def test_adjoint_sign_and_scalar_case():
    """Scalar analogue with M = -(a - s p) = constant, N = -p e: the backward solution of
    dg/dt = M g + N d with g(end) = 0 is g = (N d / M)(exp(M (t - t_end)) - 1) -> -N d / M far
    from the end; for a stable closed loop (M > 0) and a positive torque g has the sign of p e d,
    i.e. the feed-forward -R^-1 G' g opposes d."""
    M_tab = np.full((4001, 1, 1), 2e-3)
    N_tab = np.full((4001, 1, 1), -0.5)
    d = np.full((1, 2001, 1), 3.0)
    g = adjoint_along_prediction(M_tab, N_tab, np.array([0]), d, 2.0)
    t_end = 2000 * 1.0                                    # table step h = h2 / 2
    t = np.arange(1001) * 2.0
    ref = (-0.5 * 3.0 / 2e-3) * (np.exp(2e-3 * (t - t_end)) - 1.0)
    assert np.allclose(g[0, :, 0], ref, rtol=1e-6)
    assert g[0, 0, 0] > 0 and g[0, -1, 0] == 0.0


def test_model_preview_opposes_a_known_torque_and_is_perpendicular_to_the_field():
    """Controller with the fit forced to a constant body torque d0: the adjoint's dipole is
    perpendicular to B, and its torque m x B, averaged over an orbit, opposes d0 (the preview
    counters the disturbance, also its part along B, while the field sweeps)."""
    p = scenario_params("default", [("mode", "auto"), ("saturation", "scale"),
                                    ("run.duration_s", 6000.0), ("hold.feed_forward", "model_preview"),
                                    ("hold.model_preview_min_fit_s", 0.0)], node="controller")
    c = AttitudeController(p, 1)
    assert c.hold.adjoint_M is not None
    d0 = np.array([3e-6, -2e-6, 4e-6])
    c.fit.info = np.eye(5)[None] * 1.0
    c.fit.rhs = np.zeros((1, 5, 3))
    c.fit.rhs[0, 0] = d0                                  # C = [d0, 0, 0, 0, 0]
    c.fit.fitted_s[:] = 1e9
    plant = build_plant(scenario_params("default", node="environment"), [0])
    from sat_controller.onboard import predicted_field_orbital
    ts = np.arange(0.0, plant.orbital_period_s, 20.0)
    B_orb = predicted_field_orbital(p, ts)
    torque = np.zeros(3)
    for k, tk in enumerate(ts):
        r, v = orbit_state(plant, tk)
        meas = {"orbit_position": r, "orbit_velocity": v}
        m = c._model_preview_dipole(B_orb[k:k + 1], np.zeros((1, 3)), tk, meas)
        assert abs(np.dot(m[0], B_orb[k])) <= 1e-9 * np.linalg.norm(m[0]) * np.linalg.norm(B_orb[k])
        torque += np.cross(m[0], B_orb[k])
    torque /= len(ts)
    assert np.dot(torque, d0) < -0.3 * np.dot(d0, d0)


def test_model_preview_needs_the_timevarying_design():
    import pytest
    p = scenario_params("default", [("mode", "auto"), ("run.duration_s", 600.0),
                                    ("hold.feed_forward", "model_preview"), ("lqr.kind", "averaged")],
                        node="controller")
    with pytest.raises(ValueError, match="model_preview"):
        AttitudeController(p, 1)
