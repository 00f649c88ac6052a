"""Paper A's error-budget method [A, sec. 9, steps 1-4] on either model.

1. nominal run (no factor) -> D_nom per channel (statistic per A-12);
2. one run per factor at +bound and one at -bound (A-21) -> D_pert,i (worse of the two, A-11;
   or both signs as separate factors, combine="both");
3. xi_i = 100 (D_pert,i - D_nom) / D_nom, M, sigma (population by default; sample reported);
4. D_lim = D_nom (1 + (M + 3 |sigma|) / 100)  [A, eq. (12)].
"""
import csv
import json
import os

import numpy as np

from . import statistics as st
from .distributed import execute


def budget_table(rows, model, metric="max_abs", sigma="population", combine="worse"):
    """Table-3-like rows (one per factor) and the per-channel summary (M, sigmas, D_lim).

    Parameters
    ----------
    rows : list of dict
        The budget's results-table rows (with run "nominal").
    model : object
        A campaign model (sat_campaign.models: channels, units, factors).
    metric : str, optional
        Accuracy statistic of a run (A-12; statistics.METRICS).
    sigma : {"population", "sample"}, optional
        The sigma of eq. (12).
    combine : {"worse", "both"}, optional
        How the + and - runs of a factor combine (statistics.COMBINES).

    Returns
    -------
    table : list of dict
        One row per factor: D_pert and xi per channel.
    summary : dict
        {channel: statistics.budget_summary plus unit}.
    """
    if metric not in st.METRICS:
        raise ValueError(f"unknown metric {metric!r} (choose from {', '.join(st.METRICS)})")
    if combine not in st.COMBINES:
        raise ValueError(f"unknown combine {combine!r} (choose from {', '.join(st.COMBINES)})")
    by_id = {r["run_id"]: r for r in rows}
    if "nominal" not in by_id:
        raise ValueError("budget rows have no nominal run")
    nom = by_id["nominal"]
    table = []
    d_pert = {ch: [] for ch in model.channels}
    for f in model.factors:
        plus, minus = by_id[f"{f.name}+"], by_id[f"{f.name}-"]
        row = {"factor": f.name, "case": f.case, "bound": f.bound, "unit": f.unit}
        for ch in model.channels:
            k = f"{ch}_{metric}"
            dp, dm, dn = plus[k], minus[k], nom[k]
            worse = float(st.worse_of(dp, dm))
            row.update({f"{ch}_plus": dp, f"{ch}_minus": dm, f"{ch}_pert": worse,
                        f"{ch}_xi_plus": float(st.degradation(dp, dn)),
                        f"{ch}_xi_minus": float(st.degradation(dm, dn)),
                        f"{ch}_xi": float(st.degradation(worse, dn))})
            if combine == "worse":
                d_pert[ch].append(worse)
            else:
                d_pert[ch] += [dp, dm]
        table.append(row)
    summary = {}
    for ch, unit in zip(model.channels, model.units):
        s = st.budget_summary(nom[f"{ch}_{metric}"], d_pert[ch], sigma)
        s["unit"] = unit
        s["D_lim_population"] = (st.limit_estimate(s["D_nom"], s["M"], s["sigma_population"])
                                 if np.isfinite(s["M"]) else float("nan"))
        s["D_lim_sample"] = (st.limit_estimate(s["D_nom"], s["M"], s["sigma_sample"])
                             if np.isfinite(s["M"]) else float("nan"))
        summary[ch] = s
    return table, summary


def format_budget(table, summary, model, metric, sigma, combine):
    """The Table-3-like text: per factor, per channel the limit accuracy D_pert and xi.

    Parameters
    ----------
    table, summary
        `budget_table`.
    model : object
        A campaign model (sat_campaign.models: channels, units, factors).
    metric, sigma, combine : str
        As `budget_table` (named in the title).

    Returns
    -------
    str
        The table.
    """
    chs = model.channels
    head = f"{'case':>4} {'factor':<11}" + "".join(f" | {ch + ' [' + u + ']':>22} {'xi %':>8}"
                                                     for ch, u in zip(chs, model.units))
    lines = [f"error budget, {model.name} model: metric {metric} (A-12), D_pert = "
             f"{'worse of +-' if combine == 'worse' else 'each sign'} (A-11), sigma {sigma}", head,
             "-" * len(head)]
    lines.append(f"{0:>4} {'nominal':<11}" + "".join(f" | {summary[ch]['D_nom']:>22.6g} {'':>8}" for ch in chs))
    for r in table:
        lines.append(f"{r['case']:>4} {r['factor']:<11}" + "".join(
            f" | {r[ch + '_pert']:>22.6g} {r[ch + '_xi']:>8.3f}" for ch in chs))
    lines.append("-" * len(head))
    for key, lab in (("M", "M %"), ("sigma_population", "sigma pop %"), ("sigma_sample", "sigma smp %"),
                     ("D_lim", "D_lim (12)")):
        lines.append(f"{'':>4} {lab:<11}" + "".join(f" | {summary[ch][key]:>22.6g} {'':>8}" for ch in chs))
    return "\n".join(lines)


