"""Attitude kinematics helpers with a leading run axis: quaternion rotations (the numba kernels),
the orbital frame of paper A and the pitch-roll-yaw angles relative to it.

Quaternions are scalar-last (x, y, z, w), as in ROS and scipy.spatial.transform.Rotation.
"""
import math

import numpy as np
from numba import njit

from . import kernels as K
from .kernels import JIT


@njit(**JIT)
def _rotate(q, v, inverse, out):
    for i in range(q.shape[0]):
        qx, qy, qz, qw = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        if inverse:
            qx, qy, qz = -qx, -qy, -qz
        out[i, 0], out[i, 1], out[i, 2] = K.rotate_body_to_eci(qx, qy, qz, qw, v[i, 0], v[i, 1], v[i, 2])


def _as2d(a, width):
    a = np.asarray(a, dtype=np.float64)
    return np.ascontiguousarray(a.reshape(-1, width)), a.ndim == 1


def _rows(a, n):
    """a (M, w) C-contiguous as n rows: itself when M = n, else broadcast and copied (M = 1)."""
    return a if len(a) == n else np.ascontiguousarray(np.broadcast_to(a, (n, a.shape[1])))


def quat_rotate(q_xyzw, v):
    """Rotate vectors by quaternions: v' = q v q*.

    Parameters
    ----------
    q_xyzw : array_like, shape (N, 4) or (4,)
        Unit quaternions, scalar last; q maps body components to the target frame (e.g. ECI).
    v : array_like, shape (N, 3) or (3,)
        Vectors in body components (any unit). N = 1 broadcasts against the other argument.

    Returns
    -------
    ndarray, shape (N, 3) or (3,)
        The vectors in the target frame's components, same unit; (3,) for single inputs.
    """
    q, single = _as2d(q_xyzw, 4)
    v2, _ = _as2d(v, 3)
    out = np.empty((max(len(q), len(v2)), 3))
    _rotate(_rows(q, len(out)), _rows(v2, len(out)), False, out)
    return out[0] if single and out.shape[0] == 1 else out


def quat_rotate_inverse(q_xyzw, v):
    """Rotate vectors by the inverse quaternions: v_body = q* v q.

    Parameters
    ----------
    q_xyzw : array_like, shape (N, 4) or (4,)
        Unit quaternions, scalar last, mapping body components to the target frame.
    v : array_like, shape (N, 3) or (3,)
        Vectors in the target frame's components (any unit).

    Returns
    -------
    ndarray, shape (N, 3) or (3,)
        The vectors in body components, same unit; (3,) for single inputs.
    """
    q, single = _as2d(q_xyzw, 4)
    v2, _ = _as2d(v, 3)
    out = np.empty((max(len(q), len(v2)), 3))
    _rotate(_rows(q, len(out)), _rows(v2, len(out)), True, out)
    return out[0] if single and out.shape[0] == 1 else out


@njit(**JIT)
def _cross_batch(a, b, out):
    for i in range(out.shape[0]):
        ia = i if a.shape[0] > 1 else 0
        ib = i if b.shape[0] > 1 else 0
        out[i, 0], out[i, 1], out[i, 2] = K.cross(a[ia, 0], a[ia, 1], a[ia, 2], b[ib, 0], b[ib, 1], b[ib, 2])


def cross(a, b):
    """Row-wise cross product a x b (the numba kernel; fast for small N).

    Parameters
    ----------
    a, b : array_like, shape (N, 3) or (3,)
        Vectors; a row count of 1 broadcasts against the other argument.

    Returns
    -------
    ndarray, shape (N, 3)
        a x b, in the product of the inputs' units.
    """
    a2 = np.ascontiguousarray(np.atleast_2d(a), dtype=np.float64)
    b2 = np.ascontiguousarray(np.atleast_2d(b), dtype=np.float64)
    out = np.empty((max(a2.shape[0], b2.shape[0]), 3))
    _cross_batch(a2, b2, out)
    return out


@njit(**JIT)
def _qmul_batch(a, b, out):
    for i in range(out.shape[0]):
        ia = i if a.shape[0] > 1 else 0
        ib = i if b.shape[0] > 1 else 0
        ax, ay, az, aw = a[ia, 0], a[ia, 1], a[ia, 2], a[ia, 3]
        bx, by, bz, bw = b[ib, 0], b[ib, 1], b[ib, 2], b[ib, 3]
        out[i, 0] = aw * bx + bw * ax + ay * bz - az * by
        out[i, 1] = aw * by + bw * ay + az * bx - ax * bz
        out[i, 2] = aw * bz + bw * az + ax * by - ay * bx
        out[i, 3] = aw * bw - ax * bx - ay * by - az * bz


