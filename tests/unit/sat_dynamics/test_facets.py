"""Issue 14 item 6: faceted aerodynamic and solar-pressure forces and torques against
hand-computed plates, validation of the scenario lists, and the papers' box-and-wings geometry."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sat_dynamics.facets import AU_M, aerodynamic_force_torque, solar_force_torque, solar_pressure_N_m2
from sat_dynamics.geometry import PARAMETER_KEYS, Facets, default_papers_geometry

RHO, SPEED, P = 2.0e-13, 7518.0, 4.56e-6
Q = 0.5 * RHO * SPEED ** 2


def plate(normal, center, area=0.5, spec=0.0, diff=0.0, cd=2.2):
    return Facets.from_lists([area], list(normal), list(center), [spec], [diff], [cd])


def aero(f, v):
    t, F = aerodynamic_force_torque(f, np.array([v], dtype=float), RHO)
    return t[0], F[0]


def srp(f, s, p=P):
    t, F = solar_force_torque(f, np.array([s], dtype=float), p)
    return t[0], F[0]


# ---- aerodynamics ----------------------------------------------------------------------------
def test_aero_plate_facing_the_flow():
    # the spacecraft moves along +x relative to the air: the +x plate is in the ram
    t, F = aero(plate([1, 0, 0], [0.0, 0.0, 0.3]), [SPEED, 0, 0])
    f_hand = -Q * 2.2 * 0.5 * 1.0                # along -x
    np.testing.assert_allclose(F, [f_hand, 0, 0], rtol=1e-14)
    # r x F = (0, 0, 0.3) x (f, 0, 0) = (0, 0.3 f, 0)
    np.testing.assert_allclose(t, [0, 0.3 * f_hand, 0], rtol=1e-14, atol=1e-30)


def test_aero_plate_at_60_degrees_and_facing_away():
    n = [math.cos(math.radians(60)), math.sin(math.radians(60)), 0.0]
    t, F = aero(plate(n, [0.1, 0.2, 0.0]), [SPEED, 0, 0])
    f_hand = -Q * 2.2 * 0.5 * 0.5                # cos 60 = 1/2, force along -v
    np.testing.assert_allclose(F, [f_hand, 0, 0], rtol=1e-12)
    np.testing.assert_allclose(t, [0, 0, -0.2 * f_hand], rtol=1e-12)
    t, F = aero(plate([-1, 0, 0], [0.0, 0.0, 0.3]), [SPEED, 0, 0])     # wake side
    assert np.all(F == 0.0) and np.all(t == 0.0)
    t, F = aero(plate([0, 1, 0], [0.0, 0.0, 0.3]), [SPEED, 0, 0])      # edge-on
    assert np.all(F == 0.0) and np.all(t == 0.0)


def test_aero_symmetric_plates_cancel_and_normal_lever_gives_no_torque():
    f = Facets.from_lists([0.4, 0.4], [1, 0, 0, 1, 0, 0], [0.5, 0.3, 0.0, 0.5, -0.3, 0.0],
                          [0, 0], [0, 0], [2.2, 2.2])
    t, F = aero(f, [SPEED, 0, 0])
    np.testing.assert_allclose(F, [-2 * Q * 2.2 * 0.4, 0, 0], rtol=1e-14)
    assert np.max(np.abs(t)) < 1e-25
    t, F = aero(plate([1, 0, 0], [0.7, 0.0, 0.0]), [SPEED, 0, 0])
    assert np.max(np.abs(t)) < 1e-25 and F[0] < 0


def test_aero_zero_speed_gives_zero():
    t, F = aero(plate([1, 0, 0], [0.0, 0.0, 0.3]), [0.0, 0.0, 0.0])
    assert np.all(F == 0.0) and np.all(t == 0.0)


# ---- solar pressure --------------------------------------------------------------------------
def test_srp_absorbing_plate_pushes_along_minus_s():
    s = np.array([math.cos(math.radians(30)), 0.0, math.sin(math.radians(30))])   # 60 deg off +z
    t, F = srp(plate([0, 0, 1], [0.2, 0.0, 0.0], area=0.8), s)
    cos = 0.5
    np.testing.assert_allclose(F, -P * 0.8 * cos * s, rtol=1e-12)
    np.testing.assert_allclose(t, np.cross([0.2, 0, 0], -P * 0.8 * cos * s), rtol=1e-12, atol=1e-25)


def test_srp_specular_plate_pushes_along_minus_n():
    s = np.array([math.cos(math.radians(30)), 0.0, math.sin(math.radians(30))])
    t, F = srp(plate([0, 0, 1], [0.0, 0.4, 0.0], area=0.8, spec=1.0), s)
    f_hand = -2.0 * P * 0.8 * 0.5 ** 2           # -2 P A cos^2 n
    np.testing.assert_allclose(F, [0, 0, f_hand], rtol=1e-12, atol=1e-25)
    np.testing.assert_allclose(t, [0.4 * f_hand, 0, 0], rtol=1e-12, atol=1e-25)


def test_srp_facing_sun_diffuse_mix_and_facing_away():
    # cos = 1: F = -P A [(1 - rs) s + 2 (rs + rd/3) n] with s = n
    rs, rd = 0.3, 0.45
    t, F = srp(plate([0, 1, 0], [0.0, 0.0, -0.25], area=1.2, spec=rs, diff=rd), [0, 1, 0])
    f_hand = -P * 1.2 * ((1 - rs) + 2 * (rs + rd / 3))
    np.testing.assert_allclose(F, [0, f_hand, 0], rtol=1e-12)
    np.testing.assert_allclose(t, [0.25 * f_hand, 0, 0], rtol=1e-12)
    # at 60 deg with the same mix: components along s and n by hand
    s = np.array([0.0, 0.5, math.sqrt(3) / 2])
    t, F = srp(plate([0, 1, 0], [0.0, 0.0, -0.25], area=1.2, spec=rs, diff=rd), s)
    hand = -P * 1.2 * 0.5 * ((1 - rs) * s + 2 * (rs * 0.5 + rd / 3) * np.array([0, 1, 0]))
    np.testing.assert_allclose(F, hand, rtol=1e-12)
    t, F = srp(plate([0, -1, 0], [0.0, 0.0, -0.25]), [0, 1, 0])
    assert np.all(F == 0.0) and np.all(t == 0.0)


def test_srp_pressure_distance_and_lit_fraction():
    assert solar_pressure_N_m2(AU_M) == pytest.approx(4.56e-6, rel=1e-15)
    assert solar_pressure_N_m2(2 * AU_M, 0.5) == pytest.approx(4.56e-6 / 8, rel=1e-15)
    t, F = srp(plate([0, 0, 1], [0.1, 0, 0]), [0, 0, 1], 0.0)          # umbra
    assert np.all(F == 0.0) and np.all(t == 0.0)


def test_srp_symmetric_plates_cancel():
    f = Facets.from_lists([0.4, 0.4], [0, 0, 1, 0, 0, 1], [0.6, 0, 0, -0.6, 0, 0],
                          [0.2, 0.2], [0.3, 0.3], [2.2, 2.2])
    t, F = srp(f, [0, 0, 1])
    assert np.max(np.abs(t)) < 1e-25
    np.testing.assert_allclose(F, [0, 0, -2 * P * 0.4 * (0.8 + 2 * (0.2 + 0.1))], rtol=1e-12)


def test_rotating_body_and_flow_together_rotates_force_and_torque():
    f = default_papers_geometry()
    rng = np.random.default_rng(5)
    v = rng.normal(size=(50, 3)) * 5000.0
    s = rng.normal(size=(50, 3))
    s /= np.linalg.norm(s, axis=1)[:, None]
    R = Rotation.random(random_state=11)
    # rotating the facets by R and the inputs by R must give R (outputs)
    rot = Facets.from_lists(f.areas_m2, R.apply(f.normals).ravel(), R.apply(f.centers_m).ravel(),
                            f.specular, f.diffuse, f.drag_coefficient)
    for fn, x, y in ((aerodynamic_force_torque, v, RHO), (solar_force_torque, s, P)):
        t0, F0 = fn(f, x, y)
        t1, F1 = fn(rot, R.apply(x), y)
        np.testing.assert_allclose(F1, R.apply(F0), rtol=1e-9, atol=1e-20)
        np.testing.assert_allclose(t1, R.apply(t0), rtol=1e-9, atol=1e-20)


def test_vectorised_over_runs_equals_one_at_a_time():
    f = default_papers_geometry()
    rng = np.random.default_rng(3)
    v = rng.normal(size=(20, 3)) * 7000.0
    rho = rng.uniform(1e-14, 1e-12, 20)
    t, F = aerodynamic_force_torque(f, v, rho)
    for k in range(20):
        tk, Fk = aerodynamic_force_torque(f, v[k], rho[k])
        np.testing.assert_array_equal(tk[0], t[k])
        np.testing.assert_array_equal(Fk[0], F[k])


# ---- validation ------------------------------------------------------------------------------
GOOD = dict(areas_m2=[0.5, 0.5], normals=[1, 0, 0, 0, 1, 0], centers_m=[0, 0, 0.1, 0, 0, 0.1],
            specular=[0.1, 0.1], diffuse=[0.2, 0.2], drag_coefficient=[2.2, 2.2])


@pytest.mark.parametrize("change, match", [
    (dict(areas_m2=[0.5, 0.0]), r"geometry.facet_areas_m2: facet 1 has area 0 m\^2"),
    (dict(areas_m2=[-1.0, 0.5]), "facet 0 has area -1"),
    (dict(normals=[1, 0, 0, 0, 1.00001, 0]), "geometry.facet_normals: facet 1 normal .* is not unit"),
    (dict(normals=[1, 0, 0, 0, 1, 0, 0, 0, 1]), "facet_normals: 3 facets, but geometry.facet_areas_m2 has 2"),
    (dict(normals=[1, 0, 0, 0, 1]), "5 numbers, not 3 per facet"),
    (dict(centers_m=[0, 0, 0.1]), "facet_centers_m: 1 facets"),
    (dict(specular=[0.1, 1.2]), "geometry.facet_specular: facet 1 coefficient 1.2 outside"),
    (dict(diffuse=[-0.1, 0.2]), "geometry.facet_diffuse: facet 0 coefficient -0.1 outside"),
    (dict(specular=[0.6, 0.1], diffuse=[0.5, 0.2]), r"facet 0 has 0.6 \+ 0.5 > 1"),
    (dict(drag_coefficient=[2.2, -1.0]), "facet 1 has Cd -1"),
    (dict(drag_coefficient=[2.2]), "facet_drag_coefficient: 1 facets"),
    (dict(areas_m2=[0.5, float("nan")]), "non-finite value at facet 1"),
    (dict(areas_m2=["a", 1]), "not a list of numbers"),
    (dict(areas_m2=[], normals=[], centers_m=[], specular=[], diffuse=[], drag_coefficient=[]), "no facets"),
])
def test_validation_one_line_messages(change, match):
    with pytest.raises(ValueError, match=match) as e:
        Facets.from_lists(**{**GOOD, **change})
    assert "\n" not in str(e.value)


def test_parameters_round_trip_and_missing_key():
    f = default_papers_geometry()
    p = f.to_parameters()
    assert set(p) == set(PARAMETER_KEYS)
    g = Facets.from_parameters(p)
    for name in ("areas_m2", "normals", "centers_m", "specular", "diffuse", "drag_coefficient"):
        np.testing.assert_array_equal(getattr(g, name), getattr(f, name))
    del p["geometry.facet_diffuse"]
    with pytest.raises(ValueError, match="geometry.facet_diffuse: missing"):
        Facets.from_parameters(p)


# ---- the papers' geometry ---------------------------------------------------------------------
def test_default_geometry_consistent_with_paper_inertia_and_area():
    f, d = default_papers_geometry(details=True)
    m, (a, b, c) = d["box_mass_kg"], d["box_edges_m"]
    mw, span = d["wing_mass_kg"], d["wing_span_m"]
    assert b * c == pytest.approx(0.580, rel=1e-12)                  # ram face = A_k
    # inertia about the box centre by hand: homogeneous box + two thin wings (parallel axes)
    yc, zc = b / 2 + span / 2, c / 2
    ix = m * (b * b + c * c) / 12 + 2 * mw * (span ** 2 / 12 + yc ** 2 + zc ** 2)
    iy = m * (a * a + c * c) / 12 + 2 * mw * (a * a / 12 + zc ** 2)
    iz = m * (a * a + b * b) / 12 + 2 * mw * ((a * a + span ** 2) / 12 + yc ** 2)
    np.testing.assert_allclose([ix, iy, iz], [14.151, 15.200, 12.454], rtol=1e-9)
    assert f.n_facets == 10
    np.testing.assert_allclose(np.linalg.norm(f.normals, axis=1), 1.0, rtol=0, atol=1e-15)
    assert d["wing_mass_kg"] == pytest.approx(1.5 * a * span)


def orbital_hold_series(n=720, decl_deg=0.0, ltan_h=10.5):
    """Independent hold geometry: circular orbit r = 7043 km, i = 98 deg, node at ltan_h local
    time, Sun in the equator plane shifted by decl; body axes x along v, y along h, z radial."""
    r, inc = 7043.0e3, math.radians(98.0)
    om = math.radians((ltan_h - 12.0) * 15.0)
    u = np.linspace(0, 2 * math.pi, n, endpoint=False)
    node = np.array([math.cos(om), math.sin(om), 0.0])
    perp = np.array([-math.sin(om) * math.cos(inc), math.cos(om) * math.cos(inc), math.sin(inc)])
    rh = np.outer(np.cos(u), node) + np.outer(np.sin(u), perp)
    vh = -np.outer(np.sin(u), node) + np.outer(np.cos(u), perp)
    hh = np.cross(rh, vh)
    sun = np.array([math.cos(math.radians(decl_deg)), 0.0, math.sin(math.radians(decl_deg))])
    v_rel = 7518.0 * vh - np.cross([0, 0, 7.2921150e-5], r * rh)
    to_body = lambda x: np.stack([np.sum(x * vh, 1), np.sum(x * hh, 1), np.sum(x * rh, 1)], 1)
    along = r * rh @ sun
    lit = np.where((along < 0) & (np.linalg.norm(r * rh - along[:, None] * sun, axis=1) < 6371e3), 0.0, 1.0)
    return to_body(v_rel), to_body(np.broadcast_to(sun, rh.shape)), lit


def test_default_geometry_torques_of_the_order_of_table_1():
    f = default_papers_geometry()
    t1_aero = np.array([2.3e-7, 2.4e-7, 1.9e-8]) * 9.80665
    t1_solar = np.array([5.1e-7, 5.2e-7, 3.5e-8]) * 9.80665
    peak_a, peak_s = np.zeros(3), np.zeros(3)
    for decl in (-23.44, 0.0, 23.44):
        vb, sb, lit = orbital_hold_series(decl_deg=decl)
        ta, _ = aerodynamic_force_torque(f, vb, RHO)
        ts, _ = solar_force_torque(f, sb, P * lit)
        peak_a = np.maximum(peak_a, np.abs(ta).max(0))
        peak_s = np.maximum(peak_s, np.abs(ts).max(0))
    print("aero/Table1", peak_a / t1_aero, "solar/Table1", peak_s / t1_solar)
    # pitch and yaw drag torques and all three solar torques within a factor 3 of Table 1; roll
    # drag is structurally small (flow along x in the hold; only co-rotation gives a y flow)
    assert np.all((peak_a[1:] / t1_aero[1:] > 1 / 3) & (peak_a[1:] / t1_aero[1:] < 3))
    assert np.all((peak_s / t1_solar > 1 / 3) & (peak_s / t1_solar < 3))
    assert 0.01 < peak_a[0] / t1_aero[0] < 0.1
