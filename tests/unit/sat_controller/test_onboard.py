"""On-board models (sat_controller.onboard, issue 14 item 8): the papers' default is the old
arithmetic bit for bit; the SGP4 on-board orbit is orbits.tle_state_gcrs; the IGRF/WMM on-board
field is geomagnetic.field_earth_fixed_T composed by hand at the exact GCRS -> ITRS rotation;
per-run designs do not depend on the runs stepped with them."""
import math

import numpy as np
import pytest

from satsim_testing import scenario_params
from sat_controller import onboard
from sat_dynamics.analytic_models import field_model, orbit_elements
from sat_dynamics.attitude import orbital_frame
from sat_dynamics.environment import circular_orbit_states, dipole_field_eci
from sat_dynamics.geomagnetic import decimal_year_from_jd_utc, field_earth_fixed_T
from sat_dynamics.orbits import make_sso_tle, tle_state_gcrs
from sat_dynamics.timescales import Epoch

EPOCH = "2026-03-20T12:00:00Z"


@pytest.fixture(scope="module")
def tle():
    return make_sso_tle(EPOCH, 665e3, 10.5)


def real_world(p, tle, **kw):
    return dict(p, **{"orbit.tle_line1": tle.line1, "orbit.tle_line2": tle.line2,
                      "epoch_utc": EPOCH, **kw})


def test_default_is_the_previous_arithmetic_bit_for_bit():
    """The pre-item-8 prediction, written out here: circular orbit of the elements with
    u0 + n t per row, dipole row with angle0 + w t and rate 0, orbital axes."""
    p = scenario_params("default")
    t = np.arange(0.0, 7000.0, 13.7)
    orbit = np.repeat(orbit_elements(p)[None], len(t), 0)
    orbit[:, 4] = orbit[:, 4] + orbit[:, 1] * t
    r, v = circular_orbit_states(orbit, 0.0)
    fm = field_model(p)
    field = np.repeat(fm.row()[None], len(t), 0)
    field[:, 4] = field[:, 4] + field[:, 3] * t
    field[:, 3] = 0.0
    B = dipole_field_eci(field, 0.0, r, fm.r_ref_m, fm.mode)
    expected = np.einsum("nij,nj->ni", orbital_frame(r, v), B)
    assert np.array_equal(onboard.predicted_field_orbital(p, t), expected)
    explicit = dict(p, **{"onboard.orbit_model": "elements", "onboard.field_model": "dipole"})
    assert np.array_equal(onboard.predicted_field_orbital(explicit, t), expected)


def test_tle_orbit_is_sgp4_in_the_gcrs(tle):
    p = real_world(scenario_params("default"), tle, **{"onboard.orbit_model": "tle"})
    t = np.arange(0.0, 6000.0, 60.0)
    r, v = onboard.predicted_orbit_eci(p, t)
    r_ref, v_ref = tle_state_gcrs(tle, Epoch.from_iso(EPOCH), t)
    assert np.array_equal(r, r_ref) and np.array_equal(v, v_ref)
    assert np.all(np.abs(np.linalg.norm(r, axis=1) - 7043e3) < 30e3)
    # an own on-board TLE wins over the truth's
    other = make_sso_tle("2026-03-19T12:00:00Z", 700e3, 10.5)
    q = dict(p, **{"onboard.tle_line1": other.line1, "onboard.tle_line2": other.line2})
    assert np.array_equal(onboard.predicted_orbit_eci(q, t)[0],
                          tle_state_gcrs(other, Epoch.from_iso(EPOCH), t)[0])


@pytest.mark.parametrize("model,degree", [("igrf14", 0), ("igrf14", 5), ("wmm2025", 0)])
def test_igrf_field_is_field_earth_fixed_composed_by_hand(tle, model, degree):
    """B_gcrs = C^T field_earth_fixed_T(C r, decimal year), C = erfa.c2t06a at each time
    (no interpolation), the decimal year from the UTC Julian date; orbital axes of r, v."""
    p = real_world(scenario_params("default"), tle, **{
        "onboard.orbit_model": "tle", "onboard.field_model": model, "onboard.field_degree": degree})
    t = np.arange(0.0, 12000.0, 97.0)
    ep = Epoch.from_iso(EPOCH)
    r, v = tle_state_gcrs(tle, ep, t)
    C = ep.gcrs_to_itrs(t, interpolation_step_s=None)
    years = decimal_year_from_jd_utc(*ep.jd_utc(t))
    b_ef = field_earth_fixed_T(np.einsum("mij,mj->mi", C, r), years, model, degree or None)
    b = np.einsum("mji,mj->mi", C, b_ef)
    expected = np.einsum("nij,nj->ni", orbital_frame(r, v), b)
    got = onboard.predicted_field_orbital(p, t)
    assert np.max(np.abs(got - expected)) < 1e-13           # 1e-4 nT (Q interpolated at 600 s)
    assert np.max(np.linalg.norm(got, axis=1)) > 2e-5       # a real field, 20-50 uT


