"""The Sun's position from the epoch and the conical Earth shadow with penumbra (issue 14, item 5).

The real-world counterparts of the papers' `environment.sun_direction_eci` (a fixed direction) and
`environment.sunlit` (a cylinder switch), which stay untouched.

- `sun_position_gcrs_m`: geocentric position of the Sun in the GCRS [m] from the TT Julian date,
  with ERFA's ``epv00`` (the simplified VSOP2000 of the IAU SOFA/ERFA library; the Sun-Earth
  vector to ~4 km 1900-2100) and the annual aberration (~20.5 arcsec, ~0.0057 deg). The Sun's own
  light-time displacement (barycentric speed ~13 m/s x 499 s ~ 6 km, ~3e-6 deg) is neglected;
  TT is used for TDB (|TDB - TT| < 2 ms, the Sun moves 4e-5 arcsec/ms).
- `sun_position_gcrs_m_interpolated`: the same position from ``sun_position_gcrs_m`` at whole TT
  hours, interpolated by the 8-point Lagrange formula: ~300 times fewer ERFA calls for a
  trajectory table, within 1 m of the direct evaluation (5e-9 arcsec), a deterministic function of
  the time alone (the nodes are fixed hours of TT, not chosen from the request).
- `illuminated_fraction`: the fraction of the Sun's disc seen from the satellite past the Earth's
  limb, by the overlap of the two apparent discs (Montenbruck & Gill, *Satellite Orbits*, 2000,
  sec. 3.4.2): 1 in full sun, 0 in the umbra, between in the penumbra, 1 - b^2/a^2
  in the annular (antumbra) case.
"""
import math

import erfa
import numpy as np
from numba import njit

from .kernels import JIT

AU_M = erfa.DAU
"""Astronomical unit [m] (IAU 2012)."""

EARTH_RADIUS_M = 6378137.0
"""WGS-84 equatorial radius [m], the default shadow-casting sphere."""

SUN_RADIUS_M = 696000e3
"""Solar radius [m] (696 000 km, the value Montenbruck & Gill use)."""

_C_AU_PER_DAY = erfa.CMPS * erfa.DAYSEC / erfa.DAU


def sun_position_gcrs_m(jd_tt1, jd_tt2=0.0, aberration=True):
    """Geocentric position of the Sun in the GCRS (the ICRS axes, ~ J2000 mean equator to 23 mas).

    Parameters
    ----------
    jd_tt1, jd_tt2 : float or array_like, broadcastable to (M,)
        Terrestrial Time as a two-part Julian date (erfa convention, jd = jd_tt1 + jd_tt2, e.g.
        2451545.0 and a fraction of a day).
    aberration : bool
        True (default): the apparent direction seen from the geocentre, with the annual
        aberration (what `astropy.coordinates.get_sun` returns); False: the geometric one.

    Returns
    -------
    ndarray, shape (M, 3) (or (3,) for scalar times)
        Sun position [m]; its norm is the geometric Earth-Sun distance.
    """
    t1 = np.asarray(jd_tt1, dtype=float)
    t2 = np.asarray(jd_tt2, dtype=float)
    pvh, pvb = erfa.epv00(t1, t2)                 # Earth heliocentric / barycentric, au, au/day
    p = pvh["p"]
    dist_au = np.sqrt(np.sum(p * p, axis=-1))
    towards_sun = -p / dist_au[..., None]
    if aberration:
        v = pvb["v"] / _C_AU_PER_DAY              # observer's barycentric velocity / c
        bm1 = np.sqrt(1.0 - np.sum(v * v, axis=-1))
        towards_sun = erfa.ab(towards_sun, v, dist_au, bm1)
    return towards_sun * (dist_au * AU_M)[..., None]


_LAGRANGE_OFFSETS = np.arange(-3, 5)
"""Node offsets [h] of the 8-point Lagrange interpolation about the hour before t."""

_J2000_JD = 2451545.0


def sun_position_gcrs_m_interpolated(jd_tt1, jd_tt2=0.0, aberration=True):
    """`sun_position_gcrs_m` evaluated at whole hours of TT and interpolated to the given times.

    Why: ERFA's epv00 costs ~38 us a call; a trajectory table asks for the Sun every few seconds
    although it moves 0.04 deg an hour. Nodes at whole TT hours (counted from J2000) and the
    degree-7 Lagrange polynomial through the 4 hours before and the 4 after each time give the
    direct value to < 1 m of 1.5e11 m (the largest term left, the Earth's monthly wobble about
    the Earth-Moon barycentre, 4,700 km at 2.7e-6 rad/s, contributes ~1e-12 m; the annual motion
    and aberration less), checked in tests/unit/sat_dynamics/test_sun.py. The result depends only
    on the time, not on which other times are asked for, so tables built over any node set agree.

    Parameters
    ----------
    jd_tt1, jd_tt2 : float or array_like, broadcastable to (M,)
        Terrestrial Time as a two-part Julian date (erfa convention).
    aberration : bool
        As in `sun_position_gcrs_m`.

    Returns
    -------
    ndarray, shape (M, 3) (or (3,) for scalar times)
        Sun position, GCRS [m].
    """
    t1, t2 = np.broadcast_arrays(np.asarray(jd_tt1, dtype=float), np.asarray(jd_tt2, dtype=float))
    shape = t1.shape
    d = t1.ravel() - _J2000_JD
    day = np.floor(d)
    hours = ((d - day) + t2.ravel()) * 24.0                   # hours after the whole day, exact to ~1e-14 h
    whole = np.floor(hours)
    s = hours - whole                                         # in [0, 1): position in the hour
    node = (day * 24.0 + whole).astype(np.int64)[:, None] + _LAGRANGE_OFFSETS   # (M, 8) absolute hours
    uniq, inv = np.unique(node, return_inverse=True)
    vals = sun_position_gcrs_m(_J2000_JD + np.floor_divide(uniq, 24).astype(float),
                               np.mod(uniq, 24).astype(float) / 24.0, aberration)
    x = s[:, None] - _LAGRANGE_OFFSETS                        # (M, 8) distance to each node [h]
    w = np.empty_like(x)
    for j in range(_LAGRANGE_OFFSETS.size):                   # l_j(s) = prod_{k != j} (s - k) / (j - k)
        num = np.prod(np.delete(x, j, axis=1), axis=1)
        den = np.prod(_LAGRANGE_OFFSETS[j] - np.delete(_LAGRANGE_OFFSETS, j))
        w[:, j] = num / den
    out = np.einsum("mj,mjk->mk", w, vals[inv.reshape(node.shape)])
    return out.reshape(shape + (3,))


