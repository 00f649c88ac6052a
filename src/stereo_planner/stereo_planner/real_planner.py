"""Stereo pair of a WGS-84 strip on the simulation's real orbit and epoch (issue 17, items 1-2).

Paper B's planner (`stereo_planner.planner`) works on a sphere with a circular orbit whose node is
at Greenwich at t = 0; this module plans the same kind of pair on the real geometry: the strip is
a geodesic on the WGS-84 ellipsoid (`ellipsoid.GroundStrip`, any azimuth), the spacecraft is on
the propagated orbit of the simulation's source (`ephemeris.OrbitEphemeris`: TLE/SGP4 or a state
vector with J2) and the Earth turns with the epoch's rotation (GCRS -> ITRS of IAU 2006/2000A).
No spherical formula of the paper is used; the definitions follow it:

* Scan (B-1): the lines (every 100 m, symmetric about the centre) are imaged one after the other
  at the interval ``100 m / V``, V = the Earth-relative speed of the sub-satellite point at the
  time of closest approach, scaled to the target's radius (the paper's V_c, exact form B-5).
  Line 1 is the end met first along the ground track (``scan_direction="with_track"``) or the
  start of the strip as given (``"as_given"``).
* Timeline ((13)-(20), centred B-7): line n is imaged at ``t_c - D/2 + s_n / V`` in image 1 and at
  ``t_c + D/2 + s_n / V`` in image 2, s_n the line's signed distance from the centre and t_c the
  instant at which the centre is abeam (its look vector has no along-track component, pitch 0).
  So every line is seen twice D apart, symmetric about t_c; image duration T_1 = (m - 1) 100 m / V
  and the retarget between the images takes T_2 = D - T_1. D is the smallest root of
  ``T_2 = W(eigen angle between the attitudes at the end of image 1 and the start of image 2)``
  (the real-geometry form of (11) with the eigen-axis criterion B-16).
* Attitude of a line (section 4, B-4, B-10): body -z along the line of sight from the spacecraft to
  the line centre; body x along the image motion, i.e. opposite to the velocity of the ground
  point relative to a frame that moves with the spacecraft and turns with the orbital frame
  (``w_E x G - v - Omega_O x rho``); body y completes the triad. Orbital frame O from the inertial
  r, v (X0 along-track, Y0 = r x v, Z0 zenith); (pitch, roll, yaw) = the intrinsic Y-X-Z angles of
  body -> O; rates and accelerations by the backward differences (54)-(55).
* Retarget: the two-segment profile per channel of (59)-(77) (`retarget.retarget_slew_profile`),
  duration T_2, end rates by one-sided differences (B-13).

Feasibility (not an exception): a root D exists and the eigen angle is within the table, every
line is seen with look angle <= ``max_off_nadir_rad`` and elevation >= ``min_elevation_rad``,
and the Sun at the centre at t_c is at least ``min_sun_elevation_rad`` high. Exceptions
(:class:`StripTooLongError`, `ellipsoid.TargetError`, `access.NoPassError`, all
`errors.StereoInputError`) are for input that can never be planned.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .access import AccessConstraints, Pass, find_passes, sun_elevation_azimuth
from .constants import LINE_SPACING_M
from .ellipsoid import EARTH_MODELS, GroundStrip, enu_basis
from .errors import StereoInputError
from .planner import Feasibility, SlewProfile, _backward_diff, sample_program
from .retarget import RetargetTable, bang_bang_retarget_table, retarget_slew_profile, slew_accelerations

__all__ = ["RealPlannerOptions", "RealTimeline", "RealImage", "RealStereoPlan", "StripTooLongError",
           "plan_real_stereo_pair", "plan_real_stereo_pairs", "line_attitude_frames",
           "longest_stereo_strip_m"]

SCAN_DIRECTIONS = ("with_track", "as_given")


class StripTooLongError(StereoInputError):
    """The strip is longer than any stereo pair could image (even with no time to retarget)."""


@dataclass(frozen=True)
class RealPlannerOptions:
    """Choices of the real-geometry planner.

    Parameters
    ----------
    earth_model : {"wgs84", "sphere"}, optional
        The strip on the ellipsoid (default), or on the paper's sphere R_Z (a negative control:
        it misses the WGS-84 ground by kilometres).
    scan_direction : {"with_track", "as_given"}, optional
        See the module docstring; default "with_track".
    slew_step_s : float, optional
        Grid step of the retarget profile (56) [s], > 0.
    retarget_tolerance : float, optional
        Relative slack on W(eigen angle) <= T_2 (root accuracy is 1e-9 s), >= 0 [-].
    """

    earth_model: str = "wgs84"
    scan_direction: str = "with_track"
    slew_step_s: float = 1.0
    retarget_tolerance: float = 1e-3

    def __post_init__(self):
        if self.earth_model not in EARTH_MODELS:
            raise StereoInputError(f"earth_model must be one of {', '.join(EARTH_MODELS)} (got {self.earth_model!r})")
        if self.scan_direction not in SCAN_DIRECTIONS:
            raise StereoInputError(
                f"scan_direction must be one of {', '.join(SCAN_DIRECTIONS)} (got {self.scan_direction!r})")
        if not (math.isfinite(self.slew_step_s) and self.slew_step_s > 0.0):
            raise StereoInputError(f"slew_step_s must be > 0 s (got {self.slew_step_s!r})")
        if not (math.isfinite(self.retarget_tolerance) and self.retarget_tolerance >= 0.0):
            raise StereoInputError(f"retarget_tolerance must be >= 0 (got {self.retarget_tolerance!r})")


@dataclass(frozen=True)
class RealTimeline:
    """Timeline of a real pair, s after the epoch (field names as `planner.Timeline`).

    Parameters
    ----------
    t_closest_s : float
        t_c, the strip centre abeam (pitch 0) [s after the epoch].
    t_n1_s, t_k1_s : float
        Start and end of image 1 [s after the epoch].
    t_n2_s, t_k2_s : float
        Start and end of image 2 [s after the epoch].
    image_duration_s : float
        T_1 = (m - 1) 100 m / V [s].
    slew_duration_s : float
        T_2, the retarget between the images [s].
    total_s : float
        t_k2 - t_n1 [s].
    eigen_angle_rad : float
        Rotation between the end of image 1 and the start of image 2 [rad].
    scan_speed_m_s : float
        V, the speed of the line centres along the strip [m/s].
    line_interval_s : float
        100 m / V [s].
    n_lines : int
        m, lines per image.
    reversed_scan : bool
        Lines imaged against the strip's azimuth.
    """

    t_closest_s: float          #: t_c, centre abeam (pitch 0)
    t_n1_s: float
    t_k1_s: float
    t_n2_s: float
    t_k2_s: float
    image_duration_s: float     #: T_1 = (m - 1) 100 m / V
    slew_duration_s: float      #: T_2
    total_s: float              #: t_k2 - t_n1
    eigen_angle_rad: float      #: rotation between the end of image 1 and the start of image 2
    scan_speed_m_s: float       #: V
    line_interval_s: float      #: 100 m / V
    n_lines: int
    reversed_scan: bool         #: lines imaged against the strip's azimuth


@dataclass(frozen=True, eq=False)
class RealImage:
    """Per-line programme of one image (m lines).

    ``angles_rad``/``rates_rad_s``/``accels_rad_s2`` (m, 3): (pitch, roll, yaw) of body -> orbital
    frame and their backward differences; ``q_body_to_orbital``/``q_body_to_gcrs`` (m, 4) the same
    attitudes as quaternions (x, y, z, w); ``ground_itrs_m`` (m, 3) the line centres in imaging
    order; ``off_nadir_rad`` and ``elevation_rad`` (m,) the look angle and the spacecraft's
    elevation at the line.

    Parameters
    ----------
    t_s : ndarray, shape (m,)
        Line times [s after the epoch].
    angles_rad : ndarray, shape (m, 3)
        (pitch, roll, yaw) of body -> orbital frame [rad].
    rates_rad_s : ndarray, shape (m, 3)
        Their backward differences [rad/s].
    accels_rad_s2 : ndarray, shape (m, 3)
        Backward differences of the rates [rad/s^2].
    q_body_to_orbital : ndarray, shape (m, 4)
        Attitudes body -> orbital, quaternions (x, y, z, w).
    q_body_to_gcrs : ndarray, shape (m, 4)
        Attitudes body -> GCRS, quaternions (x, y, z, w).
    ground_itrs_m : ndarray, shape (m, 3)
        Line centres in imaging order, ITRS [m].
    off_nadir_rad : ndarray, shape (m,)
        Look angle at the line [rad].
    elevation_rad : ndarray, shape (m,)
        Elevation of the spacecraft seen from the line centre [rad].
    """

    t_s: np.ndarray
    angles_rad: np.ndarray
    rates_rad_s: np.ndarray
    accels_rad_s2: np.ndarray
    q_body_to_orbital: np.ndarray
    q_body_to_gcrs: np.ndarray
    ground_itrs_m: np.ndarray
    off_nadir_rad: np.ndarray
    elevation_rad: np.ndarray


@dataclass(frozen=True, eq=False)
class RealStereoPlan:
    """Result of :func:`plan_real_stereo_pair`; ``timeline``/``images``/``slew`` are None when no
    retarget time fits.

    Parameters
    ----------
    strip : GroundStrip
        The strip imaged.
    ephemeris : OrbitEphemeris
        The orbit (its source and epoch).
    pass_ : Pass
        The pass the pair is planned in.
    options : RealPlannerOptions
        The planner's choices.
    constraints : AccessConstraints
        The access constraints.
    table : RetargetTable
        The retarget-time table W(angle).
    feasibility : Feasibility
        Verdict, reason and details.
    timeline : RealTimeline, optional
        The pair's timeline (None when infeasible).
    images : tuple of RealImage, optional
        The two images' programmes (None when infeasible).
    slew : SlewProfile, optional
        The retarget profile between them (None when infeasible).
    sun_elevation_rad, sun_azimuth_rad : float, optional
        Sun elevation and azimuth (clockwise from north) at the strip [rad].
    """

    strip: GroundStrip
    ephemeris: object
    pass_: Pass
    options: RealPlannerOptions
    constraints: AccessConstraints
    table: RetargetTable
    feasibility: Feasibility
    timeline: RealTimeline | None = None
    images: tuple | None = None
    slew: SlewProfile | None = None
    sun_elevation_rad: float = float("nan")
    sun_azimuth_rad: float = float("nan")

    def program(self, step_s: float = 1.0):
        """Whole-pair programme (angles relative to the orbital frame) at a fixed step
        (`planner.sample_program`).

        Parameters
        ----------
        step_s : float, optional
            Sample step [s].

        Returns
        -------
        Program
            Times [s], angles [rad], rates [rad/s], accelerations [rad/s^2] (columns pitch,
            roll, yaw) and the phase of each sample (0 image 1, 1 retarget, 2 image 2).
        """
        return sample_program(self, step_s)

    def summary(self) -> dict:
        """JSON-ready summary (timeline, verdict, strip in degrees, UTC times).

        Returns
        -------
        dict
            Verdict and reason, strip [deg, m], epoch, options, pass, Sun angles [deg],
            details, and the timeline with its times also in UTC when there is one.
        """
        s = self.strip
        out = {"feasible": self.feasibility.feasible, "reason": self.feasibility.reason,
               "strip": {"name": s.name, "latitude_deg": math.degrees(s.latitude_rad),
                         "longitude_deg": math.degrees(s.longitude_rad),
                         "azimuth_deg": math.degrees(s.azimuth_rad), "length_m": s.length_m,
                         "height_m": s.height_m},
               "epoch_utc": self.ephemeris.epoch.iso, "orbit_source": self.ephemeris.source.kind,
               "options": asdict(self.options),
               "pass": asdict(self.pass_),
               "sun_elevation_deg": math.degrees(self.sun_elevation_rad),
               "sun_azimuth_deg": math.degrees(self.sun_azimuth_rad),
               "details": {k: float(v) for k, v in self.feasibility.details.items()}}
        if self.timeline is not None:
            tl = asdict(self.timeline)
            ep = self.ephemeris.epoch
            for k in ("t_n1_s", "t_k1_s", "t_n2_s", "t_k2_s", "t_closest_s"):
                tl[k.replace("_s", "_utc")] = str(ep.datetime64_utc(tl[k])) + "Z"
            out["timeline"] = tl
        return out


def longest_stereo_strip_m(radius_m, target_radius_m, table: RetargetTable, max_off_nadir_rad):
    """Upper bound on any stereo strip's length: the ground distance between the looks at +-x_max,
    ``x_max = min(q_max / 2, max_off_nadir)``, with no time to retarget (on a sphere of the target's
    radius; the ellipsoid's local radius differs by < 0.4 %, inside the 5 % margin the caller adds).

    Parameters
    ----------
    radius_m : float
        Spacecraft's geocentric distance [m].
    target_radius_m : float
        Target's geocentric distance [m].
    table : RetargetTable
        Retarget capability W.
    max_off_nadir_rad : float
        Look cone [rad].

    Returns
    -------
    float
        Length [m].
    """
    x = min(table.max_angle_rad / 2.0, max_off_nadir_rad)
    s = min(1.0, radius_m / target_radius_m * math.sin(x))
    return 2.0 * target_radius_m * (math.asin(s) - x)


def _dot(a, b):
    """Dot products of vectors stored by component, (3, K) -> (K,)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    """Cross products of vectors stored by component, (3, K)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _unit(a):
    return a / np.sqrt(_dot(a, a))


def _euler_yxz(m):
    """(pitch, roll, yaw) of R = Ry(pitch) Rx(roll) Rz(yaw) (B-4), elements ``m[i, j]`` (3, 3, K):
    R[1] = (cr sy, cr cy, -sr), R[:, 2] = (sp cr, -sr, cp cr). Returns (K, 3)."""
    return np.stack([np.arctan2(m[0, 2], m[2, 2]), np.arcsin(np.clip(-m[1, 2], -1.0, 1.0)),
                     np.arctan2(m[1, 0], m[1, 1])], -1)


def _quat_from_elements(m):
    """Quaternions (x, y, z, w), w >= 0, (K, 4), of rotation matrices given by their elements
    ``m[i, j]`` (3, 3, K): from the trace where 1 + trace >= 0.25 (rotations below ~150 deg), else
    Shepperd's method (the largest of the four squared components from the diagonal)."""
    tr1 = 1.0 + m[0, 0] + m[1, 1] + m[2, 2]
    q = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1], tr1])
    bad = tr1 < 0.25
    if np.any(bad):
        mb = m[:, :, bad]
        m00, m11, m22 = mb[0, 0], mb[1, 1], mb[2, 2]
        cand = np.array([1.0 + m00 - m11 - m22, 1.0 - m00 + m11 - m22, 1.0 - m00 - m11 + m22])
        s01, s02, s12 = mb[0, 1] + mb[1, 0], mb[0, 2] + mb[2, 0], mb[1, 2] + mb[2, 1]
        d21, d02, d10 = mb[2, 1] - mb[1, 2], mb[0, 2] - mb[2, 0], mb[1, 0] - mb[0, 1]
        rows = (np.array([cand[0], s01, s02, d21]), np.array([s01, cand[1], s12, d02]),
                np.array([s02, s12, cand[2], d10]))
        k = np.argmax(cand, 0)
        q[:, bad] = np.where(k == 2, rows[2], np.where(k == 1, rows[1], rows[0]))
    q /= np.sqrt(np.sum(q * q, 0))
    q = np.where(q[3] < 0.0, -q, q)
    return np.ascontiguousarray(q.T)


