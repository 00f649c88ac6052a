"""Issue 3 item 2: why the printed method's on-track retarget is judged infeasible.

The suspicion was a wrongly formed yaw or roll (sign of yaw between the images, B-10) or a wrong
composition order in the eigen angle. These tests check each piece independently of the
planner's formulas and pin the actual cause: the printed ground speed V_c of (8) (du in place of
du - w_Z cos i, B-5) is 0.95 % below the Earth-relative speed that the coordinate chain
(25)-(47) and the ray cast both use, so the two look points are 0.95 % further apart on the
ground than the root x of (11) assumes and the retarget rotation exceeds 2x.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from stereo_planner import geometry as g
from stereo_planner.planner import PlannerOptions, StereoTask, orbit_pass, plan_stereo_pair
from stereo_planner.verification import image_motion_angle

DEG = math.radians(1.0)


def _relative_rotation_angle(a0, a1):
    """Independent eigen angle: scipy's intrinsic Y-X-Z Euler angles, relative rotation."""
    r0 = Rotation.from_euler("YXZ", a0)
    r1 = Rotation.from_euler("YXZ", a1)
    return (r0.inv() * r1).magnitude()


@pytest.mark.parametrize("method", ["exact", "printed"])
@pytest.mark.parametrize("offset_m", [0.0, 200e3, -440e3])
def test_eigen_angle_is_the_relative_rotation(method, offset_m):
    plan = plan_stereo_pair(StereoTask(offset_m=offset_m), PlannerOptions(method=method))
    a0 = plan.images[0].angles_rad[-1]
    a1 = plan.images[1].angles_rad[0]
    assert plan.feasibility.details["eigen_angle_rad"] == pytest.approx(
        _relative_rotation_angle(a0, a1), abs=1e-9)


@pytest.mark.parametrize("method", ["exact", "printed"])
@pytest.mark.parametrize("offset_m", [0.0, 200e3, -440e3])
def test_yaw_makes_the_image_run_along_body_x_in_both_images(method, offset_m):
    """B-10 yaw, checked by the ray cast: the image of the boresight ground point moves along
    body x (perpendicular to the detector line) in image 1 and image 2; the opposite yaw sign
    would turn it by 2 |yaw| (several degrees, tens of degrees off track)."""
    task = StereoTask(offset_m=offset_m)
    for sign, tol in (("positive", 0.35 * DEG), ("negative", None)):
        plan = plan_stereo_pair(task, PlannerOptions(method=method, yaw_sign=sign))
        for im in plan.images:
            ang = image_motion_angle(task, im.t_s[::50], *im.angles_rad[::50].T)
            yaw = im.angles_rad[::50, 2]
            if tol is not None:
                # exact: the planned ground point is the boresight point (0 to 1e-6 deg);
                # printed: the boresight is km off the planned point, so a small residual
                assert np.all(np.abs(ang) < (1e-6 * DEG if method == "exact" else tol))
            else:
                np.testing.assert_allclose(np.abs(ang), 2 * np.abs(yaw), rtol=0.2)
                assert np.all(np.abs(ang) > 3.5 * DEG)


def _look_for_ground_ratio(x, ratio, task):
    """Off-nadir angle whose central angle gamma is ``ratio`` times gamma(x) (eq. (11))."""
    r, re = task.radius_m, task.earth_radius_m
    target = g.look_central_angle(x, r, re) * ratio
    return brentq(lambda y: g.look_central_angle(y, r, re) - target, 1e-3, 0.7, xtol=1e-14)


@pytest.mark.parametrize("lat_deg", [0.0, 45.0, 80.0])
def test_printed_on_track_retarget_exceeds_2x_because_of_the_ground_speed_of_8(lat_deg):
    task = StereoTask(offset_m=0.0, latitude_rad=math.radians(lat_deg))
    printed = plan_stereo_pair(task, PlannerOptions(method="printed"))
    x = printed.timeline.look_angle_rad
    det = printed.feasibility.details
    # the verdict: infeasible, because the rotation between the images is larger than 2x ...
    assert not printed.feasibility.feasible and "eigen-axis" in printed.feasibility.reason
    assert det["eigen_angle_rad"] > 2 * x + 0.4 * DEG
    # ... and roll/yaw add only a few hundredths of a degree to the pitch swing
    assert det["eigen_angle_rad"] - abs(det["d_pitch_rad"]) < 0.12 * DEG
    # cause: V_c of (8) vs the Earth-relative speed the chain moves with
    op = orbit_pass(task, PlannerOptions(method="printed"))
    v_exact = float(g.ground_speed(op.u_z_rad, task.inclination_rad, op.du_rad_s,
                                   op.earth_rate_rad_s, "exact"))
    ratio = v_exact / op.ground_speed_m_s
    assert ratio == pytest.approx(1.0095, abs=2e-4)
    # the eigen angle is twice the look angle of the true ground separation
    x_true = _look_for_ground_ratio(x, ratio, task)
    assert det["eigen_angle_rad"] == pytest.approx(2 * x_true, abs=0.01 * DEG)
    # the same printed chain with the exact ground speed: rotation = 2x, feasible
    fixed = plan_stereo_pair(task, PlannerOptions(method="printed", ground_speed="exact"))
    assert fixed.feasibility.feasible
    assert fixed.feasibility.details["eigen_angle_rad"] == pytest.approx(
        2 * fixed.timeline.look_angle_rad, abs=0.005 * DEG)


def test_printed_without_earth_rotation_is_feasible_and_exactly_2x():
    plan = plan_stereo_pair(StereoTask(offset_m=0.0, earth_rotation=False),
                            PlannerOptions(method="printed"))
    assert plan.feasibility.feasible
    assert plan.feasibility.details["eigen_angle_rad"] == pytest.approx(
        2 * plan.timeline.look_angle_rad, abs=1e-9)
