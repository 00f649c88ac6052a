"""ROS message <-> numpy codecs of the satsim nodes: one place for how each topic's message
carries its arrays (frames, field order, units), shared by the nodes that publish and read them.

Encoders take the tick's stamp t_ns [ns since the epoch], the header frame and arrays of one run
(the nodes fly N = 1: a (3,) vector or a (1, 3) row). Values pass through as float (an IEEE
double each way), so a quantity that crosses a topic arrives with the bits it left with.
The nodes publish and read the tick chain as serialised bytes (sat_common.cdr, no Python message
objects): the `*_cdr` functions here give those bytes for the topics whose field mapping is not
one to one (the odometries, the gyro) and `truth_odometry_from_cdr` / `valid_truth_odometry`
read /truth/odom back; the tick chain's other fields are read with `sat_common.cdr`'s decoders.
The `*_msg` functions build the same messages as rclpy objects (byte-identical to the bytes, the
reference `tests/unit/sat_common/test_tick_cdr.py` checks the bytes against) for code that holds
message objects; the stereo programme (`stereo_program_msg`, `stereo_program_arrays`) is still
sent as a message object (once per plan, not per tick).
Imports the ROS message packages (the rosidl-generated classes, not rclpy), so the planner's
message module and the in-process driver build the nodes' messages without rclpy; the cores that
decode a message (the wheel_track controller) import this module only when a message arrives.
"""
import importlib
import math

import numpy as np

from . import cdr
from .simtime import ns_from_stamp, stamp_from_ns


def msg_class(type_name):
    """Message class of a ROS type name (rosidl_runtime_py is not available here).

    Parameters
    ----------
    type_name : str
        ROS interface name 'pkg/msg/Name', e.g. 'nav_msgs/msg/Odometry'.

    Returns
    -------
    type
        The rosidl-generated Python message class.
    """
    pkg, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def stamp_ns(msg):
    """Header stamp of a message as integer nanoseconds (sat_common.simtime).

    Parameters
    ----------
    msg : message with a std_msgs/Header ``header``
        Any stamped message.

    Returns
    -------
    int
        sec * 1e9 + nanosec [ns].
    """
    return ns_from_stamp(msg.header.stamp.sec, msg.header.stamp.nanosec)


def set_stamp(header, t_ns, frame_id):
    """Stamp a std_msgs/Header in place with an integer nanosecond time and a frame.

    Parameters
    ----------
    header : std_msgs/Header
        The header to fill.
    t_ns : int
        Time [ns], non-negative.
    frame_id : str
        Frame the message's values are in ("eci", "body", "orbital", ...).
    """
    header.stamp.sec, header.stamp.nanosec = stamp_from_ns(t_ns)
    header.frame_id = frame_id


def finite(*values):
    """True when every value is a finite float (no NaN, no infinity).

    Parameters
    ----------
    *values : float
        The scalars of a message to check.

    Returns
    -------
    bool
        All values finite.
    """
    return all(map(math.isfinite, values))     # map: no generator frame (called every message)

Odometry = msg_class("nav_msgs/msg/Odometry")
MagneticField = msg_class("sensor_msgs/msg/MagneticField")
Imu = msg_class("sensor_msgs/msg/Imu")
JointState = msg_class("sensor_msgs/msg/JointState")
QuaternionStamped = msg_class("geometry_msgs/msg/QuaternionStamped")
Vector3Stamped = msg_class("geometry_msgs/msg/Vector3Stamped")
WrenchStamped = msg_class("geometry_msgs/msg/WrenchStamped")
MultiDOFJointTrajectory = msg_class("trajectory_msgs/msg/MultiDOFJointTrajectory")
MultiDOFJointTrajectoryPoint = msg_class("trajectory_msgs/msg/MultiDOFJointTrajectoryPoint")
Transform = msg_class("geometry_msgs/msg/Transform")
Twist = msg_class("geometry_msgs/msg/Twist")
Quaternion = msg_class("geometry_msgs/msg/Quaternion")
Vector3 = msg_class("geometry_msgs/msg/Vector3")
Duration = msg_class("builtin_interfaces/msg/Duration")

MIN_RADIUS_M = 6.0e6      # below the Earth's surface: not a physical orbit


def _stamped(cls, t_ns, frame_id):
    """A message of class `cls` with its header stamped t_ns [ns] in frame_id."""
    msg = cls()
    set_stamp(msg.header, t_ns, frame_id)
    return msg


def _xyz(v):
    """Three floats of a (3,) or (1, 3) array."""
    x, y, z = (float(c) for c in np.ravel(v))
    return x, y, z


