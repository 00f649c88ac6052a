"""The contract every controller law fulfils towards its two drivers, the controller node
(sat_controller.controller_node, over DDS) and the in-process batch driver (sat_sim.driver), so
that neither probes a law for what it can do.

`Controller` is the typing.Protocol (runtime-checkable); `ControllerBase` gives the explicit
no-ops of a law that drives no wheel and follows no attitude program. The factory
(sat_controller.factory.make_controller) builds only controllers of this protocol
(tests/unit/sat_controller/test_protocol.py holds every law it can build to it).
"""
from typing import Any, Mapping, Optional, Protocol, Sequence, Tuple, runtime_checkable

import numpy as np


@runtime_checkable
class Controller(Protocol):
    """A controller law for N runs (a leading run axis), stepped once per control tick.

    Attributes
    ----------
    n_runs : int
        Number of runs N the law steps together (1 in the controller node).
    mode : ndarray of int, shape (N,)
        Mode code of every run after the last step (sat_controller.magnetic_laws: DETUMBLE 0,
        ACQUIRE 1, HOLD 2, PAPER 3, BDOT 4; the wheel controllers add their own codes).
    mode_names : Mapping[int, str]
        Name of every mode code the law can be in, what /controller/mode carries.
    required_inputs : tuple of str
        Sensor topics the law needs at every tick (before the wheel topics that
        sat_controller.factory.controller_inputs_with_wheels adds when the spacecraft has
        wheels).
    wheel_torque : ndarray, shape (N, n_w), or None
        Motor torque command [N m] of the last step, one column per wheel; None when the law
        drives no wheel (the wheels, if any, then get zero torque).
    follows_program : bool
        True when the law tracks the stereo planner's attitude program: the node then
        subscribes to /stereo/program and /stereo/timeline and hands them to
        `set_program_msg` and `set_imaging`.

    Parameters
    ----------
    *args, **kwargs
        A protocol is not instantiated: each law has its own constructor (the factory,
        sat_controller.factory.make_controller, builds them).
    """

    n_runs: int
    mode: np.ndarray
    mode_names: Mapping[int, str]
    required_inputs: Tuple[str, ...]
    wheel_torque: Optional[np.ndarray]
    follows_program: bool

    def step_measurements(self, meas: Mapping[str, Any]) -> np.ndarray:
        """One control tick.

        Parameters
        ----------
        meas : Mapping[str, ndarray]
            The tick's sensor samples as the messages carry them: "t_s" (float) [s] the tick's
            time, "magnetometer" (N, 3) [T] body axes, and as `required_inputs` asks "gyro"
            (N, 3) [rad/s] body axes, "attitude" (N, 4) body -> orbital (x, y, z, w),
            "orbit_position" (N, 3) [m] and "orbit_velocity" (N, 3) [m/s] ECI; with wheels
            "wheel_speed" (N, n_w) [rad/s] relative to the body and "wheel_momentum"
            (N, n_w) [N m s].

        Returns
        -------
        ndarray, shape (N, 3)
            Commanded magnetic dipole [A m^2] in body axes, held over the tick. The law updates
            `mode` and `wheel_torque` for this tick.
        """

    def set_program_msg(self, msg: Any) -> None:
        """Follow the attitude program of a /stereo/program message; fewer than two points
        return to orbital hold. A law with `follows_program` False ignores it.

        Parameters
        ----------
        msg : trajectory_msgs/MultiDOFJointTrajectory
            stamp = plan t = 0; decoded by the one codec of the topic,
            sat_common.codecs.stereo_program_arrays.
        """

    def set_imaging(self, imaging: Sequence[Tuple[float, float]]) -> None:
        """The image windows in sim time (from /stereo/timeline). A law with `follows_program`
        False ignores them.

        Parameters
        ----------
        imaging : sequence of (float, float)
            [(t_start_s, t_end_s), ...] [s].
        """


class ControllerBase:
    """Explicit no-ops of the `Controller` protocol for a law that drives no wheel and follows
    no attitude program (B-dot, the magnetorquer-only three-axis controller); a law that does
    overrides them (the momentum-bias controller sets `wheel_torque`, wheel_track overrides all
    three)."""

    wheel_torque = None
    follows_program = False

    def set_program_msg(self, msg):
        """No attitude program to follow: the message is ignored.

        Parameters
        ----------
        msg : trajectory_msgs/MultiDOFJointTrajectory
            The /stereo/program message (unused).
        """

    def set_imaging(self, imaging):
        """No attitude program to follow: the image windows are ignored.

        Parameters
        ----------
        imaging : sequence of (float, float)
            The image windows [s] (unused).
        """
