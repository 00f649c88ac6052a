"""LQR design of the magnetorquer hold and acquisition (ROS-agnostic core): the linear model,
the Riccati equations (time-varying, periodic, orbit-averaged), the disturbance-preview adjoint
and `PeriodicGain`, the gain the three-axis controller evaluates every tick.

Linear model (A-2, A-3): state x = (a, w_rel), a the small rotation of the body relative to the
orbital frame (body axes), w_rel the body rate relative to the orbital frame (A-1). Around the
orbital hold, with the gravity-gradient torque [A, eq. (2)] and the gyroscopic coupling,
x' = A x + G(t) m, G(t) = [0; J^-1 (-[B(t) x])]: the control torque m x B cannot have a component
along B. B(t) over the orbit is the axial dipole [A, eq. (10)] in the orbital frame (A-7, A-8),
periodic in the argument of latitude u, or (`lqr.kind: timevarying`) the on-board prediction
along the run (sat_controller.onboard). The Riccati equation
-P' = A'P + PA - P G R^-1 G' P + Q is integrated backwards (over several orbits until periodic
for `periodic`); the gain is m = -R^-1 G(B_meas)' P(u) x with the *measured* field (the design
field only shapes P(u)).
"""
import math

import numpy as np
from scipy.linalg import solve_continuous_are

from sat_dynamics.attitude import quat_from_rotvec, quat_rotate_inverse
from sat_dynamics.constants import PAPER_DIPOLE_SURFACE_T, R_EARTH_M

from .magnetic_laws import DEG
from .onboard import predicted_field_orbital


def skew(v):
    """[v x] matrices (cross-product matrices).

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Vectors.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        [v x], so that [v x] w = v x w.
    """
    v = np.asarray(v, dtype=float)
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1),
                     np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)

def linear_model(J, n):
    """A (6x6) of x' = A x about the orbital hold (gravity gradient + gyroscopic terms), by
    central differences of the nonlinear relative dynamics (sign-safe, any inertia tensor).

    The state is x = (a, w_rel): rotation-vector error [rad] and rate relative to the orbital
    frame [rad/s].

    Parameters
    ----------
    J : ndarray, shape (3, 3)
        Inertia [kg m^2].
    n : float
        Orbit rate [rad/s].

    Returns
    -------
    ndarray, shape (6, 6)
        A.
    """
    Jinv = np.linalg.inv(J)

    def wdot(a, w):
        q = quat_from_rotvec(a[None])
        won = quat_rotate_inverse(q, np.array([[0.0, n, 0.0]])).reshape(3)
        zb = quat_rotate_inverse(q, np.array([[0.0, 0.0, 1.0]])).reshape(3)
        om = w + won
        gg = 3.0 * n * n * np.cross(zb, J @ zb)
        return Jinv @ (gg - np.cross(om, J @ om)) + np.cross(w, won)

    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    h = 1e-6
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        A[3:, j] = (wdot(e[:3], e[3:]) - wdot(-e[:3], -e[3:])) / (2 * h)
    return A


def design_field_orbital(u, incl_rad, r_m):
    """Axial dipole field [A, eq. (8)-(10)] in orbital axes (= body axes at the hold).

    Parameters
    ----------
    u : array_like, shape (M,)
        Argument of latitude [rad].
    incl_rad : float
        Inclination [rad].
    r_m : float
        Orbit radius [m].

    Returns
    -------
    ndarray, shape (M, 3)
        Field [T].
    """
    B0 = PAPER_DIPOLE_SURFACE_T * (R_EARTH_M / r_m) ** 3
    u = np.asarray(u, dtype=float)
    return B0 * np.stack([math.sin(incl_rad) * np.cos(u), np.full_like(u, math.cos(incl_rad)),
                          -2.0 * math.sin(incl_rad) * np.sin(u)], -1)


def input_matrix(B_T, Jinv):
    """G(B) = [0; J^-1 (-[B x])]: x' = ... + G m, since m x B = -[B x] m [A, eq. (7)].

    Parameters
    ----------
    B_T : array_like, shape (..., 3)
        Field [T].
    Jinv : ndarray, shape (3, 3)
        Inverse inertia [1/(kg m^2)].

    Returns
    -------
    ndarray, shape (..., 6, 3)
        G.
    """
    B = np.asarray(B_T, dtype=float)
    G = np.zeros(B.shape[:-1] + (6, 3))
    G[..., 3:, :] = -np.einsum("ij,...jk->...ik", Jinv, skew(B))
    return G


