"""Issue 7: with wheels, the DDS graph and the in-process driver stay bit-identical: truth
attitude and rate, wheel speeds (/truth/wheels, /sensors/wheels with tachometer noise on),
wheel commands and the torques the plant applied."""
import numpy as np
import pytest

from satsim_testing import scenario_params
from integration.conftest import run_dds
from sat_sim import bag as B
from sat_sim.driver import InProcessDriver
from sat_sim.launcher import summarize

OVERRIDES = [("run.orbits", 0.1), ("seed", 5), ("wheels.configuration", "pyramid4"),
             ("wheels.initial_momentum_Nms", [0.1, -0.2, 0.3, 0.05]),
             ("wheels.friction_viscous_Nm_s", 1e-6), ("sensors:wheel_speed_noise_std_rad_s", 0.01)]


def test_dds_and_in_process_are_bit_identical_with_wheels(dds_env):
    resolved, result = run_dds(dds_env / "run", "default", OVERRIDES)
    truth = B.truth_arrays(result["bag"])
    p = scenario_params("default", OVERRIDES)
    ref = InProcessDriver(p, [5]).run()
    assert len(truth["t_s"]) == ref["q"].shape[1] > 500
    for key in ("q", "omega"):
        assert np.array_equal(truth[key], ref[key][0]), key
    t, speed, applied = B.joint_arrays(result["bag"], "/truth/wheels")
    assert speed.shape == (len(truth["t_s"]), 4)
    assert np.array_equal(speed, ref["wheel_speed_truth"][0])
    assert np.array_equal(applied, ref["wheel_torque_applied_prev"][0])
    _, meas, _ = B.joint_arrays(result["bag"], "/sensors/wheels")
    assert np.array_equal(meas, ref["wheel_speed"][0])
    assert not np.array_equal(meas, speed)            # the tachometer noise is on
    _, _, cmd = B.joint_arrays(result["bag"], "/actuators/wheel_torque_cmd")
    assert np.array_equal(cmd, ref["wheel_torque_cmd"][0][:len(cmd)])
    s = summarize(result, "default")
    assert s["lockstep_timeouts"] == 0 and s["messages_lost"] == {}


def test_momentum_bias_scenario_over_dds_is_bit_identical_and_analysable(dds_env):
    """The momentum_bias scenario (the controller drives the wheel: spin-up at the torque limit
    from tick 1) over DDS = in-process; the bag analysis reads the run."""
    from sat_sim.analysis import analyse_bag, format_summary
    over = [("run.orbits", 0.05), ("seed", 3)]
    resolved, result = run_dds(dds_env / "run", "momentum_bias", over)
    assert resolved["controller"]["mode"] == "momentum_bias"
    truth = B.truth_arrays(result["bag"])
    ref = InProcessDriver(scenario_params("momentum_bias", over), [3]).run()
    assert len(truth["t_s"]) == ref["q"].shape[1] > 250
    for key in ("q", "omega"):
        assert np.array_equal(truth[key], ref[key][0]), key
    _, speed, applied = B.joint_arrays(result["bag"], "/truth/wheels")
    assert np.array_equal(speed, ref["wheel_speed_truth"][0])
    assert np.array_equal(applied, ref["wheel_torque_applied_prev"][0])
    # the wheel was driven: spin-up at the motor limit, speed rising towards h0 / I_s
    lim = resolved["dynamics"]["wheels.max_torque_Nm"]
    assert np.max(np.abs(applied)) == lim
    assert speed[-1, 0] > 100.0
    _, dip = B.vector_arrays(result["bag"], "/actuators/dipole_cmd")
    assert np.array_equal(dip, ref["dipole"][0])
    modes = [m.data for _, m in B.read_messages(result["bag"], ["/controller/mode"])["/controller/mode"]]
    assert modes[0] == "detumble"
    s = summarize(result, "momentum_bias")
    assert s["lockstep_timeouts"] == 0 and s["messages_lost"] == {}
    w = s["wheels"]
    assert w["configuration"] == "pitch_bias" and w["max_torque_Nm"] == [lim]
    assert w["final_momentum_Nms"][0] == pytest.approx(ref["wheel_momentum"][0][-1, 0], rel=1e-12)
    a = analyse_bag(result["bag"])
    assert a["final_mode"] == modes[-1] and a["mode_changes"][0][1] == "detumble"
    assert "detumbling" in format_summary(a)
