"""The plant of one or many runs as arrays with a leading run axis, built from parameters.

`Plant` holds what the propagator and the environment need per run: true inertia (with the
Table 2 spread drawn where it physically acts, A-21), circular orbit, geomagnetic field model and
the integration step, and in `trajectory.mode: table` the per-run trajectory tables
(sat_dynamics.trajectory) the propagator and the environment interpolate instead. The same
construction serves the dynamics node, the environment node, the in-process driver and the batch
driver.

`Plant.step` is the one tick of the truth both drivers integrate (the dynamics node and the
in-process driver): the actuator limits (`Plant.actuate`: the magnetorquers' per-axis dipole
limit, the wheels' torque and momentum limits) and the RK4 propagation of [t_k, t_k+1)
(sat_dynamics.rigid_body.propagate), then the finiteness check of the new state.
"""
from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from sat_common.random_streams import bounded_draw, stream_rng
from sat_common.simtime import seconds_to_ns

from .analytic_models import (field_model, mean_motion_rad_s, orbit_elements,  # noqa: F401
                              semi_major_axis_m)
from .attitude import attitude_from_orbital, quat_rotate_inverse
from .environment import orbit_state
from .rigid_body import propagate
from .trajectory import PERIODS, build_trajectory, orbital_period_s, provider_name
from .wheels import WheelSet


class Actuation(NamedTuple):
    """What the actuators apply over a tick for a command (`Plant.actuate`).

    Parameters
    ----------
    dipole : ndarray, shape (N, 3)
        The magnetorquer dipole after the per-axis limit [A m^2].
    dipole_saturated : ndarray of bool, shape (N, 3)
        The axes the limit clipped (a limit event each).
    wheel_torque : ndarray, shape (N, n_w)
        The motor torques after the torque and momentum limits [N m] (n_w = 0 without
        wheels).
    """
    dipole: np.ndarray
    dipole_saturated: np.ndarray
    wheel_torque: np.ndarray


class StepResult(NamedTuple):
    """One integrated tick (`Plant.step`).

    Parameters
    ----------
    actuation : Actuation
        The actuation applied over the tick.
    nonfinite : ndarray of int, shape (M,)
        The runs whose new state is not finite (empty when all are: the caller stops the
        others).
    """
    actuation: Actuation
    nonfinite: np.ndarray


