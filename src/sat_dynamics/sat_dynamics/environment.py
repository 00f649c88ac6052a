"""Environment at the control ticks: orbit, geomagnetic field and the disturbance torques of
paper A (1)-(6), with a leading run axis. The environment node and the in-process/batch drivers
call `EnvironmentModel.evaluate`; the dynamics' RK4 calls the same numba kernels per stage.
With `trajectory.mode: table` (plant.trajectory set) the orbit, the field, the Sun and the
density come from the run's trajectory tables (sat_dynamics.trajectory) instead.
"""
from dataclasses import dataclass
import math

import numpy as np
from numba import njit

from sat_common.random_streams import bounded_draw, stream_rng
from sat_common.records import Environment

from . import kernels as K
from .atmosphere import flow_velocity_eci
from .constants import AU_M
from .facets import aerodynamic_force_torque, solar_force_torque, solar_pressure_N_m2
from .geometry import Facets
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


def circular_orbit_states(orbit, t_s):
    """Positions and velocities on circular orbits at one time (`kernels.circular_orbit`) [A, eq. (10), A-9].

    Parameters
    ----------
    orbit : ndarray, shape (M, 5)
        Rows (a [m], n [rad/s], i [rad], RAAN [rad], u0 [rad]).
    t_s : float
        Time since the epoch [s].

    Returns
    -------
    r : ndarray, shape (M, 3)
        Position in ECI [m].
    v : ndarray, shape (M, 3)
        Velocity in ECI [m/s].
    """
    r = np.empty((orbit.shape[0], 3))
    v = np.empty((orbit.shape[0], 3))
    _orbit_batch(float(t_s), orbit, r, v)
    return r, v


def dipole_field_eci(field, t_s, r_eci, r_ref_m, mode):
    """Analytic geomagnetic field in ECI (`kernels.field_eci`) for M field models.

    Parameters
    ----------
    field : ndarray, shape (M, 5)
        Rows (dipole in the Earth-fixed frame or frozen ECI vector [T] (3 values), Earth rate
        [rad/s], Earth rotation angle at the epoch [rad]).
    t_s : float
        Time since the epoch [s].
    r_eci : array_like, shape (M, 3)
        Positions in ECI [m].
    r_ref_m : float
        Reference radius of the dipole [m].
    mode : int
        `rigid_body.FIELD_DIPOLE` or `rigid_body.FIELD_FROZEN_ECI`.

    Returns
    -------
    ndarray, shape (M, 3)
        Field in ECI [T].
    """
    out = np.empty((field.shape[0], 3))
    _field_batch(float(t_s), np.ascontiguousarray(r_eci, dtype=float), field, float(r_ref_m),
                 int(mode), out)
    return out


def orbit_state(plant, t_s):
    """Orbit state of every run at one time: the circular orbit, or the trajectory table's cubic
    Hermite interpolation in table mode.

    Parameters
    ----------
    plant : sat_dynamics.plant.Plant
        The runs' plant (its `orbit` rows or its `trajectory`).
    t_s : float
        Time since the epoch [s].

    Returns
    -------
    r : ndarray, shape (N, 3)
        Position in ECI [m].
    v : ndarray, shape (N, 3)
        Velocity in ECI [m/s].
    """
    if plant.trajectory is not None:
        return plant.trajectory.state(t_s)
    return circular_orbit_states(plant.orbit, t_s)


def magnetic_field_eci(plant, t_s, r_eci):
    """Geomagnetic field in ECI of every run at one time.

    The paper's dipole [A, eq. (10)] or the IGRF-2020 degree-1 tilted dipole of the reference; in
    table mode the tabulated field along each run's truth orbit (`r_eci` is then not used).

    Parameters
    ----------
    plant : sat_dynamics.plant.Plant
        The runs' plant (field rows, reference radius and mode, or trajectory).
    t_s : float
        Time since the epoch [s].
    r_eci : array_like, shape (N, 3)
        Positions in ECI [m].

    Returns
    -------
    ndarray, shape (N, 3)
        Field in ECI [T].
    """
    if plant.trajectory is not None:
        return plant.trajectory.field_eci(t_s)
    return dipole_field_eci(plant.field, t_s, r_eci, plant.r_ref_m, plant.field_mode)


