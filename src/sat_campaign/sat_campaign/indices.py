"""Error classes, error indices and summation rules for the pitch-model budget (issue 16, item 2),
after the ECSS control-performance standard (ECSS-E-ST-60-10C) and the ESA pointing-error
engineering handbook (ESSB-HB-E-003); definitions in docs/campaigns.md ("Error classes, indices,
summation").

- `ERROR_CLASSES`: each Table 2 factor of the pitch model with its class as it is applied
  (A-21: every factor is a constant drawn once per run, a *bias*); `NOMINAL_SOURCES`: the error
  sources of the nominal run itself (constant torques: bias; the orbit-periodic field geometry:
  periodic; white sensor noise: random, absent from the pitch model).
- `pointing_indices`: per run and channel over the steady-state window (A-13): signed mean,
  population std, peak-to-peak, max |x|, APE (max |x| and the temporal 99.73 % quantile of |x|),
  MPE (largest |mean| of the RPE blocks) and RPE (largest |x - its block mean|, blocks of
  `rpe_window_s`).
- `budget_indices`: the nominal and the 2n budget runs of the pitch model with their records, the
  indices of each, the knowledge errors (attitude and thetadot as the controller sees them minus the
  truth) and the effect class of each factor measured from the runs (mean shift / periodic change).
- `summation`: the totals beside eq. (12): worst-case sum, RSS, the ECSS summation (means added,
  variances added, |mu| + 3 sigma; and the conservative sum of |means|), and the Monte Carlo
  quantile with its order-statistic CI (`statistics.quantile_with_ci`), each with the requirement,
  the margin and pass/fail.
"""
import math

import numpy as np

from sat_common.requirement import REQUIREMENT

from . import statistics as st
from .factors import PITCH_FACTORS

CHANNELS = (("pitch", "deg", REQUIREMENT["angle_deg"]), ("pitch_rate", "deg/s", REQUIREMENT["rate_deg_s"]))

# How each pitch factor is applied: all constants drawn once per run.
ERROR_CLASSES = {f.name: {"class": "bias", "drawn": "once per run (budget: +-bound; Monte Carlo: "
                          "uniform within the bound, or Gaussian with bound = 3 sigma)",
                          "enters": f.enters} for f in PITCH_FACTORS}

NOMINAL_SOURCES = (
    {"source": "M_y^a, M_y^c, M_y^k (printed constants, A-20)", "class": "bias",
     "effect": "constant pitch offset M_d / (k K_1 f + k_g), the whole nominal D_nom"},
    {"source": "gravity gradient (16)", "class": "bias (state-dependent stiffness)",
     "effect": "adds k_g = 3 omega_0^2 (I_x - I_z) to the stiffness (0.12 % of it)"},
    {"source": "field geometry f(u) = (B_x^2 + B_z^2)/|B|^2 of (15)", "class": "periodic (2 omega_0)",
     "effect": "modulates the stiffness by about 1.5 %: the small periodic part and the whole rate error"},
    {"source": "body-magnetism formula (17)-(18) (A-20 option)", "class": "periodic (omega_0, 2 omega_0)",
     "effect": "only with body_torque='formula'"},
    {"source": "sensor white noise", "class": "random",
     "effect": "none: the pitch model has no white noise (spec sec. 10.4); the three-axis model does"},
)

INDEX_KEYS = ("mean", "std", "ptp", "amp", "max_abs", "ape", "ape_q9973", "mpe", "rpe")


