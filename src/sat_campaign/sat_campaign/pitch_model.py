"""The paper's linearised single-channel pitch model [A, eqs. (13)-(18)], vectorised over runs.

Equations, with every reading of spec sec. 10.3 a named option of `PitchOptions`:

    I_y d(omega_y)/dt = -(M_u + M_G + M_a + M_c + M_k),   d(theta)/dt = omega_y - omega_0   (13)
    A_y = K1 theta_m + K2 thetadot_m                                                     (14)
    M_u = -(K_y / B^2) A_y (B_x^2 +- B_z^2)                                               (15)
    M_G = s_G 3 omega_0^2 (I_z - I_x) sin(theta) cos(theta)                               (16)
    M_k = M_z^MPZ B_x - M_x^MPZ B_z  (17)-(18), or the printed constant

- `field_factor` (A-15): "plus" (default; the cross-product law P = (B_meas x L) / |B_meas|^2,
  L = (0, -K_y A_y, 0), M_u = (P x B_true)_y, so (B_x^2 + B_z^2)) or "minus_as_printed"
  (M_u = c (B_x,m B_x - B_z,m B_z), the printed (B_x^2 - B_z^2) with the same c = L_y / B_m^2).
- `gg_sign` (A-16): "textbook" (default, s_G = -1: restoring for I_x > I_z) or "as_printed" (+1).
- `units` (A-14, spec 10.3 (e)): "SI" (default; inertias, torques and K_y times g0) or "MKGSS"
  (exactly as printed, kgf m s^2 and kgf m; (18) converted from N m). Both give the same theta(t).
- `theta_unit` (A-14): "rad" (default) or "deg" (theta and thetadot in degrees in (14)).
- `saturation` (A-18): clip |c| <= P_max / max(|B_x,m|, |B_z,m|) (P = c (-B_z, 0, B_x), the
  uniform scaling of P to max |P_i| <= 10 A m^2); False: the unlimited law.
- `wrap` (A-19): wrap theta_m to (-pi, pi] before (14).
- `body_torque` (A-20): "constant" (default, the printed 1.6e-6 kgf m) or "formula" ((17)-(18)
  with the true field in tesla (A-17), giving N m).
- `orbit_error` (A-21, cases 9-10): "environment" (default: r and i of the field (10) and
  omega_0 = sqrt(mu / r^3) everywhere) or "onboard" (truth unchanged; the controller's omega_0 is
  sqrt(mu / (r + dr)^3); di then enters nowhere).

Field (10) with A(theta) of A-3 (a13 = -sin theta): B_x = cos(th) B_x0 - sin(th) B_z0, B_y = B_y0,
B_z = sin(th) B_x0 + cos(th) B_z0; u = u0 + omega_0 t (A-9); mu_H / r^3 = 0.3 79.6 (R_E / r)^3 A/m
(A-7, A-8). Fixed-step RK4 (A-13); the control law is evaluated at every RK4 stage (the model is an
ODE). The steady-state window (A-13) starts at `window_start_s` (250 min) and ends with the run
(10 orbits by default). Per run, the kernel accumulates max|x|, sum x, sum x^2 over the window's
step samples of theta (wrapped) and thetadot = omega_y - omega_0, and the last time |theta| > 5 deg
or |thetadot| > 0.01 deg/s (R1, R2, A-1) for R3.
"""
from dataclasses import asdict, dataclass
import math

import numpy as np
from numba import njit

from sat_common.requirement import REQUIREMENT

from .factors import PITCH_FACTORS

G0 = 9.80665
DEG = math.pi / 180.0
MU0 = 1.256637e-6                  # [A, sec. 6]
MU_EARTH = 0.3986e15               # [A, sec. 4.2]
R_EARTH = 6371.0e3
B_SURFACE_T = MU0 * 0.3 * 79.6     # mu0 * 0.3 Oe * 79.6 (A/m per Oe)


