"""`scripts/accuracy_campaign.py`: budget | montecarlo | rerun, on --model pitch | threeaxis.

Outputs into --out DIR: runs.csv (one row per run, appended per finished chunk; a rerun of the
same command resumes), campaign.json (configuration), budget_table.csv, montecarlo_compare.csv,
summary.json, budget_xi.png, montecarlo_hist.png, campaign.html (one self-contained page: the
requirement with margins, the table, the plots). Bad input: one line on stderr, exit 2.
"""
import argparse
import csv
import json
import os
import sys
import time

from sat_common.requirement import REQUIREMENT

from . import statistics as st
from .sensitivity import SWEEP_MULTIPLES

PROG = "accuracy_campaign"


class UsageError(Exception):
    """A bad command line or campaign folder: `main` prints one line and exits with 2."""


def _add_common(ap):
    ap.add_argument("--model", choices=("pitch", "threeaxis"), default="pitch")
    ap.add_argument("--out", help="output folder (default out/campaign-<command>-<model>)")
    ap.add_argument("--seed", type=int, default=0, help="first run seed (Monte Carlo run k has seed + k)")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (default: a local cluster)")
    ap.add_argument("--workers", type=int, default=2, help="local Dask worker processes (0 = serial, no Dask)")
    ap.add_argument("--chunk", type=int, default=0, help="runs per task (default: 200 pitch, 50 three-axis MC, 41 budget)")
    ap.add_argument("--metric", choices=st.METRICS, default="max_abs", help="accuracy statistic over the window (A-12)")
    ap.add_argument("--sigma", choices=st.SIGMAS, default="population", help="sigma of xi in eq. (12) (A-11)")
    ap.add_argument("--combine", choices=st.COMBINES, default="worse",
                    help="D_pert,i: worse of the +- runs, or both signs as factors (A-11)")
    ap.add_argument("--fresh", action="store_true", help="discard results already in --out")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON")
    ap.add_argument("--window-start-s", type=float, default=REQUIREMENT["acquisition_s"], help="steady-state window start (A-13: 250 min)")
    g = ap.add_argument_group("pitch model readings (spec sec. 10.3; defaults = the spec's)")
    g.add_argument("--field-factor", choices=("plus", "minus_as_printed"), default="plus", help="A-15")
    g.add_argument("--gg-sign", choices=("textbook", "as_printed"), default="textbook", help="A-16")
    g.add_argument("--units", choices=("SI", "MKGSS"), default="SI", help="A-14")
    g.add_argument("--theta-unit", choices=("rad", "deg"), default="rad", help="A-14")
    g.add_argument("--no-saturation", action="store_true", help="A-18 off")
    g.add_argument("--no-wrap", action="store_true", help="A-19 off")
    g.add_argument("--body-torque", choices=("constant", "formula"), default="constant", help="A-20")
    g.add_argument("--orbit-error", choices=("environment", "onboard"), default="environment", help="A-21")
    g.add_argument("--dt", type=float, default=0.5, help="RK4 step [s]")
    g.add_argument("--orbits", type=float, default=None, help="run length [orbits] (default 10, A-13)")
    t = ap.add_argument_group("three-axis model")
    t.add_argument("--scenario", default="default", help="scenario under ros_ws/scenarios or a YAML path")
    t.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override a scenario parameter (repeatable)")


THREEAXIS_REPORT_FACTORS = ("dgyro_z", "dI_x")


def _add_sensitivity_options(ap, sweep_default):
    ap.add_argument("--factors", default=None,
                    help=f"comma-separated factors to sweep (default: {sweep_default} effects; 'none' = no sweep)")
    ap.add_argument("--multiples", default=",".join(f"{k:g}" for k in SWEEP_MULTIPLES),
                    help="sweep sizes in multiples of the Table 2 bound (default %(default)s; write --multiples=-1,1 when the list starts with a minus)")


