"""Wheel controllers (issue 7) with a leading run axis (ROS-agnostic core): the mode
`momentum_bias` (pitch momentum-bias wheel + magnetorquers, sat_controller.momentum_bias), the mode
`wheel_track` (below) and the plumbing every controller needs when the spacecraft has wheels
(inputs, wheel command).

Interface (sat_sim.driver, controller_node; sat_controller.protocol.Controller):
`step_measurements(meas)` returns the dipole (N, 3) [A m^2] and sets `wheel_torque` (N, n_w)
[N m], the motor torque command of the tick; `meas` carries, when wheels exist, "wheel_speed"
(N, n_w) [rad/s, relative to the body] and "wheel_momentum" (N, n_w) [N m s] (from the
tachometers and the gyro, sat_dynamics.wheels.WheelSet.momentum).

`wheel_track`: three-axis reaction-wheel tracking of an attitude program, with magnetorquer
momentum dumping.

Reference. The program is the stereo planner's (paper B, section 5; `/stereo/program`): points
(t_k, q_k, w_k, dw_k) with q_k the rotation body -> orbital frame (A-2: X0 along-track, Y0 orbit
normal, Z0 zenith), w_k, dw_k the body rate and acceleration relative to the orbital frame in body
axes [B, eq. (54)-(55), (59)-(77)]. `AttitudeProgram` interpolates it (cubic Hermite of the
rotation vector between points; rates and accelerations of that curve) and adds what the planner leaves to
the spacecraft: from orbital hold a rest-to-rest eigen-axis slew (quintic profile) of `lead_in_s`
into the first programmed attitude, ending `settle_s` before the first point; a hold of that
attitude until the program starts; after the last point a rest-to-rest slew of `lead_out_s` back
to orbital hold. Outside, and without a program, the reference is the orbital frame itself.

Law (per tick, torque on the body tau, the wheels' reaction -A u; gyrostat equations of the
contract, J omega' = T_ext - omega x (J omega + A h) - A u):

* error quaternion q_e = q_ref^-1 q (body -> reference body), a = 2 sign(q_e,w) q_e,v;
* reference inertial rate w_r = w_ref + R_ref^T (0, n, 0) (the orbital frame turns at n about
  Y0, A-1), in body axes w_d = C_e^T w_r; rate error w_e = omega - w_d;
* d(w_d)/dt = C_e^T w_r' - w_e x w_d, with w_r' the mean over the tick (w_r(t + T) - w_r(t)) / T
  (so a zero-order-held feed-forward gives the program's rate change over the tick exactly);
* tau = J (C_e^T w_r' - w_e x w_d) + omega x (J omega + A h) - T_gg,est - m x B_meas
       - J (w_n^2 a + 2 zeta w_n w_e + w_n^2 / T_i int a)                   (PD / PID)
  (gravity gradient [A, eq. (2)] and the magnetorquer torque [A, eq. (7)] of the tick are
  known, so they are fed forward and the dipole does not disturb the pointing; the integral is
  frozen while the torque limit cuts in);
* motor torques u = -A^+ tau (A the (3, n_w) spin axes, pseudo-inverse: orthogonal3 A = I,
  pyramid4 the minimum-norm split), scaled down uniformly if a wheel would exceed max_torque.

Momentum dumping (when not imaging): m = -k (B x h_w) / |B|^2 with h_w = A h the wheels'
momentum in body axes (cross-product law; its torque m x B = -k h_w perpendicular to B), saturated
like every dipole. Wheel momenta come from the tachometers: h_i = I_s,i (a_i . omega + Omega_i).
"""
import math

import numpy as np
from scipy.spatial.transform import Rotation

from sat_common.parameters import ParameterError
from sat_dynamics.attitude import cross, quat_multiply, quat_rotate_inverse
from sat_dynamics.wheels import WheelSet

from .bdot import saturate_dipole
from .magnetic_laws import WHEEL_INPUT, gravity_gradient_estimate, orbit_rate_and_u
from .protocol import ControllerBase

