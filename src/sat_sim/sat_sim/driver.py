"""In-process driver: steps the same core models as the DDS graph, in the same order and with
the same hold semantics, without DDS. Runs have a leading axis, so this is also the batch driver.

Tick k (t_k = k T):  truth(t_k) -> environment(t_k) -> sensors(t_k) -> controller(t_k)
-> integrate [t_k, t_k+1) with the tick's command as the plant's actuators apply it and the held
environment torques: sat_dynamics.plant.Plant.step, the same step as the dynamics node's (the
magnetorquer dipole limit, the wheels' torque and momentum limits, the RK4 propagation). A
state that becomes non-finite stops the run (NonFiniteState), as it stops the dynamics node.
Quantities cross between models exactly as the messages carry them (e.g. the sensors get the
orbital velocity back from body axes, as a subscriber of /truth/odom must), in the typed tick
records of sat_common.records (Environment, Measurements, Command).
"""
from dataclasses import dataclass, field

import numpy as np

from sat_common.records import Command
from sat_controller.factory import make_controller
from sat_dynamics.attitude import quat_rotate
from sat_dynamics.environment import EnvironmentModel, orbit_state
from sat_dynamics.plant import build_plant, initial_state, n_ticks, nonfinite_runs, odometry_fields
from sat_sensors.models import SensorSuite

DEG = np.pi / 180.0


class NonFiniteState(FloatingPointError):
    """The state of some runs became non-finite (the integration diverged); str() is one line."""


def nonfinite_state(driver, k):
    """The NonFiniteState of `driver` after integrating tick k (the Python and compiled loops).

    Parameters
    ----------
    driver : InProcessDriver
        The driver (its q, w, h_wheels).
    k : int
        The tick just integrated.

    Returns
    -------
    NonFiniteState
        The error naming the time and the runs.
    """
    bad = nonfinite_runs(driver.q, driver.w, driver.h_wheels)
    return NonFiniteState(f"state non-finite at t = {(k + 1) * driver.plant.tick_ns / 1e9:g} s "
                          f"(tick {k + 1}) in runs {[driver.seeds[i] for i in bad]} (seeds): "
                          "the integration diverged")


def build_plant_per_run(p, seeds, run_parameters, gravity_gradient=True):
    """Plant for runs with their own epochs (`trajectory.mode: table`): run i's t = 0 is
    run_parameters[i]["epoch_utc"]. The papers' circular orbit source is the scenario's
    elements at those epochs (build_plant(..., epochs_utc)); another orbit source (a TLE) takes
    each run's own orbit parameters (e.g. a TLE made at its epoch): one table row per run built
    with them (sat_dynamics.trajectory.build_trajectory), stacked. The Sun, shadow and density
    channels are added later by the environment with the shared p, at each run's epoch.

    Parameters
    ----------
    p : dict
        The shared parameters.
    seeds : sequence of int
        One seed per run.
    run_parameters : sequence of dict
        Each run's parameters (epoch_utc, orbit).
    gravity_gradient : bool, optional
        Gravity-gradient torque on.

    Returns
    -------
    sat_dynamics.plant.Plant
        The plant of the runs.
    """
    from sat_dynamics.trajectory import Trajectory, build_trajectory
    epochs = [q["epoch_utc"] for q in run_parameters]
    if p.get("trajectory.mode", "analytic") != "table":
        raise ValueError("per-run epochs need trajectory.mode: table")
    if p.get("orbit.source", "circular") == "circular":
        return build_plant(p, seeds, gravity_gradient=gravity_gradient, epochs_utc=epochs)
    plant = build_plant(dict(p, **{"trajectory.mode": "analytic"}), seeds, gravity_gradient)
    end_s = max(n_ticks(p, plant) * plant.tick_ns / 1e9 + plant.dt_ns / 1e9, plant.orbital_period_s)
    rows = [build_trajectory(q, [q["epoch_utc"]], end_s, channels=("orbit", "field"))
            for q in run_parameters]
    stack = {c: np.ascontiguousarray(np.concatenate([getattr(t, c) for t in rows]))
             for c in ("r_eci_m", "v_eci_m_s", "field_eci_T")}
    plant.trajectory = Trajectory(p=p, node_step_s=rows[0].node_step_s, n_nodes=rows[0].n_nodes,
                                  epochs_utc=tuple(epochs), run_row=np.arange(len(rows), dtype=np.int64),
                                  sources=dict(rows[0].sources), **stack)
    return plant