def _sweep_names(a, model, tab, summ, n_top):
    from .sensitivity import top_factors
    if a.factors is None:
        return ([f.name for f in model.factors] if model.name == "pitch" else
                [e["factor"] for e in top_factors(tab, summ, model, n_top)])
    if a.factors.strip() == "none":
        return []
    return [x.strip() for x in a.factors.split(",") if x.strip()]


def parse_args(argv):
    """Parse the accuracy_campaign command line (subcommands budget, montecarlo, report,
    apply-budget, rerun).

    Parameters
    ----------
    argv : list of str or None
        Arguments (None: sys.argv[1:]).

    Returns
    -------
    argparse.Namespace
        The options.
    """
    ap = argparse.ArgumentParser(prog=PROG, description="Accuracy campaigns of paper A: the "
                                 "error-budget method (steps 1-4, eq. (12)) and a full Monte Carlo, "
                                 "on the pitch model (13)-(18) or the three-axis simulation.")
    sub = ap.add_subparsers(dest="command", required=True)
    b = sub.add_parser("budget", help="nominal + one run per factor at +- bound; Table-3-like table, M, sigma, D_lim")
    _add_common(b)
    m = sub.add_parser("montecarlo", help="all factors drawn together, N runs; 99.73 %% quantile with CI vs the budget")
    _add_common(m)
    m.add_argument("-n", type=int, default=2000, help="number of Monte Carlo runs")
    m.add_argument("--distribution", choices=("uniform", "gaussian"), default="uniform",
                   help="draw within the Table 2 bounds (gaussian: bound = 3 sigma, clipped)")
    m.add_argument("--confidence", type=float, default=0.95, help="CI level of the quantile")
    m.add_argument("--no-budget", action="store_true", help="skip the budget runs (no D_lim beside the quantile)")
    rp = sub.add_parser("report", help="design-review report of the pitch budget: paper side by side, "
                        "error classes and indices, summation rules, Monte Carlo, margins (one HTML)")
    _add_common(rp)
    rp.add_argument("-n", type=int, default=None, help="Monte Carlo runs (default 500 pitch, 0 three-axis; "
                    "an upper CI bound of the 99.73 %% quantile needs n >= 1365)")
    rp.add_argument("--distribution", choices=("uniform", "gaussian"), default="uniform")
    rp.add_argument("--confidence", type=float, default=0.95, help="CI level of the quantile")
    rp.add_argument("--rpe-window-s", type=float, default=60.0, help="RPE/MPE block length [s]")
    _add_sensitivity_options(rp, sweep_default="all pitch factors; three-axis: the largest")
    rp.add_argument("--budget-factors", default=",".join(THREEAXIS_REPORT_FACTORS),
                    help="three-axis: comma-separated factors of the budget ('all' = the 20; default "
                         "%(default)s, a small budget for CI: the full one is 41 runs)")
    rp.add_argument("--paper-readings", choices=("all", "supported", "none"), default="all",
                    help="readings set beside the paper's Table 3 (all = supported + search)")
    sv = sub.add_parser("sensitivity", help="sensitivities: sweep of each factor's size, ranked effects "
                        "(tornado), regression on the Monte Carlo draws, absolute contributions")
    _add_common(sv)
    sv.add_argument("-n", type=int, default=None,
                    help="Monte Carlo runs for the regression (default 200 pitch, 0 three-axis; 0 = none)")
    _add_sensitivity_options(sv, sweep_default="all pitch factors; three-axis: the 2 largest")
    sv.add_argument("--distribution", choices=("uniform", "gaussian"), default="uniform")
    ab = sub.add_parser("apply-budget", help="eq. (12) and the summation rules on a user's error table (CSV)")
    ab.add_argument("table", help="CSV: factor, D_pert [, class, mean, sigma, amplitude]; a row 'nominal' gives D_nom")
    ab.add_argument("--d-nom", type=float, help="D_nom (instead of a 'nominal' row)")
    ab.add_argument("--requirement", type=float, default=REQUIREMENT["angle_deg"],
                    help="requirement in the table's unit (default the +-5 deg of R1)")
    ab.add_argument("--sigma", choices=st.SIGMAS, default="population")
    ab.add_argument("--out", help="folder for applied_budget.csv and applied_totals.csv")
    ab.add_argument("--json", action="store_true")
    r = sub.add_parser("rerun", help="re-run one run of a campaign alone from its seed (three-axis: over DDS, recorded to a bag)")
    r.add_argument("--out", required=True, help="the campaign's output folder")
    r.add_argument("--run-id", required=True, help="run_id of runs.csv (e.g. nominal, dB_x+, mc0000042)")
    r.add_argument("--inprocess", action="store_true", help="re-run in-process and compare with the table instead of DDS")
    r.add_argument("--bag-out", help="parent folder of the DDS run folder (default <out>/rerun)")
    a = ap.parse_args(argv)
    return a


