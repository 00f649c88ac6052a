"""Sensitivities of the accuracy budget (issue 16, item 3), on either campaign model.

- **Sweep** (`sweep_specs`, `sweep_table`, `sweep_slopes`): one factor at a time at
  k x its Table 2 bound, k in `SWEEP_MULTIPLES` (default -2, -1, -0.5, 0.5, 1, 2; k = 0 is the
  nominal run), all other factors off, computed by the same model and driver as the budget
  (`models.run_chunk` through `distributed.execute`, resumable table `sweep.csv`). Per factor
  and channel the accuracy D(k) and its change D(k) - D_nom, and the least-squares slope of D
  over |k| <= 1 [channel unit per bound].
- **Ranked effects** (`ranked_effects`): from the budget's +-bound runs, each factor's change of
  the accuracy at -bound and at +bound in the channel's unit (degrees, deg/s), ranked by the
  larger magnitude: the tornado chart (`plots_tornado`).
- **Regression** (`regression`): the Monte Carlo runs' accuracy fitted by linear least squares
  on the normalised draws x_i = delta_i / bound_i (the per-run draws of `runs.csv`):
  D = b_0 + sum b_i x_i; R^2 = 1 - SS_res / SS_tot; b_i is the change of D per bound
  (comparable with the sweep slope); the standardised coefficient beta_i = b_i std(x_i) / std(D)
  (population std's) is the share of the spread of D each factor explains (sum beta_i^2 = R^2
  for uncorrelated draws).
- **Absolute contributions** (`absolute_contributions`): D_pert,i - D_nom in the channel's unit
  and as a fraction of the requirement; `xi_warnings`: a relative xi_i = 100 (D_pert,i - D_nom) /
  D_nom is flagged meaningless when D_nom < `XI_MEANINGFUL_FRACTION` (1 %) of the requirement.
  Why 1 %: eq. (12) scales D_nom, so a nominal that small turns even xi of several hundred per
  cent into a change below a few per cent of the requirement; the xi then rank the factors by
  their ratio to a number that is irrelevant to the design (for the pitch rate, 5.3e-6 deg/s
  against 0.01 deg/s: 0.05 %; dBx's "645 %" adds 3.4e-5 deg/s, 0.34 % of R2), and the absolute
  changes in the channel's unit are the meaningful figures. Every other channel of the project's
  budgets is above 1 % (pitch 0.275 deg = 5.5 % of R1, three-axis angles 20-40 %, rates 30-50 %).
"""
import math
import os

import numpy as np

from .plots import _margin_text, plt, requirement_of

SWEEP_MULTIPLES = (-2.0, -1.0, -0.5, 0.5, 1.0, 2.0)
REGRESSION_RUNS_PER_FACTOR = 10
XI_MEANINGFUL_FRACTION = 0.01


def _mult_tag(k):
    return f"{k:+g}"


def sweep_specs(model, factor_names, multiples=SWEEP_MULTIPLES, seed=0):
    """Run specs of the sweep: run_id '<factor>@<k>', kind 'sweep', sign = k (a float), the
    factor at k x bound (three-axis: the budget case's overrides at k x bound).

    Parameters
    ----------
    model : object
        The campaign model (its factors, channels and units).
    factor_names : sequence of str
        Factors to sweep (ValueError for an unknown one).
    multiples : sequence of float, optional
        Multiples k of each factor's Table 2 bound (k = 0: the nominal run, skipped).
    seed : int, optional
        Campaign seed.

    Returns
    -------
    list of dict
        The run specs (`models.spec`).
    """
    from .models import spec
    names = [f.name for f in model.factors]
    bad = [n for n in factor_names if n not in names]
    if bad:
        raise ValueError(f"unknown factor(s) {', '.join(bad)} (choose from {', '.join(names)})")
    out = []
    for name in factor_names:
        for k in multiples:
            k = float(k)
            if k == 0.0:
                continue          # the nominal run
            over = model._case(name, k) if hasattr(model, "_case") else None
            out.append(spec(f"{name}@{_mult_tag(k)}", "sweep", name, k, seed, over))
    return out


