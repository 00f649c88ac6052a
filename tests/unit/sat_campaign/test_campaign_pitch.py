"""Pitch model [A, eqs. (13)-(18)]: SI and MKGSS give the same theta(t) (A-14), RK4 step
convergence (A-13), the A-15 readings, batch = single runs, and a hand-checked first step."""
import math

import numpy as np
import pytest

from sat_campaign import pitch_model as pm

SHORT = dict(orbits=0.25, window_start_s=600.0)


def test_si_and_mkgss_identical_theta():
    d = np.zeros((3, 12))
    d[1, 5] = 0.1     # dBx
    d[2, 11] = -0.001  # domega
    for body in ("constant", "formula"):
        a = pm.simulate(d, options=pm.PitchOptions(units="SI", body_torque=body, **SHORT), record_every=20)
        b = pm.simulate(d, options=pm.PitchOptions(units="MKGSS", body_torque=body, **SHORT), record_every=20)
        np.testing.assert_allclose(a["record"], b["record"], rtol=0, atol=1e-9)
        assert np.max(np.abs(a["record"][:, :, 0])) > 0.1       # a real trajectory, not zeros


def test_rk4_step_halving_converges():
    # the saturation clip is not smooth, so RK4 loses order while tumbling: the transient agrees
    # to 1e-3 rad, the steady state (from 250 min) to 1e-9 rad, the accuracy figures to 1e-6
    o1 = pm.PitchOptions(dt_s=0.5, orbits=3.0)
    o2 = pm.PitchOptions(dt_s=0.25, orbits=3.0)
    a = pm.simulate(np.zeros((1, 12)), options=o1, record_every=4)
    b = pm.simulate(np.zeros((1, 12)), options=o2, record_every=8)
    assert a["record"].shape == b["record"].shape
    diff = np.abs(a["record"][0, :, 0] - b["record"][0, :, 0])
    assert np.max(diff) < 1e-3
    assert np.max(diff[a["t_s"] >= 15000.0]) < 1e-9
    for k in ("theta_max_abs", "rate_max_abs"):
        assert a[k][0] == pytest.approx(b[k][0], rel=1e-6)


def test_plus_reading_settles_minus_as_printed_does_not():
    plus = pm.simulate(np.zeros((1, 12)), options=pm.PitchOptions(orbits=3.0))
    minus = pm.simulate(np.zeros((1, 12)), options=pm.PitchOptions(orbits=3.0, field_factor="minus_as_printed"))
    assert plus["settle_s"][0] < 15000.0                      # R3 met
    assert math.degrees(plus["theta_max_abs"][0]) < 5.0       # R1 in the window
    assert not np.isfinite(minus["settle_s"][0])              # never settles (spec 10.3 (a))


def test_batch_equals_single_runs():
    rng = np.random.default_rng(3)
    d = rng.uniform(-1, 1, (4, 12)) * np.array([f.bound for f in pm.PITCH_FACTORS])
    batch = pm.simulate(d, options=pm.PitchOptions(**SHORT))
    for i in range(4):
        one = pm.simulate(d[i:i + 1], options=pm.PitchOptions(**SHORT))
        for k in ("theta_max_abs", "rate_s2", "theta_end", "omega_end"):
            assert one[k][0] == batch[k][i]


def test_first_step_rhs_by_hand():
    # theta = 30 deg, thetadot = 4 deg/s, u = 0, nominal data, SI: the control torque saturates.
    # B_orb = B0 (sin i, cos i, 0); B_x = cos30 B0 sin i, B_z = sin30 B0 sin i
    P = pm.run_parameters(np.zeros((1, 12)))[0]
    w0 = 0.0612 * pm.DEG
    r = (pm.MU_EARTH / w0 ** 2) ** (1 / 3)
    b0 = pm.B_SURFACE_T * (pm.R_EARTH / r) ** 3
    th = math.radians(30)
    bx, by, bz = math.cos(th) * b0 * math.sin(math.radians(98)), b0 * math.cos(math.radians(98)), \
        math.sin(th) * b0 * math.sin(math.radians(98))
    a_y = 0.005 * th + 1.0 * math.radians(4.0)
    c = -(-0.1 * pm.G0) * a_y / (bx * bx + by * by + bz * bz)
    c = min(c, 10.0 / max(abs(bx), abs(bz)))                  # A-18 saturation
    m_u = c * (bx * bx + bz * bz)
    m_g = -3 * w0 ** 2 * (1.270 - 1.443) * pm.G0 * math.sin(th) * math.cos(th)
    dom = -(m_u + m_g + (2.4e-7 + 5.2e-7 + 1.6e-6) * pm.G0) / (1.550 * pm.G0)
    got = pm._rhs(0.0, th, P[pm._OM0], P, 1.0, 10.0, True, -1.0, False, True, 1.0, 0.0)
    assert got[0] == pytest.approx(math.radians(4.0), rel=1e-12)
    assert got[1] == pytest.approx(dom, rel=1e-12)


def test_bad_option_is_a_value_error():
    with pytest.raises(ValueError):
        pm.PitchOptions(field_factor="minus").check()
