"""Orbit geometry, coordinate chain and programmed angles of paper B (vectorised, SI units).

Frames (spec section 4, B-4): Greenwich G (x at longitude 0, z north); orbital O with X along
the orbital velocity, Y along the orbit normal (left of the flight direction), Z zenith;
``v_O = Bt . v_G``. Body boresight is -z; angles: pitch about Y, then roll about the new x, then
yaw about the new z.

Every function broadcasts over numpy arrays. Matrices have shape ``(..., 3, 3)``.
"""
from __future__ import annotations

import numpy as np

from .constants import EARTH_MU_M3_S2, EARTH_RADIUS_M

__all__ = [
    "argument_of_latitude_at_latitude", "orbital_rate", "ground_track_angle", "ground_speed",
    "look_central_angle", "nadir_roll_angle", "orbital_frame_matrix", "rot_z",
    "pitch_angle", "roll_angle", "ground_point_rates", "yaw_angle", "horizon_angle",
    "abeam_argument_of_latitude",
]


def argument_of_latitude_at_latitude(latitude_rad, inclination_rad):
    """Argument of latitude u_z at which the sub-satellite point reaches a latitude on the descending
    half of the orbit, ``pi - arcsin(sin(lat) / sin(i))`` [B, eq. (2)].

    Parameters
    ----------
    latitude_rad : array_like
        Geographic latitude delta_z [rad].
    inclination_rad : array_like
        Orbit inclination i [rad].

    Returns
    -------
    ndarray or float
        u_z [rad] in [pi/2, 3 pi/2]; NaN where |sin(lat)| > |sin(i)| (beyond the orbit's reach).
    """
    s = np.sin(latitude_rad) / np.sin(inclination_rad)
    with np.errstate(invalid="ignore"):
        return np.pi - np.arcsin(np.where(np.abs(s) <= 1.0 + 1e-15, np.clip(s, -1.0, 1.0), np.nan))


def abeam_argument_of_latitude(latitude_rad, offset_m, inclination_rad, du_rad_s,
                               earth_rate_rad_s, earth_radius_m=EARTH_RADIUS_M, n_scan=64):
    """Argument of latitude u_z of the track point T abeam a strip centre C at a given latitude.

    C lies at arc ``offset_m`` from T, perpendicular to the Earth-relative ground track (heading A_d
    of (7) in O), left for p > 0: ``C_O = R_Z (-sin(a) sin(A_d), sin(a) cos(A_d), cos(a))`` with
    a = p / R_Z. Solves ``k_O . C_O / R_Z = sin(latitude)`` on the descending half u in
    [pi/2, 3 pi/2] (k_O the Earth axis in O, as in B-9). It generalises [B, eq. (2)], which it
    equals for p = 0, and gives the instant of minimum angular distance of (9).

    Parameters
    ----------
    latitude_rad : float
        Latitude of the strip centre [rad].
    offset_m : float
        Cross-track arc distance p of the centre from the track [m], + left.
    inclination_rad : float
        Orbit inclination [rad].
    du_rad_s : float
        Orbital rate [rad/s].
    earth_rate_rad_s : float
        Earth rotation rate [rad/s] (0 without Earth rotation).
    earth_radius_m : float, optional
        R_Z [m].
    n_scan : int, optional
        Scan points over the descending half before the root is polished.

    Returns
    -------
    float
        u_z [rad]; NaN if there is no abeam track point (the centre is out of reach of the pass,
        B-16 candidate (c)).
    """
    from scipy.optimize import brentq

    a = float(offset_m) / earth_radius_m
    si, ci = np.sin(inclination_rad), np.cos(inclination_rad)
    target = np.sin(latitude_rad)

    def f(u):
        ad = ground_track_angle(u, inclination_rad, du_rad_s, earth_rate_rad_s)
        return (np.cos(a) * si * np.sin(u)
                + np.sin(a) * (np.cos(ad) * ci - np.sin(ad) * si * np.cos(u)) - target)

    if a == 0.0:
        return float(argument_of_latitude_at_latitude(latitude_rad, inclination_rad))
    u = np.pi / 2 + np.pi * np.arange(n_scan + 1) / n_scan
    fu = f(u)
    sgn = np.nonzero((fu[:-1] >= 0.0) & (fu[1:] < 0.0))[0]
    if sgn.size == 0:
        return float("nan")
    k = int(sgn[0])
    if fu[k] == 0.0:
        return float(u[k])
    return float(brentq(f, u[k], u[k + 1], xtol=1e-14, rtol=1e-15))


