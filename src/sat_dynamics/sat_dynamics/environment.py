"""Environment at the control ticks: orbit, geomagnetic field and the disturbance torques of
paper A (1)-(6), with a leading run axis. The environment node and the in-process/batch drivers
call `EnvironmentModel.evaluate`; the dynamics' RK4 calls the same numba kernels per stage.
"""
from dataclasses import dataclass

import numpy as np
from numba import njit

from sat_common.random_streams import bounded_draw, stream_rng

from . import kernels as K
from .attitude import cross, quat_rotate_inverse
from .kernels import JIT


@njit(**JIT)
def _orbit_batch(t_s, orbit, out_r, out_v):
    for i in range(orbit.shape[0]):
        o = orbit[i]
        rx, ry, rz, vx, vy, vz = K.circular_orbit(t_s, o[0], o[1], o[2], o[3], o[4])
        out_r[i, 0], out_r[i, 1], out_r[i, 2] = rx, ry, rz
        out_v[i, 0], out_v[i, 1], out_v[i, 2] = vx, vy, vz


@njit(**JIT)
def _field_batch(t_s, r, field, r_ref_m, mode, out):
    for i in range(r.shape[0]):
        f = field[i]
        out[i, 0], out[i, 1], out[i, 2] = K.field_eci(t_s, r[i, 0], r[i, 1], r[i, 2], f[0], f[1],
                                                      f[2], f[3], f[4], r_ref_m, mode)


