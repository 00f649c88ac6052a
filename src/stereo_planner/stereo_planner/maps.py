"""Parameter maps of paper B: Fig. 1 (maximum strip length) and Fig. 2 (roll vs offset).

Fig. 1 criterion (B-16): a strip length is feasible when the full verdict of the planner holds
for the options given. Default (:data:`FIG1_OPTIONS`, "look cone"): root of (11) with 2x within
the table, every line reachable, the eigen-axis retarget within T_2, the strip on the
descending half of the pass on which (2) puts it, every line inside a look cone of
:data:`FIG1_LOOK_CONE_RAD` = 40 deg off nadir (``PlannerOptions.max_look_angle_rad``), and
delta_z read as the latitude of the track point abeam the strip centre, as (2) does
(``centre_latitude="track_point"``). The earlier default (no cone, delta_z = strip centre) is
``PlannerOptions()``; pass it explicitly to get that map. See docs/stereo_planner.md for why the
curves fall. The maximum length is the largest feasible L_u on a grid over [20, 650] km (paper's
range), refined by bisection to ``tol_m`` between the last feasible and the next infeasible grid
length. The map evaluates lines 1, 2, m-1, m of each image (the look angle and the retarget
depend on those), a plan checks every line.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .planner import (PlannerOptions, StereoTask, _evaluate_ends, orbit_pass, plan_stereo_pair)
from .retarget import RetargetTable, bang_bang_retarget_table

__all__ = ["max_strip_length", "max_strip_length_map", "roll_vs_offset", "fig1_options",
           "FIG1_OPTIONS", "FIG1_LOOK_CONE_RAD"]

#: Look cone of the default Fig. 1 criterion: the smallest round cone that holds every programme
#: the paper itself plots (Fig. 2: 39.4 deg off nadir at |p| = 440 km, L_u = 400 km, 45 deg;
#: Fig. 3-5: 35.2 deg). Real push-broom payloads have such a field of regard (30-45 deg).
FIG1_LOOK_CONE_RAD = math.radians(40.0)


def fig1_options(base: PlannerOptions | None = None, look_cone_rad: float = FIG1_LOOK_CONE_RAD,
                 centre_latitude: str = "track_point") -> PlannerOptions:
    """Options of the default Fig. 1 criterion ("look cone", B-16), built on ``base``.

    Parameters
    ----------
    base : PlannerOptions, optional
        Options to start from (default `PlannerOptions()`).
    look_cone_rad : float, optional
        Look cone [rad] (default 40 deg); ``inf`` drops the cone (the criterion before issue 3's Q4
        investigation, with ``centre_latitude="method"``).
    centre_latitude : str, optional
        What delta_z is the latitude of (default "track_point", as (2) reads it).

    Returns
    -------
    PlannerOptions
        ``base`` with the cone and the reading of delta_z replaced.
    """
    base = PlannerOptions() if base is None else base
    return dataclasses.replace(base, max_look_angle_rad=look_cone_rad, centre_latitude=centre_latitude)


#: Default options of :func:`max_strip_length` and :func:`max_strip_length_map`.
FIG1_OPTIONS = fig1_options()


def max_strip_length(task: StereoTask, options: PlannerOptions | None = None,
                     table: RetargetTable | None = None, min_length_m: float = 20e3,
                     max_length_m: float = 650e3, grid_step_m: float = 10e3,
                     tol_m: float = 100.0) -> float:
    """Largest feasible strip length for a task (its own length is ignored).

    Feasibility is evaluated for all grid lengths at once (lines 1, 2, m-1, m only), then the bracket
    after the largest feasible grid point is refined to ``tol_m``.

    Parameters
    ----------
    task : StereoTask
        Orbit, latitude and offset of the strip.
    options : PlannerOptions, optional
        Criterion of feasibility (default :data:`FIG1_OPTIONS`, B-16).
    table : RetargetTable, optional
        Retarget capability W (default: the B-3 table).
    min_length_m, max_length_m : float, optional
        Range of L_u searched [m] (the paper's 20-650 km).
    grid_step_m : float, optional
        Step of the first grid [m].
    tol_m : float, optional
        Width of the final bracket [m].

    Returns
    -------
    float
        Maximum L_u [m]; NaN if no length in the range is feasible.
    """
    options = FIG1_OPTIONS if options is None else options
    table = bang_bang_retarget_table() if table is None else table
    op = orbit_pass(task, options)
    grid = np.arange(min_length_m, max_length_m + 0.5 * grid_step_m, grid_step_m)
    grid = np.minimum(grid, max_length_m)
    (code, _), _ = _evaluate_ends(task, options, table, op, grid)
    ok = code == 0
    if not ok.any():
        return math.nan
    k = int(np.nonzero(ok)[0][-1])
    if k == grid.size - 1:
        return float(grid[k])
    lo, hi = float(grid[k]), float(grid[k + 1])
    # vectorised refinement: evaluate a fine sub-grid of the bracket, twice
    for _ in range(3):
        if hi - lo <= tol_m:
            break
        sub = np.linspace(lo, hi, 17)
        (c, _), _ = _evaluate_ends(task, options, table, op, sub)
        good = np.nonzero(c == 0)[0]
        j = int(good[-1]) if good.size else 0
        lo, hi = float(sub[j]), float(sub[min(j + 1, sub.size - 1)])
    return lo


def max_strip_length_map(latitudes_rad, offsets_m, task: StereoTask | None = None,
                         options: PlannerOptions | None = None,
                         table: RetargetTable | None = None, **kw) -> np.ndarray:
    """Fig. 1: maximum strip length for each offset and latitude.

    Parameters
    ----------
    latitudes_rad : array_like, shape (L,)
        Latitudes delta_z [rad]; those beyond the orbit's reach give NaN.
    offsets_m : array_like, shape (P,)
        Offsets p [m], + left of the track.
    task : StereoTask, optional
        Supplies the orbit (default: the paper's h = 650 km, i = 98 deg, u = 60 deg).
    options : PlannerOptions, optional
        Criterion of feasibility (default :data:`FIG1_OPTIONS`, B-16).
    table : RetargetTable, optional
        Retarget capability W (default: the B-3 table).
    **kw
        Passed to `max_strip_length` (range, grid step, tolerance).

    Returns
    -------
    ndarray, shape (P, L)
        Maximum L_u [m].
    """
    base = StereoTask() if task is None else task
    table = bang_bang_retarget_table() if table is None else table
    lats = np.atleast_1d(np.asarray(latitudes_rad, dtype=float))
    offs = np.atleast_1d(np.asarray(offsets_m, dtype=float))
    reach = math.pi / 2 - abs(math.pi / 2 - base.inclination_rad)
    out = np.full((offs.size, lats.size), np.nan)
    for a, p in enumerate(offs):
        for b, lat in enumerate(lats):
            if abs(lat) > reach + 1e-12:
                continue
            t = dataclasses.replace(base, latitude_rad=float(min(lat, reach)), offset_m=float(p))
            out[a, b] = max_strip_length(t, options, table, **kw)
    return out


def roll_vs_offset(offsets_m, task: StereoTask | None = None, options: PlannerOptions | None = None,
                   table: RetargetTable | None = None):
    """Fig. 2: roll of image 1 and image 2 (centre line) for each offset p.

    Parameters
    ----------
    offsets_m : array_like, shape (P,)
        Offsets p [m], + left of the track.
    task : StereoTask, optional
        Default: L_u = 400 km, latitude 45 deg, the paper's orbit.
    options : PlannerOptions, optional
        Planner options (default `PlannerOptions()`).
    table : RetargetTable, optional
        Retarget capability W (default: the B-3 table).

    Returns
    -------
    roll_image1, roll_image2 : ndarray, shape (P,)
        Roll [rad]; NaN where the plan has no timeline.
    """
    base = StereoTask(length_m=400e3) if task is None else task
    offs = np.atleast_1d(np.asarray(offsets_m, dtype=float))
    r1 = np.full(offs.size, np.nan)
    r2 = np.full(offs.size, np.nan)
    for k, p in enumerate(offs):
        plan = plan_stereo_pair(dataclasses.replace(base, offset_m=float(p)), options, table)
        if plan.images is not None:
            c = plan.images[0].angles_rad.shape[0] // 2
            r1[k] = plan.images[0].angles_rad[c, 1]
            r2[k] = plan.images[1].angles_rad[c, 1]
    return r1, r2
