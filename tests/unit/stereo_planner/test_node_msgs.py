"""Message conversion of the planner's topics and the conversion of its parameters into the
core's inputs (no DDS, no rclpy.init)."""
import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from stereo_planner.errors import StereoInputError
from stereo_planner.messages import program_to_msg, timeline_to_json, timeline_to_msg
from stereo_planner.parameters import PARAMETERS, build_inputs
from stereo_planner.planner import plan_stereo_pair


def test_program_message_fields(fig35_exact):
    t0 = 5000.25
    msg = program_to_msg(fig35_exact, 1.0, t0)
    tl = fig35_exact.timeline
    assert msg.header.frame_id == "orbital" and msg.joint_names == ["body"]
    assert msg.header.stamp.sec == 5000 and msg.header.stamp.nanosec == 250_000_000
    n = int(math.floor(tl.t_k2_s - tl.t_n1_s)) + 2
    assert len(msg.points) == n
    first, last = msg.points[0], msg.points[-1]
    t_first = first.time_from_start.sec + first.time_from_start.nanosec * 1e-9
    t_last = last.time_from_start.sec + last.time_from_start.nanosec * 1e-9
    assert t_first == pytest.approx(tl.t_n1_s, abs=1e-8) and t_last == pytest.approx(tl.t_k2_s, abs=1e-8)
    q = first.transforms[0].rotation
    rot = Rotation.from_quat([q.x, q.y, q.z, q.w])
    # body -z boresight in the orbital frame: forward (-X) and left (+Y), downward
    b = rot.apply([0.0, 0.0, -1.0])
    th, ph = fig35_exact.images[0].angles_rad[0, :2]
    np.testing.assert_allclose(b, [-math.cos(ph) * math.sin(th), math.sin(ph),
                                   -math.cos(ph) * math.cos(th)], atol=1e-6)
    assert b[0] > 0.4 and b[1] > 0.1 and b[2] < -0.5
    # mid-slew: the body rate is mostly about body y (pitch), positive
    mid = msg.points[len(msg.points) // 2]
    w = mid.velocities[0].angular
    assert w.y > 0.02 and abs(w.y) > abs(w.x)
    assert len(mid.accelerations) == 1


def test_timeline_json(fig35_exact):
    d = json.loads(timeline_to_json(fig35_exact, 100.0))
    tl = fig35_exact.timeline
    for k in ("t_n1", "t_k1", "t_n2", "t_k2"):
        assert d[k] == pytest.approx(100.0 + getattr(tl, k + "_s"))
    assert d["slew_duration_s"] == pytest.approx(tl.slew_duration_s)
    assert d["total_time_s"] == pytest.approx(tl.total_s)
    assert d["feasible"] is True and d["reason"] == "" and d["method"] == "exact"
    assert d["options"]["timeline"] == "centred"
    assert json.loads(timeline_to_msg(fig35_exact, 100.0).data) == d


def test_infeasible_plan_messages():
    task, opts, table, step, t0 = build_inputs(dict(PARAMETERS, strip_length_km=700.0))
    plan = plan_stereo_pair(task, opts, table)
    assert program_to_msg(plan, step, t0).points == []
    d = json.loads(timeline_to_json(plan, t0))
    assert d["feasible"] is False and "(11)" in d["reason"] and d["t_n1"] is None


@pytest.mark.parametrize("change,word", [
    ({"strip_length_km": -1.0}, "length_m"),
    ({"target_latitude_deg": 85.0}, "reach"),
    ({"method": "magic"}, "method"),
    ({"program_step_s": 0.0}, "program_step_s"),
    ({"retarget_table_angles_deg": [0.0, 30.0, 20.0], "retarget_table_times_s": [0.0, 5.0, 6.0]}, "ascending"),
    ({"altitude_km": "high"}, "altitude_km"),
])
def test_build_inputs_rejects_bad_parameters(change, word):
    with pytest.raises(StereoInputError, match=word):
        build_inputs(dict(PARAMETERS, **change))


def test_the_planner_core_imports_no_rclpy():
    """Other modules (the in-process driver, the stereo analysis, the scenario loader) take the
    planner's parameters, inputs and messages from modules that do not import rclpy."""
    import subprocess
    import sys
    code = ("import sys, stereo_planner.parameters, stereo_planner.messages, stereo_planner.planner; "
            "import sat_sim.stereo_program; "
            "sys.exit(1 if 'rclpy' in sys.modules or 'stereo_planner.planner_node' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code], timeout=120).returncode == 0