def build_model(a, cfg=None):
    """The campaign model of the options: the pitch model with its readings, or the three-axis
    simulation of a scenario with its overrides.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options (`parse_args`).
    cfg : dict, optional
        Campaign defaults of the three-axis model.

    Returns
    -------
    sat_campaign.models.PitchModel or sat_campaign.models.ThreeAxisModel
        The model.
    """
    from .models import PitchModel, ThreeAxisModel, resolve_threeaxis
    from .pitch_model import PitchOptions
    dist = getattr(a, "distribution", "uniform")
    if a.model == "pitch":
        if a.set or a.scenario != "default":
            raise UsageError("--scenario/--set apply to --model threeaxis only")
        opt = PitchOptions(field_factor=a.field_factor, gg_sign=a.gg_sign, units=a.units,
                           theta_unit=a.theta_unit, saturation=not a.no_saturation, wrap=not a.no_wrap,
                           body_torque=a.body_torque, orbit_error=a.orbit_error, dt_s=a.dt,
                           orbits=a.orbits if a.orbits is not None else 10.0,
                           window_start_s=a.window_start_s)
        try:
            opt.check()
        except ValueError as e:
            raise UsageError(str(e)) from None
        return PitchModel(opt, distribution=dist)
    from sat_common.parameters import ParameterError, parse_set_option
    try:
        over = [parse_set_option(s) for s in a.set]
        if a.orbits is not None:
            if not a.orbits > 0:
                raise UsageError("--orbits must be > 0")
            over += [("run.orbits", a.orbits), ("run.duration_s", 0.0)]
        params, path = resolve_threeaxis(a.scenario, over)
    except ParameterError as e:
        raise UsageError(str(e)) from None
    return ThreeAxisModel(params, os.path.splitext(os.path.basename(path))[0], over,
                          window_start_s=a.window_start_s, distribution=dist)


def _check_common(a):
    if a.workers < 0:
        raise UsageError("--workers must be >= 0")
    if a.chunk < 0:
        raise UsageError("--chunk must be >= 0")
    if getattr(a, "n", 1) is not None and getattr(a, "n", 1) < (0 if a.command == "sensitivity" else 1):
        raise UsageError("-n must be >= 1")
    if not 0 < getattr(a, "confidence", 0.5) < 1:
        raise UsageError("--confidence must be in (0, 1)")
    if not a.dt > 0:
        raise UsageError("--dt must be > 0")
    last_seed = a.seed + max(getattr(a, "n", 1) or 1, 1) - 1   # Monte Carlo run k has seed + k
    if a.seed < 0 or last_seed >= 2 ** 63:
        raise UsageError("--seed: run seeds must be in 0 .. 2**63 - 1 (a ROS int64)")


def _print(text, a):
    if not a.json:
        print(text, flush=True)


