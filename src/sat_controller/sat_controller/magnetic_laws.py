"""Elementary magnetorquer laws and the controller's view of a tick's measurements, with a
leading run axis (ROS-agnostic core): the building blocks of the three-axis controller
(sat_controller.attitude_controller), of the wheel controllers (sat_controller.wheel_control,
sat_controller.momentum_bias) and of the LQR's orbital-axes evaluation.

Every law produces a dipole m [A m^2] in body axes; the torque is m x B [A, eq. (7)]. The
control torque m x B cannot have a component along B, so a desired torque T is realised by
m = B x T / |B|^2 [A, eq. (14)-(15) in three axes].

Mode codes (the `mode` of every controller, published as `mode_names[code]` on /controller/mode):
DETUMBLE 0, ACQUIRE 1, HOLD 2, PAPER 3, BDOT 4 (the wheel controllers add theirs).
"""
import math

import numpy as np

from sat_dynamics.attitude import cross, quat_rotate, quat_rotate_inverse

DETUMBLE, ACQUIRE, HOLD, PAPER, BDOT = 0, 1, 2, 3, 4
MODE_NAMES = {DETUMBLE: "detumble", ACQUIRE: "acquire", HOLD: "hold", PAPER: "paper", BDOT: "bdot"}
ALL_INPUTS = ("/sensors/magnetometer", "/sensors/gyro", "/sensors/attitude", "/sensors/orbit")
"""Sensor topics of the three-axis laws (B-dot needs the magnetometer only)."""
WHEEL_INPUT = "/sensors/wheels"
"""The tachometers' topic, read by every law when the spacecraft has wheels."""


def mode_inputs(mode):
    """Sensor topics a magnetic law of `mode` needs at every tick: B-dot the magnetometer only,
    every three-axis mode ALL_INPUTS (one rule for the built law and for the launcher, which
    needs the inputs without building the law).

    Parameters
    ----------
    mode : str
        The controller's ``mode`` parameter.

    Returns
    -------
    tuple of str
        Topic names.
    """
    return ("/sensors/magnetometer",) if mode == "bdot" else ALL_INPUTS

DEG = math.pi / 180.0


def dipole_for_torque(B_T, torque_Nm):
    """m = B x T / |B|^2 [A, eq. (14)-(15) in three axes]: the dipole whose torque m x B is the
    part of T perpendicular to B (the part along B cannot be produced).

    Parameters
    ----------
    B_T : array_like, shape (N, 3)
        Field, body axes [T].
    torque_Nm : array_like, shape (N, 3)
        Desired torque [N m].

    Returns
    -------
    ndarray, shape (N, 3)
        Dipole [A m^2].
    """
    B = np.atleast_2d(B_T)
    return cross(B, torque_Nm) / np.sum(B * B, axis=-1, keepdims=True)


def residual_compensation(B_meas_T, residual_dipole_Am2, induced_Am2_per_T):
    """Dipole that cancels the estimated body magnetism (m + K B) of [A, eq. (4)]: commanding
    -(m_est + K_est B) makes (m_cmd + m + K B) x B = m_ctrl x B when the estimate is exact.

    Parameters
    ----------
    B_meas_T : array_like, shape (N, 3)
        Measured field, body axes [T].
    residual_dipole_Am2 : array_like, shape (N, 3) or (3,)
        Estimated residual dipole m [A m^2].
    induced_Am2_per_T : array_like, shape (N, 3, 3) or (3, 3)
        Estimated induced-dipole matrix K [A m^2/T].

    Returns
    -------
    ndarray, shape (N, 3)
        Compensating dipole [A m^2].
    """
    B = np.atleast_2d(B_meas_T)
    return -(np.asarray(residual_dipole_Am2) + np.einsum("...ij,...j->...i", induced_Am2_per_T, B))


def attitude_error(q_body_to_orbital):
    """Bounded attitude error a = 2 sign(q_w) q_v (rad for small angles, |a| <= 2), body axes, and
    the principal angle [rad] of the body relative to the orbital frame.

    Parameters
    ----------
    q_body_to_orbital : array_like, shape (N, 4)
        Attitude body -> orbital (x, y, z, w).

    Returns
    -------
    a : ndarray, shape (N, 3)
        Error vector [rad for small angles].
    angle_rad : ndarray, shape (N,)
        Principal angle [rad].
    """
    q = np.atleast_2d(q_body_to_orbital)
    s = np.where(q[:, 3:4] < 0, -1.0, 1.0)
    a = 2.0 * s * q[:, :3]
    ang = 2.0 * np.arctan2(np.linalg.norm(q[:, :3], axis=-1), np.abs(q[:, 3]))
    return a, ang


