"""Tri-stereo triplets of real strips (stereo_planner.tri_stereo, issue 17 item 3's option).

Independent checks: every line of the strip is hit three times by the ellipsoid ray cast
(real_verification, pyproj's geodesic for the line centres) within 50 m; the middle view looks at
the strip centre with no along-track component (the look vector from the SGP4 state itself, not
the planner's interpolated ephemeris); the retarget times equal W of the eigen angle between the
attitudes the images actually programme (scipy's rotation magnitude); the convergence angles from
the SGP4 positions by hand, 1-3 the largest; a strip too long for a triplet is reported with the
reason; the AEM/CSV/GeoJSON products of a triplet."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from real_cases import (EPOCH, NO_SUN, ephemeris_around, one_day, pyproj_line_centres,
                        point_in_ring, strip_near_track, tle_source)
from stereo_planner import products as P
from stereo_planner.attitude import body_quaternion
from stereo_planner.footprints import footprints_geojson
from stereo_planner.real_planner import StripTooLongError, plan_real_stereo_pair
from stereo_planner.real_verification import real_boresight_miss
from stereo_planner.retarget import bang_bang_retarget_table
from stereo_planner.tri_stereo import plan_real_stereo_triplet, triplet_metrics

pytestmark = pytest.mark.filterwarnings("ignore::erfa.ErfaWarning")
LIMIT_M = 50.0


@pytest.fixture(scope="module")
def day():
    return one_day()


def _triplet(eph_day, lat, az_rel, length_m=150e3, dlon=1.0, descending=True, height_m=0.0):
    strip, tc = strip_near_track(eph_day, lat, dlon, az_rel, length_m, descending, height_m)
    return plan_real_stereo_triplet(strip, ephemeris_around(tle_source(), tc), constraints=NO_SUN)


@pytest.fixture(scope="module")
def tri45(day):
    return _triplet(day, 45.0, 0.0, 200e3)


def _orbital_axes(source, t):
    """Orbital frame (X along-track, Y orbit normal, Z zenith) from the SGP4 GCRS state itself."""
    r, v = source.state_gcrs(np.atleast_1d(t))
    z0 = r / np.linalg.norm(r, axis=1, keepdims=True)
    y0 = np.cross(r, v)
    y0 /= np.linalg.norm(y0, axis=1, keepdims=True)
    return r, np.cross(y0, z0), y0, z0


def _to_gcrs(source, t, p_itrs):
    c = np.reshape(source.epoch.gcrs_to_itrs(np.atleast_1d(t), source.dut1_s), (-1, 3, 3))
    return np.einsum("kji,kj->ki", c, np.reshape(p_itrs, (-1, 3)))


@pytest.mark.parametrize("lat, az_rel, descending, length_m", [
    (0.0, 0.0, True, 150e3), (0.0, 60.0, False, 100e3), (30.0, 90.0, True, 60e3),
    (45.0, 0.0, True, 200e3), (45.0, -30.0, False, 150e3), (60.0, 120.0, False, 60e3),
    (-45.0, 0.0, True, 150e3),
])
def test_every_line_is_hit_three_times_within_50_m(day, lat, az_rel, descending, length_m):
    plan = _triplet(day, lat, az_rel, length_m, descending=descending, height_m=400.0)
    assert plan.feasibility.feasible, plan.feasibility.reason
    assert len(plan.images) == 3
    centres = pyproj_line_centres(plan.strip, plan.timeline.reversed_scan)
    rep = real_boresight_miss(plan, centres)
    assert len(rep.miss_m) == 3 and all(m.size == centres.shape[0] for m in rep.miss_m)
    assert rep.max_m < LIMIT_M
    assert rep.max_m < 0.01                        # what it is today: < 1 cm on every line
    for a, b in ((0, 1), (1, 2), (0, 2)):          # the three views of a line: one ground point
        assert np.max(np.linalg.norm(rep.hits_itrs_m[a] - rep.hits_itrs_m[b], axis=1)) < 2 * LIMIT_M


def test_views_are_forward_near_nadir_backward(tri45):
    """Along-track component of the look at the strip centre, from the SGP4 state (not the
    planner's ephemeris): ~0 for the middle view at its centre line, ahead for image 1 (pitch
    forward), behind for image 3, equal and opposite within a few per cent."""
    plan = tri45
    src = plan.ephemeris.source
    centres = pyproj_line_centres(plan.strip, plan.timeline.reversed_scan)
    k = centres.shape[0] // 2
    along_deg = []
    for im in plan.images:
        t = im.t_s[k]
        r, x0, _, _ = _orbital_axes(src, t)
        los = _to_gcrs(src, t, centres[k])[0] - r[0]
        along_deg.append(math.degrees(math.asin(float(los @ x0[0]) / np.linalg.norm(los))))
    assert abs(along_deg[1]) < 0.01
    assert along_deg[0] > 20.0 and along_deg[2] < -20.0
    assert along_deg[0] == pytest.approx(-along_deg[2], rel=0.03)
    # the programmed pitch of the middle image at t_c (centre abeam) is ~0
    mid = plan.images[1]
    assert abs(np.interp(plan.timeline.t_closest_s, mid.t_s, mid.angles_rad[:, 0])) < math.radians(0.01)
    assert mid.t_s[0] < plan.timeline.t_closest_s < mid.t_s[-1]


@pytest.mark.parametrize("case", [(45.0, 0.0, 200e3), (0.0, 60.0, 100e3), (60.0, 90.0, 60e3)])
def test_retarget_times_are_w_of_the_eigen_angle(day, case):
    plan = _triplet(day, *case)
    tab = bang_bang_retarget_table()
    for k, t2 in enumerate(plan.timeline.slew_durations_s):
        a, b = plan.images[k], plan.images[k + 1]
        gap = b.t_s[0] - a.t_s[-1]
        q = (Rotation.from_quat(a.q_body_to_orbital[-1]).inv()
             * Rotation.from_quat(b.q_body_to_orbital[0])).magnitude()
        assert gap == pytest.approx(t2, abs=1e-9)
        assert gap == pytest.approx(float(tab(q)), abs=1e-6)
        # the bang-bang rule 45 s sqrt(q / 70 deg) (B-3), by hand; the table interpolates it
        assert gap == pytest.approx(45.0 * math.sqrt(q / math.radians(70.0)), abs=0.05)
    # image 2 is centred on t_c; every image lasts T_1 = (m - 1) 100 m / V
    tl = plan.timeline
    assert 0.5 * (tl.t_n2_s + tl.t_k2_s) == pytest.approx(tl.t_closest_s, abs=1e-6)
    for im in plan.images:
        assert im.t_s[-1] - im.t_s[0] == pytest.approx(tl.image_duration_s, abs=1e-9)


def test_convergence_of_1_3_exceeds_1_2_and_2_3(tri45):
    plan = tri45
    m = triplet_metrics(plan, 1.3, 13e-6)["pairs"]
    src = plan.ephemeris.source
    centres = pyproj_line_centres(plan.strip, plan.timeline.reversed_scan)
    k = centres.shape[0] // 2
    g = centres[k]                                  # pyproj + ERFA, Earth-fixed
    sat = []                                        # SGP4 GCRS -> ITRS at each view's own time
    for im in plan.images:
        t = np.array([im.t_s[k]])
        c = np.reshape(src.epoch.gcrs_to_itrs(t, src.dut1_s), (3, 3))
        sat.append(c @ src.state_gcrs(t)[0][0])
    for key, (i, j) in (("1-2", (0, 1)), ("2-3", (1, 2)), ("1-3", (0, 2))):
        u1 = (sat[i] - g) / np.linalg.norm(sat[i] - g)
        u2 = (sat[j] - g) / np.linalg.norm(sat[j] - g)
        conv = math.degrees(math.acos(float(u1 @ u2)))
        assert m[key]["convergence_angle_deg"] == pytest.approx(conv, abs=1e-3), key
        assert m[key]["base_to_height"] == pytest.approx(m[key]["base_m"] / m[key]["height_m"])
    assert m["1-3"]["convergence_angle_deg"] > m["1-2"]["convergence_angle_deg"] + 10.0
    assert m["1-3"]["convergence_angle_deg"] > m["2-3"]["convergence_angle_deg"] + 10.0
    assert m["1-3"]["base_to_height"] > 1.8 * max(m["1-2"]["base_to_height"], m["2-3"]["base_to_height"])


def test_negative_control_strip_too_long_for_a_triplet(day):
    # 550 km at 45 deg: a feasible pair (the paper's strip), but the triplet's forward and
    # backward looks must reach a whole strip length ahead/behind: beyond the 40 deg cone
    strip, tc = strip_near_track(day, 45.0, 2.0, 0.0, 550e3)
    eph = ephemeris_around(tle_source(), tc)
    assert plan_real_stereo_pair(strip, eph, constraints=NO_SUN).feasibility.feasible
    tri = plan_real_stereo_triplet(strip, eph, constraints=NO_SUN)
    assert not tri.feasibility.feasible
    assert "outside the look cone" in tri.feasibility.reason
    assert math.degrees(tri.feasibility.details["max_off_nadir_rad"]) > 40.0
    # 700 km: longer than a triplet can image at all (nadir to a 40 deg look ~ 570 km)
    long_, tc = strip_near_track(day, 45.0, 2.0, 0.0, 700e3)
    tri = plan_real_stereo_triplet(long_, ephemeris_around(tle_source(), tc), constraints=NO_SUN)
    assert not tri.feasibility.feasible and tri.images is None
    assert "exceeds the longest tri-stereo strip" in tri.feasibility.reason
    # a small retarget capability: no root of T_2 = W(eigen angle) for a triplet
    slow = bang_bang_retarget_table(math.radians(20.0), 45.0)
    s2, tc = strip_near_track(day, 45.0, 1.0, 0.0, 150e3)
    tri = plan_real_stereo_triplet(s2, ephemeris_around(tle_source(), tc), table=slow,
                                   constraints=NO_SUN)
    assert not tri.feasibility.feasible
    assert "retarget" in tri.feasibility.reason
    # longer than any pair: the pair's input error
    huge, tc = strip_near_track(day, 45.0, 2.0, 0.0, 1500e3)
    with pytest.raises(StripTooLongError, match="longest stereo strip"):
        plan_real_stereo_triplet(huge, ephemeris_around(tle_source(), tc), constraints=NO_SUN)


def test_program_phases_and_continuity(tri45):
    plan, tl = tri45, tri45.timeline
    prog = plan.program(1.0)
    assert prog.t_s[0] == tl.t_n1_s and prog.t_s[-1] == pytest.approx(tl.t_k3_s, abs=1e-12)
    # phases in order image 1, retarget, image 2, retarget, image 3, each present
    change = np.flatnonzero(np.diff(prog.phase)) + 1
    assert prog.phase[np.r_[0, change]].tolist() == [0, 1, 2, 3, 4]
    bounds = [tl.t_k1_s, tl.t_n2_s, tl.t_k2_s, tl.t_n3_s]
    for k, t in zip(change, bounds):
        assert prog.t_s[k - 1] <= t + 1e-9 and prog.t_s[k] >= t - 1.0 - 1e-9
    # the retargets meet the images: angles continuous (steps bounded by the largest rate)
    step = np.abs(np.diff(prog.angles_rad, axis=0))
    assert np.all(step <= np.max(np.abs(prog.rates_rad_s), axis=0) * 1.0 * 1.05 + 1e-9)
    for k, sl in enumerate(plan.slews):
        np.testing.assert_allclose(sl.angles_rad[0], plan.images[k].angles_rad[-1], atol=1e-12)
        np.testing.assert_allclose(sl.angles_rad[-1], plan.images[k + 1].angles_rad[0], atol=1e-9)


def test_aem_and_csv_round_trip(tri45):
    plan = tri45
    text = P.aem_text(plan, plan.ephemeris.epoch, 2.0, creation_date="2026-12-17T00:00:00")
    assert "tri-stereo triplet programme" in text
    (seg,) = P.parse_aem(text).segments
    prog = plan.program(2.0)
    assert len(seg.epochs_utc) == prog.t_s.size
    np.testing.assert_allclose(seg.rotation_orbital_from_body(), body_quaternion(prog.angles_rad),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(seg.t_s(EPOCH), prog.t_s, rtol=0, atol=1e-6)
    # the three image spans in the comment
    comment = [c for c in seg.comments if c.startswith("images ")][0]
    assert comment.count(" to ") == 3 and ", " in comment and " and " in comment
    # CSV: phases by name, angles in degrees, same times as the AEM
    rows = P.program_csv_text(plan, plan.ephemeris.epoch, program=prog).splitlines()[1:]
    names = [r.split(",")[2] for r in rows]
    assert list(dict.fromkeys(names)) == ["image1", "retarget", "image2", "image3"]
    assert names.count("retarget") == int(np.sum((prog.phase == 1) | (prog.phase == 3)))
    pitch = np.array([float(r.split(",")[3]) for r in rows])
    np.testing.assert_allclose(np.radians(pitch), prog.angles_rad[:, 0], atol=1e-12)


def test_footprints_three_images_contain_the_strip_centre(tri45):
    import json
    fc = json.loads(footprints_geojson(tri45, math.radians(2.0)))
    polys = [f for f in fc["features"] if f["geometry"]["type"] == "Polygon"]
    assert [p["properties"]["image"] for p in polys] == [1, 2, 3]
    lon, lat = math.degrees(tri45.strip.longitude_rad), math.degrees(tri45.strip.latitude_rad)
    assert all(point_in_ring((lon, lat), p["geometry"]["coordinates"][0]) for p in polys)


def test_pair_metrics_unchanged_by_the_view_selection(tri45):
    """footprints.stereo_metrics of views (0, 1) of a triplet = the default; a pair's default is
    its two images (the pair path untouched)."""
    from stereo_planner.footprints import stereo_metrics
    a = stereo_metrics(tri45, 1.3, 13e-6)
    b = stereo_metrics(tri45, 1.3, 13e-6, views=(0, 1))
    assert a == b
    assert triplet_metrics(tri45, 1.3, 13e-6)["pairs"]["1-2"] == a
