"""Campaign plots (matplotlib, Agg): error-vs-factor bars of the budget and histograms of the
Monte Carlo with the quantile, its CI and the budget's D_lim; the requirement Monte Carlo's
acquisition-time and window-error histograms against the requirement."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sat_common.requirement import REQUIREMENT  # noqa: E402


def requirement_of(unit):
    """The requirement limit of a channel by its unit: R1 for angles [deg], R2 for rates [deg/s].

    Parameters
    ----------
    unit : str
        "deg" or "deg/s".

    Returns
    -------
    float or None
        The limit (None for another unit).
    """
    return {"deg": REQUIREMENT["angle_deg"], "deg/s": REQUIREMENT["rate_deg_s"]}.get(unit)


def _margin_text(value, unit):
    req = requirement_of(unit)
    if req is None or not np.isfinite(value):
        return ""
    return f"; requirement +-{req:g} {unit}, margin {req - value:.3g} ({'pass' if value <= req else 'FAIL'})"


def budget_bars(table, summary, model, out_dir, metric):
    """One panel per channel: xi of each factor for + and - (bars), M and M + 3 sigma lines.

    Parameters
    ----------
    table, summary
        sat_campaign.budget.budget_table.
    model : object
        The campaign model.
    out_dir : str
        Folder.
    metric : str
        Accuracy statistic (title).

    Returns
    -------
    str
        Path of budget_xi.png.
    """
    chs = model.channels
    fig, axes = plt.subplots(len(chs), 1, figsize=(max(7, 0.45 * len(table) + 3), 2.4 * len(chs)),
                             squeeze=False)
    x = np.arange(len(table))
    for ax, ch in zip(axes[:, 0], chs):
        xp = [r[f"{ch}_xi_plus"] for r in table]
        xm = [r[f"{ch}_xi_minus"] for r in table]
        ax.bar(x - 0.2, xp, 0.4, label="+ bound")
        ax.bar(x + 0.2, xm, 0.4, label="- bound")
        s = summary[ch]
        if np.isfinite(s["M"]):
            ax.axhline(s["M"], color="k", lw=0.8, label=f"M = {s['M']:.3g} %")
            sig = s["sigma_population"] if s["sigma_used"] == "population" else s["sigma_sample"]
            ax.axhline(s["M"] + 3 * abs(sig), color="r", lw=0.8, ls="--", label="M + 3|sigma|")
        ax.set_ylabel(f"xi {ch} [%]")
        ax.set_title(f"{ch}: D_nom = {s['D_nom']:.4g} {s['unit']}, D_lim (12) = {s['D_lim']:.4g} {s['unit']}"
                     + _margin_text(s["D_lim"], s["unit"]), fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
    axes[-1, 0].set_xticks(x, [r["factor"] for r in table], rotation=45, ha="right")
    fig.suptitle(f"error budget, {model.name} model, metric {metric}", fontsize=10)
    fig.tight_layout()
    path = os.path.join(out_dir, "budget_xi.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def mc_histograms(rows, mc, budget_summary, model, out_dir, metric):
    """One histogram per channel of the per-run accuracy, with the 99.73 % quantile, its CI and the
    budget's D_lim.

    Parameters
    ----------
    rows : list of dict
        The Monte Carlo rows.
    mc : dict
        sat_campaign.montecarlo.mc_summary.
    budget_summary : dict or None
        {channel: budget summary} (D_lim lines).
    model : object
        The campaign model.
    out_dir : str
        Folder.
    metric : str
        Accuracy statistic (the column suffix).

    Returns
    -------
    str
        Path of montecarlo_hist.png.
    """
    chs = model.channels
    ncol = min(3, len(chs))
    nrow = int(np.ceil(len(chs) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.2 * nrow), squeeze=False)
    for ax, ch in zip(axes.ravel(), chs):
        x = np.array([r[f"{ch}_{metric}"] for r in rows if r["kind"] == "mc"], dtype=float)
        x = x[np.isfinite(x)]
        ax.hist(x, bins=min(60, max(10, x.size // 20)), color="0.6")
        q = mc[ch]
        ax.axvline(q["quantile"], color="b", label=f"q99.73 = {q['quantile']:.4g}")
        for b in (q["lower"], q["upper"]):
            if b is not None:
                ax.axvline(b, color="b", ls=":", lw=0.8)
        if budget_summary is not None and np.isfinite(budget_summary[ch]["D_lim"]):
            ax.axvline(budget_summary[ch]["D_lim"], color="r", ls="--",
                       label=f"D_lim (12) = {budget_summary[ch]['D_lim']:.4g}")
            ax.axvline(budget_summary[ch]["D_nom"], color="k", lw=0.8, label="D_nom")
        ax.set_xlabel(f"{ch} {metric} [{q['unit']}]")
        ax.set_title(_margin_text(q["quantile"], q["unit"]).lstrip("; ") + " (on q99.73)", fontsize=7)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(chs):]:
        ax.axis("off")
    fig.suptitle(f"Monte Carlo, {model.name} model, n = {mc[chs[0]]['n']}", fontsize=10)
    fig.tight_layout()
    path = os.path.join(out_dir, "montecarlo_hist.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def pitch_trace(t_s, rec, out_dir, title):
    """The pitch model's theta and thetadot over the run, and theta in the steady-state window (A-13),
    against R1/R2.

    Parameters
    ----------
    t_s : ndarray, shape (K,)
        Record times [s].
    rec : ndarray, shape (K, >= 2)
        theta [rad], thetadot [rad/s] columns.
    out_dir : str
        Folder.
    title : str
        Plot title.

    Returns
    -------
    str
        Path of pitch_trace.png.
    """
    fig, axes = plt.subplots(3, 1, figsize=(8, 7))
    axes[0].plot(t_s / 60, np.degrees(rec[:, 0]), lw=0.7)
    axes[0].set_ylabel("theta [deg]")
    axes[1].plot(t_s / 60, np.degrees(rec[:, 1]), lw=0.7)
    axes[1].set_ylabel("thetadot [deg/s]")
    axes[1].set_xlabel("t [min]")
    win = t_s >= REQUIREMENT["acquisition_s"]
    if np.any(win):                      # the steady-state window, zoomed
        axes[2].plot(t_s[win] / 60, np.degrees(rec[win, 0]), lw=0.7)
    axes[2].set_ylabel("theta in the window [deg]")
    axes[2].set_xlabel("t [min]")
    axes[2].grid(alpha=0.3)
    for ax, lim in zip(axes, (REQUIREMENT["angle_deg"], REQUIREMENT["rate_deg_s"])):
        ax.axvline(REQUIREMENT["acquisition_s"] / 60, color="r", ls="--", lw=0.8)
        for sgn in (1, -1):
            ax.axhline(sgn * lim, color="r", lw=0.6)
        ax.grid(alpha=0.3)
    axes[0].set_title(title + f" (red: R1 +-{REQUIREMENT['angle_deg']:g} deg, R2 +-{REQUIREMENT['rate_deg_s']:g} "
                      f"deg/s, R3 {REQUIREMENT['acquisition_s'] / 60:g} min)", fontsize=9)
    fig.tight_layout()
    path = os.path.join(out_dir, "pitch_trace.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def acquisition_bins(acq_min, n=30):
    """Bin edges [min] for the acquisition times `acq_min`: `n` bins over their range, widened
    to 1 min when they (nearly) coincide, so every acquired run lands in a bar; without any,
    the bins span 0 .. the acquisition limit (an empty axis that says so).

    Parameters
    ----------
    acq_min : array_like, shape (M,)
        Acquisition times of the runs that acquired [min].
    n : int, optional
        Number of bins.

    Returns
    -------
    ndarray, shape (n + 1,)
        Bin edges [min].
    """
    if not len(acq_min):
        return np.linspace(0.0, REQUIREMENT["acquisition_s"] / 60, n + 1)
    lo, hi = float(np.min(acq_min)), float(np.max(acq_min))
    if hi - lo < 1.0:
        lo, hi = lo - 0.5, hi + 0.5
    return np.linspace(lo, hi, n + 1)


def requirement_histograms(runs, s, path, axes=("roll", "pitch", "yaw")):
    """montecarlo.png of the requirement Monte Carlo (sat_campaign.requirement): the
    acquisition times [min] of the runs that acquired for good, and each axis' max |angle| [deg]
    and max |rate| [deg/s] in the window per run, against the requirement's limits.

    Parameters
    ----------
    runs : list of dict
        Per-run results (acquisition_time_s, angle_deg/rate_deg_s maxima per axis).
    s : dict
        The campaign summary (passed, runs, config).
    path : str
        PNG to write.
    axes : tuple of str, optional
        Axis names.
    """
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    acq = np.array([r["acquisition_time_s"] / 60 for r in runs if r["acquisition_time_s"] is not None], dtype=float)
    acq = acq[np.isfinite(acq)]
    ax[0].hist(acq, bins=acquisition_bins(acq), color="C0")
    if not acq.size:
        ax[0].text(0.5, 0.5, "no run acquired for good", transform=ax[0].transAxes, ha="center")
    ax[0].axvline(REQUIREMENT["acquisition_s"] / 60, color="r", ls="--")
    ax[0].set_xlabel("acquisition time [min]")
    ax[0].set_title(f"acquired for good: {len(acq)}/{len(runs)}")
    for j, (key, lim) in enumerate((("angle_deg", REQUIREMENT["angle_deg"]), ("rate_deg_s", REQUIREMENT["rate_deg_s"]))):
        v = np.array([r[key]["max_abs"] for r in runs if key in r])
        if len(v):
            for i, a in enumerate(axes):
                ax[j + 1].hist(v[:, i], bins=30, histtype="step", label=a)
            ax[j + 1].axvline(lim, color="r", ls="--")
            ax[j + 1].set_xscale("log")
            ax[j + 1].legend()
        ax[j + 1].set_xlabel(f"max |{key}| in the window")
    cfg = s["config"]
    fig.suptitle(f"success {s['passed']}/{s['runs']} ({cfg['disturbance']} disturbances; scenario "
                 f"{cfg.get('scenario', '?')}, seeds {cfg['seeds'][0]}..{cfg['seeds'][1]})")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def paper_comparison_plot(factor_rows, summary_rows, out_dir, readings=None):
    """[A, Table 3] beside the project's readings: xi per case (grouped bars; the paper in black)
    and D_nom, D_lim per reading against the paper's and the +-5 deg requirement (log scale).

    Parameters
    ----------
    factor_rows : list of dict
        xi per case and reading (sat_campaign.paper).
    summary_rows : list of dict
        D_nom, D_lim per reading (the first row the paper's).
    out_dir : str
        Folder.
    readings : list of str, optional
        The readings shown (default: all).

    Returns
    -------
    str
        Path of the PNG.
    """
    from .paper import PAPER_D_LIM_DEG, PAPER_D_NOM_DEG, PAPER_TABLE3
    names = readings or [r["reading"] for r in summary_rows[1:]]
    # the xi panel shows the readings whose xi stay on the paper's scale (< 150 %); the others
    # (a tumbling run with D_nom ~ 180 deg, theta in degrees, a window in the transient) are named
    def xi_of(n):
        return [next(r["xi_percent"] for r in factor_rows if r["reading"] == n and r["case"] == c[0])
                for c in PAPER_TABLE3]
    shown = [n for n in names if next(s for s in summary_rows if s["reading"] == n)["D_nom_deg"] < 10
             and max(abs(v) for v in xi_of(n)) < 150]
    off = [n for n in names if n not in shown]
    fig, ax = plt.subplots(2, 1, figsize=(12, 8.5))
    x = np.arange(len(PAPER_TABLE3))
    w = 0.8 / (len(shown) + 1)
    ax[0].bar(x - 0.4 + w / 2, [r[4] for r in PAPER_TABLE3], w, color="k", label="paper [A]")
    for k, n in enumerate(shown):
        ax[0].bar(x - 0.4 + w * (k + 1.5), xi_of(n), w, label=n)
    ax[0].set_xticks(x, [f"{c[0]} {c[1]}" for c in PAPER_TABLE3], rotation=30, ha="right")
    ax[0].set_ylabel("xi [%]")
    ax[0].legend(fontsize=6, ncol=4)
    ax[0].grid(alpha=0.3)
    ax[0].set_title("xi per case (D_pert = worse of +-bound)" + (f"; off this scale: {', '.join(off)}" if off else ""),
                    fontsize=8)
    y = np.arange(len(names))
    dn = [next(s for s in summary_rows if s["reading"] == n)["D_nom_deg"] for n in names]
    dl = [next(s for s in summary_rows if s["reading"] == n)["D_lim_deg"] for n in names]
    ax[1].scatter(dn, y, marker="o", label="D_nom")
    ax[1].scatter(dl, y, marker="s", label="D_lim (12)")
    ax[1].axvline(PAPER_D_NOM_DEG, color="k", ls=":", label=f"paper D_nom {PAPER_D_NOM_DEG}")
    ax[1].axvline(PAPER_D_LIM_DEG, color="k", ls="--", label=f"paper D_lim {PAPER_D_LIM_DEG}")
    ax[1].axvline(REQUIREMENT["angle_deg"], color="r", label=f"requirement R1 {REQUIREMENT['angle_deg']:g} deg")
    ax[1].set_xscale("log")
    ax[1].set_yticks(y, names, fontsize=7)
    ax[1].set_xlabel("pitch accuracy [deg] (margin = requirement - D_lim)")
    ax[1].legend(fontsize=7)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    path = os.path.join(out_dir, "paper_comparison.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
