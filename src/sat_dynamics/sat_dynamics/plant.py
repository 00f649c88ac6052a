"""The plant of one or many runs as arrays with a leading run axis, built from parameters.

`Plant` holds what the propagator and the environment need per run: true inertia (with the
Table 2 spread drawn where it physically acts, A-21), circular orbit, geomagnetic field model and
the integration step. The same construction serves the dynamics node, the environment node,
the in-process driver and the batch driver.
"""
from dataclasses import dataclass
import math

import numpy as np

from sat_common.random_streams import bounded_draw, stream_rng
from sat_common.simtime import seconds_to_ns

from .constants import (IGRF2020_G10_T, IGRF2020_G11_T, IGRF2020_H11_T, PAPER_DIPOLE_SURFACE_T,
                        R_EARTH_M, R_IGRF_M, EARTH_ROTATION_RAD_S)
from .attitude import attitude_from_orbital, quat_rotate_inverse
from .environment import orbit_state
from .rigid_body import FIELD_DIPOLE, FIELD_FROZEN_ECI
from .wheels import WheelSet


@dataclass
class Plant:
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

    @property
    def n_runs(self):
        return self.inertia.shape[0]

    @property
    def steps_per_tick(self):
        return self.tick_ns // self.dt_ns

    @property
    def orbital_period_s(self):
        return 2.0 * math.pi / self.orbit[0, 1]


def semi_major_axis_m(p):
    """a from the altitude (if set) or from the mean motion: a = (mu / n^2)^(1/3)."""
    if p["orbit.altitude_m"] > 0:
        return R_EARTH_M + p["orbit.altitude_m"]
    n = math.radians(p["orbit.mean_motion_deg_s"])
    return (p["earth.mu_m3_s2"] / n ** 2) ** (1.0 / 3.0)


def true_inertia(p, seed):
    """Nominal inertia with the Table 2 #6 spread: J = D J0 D, D = diag(sqrt(1 + delta)), so the
    principal moments scale by (1 + delta_i) and the tensor stays positive definite."""
    J0 = np.array(p["plant.inertia_kg_m2"], dtype=float).reshape(3, 3)
    delta = bounded_draw(stream_rng(seed, "dynamics.plant"), p["plant.inertia_spread_bound"], 3,
                         p["plant.inertia_spread_distribution"])
    d = np.sqrt(1.0 + delta)
    return d[:, None] * J0 * d[None, :], delta


def duration_s(p, plant):
    return p["run.duration_s"] if p["run.duration_s"] > 0 else p["run.orbits"] * plant.orbital_period_s


def n_ticks(p, plant):
    """Number of control ticks of the run (the run ends at tick n_ticks)."""
    return int(math.floor(duration_s(p, plant) * 1e9 / plant.tick_ns + 1e-9))


def build_plant(p, seeds, gravity_gradient=True):
    """Plant arrays for runs with the given seeds (one entry per run) and shared parameters p."""
    seeds = list(seeds)
    n = len(seeds)
    J = np.empty((n, 3, 3))
    for i, s in enumerate(seeds):
        J[i], _ = true_inertia(p, s)
    a = semi_major_axis_m(p)
    mean_motion = math.sqrt(p["earth.mu_m3_s2"] / a ** 3)
    orbit = np.tile([a, mean_motion, math.radians(p["orbit.inclination_deg"]),
                     math.radians(p["orbit.raan_deg"]),
                     math.radians(p["orbit.argument_of_latitude_deg"])], (n, 1))
    model = p["field.model"]
    rate = EARTH_ROTATION_RAD_S if p["earth.rotation"] else 0.0
    angle0 = math.radians(p["earth.rotation_angle_at_epoch_deg"])
    if model == "paper_dipole":
        vec, r_ref, mode = (0.0, 0.0, -PAPER_DIPOLE_SURFACE_T), R_EARTH_M, FIELD_DIPOLE
    elif model == "igrf2020_dipole":
        vec, r_ref, mode = (IGRF2020_G11_T, IGRF2020_H11_T, IGRF2020_G10_T), R_IGRF_M, FIELD_DIPOLE
    else:
        vec, r_ref, mode = tuple(p["field.frozen_eci_T"]), R_EARTH_M, FIELD_FROZEN_ECI
    field = np.tile([vec[0], vec[1], vec[2], rate, angle0], (n, 1))
    return Plant(inertia=J, inertia_inv=np.linalg.inv(J), orbit=orbit, field=field,
                 r_ref_m=r_ref, field_mode=mode, mu=p["earth.mu_m3_s2"],
                 gravity_gradient=bool(gravity_gradient),
                 dt_ns=seconds_to_ns(p["time.integration_step_s"]),
                 tick_ns=seconds_to_ns(p["time.control_period_s"]),
                 wheels=WheelSet.from_parameters(p))


def initial_state(p, plant):
    """Initial quaternion (body -> ECI) and body rate [rad/s] of every run of `plant`."""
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
    """What /truth/odom carries: position ECI, q body->ECI, omega body, velocity in body axes."""
    return r_eci, q, w, quat_rotate_inverse(q, v_eci).reshape(-1, 3)
