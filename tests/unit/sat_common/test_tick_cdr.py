"""The nodes' hand-written CDR (sat_common.cdr) against two independent serialisers of the same
wire format: rclpy's (rmw_serialize, what the nodes sent before: Fast CDR through the rosidl
typesupport) and the rosbags type store's. Every encoder byte for byte with both, every decoder
field for field on what they write, and the messages of the tick chain as the nodes' message
codecs (sat_common.codecs) build them, so a third-party node or the recorder sees the same bytes."""
import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore

from sat_common import cdr, codecs

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types
FRAMES = ("", "a", "body", "eci", "orbital", "abcdefg", "abcdefgh", "camera_optical")
T_NS = [0, 1, 999_999_999, 12_345_678_901, 17_650 * 10**9]


def both(msg, rb_msg, type_name):
    """rosbags' serialisation of `rb_msg` (padding zeroed), checked against rclpy's of the same
    message `msg`: rclpy reads it back as `msg`, and its own serialisation agrees on every byte
    but the alignment padding (Fast CDR leaves those as the buffer had them; rosbags writes
    zeros). rclpy's `serialize_message` may return trailing bytes beyond the message (its buffer
    is sized by the estimate of the sequences' alignment): only the message's length compares."""
    ref = bytes(STORE.serialize_cdr(rb_msg, type_name))
    a = bytes(serialize_message(msg))
    assert len(a) >= len(ref) and (len(a) == len(ref) or type_name == "sensor_msgs/msg/JointState")
    assert deserialize_message(ref, type(msg)) == msg
    differ = [i for i in range(len(ref)) if a[i] != ref[i]]
    assert all(ref[i] == 0 for i in differ), differ      # only padding (zero in rosbags') differs
    return ref


def rb_header(t_ns, frame):
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9),
                                    frame_id=frame)


def rb_vec(v, kind="geometry_msgs/msg/Vector3"):
    return T[kind](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def rb_quat(q):
    return T["geometry_msgs/msg/Quaternion"](x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))


RNG = np.random.default_rng(5)
VALUES = [RNG.normal(size=3) * s for s in (1.0, 1e-5, 7e6)] + [np.array([-0.0, math.pi, 1e-300])]


def test_clock():
    Clock = codecs.msg_class("rosgraph_msgs/msg/Clock")
    for t in T_NS:
        m = Clock()
        m.clock.sec, m.clock.nanosec = divmod(t, 10**9)
        ref = both(m, T["rosgraph_msgs/msg/Clock"](clock=rb_header(t, "").stamp), "rosgraph_msgs/msg/Clock")
        assert cdr.clock(t) == ref


def test_vector3_stamped_and_wrench():
    for frame in FRAMES:
        for t, v in zip(T_NS, VALUES):
            ref = both(codecs.vector3_stamped_msg(t, frame, v),
                       T["geometry_msgs/msg/Vector3Stamped"](header=rb_header(t, frame), vector=rb_vec(v)),
                       "geometry_msgs/msg/Vector3Stamped")
            assert cdr.vector3_stamped(t, frame, v) == ref == cdr.vector3_stamped(t, frame, v.reshape(1, 3))
            assert cdr.decode_vector3_stamped(ref) == (t, frame, tuple(v.tolist()))
            ref = both(codecs.wrench_torque_msg(t, frame, v),
                       T["geometry_msgs/msg/WrenchStamped"](header=rb_header(t, frame), wrench=T["geometry_msgs/msg/Wrench"](
                           force=rb_vec((0, 0, 0)), torque=rb_vec(v))), "geometry_msgs/msg/WrenchStamped")
            assert cdr.wrench_stamped(t, frame, (0.0, 0.0, 0.0), v) == ref
            assert cdr.decode_wrench_stamped(ref) == (t, frame, (0.0, 0.0, 0.0), tuple(v.tolist()))
    # a force is carried too
    w = T["geometry_msgs/msg/WrenchStamped"](header=rb_header(5, "body"), wrench=T["geometry_msgs/msg/Wrench"](
        force=rb_vec((1, 2, 3)), torque=rb_vec((4, 5, 6))))
    assert cdr.wrench_stamped(5, "body", [1, 2, 3], [4, 5, 6]) == bytes(STORE.serialize_cdr(w, "geometry_msgs/msg/WrenchStamped"))


def test_magnetic_field_with_and_without_covariance():
    cov = np.diag([1e-14, 2e-14, 3e-14]) + 1e-16
    for frame in FRAMES:
        for t, v in zip(T_NS, VALUES):
            for c in (None, cov):
                ref = both(codecs.magnetic_field_msg(t, frame, v, c),
                           T["sensor_msgs/msg/MagneticField"](header=rb_header(t, frame), magnetic_field=rb_vec(v),
                                                              magnetic_field_covariance=np.zeros(9) if c is None else c.ravel()),
                           "sensor_msgs/msg/MagneticField")
                assert cdr.magnetic_field(t, frame, v, c) == ref
                assert cdr.decode_vector3_stamped(ref) == (t, frame, tuple(v.tolist()))


