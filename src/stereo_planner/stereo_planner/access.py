"""Passes of the spacecraft over a target and their access constraints (issue 17, item 2).

A target is *accessible* at time t when, on the propagated orbit (`ephemeris.OrbitEphemeris`) and
with the epoch's Earth rotation:

* the spacecraft's elevation above the target's local horizon (the ellipsoid normal) is at least
  ``min_elevation_rad``;
* the look angle (off-nadir angle of the line of sight at the spacecraft, from the geocentric
  nadir -r/|r|, the -Z axis of the orbital frame) is at most ``max_off_nadir_rad``.

A pass is a maximal interval of access; it is kept when the Sun's elevation at the target at the
pass's time of closest approach (largest elevation) is at least ``min_sun_elevation_rad``. The
Sun is `sat_dynamics.sun.sun_position_gcrs_m` (ERFA epv00 with aberration) rotated into the ITRS.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from sat_dynamics.sun import sun_position_gcrs_m

from .ellipsoid import enu_basis
from .errors import StereoInputError

__all__ = ["AccessConstraints", "Pass", "NoPassError", "find_passes", "pass_search_samples",
           "look_geometry", "sun_elevation_azimuth"]


class NoPassError(StereoInputError):
    """No pass of the target in the time window meets the access constraints."""


def _angle(name, value, lo_deg, hi_deg):
    v = float(value)
    if math.isnan(v) or not math.radians(lo_deg) <= v <= math.radians(hi_deg):
        raise StereoInputError(f"{name} must be in [{lo_deg:g}, {hi_deg:g}] deg (got {math.degrees(v):g} deg)")
    return v


@dataclass(frozen=True)
class AccessConstraints:
    """Access constraints [rad]; see the module docstring.

    Defaults: elevation >= 10 deg, look angle <= 40 deg (the project's look cone, the Fig. 1
    criterion B-16 (b)), Sun elevation at the target >= 10 deg (daylight imaging).

    Parameters
    ----------
    min_elevation_rad : float, optional
        Least elevation of the spacecraft seen from the target [rad], in [0, 90] deg.
    max_off_nadir_rad : float, optional
        Largest look (off-nadir) angle at the spacecraft [rad], in [0, 90] deg.
    min_sun_elevation_rad : float, optional
        Least Sun elevation at the target [rad], in [-90, 90] deg.
    """

    min_elevation_rad: float = math.radians(10.0)
    max_off_nadir_rad: float = math.radians(40.0)
    min_sun_elevation_rad: float = math.radians(10.0)

    def __post_init__(self):
        _angle("min_elevation", self.min_elevation_rad, 0.0, 90.0)
        _angle("max_off_nadir", self.max_off_nadir_rad, 0.0, 90.0)
        _angle("min_sun_elevation", self.min_sun_elevation_rad, -90.0, 90.0)


@dataclass(frozen=True)
class Pass:
    """One pass of the spacecraft over a target (times in s after the epoch, angles in rad).

    Parameters
    ----------
    t_start_s : float
        Access begins [s after the epoch].
    t_end_s : float
        Access ends [s after the epoch].
    t_closest_s : float
        Time of the largest elevation (closest approach) [s after the epoch].
    max_elevation_rad : float
        Largest elevation of the spacecraft seen from the target [rad].
    min_off_nadir_rad : float
        Look angle at `t_closest_s` [rad].
    sun_elevation_rad : float
        Sun elevation at the target at `t_closest_s` [rad].
    sun_azimuth_rad : float
        Sun azimuth at the target, clockwise from north [rad].
    descending : bool
        The spacecraft moves south (ITRS z velocity < 0).
    target_left : bool
        The target is to the left of the flight direction.
    """

    t_start_s: float            #: access begins
    t_end_s: float              #: access ends
    t_closest_s: float          #: largest elevation (time of closest approach)
    max_elevation_rad: float
    min_off_nadir_rad: float    #: look angle at t_closest_s
    sun_elevation_rad: float    #: at the target at t_closest_s
    sun_azimuth_rad: float      #: clockwise from north
    descending: bool            #: the spacecraft moves south (ITRS z velocity < 0)
    target_left: bool           #: target to the left of the flight direction

    @property
    def duration_s(self) -> float:
        return self.t_end_s - self.t_start_s


def look_geometry(r_sc_itrs_m, target_itrs_m, lat_rad, lon_rad):
    """Elevation of the spacecraft at the target and look angle at the spacecraft.

    Parameters
    ----------
    r_sc_itrs_m : array_like, shape (M, 3)
        Spacecraft positions, ITRS [m].
    target_itrs_m : array_like, shape (3,) or (M, 3)
        Target position(s), ITRS [m].
    lat_rad, lon_rad : float or array_like
        Geodetic latitude and longitude of the target(s) [rad] (for the local vertical).

    Returns
    -------
    elevation_rad, off_nadir_rad : ndarray, shape (M,)
    """
    r = np.reshape(r_sc_itrs_m, (-1, 3))
    rho = r - np.asarray(target_itrs_m, dtype=float)            # target -> spacecraft
    rng = np.linalg.norm(rho, axis=-1)
    _, _, up = enu_basis(lat_rad, lon_rad)
    el = np.arcsin(np.clip(np.sum(rho * up, -1) / rng, -1.0, 1.0))
    off = np.arccos(np.clip(np.sum(rho * r, -1) / (rng * np.linalg.norm(r, axis=-1)), -1.0, 1.0))
    return el, off


def sun_elevation_azimuth(ephemeris, t_s, target_itrs_m, lat_rad, lon_rad):
    """Elevation and azimuth (clockwise from north) of the Sun at a target.

    Parameters
    ----------
    ephemeris : OrbitEphemeris
        Its epoch (TT for the Sun) and Earth rotation are used.
    t_s : array_like, shape (M,)
        Times [s after the epoch].
    target_itrs_m : array_like, shape (3,)
        Target, ITRS [m].
    lat_rad, lon_rad : float
        Geodetic latitude and longitude of the target [rad] (its local vertical).

    Returns
    -------
    elevation_rad, azimuth_rad : ndarray, shape (M,)
        Azimuth in [0, 2 pi).
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    tt1, tt2 = ephemeris.epoch.jd_tt(t)
    s_gcrs = np.reshape(sun_position_gcrs_m(tt1, tt2), (-1, 3))
    s_itrs = np.einsum("mij,mj->mi", ephemeris.gcrs_to_itrs(t), s_gcrs)
    d = s_itrs - np.asarray(target_itrs_m, dtype=float)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    e, n, u = enu_basis(lat_rad, lon_rad)
    el = np.arcsin(np.clip(np.sum(d * u, -1), -1.0, 1.0))
    az = np.arctan2(np.sum(d * e, -1), np.sum(d * n, -1)) % (2 * math.pi)
    return el, az


