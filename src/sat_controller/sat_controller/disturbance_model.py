"""On-board prediction of the disturbance torque over the hold's preview horizon (issue 4,
`hold.feed_forward: model_preview`). ROS-agnostic, leading run axis, no truth.

The controller knows the time (the tick's t_s since the scenario's epoch), the orbit (the
orbit-knowledge message r, v), its attitude measurement and the low-passed torque residual of
`DisturbanceEstimator`. From these it predicts d(t) over the horizon with its own models:

- the Sun direction: the low-precision analytic ephemeris (Astronomical Almanac, about
  0.01 deg) of the papers' environment, sat_dynamics.environment.sun_direction_eci, a pure
  function of the epoch and the time that the spacecraft can carry (one implementation for the
  truth and the on-board model);
- the orbit: circular propagation of the measured r, v in their plane (u = u0 + n t, A-9, from
  the measurement's phase);
- the orbital frame (A-2): Z0 along r, Y0 along r x v, X0 = Y0 x Z0;
- the cylindrical Earth shadow (radius 6371 km, as the environment's model);
- the diurnal density bulge direction (the Sun turned 30 deg east: the 14:00 maximum).

Regressors (per run, shared by the three axes), phi = [1, cos psi, lit s_x, lit s_y, lit s_z]:
a constant body torque (the aerodynamic torque [A, eq. (5)] is constant in body axes while
holding; also what is left of the body magnetism [A, eq. (4)]), its once-per-orbit density
modulation (cos psi, psi the angle of r from the bulge axis), and the Sun direction in body
axes where lit (the cannonball solar torque [A, eq. (6)] g = cp x (-s) is linear in s, with
per-axis coefficients, zero in eclipse). d(t) = C phi(t), C (3 x 5) per run.

Fit: the residual estimate is low-passed (d_hat' = (d - d_hat) / tau), so the regressors are
passed through the same filter and C is fitted by exponentially weighted (forgetting time
`tau_fit`) least squares of d_hat onto the filtered regressors, accumulated in hold only
(there the body is near the orbital frame and the constant-in-body model applies). The
prediction over the horizon assumes the hold (body axes = orbital axes).
"""
import math

import numpy as np

N_REGRESSORS = 5
SHADOW_RADIUS_M = 6371.0e3
BULGE_LAG_RAD = math.radians(30.0)


def propagate_circular(r_eci, v_eci, dt_s):
    """Circular propagation of the orbit knowledge: r, v (N, 3) -> (N, L, 3) at dt_s (N, L) or
    (L,) later, rotating in the plane of r and v at n = |r x v| / |r|^2."""
    r = np.atleast_2d(r_eci)[:, None, :]
    v = np.atleast_2d(v_eci)[:, None, :]
    rr = np.sum(r * r, -1, keepdims=True)
    n = np.linalg.norm(np.cross(r, v), axis=-1, keepdims=True) / rr
    ph = n * np.broadcast_to(np.asarray(dt_s, dtype=float), (r.shape[0],) + np.shape(dt_s)[-1:])[..., None]
    c, s = np.cos(ph), np.sin(ph)
    return r * c + v / n * s, -r * n * s + v * c


def regressors(r_eci, v_eci, sun_eci, R_body_from_orbital=None):
    """phi (..., 5) = [1, cos psi, lit s_x, lit s_y, lit s_z] (see the module docstring); the Sun
    direction s in orbital axes (A-2), or in body axes when R_body_from_orbital (..., 3, 3)
    (the transpose of the body -> orbital rotation of the attitude measurement) is given."""
    r = np.asarray(r_eci, dtype=float)
    v = np.asarray(v_eci, dtype=float)
    s = np.broadcast_to(np.asarray(sun_eci, dtype=float), r.shape)
    rn = np.linalg.norm(r, axis=-1, keepdims=True)
    z0 = r / rn
    h = np.cross(r, v)
    y0 = h / np.linalg.norm(h, axis=-1, keepdims=True)
    x0 = np.cross(y0, z0)
    s_orb = np.stack([np.sum(x0 * s, -1), np.sum(y0 * s, -1), np.sum(z0 * s, -1)], -1)
    if R_body_from_orbital is not None:
        s_orb = np.einsum("...ij,...j->...i", R_body_from_orbital, s_orb)
    along = np.sum(r * s, -1)
    perp = np.linalg.norm(r - along[..., None] * s, axis=-1)
    lit = np.where((along < 0) & (perp < SHADOW_RADIUS_M), 0.0, 1.0)
    c, sn = math.cos(BULGE_LAG_RAD), math.sin(BULGE_LAG_RAD)
    bulge = np.stack([c * s[..., 0] - sn * s[..., 1], sn * s[..., 0] + c * s[..., 1], s[..., 2]], -1)
    cospsi = np.sum(z0 * bulge, -1)
    return np.concatenate([np.ones(r.shape[:-1] + (1,)), cospsi[..., None], lit[..., None] * s_orb], -1)