def cmd_budget(a, model, out):
    """The error budget (method steps 1-4, eq. (12)): runs, table, budget_table.csv and budget.json.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options (`parse_args`).
    model : object
        The campaign model (`build_model`).
    out : str
        Output folder.

    Returns
    -------
    dict
        The command's summary (also printed / written).
    """
    from .budget import budget_table, dump_json, format_budget, write_budget
    from .distributed import execute
    specs = model.budget_specs(a.seed)
    rows, info = execute(model, specs, out, chunk_size=a.chunk or (200 if model.name == "pitch" else 41),
                         workers=a.workers, scheduler=a.scheduler, progress=not a.no_progress,
                         fresh=a.fresh, label="budget")
    tab, summ = budget_table(rows, model, a.metric, a.sigma, a.combine)
    write_budget(out, tab, summ, model)
    summary = {"command": "budget", "config": model.config(), "metric": a.metric, "sigma": a.sigma,
               "combine": a.combine, "n_factors": len(model.factors), "budget": summ, "table": tab,
               "nominal_R3_settle_s": next(r["settle_s"] for r in rows if r["run_id"] == "nominal"),
               "execution": info}
    if not a.no_plots:
        from .plots import budget_bars
        summary["plots"] = [budget_bars(tab, summ, model, out, a.metric)]
    text = format_budget(tab, summ, model, a.metric, a.sigma, a.combine)
    from .report import write_campaign_html
    summary["html"] = write_campaign_html(out, "budget", model.name, text, budget=summ, plots=summary.get("plots", ()))
    dump_json(os.path.join(out, "summary.json"), summary)
    _print(text, a)
    _print(_exec_line(info, out), a)
    return summary


def cmd_montecarlo(a, model, out):
    """The full Monte Carlo beside the budget: runs, quantiles with CIs, montecarlo.json.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options (`parse_args`).
    model : object
        The campaign model (`build_model`).
    out : str
        Output folder.

    Returns
    -------
    dict
        The command's summary (also printed / written).
    """
    from .budget import budget_table, dump_json, write_budget
    from .distributed import execute
    from .montecarlo import compare, format_compare, mc_summary
    specs = ([] if a.no_budget else model.budget_specs(a.seed)) + model.mc_specs(a.n, a.seed)
    rows, info = execute(model, specs, out, chunk_size=a.chunk or (200 if model.name == "pitch" else 50),
                         workers=a.workers, scheduler=a.scheduler, progress=not a.no_progress,
                         fresh=a.fresh, label="montecarlo")
    tab = summ = None
    if not a.no_budget:
        tab, summ = budget_table([r for r in rows if r["kind"] != "mc"], model, a.metric, a.sigma, a.combine)
        write_budget(out, tab, summ, model)
    mc = mc_summary(rows, model, a.metric, st.P_3SIGMA, a.confidence)
    comp = compare(mc, summ)
    with open(os.path.join(out, "montecarlo_compare.csv"), "w", encoding="utf-8", newline="") as f:
        w = csv.DictWriter(f, list(comp[0].keys()), lineterminator="\n")
        w.writeheader()
        w.writerows(comp)
    summary = {"command": "montecarlo", "config": model.config(), "metric": a.metric, "n": a.n,
               "seed": a.seed, "distribution": a.distribution, "confidence": a.confidence,
               "montecarlo": mc, "compare": comp, "budget": summ, "execution": info}
    if not a.no_plots:
        from .plots import budget_bars, mc_histograms
        summary["plots"] = ([budget_bars(tab, summ, model, out, a.metric)] if tab else []) + \
            [mc_histograms(rows, mc, summ, model, out, a.metric)]
    text = format_compare(comp, model, a.metric)
    from .report import write_campaign_html
    summary["html"] = write_campaign_html(out, "montecarlo", model.name, text, budget=summ, mc=mc,
                                          plots=summary.get("plots", ()))
    dump_json(os.path.join(out, "summary.json"), summary)
    _print(text, a)
    _print(_exec_line(info, out), a)
    return summary


