"""The design-review budget of the full three-axis hold (issue 16, item 6): the `auto` controller
(detumble -> acquire -> hold) of the `default` scenario, or the real-world scenarios `realistic`
and `realistic_momentum_bias` (docs/environment_models.md, docs/wheels.md), per axis roll, pitch,
yaw and the three body rates relative to the orbital frame, with the error classes and indices
of `indices` (bias / random / periodic; mean, std, peak-to-peak, APE, MPE, RPE, knowledge
error) and the same summation rules.

- `sim_draws`: the Monte Carlo's per-run Table 2 draws, normalised by their bounds, re-drawn
  from each run's seed streams by the simulation's own constructors (the three-axis runs.csv
  does not carry them); for the regression of `sensitivity`.
- `index_runs`: the nominal and the +-bound runs of the chosen factors, stepped by the same
  `InProcessDriver` as the campaign (merged along the run axis when possible) with an observer
  that keeps, from the window start, every tick's six channels and the knowledge errors
  (attitude: the rotation from the true to the determined body frame, per body axis; rate: the
  gyro minus the true body rate), then `indices.pointing_indices` of each.
- `ERROR_CLASSES` / `nominal_sources`: how each of the 20 factors is applied (all drawn once per
  run: biases) and the sources inside a run (white sensor noise: random; orbit-periodic
  disturbance torques and field: periodic), for the scenario's parameters.
"""
import math

import numpy as np

from sat_dynamics.attitude import quat_multiply

from . import indices as I
from .batch import CHANNELS, UNITS, MergeError, channel_values, merge_drivers
from .factors import SIM_FACTORS

RAD2DEG = 180.0 / math.pi
REQ = {"deg": I.REQUIREMENT["angle_deg"], "deg/s": I.REQUIREMENT["rate_deg_s"]}
CHANNEL_SPECS = tuple((ch, u, REQ[u]) for ch, u in zip(CHANNELS, UNITS))

ERROR_CLASSES = {f.name: {"class": "bias", "drawn": "once per run from the run's seed streams "
                          "(budget: +-bound, 'max' draw; Monte Carlo: the scenario's distribution)",
                          "enters": f.enters} for f in SIM_FACTORS}


def nominal_sources(params):
    """Error sources inside a run of the scenario (`params`): class and what they do.

    Parameters
    ----------
    params : dict
        The run's resolved parameters.

    Returns
    -------
    list of dict
        Per source: 'source', 'class', 'effect'.
    """
    p = params
    noise = [f"magnetometer {p['magnetometer.noise_std_T']:g} T", f"gyro {p['gyro.noise_std_deg_s']:g} deg/s",
             f"attitude {p['attitude.noise_std_deg']:g} deg"]
    out = [
        {"source": "aerodynamic torque (" + str(p.get("aerodynamic.model")) + ")", "class": "bias + periodic (orbit)",
         "effect": "mean offset and orbit-periodic part of the attitude the hold must reject"},
        {"source": "solar-pressure torque (" + str(p.get("solar.model")) + "), eclipses", "class": "periodic (orbit)",
         "effect": "switched on and off by the eclipse once per orbit"},
        {"source": "gravity gradient, residual and induced body magnetism", "class": "bias + periodic (orbit)",
         "effect": "state-dependent torques; magnetism follows the field, 2 omega_0"},
        {"source": "geomagnetic field geometry (" + str(p.get("field.model")) + ")", "class": "periodic (orbit)",
         "effect": "a magnetorquer cannot torque along B: the uncontrollable axis turns with the field"},
        {"source": "sensor white noise (" + ", ".join(noise) + ")", "class": "random",
         "effect": "per-sample noise in the measured field, rate and attitude (0 = off; the campaign "
                   "defaults switch it off, --set turns it on)"},
    ]
    if p.get("wheels.configuration", "none") not in ("none", None, ""):
        out.append({"source": f"momentum wheel ({p['wheels.configuration']})", "class": "bias",
                    "effect": "pitch momentum bias: gyroscopic stiffness of roll and yaw"})
    return out


