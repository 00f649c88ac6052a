"""The run's files from the topic contract (sat_sim.run_files): the graph the launcher derives
from interface.TOPICS against the graph written out by hand from what each node subscribes to
(sensors: /truth/odom, /environment/magnetic_field, /truth/wheels with wheels; environment:
/truth/odom; controller: its mode's inputs; dynamics: /actuators/dipole_cmd,
/environment/torque/held, /actuators/wheel_torque_cmd with wheels), the start-up waits written
into params.yaml, the start order and the node commands."""
import json
import os

import yaml

from sat_sim import run_files as rf
from sat_sim.scenario import planner_section, resolve_scenario
from satsim_testing import SCENARIOS

# by hand: topic -> (publisher, subscribers besides the recorder), magnetometer-only controller
BY_HAND = {
    "/clock": ("dynamics", []),
    "/truth/odom": ("dynamics", ["environment", "sensors"]),
    "/environment/magnetic_field": ("environment", ["sensors"]),
    "/environment/torque/held": ("environment", ["dynamics"]),
    "/sensors/magnetometer": ("sensors", ["controller"]),
    "/sensors/gyro": ("sensors", []),
    "/sensors/attitude": ("sensors", []),
    "/sensors/orbit": ("sensors", []),
    "/actuators/dipole_cmd": ("controller", ["dynamics"]),
}
WHEELS_BY_HAND = {
    "/truth/wheels": ("dynamics", ["sensors"]),
    "/sensors/wheels": ("sensors", ["controller"]),
    "/actuators/wheel_torque_cmd": ("controller", ["dynamics"]),
}


def test_nodes_from_the_contract():
    assert rf.TICKING_NODE == "dynamics"
    assert rf.CORE_NODES == ("dynamics", "environment", "sensors", "controller")
    assert rf.OPTIONAL_NODES == ("stereo_planner",)
    assert rf.node_executable("stereo_planner") == "planner_node"
    assert rf.node_executable("sensors") == "sensors_node"


def test_lockstep_graph_matches_the_nodes_subscriptions():
    assert rf.lockstep_graph(False, ("/sensors/magnetometer",)) == BY_HAND
    g = rf.lockstep_graph(True, ("/sensors/magnetometer", "/sensors/wheels"))
    assert g == dict(BY_HAND, **WHEELS_BY_HAND)
    g = rf.lockstep_graph(False, ("/sensors/gyro", "/sensors/attitude"))
    assert g["/sensors/gyro"][1] == ["controller"] and g["/sensors/magnetometer"][1] == []


def test_startup_waits_count_the_recorder_where_it_records():
    g = rf.lockstep_graph(False, ("/sensors/magnetometer",))
    everything = set(rf.default_recorded_topics())
    assert "/satsim/recorder_progress" not in everything and "/clock" in everything
    wait, expected = rf.startup_waits(g, everything)
    assert wait["/truth/odom"] == [1, 3] and wait["/clock"] == [1, 1] and wait["/sensors/gyro"] == [1, 1]
    assert "/stereo/program" not in wait and "/truth/wheels" not in wait
    assert expected["/truth/odom"] == 3 and expected["/controller/mode"] == 1
    assert expected["/satsim/recorder_progress"] == 0 and expected["/stereo/program"] == 1
    wait, expected = rf.startup_waits(g, {"/truth/odom"}, wait_for_program=True)
    assert wait["/truth/odom"] == [1, 3] and wait["/sensors/magnetometer"] == [1, 1]
    assert wait["/stereo/program"] == [1, 1] and expected["/controller/mode"] == 0
    # the recorder's matching: its recorded stream topics only (not the latched program)
    assert rf.recorder_matched(wait, {"/truth/odom", "/stereo/program"}) == {"/truth/odom": 1}


def test_write_run_files_stereo(tmp_path):
    path = os.path.join(SCENARIOS, "stereo.yaml")
    res = resolve_scenario(path, [("scenario", "stereo")])
    planner = planner_section(path, [("scenario", "stereo")])
    f = rf.write_run_files(res, str(tmp_path), "stereo", extra_nodes=[("stereo_planner", planner)])
    assert f.start_order == ["recorder", "environment", "sensors", "controller", "stereo_planner", "dynamics"]
    assert os.path.basename(f.commands["stereo_planner"][0]) == "planner_node"
    assert f.commands["dynamics"][1:] == ["--ros-args", "--params-file", f.params_file]
    assert f.expect_stats == ["dynamics", "environment", "sensors", "controller"]
    written = yaml.safe_load(open(f.params_file))
    dyn = written["dynamics"]["ros__parameters"]
    wait = json.loads(dyn["lockstep.wait_topics"])
    assert res["controller"]["mode"] == "wheel_track"
    assert wait["/stereo/program"] == [1, 2] and wait["/actuators/wheel_torque_cmd"] == [1, 2]
    # the graph's nodes read the message stamps, not their clock: none takes /clock
    assert not any(written[n]["ros__parameters"]["use_sim_time"] for n in ("dynamics", "environment", "sensors",
                                                                            "controller", "recorder"))
    assert written["recorder"]["ros__parameters"]["output_dir"] == f.bag
    prov = json.load(open(f.provenance_file))
    assert prov["scenario"] == "stereo" and prov["controller"] == "sat_controller/controller_node"