@dataclass
class TickRecord:
    """Per-tick samples (lists of (N, ...) arrays), stacked by `arrays()`.

    Parameters
    ----------
    keys : tuple of str, optional
        The recorded names.
    data : dict, optional
        {name: list of per-tick arrays}.
    """
    keys: tuple = ("t_s", "q", "omega", "r_eci", "v_body", "field_body", "field_eci",
                   "gravity_gradient", "held", "magnetometer", "gyro", "attitude", "dipole", "mode",
                   "orbit_position", "orbit_velocity", "aerodynamic", "solar_pressure",
                   "body_magnetism", "dipole_applied")
    data: dict = field(default_factory=dict)

    def add(self, **kw):
        """Append one tick's samples (copies).

        Parameters
        ----------
        **kw
            {name: array (N, ...) or scalar}.
        """
        for k, v in kw.items():
            self.data.setdefault(k, []).append(np.array(v, copy=True))

    def arrays(self):
        """The samples stacked along a tick axis.

        Returns
        -------
        dict
            {name: ndarray (N, K, ...)}, scalars as (K,).
        """
        return {k: np.stack(v, axis=1) if np.ndim(v[0]) else np.array(v) for k, v in self.data.items()}


class InProcessDriver:
    """Builds the plant, environment, sensors and controller for `seeds` from resolved params.

    Parameters
    ----------
    p : dict
        The merged resolved parameters (sat_sim.scenario.merged_node_parameters).
    seeds : sequence of int
        One seed per run (N).
    run_parameters : sequence of dict, optional
        Each run's own parameters (see __init__).
    """

    def __init__(self, p, seeds, run_parameters=None):
        """`run_parameters` (one dict per run, optional): runs with their own epochs and orbit
        parameters (`build_plant_per_run`; the sensors' sgp4 orbit knowledge and the
        controller's on-board design follow each run's); None: every run flies p."""
        self.p = p
        self.seeds = list(seeds)
        if run_parameters is None:
            self.plant = build_plant(p, self.seeds, gravity_gradient=p["gravity_gradient"])
        else:
            self.plant = build_plant_per_run(p, self.seeds, run_parameters, p["gravity_gradient"])
        self.env = EnvironmentModel.from_parameters(p, self.plant, self.seeds)
        self.sensors = SensorSuite.from_parameters(p, self.seeds, run_parameters)
        self.controller = make_controller(p, len(self.seeds), run_parameters=run_parameters)
        self.q, self.w = initial_state(p, self.plant)
        self.n_ticks = n_ticks(p, self.plant)
        self.wheels = self.plant.wheels
        self.h_wheels = self.wheels.initial_state(len(self.seeds))        # (N, n_w) N m s
        self.wheel_torque = np.zeros_like(self.h_wheels)   # applied over the last tick [N m]
        self.dipole_saturations = np.zeros((len(self.seeds), 3), dtype=int)   # ticks clipped per axis

    def wheel_command(self):
        """The controller's wheel torque command of the tick (zeros if it drives no wheel).

        Returns
        -------
        ndarray, shape (N, n_w)
            Motor torque command [N m].
        """
        cmd = self.controller.wheel_torque      # None: the law drives no wheel
        if cmd is None:
            return np.zeros_like(self.h_wheels)
        return np.asarray(cmd, dtype=float).reshape(self.h_wheels.shape)

    def tick_io(self, k):
        """Evaluate truth -> environment -> sensors -> controller at tick k; returns the values
        the messages of tick k carry: (t_s, r_eci (N, 3) [m], v_body (N, 3) [m/s],
        Environment, Measurements, Command) (sat_common.records).

        Parameters
        ----------
        k : int
            Tick index.

        Returns
        -------
        tuple
            (t_s, r_eci, v_body, Environment, Measurements, Command).
        """
        plant = self.plant
        t_s = (k * plant.tick_ns) / 1e9
        r, q, w, v_body = odometry_fields(self.q, self.w, *orbit_state(plant, t_s))
        env = self.env.evaluate(t_s, r, q)
        meas = self.sensors.measure(env.field_body, q, w, r, quat_rotate(q, v_body).reshape(-1, 3),
                                    t_s=t_s)
        if self.wheels.n:
            speed = self.sensors.tachometer(self.wheels.speed(self.h_wheels, w))
            meas = meas.replace(wheel_speed=speed,
                                wheel_momentum=self.wheels.momentum(speed, meas.gyro))
        m = self.controller.step_measurements(meas)
        cmd = Command(dipole=m, wheel_torque=self.wheel_command() if self.wheels.n else None,
                      mode=self.controller.mode.copy())
        return t_s, r, v_body, env, meas, cmd

    def run(self, record=True, record_every=1, observer=None, compiled=None):
        """Run all ticks; returns a dict of stacked per-tick arrays (axis 0 = run, 1 = tick).

        `observer(k, t_s, r, v_body, env, meas, command)` is called at every tick, with the
        state at t_k in `self.q`, `self.w`, before integrating [t_k, t_k+1) (campaigns compute
        their metrics with it). The tick order is written here and, for the B-dot scenarios,
        in its compiled form (sat_sim.compiled_driver._bdot_ticks; tests/unit/sat_sim/
        test_compiled_driver.py holds the two to the same bits).

        `compiled`: None (default) runs the ticks in one numba loop
        (sat_sim.compiled_driver) whenever the scenario allows it and no observer is given,
        with bit-identical results; False forces this Python loop; True requires the compiled
        loop (ValueError if the scenario does not allow it).

        Parameters
        ----------
        record : bool, optional
            Record the per-tick arrays.
        record_every : int, optional
            Record every this many ticks.
        observer : callable, optional
            observer(k, t_s, r, v_body, env, meas, command) at every tick.
        compiled : bool or None, optional
            As above.

        Returns
        -------
        dict
            {name: ndarray (N, K, ...)} of the recorded ticks; None without a record.
        """
        if compiled is not False and observer is None:
            from .compiled_driver import run_compiled, unsupported_reason
            why = unsupported_reason(self)
            if why is None:
                return run_compiled(self, record, record_every)
            if compiled:
                raise ValueError(f"the compiled tick loop does not support this run: {why}")
        elif compiled:
            raise ValueError("the compiled tick loop takes no observer")
        rec = TickRecord()
        plant = self.plant
        for k in range(self.n_ticks + 1):
            t_s, r, v_body, env, meas, cmd = self.tick_io(k)
            if observer is not None:
                observer(k, t_s, r, v_body, env, meas, cmd)
            recording = record and k % record_every == 0
            if recording:     # the truth at t_k, before the step integrates it in place
                rec.add(t_s=t_s, q=self.q, omega=self.w, r_eci=r, v_body=v_body,
                        field_body=env.field_body, field_eci=env.field_eci,
                        gravity_gradient=env.gravity_gradient, held=env.held,
                        magnetometer=meas.magnetometer, gyro=meas.gyro,
                        attitude=meas.attitude, dipole=cmd.dipole, mode=cmd.mode,
                        orbit_position=meas.orbit_position, orbit_velocity=meas.orbit_velocity,
                        aerodynamic=env.aerodynamic, solar_pressure=env.solar_pressure,
                        body_magnetism=env.body_magnetism)
                if self.wheels.n:
                    rec.add(wheel_momentum=self.h_wheels, wheel_speed_truth=self.wheels.speed(self.h_wheels, self.w),
                            wheel_speed=meas.wheel_speed, wheel_torque_cmd=cmd.wheel_torque,
                            wheel_torque_applied_prev=self.wheel_torque)
            if k == self.n_ticks:     # the last tick is evaluated, not integrated
                if recording:
                    rec.add(dipole_applied=plant.actuate(cmd, self.h_wheels).dipole)
                break
            step = plant.step(k, self.q, self.w, self.h_wheels, cmd, env.held)
            if recording:
                rec.add(dipole_applied=step.actuation.dipole)
            self.dipole_saturations += step.actuation.dipole_saturated
            self.wheel_torque = step.actuation.wheel_torque
            if step.nonfinite.size:
                raise nonfinite_state(self, k)
        return rec.arrays() if record else None