@dataclass
class Plant:
    """The simulated spacecraft of N runs: what the integrator (sat_dynamics.rigid_body
    .propagate) and the environment read, with the actuator limits (`actuate`) and one tick's
    integration (`step`). Built by `build_plant`.

    Parameters
    ----------
    inertia : ndarray, shape (N, 3, 3)
        True inertia [kg m^2] (Table 2 spread applied, `true_inertia`).
    inertia_inv : ndarray, shape (N, 3, 3)
        Its inverse [1/(kg m^2)].
    orbit : ndarray, shape (N, 5)
        Circular orbit: a [m], n [rad/s], i, RAAN, u0 [rad].
    field : ndarray, shape (N, 5)
        Analytic field model rows (sat_dynamics.analytic_models.FieldModel.row).
    r_ref_m : float
        Reference radius of the dipole field [m].
    field_mode : int
        kernels.FIELD_DIPOLE or kernels.FIELD_FROZEN_ECI.
    mu : float
        Earth's gravitational parameter [m^3/s^2].
    gravity_gradient : bool
        Gravity-gradient torque on [A, eq. (2)].
    dt_ns : int
        Integration step [ns].
    tick_ns : int
        Control period [ns], a multiple of dt_ns.
    wheels : sat_dynamics.wheels.WheelSet, optional
        The wheels (n_w = 0 for configuration none).
    trajectory : sat_dynamics.trajectory.Trajectory, optional
        The truth tables in trajectory.mode table, else None.
    max_dipole_Am2 : ndarray, shape (3,), optional
        Magnetorquer limit per body axis [A m^2].
    period_s : float, optional
        Period of a real orbit source [s] (trajectory.orbital_period_s), else None.
    """

    inertia: np.ndarray       # (N, 3, 3) true inertia [kg m^2]
    inertia_inv: np.ndarray   # (N, 3, 3)
    orbit: np.ndarray         # (N, 5): a [m], n [rad/s], i, RAAN, u0 [rad]
    field: np.ndarray         # (N, 5): dipole (Earth-fixed) or frozen B_eci [T], earth rate, angle0
    r_ref_m: float
    field_mode: int
    mu: float
    gravity_gradient: bool
    dt_ns: int
    tick_ns: int
    wheels: object = None     # sat_dynamics.wheels.WheelSet (n_w = 0 for configuration none)
    trajectory: object = None  # sat_dynamics.trajectory.Trajectory in trajectory.mode table, else None
    max_dipole_Am2: np.ndarray = None   # (3,) magnetorquer limit per body axis [A m^2]
    period_s: float = None     # period of a real orbit source (trajectory.orbital_period_s), else None

    @property
    def n_runs(self):
        return self.inertia.shape[0]

    @property
    def steps_per_tick(self):
        return self.tick_ns // self.dt_ns

    @property
    def orbital_period_s(self):
        """The period run.orbits counts [s]: the real orbit's (TLE mean motion, osculating
        state) or the circular orbit's 2 pi / n."""
        if self.period_s is not None:
            return self.period_s
        return 2.0 * math.pi / self.orbit[0, 1]

    def actuate(self, command, h_wheels):
        """The actuators' output over a tick for `command` (a sat_common.records.Command:
        dipole (N, 3) [A m^2], wheel_torque (N, n_w) [N m] or None for zero) with the wheels at
        spin momenta h_wheels (N, n_w) [N m s]: the dipole clipped per axis to max_dipole_Am2
        (`saturate_commanded_dipole`), the wheel torques limited by `WheelSet.applied_torque`
        over the control period. Changes no state.

        Parameters
        ----------
        command : sat_common.records.Command
            dipole (N, 3) [A m^2], wheel_torque (N, n_w) [N m] or None for zero.
        h_wheels : ndarray, shape (N, n_w)
            Wheel spin momenta [N m s].

        Returns
        -------
        Actuation
            What the actuators apply over the tick.
        """
        dipole, saturated = saturate_commanded_dipole(command.dipole, self.max_dipole_Am2)
        h_wheels = np.asarray(h_wheels)
        if self.wheels.n:
            cmd = (np.zeros_like(h_wheels) if command.wheel_torque is None
                   else np.asarray(command.wheel_torque, dtype=float).reshape(h_wheels.shape))
            wheel_torque = self.wheels.applied_torque(cmd, h_wheels, self.tick_ns / 1e9)
        else:
            wheel_torque = np.zeros_like(h_wheels)
        return Actuation(dipole, saturated, wheel_torque)

    def step(self, k, q, w, h_wheels, command, torque_held_Nm):
        """Integrate tick k, [t_k, t_k+1), of every run in place: q (N, 4) body -> ECI, w (N, 3)
        [rad/s], h_wheels (N, n_w) [N m s] (n_w = 0: the rigid body) under `command` (a
        sat_common.records.Command) as the actuators apply it (`actuate`) and the held
        environment torques torque_held_Nm (N, 3) [N m] (zero-order hold over the tick; the
        gravity gradient is evaluated at every RK4 stage, sat_dynamics.rigid_body.propagate).
        Returns a `StepResult`: the applied actuation (its saturated axes are the tick's limit
        events, the caller counts them) and the runs whose state became non-finite.

        Parameters
        ----------
        k : int
            Tick index (t_k = k tick).
        q : ndarray, shape (N, 4)
            Attitude body -> ECI (x, y, z, w), updated in place.
        w : ndarray, shape (N, 3)
            Body rate [rad/s], updated in place.
        h_wheels : ndarray, shape (N, n_w)
            Wheel spin momenta [N m s], updated in place.
        command : sat_common.records.Command
            The controller's command for the tick.
        torque_held_Nm : ndarray, shape (N, 3)
            Environment torques held over the tick [N m], body axes.

        Returns
        -------
        StepResult
            The actuation applied and the non-finite runs.
        """
        act = self.actuate(command, h_wheels)
        S = self.steps_per_tick
        propagate(q, w, k * S, S, self, act.dipole, torque_held_Nm,
                  wheel_torque_Nm=act.wheel_torque, h_wheels=h_wheels)
        return StepResult(act, nonfinite_runs(q, w, h_wheels))


MAX_DIPOLE_DEFAULT_AM2 = (10.0, 10.0, 10.0)   # [A, sec. 10.2], as controller.dipole_limit_Am2
# A command within this relative margin above the limit is applied as commanded: a controller's
# own 'scale' saturation (m * limit / peak) rounds up to 1 ulp past the limit, and clipping that
# would change runs that respect the limit (they must stay bit-identical).
DIPOLE_LIMIT_ROUNDING = 1e-12


