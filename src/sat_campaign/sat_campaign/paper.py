"""Paper A's own results (its Table 3 and the conclusion's M, sigma, D_lim), in one place, and the
pitch-model budget under each reading the project supports set beside them (issue 16, item 1).

The specification (spec sec. 11) withholds these numbers so that they can serve as an independent
acceptance check; issue 16 quotes them. They are data here, not inputs of any model: nothing in
the simulation reads them. Every difference is explained in docs/campaigns.md ("The paper side by
side").

Readings: `SUPPORTED_READINGS` are the selectable options of `pitch_model.PitchOptions` and of the
budget statistics (A-12 metric, A-13 window, A-14 units / theta unit, A-15 field factor, A-16
gravity-gradient sign, A-18 saturation, A-19 wrap, A-20 body torque, A-21 orbit error), each
flipped alone from the defaults. `SEARCH_READINGS` change the paper's *data* (not a supported
reading, never a default): the sign of the body-magnetism torque M_y^k (its sign is unknown a
priori, spec sec. 4.3) and the loop gain K_y; they are the search for what reproduces the paper.
"""
import csv
from dataclasses import dataclass, field, replace
import math
import os

import numpy as np

from sat_common.requirement import REQUIREMENT

from . import statistics as st

# [A, Table 3], as quoted in issue 16: (case, factor, size as printed, pitch accuracy with that
# factor [deg], xi [%]); nominal D_nom and the rate accuracy; the conclusion's rounded M, sigma
# and D_lim = 0.476 (1 + (8.8 + 37.2) / 100) = 0.695 deg.
PAPER_SOURCE = "[A, Table 3 and conclusion] (numbers quoted in issue 16; withheld from the spec)"
PAPER_D_NOM_DEG = 0.476
PAPER_RATE_NOM_DEG_S = 0.001
PAPER_M_PERCENT = 8.8
PAPER_SIGMA_PERCENT = 12.4
PAPER_D_LIM_DEG = 0.695
PAPER_TABLE3 = (
    (1, "dIx", "+-10 %", 0.478, 0.4),
    (2, "dIy", "+-10 %", 0.478, 0.4),
    (3, "dIz", "+-10 %", 0.478, 0.4),
    (4, "dMa", "+-20 %", 0.504, 5.9),
    (5, "dMc", "+-20 %", 0.536, 12.6),
    (6, "dBx", "+-10 %", 0.491, 3.2),
    (7, "dBy", "+-10 %", 0.477, 0.2),
    (8, "dBz", "+-10 %", 0.561, 17.8),
    (9, "dr", "+-5000 m", 0.478, 0.4),
    (10, "di", "+-1 deg", 0.479, 0.6),
    (11, "dtheta", "+-0.1 deg", 0.575, 20.8),
    (12, "domega", "+-0.001 deg/s", 0.679, 42.6),
)


def paper_formula12(rounded=False):
    """Method steps 3-4 [A, eq. (12)] on the paper's own xi column, with the project's statistics
    (A-11: equally weighted mean, population sigma). `rounded`: the paper's printed M = 8.8 %,
    sigma = 12.4 % instead of the column's.

    Parameters
    ----------
    rounded : bool, optional
        Use the paper's printed M and sigma.

    Returns
    -------
    dict
        M, sigma_population, sigma_sample [%], D_nom, D_lim [deg].
    """
    xi = np.array([r[4] for r in PAPER_TABLE3])
    m, s_pop, s_smp = st.mean_xi(xi), st.sigma_xi(xi, "population"), st.sigma_xi(xi, "sample")
    if rounded:
        m, s_pop = PAPER_M_PERCENT, PAPER_SIGMA_PERCENT
    return {"M": m, "sigma_population": s_pop, "sigma_sample": s_smp, "D_nom": PAPER_D_NOM_DEG,
            "D_lim": st.limit_estimate(PAPER_D_NOM_DEG, m, s_pop)}


