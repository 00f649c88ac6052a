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
from .attitude_controller import AttitudeController
from .bdot import BdotController
from .magnetic_laws import mode_inputs
from .momentum_bias import MomentumBiasController
from .wheel_control import WheelTrackController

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
    if p["mode"] == "momentum_bias":
        return MomentumBiasController(p, n_runs, time_offset_s=time_offset_s, run_parameters=run_parameters)
    if p["mode"] == "wheel_track":
        if run_parameters is not None:
            raise ValueError(f"mode {p['mode']}: per-run on-board parameters (per-run epochs) "
                             "are not supported by the wheel_track controller")
        return WheelTrackController.from_parameters(p, n_runs)
    if p["mode"] == "bdot":
        return BdotController.from_parameters(p, n_runs)
    return AttitudeController(p, n_runs, time_offset_s=time_offset_s, run_parameters=run_parameters)


def controller_inputs(p):
    """Sensor topics the controller of parameters `p` needs for every tick (before the wheel
    topics of sat_controller.wheel_control.controller_inputs_with_wheels).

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