@njit(**JIT)
def _gg_batch(r_body, J, mu, out):
    for i in range(r_body.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = K.gravity_gradient(r_body[i, 0], r_body[i, 1],
                                                             r_body[i, 2], J[i], mu)


def orbit_state(plant, t_s):
    """ECI position [m] and velocity [m/s] of every run at time t_s, shapes (N, 3)."""
    r = np.empty((plant.n_runs, 3))
    v = np.empty((plant.n_runs, 3))
    _orbit_batch(float(t_s), plant.orbit, r, v)
    return r, v


def magnetic_field_eci(plant, t_s, r_eci):
    """Geomagnetic field in ECI [T] at positions r_eci (N, 3) and time t_s ([A, eq. (10)] for the
    paper dipole, IGRF-2020 degree-1 tilted dipole for the reference)."""
    out = np.empty((plant.n_runs, 3))
    _field_batch(float(t_s), np.ascontiguousarray(r_eci, dtype=float), plant.field,
                 float(plant.r_ref_m), int(plant.field_mode), out)
    return out


def gravity_gradient_torque(r_body_m, inertia_kg_m2, mu_m3_s2):
    """(3 mu / r^5) r_b x (J r_b) [N m] [A, eq. (2)]; r_body (N, 3), inertia (N, 3, 3)."""
    r = np.ascontiguousarray(np.atleast_2d(r_body_m), dtype=float)
    J = np.ascontiguousarray(np.broadcast_to(inertia_kg_m2, (r.shape[0], 3, 3)), dtype=float)
    out = np.empty_like(r)
    _gg_batch(r, J, float(mu_m3_s2), out)
    return out


def body_magnetism_torque(residual_dipole_Am2, induced_Am2_per_T, B_body_T):
    """(m + K B) x B [N m] [A, eq. (4)]; m (..., 3), K (..., 3, 3), B (..., 3)."""
    B = np.asarray(B_body_T, dtype=float)
    moment = np.asarray(residual_dipole_Am2) + np.einsum("...ij,...j->...i", induced_Am2_per_T, B)
    return cross(moment.reshape(-1, 3), B.reshape(-1, 3)).reshape(np.broadcast_shapes(moment.shape, B.shape))


def coefficient_torque(moment_coeff, force_coeff, cm_offset_m, area_m2, length_m, pressure_N_m2):
    """(m + (r / l) x c) A l q [N m], the common form of the aerodynamic (5) and solar (6)
    torques, with r = -cm_offset (centre of mass -> design-frame origin) and q the dynamic or
    light pressure [N/m^2] (A-6: SI units give N m)."""
    r = -np.asarray(cm_offset_m, dtype=float)
    m = np.asarray(moment_coeff, dtype=float)
    c = np.asarray(force_coeff, dtype=float)
    rc = cross(np.reshape(r / length_m, (-1, 3)), np.reshape(c, (-1, 3)))
    return (m + rc) * (area_m2 * length_m) * np.asarray(pressure_N_m2, dtype=float).reshape(-1, 1)


@dataclass
class EnvironmentModel:
    """Per-run environment configuration (Table 2 spreads of aero and solar drawn per seed)."""

    plant: object
    body_magnetism: bool
    residual_dipole: np.ndarray  # (N, 3)
    induced: np.ndarray          # (N, 3, 3)
    aero: bool
    aero_moment: np.ndarray      # (N, 3), spread applied
    aero_force: np.ndarray
    cm_offset: np.ndarray
    aero_pressure: float
    solar: bool
    solar_moment: np.ndarray
    solar_force: np.ndarray
    solar_pressure: float
    area: float
    length: float

    @classmethod
    def from_parameters(cls, p, plant, seeds):
        n = plant.n_runs
        aero_scale = np.empty((n, 3))
        solar_scale = np.empty((n, 3))
        for i, s in enumerate(seeds):
            rng = stream_rng(s, "environment.plant")
            aero_scale[i] = 1.0 + bounded_draw(rng, p["aerodynamic.spread_bound"], 3,
                                               p["aerodynamic.spread_distribution"])
            solar_scale[i] = 1.0 + bounded_draw(rng, p["solar.spread_bound"], 3,
                                                p["solar.spread_distribution"])
        # Table 2 #7/#8 "spreads of the torque components": scale the coefficients per component
        q_aero = 0.5 * p["aerodynamic.density_kg_m3"] * p["aerodynamic.speed_m_s"] ** 2
        return cls(
            plant=plant,
            body_magnetism=p["body_magnetism.enabled"],
            residual_dipole=np.tile(p["body_magnetism.residual_dipole_Am2"], (n, 1)),
            induced=np.tile(np.reshape(p["body_magnetism.induced_Am2_per_T"], (3, 3)), (n, 1, 1)),
            aero=p["aerodynamic.enabled"],
            aero_moment=aero_scale * np.asarray(p["aerodynamic.moment_coefficients"]),
            aero_force=aero_scale * np.asarray(p["aerodynamic.force_coefficients"]),
            cm_offset=np.tile(p["aerodynamic.cm_offset_m"], (n, 1)),
            aero_pressure=q_aero,
            solar=p["solar.enabled"],
            solar_moment=solar_scale * np.asarray(p["solar.moment_coefficients"]),
            solar_force=solar_scale * np.asarray(p["solar.force_coefficients"]),
            solar_pressure=p["solar.pressure_N_m2"],
            area=p["geometry.area_m2"], length=p["geometry.length_m"],
        )

    def evaluate(self, t_s, r_eci, q_body_to_eci):
        """Field and torques of every run at a tick: dict of (N, 3) arrays (T, N m)."""
        plant = self.plant
        n = plant.n_runs
        B_eci = magnetic_field_eci(plant, t_s, r_eci)
        B_body = quat_rotate_inverse(q_body_to_eci, B_eci).reshape(n, 3)
        r_body = quat_rotate_inverse(q_body_to_eci, r_eci).reshape(n, 3)
        gg = gravity_gradient_torque(r_body, plant.inertia, plant.mu)
        zero = np.zeros((n, 3))
        bm = (body_magnetism_torque(self.residual_dipole, self.induced, B_body)
              if self.body_magnetism else zero)
        aero = (coefficient_torque(self.aero_moment, self.aero_force, self.cm_offset, self.area,
                                   self.length, np.full(n, self.aero_pressure)) if self.aero else zero)
        solar = (coefficient_torque(self.solar_moment, self.solar_force, self.cm_offset, self.area,
                                    self.length, np.full(n, self.solar_pressure)) if self.solar else zero)
        held = bm + aero + solar
        if not plant.gravity_gradient:
            gg = zero
        return {"field_eci": B_eci, "field_body": B_body, "gravity_gradient": gg,
                "body_magnetism": bm, "aerodynamic": aero, "solar_pressure": solar,
                "held": held, "total": held + gg}