def cmd_report(a, model, out):
    """The campaign report (report.html and its CSV/JSON) of the budget, the Monte Carlo and the indices.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options (`parse_args`).
    model : object
        The campaign model (`build_model`).
    out : str
        Output folder.

    Returns
    -------
    dict
        The command's summary (also printed / written).
    """
    from . import indices as I
    from . import paper as P
    from .budget import budget_table, write_budget
    from .distributed import execute
    from .montecarlo import mc_summary
    from .plots import budget_bars, mc_histograms, pitch_trace
    from .pitch_model import simulate
    from .report import write_report
    if not a.rpe_window_s > 0:
        raise UsageError("--rpe-window-s must be > 0")
    multiples = _parse_multiples(a.multiples)
    if model.name != "pitch":
        return cmd_report_threeaxis(a, model, out, multiples)
    a.n = 500 if a.n is None else a.n
    specs = model.budget_specs(a.seed) + model.mc_specs(a.n, a.seed)
    rows, info = execute(model, specs, out, chunk_size=a.chunk or 200, workers=a.workers,
                         scheduler=a.scheduler, progress=not a.no_progress, fresh=a.fresh, label="report")
    tab, summ = budget_table([r for r in rows if r["kind"] != "mc"], model, a.metric, a.sigma, a.combine)
    write_budget(out, tab, summ, model)
    mc = mc_summary(rows, model, a.metric, st.P_3SIGMA, a.confidence)
    index_rows = I.budget_indices(model.options, model.data, a.rpe_window_s)
    readings = {"all": P.SUPPORTED_READINGS + P.SEARCH_READINGS, "supported": P.SUPPORTED_READINGS,
                "none": ()}[a.paper_readings]
    fr = sr = None
    plots = []
    if readings:
        fr, sr = P.compare_with_paper(readings, orbits=model.options.orbits, dt_s=model.options.dt_s)
        plots += [p for p in P.write_comparison(out, fr, sr, plots=not a.no_plots) if p.endswith(".png")]
    if not a.no_plots:
        plots.append(budget_bars(tab, summ, model, out, a.metric))
        plots.append(mc_histograms(rows, mc, summ, model, out, a.metric))
        r = simulate(model.deltas(specs[0])[None, :], model.data, model.options, record_every=10)
        plots.append(pitch_trace(r["t_s"], r["record"][0], out, "nominal run: theta settles on a constant offset"))
    sens = _sensitivity(a, model, out, rows, tab, summ, multiples, 1)
    plots += sens["plots"]
    settle = next(r["settle_s"] for r in rows if r["run_id"] == "nominal")
    path = write_report(out, model=model, command=" ".join([PROG] + sys.argv[1:]), table=tab, summary=summ,
                        mc=mc, settle_s=settle, index_rows=index_rows, paper_factor_rows=fr,
                        paper_summary_rows=sr, plots=plots, rpe_window_s=a.rpe_window_s,
                        distribution=a.distribution, sensitivity=sens)
    totals = I.summation(index_rows, summ, mc, a.distribution)
    _print_totals(totals, info, out, a)
    return {"command": "report", "report": path, "config": model.config(), "budget": summ,
            "montecarlo": mc, "totals": totals, "execution": info}


def _parse_multiples(text):
    try:
        ks = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UsageError(f"--multiples {text!r}: a comma-separated list of numbers") from None
    if not ks or not all(k == k and abs(k) < 1e6 for k in ks):
        raise UsageError(f"--multiples {text!r}: give at least one finite number")
    return ks