def test_write_run_files_replacement_controller(tmp_path):
    res = resolve_scenario(os.path.join(SCENARIOS, "default.yaml"), [("scenario", "default")])
    f = rf.write_run_files(res, str(tmp_path), "default", controller_cmd=["my_controller", "-x"],
                           controller_inputs=("/sensors/gyro",))
    assert f.commands["controller"][:2] == ["my_controller", "-x"]
    assert f.expect_stats == ["dynamics", "environment", "sensors"]
    wait = json.loads(f.sections["dynamics"]["lockstep.wait_topics"])
    assert wait["/sensors/gyro"] == [1, 2] and wait["/sensors/magnetometer"] == [1, 1]
    # before tick 0 the recorder must have matched every chain publisher it records, the
    # replacement controller's command among them; a latched topic needs no such wait
    matched = json.loads(f.sections["dynamics"]["lockstep.recorder_matched"])
    assert matched == {t: 1 for t in BY_HAND}, matched
    # the replacement controller's section tells it how many subscriptions to wait for
    expected = json.loads(f.sections["controller"]["startup.expected_subscribers"])
    assert expected["/actuators/dipole_cmd"] == 2 and expected["/sensors/gyro"] == 2
    # a replacement controller may read its clock: it alone runs on sim time
    assert f.sections["controller"]["use_sim_time"] is True
    assert not any(f.sections[n]["use_sim_time"] for n in ("dynamics", "environment", "sensors", "recorder"))


def test_write_run_files_composed_layout(tmp_path):
    """`layout composed`: the chain's own nodes in one process, tick_chain, which ticks and starts
    last; the planner and the recorder keep their processes; the same parameter file."""
    path = os.path.join(SCENARIOS, "stereo.yaml")
    res = resolve_scenario(path, [("scenario", "stereo")])
    planner = planner_section(path, [("scenario", "stereo")])
    f = rf.write_run_files(res, str(tmp_path), "stereo", extra_nodes=[("stereo_planner", planner)],
                           layout="composed")
    assert f.start_order == ["recorder", "stereo_planner", "tick_chain"] and f.ticking == "tick_chain"
    assert f.composed == {"tick_chain": ["dynamics", "environment", "sensors", "controller"]}
    assert os.path.basename(f.commands["tick_chain"][0]) == "tick_chain"
    assert f.commands["tick_chain"][1:] == ["dynamics", "environment", "sensors", "controller",
                                            "--ros-args", "--params-file", f.params_file]
    assert set(f.commands) == {"recorder", "stereo_planner", "tick_chain"}
    assert f.expect_stats == ["dynamics", "environment", "sensors", "controller"]
    assert json.load(open(f.provenance_file))["layout"] == "composed"
    # a replacement controller keeps its own process beside the chain
    res = resolve_scenario(os.path.join(SCENARIOS, "default.yaml"), [("scenario", "default")])
    (tmp_path / "b").mkdir()
    f = rf.write_run_files(res, str(tmp_path / "b"), "default", controller_cmd=["my_controller"],
                           layout="composed")
    assert f.start_order == ["recorder", "controller", "tick_chain"]
    assert f.commands["tick_chain"][1:4] == ["dynamics", "environment", "sensors"]
    assert f.commands["controller"][0] == "my_controller"


def test_unknown_layout_and_faults_inside_the_composed_process(tmp_path):
    import pytest
    from sat_sim.launcher import run_graph
    res = resolve_scenario(os.path.join(SCENARIOS, "default.yaml"), [("scenario", "default")])
    with pytest.raises(ValueError, match="unknown layout 'one'"):
        rf.write_run_files(res, str(tmp_path), "default", layout="one")
    (tmp_path / "f").mkdir()
    with pytest.raises(ValueError, match="fault on node 'controller': it shares the tick_chain process"):
        run_graph(res, str(tmp_path / "f"), "default", layout="composed", faults=[(5, "kill", "controller")])
