"""Three-axis magnetorquer attitude control with a leading run axis (ROS-agnostic core): the
`auto` controller (detumble -> acquire -> hold) and the paper's law (`paper`).

Modes of the `auto` controller (per run, switched with hysteresis and dwell times):

- DETUMBLE: B-dot, m = -k dB/dt, saturated by scaling (keeps the direction), until |omega|
  stays below `detumble.exit_rate_deg_s` (1 deg/s: the acquisition law damps the rest);
- ACQUIRE (`_acquire_dipole`), by default (`acquire.law: lqr_orbital`) the time-varying LQR
  of the acquisition weights evaluated in *orbital* axes (`lqr_dipole_in_orbital_axes`): there
  the field is the predicted one the Riccati design followed, whatever the attitude, so the gain
  that anticipates the field's sweep is right from any attitude, not only near the orbital
  frame; the dipole is scaled to the limit (direction kept). The earlier two-stage law stays
  selectable (`acquire.law: pd`): capture, a nonlinear quaternion PD on the rate *relative to
  the orbital frame* (A-1) and the shortest-rotation error, gains of the order of the orbit rate
  (kp = 1.5 n^2 J, kd = 2 n J, error clamped to 90 deg), m = B x T / |B|^2 scaled to the limit
  [Lovera & Astolfi 2004: almost globally stable for small enough gains; a projected PD much
  faster than the field's sweep |b'| rides along b and grows as s'' = |b'|^2 s, so its bandwidth
  is capped near the orbit rate]; then pull-in, below 20 deg and 0.03 deg/s, the acquisition LQR
  in body axes on the error clamped to 10 deg;
- HOLD: time-varying LQR (soft weights 3 deg / 0.02 deg/s / 0.15 A m^2: stiffer designs burst
  to 0.05 deg/s under the aerodynamic torque where the field is near the yaw axis), plus the
  on-board disturbance-torque estimate fed forward and the residual-dipole compensation.

Every law produces a dipole m [A m^2] in body axes; the torque is m x B [A, eq. (7)]. The
elementary laws are sat_controller.magnetic_laws, the LQR design (linear model A-2, A-3 and the
Riccati equations) sat_controller.lqr_design.

The paper's own single-channel law [A, eq. (14)-(15)] generalised to three axes,
P = B x T_des / |B|^2 with T_des = -(Kp e + Kd w_rel), is the `paper` mode.
"""
import math

import numpy as np

from sat_dynamics.attitude import cross, quat_rotate_inverse
from sat_dynamics.constants import EARTH_ROTATION_RAD_S
from sat_dynamics.environment import sun_direction_eci
from sat_dynamics.geometry import Facets
from sat_dynamics.plant import duration_s, semi_major_axis_m
from sat_dynamics.trajectory import epoch_offset_s

from .bdot import bdot_dipole, saturate_dipole
from .disturbance_model import (DisturbanceModelFit, FacetModelFit, adjoint_along_prediction,
                                facet_regressors, propagate_circular, regressors)
from .lqr_design import PeriodicGain
from .magnetic_laws import (ACQUIRE, BDOT, DEG, DETUMBLE, HOLD, MODE_NAMES, PAPER,
                            acquisition_torque, clamp_norm, dipole_for_torque,
                            gravity_gradient_estimate, lqr_dipole_in_orbital_axes,
                            measured_relative_state, mode_inputs, residual_compensation)
from .protocol import ControllerBase


