"""Accuracy statistics of paper A's method [A, sec. 9] and of the Monte Carlo comparison.

Definitions (every choice the paper leaves open is a named option):

- Accuracy of one deterministic run over the steady-state window (A-12, A-13), `metric`:
  ``"max_abs"`` (default) max |x|; ``"3rms"`` 3 sqrt(mean x^2); ``"mean3std"`` |mean x| + 3 std x,
  with the population (1/n) std of the window's samples (the window is the whole record, not a
  sample of it).
- Degradation of factor i (A-11): xi_i = 100 (D_pert,i - D_nom) / D_nom [%], with D_pert,i the
  worse (larger) of the + and - runs (`combine="worse"`, default) or each sign as its own factor
  (`combine="both"`).
- M = (1/n) sum xi_i, equally weighted (A-11).
- sigma: ``"population"`` (default, A-11: the factors are the complete set) sqrt(sum (xi-M)^2 / n)
  or ``"sample"`` sqrt(sum (xi-M)^2 / (n-1)); both are always reported.
- Limit estimate [A, eq. (12)]: D_lim = D_nom + D_nom (M + 3 |sigma|) / 100.
- Monte Carlo: empirical p-quantile (p = 0.9973, the two-sided 3-sigma mass) as the order
  statistic x_(k), k = ceil(n p) (inverse of the empirical CDF), with the distribution-free
  order-statistic (binomial) confidence interval [x_(l), x_(u)].
- Requirement Monte Carlo (`sat_campaign.requirement`): the success rate k/n with its Wilson score
  and exact Clopper-Pearson 95 % intervals; distribution summaries as numpy's (linearly
  interpolated) percentiles; the window 3-sigma of the union of all runs' samples
  (|mean| + 3 std, population std, A-12) pooled from each run's mean, std and sample count.
"""
import math

import numpy as np
from scipy.stats import binom

METRICS = ("max_abs", "3rms", "mean3std")
SIGMAS = ("population", "sample")
COMBINES = ("worse", "both")
P_3SIGMA = 0.9973


def window_metric(x, metric="max_abs", axis=-1):
    """Accuracy statistic of samples `x` along `axis` (A-12): max|x|, 3 RMS, or |mean| + 3 std
    (population std). NaN for an empty window.

    Parameters
    ----------
    x : array_like
        Samples (an error in its unit, e.g. deg).
    metric : {"max_abs", "3rms", "mean3std"}, optional
        The statistic (METRICS).
    axis : int, optional
        The sample axis.

    Returns
    -------
    ndarray
        The statistic, `x`'s shape without `axis`, in `x`'s unit.
    """
    x = np.asarray(x, dtype=float)
    if x.shape[axis] == 0:
        return np.full(np.delete(x.shape, axis if axis >= 0 else x.ndim + axis), np.nan)
    if metric == "max_abs":
        return np.max(np.abs(x), axis=axis)
    if metric == "3rms":
        return 3.0 * np.sqrt(np.mean(x * x, axis=axis))
    if metric == "mean3std":
        return np.abs(np.mean(x, axis=axis)) + 3.0 * np.std(x, axis=axis, ddof=0)
    raise ValueError(f"unknown accuracy metric {metric!r} (choose from {', '.join(METRICS)})")


def metric_from_moments(max_abs, s1, s2, n, metric="max_abs"):
    """The same statistics from running moments (max|x|, sum x, sum x^2, count), which the batch
    driver accumulates tick by tick instead of storing the record.

    Parameters
    ----------
    max_abs : array_like
        max |x|.
    s1 : array_like
        sum x.
    s2 : array_like
        sum x^2.
    n : array_like
        Sample count.
    metric : {"max_abs", "3rms", "mean3std"}, optional
        The statistic.

    Returns
    -------
    ndarray
        The statistic (NaN where n = 0), in the unit of x.
    """
    max_abs, s1, s2, n = (np.asarray(a, dtype=float) for a in (max_abs, s1, s2, n))
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = s1 / n
        var = np.maximum(s2 / n - mean * mean, 0.0)
        if metric == "max_abs":
            out = max_abs
        elif metric == "3rms":
            out = 3.0 * np.sqrt(s2 / n)
        elif metric == "mean3std":
            out = np.abs(mean) + 3.0 * np.sqrt(var)
        else:
            raise ValueError(f"unknown accuracy metric {metric!r} (choose from {', '.join(METRICS)})")
    return np.where(n > 0, out, np.nan)