def riccati_backward_step(P, A, Q, S_end, S_mid, S_start, h):
    """One backward RK4 step of -P' = A'P + PA - P S P + Q over [t - h, t], with S(t) = S_end,
    S(t - h/2) = S_mid, S(t - h) = S_start; the result is symmetrised.

    Parameters
    ----------
    P : ndarray, shape (6, 6)
        P(t).
    A : ndarray, shape (6, 6)
        Linear model.
    Q : ndarray, shape (6, 6)
        State weight.
    S_end, S_mid, S_start : ndarray, shape (6, 6)
        G R^-1 G' at t, t - h/2, t - h.
    h : float
        Step [s].

    Returns
    -------
    ndarray, shape (6, 6)
        P(t - h).
    """
    def rhs(P, S):
        return -(A.T @ P + P @ A - P @ S @ P + Q)

    k1 = rhs(P, S_end)
    k2 = rhs(P - 0.5 * h * k1, S_mid)
    k3 = rhs(P - 0.5 * h * k2, S_mid)
    k4 = rhs(P - h * k3, S_start)
    P = P - h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return 0.5 * (P + P.T)


def riccati_input_weights(Jinv, R, B_half):
    """S = G R^-1 G' of field samples (input_matrix).

    Parameters
    ----------
    Jinv : ndarray, shape (3, 3)
        Inverse inertia [1/(kg m^2)].
    R : ndarray, shape (3, 3)
        Dipole weight.
    B_half : ndarray, shape (M, 3)
        Field samples [T].

    Returns
    -------
    ndarray, shape (M, 6, 6)
        S.
    """
    G = input_matrix(B_half, Jinv)
    return G @ np.linalg.inv(R) @ np.transpose(G, (0, 2, 1))


def timevarying_riccati(A, Jinv, Q, R, B_half, h, out=None):
    """P(t_j) at t_j = j h, j = 0 .. len(B_half) // 2: backward RK4 of the Riccati equation
    -P' = A'P + PA - P G R^-1 G' P + Q from P = 0 at the end, with the field B_half sampled every
    h / 2 (the finite-horizon LQR of the predicted field; it is periodic when the field is).
    The sweep is compiled (sat_controller.riccati_kernel.riccati_sweep: the steps of
    riccati_backward_step, the same bits as timevarying_riccati_numpy where numpy's BLAS sums
    6x6 products by FMA in k order). `out` (len(B_half) // 2 + 1, 6, 6), optional: filled in
    place (zeros at the last point) and returned.

    Parameters
    ----------
    A : ndarray, shape (6, 6)
        Linear model (`linear_model`).
    Jinv : ndarray, shape (3, 3)
        Inverse inertia [1/(kg m^2)].
    Q : ndarray, shape (6, 6)
        State weight.
    R : ndarray, shape (3, 3)
        Dipole weight.
    B_half : ndarray, shape (2 steps + 1, 3)
        The predicted field every h / 2, orbital axes [T].
    h : float
        Step [s].
    out : ndarray, shape (steps + 1, 6, 6), optional
        Output buffer.

    Returns
    -------
    ndarray, shape (steps + 1, 6, 6)
        P(t_j).
    """
    from .riccati_kernel import riccati_sweep
    S_tab = riccati_input_weights(Jinv, R, B_half)
    steps = (len(B_half) - 1) // 2
    if out is None:
        out = np.zeros((steps + 1, 6, 6))
    else:
        out[steps] = 0.0
    return riccati_sweep(np.ascontiguousarray(A, dtype=float), np.ascontiguousarray(Q, dtype=float),
                         S_tab, float(h), out)


