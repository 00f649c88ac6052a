"""Retarget table W (1), default bang-bang table (B-3) and the two-segment slew (B-15)."""
import math

import numpy as np
import pytest

from stereo_planner.errors import StereoInputError
from stereo_planner.retarget import (RetargetTable, bang_bang_retarget_table,
                                     retarget_slew_profile, slew_accelerations)


def test_slew_rest_to_rest_hand_values():
    # d = 1 rad in T = 2 s from rest: a1 = 4 d / T^2 = 1, a2 = -1; half-way angle 0.5 at t = 1
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    ang, rate, acc = retarget_slew_profile(t, 0.0, 2.0, 0.0, 1.0, 0.0, 0.0)
    np.testing.assert_allclose(acc, [1, 1, 1, -1, -1])
    np.testing.assert_allclose(rate, [0, 0.5, 1.0, 0.5, 0.0], atol=1e-15)
    np.testing.assert_allclose(ang, [0, 0.125, 0.5, 0.875, 1.0], atol=1e-15)


def test_slew_with_end_rates_hand_values():
    # d = 1, T = 2, w_n = 0.5, w_k = 0.25:
    # a1 = 1 - (0.25 + 1.5)/2 = 0.125, a2 = -1 + (0.75 + 0.5)/2 = -0.375
    a1, a2 = slew_accelerations(1.0, 2.0, 0.5, 0.25)
    assert a1 == pytest.approx(0.125) and a2 == pytest.approx(-0.375)
    t0 = 10.0
    ang, rate, acc = retarget_slew_profile(np.array([t0, t0 + 1.0, t0 + 2.0]), t0, 2.0, 3.0, 4.0, 0.5, 0.25)
    # mid: rate 0.5 + 0.125 = 0.625, angle 3 + 0.5 + 0.125/2 = 3.5625; end: 4.0 and 0.25
    np.testing.assert_allclose(rate, [0.5, 0.625, 0.25], atol=1e-14)
    np.testing.assert_allclose(ang, [3.0, 3.5625, 4.0], atol=1e-14)
    np.testing.assert_allclose(acc, [0.125, 0.125, -0.375])


@pytest.mark.parametrize("d,wn,wk", [(0.7, 0.01, -0.02), (-1.2, 0.0, 0.03), (0.05, -0.004, 0.004)])
def test_slew_continuity_and_single_switch(d, wn, wk):
    t0, T = 100.0, 43.4
    eps = 1e-7
    t = np.array([t0, t0 + T / 2 - eps, t0 + T / 2 + eps, t0 + T])
    ang, rate, acc = retarget_slew_profile(t, t0, T, 0.3, 0.3 + d, wn, wk)
    assert ang[0] == pytest.approx(0.3, abs=1e-15) and rate[0] == pytest.approx(wn, abs=1e-15)
    assert ang[-1] == pytest.approx(0.3 + d, abs=1e-13) and rate[-1] == pytest.approx(wk, abs=1e-14)
    assert abs(rate[2] - rate[1]) < 1e-6 and abs(ang[2] - ang[1]) < 1e-6   # continuous at t_m
    dense = np.linspace(t0, t0 + T, 2001)
    acc_d = retarget_slew_profile(dense, t0, T, 0.3, 0.3 + d, wn, wk)[2]
    assert np.unique(acc_d).size == 2                        # two constant levels
    assert np.count_nonzero(np.diff(acc_d)) == 1             # a single switch
    assert np.nonzero(np.diff(acc_d))[0][0] == 1000          # ... at mid-retarget


def test_bang_bang_table_values():
    w = bang_bang_retarget_table()
    assert w(math.radians(70.0)) == pytest.approx(45.0, rel=1e-12)
    assert w(0.0) == pytest.approx(0.0, abs=1e-12)
    # knots are interpolated exactly: 45 sqrt(10/70)
    assert w(math.radians(10.0)) == pytest.approx(45.0 * math.sqrt(1 / 7), rel=1e-12)
    # between knots the spline stays within 1 % of the bang-bang law above 5 deg
    q = np.radians(np.linspace(5, 70, 50))
    np.testing.assert_allclose(w(q), 45.0 * np.sqrt(q / math.radians(70)), rtol=1e-2)
    # alpha of B-3: 4 * 70 deg / 45^2 = 0.13827 deg/s^2
    assert 4 * 70 / 45**2 == pytest.approx(0.13827, abs=1e-5)


def test_parabolic_runout_spline_reproduces_a_parabola():
    x = np.array([0.0, 0.1, 0.3, 0.4, 0.8, 1.0])
    y = 2.0 - 3.0 * x + 5.0 * x**2
    w = RetargetTable(tuple(x), tuple(y))
    q = np.linspace(0, 1, 37)
    np.testing.assert_allclose(w(q), 2.0 - 3.0 * q + 5.0 * q**2, atol=1e-12)


def test_table_beyond_range_is_nan():
    w = bang_bang_retarget_table()
    assert math.isnan(w(math.radians(70.5)))


@pytest.mark.parametrize("angles,times,word", [
    ((0.0, 0.2, 0.1), (0.0, 1.0, 2.0), "ascending"),
    ((0.0, float("nan")), (0.0, 1.0), "finite"),
    ((0.0, 0.1), (0.0, 1.0, 2.0), "equal lengths"),
    ((0.0, 0.1), (0.0, -1.0), ">= 0"),
])
def test_table_bad_input(angles, times, word):
    with pytest.raises(StereoInputError, match=word):
        RetargetTable(angles, times)
