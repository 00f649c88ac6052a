"""sat_common.codecs' /stereo/program codec (issue 13 item 4): the planner node, the in-process
driver and the wheel_track controller share one encoder and one decoder; the rotations, rates
and accelerations cross the topic as float64 with their bits, the times as whole nanoseconds."""
import subprocess
import sys

import numpy as np
import pytest

from sat_common.codecs import stereo_program_arrays, stereo_program_msg

RNG = np.random.default_rng(13)


def _bits_equal(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def _program(k):
    q = RNG.standard_normal((k, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return q, RNG.standard_normal((k, 3)) * 1e-2, RNG.standard_normal((k, 3)) * 1e-4


def test_round_trip_is_exact():
    q, w, dw = _program(7)
    rel = np.array([0.0, 0.5, 1.0, 1.25, 2.0, 2.5, 3.75])     # whole nanoseconds, exact in binary
    msg = stereo_program_msg(5000.25, rel, q, w, dw)
    # the contract's fields (sat_common.interface): frame orbital, one joint "body"
    assert msg.header.frame_id == "orbital" and list(msg.joint_names) == ["body"]
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (5000, 250_000_000)
    assert [(p.time_from_start.sec, p.time_from_start.nanosec) for p in msg.points] == [
        (0, 0), (0, 500_000_000), (1, 0), (1, 250_000_000), (2, 0), (2, 500_000_000), (3, 750_000_000)]
    pt = msg.points[3]
    assert (pt.transforms[0].rotation.x, pt.transforms[0].rotation.w) == (q[3, 0], q[3, 3])
    assert (pt.velocities[0].angular.y, pt.accelerations[0].angular.z) == (w[3, 1], dw[3, 2])
    t, q2, w2, dw2 = stereo_program_arrays(msg)
    assert _bits_equal(q, q2) and _bits_equal(w, w2) and _bits_equal(dw, dw2)
    # sim times = stamp + time_from_start, to the nanosecond (a 1e-9 s step is not exact in binary)
    np.testing.assert_allclose(t, 5000.25 + rel, rtol=0, atol=1e-9)
    assert t.shape == (7,) and np.all(np.diff(t) > 0)


def test_times_round_to_the_nearest_nanosecond():
    q, w, dw = _program(2)
    msg = stereo_program_msg(10.0, [0.9999999996, 2.0000000004], q, w, dw)
    assert [(p.time_from_start.sec, p.time_from_start.nanosec) for p in msg.points] == [(1, 0), (2, 0)]
    msg = stereo_program_msg(7.1234567894, [0.0, 1.0], q, w, dw)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (7, 123_456_789)


def test_empty_program_and_missing_fields():
    empty = stereo_program_msg(3.0, np.zeros(0), np.zeros((0, 4)), np.zeros((0, 3)), np.zeros((0, 3)))
    assert empty.points == [] and empty.header.stamp.sec == 3
    t, q, w, dw = stereo_program_arrays(empty)
    assert (t.shape, q.shape, w.shape, dw.shape) == ((0,), (0, 4), (0, 3), (0, 3))
    # a point without velocities/accelerations decodes to zeros there; without a transform it
    # raises (the controller node counts that message as rejected)
    q0, w0, dw0 = _program(2)
    msg = stereo_program_msg(0.0, [0.0, 1.0], q0, w0, dw0)
    msg.points[1].velocities = []
    msg.points[1].accelerations = []
    _, _, w, dw = stereo_program_arrays(msg)
    assert _bits_equal(w, [w0[0], [0.0, 0.0, 0.0]]) and _bits_equal(dw, [dw0[0], [0.0, 0.0, 0.0]])
    msg.points[0].transforms = []
    with pytest.raises(IndexError):
        stereo_program_arrays(msg)


def test_planner_message_decodes_to_the_plan_and_the_controller_tracks_it(fig35_exact_plan):
    """The planner's message (stereo_planner.messages.program_to_msg, the node's and the
    in-process driver's) carries the programme's body attitude/rate/acceleration bit for bit,
    and the wheel_track controller's program is built from exactly these arrays."""
    from sat_controller.wheel_control import AttitudeProgram, WheelTrackController
    from stereo_planner.attitude import body_acceleration, body_quaternion, body_rate
    from stereo_planner.messages import program_to_msg
    plan = fig35_exact_plan
    prog = plan.program(1.0)
    msg = program_to_msg(plan, 1.0, 100.0)
    t, q, w, dw = stereo_program_arrays(msg)
    assert _bits_equal(q, body_quaternion(prog.angles_rad))
    assert _bits_equal(w, body_rate(prog.angles_rad, prog.rates_rad_s))
    assert _bits_equal(dw, body_acceleration(prog.angles_rad, prog.rates_rad_s, prog.accels_rad_s2))
    np.testing.assert_allclose(t, 100.0 + prog.t_s, rtol=0, atol=1e-9)
    law = WheelTrackController(1, np.diag([1.0, 2.0, 3.0]), np.eye(3), 1e-3, 0.01, 0.2)
    law.set_program_msg(msg)
    direct = AttitudeProgram(t, q, w, dw, **law.slews)
    for name in ("t", "q", "w", "dw", "seg"):
        assert _bits_equal(getattr(law.program, name), getattr(direct, name)), name
    assert _bits_equal(AttitudeProgram.from_trajectory_msg(msg).q, direct.q)


@pytest.fixture(scope="module")
def fig35_exact_plan():
    from stereo_planner.planner import PlannerOptions, StereoTask, plan_stereo_pair
    return plan_stereo_pair(StereoTask(), PlannerOptions(method="exact"))


def test_codecs_import_no_rclpy_and_the_controller_core_no_ros_package():
    """The codecs need only the message packages (so the planner's messages and the in-process
    driver build them without rclpy); the controller core loads them only with a message."""
    checks = (("sat_common.codecs", ("rclpy",)),
              ("sat_controller.wheel_control, sat_sim.driver",
               ("rclpy", "trajectory_msgs", "nav_msgs", "sat_common.codecs")))
    for modules, absent in checks:
        code = (f"import sys, {modules}; bad = [m for m in {absent!r} if m in sys.modules]; "
                "sys.exit(str(bad) if bad else 0)")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, (modules, out.stderr[-2000:])
