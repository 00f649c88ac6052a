"""Free-running mode: ticks paced without waiting for commands; the last valid command is held,
no lockstep wait happens, and the run is recorded."""
from integration.conftest import run_dds
from sat_sim import bag as B
from sat_sim.launcher import summarize


def test_free_running_mode_completes_and_records(dds_env):
    _, result = run_dds(dds_env / "run", "reference_bdot",
                        [("run.duration_s", 200.0), ("lockstep.enabled", False),
                         ("free_run.real_time_factor", 20.0)])
    assert result["exit_codes"]["dynamics"] == 0
    s = summarize(result, "reference_bdot")
    assert s["lockstep_timeouts"] == 0 and s["messages_lost"] == {}
    truth = B.truth_arrays(result["bag"])
    assert len(truth["t_s"]) == 201
    # paced at 20x real time: 200 s of sim >= 10 s of wall (slow enough that DDS endpoint
    # matching under a loaded machine, which free running does not wait for, is long over)
    assert result["wall_s"] >= 10.0
    _, dip = B.vector_arrays(result["bag"], "/actuators/dipole_cmd")
    assert len(dip) >= 150 and abs(dip).max() > 0     # the controller ran and commanded
