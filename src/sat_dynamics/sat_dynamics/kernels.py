"""Scalar physics kernels compiled with numba: the single source of truth of the plant physics.

Every public function of sat_dynamics (and the RK4 propagator) calls these; nodes, the
in-process driver and the batch driver therefore evaluate bit-identical arithmetic. Vectors are
passed as scalars and returned as tuples so the hot loop allocates nothing.

Conventions: quaternions are scalar-last (x, y, z, w) like ROS and scipy; q maps body vectors
to ECI (v_eci = q v_body q*). SI units throughout.
"""
import math

from numba import njit

JIT = dict(cache=True, nogil=True, fastmath=False)


@njit(**JIT)
def cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(**JIT)
def rotate_body_to_eci(qx, qy, qz, qw, vx, vy, vz):
    """v_eci = R(q) v_body for a unit quaternion."""
    # t = 2 q_v x v ; v' = v + w t + q_v x t
    tx, ty, tz = cross(qx, qy, qz, vx, vy, vz)
    tx *= 2.0
    ty *= 2.0
    tz *= 2.0
    ux, uy, uz = cross(qx, qy, qz, tx, ty, tz)
    return vx + qw * tx + ux, vy + qw * ty + uy, vz + qw * tz + uz


@njit(**JIT)
def rotate_eci_to_body(qx, qy, qz, qw, vx, vy, vz):
    """v_body = R(q)^T v_eci for a unit quaternion."""
    return rotate_body_to_eci(-qx, -qy, -qz, qw, vx, vy, vz)


@njit(**JIT)
def circular_orbit(t_s, a_m, n_rad_s, incl_rad, raan_rad, u0_rad):
    """ECI position [m] and velocity [m/s] on a circular orbit, u = u0 + n t [A, eq. (10), A-9]."""
    u = u0_rad + n_rad_s * t_s
    cu = math.cos(u)
    su = math.sin(u)
    ci = math.cos(incl_rad)
    si = math.sin(incl_rad)
    co = math.cos(raan_rad)
    so = math.sin(raan_rad)
    # position = a (cos u * P + sin u * Q) with P the node line, Q = h x P
    px, py, pz = co, so, 0.0
    qx, qy, qz = -so * ci, co * ci, si
    v = a_m * n_rad_s
    return (a_m * (cu * px + su * qx), a_m * (cu * py + su * qy), a_m * (cu * pz + su * qz),
            v * (-su * px + cu * qx), v * (-su * py + cu * qy), v * (-su * pz + cu * qz))


@njit(**JIT)
def dipole_field(rx, ry, rz, mx, my, mz, r_ref_m):
    """Centred dipole B(r) = (R^3/|r|^5) (3 (m.r) r - |r|^2 m) [T]; m is the dipole vector in
    tesla at the reference radius, in the same frame as r (IGRF degree 1; [A, eq. (10)] is
    m = (0, 0, -B0))."""
    r2 = rx * rx + ry * ry + rz * rz
    rn = math.sqrt(r2)
    f = r_ref_m ** 3 / (r2 * r2 * rn)
    md = 3.0 * (mx * rx + my * ry + mz * rz)
    return f * (md * rx - r2 * mx), f * (md * ry - r2 * my), f * (md * rz - r2 * mz)


@njit(**JIT)
def field_eci(t_s, rx, ry, rz, f0, f1, f2, earth_rate, earth_angle0, r_ref_m, mode):
    """Geomagnetic field in ECI [T]. mode 0: dipole (f0..f2 = dipole in the Earth-fixed frame),
    rotated with the Earth by angle earth_angle0 + earth_rate t; mode 1: constant ECI vector
    (f0..f2 = B_eci), used by tests ("field frozen in ECI")."""
    if mode == 1:
        return f0, f1, f2
    th = earth_angle0 + earth_rate * t_s
    c = math.cos(th)
    s = math.sin(th)
    mx = c * f0 - s * f1
    my = s * f0 + c * f1
    return dipole_field(rx, ry, rz, mx, my, f2, r_ref_m)


