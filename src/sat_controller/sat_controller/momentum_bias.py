"""Momentum-bias attitude control: one pitch wheel (body +y) plus three magnetorquers, the
classic small-satellite Earth-pointing scheme (issue 7; docs/wheels.md derives the sizing).

Laws (body axes; measurements only: magnetometer B, gyro w, attitude q body->orbital, orbit
knowledge for the mean motion n, wheel momentum h from the tachometer and the gyro):

- momentum error E = J0 w_rel + (h - h0) a - h0 (Y - (Y . a) a), with J0 the nominal inertia,
  a = +y the wheel axis, Y the orbit normal in body axes (from the attitude measurement) and
  w_rel the rate relative to the orbital frame. Near the hold E = H - H* with H = J0 w + a h
  the total momentum and H* = (J0 n + h0) Y its value at rest in the orbital frame (constant in
  ECI); away from it E differs from H - H* in the alignment term, which is the part of h0 Y
  perpendicular to the wheel axis: it precesses the momentum onto the orbit normal and vanishes
  (unstably) with the body upside down, where the plain H - H* servo has a spurious equilibrium
  (body flipped, spinning at -2.2 deg/s against the wheel: same total momentum; seen in trials);
- magnetic torque demand T = -k_H E - k_n (w_rel,x, 0, w_rel,z): rate damping (detumbling),
  momentum management of the wheel (the y component), precession control of the roll/yaw axis
  (stiffness k_H h0 on top of the gyroscopic n h0) and nutation damping (the nutation frequency
  is h0 / sqrt(Ix Iz)); dipole m = B x T / |B|^2 [A, eq. (14)-(15) in three axes] (the part of T
  along B is unavailable at the instant; the orbit turns B), minus the estimated body
  magnetism [A, eq. (4)] when compensation.enabled, saturated at dipole_limit_Am2;
- wheel motor torque: DETUMBLE and ALIGN: speed loop u = -(h - h0) / tau (spin-up, then the
  wheel is a gyro of fixed momentum h0 along body +y, which the momentum servo and the
  nutation damping line up with the orbit normal); PITCH (ACQUIRE/HOLD): pitch PD
  u = Iy kd (w_rel,y - r_cmd), r_cmd = -clip(kp/kd theta, +-r_max), theta = pitch error
  (the y component of the bounded error 2 sign(q_w) q_v), kp = wp^2, kd = 2 zeta wp;
  body J w_dot = ... - a u, so w_rel,y' = -kd w_rel,y - kp theta in the linear region.

Modes (codes as sat_controller.magnetic_laws, plus ALIGN = 5): DETUMBLE (0) -> ALIGN (5)
once |H - H*| / |H*| < bias.acquire_ratio for bias.dwell_s (back when it exceeds
bias.detumble_ratio); ALIGN -> ACQUIRE (1, the wheel takes the pitch) once the wheel axis is
within bias.pitch_capture_deg of the orbit normal and the roll/yaw rates relative to the
orbital frame are below bias.pitch_capture_rate_deg_s (back beyond twice the angle); HOLD (2) is
ACQUIRE inside +-5 deg and 0.01 deg/s (a label: same laws). The pitch loop must not start
before the wheel axis is up: with the body upside down it would drive h through zero to -h0,
an equilibrium of the same total momentum with the body flipped (seen in the first trials).
"""
import math

import numpy as np

from sat_dynamics.attitude import cross, quat_rotate_inverse
from sat_dynamics.wheels import WheelSet

from .bdot import saturate_dipole
from .magnetic_laws import (ACQUIRE, DETUMBLE, HOLD, MODE_NAMES, dipole_for_torque,
                            measured_relative_state, residual_compensation)
from .protocol import ControllerBase

DEG = math.pi / 180.0
ALIGN = 5


