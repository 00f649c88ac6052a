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
    """Cross product a x b of two vectors given as scalars.

    Parameters
    ----------
    ax, ay, az, bx, by, bz : float
        Components of a and b (any units).

    Returns
    -------
    tuple of float
        (x, y, z) of a x b.
    """
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(error_model="numpy", **JIT)
def rotvec_quaternion(x, y, z):
    """Quaternion of a rotation vector (axis times angle) given as scalars.

    Parameters
    ----------
    x, y, z : float
        Rotation vector [rad].

    Returns
    -------
    tuple of float
        (x, y, z, w), unit; below 1e-8 rad the sine over the angle is its series 1/2 - a^2/48.
    """
    ang = math.sqrt((x * x + y * y) + z * z)
    k = 0.5 - ang * ang / 48.0 if ang < 1e-8 else math.sin(0.5 * ang) / ang
    return x * k, y * k, z * k, math.cos(0.5 * ang)


@njit(**JIT)
def rotate_body_to_eci(qx, qy, qz, qw, vx, vy, vz):
    """Rotate a body vector into ECI: v_eci = R(q) v_body.

    Parameters
    ----------
    qx, qy, qz, qw : float
        Unit quaternion body -> ECI, scalar last.
    vx, vy, vz : float
        Vector in body axes (any unit).

    Returns
    -------
    tuple of float
        (x, y, z) of the vector in ECI, same unit.
    """
    # t = 2 q_v x v ; v' = v + w t + q_v x t
    tx, ty, tz = cross(qx, qy, qz, vx, vy, vz)
    tx *= 2.0
    ty *= 2.0
    tz *= 2.0
    ux, uy, uz = cross(qx, qy, qz, tx, ty, tz)
    return vx + qw * tx + ux, vy + qw * ty + uy, vz + qw * tz + uz


@njit(**JIT)
def rotate_eci_to_body(qx, qy, qz, qw, vx, vy, vz):
    """Rotate an ECI vector into body axes: v_body = R(q)^T v_eci.

    Parameters
    ----------
    qx, qy, qz, qw : float
        Unit quaternion body -> ECI, scalar last.
    vx, vy, vz : float
        Vector in ECI (any unit).

    Returns
    -------
    tuple of float
        (x, y, z) of the vector in body axes, same unit.
    """
    return rotate_body_to_eci(-qx, -qy, -qz, qw, vx, vy, vz)


@njit(**JIT)
def circular_orbit(t_s, a_m, n_rad_s, incl_rad, raan_rad, u0_rad):
    """Position and velocity on a circular orbit, u = u0 + n t [A, eq. (10), A-9].

    Parameters
    ----------
    t_s : float
        Time since the epoch [s].
    a_m : float
        Orbit radius [m].
    n_rad_s : float
        Mean motion [rad/s].
    incl_rad, raan_rad, u0_rad : float
        Inclination, right ascension of the ascending node, argument of latitude at t = 0 [rad].

    Returns
    -------
    tuple of float
        (rx, ry, rz) [m] and (vx, vy, vz) [m/s] in ECI.
    """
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
    """Field of a centred dipole, B(r) = (R^3 / |r|^5) (3 (m . r) r - |r|^2 m).

    m is given as the field in tesla at the reference radius R, in the frame of r (IGRF degree 1;
    the paper's axial dipole [A, eq. (10)] is m = (0, 0, -B0), A-7).

    Parameters
    ----------
    rx, ry, rz : float
        Position [m].
    mx, my, mz : float
        Dipole vector at the reference radius [T].
    r_ref_m : float
        Reference radius R [m].

    Returns
    -------
    tuple of float
        (Bx, By, Bz) in the frame of r [T].
    """
    r2 = rx * rx + ry * ry + rz * rz
    rn = math.sqrt(r2)
    f = r_ref_m ** 3 / (r2 * r2 * rn)
    md = 3.0 * (mx * rx + my * ry + mz * rz)
    return f * (md * rx - r2 * mx), f * (md * ry - r2 * my), f * (md * rz - r2 * mz)


