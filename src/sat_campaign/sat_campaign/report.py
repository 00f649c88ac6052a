"""Design-review report of the pitch-model accuracy budget (issue 16, items 1, 2, 4 and 5): one
plain HTML file with the PNG plots embedded, and the CSV/JSON tables beside it.

Sections: provenance (git commit, command, every parameter), requirement, model and assumptions
(the A-n readings in force), the budget (eq. (12)) with margins, error classes, per-factor
contributions, error indices per run, totals by the summation rules beside eq. (12) and the Monte
Carlo quantile, and the comparison with paper A's Table 3. No templating dependency: the page is
built with `html.escape`. The HTML pieces are `sat_common.html_report`'s (the project's one HTML
writer); this module also writes the requirement Monte Carlo's page (`write_montecarlo_html`).
"""
import datetime
import html
import json
import os

from sat_common.html_report import html_table, img_tag, requirement_rows, write_page
from sat_common.requirement import REQUIREMENT

from . import indices as I
from . import paper as P


def git_commit(path=None):
    """HEAD of the repository holding `path` (this file by default), with '-dirty' when the work
    tree has changes; 'unknown' outside a git checkout (`sat_sim.run_files.git_commit`, the one
    the run provenance records).

    Parameters
    ----------
    path : str, optional
        A file inside the repository.

    Returns
    -------
    str
        The commit hash (with '-dirty'), or 'unknown'.
    """
    from sat_sim.run_files import git_commit as checkout_commit
    return checkout_commit(os.path.dirname(os.path.abspath(path or __file__)))


def budget_rows_with_margin(table, summary):
    """The Table-3-like rows of the pitch budget with R1/R2 requirement, margin and pass/fail.

    Parameters
    ----------
    table, summary
        sat_campaign.budget.budget_table of the pitch model.

    Returns
    -------
    list of dict
        The rows (nominal, factors, M, sigma, D_lim).
    """
    out = []
    for r in [{"case": 0, "factor": "nominal", "pitch_pert": summary["pitch"]["D_nom"], "pitch_xi": None,
               "pitch_rate_pert": summary["pitch_rate"]["D_nom"], "pitch_rate_xi": None}] + table:
        row = {"case": r["case"], "factor": r["factor"], "pitch [deg]": r["pitch_pert"], "xi pitch [%]": r["pitch_xi"]}
        row.update({f"R1 {k}": v for k, v in P.margin_columns(r["pitch_pert"], REQUIREMENT["angle_deg"]).items()
                    if k in ("margin", "pass")})
        row.update({"rate [deg/s]": r["pitch_rate_pert"], "xi rate [%]": r["pitch_rate_xi"]})
        row.update({f"R2 {k}": v for k, v in P.margin_columns(r["pitch_rate_pert"], REQUIREMENT["rate_deg_s"]).items()
                    if k in ("margin", "pass")})
        out.append(row)
    for key, lab in (("M", "M [%]"), ("sigma_population", "sigma [%]"), ("D_lim", "D_lim (12)")):
        row = {"case": "", "factor": lab, "pitch [deg]": summary["pitch"][key],
               "rate [deg/s]": summary["pitch_rate"][key]}
        if key == "D_lim":
            row["R1 margin"] = REQUIREMENT["angle_deg"] - summary["pitch"][key]
            row["R1 pass"] = P.margin_columns(summary["pitch"][key], REQUIREMENT["angle_deg"])["pass"]
            row["R2 margin"] = REQUIREMENT["rate_deg_s"] - summary["pitch_rate"][key]
            row["R2 pass"] = P.margin_columns(summary["pitch_rate"][key], REQUIREMENT["rate_deg_s"])["pass"]
        out.append(row)
    return out