WHEEL_HOLD, WHEEL_LEAD_IN, WHEEL_PROGRAM, WHEEL_LEAD_OUT = 10, 11, 12, 13
# bounds of an acceptable program point: far beyond any slew of a small spacecraft (a few deg/s),
# small enough that the reference's rotation vector over a segment stays finite (a finite but
# absurd rate such as 1e240 rad/s made the interpolated quaternion overflow to zero norm)
PROGRAM_RATE_LIMIT_RAD_S = 10.0
PROGRAM_ACCELERATION_LIMIT_RAD_S2 = 10.0
WHEEL_MODE_NAMES = {WHEEL_HOLD: "wheel_hold", WHEEL_LEAD_IN: "wheel_lead_in",
                    WHEEL_PROGRAM: "wheel_program", WHEEL_LEAD_OUT: "wheel_lead_out"}
WHEEL_MODES = ("momentum_bias", "wheel_track")
WHEEL_TRACK_INPUTS = ("/sensors/magnetometer", "/sensors/gyro", "/sensors/attitude",
                      "/sensors/orbit", WHEEL_INPUT)


def check_wheel_track(p):
    """Error text if `controller.mode: wheel_track` cannot run with these wheels, else None.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (mode, wheels.*).

    Returns
    -------
    str or None
        The one-line error, or None.
    """
    if p.get("mode") != "wheel_track":
        return None
    ws = WheelSet.from_parameters(p)
    if ws.n == 0 or np.linalg.matrix_rank(ws.axes) < 3:
        return ("parameter 'mode': wheel_track needs wheels spanning three axes "
                f"(wheels.configuration orthogonal3 or pyramid4, got {ws.configuration})")
    return None


# --------------------------------------------------------------------------- wheel geometry
def distribute_torque(axes, body_torque_Nm, max_torque_Nm=np.inf):
    """Motor torques u (N, n_w) whose reaction -A u is the body torque tau (N, 3): u = -A^+ tau
    (minimum norm for redundant sets), scaled down uniformly (direction kept) so no wheel
    exceeds max_torque.

    Parameters
    ----------
    axes : array_like, shape (3, n_w)
        Spin axes A, body axes.
    body_torque_Nm : array_like, shape (N, 3)
        Desired body torque tau [N m].
    max_torque_Nm : float, optional
        Motor torque limit [N m].

    Returns
    -------
    u : ndarray, shape (N, n_w)
        Motor torques [N m].
    scale : ndarray, shape (N,)
        Uniform scale applied, < 1 where the limit cut in.
    """
    A = np.asarray(axes, dtype=float)
    tau = np.atleast_2d(body_torque_Nm)
    u = -tau @ np.linalg.pinv(A).T
    peak = np.max(np.abs(u), axis=-1) if u.shape[-1] else np.zeros(len(u))
    scale = np.minimum(1.0, max_torque_Nm / np.where(peak > 0, peak, 1.0))
    return u * scale[:, None], scale


def dumping_dipole(B_T, h_excess_body_Nms, gain_per_s):
    """m = -k (B x h) / |B|^2 [A m^2]: torque m x B = -k h_perp (the part of the excess momentum
    perpendicular to B, the only part magnetorquers can remove).

    Parameters
    ----------
    B_T : array_like, shape (N, 3)
        Measured field, body axes [T].
    h_excess_body_Nms : array_like, shape (N, 3)
        Wheel momentum to remove, body axes [N m s].
    gain_per_s : float
        Dumping gain k [1/s].

    Returns
    -------
    ndarray, shape (N, 3)
        Dipole [A m^2] (before saturation).
    """
    B = np.atleast_2d(B_T)
    return -gain_per_s * cross(B, h_excess_body_Nms) / np.sum(B * B, axis=-1, keepdims=True)


# --------------------------------------------------------------------------- the reference
def _quintic(s):
    """Rest-to-rest profile: position, rate, acceleration of 10 s^3 - 15 s^4 + 6 s^5 on [0, 1]."""
    return (s ** 3 * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) ** 2,
            60 * s * (1 - s) * (1 - 2 * s))


