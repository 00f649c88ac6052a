"""Acceptance 1 (DDS half), 5 and provenance: the node graph reproduces the Basilisk reference
over 3 orbits, and the recorder loses nothing."""
import json
import os

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from integration.conftest import run_dds
from sat_sim import bag as B
from sat_sim.launcher import detumble_summary, summarize
from satsim_testing import reserve_test_domain


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    os.environ["ROS_DOMAIN_ID"] = str(reserve_test_domain())
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    resolved, result = run_dds(d / "run", "reference_bdot")
    return resolved, result


def test_dds_graph_reproduces_reference(reference_run, reference):
    _, result = reference_run
    truth = B.truth_arrays(result["bag"])
    assert len(truth["t_s"]) == 17651
    idx = np.rint(reference["t_s"]).astype(int)
    assert np.array_equal(truth["t_s"][idx], reference["t_s"])
    w = np.degrees(truth["omega"][idx])
    assert np.abs(w - np.c_[reference["wx_dps"], reference["wy_dps"], reference["wz_dps"]]).max() < 0.01
    q_ref = Rotation.from_quat(np.c_[reference["q1"], reference["q2"], reference["q3"], reference["q0"]])
    assert np.degrees((q_ref.inv() * Rotation.from_quat(truth["q"][idx])).magnitude()).max() < 2.0
    tB, Bb = B.vector_arrays(result["bag"], "/environment/magnetic_field")
    assert np.array_equal(tB, truth["t_s"])
    assert np.abs(Bb[idx] - np.c_[reference["Bx_B_T"], reference["By_B_T"], reference["Bz_B_T"]]).max() < 0.2e-6
    s = detumble_summary(truth["t_s"], truth["omega"])
    assert s["detumble_time_s"] == pytest.approx(4944.0, rel=0.01)


def test_recorder_loses_nothing_and_bag_is_valid(reference_run):
    resolved, result = reference_run
    summary = summarize(result, "reference_bdot")
    assert summary["messages_lost"] == {}
    assert summary["lockstep_timeouts"] == 0
    counts = B.topic_counts(result["bag"])
    stats = {s["node"]: s for s in B.strings(result["bag"], "/satsim/node_stats")}
    assert set(stats) >= {"dynamics", "environment", "sensors", "controller"}
    for node in ("dynamics", "environment", "sensors", "controller"):
        for topic, n in stats[node]["published"].items():
            assert counts[topic] == n, topic
    assert counts["/truth/odom"] == 17651 and counts["/actuators/dipole_cmd"] == 17651
    # gravity gradient only: the three models that are off publish nothing
    for topic in ("/environment/torque/gravity_gradient", "/environment/torque/held", "/environment/torque/total"):
        assert counts[topic] == 17651, topic
    for topic in ("/environment/torque/body_magnetism", "/environment/torque/aerodynamic",
                  "/environment/torque/solar_pressure"):
        assert counts.get(topic, 0) == 0, topic
    meta = yaml.safe_load(open(os.path.join(result["bag"], "metadata.yaml")))
    info = meta["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["message_count"] == sum(counts.values())
    prov = json.loads(info["custom_data"]["satsim.provenance"])
    assert prov["scenario"] == "reference_bdot" and prov["seed"] == 0
    assert "A-4" in prov["interpretations"] and prov["versions"]["rosbags"]
    assert prov["parameters"]["dynamics"]["time.integration_step_s"] == 0.1
    in_bag = B.strings(result["bag"], "/satsim/provenance")[0]
    assert in_bag == prov
    params = {m["node"]: m["parameters"] for m in B.strings(result["bag"], "/satsim/node_parameters")}
    assert params["controller"]["bdot.gain_Am2_s_per_T"] == 1e7