@njit(**JIT)
def illuminated_fraction_point(rx, ry, rz, sx, sy, sz, earth_radius_m, sun_radius_m):
    """Fraction of the solar disc visible from one satellite position (M&G sec. 3.4.2).

    Parameters
    ----------
    rx, ry, rz : float
        Satellite position, geocentric [m].
    sx, sy, sz : float
        Sun position, geocentric, same frame [m].
    earth_radius_m, sun_radius_m : float
        Radii of the occulting sphere and of the Sun [m].

    Returns
    -------
    float
        nu in [0, 1]: 1 full sun, 0 umbra.
    """
    # satellite -> Sun
    dx = sx - rx
    dy = sy - ry
    dz = sz - rz
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    r = math.sqrt(rx * rx + ry * ry + rz * rz)
    if r <= earth_radius_m:
        return 0.0
    a = math.asin(min(1.0, sun_radius_m / d))     # apparent radius of the Sun
    b = math.asin(earth_radius_m / r)             # apparent radius of the Earth
    # apparent separation of the centres: angle between -r and (s - r)
    cc = -(rx * dx + ry * dy + rz * dz) / (r * d)
    c = math.acos(max(-1.0, min(1.0, cc)))
    if c >= a + b:
        return 1.0
    if c <= b - a:
        return 0.0
    if c <= a - b:                                # Earth disc inside the Sun's (annular)
        return 1.0 - (b * b) / (a * a)
    x = (c * c + a * a - b * b) / (2.0 * c)
    y = math.sqrt(max(0.0, a * a - x * x))
    area = (a * a * math.acos(max(-1.0, min(1.0, x / a)))
            + b * b * math.acos(max(-1.0, min(1.0, (c - x) / b))) - c * y)
    return 1.0 - area / (math.pi * a * a)


@njit(**JIT)
def _illuminated_batch(r_sat, r_sun, earth_radius_m, sun_radius_m, out):
    for i in range(r_sat.shape[0]):
        out[i] = illuminated_fraction_point(r_sat[i, 0], r_sat[i, 1], r_sat[i, 2],
                                            r_sun[i, 0], r_sun[i, 1], r_sun[i, 2],
                                            earth_radius_m, sun_radius_m)


def illuminated_fraction(r_sat_m, r_sun_m, earth_radius_m=EARTH_RADIUS_M, sun_radius_m=SUN_RADIUS_M):
    """Fraction of the Sun's disc visible from each satellite position: conical shadow with
    penumbra by the apparent-disc overlap (Montenbruck & Gill, *Satellite Orbits*, sec. 3.4.2).

    Parameters
    ----------
    r_sat_m : array_like, shape (M, 3) or (3,)
        Satellite positions, geocentric [m].
    r_sun_m : array_like, shape (M, 3) or (3,)
        Sun positions, geocentric, same frame and times [m] (broadcast against r_sat_m).
    earth_radius_m : float
        Radius of the shadow-casting sphere [m] (default WGS-84 equatorial).
    sun_radius_m : float
        Solar radius [m].

    Returns
    -------
    ndarray, shape (M,) (or float for one position)
        nu: 1 in full sun, 0 in the umbra, in between in the penumbra.

    Raises
    ------
    ValueError
        One line, for a position inside the Earth or badly shaped input.
    """
    rs = np.asarray(r_sat_m, dtype=float)
    su = np.asarray(r_sun_m, dtype=float)
    single = rs.ndim == 1 and su.ndim == 1
    try:
        rs2, su2 = np.broadcast_arrays(np.atleast_2d(rs), np.atleast_2d(su))
    except ValueError:
        raise ValueError(f"satellite positions {rs.shape} and Sun positions {su.shape} "
                         "do not broadcast") from None
    if rs2.ndim != 2 or rs2.shape[1] != 3:
        raise ValueError(f"positions must have shape (M, 3), got {rs.shape}")
    rs2 = np.ascontiguousarray(rs2)
    su2 = np.ascontiguousarray(su2)
    if np.any(np.linalg.norm(rs2, axis=1) <= earth_radius_m):
        raise ValueError("a satellite position is inside the Earth (|r| <= earth_radius_m)")
    out = np.empty(rs2.shape[0])
    _illuminated_batch(rs2, su2, float(earth_radius_m), float(sun_radius_m), out)
    return float(out[0]) if single else out
