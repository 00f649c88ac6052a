"""WGS-84 targets and strips (stereo_planner.ellipsoid) against ERFA (gd2gc/gc2gd) and pyproj's
geodesic; the ray-ellipsoid intersection against points constructed on the ellipsoid."""
import math

import erfa
import numpy as np
import pytest
from pyproj import Geod

from stereo_planner.ellipsoid import (GroundStrip, TargetError, ecef_to_geodetic, geodesic_direct,
                                      geodesic_inverse, geodetic_to_ecef, ray_ellipsoid_intersection)
from stereo_planner.errors import StereoInputError

GEOD = Geod(ellps="WGS84")


def _erfa_ecef(lat, lon, h):
    return np.array([erfa.gd2gc(1, lo, la, hh) for la, lo, hh in zip(lat, lon, h)])


def test_geodetic_to_ecef_and_back_agree_with_erfa():
    rng = np.random.default_rng(17)
    lat = rng.uniform(-math.pi / 2, math.pi / 2, 300)
    lon = rng.uniform(-math.pi, math.pi, 300)
    h = rng.uniform(-500.0, 9000.0, 300)
    r = geodetic_to_ecef(lat, lon, h)
    np.testing.assert_allclose(r, _erfa_ecef(lat, lon, h), atol=1e-6)
    la, lo, hh = ecef_to_geodetic(r)
    ref = [erfa.gc2gd(1, x) for x in r]
    np.testing.assert_allclose(la, [p[1] for p in ref], atol=1e-12)
    np.testing.assert_allclose(lo, [p[0] for p in ref], atol=1e-12)
    np.testing.assert_allclose(hh, [p[2] for p in ref], atol=1e-6)


def test_geodetic_and_geocentric_latitude_differ_by_0_19_deg_at_45():
    # the figure: 0.19 deg (about 21 km) at 45 deg
    r = geodetic_to_ecef([math.radians(45.0)], [0.0], [0.0])[0]
    geocentric = math.degrees(math.atan2(r[2], math.hypot(r[0], r[1])))
    assert 45.0 - geocentric == pytest.approx(0.1924, abs=1e-3)


@pytest.mark.parametrize("lat, az", [(0.0, 90.0), (30.0, 190.0), (45.0, 45.0), (60.0, 170.0),
                                     (-45.0, 300.0), (80.0, 10.0)])
def test_geodesic_direct_agrees_with_pyproj(lat, az):
    s = np.linspace(-400e3, 400e3, 81)
    la, lo, a2 = geodesic_direct(math.radians(lat), math.radians(20.0), math.radians(az), s)
    lon_ref, lat_ref, baz = GEOD.fwd(np.full(s.size, 20.0), np.full(s.size, lat),
                                     np.full(s.size, az), s)
    p = geodetic_to_ecef(la, lo, np.zeros(s.size))
    q = geodetic_to_ecef(np.radians(lat_ref), np.radians(lon_ref), np.zeros(s.size))
    assert np.max(np.linalg.norm(p - q, axis=1)) < 1e-3          # sub-millimetre
    fwd_az_ref = (np.asarray(baz) + 180.0) % 360.0
    diff = (np.degrees(a2) - fwd_az_ref + 180.0) % 360.0 - 180.0
    assert np.max(np.abs(diff)) < 1e-8


def test_geodesic_inverse_agrees_with_pyproj():
    lat1, lon1, lat2, lon2 = 44.0, 9.0, 47.5, 7.2
    d, a1, a2 = geodesic_inverse(*np.radians([lat1, lon1, lat2, lon2]))
    fa, ba, dist = GEOD.inv(lon1, lat1, lon2, lat2)
    assert d == pytest.approx(dist, abs=1e-4)
    assert math.degrees(a1) == pytest.approx(fa, abs=1e-9)
    assert abs((math.degrees(a2) - ba) % 360.0 - 180.0) < 1e-9


def test_strip_lines_are_symmetric_geodesic_points_100_m_apart():
    strip = GroundStrip.from_degrees(45.0, 10.0, 190.0, 550e3, height_m=300.0)
    assert strip.n_lines == 5500
    off = strip.line_offsets_m()
    np.testing.assert_allclose(off + off[::-1], 0.0, atol=1e-9)
    np.testing.assert_allclose(np.diff(off), 100.0)
    lat, lon = strip.line_geodetic()
    lon_ref, lat_ref, _ = GEOD.fwd(np.full(off.size, 10.0), np.full(off.size, 45.0),
                                   np.full(off.size, 190.0), off)
    g = strip.line_centres_ecef()
    ref = _erfa_ecef(np.radians(lat_ref), np.radians(lon_ref), np.full(off.size, 300.0))
    assert np.max(np.linalg.norm(g - ref, axis=1)) < 1e-3


