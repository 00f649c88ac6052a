"""Tri-stereo triplet of a WGS-84 strip on the real orbit (issue 17, item 3's option).

The reference is the Pleiades tri-stereo acquisition: a forward, a near-nadir and a backward view
of the same strip on one pass, every line seen three times. The scan, the attitude of a line, the
retarget profile and the feasibility checks are the pair's (`real_planner`, whose private helpers
this module calls); only the timeline differs.

Timeline (chosen: the middle image fixed on t_c, each retarget at its own smallest spacing).
Line n (signed distance s_n from the strip centre, scan speed V) is imaged at

* image 1 (forward):      ``t_c - D_a + s_n / V``
* image 2 (near nadir):   ``t_c + s_n / V``
* image 3 (backward):     ``t_c + D_b + s_n / V``

t_c being the instant the strip centre is abeam (pitch 0), so the middle image sees the centre
line at nadir along the track, the Pleiades "near-nadir" view. Each retarget is solved exactly like
the pair's: ``T_2a = D_a - T_1`` is the smallest root of ``T_2a = W(eigen angle between the end of
image 1 and the start of image 2)``, ``T_2b = D_b - T_1`` the smallest root of the same equation
for image 2 -> image 3 (T_1 = (m - 1) 100 m / V). With image 2 fixed the two equations are
independent, so each retarget takes the least time its rotation allows and the triplet is as short
as the pair's rule permits (total ``3 T_1 + T_2a + T_2b``).

Why not symmetric (D_a = D_b forced): on the real orbit and the turning Earth the two retargets
are not mirror images (the Earth's rotation skews both looks the same way across the track, and
the orbit's radius and speed change along the pass), so the two roots differ (by 0.1-0.3 s on the
test cases, e.g. 33.14 s and 32.96 s for a 300 km strip at 45 deg); forcing the larger for both
would only lengthen the pass and the backward look, without a stereo gain (the B/H of 1-2 and 2-3
differ by < 1 % as it is), and the stretched retarget would no longer be a root of the rule. The
asymmetry is reported (`RealTripletTimeline.slew_durations_s`).

Feasibility (a verdict, not an exception): the strip is no longer than a triplet can image
(:func:`longest_triplet_strip_m`; longer than any *pair* raises `real_planner.StripTooLongError`
as the pair does), both roots exist within the table and the ephemeris window, every line of the
three images is seen within the look cone and above the minimum elevation, the Sun is high enough
at t_c (`real_planner._verdict` on the larger eigen angle).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .access import AccessConstraints, Pass
from .ellipsoid import GroundStrip
from .errors import StereoInputError
from .planner import Feasibility, Program, _sample_grid
from .real_planner import (RealPlannerOptions, RealStereoPlan, StripTooLongError, _eigen_angle,
                           _first_root, _line_images, _retarget_between, _retarget_residual,
                           _scan, _strip_lines, _verdict, longest_stereo_strip_m)
from .retarget import RetargetTable, bang_bang_retarget_table, retarget_slew_profile

__all__ = ["RealTripletTimeline", "RealTripletPlan", "plan_real_stereo_triplet",
           "sample_triplet_program", "longest_triplet_strip_m", "triplet_metrics", "VIEW_NAMES",
           "TRIPLET_PAIRS"]

#: The views of a triplet in time order.
VIEW_NAMES = ("forward", "near-nadir", "backward")
#: The image pairs whose stereo metrics a triplet reports (0-based image indices).
TRIPLET_PAIRS = ((0, 1), (1, 2), (0, 2))
#: (a, b) of each retarget: the images before/after it are D a and D b from t_c
#: (`real_planner._retarget_residual`).
_RETARGET_OFFSETS = ((-1.0, 0.0), (0.0, 1.0))
_RETARGET_NAMES = ("forward -> near-nadir", "near-nadir -> backward")


@dataclass(frozen=True)
class RealTripletTimeline:
    """Timeline of a real triplet, s after the epoch (module docstring).

    Parameters
    ----------
    t_closest_s : float
        t_c, the strip centre abeam (pitch 0); image 2 is centred on it [s].
    t_n1_s, t_k1_s, t_n2_s, t_k2_s, t_n3_s, t_k3_s : float
        Start and end of images 1, 2, 3 [s].
    image_duration_s : float
        T_1 = (m - 1) 100 m / V [s].
    slew_durations_s : tuple of float
        (T_2a, T_2b), the retargets 1 -> 2 and 2 -> 3 [s].
    total_s : float
        t_k3 - t_n1 [s].
    eigen_angles_rad : tuple of float
        Rotations of the two retargets [rad].
    scan_speed_m_s : float
        V [m/s].
    line_interval_s : float
        100 m / V [s].
    n_lines : int
        m, lines per image.
    reversed_scan : bool
        Lines imaged against the strip's azimuth.
    """

    t_closest_s: float
    t_n1_s: float
    t_k1_s: float
    t_n2_s: float
    t_k2_s: float
    t_n3_s: float
    t_k3_s: float
    image_duration_s: float
    slew_durations_s: tuple
    total_s: float
    eigen_angles_rad: tuple
    scan_speed_m_s: float
    line_interval_s: float
    n_lines: int
    reversed_scan: bool

    @property
    def image_spans_s(self) -> tuple:
        """((t_n1, t_k1), (t_n2, t_k2), (t_n3, t_k3)) [s]."""
        return ((self.t_n1_s, self.t_k1_s), (self.t_n2_s, self.t_k2_s), (self.t_n3_s, self.t_k3_s))


@dataclass(frozen=True, eq=False)
class RealTripletPlan:
    """Result of :func:`plan_real_stereo_triplet`; ``timeline``/``images``/``slews`` are None when
    no triplet could be laid out (the reason says why).

    Parameters
    ----------
    strip, ephemeris, pass_, options, constraints, table
        As for `real_planner.RealStereoPlan`.
    feasibility : Feasibility
        Verdict, reason and details.
    timeline : RealTripletTimeline, optional
    images : tuple of RealImage, optional
        Forward, near-nadir, backward (`real_planner.RealImage`, the same lines in the same order).
    slews : tuple of SlewProfile, optional
        The retargets 1 -> 2 and 2 -> 3.
    sun_elevation_rad, sun_azimuth_rad : float, optional
        Sun at the strip centre at t_c [rad] (azimuth clockwise from north).
    """

    strip: GroundStrip
    ephemeris: object
    pass_: Pass
    options: RealPlannerOptions
    constraints: AccessConstraints
    table: RetargetTable
    feasibility: Feasibility
    timeline: RealTripletTimeline | None = None
    images: tuple | None = None
    slews: tuple | None = None
    sun_elevation_rad: float = float("nan")
    sun_azimuth_rad: float = float("nan")

    #: number of views (a pair's plans have 2)
    n_views = 3

    def program(self, step_s: float = 1.0) -> Program:
        """Whole-triplet programme at a fixed step (:func:`sample_triplet_program`).

        Parameters
        ----------
        step_s : float, optional
            Sample step [s].

        Returns
        -------
        Program
            Times, angles, rates, accelerations and the phase of each sample (0 image 1,
            1 retarget, 2 image 2, 3 retarget, 4 image 3).
        """
        return sample_triplet_program(self, step_s)

    def summary(self) -> dict:
        """JSON-ready summary: `RealStereoPlan.summary`'s (the same fields, applied to this plan)
        with ``acquisition = "triplet"`` and the UTC times of image 3.

        Returns
        -------
        dict
        """
        out = {"acquisition": "triplet", **RealStereoPlan.summary(self)}
        tl = out.get("timeline")
        if tl is not None:
            ep = self.ephemeris.epoch
            for k in ("t_n3_s", "t_k3_s"):
                tl[k.replace("_s", "_utc")] = str(ep.datetime64_utc(tl[k])) + "Z"
            tl["slew_durations_s"] = list(tl["slew_durations_s"])
            tl["eigen_angles_rad"] = list(tl["eigen_angles_rad"])
        return out


def longest_triplet_strip_m(radius_m, target_radius_m, table: RetargetTable, max_off_nadir_rad):
    """Upper bound on a tri-stereo strip's length.

    The forward image must end looking at the last line while the near-nadir image starts on the
    first (one strip length behind) with no time to retarget, so the strip is at most the ground
    distance between the nadir and a look of ``x = min(q_max, max_off_nadir)``: half the pair's
    bound (`real_planner.longest_stereo_strip_m`) with x in place of the pair's ``q_max / 2``.

    Parameters
    ----------
    radius_m : float
        Spacecraft's geocentric distance [m].
    target_radius_m : float
        Target's geocentric distance [m].
    table : RetargetTable
        Retarget capability W (its largest angle q_max).
    max_off_nadir_rad : float
        Look cone [rad].

    Returns
    -------
    float
        Length [m].
    """
    x = min(table.max_angle_rad, max_off_nadir_rad)
    s = min(1.0, radius_m / target_radius_m * math.sin(x))
    return target_radius_m * (math.asin(s) - x)


def plan_real_stereo_triplet(strip: GroundStrip, ephemeris, pass_: Pass | None = None,
                             table: RetargetTable | None = None,
                             options: RealPlannerOptions | None = None,
                             constraints: AccessConstraints | None = None) -> RealTripletPlan:
    """Plan a tri-stereo triplet of a strip on one pass of the real orbit (module docstring).

    Parameters
    ----------
    strip : GroundStrip
        The strip (WGS-84 geodesic).
    ephemeris : OrbitEphemeris
        Orbit sampled over a window that contains the pass and the triplet.
    pass_ : Pass, optional
        The pass; default the first pass of the strip centre in the window.
    table : RetargetTable, optional
        Retarget capability W (default `bang_bang_retarget_table`, 70 deg in 45 s).
    options : RealPlannerOptions, optional
    constraints : AccessConstraints, optional

    Returns
    -------
    RealTripletPlan
        Verdict with the reason, timeline, per-line programmes of the three images, two retargets.

    Raises
    ------
    StripTooLongError
        If the strip is longer than any stereo *pair* of this orbit (as the pair planner).
    StereoInputError
        For other invalid input (including `access.NoPassError`).
    """
    options = RealPlannerOptions() if options is None else options
    table = bang_bang_retarget_table() if table is None else table
    constraints = AccessConstraints() if constraints is None else constraints
    if not isinstance(strip, GroundStrip):
        raise StereoInputError("strip must be a GroundStrip")
    g_lines, lat_l, lon_l, m, centre, pass_ = _strip_lines(strip, ephemeris, pass_, options,
                                                           constraints)
    r_c = float(np.linalg.norm(ephemeris.state_itrs(pass_.t_closest_s)[0]))
    r_t = float(np.linalg.norm(centre))
    l_pair = longest_stereo_strip_m(r_c, r_t, table, constraints.max_off_nadir_rad)
    if strip.length_m > 1.05 * l_pair:
        raise StripTooLongError(
            f"strip length {strip.length_m / 1e3:.1f} km exceeds the longest stereo strip of this "
            f"orbit ({l_pair / 1e3:.1f} km), a fortiori a tri-stereo one")
    t_c, speed, rev, g_lines, lat_l, lon_l, s, dtl, t1, sun_el, sun_az = _scan(
        strip, ephemeris, pass_, options, g_lines, lat_l, lon_l, centre)
    base = dict(strip=strip, ephemeris=ephemeris, pass_=pass_, options=options,
                constraints=constraints, table=table, sun_elevation_rad=sun_el, sun_azimuth_rad=sun_az)
    l_tri = longest_triplet_strip_m(r_c, r_t, table, constraints.max_off_nadir_rad)
    if strip.length_m > 1.05 * l_tri:
        return RealTripletPlan(feasibility=Feasibility(
            False, f"strip length {strip.length_m / 1e3:.1f} km exceeds the longest tri-stereo "
                   f"strip of this orbit ({l_tri / 1e3:.1f} km: nadir to a look of "
                   f"{math.degrees(min(table.max_angle_rad, constraints.max_off_nadir_rad)):.1f} deg "
                   f"with no time to retarget)"), **base)
    g_ends = np.stack([g_lines[-1], g_lines[0]])
    w_max = float(table(table.max_angle_rad))
    t2 = []
    for (a, b), name in zip(_RETARGET_OFFSETS, _RETARGET_NAMES):
        root = _first_root(_retarget_residual(ephemeris, table, t_c, t1, s, speed, g_ends, a, b),
                           0.0, 1.5 * w_max, 4)
        if not math.isfinite(root):
            reach = 1.5 * t1 + 1.5 * w_max
            if t_c - reach < ephemeris.t_start_s or t_c + reach > ephemeris.t_end_s:
                why = "the triplet does not fit in the ephemeris window (widen the window)"
            else:
                why = (f"no retarget time T_2 = W(eigen angle) exists for the {name} retarget: the "
                       f"strip is too long for a triplet with the retarget capability W on this pass")
            return RealTripletPlan(feasibility=Feasibility(False, why), **base)
        t2.append(float(root))
    d_a, d_b = t1 + t2[0], t1 + t2[1]
    t_img = np.concatenate([t_c - d_a + s / speed, t_c + s / speed, t_c + d_b + s / speed])
    images, f = _line_images(ephemeris, t_c, t_img, g_lines, lat_l, lon_l, dtl)
    eig = tuple(float(_eigen_angle(f["r_ob"][k * m - 1], f["r_ob"][k * m])) for k in (1, 2))
    spans = [(float(im.t_s[0]), float(im.t_s[-1])) for im in images]
    timeline = RealTripletTimeline(t_c, *spans[0], *spans[1], *spans[2], t1, tuple(t2),
                                   spans[2][1] - spans[0][0], eig, speed, dtl, m, bool(rev))
    slews = tuple(_retarget_between(images[k], images[k + 1], spans[k][1], spans[k + 1][0], t2[k],
                                    dtl, options.slew_step_s) for k in (0, 1))
    max_off = float(max(im.off_nadir_rad.max() for im in images))
    min_el = float(min(im.elevation_rad.min() for im in images))
    details = {"eigen_angle_1_rad": eig[0], "eigen_angle_2_rad": eig[1],
               "slew_duration_1_s": t2[0], "slew_duration_2_s": t2[1],
               "max_off_nadir_rad": max_off, "min_elevation_rad": min_el,
               "sun_elevation_rad": sun_el}
    reason = _verdict(max(eig), max_off, min_el, sun_el, table, constraints, options)
    return RealTripletPlan(feasibility=Feasibility(not reason, reason, details), timeline=timeline,
                           images=tuple(images), slews=slews, **base)


def sample_triplet_program(plan: RealTripletPlan, step_s: float = 1.0) -> Program:
    """Sample a triplet's programme [t_n1, t_k3] at a fixed step (t_k3 appended), as
    `planner.sample_program` does a pair's: images interpolated linearly between their lines,
    retargets the two-segment profile (59)-(77).

    Parameters
    ----------
    plan : RealTripletPlan
        A plan with a timeline.
    step_s : float, optional
        Sample step [s], > 0.

    Returns
    -------
    Program
        Times [s], angles [rad], rates [rad/s], accelerations [rad/s^2] (pitch, roll, yaw) and the
        phase of each sample: 0 image 1, 1 retarget, 2 image 2, 3 retarget, 4 image 3.
    """
    tl = plan.timeline
    if tl is None:
        _sample_grid(0.0, 0.0, step_s)             # a bad step is named first
        raise StereoInputError("triplet has no timeline; nothing to sample")
    t = _sample_grid(tl.t_n1_s, tl.t_k3_s, step_s)
    phase = np.select([t < tl.t_k1_s, t <= tl.t_n2_s, t < tl.t_k2_s, t <= tl.t_n3_s], [0, 1, 2, 3], 4)
    out = [np.empty((t.size, 3)) for _ in range(3)]
    for k, im in enumerate(plan.images):
        sel = phase == 2 * k
        for c in range(3):
            for o, v in zip(out, (im.angles_rad, im.rates_rad_s, im.accels_rad_s2)):
                o[sel, c] = np.interp(t[sel], im.t_s, v[:, c])
    for k, (sl, t2) in enumerate(zip(plan.slews, tl.slew_durations_s)):
        sel = phase == 2 * k + 1
        for c in range(3):
            prof = retarget_slew_profile(t[sel], sl.t_s[0], t2, sl.start_angles_rad[c],
                                         sl.end_angles_rad[c], sl.start_rates_rad_s[c],
                                         sl.end_rates_rad_s[c])
            for o, v in zip(out, prof):
                o[sel, c] = v
    return Program(t, *out, phase)


def triplet_metrics(plan: RealTripletPlan, focal_length_m, pixel_pitch_m) -> dict:
    """Stereo metrics of the image pairs 1-2, 2-3 and 1-3 at the strip centre
    (`footprints.stereo_metrics` of each pair, whose geometry is `products.pair_metrics`).

    Parameters
    ----------
    plan : RealTripletPlan
        A plan with images.
    focal_length_m, pixel_pitch_m : float
        Camera [m].

    Returns
    -------
    dict
        ``pairs``: {"1-2", "2-3", "1-3"} -> the pair's metrics (``base_to_height``,
        ``convergence_angle_deg``, ...; its ``images`` are the pair's two); ``views`` the names of
        the three views; Sun elevation and azimuth [deg].
    """
    from .footprints import stereo_metrics
    if plan.images is None:
        raise StereoInputError("triplet has no images: no stereo metrics")
    pairs = {f"{i + 1}-{j + 1}": stereo_metrics(plan, focal_length_m, pixel_pitch_m, views=(i, j))
             for i, j in TRIPLET_PAIRS}
    return {"pairs": pairs, "views": list(VIEW_NAMES),
            "sun_elevation_deg": math.degrees(plan.sun_elevation_rad),
            "sun_azimuth_deg": math.degrees(plan.sun_azimuth_rad)}