def cmd_sensitivity(a, model, out):
    """Budget (resumed), sweep, ranked effects, regression on the Monte Carlo draws; warnings on
    stderr when a relative xi is meaningless (sensitivity.xi_warnings).

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options (`parse_args`).
    model : object
        The campaign model (`build_model`).
    out : str
        Output folder.

    Returns
    -------
    dict
        The command's summary (also printed / written).
    """
    from .budget import budget_table, write_budget
    from .distributed import execute
    from . import sensitivity as S
    multiples = _parse_multiples(a.multiples)
    n = a.n if a.n is not None else (200 if model.name == "pitch" else 0)
    if n < 0:
        raise UsageError("-n must be >= 0")
    kw = dict(chunk_size=a.chunk or (200 if model.name == "pitch" else 41), workers=a.workers,
              scheduler=a.scheduler, progress=not a.no_progress)
    specs = model.budget_specs(a.seed) + (model.mc_specs(n, a.seed) if n else [])
    rows, info = execute(model, specs, out, fresh=a.fresh, label="sensitivity", **kw)
    brows = [r for r in rows if r["kind"] != "mc"]
    tab, summ = budget_table(brows, model, a.metric, a.sigma, a.combine)
    write_budget(out, tab, summ, model)
    names = _sweep_names(a, model, tab, summ, 2)
    mc = [r for r in rows if r["kind"] == "mc"]
    X, xnames = S.model_draws(model, mc) if mc else (None, None)
    try:
        res = S.analyse(model, out, brows, tab, summ, mc or None, X, names, multiples, a.metric, a.seed,
                        plots=not a.no_plots, draw_names=xnames, **kw)
    except ValueError as e:
        raise UsageError(str(e)) from None
    for w in res["warnings"]:
        print(f"{PROG}: {w}", file=sys.stderr)
    _print(S.format_sensitivity(res, model), a)
    _print(_exec_line(info, out), a)
    return {"command": "sensitivity", "config": model.config(), "budget": summ,
            "warnings": res["warnings"], "regression_R2": res.get("regression_R2"), "execution": info}


def _print_totals(totals, info, out, a):
    for t in totals:
        _print(f"{t['channel']:<10} {t['rule']:<30} {t['value']:>11.4g} {t['unit']:<5} requirement "
               f"{t['requirement']:g}, margin {t['margin']:.4g}: {t['passed']}", a)
    _print(_exec_line(info, out), a)


def _sensitivity(a, model, out, rows, tab, summ, multiples, n_top):
    """The sensitivities of a report (sensitivity.analyse) with the warnings on stderr."""
    from . import sensitivity as S
    brows = [r for r in rows if r["kind"] != "mc"]
    mc = [r for r in rows if r["kind"] == "mc"]
    X, xnames = S.model_draws(model, mc) if mc else (None, None)
    try:
        res = S.analyse(model, out, brows, tab, summ, mc or None, X, _sweep_names(a, model, tab, summ, n_top),
                        multiples, a.metric, a.seed, plots=not a.no_plots, draw_names=xnames,
                        chunk_size=a.chunk or (200 if model.name == "pitch" else 41), workers=a.workers,
                        scheduler=a.scheduler, progress=not a.no_progress)
    except ValueError as e:
        raise UsageError(str(e)) from None
    for w in res["warnings"]:
        print(f"{PROG}: {w}", file=sys.stderr)
    return res


