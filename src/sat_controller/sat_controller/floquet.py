"""Periodic (Floquet) analysis of the linearised closed-loop hold (issue 4): stability from the
monodromy matrix and the linear bound on the steady attitude and rate error from the periodic
steady-state response to the disturbance torque. No rclpy.

Generic machinery (tables sampled at the half steps of a fixed-step RK4 over one period T):
  monodromy(A_half, T)              Phi(T) of x' = A(t) x, Phi(0) = I
  periodic_response(A_half, b_half, T)  the T-periodic solution of x' = A(t) x + b(t):
                                    x(0) = (I - Phi(T))^-1 x_p(T), x_p from x_p(0) = 0
A_half: (2M+1, n, n) at t = j T / (2M), j = 0..2M; b_half: (2M+1, n). RK4 step T/M.

The hold (sat_controller.attitude_controller, designed by sat_controller.lqr_design): state
x = (a, w_rel), a the small rotation body -> orbital frame (= roll, pitch, yaw for small angles),
w_rel the rate relative to the orbital frame (body axes); x' = A x + G(B) m + E d with A from `linear_model` (gravity gradient, gyroscopic),
G(B) = [0; J^-1 (-[B x])], E = [0; J^-1], d the disturbance torque. The LQR gain
m = -R^-1 G(B)' P(t) x with P(t) the periodic solution of the Riccati equation along the
periodic field (what the controller's time-varying design converges to when the field it
predicts is orbit-periodic). Disturbance feed-forward variants:
  none       m = m_LQR                            x' = A_cl x + E d
  perfect    m = m_LQR + B x (-d) / |B|^2         x' = A_cl x + E (b b') d   (only the part of
             d along B is left: the magnetorquers cannot produce it)
  estimator  d_hat' = (d - d_hat) / tau (the low-passed torque residual of
             DisturbanceEstimator) fed forward, m = m_LQR + B x (-d_hat) / |B|^2
             (hold.feed_forward = instantaneous):
             z = (x, d_hat), z' = [[A_cl, -E Pi(B)], [0, -I/tau]] z + [E; I/tau] d,
             Pi(B) = I - b b'.
  preview_estimator  the same estimate fed forward by the LQR preview solution for a torque
             held constant (hold.feed_forward = preview, the default): m = m_LQR - R^-1 G' Gamma
             d_hat, Gamma the periodic solution of -Gamma' = A_cl' Gamma + P E.
  (floquet_bound.py adds `preview`: the exact d(t) known over the orbit, preview_feedforward,
  and `model_preview`: the preview of the on-board model's prediction, the least-squares
  projection of d(t) onto the regressors of sat_controller.disturbance_model, optionally with
  a coefficient error: hold.feed_forward = model_preview with a converged fit.)
"""
import math

import numpy as np

from .lqr_design import input_matrix, linear_model, lqr_weights, riccati_backward_step

VARIANTS = ("none", "estimator", "perfect", "preview_estimator")


# --------------------------------------------------------------------------- generic machinery
def _rk4_steps(A_half, T, x0, b_half=None, keep=False):
    M = (len(A_half) - 1) // 2
    H = T / M
    x = np.array(x0, dtype=float)
    out = [x.copy()] if keep else None

    def f(j, x):
        y = A_half[j] @ x
        return y if b_half is None else (y + (b_half[j] if x.ndim == 1 else b_half[j][:, None]))

    for k in range(M):
        j = 2 * k
        k1 = f(j, x)
        k2 = f(j + 1, x + 0.5 * H * k1)
        k3 = f(j + 1, x + 0.5 * H * k2)
        k4 = f(j + 2, x + H * k3)
        x = x + H / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if keep:
            out.append(x.copy())
    return np.array(out) if keep else x


def monodromy(A_half, T):
    """Phi(T) of x' = A(t) x over one period by RK4 (A sampled at the half steps).

    Parameters
    ----------
    A_half : ndarray, shape (2M+1, k, k)
        A(t) at the RK4 half steps t = j T / (2M).
    T : float
        Period [s].

    Returns
    -------
    ndarray, shape (k, k)
        The monodromy matrix.
    """
    n = A_half.shape[-1]
    return _rk4_steps(A_half, T, np.eye(n))


def multipliers(Phi):
    """Floquet multipliers (eigenvalues of the monodromy matrix), sorted by decreasing modulus.

    Parameters
    ----------
    Phi : ndarray, shape (k, k)
        Monodromy matrix.

    Returns
    -------
    ndarray of complex, shape (k,)
        The multipliers (stable when all |mu| < 1).
    """
    mu = np.linalg.eigvals(Phi)
    return mu[np.argsort(-np.abs(mu))]