def timevarying_riccati_numpy(A, Jinv, Q, R, B_half, h):
    """timevarying_riccati step by step in numpy (riccati_backward_step): the reference the
    compiled sweep is tested against, and the benchmarks' "before".

    Parameters
    ----------
    A : ndarray, shape (6, 6)
        Linear model (`linear_model`).
    Jinv : ndarray, shape (3, 3)
        Inverse inertia [1/(kg m^2)].
    Q : ndarray, shape (6, 6)
        State weight.
    R : ndarray, shape (3, 3)
        Dipole weight.
    B_half : ndarray, shape (2 steps + 1, 3)
        Field every h / 2 [T].
    h : float
        Step [s].

    Returns
    -------
    ndarray, shape (steps + 1, 6, 6)
        P(t_j).
    """
    S_tab = riccati_input_weights(Jinv, R, B_half)
    steps = (len(B_half) - 1) // 2
    P = np.zeros((6, 6))
    out = np.zeros((steps + 1, 6, 6))
    for k in range(steps, 0, -1):
        P = riccati_backward_step(P, A, Q, S_tab[2 * k], S_tab[2 * k - 1], S_tab[2 * k - 2], h)
        out[k - 1] = P
    return out


def preview_adjoint_table(A, Jinv, R, B_half, P_table, h):
    """Gamma(t_j) (6x3) at the P(t_j) points: backward RK4 of the adjoint of the LQR tracking
    (disturbance preview) problem for a disturbance torque d held constant in body axes over the
    horizon, -Gamma' = (A - S P)' Gamma + P E, Gamma = 0 at the end, S = G R^-1 G', E = [0; J^-1].
    The optimal input for x' = A x + G m + E d is then m = -R^-1 G' (P x + Gamma d): unlike the
    instantaneous cancellation B x (-d) / |B|^2 it counters the part of d along B before and
    after, while the field sweeps (the periodic version is sat_controller.floquet's `preview`).
    P at the half steps is the mean of its neighbours.

    Parameters
    ----------
    A : ndarray, shape (6, 6)
        Linear model.
    Jinv : ndarray, shape (3, 3)
        Inverse inertia [1/(kg m^2)].
    R : ndarray, shape (3, 3)
        Dipole weight.
    B_half : ndarray, shape (2 steps + 1, 3)
        Field every h / 2 [T].
    P_table : ndarray, shape (steps + 1, 6, 6)
        P(t_j) (`timevarying_riccati`).
    h : float
        Step [s].

    Returns
    -------
    ndarray, shape (steps + 1, 6, 3)
        Gamma(t_j).
    """
    Rinv = np.linalg.inv(R)
    G = input_matrix(B_half, Jinv)
    S = G @ Rinv @ np.transpose(G, (0, 2, 1))
    E = np.zeros((6, 3))
    E[3:] = Jinv
    steps = len(P_table) - 1
    P_half = np.empty((2 * steps + 1, 6, 6))
    P_half[::2] = P_table
    P_half[1::2] = 0.5 * (P_table[:-1] + P_table[1:])
    # dGamma/dt = M(t) Gamma + N(t), M = -(A - S P)', N = -P E, at the half steps (vectorised)
    M = -np.transpose(A[None] - S[: 2 * steps + 1] @ P_half, (0, 2, 1))
    N = -(P_half @ E)
    out = np.zeros((steps + 1, 6, 3))
    X = np.zeros((6, 3))
    for k in range(steps, 0, -1):
        j = 2 * k
        k1 = M[j] @ X + N[j]
        k2 = M[j - 1] @ (X - 0.5 * h * k1) + N[j - 1]
        k3 = M[j - 1] @ (X - 0.5 * h * k2) + N[j - 1]
        k4 = M[j - 2] @ (X - h * k3) + N[j - 2]
        X = X - h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[k - 1] = X
    return out


