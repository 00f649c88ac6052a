"""Design-review report of the pitch-model accuracy budget (issue 16, items 1, 2, 4 and 5): one
plain HTML file with the PNG plots embedded, and the CSV/JSON tables beside it.

Sections: provenance (git commit, command, every parameter), requirement, model and assumptions
(the A-n readings in force), the budget (eq. (12)) with margins, error classes, per-factor
contributions, error indices per run, totals by the summation rules beside eq. (12) and the Monte
Carlo quantile, and the comparison with paper A's Table 3. No templating dependency: the page is
built with `html.escape`.
"""
import base64
import datetime
import html
import json
import os
import subprocess

from sat_common.requirement import REQUIREMENT

from . import indices as I
from . import paper as P


def git_commit(path=None):
    """HEAD of the repository holding `path` (this file by default), with '+dirty' when the work
    tree has changes; 'unknown' outside a git checkout.

    Parameters
    ----------
    path : str, optional
        A file inside the repository.

    Returns
    -------
    str
        The commit hash (with '+dirty'), or 'unknown'.
    """
    cwd = os.path.dirname(os.path.abspath(path or __file__))
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=cwd,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return head + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _cell(v):
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return P._fmt(v)
    return "-" if v is None else str(v)


def html_table(rows, columns=None, caption=None):
    """An HTML table of dict rows (floats as sat_campaign.paper formats them, booleans yes/no,
    None "-"; cells reading "pass"/"FAIL" are coloured).

    Parameters
    ----------
    rows : list of dict
        The rows.
    columns : list of str, optional
        Columns, in order (default: the first row's keys).
    caption : str, optional
        Table caption.

    Returns
    -------
    str
        HTML.
    """
    cols = columns or list(rows[0].keys())
    out = ["<table>"]
    if caption:
        out.append(f"<caption>{html.escape(caption)}</caption>")
    out.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>")
    for r in rows:
        cells = []
        for c in cols:
            v = _cell(r.get(c))
            cls = ' class="fail"' if v == "FAIL" else (' class="pass"' if v == "pass" else "")
            cells.append(f"<td{cls}>{html.escape(v)}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _img(path, alt):
    with open(path, "rb") as f:
        data = base64.b64encode(f.read()).decode("ascii")
    return f'<p><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}" style="max-width:100%"></p>'


CSS = ("body{font-family:sans-serif;max-width:1200px;margin:auto;font-size:13px}"
       "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #999;padding:2px 5px;"
       "text-align:right}th{background:#eee}td.fail{background:#f99}td.pass{background:#cfc}"
       "caption{text-align:left;font-weight:bold}.warn{color:#a00}@media print{img{max-width:100%}}")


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
    h = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Pitch accuracy budget</title>"
         f"<style>{CSS}</style></head><body>",
         "<h1>Pitch-axis accuracy budget: design-review report</h1>",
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
         html_table([{"id": "R1", "what": "attitude angle relative to the orbital frame", "limit": f"+-{REQUIREMENT['angle_deg']:g} deg"},
                     {"id": "R2", "what": "body rate relative to the orbital frame (A-1)", "limit": f"+-{REQUIREMENT['rate_deg_s']:g} deg/s"},
                     {"id": "R3", "what": "damping + acquisition done", "limit": f"{REQUIREMENT['acquisition_s'] / 60:g} min"}]),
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
        h[6:6] = [f"<p class='warn'><b>{html.escape(w)}</b></p>" for w in sensitivity["warnings"]]
    return finish_html(h, plots, out_dir)


def finish_html(h, plots, out_dir):
    """Appends the Plots section (the PNGs embedded) to the page `h` (list of HTML strings) and
    writes out_dir/report.html; returns its path.

    Parameters
    ----------
    h : list of str
        The page so far (changed in place).
    plots : sequence of str
        PNG paths to embed; missing or empty ones are skipped.
    out_dir : str
        Folder of report.html.

    Returns
    -------
    str
        The path of report.html.
    """
    h.append("<h2>Plots</h2>")
    for p in plots:
        if p and os.path.exists(p):
            h.append(_img(p, os.path.basename(p)))
    h.append("</body></html>")
    path = os.path.join(out_dir, "report.html")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(h))
    return path
