"""Stereo-pair planner of paper B: timeline, per-line angles, retarget slew, feasibility.

Entry point: :func:`plan_stereo_pair` (one :class:`StereoTask` -> one :class:`StereoPlan`).
The building blocks (:func:`pitch_retarget_angle`, :func:`stereo_pair_timeline`,
:func:`line_attitudes`) are vectorised so the Fig. 1 map can evaluate many strip lengths at once.

Methods (issue 3, item 2):

* ``"printed"`` -- faithful to the paper: the ground point of each line is the sub-satellite
  point of the coordinate chain (25)-(36) and the offset is added as the nadir roll P of (12) to
  the pitched look (52); ground speed V_c of (8).
* ``"exact"`` -- the cross-track offset is carried through the coordinate chain: the ground
  point of line n is the strip point itself (strip geometry below) placed in the orbital frame
  with the rotation (28) by the ground-track angle, P is not added; exact ground speed (B-5).

Strip geometry (both the exact method and :mod:`stereo_planner.verification`): T is the
sub-satellite point at latitude delta_z on the descending half of the pass (time t_z, eq. (2),
(9)); the strip centre C lies at arc distance |p| from T along the great circle perpendicular to
the Earth-relative ground track at T, to the left of the flight direction for p > 0; the strip is
the great-circle arc through C perpendicular to TC (parallel to the ground track at T), running
in the direction of the ground-track motion; line n (n = 1..m, m = floor(L_u / 100 m)) is at
signed arc ``s_n = (n - 1) 100 m - L_u / 2`` from C. Line 1 is imaged first in both images.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from . import geometry as g
from .constants import EARTH_MU_M3_S2, EARTH_RADIUS_M, EARTH_RATE_RAD_S, LINE_SPACING_M
from .errors import StereoInputError
from .retarget import RetargetTable, bang_bang_retarget_table, retarget_slew_profile

__all__ = [
    "StereoTask", "PlannerOptions", "Timeline", "ImageLines", "SlewProfile", "Feasibility",
    "StereoPlan", "Program", "OrbitPass", "orbit_pass", "pitch_retarget_angle",
    "stereo_pair_timeline", "line_attitudes", "retarget_feasibility", "plan_stereo_pair",
    "sample_program", "MIN_LENGTH_M", "look_angle",
]

#: Shortest strip: 3 computation points, so that the yaw acceleration (55) exists.
MIN_LENGTH_M = 3 * LINE_SPACING_M

OPTION_CHOICES = {
    "method": ("exact", "printed"),
    "timeline": ("centred", "as_printed"),            # B-7
    "u_mode": ("offset", "as_printed"),                # B-2
    "ground_rate": ("geocentric", "as_printed"),       # B-9
    "yaw_sign": ("positive", "negative"),              # B-10
    "yaw_end": ("first_line", "as_printed"),           # B-14
    "ground_speed": ("method", "printed", "exact"),    # B-5
    "centre_latitude": ("method", "strip_centre", "track_point"),  # B-16 (c), input delta_z
    "retarget_criterion": ("eigen_axis", "channels", "pitch"),  # B-16
}


def _finite(name, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise StereoInputError(f"{name} must be a number (got {value!r})") from None
    if not math.isfinite(v):
        raise StereoInputError(f"{name} must be finite (got {value!r})")
    return v


@dataclass(frozen=True)
class StereoTask:
    """One stereo-imaging task, SI units. Defaults: the paper's Fig. 3-5 case (section 6).

    ``start_arg_lat_rad`` is the spacecraft argument of latitude at t = 0 (the paper's u, read
    as in B-2); times of the plan are counted from that instant. ``latitude_rad`` is delta_z, the
    latitude of the track point abeam the strip centre (eq. (2), (9)); ``offset_m`` is p, + left of
    the ground track; ``length_m`` is L_u.

    Parameters
    ----------
    altitude_m : float
        Orbit altitude h [m] (r = R_Z + h, eq. (3)).
    inclination_rad : float
        Orbit inclination i [rad], in (0, pi).
    start_arg_lat_rad : float
        Argument of latitude u at t = 0 [rad] (B-2).
    latitude_rad : float
        delta_z [rad], eq. (2), (9).
    offset_m : float
        Cross-track offset p of the strip [m], + left of the ground track.
    length_m : float
        Strip length L_u [m].
    earth_rotation : bool
        Earth rotation on (omega = -w_Z, eq. (4)).
    earth_radius_m : float
        R_Z [m].
    earth_rate_rad_s : float
        w_Z [rad/s].
    mu_m3_s2 : float
        Earth's gravitational parameter [m^3/s^2].
    """

    altitude_m: float = 650e3
    inclination_rad: float = math.radians(98.0)
    start_arg_lat_rad: float = math.radians(60.0)
    latitude_rad: float = math.radians(45.0)
    offset_m: float = 200e3
    length_m: float = 550e3
    earth_rotation: bool = True
    earth_radius_m: float = EARTH_RADIUS_M
    earth_rate_rad_s: float = EARTH_RATE_RAD_S
    mu_m3_s2: float = EARTH_MU_M3_S2

    def __post_init__(self):
        for f in fields(self):
            if f.name != "earth_rotation":
                object.__setattr__(self, f.name, _finite(f.name, getattr(self, f.name)))
        if self.altitude_m <= 0.0:
            raise StereoInputError(f"altitude_m must be > 0 m (got {self.altitude_m!r})")
        if self.earth_radius_m <= 0.0 or self.mu_m3_s2 <= 0.0 or self.earth_rate_rad_s < 0.0:
            raise StereoInputError("earth_radius_m, mu_m3_s2 must be > 0 and earth_rate_rad_s >= 0")
        if not 0.0 < self.inclination_rad < math.pi:
            raise StereoInputError(
                f"inclination_rad must be in (0, pi) (got {self.inclination_rad!r})")
        if self.length_m < MIN_LENGTH_M:
            raise StereoInputError(
                f"length_m must be >= {MIN_LENGTH_M:g} m (3 lines) (got {self.length_m!r})")
        if abs(self.offset_m) >= math.pi / 2 * self.earth_radius_m:
            raise StereoInputError(f"offset_m must be less than a quarter circumference (got {self.offset_m!r})")
        reach = math.pi / 2 - abs(math.pi / 2 - self.inclination_rad)
        if abs(self.latitude_rad) > reach + 1e-12:
            raise StereoInputError(
                f"latitude_rad={self.latitude_rad:.6g} is beyond the orbit's reach "
                f"(|latitude| <= {math.degrees(reach):.3f} deg for inclination "
                f"{math.degrees(self.inclination_rad):.3f} deg)")
        object.__setattr__(self, "earth_rotation", bool(self.earth_rotation))

    @property
    def radius_m(self) -> float:
        """r = R_Z + h [B, eq. (3)]."""
        return self.earth_radius_m + self.altitude_m


@dataclass(frozen=True)
class PlannerOptions:
    """Method and reconstruction choices; defaults are the spec's reconstructions.

    Parameters
    ----------
    method : "exact" (default) | "printed" -- see the module docstring.
    timeline : "centred" (B-7, default) | "as_printed" -- ground time base of (24), (29), (46).
    u_mode : "offset" (B-2, default) | "as_printed" -- U(t) = u + du t, or du t as printed.
    ground_rate : "geocentric" (B-9, default) | "as_printed" -- Z + r or Z in (49)-(51).
    yaw_sign : "positive" (default) | "negative" -- direction of positive yaw (B-10).
    yaw_end : "first_line" (B-14, default) | "as_printed" -- end angle psi_(1,1) or psi_(2,1).
    ground_speed : "method" (default: printed (8) for "printed", exact for "exact") | "printed"
        | "exact" (B-5).
    centre_latitude : what delta_z is the latitude of: "strip_centre" (the input's name: the
        track point T abeam the centre C is solved for, see
        :func:`~stereo_planner.geometry.abeam_argument_of_latitude`) | "track_point" (the
        paper's (2): T itself is at delta_z) | "method" (default: "track_point" for "printed",
        "strip_centre" for "exact").
    retarget_criterion : feasibility of the retarget, B-16 (the Fig. 1 criterion):
        "eigen_axis" (default) -- the single rotation between the attitude at the end of image 1
        and at the start of image 2 (relative to the orbital frame) must fit the agility W:
        W(eigen angle) <= T_2; "channels" -- candidate (a): W(|d roll|) <= T_2 and
        W(|d yaw|) <= T_2; "pitch" -- only (11) and the table range (the paper's own limit).
    require_descending : candidate (c) of B-16 -- every line's track time must lie on the
        descending half of the pass (u in [pi/2, 3pi/2]), where (2) puts the strip (default True).
    max_roll_rad : roll limit; larger |roll| is "not reachable by roll" (default: no limit
        beyond the horizon).
    max_look_angle_rad : look cone of the payload, B-16 candidate (b): the total off-nadir
        angle of the boresight, ``arccos(cos(pitch) cos(roll))`` (angle between body -z and
        the nadir, section 4), must not exceed it on any line of either image (default: no
        limit). The Fig. 1 map's default criterion (:data:`stereo_planner.maps.FIG1_OPTIONS`)
        sets it to 40 deg (:data:`stereo_planner.maps.FIG1_LOOK_CONE_RAD`).
    slew_step_s : step of the retarget grid (56), 1 s in the paper; t_n2 is appended (B-12).
    retarget_tolerance : relative slack on W(angle) <= T_2 (default 1e-3).
    """

    method: str = "exact"
    timeline: str = "centred"
    u_mode: str = "offset"
    ground_rate: str = "geocentric"
    yaw_sign: str = "positive"
    yaw_end: str = "first_line"
    ground_speed: str = "method"
    centre_latitude: str = "method"
    retarget_criterion: str = "eigen_axis"
    require_descending: bool = True
    max_roll_rad: float = math.inf
    max_look_angle_rad: float = math.inf
    slew_step_s: float = 1.0
    retarget_tolerance: float = 1e-3

    def __post_init__(self):
        for name, allowed in OPTION_CHOICES.items():
            v = getattr(self, name)
            if v not in allowed:
                raise StereoInputError(f"{name} must be one of {', '.join(allowed)} (got {v!r})")
        step = _finite("slew_step_s", self.slew_step_s)
        if step <= 0.0:
            raise StereoInputError(f"slew_step_s must be > 0 s (got {self.slew_step_s!r})")
        try:
            mr = float(self.max_roll_rad)
        except (TypeError, ValueError):
            raise StereoInputError(f"max_roll_rad must be a number (got {self.max_roll_rad!r})") from None
        if math.isnan(mr) or mr <= 0.0:
            raise StereoInputError(f"max_roll_rad must be > 0 rad (got {self.max_roll_rad!r})")
        try:
            ml = float(self.max_look_angle_rad)
        except (TypeError, ValueError):
            raise StereoInputError(
                f"max_look_angle_rad must be a number (got {self.max_look_angle_rad!r})") from None
        if math.isnan(ml) or ml <= 0.0:
            raise StereoInputError(f"max_look_angle_rad must be > 0 rad (got {self.max_look_angle_rad!r})")
        tol = _finite("retarget_tolerance", self.retarget_tolerance)
        if tol < 0.0:
            raise StereoInputError(f"retarget_tolerance must be >= 0 (got {tol!r})")
        object.__setattr__(self, "require_descending", bool(self.require_descending))

    @property
    def speed_method(self) -> str:
        """Ground-speed form actually used: "printed" (8) or "exact" (B-5)."""
        return self.method if self.ground_speed == "method" else self.ground_speed

    @property
    def centre_mode(self) -> str:
        """Reading of delta_z actually used: "strip_centre" or "track_point"."""
        if self.centre_latitude != "method":
            return self.centre_latitude
        return "track_point" if self.method == "printed" else "strip_centre"

    def to_dict(self) -> dict:
        """The options as a JSON-ready dict (an infinite limit as None).

        Returns
        -------
        dict
            {field name: value}.
        """
        d = asdict(self)
        d["max_roll_rad"] = None if math.isinf(self.max_roll_rad) else self.max_roll_rad
        d["max_look_angle_rad"] = None if math.isinf(self.max_look_angle_rad) else self.max_look_angle_rad
        return d


@dataclass(frozen=True)
class OrbitPass:
    """Pass quantities that do not depend on the strip length [B, eq. (2)-(9)].

    Parameters
    ----------
    radius_m : float
        r [m], eq. (3).
    du_rad_s : float
        Orbital rate [rad/s], eq. (5).
    omega_rad_s : float
        omega = -w_Z [rad/s], eq. (4); 0 without Earth rotation.
    earth_rate_rad_s : float
        w_Z used [rad/s] (0 without Earth rotation).
    u_z_rad : float
        Argument of latitude of the track point abeam the centre [rad], eq. (2).
    track_angle_rad : float
        A_d [rad], eq. (7).
    ground_speed_m_s : float
        V_c [m/s], eq. (8) or exact (B-5).
    t_z_s : float
        Time of closest approach [s], eq. (9).
    nadir_roll_rad : float
        P [rad], eq. (12).
    """

    radius_m: float              #: r (3)
    du_rad_s: float              #: orbital rate (5)
    omega_rad_s: float           #: omega = -w_Z (4), 0 without Earth rotation
    earth_rate_rad_s: float      #: w_Z used (0 without Earth rotation)
    u_z_rad: float               #: argument of latitude of the track point abeam the centre (2)
    track_angle_rad: float       #: A_d (7)
    ground_speed_m_s: float      #: V_c (8) or exact (B-5)
    t_z_s: float                 #: time of closest approach (9)
    nadir_roll_rad: float        #: P (12)


def orbit_pass(task: StereoTask, options: PlannerOptions = PlannerOptions()) -> OrbitPass:
    """Pass quantities of a task that do not depend on the strip length [B, eq. (2)-(9), (12)].

    Parameters
    ----------
    task : StereoTask
        The imaging task (SI units).
    options : PlannerOptions, optional
        Method and reconstruction choices (they select u_z and the ground speed, B-5).

    Returns
    -------
    OrbitPass
        r (3), du (5), omega (4), u_z (2) or its abeam generalisation, A_d (7), V_c (8) or the exact
        speed (B-5), t_z (9) and P (12).
    """
    r = task.radius_m
    du = float(g.orbital_rate(r, task.mu_m3_s2))
    wz = task.earth_rate_rad_s if task.earth_rotation else 0.0
    if options.centre_mode == "track_point" or task.offset_m == 0.0:
        u_z = float(g.argument_of_latitude_at_latitude(task.latitude_rad, task.inclination_rad))
    else:
        u_z = g.abeam_argument_of_latitude(task.latitude_rad, task.offset_m, task.inclination_rad,
                                           du, wz, task.earth_radius_m)
    ad = float(g.ground_track_angle(u_z, task.inclination_rad, du, wz))
    v = float(g.ground_speed(u_z, task.inclination_rad, du, wz, options.speed_method,
                             task.earth_radius_m))
    t_z = (u_z - task.start_arg_lat_rad) / du
    p_roll = float(g.nadir_roll_angle(task.offset_m, r, task.earth_radius_m))
    return OrbitPass(r, du, -wz, wz, u_z, ad, v, t_z, p_roll)


def pitch_retarget_angle(length_m, ground_speed_m_s, radius_m, table: RetargetTable,
                         earth_radius_m=EARTH_RADIUS_M, n_grid: int = 256):
    """Look angle x, the root of [B, eq. (11)]; the pitch retarget is by 2x (B-6).

    Solves ``(-L_u + 2 R_Z gamma(x)) / V_c - W(2x) = 0`` for the smallest root x in
    ``(0, min(q_max / 2, horizon)]`` (``q_max`` = largest table angle), by a grid scan and bisection.

    Parameters
    ----------
    length_m : array_like
        Strip length L_u [m].
    ground_speed_m_s : array_like
        Ground speed V_c [m/s]; broadcasts with `length_m`.
    radius_m : float
        Orbit radius r [m].
    table : RetargetTable
        Retarget capability W.
    earth_radius_m : float, optional
        R_Z [m].
    n_grid : int, optional
        Points of the scan that brackets the root.

    Returns
    -------
    ndarray or float
        x [rad]; NaN where there is no root (the strip is too long).
    """
    lu = np.asarray(length_m, dtype=float)
    vc = np.asarray(ground_speed_m_s, dtype=float)
    lu, vc = np.broadcast_arrays(lu, vc)
    x_max = min(table.max_angle_rad / 2.0, float(g.horizon_angle(radius_m, earth_radius_m)) * (1 - 1e-9))
    x_min = table.angles_rad[0] / 2.0

    def resid(x, lu_, vc_):
        return (-lu_ + 2.0 * earth_radius_m * g.look_central_angle(x, radius_m, earth_radius_m)) / vc_ \
            - table(2.0 * x)

    grid = x_min + (x_max - x_min) * np.arange(1, n_grid + 1) / n_grid
    f = resid(grid, lu[..., None], vc[..., None])
    pos = f >= 0.0
    has = pos.any(axis=-1)
    k = np.argmax(pos, axis=-1)
    hi = grid[k]
    lo = np.where(k > 0, grid[np.maximum(k - 1, 0)], x_min)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        up = resid(mid, lu, vc) >= 0.0
        hi = np.where(up, mid, hi)
        lo = np.where(up, lo, mid)
    x = np.where(has, 0.5 * (lo + hi), np.nan)
    return x if x.ndim else float(x)


def stereo_pair_timeline(length_m, ground_speed_m_s, t_z_s, look_angle_rad, table: RetargetTable):
    """Timeline of the pair [B, eq. (10), (13)-(20)], vectorised.

    Parameters
    ----------
    length_m : array_like
        Strip length L_u [m].
    ground_speed_m_s : array_like
        Ground speed V_c [m/s].
    t_z_s : float
        Time of closest approach t_z (9) [s].
    look_angle_rad : array_like
        Look angle x, root of (11) [rad].
    table : RetargetTable
        Retarget capability W.

    Returns
    -------
    tuple of ndarray
        ``(dt_image, T_2, t_s, t_n1, t_k1, t_n2, t_k2)`` [s]: image duration L_u / V_c (10), retarget
        time W(2x) (14), total time 2 dt + T_2 (16) and the start/end times (17)-(20).
    """
    dt = np.asarray(length_m, dtype=float) / ground_speed_m_s
    t2 = table(2.0 * np.asarray(look_angle_rad))
    ts = 2.0 * dt + t2
    t_n1 = t_z_s - ts / 2.0
    t_k1 = t_n1 + dt
    t_k2 = t_z_s + ts / 2.0
    t_n2 = t_k2 - dt
    return dt, t2, ts, t_n1, t_k1, t_n2, t_k2


def _arg_lat(task, op, options, t):
    return (task.start_arg_lat_rad if options.u_mode == "offset" else 0.0) + op.du_rad_s * t


def line_attitudes(task: StereoTask, options: PlannerOptions, op: OrbitPass, length_m, dt_image_s,
                   total_s, line_index, image: int) -> dict:
    """Programmed angles of lines of one image.

    Coordinate chain [B, eq. (21)-(47)] with the time base of ``options.timeline`` (B-7) and U(t) of
    ``options.u_mode`` (B-2); pitch (48), roll (52), ground-point rates (49)-(51) (B-9) and yaw (B-10).

    Parameters
    ----------
    task : StereoTask
        The imaging task.
    options : PlannerOptions
        Method and reconstruction choices.
    op : OrbitPass
        Pass quantities of `task` (`orbit_pass`).
    length_m, dt_image_s, total_s : array_like
        L_u [m], image duration [s] and total time t_s [s]; broadcast against `line_index`.
    line_index : array_like of int
        Line numbers n, 1-based.
    image : {0, 1}
        Image j (0 first, 1 second).

    Returns
    -------
    dict of ndarray
        ``t_view_s`` (46) [s], ``t_ground_s`` [s], ``pitch_rad``, ``roll_rad``, ``yaw_rad`` [rad],
        ``look_O_m`` (43) shape (..., 3) [m], ``ground_G_m`` (36) shape (..., 3) [m],
        ``sc_latitude_rad`` (45) [rad].
    """
    r, re = op.radius_m, task.earth_radius_m
    inc = task.inclination_rad
    n = np.asarray(line_index, dtype=float)
    lu = np.asarray(length_m, dtype=float)
    dt_img = np.asarray(dt_image_s, dtype=float)
    ts = np.asarray(total_s, dtype=float)
    t1 = (n - 1.0) * LINE_SPACING_M / op.ground_speed_m_s                 # (23)
    base = op.t_z_s - (dt_img / 2.0 if options.timeline == "centred" else ts / 2.0)  # (24), B-7
    tau = base + t1                                                       # ground time of line n
    t_view = tau + (2 * image - 1) * (ts - dt_img) / 2.0                  # (46)
    rr = np.array([0.0, 0.0, r])                                          # (25)
    if options.method == "printed":
        bt_g = g.orbital_frame_matrix(op.omega_rad_s * tau, inc, _arg_lat(task, op, options, tau))
        aoc = np.array([0.0, 0.0, re]) - rr                               # (26), (28): no-op
        agc = np.einsum("...ji,j->...i", bt_g, aoc + rr)                  # (36)
        p_roll = op.nadir_roll_rad
    else:
        tau_c = base + dt_img / 2.0                                       # centre line time
        u_c = _arg_lat(task, op, options, tau_c)
        bt_g = g.orbital_frame_matrix(op.omega_rad_s * tau_c, inc, u_c)
        track = g.ground_track_angle(u_c, inc, op.du_rad_s, op.earth_rate_rad_s)   # (27)
        sig = ((n - 1.0) * LINE_SPACING_M - lu / 2.0) / re                # along-strip arc
        pc = task.offset_m / re                                           # cross-track arc
        strip = np.stack(np.broadcast_arrays(re * np.sin(sig), re * np.cos(sig) * np.sin(pc),
                                             re * np.cos(sig) * np.cos(pc)), axis=-1)
        rot28 = np.swapaxes(g.rot_z(track), -1, -2)                       # (28): [[c,-s],[s,c]]
        aoc = np.einsum("...ij,...j->...i", rot28, strip - rr)            # (26), (28)
        agc = np.einsum("...ji,...j->...i", bt_g, aoc + rr)               # (36)
        p_roll = 0.0
    u1 = _arg_lat(task, op, options, t_view)                              # (44), B-2
    bt_v = g.orbital_frame_matrix(op.omega_rad_s * t_view, inc, u1)       # (37)-(42), (47)
    look = np.einsum("...ij,...j->...i", bt_v, agc) - rr                  # (43)
    x, y, z = look[..., 0], look[..., 1], look[..., 2]
    pitch = g.pitch_angle(x, z)                                           # (48)
    roll = g.roll_angle(y, z, pitch, p_roll)                              # (52)
    dx, dy, dz = g.ground_point_rates(x, y, z, u1, inc, op.du_rad_s, op.omega_rad_s, r,
                                      options.ground_rate)                # (49)-(51), B-9
    yaw = g.yaw_angle(dx, dy, dz, pitch, roll, 1.0 if options.yaw_sign == "positive" else -1.0)
    return {"t_view_s": t_view, "t_ground_s": tau, "pitch_rad": pitch, "roll_rad": roll,
            "yaw_rad": yaw, "look_O_m": look, "ground_G_m": agc,
            "sc_latitude_rad": np.arcsin(np.sin(u1) * np.sin(inc))}        # (45)


def _euler_matrix(pitch, roll, yaw):
    """R = Ry(pitch) Rx(roll) Rz(yaw): body -> orbital components (section 4 sequence)."""
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    cy, sy = np.cos(yaw), np.sin(yaw)
    shape = np.broadcast(pitch, roll, yaw).shape
    ry = np.zeros(shape + (3, 3)); rx = np.zeros(shape + (3, 3)); rz = np.zeros(shape + (3, 3))
    ry[..., 0, 0] = cp; ry[..., 0, 2] = sp; ry[..., 1, 1] = 1; ry[..., 2, 0] = -sp; ry[..., 2, 2] = cp
    rx[..., 0, 0] = 1; rx[..., 1, 1] = cr; rx[..., 1, 2] = -sr; rx[..., 2, 1] = sr; rx[..., 2, 2] = cr
    rz[..., 0, 0] = cy; rz[..., 0, 1] = -sy; rz[..., 1, 0] = sy; rz[..., 1, 1] = cy; rz[..., 2, 2] = 1
    return ry @ rx @ rz


@dataclass(frozen=True)
class Feasibility:
    """Verdict of a plan: ``feasible`` and, when not, a one-line ``reason``.

    Parameters
    ----------
    feasible : bool
        The plan can be flown.
    reason : str, optional
        One line naming the violated condition (empty when feasible).
    details : dict, optional
        {name: float} of the quantities the verdict compared (margins, angles, times).
    """

    feasible: bool
    reason: str = ""
    details: dict = field(default_factory=dict)


def retarget_feasibility(table: RetargetTable, options: PlannerOptions, t2_s, d_pitch, d_roll,
                         d_yaw, eigen_angle):
    """Vectorised retarget checks of the plan verdict (B-16).

    Parameters
    ----------
    table : RetargetTable
        Retarget capability W.
    options : PlannerOptions
        ``retarget_criterion`` and ``retarget_tolerance`` are used.
    t2_s : array_like
        Retarget time T_2 [s].
    d_pitch, d_roll, d_yaw : array_like
        Angle changes between the end of image 1 and the start of image 2 [rad].
    eigen_angle : array_like
        Angle of the single rotation between the two attitudes [rad].

    Returns
    -------
    ok : ndarray of bool
        True where the retarget is feasible.
    code : ndarray of int
        0 feasible; 2 pitch swing beyond the table; 4 roll/yaw change not achievable in T_2
        ("channels"); 5 eigen-axis rotation not achievable in T_2 ("eigen_axis").
    """
    qmax = table.max_angle_rad
    slack = 1.0 + options.retarget_tolerance
    code = np.zeros(np.shape(t2_s), dtype=int)

    def too_slow(angle):
        a = np.abs(angle)
        w = table(np.minimum(a, qmax))
        return (a > qmax * slack) | (w > t2_s * slack)

    if options.retarget_criterion == "channels":
        code = np.where(too_slow(d_roll) | too_slow(d_yaw), 4, code)
    elif options.retarget_criterion == "eigen_axis":
        code = np.where(too_slow(eigen_angle), 5, code)
    code = np.where(np.abs(d_pitch) > qmax * slack, 2, code)
    return code == 0, code


_REASONS = {
    1: "no root of (11): the strip is too long for the retarget capability W",
    2: "pitch swing beyond the retarget table",
    3: "target not reachable by roll",
    4: "roll or yaw change between the images not achievable within T_2 (criterion 'channels')",
    5: "eigen-axis retarget between the images not achievable within T_2 (criterion 'eigen_axis')",
    6: "strip not on the descending half of the pass (criterion 'require_descending')",
    7: "no track point abeam the strip centre: the centre is out of reach of the pass",
    8: "line outside the look cone (off-nadir angle > max_look_angle_rad)",
}


def look_angle(pitch_rad, roll_rad):
    """Total off-nadir angle of the boresight, ``arccos(cos(pitch) cos(roll))``.

    With the sequence of B-4 the boresight in O is ``(-cos(roll) sin(pitch), sin(roll),
    -cos(roll) cos(pitch))``; its angle from the nadir -Z does not depend on yaw.

    Parameters
    ----------
    pitch_rad, roll_rad : array_like
        Programmed pitch and roll [rad].

    Returns
    -------
    ndarray
        Off-nadir angle [rad].
    """
    return np.arccos(np.clip(np.cos(pitch_rad) * np.cos(roll_rad), -1.0, 1.0))


def _descending_ok(task, op, options, t_first, t_last):
    """All track times of the strip on the descending half (u in [pi/2, 3pi/2] mod 2pi)."""
    u0 = np.mod(_arg_lat(task, op, options, t_first) - np.pi / 2, 2 * np.pi)
    u1 = u0 + op.du_rad_s * (t_last - t_first)
    return (u1 <= np.pi * (1 + 1e-12)) & (u0 <= np.pi)


def _reachable(look, roll, pitch, r, max_roll):
    """Line visible from the SC (above the horizon) and the commanded boresight hits the Earth."""
    x, y, z = look[..., 0], look[..., 1], look[..., 2]
    visible = (x * x + y * y + z * (z + r)) < 0.0
    return visible & (np.abs(roll) <= max_roll)


#: Interior lines per image at which the map evaluates the look cone (B-16 (b)).
_CONE_SAMPLES = 15


def _evaluate_ends(task, options, table, op, lengths, lines=None):
    """Feasibility code of the pair for many strip lengths at once.

    Evaluates lines 1, 2, m-1, m of each image, plus ``_CONE_SAMPLES`` interior lines when a
    look cone is set (the off-nadir angle can peak inside an image). ``lines``: optional
    ``(task, op)`` given to `line_attitudes` instead of ``(task, op)``, for a batch of passes
    whose per-pass fields broadcast against ``lengths`` in ``op`` and carry one more trailing
    (line) axis in ``lines`` (`stereo_planner.maps.max_strip_lengths`).
    """
    lu = np.asarray(lengths, dtype=float)
    line_task, line_op = (task, op) if lines is None else lines
    if np.ndim(op.u_z_rad) == 0 and math.isnan(op.u_z_rad):
        return (np.full(lu.shape, 7), {}), np.full(lu.shape, np.nan)
    x = pitch_retarget_angle(lu, op.ground_speed_m_s, op.radius_m, table, task.earth_radius_m)
    code = np.where(np.isnan(x), 1, 0)
    xs = np.where(np.isnan(x), table.max_angle_rad / 4, x)
    dt, t2, ts, t_n1, t_k1, t_n2, t_k2 = stereo_pair_timeline(lu, op.ground_speed_m_s, op.t_z_s, xs, table)
    m = np.floor(lu / LINE_SPACING_M + 1e-9)
    # lines 1, 2, (interior lines for the look cone, whose maximum can be inside), m-1, m
    cols = [np.ones_like(m), np.full_like(m, 2.0)]
    if math.isfinite(options.max_look_angle_rad):
        frac = np.arange(1, _CONE_SAMPLES + 1) / (_CONE_SAMPLES + 1)
        cols += [np.round(1.0 + f * (m - 1.0)) for f in frac]
    idx = np.stack(cols + [m - 1.0, m], axis=-1)
    col = lambda a: np.asarray(a)[..., None]  # noqa: E731
    im0 = line_attitudes(line_task, options, line_op, col(lu), col(dt), col(ts), idx, 0)
    im1 = line_attitudes(line_task, options, line_op, col(lu), col(dt), col(ts), idx, 1)
    res = _ends_code(task, options, table, op, im0, im1, t2, -1, 0, 1, dt, code)
    return res, x


def _ends_code(task, options, table, op, im0, im1, t2, i_m, i_1, i_2, dt, code):
    reach = np.all(_reachable(im0["look_O_m"], im0["roll_rad"], im0["pitch_rad"], op.radius_m,
                              options.max_roll_rad), axis=-1) \
        & np.all(_reachable(im1["look_O_m"], im1["roll_rad"], im1["pitch_rad"], op.radius_m,
                            options.max_roll_rad), axis=-1)
    yaw_end = im1["yaw_rad"][..., i_2 if options.yaw_end == "as_printed" else i_1]
    d_p = im1["pitch_rad"][..., i_1] - im0["pitch_rad"][..., i_m]
    d_r = im1["roll_rad"][..., i_1] - im0["roll_rad"][..., i_m]
    d_y = yaw_end - im0["yaw_rad"][..., i_m]
    r0 = _euler_matrix(im0["pitch_rad"][..., i_m], im0["roll_rad"][..., i_m], im0["yaw_rad"][..., i_m])
    r1 = _euler_matrix(im1["pitch_rad"][..., i_1], im1["roll_rad"][..., i_1], yaw_end)
    tr = np.einsum("...ji,...ji->...", r0, r1)
    eig = np.arccos(np.clip((tr - 1.0) / 2.0, -1.0, 1.0))
    ok, rcode = retarget_feasibility(table, options, t2, d_p, d_r, d_y, eig)
    out = np.where(code != 0, code, 0)
    out = np.where((out == 0) & ~reach, 3, out)
    out = np.where((out == 0) & ~ok, rcode, out)
    beta0 = np.max(look_angle(im0["pitch_rad"], im0["roll_rad"]), axis=-1)
    beta1 = np.max(look_angle(im1["pitch_rad"], im1["roll_rad"]), axis=-1)
    beta = np.maximum(beta0, beta1)
    out = np.where((out == 0) & (beta > options.max_look_angle_rad), 8, out)
    if options.require_descending:
        desc = _descending_ok(task, op, options, im0["t_ground_s"][..., i_1], im0["t_ground_s"][..., -1])
        out = np.where((out == 0) & ~desc, 6, out)
    return out, {"d_pitch_rad": d_p, "d_roll_rad": d_r, "d_yaw_rad": d_y, "eigen_angle_rad": eig,
                 "max_look_angle_rad": beta}


# --------------------------------------------------------------------------------------------
# Plan containers
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Timeline:
    """Imaging timeline [B, eq. (9), (10), (13)-(20)]; times in s from t = 0 (U = u).

    Parameters
    ----------
    t_z_s : float
        Time of closest approach [s], eq. (9).
    t_n1_s, t_k1_s : float
        Start and end of image 1 [s], eq. (13)-(20).
    t_n2_s, t_k2_s : float
        Start and end of image 2 [s].
    image_duration_s : float
        delta t = T_1 = T_3 [s], eq. (10).
    slew_duration_s : float
        T_2 = W(2x) [s], eq. (14).
    total_s : float
        t_s [s], eq. (16).
    look_angle_rad : float
        x [rad], root of eq. (11).
    nadir_roll_rad : float
        P [rad], eq. (12).
    ground_speed_m_s : float
        V_c [m/s], eq. (8) or exact.
    line_interval_s : float
        100 m / V_c [s] (B-1).
    n_lines : int
        m, eq. (21).
    """

    t_z_s: float
    t_n1_s: float
    t_k1_s: float
    t_n2_s: float
    t_k2_s: float
    image_duration_s: float      #: delta t (10) = T_1 = T_3
    slew_duration_s: float       #: T_2 = W(2x) (14)
    total_s: float               #: t_s (16)
    look_angle_rad: float        #: x, root of (11)
    nadir_roll_rad: float        #: P (12)
    ground_speed_m_s: float      #: V_c (8) or exact
    line_interval_s: float       #: 100 m / V_c (B-1)
    n_lines: int                 #: m (21)


@dataclass(frozen=True, eq=False)
class ImageLines:
    """Per-line programme of one image: times and (pitch, roll, yaw) columns.

    ``angles_rad``, ``rates_rad_s``, ``accels_rad_s2`` have shape (m, 3); rates and accelerations
    are the backward differences of (54)-(55) over 100 m / V_c (first entries repeated).
    ``ground_G_m`` (m, 3) is the Earth-fixed ground point (36) of each line.

    Parameters
    ----------
    t_s : ndarray, shape (m,)
        Line times [s from t = 0].
    angles_rad : ndarray, shape (m, 3)
        (pitch, roll, yaw) [rad].
    rates_rad_s : ndarray, shape (m, 3)
        Their rates [rad/s], eq. (54).
    accels_rad_s2 : ndarray, shape (m, 3)
        Their accelerations [rad/s^2], eq. (55).
    ground_G_m : ndarray, shape (m, 3)
        Earth-fixed ground point of each line [m], eq. (36).
    sc_latitude_rad : ndarray, shape (m,)
        Spacecraft latitude at each line [rad].
    """

    t_s: np.ndarray
    angles_rad: np.ndarray
    rates_rad_s: np.ndarray
    accels_rad_s2: np.ndarray
    ground_G_m: np.ndarray
    sc_latitude_rad: np.ndarray


@dataclass(frozen=True, eq=False)
class SlewProfile:
    """Retarget between the images on the grid (56) [B, eq. (56)-(77)], columns pitch/roll/yaw.

    Parameters
    ----------
    t_s : ndarray, shape (K,)
        Grid times [s from t = 0], eq. (56).
    angles_rad, rates_rad_s, accels_rad_s2 : ndarray, shape (K, 3)
        Angles [rad], rates [rad/s], accelerations [rad/s^2] on the grid.
    start_angles_rad : ndarray, shape (3,)
        chi at line m of image 1 [rad].
    end_angles_rad : ndarray, shape (3,)
        chi at line 1 of image 2 [rad] (yaw: B-14).
    start_rates_rad_s : ndarray, shape (3,)
        Rates at the start [rad/s], eq. (57), (64), (71).
    end_rates_rad_s : ndarray, shape (3,)
        Rates at the end [rad/s], eq. (58), (65), (72).
    accel_levels_rad_s2 : ndarray, shape (2, 3)
        a1, a2 of eq. (59), (66), (73) [rad/s^2].
    """

    t_s: np.ndarray
    angles_rad: np.ndarray
    rates_rad_s: np.ndarray
    accels_rad_s2: np.ndarray
    start_angles_rad: np.ndarray   #: chi at line m of image 1
    end_angles_rad: np.ndarray     #: chi at line 1 of image 2 (yaw: B-14)
    start_rates_rad_s: np.ndarray  #: (57), (64), (71)
    end_rates_rad_s: np.ndarray    #: (58), (65), (72)
    accel_levels_rad_s2: np.ndarray  #: (2, 3): a1, a2 of (59), (66), (73)


@dataclass(frozen=True, eq=False)
class Program:
    """The whole-pass programme sampled at a fixed step: t, angles, rates, accelerations.

    ``phase`` is 0 in image 1, 1 in the retarget, 2 in image 2.

    Parameters
    ----------
    t_s : ndarray, shape (K,)
        Sample times [s from t = 0].
    angles_rad, rates_rad_s, accels_rad_s2 : ndarray, shape (K, 3)
        (pitch, roll, yaw) [rad], rates [rad/s], accelerations [rad/s^2].
    phase : ndarray of int, shape (K,)
        0 image 1, 1 retarget, 2 image 2.
    """

    t_s: np.ndarray
    angles_rad: np.ndarray
    rates_rad_s: np.ndarray
    accels_rad_s2: np.ndarray
    phase: np.ndarray


@dataclass(frozen=True, eq=False)
class StereoPlan:
    """Result of :func:`plan_stereo_pair`. ``timeline``, ``images`` and ``slew`` are None when
    there is no root of (11).

    Parameters
    ----------
    task : StereoTask
        The task planned.
    options : PlannerOptions
        The options used.
    table : RetargetTable
        The agility table W used.
    feasibility : Feasibility
        The verdict.
    timeline : Timeline, optional
        The imaging timeline.
    images : tuple of 2 ImageLines, optional
        The per-line programmes of the two images.
    slew : SlewProfile, optional
        The retarget between them.
    """

    task: StereoTask
    options: PlannerOptions
    table: RetargetTable
    feasibility: Feasibility
    timeline: Timeline | None = None
    images: tuple | None = None
    slew: SlewProfile | None = None

    def program(self, step_s: float = 1.0) -> Program:
        """Whole-pass programme sampled every ``step_s`` (see :func:`sample_program`).

        Parameters
        ----------
        step_s : float, optional
            Sample step [s].

        Returns
        -------
        Program
            The programme over [t_n1, t_k2].
        """
        return sample_program(self, step_s)

    def summary(self) -> dict:
        """JSON-ready summary: timeline, feasibility, method and options (degrees added).

        Returns
        -------
        dict
            The summary (task, retarget table, timeline, image angle ranges, details).
        """
        out = {"feasible": self.feasibility.feasible, "reason": self.feasibility.reason,
               "method": self.options.method, "options": self.options.to_dict(),
               "task": asdict(self.task), "retarget_table": self.table.to_dict()}
        tl = self.timeline
        if tl is not None:
            out["timeline"] = asdict(tl)
            out["timeline"]["look_angle_deg"] = math.degrees(tl.look_angle_rad)
            out["timeline"]["nadir_roll_deg"] = math.degrees(tl.nadir_roll_rad)
        if self.images is not None:
            out["images"] = []
            for im in self.images:
                a = np.degrees(im.angles_rad)
                out["images"].append({
                    "first_line_deg": dict(zip(("pitch", "roll", "yaw"), a[0].tolist())),
                    "last_line_deg": dict(zip(("pitch", "roll", "yaw"), a[-1].tolist())),
                    "range_deg": dict(zip(("pitch", "roll", "yaw"), np.ptp(a, axis=0).tolist()))})
        out["details"] = {k: float(v) for k, v in self.feasibility.details.items()}
        return out

    def to_json(self, **kw) -> str:
        """The `summary` as JSON text.

        Parameters
        ----------
        **kw
            Keyword arguments of json.dumps (indent, ...).

        Returns
        -------
        str
            JSON.
        """
        return json.dumps(self.summary(), **kw)


def _backward_diff(a, dt):
    """(54)-(55): backward difference along axis 0, first entry repeated."""
    d = np.empty_like(a)
    d[1:] = (a[1:] - a[:-1]) / dt
    d[0] = d[1]
    return d


def _default_table():
    return bang_bang_retarget_table()


def plan_stereo_pair(task: StereoTask, options: PlannerOptions | None = None,
                     table: RetargetTable | None = None) -> StereoPlan:
    """Plan the stereo pair of a task (the consolidated algorithm of paper B, (1)-(77)).

    Never raises for a valid but infeasible task: the returned plan carries the verdict and reason.

    Parameters
    ----------
    task : StereoTask
        The imaging task.
    options : PlannerOptions, optional
        Method and reconstruction choices (default: the reconstructions, B-n).
    table : RetargetTable, optional
        Retarget capability W (default: `bang_bang_retarget_table`, B-3).

    Returns
    -------
    StereoPlan
        Feasibility, timeline, the per-line programme of both images and the retarget slew
        (grid (56) with t_n2 appended, B-12; end rates by one-sided differences, B-13).

    Raises
    ------
    StereoInputError
        For invalid input.
    """
    options = PlannerOptions() if options is None else options
    table = _default_table() if table is None else table
    if not isinstance(task, StereoTask):
        raise StereoInputError("task must be a StereoTask")
    op = orbit_pass(task, options)
    if math.isnan(op.u_z_rad):
        return StereoPlan(task, options, table, Feasibility(False, _REASONS[7]))
    x = pitch_retarget_angle(task.length_m, op.ground_speed_m_s, op.radius_m, table,
                             task.earth_radius_m)
    if np.isnan(x):
        return StereoPlan(task, options, table, Feasibility(False, _REASONS[1]))
    dt, t2, ts, t_n1, t_k1, t_n2, t_k2 = (float(v) for v in stereo_pair_timeline(
        task.length_m, op.ground_speed_m_s, op.t_z_s, x, table))
    m = int(math.floor(task.length_m / LINE_SPACING_M + 1e-9))
    dtl = LINE_SPACING_M / op.ground_speed_m_s
    timeline = Timeline(op.t_z_s, t_n1, t_k1, t_n2, t_k2, dt, t2, ts, float(x),
                        op.nadir_roll_rad, op.ground_speed_m_s, dtl, m)
    idx = np.arange(1, m + 1)
    ims, raw = [], []
    for j in (0, 1):
        la = line_attitudes(task, options, op, task.length_m, dt, ts, idx, j)
        ang = np.stack([la["pitch_rad"], la["roll_rad"], la["yaw_rad"]], axis=-1)
        rate = _backward_diff(ang, dtl)
        acc = _backward_diff(rate, dtl)
        acc[1] = acc[2]
        ims.append(ImageLines(la["t_view_s"], ang, rate, acc, la["ground_G_m"], la["sc_latitude_rad"]))
        raw.append(la)
    code, det = _ends_code(task, options, table, op, raw[0], raw[1], t2, -1, 0, 1, dt,
                           np.zeros((), dtype=int))
    # reachability over every line (ends_code sees all lines here)
    code = int(code)
    details = {k: float(v) for k, v in det.items()}
    details["max_abs_roll_rad"] = float(max(np.abs(im.angles_rad[:, 1]).max() for im in ims))
    if code == 0:
        feas = Feasibility(True, "", details)
    else:
        reason = _REASONS[code]
        if code == 2:
            reason += f" (|d pitch| = {math.degrees(abs(details['d_pitch_rad'])):.2f} deg > " \
                      f"{math.degrees(table.max_angle_rad):.2f} deg)"
        elif code == 5:
            reason += f" (eigen angle {math.degrees(details['eigen_angle_rad']):.2f} deg, " \
                      f"pitch swing {math.degrees(abs(details['d_pitch_rad'])):.2f} deg, " \
                      f"2x = {math.degrees(2 * x):.2f} deg, T_2 = W(2x) = {t2:.2f} s)"
        elif code == 8:
            reason += f" ({math.degrees(details['max_look_angle_rad']):.2f} deg > " \
                      f"{math.degrees(options.max_look_angle_rad):.2f} deg)"
        feas = Feasibility(False, reason, details)
    # retarget slew (56)-(77)
    a0, a1 = ims[0].angles_rad, ims[1].angles_rad
    start = a0[-1].copy()
    end = a1[0].copy()
    if options.yaw_end == "as_printed":
        end[2] = a1[1, 2]                                                 # B-14 printed
    w_n = (a0[-1] - a0[-2]) / dtl                                         # (57), (64), (71), B-13
    w_k = (a1[1] - a1[0]) / dtl                                           # (58), (65), (72)
    n_steps = int(math.floor(t2 / options.slew_step_s + 1e-9))
    tv = t_k1 + options.slew_step_s * np.arange(n_steps + 1)              # (56)
    if t_n2 - tv[-1] > 1e-9:
        tv = np.append(tv, t_n2)                                          # B-12
    cols = [retarget_slew_profile(tv, t_k1, t2, start[c], end[c], w_n[c], w_k[c]) for c in range(3)]
    from .retarget import slew_accelerations
    lv = np.array(slew_accelerations(end - start, t2, w_n, w_k))
    slew = SlewProfile(tv, np.stack([c[0] for c in cols], -1), np.stack([c[1] for c in cols], -1),
                       np.stack([c[2] for c in cols], -1), start, end, w_n, w_k, lv)
    return StereoPlan(task, options, table, feas, timeline, tuple(ims), slew)


def _sample_grid(t_start_s, t_end_s, step_s):
    """Sample times ``t_start + k step`` up to ``t_end`` [s], ``t_end`` appended when the grid
    misses it by more than 1 ns; `StereoInputError` unless ``step_s`` is finite and > 0."""
    step = _finite("step_s", step_s)
    if step <= 0.0:
        raise StereoInputError(f"step_s must be > 0 s (got {step_s!r})")
    n = int(math.floor((t_end_s - t_start_s) / step + 1e-9))
    t = t_start_s + step * np.arange(n + 1)
    if t_end_s - t[-1] > 1e-9:
        t = np.append(t, t_end_s)
    return t


def sample_program(plan: StereoPlan, step_s: float = 1.0) -> Program:
    """Sample the whole pass [t_n1, t_k2] of a plan at a fixed step (t_k2 appended).

    Images: line values interpolated linearly in time (held beyond the last line); retarget: the
    two-segment profile (59)-(77) at the sample times.

    Parameters
    ----------
    plan : StereoPlan
        A plan with a timeline.
    step_s : float, optional
        Sample step [s], > 0.

    Returns
    -------
    Program
        Times [s], angles [rad], rates [rad/s], accelerations [rad/s^2] (columns pitch, roll, yaw)
        and the phase of each sample (0 image 1, 1 retarget, 2 image 2).
    """
    tl = plan.timeline
    if tl is None:
        _sample_grid(0.0, 0.0, step_s)             # a bad step is named first
        raise StereoInputError("plan has no timeline (no root of (11)); nothing to sample")
    t = _sample_grid(tl.t_n1_s, tl.t_k2_s, step_s)
    phase = np.where(t < tl.t_k1_s, 0, np.where(t <= tl.t_n2_s, 1, 2))
    ang = np.empty((t.size, 3)); rate = np.empty_like(ang); acc = np.empty_like(ang)
    sl = plan.slew
    for c in range(3):
        s = retarget_slew_profile(t, tl.t_k1_s, tl.slew_duration_s, sl.start_angles_rad[c],
                                  sl.end_angles_rad[c], sl.start_rates_rad_s[c], sl.end_rates_rad_s[c])
        for k, (im, ph) in enumerate(((plan.images[0], 0), (plan.images[1], 2))):
            sel = phase == ph
            ang[sel, c] = np.interp(t[sel], im.t_s, im.angles_rad[:, c])
            rate[sel, c] = np.interp(t[sel], im.t_s, im.rates_rad_s[:, c])
            acc[sel, c] = np.interp(t[sel], im.t_s, im.accels_rad_s2[:, c])
        sel = phase == 1
        ang[sel, c], rate[sel, c], acc[sel, c] = s[0][sel], s[1][sel], s[2][sel]
    return Program(t, ang, rate, acc, phase)
