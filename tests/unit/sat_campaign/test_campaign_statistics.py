"""Eq. (12) and the A-11/A-12 statistics on hand-computed inputs (values worked out by hand in
the comments, not taken from the code)."""
import math

import numpy as np
import pytest

from sat_campaign import statistics as st


def test_limit_estimate_eq12_by_hand():
    # D_nom = 2, M = 10 %, sigma = 5 %: 2 + 2 (10 + 15) / 100 = 2.5
    assert st.limit_estimate(2.0, 10.0, 5.0) == pytest.approx(2.5, rel=1e-15)
    # |sigma|: a negative sigma gives the same limit
    assert st.limit_estimate(2.0, 10.0, -5.0) == pytest.approx(2.5, rel=1e-15)
    # M < 0 (factors improve on average): 4 + 4 (-20 + 3 * 2) / 100 = 3.44
    assert st.limit_estimate(4.0, -20.0, 2.0) == pytest.approx(3.44, rel=1e-15)


def test_degradation_and_worse_of_signs():
    assert st.degradation(5.0, 4.0) == pytest.approx(25.0)
    assert st.degradation(3.0, 4.0) == pytest.approx(-25.0)
    assert np.isnan(st.degradation(1.0, 0.0))
    np.testing.assert_array_equal(st.worse_of([1.0, 5.0], [2.0, 3.0]), [2.0, 5.0])


def test_mean_and_population_vs_sample_sigma_by_hand():
    xi = [10.0, 20.0, 30.0, 40.0]
    # M = 100 / 4 = 25; squared deviations 225, 25, 25, 225 (sum 500)
    assert st.mean_xi(xi) == 25.0
    assert st.sigma_xi(xi, "population") == pytest.approx(math.sqrt(500 / 4), rel=1e-15)  # 11.1803
    assert st.sigma_xi(xi, "sample") == pytest.approx(math.sqrt(500 / 3), rel=1e-15)      # 12.9099
    assert st.sigma_xi(xi, "population") != st.sigma_xi(xi, "sample")
    with pytest.raises(ValueError):
        st.sigma_xi(xi, "bessel")


def test_budget_summary_uses_the_chosen_sigma():
    # D_nom = 2; D_pert = 2.2, 2.4, 2.6, 2.8 -> xi = 10, 20, 30, 40 %
    pop = st.budget_summary(2.0, [2.2, 2.4, 2.6, 2.8], sigma="population")
    smp = st.budget_summary(2.0, [2.2, 2.4, 2.6, 2.8], sigma="sample")
    np.testing.assert_allclose(pop["xi"], [10, 20, 30, 40], rtol=1e-12)
    assert pop["M"] == pytest.approx(25.0)
    # population: 2 (1 + (25 + 3 * 11.18034) / 100) = 3.170820393...
    assert pop["D_lim"] == pytest.approx(2.0 * (1 + (25 + 3 * math.sqrt(125)) / 100), rel=1e-12)
    assert pop["D_lim"] == pytest.approx(3.1708203932, rel=1e-9)
    # sample: 2 (1 + (25 + 3 * 12.90994) / 100) = 3.2745966692...
    assert smp["D_lim"] == pytest.approx(3.2745966692, rel=1e-9)
    assert pop["sigma_sample"] == pytest.approx(smp["sigma_sample"]) and smp["sigma_used"] == "sample"


def test_window_metrics_by_hand():
    x = [3.0, -4.0]
    assert st.window_metric(x, "max_abs") == 4.0
    assert st.window_metric(x, "3rms") == pytest.approx(3 * math.sqrt(12.5))       # 10.6066
    # mean -0.5, population std 3.5: 0.5 + 10.5 = 11
    assert st.window_metric(x, "mean3std") == pytest.approx(11.0)
    # the running-moment form gives the same numbers: max 4, sum -1, sum of squares 25, n 2
    assert st.metric_from_moments(4.0, -1.0, 25.0, 2, "max_abs") == 4.0
    assert st.metric_from_moments(4.0, -1.0, 25.0, 2, "3rms") == pytest.approx(3 * math.sqrt(12.5))
    assert st.metric_from_moments(4.0, -1.0, 25.0, 2, "mean3std") == pytest.approx(11.0)
    assert np.isnan(st.metric_from_moments(0.0, 0.0, 0.0, 0, "max_abs"))
    with pytest.raises(ValueError):
        st.window_metric(x, "p99")


def test_empirical_quantile_rank():
    x = np.random.default_rng(1).permutation(np.arange(1.0, 11.0))
    assert st.empirical_quantile(x, 0.5) == (5.0, 5)          # ceil(10 * 0.5) = 5
    assert st.empirical_quantile(x, 0.91) == (10.0, 10)       # ceil(9.1) = 10
    assert st.empirical_quantile(np.arange(1000.0), st.P_3SIGMA)[1] == 998   # ceil(997.3)