@dataclass(frozen=True)
class PitchData:
    """The simulation data of spec sec. 10.2, as printed (MKGSS: kgf m s^2, kgf m).

    Parameters
    ----------
    I_x, I_y, I_z : float
        Principal moments [kgf m s^2] ((13), (16)).
    K_y : float
        Gain of the control torque (15) [kgf m per unit of A_y] (times g0 in SI units).
    K_1 : float
        Gain of theta in (14) [1/rad, or 1/deg with theta_unit deg].
    K_2 : float
        Gain of thetadot in (14) [s/rad].
    theta0_deg : float
        Initial pitch angle [deg].
    thetadot0_deg_s : float
        Initial pitch rate [deg/s].
    omega0_deg_s : float
        Orbit rate omega_0 [deg/s].
    M_a : float
        Aerodynamic torque M_y^a [kgf m].
    M_c : float
        Solar-pressure torque M_y^c [kgf m].
    M_k : float
        Body-magnetism torque M_k [kgf m] (the printed constant, A-20).
    dipole_limit_Am2 : float
        Magnetorquer limit P_max [A m^2] (A-18).
    inclination_deg : float
        Orbit inclination [deg] (A-10).
    u0_deg : float
        Argument of latitude at t = 0 [deg] (A-9).
    """
    I_x: float = 1.443
    I_y: float = 1.550
    I_z: float = 1.270
    K_y: float = -0.1
    K_1: float = 0.005
    K_2: float = 1.0
    theta0_deg: float = 30.0
    thetadot0_deg_s: float = 4.0
    omega0_deg_s: float = 0.0612
    M_a: float = 2.4e-7
    M_c: float = 5.2e-7
    M_k: float = 1.6e-6
    dipole_limit_Am2: float = 10.0
    inclination_deg: float = 98.0
    u0_deg: float = 0.0


@dataclass(frozen=True)
class PitchOptions:
    """The readings of spec sec. 10.3 as options of the pitch model (see the module docstring).

    Parameters
    ----------
    field_factor : {"plus", "minus_as_printed"}
        Field factor of (15) (A-15).
    gg_sign : {"textbook", "as_printed"}
        Sign of the gravity gradient (16) (A-16).
    units : {"SI", "MKGSS"}
        Model units (A-14).
    theta_unit : {"rad", "deg"}
        Unit of theta and thetadot in (14) (A-14).
    saturation : bool
        Clip the dipole to P_max (A-18).
    wrap : bool
        Wrap theta_m to (-pi, pi] before (14) (A-19).
    body_torque : {"constant", "formula"}
        Body-magnetism torque: the printed constant or (17)-(18) (A-20).
    orbit_error : {"environment", "onboard"}
        Where the orbit factors dr, di enter (A-21).
    dt_s : float
        RK4 step [s] (A-13).
    orbits : float
        Run length [orbits] (A-13).
    window_start_s : float
        Start of the steady-state window [s] (A-13: 250 min, R3).
    """

    field_factor: str = "plus"
    gg_sign: str = "textbook"
    units: str = "SI"
    theta_unit: str = "rad"
    saturation: bool = True
    wrap: bool = True
    body_torque: str = "constant"
    orbit_error: str = "environment"
    dt_s: float = 0.5
    orbits: float = 10.0
    window_start_s: float = REQUIREMENT["acquisition_s"]    # 250 min (R3)

    def check(self):
        """Validate the options (ValueError naming the option) against their choices and the
        simulation's physical ranges.

        Returns
        -------
        PitchOptions
            self.
        """
        choices = {"field_factor": ("plus", "minus_as_printed"), "gg_sign": ("textbook", "as_printed"),
                   "units": ("SI", "MKGSS"), "theta_unit": ("rad", "deg"),
                   "body_torque": ("constant", "formula"), "orbit_error": ("environment", "onboard")}
        for k, allowed in choices.items():
            if getattr(self, k) not in allowed:
                raise ValueError(f"pitch option {k}={getattr(self, k)!r}: choose from {', '.join(allowed)}")
        if not self.dt_s > 0 or not self.orbits > 0 or self.window_start_s < 0:
            raise ValueError("pitch options: dt_s and orbits must be > 0, window_start_s >= 0")
        # the physical ranges of the three-axis parameters (sat_common.shared_parameters)
        from sat_common.shared_parameters import MAX_DURATION_S, MAX_ORBITS, STEP_RANGE_S
        if not STEP_RANGE_S[0] <= self.dt_s <= STEP_RANGE_S[1]:
            raise ValueError(f"pitch options: dt_s must be in [{STEP_RANGE_S[0]:g}, {STEP_RANGE_S[1]:g}] s")
        if not self.orbits <= MAX_ORBITS or not self.window_start_s <= MAX_DURATION_S:
            raise ValueError(f"pitch options: orbits must be <= {MAX_ORBITS:g}, window_start_s "
                             f"<= {MAX_DURATION_S:g} s")
        return self

    def as_dict(self):
        """The options as a dict.

        Returns
        -------
        dict
            {field: value}.
        """
        return asdict(self)