def run_sweep(model, out_dir, factor_names, multiples=SWEEP_MULTIPLES, seed=0, nominal_row=None,
              **execute_kw):
    """Runs the sweep (resuming `sweep.csv` in out_dir); returns its rows with the nominal's
    (run with the sweep when `nominal_row` is not given) first.

    Parameters
    ----------
    model : object
        The campaign model (its factors, channels and units).
    out_dir : str
        Output folder.
    factor_names : sequence of str
        Factors to sweep.
    multiples : sequence of float, optional
        Multiples k of each factor's Table 2 bound (k = 0: the nominal run, skipped).
    seed : int, optional
        Campaign seed.
    nominal_row : dict, optional
        The budget's nominal row; None runs the nominal with the sweep.
    **execute_kw
        Passed to `distributed.execute` (chunk size, workers, scheduler, progress).

    Returns
    -------
    rows : list of dict
        The nominal row and the sweep rows.
    info : dict
        The execution's summary (`distributed.execute`).
    """
    from .distributed import execute
    from .models import budget_specs
    specs = sweep_specs(model, factor_names, multiples, seed)
    if nominal_row is None:
        nom = budget_specs([], seed, getattr(model, "_case", None))
        specs = nom + specs
    rows, info = execute(model, specs, out_dir, table="sweep.csv", label="sweep", **execute_kw)
    if nominal_row is not None:
        rows = [nominal_row] + rows
    return rows, info


def sweep_table(rows, model, metric="max_abs"):
    """Per factor, multiple k (with k = 0 the nominal) and channel: D(k) and D(k) - D_nom.
    `rows`: the nominal row (run_id 'nominal') and the sweep rows.

    Parameters
    ----------
    rows : list of dict
        The nominal row and the sweep rows (`run_sweep`).
    model : object
        The campaign model (its factors, channels and units).
    metric : str, optional
        Accuracy index of a run row ('<channel>_<metric>'), default the max |x|.

    Returns
    -------
    list of dict
        One row per factor and k: factor, multiple, delta (k x bound, factor unit), unit, and
        per channel D(k) and D(k) - D_nom [channel unit]; sorted by factor, then k.
    """
    nom = next(r for r in rows if r["run_id"] == "nominal")
    out = []
    for r in rows:
        if r["kind"] != "sweep":
            continue
        f = next(x for x in model.factors if x.name == r["factor"])
        row = {"factor": f.name, "multiple": float(r["sign"]), "delta": float(r["sign"]) * f.bound,
               "unit": f.unit}
        for ch in model.channels:
            row[f"{ch}"] = r[f"{ch}_{metric}"]
            row[f"{ch}_change"] = r[f"{ch}_{metric}"] - nom[f"{ch}_{metric}"]
        out.append(row)
    for name in dict.fromkeys(r["factor"] for r in out):
        row = {"factor": name, "multiple": 0.0, "delta": 0.0,
               "unit": next(x.unit for x in model.factors if x.name == name)}
        for ch in model.channels:
            row[ch] = nom[f"{ch}_{metric}"]
            row[f"{ch}_change"] = 0.0
        out.append(row)
    out.sort(key=lambda r: ([f.name for f in model.factors].index(r["factor"]), r["multiple"]))
    return out


def sweep_slopes(table, model, max_multiple=1.0):
    """Per factor and channel the least-squares slope of D over the sweep points with
    |k| <= max_multiple [channel unit per bound], and the central difference (D(1) - D(-1))/2.

    Parameters
    ----------
    table : list of dict
        The sweep table (`sweep_table`).
    model : object
        The campaign model (its factors, channels and units).
    max_multiple : float, optional
        Largest |k| in the fit.

    Returns
    -------
    list of dict
        Per factor '<ch>_slope' and '<ch>_central' [channel unit per bound] (NaN when the
        points are missing).
    """
    out = []
    for name in dict.fromkeys(r["factor"] for r in table):
        pts = [r for r in table if r["factor"] == name]
        row = {"factor": name}
        for ch in model.channels:
            k = np.array([r["multiple"] for r in pts if abs(r["multiple"]) <= max_multiple + 1e-12])
            d = np.array([r[ch] for r in pts if abs(r["multiple"]) <= max_multiple + 1e-12])
            row[f"{ch}_slope"] = float(np.polyfit(k, d, 1)[0]) if k.size >= 2 else float("nan")
            by_k = {r["multiple"]: r[ch] for r in pts}
            row[f"{ch}_central"] = (0.5 * (by_k[1.0] - by_k[-1.0]) if 1.0 in by_k and -1.0 in by_k
                                    else float("nan"))
        out.append(row)
    return out


