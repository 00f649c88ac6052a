"""Issue 17, item 5: the closed loop with wheels flies the stereo pair of a real target (Pico,
Azores; scenario stereo_real: the realistic TLE, the epoch's Earth rotation) over DDS, and the
recorded truth attitude's footprint on the WGS-84 ellipsoid is checked against the plan; the
in-process driver given the same programme reproduces the graph bit for bit."""
import os

import numpy as np

from satsim_testing import SCENARIOS, scenario_params
from integration.conftest import run_dds
from sat_sim import bag as B
from sat_sim.scenario import planner_section


def test_real_target_pair_flown_on_wheels_over_dds_hits_the_planned_lines(dds_env):
    from sat_sim.stereo_analysis import REAL_FOOTPRINT_LIMIT_M, analyse_stereo_bag, format_stereo_summary
    planner = planner_section(os.path.join(SCENARIOS, "stereo_real.yaml"))
    _, result = run_dds(dds_env / "run", "stereo_real", extra_nodes=[("stereo_planner", planner)])
    assert all(c == 0 for c in result["exit_codes"].values()), result["errors"]
    counts = B.topic_counts(result["bag"])
    assert counts["/stereo/program"] == 1 and counts["/stereo/timeline"] == 1
    assert counts["/truth/odom"] == 2101                         # 420 s at 5 Hz
    tl = B.strings(result["bag"], "/stereo/timeline")[0]
    assert tl["target_mode"] == "real" and tl["summary"]["strip"]["name"] == "Pico"
    s = analyse_stereo_bag(result["bag"])
    print(format_stereo_summary(s))
    assert s["acquired"], s["reason"]
    fp = s["footprint"]
    assert fp["passed"] and fp["limit_m"] == REAL_FOOTPRINT_LIMIT_M
    for im in s["images"]:
        assert im["lines"] == 450 and im["lines_off_earth"] == 0
        assert im["footprint"]["max_m"] < 25.0                    # measured 4.9 m and 9.2 m
        assert im["pointing_error_deg"]["max"] < 0.002            # measured 0.0004, 0.0007 deg
    lim = {x["quantity"]: x for x in s["wheels"]["limits"]}
    assert not lim["momentum [N m s]"]["hit"] and min(lim["momentum [N m s]"]["margin"]) > 0.5
    modes = [m.data for _, m in B.read_messages(result["bag"], ["/controller/mode"])["/controller/mode"]]
    assert modes[0] == "wheel_hold" and "wheel_program" in modes and "wheel_lead_out" in modes
    # the in-process driver with the same programme is bit-identical to the graph
    from sat_sim.driver import InProcessDriver
    from sat_sim.stereo_program import attach_stereo_program
    drv = InProcessDriver(scenario_params("stereo_real"), [1])
    attach_stereo_program(drv.controller, planner)
    ref = drv.run()
    truth = B.truth_arrays(result["bag"])
    for key in ("q", "omega", "r_eci"):
        assert np.array_equal(truth[key], ref[key][0]), key
    _, _, cmd = B.joint_arrays(result["bag"], "/actuators/wheel_torque_cmd")
    assert np.array_equal(cmd, ref["wheel_torque_cmd"][0][:len(cmd)])