def test_imu_gyro_sample():
    cov = np.diag([1e-10, 2e-10, 3e-10])
    absent = np.r_[-1.0, np.zeros(8)]
    for t, v in zip(T_NS, VALUES):
        for c in (None, cov):
            rb = T["sensor_msgs/msg/Imu"](header=rb_header(t, "body"), orientation=rb_quat((0, 0, 0, 1)),
                                          orientation_covariance=absent, angular_velocity=rb_vec(v),
                                          angular_velocity_covariance=np.zeros(9) if c is None else c.ravel(),
                                          linear_acceleration=rb_vec((0, 0, 0)), linear_acceleration_covariance=absent)
            ref = both(codecs.gyro_msg(t, v, c), rb, "sensor_msgs/msg/Imu")
            assert cdr.imu(t, "body", v, c) == ref == codecs.gyro_cdr(t, v, c)
            assert cdr.decode_imu(ref) == (t, "body", (0.0, 0.0, 0.0, 1.0), tuple(v.tolist()), (0.0, 0.0, 0.0))
    rb = T["sensor_msgs/msg/Imu"](header=rb_header(3, "imu"), orientation=rb_quat((0.1, 0.2, 0.3, 0.9)),
                                  orientation_covariance=np.zeros(9), angular_velocity=rb_vec((1, 2, 3)),
                                  angular_velocity_covariance=np.zeros(9), linear_acceleration=rb_vec((4, 5, 6)),
                                  linear_acceleration_covariance=np.zeros(9))
    ref = bytes(STORE.serialize_cdr(rb, "sensor_msgs/msg/Imu"))
    assert cdr.imu(3, "imu", [1, 2, 3], None, [0.1, 0.2, 0.3, 0.9], [4, 5, 6]) == ref
    assert cdr.decode_imu(ref) == (3, "imu", (0.1, 0.2, 0.3, 0.9), (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))


def test_quaternion_stamped():
    for frame in FRAMES:
        q = RNG.normal(size=4)
        q /= np.linalg.norm(q)
        ref = both(codecs.quaternion_stamped_msg(7_000_000_001, frame, q),
                   T["geometry_msgs/msg/QuaternionStamped"](header=rb_header(7_000_000_001, frame), quaternion=rb_quat(q)),
                   "geometry_msgs/msg/QuaternionStamped")
        assert cdr.quaternion_stamped(7_000_000_001, frame, q) == ref
        assert cdr.decode_quaternion_stamped(ref) == (7_000_000_001, frame, tuple(q.tolist()))


def rb_odom(t, frame, child, r, q, lin, ang, cov=np.zeros(36)):
    return T["nav_msgs/msg/Odometry"](
        header=rb_header(t, frame), child_frame_id=child,
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](position=rb_vec(r, "geometry_msgs/msg/Point"), orientation=rb_quat(q)),
            covariance=cov),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=rb_vec(lin), angular=rb_vec(ang)), covariance=cov))


def test_odometry_truth_and_orbit_knowledge():
    for t in T_NS:
        r, lin, ang = RNG.normal(size=3) * 7e6, RNG.normal(size=3) * 7e3, RNG.normal(size=3) * 0.1
        q = RNG.normal(size=4)
        q /= np.linalg.norm(q)
        ref = both(codecs.truth_odometry_msg(t, r, q, ang, lin), rb_odom(t, "eci", "body", r, q, lin, ang),
                   "nav_msgs/msg/Odometry")
        assert codecs.truth_odometry_cdr(t, r.reshape(1, 3), q, ang, lin) == ref
        assert cdr.decode_odometry(ref) == (t, "eci", "body", tuple(r.tolist()), tuple(q.tolist()),
                                            tuple(lin.tolist()), tuple(ang.tolist()))
        assert codecs.truth_odometry_from_cdr(ref) == (t, "eci", tuple(r.tolist()), tuple(q.tolist()),
                                                       tuple(ang.tolist()), tuple(lin.tolist()))
        ref = both(codecs.eci_odometry_msg(t, r, lin), rb_odom(t, "eci", "eci", r, (0, 0, 0, 1), lin, (0, 0, 0)),
                   "nav_msgs/msg/Odometry")
        assert codecs.eci_odometry_cdr(t, r, lin) == ref
    for frame, child in [("", ""), ("a", "abc"), ("orbital", "abcdefgh"), ("abcd", "b")]:
        ref = bytes(STORE.serialize_cdr(rb_odom(9, frame, child, (1, 2, 3), (0, 0, 0, 1), (4, 5, 6), (7, 8, 9)),
                                        "nav_msgs/msg/Odometry"))
        assert cdr.odometry_msg(9, frame, child, [1, 2, 3], [0, 0, 0, 1], [4, 5, 6], [7, 8, 9]) == ref
    # a third party's covariances are skipped, not misread
    ref = bytes(STORE.serialize_cdr(rb_odom(9, "eci", "body", (1, 2, 3), (0, 0, 0, 1), (4, 5, 6), (7, 8, 9),
                                            cov=np.arange(36.0)), "nav_msgs/msg/Odometry"))
    assert cdr.decode_odometry(ref)[3:] == ((1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0), (4.0, 5.0, 6.0), (7.0, 8.0, 9.0))