def pointing_indices(t_s, x, window_start_s, rpe_window_s=60.0):
    """Error indices of one channel's record x(t) (unit of x) over t >= window_start_s.

    mean (signed), std (population), ptp (peak-to-peak), amp = max |x - mean| (the amplitude of
    the varying, here orbit-periodic, part), max_abs.

    APE: the absolute performance error is x itself (the target is 0); its index over the window
    is max |x| (temporal interpretation, 100 %) and the temporal 99.73 % quantile of |x|.
    RPE: the window is cut into consecutive blocks of `rpe_window_s` (the last incomplete block
    dropped); the relative error is x minus its block mean, its index max |x - block mean|; MPE is
    the largest |block mean|. NaN where the window holds no sample (or no full block).

    Parameters
    ----------
    t_s : array_like, shape (K,)
        Record times [s].
    x : array_like, shape (K,)
        The channel's error (deg or deg/s).
    window_start_s : float
        Start of the evaluation window [s].
    rpe_window_s : float, optional
        RPE block length [s].

    Returns
    -------
    dict
        {INDEX_KEYS name: float} in x's unit.
    """
    t_s, x = np.asarray(t_s, float), np.asarray(x, float)
    w = x[t_s >= window_start_s]
    out = dict.fromkeys(INDEX_KEYS, float("nan"))
    if w.size == 0:
        return out
    a = np.abs(w)
    out.update(mean=float(w.mean()), std=float(w.std()), ptp=float(np.ptp(w)),
               amp=float(np.abs(w - w.mean()).max()), max_abs=float(a.max()),
               ape=float(a.max()), ape_q9973=st.empirical_quantile(a, st.P_3SIGMA)[0])
    dt = float(np.median(np.diff(t_s))) if t_s.size > 1 else float("nan")
    per = int(round(rpe_window_s / dt)) if np.isfinite(dt) and dt > 0 else 0
    nb = w.size // per if per >= 1 else 0
    if nb >= 1:
        blocks = w[:nb * per].reshape(nb, per)
        bm = blocks.mean(axis=1)
        out["mpe"] = float(np.abs(bm).max())
        out["rpe"] = float(np.abs(blocks - bm[:, None]).max())
    return out


def budget_indices(options=None, data=None, rpe_window_s=60.0, record_every=10):
    """The nominal and the +-bound runs of every pitch factor, simulated with records; per run
    the indices of pitch [deg] and pitch_rate [deg/s], the knowledge errors and, per factor sign,
    the effect split (shift of the signed mean, change of the std) and its class.

    Returns a list of rows (run_id, factor, sign, pitch_*, pitch_rate_*, knowledge_pitch_deg,
    knowledge_rate_deg_s, effect_mean_shift, effect_std_change, effect_class).

    Parameters
    ----------
    options : sat_campaign.pitch_model.PitchOptions, optional
        Model options (default: the paper's).
    data : sat_campaign.pitch_model.PitchData, optional
        Model data (default: the paper's).
    rpe_window_s : float, optional
        RPE block length [s] (`pointing_indices`).
    record_every : int, optional
        Record every this many steps.

    Returns
    -------
    list of dict
        One row per run.
    """
    from . import pitch_model as pm
    options = options or pm.PitchOptions()
    data = data or pm.PitchData()
    names = [f.name for f in PITCH_FACTORS]
    D = [np.zeros(len(names))]
    ids = [("nominal", "", 0)]
    for i, f in enumerate(PITCH_FACTORS):
        for sgn, tag in ((1, "+"), (-1, "-")):
            d = np.zeros(len(names))
            d[i] = sgn * f.bound
            D.append(d)
            ids.append((f.name + tag, f.name, sgn))
    D = np.array(D)
    r = pm.simulate(D, data, options, record_every=record_every)
    P = pm.run_parameters(D, data, options)
    t = r["t_s"]
    rows = []
    for k, (rid, fac, sgn) in enumerate(ids):
        row = {"run_id": rid, "factor": fac, "sign": sgn}
        for (ch, _, _), j in zip(CHANNELS, (0, 1)):
            ind = pointing_indices(t, np.degrees(r["record"][k, :, j]), options.window_start_s, rpe_window_s)
            row.update({f"{ch}_{key}": v for key, v in ind.items()})
        # knowledge = what the controller's (14) sees minus the truth
        row["knowledge_pitch_deg"] = math.degrees(P[k, pm._DTH])
        row["knowledge_rate_deg_s"] = math.degrees(P[k, pm._DOM] - (P[k, pm._W0E] - P[k, pm._W0T]))
        rows.append(row)
    return add_effect_split(rows, CHANNELS)


