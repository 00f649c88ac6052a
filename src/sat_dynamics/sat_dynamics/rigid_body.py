"""Rigid-body attitude propagation: quaternion kinematics + Euler's equations, fixed-step RK4.

`propagate` advances N runs at once (leading run axis) over a whole number of integration steps
with the actuator dipole and the held environment torques constant (zero-order hold over the
control tick). At every RK4 stage it evaluates, with the stage attitude and the stage orbital
position: the magnetorquer torque m x B_body, with the ECI field held at its value at the start
of the step and rotated into body axes at the stage (the reference's semantics), and the
gravity-gradient torque [A, eq. (2)]. The quaternion is renormalised after every step.
"""
import math

import numpy as np
from numba import njit

from . import kernels as K
from .kernels import JIT

FIELD_DIPOLE = 0
FIELD_FROZEN_ECI = 1


@njit(**JIT)
def _stage(qx, qy, qz, qw, wx, wy, wz, bex, bey, bez, mx, my, mz, thx, thy, thz,
           J, Jinv, rx, ry, rz, mu, gg_on):
    """Rates at one RK4 stage; (rx, ry, rz) is the ECI position at the stage time."""
    bx, by, bz = K.rotate_eci_to_body(qx, qy, qz, qw, bex, bey, bez)
    tx, ty, tz = K.cross(mx, my, mz, bx, by, bz)
    tx += thx
    ty += thy
    tz += thz
    if gg_on:
        rbx, rby, rbz = K.rotate_eci_to_body(qx, qy, qz, qw, rx, ry, rz)
        gx, gy, gz = K.gravity_gradient(rbx, rby, rbz, J, mu)
        tx += gx
        ty += gy
        tz += gz
    return K.attitude_rates(qx, qy, qz, qw, wx, wy, wz, tx, ty, tz, J, Jinv)


@njit(**JIT)
def _propagate(q, w, step0, n_steps, dt_ns, dipole, torque_held, J, Jinv, orbit, field,
               r_ref_m, field_mode, mu, gg_on):
    n_runs = q.shape[0]
    h = dt_ns / 1e9
    h2 = 0.5 * h
    for i in range(n_runs):
        qx, qy, qz, qw = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        wx, wy, wz = w[i, 0], w[i, 1], w[i, 2]
        mx, my, mz = dipole[i, 0], dipole[i, 1], dipole[i, 2]
        thx, thy, thz = torque_held[i, 0], torque_held[i, 1], torque_held[i, 2]
        Ji = J[i]
        Jinvi = Jinv[i]
        orb = orbit[i]
        fld = field[i]
        for j in range(n_steps):
            t = ((step0 + j) * dt_ns) / 1e9
            rx, ry, rz, _, _, _ = K.circular_orbit(t, orb[0], orb[1], orb[2], orb[3], orb[4])
            bex, bey, bez = K.field_eci(t, rx, ry, rz, fld[0], fld[1], fld[2], fld[3], fld[4],
                                        r_ref_m, field_mode)
            # the stages' orbital positions: t, t + h/2 (stages 2 and 3 share it), t + h
            mhx, mhy, mhz, _, _, _ = K.circular_orbit(t + h2, orb[0], orb[1], orb[2], orb[3], orb[4])
            ehx, ehy, ehz, _, _, _ = K.circular_orbit(t + h, orb[0], orb[1], orb[2], orb[3], orb[4])
            a = _stage(qx, qy, qz, qw, wx, wy, wz, bex, bey, bez, mx, my, mz, thx, thy, thz,
                       Ji, Jinvi, rx, ry, rz, mu, gg_on)
            b = _stage(qx + h2 * a[0], qy + h2 * a[1], qz + h2 * a[2], qw + h2 * a[3],
                       wx + h2 * a[4], wy + h2 * a[5], wz + h2 * a[6], bex, bey, bez,
                       mx, my, mz, thx, thy, thz, Ji, Jinvi, mhx, mhy, mhz, mu, gg_on)
            c = _stage(qx + h2 * b[0], qy + h2 * b[1], qz + h2 * b[2], qw + h2 * b[3],
                       wx + h2 * b[4], wy + h2 * b[5], wz + h2 * b[6], bex, bey, bez,
                       mx, my, mz, thx, thy, thz, Ji, Jinvi, mhx, mhy, mhz, mu, gg_on)
            d = _stage(qx + h * c[0], qy + h * c[1], qz + h * c[2], qw + h * c[3],
                       wx + h * c[4], wy + h * c[5], wz + h * c[6], bex, bey, bez,
                       mx, my, mz, thx, thy, thz, Ji, Jinvi, ehx, ehy, ehz, mu, gg_on)
            s = h / 6.0
            qx += s * (a[0] + 2.0 * b[0] + 2.0 * c[0] + d[0])
            qy += s * (a[1] + 2.0 * b[1] + 2.0 * c[1] + d[1])
            qz += s * (a[2] + 2.0 * b[2] + 2.0 * c[2] + d[2])
            qw += s * (a[3] + 2.0 * b[3] + 2.0 * c[3] + d[3])
            wx += s * (a[4] + 2.0 * b[4] + 2.0 * c[4] + d[4])
            wy += s * (a[5] + 2.0 * b[5] + 2.0 * c[5] + d[5])
            wz += s * (a[6] + 2.0 * b[6] + 2.0 * c[6] + d[6])
            nq = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
            qx /= nq
            qy /= nq
            qz /= nq
            qw /= nq
        q[i, 0], q[i, 1], q[i, 2], q[i, 3] = qx, qy, qz, qw
        w[i, 0], w[i, 1], w[i, 2] = wx, wy, wz


def propagate(q, w, step0, n_steps, plant, dipole_Am2, torque_held_Nm):
    """Advance attitudes in place by `n_steps` RK4 steps starting at global step `step0`.

    q: (N, 4) body->ECI quaternions (x, y, z, w); w: (N, 3) omega_BN_B [rad/s];
    plant: a `Plant` (inertia, orbit, field, step); dipole_Am2, torque_held_Nm: (N, 3), held.
    """
    _propagate(q, w, int(step0), int(n_steps), int(plant.dt_ns),
               np.ascontiguousarray(dipole_Am2, dtype=np.float64),
               np.ascontiguousarray(torque_held_Nm, dtype=np.float64),
               plant.inertia, plant.inertia_inv, plant.orbit, plant.field,
               float(plant.r_ref_m), int(plant.field_mode), float(plant.mu), bool(plant.gravity_gradient))