@dataclass(frozen=True)
class Reading:
    """One reading of the paper: pitch-model options, data changes, and the A-12 metric.

    Parameters
    ----------
    name : str
        Name of the reading.
    ref : str
        The A-n item it selects.
    options : dict, optional
        PitchOptions changes.
    data : dict, optional
        PitchData changes (search readings only).
    metric : str, optional
        Accuracy statistic (A-12).
    supported : bool, optional
        A reading the interpretations support (False: a search).
    note : str, optional
        One line on what it changes.
    """
    name: str
    ref: str                                   # the A-n item it selects
    options: dict = field(default_factory=dict)
    data: dict = field(default_factory=dict)   # PitchData changes (search readings only)
    metric: str = "max_abs"
    supported: bool = True
    note: str = ""


SUPPORTED_READINGS = (
    Reading("default", "A-11..A-21", note="the project's defaults"),
    Reading("metric 3rms", "A-12", metric="3rms", note="3 RMS(theta) over the window"),
    Reading("metric mean3std", "A-12", metric="mean3std", note="|mean| + 3 std over the window"),
    Reading("window 60 min", "A-13", {"window_start_s": 3600.0}, note="window from 60 min instead of 250 min"),
    Reading("units MKGSS", "A-14", {"units": "MKGSS"}, note="integrated in kgf m s^2 as printed"),
    Reading("theta in deg", "A-14", {"theta_unit": "deg"}, note="theta, thetadot in degrees in (14)"),
    Reading("field minus as printed", "A-15", {"field_factor": "minus_as_printed"},
            note="(B_x^2 - B_z^2) of (15) as printed"),
    Reading("gg as printed", "A-16", {"gg_sign": "as_printed"}, note="printed (destabilising) sign of (16)"),
    Reading("no saturation", "A-18", {"saturation": False}, note="no 10 A m^2 clip"),
    Reading("no wrap", "A-19", {"wrap": False}, note="theta not wrapped in (14)"),
    Reading("body torque formula", "A-20", {"body_torque": "formula"}, note="(17)-(18) with the true field"),
    Reading("orbit error onboard", "A-21", {"orbit_error": "onboard"}, note="dr, di in the controller's omega_0 only"),
)

# K_y fitted (to 3 digits) so that D_nom = 0.476 deg with M_y^k reversed; see docs/campaigns.md
K_Y_FIT = -0.0205
SEARCH_READINGS = (
    Reading("M_k reversed", "search (spec 4.3)", data={"M_k": -1.6e-6}, supported=False,
            note="body-magnetism torque with the opposite sign"),
    Reading("M_k off", "search", data={"M_k": 0.0}, supported=False, note="no body-magnetism torque"),
    Reading("K_y/4.9, M_k reversed", "search (gain)", data={"K_y": K_Y_FIT, "M_k": -1.6e-6}, supported=False,
            note=f"loop gain K_y = {K_Y_FIT} (fitted to D_nom), M_k reversed"),
    Reading("K_y/4.9, M_k reversed, mean3std", "search (gain, A-12)", data={"K_y": K_Y_FIT, "M_k": -1.6e-6},
            metric="mean3std", supported=False, note="as above with |mean| + 3 std"),
)


def reading_model(reading, **option_overrides):
    """The PitchModel of a reading (option_overrides e.g. orbits, dt_s for short test runs).

    Parameters
    ----------
    reading : Reading
        The reading.
    **option_overrides
        PitchOptions fields replacing the reading's (e.g. orbits, dt_s for short test runs).

    Returns
    -------
    sat_campaign.models.PitchModel
        The model.
    """
    from .models import PitchModel
    from .pitch_model import PitchData, PitchOptions
    return PitchModel(PitchOptions(**{**reading.options, **option_overrides}),
                      data=replace(PitchData(), **reading.data))


def reading_budget(reading, **option_overrides):
    """The budget (method steps 1-4) of one reading, in-process.

    Parameters
    ----------
    reading : Reading
        The reading.
    **option_overrides
        PitchOptions fields replacing the reading's (e.g. orbits, dt_s for short test runs).

    Returns
    -------
    table, summary
        sat_campaign.budget.budget_table.
    rows : list of dict
        The runs' rows.
    """
    from .budget import budget_table
    from .models import run_chunk
    model = reading_model(reading, **option_overrides)
    rows = run_chunk(model, model.budget_specs(0))
    tab, summ = budget_table(rows, model, reading.metric)
    return tab, summ, rows