def gravity_gradient_torque(r_body_m, inertia_kg_m2, mu_m3_s2):
    """Gravity-gradient torque (3 mu / r^5) r_b x (J r_b), the vector form [A, eq. (2)] (A-4).

    Parameters
    ----------
    r_body_m : array_like, shape (N, 3) or (3,)
        Position of the spacecraft from the Earth's centre, body axes [m].
    inertia_kg_m2 : array_like, shape (N, 3, 3) or (3, 3)
        Inertia tensor about the centre of mass, body axes [kg m^2].
    mu_m3_s2 : float
        Gravitational parameter [m^3/s^2].

    Returns
    -------
    ndarray, shape (N, 3)
        Torque, body axes [N m].
    """
    r = np.ascontiguousarray(np.atleast_2d(r_body_m), dtype=float)
    J = np.ascontiguousarray(np.broadcast_to(inertia_kg_m2, (r.shape[0], 3, 3)), dtype=float)
    out = np.empty_like(r)
    _gg_batch(r, J, float(mu_m3_s2), out)
    return out


def body_magnetism_torque(residual_dipole_Am2, induced_Am2_per_T, B_body_T):
    """Torque of the body's own magnetism, (m + K B) x B [A, eq. (4)] (units A-5).

    Parameters
    ----------
    residual_dipole_Am2 : array_like, shape (..., 3)
        Residual dipole m, body axes [A m^2].
    induced_Am2_per_T : array_like, shape (..., 3, 3)
        Induced-magnetism matrix K [A m^2/T].
    B_body_T : array_like, shape (..., 3)
        Geomagnetic field, body axes [T].

    Returns
    -------
    ndarray, shape (..., 3)
        Torque, body axes [N m] (the broadcast shape of m and B).
    """
    B = np.asarray(B_body_T, dtype=float)
    moment = np.asarray(residual_dipole_Am2) + np.einsum("...ij,...j->...i", induced_Am2_per_T, B)
    return cross(moment.reshape(-1, 3), B.reshape(-1, 3)).reshape(np.broadcast_shapes(moment.shape, B.shape))


def coefficient_torque(moment_coeff, force_coeff, cm_offset_m, area_m2, length_m, pressure_N_m2):
    """Coefficient torque (m + (r / l) x c) A l q, the common form of the aerodynamic [A, eq. (5)] and
    solar-pressure [A, eq. (6)] torques (A-6: SI units give N m).

    Parameters
    ----------
    moment_coeff : array_like, shape (N, 3) or (3,)
        Moment coefficients m_a or m_C (dimensionless).
    force_coeff : array_like, shape (N, 3) or (3,)
        Force coefficients c_a or c_C (dimensionless).
    cm_offset_m : array_like, shape (N, 3) or (3,)
        Centre of mass in the design frame [m]; r = -cm_offset (centre of mass -> design origin).
    area_m2 : float
        Characteristic area A_k [m^2].
    length_m : float
        Characteristic length l_k [m].
    pressure_N_m2 : float or array_like, shape (N,)
        Dynamic pressure rho V^2 / 2 or light pressure q_S [N/m^2].

    Returns
    -------
    ndarray, shape (N, 3)
        Torque, body axes [N m].
    """
    r = -np.asarray(cm_offset_m, dtype=float)
    m = np.asarray(moment_coeff, dtype=float)
    c = np.asarray(force_coeff, dtype=float)
    rc = cross(np.reshape(r / length_m, (-1, 3)), np.reshape(c, (-1, 3)))
    return (m + rc) * (area_m2 * length_m) * np.asarray(pressure_N_m2, dtype=float).reshape(-1, 1)


