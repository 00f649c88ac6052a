"""Full Monte Carlo on either model: every factor drawn together per run seed (uniform within
its Table 2 bound by default, or Gaussian with bound = 3 sigma), N runs; per channel the
empirical 99.73 % quantile of the per-run accuracy (statistic per A-12) with its
order-statistic confidence interval, set beside the budget's D_lim of eq. (12)."""
import numpy as np

from . import statistics as st
from .distributed import execute


def mc_summary(rows, model, metric="max_abs", p=st.P_3SIGMA, confidence=0.95):
    """Per channel the empirical p-quantile of the per-run accuracy with its order-statistic CI.

    Parameters
    ----------
    rows : list of dict
        Results-table rows; those of kind "mc" count.
    model : object
        A campaign model (sat_campaign.models: channels, units).
    metric : str, optional
        Accuracy statistic of a run (A-12): the column suffix.
    p : float, optional
        Probability of the quantile (0.9973).
    confidence : float, optional
        Confidence of the interval.

    Returns
    -------
    dict
        {channel: statistics.quantile_with_ci plus unit, mean, std_sample, mean_plus_3std}
        (ValueError for a channel without a finite result).
    """
    out = {}
    for ch, unit in zip(model.channels, model.units):
        x = np.array([r[f"{ch}_{metric}"] for r in rows if r["kind"] == "mc"], dtype=float)
        x = x[np.isfinite(x)]
        if x.size == 0:
            raise ValueError(f"no finite Monte Carlo results for channel {ch}")
        q = st.quantile_with_ci(x, p, confidence)
        q.update({"unit": unit, "mean": float(np.mean(x)), "std_sample": float(np.std(x, ddof=1)) if x.size > 1 else None,
                  "mean_plus_3std": float(np.mean(x) + 3 * np.std(x, ddof=1)) if x.size > 1 else None})
        out[ch] = q
    return out


def compare(mc, budget_summary):
    """Per channel: D_nom, D_lim (12), the MC quantile and CI, and D_lim / quantile.

    Parameters
    ----------
    mc : dict
        `mc_summary`.
    budget_summary : dict or None
        {channel: statistics.budget_summary} (None: NaN budget columns).

    Returns
    -------
    list of dict
        One row per channel.
    """
    rows = []
    nan = float("nan")
    for ch, q in mc.items():
        b = budget_summary[ch] if budget_summary else {"D_nom": nan, "D_lim": nan, "M": nan,
                                                       "sigma_population": nan, "sigma_used": "population"}
        rows.append({"channel": ch, "unit": q["unit"], "D_nom": b["D_nom"], "D_lim": b["D_lim"],
                     "M": b["M"], "sigma": b["sigma_population"] if b["sigma_used"] == "population" else b["sigma_sample"],
                     "mc_n": q["n"], "mc_q9973": q["quantile"], "mc_ci_lower": q["lower"],
                     "mc_ci_upper": q["upper"], "mc_ci_coverage": q["coverage"], "mc_max": q["max"],
                     "mc_mean": q["mean"],
                     "D_lim_over_q": b["D_lim"] / q["quantile"] if q["quantile"] else float("nan")})
    return rows


def format_compare(rows, model, metric):
    """The `compare` rows as a text table.

    Parameters
    ----------
    rows : list of dict
        `compare`.
    model : object
        A campaign model (sat_campaign.models: channels, units).
    metric : str
        Accuracy statistic named in the title.

    Returns
    -------
    str
        The table.
    """
    def f(v):
        return "  n/a   " if v is None else f"{v:.6g}"
    lines = [f"Monte Carlo vs budget, {model.name} model, metric {metric}: empirical 99.73 % quantile "
             f"x_(ceil(0.9973 n)) with its order-statistic CI",
             f"{'channel':<11} {'unit':<6} {'D_nom':>11} {'D_lim(12)':>11} {'MC q99.73':>11} "
             f"{'CI low':>11} {'CI high':>11} {'cover':>6} {'MC max':>11} {'Dlim/q':>7}"]
    for r in rows:
        lines.append(f"{r['channel']:<11} {r['unit']:<6} {f(r['D_nom']):>11} {f(r['D_lim']):>11} "
                     f"{f(r['mc_q9973']):>11} {f(r['mc_ci_lower']):>11} {f(r['mc_ci_upper']):>11} "
                     f"{r['mc_ci_coverage']:>6.3f} {f(r['mc_max']):>11} {r['D_lim_over_q']:>7.3f}")
    lines.append(f"n = {rows[0]['mc_n']} runs; 'n/a': the sample is too small for that bound "
                 "(an upper bound of the 99.73 % quantile at 95 % needs n >= 1365)")
    return "\n".join(lines)


def run_montecarlo(model, n, seed0, out_dir, metric="max_abs", p=st.P_3SIGMA, confidence=0.95,
                   chunk_size=100, workers=2, scheduler=None, progress=True, fresh=False):
    """Run the Monte Carlo of a model (sat_campaign.distributed.execute, resumable) and summarise it.

    Parameters
    ----------
    model : object
        A campaign model (sat_campaign.models: channels, units).
    n : int
        Number of runs.
    seed0 : int
        Seed of the first run (run i: seed0 + i).
    out_dir : str
        Campaign folder.
    metric, p, confidence
        As `mc_summary`.
    chunk_size, workers, scheduler, progress, fresh
        As sat_campaign.distributed.execute.

    Returns
    -------
    summary : dict
        `mc_summary`.
    rows : list of dict
        The runs' rows.
    info : dict
        The execution info.
    """
    specs = model.mc_specs(n, seed0)
    rows, info = execute(model, specs, out_dir, table="runs.csv", chunk_size=chunk_size,
                         workers=workers, scheduler=scheduler, progress=progress, fresh=fresh,
                         label="montecarlo")
    return mc_summary(rows, model, metric, p, confidence), rows, info