class DisturbanceModelFit:
    """Exponentially weighted least squares of the low-passed residual d_hat (N, 3) onto the
    regressors passed through the estimator's low-pass (alpha = T / tau): C (N, 3, 5)."""

    def __init__(self, n_runs, period_s, estimator_alpha, tau_fit_s, ridge=1e-6):
        self.alpha = estimator_alpha
        self.lam = math.exp(-period_s / tau_fit_s)
        self.T = period_s
        self.ridge = ridge
        self.phi_f = None
        self.info = np.zeros((n_runs, N_REGRESSORS, N_REGRESSORS))
        self.rhs = np.zeros((n_runs, N_REGRESSORS, 3))
        self.fitted_s = np.zeros(n_runs)   # forgetting-weighted time of fit data [s]

    def update(self, phi, d_hat, active):
        """phi (N, 5) at this tick, d_hat (N, 3) the estimate, active (N,) bool (in hold)."""
        self.phi_f = phi.copy() if self.phi_f is None else self.phi_f + self.alpha * (phi - self.phi_f)
        a = np.asarray(active, dtype=bool)
        if not a.any():
            return
        f = self.phi_f
        lam = np.where(a, self.lam, 1.0)
        self.info = np.where(a[:, None, None], lam[:, None, None] * self.info
                             + np.einsum("ni,nj->nij", f, f), self.info)
        self.rhs = np.where(a[:, None, None], lam[:, None, None] * self.rhs
                            + np.einsum("ni,nj->nij", f, d_hat), self.rhs)
        self.fitted_s = np.where(a, lam * self.fitted_s + self.T, self.fitted_s)

    def coefficients(self):
        """C (N, 3, 5): d = C phi (ridge-regularised relative to the information's trace)."""
        tr = np.trace(self.info, axis1=1, axis2=2)
        reg = (self.ridge * np.maximum(tr, 1e-30) / N_REGRESSORS)[:, None, None] * np.eye(N_REGRESSORS)
        return np.transpose(np.linalg.solve(self.info + reg, self.rhs), (0, 2, 1))


def adjoint_along_prediction(M_tab, N_tab, k0, d_pred, h2, group=None):
    """Backward RK4 (step h2 = 2 h of the design table) of the preview adjoint for a
    time-varying predicted disturbance: dg/dt = M(t) g + N(t) d(t), M = -(A - S P)',
    N = -P E [the LQR tracking solution; sat_controller.floquet.preview_feedforward is the
    periodic version], g = 0 at the end of the horizon. k0 (N,) the design-table index of the
    start, d_pred (N, 2K+1, 3) the prediction at the table points k0 .. k0 + 2K.
    Returns g (N, K+1, 6) (6 = the state dimension of M_tab) at the table points k0 + 2j.
    group (N,), optional: M_tab, N_tab are stacked per design (G, M, ...) and run i reads
    design group[i] (PeriodicGain's per-run designs)."""
    n_runs, L, _ = d_pred.shape
    K = (L - 1) // 2
    idx = np.minimum(k0[:, None] + np.arange(L)[None], M_tab.shape[-3] - 1)
    if group is not None:
        g = np.asarray(group)
        M_tab = M_tab[g[:, None], idx]          # (N, L, 6, 6): each run's own rows
        N_sel = N_tab[g[:, None], idx]
        idx = np.broadcast_to(np.arange(L)[None], (n_runs, L))
        rows = np.arange(n_runs)
        take = lambda tab, j: tab[rows, j]      # noqa: E731
    else:
        N_sel = N_tab[idx]
        take = lambda tab, j: tab[j]            # noqa: E731
    f_tab = np.einsum("nlij,nlj->nli", N_sel, d_pred)          # (N, L, 6)
    dim = M_tab.shape[-1]
    out = np.zeros((n_runs, K + 1, dim))
    X = np.zeros((n_runs, dim))
    for k in range(K, 0, -1):
        j = 2 * k
        M2, M1, M0 = take(M_tab, idx[:, j]), take(M_tab, idx[:, j - 1]), take(M_tab, idx[:, j - 2])
        k1 = np.einsum("nij,nj->ni", M2, X) + f_tab[:, j]
        k2 = np.einsum("nij,nj->ni", M1, X - 0.5 * h2 * k1) + f_tab[:, j - 1]
        k3 = np.einsum("nij,nj->ni", M1, X - 0.5 * h2 * k2) + f_tab[:, j - 1]
        k4 = np.einsum("nij,nj->ni", M0, X - h2 * k3) + f_tab[:, j - 2]
        X = X - h2 / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[:, k - 1] = X
    return out