def write_report(out_dir, *, model, command, table, summary, mc, settle_s, index_rows,
                 paper_factor_rows=None, paper_summary_rows=None, plots=(), rpe_window_s=60.0,
                 distribution="uniform", sensitivity=None):
    """Writes report.html, report.json, indices.csv, contributions.csv, totals.csv and
    budget_margins.csv into out_dir.

    Parameters
    ----------
    out_dir : str
        Folder.
    model : object
        The campaign model.
    command : str
        The command line, quoted in the report.
    table, summary
        sat_campaign.budget.budget_table.
    mc : dict or None
        sat_campaign.montecarlo.mc_summary.
    settle_s : float
        Start of the evaluation window [s].
    index_rows : list of dict
        sat_campaign.indices.budget_indices.
    paper_factor_rows, paper_summary_rows : list of dict, optional
        The comparison with [A, Table 3] (sat_campaign.paper).
    plots : sequence of (str, str), optional
        (PNG path, caption) to embed.
    rpe_window_s : float, optional
        RPE block length [s].
    distribution : str, optional
        How the Monte Carlo draws the factors.
    sensitivity : dict, optional
        The sensitivity analysis (`sat_campaign.sensitivity.analyse`): its HTML section, its
        warnings and regression R^2 are added to the report.

    Returns
    -------
    str
        The HTML path.
    """
    contrib = I.factor_contributions(index_rows, distribution)
    totals = I.summation(index_rows, summary, mc, distribution)
    idx = I.index_table(index_rows)
    brows = budget_rows_with_margin(table, summary)
    P.write_csv(os.path.join(out_dir, "indices.csv"), idx)
    P.write_csv(os.path.join(out_dir, "contributions.csv"), contrib)
    P.write_csv(os.path.join(out_dir, "totals.csv"), totals)
    P.write_csv(os.path.join(out_dir, "budget_margins.csv"), brows)
    cfg = model.config()
    commit = git_commit()
    meta = {"generated_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "git_commit": commit, "command": command, "config": cfg, "requirement": REQUIREMENT,
            "rpe_window_s": rpe_window_s, "mc_distribution": distribution}
    from .budget import dump_json
    dump_json(os.path.join(out_dir, "report.json"),
              {**meta, "budget": summary, "montecarlo": mc, "totals": totals, "contributions": contrib,
               "paper_summary": paper_summary_rows,
               "sensitivity_warnings": (sensitivity or {}).get("warnings"),
               "regression_R2": (sensitivity or {}).get("regression_R2")})
    s = summary
    h = ["<h1>Pitch-axis accuracy budget: design-review report</h1>",
         f"<p>Generated {html.escape(meta['generated_utc'])} from git commit <code>{html.escape(commit)}</code> "
         f"by <code>{html.escape(command)}</code>.</p>",
         "<h2>Verdict</h2>",
         html_table([r for r in totals], ["channel", "unit", "rule", "value", "ci_lower", "ci_upper",
                                          "requirement", "margin", "used_fraction", "passed"],
                    "Totals by each rule, requirement and margin"),
         f"<p>R3 (acquisition within {REQUIREMENT['acquisition_s'] / 60:g} min): nominal settle time "
         f"{settle_s / 60:.1f} min, {'pass' if settle_s <= REQUIREMENT['acquisition_s'] else 'FAIL'}. "
         f"Dominant factors on the pitch angle (worse-bound change of max |theta|): "
         + html.escape(", ".join(f"{c['factor']} {c['pitch_dmax']:.3g} deg" for c in
                                 sorted(contrib, key=lambda c: -abs(c["pitch_dmax"]))[:4])) + ".</p>",
         "<h2>Requirement</h2>",
         html_table(requirement_rows()),
         "<h2>Model and assumptions</h2>",
         "<p>Linearised pitch model [A, eqs. (13)-(18)]; every reading of the paper is an option "
         "(A-n, docs/interpretations.md). Steady-state window from "
         f"{model.options.window_start_s / 60:g} min to the end of a {model.options.orbits:g}-orbit run (A-13); "
         f"accuracy of a run: max |x| over the window (A-12); RPE blocks {rpe_window_s:g} s.</p>",
         f"<pre>{html.escape(json.dumps(cfg, indent=1))}</pre>",
         "<h2>Budget [A, sec. 9, eq. (12)]</h2>",
         html_table(brows, caption="D_pert = worse of +-bound (A-11); margins to R1 and R2"),
         "<h2>Error classes</h2>",
         html_table([{"factor": k, **v} for k, v in I.ERROR_CLASSES.items()], caption="Table 2 factors as applied (A-21)"),
         html_table(list(I.NOMINAL_SOURCES), caption="Sources inside the nominal run"),
         "<h2>Per-factor contributions (bias and periodic parts)</h2>",
         html_table(contrib, caption="mean shifts at +-bound, ensemble mu and sigma of the bias part, "
                    "change of the periodic amplitude (damp) and of max |x| (dmax), effect class measured"),
         "<h2>Error indices per run (ECSS-E-ST-60-10C)</h2>",
         html_table(idx, caption=f"window from {model.options.window_start_s / 60:g} min; margin on the APE"),
         ]
    if mc:
        h.append(html_table([{"channel": ch, **{k: q[k] for k in ("n", "quantile", "rank", "lower", "upper",
                                                              "coverage", "max", "mean")}}
                             for ch, q in mc.items()], caption="Monte Carlo: 99.73 % quantile of the per-run max |x|"))
    if sensitivity:
        from .sensitivity import html_section
        h += html_section(sensitivity, model)
    if paper_summary_rows:
        h += ["<h2>Paper A side by side</h2>",
              f"<p>{html.escape(P.PAPER_SOURCE)}. Why the numbers differ: docs/campaigns.md, "
              "'The paper side by side'.</p>",
              html_table(paper_summary_rows, ["reading", "ref", "supported", "metric", "D_nom_deg", "rate_nom_deg_s",
                                              "M_percent", "sigma_percent", "D_lim_deg", "rms_xi_diff_percent",
                                              "R1_margin", "R1_pass", "R2_margin", "R2_pass", "settle_min", "R3_pass"]),
              html_table(P.xi_matrix(paper_factor_rows), caption="xi per case [%]")]
    if sensitivity and sensitivity.get("warnings"):
        h[5:5] = [f"<p class='warn'><b>{html.escape(w)}</b></p>" for w in sensitivity["warnings"]]
    return finish_html(h, plots, out_dir)