def ranked_effects(budget_table, summary, model, channel):
    """Each factor's change of the accuracy of `channel` at -bound and at +bound (channel unit),
    the larger magnitude, its fraction of the requirement, ranked (largest first): the tornado.

    Parameters
    ----------
    budget_table : list of dict
        Per factor the budget's +-bound and perturbed accuracies (`budget.budget_table`).
    summary : dict
        Channel -> budget summary with 'D_nom' (`budget.budget_table`).
    model : object
        The campaign model (its factors, channels and units).
    channel : str
        One of the model's channels.

    Returns
    -------
    list of dict
        Per factor: minus_bound_change, plus_bound_change, largest_change [channel unit],
        of_requirement, rank (1 = largest).
    """
    d_nom = summary[channel]["D_nom"]
    unit = model.units[list(model.channels).index(channel)]
    req = requirement_of(unit)
    out = []
    for r in budget_table:
        lo, hi = r[f"{channel}_minus"] - d_nom, r[f"{channel}_plus"] - d_nom
        big = max(abs(lo), abs(hi))
        out.append({"factor": r["factor"], "channel": channel, "unit": unit, "minus_bound_change": lo,
                    "plus_bound_change": hi, "largest_change": big, "of_requirement": big / req})
    out.sort(key=lambda r: -r["largest_change"])
    for i, r in enumerate(out, 1):
        r["rank"] = i
    return out


def absolute_contributions(budget_table, summary, model):
    """Per factor and channel: D_pert,i - D_nom [channel unit] (worse of the two signs), its
    fraction of the requirement, and the relative xi_i beside it with a flag when the xi are
    meaningless (`xi_meaningful`).

    Parameters
    ----------
    budget_table : list of dict
        Per factor the budget's +-bound and perturbed accuracies (`budget.budget_table`).
    summary : dict
        Channel -> budget summary with 'D_nom' (`budget.budget_table`).
    model : object
        The campaign model (its factors, channels and units).

    Returns
    -------
    list of dict
        Per factor '<ch>_abs' [channel unit], '<ch>_of_requirement', '<ch>_xi' [%] and
        '<ch>_xi_meaningful'.
    """
    out = []
    for r in budget_table:
        row = {"factor": r["factor"]}
        for ch, unit in zip(model.channels, model.units):
            req = requirement_of(unit)
            d = r[f"{ch}_pert"] - summary[ch]["D_nom"]
            row.update({f"{ch}_abs": d, f"{ch}_of_requirement": d / req, f"{ch}_xi": r[f"{ch}_xi"],
                        f"{ch}_xi_meaningful": xi_meaningful(summary[ch]["D_nom"], req)})
        out.append(row)
    return out


def xi_meaningful(d_nom, requirement, fraction=XI_MEANINGFUL_FRACTION):
    """Whether a relative xi against this nominal means anything for the design: D_nom >=
    fraction x requirement (module docstring).

    Parameters
    ----------
    d_nom : float
        Nominal accuracy D_nom [channel unit].
    requirement : float
        The channel's requirement [channel unit].
    fraction : float, optional
        Least D_nom / requirement.

    Returns
    -------
    bool
        True when D_nom is finite and >= fraction x requirement.
    """
    return bool(np.isfinite(d_nom) and abs(d_nom) >= fraction * requirement)


def xi_warnings(summary, model, fraction=XI_MEANINGFUL_FRACTION):
    """One line per channel whose nominal is below `fraction` of its requirement.

    Parameters
    ----------
    summary : dict
        Channel -> budget summary with 'D_nom' and 'xi' (`budget.budget_table`).
    model : object
        The campaign model (its factors, channels and units).
    fraction : float, optional
        Least D_nom / requirement.

    Returns
    -------
    list of str
        The warnings.
    """
    out = []
    for ch, unit in zip(model.channels, model.units):
        req = requirement_of(unit)
        d = summary[ch]["D_nom"]
        if not xi_meaningful(d, req, fraction):
            out.append(f"warning: {ch}: D_nom = {d:.3g} {unit} is below {fraction:.0%} of the requirement "
                       f"({req:g} {unit}); its relative xi (max {np.nanmax(np.abs(summary[ch]['xi'])):.3g} %) "
                       f"are meaningless, read the absolute contributions [{unit}]")
    return out