def saturate_commanded_dipole(command_Am2, max_dipole_Am2):
    """The dipole the magnetorquers produce for a command: each body axis clipped to its limit
    (per-axis saturation is the hardware's behaviour: each rod's current saturates alone).

    command_Am2: (N, 3) commanded dipoles [A m^2]; max_dipole_Am2: (3,) per-axis limits.
    Returns (applied (N, 3), saturated (N, 3) bool). An axis within the limit (up to
    DIPOLE_LIMIT_ROUNDING) is returned exactly as commanded, so a controller that saturates to
    the same limit gives bit-identical runs. Non-finite commands are the caller's to reject.

    Parameters
    ----------
    command_Am2 : array_like, shape (N, 3)
        Commanded dipoles [A m^2].
    max_dipole_Am2 : array_like, shape (3,)
        Per-axis limits [A m^2].

    Returns
    -------
    applied : ndarray, shape (N, 3)
        The dipole produced [A m^2].
    saturated : ndarray of bool, shape (N, 3)
        The axes clipped.
    """
    m = np.asarray(command_Am2, dtype=float)
    lim = np.asarray(max_dipole_Am2, dtype=float)
    saturated = np.abs(m) > lim * (1.0 + DIPOLE_LIMIT_ROUNDING)
    if not saturated.any():
        return m, saturated
    return np.where(saturated, np.copysign(np.broadcast_to(lim, m.shape), m), m), saturated


def nonfinite_runs(q, w, h_wheels=None):
    """Indices of the runs whose state (quaternion, rate, wheel momenta) is not finite: the
    integration diverged (step too long for the rates) and the run must stop.

    Parameters
    ----------
    q : ndarray, shape (N, 4)
        Attitude quaternions.
    w : ndarray, shape (N, 3)
        Body rates [rad/s].
    h_wheels : ndarray, shape (N, n_w), optional
        Wheel spin momenta [N m s].

    Returns
    -------
    ndarray of int, shape (M,)
        Run indices.
    """
    bad = ~(np.isfinite(q).all(axis=1) & np.isfinite(w).all(axis=1))
    if h_wheels is not None and h_wheels.shape[1]:
        bad |= ~np.isfinite(h_wheels).all(axis=1)
    return np.flatnonzero(bad)


def true_inertia(p, seed):
    """Nominal inertia with the Table 2 #6 spread: J = D J0 D, D = diag(sqrt(1 + delta)), so the
    principal moments scale by (1 + delta_i) and the tensor stays positive definite.

    Parameters
    ----------
    p : dict
        Resolved dynamics parameters (plant.inertia_kg_m2, plant.inertia_spread_*).
    seed : int
        The run's seed (stream "dynamics.plant").

    Returns
    -------
    J : ndarray, shape (3, 3)
        True inertia [kg m^2].
    delta : ndarray, shape (3,)
        The drawn relative spreads.
    """
    J0 = np.array(p["plant.inertia_kg_m2"], dtype=float).reshape(3, 3)
    delta = bounded_draw(stream_rng(seed, "dynamics.plant"), p["plant.inertia_spread_bound"], 3,
                         p["plant.inertia_spread_distribution"])
    d = np.sqrt(1.0 + delta)
    return d[:, None] * J0 * d[None, :], delta


def duration_s(p, plant=None):
    """Run length [s]: run.duration_s, or run.orbits periods of the scenario's orbit (of
    `plant`, or from p when no plant is given: the same number; the real orbit's period for a
    TLE or state-vector source, trajectory.orbital_period_s).

    Parameters
    ----------
    p : dict
        Resolved parameters (run.duration_s, run.orbits, the orbit).
    plant : Plant, optional
        The runs' plant (its orbital_period_s).

    Returns
    -------
    float
        Duration [s].
    """
    if p["run.duration_s"] > 0:
        return p["run.duration_s"]
    period = plant.orbital_period_s if plant is not None else orbital_period_s(p)
    return p["run.orbits"] * period


def n_ticks(p, plant):
    """Number of control ticks of the run (the run ends at tick n_ticks).

    Parameters
    ----------
    p : dict
        Resolved parameters (as `duration_s`).
    plant : Plant
        The runs' plant (tick_ns).

    Returns
    -------
    int
        floor(duration / tick).
    """
    return int(math.floor(duration_s(p, plant) * 1e9 / plant.tick_ns + 1e-9))