@pytest.mark.parametrize("fields", [("position", "velocity", "effort"), ("velocity",), ("effort",), (),
                                    ("position",), ("position", "effort")])
@pytest.mark.parametrize("names", [["wheel_0", "wheel_1", "wheel_2"], ["wheel_0"], ["w0", "wheel_10", "a", "b"]])
def test_joint_state(fields, names):
    n = len(names)
    vals = {f: RNG.normal(size=n) for f in fields}
    for frame in ("body", "abcdefgh", ""):
        rb = T["sensor_msgs/msg/JointState"](header=rb_header(5_000_000_000, frame), name=names,
                                             **{f: vals.get(f, np.zeros(0)) for f in ("position", "velocity", "effort")})
        if frame == "body":        # what the nodes built with rclpy messages (frame body)
            ref = both(codecs.joint_state_msg(5_000_000_000, names, **vals), rb, "sensor_msgs/msg/JointState")
        else:
            ref = bytes(STORE.serialize_cdr(rb, "sensor_msgs/msg/JointState"))
        assert cdr.joint_state(5_000_000_000, frame, names, **vals) == ref
        t, fr, nm, pos, vel, eff = cdr.decode_joint_state(ref)
        assert (t, fr, nm) == (5_000_000_000, frame, tuple(names))
        for f, got in zip(("position", "velocity", "effort"), (pos, vel, eff)):
            assert got == (tuple(vals[f].tolist()) if f in vals else ())


def test_string():
    String = codecs.msg_class("std_msgs/msg/String")
    for text in ("", "bdot", "detumble", "wheel_lead_out", "hold", "x" * 13):
        ref = both(String(data=text), T["std_msgs/msg/String"](data=text), "std_msgs/msg/String")
        assert cdr.string_msg(text) == ref
        assert cdr.decode_string(ref) == text


def test_decoders_refuse_what_they_cannot_read():
    good = cdr.vector3_stamped(1, "body", (1.0, 2.0, 3.0))
    big_endian = b"\x00\x00" + good[2:]
    for decode in (cdr.decode_vector3_stamped, cdr.decode_odometry, cdr.decode_joint_state, cdr.decode_imu,
                   cdr.decode_string):
        with pytest.raises(cdr.CdrError):
            decode(big_endian)
        with pytest.raises(cdr.CdrError):
            decode(good[:10])
    with pytest.raises(cdr.CdrError):
        cdr.decode_vector3_stamped(good[:-1])
    with pytest.raises(cdr.CdrError):
        cdr.decode_odometry(good)          # a Vector3Stamped is too short for an Odometry
    js = cdr.joint_state(1, "body", ["wheel_0", "wheel_1"], velocity=[1.0, 2.0])
    with pytest.raises(cdr.CdrError):
        cdr.decode_joint_state(js[:-4])
    # a frame string whose length runs past the end
    bad = bytearray(good)
    bad[12:16] = (10**6).to_bytes(4, "little")
    with pytest.raises(cdr.CdrError):
        cdr.decode_vector3_stamped(bytes(bad))
    assert issubclass(cdr.CdrError, ValueError)


def test_valid_truth_odometry():
    """What the environment and the sensors accept of /truth/odom: frame eci, finite, a unit
    quaternion, a radius above 6000 km; anything else (or unreadable bytes) is None."""
    ok = codecs.truth_odometry_cdr(7, [7.0e6, 0.0, 0.0], [0.0, 0.0, 0.6, 0.8], [1e-3, 0.0, 0.0], [0.0, 7.5e3, 0.0])
    assert codecs.valid_truth_odometry(ok) == (7, (7.0e6, 0.0, 0.0), (0.0, 0.0, 0.6, 0.8), (1e-3, 0.0, 0.0),
                                               (0.0, 7.5e3, 0.0))
    for bad in (cdr.odometry_msg(7, "body", "body", [7.0e6, 0, 0], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0]),
                codecs.truth_odometry_cdr(7, [7.0e6, 0, 0], [0, 0, 0, 1], [math.nan, 0, 0], [0, 0, 0]),
                codecs.truth_odometry_cdr(7, [7.0e6, 0, 0], [0, 0, 0.5, 0.5], [0, 0, 0], [0, 0, 0]),
                codecs.truth_odometry_cdr(7, [5.0e6, 0, 0], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0]),
                ok[:40], b"\x00\x00" + ok[2:]):
        assert codecs.valid_truth_odometry(bad) is None