def cmd_report_threeaxis(a, model, out, multiples):
    """The design-review report of the three-axis hold (issue 16 item 6; threeaxis.py).

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options (`parse_args`).
    model : object
        The campaign model (`build_model`).
    out : str
        Output folder.
    multiples : sequence of float
        Multiples of each factor's nominal value swept by the sensitivity part (parsed from
        --multiples).

    Returns
    -------
    dict
        The command's summary (also printed / written).
    """
    from . import threeaxis as T
    from .budget import budget_table, write_budget
    from .distributed import execute
    from .montecarlo import mc_summary
    from .factors import SIM_FACTORS
    names = [x.strip() for x in a.budget_factors.split(",") if x.strip()]
    if names == ["all"]:
        names = [f.name for f in SIM_FACTORS]
    bad = [x for x in names if x not in {f.name for f in SIM_FACTORS}]
    if bad or not names:
        raise UsageError(f"--budget-factors: unknown factor(s) {', '.join(bad) or '(none given)'} "
                         f"(choose from {', '.join(f.name for f in SIM_FACTORS)}, or all)")
    model.factors = tuple(f for f in SIM_FACTORS if f.name in names)
    n = 0 if a.n is None else a.n
    if n < 0:
        raise UsageError("-n must be >= 0")
    specs = model.budget_specs(a.seed) + (model.mc_specs(n, a.seed) if n else [])
    rows, info = execute(model, specs, out, chunk_size=a.chunk or 41, workers=a.workers,
                         scheduler=a.scheduler, progress=not a.no_progress, fresh=a.fresh, label="report")
    tab, summ = budget_table([r for r in rows if r["kind"] != "mc"], model, a.metric, a.sigma, a.combine)
    write_budget(out, tab, summ, model)
    mc = mc_summary(rows, model, a.metric, st.P_3SIGMA, a.confidence) if n else None
    index_rows = T.index_runs(model, names, a.rpe_window_s, a.seed)
    sens = _sensitivity(a, model, out, rows, tab, summ, multiples, 1)
    path = T.write_report(out, model=model, command=" ".join([PROG] + sys.argv[1:]), table=tab, summary=summ,
                          mc=mc, rows=rows, index_rows=index_rows, sensitivity=sens, rpe_window_s=a.rpe_window_s,
                          distribution=a.distribution, plots=not a.no_plots)
    totals = T.summation(index_rows, summ, mc, a.distribution, model)
    _print_totals(totals, info, out, a)
    return {"command": "report", "report": path, "config": model.config(), "budget": summ,
            "montecarlo": mc, "totals": totals, "execution": info}


def cmd_apply_budget(a):
    """Eq. (12) and the summation rules on a user's error table (--table), printed and written as
    CSV.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options (`parse_args`).

    Returns
    -------
    int
        Exit status 0 (UsageError or ValueError on bad input).
    """
    from .budget import apply_error_table, read_error_table
    from .paper import markdown_table, write_csv
    if a.d_nom is not None and not a.d_nom > 0:
        raise UsageError("--d-nom must be > 0")
    rows, totals = apply_error_table(read_error_table(a.table), a.d_nom, a.requirement, a.sigma)
    if a.out:
        os.makedirs(a.out, exist_ok=True)
        write_csv(os.path.join(a.out, "applied_budget.csv"), rows)
        write_csv(os.path.join(a.out, "applied_totals.csv"), totals)
    if a.json:
        print(json.dumps({"factors": rows, "totals": totals}))
    else:
        print(markdown_table(rows, ["factor", "class", "D_pert", "xi_percent"]))
        print(markdown_table(totals))
    return 0


def _exec_line(info, out):
    rate = info["run_steps_per_s"]
    return (f"runs: {info['computed']} computed, {info['reused']} reused from {out}/runs.csv; "
            f"{info['wall_s']:.1f} s" + (f", {rate:,.0f} run-steps/s" if rate else ""))


