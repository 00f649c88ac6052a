"""Acceptance 7 (run-time half) and the controller swap: NaN, stale and wrong-frame dipole
commands from a replacement controller are rejected, counted and reported; the run goes on with
the last valid command and no lockstep timeout."""
import os
import sys

from integration.conftest import run_dds
from sat_sim import bag as B
from sat_sim.launcher import summarize

HERE = os.path.dirname(os.path.abspath(__file__))


def test_bad_dipole_commands_are_rejected_and_counted(dds_env):
    cmd = [sys.executable, os.path.join(HERE, "faulty_controller.py")]
    _, result = run_dds(dds_env / "run", "reference_bdot", [("run.duration_s", 60.0)], controller_cmd=cmd)
    assert result["exit_codes"]["dynamics"] == 0
    s = summarize(result, "reference_bdot")
    faults = s["faults"]["dynamics"]
    assert faults["/actuators/dipole_cmd:rejected_nonfinite"] == 1
    assert faults["/actuators/dipole_cmd:rejected_stale"] == 1
    assert faults["/actuators/dipole_cmd:rejected_frame"] == 1
    assert s["lockstep_timeouts"] == 0
    truth = B.truth_arrays(result["bag"])
    assert len(truth["t_s"]) == 61 and truth["t_s"][-1] == 60.0
    diags = [m.status[0].message for _, m in B.read_messages(result["bag"], ["/diagnostics"])["/diagnostics"]]
    assert any("non-finite" in d for d in diags) and any("stale" in d for d in diags)
