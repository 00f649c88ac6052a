"""Batch driver of the three-axis campaigns: many runs stepped at once through
`sat_sim.driver.InProcessDriver` (the same core functions, in the same tick order, as the DDS
node graph; no second copy of the physics), with per-run accuracy metrics accumulated tick by
tick instead of a stored record.

- Runs that share every parameter (Monte Carlo: only the seed differs) form one driver with a
  seed per run; every draw comes from the run's seed streams, so a run's result does not depend on
  the batch it is in.
- Runs with different parameters (budget cases: one factor at +-bound each) are built as
  single-run drivers and merged along the run axis (`merge_drivers`): per-run arrays are
  concatenated, everything else must be equal. If a model cannot be merged, the runs are stepped
  as separate drivers (slower, same results).

Metrics (A-12, A-13) from the truth: attitude of the body relative to the orbital frame
(`attitude_to_orbital`, `pitch_roll_yaw`: pitch about Y0, roll, yaw; A-3) and the body rate
relative to the orbital frame (`relative_rate_body`, A-1), over the steady-state window from
`window_start_s` to the end of the run.
"""
import copy

import numpy as np

from sat_common.requirement import REQUIREMENT
from sat_dynamics.attitude import attitude_to_orbital, pitch_roll_yaw, quat_rotate, relative_rate_body

from .statistics import metric_from_moments

CHANNELS = ("roll", "pitch", "yaw", "rate_x", "rate_y", "rate_z")
UNITS = ("deg", "deg", "deg", "deg/s", "deg/s", "deg/s")
RAD2DEG = 180.0 / np.pi


class MergeError(ValueError):
    """Drivers that cannot step as one (different run lengths or differing non-per-run state);
    the caller then runs them one by one."""


def _stack(objs, sizes, memo, name="driver"):
    key = tuple(id(o) for o in objs)
    if key in memo:
        return memo[key]
    first = objs[0]
    if isinstance(first, np.ndarray):
        if first.ndim >= 1 and all(isinstance(o, np.ndarray) and o.ndim == first.ndim and o.shape[0] == n
                                   and o.shape[1:] == first.shape[1:] for o, n in zip(objs, sizes)):
            out = np.ascontiguousarray(np.concatenate(objs, axis=0))
        elif all(isinstance(o, np.ndarray) and np.array_equal(o, first) for o in objs):
            out = first
        else:
            raise MergeError(f"cannot merge array {name}")
    elif isinstance(first, list) and all(isinstance(o, list) and len(o) == n for o, n in zip(objs, sizes)):
        out = [x for o in objs for x in o]
    elif isinstance(first, dict):
        out = first      # parameter dicts: the factors differ only in what reaches per-run arrays
    elif hasattr(first, "__dict__") and not isinstance(first, type) and not callable(first):
        out = copy.copy(first)
        memo[key] = out
        # a frozen dataclass (the realistic scenario's facet geometry) is set field by field too
        put = object.__setattr__ if getattr(getattr(first, "__dataclass_params__", None), "frozen", False) else setattr
        for attr in vars(first):
            vals = [getattr(o, attr) for o in objs]
            if attr == "n_runs" and all(isinstance(v, int) for v in vals):
                put(out, attr, sum(vals))
            else:
                put(out, attr, _stack(vals, sizes, memo, f"{name}.{attr}"))
    else:
        try:
            equal = all(o == first for o in objs)
        except Exception:  # noqa: BLE001
            equal = all(o is first for o in objs)
        if not equal:
            raise MergeError(f"cannot merge {name}: values differ")
        out = first
    memo[key] = out
    return out


def merge_drivers(drivers):
    """One driver stepping the runs of `drivers` along its run axis (they must be at tick 0).

    Parameters
    ----------
    drivers : sequence of sat_sim.driver.InProcessDriver
        Drivers at tick 0 of equal run length.

    Returns
    -------
    sat_sim.driver.InProcessDriver
        The merged driver (runs in the order of `drivers`; MergeError if they cannot merge).
    """
    sizes = [len(d.seeds) for d in drivers]
    merged = _stack(list(drivers), sizes, {})
    if merged.n_ticks != drivers[0].n_ticks or any(d.n_ticks != merged.n_ticks for d in drivers):
        raise MergeError("cannot merge drivers of different run lengths")
    return merged


