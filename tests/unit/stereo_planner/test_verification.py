"""Independent geometric check: boresight ground miss per line (issue 3, item 2)."""
import dataclasses

import numpy as np
import pytest

from stereo_planner.planner import StereoTask, plan_stereo_pair
from stereo_planner.verification import boresight_miss, strip_line_centres


def test_exact_misses_within_50_m_on_fig35_case(fig35_exact):
    rep = boresight_miss(fig35_exact)
    assert all(m.size == 5500 for m in rep.miss_m)
    assert rep.max_m <= 50.0


def test_printed_method_misses_by_tens_of_km(fig35_printed):
    rep = boresight_miss(fig35_printed)
    assert 10e3 < rep.max_m < 100e3


def test_exact_without_earth_rotation_and_right_of_track():
    for task in (StereoTask(earth_rotation=False), StereoTask(offset_m=-350e3, latitude_rad=0.3),
                 StereoTask(offset_m=0.0, length_m=300e3, latitude_rad=1.2)):
        plan = plan_stereo_pair(task)
        assert boresight_miss(plan).max_m <= 50.0


def test_verifier_detects_wrong_attitude(fig35_exact):
    im = fig35_exact.images[0]
    flipped = dataclasses.replace(im, angles_rad=im.angles_rad * np.array([1.0, -1.0, 1.0]))
    bad = dataclasses.replace(fig35_exact, images=(flipped, fig35_exact.images[1]))
    rep = boresight_miss(bad)
    assert rep.miss_m[0].min() > 200e3 and rep.miss_m[1].max() <= 50.0
    # a 1 s timing error shows up as ~7 km along the strip
    late = dataclasses.replace(im, t_s=im.t_s + 1.0)
    rep = boresight_miss(dataclasses.replace(fig35_exact, images=(late, fig35_exact.images[1])))
    assert 5e3 < np.median(rep.miss_m[0]) < 9e3


def test_strip_runs_with_the_ground_motion():
    task = StereoTask()
    c, t_z = strip_line_centres(task, centre_latitude="track_point")
    spacing = np.arccos(np.clip(np.sum(c[1:] * c[:-1], -1), -1, 1)) * task.earth_radius_m
    np.testing.assert_allclose(spacing, 100.0, rtol=1e-5)
    lat = np.degrees(np.arcsin(c[:, 2]))
    assert lat[0] > lat[-1]                  # descending pass: line 1 is the northern end
    c2, _ = strip_line_centres(task, centre_latitude="strip_centre")
    mid = c2[c2.shape[0] // 2]
    assert np.degrees(np.arcsin(mid[2])) == pytest.approx(45.0, abs=0.01)


@pytest.mark.parametrize("offset_m", [300e3, -300e3])
def test_exact_with_the_track_point_reading_of_the_fig1_map(offset_m):
    """The Fig. 1 map reads delta_z as the track point of (2); the exact plan of that reading
    hits its strip too (both sides, high latitude)."""
    from stereo_planner.maps import FIG1_OPTIONS
    task = StereoTask(offset_m=offset_m, latitude_rad=np.radians(70.0), length_m=400e3)
    plan = plan_stereo_pair(task, FIG1_OPTIONS)
    assert plan.options.centre_mode == "track_point" and plan.feasibility.feasible
    assert boresight_miss(plan).max_m <= 50.0