def sim_draws(params, seeds):
    """Normalised Table 2 draws x = delta / bound (n_runs, 20), in `SIM_FACTORS` order, of runs
    with `params` (the Monte Carlo case) and `seeds`, drawn by the simulation's constructors
    (sensors: `SensorSuite.from_parameters`; inertia: `plant.true_inertia`; aerodynamic and solar
    spreads: `EnvironmentModel.aero_solar_spreads`). A factor whose bound is 0 gives 0.

    Parameters
    ----------
    params : dict
        The Monte Carlo case's resolved parameters.
    seeds : sequence of int, length n_runs
        The runs' seeds.

    Returns
    -------
    ndarray, shape (n_runs, 20)
        The normalised draws [-].
    """
    from sat_dynamics.environment import aero_solar_spreads
    from sat_dynamics.plant import true_inertia
    from sat_sensors.models import SensorSuite
    p = dict(params)
    p["orbit_knowledge.model"] = "table2"       # the draws only; no onboard SGP4 needed
    seeds = [int(s) for s in seeds]
    s = SensorSuite.from_parameters(p, seeds)
    d_inertia = np.array([true_inertia(p, k)[1] for k in seeds]).reshape(len(seeds), 3)
    aero, solar = aero_solar_spreads(p, seeds)
    raw = {"orbit_knowledge.radius_error_bound_m": s.dr[:, None],
           "orbit_knowledge.inclination_error_bound_deg": np.degrees(s.di)[:, None],
           "attitude.error_bound_deg": np.degrees(s.att_error),
           "gyro.bias_bound_deg_s": np.degrees(s.gyro_bias),
           "magnetometer.scale_error_bound": s.mag_scale,
           "plant.inertia_spread_bound": d_inertia,
           "aerodynamic.spread_bound": aero, "solar.spread_bound": solar}
    X = np.zeros((len(seeds), len(SIM_FACTORS)))
    for j, f in enumerate(SIM_FACTORS):
        col = raw[f.param][:, max(f.component, 0)]
        X[:, j] = col / f.bound
    return X


def rotation_vector(q_xyzw):
    """Rotation vector (N, 3) [rad] of unit quaternions (N, 4) (x, y, z, w), the shorter way.

    Parameters
    ----------
    q_xyzw : array_like, shape (N, 4)
        Unit quaternions, scalar last.

    Returns
    -------
    ndarray, shape (N, 3)
        Rotation vectors: axis x angle in [0, pi] [rad].
    """
    q = np.asarray(q_xyzw, float).reshape(-1, 4)
    q = np.where(q[:, 3:4] < 0.0, -q, q)
    s = np.sqrt(np.sum(q[:, :3] ** 2, axis=1))
    angle = 2.0 * np.arctan2(s, q[:, 3])
    scale = np.where(s > 1e-300, angle / np.maximum(s, 1e-300), 2.0)
    return q[:, :3] * scale[:, None]


class IndexObserver:
    """`InProcessDriver.run` observer: keeps every tick's six channels and the knowledge errors
    from `window_start_s` (arrays (N, T, 6) and (N, T, 6)). Attitude knowledge error: the
    rotation vector of q_true^-1 q_determined in body axes [deg] (components x, y, z, reported
    as roll, pitch, yaw: the axes coincide in the hold), the attitude sensor's error model
    (q_determined = q_true (x) q(err), sat_sensors.models); rate knowledge error: gyro minus the
    true body rate, x, y, z [deg/s].

    Parameters
    ----------
    driver : sat_sim.driver.InProcessDriver
        The driver observed (its truth `q`, `w` are read at every tick).
    window_start_s : float
        Start of the window [s] (A-13); earlier ticks are not kept.
    """

    def __init__(self, driver, window_start_s):
        self.d = driver
        self.window_start_s = window_start_s
        self.t, self.x, self.k = [], [], []

    def __call__(self, k, t_s, r, v_body, env, meas, cmd):
        if t_s < self.window_start_s - 1e-9:
            return
        q, w = self.d.q, self.d.w
        x, q_bo = channel_values(q, w, r, v_body, with_attitude=True)
        know = np.empty_like(x)
        conj = q_bo * np.array([-1.0, -1.0, -1.0, 1.0])
        know[:, :3] = rotation_vector(quat_multiply(conj, meas.attitude)) * RAD2DEG
        know[:, 3:] = (meas.gyro - w) * RAD2DEG
        self.t.append(t_s)
        self.x.append(x)
        self.k.append(know)

    def arrays(self):
        """The kept ticks as arrays.

        Returns
        -------
        t_s : ndarray, shape (T,)
            Tick times [s].
        x : ndarray, shape (N, T, 6)
            The six channels (`batch.channel_values`) [deg, deg/s].
        knowledge : ndarray, shape (N, T, 6)
            Attitude [deg] and rate [deg/s] knowledge errors, x, y, z.
        """
        return np.array(self.t), np.stack(self.x, axis=1), np.stack(self.k, axis=1)