def degradation(d_pert, d_nom):
    """xi = 100 (D_pert - D_nom) / D_nom [%] (A-11). NaN where D_nom is 0 or not finite.

    Parameters
    ----------
    d_pert : array_like
        Perturbed accuracy figures D_pert,i.
    d_nom : array_like
        Nominal accuracy figure D_nom (same unit).

    Returns
    -------
    ndarray
        xi [%].
    """
    d_pert = np.asarray(d_pert, dtype=float)
    d_nom = np.asarray(d_nom, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where((d_nom != 0) & np.isfinite(d_nom), 100.0 * (d_pert - d_nom) / d_nom, np.nan)


def worse_of(d_plus, d_minus):
    """D_pert,i as the worse (larger) accuracy figure of the + and - runs (A-11).

    Parameters
    ----------
    d_plus, d_minus : array_like
        Accuracy figures of the + and - runs.

    Returns
    -------
    ndarray
        The element-wise maximum.
    """
    return np.maximum(np.asarray(d_plus, dtype=float), np.asarray(d_minus, dtype=float))


def mean_xi(xi):
    """M: equally weighted arithmetic mean of the degradations [%] (A-11).

    Parameters
    ----------
    xi : array_like
        Degradations [%].

    Returns
    -------
    float
        M [%].
    """
    xi = np.asarray(xi, dtype=float)
    return float(np.mean(xi))


def sigma_xi(xi, kind="population"):
    """Standard deviation of the degradations [%]: 'population' (1/n, A-11 default) or 'sample'
    (1/(n-1)); NaN for a sample sigma of one factor.

    Parameters
    ----------
    xi : array_like
        Degradations [%].
    kind : {"population", "sample"}, optional
        The estimator (SIGMAS).

    Returns
    -------
    float
        sigma [%].
    """
    xi = np.asarray(xi, dtype=float)
    if kind == "population":
        return float(np.std(xi, ddof=0))
    if kind == "sample":
        return float(np.std(xi, ddof=1)) if xi.size > 1 else float("nan")
    raise ValueError(f"unknown sigma {kind!r} (choose from {', '.join(SIGMAS)})")


def limit_estimate(d_nom, m_percent, sigma_percent):
    """[A, eq. (12)]: D_lim = D_nom + D_nom (M + 3 |sigma|) / 100.

    Parameters
    ----------
    d_nom : float or ndarray
        Nominal accuracy figure.
    m_percent : float
        M [%].
    sigma_percent : float
        sigma [%].

    Returns
    -------
    float or ndarray
        D_lim, in d_nom's unit.
    """
    return d_nom + d_nom * (m_percent + 3.0 * abs(sigma_percent)) / 100.0


def budget_summary(d_nom, d_pert, sigma="population"):
    """Method steps 3-4 for one channel: xi of every factor, M, both sigmas, D_lim with the chosen
    sigma.

    Parameters
    ----------
    d_nom : float
        Nominal accuracy figure D_nom.
    d_pert : array_like, shape (F,)
        The factors' D_pert,i (already combined over the signs).
    sigma : {"population", "sample"}, optional
        The sigma D_lim uses.

    Returns
    -------
    dict
        xi (list, [%]), n_factors, M, sigma_population, sigma_sample, sigma_used, D_nom,
        D_lim (NaN when no xi is finite).
    """
    xi = degradation(d_pert, d_nom)
    ok = np.isfinite(xi)
    if not np.any(ok):
        nan = float("nan")
        return {"xi": xi.tolist(), "n_factors": int(xi.size), "M": nan, "sigma_population": nan,
                "sigma_sample": nan, "sigma_used": sigma, "D_nom": float(d_nom), "D_lim": nan}
    m = mean_xi(xi[ok])
    s_pop = sigma_xi(xi[ok], "population")
    s_smp = sigma_xi(xi[ok], "sample")
    s = s_pop if sigma == "population" else s_smp
    return {"xi": xi.tolist(), "n_factors": int(ok.sum()), "M": m, "sigma_population": s_pop,
            "sigma_sample": s_smp, "sigma_used": sigma, "D_nom": float(d_nom),
            "D_lim": float(limit_estimate(float(d_nom), m, s))}


def empirical_quantile(x, p=P_3SIGMA):
    """x_(k) with k = ceil(n p) (1-based order statistic; the inverse of the empirical CDF).

    Parameters
    ----------
    x : array_like
        Sample (non-empty, else ValueError).
    p : float, optional
        Probability (default 0.9973, the 3-sigma level).

    Returns
    -------
    quantile : float
        x_(k).
    k : int
        The rank.
    """
    x = np.sort(np.asarray(x, dtype=float).ravel())
    n = x.size
    if n == 0:
        raise ValueError("empirical quantile of an empty sample")
    k = max(1, math.ceil(n * p - 1e-12))
    return float(x[k - 1]), k


def quantile_ci_ranks(n, p=P_3SIGMA, confidence=0.95):
    """1-based ranks (l, u) of the distribution-free two-sided CI [x_(l), x_(u)] of the
    p-quantile: with B ~ Binomial(n, p), P(x_(l) <= xi_p <= x_(u)) >= P(l <= B <= u - 1)
    = F(u - 1) - F(l - 1) >= confidence, equal tails alpha/2. l = 0 means no lower bound
    (-inf), u = n + 1 no upper bound (+inf).

    Parameters
    ----------
    n : int
        Sample size.
    p : float, optional
        Probability of the quantile.
    confidence : float, optional
        Two-sided confidence level.

    Returns
    -------
    l, u : int
        The ranks.
    coverage : float
        The interval's exact coverage.
    """
    alpha = 1.0 - confidence
    # l: binom.ppf gives the smallest k with F(k) >= alpha/2, so F(l - 1) < alpha/2
    l = max(int(binom.ppf(alpha / 2.0, n, p)), 0)
    # u: F(u - 1) >= 1 - alpha/2; u = n + 1 when even x_(n) is not a safe upper bound
    u = min(int(binom.ppf(1.0 - alpha / 2.0, n, p)) + 1, n + 1)
    lo = binom.cdf(l - 1, n, p) if l >= 1 else 0.0
    hi = binom.cdf(u - 1, n, p) if u <= n else 1.0
    return l, u, float(hi - lo)


def quantile_with_ci(x, p=P_3SIGMA, confidence=0.95):
    """Empirical p-quantile and its order-statistic CI; bounds are None where the sample is too
    small to give one (e.g. an upper bound of the 99.73 % quantile needs x_(n) with
    1 - p^n >= (1 + confidence) / 2, n >= 1365 at 95 %).

    Parameters
    ----------
    x : array_like
        Sample.
    p : float, optional
        Probability of the quantile.
    confidence : float, optional
        Two-sided confidence level.

    Returns
    -------
    dict
        p, n, quantile, rank, confidence, lower, lower_rank, upper, upper_rank, coverage, max.
    """
    xs = np.sort(np.asarray(x, dtype=float).ravel())
    n = xs.size
    q, k = empirical_quantile(xs, p)
    l, u, cov = quantile_ci_ranks(n, p, confidence)
    return {"p": p, "n": int(n), "quantile": q, "rank": k, "confidence": confidence,
            "lower": float(xs[l - 1]) if l >= 1 else None, "lower_rank": l,
            "upper": float(xs[u - 1]) if u <= n else None, "upper_rank": u,
            "coverage": cov, "max": float(xs[-1])}


def wilson_interval(k, n, confidence=0.95):
    """Wilson score interval of a binomial proportion k/n: (low, high), both in [0, 1]; the
    bound is exactly 0 at k = 0 and exactly 1 at k = n.

    Parameters
    ----------
    k : int
        Successes.
    n : int
        Trials (> 0, else ValueError).
    confidence : float, optional
        Two-sided confidence level.

    Returns
    -------
    low, high : float
        The interval.
    """
    from scipy.stats import norm
    if n <= 0:
        raise ValueError("n must be positive")
    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z / den * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    low = 0.0 if k == 0 else float(max(0.0, centre - half))
    high = 1.0 if k == n else float(min(1.0, centre + half))
    return low, high


def clopper_pearson_interval(k, n, confidence=0.95):
    """Exact (Clopper-Pearson) interval of a binomial proportion k/n: (low, high), from the
    beta quantiles of equal tails.

    Parameters
    ----------
    k : int
        Successes.
    n : int
        Trials (> 0, else ValueError).
    confidence : float, optional
        Two-sided confidence level.

    Returns
    -------
    low, high : float
        The interval.
    """
    from scipy.stats import beta
    if n <= 0:
        raise ValueError("n must be positive")
    a = 1.0 - confidence
    low = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    high = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    return low, high


def pooled_three_sigma(means, stds, counts):
    """|mean| + 3 std per axis of the union of several runs' samples (A-12), from each run's
    per-axis mean (R, 3), population std (R, 3) and sample count (R,): (three_sigma (3,),
    mean (3,), std (3,)), in the unit of the inputs.

    Parameters
    ----------
    means : array_like, shape (R, 3)
        Each run's per-axis mean.
    stds : array_like, shape (R, 3)
        Each run's per-axis population std.
    counts : array_like, shape (R,)
        Each run's sample count.

    Returns
    -------
    three_sigma, mean, std : ndarray, shape (3,)
        Of the pooled samples.
    """
    m = np.asarray(means, dtype=float)
    s = np.asarray(stds, dtype=float)
    c = np.asarray(counts, dtype=float)[:, None]
    mean = (c * m).sum(0) / c.sum()
    var = (c * (s * s + m * m)).sum(0) / c.sum() - mean * mean
    std = np.sqrt(np.maximum(var, 0.0))
    return np.abs(mean) + 3 * std, mean, std


def percentile_table(x, percents, scale=1.0, suffix=""):
    """{f"p{q}{suffix}": np.percentile(x, q) / scale} for q in `percents` (numpy's linear
    interpolation), e.g. times in s reported in min with scale=60, suffix="_min".

    Parameters
    ----------
    x : array_like
        Sample.
    percents : iterable of float
        Percentiles.
    scale : float, optional
        Divisor of the values.
    suffix : str, optional
        Suffix of the keys.

    Returns
    -------
    dict
        {"p<q><suffix>": value}.
    """
    return {f"p{q}{suffix}": float(np.percentile(x, q) / scale) for q in percents}
