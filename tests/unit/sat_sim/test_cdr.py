"""Issue 15 item 1: the recorder's hand-written CDR (sat_sim.cdr) against the rosbags type store's
serialiser (an independent implementation of the same wire format): byte for byte for what it
writes, field for field for what it reads."""
import numpy as np
from rosbags.typesys import Stores, get_typestore

from sat_common.cdr import decode_odometry, decode_vector3_stamped
from sat_sim import cdr

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types


def header(t_ns, frame):
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9),
                                    frame_id=frame)


def vec3(x, y, z, kind="geometry_msgs/msg/Vector3"):
    return T[kind](x=float(x), y=float(y), z=float(z))


def test_vector3_stamped_is_byte_identical():
    for frame in ("", "a", "body", "orbital", "abcdefgh", "camera_optical"):
        msg = T["geometry_msgs/msg/Vector3Stamped"](header=header(12_345_678_901, frame), vector=vec3(1.5, -2.0, 3e-9))
        assert cdr.vector3_stamped(12_345_678_901, frame, (1.5, -2.0, 3e-9)) == \
            bytes(STORE.serialize_cdr(msg, "geometry_msgs/msg/Vector3Stamped"))


def test_tf_message_is_byte_identical():
    tfs = [("eci", "ecef", (0.0, 0.0, 0.0), (0.0, 0.0, 0.6, 0.8)),
           ("eci", "orbital", (7.0e6, -1.0, 2.0), (0.1, 0.2, 0.3, 0.9)),
           ("orbital", "body", (0.0, 0.0, 0.0), (0.5, 0.5, 0.5, 0.5))]
    ts = [T["geometry_msgs/msg/TransformStamped"](
        header=header(3_000_000_000, pa), child_frame_id=ch,
        transform=T["geometry_msgs/msg/Transform"](translation=vec3(*t),
                                                   rotation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3])))
        for pa, ch, t, q in tfs]
    ref = bytes(STORE.serialize_cdr(T["tf2_msgs/msg/TFMessage"](transforms=ts), "tf2_msgs/msg/TFMessage"))
    assert cdr.tf_message(3_000_000_000, tfs) == ref
    assert cdr.tf_message(0, []) == bytes(STORE.serialize_cdr(T["tf2_msgs/msg/TFMessage"](transforms=[]),
                                                              "tf2_msgs/msg/TFMessage"))


def test_marker_array_round_trips_through_rosbags():
    markers = [cdr.Marker("earth", 0, cdr.SPHERE, "ecef", scale=(2.0, 2.0, 2.0), color=(0.1, 0.2, 0.3, 1.0)),
               cdr.Marker("body", 3, cdr.TRIANGLE_LIST, "body", points=np.arange(18.0).reshape(6, 3),
                          colors=np.tile([1.0, 0.5, 0.25, 1.0], (6, 1))),
               cdr.Marker("vectors", 10, cdr.TEXT_VIEW_FACING, "orbital", position=(1.0, 2.0, 3.0), text="Sun"),
               cdr.Marker("vectors", 2, cdr.ARROW, "orbital", action=cdr.DELETE, frame_locked=False)]
    data = cdr.marker_array(5_000_000_007, markers)
    msg = STORE.deserialize_cdr(data, "visualization_msgs/msg/MarkerArray")
    assert bytes(STORE.serialize_cdr(msg, "visualization_msgs/msg/MarkerArray")) == data
    m = msg.markers
    assert [x.ns for x in m] == ["earth", "body", "vectors", "vectors"] and [x.id for x in m] == [0, 3, 10, 2]
    assert m[0].type == 2 and m[0].scale.x == 2.0 and np.isclose(m[0].color.g, 0.2)
    assert m[0].header.stamp.sec == 5 and m[0].header.stamp.nanosec == 7 and m[0].header.frame_id == "ecef"
    assert [(p.x, p.y, p.z) for p in m[1].points][-1] == (15.0, 16.0, 17.0) and len(m[1].colors) == 6
    assert m[2].text == "Sun" and m[2].pose.position.z == 3.0 and m[2].frame_locked
    assert m[3].action == 2 and not m[3].frame_locked and m[3].lifetime.sec == 0


def test_decoders_read_what_rosbags_writes():
    cov = np.zeros(36)
    odom = T["nav_msgs/msg/Odometry"](
        header=header(42_100_000_000, "eci"), child_frame_id="body",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](position=vec3(1.0, 2.0, 3.0, "geometry_msgs/msg/Point"),
                                             orientation=T["geometry_msgs/msg/Quaternion"](x=0.1, y=0.2, z=0.3, w=0.9)),
            covariance=cov),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=vec3(4.0, 5.0, 6.0), angular=vec3(7.0, 8.0, 9.0)), covariance=cov))
    t, _, _, pos, ori, lin, ang = decode_odometry(bytes(STORE.serialize_cdr(odom, "nav_msgs/msg/Odometry")))
    assert t == 42_100_000_000 and pos == (1.0, 2.0, 3.0) and ori == (0.1, 0.2, 0.3, 0.9)
    assert lin == (4.0, 5.0, 6.0) and ang == (7.0, 8.0, 9.0)
    mf = T["sensor_msgs/msg/MagneticField"](header=header(1, "body"), magnetic_field=vec3(1e-5, -2e-5, 3e-5),
                                            magnetic_field_covariance=np.zeros(9))
    data = bytes(STORE.serialize_cdr(mf, "sensor_msgs/msg/MagneticField"))
    assert decode_vector3_stamped(data)[::2] == (1, (1e-5, -2e-5, 3e-5)) and cdr.little_endian(data)
    vs = bytes(STORE.serialize_cdr(T["geometry_msgs/msg/Vector3Stamped"](header=header(2, "body"), vector=vec3(1, 2, 3)),
                                   "geometry_msgs/msg/Vector3Stamped"))
    assert decode_vector3_stamped(vs)[::2] == (2, (1.0, 2.0, 3.0))
    assert not cdr.little_endian(b"\x00\x00\x00\x00")
