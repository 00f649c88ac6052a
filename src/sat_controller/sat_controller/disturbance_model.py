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

from sat_dynamics.atmosphere import flow_velocity_eci
from sat_dynamics.attitude import orbital_frame, quat_rotate_inverse
from sat_dynamics.facets import SOLAR_PRESSURE_1AU_N_M2, aerodynamic_force_torque, solar_force_torque

N_REGRESSORS = 5
SHADOW_RADIUS_M = 6371.0e3
BULGE_LAG_RAD = math.radians(30.0)


def propagate_circular(r_eci, v_eci, dt_s):
    """Circular propagation of the orbit knowledge: r, v (N, 3) -> (N, L, 3) at dt_s (N, L) or
    (L,) later, rotating in the plane of r and v at n = |r x v| / |r|^2.

    Parameters
    ----------
    r_eci : array_like, shape (N, 3)
        Position [m].
    v_eci : array_like, shape (N, 3)
        Velocity [m/s].
    dt_s : array_like, shape (N, L) or (L,)
        Times ahead [s].

    Returns
    -------
    r, v : ndarray, shape (N, L, 3)
        Propagated position [m] and velocity [m/s].
    """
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
    (the transpose of the body -> orbital rotation of the attitude measurement) is given.

    Parameters
    ----------
    r_eci : array_like, shape (..., 3)
        Position [m].
    v_eci : array_like, shape (..., 3)
        Velocity [m/s].
    sun_eci : array_like, shape (..., 3) or (3,)
        Unit Earth -> Sun direction, inertial axes.
    R_body_from_orbital : array_like, shape (..., 3, 3), optional
        Rotation orbital -> body.

    Returns
    -------
    ndarray, shape (..., 5)
        phi.
    """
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


def forgetting_update(fit, active, info_term, rhs_term):
    """One step of the exponentially weighted least squares both fits share: for the active
    runs info <- lam info + info_term, rhs <- lam rhs + rhs_term (in place on `fit`); returns the
    forgetting-weighted time of fit data, advanced by one period where active [s].

    Parameters
    ----------
    fit : DisturbanceModelFit or FacetModelFit
        The fit (its lam, info, rhs, fitted_s, T).
    active : ndarray of bool, shape (N,)
        Runs that take the tick's data.
    info_term : ndarray
        The tick's information term, shaped like fit.info.
    rhs_term : ndarray
        The tick's right-hand-side term, shaped like fit.rhs.

    Returns
    -------
    ndarray, shape (N,)
        The new fitted_s [s].
    """
    lam = np.where(active, fit.lam, 1.0)

    def step(stored, term):
        shape = (-1,) + (1,) * (stored.ndim - 1)
        return np.where(active.reshape(shape), lam.reshape(shape) * stored + term, stored)
    fit.info = step(fit.info, info_term)
    fit.rhs = step(fit.rhs, rhs_term)
    return np.where(active, lam * fit.fitted_s + fit.T, fit.fitted_s)


class DisturbanceModelFit:
    """Exponentially weighted least squares of the low-passed residual d_hat (N, 3) onto the
    regressors passed through the estimator's low-pass (alpha = T / tau): C (N, 3, 5).

    Parameters
    ----------
    n_runs : int
        Number of runs N.
    period_s : float
        Control period T [s].
    estimator_alpha : float
        The disturbance estimator's low-pass factor T / tau.
    tau_fit_s : float
        Forgetting time constant [s] (lam = exp(-T / tau_fit)).
    ridge : float, optional
        Ridge relative to the information's trace.
    """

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
        """Take a tick's regressors and estimate into the fit of the active runs.

        Parameters
        ----------
        phi : ndarray, shape (N, 5)
            The tick's regressors (`regressors`).
        d_hat : ndarray, shape (N, 3)
            The disturbance estimate [N m].
        active : array_like of bool, shape (N,)
            Runs in hold.
        """
        self.phi_f = phi.copy() if self.phi_f is None else self.phi_f + self.alpha * (phi - self.phi_f)
        a = np.asarray(active, dtype=bool)
        if not a.any():
            return
        f = self.phi_f
        self.fitted_s = forgetting_update(self, a, np.einsum("ni,nj->nij", f, f),
                                          np.einsum("ni,nj->nij", f, d_hat))

    def coefficients(self):
        """The fitted coefficients: d = C phi (ridge-regularised relative to the information's
        trace).

        Returns
        -------
        ndarray, shape (N, 3, 5)
            C [N m per regressor unit].
        """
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
    design group[i] (PeriodicGain's per-run designs).

    Parameters
    ----------
    M_tab : ndarray, shape (M, 6, 6) or (G, M, 6, 6)
        -(A - S P)' on the design table.
    N_tab : ndarray, shape (M, 6, 3) or (G, M, 6, 3)
        -P E on the design table.
    k0 : ndarray of int, shape (N,)
        Design-table index of the start.
    d_pred : ndarray, shape (N, 2K+1, 3)
        Predicted disturbance [N m].
    h2 : float
        Step [s] (2 h of the design table).
    group : ndarray of int, shape (N,), optional
        Each run's design.

    Returns
    -------
    ndarray, shape (N, K+1, 6)
        g at the table points k0 + 2j.
    """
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