def draws_matrix(rows, model):
    """Normalised Monte Carlo draws x_i = delta_i / bound_i (n_runs, n_factors) from runs.csv
    rows carrying delta_<factor> columns (the pitch model; the three-axis draws come from
    `threeaxis.sim_draws`).

    Parameters
    ----------
    rows : list of dict
        runs.csv rows; those of kind 'mc' are used.
    model : object
        The campaign model (its factors, channels and units).

    Returns
    -------
    ndarray, shape (n_runs, n_factors)
        The normalised draws [-].
    """
    mc = [r for r in rows if r["kind"] == "mc"]
    return np.array([[r[f"delta_{f.name}"] / f.bound for f in model.factors] for r in mc])


def regression(X, y, names):
    """Linear least squares y = b_0 + X b. X (n, p) normalised draws, y (n,). Returns
    {R2, R2_adjusted = 1 - (1 - R2) (n - 1) / (n - p - 1), intercept, n, rows: per factor b (per
    bound), beta (standardised), rank by |beta|}. Needs n > p + 1 runs; with fewer than
    `REGRESSION_RUNS_PER_FACTOR` runs per factor the coefficients are noise-dominated (the
    adjusted R^2 shows it) and `analyse` warns.

    Parameters
    ----------
    X : array_like, shape (n, p)
        Normalised draws delta_i / bound_i [-].
    y : array_like, shape (n,)
        The runs' accuracy [channel unit].
    names : sequence of str, length p
        The factors of X's columns.

    Returns
    -------
    dict
        R2, R2_adjusted, intercept [channel unit], n, rows (per factor: factor, b_per_bound
        [channel unit per bound], beta [-], rank).
    """
    X, y = np.asarray(X, float), np.asarray(y, float)
    n, p = X.shape
    if n <= p + 1:
        raise ValueError(f"regression needs more runs than factors + 1 ({n} runs, {p} factors)")
    A = np.column_stack([np.ones(n), X])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res ** 2)) / ss_tot if ss_tot > 0 else float("nan")
    sy = float(np.std(y))
    sx = np.std(X, axis=0)
    rows = [{"factor": nm, "b_per_bound": float(b), "beta": float(b * s / sy) if sy > 0 else float("nan")}
            for nm, b, s in zip(names, coef[1:], sx)]
    for i, r in enumerate(sorted(rows, key=lambda r: -abs(r["beta"]) if math.isfinite(r["beta"]) else 0), 1):
        r["rank"] = i
    r2_adj = 1.0 - (1.0 - r2) * (n - 1) / (n - p - 1)
    return {"R2": r2, "R2_adjusted": r2_adj, "intercept": float(coef[0]), "n": n, "rows": rows}


def regression_table(X, rows, model, metric="max_abs", names=None):
    """`regression` of every channel's Monte Carlo accuracy on the normalised draws X (columns:
    `names`, default the model's factors); one row per (channel, factor), and per channel R^2.

    Parameters
    ----------
    X : array_like, shape (n, p)
        Normalised draws of the Monte Carlo runs [-].
    rows : list of dict
        runs.csv rows; those of kind 'mc' are used, in X's row order.
    model : object
        The campaign model (its factors, channels and units).
    metric : str, optional
        Accuracy index of a run row ('<channel>_<metric>'), default the max |x|.
    names : sequence of str, optional
        X's columns; default the model's factors.

    Returns
    -------
    table : list of dict
        Per channel and factor the `regression` row with channel, unit, R2 and R2_adjusted.
    r2 : dict
        Channel -> R^2.
    """
    mc = [r for r in rows if r["kind"] == "mc"]
    names = names or [f.name for f in model.factors]
    out, r2 = [], {}
    for ch, unit in zip(model.channels, model.units):
        y = np.array([r[f"{ch}_{metric}"] for r in mc])
        g = regression(X, y, names)
        r2[ch] = g["R2"]
        for r in g["rows"]:
            out.append({"channel": ch, "unit": unit, **r, "R2": g["R2"], "R2_adjusted": g["R2_adjusted"]})
    return out, r2


