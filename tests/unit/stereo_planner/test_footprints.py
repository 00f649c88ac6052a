"""GeoJSON footprints and stereo metrics of real pairs (stereo_planner.footprints), checked with
the test's own geometry: corners on the height surface (ERFA gc2gd) at the designed angle from the
boresight, the strip inside each footprint, B/H and the convergence angle from the propagator's
own positions."""
import json
import math

import erfa
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from real_cases import NO_SUN, ephemeris_around, one_day, point_in_ring, strip_near_track, tle_source
from stereo_planner.errors import StereoInputError
from stereo_planner.ellipsoid import GroundStrip
from stereo_planner.footprints import footprints_geojson, image_footprints_itrs, split_at_antimeridian, stereo_metrics
from stereo_planner.real_planner import plan_real_stereo_pair

pytestmark = pytest.mark.filterwarnings("ignore::erfa.ErfaWarning")
FOV = math.radians(2.0)


@pytest.fixture(scope="module")
def plan():
    strip, tc = strip_near_track(one_day(), 45.0, 1.5, 10.0, 200e3, height_m=250.0)
    return plan_real_stereo_pair(strip, ephemeris_around(tle_source(), tc), constraints=NO_SUN)


def test_corners_lie_on_the_surface_at_half_the_field_of_view(plan):
    src = plan.ephemeris.source
    for im, pts in zip(plan.images, image_footprints_itrs(plan, FOV)):
        h = [erfa.gc2gd(1, p)[2] for p in pts]
        np.testing.assert_allclose(h, plan.strip.height_m, atol=1e-3)
        t = np.array([im.t_s[0]] * 2 + [im.t_s[-1]] * 2)
        r, _ = src.state_gcrs(t)
        r_i = np.einsum("kij,kj->ki", src.gcrs_to_itrs(t), r)
        ray = pts - r_i
        ray /= np.linalg.norm(ray, axis=1, keepdims=True)
        q = np.stack([im.q_body_to_gcrs[0]] * 2 + [im.q_body_to_gcrs[-1]] * 2)
        bore = np.einsum("kij,kj->ki", src.gcrs_to_itrs(t),
                         Rotation.from_quat(q).apply([0.0, 0.0, -1.0]))
        ang = np.arccos(np.clip(np.sum(ray * bore, 1), -1.0, 1.0))
        np.testing.assert_allclose(ang, FOV / 2.0, atol=1e-7)


def test_geojson_polygons_are_closed_counter_clockwise_and_contain_the_strip(plan):
    fc = json.loads(footprints_geojson(plan, FOV))
    assert fc["type"] == "FeatureCollection"
    polys = [f for f in fc["features"] if f["geometry"]["type"] == "Polygon"]
    line = [f for f in fc["features"] if f["geometry"]["type"] == "LineString"][0]
    assert [p["properties"]["image"] for p in polys] == [1, 2]
    lat = np.degrees(plan.strip.latitude_rad)
    lon = np.degrees(plan.strip.longitude_rad)
    for p in polys:
        ring = p["geometry"]["coordinates"][0]
        assert len(ring) == 5 and ring[0] == ring[-1]
        x, y = np.array(ring).T
        assert 0.5 * np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]) > 0.0          # RFC 7946
        assert point_in_ring((lon, lat), ring)
        assert p["properties"]["start_utc"].startswith("2026-03-")
        # the strip's first and last line centres are the boresight at the first and last
        # lines: the middles of the footprint's two short edges
        mid = 0.5 * (np.array(ring[:-1]) + np.array(ring[1:]))
        for end in line["geometry"]["coordinates"]:
            assert min(np.hypot(mid[:, 0] - end[0], mid[:, 1] - end[1])) < 2e-3
    # the footprint is about slant range x FOV wide (2 deg at ~750 km: ~26 km)
    pts = image_footprints_itrs(plan, FOV)[0]
    assert 20e3 < np.linalg.norm(pts[0] - pts[1]) < 40e3


def test_stereo_metrics_from_the_propagator(plan):
    met = stereo_metrics(plan, focal_length_m=12.9, pixel_pitch_m=13e-6)
    src = plan.ephemeris.source
    k = plan.images[0].t_s.size // 2
    t = np.array([plan.images[0].t_s[k], plan.images[1].t_s[k]])
    r, _ = src.state_gcrs(t)
    r_i = np.einsum("kij,kj->ki", src.gcrs_to_itrs(t), r)
    g = plan.images[0].ground_itrs_m[k]
    base = np.linalg.norm(r_i[0] - r_i[1])
    assert met["base_m"] == pytest.approx(base, abs=0.1)
    h_sat = np.mean([erfa.gc2gd(1, x)[2] for x in r_i])
    assert met["height_m"] == pytest.approx(h_sat - plan.strip.height_m, abs=0.1)
    a, b = r_i[0] - g, r_i[1] - g
    conv = math.degrees(math.acos(a @ b / np.linalg.norm(a) / np.linalg.norm(b)))
    assert met["convergence_angle_deg"] == pytest.approx(conv, abs=1e-6)
    # near-symmetric pair: B/H ~ 2 tan(convergence / 2) (a few % from the Earth's curvature)
    assert met["base_to_height"] == pytest.approx(2 * math.tan(math.radians(conv) / 2), rel=0.1)
    assert 0.5 < met["base_to_height"] < 1.5
    for im, m in zip(plan.images, met["images"]):
        rng = m["slant_range_m"]
        assert m["gsd_los_m"] == pytest.approx(rng * 13e-6 / 12.9, rel=1e-12)
        assert m["gsd_ground_max_m"] >= m["gsd_los_m"]
        assert 0.6 < m["gsd_los_m"] < 1.2                      # Pleiades-like: ~0.7 m at nadir
    assert met["sun_elevation_deg"] == pytest.approx(math.degrees(plan.sun_elevation_rad))


