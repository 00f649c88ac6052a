"""Closed-form pieces of paper B: (2), (7), (8), (11), (12), B-9, B-10 and the attitude maths."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from stereo_planner import geometry as g
from stereo_planner.attitude import body_acceleration, body_quaternion, body_rate
from stereo_planner.constants import EARTH_RADIUS_M as R, EARTH_RATE_RAD_S as WZ

I = math.radians(98.0)
RR = R + 650e3
DU = math.sqrt(3.986005e14 / RR**3)


def test_argument_of_latitude_descending():
    assert g.argument_of_latitude_at_latitude(0.0, I) == pytest.approx(math.pi)
    assert g.argument_of_latitude_at_latitude(math.pi - I, I) == pytest.approx(math.pi / 2)
    u = g.argument_of_latitude_at_latitude(math.radians(45), I)
    assert math.asin(math.sin(I) * math.sin(u)) == pytest.approx(math.radians(45))
    assert math.cos(u) < 0                                    # descending: latitude decreasing
    assert math.isnan(g.argument_of_latitude_at_latitude(math.radians(83), I))


def test_ground_speed_printed_vs_exact():
    u = math.pi   # equator, descending
    vp = g.ground_speed(u, I, DU, WZ, "printed")
    ve = g.ground_speed(u, I, DU, WZ, "exact")
    ad = math.atan(WZ * math.sin(I) * math.cos(u) / (DU - WZ * math.cos(I)))
    assert vp == pytest.approx(DU * R / math.cos(ad))
    assert ve == pytest.approx(R * (DU - WZ * math.cos(I)) / math.cos(ad))
    assert 0.005 < ve / vp - 1 < 0.015                        # "about 1 %" for i = 98 deg


def test_nadir_roll_and_central_angle():
    # small offset: P ~ p / h; gamma(P) is the central angle p / R back
    p = 1000.0
    assert g.nadir_roll_angle(p, RR) == pytest.approx(p / 650e3, rel=2e-3)
    assert g.nadir_roll_angle(-p, RR) == pytest.approx(-p / 650e3, rel=2e-3)
    big = 300e3
    assert g.look_central_angle(g.nadir_roll_angle(big, RR), RR) == pytest.approx(big / R, rel=1e-12)


def test_geocentric_ground_rate_at_nadir():
    # B-9: near nadir without Earth rotation the ground sweeps backwards at du R
    dx, dy, dz = g.ground_point_rates(0.0, 0.0, R - RR, 1.0, I, DU, 0.0, RR, "geocentric")
    assert dx == pytest.approx(-DU * R) and dy == 0.0 and dz == 0.0
    dxp, _, _ = g.ground_point_rates(0.0, 0.0, R - RR, 1.0, I, DU, 0.0, RR, "as_printed")
    assert dxp == pytest.approx(DU * 650e3)                   # the printed (49): wrong sign


@pytest.mark.parametrize("u", [math.pi, 2.5, 3.5, math.radians(134)])
def test_yaw_at_nadir_equals_track_angle(u):
    # B-10 reduces to A_d of (7) for a nadir view of the nadir point
    dx, dy, dz = g.ground_point_rates(0.0, 0.0, R - RR, u, I, DU, -WZ, RR)
    psi = g.yaw_angle(dx, dy, dz, 0.0, 0.0)
    assert psi == pytest.approx(g.ground_track_angle(u, I, DU, WZ), abs=1e-14)
    assert abs(psi) > 0.01 or abs(math.cos(u)) < 0.3


def test_orbital_frame_matrix_axes():
    # Bt maps Greenwich to O: the SC (at radius along Z) and its velocity (along X)
    lam, u = 0.3, 1.1
    bt = g.orbital_frame_matrix(lam, I, u)
    node = np.array([math.cos(lam), math.sin(lam), 0.0])
    normal_g = np.array([math.sin(lam) * math.sin(I), -math.cos(lam) * math.sin(I), math.cos(I)])
    radial = math.cos(u) * node + math.sin(u) * np.cross(normal_g, node)
    np.testing.assert_allclose(bt @ radial, [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(bt @ normal_g, [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(bt @ bt.T, np.eye(3), atol=1e-15)


def test_boresight_of_the_sequence():
    th, ph, ps = -0.4, 0.3, 0.2
    b = Rotation.from_quat(body_quaternion(np.array([th, ph, ps]))).apply([0, 0, -1])
    np.testing.assert_allclose(b, [-math.cos(ph) * math.sin(th), math.sin(ph),
                                   -math.cos(ph) * math.cos(th)], atol=1e-15)


def test_body_rate_and_acceleration_match_finite_differences():
    t = np.linspace(0.0, 2.0, 2001)
    ang = np.stack([0.3 * np.sin(t), 0.2 * t**2 - 0.1, 0.5 * np.cos(1.3 * t)], -1)
    dang = np.stack([0.3 * np.cos(t), 0.4 * t, -0.65 * np.sin(1.3 * t)], -1)
    ddang = np.stack([-0.3 * np.sin(t), 0.4 * np.ones_like(t), -0.845 * np.cos(1.3 * t)], -1)
    rot = Rotation.from_quat(body_quaternion(ang))
    h = t[1] - t[0]
    # relative rate in body axes from the rotation: R^T dR/dt = [w]x
    rel = (rot[:-2].inv() * rot[2:]).as_rotvec() / (2 * h)
    w = body_rate(ang, dang)
    np.testing.assert_allclose(rel, 0.5 * (w[:-2] + w[2:]), atol=2e-6)
    dw = body_acceleration(ang, dang, ddang)
    np.testing.assert_allclose((w[2:] - w[:-2]) / (2 * h), dw[1:-1], atol=2e-6)