def periodic_response(A_half, b_half, T):
    """(t (M+1,), X (M+1, n)): the T-periodic solution of x' = A(t) x + b(t) at the RK4 points.
    Requires no multiplier equal to 1 (for a stable system all |mu| < 1).

    Parameters
    ----------
    A_half : ndarray, shape (2M+1, k, k)
        A(t) at the RK4 half steps t = j T / (2M).
    b_half : ndarray, shape (2M+1, k)
        b(t) at the half steps.
    T : float
        Period [s].

    Returns
    -------
    t : ndarray, shape (M+1,)
        RK4 points [s].
    X : ndarray, shape (M+1, k)
        The periodic solution at them.
    """
    n = A_half.shape[-1]
    M = (len(A_half) - 1) // 2
    Phi = monodromy(A_half, T)
    xp = _rk4_steps(A_half, T, np.zeros(n), b_half)
    x0 = np.linalg.solve(np.eye(n) - Phi, xp)
    X = _rk4_steps(A_half, T, x0, b_half, keep=True)
    return np.linspace(0.0, T, M + 1), X


# --------------------------------------------------------------------------- the hold
def periodic_riccati_half(A, Jinv, Q, R, B_quarter, T, orbits=10):
    """P(t) of the hold's LQR at the half steps t = j T / (2M), j = 0..2M (M = RK4 steps of the
    closed loop): backward RK4 of -P' = A'P + PA - P G R^-1 G' P + Q with step T / (2M) from
    P = 0, `orbits` periods, the last period kept. B_quarter: the field (4M+1, 3) at t = j T/(4M).
    Returns (P_half (2M+1, 6, 6), change of P(0) over the last period (relative)).

    Parameters
    ----------
    A : ndarray, shape (6, 6)
        Linear model (lqr_design.linear_model).
    Jinv : ndarray, shape (3, 3)
        Inverse inertia [1/(kg m^2)].
    Q : ndarray, shape (6, 6)
        State weight.
    R : ndarray, shape (3, 3)
        Dipole weight.
    B_quarter : ndarray, shape (4M+1, 3)
        The field at t = j T / (4M), orbital axes [T].
    T : float
        Period [s].
    orbits : int, optional
        Periods integrated backwards.

    Returns
    -------
    P_half : ndarray, shape (2M+1, 6, 6)
        P at the half steps.
    change : float
        Relative change of P(0) over the last period (convergence).
    """
    Rinv = np.linalg.inv(R)
    G = input_matrix(B_quarter, Jinv)
    S = G @ Rinv @ np.transpose(G, (0, 2, 1))
    N2 = (len(B_quarter) - 1) // 2      # Riccati steps per period (= 2M)
    h = T / N2
    P = np.zeros((6, 6))
    out = np.zeros((N2 + 1, 6, 6))
    prev0 = None

    for orbit in range(orbits):
        out[N2] = P
        for k in range(N2, 0, -1):
            P = riccati_backward_step(P, A, Q, S[2 * k], S[2 * k - 1], S[2 * k - 2], h)
            out[k - 1] = P
        if orbit == orbits - 2:
            prev0 = P.copy()
    change = float(np.linalg.norm(P - prev0) / np.linalg.norm(P)) if prev0 is not None else float("nan")
    return out, change