def pass_search_samples(ephemeris, t_start_s=None, t_end_s=None, search_step_s=5.0):
    """The scan of :func:`find_passes` (times and ITRS positions), computed once for many targets.

    Parameters
    ----------
    ephemeris : OrbitEphemeris
        Sampled orbit and epoch.
    t_start_s, t_end_s : float, optional
        Window [s after the epoch]; default the ephemeris window.
    search_step_s : float, optional
        Scan step [s].

    Returns
    -------
    t_s : ndarray, shape (N,)
    r_itrs_m : ndarray, shape (N, 3)
    """
    t0 = ephemeris.t_start_s if t_start_s is None else max(float(t_start_s), ephemeris.t_start_s)
    t1 = ephemeris.t_end_s if t_end_s is None else min(float(t_end_s), ephemeris.t_end_s)
    if not t1 > t0:
        raise StereoInputError(f"empty time window {t0:.1f}..{t1:.1f} s")
    ts = np.linspace(t0, t1, int(math.ceil((t1 - t0) / search_step_s)) + 1)
    return ts, ephemeris.state_itrs(ts)[0]


def find_passes(ephemeris, target_itrs_m, lat_rad, lon_rad, constraints=AccessConstraints(),
                t_start_s=None, t_end_s=None, search_step_s=5.0, raise_if_none=True,
                samples=None):
    """Passes over a target in a time window (see the module docstring).

    The access function is scanned every `search_step_s` on the interpolated orbit; the edges are
    found to 1 ms by root finding and the time of closest approach by a bounded minimisation.

    Parameters
    ----------
    ephemeris : OrbitEphemeris
        Sampled orbit and epoch.
    target_itrs_m : array_like, shape (3,)
        Target, ITRS [m].
    lat_rad, lon_rad : float
        Its geodetic latitude and longitude [rad].
    constraints : AccessConstraints, optional
        Elevation, look-angle and Sun constraints.
    t_start_s, t_end_s : float, optional
        Window [s after the epoch]; default the ephemeris window.
    search_step_s : float, optional
        Scan step [s]; passes shorter than it can be missed.
    raise_if_none : bool, optional
        Raise :class:`NoPassError` when no pass qualifies (default), else return [].
    samples : tuple, optional
        `pass_search_samples` of the window (then `t_start_s`, `t_end_s`, `search_step_s` are
        taken from it).

    Returns
    -------
    list of Pass
        In time order.
    """
    ts, r_scan = samples if samples is not None else pass_search_samples(
        ephemeris, t_start_s, t_end_s, search_step_s)
    t0, t1, n = float(ts[0]), float(ts[-1]), ts.size
    g = np.asarray(target_itrs_m, dtype=float)
    c = constraints

    def margin_at(r):
        el, off = look_geometry(r, g, lat_rad, lon_rad)
        return np.minimum(el - c.min_elevation_rad, c.max_off_nadir_rad - off)

    def margin(t):
        return margin_at(ephemeris.state_itrs(t)[0])

    f = margin_at(r_scan)
    inside = f >= 0.0
    d = np.diff(inside.astype(np.int8))
    starts = ([0] if inside[0] else []) + list(np.flatnonzero(d == 1) + 1)
    ends = list(np.flatnonzero(d == -1)) + ([n - 1] if inside[-1] else [])
    scalar = lambda t: float(margin(np.array([t]))[0])  # noqa: E731
    out, n_geom, best_sun = [], 0, -math.inf
    for ks, ke in zip(starts, ends):
        a = ts[ks] if ks == 0 else brentq(scalar, ts[ks - 1], ts[ks], xtol=1e-3)
        b = ts[ke] if ke == n - 1 else brentq(scalar, ts[ke], ts[ke + 1], xtol=1e-3)
        if b - a <= 0.0:
            continue
        n_geom += 1

        def neg_el(t):
            return -float(look_geometry(ephemeris.state_itrs(np.array([t]))[0], g, lat_rad, lon_rad)[0][0])
        tc = float(minimize_scalar(neg_el, bounds=(a, b), method="bounded",
                                   options={"xatol": 1e-3}).x)
        r, v = ephemeris.state_itrs(np.array([tc]))
        el, off = look_geometry(r, g, lat_rad, lon_rad)
        s_el, s_az = sun_elevation_azimuth(ephemeris, tc, g, lat_rad, lon_rad)
        best_sun = max(best_sun, float(s_el[0]))
        if s_el[0] < c.min_sun_elevation_rad:
            continue
        left = float(np.dot(np.cross(r[0], v[0]), g - r[0])) > 0.0   # r x v points left
        out.append(Pass(float(a), float(b), tc, float(el[0]), float(off[0]), float(s_el[0]),
                        float(s_az[0]), bool(v[0, 2] < 0.0), left))
    if not out and raise_if_none:
        if n_geom == 0:
            raise NoPassError(
                f"no pass of the target in the window {t0:.0f}..{t1:.0f} s with elevation >= "
                f"{math.degrees(c.min_elevation_rad):g} deg and look angle <= "
                f"{math.degrees(c.max_off_nadir_rad):g} deg")
        raise NoPassError(
            f"no pass of the target in the window {t0:.0f}..{t1:.0f} s in daylight: {n_geom} "
            f"geometric pass(es), Sun elevation at most {math.degrees(best_sun):.1f} deg < "
            f"{math.degrees(c.min_sun_elevation_rad):g} deg")
    return out