def line_attitude_frames(ephemeris, t_s, ground_itrs_m):
    """Attitude that looks at Earth-fixed points at given times (see the module docstring).

    Parameters
    ----------
    ephemeris : OrbitEphemeris
        Orbit and Earth rotation.
    t_s : array_like, shape (K,)
        Times [s after the epoch].
    ground_itrs_m : array_like, shape (K, 3)
        Points looked at, ITRS [m].

    Returns
    -------
    dict
        ``r_ob`` (K, 3, 3) body -> orbital matrices (``m_ob``: the same as elements (3, 3, K));
        ``body_itrs`` (K, 3, 3) body axes as ITRS columns (``m_body_itrs``: (3, 3, K));
        ``r_sc_itrs_m`` (K, 3); ``off_nadir_rad`` (K,).
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    g = np.reshape(np.asarray(ground_itrs_m, dtype=float), (-1, 3)).T
    r_k, v_k = ephemeris.state_itrs(t)
    r, v = np.ascontiguousarray(r_k.T), np.ascontiguousarray(v_k.T)
    w = ephemeris.earth_rate_rad_s
    v_in = np.array([v[0] - w * r[1], v[1] + w * r[0], v[2]])  # inertial velocity, ITRS axes
    r2 = _dot(r, r)
    z0 = r / np.sqrt(r2)
    h = _cross(r, v_in)
    y0 = _unit(h)
    x0 = _cross(y0, z0)
    rho = g - r
    b = _unit(rho)
    om = h / r2
    om[2] -= w                                                 # orbital frame relative to ITRS
    v_rel = -v - _cross(om, rho)
    x_b = _unit(_dot(v_rel, b) * b - v_rel)
    z_b = -b
    y_b = _cross(z_b, x_b)
    orb = (x0, y0, z0)
    body = np.stack([x_b, y_b, z_b], 1)                        # (3 component, 3 axis, K)
    m_ob = np.array([[_dot(orb[i], body[:, j]) for j in range(3)] for i in range(3)])
    off = np.arccos(np.clip(-_dot(b, z0), -1.0, 1.0))
    return {"r_ob": np.moveaxis(m_ob, -1, 0), "m_ob": m_ob, "m_body_itrs": body,
            "body_itrs": np.moveaxis(body, -1, 0), "r_sc_itrs_m": r_k, "off_nadir_rad": off}


def _eigen_angle(r0, r1):
    tr = np.einsum("...ji,...ji->...", r0, r1)
    return np.arccos(np.clip((tr - 1.0) / 2.0, -1.0, 1.0))


def _first_root(fn, lo, hi, levels, n=41, rising=True):
    """Smallest root of a smooth vectorised function on [lo, hi]: a scan of n points, `levels - 1`
    scans of the bracket, then a secant step (NaN if there is no sign change; NaN values of fn
    count as no root there)."""
    root = math.nan
    for _ in range(levels):
        grid = np.linspace(lo, hi, n)
        f = fn(grid)
        ok = np.isfinite(f) & ((f >= 0.0) if rising else (f <= 0.0))
        if not ok.any():
            return math.nan
        k = int(np.argmax(ok))
        if k == 0:
            return float(grid[0]) if f[0] == 0.0 or root == root else math.nan
        if not np.isfinite(f[k - 1]):
            return math.nan
        lo, hi = float(grid[k - 1]), float(grid[k])
        root = lo - f[k - 1] * (hi - lo) / (f[k] - f[k - 1])
    return float(root)


def _abeam_time(ephemeris, centre, a, b):
    """t in [a, b] at which the look at `centre` has no along-track component (pitch 0)."""
    def along(t):
        f = line_attitude_frames(ephemeris, t, np.broadcast_to(centre, (t.size, 3)))
        return f["m_ob"][0, 2]                                 # -(boresight in O)_x
    t = _first_root(along, a, b, 4)
    if not math.isfinite(t):
        raise StereoInputError("the strip centre is never abeam on this pass (no pitch-0 instant "
                               "within 600 s of its closest approach)")
    return t


def _strip_lines(strip, ephemeris, pass_, options, constraints):
    """Line centres of a strip (ITRS [m], geodetic [rad], as given), their number m, the strip's
    centre point and the pass (default: the centre's first pass in the ephemeris window)."""
    lat_l, lon_l = strip.line_geodetic(options.earth_model)
    g_lines = strip.line_centres_ecef(options.earth_model, (lat_l, lon_l))
    m = g_lines.shape[0]
    centre = g_lines[(m - 1) // 2] if m % 2 else 0.5 * (g_lines[m // 2 - 1] + g_lines[m // 2])
    if pass_ is None:
        pass_ = find_passes(ephemeris, centre, strip.latitude_rad, strip.longitude_rad,
                             constraints)[0]
    return g_lines, lat_l, lon_l, m, centre, pass_


def _scan(strip, ephemeris, pass_, options, g_lines, lat_l, lon_l, centre):
    """Scan of a strip on a pass (module docstring): t_c (centre abeam), the scan speed V [m/s],
    whether the lines are imaged reversed, the line centres in imaging order (ITRS [m], geodetic
    [rad]), their signed distances s_n from the centre [m], the line interval [s], the image
    duration T_1 [s], and the Sun's elevation and azimuth at the centre at t_c [rad]."""
    m = g_lines.shape[0]
    lat_c, lon_c = strip.latitude_rad, strip.longitude_rad
    t_c = _abeam_time(ephemeris, centre, max(ephemeris.t_start_s, pass_.t_closest_s - 600.0),
                      min(ephemeris.t_end_s, pass_.t_closest_s + 600.0))
    r, v = ephemeris.state_itrs(np.array([t_c]))
    rn = float(np.linalg.norm(r[0]))
    v_h = v[0] - np.dot(v[0], r[0]) / rn**2 * r[0]
    speed = float(np.linalg.norm(v_h)) * float(np.linalg.norm(centre)) / rn
    along = float(np.dot(g_lines[-1] - g_lines[0], v_h))
    rev = options.scan_direction == "with_track" and along < 0.0
    if rev:
        g_lines, lat_l, lon_l = g_lines[::-1], lat_l[::-1], lon_l[::-1]
    s = (np.arange(1, m + 1) - (m + 1) / 2.0) * LINE_SPACING_M
    dtl = LINE_SPACING_M / speed
    t1 = (m - 1) * dtl
    sun_el, sun_az = (float(x[0]) for x in sun_elevation_azimuth(ephemeris, t_c, centre, lat_c, lon_c))
    return t_c, speed, rev, g_lines, lat_l, lon_l, s, dtl, t1, sun_el, sun_az


def _retarget_residual(ephemeris, table, t_c, t1, s, speed, g_ends, a, b):
    """Residual ``T_2 - W(eigen angle)`` of a retarget between two images of the same lines, as
    a vectorised function of candidate retarget times T_2.

    The image before the retarget has line n at ``t_c + a D + s_n / V``, the one after at
    ``t_c + b D + s_n / V``, D = T_1 + T_2 (a pair: a, b = -1/2, +1/2; the retargets of a
    tri-stereo triplet: -1, 0 and 0, +1). The eigen angle is between the attitudes at the end of
    the first image (its last line, ``g_ends[0]``) and the start of the second (its first line,
    ``g_ends[1]``). NaN beyond the table or the ephemeris window.

    Parameters
    ----------
    ephemeris : OrbitEphemeris
    table : RetargetTable
        Retarget capability W.
    t_c : float
        Instant the strip centre is abeam [s after the epoch].
    t1 : float
        Image duration T_1 [s].
    s : ndarray, shape (m,)
        Signed line distances from the centre, in imaging order [m].
    speed : float
        Scan speed V [m/s].
    g_ends : ndarray, shape (2, 3)
        Last and first line centres, ITRS [m].
    a, b : float
        Multiples of D of the two images' offsets from t_c [-].

    Returns
    -------
    callable
        ``resid(t2)``: array of residuals [s] for an array of T_2 [s].
    """
    def resid(t2):
        t2 = np.atleast_1d(t2)
        d = t1 + t2
        ta = np.stack([t_c + a * d + s[-1] / speed, t_c + b * d + s[0] / speed], -1)
        inside = (ta[:, 0] >= ephemeris.t_start_s) & (ta[:, 1] <= ephemeris.t_end_s)
        ta = np.clip(ta, ephemeris.t_start_s, ephemeris.t_end_s)
        f = line_attitude_frames(ephemeris, ta.ravel(), np.tile(g_ends, (t2.size, 1)))
        ro = f["r_ob"].reshape(t2.size, 2, 3, 3)
        return np.where(inside, t2 - table(_eigen_angle(ro[:, 0], ro[:, 1])), np.nan)
    return resid


def _line_images(ephemeris, t_c, t_img, g_lines, lat_l, lon_l, dtl):
    """Per-line programmes of ``len(t_img) // m`` images of the same m lines.

    Parameters
    ----------
    ephemeris : OrbitEphemeris
    t_c : float
        Reference instant of the GCRS rotation [s after the epoch].
    t_img : ndarray, shape (n m,)
        Line times of the n images, image after image [s after the epoch].
    g_lines : ndarray, shape (m, 3)
        Line centres in imaging order, ITRS [m].
    lat_l, lon_l : ndarray, shape (m,)
        Their geodetic latitude and longitude [rad].
    dtl : float
        Line interval [s].

    Returns
    -------
    images : list of RealImage
        One per image, in time order.
    frames : dict
        `line_attitude_frames` of all the lines (``r_ob`` etc., image after image).
    """
    m = g_lines.shape[0]
    n_img = t_img.size // m
    g_all = np.concatenate([g_lines] * n_img)
    f = line_attitude_frames(ephemeris, t_img, g_all)
    c_ref = ephemeris.gcrs_to_itrs(np.array([t_c]))[0]
    th = -ephemeris.earth_rate_rad_s * (t_img - t_c)           # R3(-w (t - t_c)), then C_ref^T
    bi = f["m_body_itrs"]                                      # (component, axis, K)
    ct, st = np.cos(th), np.sin(th)
    turned = np.array([ct * bi[0] + st * bi[1], -st * bi[0] + ct * bi[1], bi[2]])
    m_gcrs = np.tensordot(c_ref.T, turned, axes=(1, 0))       # C_ref^T, per component
    _, _, up = enu_basis(lat_l, lon_l)
    rho = f["r_sc_itrs_m"] - g_all
    el_all = np.arcsin(np.clip(np.sum(rho * np.concatenate([up] * n_img), -1)
                               / np.sqrt(np.sum(rho * rho, -1)), -1.0, 1.0))
    ang_all = _euler_yxz(f["m_ob"])
    q_o, q_g = _quat_from_elements(f["m_ob"]), _quat_from_elements(m_gcrs)
    images = []
    for j in range(n_img):
        sl = slice(j * m, (j + 1) * m)
        ang = ang_all[sl]
        rate = _backward_diff(ang, dtl)
        acc = _backward_diff(rate, dtl)
        acc[1] = acc[2]
        images.append(RealImage(t_img[sl], ang, rate, acc, q_o[sl], q_g[sl], g_lines,
                                f["off_nadir_rad"][sl], el_all[sl]))
    return images, f


def _retarget_between(im_a, im_b, t_from_s, t_to_s, t2, dtl, step_s):
    """The retarget (59)-(77) from the last line of `im_a` to the first of `im_b` (B-12, B-13):
    the two-segment profile per channel on a grid of `step_s` from ``t_from_s`` (``t_to_s``
    appended), duration ``t2`` [s], end rates by one-sided differences over the line interval
    ``dtl`` [s].

    Returns
    -------
    SlewProfile
    """
    start, end = im_a.angles_rad[-1].copy(), im_b.angles_rad[0].copy()
    w_n = (im_a.angles_rad[-1] - im_a.angles_rad[-2]) / dtl
    w_k = (im_b.angles_rad[1] - im_b.angles_rad[0]) / dtl
    n_steps = int(math.floor(t2 / step_s + 1e-9))
    tv = t_from_s + step_s * np.arange(n_steps + 1)
    if t_to_s - tv[-1] > 1e-9:
        tv = np.append(tv, t_to_s)
    cols = [retarget_slew_profile(tv, t_from_s, t2, start[c], end[c], w_n[c], w_k[c])
            for c in range(3)]
    return SlewProfile(tv, *(np.stack([cc[i] for cc in cols], -1) for i in range(3)), start, end,
                       w_n, w_k, np.array(slew_accelerations(end - start, t2, w_n, w_k)))


def _verdict(eig, max_off, min_el, sun_el, table, constraints, options):
    """One-line reason a planned acquisition cannot be flown ("" when it can): the largest
    eigen-axis retarget `eig` beyond the table, a line outside the look cone or below the
    minimum elevation, the Sun too low (angles in rad)."""
    reason = ""
    slack = 1.0 + options.retarget_tolerance
    if eig > table.max_angle_rad * slack:
        reason = (f"eigen-axis retarget {math.degrees(eig):.2f} deg beyond the retarget table "
                  f"({math.degrees(table.max_angle_rad):.2f} deg)")
    elif max_off > constraints.max_off_nadir_rad:
        reason = (f"line outside the look cone (look angle {math.degrees(max_off):.2f} deg > "
                  f"{math.degrees(constraints.max_off_nadir_rad):.2f} deg)")
    elif min_el < constraints.min_elevation_rad:
        reason = (f"line seen below the minimum elevation ({math.degrees(min_el):.2f} deg < "
                  f"{math.degrees(constraints.min_elevation_rad):.2f} deg)")
    elif sun_el < constraints.min_sun_elevation_rad:
        reason = (f"Sun too low at the target ({math.degrees(sun_el):.2f} deg < "
                  f"{math.degrees(constraints.min_sun_elevation_rad):.2f} deg)")
    return reason


def plan_real_stereo_pair(strip: GroundStrip, ephemeris, pass_: Pass | None = None,
                          table: RetargetTable | None = None,
                          options: RealPlannerOptions | None = None,
                          constraints: AccessConstraints | None = None) -> RealStereoPlan:
    """Plan a stereo pair of a strip on one pass of the real orbit (see the module docstring).

    Parameters
    ----------
    strip : GroundStrip
        The strip (WGS-84 geodesic).
    ephemeris : OrbitEphemeris
        Orbit source sampled over a window that contains the pass and the pair.
    pass_ : Pass, optional
        The pass (`access.find_passes`); default the first pass of the strip centre in the window.
    table : RetargetTable, optional
        Retarget capability W (default `bang_bang_retarget_table`, 70 deg in 45 s).
    options : RealPlannerOptions, optional
    constraints : AccessConstraints, optional
        Look-angle, elevation and Sun constraints (default `AccessConstraints()`).

    Returns
    -------
    RealStereoPlan
        Verdict, timeline, per-line programme of both images (angles and quaternions), retarget.

    Raises
    ------
    StripTooLongError
        If the strip exceeds :func:`longest_stereo_strip_m` (+5 %) for this orbit.
    StereoInputError
        For other invalid input (including `access.NoPassError` when no pass is given or found).
    """
    options = RealPlannerOptions() if options is None else options
    table = bang_bang_retarget_table() if table is None else table
    constraints = AccessConstraints() if constraints is None else constraints
    if not isinstance(strip, GroundStrip):
        raise StereoInputError("strip must be a GroundStrip")
    g_lines, lat_l, lon_l, m, centre, pass_ = _strip_lines(strip, ephemeris, pass_, options,
                                                           constraints)
    r_c = float(np.linalg.norm(ephemeris.state_itrs(pass_.t_closest_s)[0]))
    l_max = longest_stereo_strip_m(r_c, float(np.linalg.norm(centre)), table,
                                   constraints.max_off_nadir_rad)
    if strip.length_m > 1.05 * l_max:
        raise StripTooLongError(
            f"strip length {strip.length_m / 1e3:.1f} km exceeds the longest stereo strip of this "
            f"orbit ({l_max / 1e3:.1f} km: looks of +-"
            f"{math.degrees(min(table.max_angle_rad / 2, constraints.max_off_nadir_rad)):.1f} deg "
            f"with no time to retarget)")
    t_c, speed, rev, g_lines, lat_l, lon_l, s, dtl, t1, sun_el, sun_az = _scan(
        strip, ephemeris, pass_, options, g_lines, lat_l, lon_l, centre)
    g_ends = np.stack([g_lines[-1], g_lines[0]])

    resid = _retarget_residual(ephemeris, table, t_c, t1, s, speed, g_ends, -0.5, 0.5)
    # smallest root of the smooth residual (accuracy ~1e-9 s)
    t2 = _first_root(resid, 0.0, 1.5 * float(table(table.max_angle_rad)), 4)
    base = dict(strip=strip, ephemeris=ephemeris, pass_=pass_, options=options,
                constraints=constraints, table=table, sun_elevation_rad=sun_el, sun_azimuth_rad=sun_az)
    if not math.isfinite(t2):
        reach = t1 / 2.0 + 1.5 * float(table(table.max_angle_rad))
        if t_c - reach < ephemeris.t_start_s or t_c + reach > ephemeris.t_end_s:
            return RealStereoPlan(feasibility=Feasibility(
                False, "the pair does not fit in the ephemeris window (widen the window)"), **base)
        return RealStereoPlan(feasibility=Feasibility(
            False, "no retarget time T_2 = W(eigen angle) exists: the strip is too long for the "
                   "retarget capability W on this pass"), **base)
    t2 = float(t2)
    d = t1 + t2
    t_img = np.concatenate([t_c - d / 2.0 + s / speed, t_c + d / 2.0 + s / speed])
    images, f = _line_images(ephemeris, t_c, t_img, g_lines, lat_l, lon_l, dtl)
    im0, im1 = images
    eig = float(_eigen_angle(f["r_ob"][m - 1], f["r_ob"][m]))
    timeline = RealTimeline(t_c, float(im0.t_s[0]), float(im0.t_s[-1]), float(im1.t_s[0]),
                            float(im1.t_s[-1]), t1, t2, float(im1.t_s[-1] - im0.t_s[0]), eig,
                            speed, dtl, m, bool(rev))
    # retarget (59)-(77) between the images, B-12, B-13
    slew = _retarget_between(im0, im1, timeline.t_k1_s, timeline.t_n2_s, t2, dtl, options.slew_step_s)
    max_off = float(max(im.off_nadir_rad.max() for im in images))
    min_el = float(min(im.elevation_rad.min() for im in images))
    details = {"eigen_angle_rad": eig, "slew_duration_s": t2, "max_off_nadir_rad": max_off,
               "min_elevation_rad": min_el, "sun_elevation_rad": sun_el}
    reason = _verdict(eig, max_off, min_el, sun_el, table, constraints, options)
    return RealStereoPlan(feasibility=Feasibility(not reason, reason, details), timeline=timeline,
                          images=tuple(images), slew=slew, **base)


def plan_real_stereo_pairs(strip: GroundStrip, ephemeris, t_start_s=None, t_end_s=None,
                           table: RetargetTable | None = None,
                           options: RealPlannerOptions | None = None,
                           constraints: AccessConstraints | None = None) -> list:
    """Plan a pair on every pass of the strip centre in a window (feasible or not).

    Parameters
    ----------
    strip : GroundStrip
        The strip.
    ephemeris : OrbitEphemeris
        Orbit source sampled over the window (and ~20 min beyond its ends for the pairs).
    t_start_s, t_end_s : float, optional
        Window [s after the epoch]; default the ephemeris window.
    table, options, constraints
        As for :func:`plan_real_stereo_pair`.

    Returns
    -------
    list of RealStereoPlan
        One per pass, in time order; `access.NoPassError` when the window has no pass.
    """
    constraints = AccessConstraints() if constraints is None else constraints
    options = RealPlannerOptions() if options is None else options
    g = strip.line_centres_ecef(options.earth_model)
    m = g.shape[0]
    centre = g[(m - 1) // 2] if m % 2 else 0.5 * (g[m // 2 - 1] + g[m // 2])
    passes = find_passes(ephemeris, centre, strip.latitude_rad, strip.longitude_rad, constraints,
                         t_start_s, t_end_s)
    return [plan_real_stereo_pair(strip, ephemeris, p, table, options, constraints) for p in passes]