def write_budget(out_dir, table, summary, model):
    """Write the budget table as budget_table.csv.

    Parameters
    ----------
    out_dir : str
        Folder.
    table, summary
        `budget_table`.
    model : object
        The campaign model.

    Returns
    -------
    str
        The path written.
    """
    path = os.path.join(out_dir, "budget_table.csv")
    cols = list(table[0].keys())
    with open(path, "w", encoding="utf-8", newline="") as f:
        w = csv.DictWriter(f, cols, lineterminator="\n")
        w.writeheader()
        w.writerows(table)
    return path


def run_budget(model, out_dir, seed=0, metric="max_abs", sigma="population", combine="worse",
               chunk_size=64, workers=2, scheduler=None, progress=True, fresh=False, table="runs.csv"):
    """Steps 1-4 on `model`: runs the nominal and the 2n factor runs (resuming finished ones),
    returns (table, summary, info).

    Parameters
    ----------
    model : object
        A campaign model (sat_campaign.models: channels, units, factors).
    out_dir : str
        Campaign folder.
    seed : int, optional
        Seed of the budget runs.
    metric : str, optional
        Accuracy statistic of a run (A-12; statistics.METRICS).
    sigma : {"population", "sample"}, optional
        The sigma of eq. (12).
    combine : {"worse", "both"}, optional
        How the + and - runs of a factor combine (statistics.COMBINES).
    chunk_size, workers, scheduler, progress, fresh, table
        As sat_campaign.distributed.execute.

    Returns
    -------
    table, summary
        `budget_table`.
    rows : list of dict
        The runs' rows.
    info : dict
        The execution info.
    """
    specs = model.budget_specs(seed)
    rows, info = execute(model, specs, out_dir, table=table, chunk_size=chunk_size, workers=workers,
                         scheduler=scheduler, progress=progress, fresh=fresh, label="budget")
    tab, summ = budget_table(rows, model, metric, sigma, combine)
    return tab, summ, rows, info


def dump_json(path, obj):
    """Write an object as JSON with NaN/inf as null and numpy values as plain numbers.

    Parameters
    ----------
    path : str
        The file.
    obj : object
        JSON-like data.
    """
    def clean(o):
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        if isinstance(o, (float, np.floating)):
            return float(o) if np.isfinite(o) else None
        if isinstance(o, np.integer):
            return int(o)
        return o
    with open(path, "w", encoding="utf-8") as f:
        json.dump(clean(obj), f, indent=1)


ERROR_TABLE_CLASSES = ("bias", "random", "periodic")


def read_error_table(path):
    """A user's error table (CSV) for `apply_error_table`: columns `factor` and `D_pert` (the
    accuracy with that factor alone, one unit throughout), optional `class` (bias | random |
    periodic), `mean`, `sigma`, `amplitude` (the factor's contribution in the same unit, for the
    ECSS summation). A row named `nominal` gives D_nom. Raises ValueError with a one-line message
    on any bad cell.

    Parameters
    ----------
    path : str
        The CSV file.

    Returns
    -------
    list of dict
        One entry per row: factor, D_pert and the optional columns (floats).
    """
    try:
        with open(path, encoding="utf-8", newline="") as f:
            rows = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise ValueError(f"cannot read error table {path}: {e}") from None
    if not rows:
        raise ValueError(f"error table {path} has no rows")
    cols = set(rows[0].keys())
    if not {"factor", "D_pert"} <= cols:
        raise ValueError(f"error table {path} needs the columns factor and D_pert (has {', '.join(sorted(c for c in cols if c))})")
    out = []
    for k, r in enumerate(rows, start=2):
        name = (r.get("factor") or "").strip()
        if not name:
            raise ValueError(f"{path} line {k}: empty factor name")
        e = {"factor": name}
        for c in ("D_pert", "mean", "sigma", "amplitude"):
            v = (r.get(c) or "").strip()
            if v == "":
                if c == "D_pert":
                    raise ValueError(f"{path} line {k}: D_pert is empty")
                continue
            try:
                x = float(v)
            except ValueError:
                raise ValueError(f"{path} line {k}: {c} = {v!r} is not a number") from None
            if not np.isfinite(x) or (c in ("D_pert", "sigma", "amplitude") and x < 0):
                raise ValueError(f"{path} line {k}: {c} = {v!r} must be finite" +
                                 ("" if c == "mean" else " and >= 0"))
            e[c] = x
        cls = (r.get("class") or "").strip()
        if cls and cls not in ERROR_TABLE_CLASSES:
            raise ValueError(f"{path} line {k}: class {cls!r} (choose from {', '.join(ERROR_TABLE_CLASSES)})")
        e["class"] = cls
        out.append(e)
    return out