def orbital_rate(radius_m, mu_m3_s2=EARTH_MU_M3_S2):
    """Orbital angular rate of a circular orbit, du = sqrt(mu / r^3) [B, eq. (5)].

    Parameters
    ----------
    radius_m : array_like
        Orbit radius r [m].
    mu_m3_s2 : float, optional
        Gravitational parameter [m^3/s^2].

    Returns
    -------
    ndarray or float
        du [rad/s].
    """
    return np.sqrt(mu_m3_s2 / np.asarray(radius_m, dtype=float) ** 3)


def ground_track_angle(arg_lat_rad, inclination_rad, du_rad_s, earth_rate_rad_s):
    """Angle A_d of the Earth-relative ground track from the orbit plane [B, eq. (7), (27)].

    ``arctg(w_Z sin(i) cos(u) / (du - w_Z cos(i)))``; in O the sub-satellite point moves relative to
    the Earth along ``(cos A_d, sin A_d, 0)`` (positive towards +Y, the left).

    Parameters
    ----------
    arg_lat_rad : array_like
        Argument of latitude u [rad].
    inclination_rad : float
        Orbit inclination i [rad].
    du_rad_s : float
        Orbital rate [rad/s].
    earth_rate_rad_s : float
        Earth rotation rate w_Z [rad/s].

    Returns
    -------
    ndarray or float
        A_d [rad].
    """
    return np.arctan(earth_rate_rad_s * np.sin(inclination_rad) * np.cos(arg_lat_rad)
                     / (du_rad_s - earth_rate_rad_s * np.cos(inclination_rad)))


def ground_speed(arg_lat_rad, inclination_rad, du_rad_s, earth_rate_rad_s,
                 method="printed", earth_radius_m=EARTH_RADIUS_M):
    """Speed of the sub-satellite point over the ground.

    ``method="printed"``: ``V_c = du R_Z / cos(A_d)`` [B, eq. (8)] (du in place of du - w_Z cos i,
    about 1 % off at i = 98 deg); ``method="exact"``: ``R_Z (du - w_Z cos i) / cos(A_d)`` (B-5).

    Parameters
    ----------
    arg_lat_rad : array_like
        Argument of latitude u [rad].
    inclination_rad : float
        Orbit inclination i [rad].
    du_rad_s : float
        Orbital rate [rad/s].
    earth_rate_rad_s : float
        Earth rotation rate w_Z [rad/s].
    method : {"printed", "exact"}, optional
        Form of the speed.
    earth_radius_m : float, optional
        R_Z [m].

    Returns
    -------
    ndarray or float
        Ground speed [m/s].
    """
    ad = ground_track_angle(arg_lat_rad, inclination_rad, du_rad_s, earth_rate_rad_s)
    if method == "printed":
        along = du_rad_s
    elif method == "exact":
        along = du_rad_s - earth_rate_rad_s * np.cos(inclination_rad)
    else:
        raise ValueError(f"ground speed method must be 'printed' or 'exact', got {method!r}")
    return along * earth_radius_m / np.cos(ad)


def horizon_angle(radius_m, earth_radius_m=EARTH_RADIUS_M):
    """Off-nadir angle of the horizon, ``arcsin(R_Z / r)`` (the bound of the root search, B-6).

    Parameters
    ----------
    radius_m : array_like
        Orbit radius r [m].
    earth_radius_m : float, optional
        R_Z [m].

    Returns
    -------
    ndarray or float
        Horizon angle [rad].
    """
    return np.arcsin(earth_radius_m / np.asarray(radius_m, dtype=float))


