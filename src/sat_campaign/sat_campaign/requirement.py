"""Requirement Monte Carlo of the magnetorquer controller (issue 4, deliverable 5).

Each run: the `default` scenario (detumble -> acquire -> hold, every Table 2 error drawn uniformly
within its bound from the run seed, sensor noise, all torques of [A, eq. (1)-(6)], tilted IGRF
dipole rotating with the Earth) with
  - a random separation time tau in [0, one orbit) after the scenario epoch: orbit phase
    u0 + n tau and Earth angle + w_E tau (the Sun ephemeris stays at the epoch, < 0.07 deg off);
    the controller's time-varying LQR is designed along the predicted field from the epoch and
    each run reads it from its own tau (what the spacecraft knows before separation);
  - a uniformly random initial attitude relative to the orbital frame;
  - body rates uniform in the R4/R5 envelope: |wx|, |wy| <= 4 deg/s, |wz| <= 2 deg/s;
all drawn from sat_common.random_streams.stream_rng(run seed, "initial_state"). Run seeds are
seed + 0 .. seed + n - 1, so run i of a job is reproduced by any job that contains its seed.
Runs are stepped together by the in-process driver (the same models as the DDS graph), --chunk
at a time. The requirement is judged by sat_sim.analysis.evaluate (the bag analysis' metric) on
every control tick: acquisition (all |angles| <= 5 deg, all |rates rel. orbital| <= 0.01 deg/s
from then to the end) within 250 min, and the steady-state window (A-13: 250 min to the end)
within the same limits.

--controller momentum_bias (issue 7): the same runs from the `momentum_bias` scenario (the
default spacecraft with a pitch momentum-bias wheel, at rest at separation, and the
momentum_bias controller, sat_controller.momentum_bias); the report adds the wheel momentum and
torque peaks (before and in the window). In the real world: --scenario realistic_momentum_bias
(the controller uses measurements only, so the per-run epochs below change its plant, sensors
and environment, not its laws).

Real world (issue 14, `trajectory.mode: table`, e.g. --scenario realistic): the in-place
orbit-phase edits are replaced by per-run epochs. Run i's t = 0 is
  epoch_i = scenario epoch + D_i + tau_i,
D_i uniform in [0, --epoch-spread-days) days (stream "montecarlo.epoch" of the run seed, so the
Sun, the field's secular variation and the Earth's angle vary over the year; 0 by default) and
tau_i the separation time above (same stream and draw as in the papers' world). A TLE orbit
source (orbit.source: tle) gets a TLE regenerated per run, the way a mission's TLE is
regenerated as it flies: make_sso_tle(scenario epoch + D_i, altitude, LTAN, e, argp, B*) with
the altitude, LTAN, e, argp and B* of the scenario's TLE (the satellite at the ascending node at
the TLE's epoch, tau_i later at separation), so the TLE is never more than one orbit from its
run's epoch whatever D. The circular source flies the scenario's elements from epoch_i
(sat_dynamics.trajectory.epoch_offset_s). The controller's on-board design and the sensors'
sgp4 orbit knowledge follow each run's own epoch and TLE (sat_controller.onboard
.parameters_at_epoch). --space-weather sets the NRLMSIS preset (space_weather.preset).
A run's result depends only on its seed (a run alone equals the same seed inside a batch).

Outputs in --out: montecarlo.json (configuration, success rate with Wilson and Clopper-Pearson
95 % intervals, acquisition-time distribution, 3-sigma errors per axis), runs.csv (one row per
run), montecarlo.png, montecarlo.html (one self-contained page: summary, requirement table with
margins, configuration, plots).
"""
import csv
import datetime
import json
import math
import os
import sys
import time
from dataclasses import dataclass

import numpy as np

from sat_common.parameters import ParameterError
from sat_common.random_streams import stream_rng
from sat_common.requirement import REQUIREMENT
from sat_controller.factory import make_controller
from sat_controller.onboard import parameters_at_epoch
from sat_dynamics.attitude import attitude_from_orbital
from sat_dynamics.environment import orbit_state
from sat_dynamics.orbits import WGS72_RADIUS_M, Tle, make_sso_tle, teme_to_gcrs_matrix
from sat_dynamics.plant import build_plant
from sat_dynamics.sun import sun_position_gcrs_m
from sat_dynamics.trajectory import parse_epoch_utc
from sat_sim.analysis import attitude_errors, evaluate
from sat_sim.driver import InProcessDriver
from sat_sim.scenario import merged_node_parameters, parse_overrides, resolve_scenario