# --------------------------------------------------------------------------- attitude-aware facets
# hold.model_preview_torques: facets. The regressors above assume the aerodynamic torque constant in body
# axes while holding and the solar torque linear in the Sun direction (a cannonball). With the
# faceted geometry neither holds: a pitch error turns the wings into the flow, and their drag
# acts above the centre of mass (docs/environment_models.md, "Why the magnetorquer controller
# falls short at solar maximum"); the lit plates and their cos^2 terms change with the Sun's
# direction in body axes. The spacecraft knows its own geometry (the plates geometry.facet_*),
# its attitude (the attitude measurement), its flow (the orbit knowledge and the co-rotating
# atmosphere) and the Sun (its ephemeris and the cylindrical shadow), so it computes both torques
# per unit density and at the 1 AU light pressure itself, a(q) and g(q); only the density and the
# Table 2 #7/#8 scale errors are unknown. Per body axis i the model is
#   d_i(t) = c_i0 + c_i1 lit g_i(q, t) + (c_i2 + c_i3 cos psi) a_i(q, t),
# a constant (body magnetism left after compensation, gravity-gradient error), the solar torque's
# scale and the density profile, fitted per axis.
N_FACET_REGRESSORS = 4
AERO_UNIT_SCALE = 1.0e-6   # a in N m at 1e-12 kg/m^3, per 1e-6 N m: O(1) like the other regressors
SOLAR_UNIT_SCALE = 1.0e6   # g in 1e-6 N m


def aero_unit_torque(facets, q_body_to_orbital, r_eci, v_eci, earth_rate_rad_s):
    """On-board aerodynamic torque per unit density, scaled (AERO_UNIT_SCALE).

    The flow is the velocity relative to the co-rotating atmosphere (sat_dynamics.atmosphere
    flow_velocity_eci) in body axes, the torque the facet model of sat_dynamics.facets
    [Basilisk's facet drag: each plate facing the flow adds -1/2 rho |v|^2 Cd A cos(theta) v_hat].

    Parameters
    ----------
    facets : sat_dynamics.geometry.Facets
        The geometry the spacecraft carries.
    q_body_to_orbital : array_like (N, 4) or None
        Attitude relative to the orbital frame (A-2); None: the hold (body axes = orbital axes).
    r_eci, v_eci : array_like (N, 3)
        Orbit knowledge [m], [m/s].
    earth_rate_rad_s : float
        Rotation rate of the atmosphere [rad/s] (0 without Earth rotation).

    Returns
    -------
    ndarray (N, 3)
        a = torque at unit density x AERO_UNIT_SCALE, body axes [N m per kg/m^3 x 1e-6].
    """
    r = np.atleast_2d(np.asarray(r_eci, dtype=float))
    v = np.atleast_2d(np.asarray(v_eci, dtype=float))
    flow = np.einsum("nij,nj->ni", orbital_frame(r, v), flow_velocity_eci(r, v, earth_rate_rad_s))
    return aerodynamic_force_torque(facets, _body_axes(q_body_to_orbital, flow), 1.0)[0] * AERO_UNIT_SCALE


def solar_unit_torque(facets, q_body_to_orbital, sun_orbital):
    """On-board solar-pressure torque at the 1 AU light pressure, full sunlight, scaled
    (SOLAR_UNIT_SCALE): the facet model of sat_dynamics.facets [Basilisk's facet SRP].

    Parameters
    ----------
    facets : sat_dynamics.geometry.Facets
    q_body_to_orbital : array_like (N, 4) or None
        Attitude relative to the orbital frame; None: the hold.
    sun_orbital : array_like (N, 3)
        Unit Sun direction in orbital axes.

    Returns
    -------
    ndarray (N, 3)
        g = torque [N m] x SOLAR_UNIT_SCALE, body axes.
    """
    s = _body_axes(q_body_to_orbital, np.atleast_2d(np.asarray(sun_orbital, dtype=float)))
    return solar_force_torque(facets, s, SOLAR_PRESSURE_1AU_N_M2)[0] * SOLAR_UNIT_SCALE


def _body_axes(q_body_to_orbital, x_orbital):
    if q_body_to_orbital is None:
        return np.ascontiguousarray(x_orbital)
    return quat_rotate_inverse(np.atleast_2d(q_body_to_orbital),
                               np.ascontiguousarray(x_orbital)).reshape(-1, 3)