class DisturbanceEstimator:
    """On-board estimate of the slowly varying disturbance torque (body axes) from the gyro:
    d_raw,k = J0 (w_k - w_{k-1}) / T - [m_{k-1} x B_{k-1} + T_gg,k-1 - w_{k-1} x J0 w_{k-1}],
    low-passed with time constant tau: d_k = d_{k-1} + (T / tau)(d_raw,k - d_{k-1}). Whatever the
    model does not know (aero, solar, body magnetism left after compensation, gravity-gradient
    error from the inertia spread) ends up in d; a constant gyro bias cancels in the difference.

    Parameters
    ----------
    n_runs : int
        Number of runs N.
    J : array_like, shape (3, 3)
        Nominal inertia J0 [kg m^2].
    period_s : float
        Control period T [s].
    tau_s : float
        Low-pass time constant tau [s].
    """

    def __init__(self, n_runs, J, period_s, tau_s):
        self.J = np.asarray(J, dtype=float)
        self.T = period_s
        self.alpha = min(1.0, period_s / tau_s)
        self.d = np.zeros((n_runs, 3))
        self._prev = None

    def update(self, w_meas, known_torque):
        """w_meas (N, 3) at tick k; known_torque (N, 3): the modelled torque of the tick that
        starts now (used at the next update).

        Parameters
        ----------
        w_meas : array_like, shape (N, 3)
            Measured body rate at tick k [rad/s].
        known_torque : array_like, shape (N, 3)
            Modelled torque of the tick that starts now [N m].

        Returns
        -------
        ndarray, shape (N, 3)
            The disturbance estimate d [N m], body axes.
        """
        w = np.atleast_2d(w_meas)
        if self._prev is not None:
            w0, tk = self._prev
            Jw0 = np.einsum("ij,nj->ni", self.J, w0)
            raw = np.einsum("ij,nj->ni", self.J, (w - w0) / self.T) - (tk - cross(w0, Jw0))
            self.d = self.d + self.alpha * (raw - self.d)
        self._prev = (w.copy(), np.array(known_torque, dtype=float))
        return self.d