class AttitudeProgram:
    """Reference attitude relative to the orbital frame from a program's points (see module).

    Parameters
    ----------
    times_s : array_like, shape (K,)
        Sim times of the points [s], increasing (K >= 2, else ValueError).
    q_xyzw : array_like, shape (K, 4)
        Attitude body -> orbital (x, y, z, w) of each point.
    w_rad_s : array_like, shape (K, 3)
        Body rate relative to the orbital frame, body axes [rad/s].
    dw_rad_s2 : array_like, shape (K, 3)
        Body acceleration relative to the orbital frame, body axes [rad/s^2].
    lead_in_s : float, optional
        Slew from orbital hold into the first attitude [s].
    settle_s : float, optional
        Hold of the first attitude before the first point [s].
    lead_out_s : float, optional
        Slew back to orbital hold after the last point [s].
    imaging : sequence of (float, float), optional
        Sim-time image windows [s] (dumping is off there).
    """

    def __init__(self, times_s, q_xyzw, w_rad_s, dw_rad_s2, lead_in_s=120.0, settle_s=60.0,
                 lead_out_s=120.0, imaging=()):
        self.t = np.asarray(times_s, dtype=float)
        if self.t.ndim != 1 or self.t.size < 2 or np.any(np.diff(self.t) <= 0):
            raise ValueError("program needs >= 2 points with increasing times")
        q = np.array(q_xyzw, dtype=float)
        arrays = (self.t, q, np.asarray(w_rad_s, dtype=float), np.asarray(dw_rad_s2, dtype=float))
        if not all(np.all(np.isfinite(a)) for a in arrays) or q.shape != (self.t.size, 4) \
                or np.any(np.linalg.norm(q, axis=1) < 0.5):
            raise ValueError("program points must be finite, with unit quaternions")
        if np.any(np.abs(arrays[2]) > PROGRAM_RATE_LIMIT_RAD_S) or \
                np.any(np.abs(arrays[3]) > PROGRAM_ACCELERATION_LIMIT_RAD_S2):
            raise ValueError(f"program rates must be within +-{PROGRAM_RATE_LIMIT_RAD_S:g} rad/s and "
                             f"accelerations within +-{PROGRAM_ACCELERATION_LIMIT_RAD_S2:g} rad/s^2")
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        for k in range(1, len(q)):                 # one hemisphere: shortest segments
            if np.dot(q[k], q[k - 1]) < 0:
                q[k] = -q[k]
        self.q = q
        self.w = np.asarray(w_rad_s, dtype=float)
        self.dw = np.asarray(dw_rad_s2, dtype=float)
        self.rot = Rotation.from_quat(q)
        self.seg = (self.rot[:-1].inv() * self.rot[1:]).as_rotvec()    # (K-1, 3), body axes of k
        self.lead_in_s, self.settle_s, self.lead_out_s = lead_in_s, settle_s, lead_out_s
        self.t_start = self.t[0]
        self.t_end = self.t[-1]
        self.first_rotvec = self.rot[0].as_rotvec()
        self.last_rotvec = self.rot[-1].as_rotvec()
        self.imaging = ()
        self.breaks = ()
        self.set_imaging(imaging)

    def set_imaging(self, imaging):
        """Imaging windows [(t_start, t_end)] (sim s): dumping is off there, and their ends are
        phase boundaries of the program (interpolation does not cross them).

        Parameters
        ----------
        imaging : sequence of (float, float)
            [(t_start_s, t_end_s), ...] [s].
        """
        self.imaging = tuple((float(a), float(b)) for a, b in imaging)
        self.breaks = tuple(x for ab in self.imaging for x in ab if self.t[0] < x < self.t[-1])

    @property
    def span_s(self):
        """Sim-time interval in which the reference leaves orbital hold."""
        return (self.t_start - self.settle_s - self.lead_in_s, self.t_end + self.lead_out_s)

    def is_imaging(self, t_s):
        """Whether t_s is in an image window (from `settle_s` before it), or, without windows, in the
        program's span.

        Parameters
        ----------
        t_s : float
            Sim time [s].

        Returns
        -------
        bool
            True while imaging (no momentum dumping).
        """
        return any(a - self.settle_s <= t_s <= b for a, b in self.imaging) if self.imaging \
            else self.t_start - self.settle_s <= t_s <= self.t_end

    def _slew(self, rotvec, s, dur, forward):
        """Eigen-axis rest-to-rest slew between orbital hold and R(rotvec): at s in [0, 1]."""
        p, dp, ddp = _quintic(s)
        if not forward:
            p, dp, ddp = 1.0 - p, -dp, -ddp
        ang = np.linalg.norm(rotvec)
        e = rotvec / ang if ang > 0 else np.zeros(3)
        return (Rotation.from_rotvec(p * rotvec).as_quat(), e * ang * dp / dur,
                e * ang * ddp / dur ** 2)

    def at(self, t_s):
        """The reference at a sim time.

        Parameters
        ----------
        t_s : float
            Sim time [s].

        Returns
        -------
        q_ref : ndarray, shape (4,)
            Reference attitude body -> orbital (x, y, z, w).
        w_ref : ndarray, shape (3,)
            Reference rate relative to the orbital frame, body axes [rad/s].
        dw_ref : ndarray, shape (3,)
            Reference acceleration [rad/s^2].
        phase : int
            WHEEL_HOLD, WHEEL_LEAD_IN, WHEEL_PROGRAM or WHEEL_LEAD_OUT.
        """
        t0, t1 = self.span_s
        z = np.zeros(3)
        if t_s <= t0 or t_s >= t1:
            return np.array([0.0, 0.0, 0.0, 1.0]), z, z, WHEEL_HOLD
        if t_s < self.t_start - self.settle_s:
            s = (t_s - t0) / self.lead_in_s
            q, w, dw = self._slew(self.first_rotvec, s, self.lead_in_s, True)
            return q, w, dw, WHEEL_LEAD_IN
        if t_s < self.t_start:
            return self.q[0].copy(), z, z, WHEEL_LEAD_IN
        if t_s > self.t_end:
            s = (t_s - self.t_end) / self.lead_out_s
            q, w, dw = self._slew(self.last_rotvec, s, self.lead_out_s, False)
            return q, w, dw, WHEEL_LEAD_OUT
        k = int(min(np.searchsorted(self.t, t_s, side="right") - 1, self.t.size - 2))
        h = self.t[k + 1] - self.t[k]
        for b in self.breaks:
            if self.t[k] < b < self.t[k + 1]:
                # the segment straddles an image boundary (t_k1, t_n2 are not on the program's
                # grid): each side from its own end point, second order in its rate/acceleration
                j, tau = (k, t_s - self.t[k]) if t_s < b else (k + 1, t_s - self.t[k + 1])
                phi = self.w[j] * tau + 0.5 * self.dw[j] * tau * tau
                q = (self.rot[j] * Rotation.from_rotvec(phi)).as_quat()
                return q, self.w[j] + self.dw[j] * tau, self.dw[j].copy(), WHEEL_PROGRAM
        x = (t_s - self.t[k]) / h
        # cubic Hermite of the rotation vector phi(x) from q_k: phi(0) = 0, phi(1) = seg_k,
        # phi'(0) = h w_k, phi'(1) = h w_k+1 (small-segment kinematics; 1 s of 3 deg/s = 0.05 rad)
        # the reference rate and acceleration are those of this curve (w = J_r(phi) phi' to
        # first order), so attitude and rate references agree where the program's 1 s points
        # cut the corner of a bang-bang switch
        a0, a1, a2 = h * self.w[k], self.seg[k], h * self.w[k + 1]
        phi = (x ** 3 - 2 * x * x + x) * a0 + (-2 * x ** 3 + 3 * x * x) * a1 + (x ** 3 - x * x) * a2
        dphi = ((3 * x * x - 4 * x + 1) * a0 + (-6 * x * x + 6 * x) * a1 + (3 * x * x - 2 * x) * a2) / h
        ddphi = ((6 * x - 4) * a0 + (-12 * x + 6) * a1 + (6 * x - 2) * a2) / (h * h)
        q = (self.rot[k] * Rotation.from_rotvec(phi)).as_quat()
        w = dphi - 0.5 * np.cross(phi, dphi)
        dw = ddphi - 0.5 * np.cross(phi, ddphi)
        return q, w, dw, WHEEL_PROGRAM

    @classmethod
    def from_trajectory_msg(cls, msg, **kw):
        """The program of a /stereo/program message.

        Parameters
        ----------
        msg : trajectory_msgs/MultiDOFJointTrajectory
            stamp = plan t = 0, decoded by `sat_common.codecs.stereo_program_arrays`.
        **kw
            The other arguments of `AttitudeProgram` (lead_in_s, settle_s, lead_out_s,
            imaging).

        Returns
        -------
        AttitudeProgram
            The program of the message's points.
        """
        # the codecs load the ROS message packages: imported once a message exists, so that
        # the controller core (and the in-process driver) imports no ROS package
        from sat_common.codecs import stereo_program_arrays
        return cls(*stereo_program_arrays(msg), **kw)


