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
        """Names of the fields that hold a value, in declaration order.

        Returns
        -------
        list of str
            The field names whose value is not None.
        """
        return [f.name for f in fields(self) if getattr(self, f.name) is not None]

    def __getitem__(self, key):
        value = getattr(self, key, None) if isinstance(key, str) else None
        if value is None:
            raise KeyError(key)
        return value

    def __contains__(self, key):
        return isinstance(key, str) and getattr(self, key, None) is not None

    def get(self, key, default=None):
        """The value of a field, or `default` when it is absent (None) or not a field.

        Parameters
        ----------
        key : str
            Field name.
        default : object, optional
            Returned when the field holds no value.

        Returns
        -------
        object
            The field's value (the array itself) or `default`.
        """
        value = getattr(self, key, None) if isinstance(key, str) else None
        return default if value is None else value

    def as_dict(self):
        """The fields that hold a value as a dict.

        Returns
        -------
        dict
            {name: value}, the arrays themselves (not copies).
        """
        return {k: getattr(self, k) for k in self.keys()}

    def replace(self, **changes):
        """A copy with the given fields changed (dataclasses.replace).

        Parameters
        ----------
        **changes
            {field name: new value}.

        Returns
        -------
        NamedRecord
            A new record of the same class; unchanged fields share their arrays.
        """
        return replace(self, **changes)


@dataclass(eq=False)
class Environment(NamedRecord):
    """The environment at a tick, body axes unless named otherwise, each (N, 3).

    Parameters
    ----------
    field_eci : ndarray, shape (N, 3)
        True geomagnetic field in ECI [T].
    field_body : ndarray, shape (N, 3)
        The same field in body axes [T].
    gravity_gradient : ndarray, shape (N, 3)
        Gravity-gradient torque [N m], paper A eq. (2).
    body_magnetism : ndarray, shape (N, 3)
        Residual-dipole torque [N m], paper A eq. (4).
    aerodynamic : ndarray, shape (N, 3)
        Aerodynamic torque [N m], paper A eq. (5).
    solar_pressure : ndarray, shape (N, 3)
        Solar radiation pressure torque [N m], paper A eq. (6).
    held : ndarray, shape (N, 3)
        body_magnetism + aerodynamic + solar_pressure [N m], the sum the dynamics holds over
        the tick (the gravity gradient is evaluated at every RK4 stage instead).
    total : ndarray, shape (N, 3)
        held + gravity_gradient [N m].
    """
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

    Every field but `magnetometer` is optional (None when absent).

    Parameters
    ----------
    magnetometer : ndarray, shape (N, 3)
        Measured field, body axes [T].
    gyro : ndarray, shape (N, 3), optional
        Measured body rate, body axes [rad/s].
    attitude : ndarray, shape (N, 4), optional
        Determined body -> orbital quaternion (x, y, z, w).
    orbit_position : ndarray, shape (N, 3), optional
        Orbit knowledge: position in ECI [m].
    orbit_velocity : ndarray, shape (N, 3), optional
        Orbit knowledge: velocity in ECI [m/s].
    t_s : float, optional
        Tick time [s since the epoch] (None where a consumer does not need it).
    orbit_position_error : ndarray, shape (N, 3), optional
        Orbit knowledge's position error against the truth [m] (a truth-side diagnostic,
        never a controller input).
    orbit_velocity_error : ndarray, shape (N, 3), optional
        Orbit knowledge's velocity error against the truth [m/s] (diagnostic).
    wheel_speed : ndarray, shape (N, n_w), optional
        With wheels: the tachometers' speeds relative to the body [rad/s].
    wheel_momentum : ndarray, shape (N, n_w), optional
        With wheels: the spin momenta derived from them and the gyro [N m s].
    """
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

    Parameters
    ----------
    dipole : ndarray, shape (N, 3)
        Magnetorquer dipole, body axes [A m^2].
    wheel_torque : ndarray, shape (N, n_w), optional
        The wheels' motor torque command [N m] (None: no wheel, or a law that drives none:
        zero torque).
    mode : ndarray of int, shape (N,), optional
        The controller's mode index (None where it is not carried, e.g. the dynamics node's
        command from /actuators/*).
    """
    dipole: np.ndarray
    wheel_torque: np.ndarray = None
    mode: np.ndarray = None