# --------------------------------------------------------------------------- the controller
class AttitudeController(ControllerBase):
    """Mode logic + laws for N runs. `step(meas)` takes the tick's sensor samples as the messages
    carry them: magnetometer (N,3) [T], gyro (N,3) [rad/s], attitude (N,4) body->orbital,
    orbit_position (N,3) [m], orbit_velocity (N,3) [m/s]; returns the dipole (N,3) [A m^2].
    `mode` (N,) holds the mode codes after the step. A `Controller` (sat_controller.protocol):
    it drives no wheel and follows no attitude program.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (sat_controller.parameters).
    n_runs : int
        Number of runs N.
    time_offset_s : array_like, shape (N,), optional
        Each run's separation time after the epoch [s] (see __init__).
    run_parameters : sequence of dict, optional
        Each run's own parameters where the spacecraft's knowledge differs (see __init__).
    """

    mode_names = MODE_NAMES

    def __init__(self, p, n_runs, time_offset_s=None, run_parameters=None):
        """`time_offset_s` (n_runs,) [s], optional: run i separates time_offset_s[i] after the
        scenario's epoch (orbit phase u0 + n offset, Earth angle + w_E offset); the time-varying
        design is then made along the field from the epoch over the run plus the longest offset
        rounded up to whole orbits (so a run's result does not depend on the other runs stepped
        with it) and each run reads it from its own offset (the requirement Monte Carlo's random orbit
        phase). None: every run at the epoch (the node, the scenario as written).

        `run_parameters` (n_runs dicts), optional: each run's own parameters where they differ
        from p in what the spacecraft knows (its `epoch_utc`, the TLEs: the requirement Monte
        Carlo's per-run epochs); the time-varying design is then made per distinct run
        parameters along that run's on-board prediction, and the on-board Sun ephemeris of the
        model preview runs from each run's epoch. Laws and gains otherwise come from p."""
        self.p = p
        self.offset = None if time_offset_s is None else np.asarray(time_offset_s, dtype=float)
        self.n_runs = n_runs
        self.T = p["time.control_period_s"]
        self.limit = p["dipole_limit_Am2"]
        self.law = p["mode"]
        J0 = np.reshape(p["plant.inertia_kg_m2"], (3, 3)).astype(float)
        self.J = J0
        a = semi_major_axis_m(p)
        n = math.sqrt(p["earth.mu_m3_s2"] / a ** 3)
        incl = math.radians(p["orbit.inclination_deg"])
        self.bdot_gain = p["detumble.gain_Am2_s_per_T"]
        design_p, group = p, None
        self.sun_offset_s = None     # per-run epoch - p's epoch [s] (on-board Sun ephemeris)
        if run_parameters is not None:
            if len(run_parameters) != n_runs:
                raise ValueError(f"run_parameters: {len(run_parameters)} for {n_runs} runs")
            design_p, group = _design_groups(p, run_parameters)
            self.sun_offset_s = np.array([epoch_offset_s(p, q["epoch_utc"]) for q in run_parameters])
        self.model_preview = (self.law == "auto" and p["hold.feed_forward"] == "model_preview")
        if self.model_preview and p["lqr.kind"] != "timevarying":
            raise ValueError("hold.feed_forward: model_preview needs lqr.kind: timevarying")
        if self.law == "auto":
            kind = p["lqr.kind"]
            ens = None
            span = duration_s(p) + p["lqr.horizon_orbits"] * 2 * math.pi / n
            if self.offset is not None:
                # whole orbits, so that the design (and every run's result) does not depend on
                # which other runs share the controller: offsets within one orbit all give the
                # same table
                period = 2 * math.pi / n
                span = span + period * math.ceil(float(np.max(self.offset, initial=0.0)) / period)
            self.hold = PeriodicGain(J0, n, incl, a, p["hold.lqr_angle_deg"], p["hold.lqr_rate_deg_s"],
                                     p["hold.lqr_dipole_Am2"], kind=kind, B_table=ens, p=design_p, span_s=span,
                                     preview=(p["hold.feed_forward"] == "preview" and kind == "timevarying"),
                                     model_preview=self.model_preview, run_group=group)
            self.acquire = PeriodicGain(J0, n, incl, a, p["acquire.lqr_angle_deg"],
                                        p["acquire.lqr_rate_deg_s"], p["acquire.lqr_dipole_Am2"],
                                        kind=kind, B_table=ens, p=design_p, span_s=span, run_group=group)
        self.estimator = DisturbanceEstimator(n_runs, J0, self.T, p["estimator.tau_s"])
        # attitude-aware aerodynamic model (hold.model_preview_torques: facets): the spacecraft's own plates
        self.facets = None
        if self.model_preview and p["hold.model_preview_torques"] == "facets":
            self.facets = Facets.from_parameters(p)
            self.earth_rate = EARTH_ROTATION_RAD_S if p["earth.rotation"] else 0.0
        if self.model_preview:
            fit = FacetModelFit if self.facets is not None else DisturbanceModelFit
            self.fit = fit(n_runs, self.T, self.estimator.alpha, p["hold.model_preview_fit_tau_s"])
            self._g = None          # adjoint samples (N, K+1, 6) at table points k0 + 2 j
            self._g_k0 = None
            self._g_next_s = -math.inf
        self.comp = p["compensation.enabled"]
        self.m_res = np.asarray(p["compensation.residual_dipole_Am2"], dtype=float)
        self.K_ind = np.reshape(p["compensation.induced_Am2_per_T"], (3, 3)).astype(float)
        start = {"auto": DETUMBLE, "paper": PAPER}[self.law] if self.law != "bdot" else BDOT
        self.mode = np.full(n_runs, start, dtype=int)
        self._prevB = None
        self._timer = np.zeros(n_runs)  # time the current switch condition has held [s]
        self.pull_in = np.zeros(n_runs, dtype=bool)  # acquisition: LQR pull-in (else PD capture)
        self.last = {}

    @property
    def required_inputs(self):
        return mode_inputs(self.law)

    # ---- mode logic -------------------------------------------------------------------------
    def _switch(self, rate_norm, w_rel_norm, angle):
        """Hysteresis: a condition must hold for `*.dwell_s` before the mode moves forward;
        falling back is immediate on a wider threshold."""
        p = self.p
        m = self.mode
        fwd = np.zeros(self.n_runs, dtype=bool)
        fwd |= (m == DETUMBLE) & (rate_norm < p["detumble.exit_rate_deg_s"] * DEG)
        fwd |= (m == ACQUIRE) & (angle < p["hold.enter_angle_deg"] * DEG) & \
            (w_rel_norm < p["hold.enter_rate_deg_s"] * DEG)
        self._timer = np.where(fwd, self._timer + self.T, 0.0)
        dwell = np.where(m == DETUMBLE, p["detumble.dwell_s"], p["hold.dwell_s"])
        go = fwd & (self._timer >= dwell)
        new = np.where(go, m + 1, m)
        back_hold = (m == HOLD) & ((angle > p["hold.exit_angle_deg"] * DEG) |
                                   (w_rel_norm > p["hold.exit_rate_deg_s"] * DEG))
        back_det = ((m == ACQUIRE) | (m == HOLD)) & (w_rel_norm > p["detumble.enter_rate_deg_s"] * DEG)
        new = np.where(back_hold, ACQUIRE, new)
        new = np.where(back_det, DETUMBLE, new)
        self._timer = np.where(new != m, 0.0, self._timer)
        self.mode = new

    def _acquire_dipole(self, B, q, a, angle, w_rel, n, u, t_s):
        """Acquisition dipole (body axes) of `acquire.law`: `lqr_orbital` (default), the
        acquisition LQR in orbital axes (lqr_dipole_in_orbital_axes) on the unclamped bounded
        error a = 2 sign(q_w) q_v, scaled to `acquire.dipole_limit_Am2`; `lqr`, the same gain in
        body axes; `pd`, two stages per run with hysteresis on the principal angle: capture, the
        nonlinear quaternion PD `acquisition_torque` through m = B x T / |B|^2, scaled to the
        limit (direction kept); pull-in, once the angle is below `acquire.pull_in_angle_deg`
        and |w_rel| below `acquire.pull_in_rate_deg_s` (back to capture beyond 1.5x the
        angle): the body-axes LQR on the error clamped to `acquire.error_limit_deg`."""
        p = self.p
        if p["acquire.law"] == "lqr":
            return self.acquire.dipole(B, np.concatenate([a, w_rel], axis=1), u, t_s, self.offset)
        if p["acquire.law"] == "lqr_orbital":
            m = lqr_dipole_in_orbital_axes(self.acquire, q, B, a, w_rel, u, t_s, self.offset)
            return saturate_dipole(m, p["acquire.dipole_limit_Am2"], "scale")
        enter = (angle < p["acquire.pull_in_angle_deg"] * DEG) & \
            (np.linalg.norm(w_rel, axis=-1) < p["acquire.pull_in_rate_deg_s"] * DEG)
        leave = angle > 1.5 * p["acquire.pull_in_angle_deg"] * DEG
        self.pull_in = np.where(self.mode == ACQUIRE, (self.pull_in | enter) & ~leave, False)
        kp = (p["acquire.stiffness_per_orbit_rate2"] * n * n)[:, None]
        kd = (p["acquire.damping_per_orbit_rate"] * n)[:, None]
        a_cap = clamp_norm(a, p["acquire.capture_error_limit_deg"] * DEG)
        m_pd = saturate_dipole(dipole_for_torque(B, acquisition_torque(a_cap, w_rel, self.J, kp, kd)),
                               p["acquire.dipole_limit_Am2"], "scale")
        if not self.pull_in.any():
            return m_pd
        a_c = clamp_norm(a, p["acquire.error_limit_deg"] * DEG)
        m_lqr = self.acquire.dipole(B, np.concatenate([a_c, w_rel], axis=1), u, t_s, self.offset)
        return np.where(self.pull_in[:, None], m_lqr, m_pd)

    # ---- model-based disturbance preview (hold.feed_forward: model_preview) ----------------
    def _tick_regressors(self, q, t_s, meas):
        """Regressors of this tick: phi (N, 5) with the Sun in body axes from the attitude
        measurement, or with hold.model_preview_torques facets psi (N, 3, 4) at the measured
        attitude and psi(q) - psi(hold) for the attitude-dependent feed-forward."""
        r = np.atleast_2d(meas["orbit_position"]).astype(float)
        v = np.atleast_2d(meas["orbit_velocity"]).astype(float)
        s = np.broadcast_to(sun_direction_eci(self.p["epoch_utc"], self._sun_time(t_s)), r.shape)
        phi = regressors(r, v, s)
        if self.facets is not None:
            psi, _ = facet_regressors(self.facets, phi, q, r, v, self.earth_rate)
            psi_hold, _ = facet_regressors(self.facets, phi, None, r, v, self.earth_rate)
            return psi, psi - psi_hold
        phi[:, 2:] = quat_rotate_inverse(q, np.ascontiguousarray(phi[:, 2:])).reshape(-1, 3)
        return phi, None

    def _facet_attitude_torque(self, delta):
        """The attitude-dependent part of the fitted facet model, C . (psi(q) - psi(hold)) per
        axis (N, 3) [N m] (sat_controller.disturbance_model, attitude-aware facets)."""
        return np.einsum("nik,nik->ni", self.fit.coefficients(), delta)

    def _sun_time(self, t):
        """Time since p's epoch of each run's time t (scalar or (N, L)) for the on-board Sun."""
        if self.sun_offset_s is None:
            return t
        o = self.sun_offset_s
        return t + (o[:, None] if np.ndim(t) == 2 else o)

    def _design_index(self, t_s):
        o = np.zeros(self.n_runs) if self.offset is None else self.offset
        return (t_s + o) / self.hold.h

    def _model_preview_dipole(self, B, ff_instant, t_s, meas):
        """m_ff = -R^-1 G(B)' g(t), g the adjoint of the LQR tracking problem integrated backwards
        over `hold.model_preview_horizon_s` along the predicted field and the on-board model
        prediction of d(t) (sat_controller.disturbance_model), recomputed at the multiples of
        `hold.model_preview_period_s` of the run time (and at the first call); runs whose fit holds less than
        `hold.model_preview_min_fit_s` of hold data use the instantaneous feed-forward, or with
        `hold.model_preview_before_fit: held_estimate` the same preview of the estimate held
        constant over the horizon (at the last recomputation)."""
        p = self.p
        hold = self.hold
        if self._g is None or t_s >= self._g_next_s:
            K = int(math.ceil(p["hold.model_preview_horizon_s"] / (2 * hold.h)))
            k0 = np.floor(self._design_index(t_s)).astype(int)
            dt = (k0[:, None] + np.arange(2 * K + 1)[None]) * hold.h - \
                (self._design_index(t_s) * hold.h)[:, None]
            r, v = propagate_circular(meas["orbit_position"], meas["orbit_velocity"], dt)
            sun = sun_direction_eci(p["epoch_utc"], self._sun_time(t_s + dt))
            phi = regressors(r, v, sun)
            if self.facets is None:
                d_pred = np.einsum("nij,nlj->nli", self.fit.coefficients(), phi)
            else:   # the hold: body axes = orbital axes
                psi, _ = facet_regressors(self.facets, phi, None, r, v, self.earth_rate)
                d_pred = np.einsum("nik,nlik->nli", self.fit.coefficients(), psi)
            if p["hold.model_preview_before_fit"] == "held_estimate":
                # runs whose fit is not ready: the estimate held over the horizon
                ready = self.fit.fitted_s >= p["hold.model_preview_min_fit_s"]
                d_pred = np.where(ready[:, None, None], d_pred, self.estimator.d[:, None, :])
            self._g = adjoint_along_prediction(hold.adjoint_M, hold.adjoint_N, k0, d_pred, 2 * hold.h,
                                               group=hold.group)
            self._g_k0 = k0
            # on a fixed time grid, not from the first call (the first tick any run of the
            # batch is in hold), so that no run's result depends on the other runs stepped with
            # it; a run uses g only once its fit is ready, well after its first grid point
            period = p["hold.model_preview_period_s"]
            self._g_next_s = (math.floor(t_s / period) + 1.0) * period
        s = np.clip((self._design_index(t_s) - self._g_k0) / 2.0, 0.0, self._g.shape[1] - 1.0)
        j0 = np.minimum(np.floor(s).astype(int), self._g.shape[1] - 2)
        f = (s - j0)[:, None]
        rows = np.arange(self.n_runs)
        g = (1 - f) * self._g[rows, j0] + f * self._g[rows, j0 + 1]
        if p["hold.model_preview_before_fit"] == "held_estimate":
            return hold.adjoint_dipole(B, g)
        ready = self.fit.fitted_s >= p["hold.model_preview_min_fit_s"]
        return np.where(ready[:, None], hold.adjoint_dipole(B, g), ff_instant)

    def step_measurements(self, meas):
        """The `Controller` tick (sat_controller.protocol): `step`.

        Parameters
        ----------
        meas : Mapping[str, ndarray]
            The tick's samples (sat_common.records.Measurements).

        Returns
        -------
        ndarray, shape (N, 3)
            Dipole [A m^2], body axes.
        """
        return self.step(meas)

    def step(self, meas):
        """One control tick: mode switching (mode auto), then the law of every run's mode (B-dot
        detumble, acquisition PD, LQR/paper hold with residual compensation and the disturbance
        feed-forward), saturated to the dipole limit.

        Parameters
        ----------
        meas : Mapping[str, ndarray]
            "t_s" [s], "magnetometer" (N, 3) [T], "gyro" (N, 3) [rad/s], "attitude" (N, 4)
            body -> orbital, "orbit_position" (N, 3) [m], "orbit_velocity" (N, 3) [m/s].

        Returns
        -------
        ndarray, shape (N, 3)
            Dipole [A m^2] held over the tick; `mode` holds the modes after it.
        """
        t_s = float(meas.get("t_s", 0.0))
        B, w, q, n, u, a, angle, w_rel = measured_relative_state(meas)
        if self.law == "auto":
            self._switch(np.linalg.norm(w, axis=-1), np.linalg.norm(w_rel, axis=-1), angle)
        mode = self.mode
        comp = residual_compensation(B, self.m_res, self.K_ind) if self.comp else np.zeros_like(B)
        m = np.zeros_like(B)
        det = mode == DETUMBLE
        if det.any():
            m_b = np.zeros_like(B) if self._prevB is None else bdot_dipole(B, self._prevB, self.T,
                                                                        self.bdot_gain)
            m = np.where(det[:, None], m_b, m)
        x = np.concatenate([a, w_rel], axis=1)
        d_hat = self.estimator.d
        facet_delta = None
        if self.model_preview:
            phi, facet_delta = self._tick_regressors(q, t_s, meas)
        ff = dipole_for_torque(B, -d_hat) if self.p["estimator.feed_forward"] else np.zeros_like(B)
        if (mode == ACQUIRE).any():
            m_a = self._acquire_dipole(B, q, a, angle, w_rel, n, u, t_s)
            m_a = m_a + ff * self.p["acquire.feed_forward_fraction"]
            m = np.where((mode == ACQUIRE)[:, None], m_a, m)
        if (mode == HOLD).any():
            if self.hold.preview_table is not None and self.p["estimator.feed_forward"]:
                ff_h = self.hold.preview_dipole(B, d_hat, t_s, self.offset)
            elif self.model_preview and self.p["estimator.feed_forward"]:
                ff_h = self._model_preview_dipole(B, ff, t_s, meas)
            else:
                ff_h = ff
            m_h = self.hold.dipole(B, x, u, t_s, self.offset) + ff_h
            if facet_delta is not None and self.p["hold.model_preview_attitude_feed_forward"]:
                ready = self.fit.fitted_s >= self.p["hold.model_preview_min_fit_s"]
                m_att = dipole_for_torque(B, -self._facet_attitude_torque(facet_delta))
                m_h = m_h + np.where(ready[:, None], m_att, 0.0)
            m = np.where((mode == HOLD)[:, None], m_h, m)
        if (mode == PAPER).any():
            t_des = -(self.p["paper.kp_Nm_per_rad"] * a + self.p["paper.kd_Nms_per_rad"] * w_rel)
            m = np.where((mode == PAPER)[:, None], dipole_for_torque(B, t_des), m)
        if self.model_preview:   # accumulated in hold only
            self.fit.update(phi, d_hat, self.mode == HOLD)
        m = saturate_dipole(m + comp, self.limit, self.p["saturation"])
        # modelled torque of the tick starting now, for the estimator's next update
        known = cross(m - comp, B) + gravity_gradient_estimate(q, self.J, n)
        self.estimator.update(w, known)
        self._prevB = B
        self.last = {"u": u, "angle": angle, "w_rel": w_rel, "d_hat": self.estimator.d.copy()}
        return m


def _design_groups(p, run_parameters):
    """Distinct run parameters (what differs from p) -> (list of G parameter dicts, run -> group
    index (N,)), in order of first appearance."""
    keys, groups, index = {}, [], []
    for q in run_parameters:
        key = tuple(sorted((k, repr(v)) for k, v in q.items() if k not in p or p[k] != v))
        if key not in keys:
            keys[key] = len(groups)
            groups.append(q)
        index.append(keys[key])
    return groups, np.array(index, dtype=int)

