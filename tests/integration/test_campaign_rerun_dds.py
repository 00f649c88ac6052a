"""Issue 5: any campaign run can be re-run alone from its seed and recorded to a bag over DDS;
the DDS re-run reproduces the in-process campaign's numbers (same physics, bit for bit)."""
import csv
import json
import os

import pytest

from sat_campaign.cli import main
from sat_sim import bag as B
from sat_sim.launcher import detumble_summary

THREE = ["--model", "threeaxis", "--set", "run.duration_s=60", "--window-start-s", "30", "--workers", "0",
         "--no-progress"]


def test_threeaxis_run_reruns_over_dds(dds_env, capsys):
    out = str(dds_env / "mc")
    assert main(["montecarlo", "--out", out, "-n", "2", "--no-budget"] + THREE) == 0
    with open(os.path.join(out, "runs.csv"), encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    row = rows[-1]
    bag_parent = str(dds_env / "rerun")
    assert main(["rerun", "--out", out, "--run-id", row["run_id"], "--bag-out", bag_parent]) == 0
    run_dirs = [os.path.join(bag_parent, d) for d in os.listdir(bag_parent)]
    assert len(run_dirs) == 1
    summary = json.load(open(os.path.join(run_dirs[0], "summary.json")))
    assert summary["lockstep_timeouts"] == 0 and summary["messages_lost"] == {}
    truth = B.truth_arrays(os.path.join(run_dirs[0], "bag"))
    assert len(truth["t_s"]) == 61
    d = detumble_summary(truth["t_s"], truth["omega"])
    assert d["final_rate_norm_deg_s"] == pytest.approx(float(row["final_rate_norm_deg_s"]), rel=1e-12)


def test_signed_worst_case_bounds_are_valid_parameters():
    from satsim_testing import scenario_params
    p = scenario_params("default", [("orbit_knowledge.radius_error_bound_m", -5000.0),
                                    ("plant.inertia_spread_bound", [-0.1, 0.0, 0.0])])
    assert p["orbit_knowledge.radius_error_bound_m"] == -5000.0