def margin_columns(value, requirement, prefix=""):
    """Requirement, margin (requirement - value, same unit), value/requirement, pass.

    Parameters
    ----------
    value : float
        The figure.
    requirement : float
        Its limit (same unit).
    prefix : str, optional
        Prefix of the keys.

    Returns
    -------
    dict
        requirement, margin, used_fraction, pass ("pass" or "FAIL").
    """
    ok = bool(np.isfinite(value) and value <= requirement)
    return {f"{prefix}requirement": requirement, f"{prefix}margin": requirement - value,
            f"{prefix}used_fraction": value / requirement, f"{prefix}pass": "pass" if ok else "FAIL"}


def compare_with_paper(readings=SUPPORTED_READINGS + SEARCH_READINGS, **option_overrides):
    """Per reading the budget beside [A, Table 3]. Returns (factor_rows, summary_rows):

    factor_rows: one per (reading, case): paper D [deg] and xi [%], the project's D_pert and xi,
    the differences, the requirement (R1, +-5 deg) and margin of D_pert.
    summary_rows: one per reading (first the paper): D_nom, rate D_nom, M, sigma, D_lim, the
    RMS difference of the xi column from the paper's, the R3 settle time, and requirement/margin/
    pass columns for the pitch (R1), the rate (R2) and the settle time (R3).

    Parameters
    ----------
    readings : sequence of Reading, optional
        The readings compared.
    **option_overrides
        PitchOptions fields replacing the reading's (e.g. orbits, dt_s for short test runs).

    Returns
    -------
    factor_rows, summary_rows : list of dict
        As above.
    """
    req_a, req_r, req_t = REQUIREMENT["angle_deg"], REQUIREMENT["rate_deg_s"], REQUIREMENT["acquisition_s"]
    p12 = paper_formula12()
    paper_xi = np.array([r[4] for r in PAPER_TABLE3])
    factor_rows = []
    summary_rows = [{"reading": "paper [A]", "ref": PAPER_SOURCE, "supported": "", "metric": "?",
                     "D_nom_deg": PAPER_D_NOM_DEG, "rate_nom_deg_s": PAPER_RATE_NOM_DEG_S,
                     "M_percent": p12["M"], "sigma_percent": p12["sigma_population"],
                     "D_lim_deg": p12["D_lim"], "rms_xi_diff_percent": 0.0, "settle_min": float("nan"),
                     **margin_columns(p12["D_lim"], req_a, "R1_"),
                     **margin_columns(PAPER_RATE_NOM_DEG_S, req_r, "R2_"),
                     "R3_requirement_min": req_t / 60, "R3_pass": "?"}]
    for rd in readings:
        tab, summ, rows = reading_budget(rd, **option_overrides)
        sp, sr = summ["pitch"], summ["pitch_rate"]
        xi = np.array([r["pitch_xi"] for r in tab])
        settle = next(r["settle_s"] for r in rows if r["run_id"] == "nominal")
        for (case, name, size, pd, pxi), r in zip(PAPER_TABLE3, tab):
            assert r["factor"] == name
            factor_rows.append({"reading": rd.name, "case": case, "factor": name, "size": size,
                                "paper_D_deg": pd, "paper_xi_percent": pxi, "D_deg": r["pitch_pert"],
                                "xi_percent": r["pitch_xi"], "D_minus_paper_deg": r["pitch_pert"] - pd,
                                "xi_minus_paper_percent": r["pitch_xi"] - pxi,
                                **margin_columns(r["pitch_pert"], req_a, "R1_")})
        rate_lim = sr["D_lim"] if np.isfinite(sr["D_lim"]) else sr["D_nom"]
        summary_rows.append({
            "reading": rd.name, "ref": rd.ref, "supported": "yes" if rd.supported else "no (search)",
            "metric": rd.metric, "D_nom_deg": sp["D_nom"], "rate_nom_deg_s": sr["D_nom"],
            "M_percent": sp["M"], "sigma_percent": sp["sigma_population"], "D_lim_deg": sp["D_lim"],
            "rms_xi_diff_percent": float(np.sqrt(np.mean((xi - paper_xi) ** 2))),
            "settle_min": settle / 60,
            **margin_columns(sp["D_lim"], req_a, "R1_"), **margin_columns(rate_lim, req_r, "R2_"),
            "R3_requirement_min": req_t / 60,
            "R3_pass": "pass" if settle <= req_t else "FAIL"})
    return factor_rows, summary_rows


