"""The HTML report of one run (issue 15, item 5): `analysis.html` beside analysis.json/.md and the
plots, one self-contained file (plots inlined, `sat_common.html_report`) with the summary, the
requirement R1-R3 [A, sec. 2] with margins over the steady-state window (A-13), the window
statistics per axis (A-12) and the plots. Written by `sat_sim.analysis.write_report`, i.e. by
every run's summary and by scripts/analyze_bag.py.
"""
import html
import os

from sat_common.html_report import html_table, img_tag, margin_cells, requirement_rows, write_page

AXES = ("roll", "pitch", "yaw")


def requirement_margin_rows(s):
    """Rows of the requirement table of a run summary `s` (`sat_sim.analysis.evaluate`): R1 per
    axis (max |angle| over the window against +-angle_deg), R2 per axis (max |rate| against
    +-rate_deg_s), R3 (acquisition time against acquisition_s, in min). Margin = 1 - value /
    limit, the same figure as analysis.json's margin_angle / margin_rate and the viewer's
    /attitude/margin topics; a run that ends before the window has no R1/R2 values (FAIL).

    Parameters
    ----------
    s : dict
        The run summary (`sat_sim.analysis.evaluate`).

    Returns
    -------
    list of dict
        Rows: id, quantity, value [deg, deg/s or min], limit, margin, pass.
    """
    req = s["requirement"]
    rows = []
    for rid, key, lim, unit in (("R1", "angle_deg", req["angle_deg"], "deg"), ("R2", "rate_deg_s", req["rate_deg_s"], "deg/s")):
        for i, ax in enumerate(AXES):
            v = s[key]["max_abs"][i] if key in s else None
            rows.append({"id": rid, "quantity": f"max |{ax}| [{unit}]" if rid == "R1" else f"max |{ax} rate| [{unit}]",
                         "value": v, "limit": f"+-{lim:g}", **margin_cells(v, lim)})
    t = s["acquisition_time_s"]
    rows.append({"id": "R3", "quantity": "acquisition time [min]", "value": None if t is None else t / 60.0,
                 "limit": f"{req['acquisition_s'] / 60:g}",
                 **margin_cells(None if t is None else t / 60.0, req["acquisition_s"] / 60.0)})
    return rows


def statistics_rows(s):
    """Per quantity and axis: max |x|, mean, std and 3-sigma (|mean| + 3 std, A-12) over the window.

    Parameters
    ----------
    s : dict
        The run summary (`sat_sim.analysis.evaluate`).

    Returns
    -------
    list of dict
        Rows per quantity and axis [deg or deg/s]; none when the run has no window.
    """
    rows = []
    for key, unit in (("angle_deg", "deg"), ("rate_deg_s", "deg/s")):
        if key not in s:
            continue
        st = s[key]
        for i, ax in enumerate(AXES):
            rows.append({"quantity": f"{'angle' if key == 'angle_deg' else 'rate'} [{unit}]", "axis": ax,
                         "max |x|": st["max_abs"][i], "mean": st["mean"][i], "std": st["std"][i],
                         "3-sigma": st["three_sigma"][i]})
    return rows


def write_run_html(s, out_dir, plots=(), title=None):
    """Writes analysis.html for run summary `s` into `out_dir`; returns its path. `plots`: PNG
    files to inline (missing files are left out); `title` default: the run folder's name.

    Parameters
    ----------
    s : dict
        The run summary (`sat_sim.analysis.evaluate`, with its bag).
    out_dir : str
        Output folder.
    plots : sequence of str, optional
        PNG files to inline.
    title : str, optional
        Page title.

    Returns
    -------
    str
        The path of analysis.html.
    """
    from .analysis import format_summary
    bag = (s.get("bag") or "").rstrip(os.sep)
    bag_folder = os.path.dirname(bag) if bag.endswith(".mcap") else bag
    run = os.path.basename(os.path.dirname(bag_folder)) or "run"
    title = title or f"satsim run {run}"
    verdict = "PASS" if s["passed"] else "FAIL"
    parts = [f"<h1>{html.escape(title)}</h1>",
             f"<p>Requirement R1-R3: <b>{verdict}</b> ({html.escape(s['reason'])}). Bag: "
             f"<code>{html.escape(s.get('bag', ''))}</code>; duration {s['duration_s'] / 60:.1f} min; steady-state "
             f"window from {s['window'][0] / 60:g} min (A-13).</p>",
             "<h2>Summary</h2>", f"<pre>{html.escape(format_summary(s))}</pre>",
             "<h2>Requirement and margins</h2>", html_table(requirement_rows(s["requirement"])),
             html_table(requirement_margin_rows(s), ["id", "quantity", "value", "limit", "margin", "pass"],
                        "over the steady-state window; margin = 1 - value / limit")]
    stats = statistics_rows(s)
    if stats:
        parts += ["<h2>Window statistics</h2>", html_table(stats, caption="attitude and rate relative to the orbital frame")]
    if s.get("mode_changes"):
        parts += ["<h2>Controller modes</h2>",
                  html_table([{"tick": i, "mode": m} for i, m in s["mode_changes"]], caption="mode changes")]
    imgs = [img_tag(p) for p in plots if p and os.path.exists(p)]
    if imgs:
        parts += ["<h2>Plots</h2>", *imgs]
    return write_page(os.path.join(out_dir, "analysis.html"), title, parts)
