"""Independent geometric verification of a plan: boresight ground miss per image line.

This module does not use the planner's formulas (no (2)-(53), no coordinate chain). It builds:

* the spacecraft on a circular orbit in an inertial frame I (x towards the ascending node at
  t = 0, z north), argument of latitude ``u + n t`` with ``n = sqrt(mu / r^3)``;
* the rotating spherical Earth: Greenwich coincides with I at t = 0 and turns at w_Z about z;
* the orbital frame from position and velocity: Z0 = r/|r| (zenith), Y0 = r x v / |r x v|
  (orbit normal), X0 = Y0 x Z0 (along-track), spec B-4;
* the body attitude from the planned (pitch, roll, yaw) with the paper's sequence, pitch about
  Y0, then roll about the new x, then yaw about the new z (scipy ``Rotation.from_euler("YXZ")``);
* the body -z boresight cast from the spacecraft to the sphere (near intersection).

The strip is built on the ground directly: T = the sub-satellite point where the latitude
crosses delta_z going south (descending half; found by root finding on the propagated orbit;
with ``centre_latitude="strip_centre"`` the root is on the latitude of C instead),
the Earth-relative track direction d at T (finite difference of the Earth-fixed sub-satellite
point), C = T moved |p| along the great circle towards the left (T x d) for p > 0, the strip =
the great circle through C along d, running with the ground motion; line n at arc
``(n - 1) 100 m - L_u / 2`` from C. The miss of a line is the great-circle distance on the sphere
between the boresight ground point at the planned viewing time of that line and the line centre.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from .constants import LINE_SPACING_M

__all__ = ["MissReport", "strip_line_centres", "boresight_ground_points", "boresight_miss",
           "image_motion_angle", "ground_points_from_state", "great_circle_distance_m"]


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


class _Scene:
    """Orbit + rotating Earth of a task (independent of the planner)."""

    def __init__(self, task):
        self.r = task.earth_radius_m + task.altitude_m
        self.re = task.earth_radius_m
        self.n = np.sqrt(task.mu_m3_s2 / self.r**3)
        self.inc = task.inclination_rad
        self.u0 = task.start_arg_lat_rad
        self.we = task.earth_rate_rad_s if task.earth_rotation else 0.0

    def sc_inertial(self, t):
        """Position and velocity of the spacecraft in I [m, m/s]."""
        t = np.asarray(t, dtype=float)
        u = self.u0 + self.n * t
        ci, si = np.cos(self.inc), np.sin(self.inc)
        pos = self.r * np.stack([np.cos(u), np.sin(u) * ci, np.sin(u) * si], -1)
        vel = self.r * self.n * np.stack([-np.sin(u), np.cos(u) * ci, np.cos(u) * si], -1)
        return pos, vel

    def to_greenwich(self, v_inertial, t):
        """Rotate inertial vectors into the Earth-fixed frame at time t."""
        ang = self.we * np.asarray(t, dtype=float)
        c, s = np.cos(ang), np.sin(ang)
        x, y, z = v_inertial[..., 0], v_inertial[..., 1], v_inertial[..., 2]
        return np.stack([c * x + s * y, -s * x + c * y, z], -1)

    def subpoint_g(self, t):
        pos, _ = self.sc_inertial(t)
        return _unit(self.to_greenwich(pos, t))


def _track_frame(sc, t):
    """Sub-satellite point T (unit), Earth-relative track direction d and left = T x d at t."""
    tp = sc.subpoint_g(t)
    h = 0.5
    d = sc.subpoint_g(t + h) - sc.subpoint_g(t - h)
    d = _unit(d - np.dot(d, tp) * tp)
    return tp, d, np.cross(tp, d)


def _abeam_centre(sc, t, offset_m):
    tp, d, left = _track_frame(sc, t)
    a = offset_m / sc.re
    return np.cos(a) * tp + np.sin(a) * left, d


def strip_line_centres(task, n_lines=None, centre_latitude="track_point"):
    """Earth-fixed unit vectors of the strip line centres (lines 1..m) and the time t_z.

    Parameters
    ----------
    task : StereoTask
        The imaging task (orbit, Earth rotation).
    n_lines : int, optional
        Number of lines m (default floor(L_u / 100 m)).
    centre_latitude : {"track_point", "strip_centre"}, optional
        The track point T abeam the centre is at delta_z, or the centre C itself.

    Returns
    -------
    centres : ndarray, shape (m, 3)
        Unit vectors, Earth-fixed; NaN if C cannot be abeam the descending half of the pass.
    t_z_s : float
        Time at which T is the sub-satellite point [s].
    """
    sc = _Scene(task)
    m = int(np.floor(task.length_m / LINE_SPACING_M + 1e-9)) if n_lines is None else n_lines

    if centre_latitude == "track_point":
        def lat_minus_target(t):
            return np.arcsin(sc.subpoint_g(t)[2]) - task.latitude_rad
    else:
        def lat_minus_target(t):
            return np.arcsin(np.clip(_abeam_centre(sc, t, task.offset_m)[0][2], -1, 1)) \
                - task.latitude_rad

    # descending half of the pass: argument of latitude in [pi/2, 3pi/2]
    t_lo = (np.pi / 2 - sc.u0) / sc.n
    t_hi = (3 * np.pi / 2 - sc.u0) / sc.n
    ts = np.linspace(t_lo, t_hi, 65)
    fs = np.array([lat_minus_target(t) for t in ts])
    k = np.nonzero((fs[:-1] >= 0) & (fs[1:] < 0))[0]
    if k.size == 0:
        return np.full((m, 3), np.nan), float("nan")
    k = int(k[0])
    t_z = ts[k] if fs[k] == 0 else brentq(lat_minus_target, ts[k], ts[k + 1], xtol=1e-9, rtol=1e-15)
    c, d = _abeam_centre(sc, t_z, task.offset_m)
    s = ((np.arange(1, m + 1) - 1.0) * LINE_SPACING_M - task.length_m / 2.0) / sc.re
    return np.cos(s)[:, None] * c + np.sin(s)[:, None] * d, float(t_z)


def _planned_attitude(task, t_s, pitch_rad, roll_rad, yaw_rad):
    """(t, r, v, body_axis) at the planned times: the spacecraft's inertial position and velocity
    and `body_axis(e)`, the inertial direction of body vector e for the planned angles, built
    from the orbital frame of r, v (X0 along-track, Y0 = r x v, Z0 zenith) and
    Rotation.from_euler("YXZ", [pitch, roll, yaw]) (spec B-4); independent of the planner."""
    t = np.asarray(t_s, dtype=float)
    pos, vel = _Scene(task).sc_inertial(t)
    z0 = _unit(pos)
    y0 = _unit(np.cross(pos, vel))
    x0 = np.cross(y0, z0)
    rot = Rotation.from_euler("YXZ", np.stack(np.broadcast_arrays(pitch_rad, roll_rad, yaw_rad), -1))

    def body_axis(e):
        b = rot.apply(np.asarray(e, dtype=float))
        return b[..., :1] * x0 + b[..., 1:2] * y0 + b[..., 2:] * z0
    return t, pos, vel, body_axis


def boresight_ground_points(task, t_s, pitch_rad, roll_rad, yaw_rad):
    """Where the body -z boresight of the planned attitude meets the sphere.

    Parameters
    ----------
    task : StereoTask
        The imaging task (orbit, Earth rotation).
    t_s : array_like, shape (K,)
        Plan times [s].
    pitch_rad, roll_rad, yaw_rad : array_like, shape (K,)
        Planned angles [rad] (B-4 sequence).

    Returns
    -------
    ndarray, shape (K, 3)
        Earth-fixed unit vectors; NaN where the boresight misses the Earth.
    """
    t, pos, _, body_axis = _planned_attitude(task, t_s, pitch_rad, roll_rad, yaw_rad)
    return ground_points_from_state(task, t, pos, body_axis([0.0, 0.0, -1.0]))


def ground_points_from_state(task, t_s, pos_i, boresight_i):
    """Ray cast of :func:`boresight_ground_points` from a given state (a simulator's truth state
    enters here, `sat_sim.stereo_analysis`).

    Parameters
    ----------
    task : StereoTask
        The imaging task (orbit, Earth rotation).
    t_s : array_like, shape (K,)
        Plan times [s].
    pos_i : array_like, shape (K, 3)
        Spacecraft position in the module's inertial frame I (x to the ascending node at t = 0,
        z north) [m].
    boresight_i : array_like, shape (K, 3)
        Unit boresight in I.

    Returns
    -------
    ndarray, shape (K, 3)
        Earth-fixed unit vectors of the near intersection with the sphere; NaN where the ray misses.
    """
    sc = _Scene(task)
    t = np.asarray(t_s, dtype=float)
    pos = np.asarray(pos_i, dtype=float)
    b_i = np.asarray(boresight_i, dtype=float)
    pb = np.sum(pos * b_i, -1)
    disc = pb**2 - (np.sum(pos * pos, -1) - sc.re**2)
    with np.errstate(invalid="ignore"):
        lam = -pb - np.sqrt(disc)
    hit = pos + lam[..., None] * b_i
    hit = np.where((disc >= 0)[..., None] & (lam > 0)[..., None], hit, np.nan)
    return _unit(sc.to_greenwich(hit, t))


def great_circle_distance_m(task, a, b):
    """Arc distance on the sphere between unit vectors.

    Parameters
    ----------
    task : StereoTask
        The imaging task (orbit, Earth rotation).
    a, b : array_like, shape (K, 3)
        Unit vectors.

    Returns
    -------
    ndarray, shape (K,)
        Distance [m]; inf where either vector is NaN.
    """
    ang = np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, -1))
    return np.where(np.isnan(ang), np.inf, ang * task.earth_radius_m)


@dataclass(frozen=True, eq=False)
class MissReport:
    """Miss distance [m] of every line of both images (arrays of shape (m,)).

    Parameters
    ----------
    miss_m : tuple of 2 ndarray, shape (m,)
        Distance of each line's boresight ground point from its strip line [m], image 1, 2.
    t_z_s : float
        Time of closest approach the lines are counted from [s].
    """

    miss_m: tuple
    t_z_s: float

    @property
    def max_m(self) -> float:
        return float(max(np.nanmax(m) if np.all(np.isfinite(m)) else np.inf for m in self.miss_m))

    @property
    def mean_m(self) -> float:
        return float(np.mean(np.concatenate(self.miss_m)))


def boresight_miss(plan) -> MissReport:
    """Miss distance of every line of a plan: boresight ground point against the strip line centre.

    Parameters
    ----------
    plan : StereoPlan
        A feasible or infeasible plan with a timeline.

    Returns
    -------
    MissReport
        Miss distances [m] per line of both images and t_z [s].
    """
    task = plan.task
    if plan.images is None:
        raise ValueError("plan has no images (no root of (11))")
    m = plan.images[0].t_s.size
    centres, t_z = strip_line_centres(task, m, plan.options.centre_mode)
    misses = []
    for im in plan.images:
        hit = boresight_ground_points(task, im.t_s, im.angles_rad[:, 0], im.angles_rad[:, 1],
                                      im.angles_rad[:, 2])
        misses.append(great_circle_distance_m(task, hit, centres))
    return MissReport(tuple(misses), float(t_z))


def image_motion_angle(task, t_s, pitch_rad, roll_rad, yaw_rad):
    """Angle of the image motion from the body x axis, at the boresight ground point.

    A push-broom detector line lies along body y; the yaw of B-10 is meant to make the image of the
    ground run along body x (perpendicular to the line). This computes, independently of the
    planner: the boresight ground point G (ray cast as in :func:`boresight_ground_points`), its
    velocity relative to the spacecraft as seen from a body that holds its attitude in the orbital
    frame (``w_E x G - v_sc - Omega_O x (G - r_sc)``, Omega_O = n along the orbit normal), and
    ``atan2(v . y_b, v . x_b)``.

    Parameters
    ----------
    task : StereoTask
        The imaging task (orbit, Earth rotation).
    t_s : array_like, shape (K,)
        Plan times [s].
    pitch_rad, roll_rad, yaw_rad : array_like, shape (K,)
        Planned angles [rad] (B-4 sequence).

    Returns
    -------
    ndarray, shape (K,)
        Angle [rad], 0 for a correct yaw (positive when the image runs towards +y_b).
    """
    _, pos, vel, body_axis = _planned_attitude(task, t_s, pitch_rad, roll_rad, yaw_rad)
    sc = _Scene(task)
    y0 = _unit(np.cross(pos, vel))                              # orbit normal (Y0)
    xb, yb, bz = body_axis([1.0, 0.0, 0.0]), body_axis([0.0, 1.0, 0.0]), -body_axis([0.0, 0.0, 1.0])
    pb = np.sum(pos * bz, -1)
    with np.errstate(invalid="ignore"):
        lam = -pb - np.sqrt(pb**2 - (np.sum(pos * pos, -1) - sc.re**2))
    rho = lam[..., None] * bz                                  # spacecraft -> ground point, in I
    g = pos + rho
    w_e = np.array([0.0, 0.0, sc.we])
    v_rel = np.cross(w_e, g) - vel - np.cross(sc.n * y0, rho)  # seen from the orbital frame
    return np.arctan2(np.sum(v_rel * yb, -1), np.sum(v_rel * xb, -1)) % (2 * np.pi) - np.pi