@njit(**JIT)
def field_eci(t_s, rx, ry, rz, f0, f1, f2, earth_rate, earth_angle0, r_ref_m, mode):
    """Analytic geomagnetic field in ECI.

    Mode 0: the dipole (f0, f1, f2) fixed in the Earth, rotated by the angle
    earth_angle0 + earth_rate t about z; mode 1: the constant ECI vector (f0, f1, f2) (tests:
    "field frozen in ECI").

    Parameters
    ----------
    t_s : float
        Time since the epoch [s].
    rx, ry, rz : float
        Position in ECI [m].
    f0, f1, f2 : float
        Earth-fixed dipole at the reference radius (mode 0) or ECI field (mode 1) [T].
    earth_rate : float
        Earth rotation rate [rad/s].
    earth_angle0 : float
        Earth rotation angle at the epoch [rad].
    r_ref_m : float
        Reference radius of the dipole [m].
    mode : int
        0 dipole, 1 frozen ECI vector.

    Returns
    -------
    tuple of float
        (Bx, By, Bz) in ECI [T].
    """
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
    """Gravity-gradient torque (3 mu / r^5) r_b x (J r_b), the vector form [A, eq. (2)] (the printed
    components (3) have the opposite sign, A-4).

    Parameters
    ----------
    rbx, rby, rbz : float
        Position of the spacecraft from the Earth's centre, body axes [m].
    J : ndarray, shape (3, 3)
        Inertia tensor, body axes [kg m^2].
    mu : float
        Gravitational parameter [m^3/s^2].

    Returns
    -------
    tuple of float
        (Tx, Ty, Tz) body axes [N m].
    """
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
    """Time derivatives of the rigid-body state: q_dot = q (x) (omega, 0) / 2 and
    J omega_dot = T - omega x J omega.

    Parameters
    ----------
    qx, qy, qz, qw : float
        Quaternion body -> ECI, scalar last.
    wx, wy, wz : float
        Inertial angular velocity, body axes [rad/s].
    tx, ty, tz : float
        Total external torque, body axes [N m].
    J, Jinv : ndarray, shape (3, 3)
        Inertia tensor [kg m^2] and its inverse.

    Returns
    -------
    tuple of float
        (dqx, dqy, dqz, dqw) [1/s] and (dwx, dwy, dwz) [rad/s^2].
    """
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
    """Time derivatives of a gyrostat: the body with wheels on fixed axes (`sat_dynamics.wheels`).

    q_dot = q (x) (omega, 0) / 2; h_dot_i = u_i - c Omega_i with Omega_i = h_i / Is_i - a_i . omega;
    J omega_dot = T - omega x (J omega + A h) - A h_dot.

    Parameters
    ----------
    qx, qy, qz, qw : float
        Quaternion body -> ECI, scalar last.
    wx, wy, wz : float
        Inertial angular velocity of the body, body axes [rad/s].
    tx, ty, tz : float
        External torque, body axes [N m].
    J, Jinv : ndarray, shape (3, 3)
        Inertia tensor without the wheels' axial inertia [kg m^2] and its inverse.
    A : ndarray, shape (3, n_w)
        Wheel spin axes, body axes (unit columns).
    Is : ndarray, shape (n_w,)
        Axial inertia of each wheel [kg m^2].
    c : float
        Viscous bearing friction coefficient [N m s/rad].
    h : ndarray, shape (n_w,)
        Wheel axial angular momenta [N m s].
    u : ndarray, shape (n_w,)
        Motor torques [N m].
    dh : ndarray, shape (n_w,)
        Output: h_dot [N m], written in place.

    Returns
    -------
    tuple of float
        (dqx, dqy, dqz, dqw) [1/s] and (dwx, dwy, dwz) [rad/s^2]; h_dot is in `dh`.
    """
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


# ------------------------------------------------------------------ trajectory-table interpolation
# Tables (sat_dynamics.trajectory) hold per-run channels at uniform nodes t_j = j h, j = 0..M-1,
# as (U, M, 3) or (U, M) arrays; `row` selects the run's table row.

@njit(**JIT)
def _interval(t_s, h_s, n_nodes):
    """Node interval [t_k, t_k+1] of t and the normalised offset s = (t - t_k) / h, k clamped to
    [0, M-2] (s may leave [0, 1] at the table's ends: extrapolation, which callers prevent)."""
    k = int(math.floor(t_s / h_s))
    if k < 0:
        k = 0
    elif k > n_nodes - 2:
        k = n_nodes - 2
    return k, (t_s - k * h_s) / h_s


@njit(**JIT)
def _hermite_sum(r, v, row, k, w0, w1, w2, w3):
    """w0 r_k + w1 v_k + w2 r_k+1 + w3 v_k+1 of row `row` (3 components)."""
    a0 = r[row, k]
    a1 = r[row, k + 1]
    b0 = v[row, k]
    b1 = v[row, k + 1]
    return (w0 * a0[0] + w1 * b0[0] + w2 * a1[0] + w3 * b1[0],
            w0 * a0[1] + w1 * b0[1] + w2 * a1[1] + w3 * b1[1],
            w0 * a0[2] + w1 * b0[2] + w2 * a1[2] + w3 * b1[2])