def apply_error_table(entries, d_nom=None, requirement=None, sigma="population"):
    """Eq. (12) and the summation rules on a user's error table (`read_error_table`).

    Returns (factor_rows with xi, totals): totals by eq. (12) (D_nom (1 + (M + 3|sigma|)/100)),
    the worst-case sum D_nom + sum max(D_i - D_nom, 0), the RSS D_nom + sqrt(sum (D_i - D_nom)^2),
    and, when the table has mean/sigma/amplitude columns, the ECSS summation |sum mean| +
    3 sqrt(sum sigma^2) + sum amplitude; each with requirement, margin and pass/fail when a
    requirement is given.

    Parameters
    ----------
    entries : list of dict
        `read_error_table`.
    d_nom : float, optional
        D_nom (default: the table's nominal row).
    requirement : float, optional
        The requirement the totals are compared with.
    sigma : {"population", "sample"}, optional
        The sigma of eq. (12).

    Returns
    -------
    rows : list of dict
        The factor entries with xi_percent.
    totals : list of dict
        One per rule: rule, value and (with a requirement) margin, pass.
    """
    nom = [e for e in entries if e["factor"] == "nominal"]
    if len(nom) > 1:
        raise ValueError("error table has more than one nominal row")
    if d_nom is None:
        if not nom:
            raise ValueError("no D_nom: give a row named nominal or --d-nom")
        d_nom = nom[0]["D_pert"]
    if not (np.isfinite(d_nom) and d_nom > 0):
        raise ValueError(f"D_nom = {d_nom!r} must be finite and > 0")
    facs = [e for e in entries if e["factor"] != "nominal"]
    if not facs:
        raise ValueError("error table has no factor rows")
    if sigma not in st.SIGMAS:
        raise ValueError(f"unknown sigma {sigma!r}")
    names = [e["factor"] for e in facs]
    if len(set(names)) != len(names):
        raise ValueError("error table repeats a factor name")
    d = np.array([e["D_pert"] for e in facs])
    s = st.budget_summary(d_nom, d, sigma)
    rows = [{**e, "xi_percent": float(x)} for e, x in zip(facs, s["xi"])]
    dd = d - d_nom
    totals = [("eq. (12) D_lim", s["D_lim"]), ("worst-case sum", d_nom + float(np.sum(np.maximum(dd, 0.0)))),
              ("RSS", d_nom + float(np.sqrt(np.sum(dd ** 2))))]
    if any(k in e for e in facs for k in ("mean", "sigma", "amplitude")):
        mu = sum(e.get("mean", 0.0) for e in facs)
        sg = float(np.sqrt(sum(e.get("sigma", 0.0) ** 2 for e in facs)))
        amp = sum(e.get("amplitude", 0.0) for e in facs)
        totals.append(("ECSS |sum mean| + 3 sigma + amplitude", abs(mu) + 3 * sg + amp))
    out = []
    for name, v in totals:
        t = {"rule": name, "value": v, "D_nom": d_nom, "M_percent": s["M"], "sigma_percent":
             s["sigma_population"] if sigma == "population" else s["sigma_sample"]}
        if requirement is not None:
            from .paper import margin_columns
            m = margin_columns(v, requirement)
            t.update(requirement=requirement, margin=m["margin"], passed=m["pass"])
        out.append(t)
    return rows, out
