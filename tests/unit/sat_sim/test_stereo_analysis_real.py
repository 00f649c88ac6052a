"""Footprint check of a real target's pair (sat_sim.stereo_analysis.real_image_metrics, issue 17
item 5) on truths whose answer is known by construction: the truth orbit is SGP4 of the
scenario's TLE evaluated directly (not the planner's interpolated ephemeris), the truth attitude
the planned line attitude in that orbit's orbital frame, optionally times a known small rotation
(negative control: the miss is the slant range times the angle, projected on the ground by hand)."""
import os

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from satsim_testing import SCENARIOS
from sat_dynamics.attitude import attitude_from_orbital, quat_rotate_inverse
from sat_sim.scenario import planner_section
from sat_sim.stereo_analysis import REAL_FOOTPRINT_LIMIT_M, format_stereo_summary, real_image_metrics
from stereo_planner.ellipsoid import enu_basis


@pytest.fixture(scope="module")
def plan():
    from stereo_planner.parameters import plan_from_parameters
    plan, _, _ = plan_from_parameters(planner_section(os.path.join(SCENARIOS, "stereo_real.yaml")))
    assert plan.feasibility.feasible
    return plan


def truth_of(plan, extra=None):
    """Ticks at the line times of both images (interpolation returns them exactly), position and
    velocity from the orbit source itself, attitude = planned attitude (times `extra`, body axes)."""
    src = plan.ephemeris.source
    t = np.concatenate([im.t_s for im in plan.images])
    q_bo = np.concatenate([im.q_body_to_orbital for im in plan.images])
    r, v = src.state_gcrs(t)
    rot = Rotation.from_quat(attitude_from_orbital(q_bo, r, v))
    if extra is not None:
        rot = rot * extra
    q = rot.as_quat()
    return {"t_s": t, "r_eci": r, "q": q, "omega": np.zeros((t.size, 3)),
            "v_body": quat_rotate_inverse(q, v).reshape(-1, 3)}


def test_truth_flying_the_plan_hits_the_planned_lines(plan):
    images, series, covered = real_image_metrics(plan, truth_of(plan))
    assert covered and len(series) == 2
    for im in images:
        assert im["lines"] == 450 and im["lines_off_earth"] == 0
        assert im["pointing_error_deg"]["max"] < 1e-5
        assert im["miss_m"]["max"] < 1.0                        # measured 0.0x m
        assert im["footprint"]["passed"] and im["footprint"]["limit_m"] == REAL_FOOTPRINT_LIMIT_M


def test_rotation_about_the_boresight_moves_no_line(plan):
    images, _, _ = real_image_metrics(plan, truth_of(plan, Rotation.from_rotvec([0.0, 0.0, np.radians(0.5)])))
    for im in images:
        assert im["pointing_error_deg"]["max"] == pytest.approx(0.5, abs=1e-6)
        assert im["boresight_error_deg"]["max"] < 1e-5 and im["miss_m"]["max"] < 1.0


def test_attitude_off_by_a_small_angle_misses_by_slant_range_times_angle(plan):
    """Negative control: 0.01 deg about body x. By hand, to first order on the tangent plane of the
    line centre: the boresight b turns by db = delta (x_b cross b) and the hit moves by
    rho (db - (db . n) / (b . n) b), rho the slant range, n the ellipsoid normal (geodetic up);
    about rho * delta = 120 m, > the 50 m limit: the check fails."""
    delta = np.radians(0.01)
    images, series, _ = real_image_metrics(plan, truth_of(plan, Rotation.from_rotvec([delta, 0.0, 0.0])))
    src = plan.ephemeris.source
    for im, rep, (_, _, miss) in zip(plan.images, images, series):
        r, _ = src.state_gcrs(im.t_s)
        c = src.gcrs_to_itrs(im.t_s)
        r_i = np.einsum("kij,kj->ki", c, r)
        g = im.ground_itrs_m
        rho_vec = g - r_i
        rho = np.linalg.norm(rho_vec, axis=1)
        b = rho_vec / rho[:, None]                                # planned boresight, ITRS
        lat, lon = plan.strip.line_geodetic()
        n = enu_basis(lat, lon)[2]
        if plan.timeline.reversed_scan:
            n = n[::-1]
        body_x = np.einsum("kij,kj->ki", c, Rotation.from_quat(attitude_from_orbital(
            im.q_body_to_orbital, *src.state_gcrs(im.t_s))).apply([1.0, 0.0, 0.0]))
        db = delta * np.cross(body_x, b)
        dp = rho[:, None] * (db - (np.sum(db * n, 1) / np.sum(b * n, 1))[:, None] * b)
        expected = np.linalg.norm(dp, axis=1)
        assert np.allclose(miss, expected, rtol=0.01)
        assert np.all((miss > rho * delta * 0.99) & (miss < rho * delta * 1.1))   # incidence <= 15 deg
        assert rep["boresight_error_deg"]["max"] == pytest.approx(0.01, rel=1e-6)
        assert 100.0 < rep["miss_m"]["max"] < 140.0 and not rep["footprint"]["passed"]


def test_run_ending_before_an_image_is_not_covered(plan):
    truth = truth_of(plan)
    k = plan.images[0].t_s.size
    cut = {key: v[:k] for key, v in truth.items()}
    images, _, covered = real_image_metrics(plan, cut)
    assert not covered and images[0]["covered"] and not images[1]["covered"]


def test_summary_prints_the_footprint_check():
    s = {"miss_limit_m": 1000.0, "acquired": True, "reason": "ok", "images": [],
         "target": {"name": "Pico", "latitude_deg": 38.47, "longitude_deg": -28.28,
                    "azimuth_deg": 108.0, "length_m": 45e3},
         "footprint": {"limit_m": 50.0, "max_m": [4.9, 60.0], "mean_m": [0.6, 2.5], "passed": False}}
    text = format_stereo_summary(s)
    assert "real target Pico (38.4700, -28.2800 deg, azimuth 108.0 deg, 45.0 km)" in text
    assert "image 2 60.0 m (mean 2.5) vs 50 m: FAILED" in text
