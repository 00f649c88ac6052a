"""WGS-84 targets and strips for the stereo planner on the real geometry (issue 17, item 1).

ROS-agnostic numpy. Radians and metres inside; degrees only in :meth:`GroundStrip.from_degrees`
and in error messages.

* Geodetic <-> Earth-fixed (ITRS) conversion: `sat_dynamics.atmosphere.ecef_from_geodetic` and
  `geodetic_from_ecef` (Heikkinen's closed form), checked in the tests against ERFA's
  ``gd2gc``/``gc2gd`` and pyproj.
* A strip is a **geodesic** on the ellipsoid through its centre with a given azimuth (clockwise from
  north) and length, at the centre's ellipsoidal height; it can also be given by its two ends
  (the geodesic between them). Its m = floor(L / 100 m) line centres are at the geodesic distances
  ``s_n = (n - (m + 1) / 2) * 100 m`` from the centre (symmetric, so the strip reversed has the same
  lines). The geodesics are Vincenty's direct and inverse solutions (T. Vincenty, Survey Review
  XXIII, 176, 1975; sub-millimetre for the lengths here), checked against pyproj.Geod.
* :func:`ray_ellipsoid_intersection`: the near intersection of rays with the surface of constant
  ellipsoidal height (the ray cast of the verification and of the footprints; the planner itself
  never casts rays).
* ``earth_model="sphere"``: the paper's spherical Earth (radius R_Z = 6371 km, geocentric latitude
  = the given latitude, great circles); kept as a selectable model and as a negative control.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sat_dynamics.atmosphere import (WGS84_A_M, WGS84_B_M, WGS84_F, ecef_from_geodetic,
                                     geodetic_from_ecef)

from .constants import EARTH_RADIUS_M, LINE_SPACING_M
from .errors import StereoInputError

__all__ = ["TargetError", "GroundStrip", "geodetic_to_ecef", "ecef_to_geodetic", "enu_basis",
           "geodesic_direct", "geodesic_inverse", "ray_ellipsoid_intersection",
           "EARTH_MODELS", "MIN_HEIGHT_M", "MAX_HEIGHT_M"]

EARTH_MODELS = ("wgs84", "sphere")
#: Accepted range of target heights above the ellipsoid [m] (Dead Sea shore to above Everest).
MIN_HEIGHT_M = -500.0
MAX_HEIGHT_M = 9000.0


class TargetError(StereoInputError):
    """A target or strip outside its valid range (latitude, longitude, height, azimuth, length)."""


def geodetic_to_ecef(lat_rad, lon_rad, h_m=0.0):
    """WGS-84 geodetic coordinates -> Earth-fixed position.

    Parameters
    ----------
    lat_rad, lon_rad : array_like, shape (M,)
        Geodetic latitude and longitude [rad].
    h_m : array_like, shape (M,), optional
        Height above the ellipsoid [m].

    Returns
    -------
    ndarray, shape (M, 3)
        ITRS position [m].
    """
    lat, lon, h = np.broadcast_arrays(np.atleast_1d(lat_rad), np.atleast_1d(lon_rad),
                                      np.atleast_1d(h_m))
    return ecef_from_geodetic(lat, lon, h)


def ecef_to_geodetic(r_m):
    """Earth-fixed position -> WGS-84 geodetic latitude, longitude [rad], height [m].

    Parameters
    ----------
    r_m : array_like, shape (M, 3)
        ITRS positions [m].

    Returns
    -------
    lat_rad, lon_rad, h_m : ndarray, shape (M,)
        Longitude in (-pi, pi].
    """
    lat, lon, h = geodetic_from_ecef(np.reshape(r_m, (-1, 3)))
    return np.atleast_1d(lat), np.atleast_1d(lon), np.atleast_1d(h)


def enu_basis(lat_rad, lon_rad):
    """Local east, north and up (ellipsoid normal) unit vectors in ITRS axes.

    Parameters
    ----------
    lat_rad, lon_rad : array_like, shape (M,)
        Geodetic latitude and longitude [rad] (geocentric ones for the sphere).

    Returns
    -------
    east, north, up : ndarray, shape (M, 3)
    """
    lat, lon = np.broadcast_arrays(np.atleast_1d(lat_rad), np.atleast_1d(lon_rad))
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    east = np.stack([-so, co, np.zeros_like(so)], -1)
    north = np.stack([-sl * co, -sl * so, cl], -1)
    up = np.stack([cl * co, cl * so, sl], -1)
    return east, north, up


def _series_ab(cos2_alpha):
    u2 = cos2_alpha * (WGS84_A_M**2 - WGS84_B_M**2) / WGS84_B_M**2
    a = 1.0 + u2 / 16384.0 * (4096.0 + u2 * (-768.0 + u2 * (320.0 - 175.0 * u2)))
    b = u2 / 1024.0 * (256.0 + u2 * (-128.0 + u2 * (74.0 - 47.0 * u2)))
    return a, b


def _delta_sigma(bb, sin_s, cos_s, cos2sm):
    return bb * sin_s * (cos2sm + bb / 4.0 * (cos_s * (-1.0 + 2.0 * cos2sm**2)
                                              - bb / 6.0 * cos2sm * (-3.0 + 4.0 * sin_s**2)
                                              * (-3.0 + 4.0 * cos2sm**2)))


def geodesic_direct(lat_rad, lon_rad, azimuth_rad, distance_m):
    """Point at a geodesic distance and azimuth from a point on the WGS-84 ellipsoid (Vincenty's
    direct solution); vectorised over `distance_m` (negative distances go backwards).

    Parameters
    ----------
    lat_rad, lon_rad : float
        Start point, geodetic [rad].
    azimuth_rad : float
        Azimuth at the start, clockwise from north [rad].
    distance_m : array_like, shape (M,)
        Geodesic distances [m].

    Returns
    -------
    lat_rad, lon_rad, azimuth_rad : ndarray, shape (M,)
        End points (longitude wrapped to (-pi, pi]) and the forward azimuth there [rad].
    """
    f, b = WGS84_F, WGS84_B_M
    s = np.atleast_1d(np.asarray(distance_m, dtype=float))
    sa1, ca1 = math.sin(azimuth_rad), math.cos(azimuth_rad)
    tu1 = (1.0 - f) * math.tan(lat_rad)
    cu1 = 1.0 / math.sqrt(1.0 + tu1 * tu1)
    su1 = tu1 * cu1
    sigma1 = math.atan2(tu1, ca1)
    sin_alpha = cu1 * sa1
    cos2_alpha = 1.0 - sin_alpha**2
    aa, bb = _series_ab(cos2_alpha)
    sigma = s / (b * aa)
    for _ in range(20):
        cos2sm = np.cos(2.0 * sigma1 + sigma)
        new = s / (b * aa) + _delta_sigma(bb, np.sin(sigma), np.cos(sigma), cos2sm)
        done = np.max(np.abs(new - sigma)) < 1e-14
        sigma = new
        if done:
            break
    ss, cs = np.sin(sigma), np.cos(sigma)
    cos2sm = np.cos(2.0 * sigma1 + sigma)
    tmp = su1 * ss - cu1 * cs * ca1
    lat2 = np.arctan2(su1 * cs + cu1 * ss * ca1, (1.0 - f) * np.sqrt(sin_alpha**2 + tmp**2))
    lam = np.arctan2(ss * sa1, cu1 * cs - su1 * ss * ca1)
    c = f / 16.0 * cos2_alpha * (4.0 + f * (4.0 - 3.0 * cos2_alpha))
    el = lam - (1.0 - c) * f * sin_alpha * (
        sigma + c * ss * (cos2sm + c * cs * (-1.0 + 2.0 * cos2sm**2)))
    lon2 = (lon_rad + el + math.pi) % (2.0 * math.pi) - math.pi
    az2 = np.arctan2(sin_alpha, -tmp)
    return lat2, lon2, az2


def geodesic_inverse(lat1_rad, lon1_rad, lat2_rad, lon2_rad):
    """Geodesic distance and azimuths between two points on the WGS-84 ellipsoid (Vincenty's
    inverse solution; not for nearly antipodal points, which no strip is).

    Parameters
    ----------
    lat1_rad, lon1_rad, lat2_rad, lon2_rad : float
        Geodetic coordinates of the two points [rad].

    Returns
    -------
    distance_m : float
        Geodesic distance [m].
    azimuth1_rad, azimuth2_rad : float
        Forward azimuths at the first and at the second point [rad].
    """
    f, b = WGS84_F, WGS84_B_M
    el = lon2_rad - lon1_rad
    u1 = math.atan((1.0 - f) * math.tan(lat1_rad))
    u2 = math.atan((1.0 - f) * math.tan(lat2_rad))
    su1, cu1, su2, cu2 = math.sin(u1), math.cos(u1), math.sin(u2), math.cos(u2)
    lam = el
    for _ in range(200):
        sl, cl = math.sin(lam), math.cos(lam)
        sin_s = math.hypot(cu2 * sl, cu1 * su2 - su1 * cu2 * cl)
        if sin_s == 0.0:
            return 0.0, 0.0, 0.0
        cos_s = su1 * su2 + cu1 * cu2 * cl
        sigma = math.atan2(sin_s, cos_s)
        sin_alpha = cu1 * cu2 * sl / sin_s
        cos2_alpha = 1.0 - sin_alpha**2
        cos2sm = cos_s - 2.0 * su1 * su2 / cos2_alpha if cos2_alpha != 0.0 else 0.0
        c = f / 16.0 * cos2_alpha * (4.0 + f * (4.0 - 3.0 * cos2_alpha))
        lam_new = el + (1.0 - c) * f * sin_alpha * (
            sigma + c * sin_s * (cos2sm + c * cos_s * (-1.0 + 2.0 * cos2sm**2)))
        if abs(lam_new - lam) < 1e-14:
            lam = lam_new
            break
        lam = lam_new
    else:
        raise TargetError("geodesic between the strip ends did not converge (nearly antipodal ends)")
    sl, cl = math.sin(lam), math.cos(lam)
    aa, bb = _series_ab(cos2_alpha)
    dist = b * aa * (sigma - float(_delta_sigma(bb, sin_s, cos_s, cos2sm)))
    az1 = math.atan2(cu2 * sl, cu1 * su2 - su1 * cu2 * cl)
    az2 = math.atan2(cu1 * sl, -su1 * cu2 + cu1 * su2 * cl)
    return dist, az1, az2


def _sphere_direct(lat_rad, lon_rad, azimuth_rad, distance_m, radius_m):
    d = np.atleast_1d(np.asarray(distance_m, dtype=float)) / radius_m
    sl, cl = math.sin(lat_rad), math.cos(lat_rad)
    lat2 = np.arcsin(sl * np.cos(d) + cl * np.sin(d) * math.cos(azimuth_rad))
    lon2 = lon_rad + np.arctan2(math.sin(azimuth_rad) * np.sin(d) * cl, np.cos(d) - sl * np.sin(lat2))
    return lat2, (lon2 + math.pi) % (2 * math.pi) - math.pi


def _check_range(name, value, lo, hi, unit, hi_open=False):
    v = float(value)
    if not math.isfinite(v):
        raise TargetError(f"{name} must be finite (got {value!r})")
    if v < lo or v > hi or (hi_open and v >= hi):
        raise TargetError(f"{name} = {v:g} {unit} outside [{lo:g}, {hi:g}{')' if hi_open else ']'}")
    return v


def _number(name, value):
    try:
        return float(value)
    except (TypeError, ValueError):
        raise TargetError(f"{name} must be a number (got {value!r})") from None


@dataclass(frozen=True)
class GroundStrip:
    """A strip to image in stereo: a geodesic through its centre (SI units, radians).

    Parameters
    ----------
    latitude_rad, longitude_rad : float
        Geodetic latitude in [-pi/2, pi/2] and longitude in [-pi, 2 pi) of the centre [rad].
    azimuth_rad : float
        Direction of the strip at the centre, clockwise from north [rad] (any value; the planner
        images it in the direction of the ground track unless told otherwise).
    length_m : float
        Length L [m], >= 300 m (3 lines).
    height_m : float
        Ellipsoidal height of the strip [m], in [-500, 9000] m.
    name : str
        Label for products.
    """

    latitude_rad: float
    longitude_rad: float
    azimuth_rad: float
    length_m: float
    height_m: float = 0.0
    name: str = "target"

    def __post_init__(self):
        lat = math.degrees(_number("latitude", self.latitude_rad))
        lon = math.degrees(_number("longitude", self.longitude_rad))
        _check_range("latitude", lat, -90.0, 90.0, "deg")
        _check_range("longitude", lon, -180.0, 360.0, "deg", hi_open=True)
        _check_range("height", _number("height", self.height_m), MIN_HEIGHT_M, MAX_HEIGHT_M, "m")
        az = _number("azimuth", self.azimuth_rad)
        if not math.isfinite(az):
            raise TargetError(f"azimuth must be finite (got {self.azimuth_rad!r})")
        length = _number("strip length", self.length_m)
        if not (math.isfinite(length) and length >= 3 * LINE_SPACING_M):
            raise TargetError(f"strip length must be >= {3 * LINE_SPACING_M:g} m (got {self.length_m!r})")
        if abs(lat) == 90.0:
            raise TargetError("a strip centre at a pole has no azimuth (latitude = +-90 deg)")
        for k, v in (("latitude_rad", self.latitude_rad), ("longitude_rad", self.longitude_rad),
                     ("height_m", self.height_m), ("length_m", length)):
            object.__setattr__(self, k, float(v))
        object.__setattr__(self, "azimuth_rad", az % (2.0 * math.pi))

    @classmethod
    def from_degrees(cls, latitude_deg, longitude_deg, azimuth_deg, length_m, height_m=0.0,
                     name="target"):
        """Strip from its centre in degrees (the user's edge); see the class.

        Parameters
        ----------
        latitude_deg, longitude_deg : float
            Geodetic latitude in [-90, 90] and longitude in [-180, 360) of the centre [deg].
        azimuth_deg : float
            Direction of the strip at the centre, clockwise from north [deg].
        length_m : float
            Length L [m], >= 300 m.
        height_m : float, optional
            Ellipsoidal height of the strip [m].
        name : str, optional
            Label.

        Returns
        -------
        GroundStrip
            The strip, angles converted to radians.
        """
        lat = _check_range("latitude", _number("latitude", latitude_deg), -90.0, 90.0, "deg")
        lon = _check_range("longitude", _number("longitude", longitude_deg), -180.0, 360.0, "deg",
                           hi_open=True)
        return cls(math.radians(lat), math.radians(lon), math.radians(_number("azimuth", azimuth_deg)),
                   length_m, height_m, name)

    @classmethod
    def from_ends(cls, lat1_rad, lon1_rad, lat2_rad, lon2_rad, height_m=0.0, name="target"):
        """Strip from its two ends: the geodesic between them, centre at half its length, azimuth
        at the centre pointing from end 1 to end 2.

        Parameters
        ----------
        lat1_rad, lon1_rad, lat2_rad, lon2_rad : float
            Geodetic coordinates of the ends [rad].
        height_m : float, optional
            Ellipsoidal height of the strip [m].
        name : str, optional
            Label.

        Returns
        -------
        GroundStrip
        """
        for nm, v, lim in (("latitude", lat1_rad, 90.0), ("latitude", lat2_rad, 90.0)):
            _check_range(nm, math.degrees(_number(nm, v)), -lim, lim, "deg")
        for v in (lon1_rad, lon2_rad):
            _check_range("longitude", math.degrees(_number("longitude", v)), -180.0, 360.0, "deg",
                         hi_open=True)
        dist, az1, _ = geodesic_inverse(lat1_rad, lon1_rad, lat2_rad, lon2_rad)
        if not dist >= 3 * LINE_SPACING_M:
            raise TargetError(f"strip ends are {dist:.0f} m apart (need >= {3 * LINE_SPACING_M:g} m)")
        lat_c, lon_c, az_c = geodesic_direct(lat1_rad, lon1_rad, az1, [dist / 2.0])
        return cls(float(lat_c[0]), float(lon_c[0]), float(az_c[0]), dist, height_m, name)

    @property
    def n_lines(self) -> int:
        """Number of lines m = floor(L / 100 m)."""
        return int(math.floor(self.length_m / LINE_SPACING_M + 1e-9))

    def line_offsets_m(self):
        """Signed geodesic distances of the line centres from the strip centre [m], (m,), ascending
        along the azimuth: ``(n - (m + 1) / 2) * 100 m``.

        Returns
        -------
        ndarray, shape (m,)
            Offsets of the line centres n = 1 .. m [m].
        """
        m = self.n_lines
        return (np.arange(1, m + 1) - (m + 1) / 2.0) * LINE_SPACING_M

    def line_geodetic(self, earth_model="wgs84"):
        """Latitude and longitude of the line centres [rad], (m,) each, ascending along the azimuth.

        ``earth_model="sphere"``: great circle on the sphere R_Z, latitudes geocentric.

        Parameters
        ----------
        earth_model : {'wgs84', 'sphere'}, optional
            Geodesic on the WGS84 ellipsoid, or great circle on the sphere of radius R_Z + h.

        Returns
        -------
        lat, lon : ndarray, shape (m,)
            Latitudes and longitudes of the line centres [rad].
        """
        s = self.line_offsets_m()
        if earth_model == "wgs84":
            lat, lon, _ = geodesic_direct(self.latitude_rad, self.longitude_rad, self.azimuth_rad, s)
            return lat, lon
        if earth_model == "sphere":
            return _sphere_direct(self.latitude_rad, self.longitude_rad, self.azimuth_rad, s,
                                  EARTH_RADIUS_M + self.height_m)
        raise StereoInputError(f"earth_model must be one of {', '.join(EARTH_MODELS)} (got {earth_model!r})")

    def line_centres_ecef(self, earth_model="wgs84", line_geodetic=None):
        """Earth-fixed positions of the line centres [m], (m, 3), ascending along the azimuth
        (`line_geodetic`: the result of :meth:`line_geodetic` if already computed).

        Parameters
        ----------
        earth_model : {'wgs84', 'sphere'}, optional
            As in :meth:`line_geodetic`.
        line_geodetic : tuple of ndarray, optional
            (lat, lon) of the line centres [rad], shape (m,) each, if already computed.

        Returns
        -------
        ndarray, shape (m, 3)
            Line centres, Earth-fixed (ITRS) [m].
        """
        lat, lon = self.line_geodetic(earth_model) if line_geodetic is None else line_geodetic
        if earth_model == "wgs84":
            return geodetic_to_ecef(lat, lon, np.full(lat.shape, self.height_m))
        _, _, up = enu_basis(lat, lon)
        return (EARTH_RADIUS_M + self.height_m) * up

    def ends_geodetic(self):
        """Latitude, longitude [rad] of the two ends (geodesic distance -L/2 and +L/2), (2,) each.

        Returns
        -------
        lat, lon : ndarray, shape (2,)
            Latitudes and longitudes of the ends [rad].
        """
        lat, lon, _ = geodesic_direct(self.latitude_rad, self.longitude_rad, self.azimuth_rad,
                                      [-self.length_m / 2.0, self.length_m / 2.0])
        return lat, lon


def ray_ellipsoid_intersection(origin_m, direction, height_m=0.0, earth_model="wgs84"):
    """Near intersection of rays with the surface of constant ellipsoidal height, Earth-fixed frame.

    The quadric ``(x^2 + y^2) / (a + h)^2 + z^2 / (b + h)^2 = 1`` is intersected in closed form
    (the smaller root of the quadratic in the ray parameter), then two Newton steps on the ray
    parameter put the point on the true height-h surface (which is not exactly that quadric: up
    to ~15 m apart at h = 9 km, ~2 m at 1 km).

    Parameters
    ----------
    origin_m : array_like, shape (K, 3)
        Ray origins (the spacecraft), ITRS [m].
    direction : array_like, shape (K, 3)
        Ray directions (need not be unit), ITRS.
    height_m : float or array_like, shape (K,), optional
        Ellipsoidal height of the surface [m].
    earth_model : {"wgs84", "sphere"}, optional
        ``"sphere"``: the sphere of radius R_Z + h (negative control, paper B).

    Returns
    -------
    ndarray, shape (K, 3)
        Intersection points [m]; NaN where the ray misses (or points away from) the surface.
    """
    o = np.reshape(np.asarray(origin_m, dtype=float), (-1, 3))
    d = np.reshape(np.asarray(direction, dtype=float), (-1, 3))
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    h = np.broadcast_to(np.asarray(height_m, dtype=float), (o.shape[0],))
    if earth_model == "sphere":
        scale = np.stack([EARTH_RADIUS_M + h] * 3, -1)
    elif earth_model == "wgs84":
        scale = np.stack([WGS84_A_M + h, WGS84_A_M + h, WGS84_B_M + h], -1)
    else:
        raise StereoInputError(f"earth_model must be one of {', '.join(EARTH_MODELS)} (got {earth_model!r})")
    os_, ds = o / scale, d / scale
    qa = np.sum(ds * ds, -1)
    qb = np.sum(os_ * ds, -1)
    qc = np.sum(os_ * os_, -1) - 1.0
    disc = qb * qb - qa * qc
    with np.errstate(invalid="ignore"):
        lam = (-qb - np.sqrt(disc)) / qa
    ok = (disc >= 0.0) & (lam > 0.0)
    lam = np.where(ok, lam, np.nan)
    if earth_model == "wgs84":
        for _ in range(2):
            p = o + lam[:, None] * d
            lat, lon, hp = ecef_to_geodetic(p)
            _, _, up = enu_basis(lat, lon)
            lam = lam - (hp - h) / np.sum(d * up, -1)
    return o + lam[:, None] * d