def write_csv(path, rows):
    """Write dict rows as CSV (columns of the first row).

    Parameters
    ----------
    path : str
        The file.
    rows : list of dict
        The rows (non-empty).

    Returns
    -------
    str
        `path`.
    """
    with open(path, "w", encoding="utf-8", newline="") as f:
        w = csv.DictWriter(f, list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return path


def _fmt(v):
    if isinstance(v, str):
        return v
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.4g}"


def markdown_table(rows, columns=None):
    """A markdown table of dict rows (numbers to 4 significant digits, None/non-finite "-").

    Parameters
    ----------
    rows : list of dict
        The rows.
    columns : list of str, optional
        Columns (default: the first row's keys).

    Returns
    -------
    str
        The table.
    """
    cols = columns or list(rows[0].keys())
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    out += ["| " + " | ".join(_fmt(r.get(c)) for c in cols) + " |" for r in rows]
    return "\n".join(out)


def xi_matrix(factor_rows):
    """Wide table: one row per case, the paper's D and xi, then each reading's xi.

    Parameters
    ----------
    factor_rows : list of dict
        `compare_with_paper`'s factor rows.

    Returns
    -------
    list of dict
        One row per case.
    """
    names = list(dict.fromkeys(r["reading"] for r in factor_rows))
    out = []
    for case, name, size, pd, pxi in PAPER_TABLE3:
        row = {"case": case, "factor": name, "size": size, "paper D [deg]": pd, "paper xi [%]": pxi}
        for n in names:
            r = next(x for x in factor_rows if x["reading"] == n and x["case"] == case)
            row[f"{n} xi"] = r["xi_percent"]
        out.append(row)
    return out


def write_comparison(out_dir, factor_rows, summary_rows, plots=True):
    """paper_comparison.csv (per reading and case), paper_summary.csv (per reading),
    paper_comparison.md (both as markdown) and paper_comparison.png.

    Parameters
    ----------
    out_dir : str
        Folder.
    factor_rows, summary_rows : list of dict
        `compare_with_paper`.
    plots : bool, optional
        Write the PNG.

    Returns
    -------
    list of str
        The paths written.
    """
    os.makedirs(out_dir, exist_ok=True)
    paths = [write_csv(os.path.join(out_dir, "paper_comparison.csv"), factor_rows),
             write_csv(os.path.join(out_dir, "paper_summary.csv"), summary_rows)]
    scols = ["reading", "ref", "supported", "metric", "D_nom_deg", "rate_nom_deg_s", "M_percent",
             "sigma_percent", "D_lim_deg", "rms_xi_diff_percent", "R1_requirement", "R1_margin", "R1_pass",
             "R2_requirement", "R2_margin", "R2_pass", "settle_min", "R3_requirement_min", "R3_pass"]
    md = [f"# The paper side by side ({PAPER_SOURCE})", "",
          "Pitch model, per reading: D_nom, the rate accuracy, M, sigma (population), D_lim (12), the "
          "RMS difference of the xi column from the paper's, and the margin to each requirement "
          f"(R1 +-{REQUIREMENT['angle_deg']:g} deg on D_lim, R2 +-{REQUIREMENT['rate_deg_s']:g} deg/s "
          f"on the rate D_lim, R3 {REQUIREMENT['acquisition_s'] / 60:g} min on the nominal settle time).", "",
          markdown_table(summary_rows, scols), "", "xi per case [%] (D_pert = worse of +-bound, A-11):", "",
          markdown_table(xi_matrix(factor_rows)), ""]
    p = os.path.join(out_dir, "paper_comparison.md")
    with open(p, "w", encoding="utf-8") as f:
        f.write("\n".join(md))
    paths.append(p)
    if plots:
        from .plots import paper_comparison_plot
        paths.append(paper_comparison_plot(factor_rows, summary_rows, out_dir))
    return paths