# --- /truth/odom (nav_msgs/Odometry, frame eci, child body) ----------------------------------
def truth_odometry_msg(t_ns, r_eci_m, q_body_to_eci, omega_body_rad_s, v_body_m_s):
    """/truth/odom of one run (nav_msgs/Odometry, frame eci, child body).

    pose.position r_eci, pose.orientation q body -> ECI, twist.angular omega in body axes,
    twist.linear the orbital velocity in body axes (sat_dynamics.plant.odometry_fields).

    Parameters
    ----------
    t_ns : int
        Stamp [ns since the epoch] (the tick).
    r_eci_m : array_like, shape (3,) or (1, 3)
        Position in ECI [m].
    q_body_to_eci : array_like, shape (4,) or (1, 4)
        Attitude body -> ECI (x, y, z, w).
    omega_body_rad_s : array_like, shape (3,) or (1, 3)
        Body rate, body axes [rad/s].
    v_body_m_s : array_like, shape (3,) or (1, 3)
        Orbital velocity in body axes [m/s].

    Returns
    -------
    nav_msgs/Odometry
        The message.
    """
    odom = _stamped(Odometry, t_ns, "eci")
    odom.child_frame_id = "body"
    pp, o, tw = odom.pose.pose.position, odom.pose.pose.orientation, odom.twist.twist
    pp.x, pp.y, pp.z = _xyz(r_eci_m)
    o.x, o.y, o.z, o.w = (float(c) for c in np.ravel(q_body_to_eci))
    tw.angular.x, tw.angular.y, tw.angular.z = _xyz(omega_body_rad_s)
    tw.linear.x, tw.linear.y, tw.linear.z = _xyz(v_body_m_s)
    return odom


def odometry_values_valid(frame_id, position_m, orientation_xyzw, linear_m_s, angular_rad_s):
    """Whether /truth/odom values can be used: frame eci, finite values, no component above
    1e12, a unit quaternion (within 1e-6) and a radius above 6000 km (MIN_RADIUS_M).

    Parameters
    ----------
    frame_id : str
        header.frame_id.
    position_m : sequence of 3 float
        pose.pose.position [m].
    orientation_xyzw : sequence of 4 float
        pose.pose.orientation.
    linear_m_s : sequence of 3 float
        twist.twist.linear [m/s].
    angular_rad_s : sequence of 3 float
        twist.twist.angular [rad/s].

    Returns
    -------
    bool
        True when valid.
    """
    if frame_id != "eci" or not finite(*position_m, *orientation_xyzw, *angular_rad_s, *linear_m_s):
        return False
    px, py, pz = position_m
    if max(abs(px), abs(py), abs(pz), *(abs(c) for c in linear_m_s)) > 1e12:
        return False
    qn = sum(c * c for c in orientation_xyzw)
    return abs(qn - 1.0) < 1e-6 and px * px + py * py + pz * pz > MIN_RADIUS_M ** 2


def truth_odometry_cdr(t_ns, r_eci_m, q_body_to_eci, omega_body_rad_s, v_body_m_s):
    """/truth/odom of one run as CDR bytes (the fields of `truth_odometry_msg`).

    Parameters
    ----------
    t_ns : int
        Stamp [ns since the epoch] (the tick).
    r_eci_m : array_like, shape (3,) or (1, 3)
        Position in ECI [m].
    q_body_to_eci : array_like, shape (4,) or (1, 4)
        Attitude body -> ECI (x, y, z, w).
    omega_body_rad_s : array_like, shape (3,) or (1, 3)
        Body rate, body axes [rad/s] (twist.angular).
    v_body_m_s : array_like, shape (3,) or (1, 3)
        Orbital velocity in body axes [m/s] (twist.linear).

    Returns
    -------
    bytes
        The CDR message.
    """
    return cdr.odometry_msg(t_ns, "eci", "body", r_eci_m, q_body_to_eci, v_body_m_s, omega_body_rad_s)


def truth_odometry_from_cdr(data):
    """The values of a /truth/odom CDR message (the inverse of `truth_odometry_cdr`).

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    t_ns : int
        Stamp [ns].
    frame_id : str
        header.frame_id (eci when valid, `odometry_values_valid`).
    r_eci, q_body_to_eci, omega_body, v_body : tuple of float
        Position [m] (3), attitude (4), body rate [rad/s] (3), velocity in body axes [m/s] (3).

    Raises
    ------
    sat_common.cdr.CdrError
        Not a readable Odometry.
    """
    t_ns, frame, _child, r, q, lin, ang = cdr.decode_odometry(data)
    return t_ns, frame, r, q, ang, lin