from . import plots
from .statistics import clopper_pearson_interval, percentile_table, pooled_three_sigma, wilson_interval

AXES = ("roll", "pitch", "yaw")
PHYSICAL_RAAN_DEG = 337.5   # ascending node at 10:30 local time at the default scenario's epoch
CONSTANT_RAAN_DEG = 0.0     # the constant-model runs keep the node near local noon
PAPERS_SCENARIOS = ("default", "momentum_bias")
PERCENTS = (0, 5, 25, 50, 75, 95, 100)


@dataclass(frozen=True)
class RequirementCampaign:
    """The options of a requirement Monte Carlo (the command line's, see the module docstring).

    Parameters
    ----------
    runs : int, optional
        Number of runs; seeds seed .. seed + runs - 1.
    orbits : float, optional
        Run length [orbits].
    seed : int, optional
        Seed of the first run.
    disturbance : {"physical", "constant"}, optional
        Disturbance models (the papers' scenarios only).
    controller : {"auto", "momentum_bias"}, optional
        The controller.
    scenario : str, optional
        A name under the scenario folder or a YAML path (None: default, or momentum_bias with
        that controller).
    epoch_spread_days : float, optional
        D [days] of the per-run epochs.
    space_weather : str, optional
        NRLMSIS preset, or None.
    chunk : int, optional
        Runs stepped together.
    window_start_s : float, optional
        Start of the steady-state window [s] (None: the requirement's 250 min).
    overrides : tuple of str, optional
        Extra "NAME=VALUE" scenario overrides.
    """
    runs: int = 300
    orbits: float = 10.0
    seed: int = 0
    disturbance: str = "physical"
    controller: str = "auto"
    scenario: str = None
    epoch_spread_days: float = 0.0
    space_weather: str = None
    chunk: int = 100
    window_start_s: float = None
    overrides: tuple = ()

    @property
    def seeds(self):
        return list(range(self.seed, self.seed + self.runs))


def campaign_parameters(c, scenario_dir):
    """Merged node parameters of the campaign's scenario with its overrides (the papers'
    disturbance geometry, the space-weather preset, the user's --set); raises ValueError or
    ParameterError (one line) on a bad scenario or an unsupported combination.

    Parameters
    ----------
    c : RequirementCampaign
        The campaign's options.
    scenario_dir : str
        The scenario folder.

    Returns
    -------
    dict
        The merged node parameters.
    """
    over = [("run.orbits", float(c.orbits))]
    papers = c.scenario is None or c.scenario in PAPERS_SCENARIOS
    if papers and c.disturbance == "physical":
        # the geometry for the physical model (the default scenario's): sun-synchronous,
        # ascending node at 10:30 local time; at the scenario's 12:00 UTC equinox epoch the Sun
        # is near RA 0, so the node's local time is 12 h + RAAN / 15 deg/h -> RAAN 337.5 deg
        over += [("aerodynamic.model", "physical"), ("solar.model", "physical"),
                 ("orbit.raan_deg", PHYSICAL_RAAN_DEG)]
    elif papers:
        # the paper's worst case: Table 1 constant in body axes at the worst signs, node at RAAN 0
        # (near local noon); --set overrides either
        over += [("aerodynamic.model", "constant"), ("solar.model", "constant"),
                 ("orbit.raan_deg", CONSTANT_RAAN_DEG)]
    if c.space_weather:
        over += [("space_weather.preset", c.space_weather)]
    over += parse_overrides(list(c.overrides))
    name = c.scenario or ("momentum_bias" if c.controller == "momentum_bias" else "default")
    path = name if name.endswith((".yaml", ".yml")) else os.path.join(scenario_dir, f"{name}.yaml")
    if not os.path.isfile(path):
        raise ValueError(f"--scenario {name}: no such scenario ({path})")
    # the provenance name, as run_sim sets it (the report's config.scenario)
    over.append(("scenario", os.path.splitext(os.path.basename(path))[0]))
    p = merged_node_parameters(resolve_scenario(path, over))
    if p["trajectory.mode"] != "table" and c.epoch_spread_days > 0:
        raise ValueError("--epoch-spread-days needs trajectory.mode: table "
                         "(--set trajectory.mode=table, or a real-world scenario)")
    return p