def hold_closed_loop(J, n, B_quarter, T, Q, R, variant="estimator", tau_s=600.0, orbits=10):
    """Tables of the linear closed-loop hold over one period: (A_half (2M+1, k, k), D_half
    (2M+1, k, 3) the disturbance input, info). k = 6 (none, perfect) or 9 (estimator,
    preview_estimator).

    Parameters
    ----------
    J : array_like, shape (3, 3)
        Inertia [kg m^2].
    n : float
        Orbit rate [rad/s].
    B_quarter : ndarray, shape (4M+1, 3)
        The field at quarter steps, orbital axes [T].
    T : float
        Period [s].
    Q : ndarray, shape (6, 6)
        State weight.
    R : ndarray, shape (3, 3)
        Dipole weight.
    variant : {"none", "perfect", "estimator", "preview_estimator"}, optional
        Disturbance handling of the hold (VARIANTS).
    tau_s : float, optional
        Estimator time constant [s].
    orbits : int, optional
        Riccati periods (`periodic_riccati_half`).

    Returns
    -------
    A_half : ndarray, shape (2M+1, k, k)
        Closed-loop matrix at the half steps.
    D_half : ndarray, shape (2M+1, k, 3)
        Disturbance input.
    info : dict
        riccati_change, K, P, G, Rinv, E of the design.
    """
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}")
    J = np.asarray(J, dtype=float)
    Jinv = np.linalg.inv(J)
    A = linear_model(J, n)
    P_half, change = periodic_riccati_half(A, Jinv, Q, R, B_quarter, T, orbits)
    Bh = B_quarter[::2]                                   # field at the half steps
    G = input_matrix(Bh, Jinv)
    K = np.linalg.inv(R) @ np.transpose(G, (0, 2, 1)) @ P_half      # m = -K x
    Acl = A[None] - G @ K
    E = np.zeros((6, 3))
    E[3:] = Jinv
    b = Bh / np.linalg.norm(Bh, axis=-1, keepdims=True)
    bb = np.einsum("ki,kj->kij", b, b)
    L = len(Bh)
    info = {"riccati_change": change, "K": K, "P": P_half, "G": G, "Rinv": np.linalg.inv(R), "E": E}
    if variant == "none":
        return Acl, np.broadcast_to(E, (L, 6, 3)).copy(), info
    if variant == "perfect":
        return Acl, E[None] @ bb, info
    Z = np.zeros((L, 9, 9))
    Z[:, :6, :6] = Acl
    if variant == "preview_estimator":
        # the controller's hold.feed_forward = preview: m_ff = -R^-1 G' Gamma(t) d_hat, Gamma the
        # periodic adjoint for a disturbance held constant (columns: unit torques)
        Gam = np.stack([preview_feedforward(Acl, P_half, G, info["Rinv"], E, np.tile(e, (L, 1)), T)[1]
                        for e in np.eye(3)], axis=-1)
        Z[:, :6, 6:] = G @ (-info["Rinv"][None] @ np.transpose(G, (0, 2, 1)) @ Gam)
    else:
        Z[:, :6, 6:] = -E[None] @ (np.eye(3)[None] - bb)
    Z[:, 6:, 6:] = -np.eye(3) / tau_s
    D = np.zeros((L, 9, 3))
    D[:, :6] = E
    D[:, 6:] = np.eye(3) / tau_s
    return Z, D, info


def steady_error(A_half, D_half, d_half, T):
    """Periodic steady state of the closed loop under the disturbance d(t) (2M+1, 3) [N m]:
    dict with max |roll, pitch, yaw| [deg], max |w_rel| per axis [deg/s], the time series and
    the multipliers.

    Parameters
    ----------
    A_half : ndarray, shape (2M+1, k, k)
        A(t) at the RK4 half steps t = j T / (2M).
    D_half : ndarray, shape (2M+1, k, 3)
        Disturbance input.
    d_half : ndarray, shape (2M+1, 3)
        Disturbance torque [N m] at the half steps.
    T : float
        Period [s].

    Returns
    -------
    dict
        angle_max_deg, rate_max_deg_s, angle_mean_deg, multipliers_abs_max, multipliers, t,
        angles_deg, rates_deg_s.
    """
    b = np.einsum("kij,kj->ki", D_half, d_half)
    t, X = periodic_response(A_half, b, T)
    mu = multipliers(monodromy(A_half, T))
    ang = np.degrees(X[:, :3])
    rate = np.degrees(X[:, 3:6])
    return {"angle_max_deg": np.abs(ang).max(0).tolist(), "rate_max_deg_s": np.abs(rate).max(0).tolist(),
            "angle_mean_deg": ang.mean(0).tolist(), "multipliers_abs_max": float(np.abs(mu).max()),
            "multipliers": mu, "t": t, "angles_deg": ang, "rates_deg_s": rate}