# parameter columns of the kernel
_IX, _IY, _IZ, _MA, _MC, _MK, _EBX, _EBY, _EBZ, _R, _INC, _DTH, _DOM, _W0T, _W0E, _KY, _K1, _K2, \
    _TH0, _OM0, _NP = range(21)


def run_parameters(deltas, data=PitchData(), options=PitchOptions()):
    """Kernel parameter rows for factor deltas in the units of PITCH_FACTORS.

    Parameters
    ----------
    deltas : array_like, shape (N, 12)
        Each run's factor deltas (PITCH_FACTORS order and units).
    data : PitchData, optional
        The model data.
    options : PitchOptions, optional
        The readings.

    Returns
    -------
    ndarray, shape (N, _NP)
        One kernel parameter row per run.
    """
    d = np.atleast_2d(np.asarray(deltas, dtype=float))
    if d.shape[1] != len(PITCH_FACTORS):
        raise ValueError(f"pitch deltas need {len(PITCH_FACTORS)} columns, got {d.shape[1]}")
    n = d.shape[0]
    s = G0 if options.units == "SI" else 1.0       # model unit per printed (MKGSS) unit
    w0 = data.omega0_deg_s * DEG
    r_nom = (MU_EARTH / w0 ** 2) ** (1.0 / 3.0)
    P = np.zeros((n, _NP))
    P[:, _IX] = data.I_x * s * (1 + d[:, 0])
    P[:, _IY] = data.I_y * s * (1 + d[:, 1])
    P[:, _IZ] = data.I_z * s * (1 + d[:, 2])
    P[:, _MA] = data.M_a * s * (1 + d[:, 3])
    P[:, _MC] = data.M_c * s * (1 + d[:, 4])
    P[:, _MK] = data.M_k * s
    P[:, _EBX:_EBZ + 1] = d[:, 5:8]
    if options.orbit_error == "environment":
        r_true = r_nom + d[:, 8]
        P[:, _R] = r_true
        P[:, _INC] = (data.inclination_deg + d[:, 9]) * DEG
        P[:, _W0T] = np.where(d[:, 8] == 0, w0, np.sqrt(MU_EARTH / r_true ** 3))
        P[:, _W0E] = P[:, _W0T]
    else:
        P[:, _R] = r_nom
        P[:, _INC] = data.inclination_deg * DEG
        P[:, _W0T] = w0
        P[:, _W0E] = np.where(d[:, 8] == 0, w0, np.sqrt(MU_EARTH / (r_nom + d[:, 8]) ** 3))
    P[:, _DTH] = d[:, 10] * DEG
    P[:, _DOM] = d[:, 11] * DEG
    P[:, _KY] = data.K_y * s
    P[:, _K1] = data.K_1
    P[:, _K2] = data.K_2
    P[:, _TH0] = data.theta0_deg * DEG
    P[:, _OM0] = data.thetadot0_deg_s * DEG + P[:, _W0T]
    return P