@njit(**JIT)
def hermite_position(r, v, row, t_s, h_s):
    """Position from the cubic Hermite interpolant of a trajectory table.

    p(s) = h00 r_k + h10 h v_k + h01 r_k+1 + h11 h v_k+1, s = (t - t_k) / h, with h00 = 2s^3 -
    3s^2 + 1, h10 = s^3 - 2s^2 + s, h01 = -2s^3 + 3s^2, h11 = s^3 - s^2; error <= h^4
    max|d4r/dt4| / 384.

    Parameters
    ----------
    r : ndarray, shape (U, M, 3)
        Position nodes [m] at t_j = j h.
    v : ndarray, shape (U, M, 3)
        Velocity nodes [m/s].
    row : int
        Table row of the run.
    t_s : float
        Time [s], inside the table.
    h_s : float
        Node spacing [s].

    Returns
    -------
    tuple of float
        (x, y, z) [m].
    """
    k, s = _interval(t_s, h_s, r.shape[1])
    s2 = s * s
    s3 = s2 * s
    return _hermite_sum(r, v, row, k, 2.0 * s3 - 3.0 * s2 + 1.0, (s3 - 2.0 * s2 + s) * h_s,
                        -2.0 * s3 + 3.0 * s2, (s3 - s2) * h_s)


@njit(**JIT)
def hermite_state(r, v, row, t_s, h_s):
    """Position (`hermite_position`) and velocity, the interpolant's time derivative (error O(h^3)).

    Parameters
    ----------
    r : ndarray, shape (U, M, 3)
        Position nodes [m].
    v : ndarray, shape (U, M, 3)
        Velocity nodes [m/s].
    row : int
        Table row of the run.
    t_s : float
        Time [s], inside the table.
    h_s : float
        Node spacing [s].

    Returns
    -------
    tuple of float
        (x, y, z) [m] and (vx, vy, vz) [m/s].
    """
    x, y, z = hermite_position(r, v, row, t_s, h_s)
    k, s = _interval(t_s, h_s, r.shape[1])
    s2 = s * s
    d00 = (6.0 * s2 - 6.0 * s) / h_s
    vx, vy, vz = _hermite_sum(r, v, row, k, d00, 3.0 * s2 - 4.0 * s + 1.0, -d00, 3.0 * s2 - 2.0 * s)
    return x, y, z, vx, vy, vz


@njit(**JIT)
def _lagrange_weights(t_s, h_s, n_nodes):
    """First node j0 of the 4-point stencil around t (nodes k-1 .. k+2, shifted inside the
    table at its ends) and the cubic Lagrange weights at x = (t - t_j0) / h."""
    k, _ = _interval(t_s, h_s, n_nodes)
    j0 = k - 1
    if j0 < 0:
        j0 = 0
    elif j0 > n_nodes - 4:
        j0 = n_nodes - 4
    x = t_s / h_s - j0
    x1 = x - 1.0
    x2 = x - 2.0
    x3 = x - 3.0
    return j0, (-x1 * x2 * x3 / 6.0, 0.5 * x * x2 * x3, -0.5 * x * x1 * x3, x * x1 * x2 / 6.0)


@njit(**JIT)
def lagrange_vector(tab, row, t_s, h_s):
    """4-point cubic Lagrange interpolation of a vector channel of a trajectory table.

    Error <= (9/384) h^4 max|f''''| inside the table.

    Parameters
    ----------
    tab : ndarray, shape (U, M, 3)
        Channel nodes at t_j = j h (any unit).
    row : int
        Table row of the run.
    t_s : float
        Time [s], inside the table.
    h_s : float
        Node spacing [s].

    Returns
    -------
    tuple of float
        The three interpolated components, unit of `tab`.
    """
    j0, w = _lagrange_weights(t_s, h_s, tab.shape[1])
    a, b, c, d = tab[row, j0], tab[row, j0 + 1], tab[row, j0 + 2], tab[row, j0 + 3]
    return (w[0] * a[0] + w[1] * b[0] + w[2] * c[0] + w[3] * d[0],
            w[0] * a[1] + w[1] * b[1] + w[2] * c[1] + w[3] * d[1],
            w[0] * a[2] + w[1] * b[2] + w[2] * c[2] + w[3] * d[2])


@njit(**JIT)
def lagrange_scalar(tab, row, t_s, h_s):
    """`lagrange_vector` for a scalar channel.

    Parameters
    ----------
    tab : ndarray, shape (U, M)
        Channel nodes at t_j = j h (any unit).
    row : int
        Table row of the run.
    t_s : float
        Time [s], inside the table.
    h_s : float
        Node spacing [s].

    Returns
    -------
    float
        The interpolated value, unit of `tab`.
    """
    j0, w = _lagrange_weights(t_s, h_s, tab.shape[1])
    return (w[0] * tab[row, j0] + w[1] * tab[row, j0 + 1] + w[2] * tab[row, j0 + 2]
            + w[3] * tab[row, j0 + 3])