def finish_html(h, plots, out_dir, title="Pitch accuracy budget"):
    """Appends the Plots section (the PNGs embedded) to the page body `h` (list of HTML strings)
    and writes out_dir/report.html with `sat_common.html_report.write_page`; returns its path.

    Parameters
    ----------
    h : list of str
        The page body so far (changed in place).
    plots : sequence of str
        PNG paths to embed; missing or empty ones are skipped.
    out_dir : str
        Folder of report.html.
    title : str, optional
        The page title.

    Returns
    -------
    str
        The path of report.html.
    """
    h.append("<h2>Plots</h2>")
    for p in plots:
        if p and os.path.exists(p):
            h.append(img_tag(p))
    return write_page(os.path.join(out_dir, "report.html"), title, h)


def montecarlo_requirement_rows(s):
    """Rows of the requirement table of a requirement Monte Carlo report `s`
    (`sat_campaign.requirement.summarise`): R1 and R2 per axis, the 99.73 % quantile over the runs
    of the per-run max |x| in the window and the pooled 3-sigma, each against its limit (margin =
    1 - value / limit); R3, the runs acquired for good within the limit; and the success of the
    whole requirement with its Wilson 95 % interval.

    Parameters
    ----------
    s : dict
        The report (`sat_campaign.requirement.summarise`).

    Returns
    -------
    list of dict
        Rows: id, axis, quantity, value, limit, margin, pass.
    """
    from sat_common.html_report import margin_cells
    rows = []
    for rid, key, lim, unit in (("R1", "angle_deg", REQUIREMENT["angle_deg"], "deg"),
                                ("R2", "rate_deg_s", REQUIREMENT["rate_deg_s"], "deg/s")):
        if key not in s:
            continue
        for stat, label in (("per_run_max_abs_p99_73", "per-run max |x|, 99.73 % of runs"),
                            ("pooled_three_sigma", "pooled 3-sigma")):
            for i, ax in enumerate(("roll", "pitch", "yaw")):
                v = s[key][stat][i]
                rows.append({"id": rid, "axis": ax, "quantity": f"{label} [{unit}]", "value": v,
                             "limit": f"+-{lim:g}", **margin_cells(v, lim)})
    d = s["acquisition_time"]
    rows.append({"id": "R3", "axis": "-", "quantity": f"runs acquired within {REQUIREMENT['acquisition_s'] / 60:g} min",
                 "value": f"{d['within_250_min']}/{s['runs']}", "limit": f"{REQUIREMENT['acquisition_s'] / 60:g} min",
                 "margin": None, "pass": "pass" if d["within_250_min"] == s["runs"] else "FAIL"})
    lo, hi = s["ci95_wilson"]
    rows.append({"id": "R1-R3", "axis": "-", "quantity": "success rate (Wilson 95 % interval)",
                 "value": f"{100 * s['success_rate']:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]", "limit": "-",
                 "margin": None, "pass": "pass" if s["passed"] == s["runs"] else "FAIL"})
    return rows


