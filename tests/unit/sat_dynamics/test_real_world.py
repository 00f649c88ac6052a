"""The real-world trajectory providers (sat_dynamics.real_world) and the faceted torques of the
environment, each against the core function it wires, composed by hand in the test (frames,
times, geodetic coordinates, flow and Sun geometry written out here, not through the provider)."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from satsim_testing import scenario_params
from sat_common.parameters import ParameterError
from sat_dynamics import trajectory as TR
from sat_dynamics.atmosphere import SpaceWeather, density_kg_m3, geodetic_from_ecef
from sat_dynamics.constants import EARTH_ROTATION_RAD_S
from sat_dynamics.environment import EnvironmentModel
from sat_dynamics.facets import aerodynamic_force_torque, solar_force_torque, solar_pressure_N_m2
from sat_dynamics.geomagnetic import field_earth_fixed_T
from sat_dynamics.geometry import default_papers_geometry
from sat_dynamics.orbits import (Tle, elements_to_state, propagate_numerical, state_to_elements,
                                 tle_state_gcrs)
from sat_dynamics.plant import build_plant, duration_s
from sat_dynamics.sun import illuminated_fraction, sun_position_gcrs_m
from sat_dynamics.timescales import Epoch

T_NODES = np.arange(0.0, 3000.0, 10.0)
NO_SPREAD = [("aerodynamic.spread_distribution", "none"), ("solar.spread_distribution", "none")]


@pytest.fixture(scope="module")
def real():
    p = scenario_params("realistic", NO_SPREAD + [("run.duration_s", 600.0)])
    return p, Epoch.from_iso(p["epoch_utc"])


def orbit(p):
    return TR.provider(p, "orbit")(p, p["epoch_utc"], T_NODES)


def test_tle_provider_is_sgp4_in_gcrs(real):
    p, ep = real
    r, v = orbit(p)
    r_ref, v_ref = tle_state_gcrs(Tle.parse(p["orbit.tle_line1"], p["orbit.tle_line2"]), ep, T_NODES)
    assert np.array_equal(r, r_ref) and np.array_equal(v, v_ref)
    assert np.all(np.abs(np.linalg.norm(r, axis=1) - 7043e3) < 30e3)


def test_run_orbits_count_the_tle_mean_motion(real):
    p, _ = real
    q = dict(p, **{"run.duration_s": 0.0, "run.orbits": 2.0})
    period = 86400.0 / 14.67851461                      # the TLE's mean motion, rev/day
    assert duration_s(q) == pytest.approx(2 * period, rel=1e-9)
    # the circular mean elements' period would be 2 pi / n of mean_motion_deg_s
    assert abs(duration_s(q) - 2 * 360.0 / p["orbit.mean_motion_deg_s"]) > 1e-3


def test_igrf_provider_is_the_model_at_the_itrs_position_rotated_back(real):
    p, ep = real
    r, _ = orbit(p)
    b = TR.provider(p, "field")(p, p["epoch_utc"], T_NODES, r)
    c = ep.gcrs_to_itrs(T_NODES, 0.0)
    year = ep.decimal_year(T_NODES)
    b_itrs = field_earth_fixed_T(np.einsum("mij,mj->mi", c, r), year, "igrf14")
    b_ref = np.einsum("mji,mj->mi", c, b_itrs)          # C^T B
    assert np.abs(b - b_ref).max() < 1e-18
    assert 1.5e-5 < np.linalg.norm(b, axis=1).min() and np.linalg.norm(b, axis=1).max() < 5.5e-5


def test_wmm_and_degree_select_the_model(real):
    p, ep = real
    r, _ = orbit(p)
    q = dict(p, **{"field.model": "wmm2025", "field.degree": 1})
    b = TR.provider(q, "field")(q, q["epoch_utc"], T_NODES, r)
    c = ep.gcrs_to_itrs(T_NODES, 0.0)
    b_ref = np.einsum("mji,mj->mi", c, field_earth_fixed_T(np.einsum("mij,mj->mi", c, r),
                                                          ep.decimal_year(T_NODES), "wmm2025", 1))
    assert np.abs(b - b_ref).max() < 1e-18


def test_earth_rotation_false_is_itrs_equal_gcrs(real):
    p, ep = real
    q = dict(p, **{"earth.rotation": False, "earth.rotation_angle_at_epoch_deg": 0.0})
    r, _ = orbit(q)
    b = TR.provider(q, "field")(q, q["epoch_utc"], T_NODES, r)
    b_ref = field_earth_fixed_T(r, ep.decimal_year(T_NODES), "igrf14")   # no rotation at all
    assert np.abs(b - b_ref).max() < 1e-18
    rho = TR.provider(q, "density")(q, q["epoch_utc"], T_NODES[:20], r[:20])
    lat, lon, h = geodetic_from_ecef(r[:20])
    dates = np.array([np.datetime64(d.replace(tzinfo=None), "ns") for d in ep.datetime_utc(T_NODES[:20])])
    ref = density_kg_m3(dates, np.degrees(lat), np.degrees(lon), h / 1e3, SpaceWeather.preset("moderate"))
    assert np.allclose(rho, ref, rtol=1e-12, atol=0)
    # and the launcher refuses a typed angle with a real field model and no rotation
    with pytest.raises(ParameterError, match="ITRS = GCRS"):
        scenario_params("realistic", [("earth.rotation", False),
                                      ("earth.rotation_angle_at_epoch_deg", 10.0)])


def test_nrlmsis_provider_is_pymsis_at_the_geodetic_position(real):
    p, ep = real
    r, _ = orbit(p)
    t = T_NODES[:40]
    rho = TR.provider(p, "density")(p, p["epoch_utc"], t, r[:40])
    c = ep.gcrs_to_itrs(t, 0.0)
    lat, lon, h = geodetic_from_ecef(np.einsum("mij,mj->mi", c, r[:40]))
    dates = np.array([np.datetime64(d.replace(tzinfo=None), "ns") for d in ep.datetime_utc(t)])
    ref = density_kg_m3(dates, np.degrees(lat), np.degrees(lon), h / 1e3, SpaceWeather(140.0, 140.0, 15.0))
    assert np.allclose(rho, ref, rtol=1e-12, atol=0)
    assert 1e-15 < rho.min() and rho.max() < 1e-12


def test_conical_shadow_at_a_penumbra_tick_is_the_illuminated_fraction(real):
    p, ep = real
    q = dict(p, **{"run.duration_s": 0.0, "run.orbits": 1.0})
    plant = build_plant(q, [0])
    env = EnvironmentModel.from_parameters(q, plant, [0])
    ticks = np.arange(0.0, plant.orbital_period_s - 20, 1.0)
    sun = sun_position_gcrs_m(*ep.jd_tt(ticks))
    r = np.array([plant.trajectory.state(t)[0][0] for t in ticks])
    nu = illuminated_fraction(r, sun)
    k = int(np.flatnonzero((nu > 0.2) & (nu < 0.8))[0])         # a tick inside the penumbra
    s_unit, sun_m, lit = env._sun(ticks[k], r[k:k + 1])
    assert np.allclose(sun_m[0], sun[k], rtol=1e-10)             # the table's Sun at the tick
    assert lit[0] == pytest.approx(nu[k], abs=1e-6)
    assert lit[0] == illuminated_fraction(r[k:k + 1], sun_m)[0]


def test_facet_torques_in_the_environment_are_the_facet_model(real):
    p, ep = real
    plant = build_plant(p, [0])
    env = EnvironmentModel.from_parameters(p, plant, [0])
    t = 123.0
    r, v = plant.trajectory.state(t)
    q = Rotation.from_euler("xyz", [20.0, -35.0, 70.0], degrees=True).as_quat()[None]
    out = env.evaluate(t, r, q)
    R = Rotation.from_quat(q[0]).as_matrix()                     # body -> GCRS
    w = np.array([0.0, 0.0, EARTH_ROTATION_RAD_S])
    flow_body = R.T @ (v[0] - np.cross(w, r[0]))
    rho = plant.trajectory.density(t)
    geo = default_papers_geometry()
    aero, _ = aerodynamic_force_torque(geo, flow_body[None], rho)
    assert np.allclose(out["aerodynamic"], aero, rtol=1e-12, atol=0)
    to_sun = sun_position_gcrs_m(*ep.jd_tt(t)) - r[0]
    d = np.linalg.norm(to_sun)
    nu = illuminated_fraction(r, plant.trajectory.sun_eci(t))
    solar, _ = solar_force_torque(geo, (R.T @ to_sun / d)[None], solar_pressure_N_m2(d, nu))
    assert np.allclose(out["solar_pressure"], solar, rtol=1e-8, atol=0)
    assert np.abs(out["aerodynamic"]).max() > 1e-9 and np.abs(out["solar_pressure"]).max() > 1e-9


def test_facet_torques_carry_the_table2_spreads():
    p = scenario_params("realistic", [("run.duration_s", 300.0)])
    plant = build_plant(p, [3, 4])
    env = EnvironmentModel.from_parameters(p, plant, [3, 4])
    assert np.all(np.abs(env.aero_moment - 1.0) <= 0.2) and np.any(env.aero_moment != 1.0)
    r, v = plant.trajectory.state(50.0)
    q = np.tile([0.0, 0.0, 0.0, 1.0], (2, 1))
    out = env.evaluate(50.0, r, q)
    env.aero_moment = np.ones((2, 3))
    plain = env.evaluate(50.0, r, q)["aerodynamic"]
    assert np.array_equal(out["aerodynamic"], env_scale(plain, p, [3, 4]))


def env_scale(torque, p, seeds):
    from sat_common.random_streams import bounded_draw, stream_rng
    rows = []
    for s in seeds:
        rng = stream_rng(s, "environment.plant")
        rows.append(1.0 + bounded_draw(rng, p["aerodynamic.spread_bound"], 3,
                                       p["aerodynamic.spread_distribution"]))
    return np.array(rows) * torque


@pytest.mark.parametrize("form", ["cartesian", "elements"])
def test_state_vector_provider_is_the_numerical_propagation(real, form):
    p, _ = real
    el = [7043.0e3, 0.001, 98.0, 337.5, 90.0, 270.0]
    r0, v0 = elements_to_state(el[0], el[1], *np.radians(el[2:]), p["earth.mu_m3_s2"])
    q = dict(p, **{"orbit.source": "state_vector", "orbit.state_form": form,
                   "orbit.state_gcrs": list(np.concatenate([r0, v0])), "orbit.state_elements": el,
                   "orbit.zonal_degree": 4})
    r, v = TR.provider(q, "orbit")(q, q["epoch_utc"], T_NODES)
    r_ref, v_ref = propagate_numerical(r0, v0, T_NODES, p["earth.mu_m3_s2"], zonal_degree=4, rtol=1e-11)
    assert np.abs(r - r_ref).max() < 1e-6 and np.abs(v - v_ref).max() < 1e-9
    a = state_to_elements(r0, v0, p["earth.mu_m3_s2"])[0]
    assert TR.orbital_period_s(q) == pytest.approx(2 * math.pi * math.sqrt(a ** 3 / p["earth.mu_m3_s2"]))


def test_rotation_angle_from_the_epoch():
    # not typed in realistic.yaml: the GMST of the epoch (erfa.gmst06), 358.034161 deg
    assert scenario_params("realistic")["earth.rotation_angle_at_epoch_deg"] == pytest.approx(358.034161, abs=1e-6)
    # typed as in the papers' scenarios: kept as typed (bit-identity), checked to 0.01 deg
    assert scenario_params("default")["earth.rotation_angle_at_epoch_deg"] == 358.0342
    with pytest.raises(ParameterError, match="inconsistent with the epoch"):
        scenario_params("default", [("earth.rotation_angle_at_epoch_deg", 357.698277)])  # ERA
    # reference_bdot: no Earth rotation, the Earth-fixed frame aligned with ECI (angle 0), the
    # epoch's GMST (100.12 deg) does not apply
    assert scenario_params("reference_bdot")["earth.rotation_angle_at_epoch_deg"] == 0.0


def test_real_sources_need_the_table_mode():
    with pytest.raises(ParameterError, match="needs trajectory.mode: table"):
        scenario_params("default", [("field.model", "igrf14")])
    with pytest.raises(ParameterError, match="needs trajectory.mode: table"):
        scenario_params("default", [("atmosphere.model", "nrlmsis")])


def test_on_board_stand_in_of_a_real_field_is_the_tilted_dipole(real):
    """The analytic field model of igrf14 (the plant's row, the controller's on-board prediction)
    is the IGRF-2020 tilted dipole, not the frozen field; along the realistic orbit it stays
    within the higher harmonics' distance of the IGRF-14 truth (< 20 uT, < 40 deg)."""
    from sat_dynamics.analytic_models import field_model
    from sat_dynamics.environment import dipole_field_eci
    p, _ = real
    assert field_model(p) == field_model(dict(p, **{"field.model": "igrf2020_dipole"}))
    plant = build_plant(p, [0])
    fm = field_model(p)
    for t in np.arange(0.0, 600.0, 30.0):
        r, _ = plant.trajectory.state(t)
        b = plant.trajectory.field_eci(t)[0]
        bd = dipole_field_eci(fm.row()[None], t, r, fm.r_ref_m, fm.mode)[0]
        assert np.linalg.norm(b - bd) < 20e-6
        assert np.degrees(np.arccos(b @ bd / np.linalg.norm(b) / np.linalg.norm(bd))) < 40.0