def _step_recorded(drivers, window_start_s):
    """(t (T,), x (N, T, 6), knowledge (N, T, 6)) of the drivers' runs in order; merged along the
    run axis when they can be."""
    try:
        groups = [merge_drivers(drivers)] if len(drivers) > 1 else list(drivers)
    except MergeError:
        groups = list(drivers)
    parts = []
    for d in groups:
        obs = IndexObserver(d, window_start_s)
        d.run(record=False, observer=obs)
        parts.append(obs.arrays())
    t = parts[0][0]
    return t, np.concatenate([p[1] for p in parts]), np.concatenate([p[2] for p in parts])


def index_runs(model, factor_names, rpe_window_s=60.0, seed=0):
    """The nominal and the +-bound runs of `factor_names` on the three-axis `model`, with their
    records; per run the indices of the six channels (`indices.pointing_indices`), the knowledge
    error per axis (largest |.| over the window, and its mean: the bias part), and per run the
    effect split against the nominal (mean shift, std change, class). Rows as
    `indices.budget_indices` returns them for the pitch model (channel names of batch.CHANNELS).

    Parameters
    ----------
    model : object
        The three-axis campaign model (its factors, channels, scenario, window).
    factor_names : sequence of str
        The factors whose +-bound runs are flown.
    rpe_window_s : float, optional
        RPE/MPE block length [s].
    seed : int, optional
        Campaign seed.

    Returns
    -------
    list of dict
        One row per run (nominal first, then the specs' order).
    """
    from sat_sim.driver import InProcessDriver
    want = {"nominal"} | {f"{n}{t}" for n in factor_names for t in "+-"}
    specs = [s for s in model.budget_specs(seed) if s["run_id"] in want]
    drivers = [InProcessDriver(model.run_params(s), [s["seed"]]) for s in specs]
    t, x, know = _step_recorded(drivers, model.window_start_s)
    rows = []
    for i, s in enumerate(specs):
        row = {"run_id": s["run_id"], "factor": s["factor"], "sign": s["sign"]}
        for c, (ch, _, _) in enumerate(CHANNEL_SPECS):
            ind = I.pointing_indices(t, x[i, :, c], model.window_start_s, rpe_window_s)
            row.update({f"{ch}_{key}": v for key, v in ind.items()})
            row[f"knowledge_{ch}"] = float(np.abs(know[i, :, c]).max()) if t.size else float("nan")
            row[f"knowledge_{ch}_mean"] = float(know[i, :, c].mean()) if t.size else float("nan")
        rows.append(row)
    I.add_effect_split(rows, CHANNEL_SPECS)
    return rows


def summation(index_rows, summary, mc, distribution, model):
    """`indices.summation` on the three-axis channels and the budget's factors.

    Parameters
    ----------
    index_rows : list of dict
        Per run the indices and effect split (`index_runs`).
    summary : dict
        Channel -> budget summary with 'D_nom' and 'D_lim' (`budget.budget_table`).
    mc : dict or None
        Channel -> Monte Carlo quantile summary (`montecarlo.mc_summary`); None: no Monte Carlo.
    distribution : {'uniform', 'gaussian'}
        How the Monte Carlo draws a factor.
    model : object
        The three-axis campaign model (its factors, channels, scenario, window).

    Returns
    -------
    list of dict
        One row per channel and rule (`indices.summation`).
    """
    return I.summation(index_rows, summary, mc, distribution, CHANNEL_SPECS, model.factors, ERROR_CLASSES)


WHY_NOT_THE_PAPER = (
    "Paper A budgets the pitch axis of its linearised model only (its Table 3); it gives no "
    "three-axis or real-world figures, so these budgets have no paper counterpart. Against the "
    "pitch model the three-axis hold differs in kind: the magnetorquers cannot torque along the "
    "field, so roll and yaw are coupled through the orbit-periodic field geometry and carry "
    "periodic errors of degrees where the pitch model has a constant offset of 0.28 deg; the "
    "disturbance torques of the physical (default) or real-world (realistic) models vary over the "
    "orbit and with the eclipse instead of the paper's constants; the Table 2 factors enter "
    "through the sensors, the onboard orbit and the true plant, as listed under error classes.")