@njit(cache=True, nogil=True)
def _rhs(t, th, om, p, tu, plim, plus, s_gg, formula, wrap, ang, u0):
    w0 = p[_W0T]
    u = u0 + w0 * t
    b0 = B_SURFACE_T * (R_EARTH / p[_R]) ** 3
    si = math.sin(p[_INC])
    bx0 = b0 * si * math.cos(u)
    by0 = b0 * math.cos(p[_INC])
    bz0 = -2.0 * b0 * si * math.sin(u)
    c, s = math.cos(th), math.sin(th)
    bx = c * bx0 - s * bz0
    by = by0
    bz = s * bx0 + c * bz0
    bxm = (1.0 + p[_EBX]) * bx
    bym = (1.0 + p[_EBY]) * by
    bzm = (1.0 + p[_EBZ]) * bz
    thm = th + p[_DTH]
    if wrap:
        thm = math.atan2(math.sin(thm), math.cos(thm))
    thdm = om + p[_DOM] - p[_W0E]
    a_y = p[_K1] * thm * ang + p[_K2] * thdm * ang                       # (14)
    b2 = bxm * bxm + bym * bym + bzm * bzm
    k = -p[_KY] * a_y / b2                                               # c = L_y / |B_m|^2
    if plim > 0.0:
        bmax = max(abs(bxm), abs(bzm))
        if bmax > 0.0:
            kmax = plim / bmax
            k = min(max(k, -kmax), kmax)
    if plus:
        m_u = k * (bxm * bx + bzm * bz)                                  # (15), A-15 "plus"
    else:
        m_u = k * (bxm * bx - bzm * bz)                                  # (15) as printed
    m_g = s_gg * 3.0 * w0 * w0 * (p[_IZ] - p[_IX]) * s * c              # (16), A-16
    if formula:                                                          # (17)-(18), A-17
        mx = 0.3 + 7000.0 * bx + 700.0 * by + 700.0 * bz
        mz = 0.3 + 700.0 * bx + 700.0 * by + 7000.0 * bz
        m_k = (mz * bx - mx * bz) / tu
    else:
        m_k = p[_MK]
    dom = -(m_u + m_g + p[_MA] + p[_MC] + m_k) / p[_IY]                 # (13)
    return om - w0, dom