def channel_values(q, w, r, v_body, with_attitude=False):
    """The six channels of a tick (N, 6): roll, pitch, yaw of the body relative to the orbital
    frame [deg] (pitch -> roll -> yaw, A-3) and the body rate relative to it [deg/s] (A-1), from
    the truth q (N, 4) body -> ECI, w (N, 3) [rad/s], r (N, 3) [m], v_body (N, 3) [m/s];
    `with_attitude`: also the body -> orbital quaternion (N, 4).

    Parameters
    ----------
    q : ndarray, shape (N, 4)
        Truth attitude quaternions body -> ECI.
    w : ndarray, shape (N, 3)
        Truth body rates relative to ECI, in the body frame [rad/s].
    r : ndarray, shape (N, 3)
        ECI positions [m].
    v_body : ndarray, shape (N, 3)
        Velocities in the body frame [m/s] (rotated to ECI with `q`).
    with_attitude : bool, optional
        Also return the body -> orbital quaternions.

    Returns
    -------
    x : ndarray, shape (N, 6)
        Roll, pitch, yaw [deg] and the three body-rate components relative to the orbital
        frame [deg/s].
    q_bo : ndarray, shape (N, 4)
        Body -> orbital quaternions; returned only when `with_attitude` is true.
    """
    v_eci = quat_rotate(q, v_body).reshape(-1, 3)
    q_bo = attitude_to_orbital(q, r, v_eci)
    pry = pitch_roll_yaw(q_bo) * RAD2DEG
    x = np.empty((pry.shape[0], 6))
    x[:, 0], x[:, 1], x[:, 2] = pry[:, 1], pry[:, 0], pry[:, 2]
    x[:, 3:] = relative_rate_body(w, q, r, v_eci) * RAD2DEG
    return (x, q_bo) if with_attitude else x


class WindowMetrics:
    """Per-run running moments of the six channels over the window, and the detumble and
    settle times (R3 with R1/R2 limits), updated once per control tick. The limits default to
    the requirement's (sat_common.requirement.REQUIREMENT, [A, sec. 2]).

    Parameters
    ----------
    n_runs : int
        Number of runs N.
    window_start_s : float
        Start of the steady-state window [s] (A-13).
    angle_limit_deg : float, optional
        R1 angle limit [deg].
    rate_limit_deg_s : float, optional
        R2 rate limit [deg/s].
    detumble_deg_s : float, optional
        Detumbled below this |omega| [deg/s].
    """

    def __init__(self, n_runs, window_start_s, angle_limit_deg=REQUIREMENT["angle_deg"],
                 rate_limit_deg_s=REQUIREMENT["rate_deg_s"],
                 detumble_deg_s=REQUIREMENT["detumble_rate_deg_s"]):
        self.window_start_s = window_start_s
        self.limits = (angle_limit_deg, rate_limit_deg_s, detumble_deg_s)
        self.max = np.zeros((n_runs, 6))
        self.s1 = np.zeros((n_runs, 6))
        self.s2 = np.zeros((n_runs, 6))
        self.n = np.zeros(n_runs)
        self.last_spin = np.full(n_runs, -np.inf)
        self.last_bad = np.full(n_runs, -np.inf)
        self.t_end = 0.0
        self.final_rate = np.zeros((n_runs, 3))

    def __call__(self, t_s, q, w, r, v_body):
        x = channel_values(q, w, r, v_body)
        spin = np.sqrt(np.sum(w * w, axis=1)) * RAD2DEG
        self.last_spin = np.where(spin >= self.limits[2], t_s, self.last_spin)
        bad = np.any(np.abs(x[:, :3]) > self.limits[0], axis=1) | np.any(np.abs(x[:, 3:]) > self.limits[1], axis=1)
        self.last_bad = np.where(bad, t_s, self.last_bad)
        if t_s >= self.window_start_s - 1e-9:
            np.maximum(self.max, np.abs(x), out=self.max)
            self.s1 += x
            self.s2 += x * x
            self.n += 1
        self.t_end = t_s
        self.final_rate = w * RAD2DEG

    def update_block(self, t_s, truth):
        """`__call__` for a block of T ticks at once, bit for bit: t_s (T,) [s]; truth q (N, T, 4),
        omega (N, T, 3), r_eci (N, T, 3), v_body (N, T, 3) (sat_sim.compiled_driver's blocks).
        The channels are evaluated for every (run, tick) pair by the same functions; the sums
        are accumulated tick after tick (np.add.accumulate), as the per-tick updates add them.

        Parameters
        ----------
        t_s : ndarray, shape (T,)
            Tick times [s].
        truth : Mapping[str, ndarray]
            q (N, T, 4) body -> ECI, omega (N, T, 3) [rad/s], r_eci (N, T, 3) [m], v_body
            (N, T, 3) [m/s].
        """
        q, w, r, vb = truth["q"], truth["omega"], truth["r_eci"], truth["v_body"]
        n, T = q.shape[:2]
        q2, w2, r2 = q.reshape(n * T, 4), w.reshape(n * T, 3), r.reshape(n * T, 3)
        v_eci = quat_rotate(q2, vb.reshape(n * T, 3)).reshape(-1, 3)
        pry = pitch_roll_yaw(attitude_to_orbital(q2, r2, v_eci)) * RAD2DEG
        x = np.empty((n * T, 6))
        x[:, 0], x[:, 1], x[:, 2] = pry[:, 1], pry[:, 0], pry[:, 2]
        x[:, 3:] = relative_rate_body(w2, q2, r2, v_eci) * RAD2DEG
        x = x.reshape(n, T, 6)
        spin = np.sqrt(np.sum(w * w, axis=2)) * RAD2DEG
        bad = np.any(np.abs(x[:, :, :3]) > self.limits[0], axis=2) | np.any(np.abs(x[:, :, 3:]) > self.limits[1], axis=2)
        for cond, attr in ((spin >= self.limits[2], "last_spin"), (bad, "last_bad")):
            last = T - 1 - np.argmax(cond[:, ::-1], axis=1)
            setattr(self, attr, np.where(cond.any(axis=1), t_s[last], getattr(self, attr)))
        xw = x[:, t_s >= self.window_start_s - 1e-9]
        if xw.shape[1]:
            np.maximum(self.max, np.abs(xw).max(axis=1), out=self.max)
            self.s1 = np.add.accumulate(np.concatenate([self.s1[:, None], xw], axis=1), axis=1)[:, -1]
            self.s2 = np.add.accumulate(np.concatenate([self.s2[:, None], xw * xw], axis=1), axis=1)[:, -1]
            self.n += xw.shape[1]
        self.t_end = float(t_s[-1])
        self.final_rate = w[:, -1] * RAD2DEG

    def results(self, tick_s):
        """Per-run dict: <channel>_<max_abs|3rms|mean3std> [deg, deg/s], n_window, detumble_s
        (|omega| < 0.5 deg/s for good), settle_s (R1 and R2 for good; inf if not at the end).

        Parameters
        ----------
        tick_s : float
            Control period [s] (a time "for good" is the tick after the last violation).

        Returns
        -------
        dict
            {name: ndarray (N,)}, with final_rate_norm_deg_s.
        """
        out = {}
        for c, ch in enumerate(CHANNELS):
            for m in ("max_abs", "3rms", "mean3std"):
                out[f"{ch}_{m}"] = metric_from_moments(self.max[:, c], self.s1[:, c], self.s2[:, c], self.n, m)
        out["n_window"] = self.n.copy()

        def settle(last):
            return np.where(last >= self.t_end - 1e-9, np.inf, np.where(np.isfinite(last), last + tick_s, 0.0))
        out["detumble_s"] = settle(self.last_spin)
        out["settle_s"] = settle(self.last_bad)
        out["final_rate_norm_deg_s"] = np.sqrt(np.sum(self.final_rate ** 2, axis=1))
        return out


