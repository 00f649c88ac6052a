"""Issue 3 item 4: the stereo scenario runs the planner with the graph; the latched program and
timeline reach the recorder and the bag."""
import os

import numpy as np

from satsim_testing import SCENARIOS
from integration.conftest import run_dds
from sat_sim import bag as B
from sat_sim.scenario import planner_section


def test_stereo_program_is_recorded(dds_env):
    path = os.path.join(SCENARIOS, "stereo.yaml")
    planner = planner_section(path)
    _, result = run_dds(dds_env / "run", "stereo", [("run.duration_s", 30.0)],
                        extra_nodes=[("stereo_planner", planner)])
    assert result["exit_codes"]["stereo_planner"] == 0
    prog = B.read_messages(result["bag"], ["/stereo/program"])["/stereo/program"]
    assert len(prog) == 1
    t_log, msg = prog[0]
    assert t_log == 0 and msg.header.frame_id == "orbital" and msg.joint_names == ["body"]
    tl = B.strings(result["bag"], "/stereo/timeline")[0]
    assert tl["feasible"] and tl["t_n1"] < tl["t_k1"] < tl["t_n2"] < tl["t_k2"]
    q = np.array([[p.transforms[0].rotation.x, p.transforms[0].rotation.y, p.transforms[0].rotation.z,
                   p.transforms[0].rotation.w] for p in msg.points])
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    t = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in msg.points])
    assert np.all(np.diff(t) > 0) and abs(t[0] - tl["t_n1"]) < 1.0 and abs(t[-1] - tl["t_k2"]) < 1.0