def cmd_rerun(a):
    """Re-run one run of a campaign folder (--run-id): in-process (the pitch model, or
    --inprocess) compared with its stored row, else over DDS through the simulation's command
    line.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options (`parse_args`).

    Returns
    -------
    int
        Exit status.
    """
    from .distributed import read_rows, table_columns
    cfg_path = os.path.join(a.out, "campaign.json")
    if not os.path.exists(cfg_path):
        raise UsageError(f"{a.out} holds no campaign (no campaign.json)")
    with open(cfg_path, encoding="utf-8") as f:
        cfg = json.load(f)
    model = _model_from_config(cfg)
    rows = {r["run_id"]: r for r in read_rows(os.path.join(a.out, "runs.csv"), table_columns(model))}
    spec = next((s for s in _all_specs(model, rows) if s["run_id"] == a.run_id), None)
    if spec is None:
        raise UsageError(f"run {a.run_id!r} is not in {a.out}/runs.csv")
    if model.name == "pitch" or a.inprocess:
        from .models import run_chunk
        new = run_chunk(model, [spec])[0]
        old = rows.get(a.run_id)
        cols = [c for c in model.columns() if c in new]
        diff = max(abs(new[c] - old[c]) / max(abs(old[c]), 1e-300) for c in cols
                   if isinstance(new[c], float) and old[c] == old[c] and abs(old[c]) != float("inf")) if old else None
        print(f"{PROG}: re-ran {a.run_id} (seed {spec['seed']}) in-process; largest relative "
              f"difference from the table: {diff:.3g}")
        if model.name == "pitch":
            from .pitch_model import simulate
            from .plots import pitch_trace
            r = simulate(model.deltas(spec)[None, :], model.data, model.options, record_every=10)
            print(f"  trace: {pitch_trace(r['t_s'], r['record'][0], a.out, f'pitch model run {a.run_id}')}")
        return 0
    from sat_sim.launcher import main as run_sim_main
    argv = ["--scenario", model.scenario, "--out", a.bag_out or os.path.join(a.out, "rerun")]
    for k, v in model.dds_overrides(spec):
        argv += ["--set", f"{k}={json.dumps(v)}"]
    print(f"{PROG}: re-running {a.run_id} (seed {spec['seed']}) over DDS: run_sim {' '.join(argv)}", flush=True)
    return run_sim_main(argv)


def _model_from_config(cfg):
    from .models import PitchModel, ThreeAxisModel, resolve_threeaxis
    from .pitch_model import PitchOptions
    if cfg["model"] == "pitch":
        return PitchModel(PitchOptions(**cfg["options"]), distribution=cfg["distribution"])
    over = [tuple(o) for o in cfg["overrides"]]
    params, _ = resolve_threeaxis(cfg["scenario"], over)
    return ThreeAxisModel(params, cfg["scenario"], over, cfg["window_start_s"], cfg["distribution"])


def _all_specs(model, rows):
    specs = model.budget_specs(0)
    seeds = {r["run_id"]: r["seed"] for r in rows.values()}
    for s in specs:
        s["seed"] = seeds.get(s["run_id"], s["seed"])
    mc = [r for r in rows.values() if r["kind"] == "mc"]
    for r in mc:
        specs += model.mc_specs(1, r["seed"])
    return specs


def main(argv=None):
    """Command-line entry point of accuracy_campaign.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default: sys.argv[1:]).

    Returns
    -------
    int
        Exit status: 0, 2 for bad input (one line on stderr), 130 on interrupt.
    """
    try:
        a = parse_args(argv)
    except SystemExit as e:
        return int(e.code or 0)
    from .distributed import CampaignError
    try:
        if a.command == "rerun":
            return cmd_rerun(a)
        if a.command == "apply-budget":
            return cmd_apply_budget(a)
        _check_common(a)
        model = build_model(a)
        out = a.out or os.path.join("out", f"campaign-{a.command}-{a.model}")
        t0 = time.perf_counter()
        if a.command == "budget":
            s = cmd_budget(a, model, out)
        elif a.command == "report":
            s = cmd_report(a, model, out)
        elif a.command == "sensitivity":
            s = cmd_sensitivity(a, model, out)
        else:
            s = cmd_montecarlo(a, model, out)
        if a.json:
            print(json.dumps({k: v for k, v in s.items() if k != "table"}, default=str))
        else:
            print(f"{PROG}: wrote {out}/ (runs.csv, summary.json, tables, plots) in "
                  f"{time.perf_counter() - t0:.1f} s")
        return 0
    except (UsageError, CampaignError, ValueError) as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; finished runs are kept in the table, rerun the command to resume",
              file=sys.stderr)
        return 130
    except OSError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