def epoch_iso(epoch_utc, offset_s):
    """ISO 8601 UTC label of epoch_utc + offset_s, to the microsecond.

    Parameters
    ----------
    epoch_utc : str
        The scenario epoch, ISO 8601 UTC.
    offset_s : float
        Offset [s].

    Returns
    -------
    str
        'YYYY-MM-DDThh:mm:ss.ffffffZ'.
    """
    e = parse_epoch_utc(epoch_utc) + datetime.timedelta(microseconds=round(offset_s * 1e6))
    return e.strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def spread_draw(seed, days):
    """D_i [s] of run `seed`: uniform in [0, days) days, stream 'montecarlo.epoch'.

    Parameters
    ----------
    seed : int
        The run's seed.
    days : float
        Spread [days]; <= 0 gives 0.

    Returns
    -------
    float
        D_i [s].
    """
    return stream_rng(seed, "montecarlo.epoch").uniform(0.0, days * 86400.0) if days > 0 else 0.0


def sso_elements_of(tle):
    """(altitude [m], LTAN [h], e, argp [deg], B*) of a sun-synchronous TLE, inverting
    orbits.make_sso_tle: altitude = SGP4's mean a - 6378.135 km, LTAN = 12 h + (RAAN - RA_Sun) /
    15 deg/h with the Sun in TEME at the TLE's epoch.

    Parameters
    ----------
    tle : sat_dynamics.orbits.Tle
        A sun-synchronous TLE.

    Returns
    -------
    altitude_m : float
        SGP4 mean semi-major axis minus the WGS-72 radius [m].
    ltan_h : float
        Local time of the ascending node [h], in [0, 24).
    e : float
        Eccentricity.
    argp_deg : float
        Argument of perigee [deg].
    bstar : float
        B* drag term [1/earth radii].
    """
    ep = tle.epoch
    sat = tle.satrec
    s = teme_to_gcrs_matrix(ep, 0.0)[0].T @ np.reshape(sun_position_gcrs_m(*ep.jd_tt(0.0)), 3)
    ltan = (12.0 + math.degrees(sat.nodeo - math.atan2(s[1], s[0])) / 15.0) % 24.0
    return sat.a * WGS72_RADIUS_M - WGS72_RADIUS_M, ltan, sat.ecco, math.degrees(sat.argpo), sat.bstar


def run_parameters(p, seeds, period_s, spread_days):
    """Each run's parameters (epoch, TLE; see the module description) and its (D_i, tau_i).

    Parameters
    ----------
    p : dict
        The campaign's merged node parameters (`campaign_parameters`).
    seeds : sequence of int
        The runs' seeds.
    period_s : float
        Orbital period [s] (the range of tau).
    spread_days : float
        D [days] of the per-run epochs.

    Returns
    -------
    params : list of dict
        Per run the parameters at its own epoch (and TLE).
    offsets : list of (float, float)
        Per run (D_i, tau_i) [s].
    """
    tle = sso = None
    if p.get("orbit.source", "circular") == "tle":
        tle = Tle.parse(p["orbit.tle_line1"], p["orbit.tle_line2"])
        sso = sso_elements_of(tle)
    out, offsets = [], []
    for s in seeds:
        d = spread_draw(s, spread_days)
        tau = initial_draws(s, period_s)[0]
        q = parameters_at_epoch(p, epoch_iso(p["epoch_utc"], d + tau))
        if tle is not None:
            alt, ltan, e, argp, bstar = sso
            t = make_sso_tle(epoch_iso(p["epoch_utc"], d), alt, ltan, e=e, argp_deg=argp, bstar=bstar)
            q["orbit.tle_line1"], q["orbit.tle_line2"] = t.line1, t.line2
        out.append(q)
        offsets.append((d, tau))
    return out, offsets


def initial_draws(seed, period_s):
    """(tau [s], q body->orbital (4,) xyzw, omega body [rad/s] (3,)) of run `seed`.

    Parameters
    ----------
    seed : int
        The run's seed (stream 'initial_state').
    period_s : float
        Orbital period [s]: tau is uniform in [0, period_s).

    Returns
    -------
    tau_s : float
        Separation time after the epoch [s].
    q : ndarray, shape (4,)
        Initial attitude body -> orbital (x, y, z, w), uniform on SO(3).
    omega_rad_s : ndarray, shape (3,)
        Initial body rate [rad/s], uniform in |wx|, |wy| <= 4 deg/s, |wz| <= 2 deg/s.
    """
    rng = stream_rng(seed, "initial_state")
    tau = rng.uniform(0.0, period_s)
    q = rng.standard_normal(4)
    q /= np.linalg.norm(q)              # uniform on SO(3)
    w = rng.uniform(-1.0, 1.0, 3) * np.array([4.0, 4.0, 2.0])
    return tau, q, np.radians(w)


