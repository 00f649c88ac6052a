"""Issue 17 item 5: the independent ray cast on the WGS-84 ellipsoid (stereo_planner.real_verification)
puts both images of real-geometry plans on the same ground lines within 50 m, for targets at
several latitudes and azimuths, from a TLE (SGP4) and from a state vector (J2); the line centres
come from pyproj's geodesic. Negative controls: a wrong epoch, a wrong Earth rotation (DUT1), a
spherical Earth and a shifted attitude each FAIL the 50 m check."""
import math

import numpy as np
import pytest

from real_cases import (EPOCH, NO_SUN, ephemeris_around, one_day, paper_pair, pyproj_line_centres,
                        state_vector_source, strip_near_track, tle_source)
from sat_dynamics.timescales import Epoch
from stereo_planner.ephemeris import OrbitEphemeris
from stereo_planner.real_planner import RealPlannerOptions, plan_real_stereo_pair
from stereo_planner.real_verification import real_boresight_miss

pytestmark = pytest.mark.filterwarnings("ignore::erfa.ErfaWarning")
LIMIT_M = 50.0


@pytest.fixture(scope="module")
def day():
    return one_day()


def _plan(eph_day, lat, az_rel, length_m=300e3, dlon=1.0, descending=True, source=None,
          options=None, height_m=0.0):
    strip, tc = strip_near_track(eph_day, lat, dlon, az_rel, length_m, descending, height_m)
    eph = ephemeris_around(source or tle_source(), tc)
    return plan_real_stereo_pair(strip, eph, constraints=NO_SUN, options=options)


@pytest.fixture(scope="module")
def plan45():
    return paper_pair()


@pytest.mark.parametrize("lat, az_rel, descending", [
    (0.0, 0.0, True), (0.0, 60.0, False), (30.0, 0.0, True), (30.0, 90.0, True),
    (45.0, 45.0, True), (45.0, -30.0, False), (60.0, 0.0, True), (60.0, 120.0, False),
    (-45.0, 0.0, True), (-45.0, 90.0, False),
])
def test_both_images_hit_the_same_lines_within_50_m(day, lat, az_rel, descending):
    plan = _plan(day, lat, az_rel, 300e3 if az_rel in (0.0, 45.0, -30.0) else 150e3,
                 descending=descending, height_m=400.0)
    assert plan.images is not None, plan.feasibility.reason
    centres = pyproj_line_centres(plan.strip, plan.timeline.reversed_scan)
    rep = real_boresight_miss(plan, centres)
    assert rep.max_m < LIMIT_M
    # what it is today (the budget is not used up): < 1 cm on every line
    assert rep.max_m < 0.01
    # image 1 and image 2 of the same line land on the same ground point
    assert np.max(np.linalg.norm(rep.hits_itrs_m[0] - rep.hits_itrs_m[1], axis=1)) < 2 * LIMIT_M


def test_the_paper_s_long_strip_at_45_deg(plan45):
    assert plan45.feasibility.feasible, plan45.feasibility.reason
    rep = real_boresight_miss(plan45, pyproj_line_centres(plan45.strip, plan45.timeline.reversed_scan))
    assert rep.max_m < LIMIT_M
    assert plan45.images[0].t_s.size == 5500


def test_state_vector_orbit_with_j2(day):
    src = state_vector_source()
    eph0 = OrbitEphemeris(src, 0.0, 20000.0)
    plan = _plan(eph0, 30.0, 20.0, source=src)
    rep = real_boresight_miss(plan, pyproj_line_centres(plan.strip, plan.timeline.reversed_scan))
    assert rep.max_m < LIMIT_M


def test_negative_control_wrong_epoch_fails(plan45):
    # the same TLE flown from an epoch 1 s later: the plan's times point 1 s later on the orbit
    wrong = tle_source("2026-03-20T12:00:01Z")
    rep = real_boresight_miss(plan45, source=wrong)
    assert rep.max_m > LIMIT_M
    assert np.min(np.concatenate(rep.miss_m)) > 1e3          # ~7 km along the track


def test_negative_control_wrong_earth_rotation_fails(plan45):
    # the Earth rotated by the epoch 0.5 s later (DUT1 = 0.5 s): ~165 m at 45 deg
    rep = real_boresight_miss(plan45, dut1_s=0.5)
    assert rep.max_m > LIMIT_M
    rep = real_boresight_miss(plan45, epoch=Epoch.from_iso("2026-03-20T12:00:00.5Z"))
    assert rep.max_m > LIMIT_M


def test_negative_control_spherical_earth_fails(day, plan45):
    # cast on the sphere what was planned on the ellipsoid, and plan on the sphere what is cast
    # on the ellipsoid: kilometres both ways
    assert real_boresight_miss(plan45, earth_model="sphere").max_m > 1e3
    sph = _plan(day, 45.0, 0.0, 550e3, dlon=2.0, options=RealPlannerOptions(earth_model="sphere"))
    rep = real_boresight_miss(sph, pyproj_line_centres(sph.strip, sph.timeline.reversed_scan))
    assert rep.max_m > 1e3
    # consistent on its own sphere (the ray cast is not biased towards the ellipsoid)
    assert real_boresight_miss(sph, earth_model="sphere").max_m < LIMIT_M


@pytest.mark.parametrize("offset_deg", [(0.01, 0.0, 0.0), (0.0, 0.01, 0.0)])
def test_negative_control_shifted_attitude_fails(plan45, offset_deg):
    rep = real_boresight_miss(plan45, angle_offset_rad=np.radians(offset_deg))
    assert rep.max_m > LIMIT_M                              # 0.01 deg at ~800 km: ~140 m


def test_yaw_does_not_move_the_boresight(plan45):
    # the boresight is body -z: a yaw error moves the footprint's corners, not the line centre
    rep = real_boresight_miss(plan45, angle_offset_rad=(0.0, 0.0, math.radians(1.0)))
    assert rep.max_m < LIMIT_M


def test_epoch_of_the_cases():
    assert tle_source().epoch.iso == "2026-03-20T12:00:00.000000Z" == Epoch.from_iso(EPOCH).iso


@pytest.mark.parametrize("lat, az_rel, descending", [(80.0, 0.0, True), (-80.0, 90.0, False)])
def test_high_latitudes_within_50_m(day, lat, az_rel, descending):
    plan = _plan(day, lat, az_rel, dlon=3.0, descending=descending)
    assert plan.feasibility.feasible, plan.feasibility.reason
    rep = real_boresight_miss(plan, pyproj_line_centres(plan.strip, plan.timeline.reversed_scan))
    assert rep.max_m < LIMIT_M


def test_strip_across_the_antimeridian_within_50_m():
    from stereo_planner.ellipsoid import GroundStrip
    from stereo_planner.real_planner import plan_real_stereo_pairs
    strip = GroundStrip.from_degrees(20.0, 179.9, 190.0, 300e3)
    lat, lon = strip.line_geodetic()
    assert np.degrees(lon).min() < -179.0 and np.degrees(lon).max() > 179.0   # it crosses
    plans = plan_real_stereo_pairs(strip, OrbitEphemeris(tle_source(), 0.0, 3 * 86400.0),
                                   constraints=NO_SUN)
    ok = [p for p in plans if p.feasibility.feasible]
    assert ok
    for p in ok:
        rep = real_boresight_miss(p, pyproj_line_centres(p.strip, p.timeline.reversed_scan))
        assert rep.max_m < LIMIT_M
