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
from types import SimpleNamespace

import numpy as np

from .constants import LINE_SPACING_M
from .planner import (PlannerOptions, StereoTask, _evaluate_ends, line_attitudes, orbit_pass,
                      pitch_retarget_angle, stereo_pair_timeline)
from .retarget import RetargetTable, bang_bang_retarget_table

__all__ = ["max_strip_length", "max_strip_lengths", "max_strip_length_map", "roll_vs_offset", "fig1_options",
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


#: Fields of `OrbitPass` that differ between tasks of the same orbit (latitude, offset).
_PASS_FIELDS = ("u_z_rad", "track_angle_rad", "ground_speed_m_s", "t_z_s", "nadir_roll_rad")


#: Lengths evaluated per block of `max_strip_lengths` (grid, refinement), from the longest down.
_GRID_BLOCK = 16
_REFINE_BLOCK = 6


def _batch(tasks, passes, sel, trailing):
    """Task and pass of the cells ``sel`` with the per-cell fields as arrays of shape
    ``(len(sel),) + (1,) * trailing`` (the common orbit fields stay scalars)."""
    shape = (len(sel),) + (1,) * trailing
    op = dataclasses.replace(passes[sel[0]], **{
        f: np.array([getattr(passes[k], f) for k in sel]).reshape(shape) for f in _PASS_FIELDS})
    t0 = tasks[sel[0]]
    task = SimpleNamespace(earth_radius_m=t0.earth_radius_m, inclination_rad=t0.inclination_rad,
                           start_arg_lat_rad=t0.start_arg_lat_rad,
                           offset_m=np.array([tasks[k].offset_m for k in sel]).reshape(shape))
    return task, op


def _codes(tasks, passes, sel, options, table, lengths):
    """Feasibility codes, shape (len(sel), N), of the cells ``sel`` for lengths (len(sel), N)."""
    task1, op1 = _batch(tasks, passes, sel, 1)
    (code, _), _ = _evaluate_ends(task1, options, table, op1, lengths, lines=_batch(tasks, passes, sel, 2))
    return code


def _last_feasible(tasks, passes, cells, options, table, lengths, block):
    """Index of the largest feasible length of each cell's row of ``lengths`` (ascending), -1 if
    none. The rows are evaluated in blocks of ``block`` columns from the top down; a cell leaves
    at the first block with a feasible length (the columns above it were all infeasible), so
    most cells evaluate one block instead of the whole row, with the same answer."""
    lengths = np.asarray(lengths, dtype=float)
    last = np.full(len(cells), -1)
    todo, top = np.arange(len(cells)), lengths.shape[1]
    while todo.size and top > 0:
        cols = np.arange(max(0, top - block), top)
        ok = _codes(tasks, passes, [cells[r] for r in todo], options, table, lengths[np.ix_(todo, cols)]) == 0
        found = ok.any(axis=1)
        last[todo[found]] = cols[ok.shape[1] - 1 - np.argmax(ok[found][:, ::-1], axis=1)]
        todo, top = todo[~found], top - block
    return last


def max_strip_lengths(tasks, options: PlannerOptions | None = None, table: RetargetTable | None = None,
                      min_length_m: float = 20e3, max_length_m: float = 650e3,
                      grid_step_m: float = 10e3, tol_m: float = 100.0) -> np.ndarray:
    """`max_strip_length` of many tasks of one orbit at once (the Fig. 1 map's cells).

    The same grid, bracket and refinement as `max_strip_length`, cell by cell, with the
    evaluation of all cells in one vectorised call per stage instead of one per cell (the
    per-cell work is small, numpy's call overhead dominated), and the grid searched in blocks
    from its longest length down (a cell stops at the first block with a feasible length, which
    then holds the largest one): identical results, bit for bit
    (tests/unit/stereo_planner/test_maps_batch.py).

    Parameters
    ----------
    tasks : sequence of StereoTask
        Tasks that differ only in latitude and offset (same orbit, Earth and lengths ignored).
    options, table, min_length_m, max_length_m, grid_step_m, tol_m
        As `max_strip_length`.

    Returns
    -------
    ndarray, shape (len(tasks),)
        Maximum L_u [m]; NaN where no length in the range is feasible.
    """
    options = FIG1_OPTIONS if options is None else options
    table = bang_bang_retarget_table() if table is None else table
    tasks = list(tasks)
    out = np.full(len(tasks), np.nan)
    if not tasks:
        return out
    base = tasks[0]
    for t in tasks:
        if dataclasses.replace(t, latitude_rad=base.latitude_rad, offset_m=base.offset_m) != base:
            raise ValueError("max_strip_lengths: tasks must differ only in latitude_rad and offset_m")
    passes = [orbit_pass(t, options) for t in tasks]
    live = [k for k, op in enumerate(passes) if not math.isnan(op.u_z_rad)]    # code 7: NaN
    if not live:
        return out
    grid = np.arange(min_length_m, max_length_m + 0.5 * grid_step_m, grid_step_m)
    grid = np.minimum(grid, max_length_m)
    lo, hi, refine = {}, {}, []
    last = _last_feasible(tasks, passes, live, options, table,
                          np.broadcast_to(grid, (len(live), grid.size)), _GRID_BLOCK)
    for k, j in zip(live, last):
        if j < 0:
            continue
        if j == grid.size - 1:
            out[k] = float(grid[j])
        else:
            lo[k], hi[k] = float(grid[j]), float(grid[j + 1])
            refine.append(k)
    for _ in range(3):
        refine = [k for k in refine if hi[k] - lo[k] > tol_m]
        if not refine:
            break
        sub = np.stack([np.linspace(lo[k], hi[k], 17) for k in refine])
        last = _last_feasible(tasks, passes, refine, options, table, sub, _REFINE_BLOCK)
        for row, (k, j) in enumerate(zip(refine, last)):
            j = max(int(j), 0)
            lo[k], hi[k] = float(sub[row, j]), float(sub[row, min(j + 1, sub.shape[1] - 1)])
    for k in lo:
        out[k] = lo[k]
    return out


def max_strip_length_map(latitudes_rad, offsets_m, task: StereoTask | None = None,
                         options: PlannerOptions | None = None,
                         table: RetargetTable | None = None, evaluation: str = "batched",
                         **kw) -> np.ndarray:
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
    evaluation : {"batched", "per_cell"}, optional
        "batched" (default): all cells at once (`max_strip_lengths`); "per_cell": one
        `max_strip_length` call per cell, the reference loop (the map before issue 17, kept for
        the benchmark and the test that both give the same map bit for bit).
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
    cells, tasks = [], []
    for a, p in enumerate(offs):
        for b, lat in enumerate(lats):
            if abs(lat) > reach + 1e-12:
                continue
            cells.append((a, b))
            tasks.append(dataclasses.replace(base, latitude_rad=float(min(lat, reach)), offset_m=float(p)))
    if evaluation == "per_cell":
        for (a, b), t in zip(cells, tasks):
            out[a, b] = max_strip_length(t, options, table, **kw)
    elif evaluation != "batched":
        raise ValueError(f"evaluation must be 'batched' or 'per_cell' (got {evaluation!r})")
    elif cells:
        a, b = np.array(cells).T
        out[a, b] = max_strip_lengths(tasks, options, table, **kw)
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
    options = PlannerOptions() if options is None else options
    table = bang_bang_retarget_table() if table is None else table
    offs = np.atleast_1d(np.asarray(offsets_m, dtype=float))
    r1 = np.full(offs.size, np.nan)
    r2 = np.full(offs.size, np.nan)
    for k, p in enumerate(offs):
        rolls = _centre_line_rolls(dataclasses.replace(base, offset_m=float(p)), options, table)
        if rolls is not None:
            r1[k], r2[k] = rolls
    return r1, r2


def _centre_line_rolls(task, options, table):
    """Roll [rad] of the centre line (index m // 2) of image 1 and image 2 as `plan_stereo_pair`
    computes it: the same steps up to `line_attitudes`, for that one line only (the same values
    bit for bit, tests/unit/stereo_planner/test_maps_batch.py); None without a timeline."""
    op = orbit_pass(task, options)
    if math.isnan(op.u_z_rad):
        return None
    x = pitch_retarget_angle(task.length_m, op.ground_speed_m_s, op.radius_m, table, task.earth_radius_m)
    if np.isnan(x):
        return None
    dt, _, ts = (float(v) for v in stereo_pair_timeline(task.length_m, op.ground_speed_m_s, op.t_z_s,
                                                        x, table)[:3])
    n = np.array([int(math.floor(task.length_m / LINE_SPACING_M + 1e-9)) // 2 + 1])
    return tuple(float(line_attitudes(task, options, op, task.length_m, dt, ts, n, j)["roll_rad"][0])
                 for j in (0, 1))
