"""Rigid-body attitude propagation: quaternion kinematics + Euler's equations, fixed-step RK4.

`propagate` advances N runs at once (leading run axis) over a whole number of integration steps
with the actuator dipole and the held environment torques constant (zero-order hold over the
control tick). At every RK4 stage it evaluates, with the stage attitude and the stage orbital
position: the magnetorquer torque m x B_body, with the ECI field held at its value at the start
of the step and rotated into body axes at the stage (the reference's semantics), and the
gravity-gradient torque [A, eq. (2)]. The quaternion is renormalised after every step.

The stage positions and the step-start field come from the analytic circular orbit and dipole
(`trajectory.mode: analytic`, the papers' world) or, in `trajectory.mode: table`, from the run's
trajectory table (`_table_inputs`, sat_dynamics.trajectory): cubic Hermite position from the
(r, v) nodes, 4-point Lagrange field. The mode is a compile-time branch (the table arguments are
None or arrays), so the analytic loop compiles to the code it was before tables existed.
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


@njit(inline="always", **JIT)
def _table_inputs(t, h, row, tab_r, tab_v, tab_b, node_s):
    """The stage positions at t, t + h/2 (stages 2 and 3 share it), t + h [m] and the ECI field
    at t [T] (held over the step) from row `row` of the trajectory tables (tab_r, tab_v: position
    and velocity nodes, tab_b: field nodes, every node_s seconds): cubic Hermite, 4-point Lagrange."""
    rx, ry, rz = K.hermite_position(tab_r, tab_v, row, t, node_s)
    bex, bey, bez = K.lagrange_vector(tab_b, row, t, node_s)
    mhx, mhy, mhz = K.hermite_position(tab_r, tab_v, row, t + 0.5 * h, node_s)
    ehx, ehy, ehz = K.hermite_position(tab_r, tab_v, row, t + h, node_s)
    return rx, ry, rz, bex, bey, bez, mhx, mhy, mhz, ehx, ehy, ehz


@njit(**JIT)
def _propagate(q, w, step0, n_steps, dt_ns, dipole, torque_held, J, Jinv, orbit, field,
               r_ref_m, field_mode, mu, gg_on, rows, tab_r, tab_v, tab_b, node_s):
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
            if tab_r is None:   # analytic (a compile-time branch: tab_r is None or an array)
                rx, ry, rz, _, _, _ = K.circular_orbit(t, orb[0], orb[1], orb[2], orb[3], orb[4])
                bex, bey, bez = K.field_eci(t, rx, ry, rz, fld[0], fld[1], fld[2], fld[3], fld[4],
                                            r_ref_m, field_mode)
                # the stages' orbital positions: t, t + h/2 (stages 2 and 3 share it), t + h
                mhx, mhy, mhz, _, _, _ = K.circular_orbit(t + h2, orb[0], orb[1], orb[2], orb[3], orb[4])
                ehx, ehy, ehz, _, _, _ = K.circular_orbit(t + h, orb[0], orb[1], orb[2], orb[3], orb[4])
            else:
                (rx, ry, rz, bex, bey, bez, mhx, mhy, mhz,
                 ehx, ehy, ehz) = _table_inputs(t, h, rows[i], tab_r, tab_v, tab_b, node_s)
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


@njit(**JIT)
def _external_torque(qx, qy, qz, qw, bex, bey, bez, mx, my, mz, thx, thy, thz, J, rx, ry, rz,
                     mu, gg_on):
    """m x B_body + held torques + gravity gradient at one stage (the arithmetic of `_stage`)."""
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
    return tx, ty, tz


@njit(**JIT)
def _propagate_gyrostat(q, w, hw, step0, n_steps, dt_ns, dipole, torque_held, wheel_torque, A,
                        Is, c, J, Jinv, orbit, field, r_ref_m, field_mode, mu, gg_on, rows, tab_r,
                        tab_v, tab_b, node_s):
    """`_propagate` with the wheel momenta hw (N, n_w) in the RK4 state and the applied motor
    torques wheel_torque (N, n_w) held over the call (kernels.gyrostat_rates)."""
    n_runs = q.shape[0]
    nw = hw.shape[1]
    h = dt_ns / 1e9
    h2 = 0.5 * h
    s = h / 6.0
    for i in range(n_runs):
        qx, qy, qz, qw = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        wx, wy, wz = w[i, 0], w[i, 1], w[i, 2]
        mx, my, mz = dipole[i, 0], dipole[i, 1], dipole[i, 2]
        thx, thy, thz = torque_held[i, 0], torque_held[i, 1], torque_held[i, 2]
        Ji = J[i]
        Jinvi = Jinv[i]
        orb = orbit[i]
        fld = field[i]
        u = wheel_torque[i]
        hh = hw[i].copy()
        hs = np.empty(nw)
        ka = np.empty(nw)
        kb = np.empty(nw)
        kc = np.empty(nw)
        kd = np.empty(nw)
        for j in range(n_steps):
            t = ((step0 + j) * dt_ns) / 1e9
            if tab_r is None:   # analytic (a compile-time branch: tab_r is None or an array)
                rx, ry, rz, _, _, _ = K.circular_orbit(t, orb[0], orb[1], orb[2], orb[3], orb[4])
                bex, bey, bez = K.field_eci(t, rx, ry, rz, fld[0], fld[1], fld[2], fld[3], fld[4],
                                            r_ref_m, field_mode)
                mhx, mhy, mhz, _, _, _ = K.circular_orbit(t + h2, orb[0], orb[1], orb[2], orb[3], orb[4])
                ehx, ehy, ehz, _, _, _ = K.circular_orbit(t + h, orb[0], orb[1], orb[2], orb[3], orb[4])
            else:
                (rx, ry, rz, bex, bey, bez, mhx, mhy, mhz,
                 ehx, ehy, ehz) = _table_inputs(t, h, rows[i], tab_r, tab_v, tab_b, node_s)
            tx, ty, tz = _external_torque(qx, qy, qz, qw, bex, bey, bez, mx, my, mz, thx, thy, thz,
                                          Ji, rx, ry, rz, mu, gg_on)
            a = K.gyrostat_rates(qx, qy, qz, qw, wx, wy, wz, tx, ty, tz, Ji, Jinvi, A, Is, c, hh, u, ka)
            for k in range(nw):
                hs[k] = hh[k] + h2 * ka[k]
            sq = (qx + h2 * a[0], qy + h2 * a[1], qz + h2 * a[2], qw + h2 * a[3])
            sw = (wx + h2 * a[4], wy + h2 * a[5], wz + h2 * a[6])
            tx, ty, tz = _external_torque(sq[0], sq[1], sq[2], sq[3], bex, bey, bez, mx, my, mz,
                                          thx, thy, thz, Ji, mhx, mhy, mhz, mu, gg_on)
            b = K.gyrostat_rates(sq[0], sq[1], sq[2], sq[3], sw[0], sw[1], sw[2], tx, ty, tz,
                                 Ji, Jinvi, A, Is, c, hs, u, kb)
            for k in range(nw):
                hs[k] = hh[k] + h2 * kb[k]
            sq = (qx + h2 * b[0], qy + h2 * b[1], qz + h2 * b[2], qw + h2 * b[3])
            sw = (wx + h2 * b[4], wy + h2 * b[5], wz + h2 * b[6])
            tx, ty, tz = _external_torque(sq[0], sq[1], sq[2], sq[3], bex, bey, bez, mx, my, mz,
                                          thx, thy, thz, Ji, mhx, mhy, mhz, mu, gg_on)
            cc = K.gyrostat_rates(sq[0], sq[1], sq[2], sq[3], sw[0], sw[1], sw[2], tx, ty, tz,
                                  Ji, Jinvi, A, Is, c, hs, u, kc)
            for k in range(nw):
                hs[k] = hh[k] + h * kc[k]
            sq = (qx + h * cc[0], qy + h * cc[1], qz + h * cc[2], qw + h * cc[3])
            sw = (wx + h * cc[4], wy + h * cc[5], wz + h * cc[6])
            tx, ty, tz = _external_torque(sq[0], sq[1], sq[2], sq[3], bex, bey, bez, mx, my, mz,
                                          thx, thy, thz, Ji, ehx, ehy, ehz, mu, gg_on)
            d = K.gyrostat_rates(sq[0], sq[1], sq[2], sq[3], sw[0], sw[1], sw[2], tx, ty, tz,
                                 Ji, Jinvi, A, Is, c, hs, u, kd)
            qx += s * (a[0] + 2.0 * b[0] + 2.0 * cc[0] + d[0])
            qy += s * (a[1] + 2.0 * b[1] + 2.0 * cc[1] + d[1])
            qz += s * (a[2] + 2.0 * b[2] + 2.0 * cc[2] + d[2])
            qw += s * (a[3] + 2.0 * b[3] + 2.0 * cc[3] + d[3])
            wx += s * (a[4] + 2.0 * b[4] + 2.0 * cc[4] + d[4])
            wy += s * (a[5] + 2.0 * b[5] + 2.0 * cc[5] + d[5])
            wz += s * (a[6] + 2.0 * b[6] + 2.0 * cc[6] + d[6])
            for k in range(nw):
                hh[k] += s * (ka[k] + 2.0 * kb[k] + 2.0 * kc[k] + kd[k])
            nq = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
            qx /= nq
            qy /= nq
            qz /= nq
            qw /= nq
        q[i, 0], q[i, 1], q[i, 2], q[i, 3] = qx, qy, qz, qw
        w[i, 0], w[i, 1], w[i, 2] = wx, wy, wz
        for k in range(nw):
            hw[i, k] = hh[k]


def trajectory_arguments(plant):
    """The propagators' trajectory-table arguments of a plant.

    Parameters
    ----------
    plant : sat_dynamics.plant.Plant
        The runs' plant.

    Returns
    -------
    tuple
        (rows, tab_r, tab_v, tab_b, node_s): the table row of each run (N,), position (U, M, 3) [m],
        velocity (U, M, 3) [m/s] and field (U, M, 3) [T] nodes and the node step [s]; four None and
        1.0 without a trajectory table (numba then compiles the analytic loop).
    """
    traj = plant.trajectory
    if traj is None:
        return None, None, None, None, 1.0
    return traj.run_row, traj.r_eci_m, traj.v_eci_m_s, traj.require("field"), traj.node_step_s


def propagate(q, w, step0, n_steps, plant, dipole_Am2, torque_held_Nm, wheel_torque_Nm=None,
              h_wheels=None, wheels=None):
    """Advance attitudes in place by `n_steps` RK4 steps starting at global step `step0`.

    With no wheels (None or n_w = 0) this is the rigid-body path, bit-identical to before wheels
    existed.

    Parameters
    ----------
    q : ndarray, shape (N, 4)
        Quaternions body -> ECI (x, y, z, w), advanced in place.
    w : ndarray, shape (N, 3)
        Inertial angular velocity omega_BN_B, body axes [rad/s], advanced in place.
    step0 : int
        Global index of the first step (time = step index times the plant's step).
    n_steps : int
        Number of RK4 steps.
    plant : sat_dynamics.plant.Plant
        Inertia, orbit, field or trajectory table, step.
    dipole_Am2 : ndarray, shape (N, 3)
        Magnetorquer dipole, body axes [A m^2], held over the call.
    torque_held_Nm : ndarray, shape (N, 3)
        Environment torque, body axes [N m], held over the call.
    wheel_torque_Nm : ndarray, shape (N, n_w), optional
        Applied (already limited, `WheelSet.applied_torque`) motor torques [N m], held.
    h_wheels : ndarray, shape (N, n_w), optional
        Wheel spin momenta [N m s], advanced in place.
    wheels : sat_dynamics.wheels.WheelSet, optional
        The wheel set (default `plant.wheels`).
    """
    wheels = plant.wheels if wheels is None else wheels
    table = trajectory_arguments(plant)
    if plant.trajectory is not None:
        plant.trajectory.check_covers((int(step0) + int(n_steps)) * int(plant.dt_ns) / 1e9)
    if h_wheels is not None and wheels is not None and h_wheels.shape[1] > 0:
        if wheel_torque_Nm is None:
            wheel_torque_Nm = np.zeros_like(h_wheels)
        _propagate_gyrostat(q, w, h_wheels, int(step0), int(n_steps), int(plant.dt_ns),
                            np.ascontiguousarray(dipole_Am2, dtype=np.float64),
                            np.ascontiguousarray(torque_held_Nm, dtype=np.float64),
                            np.ascontiguousarray(wheel_torque_Nm, dtype=np.float64),
                            wheels.axes, wheels.spin_inertia, float(wheels.friction),
                            plant.inertia, plant.inertia_inv, plant.orbit, plant.field,
                            float(plant.r_ref_m), int(plant.field_mode), float(plant.mu),
                            bool(plant.gravity_gradient), *table)
        return
    _propagate(q, w, int(step0), int(n_steps), int(plant.dt_ns),
               np.ascontiguousarray(dipole_Am2, dtype=np.float64),
               np.ascontiguousarray(torque_held_Nm, dtype=np.float64),
               plant.inertia, plant.inertia_inv, plant.orbit, plant.field,
               float(plant.r_ref_m), int(plant.field_mode), float(plant.mu), bool(plant.gravity_gradient),
               *table)
