"""Issue 3 item 4: the stereo scenario runs the planner with the graph; the latched program and
timeline reach the recorder and the bag."""
import os

import numpy as np
import pytest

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
    # issue 15: the camera in the view: /tf every tick (0.2 s), the boresight ray once a second; in
    # the orbital hold the body -z boresight looks at nadir, so the ray is the altitude long
    counts = B.topic_counts(result["bag"])
    assert counts["/tf"] == 151 and counts["/viewer/vectors"] == 31 and counts["/tf_static"] == 1
    mounts = {tr.child_frame_id: tr for tr in B.read_messages(result["bag"], ["/tf_static"])["/tf_static"][0][1].transforms}
    assert (mounts["camera"].header.frame_id, mounts["camera"].transform.rotation.x) == ("body", 1.0)
    scene = B.read_messages(result["bag"], ["/viewer/scene"])["/viewer/scene"][0][1].markers
    assert ("camera", "camera") in {(m.ns, m.header.frame_id) for m in scene}
    truth = B.truth_arrays(result["bag"])
    for t_ns, ma in B.read_messages(result["bag"], ["/viewer/vectors"])["/viewer/vectors"]:
        ground = {m.id: m for m in ma.markers if m.ns == "footprint"}[1]
        i = int(np.searchsorted(truth["t_s"], t_ns / 1e9))
        altitude = np.linalg.norm(truth["r_eci"][i]) - 6371.0e3
        assert ground.header.frame_id == "camera" and abs(ground.pose.position.z - altitude) < 1e-3 * altitude


@pytest.mark.parametrize("layout", ["processes", "composed"])
def test_stereo_pair_flown_on_wheels_over_dds(dds_env, layout):
    """Issue 7: the wheel_track controller flies the Fig. 3-5 program over DDS (composed too:
    the chain's own messages must not keep the program, which comes from the planner's
    process, from being taken); shortened by
    starting the run 900 s into the pass (the orbit's start phase and the plan's t = 0 moved
    together, so the plan and the sim describe the same pass). The bag has the program, the
    wheel topics, the stereo analysis acquires the pair, and the in-process driver given the same
    program reproduces the graph bit for bit."""
    from sat_sim.stereo_analysis import analyse_stereo_bag, format_stereo_summary
    from stereo_planner.geometry import orbital_rate
    path = os.path.join(SCENARIOS, "stereo.yaml")
    shift = 900.0
    n = float(orbital_rate(6371e3 + 650e3))
    u0 = 60.0 + np.degrees(n * shift)
    over = [("stereo_planner:ascending_node_time_s", -shift)]
    planner = planner_section(path, over)
    overrides = [("run.duration_s", 1500.0 - shift), ("orbit.argument_of_latitude_deg", u0)]
    _, result = run_dds(dds_env / "run", "stereo", overrides, extra_nodes=[("stereo_planner", planner)],
                        layout=layout)
    assert all(c == 0 for c in result["exit_codes"].values()), result["errors"]
    counts = B.topic_counts(result["bag"])
    assert counts["/stereo/program"] == 1 and counts["/stereo/timeline"] == 1
    assert counts["/actuators/wheel_torque_cmd"] == counts["/truth/odom"] == 3001
    s = analyse_stereo_bag(result["bag"])
    print(format_stereo_summary(s))
    assert s["acquired"], s["reason"]
    for im in s["images"]:
        assert im["lines"] == 5500 and im["miss_m"]["max"] < 100.0
        assert im["pointing_error_deg"]["max"] < 0.01
    lim = {x["quantity"]: x for x in s["wheels"]["limits"]}
    assert not lim["momentum [N m s]"]["hit"] and min(lim["momentum [N m s]"]["margin"]) > 0.3
    modes = [m.data for _, m in B.read_messages(result["bag"], ["/controller/mode"])["/controller/mode"]]
    assert modes[0] == "wheel_hold" and "wheel_program" in modes and "wheel_lead_out" in modes
    # the in-process driver with the same program is bit-identical to the graph
    from satsim_testing import scenario_params
    from sat_sim.driver import InProcessDriver
    from sat_sim.stereo_program import attach_stereo_program
    drv = InProcessDriver(scenario_params("stereo", overrides), [1])
    attach_stereo_program(drv.controller, planner)
    ref = drv.run()
    truth = B.truth_arrays(result["bag"])
    for key in ("q", "omega"):
        assert np.array_equal(truth[key], ref[key][0]), key
    _, _, cmd = B.joint_arrays(result["bag"], "/actuators/wheel_torque_cmd")
    assert np.array_equal(cmd, ref["wheel_torque_cmd"][0][:len(cmd)])