# --------------------------------------------------------------------------- the controller
class WheelTrackController(ControllerBase):
    """`wheel_track` for N runs (one program shared by all runs). `step_measurements(meas)` takes
    magnetometer, gyro, attitude (body -> orbital), orbit_position/velocity and wheel_speed
    (N, n_w) [rad/s relative to the body]; returns the dipole (N, 3) [A m^2] and sets
    `wheel_torque` (N, n_w) [N m] (the `Controller` protocol, sat_controller.protocol; it
    follows the stereo program: `set_program_msg`, `set_imaging`).

    Parameters
    ----------
    n_runs : int
        Number of runs N.
    J : array_like, shape (3, 3)
        Nominal inertia [kg m^2].
    axes : array_like, shape (3, n_w)
        Spin axes, spanning three axes (else ValueError).
    spin_inertia : float or array_like, shape (n_w,)
        Spin inertia [kg m^2].
    max_torque_Nm : float
        Motor torque limit [N m].
    period_s : float
        Control period T [s].
    bandwidth_rad_s : float, optional
        w_n [rad/s].
    damping : float, optional
        zeta.
    integral_time_s : float, optional
        T_i [s] (0: PD).
    dump_gain_per_s : float, optional
        Momentum-dumping gain k [1/s].
    dipole_limit_Am2 : float, optional
        Per-axis dipole limit [A m^2].
    saturation : {"clip", "scale"}, optional
        Dipole saturation mode.
    feed_forward : bool, optional
        Feed the reference acceleration, gyroscopic, gravity-gradient and magnetorquer
        torques forward.
    lead_in_s, settle_s, lead_out_s : float, optional
        The program's slews and hold [s] (`AttitudeProgram`).
    """

    mode_names = WHEEL_MODE_NAMES
    required_inputs = WHEEL_TRACK_INPUTS
    follows_program = True

    def __init__(self, n_runs, J, axes, spin_inertia, max_torque_Nm, period_s,
                 bandwidth_rad_s=0.25, damping=0.9, integral_time_s=0.0, dump_gain_per_s=0.002,
                 dipole_limit_Am2=10.0, saturation="scale", feed_forward=True,
                 lead_in_s=120.0, settle_s=60.0, lead_out_s=120.0):
        self.n_runs = n_runs
        self.J = np.asarray(J, dtype=float).reshape(3, 3)
        self.A = np.asarray(axes, dtype=float).reshape(3, -1)
        if self.A.shape[1] == 0 or np.linalg.matrix_rank(self.A) < 3:
            raise ValueError("wheel_track needs wheels spanning three axes "
                             "(wheels.configuration orthogonal3 or pyramid4)")
        self.Is = np.broadcast_to(np.asarray(spin_inertia, dtype=float), (self.A.shape[1],)).copy()
        self.max_torque = float(max_torque_Nm)
        self.T = float(period_s)
        self.wn, self.zeta = float(bandwidth_rad_s), float(damping)
        self.Ti = float(integral_time_s)
        self.k_dump = float(dump_gain_per_s)
        self.dipole_limit, self.saturation = float(dipole_limit_Am2), saturation
        self.feed_forward = bool(feed_forward)
        self.slews = dict(lead_in_s=lead_in_s, settle_s=settle_s, lead_out_s=lead_out_s)
        self.program = None
        self.imaging = ()
        self.integral = np.zeros((n_runs, 3))
        self.mode = np.full(n_runs, WHEEL_HOLD, dtype=int)
        self.wheel_torque = np.zeros((n_runs, self.A.shape[1]))
        self.last = {}

    @classmethod
    def from_parameters(cls, p, n_runs):
        """The wheel_track law of the resolved controller parameters (wheel_track.*, wheels.*).

        Parameters
        ----------
        p : dict
            Resolved parameters (ParameterError when the wheels cannot track three axes).
        n_runs : int
            Number of runs N.

        Returns
        -------
        WheelTrackController
            The law.
        """
        msg = check_wheel_track(dict(p, mode="wheel_track"))
        if msg:
            raise ParameterError(msg)
        ws = WheelSet.from_parameters(p)
        return cls(n_runs, np.reshape(p["plant.inertia_kg_m2"], (3, 3)), ws.axes, ws.spin_inertia,
                   float(np.min(ws.max_torque)) if ws.n else 0.0,
                   p["time.control_period_s"], p["wheel_track.bandwidth_rad_s"],
                   p["wheel_track.damping"], p["wheel_track.integral_time_s"],
                   p["wheel_track.dump_gain_per_s"], p["dipole_limit_Am2"], p["saturation"],
                   p["wheel_track.feed_forward"], p["wheel_track.lead_in_s"],
                   p["wheel_track.settle_s"], p["wheel_track.lead_out_s"])

    def set_program(self, times_s, q_xyzw, w_rad_s, dw_rad_s2, imaging=None):
        """Track this program (sim times); fewer than two points return to orbital hold.

        Parameters
        ----------
        times_s : array_like, shape (K,)
            Sim times [s].
        q_xyzw : array_like, shape (K, 4)
            Attitude body -> orbital.
        w_rad_s : array_like, shape (K, 3)
            Rate relative to the orbital frame [rad/s].
        dw_rad_s2 : array_like, shape (K, 3)
            Acceleration relative to the orbital frame [rad/s^2].
        imaging : sequence of (float, float), optional
            The image windows (default: those last given to `set_imaging`).
        """
        if imaging is not None:
            self.imaging = tuple(imaging)
        if len(times_s) < 2:
            self.program = None
            return
        self.program = AttitudeProgram(times_s, q_xyzw, w_rad_s, dw_rad_s2,
                                       imaging=self.imaging, **self.slews)

    def set_program_msg(self, msg):
        """Track the program of a /stereo/program message (the `Controller` protocol).

        Parameters
        ----------
        msg : trajectory_msgs/MultiDOFJointTrajectory
            Decoded by sat_common.codecs.stereo_program_arrays; fewer than two points return
            to orbital hold.
        """
        if len(msg.points) < 2:
            self.program = None
            return
        from sat_common.codecs import stereo_program_arrays   # see from_trajectory_msg
        self.set_program(*stereo_program_arrays(msg))

    def set_imaging(self, imaging):
        """The image windows (from /stereo/timeline), also for the current program.

        Parameters
        ----------
        imaging : sequence of (float, float)
            [(t_start_s, t_end_s), ...] [s].
        """
        self.imaging = tuple(imaging)
        if self.program is not None:
            self.program.set_imaging(imaging)

    def reference(self, t_s):
        """The reference at a sim time: the program's (`AttitudeProgram.at`), or orbital hold.

        Parameters
        ----------
        t_s : float
            Sim time [s].

        Returns
        -------
        q_ref, w_ref, dw_ref, phase
            As `AttitudeProgram.at`.
        """
        if self.program is None:
            z = np.zeros(3)
            return np.array([0.0, 0.0, 0.0, 1.0]), z, z, WHEEL_HOLD
        return self.program.at(t_s)

    def wheel_momentum(self, wheel_speed, gyro):
        """Wheel spin momenta from the tachometers and the gyro: h_i = I_s,i (a_i . omega + Omega_i).

        Parameters
        ----------
        wheel_speed : array_like, shape (N, n_w)
            Wheel speeds relative to the body [rad/s].
        gyro : array_like, shape (N, 3)
            Body rate [rad/s].

        Returns
        -------
        ndarray, shape (N, n_w)
            h [N m s].
        """
        return self.Is * (np.atleast_2d(gyro) @ self.A + np.atleast_2d(wheel_speed))

    def step_measurements(self, meas):
        """The `Controller` tick: the tracking torque distributed to the wheels (`wheel_torque`),
        momentum dumping by the magnetorquers outside the image windows (see the module).

        Parameters
        ----------
        meas : Mapping[str, ndarray]
            "t_s", "magnetometer", "gyro", "attitude", "orbit_position", "orbit_velocity" and
            "wheel_momentum" (or "wheel_speed") (sat_common.records.Measurements).

        Returns
        -------
        ndarray, shape (N, 3)
            Dipole [A m^2], body axes.
        """
        t = float(meas.get("t_s", 0.0))
        N = self.n_runs
        B = np.atleast_2d(meas["magnetometer"]).astype(float)
        w = np.atleast_2d(meas["gyro"]).astype(float)
        q = np.atleast_2d(meas["attitude"]).astype(float)
        n, _ = orbit_rate_and_u(meas["orbit_position"], meas["orbit_velocity"])
        h = meas["wheel_momentum"] if "wheel_momentum" in meas else \
            self.wheel_momentum(meas["wheel_speed"], w)
        hb = h @ self.A.T                                             # wheels' momentum, body
        q_ref, w_ref, _, phase = self.reference(t)
        q_ref1, w_ref1, _, _ = self.reference(t + self.T)
        y = np.zeros((N, 3))
        y[:, 1] = n
        w_r = w_ref + quat_rotate_inverse(np.tile(q_ref, (N, 1)), y).reshape(N, 3)
        w_r1 = w_ref1 + quat_rotate_inverse(np.tile(q_ref1, (N, 1)), y).reshape(N, 3)
        dw_r = (w_r1 - w_r) / self.T
        conj = np.array([-q_ref[0], -q_ref[1], -q_ref[2], q_ref[3]])
        qe = quat_multiply(conj, q)                                  # body -> reference body
        a = 2.0 * np.where(qe[:, 3:4] < 0, -1.0, 1.0) * qe[:, :3]
        w_d = quat_rotate_inverse(qe, w_r).reshape(N, 3)
        w_e = w - w_d
        # dipole first (its torque is fed forward): dumping only when not imaging
        imaging = self.program is not None and self.program.is_imaging(t)
        if self.k_dump > 0 and not imaging:
            m = saturate_dipole(dumping_dipole(B, hb, self.k_dump), self.dipole_limit, self.saturation)
        else:
            m = np.zeros((N, 3))
        J = self.J
        fb = self.wn ** 2 * a + 2 * self.zeta * self.wn * w_e
        if self.Ti > 0:
            fb = fb + self.wn ** 2 / self.Ti * self.integral
        tau = -(fb @ J.T)
        if self.feed_forward:
            acc = quat_rotate_inverse(qe, dw_r).reshape(N, 3) - cross(w_e, w_d)
            tau = tau + acc @ J.T + cross(w, w @ J.T + hb) \
                - gravity_gradient_estimate(q, J, n) - cross(m, B)
        u, scale = distribute_torque(self.A, tau, self.max_torque)
        if self.Ti > 0:   # conditional integration: frozen while the torque limit cuts in
            self.integral = self.integral + np.where(scale[:, None] >= 1.0, a * self.T, 0.0)
        self.wheel_torque = u
        self.mode = np.full(N, phase, dtype=int)
        ang = 2.0 * np.arctan2(np.linalg.norm(qe[:, :3], axis=-1), np.abs(qe[:, 3]))
        self.last = {"error_angle_rad": ang, "wheel_momentum_Nms": h, "torque_scale": scale,
                     "body_torque_Nm": tau, "imaging": imaging}
        return m
