"""ROS message <-> numpy codecs of the satsim nodes: one place for how each topic's message
carries its arrays (frames, field order, units), shared by the nodes that publish and read them.

Encoders take the tick's stamp t_ns [ns since the epoch], the header frame and arrays of one run
(the nodes fly N = 1: a (3,) vector or a (1, 3) row) and return a message; decoders return numpy
arrays with a leading run axis of 1, as the cores take them. Values pass through as float (an
IEEE double each way), so a quantity that crosses a topic arrives with the bits it left with.
Imports rclpy message classes (through node_support): nodes only, never the cores.
"""
import numpy as np

from .node_support import finite, msg_class, set_stamp, stamp_ns

Odometry = msg_class("nav_msgs/msg/Odometry")
MagneticField = msg_class("sensor_msgs/msg/MagneticField")
Imu = msg_class("sensor_msgs/msg/Imu")
JointState = msg_class("sensor_msgs/msg/JointState")
QuaternionStamped = msg_class("geometry_msgs/msg/QuaternionStamped")
Vector3Stamped = msg_class("geometry_msgs/msg/Vector3Stamped")
WrenchStamped = msg_class("geometry_msgs/msg/WrenchStamped")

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
    """/truth/odom of one run: pose.position r_eci [m], pose.orientation q body -> ECI
    (x, y, z, w), twist.angular omega in body axes [rad/s], twist.linear the orbital velocity in
    body axes [m/s] (sat_dynamics.plant.odometry_fields)."""
    odom = _stamped(Odometry, t_ns, "eci")
    odom.child_frame_id = "body"
    pp, o, tw = odom.pose.pose.position, odom.pose.pose.orientation, odom.twist.twist
    pp.x, pp.y, pp.z = _xyz(r_eci_m)
    o.x, o.y, o.z, o.w = (float(c) for c in np.ravel(q_body_to_eci))
    tw.angular.x, tw.angular.y, tw.angular.z = _xyz(omega_body_rad_s)
    tw.linear.x, tw.linear.y, tw.linear.z = _xyz(v_body_m_s)
    return odom


def odometry_arrays(msg):
    """(t_ns, r_eci, q_body_to_eci, omega_body, v_body) of a /truth/odom message, as (1, n)."""
    pp, o, tw = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    return (stamp_ns(msg), np.array([[pp.x, pp.y, pp.z]]), np.array([[o.x, o.y, o.z, o.w]]),
            np.array([[tw.angular.x, tw.angular.y, tw.angular.z]]),
            np.array([[tw.linear.x, tw.linear.y, tw.linear.z]]))


def odometry_is_valid(msg):
    """Frame eci, finite values, a unit quaternion and a radius above the Earth's surface."""
    pp, o, tw = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    if msg.header.frame_id != "eci" or not finite(pp.x, pp.y, pp.z, o.x, o.y, o.z, o.w, tw.angular.x,
                                                  tw.angular.y, tw.angular.z, tw.linear.x, tw.linear.y,
                                                  tw.linear.z):
        return False
    if max(abs(pp.x), abs(pp.y), abs(pp.z), abs(tw.linear.x), abs(tw.linear.y), abs(tw.linear.z)) > 1e12:
        return False
    qn = o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w
    return abs(qn - 1.0) < 1e-6 and pp.x * pp.x + pp.y * pp.y + pp.z * pp.z > MIN_RADIUS_M ** 2


# --- /sensors/orbit, /sensors/orbit_error (nav_msgs/Odometry, frame eci) ----------------------
def eci_odometry_msg(t_ns, r_m, v_m_s):
    """Odometry in frame eci: pose.position r [m], twist.linear v [m/s], identity orientation."""
    orb = _stamped(Odometry, t_ns, "eci")
    orb.child_frame_id = "eci"
    pos = orb.pose.pose.position
    pos.x, pos.y, pos.z = _xyz(r_m)
    orb.pose.pose.orientation.w = 1.0
    lin = orb.twist.twist.linear
    lin.x, lin.y, lin.z = _xyz(v_m_s)
    return orb


# --- vectors: fields, torques, commands ------------------------------------------------------
def magnetic_field_msg(t_ns, frame_id, field_T, covariance_T2=None):
    """sensor_msgs/MagneticField of one field vector [T] (the true field, the magnetometer);
    `covariance_T2` (3, 3) [T^2] fills magnetic_field_covariance (row-major; default zeros:
    unknown)."""
    msg = _stamped(MagneticField, t_ns, frame_id)
    f = msg.magnetic_field
    f.x, f.y, f.z = _xyz(field_T)
    if covariance_T2 is not None:
        msg.magnetic_field_covariance = [float(c) for c in np.ravel(covariance_T2)]
    return msg