def test_order_statistic_ci_ranks_by_hand():
    # Binomial(10, 0.5): F(1) = 11/1024 < 0.05 <= F(2) = 56/1024 -> l = 2;
    # F(7) = 968/1024 < 0.95 <= F(8) = 1013/1024 -> u = 9; coverage F(8) - F(1) = 1002/1024
    l, u, cov = st.quantile_ci_ranks(10, 0.5, 0.90)
    assert (l, u) == (2, 9)
    assert cov == pytest.approx(1002 / 1024, rel=1e-12)
    # the 99.73 % quantile has an upper bound x_(n) at 95 % only if 1 - p^n >= 0.975:
    # n >= ln(0.025) / ln(0.9973) = 1364.4 -> 1365
    assert st.quantile_ci_ranks(1364, st.P_3SIGMA, 0.95)[1] == 1365   # n + 1: none
    assert st.quantile_ci_ranks(1365, st.P_3SIGMA, 0.95)[1] == 1365   # x_(n)
    r = st.quantile_with_ci(np.arange(1.0, 1001.0))
    assert r["quantile"] == 998.0 and r["upper"] is None and r["lower"] is not None


# ------------------------------------------- requirement Monte Carlo (sat_campaign.requirement)
def test_wilson_hand_computed():
    # 5/10, z = 1.959964: centre (5 + z^2/2)/(10 + z^2) = 0.5,
    # half = z/(10 + z^2) sqrt(2.5 + z^2/4) = 0.14160097 * 1.86020555 = 0.26340691
    lo, hi = st.wilson_interval(5, 10)
    assert lo == pytest.approx(0.2365931, abs=2e-7) and hi == pytest.approx(0.7634069, abs=2e-7)
    # 0/20: [0, z^2/(20 + z^2)] = [0, 3.8414588/23.8414588]
    assert st.wilson_interval(0, 300)[0] == 0.0 and st.wilson_interval(0, 300)[1] == pytest.approx(3.8414588 / 303.8414588)
    lo, hi = st.wilson_interval(0, 20)
    assert lo == 0.0 and hi == pytest.approx(3.8414588 / 23.8414588, abs=1e-7)
    # 300/300: [300/(300 + z^2), 1]
    lo, hi = st.wilson_interval(300, 300)
    assert lo == pytest.approx(300 / 303.8414588, abs=1e-7) and hi == pytest.approx(1.0)


def test_clopper_pearson_hand_computed():
    # k = 0: upper = 1 - (alpha/2)^(1/n); k = n: lower = (alpha/2)^(1/n)
    lo, hi = st.clopper_pearson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(1 - 0.025 ** 0.1, rel=1e-9)       # 0.3084971
    assert hi == pytest.approx(0.3084971, abs=1e-7)
    lo, hi = st.clopper_pearson_interval(300, 300)
    assert hi == 1.0 and lo == pytest.approx(0.025 ** (1 / 300), rel=1e-9)     # 0.9877...
    # k = 1, n = 2: lower solves 1 - (1-p)^2 = 0.025 -> p = 1 - sqrt(0.975); upper by symmetry
    lo, hi = st.clopper_pearson_interval(1, 2)
    assert lo == pytest.approx(1 - np.sqrt(0.975), rel=1e-9)
    assert hi == pytest.approx(np.sqrt(0.975), rel=1e-9)


def test_pooled_three_sigma_hand_computed():
    # run A samples {1, 3} (mean 2, std 1), run B samples {5, 7} (mean 6, std 1):
    # union {1, 3, 5, 7}: mean 4, std sqrt(5) -> 4 + 3 sqrt(5)
    three, mean, std = st.pooled_three_sigma([[2, 0, -2], [6, 0, -6]], [[1, 1, 1], [1, 1, 1]], [2, 2])
    assert mean == pytest.approx([4, 0, -4]) and std == pytest.approx([np.sqrt(5), 1, np.sqrt(5)])
    assert three == pytest.approx([4 + 3 * np.sqrt(5), 3, 4 + 3 * np.sqrt(5)])


def test_percentile_table_by_hand():
    # times 0, 60, 120, 180, 240 s in min: 0..4; linear interpolation: p25 = 1, p50 = 2,
    # p90 at position 0.9 * 4 = 3.6 -> 3.6 min
    t = st.percentile_table([0.0, 60.0, 120.0, 180.0, 240.0], (0, 25, 50, 90, 100), 60, "_min")
    assert t == pytest.approx({"p0_min": 0.0, "p25_min": 1.0, "p50_min": 2.0, "p90_min": 3.6, "p100_min": 4.0})