def run_chunk(p, seeds, window_start_s, spread_days=0.0):
    """Fly `seeds` together; returns one evaluate() dict per run (plus the draws). Analytic
    mode: the papers' orbit phase by shifting the plant's elements in place (bit-identical to
    before); table mode: per-run epochs (run_parameters).

    Parameters
    ----------
    p : dict
        The campaign's merged node parameters (`campaign_parameters`).
    seeds : sequence of int
        The runs' seeds.
    window_start_s : float or None
        Start of the steady-state window [s] (None: the requirement's 250 min).
    spread_days : float, optional
        D [days] of the per-run epochs (table mode).

    Returns
    -------
    list of dict
        Per run the `sat_sim.analysis.evaluate` result with the draws, box entry, dipole and
        wheel peaks.
    """
    table = p["trajectory.mode"] == "table"
    runs_p = offsets = None
    if table:
        T = build_plant(dict(p, **{"trajectory.mode": "analytic"}), seeds[:1]).orbital_period_s
        runs_p, offsets = run_parameters(p, seeds, T, spread_days)
        d = InProcessDriver(dict(p, mode="bdot"), seeds, run_parameters=runs_p)
    else:
        d = InProcessDriver(dict(p, mode="bdot"), seeds)  # plant, env, sensors (controller below)
    plant = d.plant
    T = plant.orbital_period_s
    draws = [initial_draws(s, T) for s in seeds]
    tau = np.array([x[0] for x in draws])
    if not table:
        plant.orbit[:, 4] += plant.orbit[:, 1] * tau
        plant.field[:, 4] += plant.field[:, 3] * tau
    r, v = orbit_state(plant, 0.0)
    d.q = np.ascontiguousarray(attitude_from_orbital(np.array([x[1] for x in draws]), r, v), dtype=float)
    d.w = np.ascontiguousarray([x[2] for x in draws], dtype=float)
    if table:
        d.controller = make_controller(p, len(seeds), run_parameters=runs_p)
    else:
        d.controller = make_controller(p, len(seeds), time_offset_s=tau)
    K = d.n_ticks + 1
    n = len(seeds)
    ang = np.empty((n, K, 3), dtype=np.float32)
    rat = np.empty((n, K, 3), dtype=np.float32)
    wn = np.empty((n, K), dtype=np.float32)
    t = np.empty(K)
    nw = d.wheels.n
    h_peak = np.zeros((n, 2, max(nw, 1)))      # [before, in] the window: max |h| [N m s]
    u_peak = np.zeros((n, 2, max(nw, 1)))      # max |applied torque| [N m]
    m_peak = np.zeros((n, 2))                  # [before, in] the window: max |m_i| [A m^2]
    m_sat = np.zeros((n, 2))                   # ticks with an axis at the dipole limit
    m_ticks = np.zeros((1, 2))
    m_lim = p["dipole_limit_Am2"] * (1.0 - 1e-9)
    w0 = REQUIREMENT["acquisition_s"] if window_start_s is None else window_start_s

    def observe(k, t_s, r, v_body, env, meas, m):
        a, rr = attitude_errors(r, d.q, d.w, v_body)
        ang[:, k], rat[:, k] = a, rr
        wn[:, k] = np.degrees(np.linalg.norm(d.w, axis=1))
        t[k] = t_s
        j = int(t_s >= w0)
        m_abs = np.max(np.abs(m.dipole), axis=1)
        np.maximum(m_peak[:, j], m_abs, out=m_peak[:, j])
        m_sat[:, j] += m_abs >= m_lim
        m_ticks[0, j] += 1
        if nw:
            np.maximum(h_peak[:, j], np.abs(d.h_wheels), out=h_peak[:, j])
            np.maximum(u_peak[:, j], np.abs(d.wheel_torque), out=u_peak[:, j])

    d.run(record=False, observer=observe)
    out = []
    for i, s in enumerate(seeds):
        e = evaluate(t, ang[i].astype(float), rat[i].astype(float),
                     np.stack([wn[i].astype(float), 0 * t, 0 * t], 1), window_start_s=window_start_s)
        ok = np.all(np.abs(ang[i]) <= REQUIREMENT["angle_deg"], 1) & \
            np.all(np.abs(rat[i]) <= REQUIREMENT["rate_deg_s"], 1)
        first = np.nonzero(ok)[0]
        e.update(first_box_entry_s=float(t[first[0]]) if len(first) else None,
                 box_fraction_after_entry=float(ok[first[0]:].mean()) if len(first) else 0.0)
        if table:
            e.update(epoch_utc=runs_p[i]["epoch_utc"], epoch_spread_s=float(offsets[i][0]))
            if "orbit.tle_line1" in runs_p[i]:
                e.update(tle=[runs_p[i]["orbit.tle_line1"], runs_p[i]["orbit.tle_line2"]])
        u0 = runs_p[i]["orbit.argument_of_latitude_deg"] if table else np.degrees(plant.orbit[i, 4]) % 360
        e.update(seed=int(s), tau_s=float(tau[i]), u0_deg=float(u0),
                 q0_body_to_orbital=[float(x) for x in draws[i][1]],
                 omega0_deg_s=[float(x) for x in np.degrees(draws[i][2])],
                 final_mode=int(d.controller.mode[i]), samples=int(np.sum(t >= e["window"][0])),
                 dipole_peak_Am2=m_peak[i].tolist(),
                 dipole_saturated_fraction=(m_sat[i] / np.maximum(m_ticks[0], 1)).tolist())
        if nw:
            e.update(wheel_momentum_peak_Nms=h_peak[i].max(1).tolist(),
                     wheel_torque_peak_Nm=u_peak[i].max(1).tolist())
        out.append(e)
    return out