def magnetic_field_array(msg):
    """The field of a MagneticField message as a (1, 3) array [T]."""
    f = msg.magnetic_field
    return np.array([[f.x, f.y, f.z]])


def vector3_stamped_msg(t_ns, frame_id, vector):
    """geometry_msgs/Vector3Stamped of one vector (the ECI field [T], a dipole [A m^2])."""
    msg = _stamped(Vector3Stamped, t_ns, frame_id)
    msg.vector.x, msg.vector.y, msg.vector.z = _xyz(vector)
    return msg


def wrench_torque_msg(t_ns, frame_id, torque_Nm):
    """geometry_msgs/WrenchStamped carrying a torque [N m] (force zero)."""
    msg = _stamped(WrenchStamped, t_ns, frame_id)
    t = msg.wrench.torque
    t.x, t.y, t.z = _xyz(torque_Nm)
    return msg


def vector3_array(msg):
    """The vector of a Vector3Stamped message as a (3,) array."""
    v = msg.vector
    return np.array([v.x, v.y, v.z])


def wrench_torque_array(msg):
    """The torque of a WrenchStamped message as a (3,) array [N m]."""
    v = msg.wrench.torque
    return np.array([v.x, v.y, v.z])


# --- /sensors/gyro (sensor_msgs/Imu), /sensors/attitude (QuaternionStamped) --------------------
def gyro_msg(t_ns, omega_rad_s, covariance_rad2_s2=None):
    """sensor_msgs/Imu of a gyro sample [rad/s] in body axes; orientation and acceleration
    marked absent (covariance[0] = -1, REP 145); `covariance_rad2_s2` (3, 3) [(rad/s)^2] fills
    angular_velocity_covariance (row-major; default zeros: unknown)."""
    imu = _stamped(Imu, t_ns, "body")
    imu.orientation_covariance[0] = -1.0
    imu.linear_acceleration_covariance[0] = -1.0
    if covariance_rad2_s2 is not None:
        imu.angular_velocity_covariance = [float(c) for c in np.ravel(covariance_rad2_s2)]
    av = imu.angular_velocity
    av.x, av.y, av.z = _xyz(omega_rad_s)
    return imu


def gyro_array(msg):
    """The rate of a gyro sample (sensor_msgs/Imu) as a (3,) array [rad/s], body axes."""
    w = msg.angular_velocity
    return np.array([w.x, w.y, w.z])


def quaternion_array(msg):
    """The quaternion of a QuaternionStamped message as a (4,) array (x, y, z, w)."""
    q = msg.quaternion
    return np.array([q.x, q.y, q.z, q.w])


def eci_odometry_array(msg):
    """Position [m] and velocity [m/s] of an odometry message (the orbit knowledge) as one (6,)
    array (r, v)."""
    r, v = msg.pose.pose.position, msg.twist.twist.linear
    return np.array([r.x, r.y, r.z, v.x, v.y, v.z])


def quaternion_stamped_msg(t_ns, frame_id, q_xyzw):
    """geometry_msgs/QuaternionStamped of a quaternion (x, y, z, w)."""
    msg = _stamped(QuaternionStamped, t_ns, frame_id)
    q = msg.quaternion
    q.x, q.y, q.z, q.w = (float(c) for c in np.ravel(q_xyzw))
    return msg


# --- wheels (sensor_msgs/JointState, one joint per wheel) ---------------------------------------
def joint_state_msg(t_ns, names, velocity=None, effort=None, position=None):
    """sensor_msgs/JointState in frame body: velocity [rad/s] and effort [N m] per wheel (a
    field given as None is left empty)."""
    js = _stamped(JointState, t_ns, "body")
    js.name = list(names)
    if position is not None:
        js.position = [float(x) for x in np.ravel(position)]
    if velocity is not None:
        js.velocity = [float(x) for x in np.ravel(velocity)]
    if effort is not None:
        js.effort = [float(x) for x in np.ravel(effort)]
    return js


def joint_velocity_array(msg):
    """The velocities of a JointState message as an (n_joints,) array [rad/s]."""
    return np.array(msg.velocity, dtype=float)