def write_report(out_dir, *, model, command, table, summary, mc, rows, index_rows, sensitivity,
                 rpe_window_s=60.0, distribution="uniform", plots=True):
    """report.html (plots embedded) with report.json, budget_margins.csv, contributions.csv,
    indices.csv, totals.csv beside it, for the three-axis hold; returns the HTML path.

    Parameters
    ----------
    out_dir : str
        Output folder.
    model : object
        The three-axis campaign model (its factors, channels, scenario, window).
    command : str
        The command line, quoted in the report.
    table : list of dict
        Per factor the budget's accuracies (`budget.budget_table`).
    summary : dict
        Channel -> budget summary with 'D_nom' and 'D_lim' (`budget.budget_table`).
    mc : dict or None
        Channel -> Monte Carlo quantile summary (`montecarlo.mc_summary`); None: no Monte Carlo.
    rows : list of dict
        All run rows (budget and Monte Carlo), with the nominal's settle_s.
    index_rows : list of dict
        Per run the indices and effect split (`index_runs`).
    sensitivity : dict
        The sensitivity analysis (`sensitivity.analyse`).
    rpe_window_s : float, optional
        RPE/MPE block length [s].
    distribution : {'uniform', 'gaussian'}, optional
        How the Monte Carlo draws a factor.
    plots : bool, optional
        Write and embed the budget and Monte Carlo plots.

    Returns
    -------
    str
        The path of report.html.
    """
    import datetime
    import html
    import json
    import os
    from .budget import dump_json
    from .paper import margin_columns, write_csv
    from .report import finish_html, git_commit, html_table
    contrib = I.factor_contributions(index_rows, distribution, CHANNEL_SPECS, model.factors, ERROR_CLASSES)
    totals = summation(index_rows, summary, mc, distribution, model)
    idx = I.index_table(index_rows, CHANNEL_SPECS)
    brows = []
    nominal = {"factor": "nominal", **{f"{ch}_pert": summary[ch]["D_nom"] for ch in model.channels}}
    for r in [nominal] + table + [{"factor": "D_lim (12)", **{f"{ch}_pert": summary[ch]["D_lim"]
                                                              for ch in model.channels}}]:
        row = {"factor": r["factor"]}
        for ch, unit, req in CHANNEL_SPECS:
            m = margin_columns(r[f"{ch}_pert"], req)
            row.update({f"{ch} [{unit}]": r[f"{ch}_pert"], f"{ch} xi [%]": r.get(f"{ch}_xi"),
                        f"{ch} margin": m["margin"], f"{ch} pass": m["pass"]})
        brows.append(row)
    for name, data in (("indices.csv", idx), ("contributions.csv", contrib), ("totals.csv", totals),
                       ("budget_margins.csv", brows)):
        write_csv(os.path.join(out_dir, name), data)
    commit = git_commit()
    meta = {"generated_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "git_commit": commit, "command": command, "config": model.config(),
            "requirement": I.REQUIREMENT, "rpe_window_s": rpe_window_s, "mc_distribution": distribution}
    dump_json(os.path.join(out_dir, "report.json"),
              {**meta, "budget": summary, "montecarlo": mc, "totals": totals, "contributions": contrib,
               "sensitivity_warnings": sensitivity.get("warnings"),
               "regression_R2": sensitivity.get("regression_R2")})
    nom = next(r for r in rows if r["run_id"] == "nominal")
    settle = nom["settle_s"]
    worst = {}
    for t in totals:
        worst[t["channel"]] = max(worst.get(t["channel"], -math.inf), t["value"])
    dom = []
    for ch in model.channels:
        eff = sensitivity["ranked"][ch][:2]
        dom.append(f"{ch}: " + ", ".join(f"{e['factor']} {e['largest_change']:+.3g}" for e in eff))
    scen = model.scenario
    p = model.params
    h = [f"<h1>Three-axis hold accuracy budget, scenario {html.escape(scen)}: design-review report</h1>",
         f"<p>Generated {html.escape(meta['generated_utc'])} from git commit <code>{html.escape(commit)}</code> "
         f"by <code>{html.escape(command)}</code>. Budget factors: {len(model.factors)} of 20 "
         f"({html.escape(', '.join(f.name for f in model.factors))}); a budget over fewer factors than the "
         "20 of Table 2 changes M and sigma of eq. (12) (they average over the factors) and its "
         "sums omit the others.</p>",
         "<h2>Verdict</h2>",
         html_table(totals, ["channel", "unit", "rule", "value", "ci_lower", "ci_upper", "requirement",
                             "margin", "used_fraction", "passed"], "Totals by each rule, per axis, requirement and margin"),
         f"<p>R3 (acquisition within {I.REQUIREMENT['acquisition_s'] / 60:g} min): nominal settle time "
         f"{settle / 60:.1f} min, {'pass' if settle <= I.REQUIREMENT['acquisition_s'] else 'FAIL'}. "
         f"Largest total per axis (any rule): " + html.escape(", ".join(
             f"{ch} {v:.3g} ({v / REQ[u]:.0%} of the requirement)" for (ch, u), v in
             zip(zip(CHANNELS, UNITS), [worst[c] for c in CHANNELS]))) + ". Dominant factors (change at "
         "+-bound): " + html.escape("; ".join(dom)) + ".</p>"]
    h += [f"<p class='warn'><b>{html.escape(w)}</b></p>" for w in sensitivity.get("warnings", [])]
    h += ["<h2>Requirement</h2>",
          html_table([{"id": "R1", "what": "roll, pitch, yaw relative to the orbital frame", "limit": f"+-{I.REQUIREMENT['angle_deg']:g} deg"},
                      {"id": "R2", "what": "body rate relative to the orbital frame (A-1), per axis", "limit": f"+-{I.REQUIREMENT['rate_deg_s']:g} deg/s"},
                      {"id": "R3", "what": "damping + acquisition done", "limit": f"{I.REQUIREMENT['acquisition_s'] / 60:g} min"}]),
          "<h2>Model and assumptions</h2>",
          f"<p>The full simulation through the in-process batch driver (the same core functions as the "
          f"DDS nodes), controller mode {html.escape(str(p.get('controller.mode', p.get('mode', '?'))))}, "
          f"field {html.escape(str(p.get('field.model')))}, orbit {html.escape(str(p.get('orbit.source', 'elements')))}, "
          f"wheels {html.escape(str(p.get('wheels.configuration', 'none')))}; window from "
          f"{model.window_start_s / 60:g} min to the end of the run (A-13); accuracy of a run: max |x| "
          f"over the window (A-12); RPE/MPE blocks {rpe_window_s:g} s. Why the figures differ from the "
          f"paper: {html.escape(WHY_NOT_THE_PAPER)}</p>",
          f"<pre>{html.escape(json.dumps(model.config(), indent=1, default=str))}</pre>",
          "<h2>Budget [A, sec. 9, eq. (12)], per axis</h2>",
          html_table(brows, caption="D_pert = worse of +-bound (A-11); margins to R1 and R2"),
          "<h2>Error classes</h2>",
          html_table([{"factor": f.name, **ERROR_CLASSES[f.name]} for f in model.factors],
                     caption="Table 2 factors as applied"),
          html_table(nominal_sources(p), caption="Sources inside a run"),
          "<h2>Per-factor contributions (bias and periodic parts), per axis</h2>",
          html_table(contrib, caption="mean shifts at +-bound, ensemble mu and sigma of the bias part, change "
                     "of the periodic amplitude (damp) and of max |x| (dmax), effect class, knowledge error mean at +bound"),
          "<h2>Error indices per run and axis (ECSS-E-ST-60-10C)</h2>",
          "<p>APE = the channel itself (target 0); MPE = largest |block mean|; RPE = largest |x - block "
          "mean|; knowledge error: attitude = determined minus true attitude per axis, rate = gyro minus "
          "true body rate; temporal statistics over the window of each run.</p>",
          html_table(idx, caption="margin on the APE")]
    if mc:
        h.append(html_table([{"channel": ch, **{k: q[k] for k in ("n", "quantile", "rank", "lower", "upper",
                                                              "coverage", "max", "mean")}}
                             for ch, q in mc.items()], caption="Monte Carlo: 99.73 % quantile of the per-run max |x|"))
    from .sensitivity import html_section
    h += html_section(sensitivity, model)
    paths = list(sensitivity.get("plots", []))
    if plots:
        from .plots import budget_bars, mc_histograms
        paths.append(budget_bars(table, summary, model, out_dir, "max_abs"))
        if mc:
            paths.append(mc_histograms(rows, mc, summary, model, out_dir, "max_abs"))
    return finish_html(h, paths, out_dir, f"Three-axis accuracy budget ({scen})")