def sun_direction_eci(epoch_utc, t_s):
    """Unit vector Earth -> Sun in ECI (mean equator and equinox of date).

    The low-precision analytic ephemeris of the Astronomical Almanac (about 0.01 deg).

    Parameters
    ----------
    epoch_utc : str
        Epoch of t = 0, ISO 8601 UTC (a trailing "Z" is accepted).
    t_s : float or array_like, shape (M,)
        Time since the epoch [s].

    Returns
    -------
    ndarray, shape (3,) or (M, 3)
        Sun direction, ECI (dimensionless).
    """
    import datetime
    e = datetime.datetime.fromisoformat(str(epoch_utc).replace("Z", "+00:00"))
    j2000 = datetime.datetime(2000, 1, 1, 12, tzinfo=datetime.timezone.utc)
    d = (e - j2000).total_seconds() / 86400.0 + np.asarray(t_s, dtype=float) / 86400.0
    L = np.radians(280.460 + 0.9856474 * d)
    g = np.radians(357.528 + 0.9856003 * d)
    lam = L + np.radians(1.915) * np.sin(g) + np.radians(0.020) * np.sin(2 * g)
    eps = np.radians(23.439 - 4.0e-7 * d)
    return np.stack([np.cos(lam), np.cos(eps) * np.sin(lam), np.sin(eps) * np.sin(lam)], -1)


def sunlit(r_eci, sun_eci, radius_m=6371.0e3):
    """Sunlight indicator in the Earth's cylindrical shadow model.

    Parameters
    ----------
    r_eci : array_like, shape (N, 3) or (3,)
        Spacecraft positions in ECI [m].
    sun_eci : array_like, shape (N, 3) or (3,)
        Unit vectors Earth -> Sun in ECI.
    radius_m : float, optional
        Radius of the shadow cylinder [m] (default R_E = 6371 km).

    Returns
    -------
    ndarray, shape (N,)
        1.0 in sunlight, 0.0 in shadow.
    """
    r = np.atleast_2d(r_eci)
    s = np.atleast_2d(sun_eci)
    along = np.sum(r * s, -1)
    perp = np.linalg.norm(r - along[:, None] * s, axis=-1)
    return np.where((along < 0) & (perp < radius_m), 0.0, 1.0)


def density_kg_m3(r_eci, sun_eci, rho_ref, h_ref_m, scale_height_m, diurnal, radius_m=6371.0e3):
    """Exponential atmosphere with a diurnal bulge.

    rho = rho_ref exp(-(h - h_ref) / H) (1 + diurnal cos psi), psi the angle between r and the
    bulge axis (the Sun direction turned 30 deg east: the 14:00 local-time maximum).

    Parameters
    ----------
    r_eci : array_like, shape (N, 3) or (3,)
        Positions in ECI [m].
    sun_eci : array_like, shape (N, 3) or (3,)
        Unit vectors Earth -> Sun in ECI.
    rho_ref : float or array_like, shape (N,)
        Density at the reference altitude [kg/m^3].
    h_ref_m : float
        Reference altitude [m].
    scale_height_m : float
        Scale height H [m].
    diurnal : float
        Relative amplitude of the bulge (dimensionless).
    radius_m : float, optional
        Earth radius for the altitude [m] (default 6371 km).

    Returns
    -------
    ndarray, shape (N,)
        Density [kg/m^3].
    """
    r = np.atleast_2d(r_eci)
    rn = np.linalg.norm(r, axis=-1)
    c, sn = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    s = np.atleast_2d(sun_eci)
    bulge = np.stack([c * s[:, 0] - sn * s[:, 1], sn * s[:, 0] + c * s[:, 1], s[:, 2]], -1)
    cospsi = np.sum(r * bulge, -1) / rn
    return rho_ref * np.exp(-(rn - radius_m - h_ref_m) / scale_height_m) * (1.0 + diurnal * cospsi)