def tornado_plot(effects_by_channel, out_dir, name="sensitivity_tornado.png"):
    """Ranked bar chart per channel: each factor's change at -bound and +bound (channel unit).

    Parameters
    ----------
    effects_by_channel : dict
        Channel -> ranked effects (`ranked_effects`).
    out_dir : str
        Output folder.
    name : str, optional
        PNG file name.

    Returns
    -------
    str
        The PNG path.
    """
    chans = list(effects_by_channel)
    fig, axes = plt.subplots(1, len(chans), figsize=(4.2 * len(chans), 0.28 * max(
        len(v) for v in effects_by_channel.values()) + 1.6), squeeze=False)
    for ax, ch in zip(axes[0], chans):
        eff = effects_by_channel[ch][::-1]
        y = np.arange(len(eff))
        ax.barh(y, [e["minus_bound_change"] for e in eff], color="tab:blue", label="-bound")
        ax.barh(y, [e["plus_bound_change"] for e in eff], color="tab:orange", alpha=0.7, label="+bound")
        ax.set_yticks(y, [e["factor"] for e in eff], fontsize=7)
        ax.axvline(0, color="k", lw=0.6)
        unit = eff[0]["unit"] if eff else ""
        ax.set_xlabel(f"change of {ch} accuracy [{unit}] (requirement {requirement_of(unit):g})", fontsize=8)
        ax.tick_params(axis="x", labelsize=7)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def sweep_plot(table, model, out_dir, name="sensitivity_sweep.png"):
    """D(k) against k per channel, one line per factor, with the requirement line.

    Parameters
    ----------
    table : list of dict
        The sweep table (`sweep_table`).
    model : object
        The campaign model (its factors, channels and units).
    out_dir : str
        Output folder.
    name : str, optional
        PNG file name.

    Returns
    -------
    str
        The PNG path.
    """
    fig, axes = plt.subplots(1, len(model.channels), figsize=(4.2 * len(model.channels), 3.4), squeeze=False)
    for ax, ch, unit in zip(axes[0], model.channels, model.units):
        ax.set_prop_cycle(color=plt.cm.tab20.colors)
        for nm in dict.fromkeys(r["factor"] for r in table):
            pts = [r for r in table if r["factor"] == nm]
            ax.plot([r["multiple"] for r in pts], [r[ch] for r in pts], "o-", ms=3, label=nm)
        ax.set_xlabel("factor size [x Table 2 bound]", fontsize=8)
        ax.set_ylabel(f"{ch} accuracy [{unit}]", fontsize=8)
        worst = max(r[ch] for r in table)
        ax.set_title(f"worst {worst:.3g}{_margin_text(worst, unit)}", fontsize=7)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def analyse(model, out_dir, budget_rows, table, summary, mc_rows=None, X=None, factor_names=None,
            multiples=SWEEP_MULTIPLES, metric="max_abs", seed=0, plots=True, draw_names=None,
            **execute_kw):
    """Every sensitivity of item 3 for one campaign, written beside the budget: the sweep of
    `factor_names` (default all) at `multiples` x bound (`sweep.csv` runs, `sensitivity_sweep.csv`,
    `sensitivity_slopes.csv`), the ranked effects (`sensitivity_ranked.csv`, tornado chart), the
    absolute contributions with the xi flag (`sensitivity_absolute.csv`), the regression on the
    Monte Carlo draws when `mc_rows` and their normalised draws `X` are given
    (`sensitivity_regression.csv`; `draw_names`: X's columns), the xi warnings, all in
    `sensitivity.json`.
    Returns that dict (with 'plots': the PNG paths).

    Parameters
    ----------
    model : object
        The campaign model (its factors, channels and units).
    out_dir : str
        Output folder.
    budget_rows : list of dict
        The budget's run rows (with the 'nominal' one).
    table : list of dict
        Per factor the budget's +-bound and perturbed accuracies (`budget.budget_table`).
    summary : dict
        Channel -> budget summary with 'D_nom' (`budget.budget_table`).
    mc_rows : list of dict, optional
        The Monte Carlo run rows.
    X : ndarray, shape (n_runs, n_factors), optional
        Their normalised draws (`model_draws`).
    factor_names : sequence of str, optional
        Factors to sweep; default all (an empty list: no sweep).
    multiples : sequence of float, optional
        Multiples k of each factor's Table 2 bound (k = 0: the nominal run, skipped).
    seed : int, optional
        Campaign seed.
    metric : str, optional
        Accuracy index of a run row ('<channel>_<metric>'), default the max |x|.
    plots : bool, optional
        Write the sweep and tornado PNGs.
    draw_names : sequence of str, optional
        X's columns.
    **execute_kw
        Passed to `distributed.execute` for the sweep.

    Returns
    -------
    dict
        metric, multiples, sweep_factors, sweep, slopes, ranked, absolute, regression,
        regression_R2, regression_R2_adjusted (when there is a regression), warnings, plots.
    """
    from .budget import dump_json
    from .paper import write_csv
    names = factor_names if factor_names is not None else [f.name for f in model.factors]
    nominal = next(r for r in budget_rows if r["run_id"] == "nominal")
    res = {"metric": metric, "multiples": list(multiples), "sweep_factors": list(names),
           "xi_meaningful_fraction": XI_MEANINGFUL_FRACTION, "plots": []}
    if names:
        rows, info = run_sweep(model, out_dir, names, multiples, seed, nominal_row=nominal, **execute_kw)
        sw = sweep_table(rows, model, metric)
        res.update(sweep=sw, slopes=sweep_slopes(sw, model), sweep_execution=info)
        write_csv(os.path.join(out_dir, "sensitivity_sweep.csv"), sw)
        write_csv(os.path.join(out_dir, "sensitivity_slopes.csv"), res["slopes"])
        if plots:
            res["plots"].append(sweep_plot(sw, model, out_dir))
    ranked = {ch: ranked_effects(table, summary, model, ch) for ch in model.channels}
    res["ranked"] = ranked
    write_csv(os.path.join(out_dir, "sensitivity_ranked.csv"), [r for ch in ranked for r in ranked[ch]])
    res["absolute"] = absolute_contributions(table, summary, model)
    write_csv(os.path.join(out_dir, "sensitivity_absolute.csv"), res["absolute"])
    res["warnings"] = xi_warnings(summary, model)
    if mc_rows is not None and X is not None and len(X) > X.shape[1] + 1:
        reg, r2 = regression_table(X, mc_rows, model, metric, draw_names)
        res.update(regression=reg, regression_R2=r2,
                   regression_R2_adjusted={r["channel"]: r["R2_adjusted"] for r in reg})
        n, p = X.shape
        if n < REGRESSION_RUNS_PER_FACTOR * p:
            res["warnings"].append(f"warning: regression on {n} Monte Carlo runs for {p} factors (fewer than "
                                   f"{REGRESSION_RUNS_PER_FACTOR} per factor): its coefficients are dominated by "
                                   "noise, read the adjusted R^2 and the one-at-a-time effects")
        write_csv(os.path.join(out_dir, "sensitivity_regression.csv"), reg)
    if plots:
        res["plots"].append(tornado_plot(ranked, out_dir))
    dump_json(os.path.join(out_dir, "sensitivity.json"), res)
    return res