def periodic_riccati(A, Jinv, Q, R, n, B_table, n_table=360, orbits=8):
    """P(u) on n_table points of u in [0, 2 pi): the periodic solution of the Riccati equation
    -P' = A'P + PA - P S(u) P + Q, S(u) = mean over the field ensemble B_table (n_lambda, 2 sub
    n_table, 3; sub RK4 steps per table entry) of G R^-1 G', from backward RK4 integration over `orbits` orbits (P(end) = 0).
    Returns (n_table, 6, 6).

    Parameters
    ----------
    A : ndarray, shape (6, 6)
        Linear model (`linear_model`).
    Jinv : ndarray, shape (3, 3)
        Inverse inertia [1/(kg m^2)].
    Q : ndarray, shape (6, 6)
        State weight.
    R : ndarray, shape (3, 3)
        Dipole weight.
    n : float
        Orbit rate [rad/s].
    B_table : ndarray, shape (n_lambda, 2 sub n_table, 3)
        Field ensemble along u, orbital axes [T].
    n_table : int, optional
        Table points per orbit.
    orbits : int, optional
        Orbits integrated backwards.

    Returns
    -------
    ndarray, shape (n_table, 6, 6)
        P(u_j), u_j = 2 pi j / n_table.
    """
    T = 2.0 * math.pi / n
    sub = B_table.shape[1] // (2 * n_table)
    h = T / (n_table * sub)
    Rinv = np.linalg.inv(R)
    G = input_matrix(B_table, Jinv)
    S_tab = np.mean(G @ Rinv @ np.transpose(G, (0, 1, 3, 2)), axis=0)   # (2 sub n_table, 6, 6)
    m = S_tab.shape[0]
    P = np.zeros((6, 6))
    table = np.zeros((n_table, 6, 6))
    steps = orbits * n_table * sub
    for k in range(steps, 0, -1):
        P = riccati_backward_step(P, A, Q, S_tab[(2 * k) % m], S_tab[(2 * k - 1) % m],
                                  S_tab[(2 * k - 2) % m], h)
        if (k - 1) < n_table * sub and (k - 1) % sub == 0:
            table[((k - 1) // sub) % n_table] = P
    return table


def lqr_weights(angle_deg, rate_deg_s, dipole_Am2):
    """Bryson weights: Q = diag(1/a^2 I, 1/w^2 I), R = I / m^2.

    Parameters
    ----------
    angle_deg : float
        Acceptable angle a [deg].
    rate_deg_s : float
        Acceptable rate w [deg/s].
    dipole_Am2 : float
        Acceptable dipole m [A m^2].

    Returns
    -------
    Q : ndarray, shape (6, 6)
        State weight [1/rad^2, s^2/rad^2].
    R : ndarray, shape (3, 3)
        Dipole weight [1/(A m^2)^2].
    """
    Q = np.diag([1.0 / (angle_deg * DEG) ** 2] * 3 + [1.0 / (rate_deg_s * DEG) ** 2] * 3)
    R = np.eye(3) / dipole_Am2 ** 2
    return Q, R


def averaged_riccati(A, Jinv, Q, R, n, incl_rad, r_m, n_avg=360):
    """Constant P of the orbit-averaged problem: A'P + PA - P <G R^-1 G'> P + Q = 0, <.> the
    mean over one orbit of the design field.

    Parameters
    ----------
    A : ndarray, shape (6, 6)
        Linear model (`linear_model`).
    Jinv : ndarray, shape (3, 3)
        Inverse inertia [1/(kg m^2)].
    Q : ndarray, shape (6, 6)
        State weight.
    R : ndarray, shape (3, 3)
        Dipole weight.
    n : float
        Orbit rate [rad/s].
    incl_rad : float
        Inclination [rad].
    r_m : float
        Orbit radius [m].
    n_avg : int, optional
        Samples of the orbit mean.

    Returns
    -------
    ndarray, shape (6, 6)
        P.
    """
    u = 2 * math.pi * np.arange(n_avg) / n_avg
    G = input_matrix(design_field_orbital(u, incl_rad, r_m), Jinv)
    S = np.mean(G @ np.linalg.inv(R) @ np.transpose(G, (0, 2, 1)), axis=0)
    L = np.linalg.cholesky(S[3:, 3:] + 1e-30 * np.eye(3))
    Bbar = np.zeros((6, 3))
    Bbar[3:] = L
    return solve_continuous_are(A, Bbar, Q, np.eye(3))


_DESIGN_FIELDS = {}         # parameters key -> [B_half, uses left] (onboard_design_field)


def _parameters_key(p):
    """A canonical text of a parameter dict (sorted items, arrays as lists; Python's float repr
    is exact), so equal parameters give equal keys."""
    return repr(sorted((k, v.tolist() if isinstance(v, np.ndarray) else v) for k, v in p.items()))


def onboard_design_field(p, m, h, uses=2):
    """The on-board field prediction in orbital axes B_half (2 m + 1, 3) [T] at t = j h / 2
    (onboard.predicted_field_orbital) that a time-varying design follows. The controller designs
    two gains (hold and acquisition) along the same prediction, which costs more than the
    compiled Riccati sweep itself (SGP4, IGRF, the Earth's rotation at every half step): the
    prediction is computed once and handed to the next `uses - 1` designs of equal (p, m, h),
    then dropped (so nothing outlives the controller's construction). Read-only: the cached
    array is not writeable.

    Parameters
    ----------
    p : dict
        Parameters of the on-board prediction (sat_controller.onboard).
    m : int
        Table steps (2 m + 1 half-step samples).
    h : float
        Step [s].
    uses : int, optional
        Designs the prediction serves.

    Returns
    -------
    ndarray, shape (2 m + 1, 3)
        Field in orbital axes [T] (read-only).
    """
    key = (_parameters_key(p), int(m), float(h))
    hit = _DESIGN_FIELDS.get(key)
    if hit is None:
        B = predicted_field_orbital(p, np.arange(2 * m + 1) * 0.5 * h)
        B.setflags(write=False)
        if uses > 1:
            if len(_DESIGN_FIELDS) >= 1024:       # never-consumed entries (a failed build)
                _DESIGN_FIELDS.clear()
            _DESIGN_FIELDS[key] = [B, uses - 1]
        return B
    hit[1] -= 1
    if hit[1] <= 0:
        del _DESIGN_FIELDS[key]
    return hit[0]


class PeriodicGain:
    """m = -R^-1 G(B)' P(u) x, with P(u) the periodic Riccati solution over the design orbit
    (kind='periodic') or the constant P of the orbit-averaged problem (kind='averaged', the
    default: it does not assume the field pattern of the design, so it tolerates the tilted,
    Earth-rotating field), or P(t) of the finite-horizon design along the on-board field
    prediction (kind='timevarying').

    Parameters
    ----------
    J : array_like, shape (3, 3)
        Nominal inertia [kg m^2].
    n : float
        Orbit rate [rad/s].
    incl_rad : float
        Inclination [rad] (design field of the periodic and averaged kinds).
    r_m : float
        Orbit radius [m].
    angle_deg, rate_deg_s, dipole_Am2 : float
        Bryson weights (`lqr_weights`).
    n_table : int, optional
        Table points per orbit.
    kind : {"periodic", "averaged", "timevarying"}, optional
        The design.
    B_table : ndarray, optional
        Field ensemble of the periodic design (default: the axial dipole along the orbit).
    p : dict or list of dict, optional
        Parameters of the on-board prediction a time-varying design follows (see __init__).
    span_s : float, optional
        Length of the time-varying design [s].
    preview : bool, optional
        Also the preview adjoint table (`preview_adjoint_table`).
    model_preview : bool, optional
        Also the adjoint coefficients of the on-board model preview.
    run_group : array_like of int, shape (N,), optional
        The design each run reads when `p` is a list.
    """

    def __init__(self, J, n, incl_rad, r_m, angle_deg, rate_deg_s, dipole_Am2, n_table=360,
                 kind="periodic", B_table=None, p=None, span_s=None, preview=False,
                 model_preview=False, run_group=None):
        """`p`: the parameters of the on-board prediction the time-varying design follows
        (sat_controller.onboard), or a list of G parameter dicts with `run_group` (N,) the
        design each run reads (per-run epochs or on-board TLEs: tables (G, M, ...), every
        group designed alone, so a run's gains do not depend on the runs stepped with it)."""
        self.J = np.asarray(J, dtype=float)
        self.Jinv = np.linalg.inv(self.J)
        self.A = linear_model(self.J, n)
        self.Q, self.R = lqr_weights(angle_deg, rate_deg_s, dipole_Am2)
        self.Rinv = np.linalg.inv(self.R)
        self.n = n
        self.incl = incl_rad
        self.r_m = r_m
        self.kind = kind
        self.preview_table = None
        self.adjoint_M = self.adjoint_N = None
        self.group = None
        if kind == "timevarying":
            self.h = 2.0 * math.pi / n / (4 * n_table)  # 4.1 s: RK4-stable for the hold gains
            m = int(math.ceil(span_s / self.h))
            designs = [p] if run_group is None else list(p)
            self.table, self.preview_table, self.adjoint_M, self.adjoint_N = \
                self._timevarying_designs(designs, m, preview, model_preview)
            if run_group is None:
                self.table, self.preview_table, self.adjoint_M, self.adjoint_N = (
                    None if t is None else t[0] for t in (self.table, self.preview_table,
                                                          self.adjoint_M, self.adjoint_N))
            else:
                self.group = np.asarray(run_group, dtype=int)
        elif kind == "periodic":
            if B_table is None:
                B_table = design_field_orbital(np.arange(4 * n_table) * math.pi / (2 * n_table),
                                               incl_rad, r_m)[None]
            self.table = periodic_riccati(self.A, self.Jinv, self.Q, self.R, n, B_table, n_table)
        else:
            self.table = averaged_riccati(self.A, self.Jinv, self.Q, self.R, n, incl_rad, r_m)[None]

    def _timevarying_designs(self, designs, m, preview, model_preview):
        """(P tables, preview Gamma tables or None, adjoint M, N or None), each stacked over
        the G parameter dicts `designs` (G, m + 1, ...), along each one's on-board prediction
        over 2 m + 1 half steps. The stacks are allocated once and filled design by design
        (no second copy of the tables while stacking them)."""
        G, L = len(designs), m + 1
        table = np.empty((G, L, 6, 6))
        preview_table = np.empty((G, L, 6, 3)) if preview else None
        # M = -(A - S P)' is kept in the memory order of the transposed product it is made of
        # (strides (.., 8, 48)), as np.stack of the transposes kept it: the einsum that reads
        # it (adjoint_along_prediction) sums in an order that depends on the layout
        adjoint_M = np.empty((G, L, 6, 6)).transpose(0, 1, 3, 2) if model_preview else None
        adjoint_N = np.empty((G, L, 6, 3)) if model_preview else None
        E = np.zeros((6, 3))
        E[3:] = self.Jinv
        for g, q in enumerate(designs):
            B_half = onboard_design_field(q, m, self.h)
            timevarying_riccati(self.A, self.Jinv, self.Q, self.R, B_half, self.h, out=table[g])
            if preview:
                preview_table[g] = preview_adjoint_table(self.A, self.Jinv, self.R, B_half, table[g],
                                                         self.h)
            if model_preview:
                # the adjoint's coefficients at the table points, for the on-board model preview
                # (sat_controller.disturbance_model.adjoint_along_prediction)
                Gm = input_matrix(B_half[::2][:L], self.Jinv)
                S = Gm @ self.Rinv @ np.transpose(Gm, (0, 2, 1))
                adjoint_M[g] = -np.transpose(self.A[None] - S @ table[g], (0, 2, 1))
                adjoint_N[g] = -(table[g] @ E)
        return table, preview_table, adjoint_M, adjoint_N

    @property
    def length(self):
        """Number of points of the time-varying tables."""
        return self.table.shape[-3]

    def rows(self, tab, i):
        """Rows of a time-varying table (each run's own design when grouped).

        Parameters
        ----------
        tab : ndarray, shape (L, ...) or (G, L, ...)
            A table.
        i : ndarray of int, shape (N,)
            Row of every run.

        Returns
        -------
        ndarray, shape (N, ...)
            The rows.
        """
        return tab[i] if self.group is None else tab[self.group, i]

    def _time_index(self, t_s, offset_s, n_runs):
        if offset_s is None:
            s = np.full(n_runs, min(t_s / self.h, self.length - 1.0))
        else:
            s = np.minimum((t_s + np.asarray(offset_s, dtype=float)) / self.h, self.length - 1.0)
        i0 = np.minimum(np.floor(s).astype(int), self.length - 2)
        return i0, (s - i0)[:, None, None]

    def preview_dipole(self, B_T, d_hat_Nm, t_s=0.0, offset_s=None):
        """Preview feed-forward of the estimated disturbance torque (held constant over the
        horizon): m_ff = -R^-1 G(B)' Gamma(t) d_hat (see preview_adjoint_table).

        Parameters
        ----------
        B_T : array_like, shape (N, 3)
            Field [T].
        d_hat_Nm : ndarray, shape (N, 3)
            Estimated disturbance [N m].
        t_s : float, optional
            Time [s] on the design time axis (timevarying).
        offset_s : array_like, shape (N,), optional
            Per-run start on the design time axis [s].

        Returns
        -------
        ndarray, shape (N, 3)
            Feed-forward dipole [A m^2].
        """
        B = np.atleast_2d(B_T)
        i0, f = self._time_index(t_s, offset_s, len(B))
        Gam = (1 - f) * self.rows(self.preview_table, i0) + f * self.rows(self.preview_table, i0 + 1)
        G = input_matrix(B, self.Jinv)
        g = np.einsum("nij,nj->ni", Gam, d_hat_Nm)
        return -np.einsum("ij,njk,nk->ni", self.Rinv, np.transpose(G, (0, 2, 1)), g)

    def adjoint_dipole(self, B_T, g):
        """Preview feed-forward m_ff = -R^-1 G(B)' g of an adjoint g (N, 6) (LQR tracking
        solution): m_ff = -R^-1 [B x] J^-1 g_w, perpendicular to B when R is isotropic.

        Parameters
        ----------
        B_T : array_like, shape (N, 3)
            Field [T].
        g : ndarray, shape (N, 6)
            The adjoint.

        Returns
        -------
        ndarray, shape (N, 3)
            Feed-forward dipole [A m^2].
        """
        G = input_matrix(np.atleast_2d(B_T), self.Jinv)
        return -np.einsum("ij,njk,nk->ni", self.Rinv, np.transpose(G, (0, 2, 1)), g)

    def P_at(self, u, t_s=0.0, offset_s=None):
        """P(u) (periodic, averaged) or P(t) (timevarying) by linear interpolation, (N, 6, 6).
        `offset_s` (N,): per-run start of the run on the design time axis (timevarying only;
        a run separated offset_s after the scenario's epoch and node passage).

        Parameters
        ----------
        u : array_like, shape (N,)
            Argument of latitude [rad] (periodic, averaged).
        t_s : float, optional
            Time [s] on the design time axis (timevarying).
        offset_s : array_like, shape (N,), optional
            Per-run start on the design time axis [s].

        Returns
        -------
        ndarray, shape (N, 6, 6)
            P.
        """
        if self.kind == "timevarying":
            if offset_s is None:
                s = np.full(np.shape(u), min(t_s / self.h, self.length - 1.0))
            else:
                s = np.minimum((t_s + np.asarray(offset_s, dtype=float)) / self.h,
                               self.length - 1.0)
            i0 = np.minimum(np.floor(s).astype(int), self.length - 2)
            f = (s - i0)[:, None, None]
            return (1 - f) * self.rows(self.table, i0) + f * self.rows(self.table, i0 + 1)
        m = self.table.shape[0]
        s = (np.mod(np.asarray(u, dtype=float), 2 * math.pi) / (2 * math.pi)) * m
        i0 = np.floor(s).astype(int) % m
        f = (s - np.floor(s))[:, None, None]
        return (1 - f) * self.table[i0] + f * self.table[(i0 + 1) % m]

    def dipole(self, B_T, x, u, t_s=0.0, offset_s=None):
        """The LQR dipole m = -R^-1 G(B)' P x.

        Parameters
        ----------
        B_T : array_like, shape (N, 3)
            Field [T].
        x : ndarray, shape (N, 6)
            State (a [rad], w_rel [rad/s]).
        u : array_like, shape (N,)
            Argument of latitude [rad].
        t_s : float, optional
            Time [s] on the design time axis (timevarying).
        offset_s : array_like, shape (N,), optional
            Per-run start on the design time axis [s].

        Returns
        -------
        ndarray, shape (N, 3)
            Dipole [A m^2].
        """
        G = input_matrix(np.atleast_2d(B_T), self.Jinv)
        Px = np.einsum("nij,nj->ni", self.P_at(u, t_s, offset_s), x)
        return -np.einsum("ij,njk,nk->ni", self.Rinv, np.transpose(G, (0, 2, 1)), Px)