def flow_body(q_body_to_eci, r_eci, v_eci, earth_rate):
    """Velocity of the spacecraft relative to the co-rotating atmosphere, in body axes.

    Parameters
    ----------
    q_body_to_eci : array_like, shape (N, 4)
        Quaternions body -> ECI (x, y, z, w).
    r_eci : array_like, shape (N, 3)
        Position in ECI [m].
    v_eci : array_like, shape (N, 3)
        Velocity in ECI [m/s].
    earth_rate : float
        Rotation rate of the atmosphere about the ECI z axis [rad/s].

    Returns
    -------
    ndarray, shape (N, 3)
        Relative velocity, body axes [m/s].
    """
    v_rel = flow_velocity_eci(r_eci, v_eci, earth_rate)
    return quat_rotate_inverse(q_body_to_eci, v_rel).reshape(-1, 3)


def aero_solar_spreads(p, seeds):
    """Table 2 #7 and #8 per run: the relative spreads (N, 3) of the aerodynamic and the
    solar-pressure torque components, drawn from each run's stream 'environment.plant' (the
    coefficients are scaled by 1 + spread).

    Parameters
    ----------
    p : dict
        Resolved environment parameters ('aerodynamic.spread_bound',
        'aerodynamic.spread_distribution', 'solar.spread_bound', 'solar.spread_distribution').
    seeds : sequence of int, length N
        The runs' seeds.

    Returns
    -------
    aero : ndarray, shape (N, 3)
        Relative spreads of the aerodynamic torque components [-].
    solar : ndarray, shape (N, 3)
        Relative spreads of the solar-pressure torque components [-].
    """
    aero = np.empty((len(seeds), 3))
    solar = np.empty((len(seeds), 3))
    for i, s in enumerate(seeds):
        rng = stream_rng(s, "environment.plant")
        aero[i] = bounded_draw(rng, p["aerodynamic.spread_bound"], 3, p["aerodynamic.spread_distribution"])
        solar[i] = bounded_draw(rng, p["solar.spread_bound"], 3, p["solar.spread_distribution"])
    return aero, solar