def format_sensitivity(res, model, top=5):
    """Text summary: per channel the top ranked effects, the regression R^2 and its top factors.

    Parameters
    ----------
    res : dict
        The result of `analyse`.
    model : object
        The campaign model (its factors, channels and units).
    top : int, optional
        Effects and coefficients listed per channel.

    Returns
    -------
    str
        The summary lines.
    """
    lines = []
    for ch, unit in zip(model.channels, model.units):
        eff = res["ranked"][ch][:top]
        lines.append(f"{ch} [{unit}] largest effects at +-bound: " +
                     ", ".join(f"{e['factor']} {e['largest_change']:.3g} ({e['of_requirement']:.2%} of req.)"
                               for e in eff))
        if "regression" in res:
            reg = sorted((r for r in res["regression"] if r["channel"] == ch), key=lambda r: r["rank"])[:top]
            lines.append(f"  regression R^2 = {res['regression_R2'][ch]:.3f} (adjusted "
                         f"{res['regression_R2_adjusted'][ch]:.3f}); standardised: " +
                         ", ".join(f"{r['factor']} {r['beta']:+.3f}" for r in reg))
    return "\n".join(lines)


def top_factors(table, summary, model, k=2):
    """The k factors with the largest change of any channel at +-bound, as a fraction of that
    channel's requirement (the default sweep of the expensive three-axis model).

    Parameters
    ----------
    table : list of dict
        Per factor the budget's +-bound accuracies (`budget.budget_table`).
    summary : dict
        Channel -> budget summary with 'D_nom'.
    model : object
        The campaign model (its factors, channels and units).
    k : int, optional
        Number of factors.

    Returns
    -------
    list of dict
        factor and of_requirement (largest change / requirement), largest first.
    """
    best = {}
    for ch in model.channels:
        for e in ranked_effects(table, summary, model, ch):
            best[e["factor"]] = max(best.get(e["factor"], 0.0), e["of_requirement"])
    order = sorted(best, key=lambda f: -best[f])[:k]
    return [{"factor": f, "of_requirement": best[f]} for f in order]


