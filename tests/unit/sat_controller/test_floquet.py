"""Floquet machinery (sat_controller.floquet) on systems whose answer is known by construction,
and the structure of the hold's closed-loop tables."""
import math

import numpy as np
import pytest
from scipy.linalg import expm

from sat_controller.floquet import (hold_closed_loop, monodromy, multipliers, periodic_response,
                                    preview_feedforward, rk4_points, steady_error,
                                    steady_error_preview)


def test_constant_coefficients_monodromy_is_exp_AT():
    rng = np.random.default_rng(3)
    A = rng.standard_normal((4, 4)) * 0.3 - 0.5 * np.eye(4)
    T, M = 7.0, 700
    Ah = np.tile(A, (2 * M + 1, 1, 1))
    Phi = monodromy(Ah, T)
    assert np.allclose(Phi, expm(A * T), atol=1e-9)
    mu = multipliers(Phi)
    ref = np.exp(np.linalg.eigvals(A) * T)
    assert np.allclose(np.sort_complex(mu), np.sort_complex(ref), atol=1e-9)
    # constant forcing: the periodic (= steady) solution is the equilibrium -A^-1 b
    b = np.array([1.0, -2.0, 0.5, 3.0])
    t, X = periodic_response(Ah, np.tile(b, (2 * M + 1, 1)), T)
    assert np.allclose(X, -np.linalg.solve(A, b)[None], atol=1e-9)


def test_scalar_periodic_closed_form():
    # x' = a(t) x + b(t), a = -alpha + beta w cos(w t), b = exp(beta sin(w t)):
    # multiplier exp(-alpha T); periodic solution x = exp(beta sin(w t)) / alpha
    alpha, beta, T, M = 0.3, 0.8, 10.0, 2000
    w = 2 * math.pi / T
    th = rk4_points(T, M)
    Ah = (-alpha + beta * w * np.cos(w * th))[:, None, None]
    bh = np.exp(beta * np.sin(w * th))[:, None]
    Phi = monodromy(Ah, T)
    assert Phi[0, 0] == pytest.approx(math.exp(-alpha * T), rel=1e-8)
    t, X = periodic_response(Ah, bh, T)
    assert np.allclose(X[:, 0], np.exp(beta * np.sin(w * t)) / alpha, rtol=1e-7)
    # constant a, harmonic forcing: x = (alpha cos wt + w sin wt) / (alpha^2 + w^2)
    Ah = np.full((2 * M + 1, 1, 1), -alpha)
    t, X = periodic_response(Ah, np.cos(w * th)[:, None], T)
    assert np.allclose(X[:, 0], (alpha * np.cos(w * t) + w * np.sin(w * t)) / (alpha ** 2 + w ** 2), atol=1e-9)


def test_periodic_response_is_periodic_and_unstable_multiplier_detected():
    # a(t) = +0.1 (unstable): the periodic solution still exists (mu != 1) and |mu| > 1 is reported
    T, M = 5.0, 500
    th = rk4_points(T, M)
    Ah = np.full((2 * M + 1, 1, 1), 0.1)
    mu = multipliers(monodromy(Ah, T))
    assert abs(mu[0]) == pytest.approx(math.exp(0.5), rel=1e-9)
    t, X = periodic_response(Ah, np.sin(2 * math.pi * th / T)[:, None], T)
    assert X[0, 0] == pytest.approx(X[-1, 0], abs=1e-10)


def _field(T, M):
    tq = np.arange(4 * M + 1) * T / (4 * M)
    u = 2 * math.pi * tq / T
    return 2e-5 * np.stack([np.cos(u), np.full_like(u, 0.2), -2 * np.sin(u)], -1)