@pytest.mark.parametrize("kw", [dict(focal_length_m=0.0, pixel_pitch_m=1e-5),
                                dict(focal_length_m=1.0, pixel_pitch_m=-1.0),
                                dict(focal_length_m="long", pixel_pitch_m=1e-5)])
def test_bad_camera_is_an_input_error(plan, kw):
    with pytest.raises(StereoInputError) as exc:
        stereo_metrics(plan, **kw)
    assert "\n" not in str(exc.value)


def test_bad_field_of_view_is_an_input_error(plan):
    for fov in (0.0, math.radians(70.0), float("nan")):
        with pytest.raises(StereoInputError):
            image_footprints_itrs(plan, fov)


# --- the antimeridian (RFC 7946 section 3.1.9): footprints and strips that cross it are cut ------
def _shoelace(ring):
    x, y = np.asarray(ring, dtype=float).T
    return 0.5 * np.sum(x[:-1] * y[1:] - x[1:] * y[:-1])


def test_a_ring_across_the_antimeridian_is_cut_into_two_that_keep_its_area():
    # a square of 0.2 deg centred on 180 deg: half on each side, hand-worked cut at lat 10 / 10.2
    square = [[179.9, 10.0], [-179.9, 10.0], [-179.9, 10.2], [179.9, 10.2]]
    west, east = split_at_antimeridian(square)
    assert west == [[179.9, 10.0], [180.0, 10.0], [180.0, 10.2], [179.9, 10.2], [179.9, 10.0]]
    assert sorted(map(tuple, east[:-1])) == [(-180.0, 10.0), (-180.0, 10.2), (-179.9, 10.0), (-179.9, 10.2)]
    for part in (west, east):
        assert part[0] == part[-1] and _shoelace(part) > 0.0           # closed, counter-clockwise
    assert _shoelace(west) + _shoelace(east) == pytest.approx(0.2 * 0.2, rel=1e-9)
    # a slanted edge: its cut latitude is interpolated (from 179.8,0 to -179.8,0.4: lat 0.2 at 180)
    tri = split_at_antimeridian([[179.8, 0.0], [-179.8, 0.4], [179.8, 0.4]])
    assert [180.0, pytest.approx(0.2)] in tri[0]
    assert split_at_antimeridian([[10.0, 0.0], [11.0, 0.0], [11.0, 1.0]]) == [
        [[10.0, 0.0], [11.0, 0.0], [11.0, 1.0], [10.0, 0.0]]]          # no crossing: untouched


def _track_at_antimeridian(eph):
    """Time, geodetic latitude and track azimuth where the sub-satellite point crosses 180 deg
    (the first crossing below 60 deg latitude), by the test's own root search."""
    from scipy.optimize import brentq
    from stereo_planner.ellipsoid import ecef_to_geodetic, enu_basis
    t = eph.t_nodes_s
    la, lo, _ = ecef_to_geodetic(eph.state_itrs(t)[0])
    k = next(i for i in range(len(t) - 1)
             if abs(lo[i] - lo[i + 1]) > math.pi and abs(la[i]) < math.radians(60))
    f = lambda x: math.remainder(ecef_to_geodetic(eph.state_itrs([x])[0])[1][0] - math.pi, 2 * math.pi)
    tc = brentq(f, t[k], t[k + 1], xtol=1e-6)
    r, v = eph.state_itrs([tc])
    la, lo, _ = ecef_to_geodetic(r)
    e, n, _ = enu_basis(la, lo)
    return tc, math.degrees(la[0]), math.degrees(math.atan2(v[0] @ e[0], v[0] @ n[0]))


def test_a_pair_across_the_antimeridian_has_cut_footprints_and_strip():
    eph = one_day()
    tc, lat, az = _track_at_antimeridian(eph)
    strip = GroundStrip.from_degrees(lat, 179.99, az, 60e3)      # on the track, across 180 deg
    plan = plan_real_stereo_pair(strip, ephemeris_around(tle_source(), tc), constraints=NO_SUN)
    assert plan.feasibility.feasible, plan.feasibility.reason
    fc = json.loads(footprints_geojson(plan, FOV))
    polys = [f for f in fc["features"] if f["properties"].get("image")]
    line = [f for f in fc["features"] if f["properties"].get("role") == "strip"][0]
    assert [p["geometry"]["type"] for p in polys] == ["MultiPolygon", "MultiPolygon"]
    assert line["geometry"]["type"] == "MultiLineString"
    for p, pts in zip(polys, image_footprints_itrs(plan, FOV)):
        rings = [part[0] for part in p["geometry"]["coordinates"]]
        assert len(rings) == 2
        for ring in rings:
            lons = [x for x, _ in ring]
            assert all(-180.0 <= x <= 180.0 for x in lons) and np.ptp(lons) < 1.0
            assert ring[0] == ring[-1] and _shoelace(ring) > 0.0
        # the two parts together have the area of the uncut footprint (in unwrapped degrees)
        ll = np.array([[math.degrees(erfa.gc2gd(1, x)[0]) % 360.0, math.degrees(erfa.gc2gd(1, x)[1])]
                       for x in pts])
        whole = abs(_shoelace(np.vstack([ll, ll[:1]])))
        assert _shoelace(rings[0]) + _shoelace(rings[1]) == pytest.approx(whole, rel=1e-6)
    (a, cut_a), (cut_b, b) = line["geometry"]["coordinates"]
    assert abs(cut_a[0]) == 180.0 and cut_b[0] == -cut_a[0] and cut_a[1] == cut_b[1]