def summarise(runs, c, p, wall_s):
    """The campaign's report (montecarlo.json) from the per-run results of `run_chunk`: success
    rate with its Wilson and Clopper-Pearson 95 % intervals, acquisition, first-entry and
    detumble time distributions [min], outcome and final-mode counts, the configuration, the
    window 3-sigma pooled over runs per axis [deg, deg/s], the magnetorquer peaks and time at
    the dipole limit, and the wheel peaks if any.

    Parameters
    ----------
    runs : list of dict
        The per-run results (`run_chunk`).
    c : RequirementCampaign
        The campaign's options.
    p : dict
        The campaign's merged node parameters (`campaign_parameters`).
    wall_s : float
        Wall time of the campaign [s].

    Returns
    -------
    dict
        The report.
    """
    n = len(runs)
    k = sum(bool(r["passed"]) for r in runs)
    acq = np.array([r["acquisition_time_s"] if r["acquisition_time_s"] is not None else np.nan for r in runs])
    det = np.array([r["detumble_time_s"] if r["detumble_time_s"] is not None else np.nan for r in runs])
    got = acq[np.isfinite(acq)]
    first = np.array([r["first_box_entry_s"] if r.get("first_box_entry_s") is not None else np.nan for r in runs])
    fg = first[np.isfinite(first)]
    entry = {"entered": int(len(fg)), "within_250_min": int(np.sum(fg <= REQUIREMENT["acquisition_s"])),
             "median_box_fraction_after_entry": float(np.median([r.get("box_fraction_after_entry", 0.0) for r in runs]))}
    if len(fg):
        entry.update(percentile_table(fg, PERCENTS, 60, "_min"))
    dist = {"acquired_for_good": int(len(got)), "never": int(n - len(got)),
            "within_250_min": int(np.sum(got <= REQUIREMENT["acquisition_s"]))}
    if len(got):
        dist.update(percentile_table(got, PERCENTS, 60, "_min"))
    s = {"runs": n, "passed": k, "success_rate": k / n,
         "ci95_wilson": wilson_interval(k, n), "ci95_clopper_pearson": clopper_pearson_interval(k, n),
         "acquisition_time": dist, "first_box_entry": entry,
         "ci95_first_entry_within_250_min_wilson": wilson_interval(entry["within_250_min"], n),
         "detumble_time_min": {f"p{q}": float(np.nanpercentile(det, q) / 60) for q in (0, 50, 95, 100)}
         if np.isfinite(det).any() else None,
         "reasons": {x: sum(r["reason"] == x for r in runs) for x in sorted(set(r["reason"] for r in runs))},
         "final_mode_counts": {str(m): sum(r["final_mode"] == m for r in runs) for m in sorted(set(r["final_mode"] for r in runs))},
         "config": {"orbits": c.orbits, "seed": c.seed, "seeds": [c.seed, c.seed + n - 1],
                    "disturbance": c.disturbance, "chunk": c.chunk, "window_start_s": runs[0]["window"][0],
                    "aerodynamic.model": p["aerodynamic.model"], "solar.model": p["solar.model"],
                    "orbit.raan_deg": p["orbit.raan_deg"], "scenario": p["scenario"],
                    "trajectory.mode": p["trajectory.mode"], "epoch_utc": p["epoch_utc"],
                    "epoch_spread_days": c.epoch_spread_days,
                    "space_weather.preset": p.get("space_weather.preset"),
                    "onboard.orbit_model": p["onboard.orbit_model"],
                    "onboard.field_model": p["onboard.field_model"],
                    "orbit_knowledge.model": p["orbit_knowledge.model"],
                    "overrides": list(c.overrides), "requirement": REQUIREMENT},
         "wall_s": wall_s}
    mp = np.array([r["dipole_peak_Am2"] for r in runs])
    mf = np.array([r["dipole_saturated_fraction"] for r in runs])
    s["magnetorquers"] = {"dipole_peak_Am2": {"before_window_max": float(mp[:, 0].max()),
                                              "window_max": float(mp[:, 1].max()),
                                              "window_median": float(np.median(mp[:, 1]))},
                          "saturated_fraction": {"before_window_median": float(np.median(mf[:, 0])),
                                                 "window_median": float(np.median(mf[:, 1])),
                                                 "window_max": float(mf[:, 1].max())},
                          "limit_Am2": p["dipole_limit_Am2"]}
    if "wheel_momentum_peak_Nms" in runs[0]:
        hp = np.array([r["wheel_momentum_peak_Nms"] for r in runs])
        up = np.array([r["wheel_torque_peak_Nm"] for r in runs])
        s["wheels"] = {"momentum_peak_Nms": {"before_window_max": float(hp[:, 0].max()),
                                             "window_max": float(hp[:, 1].max()),
                                             "window_median": float(np.median(hp[:, 1]))},
                       "torque_peak_Nm": {"before_window_max": float(up[:, 0].max()),
                                          "window_max": float(up[:, 1].max()),
                                          "window_median": float(np.median(up[:, 1]))},
                       "limits": {"max_momentum_Nms": p["wheels.max_momentum_Nms"],
                                  "max_torque_Nm": p["wheels.max_torque_Nm"],
                                  "bias_momentum_Nms": p["bias.momentum_Nms"]}}
    s["config"]["controller"] = c.controller
    win = [r for r in runs if "angle_deg" in r]
    if win:
        for key in ("angle_deg", "rate_deg_s"):
            three, mean, std = pooled_three_sigma([r[key]["mean"] for r in win], [r[key]["std"] for r in win],
                                                  [r["samples"] for r in win])
            per_run_max = np.array([r[key]["max_abs"] for r in win])
            per_run_3s = np.array([r[key]["three_sigma"] for r in win])
            s[key] = {"pooled_three_sigma": three.tolist(), "pooled_mean": mean.tolist(), "pooled_std": std.tolist(),
                      "per_run_three_sigma_median": np.median(per_run_3s, 0).tolist(),
                      "per_run_three_sigma_max": per_run_3s.max(0).tolist(),
                      "per_run_max_abs_p99_73": np.percentile(per_run_max, 99.73, axis=0).tolist(),
                      "per_run_max_abs_max": per_run_max.max(0).tolist()}
            if key == "angle_deg":
                s[key]["passed_runs_pooled_three_sigma"] = pooled_three_sigma(
                    [r[key]["mean"] for r in win if r["passed"]] or [[0, 0, 0]],
                    [r[key]["std"] for r in win if r["passed"]] or [[0, 0, 0]],
                    [r["samples"] for r in win if r["passed"]] or [1])[0].tolist() if k else None
    return s