def model_draws(model, mc_rows):
    """(X, names): the normalised draws (n_runs, n_factors) of the Monte Carlo rows and the
    factors' names: from the delta_ columns of runs.csv (pitch), or re-drawn from each run's seed
    streams (three-axis, `threeaxis.sim_draws`: all 20 factors, the Monte Carlo draws them all
    whatever subset the budget runs).

    Parameters
    ----------
    model : object
        The campaign model (its factors, channels and units).
    mc_rows : list of dict
        The Monte Carlo run rows (with 'seed').

    Returns
    -------
    X : ndarray, shape (n_runs, n_factors)
        The normalised draws [-].
    names : list of str
        The factors of X's columns.
    """
    if model.name == "pitch":
        return draws_matrix(mc_rows, model), [f.name for f in model.factors]
    from .factors import SIM_FACTORS
    from .threeaxis import sim_draws
    spec = model.mc_specs(1, 0)[0]
    return sim_draws(model.run_params(spec), [r["seed"] for r in mc_rows]), [f.name for f in SIM_FACTORS]


def html_section(res, model):
    """The report's 'Sensitivities' section (HTML list of strings; plots are embedded by the
    caller): the xi warnings, the ranked effects per channel with the requirement fraction, the
    absolute contributions, the sweep slopes beside the regression coefficients, R^2.

    Parameters
    ----------
    res : dict
        The result of `analyse`.
    model : object
        The campaign model (its factors, channels and units).

    Returns
    -------
    list of str
        The section's HTML.
    """
    import html
    from .report import html_table
    h = ["<h2>Sensitivities</h2>",
         "<p>Ranked effects: each factor's change of the accuracy at -bound and +bound (one at a "
         "time, the budget's runs), in the channel's unit and as a fraction of the requirement. "
         f"Sweep: the factor at {', '.join(f'{k:g}' for k in res['multiples'])} x its bound, the "
         "slope of D over |k| <= 1 per bound. Regression: the Monte Carlo accuracy fitted by least "
         "squares on the normalised draws delta/bound; b = change per bound (compare with the sweep "
         "slope), beta = standardised coefficient (share of the spread), R^2 = fraction of the "
         f"spread a linear model explains. A relative xi is flagged meaningless when D_nom is below "
         f"{res['xi_meaningful_fraction']:.0%} of the requirement.</p>"]
    for w in res["warnings"]:
        h.append(f"<p class='warn'><b>{html.escape(w)}</b></p>")
    for ch in model.channels:
        h.append(html_table(res["ranked"][ch][:10], ["rank", "factor", "unit", "minus_bound_change",
                                                     "plus_bound_change", "largest_change", "of_requirement"],
                            f"{ch}: ranked effects (largest first, top 10)"))
    cols = ["factor"] + [f"{ch}_{k}" for ch in model.channels for k in ("abs", "of_requirement", "xi",
                                                                         "xi_meaningful")]
    h.append(html_table(res["absolute"], cols, "Absolute contributions D_pert,i - D_nom (worse sign)"))
    if res.get("slopes"):
        reg = {(r["channel"], r["factor"]): r for r in res.get("regression", [])}
        rows = []
        for s in res["slopes"]:
            for ch in model.channels:
                g = reg.get((ch, s["factor"]), {})
                rows.append({"factor": s["factor"], "channel": ch, "sweep slope per bound": s[f"{ch}_slope"],
                             "central difference": s[f"{ch}_central"], "regression b per bound": g.get("b_per_bound"),
                             "beta": g.get("beta")})
        h.append(html_table(rows, caption="Sweep slopes beside the regression coefficients"))
    if res.get("regression"):
        h.append(html_table([{"channel": ch, "R2": r2, "R2 adjusted": res["regression_R2_adjusted"][ch]}
                             for ch, r2 in res["regression_R2"].items()],
                            caption="Regression on the Monte Carlo draws: R^2 per channel"))
        top = [r for r in sorted(res["regression"], key=lambda r: (r["channel"], r["rank"])) if r["rank"] <= 5]
        h.append(html_table(top, ["channel", "rank", "factor", "b_per_bound", "beta", "R2"],
                            "Regression: the five largest standardised coefficients per channel"))
    return h
