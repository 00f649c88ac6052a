"""The batched Fig. 1 map (all cells in one vectorised evaluation, issue 17 item 6) gives the
same maximum lengths as the per-cell reference loop, bit for bit."""
import math

import numpy as np
import pytest

from stereo_planner.maps import fig1_options, max_strip_length_map, max_strip_lengths
from stereo_planner.planner import PlannerOptions, StereoTask

# latitudes from the equator to just below pi - i (where the lengths drop to zero) and beyond
# (NaN cells), offsets on both sides and the track
LATS = np.radians([0.0, 33.0, 81.5, 81.95, 81.99, 82.0, 85.0])
OFFS = np.array([0.0, 300e3, -450e3, 450e3])


@pytest.mark.parametrize("options", [
    fig1_options(),                                   # default criterion (look cone)
    PlannerOptions(),                                 # strip centre: NaN (code 7) cells near the apex
    fig1_options(PlannerOptions(method="printed")),   # printed method: many infeasible cells
], ids=["look_cone", "strip_centre", "printed"])
def test_batched_map_equals_per_cell_loop(options):
    batched = max_strip_length_map(LATS, OFFS, options=options)
    per_cell = max_strip_length_map(LATS, OFFS, options=options, evaluation="per_cell")
    assert np.array_equal(batched, per_cell, equal_nan=True)
    assert np.isnan(batched[:, -1]).all()                 # 85 deg: beyond the orbit's reach
    assert np.isfinite(batched[:, 0]).all() or options.method == "printed"
    assert not np.isnan(batched).all()


def test_batched_needs_one_orbit():
    with pytest.raises(ValueError, match="differ only"):
        max_strip_lengths([StereoTask(), StereoTask(altitude_m=700e3)])


def test_unknown_evaluation_is_an_error():
    with pytest.raises(ValueError, match="evaluation"):
        max_strip_length_map([0.0], [0.0], evaluation="fast")


def test_empty_batch():
    assert max_strip_lengths([]).shape == (0,)
    assert math.isnan(max_strip_length_map([math.radians(89.0)], [0.0])[0, 0])


@pytest.mark.parametrize("task, options", [
    (StereoTask(length_m=400e3), PlannerOptions()),
    (StereoTask(length_m=400e3), PlannerOptions(method="printed")),
    (StereoTask(length_m=550e3, latitude_rad=math.radians(81.9), earth_rotation=False),
     PlannerOptions(centre_latitude="strip_centre")),
    (StereoTask(length_m=640e3), PlannerOptions()),                        # no root of (11): NaN
])
def test_fig2_centre_line_equals_full_plans(task, options):
    """Fig. 2 computes the centre line only; the full plans give the same rolls, bit for bit."""
    import dataclasses

    from stereo_planner.maps import roll_vs_offset
    from stereo_planner.planner import plan_stereo_pair
    offs = np.linspace(-440e3, 440e3, 23)
    r1, r2 = roll_vs_offset(offs, task, options)
    for k, p in enumerate(offs):
        plan = plan_stereo_pair(dataclasses.replace(task, offset_m=float(p)), options)
        if plan.images is None:
            assert np.isnan(r1[k]) and np.isnan(r2[k])
            continue
        c = plan.images[0].angles_rad.shape[0] // 2
        assert r1[k] == plan.images[0].angles_rad[c, 1] and r2[k] == plan.images[1].angles_rad[c, 1]
    assert np.isnan(r1).all() == (task.length_m > 630e3)