def run_campaign(c, p, progress=None, bar=None):
    """Fly every run of campaign `c` on parameters `p`, `c.chunk` at a time; returns (report,
    per-run results). `progress(line)` gets one line per chunk; `bar` (a tqdm bar, total = the
    number of runs) is advanced by each chunk's runs, with the passes so far as its postfix.

    Parameters
    ----------
    c : RequirementCampaign
        The campaign's options.
    p : dict
        The campaign's merged node parameters (`campaign_parameters`).
    progress : callable, optional
        Called with one line per chunk.
    bar : tqdm.tqdm, optional
        Progress bar advanced per chunk.

    Returns
    -------
    report : dict
        The report (`summarise`).
    runs : list of dict
        The per-run results.
    """
    seeds = c.seeds
    t0 = time.time()
    runs = []
    for i in range(0, len(seeds), c.chunk):
        part = seeds[i:i + c.chunk]
        runs += run_chunk(p, part, c.window_start_s, c.epoch_spread_days)
        done = sum(r["passed"] for r in runs)
        if progress is not None:
            progress(f"  chunk seeds {part[0]}..{part[-1]}: {done}/{len(runs)} passed so far "
                     f"({time.time() - t0:.0f} s)")
        if bar is not None:
            bar.set_postfix_str(f"{done}/{len(runs)} passed", refresh=False)
            bar.update(len(part))
    return summarise(runs, c, p, time.time() - t0), runs