def quat_multiply(a_xyzw, b_xyzw):
    """Hamilton product a * b of scalar-last quaternions (rotation b first, then a).

    Parameters
    ----------
    a_xyzw, b_xyzw : array_like, shape (N, 4) or (4,)
        Quaternions (x, y, z, w); a row count of 1 broadcasts.

    Returns
    -------
    ndarray, shape (N, 4)
        The product, scalar last.
    """
    a2 = np.ascontiguousarray(np.atleast_2d(a_xyzw), dtype=np.float64)
    b2 = np.ascontiguousarray(np.atleast_2d(b_xyzw), dtype=np.float64)
    out = np.empty((max(a2.shape[0], b2.shape[0]), 4))
    _qmul_batch(a2, b2, out)
    return out


@njit(**JIT)
def _qfrommat_batch(C, out):
    for i in range(C.shape[0]):
        m = C[i]
        tr = m[0, 0] + m[1, 1] + m[2, 2]
        if tr > 0.0:
            s = 2.0 * math.sqrt(tr + 1.0)
            w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
        elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
            s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
            w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
        elif m[1, 1] > m[2, 2]:
            s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
            w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
        else:
            s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
            w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = x, y, z, w


def quat_from_matrix(C):
    """Quaternions of rotation matrices (Shepperd's method).

    Parameters
    ----------
    C : array_like, shape (N, 3, 3) or (3, 3)
        Proper rotation matrices.

    Returns
    -------
    ndarray, shape (N, 4)
        Unit quaternions (x, y, z, w) of the same rotations.
    """
    C2 = np.ascontiguousarray(np.reshape(C, (-1, 3, 3)), dtype=np.float64)
    out = np.empty((C2.shape[0], 4))
    _qfrommat_batch(C2, out)
    return out