@njit(cache=True, nogil=True)
def _simulate(P, n_steps, dt, win0, tu, plim, plus, s_gg, formula, wrap, ang, u0, th_lim, rate_lim,
              rec_every, rec):
    n = P.shape[0]
    out = np.zeros((n, 11))
    h2 = 0.5 * dt
    for i in range(n):
        p = P[i]
        th = p[_TH0]
        om = p[_OM0]
        w0 = p[_W0T]
        mth, s1t, s2t, mrt, s1r, s2r, cnt = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        last_bad = -1
        if rec_every > 0:
            rec[i, 0, 0] = math.atan2(math.sin(th), math.cos(th))
            rec[i, 0, 1] = om - w0
        for j in range(n_steps):
            t = j * dt
            k1t, k1o = _rhs(t, th, om, p, tu, plim, plus, s_gg, formula, wrap, ang, u0)
            k2t, k2o = _rhs(t + h2, th + h2 * k1t, om + h2 * k1o, p, tu, plim, plus, s_gg, formula, wrap, ang, u0)
            k3t, k3o = _rhs(t + h2, th + h2 * k2t, om + h2 * k2o, p, tu, plim, plus, s_gg, formula, wrap, ang, u0)
            k4t, k4o = _rhs(t + dt, th + dt * k3t, om + dt * k3o, p, tu, plim, plus, s_gg, formula, wrap, ang, u0)
            th += dt / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t)
            om += dt / 6.0 * (k1o + 2.0 * k2o + 2.0 * k3o + k4o)
            thw = math.atan2(math.sin(th), math.cos(th))
            rate = om - w0
            if abs(thw) > th_lim or abs(rate) > rate_lim:
                last_bad = j
            if j + 1 >= win0:
                a = abs(thw)
                if a > mth:
                    mth = a
                s1t += thw
                s2t += thw * thw
                a = abs(rate)
                if a > mrt:
                    mrt = a
                s1r += rate
                s2r += rate * rate
                cnt += 1.0
            if rec_every > 0 and (j + 1) % rec_every == 0:
                rec[i, (j + 1) // rec_every, 0] = thw
                rec[i, (j + 1) // rec_every, 1] = rate
        out[i, 0], out[i, 1], out[i, 2] = mth, s1t, s2t
        out[i, 3], out[i, 4], out[i, 5] = mrt, s1r, s2r
        out[i, 6] = cnt
        out[i, 7] = (last_bad + 1) * dt if last_bad < n_steps - 1 else np.inf
        out[i, 8] = th
        out[i, 9] = om
        out[i, 10] = w0
    return out


def n_steps_of(data, options):
    """Number of RK4 steps of a run: `options.orbits` orbits of period 2 pi / omega_0.

    Parameters
    ----------
    data : PitchData
        The model data (omega0_deg_s).
    options : PitchOptions
        The options (orbits, dt_s).

    Returns
    -------
    int
        Steps.
    """
    period = 2.0 * math.pi / (data.omega0_deg_s * DEG)
    return int(round(options.orbits * period / options.dt_s))


def simulate(deltas, data=PitchData(), options=PitchOptions(), record_every=0):
    """Run the pitch model for each row of factor deltas (N, 12). Returns a dict of per-run
    arrays: theta_* [rad] and rate_* [rad/s] window moments (max_abs, s1, s2), n_window,
    settle_s (R3: time from which |theta| <= 5 deg and |thetadot| <= 0.01 deg/s for good; inf if
    never), theta_end, omega_end, omega0; with record_every > 0 also t_s and the (N, K, 2) record
    of (theta wrapped, thetadot).

    Parameters
    ----------
    deltas : array_like, shape (N, 12)
        Factor deltas (`run_parameters`).
    data : PitchData, optional
        The model data.
    options : PitchOptions, optional
        The readings.
    record_every : int, optional
        Record every this many steps (0: no record).

    Returns
    -------
    dict
        The per-run arrays (N,) above, and t_s, record with a record.
    """
    options.check()
    P = np.ascontiguousarray(run_parameters(deltas, data, options))
    n_steps = n_steps_of(data, options)
    dt = float(options.dt_s)
    win0 = int(math.ceil(options.window_start_s / dt - 1e-9))
    tu = 1.0 if options.units == "SI" else G0          # N m per model torque unit
    plim = data.dipole_limit_Am2 / tu if options.saturation else 0.0
    ang = 1.0 if options.theta_unit == "rad" else 1.0 / DEG
    nrec = n_steps // record_every + 1 if record_every > 0 else 1
    rec = np.zeros((P.shape[0], nrec, 2))
    out = _simulate(P, n_steps, dt, win0, tu, plim, options.field_factor == "plus",
                    -1.0 if options.gg_sign == "textbook" else 1.0, options.body_torque == "formula",
                    bool(options.wrap), ang, data.u0_deg * DEG, 5.0 * DEG, 0.01 * DEG,
                    int(record_every), rec)
    res = {"theta_max_abs": out[:, 0], "theta_s1": out[:, 1], "theta_s2": out[:, 2],
           "rate_max_abs": out[:, 3], "rate_s1": out[:, 4], "rate_s2": out[:, 5],
           "n_window": out[:, 6], "settle_s": out[:, 7], "theta_end": out[:, 8],
           "omega_end": out[:, 9], "omega0": out[:, 10], "n_steps": n_steps}
    if record_every > 0:
        res["t_s"] = np.arange(nrec) * record_every * dt
        res["record"] = rec
    return res