def preview_feedforward(Acl_half, P_half, G_half, Rinv, E, d_half, T):
    """Optimal feed-forward of a known T-periodic disturbance d(t) for the LQR (the tracking /
    disturbance-preview solution): u_ff = -R^-1 G(t)' g(t), g the T-periodic solution of the
    adjoint -g' = (A - G K)' g + P E d, integrated backwards (stable, since A - G K is stable
    forwards). Unlike the instantaneous cancellation B x (-d) / |B|^2, it can counter the part of
    d along B earlier or later, while the field sweeps. Returns (u_ff (2M+1, 3) at the half
    steps, g (2M+1, 6)); the half-step values of g are the mean of the neighbouring RK4 points.

    Parameters
    ----------
    Acl_half : ndarray, shape (2M+1, 6, 6)
        A - G K at the half steps.
    P_half : ndarray, shape (2M+1, 6, 6)
        Riccati solution.
    G_half : ndarray, shape (2M+1, 6, 3)
        Input matrix.
    Rinv : ndarray, shape (3, 3)
        R^-1.
    E : ndarray, shape (6, 3)
        Disturbance input matrix.
    d_half : ndarray, shape (2M+1, 3)
        Disturbance [N m].
    T : float
        Period [s].

    Returns
    -------
    u_ff : ndarray, shape (2M+1, 3)
        Feed-forward dipole [A m^2].
    g : ndarray, shape (2M+1, 6)
        The adjoint.
    """
    n = Acl_half.shape[-1]
    Ar = np.ascontiguousarray(np.transpose(Acl_half[::-1], (0, 2, 1)))
    br = np.einsum("kij,jl,kl->ki", P_half[::-1], E, d_half[::-1])
    _, Gs = periodic_response(Ar, br, T)          # g at s = k T / M, s = T - t
    g_full = Gs[::-1]
    g = np.empty((2 * len(g_full) - 1, n))
    g[::2] = g_full
    g[1::2] = 0.5 * (g_full[:-1] + g_full[1:])
    u = -np.einsum("ij,kjl,kl->ki", Rinv, np.transpose(G_half, (0, 2, 1)), g)
    return u, g


def steady_error_preview(Acl_half, info, d_half, T, d_ff_half=None):
    """Periodic steady state of the hold with the preview feed-forward of d (known exactly, or
    of the prediction d_ff_half fed forward instead: hold.feed_forward = model_preview with the
    on-board model's prediction): x' = (A - G K) x + G u_ff(d_ff) + E d. Same dict as
    steady_error.

    Parameters
    ----------
    Acl_half : ndarray, shape (2M+1, 6, 6)
        Closed loop A - G K.
    info : dict
        The design's info (`hold_closed_loop`).
    d_half : ndarray, shape (2M+1, 3)
        True disturbance [N m].
    T : float
        Period [s].
    d_ff_half : ndarray, shape (2M+1, 3), optional
        Disturbance fed forward (default d_half).

    Returns
    -------
    dict
        As `steady_error`, with dipole_ff_max_Am2.
    """
    d_ff = d_half if d_ff_half is None else d_ff_half
    u, _ = preview_feedforward(Acl_half, info["P"], info["G"], info["Rinv"], info["E"], d_ff, T)
    b = np.einsum("ij,kj->ki", info["E"], d_half) + np.einsum("kij,kj->ki", info["G"], u)
    t, X = periodic_response(Acl_half, b, T)
    mu = multipliers(monodromy(Acl_half, T))
    ang = np.degrees(X[:, :3])
    rate = np.degrees(X[:, 3:6])
    return {"angle_max_deg": np.abs(ang).max(0).tolist(), "rate_max_deg_s": np.abs(rate).max(0).tolist(),
            "angle_mean_deg": ang.mean(0).tolist(), "multipliers_abs_max": float(np.abs(mu).max()),
            "multipliers": mu, "t": t, "angles_deg": ang, "rates_deg_s": rate,
            "dipole_ff_max_Am2": float(np.abs(u).max())}


def hold_weights(p):
    """(Q, R) of the controller's hold design from its parameters.

    Parameters
    ----------
    p : dict
        Controller parameters (hold.lqr_angle_deg, hold.lqr_rate_deg_s, hold.lqr_dipole_Am2).

    Returns
    -------
    Q, R : ndarray
        Weights (lqr_design.lqr_weights).
    """
    return lqr_weights(p["hold.lqr_angle_deg"], p["hold.lqr_rate_deg_s"], p["hold.lqr_dipole_Am2"])


def rk4_points(T, M):
    """Half-step sample times over one period for M RK4 steps.

    Parameters
    ----------
    T : float
        Period [s].
    M : int
        RK4 steps per period.

    Returns
    -------
    ndarray, shape (2M+1,)
        Times [s].
    """
    return np.arange(2 * M + 1) * T / (2 * M)


def period_s(n_rad_s):
    """Orbital period 2 pi / n.

    Parameters
    ----------
    n_rad_s : float
        Orbit rate [rad/s].

    Returns
    -------
    float
        Period [s].
    """
    return 2.0 * math.pi / n_rad_s