def write_montecarlo_html(out_dir, s, plots=(), text=None):
    """montecarlo.html in `out_dir`: the requirement Monte Carlo's summary (`text`, the terminal
    report), the requirement table with margins, the configuration and the plots, one
    self-contained file. Returns its path.

    Parameters
    ----------
    out_dir : str
        Output folder.
    s : dict
        The report (`sat_campaign.requirement.summarise`).
    plots : sequence of str, optional
        PNG files to inline (missing ones are left out).
    text : str, optional
        The terminal report (`format_report`).

    Returns
    -------
    str
        The path of montecarlo.html.
    """
    cfg = s["config"]
    title = f"Requirement Monte Carlo: {s['runs']} runs, scenario {cfg['scenario']}"
    parts = [f"<h1>{html.escape(title)}</h1>",
             f"<p>Generated from git commit <code>{html.escape(git_commit())}</code>; seeds "
             f"{cfg['seeds'][0]}..{cfg['seeds'][1]}, {cfg['orbits']:g} orbits, {html.escape(str(cfg['disturbance']))} "
             f"disturbances, controller {html.escape(str(cfg['controller']))}; {s['passed']}/{s['runs']} runs met R1-R3.</p>"]
    if text:
        parts += ["<h2>Summary</h2>", f"<pre>{html.escape(text)}</pre>"]
    parts += ["<h2>Requirement and margins</h2>", html_table(requirement_rows()),
              html_table(montecarlo_requirement_rows(s), ["id", "axis", "quantity", "value", "limit", "margin", "pass"],
                         "over the steady-state window of every run; margin = 1 - value / limit"),
              "<h2>Configuration</h2>", f"<pre>{html.escape(json.dumps(cfg, indent=1, default=str))}</pre>"]
    imgs = [img_tag(p) for p in plots if p and os.path.exists(p)]
    if imgs:
        parts += ["<h2>Plots</h2>", *imgs]
    return write_page(os.path.join(out_dir, "montecarlo.html"), title, parts)


def campaign_margin_rows(budget=None, mc=None):
    """Requirement rows of an accuracy campaign's `budget` or `montecarlo` command: per channel
    (angle channels against R1, rate channels against R2, by their unit) the budget's D_lim of
    eq. (12) and the Monte Carlo 99.73 % quantile of the per-run accuracy, each with its margin
    (1 - value / limit).

    Parameters
    ----------
    budget : dict, optional
        Channel -> budget summary with 'D_lim' and 'unit' (`budget.budget_table`).
    mc : dict, optional
        Channel -> Monte Carlo summary with 'quantile' and 'unit' (`montecarlo.mc_summary`).

    Returns
    -------
    list of dict
        Rows: id, channel, figure, value, unit, limit, margin, pass.
    """
    from sat_common.html_report import margin_cells
    limits = {"deg": ("R1", REQUIREMENT["angle_deg"]), "deg/s": ("R2", REQUIREMENT["rate_deg_s"])}
    rows = []
    for source, label, key in ((budget, "D_lim, eq. (12)", "D_lim"), (mc, "Monte Carlo q99.73", "quantile")):
        for ch, v in (source or {}).items():
            rid, lim = limits.get(v["unit"], ("-", None))
            cells = margin_cells(v[key], lim) if lim is not None and v[key] is not None \
                else {"margin": None, "pass": None}             # no limit, or D_lim undefined
            rows.append({"id": rid, "channel": ch, "figure": label, "value": v[key], "unit": v["unit"],
                         "limit": "-" if lim is None else f"+-{lim:g}", **cells})
    return rows


def write_campaign_html(out_dir, command, model_name, text, budget=None, mc=None, plots=()):
    """campaign.html in `out_dir` for the accuracy campaign's `budget` and `montecarlo` commands
    (the `report` command writes the longer report.html): the printed table (`text`), the
    requirement with the margins of `campaign_margin_rows`, the plots. Returns its path.

    Parameters
    ----------
    out_dir : str
        Output folder.
    command : str
        The campaign command ('budget' or 'montecarlo').
    model_name : str
        The campaign model's name.
    text : str
        The printed table.
    budget : dict, optional
        Channel -> budget summary (`campaign_margin_rows`).
    mc : dict, optional
        Channel -> Monte Carlo summary (`campaign_margin_rows`).
    plots : sequence of str, optional
        PNG files to inline.

    Returns
    -------
    str
        The path of campaign.html.
    """
    title = f"Accuracy campaign: {command}, {model_name} model"
    parts = [f"<h1>{html.escape(title)}</h1>",
             f"<p>Generated from git commit <code>{html.escape(git_commit())}</code>; the tables beside this "
             "page (CSV, summary.json) hold every figure.</p>",
             "<h2>Requirement and margins</h2>", html_table(requirement_rows())]
    rows = campaign_margin_rows(budget, mc)
    if rows:
        parts.append(html_table(rows, ["id", "channel", "figure", "value", "unit", "limit", "margin", "pass"],
                                "margin = 1 - value / limit"))
    parts += ["<h2>Summary</h2>", f"<pre>{html.escape(text)}</pre>"]
    imgs = [img_tag(p) for p in plots if p and os.path.exists(p)]
    if imgs:
        parts += ["<h2>Plots</h2>", *imgs]
    return write_page(os.path.join(out_dir, "campaign.html"), title, parts)