def write_outputs(out, s, runs):
    """montecarlo.json (report `s`), runs.csv (one row per run), montecarlo.png and montecarlo.html
    (the self-contained report page) in folder `out`; returns their paths.

    Parameters
    ----------
    out : str
        Output folder (created).
    s : dict
        The report (`summarise`).
    runs : list of dict
        The per-run results.

    Returns
    -------
    dict
        {"json", "csv", "png", "html"}: the paths written.
    """
    os.makedirs(out, exist_ok=True)
    files = {"json": os.path.join(out, "montecarlo.json"), "csv": os.path.join(out, "runs.csv"),
             "png": os.path.join(out, "montecarlo.png")}
    with open(files["json"], "w", encoding="utf-8") as f:
        json.dump(s, f, indent=1)
    cols = ["seed", "passed", "reason", "detumble_time_s", "acquisition_time_s", "first_box_entry_s", "tau_s", "u0_deg", "final_mode",
            "epoch_utc"]
    cols += [f"omega0_{a}_deg_s" for a in "xyz"]
    cols += [f"{k}_{st}_{ax}" for k in ("angle_deg", "rate_deg_s") for st in ("max_abs", "three_sigma") for ax in AXES]
    with open(files["csv"], "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in runs:
            row = [r["seed"], int(bool(r["passed"])), r["reason"], r["detumble_time_s"], r["acquisition_time_s"],
                   r["first_box_entry_s"], r["tau_s"], r["u0_deg"], r["final_mode"], r.get("epoch_utc", "")] + r["omega0_deg_s"]
            for k in ("angle_deg", "rate_deg_s"):
                for st in ("max_abs", "three_sigma"):
                    row += r[k][st] if k in r else [""] * 3
            w.writerow(row)
    plots.requirement_histograms(runs, s, files["png"], AXES)
    from .report import write_montecarlo_html
    files["html"] = write_montecarlo_html(out, s, [files["png"]], format_report(s))
    return files


def format_report(s):
    """The report's text (a few lines) for the terminal.

    Parameters
    ----------
    s : dict
        The report (`summarise`).

    Returns
    -------
    str
        The text.
    """
    lo, hi = s["ci95_wilson"]
    cl, ch = s["ci95_clopper_pearson"]
    req = (f"acquired <= {REQUIREMENT['acquisition_s'] / 60:.0f} min, then +-{REQUIREMENT['angle_deg']:g} deg "
           f"and +-{REQUIREMENT['rate_deg_s']:g} deg/s to the end")
    L = [f"requirement Monte Carlo: {s['runs']} runs, {s['config']['orbits']} orbits, "
         f"{s['config']['disturbance']} disturbances, controller {s['config']['controller']}, seeds {s['config']['seeds'][0]}..{s['config']['seeds'][1]}",
         f"  success ({req}): {s['passed']}/{s['runs']} "
         f"= {100 * s['success_rate']:.1f} %, 95 % CI Wilson [{100 * lo:.2f}, {100 * hi:.2f}] %, "
         f"Clopper-Pearson [{100 * cl:.2f}, {100 * ch:.2f}] %",
         f"  outcomes: {s['reasons']}; final modes {s['final_mode_counts']} (0 detumble, 1 acquire, 2 hold)"]
    d = s["acquisition_time"]
    if "p50_min" in d:
        L.append("  acquisition time (for good) [min]: min {p0_min:.0f}, p5 {p5_min:.0f}, p25 {p25_min:.0f}, "
                 "median {p50_min:.0f}, p75 {p75_min:.0f}, p95 {p95_min:.0f}, max {p100_min:.0f}".format(**d)
                 + f"; {d['within_250_min']} within 250 min, {d['never']} never")
    else:
        L.append(f"  acquisition time: no run acquired for good ({d['never']} never)")
    e = s["first_box_entry"]
    L.append(f"  first entry into the box (+-{REQUIREMENT['angle_deg']:g} deg, +-{REQUIREMENT['rate_deg_s']:g} deg/s): "
             f"{e['entered']}/{s['runs']} runs, "
             f"{e['within_250_min']} within 250 min (Wilson 95 % "
             + "[{:.1f}, {:.1f}] %)".format(*[100 * x for x in s["ci95_first_entry_within_250_min_wilson"]])
             + (" ; entry time [min] p5 {p5_min:.0f}, median {p50_min:.0f}, p95 {p95_min:.0f}".format(**e) if "p50_min" in e else "")
             + f"; median fraction of ticks in the box after entry {e['median_box_fraction_after_entry']:.2f}")
    if s.get("detumble_time_min"):
        L.append("  detumbling (|omega| < {:g} deg/s for good) [min]: min {p0:.0f}, median {p50:.0f}, "
                 "p95 {p95:.0f}, max {p100:.0f}".format(REQUIREMENT["detumble_rate_deg_s"], **s["detumble_time_min"]))
    for key, unit, fmt in (("angle_deg", "deg", "{:.3f}"), ("rate_deg_s", "deg/s", "{:.5f}")):
        if key in s:
            x = s[key]
            L.append(f"  window 3-sigma (|mean| + 3 std, pooled over runs) roll/pitch/yaw [{unit}]: "
                     + ", ".join(fmt.format(v) for v in x["pooled_three_sigma"])
                     + "; per-run max |.| p99.73: " + ", ".join(fmt.format(v) for v in x["per_run_max_abs_p99_73"]))
    mq = s["magnetorquers"]
    L.append("  magnetorquer max |m_i| [A m^2]: {:.2f} before the window, {:.2f} in it (median {:.2f}); "
             "ticks at the {:g} A m^2 limit: median {:.1%} before, {:.1%} in (max {:.1%})".format(
                 mq["dipole_peak_Am2"]["before_window_max"], mq["dipole_peak_Am2"]["window_max"],
                 mq["dipole_peak_Am2"]["window_median"], mq["limit_Am2"],
                 mq["saturated_fraction"]["before_window_median"], mq["saturated_fraction"]["window_median"],
                 mq["saturated_fraction"]["window_max"]))
    if "wheels" in s:
        wh = s["wheels"]
        L.append("  wheel |h| peak [N m s]: {:.3f} before the window, {:.3f} in it (median {:.3f}); "
                 "|u| peak [N m]: {:.2e} before, {:.2e} in (median {:.2e}); limits {:.2f} N m s, {:.3f} N m".format(
                     wh["momentum_peak_Nms"]["before_window_max"], wh["momentum_peak_Nms"]["window_max"],
                     wh["momentum_peak_Nms"]["window_median"], wh["torque_peak_Nm"]["before_window_max"],
                     wh["torque_peak_Nm"]["window_max"], wh["torque_peak_Nm"]["window_median"],
                     wh["limits"]["max_momentum_Nms"], wh["limits"]["max_torque_Nm"]))
    L.append(f"  wall {s['wall_s']:.0f} s")
    return "\n".join(L)


def main(c, scenario_dir, out, prog="requirement_montecarlo"):
    """The whole campaign as the command line runs it: parameters, runs (a progress bar on a
    terminal, else a progress line per chunk), outputs in folder `out`, the report on stdout. Returns the exit code: 0, or 2 with
    one line "<prog>: error: ..." on stderr for a bad scenario, override or combination.

    Parameters
    ----------
    c : RequirementCampaign
        The campaign's options.
    scenario_dir : str
        The scenario folder.
    out : str
        Output folder.
    prog : str, optional
        Program name in error lines.

    Returns
    -------
    int
        Exit code: 0, or 2 for bad input.
    """
    try:
        p = campaign_parameters(c, scenario_dir)
    except (ParameterError, ValueError) as exc:
        msg = " ".join(str(exc).split())
        print(f"{prog}: error: {msg}", file=sys.stderr)
        return 2
    if sys.stderr.isatty():    # a progress bar on a terminal, the chunk lines elsewhere (logs, CI)
        from tqdm import tqdm
        with tqdm(total=len(c.seeds), unit="run", desc=prog, file=sys.stderr, dynamic_ncols=True) as bar:
            s, runs = run_campaign(c, p, bar=bar)
    else:
        s, runs = run_campaign(c, p, progress=lambda line: print(line, flush=True))
    s["outputs"] = write_outputs(out, s, runs)
    with open(s["outputs"]["json"], "w", encoding="utf-8") as f:
        json.dump(s, f, indent=1)
    print(format_report(s))
    print(f"  outputs: {out}/montecarlo.json, runs.csv, montecarlo.png, montecarlo.html")
    return 0