@dataclass
class EnvironmentModel:
    """Per-run environment configuration (Table 2 spreads of aero and solar drawn per seed).

    Built by `from_parameters`; `evaluate` gives the field and the disturbance torques of a
    tick (paper A eqs. (2), (4)-(6)).

    Parameters
    ----------
    plant : sat_dynamics.plant.Plant
        The runs' plant (orbits, inertia, field model, optional trajectory table).
    body_magnetism : bool
        Residual-dipole torque on [A, eq. (4)].
    residual_dipole : ndarray, shape (N, 3)
        Residual dipole per run, body axes [A m^2].
    induced : ndarray, shape (N, 3, 3)
        Induced-dipole matrix per run [A m^2 / T].
    aero : bool
        Aerodynamic torque on [A, eq. (5)].
    aero_moment : ndarray, shape (N, 3)
        Aerodynamic moment coefficients m_a with the run's Table 2 spread applied (-) [A,
        eq. (5)]; scaled by `calibrate` for the physical model.
    aero_force : ndarray, shape (N, 3)
        Aerodynamic force coefficients c_a with the run's spread applied (-).
    cm_offset : ndarray, shape (N, 3)
        Centre of mass in the design frame [m] (`coefficient_torque`).
    aero_pressure : float
        Dynamic pressure rho V^2 / 2 of the constant model [N/m^2].
    solar : bool
        Solar radiation pressure torque on [A, eq. (6)].
    solar_moment : ndarray, shape (N, 3)
        Solar moment coefficients m_C with the run's spread applied (-) [A, eq. (6)]; scaled
        by `calibrate` for the physical model.
    solar_force : ndarray, shape (N, 3)
        Solar force coefficients c_C with the run's spread applied (-).
    solar_pressure : float
        Light pressure q_S [N/m^2].
    area : float
        Characteristic area A_k [m^2].
    length : float
        Characteristic length l_k [m].
    aero_model, solar_model : str, optional
        "constant" (Table 1 amplitudes), "physical" or "facets".
    epoch_utc : str, optional
        UTC epoch of t = 0 (ISO), for the analytic Sun.
    atmosphere : tuple of 4 float, optional
        (rho_ref [kg/m^3], h_ref [m], scale height H [m], diurnal amplitude) of the exponential
        atmosphere.
    cp_direction : ndarray, shape (3,), optional
        Unit direction of the solar centre of pressure from the centre of mass, body axes
        (physical model).
    facets : sat_dynamics.geometry.Facets, optional
        The flat plates of the "facets" models (geometry.facet_*).
    """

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
    aero_model: str = "constant"
    solar_model: str = "constant"
    epoch_utc: str = "2026-03-20T12:00:00Z"
    atmosphere: tuple = (2.0e-13, 672.0e3, 60.0e3, 0.3)   # rho_ref, h_ref, H, diurnal amplitude
    cp_direction: np.ndarray = None
    facets: object = None        # sat_dynamics.geometry.Facets (geometry.facet_*)

    def _density(self, t_s, r):
        """Density at the runs' positions [kg/m^3] (N,): the exponential atmosphere with the
        diurnal bulge, or the table's density channel (its provider: atmosphere.model)."""
        traj = self.plant.trajectory
        if traj is None:
            return density_kg_m3(r, sun_direction_eci(self.epoch_utc, t_s)[None], *self.atmosphere)
        return traj.density(t_s)

    def _sun(self, t_s, r):
        """(unit Earth -> Sun (N or 1, 3), Earth -> Sun position [m] (N or 1, 3), lit fraction
        (N,)): the analytic Sun at 1 AU and the cylindrical shadow, or the table's Sun and its
        shadow provider at the tick's exact position."""
        traj = self.plant.trajectory
        if traj is None:
            s_eci = sun_direction_eci(self.epoch_utc, t_s)[None]
            return s_eci, s_eci * AU_M, sunlit(r, s_eci)
        sun_m = traj.sun_eci(t_s)
        s_eci = sun_m / np.linalg.norm(sun_m, axis=-1, keepdims=True)
        return s_eci, sun_m, traj.lit_fraction_at(r, sun_m)

    def _aero_facets(self, t_s, r, q, v):
        """Faceted aerodynamic torque (facets.aerodynamic_force_torque): the flow relative to the
        co-rotating atmosphere in body axes and the density at the tick, each torque component
        scaled by the run's Table 2 #7 spread (aero_moment)."""
        fb = flow_body(q, r, v, self.plant.field[0, 3])
        torque, _ = aerodynamic_force_torque(self.facets, fb, self._density(t_s, r))
        return self.aero_moment * torque

    def _solar_facets(self, t_s, r, q):
        """Faceted solar-pressure torque (facets.solar_force_torque): the direction from the
        spacecraft to the Sun in body axes, the light pressure 4.56e-6 N/m^2 (1 AU / d)^2 times
        the lit fraction, each component scaled by the run's Table 2 #8 spread (solar_moment)."""
        _s, sun_m, lit = self._sun(t_s, r)
        to_sun = sun_m - r
        dist = np.linalg.norm(to_sun, axis=-1)
        sb = quat_rotate_inverse(q, to_sun / dist[:, None]).reshape(-1, 3)
        torque, _ = solar_force_torque(self.facets, sb, solar_pressure_N_m2(dist, lit))
        return self.solar_moment * torque

    def _aero_physical(self, t_s, r, q, v):
        """[A, eq. (5)] with the moment coefficient scaled by the flow incidence on the +x face,
        m_a(u) = m_a (u . x_b), and q = rho(r, t) |v_rel|^2 / 2 (A-6)."""
        fb = flow_body(q, r, v, self.plant.field[0, 3])
        speed = np.linalg.norm(fb, axis=-1)
        rho = self._density(t_s, r)
        qd = 0.5 * rho * speed ** 2
        return self.aero_moment * (fb[:, 0] / speed)[:, None] * (self.area * self.length * qd)[:, None]

    def _solar_physical(self, t_s, r, q):
        """Cannonball-like [A, eq. (6)]: light force along -s (s: Sun direction in body axes)
        acting at a centre of pressure in the direction cp, torque components scaled by the
        per-axis coefficients, zero in the cylindrical shadow. Table mode: the Sun from the
        table, the illuminated fraction of the shadow provider at the tick's position."""
        s_eci, _sun_m, lit = self._sun(t_s, r)
        sb = quat_rotate_inverse(q, np.broadcast_to(s_eci, r.shape)).reshape(-1, 3)
        g = cross(np.broadcast_to(self.cp_direction, sb.shape), -sb)
        return self.solar_moment * g * (self.area * self.length * self.solar_pressure * lit)[:, None]

    def calibrate(self, p):
        """Choose the physical models' coefficients so that their per-axis maxima along one orbit
        of the scenario's orbit, in the orbital hold, equal Table 1 (the paper gives none).
        Analytic mode: along run 0's orbit (every run flies the same one); table mode: each run
        along its own first orbit (so a run's coefficients do not depend on the other runs).

        Parameters
        ----------
        p : dict
            Resolved dynamics parameters (unused but for the caller's symmetry with
            `from_parameters`).

        Returns
        -------
        aero_Nm, solar_Nm : ndarray, shape (1, 3) or (N, 3)
            The calibrated per-axis maxima of the aerodynamic and solar torques [N m].
        """
        from .parameters import TABLE1_AERO_NM, TABLE1_SOLAR_NM
        from .attitude import orbital_frame, quat_from_matrix
        plant = self.plant
        T = plant.orbital_period_s
        ts = np.linspace(0.0, T, 721)[:-1]
        one = EnvironmentModel(**{**self.__dict__, "aero_moment": np.ones((1, 3)),
                                  "solar_moment": np.ones((1, 3))})
        rows = slice(0, 1) if plant.trajectory is None else slice(None)
        peak_a = np.zeros(3)
        peak_s = np.zeros(3)
        for t in ts:
            r, v = orbit_state(plant, t)
            r, v = r[rows], v[rows]
            qh = quat_from_matrix(np.transpose(orbital_frame(r, v), (0, 2, 1)))
            peak_a = np.maximum(peak_a, np.abs(one._aero_physical(t, r, qh, v)))
            peak_s = np.maximum(peak_s, np.abs(one._solar_physical(t, r, qh)))
        with np.errstate(divide="ignore"):
            ka = np.where(peak_a > 0, TABLE1_AERO_NM / peak_a, 0.0)
            ks = np.where(peak_s > 0, TABLE1_SOLAR_NM / peak_s, 0.0)
        if self.aero_model == "physical":
            self.aero_moment = self.aero_moment * ka
        if self.solar_model == "physical":
            self.solar_moment = self.solar_moment * ks
        return peak_a * ka, peak_s * ks

    @classmethod
    def from_parameters(cls, p, plant, seeds):
        """The environment of the runs from the resolved dynamics parameters.

        Draws each run's Table 2 spreads from its seed's "environment.plant" stream and calibrates
        the physical models (`calibrate`).

        Parameters
        ----------
        p : dict
            Resolved dynamics parameters (aerodynamic.*, solar.*, body_magnetism.*, geometry.*).
        plant : sat_dynamics.plant.Plant
            The runs' plant.
        seeds : sequence of int
            One seed per run (N).

        Returns
        -------
        EnvironmentModel
            The model for the N runs.
        """
        n = plant.n_runs
        aero_spread, solar_spread = aero_solar_spreads(p, seeds)
        aero_scale = 1.0 + aero_spread
        solar_scale = 1.0 + solar_spread
        # Table 2 #7/#8 "spreads of the torque components": scale the coefficients per component
        q_aero = 0.5 * p["aerodynamic.density_kg_m3"] * p["aerodynamic.speed_m_s"] ** 2
        model = cls(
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
            aero_model=p["aerodynamic.model"], solar_model=p["solar.model"],
            epoch_utc=p["epoch_utc"],
            atmosphere=(p["aerodynamic.density_kg_m3"], p["aerodynamic.reference_altitude_m"],
                        p["aerodynamic.scale_height_m"], p["aerodynamic.diurnal_amplitude"]),
            cp_direction=np.asarray(p["solar.cp_direction"], dtype=float)
            / np.linalg.norm(p["solar.cp_direction"]),
        )
        if "facets" in (model.aero_model, model.solar_model):
            model.facets = Facets.from_parameters(p)
            if plant.trajectory is not None:
                plant.trajectory.add(("sun", "shadow", "density"), p)
        if model.aero_model == "facets":
            model.aero_moment = aero_scale.copy()
        if model.solar_model == "facets":
            model.solar_moment = solar_scale.copy()
        if model.aero_model == "physical":
            model.aero_moment = aero_scale.copy()
        if model.solar_model == "physical":
            model.solar_moment = solar_scale.copy()
        if "physical" in (model.aero_model, model.solar_model):
            if plant.trajectory is not None:   # the channels the physical models (and calibrate) read
                plant.trajectory.add(("sun", "shadow", "density"), p)
            model.calibrate(p)
        return model

    def evaluate(self, t_s, r_eci, q_body_to_eci):
        """Field and disturbance torques of every run at a tick.

        Parameters
        ----------
        t_s : float
            Sim time of the tick [s].
        r_eci : ndarray, shape (N, 3)
            True positions in ECI [m].
        q_body_to_eci : ndarray, shape (N, 4)
            True attitudes body -> ECI (x, y, z, w).

        Returns
        -------
        sat_common.records.Environment
            Field [T] and torques [N m] by source, (N, 3) each (paper A eqs. (2), (4)-(6)).
        """
        plant = self.plant
        n = plant.n_runs
        B_eci = magnetic_field_eci(plant, t_s, r_eci)
        B_body = quat_rotate_inverse(q_body_to_eci, B_eci).reshape(n, 3)
        r_body = quat_rotate_inverse(q_body_to_eci, r_eci).reshape(n, 3)
        gg = gravity_gradient_torque(r_body, plant.inertia, plant.mu)
        zero = np.zeros((n, 3))
        bm = (body_magnetism_torque(self.residual_dipole, self.induced, B_body)
              if self.body_magnetism else zero)
        if self.aero and self.aero_model == "physical":
            aero = self._aero_physical(t_s, np.asarray(r_eci, dtype=float), q_body_to_eci,
                                       orbit_state(plant, t_s)[1])
        elif self.aero and self.aero_model == "facets":
            aero = self._aero_facets(t_s, np.asarray(r_eci, dtype=float), q_body_to_eci,
                                     orbit_state(plant, t_s)[1])
        else:
            aero = (coefficient_torque(self.aero_moment, self.aero_force, self.cm_offset, self.area,
                                       self.length, np.full(n, self.aero_pressure)) if self.aero else zero)
        if self.solar and self.solar_model == "physical":
            solar = self._solar_physical(t_s, np.asarray(r_eci, dtype=float), q_body_to_eci)
        elif self.solar and self.solar_model == "facets":
            solar = self._solar_facets(t_s, np.asarray(r_eci, dtype=float), q_body_to_eci)
        else:
            solar = (coefficient_torque(self.solar_moment, self.solar_force, self.cm_offset, self.area,
                                        self.length, np.full(n, self.solar_pressure)) if self.solar else zero)
        held = bm + aero + solar
        if not plant.gravity_gradient:
            gg = zero
        return Environment(field_eci=B_eci, field_body=B_body, gravity_gradient=gg,
                           body_magnetism=bm, aerodynamic=aero, solar_pressure=solar,
                           held=held, total=held + gg)
