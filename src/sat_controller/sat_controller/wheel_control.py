"""Wheel controllers (issue 7) with a leading run axis (ROS-agnostic core): the mode
`momentum_bias` (pitch momentum-bias wheel + magnetorquers) and the plumbing every controller
needs when the spacecraft has wheels (inputs, wheel command).

Interface (sat_sim.driver, controller_node): `step_measurements(meas)` returns the dipole (N, 3)
[A m^2] and sets `wheel_torque` (N, n_w) [N m], the motor torque command of the tick; `meas`
carries, when wheels exist, "wheel_speed" (N, n_w) [rad/s, relative to the body] and
"wheel_momentum" (N, n_w) [N m s] (from the tachometers and the gyro,
sat_dynamics.wheels.WheelSet.momentum).
"""
import numpy as np

from sat_dynamics.wheels import WheelSet

WHEEL_INPUT = "/sensors/wheels"
WHEEL_MODES = ("momentum_bias", "wheel_track")


def controller_inputs_with_wheels(p, base_inputs):
    """Sensor topics of a controller: its law's (`base_inputs`) plus, when the spacecraft has
    wheels, the tachometers and the gyro (the wheel momentum needs the body rate)."""
    inputs = tuple(base_inputs)
    if WheelSet.from_parameters(p).n:
        inputs += tuple(t for t in ("/sensors/gyro", WHEEL_INPUT) if t not in inputs)
    return inputs


def make_wheel_controller(p, n_runs, time_offset_s=None):
    if p["mode"] == "momentum_bias":
        from .momentum_bias import MomentumBiasController
        return MomentumBiasController(p, n_runs)
    raise ValueError(f"controller mode {p['mode']!r} is not implemented in this branch")