def look_central_angle(off_nadir_rad, radius_m, earth_radius_m=EARTH_RADIUS_M):
    """Earth-central angle gamma(x) = arcsin((r / R_Z) sin(x)) - x between the nadir and the point
    seen at off-nadir angle x (the near intersection with the sphere) [B, eq. (11)].

    Parameters
    ----------
    off_nadir_rad : array_like
        Off-nadir look angle x [rad].
    radius_m : float
        Orbit radius r [m].
    earth_radius_m : float, optional
        R_Z [m].

    Returns
    -------
    ndarray
        gamma [rad]; NaN beyond the horizon.
    """
    x = np.asarray(off_nadir_rad, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.arcsin(np.asarray(radius_m) / earth_radius_m * np.sin(x)) - x


def nadir_roll_angle(offset_m, radius_m, earth_radius_m=EARTH_RADIUS_M):
    """Roll P from nadir to a ground point at arc distance p abeam the track [B, eq. (12)].

    ``arctan(R_Z sin(p / R_Z) / (r - R_Z cos(p / R_Z)))``; the sign follows p (+ left).

    Parameters
    ----------
    offset_m : array_like
        Cross-track arc distance p [m].
    radius_m : float
        Orbit radius r [m].
    earth_radius_m : float, optional
        R_Z [m].

    Returns
    -------
    ndarray or float
        P [rad].
    """
    a = np.asarray(offset_m, dtype=float) / earth_radius_m
    return np.arctan(earth_radius_m * np.sin(a) / (np.asarray(radius_m) - earth_radius_m * np.cos(a)))


def rot_z(angle_rad):
    """Passive rotation about z, ``[[c, s, 0], [-s, c, 0], [0, 0, 1]]``, as in [B, eq. (30), (32)].

    Parameters
    ----------
    angle_rad : array_like, shape (...)
        Rotation angle [rad].

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Rotation matrices.
    """
    a = np.asarray(angle_rad, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(a.shape + (3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = s
    out[..., 1, 0] = -s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def _rot_x(angle_rad):
    a = np.asarray(angle_rad, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(a.shape + (3, 3))
    out[..., 0, 0] = 1.0
    out[..., 1, 1] = c
    out[..., 1, 2] = s
    out[..., 2, 1] = -s
    out[..., 2, 2] = c
    return out


#: B5 . B4 of [B, eq. (33)-(34)] (and B10 . B9 of (40)-(41)): permutes (radial, along, normal)
#: into (X along-track, Y normal, Z radial).
_B5B4 = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]) @ np.array(
    [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def orbital_frame_matrix(node_longitude_rad, inclination_rad, arg_lat_rad):
    """Greenwich -> orbital frame matrix Bt = B5 B4 B3(u) B2(i) B1(lambda_Omega) [B, eq. (30)-(35)];
    also (37)-(42) with the arguments of the viewing time.

    Parameters
    ----------
    node_longitude_rad : array_like
        Greenwich longitude of the ascending node lambda_Omega [rad].
    inclination_rad : float
        Orbit inclination i [rad].
    arg_lat_rad : array_like
        Argument of latitude u [rad]; broadcasts with `node_longitude_rad`.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Bt: maps Greenwich components to orbital components (X along-track, Y normal, Z radial).
    """
    b1 = rot_z(node_longitude_rad)
    b2 = _rot_x(inclination_rad)
    b3 = rot_z(arg_lat_rad)
    return _B5B4 @ b3 @ b2 @ b1


def pitch_angle(x_m, z_m):
    """Programmed pitch ``arctg(X / Z)`` of the look vector (X, Y, Z) in O [B, eq. (48)].

    Parameters
    ----------
    x_m, z_m : array_like
        Along-track and radial components of the look vector [m].

    Returns
    -------
    ndarray
        Pitch [rad].
    """
    return np.arctan(np.asarray(x_m) / np.asarray(z_m))


def roll_angle(y_m, z_m, pitch_rad, nadir_roll_rad=0.0):
    """Programmed roll ``arctg(-(Y / Z) cos(pitch)) + P`` [B, eq. (52)].

    With ``nadir_roll_rad = 0`` it is the exact roll of the look vector for the pitch -> roll
    sequence (boresight ``(-cos(phi) sin(th), sin(phi), -cos(phi) cos(th))``, B-4).

    Parameters
    ----------
    y_m, z_m : array_like
        Cross-track and radial components of the look vector in O [m].
    pitch_rad : array_like
        Pitch of the same line [rad].
    nadir_roll_rad : float, optional
        P of (12) [rad], added as printed.

    Returns
    -------
    ndarray
        Roll [rad].
    """
    return np.arctan(-np.asarray(y_m) / np.asarray(z_m) * np.cos(pitch_rad)) + nadir_roll_rad


def ground_point_rates(x_m, y_m, z_m, arg_lat_rad, inclination_rad, du_rad_s, omega_rad_s,
                       radius_m, form="geocentric"):
    """Velocity (DX, DY, DZ) of an Earth-fixed point in the rotating orbital frame [B, eq. (49)-(51)].

    ``omega = -w_Z`` (4). ``form="geocentric"`` (B-9, default) uses the geocentric position
    (X, Y, Z + r), i.e. ``(w_E - Omega_O) x R_g``; ``form="as_printed"`` the relative vector.

    Parameters
    ----------
    x_m, y_m, z_m : array_like
        Look vector spacecraft -> ground point in O [m].
    arg_lat_rad : array_like
        Argument of latitude at the viewing time [rad].
    inclination_rad : float
        Orbit inclination [rad].
    du_rad_s : float
        Orbital rate [rad/s].
    omega_rad_s : float
        omega = -w_Z [rad/s].
    radius_m : float
        Orbit radius r [m].
    form : {"geocentric", "as_printed"}, optional
        Reading of (49)-(51).

    Returns
    -------
    dx, dy, dz : ndarray
        Velocity components in O [m/s].
    """
    if form == "geocentric":
        zg = np.asarray(z_m) + radius_m
    elif form == "as_printed":
        zg = np.asarray(z_m)
    else:
        raise ValueError(f"ground_rate must be 'geocentric' or 'as_printed', got {form!r}")
    si, ci = np.sin(inclination_rad), np.cos(inclination_rad)
    su, cu = np.sin(arg_lat_rad), np.cos(arg_lat_rad)
    dx = omega_rad_s * (y_m * si * su - zg * ci) - du_rad_s * zg
    dy = omega_rad_s * (zg * si * cu - x_m * si * su)
    dz = omega_rad_s * (x_m * ci - y_m * si * cu) + du_rad_s * x_m
    return dx, dy, dz


def yaw_angle(dx, dy, dz, pitch_rad, roll_rad, sign=1.0):
    """Yaw aligning the body x axis with the image motion, reconstruction B-10 of [B, eq. (53)].

    ``arctg((DX sin(th) sin(phi) + DY cos(phi) + DZ cos(th) sin(phi)) / (DX cos(th) - DZ sin(th)))``:
    the ratio of the ground-point velocity along body y and body x after pitch and roll. For a
    nadir view it reduces to A_d of (7).

    Parameters
    ----------
    dx, dy, dz : array_like
        Ground-point velocity in O, from `ground_point_rates` [m/s].
    pitch_rad, roll_rad : array_like
        Pitch and roll of the same line [rad].
    sign : float, optional
        +1 or -1, the direction of positive yaw (B-10).

    Returns
    -------
    ndarray
        Yaw [rad].
    """
    st, ct = np.sin(pitch_rad), np.cos(pitch_rad)
    sp, cp = np.sin(roll_rad), np.cos(roll_rad)
    num = dx * st * sp + dy * cp + dz * ct * sp
    den = dx * ct - dz * st
    return sign * np.arctan(num / den)