def valid_truth_odometry(data):
    """The values of a usable /truth/odom CDR message, None when it cannot be read or is invalid
    (`odometry_values_valid`): what the environment and the sensors take.

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    tuple or None
        (t_ns, r_eci, q_body_to_eci, omega_body, v_body) as `truth_odometry_from_cdr` gives them.
    """
    try:
        t_ns, frame, r, q, w, vb = truth_odometry_from_cdr(data)
    except cdr.CdrError:
        return None
    return (t_ns, r, q, w, vb) if odometry_values_valid(frame, r, q, vb, w) else None


# --- /sensors/orbit, /sensors/orbit_error (nav_msgs/Odometry, frame eci) ----------------------
def eci_odometry_msg(t_ns, r_m, v_m_s):
    """Odometry in frame eci (/sensors/orbit, /sensors/orbit_error): position, velocity,
    identity orientation.

    Parameters
    ----------
    t_ns : int
        Stamp [ns since the epoch] (the tick).
    r_m : array_like, shape (3,) or (1, 3)
        Position (or its error) in ECI [m].
    v_m_s : array_like, shape (3,) or (1, 3)
        Velocity (or its error) in ECI [m/s].

    Returns
    -------
    nav_msgs/Odometry
        The message (child frame eci).
    """
    orb = _stamped(Odometry, t_ns, "eci")
    orb.child_frame_id = "eci"
    pos = orb.pose.pose.position
    pos.x, pos.y, pos.z = _xyz(r_m)
    orb.pose.pose.orientation.w = 1.0
    lin = orb.twist.twist.linear
    lin.x, lin.y, lin.z = _xyz(v_m_s)
    return orb


def eci_odometry_cdr(t_ns, r_m, v_m_s):
    """`eci_odometry_msg` as CDR bytes.

    Parameters
    ----------
    t_ns : int
        Stamp [ns since the epoch] (the tick).
    r_m : array_like, shape (3,) or (1, 3)
        Position (or its error) in ECI [m].
    v_m_s : array_like, shape (3,) or (1, 3)
        Velocity (or its error) in ECI [m/s].

    Returns
    -------
    bytes
        The CDR message (child frame eci, identity orientation, zero angular rate).
    """
    return cdr.odometry_msg(t_ns, "eci", "eci", r_m, (0.0, 0.0, 0.0, 1.0), v_m_s, (0.0, 0.0, 0.0))


# --- vectors: fields, torques, commands ------------------------------------------------------
def magnetic_field_msg(t_ns, frame_id, field_T, covariance_T2=None):
    """sensor_msgs/MagneticField of one field vector [T] (the true field, the magnetometer);
    `covariance_T2` (3, 3) [T^2] fills magnetic_field_covariance (row-major; default zeros:
    unknown).

    Parameters
    ----------
    t_ns : int
        Stamp: simulation time [ns].
    frame_id : str
        Frame of the vector (header.frame_id).
    field_T : array_like, shape (3,)
        Magnetic field [T].
    covariance_T2 : array_like, shape (3, 3), optional
        Field covariance [T^2].

    Returns
    -------
    sensor_msgs.msg.MagneticField
        The message.
    """
    msg = _stamped(MagneticField, t_ns, frame_id)
    f = msg.magnetic_field
    f.x, f.y, f.z = _xyz(field_T)
    if covariance_T2 is not None:
        msg.magnetic_field_covariance = [float(c) for c in np.ravel(covariance_T2)]
    return msg


def vector3_stamped_msg(t_ns, frame_id, vector):
    """geometry_msgs/Vector3Stamped of one vector (the ECI field [T], a dipole [A m^2]).

    Parameters
    ----------
    t_ns : int
        Stamp [ns since the epoch] (the tick).
    frame_id : str
        Frame of the vector.
    vector : array_like, shape (3,) or (1, 3)
        The vector, in its unit.

    Returns
    -------
    geometry_msgs/Vector3Stamped
        The message.
    """
    msg = _stamped(Vector3Stamped, t_ns, frame_id)
    msg.vector.x, msg.vector.y, msg.vector.z = _xyz(vector)
    return msg


def wrench_torque_msg(t_ns, frame_id, torque_Nm):
    """geometry_msgs/WrenchStamped carrying a torque (force zero).

    Parameters
    ----------
    t_ns : int
        Stamp [ns since the epoch] (the tick).
    frame_id : str
        Frame of the torque ("body").
    torque_Nm : array_like, shape (3,) or (1, 3)
        Torque [N m].

    Returns
    -------
    geometry_msgs/WrenchStamped
        The message.
    """
    msg = _stamped(WrenchStamped, t_ns, frame_id)
    t = msg.wrench.torque
    t.x, t.y, t.z = _xyz(torque_Nm)
    return msg


