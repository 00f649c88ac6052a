"""Stereo pairs on the real geometry (stereo_planner.real_planner, .ephemeris, .access): passes
checked against the propagator itself, the timeline's definitions, attitudes against scipy and
the line of sight, Sun angles against astropy, input errors."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from real_cases import (EPOCH, NO_SUN, ephemeris_around, one_day, state_vector_source, strip_near_track,
                        tle_source)
from satsim_testing import astropy_zero_eop
from stereo_planner.access import AccessConstraints, NoPassError, find_passes, look_geometry
from stereo_planner.ellipsoid import GroundStrip, TargetError
from stereo_planner.ephemeris import OrbitEphemeris, OrbitSource
from stereo_planner.errors import StereoInputError
from stereo_planner.planner import sample_program
from stereo_planner.real_planner import (RealPlannerOptions, StripTooLongError, plan_real_stereo_pair,
                                         plan_real_stereo_pairs)
from stereo_planner.retarget import bang_bang_retarget_table

pytestmark = pytest.mark.filterwarnings("ignore::erfa.ErfaWarning")


@pytest.fixture(scope="module")
def day():
    return one_day()


@pytest.fixture(scope="module")
def case45(day):
    strip, tc = strip_near_track(day, 45.0, 1.5, 0.0, 400e3)
    eph = ephemeris_around(tle_source(), tc)
    plan = plan_real_stereo_pair(strip, eph, constraints=NO_SUN)
    return strip, eph, plan


@pytest.mark.parametrize("make", [tle_source, state_vector_source])
def test_ephemeris_interpolates_the_propagator_to_millimetres(make):
    src = make()
    eph = OrbitEphemeris(src, 3000.0, 6000.0)
    t = np.linspace(3000.0, 6000.0, 997)
    r, v = src.state_gcrs(t)
    rg, vg = eph.state_gcrs(t)
    assert np.max(np.linalg.norm(rg - r, axis=1)) < 3e-3      # end intervals; 0.3 mm inside
    assert np.max(np.linalg.norm(vg - v, axis=1)) < 1e-4     # the propagator's own velocity
    c = src.gcrs_to_itrs(t)
    ri, vi = eph.state_itrs(t)
    assert np.max(np.linalg.norm(ri - np.einsum("kij,kj->ki", c, r), axis=1)) < 3e-3
    w = np.array([0.0, 0.0, eph.earth_rate_rad_s])
    v_in = vi + np.cross(w, ri)
    assert np.max(np.linalg.norm(v_in - np.einsum("kij,kj->ki", c, v), axis=1)) < 1e-4
    assert np.max(np.abs(eph.gcrs_to_itrs(t) - c)) < 1e-9


def test_passes_meet_the_constraints_on_the_propagator_itself(day):
    strip = GroundStrip.from_degrees(45.0, 10.0, 0.0, 1e3)
    g = strip.line_centres_ecef()[0]
    cons = AccessConstraints(min_elevation_rad=math.radians(20.0), max_off_nadir_rad=math.radians(40.0),
                             min_sun_elevation_rad=math.radians(-90.0))
    passes = find_passes(day, g, strip.latitude_rad, strip.longitude_rad, cons)
    assert 2 <= len(passes) <= 6                      # a 98 deg orbit sees 45 deg N 2-4 times a day
    src = day.source
    for p in passes:
        # straight from SGP4 + the epoch's rotation (no ephemeris interpolation)
        t = np.linspace(p.t_start_s - 30.0, p.t_end_s + 30.0, 2001)
        r, _ = src.state_gcrs(t)
        r_i = np.einsum("kij,kj->ki", src.gcrs_to_itrs(t), r)
        el, off = look_geometry(r_i, g, strip.latitude_rad, strip.longitude_rad)
        ok = (el >= cons.min_elevation_rad) & (off <= cons.max_off_nadir_rad)
        assert not ok[t < p.t_start_s - 0.05].any() and not ok[t > p.t_end_s + 0.05].any()
        assert ok[(t > p.t_start_s + 0.05) & (t < p.t_end_s - 0.05)].all()
        k = int(np.argmax(el))
        assert abs(t[k] - p.t_closest_s) < 0.2
        assert p.max_elevation_rad == pytest.approx(el[k], abs=1e-6)


def test_sun_angles_at_the_pass_agree_with_astropy(day):
    with astropy_zero_eop():
        import astropy.units as u
        from astropy.coordinates import AltAz, EarthLocation, get_sun
        from astropy.time import Time, TimeDelta
        strip, _ = strip_near_track(day, 30.0, 2.0, 0.0, 1e3, descending=False, height_m=200.0)
        g = strip.line_centres_ecef()[0]
        passes = find_passes(day, g, strip.latitude_rad, strip.longitude_rad,
                             AccessConstraints(min_sun_elevation_rad=math.radians(-90.0)))
        t0 = Time(EPOCH, scale="utc")
        loc = EarthLocation.from_geodetic(math.degrees(strip.longitude_rad) * u.deg, 30.0 * u.deg,
                                          200.0 * u.m)
        for p in passes:
            tt = t0 + TimeDelta(p.t_closest_s, format="sec")
            aa = get_sun(tt).transform_to(AltAz(obstime=tt, location=loc))
            assert math.degrees(p.sun_elevation_rad) == pytest.approx(aa.alt.deg, abs=0.01)
            assert (math.degrees(p.sun_azimuth_rad) - aa.az.deg + 180) % 360 - 180 == pytest.approx(0.0, abs=0.02)


def test_window_without_a_pass_is_a_no_pass_error(day):
    strip = GroundStrip.from_degrees(45.0, 10.0, 0.0, 1e3)
    g = strip.line_centres_ecef()[0]
    passes = find_passes(day, g, strip.latitude_rad, strip.longitude_rad, NO_SUN)
    gap = (passes[0].t_end_s + 600.0, passes[1].t_start_s - 600.0)
    with pytest.raises(NoPassError, match="no pass of the target in the window") as exc:
        find_passes(day, g, strip.latitude_rad, strip.longitude_rad, NO_SUN, *gap)
    assert isinstance(exc.value, StereoInputError) and "\n" not in str(exc.value)
    night = AccessConstraints(min_sun_elevation_rad=math.radians(89.0))
    with pytest.raises(NoPassError, match="in daylight"):
        find_passes(day, g, strip.latitude_rad, strip.longitude_rad, night)


def test_pair_timeline_follows_its_definitions(case45):
    strip, eph, plan = case45
    assert plan.feasibility.feasible, plan.feasibility.reason
    tl, (im0, im1) = plan.timeline, plan.images
    m = strip.n_lines
    assert tl.n_lines == m == im0.t_s.size == im1.t_s.size
    d = im1.t_s - im0.t_s                              # every line seen twice, D apart
    np.testing.assert_allclose(d, d[0], atol=1e-9)
    np.testing.assert_allclose(0.5 * (im0.t_s + im1.t_s)[m // 2], tl.t_closest_s,
                               atol=tl.line_interval_s)
    np.testing.assert_allclose(np.diff(im0.t_s), tl.line_interval_s, atol=1e-9)
    assert tl.image_duration_s == pytest.approx((m - 1) * tl.line_interval_s)
    assert tl.t_n2_s - tl.t_k1_s == pytest.approx(tl.slew_duration_s, abs=1e-9)
    # T_2 = W(eigen angle between the attitudes at t_k1 and t_n2), the eigen angle by scipy
    r0 = Rotation.from_quat(im0.q_body_to_orbital[-1])
    r1 = Rotation.from_quat(im1.q_body_to_orbital[0])
    eig = (r0.inv() * r1).magnitude()
    assert eig == pytest.approx(tl.eigen_angle_rad, abs=1e-9)
    assert plan.table(eig) == pytest.approx(tl.slew_duration_s, abs=1e-6)
    # symmetric looks: pitch of the centre line about +-x (within the Earth-rotation asymmetry)
    c = m // 2
    assert im0.angles_rad[c, 0] == pytest.approx(-im1.angles_rad[c, 0], abs=math.radians(0.5))
    assert 25.0 < math.degrees(abs(im0.angles_rad[c, 0])) < 35.0


def test_attitudes_look_at_the_lines(case45):
    strip, eph, plan = case45
    src = eph.source
    for im in plan.images:
        # quaternions body -> orbital are the planned Y-X-Z angles (scipy, intrinsic)
        q = Rotation.from_euler("YXZ", im.angles_rad)
        assert np.max((q.inv() * Rotation.from_quat(im.q_body_to_orbital)).magnitude()) < 1e-9
        # body -> GCRS boresight (-z) points from the propagated spacecraft at the line centre
        r, _ = src.state_gcrs(im.t_s)
        g_gcrs = np.einsum("kji,kj->ki", src.gcrs_to_itrs(im.t_s), im.ground_itrs_m)
        los = g_gcrs - r
        los /= np.linalg.norm(los, axis=1, keepdims=True)
        bore = Rotation.from_quat(im.q_body_to_gcrs).apply([0.0, 0.0, -1.0])
        ang = np.arccos(np.clip(np.sum(bore * los, 1), -1, 1))
        assert np.max(ang) < 1e-6                       # < 1 m at 1000 km
        assert np.all(np.degrees(im.off_nadir_rad) < 40.0)


def test_program_samples_the_whole_pair(case45):
    _, _, plan = case45
    prog = plan.program(1.0)
    tl = plan.timeline
    assert prog.t_s[0] == tl.t_n1_s and prog.t_s[-1] == pytest.approx(tl.t_k2_s)
    assert set(np.unique(prog.phase)) == {0, 1, 2}
    # continuity of the programme at the slew ends (angles of the images)
    np.testing.assert_allclose(plan.slew.angles_rad[0], plan.images[0].angles_rad[-1], atol=1e-12)
    np.testing.assert_allclose(plan.slew.angles_rad[-1], plan.images[1].angles_rad[0], atol=1e-9)
    assert sample_program(plan, 5.0).t_s.size < prog.t_s.size


def test_strip_against_the_track_is_imaged_with_the_track(day):
    strip, tc = strip_near_track(day, 30.0, 1.0, 180.0, 200e3)
    eph = ephemeris_around(tle_source(), tc)
    plan = plan_real_stereo_pair(strip, eph, constraints=NO_SUN)
    assert plan.timeline.reversed_scan
    np.testing.assert_allclose(plan.images[0].ground_itrs_m, strip.line_centres_ecef()[::-1])
    as_given = plan_real_stereo_pair(strip, eph, constraints=NO_SUN,
                                     options=RealPlannerOptions(scan_direction="as_given"))
    assert not as_given.timeline.reversed_scan


def test_cross_track_strip_is_planned(day):
    strip, tc = strip_near_track(day, 60.0, 0.0, 90.0, 150e3)
    plan = plan_real_stereo_pair(strip, ephemeris_around(tle_source(), tc), constraints=NO_SUN)
    assert plan.feasibility.feasible, plan.feasibility.reason
    roll = np.degrees(plan.images[0].angles_rad[:, 1])
    assert np.ptp(roll) > 10.0                          # the scan sweeps across the track in roll


def test_look_cone_makes_a_far_strip_infeasible_with_a_reason(day):
    strip, tc = strip_near_track(day, 45.0, 7.0, 0.0, 300e3)       # ~540 km off track
    plan = plan_real_stereo_pair(strip, ephemeris_around(tle_source(), tc), constraints=NO_SUN)
    assert not plan.feasibility.feasible
    assert "look cone" in plan.feasibility.reason
    wide = AccessConstraints(max_off_nadir_rad=math.radians(60.0),
                             min_sun_elevation_rad=math.radians(-90.0))
    assert plan_real_stereo_pair(strip, ephemeris_around(tle_source(), tc), constraints=wide,
                                 pass_=plan.pass_).feasibility.feasible


def test_slow_retarget_table_makes_the_pair_infeasible(case45):
    strip, eph, plan = case45
    slow = bang_bang_retarget_table(math.radians(70.0), 400.0)
    p = plan_real_stereo_pair(strip, eph, plan.pass_, table=slow, constraints=NO_SUN)
    assert not p.feasibility.feasible
    assert "retarget" in p.feasibility.reason


def test_strip_longer_than_any_stereo_strip_is_an_input_error(case45):
    _, eph, plan = case45
    long = GroundStrip.from_degrees(45.0, math.degrees(plan.strip.longitude_rad),
                                    math.degrees(plan.strip.azimuth_rad), 1500e3)
    with pytest.raises(StripTooLongError, match="exceeds the longest stereo strip") as exc:
        plan_real_stereo_pair(long, eph, plan.pass_, constraints=NO_SUN)
    assert "\n" not in str(exc.value) and isinstance(exc.value, StereoInputError)


def test_every_pass_of_a_window_gets_a_plan_or_a_reason(day):
    strip, _ = strip_near_track(day, 45.0, 1.0, 0.0, 300e3)
    plans = plan_real_stereo_pairs(strip, day, constraints=NO_SUN)
    assert len(plans) >= 2
    for p in plans:
        assert p.feasibility.feasible or p.feasibility.reason
        assert p.summary()["timeline"]["t_n1_utc"].startswith("2026-03-2")


def test_state_vector_source_with_j2_is_planned():
    src = state_vector_source()
    eph0 = OrbitEphemeris(src, 0.0, 7000.0)
    strip, tc = strip_near_track(eph0, 30.0, 1.0, 20.0, 300e3)
    plan = plan_real_stereo_pair(strip, ephemeris_around(src, tc), constraints=NO_SUN)
    assert plan.feasibility.feasible, plan.feasibility.reason
    assert plan.summary()["orbit_source"] == "state_vector"


@pytest.mark.parametrize("call, text", [
    (lambda: OrbitSource.from_tle("1 garbage", "2 garbage", EPOCH), "TLE"),
    (lambda: OrbitSource.from_tle(tle_source().tle, None, "2026-13-01T00:00:00Z"), "epoch"),
    (lambda: OrbitSource.from_state_vector([1.0, 2.0], [0, 0, 0], EPOCH), "3-vectors"),
    (lambda: OrbitEphemeris(tle_source(), 100.0, 50.0), "time window"),
    (lambda: AccessConstraints(max_off_nadir_rad=math.radians(95.0)), "max_off_nadir"),
    (lambda: RealPlannerOptions(earth_model="flat"), "earth_model"),
    (lambda: plan_real_stereo_pair("strip", None), "GroundStrip"),
])
def test_bad_input_is_a_one_line_stereo_input_error(call, text):
    with pytest.raises(StereoInputError) as exc:
        call()
    assert text in str(exc.value) and "\n" not in str(exc.value)


def test_target_error_is_a_stereo_input_error():
    assert issubclass(TargetError, StereoInputError)
    assert issubclass(NoPassError, StereoInputError)
    assert issubclass(StripTooLongError, StereoInputError)


def test_default_constraints_keep_the_daylight_passes():
    # LTAN 10:30: the ascending passes are in daylight, the descending ones at night
    strip = GroundStrip.from_degrees(45.0, 10.0, 350.0, 300e3)
    plans = plan_real_stereo_pairs(strip, OrbitEphemeris(tle_source(), 0.0, 3 * 86400.0))
    assert plans
    for p in plans:
        assert not p.pass_.descending
        assert math.degrees(p.sun_elevation_rad) >= 10.0
    assert any(p.feasibility.feasible for p in plans)