def build_plant(p, seeds, gravity_gradient=True, epochs_utc=None):
    """Plant arrays for runs with the given seeds (one entry per run) and shared parameters p.

    With `trajectory.mode: table` the truth orbit and field are tabulated per run along the
    run (`sat_dynamics.trajectory`); `epochs_utc` (one ISO 8601 UTC string per run, default
    `epoch_utc` for every run) is each run's t = 0 for the table's providers.

    Parameters
    ----------
    p : dict
        Resolved dynamics parameters.
    seeds : sequence of int
        One seed per run (N).
    gravity_gradient : bool, optional
        Gravity-gradient torque on.
    epochs_utc : sequence of str, optional
        Each run's epoch (ISO 8601 UTC).

    Returns
    -------
    Plant
        The plant of the N runs.
    """
    seeds = list(seeds)
    n = len(seeds)
    J = np.empty((n, 3, 3))
    for i, s in enumerate(seeds):
        J[i], _ = true_inertia(p, s)
    orbit = np.tile(orbit_elements(p), (n, 1))
    fm = field_model(p)
    field = np.tile(fm.row(), (n, 1))
    plant = Plant(inertia=J, inertia_inv=np.linalg.inv(J), orbit=orbit, field=field,
                  r_ref_m=fm.r_ref_m, field_mode=fm.mode, mu=p["earth.mu_m3_s2"],
                  gravity_gradient=bool(gravity_gradient),
                  dt_ns=seconds_to_ns(p["time.integration_step_s"]),
                  tick_ns=seconds_to_ns(p["time.control_period_s"]),
                  wheels=WheelSet.from_parameters(p),
                  max_dipole_Am2=np.array(p.get("plant.magnetorquer_max_dipole_Am2",
                                                MAX_DIPOLE_DEFAULT_AM2), dtype=float))
    if "orbit.source" in p and provider_name(p, "orbit") in PERIODS:
        plant.period_s = orbital_period_s(p)
    if p.get("trajectory.mode", "analytic") == "table":
        epochs = [p["epoch_utc"]] * n if epochs_utc is None else list(epochs_utc)
        if len(epochs) != n:
            raise ValueError(f"build_plant: {len(epochs)} epochs for {n} runs")
        # past the last tick's RK4 step, and at least one orbit (the environment's calibration)
        end_s = max(n_ticks(p, plant) * plant.tick_ns / 1e9 + plant.dt_ns / 1e9,
                    plant.orbital_period_s)
        plant.trajectory = build_trajectory(p, epochs, end_s, channels=("orbit", "field"))
    return plant


def initial_state(p, plant):
    """Initial quaternion (body -> ECI) and body rate of every run of `plant`.

    Parameters
    ----------
    p : dict
        Resolved parameters (initial.quaternion_xyzw in initial.attitude_frame,
        initial.omega_deg_s).
    plant : Plant
        The runs' plant (the orbit, for an orbital-frame initial attitude).

    Returns
    -------
    q : ndarray, shape (N, 4)
        Body -> ECI (x, y, z, w).
    w : ndarray, shape (N, 3)
        Body rate [rad/s].
    """
    n = plant.n_runs
    q0 = np.array(p["initial.quaternion_xyzw"], dtype=float)
    if p["initial.attitude_frame"] == "orbital":
        r, v = orbit_state(plant, 0.0)
        q = attitude_from_orbital(q0, r, v)
    else:
        q = np.tile(q0, (n, 1))
    w = np.tile(np.radians(p["initial.omega_deg_s"]), (n, 1))
    return np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(w, dtype=float)


def odometry_fields(q, w, r_eci, v_eci):
    """What /truth/odom carries: position ECI, q body->ECI, omega body, velocity in body axes.

    Parameters
    ----------
    q : ndarray, shape (N, 4)
        Attitude body -> ECI.
    w : ndarray, shape (N, 3)
        Body rate [rad/s].
    r_eci : ndarray, shape (N, 3)
        Position [m].
    v_eci : ndarray, shape (N, 3)
        Velocity in ECI [m/s].

    Returns
    -------
    r_eci, q, w : ndarray
        As given.
    v_body : ndarray, shape (N, 3)
        The velocity in body axes [m/s].
    """
    return r_eci, q, w, quat_rotate_inverse(q, v_eci).reshape(-1, 3)
