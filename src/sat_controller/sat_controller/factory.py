"""The controller factory shared by the controller node and the in-process driver: the law of
the parameters' `mode`, built from the controller parameters (sat_controller.parameters), and
the sensor topics it needs. Every law it builds is a `Controller` (sat_controller.protocol).

- `bdot`: the reference's B-dot (sat_controller.bdot.BdotController);
- `auto`, `paper`: the three-axis magnetorquer controller
  (sat_controller.attitude_controller.AttitudeController);
- `momentum_bias`: pitch momentum-bias wheel + magnetorquers
  (sat_controller.momentum_bias.MomentumBiasController);
- `wheel_track`: reaction-wheel tracking of the stereo program
  (sat_controller.wheel_control.WheelTrackController).
"""
import importlib

from sat_dynamics.wheels import WheelSet

from .magnetic_laws import WHEEL_INPUT, mode_inputs

# mode -> (module of sat_controller, class): a law's module is imported when a law of its mode is
# built, so that a process loads only its own law's dependencies (a B-dot node skips the LQR
# design's scipy.linalg and the wheel laws' scipy.spatial, about 0.5 s of every start-up); any
# other mode ("auto", "paper") is the three-axis AttitudeController
LAWS = {"bdot": ("bdot", "BdotController"),
        "momentum_bias": ("momentum_bias", "MomentumBiasController"),
        "wheel_track": ("wheel_control", "WheelTrackController")}
THREE_AXIS = ("attitude_controller", "AttitudeController")


def law_class(mode):
    """The class of the law of a controller `mode` (imported on first use).

    Parameters
    ----------
    mode : str
        The controller's ``mode`` parameter.

    Returns
    -------
    type
        A Controller class (sat_controller.protocol.Controller).
    """
    module, name = LAWS.get(mode, THREE_AXIS)
    return getattr(importlib.import_module(f"{__package__}.{module}"), name)


def make_controller(p, n_runs, time_offset_s=None, run_parameters=None):
    """The controller of parameters `p` for `n_runs` runs.

    Parameters
    ----------
    p : dict
        Resolved controller parameters (sat_controller.parameters.CONTROLLER merged with the
        shared ones); `p["mode"]` selects the law (module docstring).
    n_runs : int
        Number of runs N stepped together.
    time_offset_s : ndarray, shape (N,), optional
        Per-run start on the design time axis [s] (AttitudeController; the requirement Monte
        Carlo's random orbit phase). Taken and unused by momentum_bias (measurements only, see
        MomentumBiasController), ignored by B-dot and wheel_track (time-invariant apart from
        the program's sim times).
    run_parameters : list of N dict, optional
        Per-run on-board parameters (per-run epochs, TLEs; AttitudeController). Taken and
        unused by momentum_bias (it carries no on-board prediction), ignored by B-dot, not
        supported by wheel_track (ValueError: its program is planned for the scenario's epoch).

    Returns
    -------
    Controller
        The law (sat_controller.protocol.Controller).
    """
    law = law_class(p["mode"])
    if p["mode"] == "wheel_track":
        if run_parameters is not None:
            raise ValueError(f"mode {p['mode']}: per-run on-board parameters (per-run epochs) "
                             "are not supported by the wheel_track controller")
    if p["mode"] in ("bdot", "wheel_track"):
        return law.from_parameters(p, n_runs)
    return law(p, n_runs, time_offset_s=time_offset_s, run_parameters=run_parameters)


def controller_inputs(p):
    """Sensor topics the controller of parameters `p` needs for every tick (before the wheel
    topics of `controller_inputs_with_wheels`).

    Parameters
    ----------
    p : dict
        Resolved controller parameters (``mode``).

    Returns
    -------
    tuple of str
        Topic names.
    """
    return mode_inputs(p["mode"])


def controller_inputs_with_wheels(p, base_inputs):
    """Sensor topics of a controller: its law's (`base_inputs`) plus, when the spacecraft has
    wheels, the tachometers and the gyro (the wheel momentum needs the body rate).

    Parameters
    ----------
    p : dict
        Resolved controller parameters (wheels.*).
    base_inputs : sequence of str
        The law's topics (`controller_inputs`).

    Returns
    -------
    tuple of str
        Topic names.
    """
    inputs = tuple(base_inputs)
    if WheelSet.from_parameters(p).n:
        inputs += tuple(t for t in ("/sensors/gyro", WHEEL_INPUT) if t not in inputs)
    return inputs
