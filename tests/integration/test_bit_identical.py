"""Acceptance 2: the DDS graph and the in-process driver give bit-identical truth (noise on)."""
import numpy as np

from satsim_testing import scenario_params
from integration.conftest import run_dds
from sat_sim import bag as B
from sat_sim.driver import InProcessDriver
from sat_sim.launcher import summarize

OVERRIDES = [("run.orbits", 1.0), ("seed", 7)]


def test_dds_and_in_process_truth_are_bit_identical(dds_env):
    resolved, result = run_dds(dds_env / "run", "default", OVERRIDES)
    assert resolved["sensors"]["magnetometer.noise_std_T"] > 0       # noise is on
    truth = B.truth_arrays(result["bag"])
    ref = InProcessDriver(scenario_params("default", OVERRIDES), [7]).run()
    assert len(truth["t_s"]) == ref["q"].shape[1] > 5800
    assert np.array_equal(truth["t_s"], ref["t_s"])
    for key in ("q", "omega", "r_eci", "v_body"):
        assert np.array_equal(truth[key], ref[key][0]), key
    _, mag = B.vector_arrays(result["bag"], "/sensors/magnetometer")
    assert np.array_equal(mag, ref["magnetometer"][0])
    _, dip = B.vector_arrays(result["bag"], "/actuators/dipole_cmd")
    assert np.array_equal(dip, ref["dipole"][0])
    s = summarize(result, "default")
    assert s["lockstep_timeouts"] == 0 and s["messages_lost"] == {}
    # and the seed matters: another seed gives another run
    other = InProcessDriver(scenario_params("default", [("run.orbits", 0.05), ("seed", 8)]), [8]).run()
    assert not np.array_equal(other["magnetometer"][0][:50], ref["magnetometer"][0][:50])