# --- /sensors/gyro (sensor_msgs/Imu), /sensors/attitude (QuaternionStamped) --------------------
def gyro_msg(t_ns, omega_rad_s, covariance_rad2_s2=None):
    """sensor_msgs/Imu of a gyro sample [rad/s] in body axes; orientation and acceleration
    marked absent (covariance[0] = -1, REP 145); `covariance_rad2_s2` (3, 3) [(rad/s)^2] fills
    angular_velocity_covariance (row-major; default zeros: unknown).

    Parameters
    ----------
    t_ns : int
        Stamp: simulation time [ns].
    omega_rad_s : array_like, shape (3,)
        Measured body rate in body axes [rad/s].
    covariance_rad2_s2 : array_like, shape (3, 3), optional
        Rate covariance [(rad/s)^2].

    Returns
    -------
    sensor_msgs.msg.Imu
        The message (frame_id 'body').
    """
    imu = _stamped(Imu, t_ns, "body")
    imu.orientation_covariance[0] = -1.0
    imu.linear_acceleration_covariance[0] = -1.0
    if covariance_rad2_s2 is not None:
        imu.angular_velocity_covariance = [float(c) for c in np.ravel(covariance_rad2_s2)]
    av = imu.angular_velocity
    av.x, av.y, av.z = _xyz(omega_rad_s)
    return imu


def gyro_cdr(t_ns, omega_rad_s, covariance_rad2_s2=None):
    """`gyro_msg` as CDR bytes (frame body, orientation and acceleration marked absent).

    Parameters
    ----------
    t_ns : int
        Stamp: simulation time [ns].
    omega_rad_s : array_like, shape (3,)
        Measured body rate in body axes [rad/s].
    covariance_rad2_s2 : array_like, shape (3, 3), optional
        Rate covariance [(rad/s)^2].

    Returns
    -------
    bytes
        The CDR message.
    """
    return cdr.imu(t_ns, "body", omega_rad_s, covariance_rad2_s2)


def quaternion_stamped_msg(t_ns, frame_id, q_xyzw):
    """geometry_msgs/QuaternionStamped of a quaternion.

    Parameters
    ----------
    t_ns : int
        Stamp [ns since the epoch] (the tick).
    frame_id : str
        Frame the quaternion maps into ("orbital" for /sensors/attitude).
    q_xyzw : array_like, shape (4,) or (1, 4)
        (x, y, z, w).

    Returns
    -------
    geometry_msgs/QuaternionStamped
        The message.
    """
    msg = _stamped(QuaternionStamped, t_ns, frame_id)
    q = msg.quaternion
    q.x, q.y, q.z, q.w = (float(c) for c in np.ravel(q_xyzw))
    return msg


# --- wheels (sensor_msgs/JointState, one joint per wheel) ---------------------------------------
def joint_state_msg(t_ns, names, velocity=None, effort=None, position=None):
    """sensor_msgs/JointState in frame body, one joint per wheel (a field given as None is left
    empty).

    Parameters
    ----------
    t_ns : int
        Stamp [ns since the epoch] (the tick).
    names : sequence of str
        Joint names (``wheel_0`` ...).
    velocity : array_like, shape (n_w,), optional
        Wheel speeds relative to the body [rad/s].
    effort : array_like, shape (n_w,), optional
        Motor torques [N m].
    position : array_like, shape (n_w,), optional
        Wheel angles [rad] (zeros on /truth/wheels: not simulated).

    Returns
    -------
    sensor_msgs/JointState
        The message.
    """
    js = _stamped(JointState, t_ns, "body")
    js.name = list(names)
    if position is not None:
        js.position = [float(x) for x in np.ravel(position)]
    if velocity is not None:
        js.velocity = [float(x) for x in np.ravel(velocity)]
    if effort is not None:
        js.effort = [float(x) for x in np.ravel(effort)]
    return js


# --- /stereo/program (trajectory_msgs/MultiDOFJointTrajectory, frame orbital, joint body) ------
def _sec_nanosec(t_s):
    """(whole seconds, nanoseconds in [0, 1e9)) of t_s [s], the ns rounded to nearest."""
    sec = math.floor(t_s)
    ns = int(round((t_s - sec) * 1e9))
    if ns >= 1_000_000_000:
        sec, ns = sec + 1, ns - 1_000_000_000
    return int(sec), ns