def facet_regressors(facets, phi_orbital, q_body_to_orbital, r_eci, v_eci, earth_rate_rad_s):
    """Per-axis regressors of the attitude-aware model.

    Parameters
    ----------
    facets : sat_dynamics.geometry.Facets
        The geometry the spacecraft carries.
    phi_orbital : array_like (..., 5)
        `regressors` with the Sun in orbital axes (its entries 2..4 are lit s, zero in shadow).
    q_body_to_orbital : array_like (M, 4) or None
        Measured attitude (M = the number of points in phi); None: the hold.
    r_eci, v_eci : array_like (..., 3)
        Orbit knowledge [m], [m/s], the points of phi.
    earth_rate_rad_s : float
        Rotation rate of the atmosphere [rad/s].

    Returns
    -------
    psi : ndarray (..., 3, 4)
        [1, lit g_i, a_i, cos psi a_i] per body axis i (g: solar_unit_torque, a:
        aero_unit_torque at the attitude).
    a : ndarray (..., 3)
        The aerodynamic unit torque (for the attitude-dependent feed-forward).
    """
    phi = np.asarray(phi_orbital, dtype=float)
    shape = phi.shape[:-1]
    phi2 = phi.reshape(-1, 5)
    s = phi2[:, 2:]
    norm = np.linalg.norm(s, axis=-1, keepdims=True)
    lit = norm > 0.0
    s_unit = np.where(lit, s / np.where(lit, norm, 1.0), np.array([1.0, 0.0, 0.0]))
    g = np.where(lit, solar_unit_torque(facets, q_body_to_orbital, s_unit), 0.0)
    a = aero_unit_torque(facets, q_body_to_orbital, np.reshape(r_eci, (-1, 3)), np.reshape(v_eci, (-1, 3)),
                         earth_rate_rad_s)
    psi = np.stack([np.ones_like(a), g, a, phi2[:, 1:2] * a], -1)
    return psi.reshape(shape + (3, N_FACET_REGRESSORS)), a.reshape(shape + (3,))


class FacetModelFit:
    """Exponentially weighted least squares, one per body axis, of the low-passed residual d_hat
    (N, 3) onto the per-axis regressors psi (N, 3, 4) of `facet_regressors` passed through the
    estimator's low-pass (alpha = T / tau), as DisturbanceModelFit does for shared regressors:
    coefficients (N, 3, 4).

    Parameters
    ----------
    n_runs : int
        Number of runs N.
    period_s : float
        Control period T [s].
    estimator_alpha : float
        The disturbance estimator's low-pass factor T / tau.
    tau_fit_s : float
        Forgetting time constant [s] (lam = exp(-T / tau_fit)).
    ridge : float, optional
        Ridge relative to the information's trace.
    """

    def __init__(self, n_runs, period_s, estimator_alpha, tau_fit_s, ridge=1e-6):
        self.alpha = estimator_alpha
        self.lam = math.exp(-period_s / tau_fit_s)
        self.T = period_s
        self.ridge = ridge
        self.psi_f = None
        self.info = np.zeros((n_runs, 3, N_FACET_REGRESSORS, N_FACET_REGRESSORS))
        self.rhs = np.zeros((n_runs, 3, N_FACET_REGRESSORS))
        self.fitted_s = np.zeros(n_runs)

    def update(self, psi, d_hat, active):
        """Take a tick's regressors and estimate into the fit of the active runs.

        Parameters
        ----------
        psi : ndarray, shape (N, 3, 4)
            The tick's per-axis regressors (`facet_regressors`).
        d_hat : ndarray, shape (N, 3)
            The disturbance estimate [N m].
        active : array_like of bool, shape (N,)
            Runs in hold.
        """
        self.psi_f = psi.copy() if self.psi_f is None else self.psi_f + self.alpha * (psi - self.psi_f)
        a = np.asarray(active, dtype=bool)
        if not a.any():
            return
        f = self.psi_f
        self.fitted_s = forgetting_update(self, a, np.einsum("nai,naj->naij", f, f),
                                          f * np.asarray(d_hat)[:, :, None])

    def coefficients(self):
        """The fitted coefficients: d_i = coefficients[:, i] . psi_i (ridge relative to each
        axis' trace).

        Returns
        -------
        ndarray, shape (N, 3, 4)
            Coefficients.
        """
        tr = np.trace(self.info, axis1=2, axis2=3)
        reg = (self.ridge * np.maximum(tr, 1e-30) / N_FACET_REGRESSORS)[..., None, None] * \
            np.eye(N_FACET_REGRESSORS)
        return np.linalg.solve(self.info + reg, self.rhs[..., None])[..., 0]
