"""The Controller protocol (sat_controller.protocol): every law the factory can build implements
it, with the protocol's method signatures, and answers one tick in the protocol's shapes."""
import inspect
import json
import subprocess
import sys

import numpy as np
import pytest

from satsim_testing import scenario_params
from sat_controller.factory import make_controller
from sat_controller.parameters import CONTROLLER
from sat_controller.protocol import Controller, ControllerBase
from sat_dynamics.wheels import WheelSet

# one scenario per controller mode of the schema (what the factory can build)
SCENARIO_OF_MODE = {
    "bdot": ("reference_bdot", []),
    "paper": ("default", [("mode", "paper"), ("run.duration_s", 600.0)]),
    "auto": ("default", [("mode", "auto"), ("run.duration_s", 600.0)]),
    "momentum_bias": ("momentum_bias", []),
    "wheel_track": ("stereo", []),
}
METHODS = ("step_measurements", "set_program_msg", "set_imaging")
N_RUNS = 2


def test_every_mode_of_the_schema_is_covered():
    assert set(SCENARIO_OF_MODE) == set(CONTROLLER["mode"].choices)


def built(mode):
    name, overrides = SCENARIO_OF_MODE[mode]
    p = scenario_params(name, overrides)
    assert p["mode"] == mode
    return p, make_controller(p, N_RUNS)


def parameter_names(function):
    return [q.name for q in inspect.signature(function).parameters.values()]


@pytest.mark.parametrize("mode", sorted(SCENARIO_OF_MODE))
def test_factory_builds_a_controller_with_the_protocol_signatures(mode):
    _, law = built(mode)
    assert isinstance(law, Controller)
    for name in METHODS:
        assert parameter_names(getattr(type(law), name)) == parameter_names(getattr(Controller, name)), name
    assert law.n_runs == N_RUNS
    assert isinstance(law.follows_program, bool)
    assert isinstance(law.required_inputs, tuple) and "/sensors/magnetometer" in law.required_inputs
    assert law.follows_program == (mode == "wheel_track")


@pytest.mark.parametrize("mode", sorted(SCENARIO_OF_MODE))
def test_one_tick_in_the_protocol_shapes(mode):
    p, law = built(mode)
    n_w = WheelSet.from_parameters(p).n
    r = np.tile([7.043e6, 0.0, 0.0], (N_RUNS, 1))
    meas = {"t_s": 0.0, "magnetometer": np.tile([2e-5, -1e-5, 3e-5], (N_RUNS, 1)),
            "gyro": np.tile([1e-3, 1.1e-3, -2e-4], (N_RUNS, 1)),
            "attitude": np.tile([0.0, 0.0, 0.0, 1.0], (N_RUNS, 1)), "orbit_position": r,
            "orbit_velocity": np.tile([0.0, 7.5e3, 0.0], (N_RUNS, 1))}
    if n_w:
        meas["wheel_speed"] = np.full((N_RUNS, n_w), 10.0)
        meas["wheel_momentum"] = WheelSet.from_parameters(p).momentum(meas["wheel_speed"], meas["gyro"])
    m = law.step_measurements(meas)
    assert m.shape == (N_RUNS, 3) and np.all(np.isfinite(m))
    assert law.mode.shape == (N_RUNS,)
    assert all(int(c) in law.mode_names for c in law.mode)
    if mode in ("momentum_bias", "wheel_track"):
        assert law.wheel_torque.shape == (N_RUNS, n_w)
    else:
        assert law.wheel_torque is None


def test_laws_without_a_program_ignore_it():
    law = ControllerBase()
    assert law.set_program_msg(object()) is None and law.set_imaging([(1.0, 2.0)]) is None
    assert law.wheel_torque is None and law.follows_program is False


def test_the_protocol_rejects_an_incomplete_law():
    class StepOnly:
        n_runs, mode, mode_names, required_inputs = 1, np.zeros(1, dtype=int), {0: "x"}, ()

        def step_measurements(self, meas):
            return np.zeros((1, 3))

    assert not isinstance(StepOnly(), Controller)
    assert not isinstance(object(), Controller)


def test_the_factory_imports_only_the_law_it_builds():
    # a B-dot process (the reference case) loads neither the three-axis law with its LQR design
    # (scipy.linalg) nor the wheel laws (scipy.spatial): start-up time of every node process.
    # The parameters are resolved here: the child process only builds the law.
    code = ("import json, sys\n"
            "from sat_controller.factory import make_controller\n"
            "law = make_controller(json.load(sys.stdin), 1)\n"
            "print(type(law).__name__, *sorted(m for m in sys.modules if m.startswith('sat_controller.')))\n")
    params = json.dumps(scenario_params("reference_bdot"))
    out = subprocess.run([sys.executable, "-c", code], input=params, capture_output=True, text=True,
                         check=True).stdout.split()
    assert out[0] == "BdotController"
    for module in ("attitude_controller", "lqr_design", "wheel_control", "momentum_bias"):
        assert f"sat_controller.{module}" not in out[1:], module
    assert "sat_controller.bdot" in out[1:]