@njit(**JIT)
def gravity_gradient(rbx, rby, rbz, J, mu):
    """Gravity-gradient torque (3 mu / r^5) r_b x (J r_b) [N m], r_b = position in body axes
    [A, eq. (2)] (the vector form; (3) prints the opposite sign, A-4)."""
    r2 = rbx * rbx + rby * rby + rbz * rbz
    rn = math.sqrt(r2)
    jx = J[0, 0] * rbx + J[0, 1] * rby + J[0, 2] * rbz
    jy = J[1, 0] * rbx + J[1, 1] * rby + J[1, 2] * rbz
    jz = J[2, 0] * rbx + J[2, 1] * rby + J[2, 2] * rbz
    k = 3.0 * mu / (r2 * r2 * rn)
    tx, ty, tz = cross(rbx, rby, rbz, jx, jy, jz)
    return k * tx, k * ty, k * tz


@njit(**JIT)
def attitude_rates(qx, qy, qz, qw, wx, wy, wz, tx, ty, tz, J, Jinv):
    """Time derivatives of (q, omega): q_dot = 1/2 q (x) (omega, 0), J omega_dot = T - omega x J omega."""
    dqx = 0.5 * (qw * wx + qy * wz - qz * wy)
    dqy = 0.5 * (qw * wy + qz * wx - qx * wz)
    dqz = 0.5 * (qw * wz + qx * wy - qy * wx)
    dqw = -0.5 * (qx * wx + qy * wy + qz * wz)
    hx = J[0, 0] * wx + J[0, 1] * wy + J[0, 2] * wz
    hy = J[1, 0] * wx + J[1, 1] * wy + J[1, 2] * wz
    hz = J[2, 0] * wx + J[2, 1] * wy + J[2, 2] * wz
    cx, cy, cz = cross(wx, wy, wz, hx, hy, hz)
    ex = tx - cx
    ey = ty - cy
    ez = tz - cz
    return (dqx, dqy, dqz, dqw,
            Jinv[0, 0] * ex + Jinv[0, 1] * ey + Jinv[0, 2] * ez,
            Jinv[1, 0] * ex + Jinv[1, 1] * ey + Jinv[1, 2] * ez,
            Jinv[2, 0] * ex + Jinv[2, 1] * ey + Jinv[2, 2] * ez)


@njit(**JIT)
def gyrostat_rates(qx, qy, qz, qw, wx, wy, wz, tx, ty, tz, J, Jinv, A, Is, c, h, u, dh):
    """Time derivatives of a gyrostat (body + wheels on fixed axes, sat_dynamics.wheels):
    q_dot = 1/2 q (x) (omega, 0), h_dot_i = u_i - c Omega_i (written into dh),
    J omega_dot = T - omega x (J omega + A h) - A h_dot, Omega_i = h_i / Is_i - a_i . omega.
    A: (3, n_w) spin axes, body axes; J excludes the wheels' axial inertia (it is in h)."""
    dqx = 0.5 * (qw * wx + qy * wz - qz * wy)
    dqy = 0.5 * (qw * wy + qz * wx - qx * wz)
    dqz = 0.5 * (qw * wz + qx * wy - qy * wx)
    dqw = -0.5 * (qx * wx + qy * wy + qz * wz)
    ahx = 0.0
    ahy = 0.0
    ahz = 0.0
    adx = 0.0
    ady = 0.0
    adz = 0.0
    for i in range(h.shape[0]):
        ax, ay, az = A[0, i], A[1, i], A[2, i]
        hi = h[i]
        d = u[i] - c * (hi / Is[i] - (ax * wx + ay * wy + az * wz))
        dh[i] = d
        ahx += ax * hi
        ahy += ay * hi
        ahz += az * hi
        adx += ax * d
        ady += ay * d
        adz += az * d
    hx = J[0, 0] * wx + J[0, 1] * wy + J[0, 2] * wz + ahx
    hy = J[1, 0] * wx + J[1, 1] * wy + J[1, 2] * wz + ahy
    hz = J[2, 0] * wx + J[2, 1] * wy + J[2, 2] * wz + ahz
    cx, cy, cz = cross(wx, wy, wz, hx, hy, hz)
    ex = tx - cx - adx
    ey = ty - cy - ady
    ez = tz - cz - adz
    return (dqx, dqy, dqz, dqw,
            Jinv[0, 0] * ex + Jinv[0, 1] * ey + Jinv[0, 2] * ez,
            Jinv[1, 0] * ex + Jinv[1, 1] * ey + Jinv[1, 2] * ez,
            Jinv[2, 0] * ex + Jinv[2, 1] * ey + Jinv[2, 2] * ez)