class MomentumBiasController(ControllerBase):
    """`momentum_bias` for N runs (see the module): a `Controller` (sat_controller.protocol)
    that sets `wheel_torque` (N, 1) [N m] every step and follows no attitude program.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (sat_controller.parameters; bias.*, wheels.*
        with configuration pitch_bias, else ValueError).
    n_runs : int
        Number of runs N.
    time_offset_s : array_like, shape (N,), optional
        Each run's separation time after the epoch [s]; accepted and unused (see __init__).
    run_parameters : sequence of dict, optional
        Each run's own parameters; accepted and unused (see __init__).
    """

    mode_names = {**MODE_NAMES, ALIGN: "align"}

    def __init__(self, p, n_runs, time_offset_s=None, run_parameters=None):
        """The law of parameters `p` (sat_controller.parameters) for `n_runs` runs.

        `time_offset_s` (n_runs,) [s] and `run_parameters` (n_runs dicts), optional: each run's
        separation time after the scenario's epoch and its own epoch / TLE (the requirement
        Monte Carlo's random orbit phase and per-run epochs, as AttitudeController takes them).
        Accepted and left unused: every input of this law is a measurement of the tick
        (magnetometer, gyro, attitude, orbit knowledge for the orbit normal and the mean motion,
        tachometer) and none of its parameters depends on the epoch, so it carries no
        prediction along time (no field model, no orbit of its own, no design table) that a
        run's epoch or time offset would move. Raises ValueError when their length is not
        n_runs."""
        for name, per_run in (("time_offset_s", time_offset_s), ("run_parameters", run_parameters)):
            if per_run is not None and len(per_run) != n_runs:
                raise ValueError(f"{name}: {len(per_run)} for {n_runs} runs")
        self.p = p
        self.n_runs = n_runs
        self.wheels = WheelSet.from_parameters(p)
        if self.wheels.configuration != "pitch_bias":
            raise ValueError("controller mode momentum_bias needs wheels.configuration: pitch_bias "
                             f"(got {self.wheels.configuration})")
        self.T = p["time.control_period_s"]
        self.J0 = np.reshape(p["plant.inertia_kg_m2"], (3, 3)).astype(float)
        self.h0 = p["bias.momentum_Nms"]
        self.kH = p["bias.momentum_gain_per_s"]
        self.kn = p["bias.nutation_gain_Nms"]
        wp = p["bias.pitch_bandwidth_rad_s"]
        self.kp = wp * wp
        self.kd = 2.0 * p["bias.pitch_damping"] * wp
        self.rmax = p["bias.pitch_rate_limit_deg_s"] * DEG
        self.limit = p["dipole_limit_Am2"]
        self.comp = p["compensation.enabled"]
        self.m_res = np.asarray(p["compensation.residual_dipole_Am2"], dtype=float)
        self.K_ind = np.reshape(p["compensation.induced_Am2_per_T"], (3, 3)).astype(float)
        self.mode = np.full(n_runs, DETUMBLE, dtype=int)
        self._timer = np.zeros(n_runs)
        self.wheel_torque = np.zeros((n_runs, 1))
        self.last = {}

    required_inputs = ("/sensors/magnetometer", "/sensors/gyro", "/sensors/attitude",
                       "/sensors/orbit", "/sensors/wheels")

    def target_momentum(self, q_bo, n):
        """The target momentum and the orbit normal in body axes.

        Parameters
        ----------
        q_bo : ndarray, shape (N, 4)
            Attitude body -> orbital.
        n : ndarray, shape (N,)
            Orbit rate [rad/s].

        Returns
        -------
        H_star : ndarray, shape (N, 3)
            H* = (J0 n + h0) Y [N m s].
        Y : ndarray, shape (N, 3)
            The orbit normal Y0 in body axes.
        """
        y = np.zeros((len(n), 3))
        y[:, 1] = 1.0
        yb = quat_rotate_inverse(q_bo, y).reshape(-1, 3)
        return np.einsum("ij,nj->ni", self.J0, yb * n[:, None]) + self.h0 * yb, yb

    def _switch(self, ratio, angle, w_rel, tilt):
        p = self.p
        m = self.mode
        ok = (m == DETUMBLE) & (ratio < p["bias.acquire_ratio"])
        self._timer = np.where(ok, self._timer + self.T, 0.0)
        new = np.where(ok & (self._timer >= p["bias.dwell_s"]), ALIGN, m)
        cap = p["bias.pitch_capture_deg"] * DEG
        up = (tilt < cap) & (np.hypot(w_rel[:, 0], w_rel[:, 2]) < p["bias.pitch_capture_rate_deg_s"] * DEG)
        new = np.where((new == ALIGN) & up, ACQUIRE, new)
        new = np.where(((new == ACQUIRE) | (new == HOLD)) & (tilt > 2 * cap), ALIGN, new)
        inside = (angle < 5.0 * DEG) & np.all(np.abs(w_rel) < 0.01 * DEG, axis=1)
        new = np.where((new == ACQUIRE) & inside, HOLD, new)
        new = np.where((new == HOLD) & ~inside, ACQUIRE, new)
        new = np.where((m != DETUMBLE) & (ratio > p["bias.detumble_ratio"]), DETUMBLE, new)
        self._timer = np.where(new != m, 0.0, self._timer)
        self.mode = new

    def step_measurements(self, meas):
        """The `Controller` tick (sat_controller.protocol): magnetorquer momentum servo and nutation
        damping, wheel spin-up or pitch PD; sets `wheel_torque` (N, 1) [N m] and `mode`.

        Parameters
        ----------
        meas : Mapping[str, ndarray]
            The tick's samples (sat_common.records.Measurements) with "wheel_momentum" (N, 1)
            [N m s].

        Returns
        -------
        ndarray, shape (N, 3)
            Dipole [A m^2], body axes.
        """
        B, w, q, n, _, a, angle, w_rel = measured_relative_state(meas)
        h = np.atleast_2d(meas["wheel_momentum"]).astype(float)
        H_star, Y = self.target_momentum(q, n)
        ax = self.wheels.axes[:, 0]
        cos_tilt = Y @ ax
        dH = (np.einsum("ij,nj->ni", self.J0, w_rel) + (h[:, 0] - self.h0)[:, None] * ax
              - self.h0 * (Y - cos_tilt[:, None] * ax))
        ratio = np.linalg.norm(dH, axis=1) / np.linalg.norm(H_star, axis=1)
        tilt = np.arccos(np.clip(cos_tilt, -1.0, 1.0))
        self._switch(ratio, angle, w_rel, tilt)
        det = self.mode == DETUMBLE
        speed_loop = det | (self.mode == ALIGN)
        # magnetorquers: momentum servo + nutation damping (roll/yaw)
        damp = w_rel * np.array([1.0, 0.0, 1.0])
        T_des = -self.kH * dH - np.where(det[:, None], 0.0, self.kn * damp)
        comp = residual_compensation(B, self.m_res, self.K_ind) if self.comp else np.zeros_like(B)
        m = saturate_dipole(dipole_for_torque(B, T_des) + comp, self.limit, self.p["saturation"])
        # wheel: spin-up speed loop while detumbling, pitch PD otherwise
        Iy = self.J0[1, 1]
        r_cmd = -np.clip(self.kp / self.kd * a[:, 1], -self.rmax, self.rmax)
        u_pitch = Iy * self.kd * (w_rel[:, 1] - r_cmd)
        u_spin = -(h[:, 0] - self.h0) / self.p["bias.spinup_time_s"]
        self.wheel_torque = np.where(speed_loop, u_spin, u_pitch)[:, None]
        self.last = {"dH": dH, "ratio": ratio, "angle": angle, "w_rel": w_rel, "tilt": tilt,
                     "torque_demand": T_des}
        return m
