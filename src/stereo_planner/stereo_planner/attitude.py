"""Attitude of the body relative to the orbital frame from the programmed angles.

Sequence of section 4 (B-4): pitch about Y, then roll about the new x, then yaw about the new z,
so ``R_OB = Ry(pitch) Rx(roll) Rz(yaw)`` maps body-frame vectors to orbital-frame vectors.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["body_quaternion", "body_rate", "body_acceleration"]


def body_quaternion(angles_rad):
    """Attitude body -> orbital frame of programmed angles, ``R_OB = Ry(pitch) Rx(roll) Rz(yaw)`` (B-4).

    Parameters
    ----------
    angles_rad : array_like, shape (..., 3)
        Rows (pitch, roll, yaw) [rad].

    Returns
    -------
    ndarray, shape (..., 4)
        Quaternions (x, y, z, w) of R_OB.
    """
    a = np.asarray(angles_rad, dtype=float)
    return Rotation.from_euler("YXZ", a.reshape(-1, 3)).as_quat().reshape(a.shape[:-1] + (4,))


def _columns(roll, yaw):
    cr, sr = np.cos(roll), np.sin(roll)
    cy, sy = np.cos(yaw), np.sin(yaw)
    # body-axis components of the pitch axis (Y) and of the roll axis (x after pitch)
    a = np.stack([sy * cr, cy * cr, -sr], -1)
    b = np.stack([cy, -sy, np.zeros_like(cy)], -1)
    return a, b


def body_rate(angles_rad, rates_rad_s):
    """Angular velocity of the body relative to the orbital frame, in body axes, from the angle rates.

    ``w = pitch' (sy cr, cy cr, -sr) + roll' (cy, -sy, 0) + yaw' (0, 0, 1)`` for the Y-X-Z sequence
    (r = roll, y = yaw).

    Parameters
    ----------
    angles_rad : array_like, shape (..., 3)
        (pitch, roll, yaw) [rad].
    rates_rad_s : array_like, shape (..., 3)
        Their time derivatives [rad/s].

    Returns
    -------
    ndarray, shape (..., 3)
        Relative angular velocity, body axes [rad/s].
    """
    ang = np.asarray(angles_rad, dtype=float)
    d = np.asarray(rates_rad_s, dtype=float)
    a, b = _columns(ang[..., 1], ang[..., 2])
    w = d[..., :1] * a + d[..., 1:2] * b
    w[..., 2] += d[..., 2]
    return w


def body_acceleration(angles_rad, rates_rad_s, accels_rad_s2):
    """Angular acceleration of the body relative to the orbital frame, in body axes.

    The time derivative of `body_rate` (the body-axis derivative, which equals the orbital-frame
    one since it is taken of the relative rate itself).

    Parameters
    ----------
    angles_rad : array_like, shape (..., 3)
        (pitch, roll, yaw) [rad].
    rates_rad_s : array_like, shape (..., 3)
        Their first time derivatives [rad/s].
    accels_rad_s2 : array_like, shape (..., 3)
        Their second time derivatives [rad/s^2].

    Returns
    -------
    ndarray, shape (..., 3)
        Relative angular acceleration, body axes [rad/s^2].
    """
    ang = np.asarray(angles_rad, dtype=float)
    d = np.asarray(rates_rad_s, dtype=float)
    dd = np.asarray(accels_rad_s2, dtype=float)
    r, y = ang[..., 1], ang[..., 2]
    dp, dr, dy = d[..., 0], d[..., 1], d[..., 2]
    cr, sr, cy, sy = np.cos(r), np.sin(r), np.cos(y), np.sin(y)
    a, b = _columns(r, y)
    da = np.stack([dy * cy * cr - dr * sy * sr, -dy * sy * cr - dr * cy * sr, -dr * cr], -1)
    db = np.stack([-dy * sy, -dy * cy, np.zeros_like(dy)], -1)
    out = dd[..., :1] * a + dd[..., 1:2] * b + dp[..., None] * da + dr[..., None] * db
    out[..., 2] += dd[..., 2]
    return out