def test_hold_tables_structure():
    J = np.diag([14.151, 15.2, 12.454])
    n = math.radians(0.0612)
    T = 2 * math.pi / n
    M = 240
    Bq = _field(T, M)
    Q = np.diag([1 / math.radians(3) ** 2] * 3 + [1 / math.radians(0.02) ** 2] * 3)
    R = np.eye(3) / 25.0
    A0, D0, _ = hold_closed_loop(J, n, Bq, T, Q, R, "none", orbits=4)
    Ap, Dp, _ = hold_closed_loop(J, n, Bq, T, Q, R, "perfect", orbits=4)
    Ae, De, _ = hold_closed_loop(J, n, Bq, T, Q, R, "estimator", tau_s=600.0, orbits=4)
    assert A0.shape == (2 * M + 1, 6, 6) and Ae.shape == (2 * M + 1, 9, 9)
    assert np.array_equal(A0, Ap) and np.allclose(Ae[:, :6, :6], A0)
    E = np.zeros((6, 3))
    E[3:] = np.linalg.inv(J)
    assert np.allclose(D0, E[None])
    Bh = Bq[::2]
    # perfect feed-forward: a torque perpendicular to B is cancelled, one along B passes whole
    k = 37
    b = Bh[k] / np.linalg.norm(Bh[k])
    perp = np.cross(b, [0.3, -1.0, 0.2])
    assert np.allclose(Dp[k] @ perp, 0.0, atol=1e-15)
    assert np.allclose(Dp[k] @ b, E @ b)
    # estimator: d_hat' = (d - d_hat) / tau, fed forward through Pi(B) = I - b b'
    assert np.allclose(Ae[k, 6:, 6:], -np.eye(3) / 600.0) and np.allclose(De[k, 6:], np.eye(3) / 600.0)
    assert np.allclose(Ae[k, :6, 6:] @ b, 0.0, atol=1e-15)
    assert np.allclose(Ae[k, :6, 6:] @ perp, -E @ perp)
    # the LQR closes a stable loop on this periodic field; a constant disturbance perpendicular
    # to B at all times does not exist, but with the estimator the constant-d steady state equals
    # the perfect feed-forward one (d_hat -> d)
    s_p = steady_error(Ap, Dp, np.tile([7e-6, 7e-6, 5e-7], (2 * M + 1, 1)), T)
    s_e = steady_error(Ae, De, np.tile([7e-6, 7e-6, 5e-7], (2 * M + 1, 1)), T)
    assert s_p["multipliers_abs_max"] < 1 and s_e["multipliers_abs_max"] < 1
    assert np.allclose(s_e["angle_max_deg"], s_p["angle_max_deg"], rtol=1e-6)
    # preview of the estimate: the same estimator block, its feed-forward enters through G (so it
    # is a torque perpendicular to B) and, for a constant d (d_hat -> d), it is the exact-preview
    # steady state (the `preview` of floquet_bound.py)
    Av, Dv, info = hold_closed_loop(J, n, Bq, T, Q, R, "preview_estimator", tau_s=600.0, orbits=4)
    assert np.allclose(Av[:, 6:, 6:], Ae[:, 6:, 6:]) and np.allclose(Dv, De)
    Jb = np.einsum("ij,kj->ki", J, Bh)
    assert np.allclose(np.einsum("ki,kij->kj", Jb, Av[:, 3:6, 6:]), 0.0, atol=1e-12 * np.abs(Av[:, 3:6, 6:]).max() * 3e-5 * 15)
    d = np.tile([7e-6, 7e-6, 5e-7], (2 * M + 1, 1))
    s_v = steady_error(Av, Dv, d, T)
    s_x = steady_error_preview(A0, info, d, T)
    assert s_v["multipliers_abs_max"] < 1
    assert np.allclose(s_v["angle_max_deg"], s_x["angle_max_deg"], rtol=1e-5)


def test_preview_feedforward_constant_scalar_closed_form():
    """x' = a x + b u + d, LQR u = -(b P / r) x with the scalar ARE 2 a P - b^2 P^2 / r + q = 0;
    the preview solution for a constant d: 0 = a_cl g + P d -> g = -P d / a_cl, u_ff = -b g / r,
    and the steady state x = -(b u_ff + d) / a_cl (by hand)."""
    a, b, q, r, d, T, M = 0.2, 1.5, 4.0, 0.5, 0.7, 10.0, 500
    P = (a + math.sqrt(a * a + b * b * q / r)) * r / (b * b)
    assert 2 * a * P - b * b * P * P / r + q == pytest.approx(0.0, abs=1e-12)
    acl = a - b * b * P / r
    L = 2 * M + 1
    Acl = np.full((L, 1, 1), acl)
    u, g = preview_feedforward(Acl, np.full((L, 1, 1), P), np.full((L, 1, 1), b), np.array([[1 / r]]),
                               np.array([[1.0]]), np.full((L, 1), d), T)
    g_ref = -P * d / acl
    assert np.allclose(g, g_ref, rtol=1e-9)
    assert np.allclose(u, -b * g_ref / r, rtol=1e-9)
    _, X = periodic_response(Acl, (d + b * u[:, 0])[:, None], T)
    assert np.allclose(X, -(b * (-b * g_ref / r) + d) / acl, rtol=1e-9)
    # the preview reduces the cost-weighted steady error against no feed-forward (-d / a_cl)
    assert abs(X[0, 0]) < abs(d / acl)


def test_preview_of_a_prediction_scales_the_feedforward_linearly():
    """steady_error_preview with d_ff = d is the exact preview; with d_ff = 0 the loop without
    feed-forward (x = -d / a_cl, by hand); with d_ff = c d the steady state is linear in c (the
    model_preview variants of floquet_bound.py)."""
    a, b, q, r, d, T, M = 0.2, 1.5, 4.0, 0.5, 0.7, 10.0, 500
    P = (a + math.sqrt(a * a + b * b * q / r)) * r / (b * b)
    acl = a - b * b * P / r
    L = 2 * M + 1
    Acl = np.full((L, 1, 1), acl)
    info = {"P": np.full((L, 1, 1), P), "G": np.full((L, 1, 1), b), "Rinv": np.array([[1 / r]]),
            "E": np.array([[1.0]])}
    dd = np.full((L, 1), d)
    exact = steady_error_preview(Acl, info, dd, T)
    same = steady_error_preview(Acl, info, dd, T, d_ff_half=dd)
    none = steady_error_preview(Acl, info, dd, T, d_ff_half=np.zeros_like(dd))
    half = steady_error_preview(Acl, info, dd, T, d_ff_half=0.5 * dd)
    assert same["angle_max_deg"] == exact["angle_max_deg"]
    assert none["angle_max_deg"][0] == pytest.approx(math.degrees(abs(d / acl)), rel=1e-9)
    x_e, x_0 = exact["angle_mean_deg"][0], none["angle_mean_deg"][0]      # signed
    assert half["angle_mean_deg"][0] == pytest.approx(0.5 * (x_e + x_0), rel=1e-9)