def add_effect_split(rows, channels=CHANNELS):
    """Adds to every run row (rows[0] or the row 'nominal' is the nominal) per channel the shift
    of the signed mean and the change of the std against the nominal, and the effect class.

    Parameters
    ----------
    rows : list of dict
        Run rows with the per-channel '<ch>_mean', '<ch>_std' and '<ch>_max_abs' (changed in
        place).
    channels : sequence of (str, str, float), optional
        The model's channels (name, unit, requirement in that unit); default the pitch model's.

    Returns
    -------
    list of dict
        `rows`, each with '<ch>_effect_mean_shift', '<ch>_effect_std_change' and
        '<ch>_effect_class' added.
    """
    nom = next((r for r in rows if r["run_id"] == "nominal"), rows[0])
    for row in rows:
        for ch, _, _ in channels:
            dm = row[f"{ch}_mean"] - nom[f"{ch}_mean"]
            ds = row[f"{ch}_std"] - nom[f"{ch}_std"]
            row[f"{ch}_effect_mean_shift"] = dm
            row[f"{ch}_effect_std_change"] = ds
            row[f"{ch}_effect_class"] = effect_class(dm, ds, nom[f"{ch}_std"], nom[f"{ch}_max_abs"])
    return rows


def effect_class(mean_shift, std_change, std_nom, scale):
    """'bias' (the factor moves the mean), 'periodic' (it changes the periodic part), 'bias +
    periodic', or 'none' (both below 1e-4 of the nominal max |x|). A part counts when it is at
    least a tenth of the other.

    Parameters
    ----------
    mean_shift : float
        Shift of the signed mean against the nominal.
    std_change : float
        Change of the std against the nominal.
    std_nom : float
        Nominal std (unused by the rule; kept for the callers' symmetry).
    scale : float
        The nominal max |x|.

    Returns
    -------
    str
        "bias", "periodic", "bias + periodic" or "none".
    """
    tiny = 1e-4 * scale
    am, ast_ = abs(mean_shift), abs(std_change)
    if am < tiny and ast_ < tiny:
        return "none"
    if ast_ < 0.1 * am:
        return "bias"
    if am < 0.1 * ast_:
        return "periodic"
    return "bias + periodic"


def _with_margin(row, value, req):
    from .paper import margin_columns
    m = margin_columns(value, req)
    row.update(requirement=req, margin=m["margin"], used_fraction=m["used_fraction"], passed=m["pass"])
    return row