def stereo_program_msg(t0_s, times_from_start_s, q_xyzw, w_rad_s, dw_rad_s2):
    """/stereo/program of an attitude program (the planner's output, paper B).

    header.stamp = t0_s (the plan's t = 0 in sim time), frame_id "orbital", one joint "body";
    point k: transforms[0].rotation = q_xyzw[k], velocities[0].angular = w_rad_s[k],
    accelerations[0].angular = dw_rad_s2[k], time_from_start = times_from_start_s[k]. Times
    are rounded to whole nanoseconds (stamp and durations); the rotations and rates pass as
    float64, exactly.

    Parameters
    ----------
    t0_s : float
        Sim time of the plan's t = 0 [s] (the ascending node time), >= 0.
    times_from_start_s : array_like, shape (K,)
        Time of each point after t0_s [s].
    q_xyzw : array_like, shape (K, 4)
        Attitude of the body relative to the orbital frame (maps body vectors to orbital
        vectors), (x, y, z, w).
    w_rad_s : array_like, shape (K, 3)
        Body rate relative to the orbital frame, body axes [rad/s].
    dw_rad_s2 : array_like, shape (K, 3)
        Body angular acceleration relative to the orbital frame, body axes [rad/s^2].

    Returns
    -------
    trajectory_msgs/MultiDOFJointTrajectory
        The message (no points when K = 0: no feasible plan).
    """
    msg = MultiDOFJointTrajectory()
    msg.header.stamp.sec, msg.header.stamp.nanosec = _sec_nanosec(t0_s)
    msg.header.frame_id = "orbital"
    msg.joint_names = ["body"]
    q, w, dw = (np.asarray(a, dtype=float) for a in (q_xyzw, w_rad_s, dw_rad_s2))
    for k, t_s in enumerate(np.asarray(times_from_start_s, dtype=float)):
        pt = MultiDOFJointTrajectoryPoint()
        tr = Transform()
        tr.rotation = Quaternion(x=float(q[k, 0]), y=float(q[k, 1]), z=float(q[k, 2]), w=float(q[k, 3]))
        vel = Twist()
        vel.angular = Vector3(x=float(w[k, 0]), y=float(w[k, 1]), z=float(w[k, 2]))
        acc = Twist()
        acc.angular = Vector3(x=float(dw[k, 0]), y=float(dw[k, 1]), z=float(dw[k, 2]))
        pt.transforms = [tr]
        pt.velocities = [vel]
        pt.accelerations = [acc]
        sec, ns = _sec_nanosec(float(t_s))
        pt.time_from_start = Duration(sec=sec, nanosec=ns)
        msg.points.append(pt)
    return msg


def stereo_program_arrays(msg):
    """The arrays of a /stereo/program message, the one decoder of the controllers.

    Duck-typed (an rclpy message or a rosbags-deserialised one): a point without velocities or
    accelerations gets zeros there; a point without a transform raises IndexError. No check of
    the values: the consumer (sat_controller.wheel_control.AttitudeProgram) validates them.

    Parameters
    ----------
    msg : trajectory_msgs/MultiDOFJointTrajectory
        As `stereo_program_msg` builds it.

    Returns
    -------
    times_s : ndarray, shape (K,)
        Sim time of each point [s]: stamp + time_from_start.
    q_xyzw : ndarray, shape (K, 4)
        Attitude body -> orbital (x, y, z, w).
    w_rad_s : ndarray, shape (K, 3)
        Body rate relative to the orbital frame, body axes [rad/s].
    dw_rad_s2 : ndarray, shape (K, 3)
        Body angular acceleration relative to the orbital frame, body axes [rad/s^2].
    """
    t0 = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
    t, q, w, dw = [], [], [], []
    for pt in msg.points:
        r = pt.transforms[0].rotation
        t.append(t0 + pt.time_from_start.sec + 1e-9 * pt.time_from_start.nanosec)
        q.append((r.x, r.y, r.z, r.w))
        v = pt.velocities[0].angular if pt.velocities else None
        a = pt.accelerations[0].angular if pt.accelerations else None
        w.append((v.x, v.y, v.z) if v is not None else (0.0, 0.0, 0.0))
        dw.append((a.x, a.y, a.z) if a is not None else (0.0, 0.0, 0.0))
    return (np.array(t, dtype=float), np.array(q, dtype=float).reshape(-1, 4),
            np.array(w, dtype=float).reshape(-1, 3), np.array(dw, dtype=float).reshape(-1, 3))