def test_field_degree_matters_and_zero_is_the_full_degree(tle):
    base = real_world(scenario_params("default"), tle, **{"onboard.orbit_model": "tle",
                                                          "onboard.field_model": "igrf14"})
    t = np.arange(0.0, 3000.0, 100.0)
    full = onboard.predicted_field_orbital(base, t)
    assert np.array_equal(full, onboard.predicted_field_orbital(dict(base, **{"onboard.field_degree": 13}), t))
    dip = onboard.predicted_field_orbital(dict(base, **{"onboard.field_degree": 1}), t)
    assert 1e-6 < np.max(np.linalg.norm(full - dip, axis=1)) < 2e-5    # 1..20 uT of higher harmonics


def test_no_rotation_keeps_the_earth_fixed_axes_inertial(tle):
    p = real_world(scenario_params("default"), tle, **{"onboard.orbit_model": "tle",
                                                       "onboard.field_model": "igrf14",
                                                       "earth.rotation": False})
    t = np.array([0.0, 500.0, 1000.0, 1500.0])
    r, v = tle_state_gcrs(tle, Epoch.from_iso(EPOCH), t)
    years = Epoch.from_iso(EPOCH).decimal_year(t)
    b = field_earth_fixed_T(r, years, "igrf14")
    assert np.allclose(onboard.predicted_field_eci(p, t, r), b, rtol=0, atol=1e-15)


def test_bad_onboard_input_is_one_line():
    p = dict(scenario_params("default"), **{"onboard.orbit_model": "tle"})
    msg = onboard.check_onboard_parameters(p)
    assert msg and "onboard.tle_line1/2" in msg and "\n" not in msg
    q = dict(p, **{"onboard.tle_line1": "1 garbage", "onboard.tle_line2": "2 garbage"})
    assert "TLE line 1" in onboard.check_onboard_parameters(q)
    far = make_sso_tle("2025-12-01T00:00:00Z", 665e3, 10.5)
    q = dict(p, **{"onboard.tle_line1": far.line1, "onboard.tle_line2": far.line2})
    assert "days" in onboard.check_onboard_parameters(q)
    w = dict(scenario_params("default"), **{"onboard.field_model": "wmm2025",
                                            "epoch_utc": "2024-06-01T00:00:00Z"})
    assert "outside the validity of wmm2025" in onboard.check_onboard_parameters(w)
    assert onboard.check_onboard_parameters(scenario_params("default")) is None


def test_a_model_preview_option_without_the_model_preview_is_refused_not_ignored():
    p = scenario_params("default")
    assert p["hold.feed_forward"] == "model_preview"
    assert onboard.check_onboard_parameters(dict(p, **{"hold.model_preview_torques": "facets"})) is None
    for name, value in (("hold.model_preview_torques", "facets"),
                        ("hold.model_preview_before_fit", "held_estimate")):
        for ff in ("instantaneous", "preview"):
            msg = onboard.check_onboard_parameters(dict(p, **{name: value, "hold.feed_forward": ff}))
            assert msg and name in msg and "hold.feed_forward: model_preview" in msg and ff in msg
            assert "\n" not in msg


def test_per_run_designs_are_each_runs_own():
    """AttitudeController with run_parameters: each run's gain table is the one a controller of
    that run alone designs (bit for bit), whichever runs share the batch."""
    from sat_controller.attitude_controller import AttitudeController
    p = dict(scenario_params("default"), **{"run.duration_s": 600.0, "lqr.horizon_orbits": 0.3})
    runs = [onboard.parameters_at_epoch(p, e) for e in ("2026-03-20T12:00:00Z", "2026-04-02T03:00:00Z",
                                                        "2026-03-20T12:00:00Z")]
    batch = AttitudeController(p, 3, run_parameters=runs)
    assert batch.hold.table.shape[0] == 2 and list(batch.hold.group) == [0, 1, 0]
    alone = AttitudeController(p, 1, run_parameters=[runs[1]])
    assert np.array_equal(batch.hold.table[1], alone.hold.table[0])
    assert np.array_equal(batch.hold.adjoint_M[1], alone.hold.adjoint_M[0])
    B = np.tile([2e-5, -1e-5, 3e-5], (3, 1))
    x = np.tile([0.01, -0.02, 0.03, 1e-4, 2e-4, -1e-4], (3, 1))
    m = batch.hold.dipole(B, x, np.zeros(3), 333.0)
    assert np.array_equal(m[1:2], alone.hold.dipole(B[:1], x[:1], np.zeros(1), 333.0))
    assert not np.allclose(m[0], m[1])          # another epoch, another field sweep
    # the scenario's own epoch as a run parameter is the unparameterised design
    plain = AttitudeController(p, 1)
    assert np.array_equal(batch.hold.table[0], plain.hold.table)


def test_parameters_at_epoch_continue_the_analytic_models():
    """The papers' on-board orbit and dipole from a later epoch are those of the scenario's
    epoch at t + offset (to rounding)."""
    p = scenario_params("default")
    q = onboard.parameters_at_epoch(p, "2026-03-21T01:23:20Z")        # + 48200 s
    t = np.arange(0.0, 3000.0, 100.0)
    assert np.allclose(onboard.predicted_field_orbital(q, t),
                       onboard.predicted_field_orbital(p, t + 48200.0), rtol=0, atol=1e-14)
    assert np.allclose(onboard.predicted_orbit_eci(q, t)[0],
                       onboard.predicted_orbit_eci(p, t + 48200.0)[0], rtol=0, atol=1e-3)