def summation(index_rows, budget_summary, mc=None, distribution="uniform", channels=CHANNELS,
              factors=PITCH_FACTORS, classes=None):
    """Totals per channel by each rule, with the requirement (R1 +-5 deg, R2 +-0.01 deg/s), the
    margin and pass/fail.

    Split of every run into its bias part (the signed window mean) and its periodic part (amp =
    max |x - mean|). Per factor i, from its +-bound runs: the shifts of the signed mean m_i+ and
    m_i- against the nominal; as the Monte Carlo draws the factor (uniform in +-bound, or Gaussian
    with bound = 3 sigma) and the effect is near linear, its ensemble mean mu_i = (m_i+ + m_i-)/2
    and standard deviation sigma_i = |m_i+ - m_i-| / 2 / sqrt(3) (uniform) or / 3 (Gaussian); its
    periodic change dA_i = the larger increase of amp at +-bound (0 if none). The nominal run adds
    its signed mean mu_0 and its amplitude A_0. D_i = the worse of the two runs' max |x|.

    rules: 'eq. (12)' D_lim of the budget; 'worst-case sum' D_nom + sum max(D_i - D_nom, 0);
    'RSS' D_nom + sqrt(sum (D_i - D_nom)^2); 'ECSS |sum mu| + 3 sigma + A' |mu_0 + sum mu_i| +
    3 sqrt(sum sigma_i^2) + A_0 + sum dA_i (biases: means added, variances added; the periodic
    parts share the orbit's phase, so they add linearly at their amplitude); 'ECSS sum |mu| + ...'
    the same with |mu_0| + sum |mu_i| (bias means of unknown sign added in magnitude);
    'Monte Carlo q99.73' the quantile of the per-run max |x| with its CI (from `mc`, the output of
    `montecarlo.mc_summary`). `channels`, `factors`, `classes`: the model's ((name, unit,
    requirement), ...), its factors (those of index_rows) and their classes (default the pitch
    model's).

    Parameters
    ----------
    index_rows : list of dict
        One row per run (run_id 'nominal', '<factor>+', '<factor>-', ...) with the per-channel
        indices and effect split (`add_effect_split`).
    budget_summary : dict or None
        Channel -> budget summary with 'D_lim' (`budget.budget_table`); None gives NaN for the
        eq. (12) rule.
    mc : dict, optional
        Channel -> Monte Carlo quantile summary (`montecarlo.mc_summary`); None leaves out the
        Monte Carlo rule.
    distribution : {'uniform', 'gaussian'}, optional
        How the Monte Carlo draws a factor: uniform in +-bound, or Gaussian with bound = 3 sigma.
    channels : sequence of (str, str, float), optional
        The model's channels (name, unit, requirement in that unit); default the pitch model's.
    factors : sequence of Factor, optional
        The model's factors (those of `index_rows`); default the pitch model's.
    classes : dict, optional
        Factor name -> {'class': ...}; default `ERROR_CLASSES` (the pitch model's).

    Returns
    -------
    list of dict
        One row per channel and rule: 'channel', 'unit', 'rule', 'value', 'ci_lower',
        'ci_upper', 'how', with the requirement, margin and pass/fail.
    """
    if distribution not in ("uniform", "gaussian"):
        raise ValueError(f"distribution {distribution!r}: choose uniform or gaussian")
    by_id = {r["run_id"]: r for r in index_rows}
    nom = by_id["nominal"]
    contrib = factor_contributions(index_rows, distribution, channels, factors, classes)
    out = []
    for ch, unit, req in channels:
        d_nom = nom[f"{ch}_max_abs"]
        mus = np.array([c[f"{ch}_mu"] for c in contrib])
        sigs = np.array([c[f"{ch}_sigma"] for c in contrib])
        dds = np.array([c[f"{ch}_dmax"] for c in contrib])
        d_amp = float(sum(max(c[f"{ch}_damp"], 0.0) for c in contrib))
        mu0, a0 = nom[f"{ch}_mean"], nom[f"{ch}_amp"]
        s_b = float(np.sqrt(np.sum(sigs ** 2)))
        base = {"channel": ch, "unit": unit}
        rules = [("eq. (12) D_lim", budget_summary[ch]["D_lim"] if budget_summary else float("nan"),
                  "paper's method: D_nom (1 + (M + 3 sigma)/100)"),
                 ("worst-case sum", d_nom + float(np.sum(np.maximum(dds, 0.0))),
                  "every factor at its worse bound, effects on max |x| added linearly"),
                 ("RSS", d_nom + float(np.sqrt(np.sum(dds ** 2))), "D_nom + root-sum-square of the factor effects"),
                 ("ECSS |sum mu| + 3 sigma + A", abs(mu0 + float(mus.sum())) + 3 * s_b + a0 + d_amp,
                  f"bias means and variances added ({distribution} draws), periodic amplitudes added"),
                 ("ECSS sum |mu| + 3 sigma + A", abs(mu0) + float(np.abs(mus).sum()) + 3 * s_b + a0 + d_amp,
                  "as above, bias means of unknown sign added in magnitude")]
        for name, val, how in rules:
            out.append(_with_margin({**base, "rule": name, "value": val, "ci_lower": None, "ci_upper": None,
                                     "how": how}, val, req))
        if mc is not None and ch in mc:
            q = mc[ch]
            out.append(_with_margin({**base, "rule": "Monte Carlo q99.73", "value": q["quantile"],
                                     "ci_lower": q["lower"], "ci_upper": q["upper"],
                                     "how": f"x_({q['rank']}) of n = {q['n']} per-run max |x|, "
                                            f"{q['confidence']:.0%} CI (ensemble of per-run maxima)"},
                                    q["quantile"], req))
    return out


