"""Typed tick records: what crosses the seams between the models inside one process in a tick.

A tick k (t_k = k T) carries three bundles between the models, in the in-process driver
(sat_sim.driver) and inside every node of the DDS graph alike:

- `Environment`: the environment model's output at t_k (sat_dynamics.environment.
  EnvironmentModel.evaluate): the true field and the disturbance torques by source;
- `Measurements`: the sensors' samples of tick k (sat_sensors.models.SensorSuite.measure) with
  the tick time and, with wheels, the tachometer's wheel speeds and the momenta derived from them;
- `Command`: what the controller commands for [t_k, t_k+1): the magnetorquer dipole, the wheel
  motor torques and its mode; the plant limits it (sat_dynamics.plant.Plant.step).

Every array has a leading run axis N (one row per run; the nodes fly N = 1). The field names are
the keys of the dicts these bundles were before (and of the recorded arrays), so a consumer that
indexes them by name (`meas["magnetometer"]`, `meas.get("t_s", 0.0)`, `"wheel_momentum" in meas`,
as the controllers' `step_measurements` do) reads a record unchanged: `NamedRecord` gives that
mapping access, an absent optional field (None) is a missing key.

Plain dataclasses of numpy arrays, no rclpy and no project import: every package (the cores, both
drivers, the nodes) imports them from here without a cycle.
"""
from dataclasses import dataclass, fields, replace

import numpy as np


class NamedRecord:
    """Read access by field name for the consumers that index today's dicts: r[key], r.get(key),
    key in r, r.keys(), and `as_dict()`. A field holding None counts as absent."""

    __slots__ = ()

    def keys(self):
        """Names of the fields that hold a value, in declaration order."""
        return [f.name for f in fields(self) if getattr(self, f.name) is not None]

    def __getitem__(self, key):
        value = getattr(self, key, None) if isinstance(key, str) else None
        if value is None:
            raise KeyError(key)
        return value

    def __contains__(self, key):
        return isinstance(key, str) and getattr(self, key, None) is not None

    def get(self, key, default=None):
        value = getattr(self, key, None) if isinstance(key, str) else None
        return default if value is None else value

    def as_dict(self):
        """{name: value} of the fields that hold a value (the arrays themselves, not copies)."""
        return {k: getattr(self, k) for k in self.keys()}

    def replace(self, **changes):
        """A copy with the given fields changed (dataclasses.replace)."""
        return replace(self, **changes)


@dataclass(eq=False)
class Environment(NamedRecord):
    """The environment at a tick, body axes unless named otherwise, each (N, 3).

    field_eci [T]: true geomagnetic field in ECI; field_body [T]: the same in body axes;
    torques [N m] by source: gravity_gradient [A, eq. (2)], body_magnetism [A, eq. (4)],
    aerodynamic [A, eq. (5)], solar_pressure [A, eq. (6)]; held [N m] = body_magnetism +
    aerodynamic + solar_pressure, the sum the dynamics holds over the tick (the gravity gradient
    is evaluated at every RK4 stage instead); total [N m] = held + gravity_gradient."""
    field_eci: np.ndarray
    field_body: np.ndarray
    gravity_gradient: np.ndarray
    body_magnetism: np.ndarray
    aerodynamic: np.ndarray
    solar_pressure: np.ndarray
    held: np.ndarray
    total: np.ndarray


@dataclass(eq=False)
class Measurements(NamedRecord):
    """The sensors' samples of one tick, as the sensor messages carry them.

    magnetometer (N, 3) [T] body axes; gyro (N, 3) [rad/s] body rate; attitude (N, 4) the
    determined body -> orbital quaternion (x, y, z, w); orbit_position (N, 3) [m] and
    orbit_velocity (N, 3) [m/s] the orbit knowledge in ECI; t_s [s since the epoch] the tick
    time (None where a consumer does not need it). Optional (None when absent):
    orbit_position_error (N, 3) [m], orbit_velocity_error (N, 3) [m/s] the orbit knowledge's
    error against the truth (a truth-side diagnostic, never a controller input); with wheels
    wheel_speed (N, n_w) [rad/s] the tachometers' speeds relative to the body and
    wheel_momentum (N, n_w) [N m s] the spin momenta derived from them and the gyro."""
    magnetometer: np.ndarray
    gyro: np.ndarray = None
    attitude: np.ndarray = None
    orbit_position: np.ndarray = None
    orbit_velocity: np.ndarray = None
    t_s: float = None
    orbit_position_error: np.ndarray = None
    orbit_velocity_error: np.ndarray = None
    wheel_speed: np.ndarray = None
    wheel_momentum: np.ndarray = None


@dataclass(eq=False)
class Command(NamedRecord):
    """The controller's command for [t_k, t_k+1), before the plant's limits.

    dipole (N, 3) [A m^2] the magnetorquer dipole in body axes; wheel_torque (N, n_w) [N m] the
    wheels' motor torque command (None: no wheel, or a law that drives none: zero torque);
    mode (N,) the controller's mode index (None where it is not carried, e.g. the dynamics
    node's command from /actuators/*)."""
    dipole: np.ndarray
    wheel_torque: np.ndarray = None
    mode: np.ndarray = None