@njit(**JIT)
def _rotvec_batch(v, out):
    for i in range(v.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = K.rotvec_quaternion(v[i, 0], v[i, 1], v[i, 2])


def quat_from_rotvec(v):
    """Quaternions of rotation vectors (axis times angle).

    The numba kernel (the sensor models call it every tick at N = 1, where numpy's per-call cost
    was most of it); its arithmetic is numpy's (the norm summed in order, libm's sin and cos),
    so results are bit-identical to the vectorised numpy form this replaced
    (tests/unit/sat_dynamics/test_attitude_kernels.py).

    Parameters
    ----------
    v : array_like, shape (N, 3) or (3,)
        Rotation vectors [rad].

    Returns
    -------
    ndarray, shape (N, 4)
        Unit quaternions (x, y, z, w); a series expansion is used below 1e-8 rad.
    """
    v2, _ = _as2d(v, 3)
    out = np.empty((len(v2), 4))
    _rotvec_batch(v2, out)
    return out


@njit(error_model="numpy", **JIT)
def _orbital_frame_batch(r, v, out):
    for i in range(r.shape[0]):
        rx, ry, rz = r[i, 0], r[i, 1], r[i, 2]
        rn = math.sqrt((rx * rx + ry * ry) + rz * rz)
        zx, zy, zz = rx / rn, ry / rn, rz / rn
        yx, yy, yz = K.cross(rx, ry, rz, v[i, 0], v[i, 1], v[i, 2])
        yn = math.sqrt((yx * yx + yy * yy) + yz * yz)
        yx, yy, yz = yx / yn, yy / yn, yz / yn
        out[i, 0, 0], out[i, 0, 1], out[i, 0, 2] = K.cross(yx, yy, yz, zx, zy, zz)
        out[i, 1, 0], out[i, 1, 1], out[i, 1, 2] = yx, yy, yz
        out[i, 2, 0], out[i, 2, 1], out[i, 2, 2] = zx, zy, zz


def orbital_frame(r_eci, v_eci):
    """Orbital frame (OSK) of paper A at the given orbit states [A, sec. 3, A-2].

    Z0 along r (zenith), Y0 along r x v (orbit normal), X0 = Y0 x Z0 (along-track). The numba
    kernel, bit-identical to the numpy form it replaced (as `quat_from_rotvec`).

    Parameters
    ----------
    r_eci : array_like, shape (N, 3) or (3,)
        Position in ECI [m].
    v_eci : array_like, shape (N, 3) or (3,)
        Velocity in ECI [m/s].

    Returns
    -------
    ndarray, shape (N, 3, 3)
        Rows X0, Y0, Z0 in ECI components: the matrix maps ECI components to orbital components.
    """
    r = _as2d(r_eci, 3)[0]
    v = _as2d(v_eci, 3)[0]
    n = max(len(r), len(v))
    out = np.empty((n, 3, 3))
    _orbital_frame_batch(_rows(r, n), _rows(v, n), out)
    return out


def attitude_to_orbital(q_body_to_eci, r_eci, v_eci):
    """Attitude of the body relative to the orbital frame (A-2).

    Parameters
    ----------
    q_body_to_eci : array_like, shape (N, 4)
        Quaternions body -> ECI (x, y, z, w).
    r_eci : array_like, shape (N, 3)
        Position in ECI [m].
    v_eci : array_like, shape (N, 3)
        Velocity in ECI [m/s].

    Returns
    -------
    ndarray, shape (N, 4)
        Quaternions body -> orbital frame (x, y, z, w).
    """
    return quat_multiply(quat_from_matrix(orbital_frame(r_eci, v_eci)), q_body_to_eci)


def attitude_from_orbital(q_body_to_orbital, r_eci, v_eci):
    """Attitude body -> ECI of an attitude given relative to the orbital frame (inverse of
    `attitude_to_orbital`).

    Parameters
    ----------
    q_body_to_orbital : array_like, shape (N, 4)
        Quaternions body -> orbital frame (x, y, z, w).
    r_eci : array_like, shape (N, 3)
        Position in ECI [m].
    v_eci : array_like, shape (N, 3)
        Velocity in ECI [m/s].

    Returns
    -------
    ndarray, shape (N, 4)
        Quaternions body -> ECI (x, y, z, w).
    """
    q_eo = quat_from_matrix(np.transpose(orbital_frame(r_eci, v_eci), (0, 2, 1)))
    return quat_multiply(q_eo, q_body_to_orbital)


def pitch_roll_yaw(q_body_to_orbital):
    """Pitch, roll and yaw of the body relative to the orbital frame (A-3).

    Pitch about Y0, then roll about the new x, then yaw about the new z (intrinsic Y-X-Z, the
    sequence of paper B's (48) and (52)).

    Parameters
    ----------
    q_body_to_orbital : array_like, shape (N, 4)
        Quaternions body -> orbital frame (x, y, z, w).

    Returns
    -------
    ndarray, shape (N, 3)
        (pitch, roll, yaw) [rad].
    """
    # imported here: scipy.spatial is about 0.3 s of every node's start-up, and the tick chain
    # never calls this (the recorder and the analysis do)
    from scipy.spatial.transform import Rotation
    return Rotation.from_quat(q_body_to_orbital).as_euler("YXZ")


def relative_rate_body(omega_bn_b, q_body_to_eci, r_eci, v_eci):
    """Angular velocity of the body relative to the orbital frame, in body axes (A-1).

    omega_rel = omega - q* (n Y0) q, with n = |r x v| / |r|^2 the orbital frame's rate about Y0.

    Parameters
    ----------
    omega_bn_b : array_like, shape (N, 3)
        Inertial angular velocity of the body, body axes [rad/s].
    q_body_to_eci : array_like, shape (N, 4)
        Quaternions body -> ECI (x, y, z, w).
    r_eci : array_like, shape (N, 3)
        Position in ECI [m].
    v_eci : array_like, shape (N, 3)
        Velocity in ECI [m/s].

    Returns
    -------
    ndarray, shape (N, 3)
        Relative angular velocity, body axes [rad/s].
    """
    h = cross(r_eci, v_eci)
    n = np.linalg.norm(h, axis=-1, keepdims=True) / np.sum(np.asarray(r_eci) ** 2, axis=-1, keepdims=True)
    y0 = h / np.linalg.norm(h, axis=-1, keepdims=True)
    return np.asarray(omega_bn_b) - quat_rotate_inverse(q_body_to_eci, n * y0)