def factor_contributions(index_rows, distribution="uniform", channels=CHANNELS, factors=PITCH_FACTORS,
                         classes=None):
    """Per factor and channel: class, mean shifts at +-bound, mu_i, sigma_i (see `summation`), the
    change of max |x| (dmax) and of the periodic amplitude (damp) at the worse bound, the effect
    class measured, and the knowledge errors at +bound. Factors without +-bound runs in
    index_rows are left out (a partial three-axis budget).

    Parameters
    ----------
    index_rows : list of dict
        One row per run (run_id 'nominal', '<factor>+', '<factor>-', ...) with the per-channel
        indices and effect split (`add_effect_split`).
    distribution : {'uniform', 'gaussian'}, optional
        How the Monte Carlo draws a factor: uniform in +-bound, or Gaussian with bound = 3 sigma.
    channels : sequence of (str, str, float), optional
        The model's channels (name, unit, requirement in that unit); default the pitch model's.
    factors : sequence of Factor, optional
        The model's factors (those of `index_rows`); default the pitch model's.
    classes : dict, optional
        Factor name -> {'class': ...}; default `ERROR_CLASSES` (the pitch model's).

    Returns
    -------
    list of dict
        One row per factor with the '<ch>_mean_shift_plus/minus', '<ch>_mu', '<ch>_sigma',
        '<ch>_dmax', '<ch>_damp', '<ch>_effect' entries (in the channel's unit).
    """
    div = math.sqrt(3.0) if distribution == "uniform" else 3.0
    classes = classes or ERROR_CLASSES
    by_id = {r["run_id"]: r for r in index_rows}
    nom = by_id["nominal"]
    out = []
    for f in factors:
        if f.name + "+" not in by_id or f.name + "-" not in by_id:
            continue
        p, m = by_id[f.name + "+"], by_id[f.name + "-"]
        row = {"case": f.case, "factor": f.name, "bound": f.bound, "unit": f.unit,
               "class": classes[f.name]["class"]}
        for ch, unit, req in channels:
            mp, mm = p[f"{ch}_effect_mean_shift"], m[f"{ch}_effect_mean_shift"]
            row.update({f"{ch}_mean_shift_plus": mp, f"{ch}_mean_shift_minus": mm,
                        f"{ch}_mu": 0.5 * (mp + mm), f"{ch}_sigma": 0.5 * abs(mp - mm) / div,
                        f"{ch}_dmax": max(p[f"{ch}_max_abs"], m[f"{ch}_max_abs"]) - nom[f"{ch}_max_abs"],
                        f"{ch}_damp": max(p[f"{ch}_amp"], m[f"{ch}_amp"]) - nom[f"{ch}_amp"],
                        f"{ch}_effect": p[f"{ch}_effect_class"]})
            if f"knowledge_{ch}" in p:
                row[f"{ch}_knowledge_plus"] = p[f"knowledge_{ch}_mean"]
        if "knowledge_pitch_deg" in p:
            row["knowledge_pitch_deg"] = p["knowledge_pitch_deg"]
            row["knowledge_rate_deg_s"] = p["knowledge_rate_deg_s"]
        out.append(row)
    return out


def index_table(index_rows, channels=CHANNELS):
    """Per run and channel the indices with the requirement, margin (on the APE) and pass/fail;
    the knowledge error (pitch model: its constant; three-axis: knowledge_max and _mean over the
    window, `threeaxis.index_runs`).

    Parameters
    ----------
    index_rows : list of dict
        One row per run (run_id 'nominal', '<factor>+', '<factor>-', ...) with the per-channel
        indices and effect split (`add_effect_split`).
    channels : sequence of (str, str, float), optional
        The model's channels (name, unit, requirement in that unit); default the pitch model's.

    Returns
    -------
    list of dict
        One row per run and channel: the indices (`INDEX_KEYS`), the knowledge error, the
        effect class, the requirement, margin and pass/fail.
    """
    out = []
    for r in index_rows:
        for ch, unit, req in channels:
            row = {"run_id": r["run_id"], "channel": ch, "unit": unit}
            row.update({k: r[f"{ch}_{k}"] for k in INDEX_KEYS})
            if f"knowledge_{ch}" in r:
                row["knowledge_max"] = r[f"knowledge_{ch}"]
                row["knowledge_mean"] = r[f"knowledge_{ch}_mean"]
            else:
                row["knowledge"] = r["knowledge_pitch_deg"] if ch == "pitch" else r["knowledge_rate_deg_s"]
            row["effect_class"] = r[f"{ch}_effect_class"]
            out.append(_with_margin(row, r[f"{ch}_ape"], req))
    return out