def test_strip_from_ends_is_the_geodesic_between_them():
    ends = np.radians([44.0, 9.0, 47.5, 7.2])
    strip = GroundStrip.from_ends(*ends)
    fa, ba, dist = GEOD.inv(9.0, 44.0, 7.2, 47.5)
    assert strip.length_m == pytest.approx(dist, abs=1e-3)
    lat, lon = strip.ends_geodetic()
    p = geodetic_to_ecef(lat, lon, [0.0, 0.0])
    q = geodetic_to_ecef(ends[[0, 2]], ends[[1, 3]], [0.0, 0.0])
    assert np.max(np.linalg.norm(p - q, axis=1)) < 1e-3
    lon_m, lat_m, _ = GEOD.fwd(9.0, 44.0, fa, dist / 2.0)
    assert math.degrees(strip.latitude_rad) == pytest.approx(lat_m, abs=1e-9)
    assert math.degrees(strip.longitude_rad) == pytest.approx(lon_m, abs=1e-9)


@pytest.mark.parametrize("kwargs, text", [
    (dict(latitude_deg=90.5), "latitude = 90.5 deg outside [-90, 90]"),
    (dict(latitude_deg=-91.0), "latitude = -91 deg outside [-90, 90]"),
    (dict(longitude_deg=360.0), "longitude = 360 deg outside [-180, 360)"),
    (dict(longitude_deg=-180.5), "longitude = -180.5 deg outside [-180, 360)"),
    (dict(latitude_deg=float("nan")), "latitude must be finite"),
    (dict(length_m=200.0), "strip length must be >= 300 m"),
    (dict(height_m=12000.0), "height = 12000 m outside [-500, 9000]"),
    (dict(azimuth_deg="north"), "azimuth must be a number"),
    (dict(latitude_deg=90.0), "pole"),
])
def test_bad_targets_raise_one_line_target_errors(kwargs, text):
    args = dict(latitude_deg=45.0, longitude_deg=10.0, azimuth_deg=0.0, length_m=100e3)
    args.update(kwargs)
    with pytest.raises(TargetError) as exc:
        GroundStrip.from_degrees(**args)
    assert text in str(exc.value)
    assert "\n" not in str(exc.value)
    assert isinstance(exc.value, StereoInputError)


def test_longitudes_up_to_360_are_accepted_and_azimuth_wraps():
    s = GroundStrip.from_degrees(10.0, 359.9, -90.0, 1e3)
    assert math.degrees(s.azimuth_rad) == pytest.approx(270.0)
    lat, lon = s.line_geodetic()
    assert np.all(np.abs(np.degrees(lon) + 0.1) < 0.01)


def test_ray_hits_the_point_it_was_aimed_at_on_the_height_surface():
    rng = np.random.default_rng(5)
    lat = rng.uniform(-1.4, 1.4, 200)
    lon = rng.uniform(-math.pi, math.pi, 200)
    h = rng.uniform(0.0, 9000.0, 200)
    g = _erfa_ecef(lat, lon, h)
    d = rng.normal(size=(200, 3))
    up = g / np.linalg.norm(g, axis=1, keepdims=True)
    d -= 1.2 * np.abs(np.sum(d * up, 1, keepdims=True)) * up + 0.5 * up   # pointing down
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    origin = g - 900e3 * d
    # keep rays whose near intersection is g (no earlier crossing: origin above g's horizon)
    hit = ray_ellipsoid_intersection(origin, d, h)
    h_hit = [erfa.gc2gd(1, x)[2] for x in hit]
    np.testing.assert_allclose(h_hit, h, atol=1e-6)
    near = np.linalg.norm(hit - g, axis=1) < 1e-3
    assert near.mean() > 0.9            # the others cross the surface before g (a valid nearer hit)
    assert np.all(np.linalg.norm(hit - origin, axis=1)[~near] < 900e3)


def test_ray_that_misses_the_earth_is_nan():
    hit = ray_ellipsoid_intersection([[7e6, 0.0, 0.0], [7e6, 0.0, 0.0]], [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    assert np.all(np.isnan(hit))


def test_unknown_earth_model_is_an_input_error():
    with pytest.raises(StereoInputError, match="earth_model"):
        GroundStrip.from_degrees(0.0, 0.0, 0.0, 1e3).line_geodetic("flat")