def acquisition_torque(a, w_rel, J, kp_s2, kd_s):
    """Desired torque of the nonlinear quaternion PD of the acquisition (body axes) [N m]:
    T = -J (kp a + kd w_rel) [kp in 1/s^2, kd in 1/s], a = 2 sign(q_w) q_v the attitude error of
    the shortest rotation (bounded, |a| <= 2; the caller may clamp it) and w_rel the rate
    relative to the orbital frame. With m = B x T / |B|^2 and gains low against the field's
    sweep rate (of the order of the orbit rate n) the orbit-averaged closed loop is almost
    globally stable [Lovera & Astolfi 2004,
    "Spacecraft attitude control using magnetic actuators", Automatica 40; the paper's law
    A eq. (14)-(15) is the same structure with gains about 17x the orbit rate, which pump the
    rate along B].

    Parameters
    ----------
    a : ndarray, shape (N, 3)
        Attitude error (`attitude_error`).
    w_rel : ndarray, shape (N, 3)
        Rate relative to the orbital frame, body axes [rad/s].
    J : array_like, shape (3, 3)
        Inertia [kg m^2].
    kp_s2 : float
        Proportional gain [1/s^2].
    kd_s : float
        Derivative gain [1/s].

    Returns
    -------
    ndarray, shape (N, 3)
        Desired torque [N m].
    """
    Jd = np.asarray(J, dtype=float)
    return -(np.einsum("ij,nj->ni", Jd, kp_s2 * a + kd_s * w_rel))


def lqr_dipole_in_orbital_axes(gain, q_body_to_orbital, B_T, a, w_rel, u, t_s=0.0, offset_s=None):
    """Dipole [A m^2] (body axes) of the LQR `gain` (a PeriodicGain) evaluated in *orbital* axes,
    valid far from the orbital frame. The rotation-vector error a has the same components in body
    and orbital axes (the axis of a rotation is its own image); the rate relative to the orbital
    frame and the measured field are rotated to orbital axes, where the field is the predicted
    one the Riccati design followed whatever the attitude (in body axes it is that field turned
    by the error, so a body-axes gain anticipates the wrong sweep beyond a few degrees); the
    orbital-axes dipole is rotated back. The double-integrator part J w' = m x B [A, eq. (7)]
    keeps its form in any axes (J is nearly isotropic here: the gravity-gradient and gyroscopic
    terms of the design model are exact only at the orbital frame, and are small). At the
    orbital frame it is the body-axes law.

    Parameters
    ----------
    gain : sat_controller.lqr_design.PeriodicGain
        The periodic LQR gain.
    q_body_to_orbital : ndarray, shape (N, 4)
        Attitude body -> orbital.
    B_T : ndarray, shape (N, 3)
        Measured field, body axes [T].
    a : ndarray, shape (N, 3)
        Attitude error (rotation-vector form) [rad].
    w_rel : ndarray, shape (N, 3)
        Rate relative to the orbital frame, body axes [rad/s].
    u : ndarray, shape (N,)
        Argument of latitude [rad] (the gain's phase).
    t_s : float, optional
        Tick time [s] (a time-scheduled gain's phase).
    offset_s : ndarray, optional
        Per-run time offsets [s] of the gain's schedule.

    Returns
    -------
    ndarray, shape (N, 3)
        Dipole [A m^2], body axes.
    """
    q = np.atleast_2d(q_body_to_orbital)
    w_o = quat_rotate(q, np.atleast_2d(w_rel)).reshape(-1, 3)
    B_o = quat_rotate(q, np.atleast_2d(B_T)).reshape(-1, 3)
    m_o = gain.dipole(B_o, np.concatenate([np.atleast_2d(a), w_o], axis=1), u, t_s, offset_s)
    return quat_rotate_inverse(q, np.ascontiguousarray(m_o)).reshape(-1, 3)


