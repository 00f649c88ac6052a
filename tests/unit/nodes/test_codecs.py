"""sat_common.codecs: a quantity that crosses a topic arrives with the bits it left with, in the
frame and field order the topic contract names (hand-written expectations below)."""
import numpy as np
from rclpy.serialization import serialize_message

from sat_common.cdr import decode_vector3_stamped, decode_wrench_stamped
from sat_common.codecs import (eci_odometry_msg, gyro_msg, joint_state_msg, magnetic_field_msg,
                               quaternion_stamped_msg, truth_odometry_from_cdr, truth_odometry_msg,
                               valid_truth_odometry, vector3_stamped_msg, wrench_torque_msg)

RNG = np.random.default_rng(5)


def test_truth_odometry_round_trips_bit_for_bit():
    r = np.array([[7.0e6, -1.0e3, 3.0e2]]) + RNG.standard_normal((1, 3))
    q = RNG.standard_normal(4)
    q = (q / np.linalg.norm(q))[None]
    w, vb = RNG.standard_normal((1, 3)) * 1e-2, RNG.standard_normal((1, 3)) * 7e3
    msg = truth_odometry_msg(1_500_000_000, r[0], q[0], w[0], vb[0])
    assert (msg.header.frame_id, msg.child_frame_id) == ("eci", "body")
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1, 500_000_000)
    # read back as the nodes read it: the serialised message through the CDR decoder
    t_ns, _, r2, q2, w2, vb2 = (x if k < 2 else np.array([x]) for k, x in
                                enumerate(truth_odometry_from_cdr(serialize_message(msg))))
    assert t_ns == 1_500_000_000
    for a, b in ((r, r2), (q, q2), (w, w2), (vb, vb2)):
        assert a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))
    def is_valid(m):
        return valid_truth_odometry(serialize_message(m)) is not None
    assert is_valid(msg)
    assert not is_valid(truth_odometry_msg(0, [1.0e6, 0.0, 0.0], q[0], w[0], vb[0]))  # inside the Earth
    assert not is_valid(truth_odometry_msg(0, r[0], [0.0, 0.0, 0.0, 2.0], w[0], vb[0]))


def test_vectors_keep_their_frames_and_values():
    B = np.array([1.25e-5, -3.5e-5, 4.0e-6])
    m = magnetic_field_msg(10, "body", B)
    assert m.header.frame_id == "body" and np.array_equal(
        np.array([decode_vector3_stamped(serialize_message(m))[2]]), B[None])
    v = vector3_stamped_msg(10, "eci", B[None])
    assert v.header.frame_id == "eci" and list(decode_vector3_stamped(serialize_message(v))[2]) == B.tolist()
    t = wrench_torque_msg(10, "body", [1e-7, -2e-7, 3e-7])
    assert list(decode_wrench_stamped(serialize_message(t))[3]) == [1e-7, -2e-7, 3e-7]
    assert (t.wrench.force.x, t.wrench.force.y, t.wrench.force.z) == (0.0, 0.0, 0.0)


def test_sensor_messages():
    g = gyro_msg(0, [0.1, -0.2, 0.3])
    assert (g.angular_velocity.x, g.angular_velocity.y, g.angular_velocity.z) == (0.1, -0.2, 0.3)
    assert g.orientation_covariance[0] == -1.0 and g.linear_acceleration_covariance[0] == -1.0
    a = quaternion_stamped_msg(0, "orbital", [0.0, 0.6, 0.0, 0.8])
    assert a.header.frame_id == "orbital" and (a.quaternion.y, a.quaternion.w) == (0.6, 0.8)
    o = eci_odometry_msg(0, [7.0e6, 1.0, 2.0], [3.0, 7.5e3, 4.0])
    assert (o.header.frame_id, o.child_frame_id) == ("eci", "eci")
    assert (o.pose.pose.position.x, o.twist.twist.linear.y, o.pose.pose.orientation.w) == (7.0e6, 7.5e3, 1.0)
    js = joint_state_msg(0, ["wheel_0", "wheel_1"], velocity=np.array([1.5, -2.0]))
    assert js.header.frame_id == "body" and list(js.name) == ["wheel_0", "wheel_1"]
    assert list(js.velocity) == [1.5, -2.0] and list(js.effort) == [] and list(js.position) == []
