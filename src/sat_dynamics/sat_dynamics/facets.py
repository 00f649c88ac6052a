"""Faceted spacecraft: aerodynamic and solar-radiation-pressure forces and torques from flat
plates, the way Basilisk's facetDragDynamicEffector and facetSRPDynamicEffector model them.

Each facet i is a one-sided flat plate: area A_i [m^2], outward unit normal n_i (body axes),
centre of pressure r_i (body axes, from the centre of mass) [m], drag coefficient Cd_i and the
optical coefficients rho_s (specular), rho_d (diffuse), rho_a = 1 - rho_s - rho_d (absorbed).
A plate acts only on the side its normal points to; self-shadowing and shading of one plate by
another are not modelled (as in Basilisk).

Aerodynamic (free-molecular flat plate, Basilisk's facet drag)
    v = v_rel, the spacecraft's velocity relative to the co-rotating atmosphere in body axes
    (the air moves past the spacecraft along -v), v_hat = v / |v|. A plate is wetted when
    cos(theta_i) = n_i . v_hat > 0 (it faces the ram direction). Then
        F_i = -1/2 rho |v|^2 Cd_i A_i cos(theta_i) v_hat,   T_i = r_i x F_i.

Solar radiation pressure (flat plate, Montenbruck & Gill, *Satellite Orbits*, sec. 3.4; Basilisk's
facet SRP)
    s = unit vector from the spacecraft to the Sun in body axes. A plate is lit when
    cos(theta_i) = n_i . s > 0. Then
        F_i = -P A_i cos(theta_i) [ (1 - rho_s) s + 2 (rho_s cos(theta_i) + rho_d / 3) n_i ],
        T_i = r_i x F_i,
    with P = P_1AU (1 AU / d)^2 * lit_fraction the light pressure at the spacecraft.

Forces and torques are vectorised over N runs (leading axis) for one facet set (F plates), in a
numba kernel; SI units throughout.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .kernels import JIT

SOLAR_PRESSURE_1AU_N_M2 = 4.56e-6    # solar flux 1361 W/m^2 / c, at 1 AU
AU_M = 1.495978707e11                 # IAU 2012 astronomical unit
@njit(**JIT)
def _add_plate_load(center, i, gx, gy, gz, fx, fy, fz, tx, ty, tz):
    """Add plate i's force g [N] and its moment r_i x g [N m] about the centre of mass to the
    running sums (the aerodynamic and the solar-pressure kernels share it)."""
    rx, ry, rz = center[i, 0], center[i, 1], center[i, 2]
    return (fx + gx, fy + gy, fz + gz,
            tx + (ry * gz - rz * gy), ty + (rz * gx - rx * gz), tz + (rx * gy - ry * gx))


@njit(**JIT)
def aero_plate_loads(vx, vy, vz, rho, area, normal, center, cd):
    """Aerodynamic force and torque of the plates on one spacecraft (the module docstring's
    model; the batch kernel and the compiled tick loop of sat_sim call it).

    Parameters
    ----------
    vx, vy, vz : float
        Flow velocity relative to the spacecraft, body axes [m/s].
    rho : float
        Atmospheric density [kg/m^3].
    area : ndarray, shape (P,)
        Plate areas [m^2].
    normal : ndarray, shape (P, 3)
        Outward unit normals, body axes.
    center : ndarray, shape (P, 3)
        Centres of pressure from the centre of mass, body axes [m].
    cd : ndarray, shape (P,)
        Drag coefficient per plate.

    Returns
    -------
    tuple of float
        (fx, fy, fz) [N] and (tx, ty, tz) [N m], body axes.
    """
    speed = np.sqrt(vx * vx + vy * vy + vz * vz)
    fx = fy = fz = 0.0
    tx = ty = tz = 0.0
    if speed > 1e-12:
        ux, uy, uz = vx / speed, vy / speed, vz / speed
        q = 0.5 * rho * speed * speed
        for i in range(area.shape[0]):
            c = normal[i, 0] * ux + normal[i, 1] * uy + normal[i, 2] * uz
            if c > 0.0:
                w = -q * cd[i] * area[i] * c
                gx, gy, gz = w * ux, w * uy, w * uz
                fx, fy, fz, tx, ty, tz = _add_plate_load(center, i, gx, gy, gz,
                                                         fx, fy, fz, tx, ty, tz)
    return fx, fy, fz, tx, ty, tz


@njit(**JIT)
def _aero_kernel(v, rho, area, normal, center, cd, out_t, out_f):
    for k in range(v.shape[0]):
        (out_f[k, 0], out_f[k, 1], out_f[k, 2],
         out_t[k, 0], out_t[k, 1], out_t[k, 2]) = aero_plate_loads(v[k, 0], v[k, 1], v[k, 2], rho[k],
                                                                   area, normal, center, cd)


@njit(**JIT)
def srp_plate_loads(sx, sy, sz, pressure, area, normal, center, spec, diff):
    """Solar-pressure force and torque of the plates on one spacecraft (the module docstring's
    model; the batch kernel and the compiled tick loop of sat_sim call it).

    Parameters
    ----------
    sx, sy, sz : float
        Direction to the Sun, body axes (normalised here).
    pressure : float
        Light pressure including the lit fraction [N/m^2].
    area : ndarray, shape (P,)
        Plate areas [m^2].
    normal : ndarray, shape (P, 3)
        Outward unit normals, body axes.
    center : ndarray, shape (P, 3)
        Centres of pressure from the centre of mass, body axes [m].
    spec, diff : ndarray, shape (P,)
        Specular and diffuse reflectivities per plate.

    Returns
    -------
    tuple of float
        (fx, fy, fz) [N] and (tx, ty, tz) [N m], body axes.
    """
    sn = np.sqrt(sx * sx + sy * sy + sz * sz)
    fx = fy = fz = 0.0
    tx = ty = tz = 0.0
    if sn > 0.0 and pressure > 0.0:
        sx, sy, sz = sx / sn, sy / sn, sz / sn
        for i in range(area.shape[0]):
            nx, ny, nz = normal[i, 0], normal[i, 1], normal[i, 2]
            c = nx * sx + ny * sy + nz * sz
            if c > 0.0:
                pa = -pressure * area[i] * c
                a_s = pa * (1.0 - spec[i])
                a_n = pa * 2.0 * (spec[i] * c + diff[i] / 3.0)
                gx, gy, gz = a_s * sx + a_n * nx, a_s * sy + a_n * ny, a_s * sz + a_n * nz
                fx, fy, fz, tx, ty, tz = _add_plate_load(center, i, gx, gy, gz,
                                                         fx, fy, fz, tx, ty, tz)
    return fx, fy, fz, tx, ty, tz


@njit(**JIT)
def _srp_kernel(s, pressure, area, normal, center, spec, diff, out_t, out_f):
    for k in range(s.shape[0]):
        (out_f[k, 0], out_f[k, 1], out_f[k, 2],
         out_t[k, 0], out_t[k, 1], out_t[k, 2]) = srp_plate_loads(s[k, 0], s[k, 1], s[k, 2],
                                                                  pressure[k], area, normal, center,
                                                                  spec, diff)


def _runs(a, n=None):
    a = np.asarray(a, dtype=np.float64)
    return np.ascontiguousarray(a.reshape(-1, 3) if n is None else np.broadcast_to(a.reshape(-1), (n,)))


def aerodynamic_force_torque(facets, v_rel_body_m_s, density_kg_m3):
    """Aerodynamic force and torque about the centre of mass of every run.

    Parameters
    ----------
    facets : sat_dynamics.geometry.Facets
    v_rel_body_m_s : array_like (N, 3)
        Spacecraft velocity relative to the atmosphere in body axes [m/s] (e.g. environment
        ``flow_body``); the air flows past the spacecraft along -v_rel.
    density_kg_m3 : float or array_like (N,)

    Returns
    -------
    torque_N_m, force_N : ndarray (N, 3) each, body axes.
    """
    v = _runs(v_rel_body_m_s)
    rho = _runs(density_kg_m3, v.shape[0])
    t = np.empty_like(v)
    f = np.empty_like(v)
    _aero_kernel(v, rho, facets.areas_m2, facets.normals, facets.centers_m, facets.drag_coefficient, t, f)
    return t, f


def solar_pressure_N_m2(sun_distance_m, lit_fraction=1.0):
    """Light pressure at the spacecraft: 4.56e-6 N/m^2 (1 AU / d)^2 times the lit fraction.

    Parameters
    ----------
    sun_distance_m : array_like
        Distance spacecraft - Sun [m].
    lit_fraction : array_like, optional
        Visible fraction of the solar disc (0 umbra, 1 full sunlight, between in penumbra).

    Returns
    -------
    ndarray or float
        Pressure [N/m^2].
    """
    d = np.asarray(sun_distance_m, dtype=np.float64)
    return SOLAR_PRESSURE_1AU_N_M2 * (AU_M / d) ** 2 * np.asarray(lit_fraction, dtype=np.float64)


def solar_force_torque(facets, sun_body, pressure_N_m2):
    """Solar-radiation-pressure force and torque about the centre of mass of every run.

    Parameters
    ----------
    facets : sat_dynamics.geometry.Facets
    sun_body : array_like (N, 3)
        Direction from the spacecraft to the Sun in body axes (normalised here).
    pressure_N_m2 : float or array_like (N,)
        Light pressure including the lit fraction (:func:`solar_pressure_N_m2`).

    Returns
    -------
    torque_N_m, force_N : ndarray (N, 3) each, body axes.
    """
    s = _runs(sun_body)
    p = _runs(pressure_N_m2, s.shape[0])
    t = np.empty_like(s)
    f = np.empty_like(s)
    _srp_kernel(s, p, facets.areas_m2, facets.normals, facets.centers_m, facets.specular,
                facets.diffuse, t, f)
    return t, f