def clamp_norm(v, limit):
    """v scaled down to |v| <= limit (direction kept), row-wise.

    Parameters
    ----------
    v : ndarray, shape (N, k)
        Vectors.
    limit : float
        Largest norm.

    Returns
    -------
    ndarray, shape (N, k)
        The clamped vectors.
    """
    nv = np.linalg.norm(v, axis=-1, keepdims=True)
    return v * np.minimum(1.0, limit / np.where(nv > 0, nv, 1.0))


def orbit_rate_and_u(r_eci, v_eci):
    """Mean motion |r x v| / |r|^2 [rad/s] and argument of latitude u [rad] from the onboard orbit
    knowledge (A-9).

    Parameters
    ----------
    r_eci : array_like, shape (N, 3)
        Position [m].
    v_eci : array_like, shape (N, 3)
        Velocity [m/s].

    Returns
    -------
    n : ndarray, shape (N,)
        Orbit rate [rad/s].
    u : ndarray, shape (N,)
        Argument of latitude [rad].
    """
    r = np.atleast_2d(r_eci)
    h = cross(r, v_eci)
    hn = np.linalg.norm(h, axis=-1, keepdims=True)
    n = hn[:, 0] / np.sum(r * r, axis=-1)
    node = cross(np.array([[0.0, 0.0, 1.0]]), h)
    nn = np.linalg.norm(node, axis=-1, keepdims=True)
    node = np.where(nn > 0, node / np.where(nn > 0, nn, 1.0), np.array([1.0, 0.0, 0.0]))
    perp = cross(h / hn, node)
    u = np.arctan2(np.sum(r * perp, -1), np.sum(r * node, -1))
    return n, u


def relative_rate(gyro, q_body_to_orbital, n_rad_s):
    """w_rel = omega - R^T (0, n, 0): body rate relative to the orbital frame, body axes (A-1).

    Parameters
    ----------
    gyro : array_like, shape (N, 3)
        Measured body rate [rad/s].
    q_body_to_orbital : ndarray, shape (N, 4)
        Attitude body -> orbital.
    n_rad_s : ndarray, shape (N,)
        Orbit rate n [rad/s].

    Returns
    -------
    ndarray, shape (N, 3)
        w_rel [rad/s].
    """
    y = np.zeros((len(n_rad_s), 3))
    y[:, 1] = n_rad_s
    return np.atleast_2d(gyro) - quat_rotate_inverse(q_body_to_orbital, y).reshape(-1, 3)


def measured_relative_state(meas):
    """The controller's view of a tick's sensor samples (the dict the node and the driver pass):
    field B [T], gyro rate w [rad/s], attitude q body->orbital, (N, 3) / (N, 4); orbit rate n
    [rad/s] and argument of latitude u [rad] (N,); bounded error a and principal angle [rad];
    rate relative to the orbital frame w_rel [rad/s] (body axes).

    Parameters
    ----------
    meas : Mapping[str, ndarray]
        The tick's samples: "magnetometer", "gyro", "attitude", "orbit_position",
        "orbit_velocity" (sat_common.records.Measurements).

    Returns
    -------
    B, w, q, n, u, a, angle, w_rel : ndarray
        As described above.
    """
    B = np.atleast_2d(meas["magnetometer"]).astype(float)
    w = np.atleast_2d(meas["gyro"]).astype(float)
    q = np.atleast_2d(meas["attitude"]).astype(float)
    n, u = orbit_rate_and_u(meas["orbit_position"], meas["orbit_velocity"])
    a, angle = attitude_error(q)
    return B, w, q, n, u, a, angle, relative_rate(w, q, n)


def gravity_gradient_estimate(q_body_to_orbital, J, n_rad_s):
    """3 n^2 z_b x (J z_b), z_b the zenith in body axes [A, eq. (2)] (circular orbit).

    Parameters
    ----------
    q_body_to_orbital : ndarray, shape (N, 4)
        Attitude body -> orbital.
    J : array_like, shape (3, 3) or (N, 3, 3)
        Inertia [kg m^2].
    n_rad_s : ndarray, shape (N,)
        Orbit rate n [rad/s].

    Returns
    -------
    ndarray, shape (N, 3)
        Gravity-gradient torque [N m], body axes.
    """
    z = np.zeros((len(n_rad_s), 3))
    z[:, 2] = 1.0
    zb = quat_rotate_inverse(q_body_to_orbital, z).reshape(-1, 3)
    return 3.0 * (n_rad_s ** 2)[:, None] * cross(zb, np.einsum("...ij,...j->...i", J, zb))