def run_driver(driver, window_start_s, final_state=False, compiled=None):
    """Step `driver` through all its ticks with `InProcessDriver.run` (no recording), with the
    metrics observed at every tick; on the compiled tick loop (sat_sim.compiled_driver, metrics
    per block of ticks, the same bits) when the scenario allows it and `compiled` is not False.
    Returns the per-run metrics dict.

    Parameters
    ----------
    driver : sat_sim.driver.InProcessDriver
        The driver at tick 0.
    window_start_s : float
        Start of the steady-state window [s].
    final_state : bool, optional
        Also q_end (N, 4) and omega_end (N, 3) [rad/s].
    compiled : bool or None, optional
        False: never the compiled loop; None/True: when the scenario allows it.

    Returns
    -------
    dict
        `WindowMetrics.results` plus run_steps (and the final state).
    """
    plant = driver.plant
    S = plant.steps_per_tick
    from sat_sim.compiled_driver import run_compiled, unsupported_reason
    acc = WindowMetrics(len(driver.seeds), window_start_s)
    if compiled is not False and unsupported_reason(driver) is None:
        run_compiled(driver, record=False, on_block=acc.update_block)
    else:
        driver.run(record=False, observer=lambda k, t_s, r, v_body, env, meas, m:
                   acc(t_s, driver.q, driver.w, r, v_body))
    res = acc.results(plant.tick_ns / 1e9)
    res["run_steps"] = np.full(len(driver.seeds), driver.n_ticks * S)
    if final_state:
        res["q_end"] = driver.q.copy()
        res["omega_end"] = driver.w.copy()
    return res


def run_threeaxis(params_list, seeds, window_start_s, final_state=False, merge=True):
    """Run the three-axis simulation for runs given as (params, seed) pairs; returns per-run
    metrics (dict of arrays, in input order). Runs with identical params share one driver.

    Parameters
    ----------
    params_list : sequence of dict
        Each run's merged parameters.
    seeds : sequence of int
        Each run's seed.
    window_start_s : float
        Start of the steady-state window [s].
    final_state : bool, optional
        Also the final state (`run_driver`).
    merge : bool, optional
        Step the groups of different parameters as one merged driver when they can merge.

    Returns
    -------
    dict
        {name: ndarray (N,)} in input order.
    """
    from sat_sim.driver import InProcessDriver
    groups = {}
    for i, p in enumerate(params_list):
        groups.setdefault(_freeze(p), []).append(i)
    if len(groups) == 1:
        return run_driver(InProcessDriver(params_list[0], list(seeds)), window_start_s, final_state)
    drivers = [InProcessDriver(params_list[idx[0]], [seeds[i] for i in idx]) for idx in groups.values()]
    order = [i for idx in groups.values() for i in idx]
    parts = None
    if merge:
        try:
            parts = [run_driver(merge_drivers(drivers), window_start_s, final_state)]
        except MergeError:
            parts = None
    if parts is None:
        parts = [run_driver(d, window_start_s, final_state) for d in drivers]
    res = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    inv = np.argsort(order)
    return {k: v[inv] for k, v in res.items()}


def _freeze(p):
    return tuple(sorted((k, repr(v)) for k, v in p.items()))
