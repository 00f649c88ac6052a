"""Compiled tick loop: the in-process driver's ticks run inside one numba loop.

`InProcessDriver.run` (sat_sim.driver) chooses this path by itself when the scenario allows it
(`unsupported_reason` returns None): a B-dot controller (sat_controller.bdot.BdotController), no
reaction wheels, and environment torques that do not change over the run (body magnetism off,
the aerodynamic and solar torques off or of the constant-coefficient model). The reference
scenario `reference_bdot` is such a case. The `auto`, `momentum_bias` and wheel controllers are
large stateful Python laws and keep the per-tick Python loop.

What runs where, and why the result is bit-identical to the Python loop (and so to the DDS
graph, which evaluates the same functions):

- inside the compiled loop, per tick and run, in the Python loop's order: the orbit
  (`kernels.circular_orbit`), the truth odometry's body-axes velocity, the ECI field
  (`kernels.field_eci`), its body-axes value and the gravity-gradient torque
  (`kernels.rotate_eci_to_body`, `kernels.gravity_gradient`: the kernels `EnvironmentModel.
  evaluate` calls), the magnetometer sample ((1 + scale) B + noise, `SensorSuite.apply`'s
  arithmetic), the B-dot law with its saturation (`bdot_dipole`, `saturate_dipole`'s arithmetic)
  and the RK4 integration of the tick (`rigid_body._propagate`, the propagator itself);
- the white noise is drawn in blocks of ticks before the loop (`SensorSuite.draw_noise_block`):
  the generators advance exactly as the per-tick draws advance them;
- the other sensors (gyro, attitude determination, orbit knowledge) do not act on the B-dot loop;
  when a record is asked for they are applied afterwards, vectorised over the recorded ticks, by
  the same function as the Python loop (`SensorSuite.apply`).

Element-wise IEEE arithmetic in numba (fastmath off) equals numpy's; tests compare the two paths
bit for bit (tests/unit/sat_sim/test_compiled_driver.py).
"""
import math

import numpy as np
from numba import njit

from sat_controller.bdot import BdotController
from sat_dynamics import kernels as K
from sat_dynamics.attitude import quat_rotate
from sat_dynamics.environment import orbit_state
from sat_dynamics.kernels import JIT
from sat_dynamics.plant import DIPOLE_LIMIT_ROUNDING
from sat_dynamics.rigid_body import _propagate

from .driver import nonfinite_state

SATURATION_CODES = {"clip": 0, "scale": 1}
TICKS_PER_BLOCK = 2048          # ticks drawn / observed at once (per run: 2048 x 9 noise doubles)
BLOCK_VALUES = 2 ** 18          # at most this many (run, tick) pairs per block


def unsupported_reason(driver):
    """None if `driver` (an InProcessDriver at tick 0) can run on the compiled loop, else why not."""
    env = driver.env
    if type(driver.controller) is not BdotController:
        return f"controller {type(driver.controller).__name__} is Python-only"
    if driver.controller.saturation not in SATURATION_CODES:
        return f"saturation {driver.controller.saturation!r}"
    if driver.controller._prev is not None:
        return "controller already stepped"
    if driver.wheels.n:
        return "reaction wheels"
    if driver.plant.trajectory is not None:
        return "trajectory tables (the loop evaluates the analytic orbit and field)"
    if env.body_magnetism:
        return "body magnetism (field-dependent torque)"
    if env.aero and env.aero_model == "physical":
        return "physical aerodynamic torque"
    if env.solar and env.solar_model == "physical":
        return "physical solar torque"
    return None


@njit(**JIT)
def _bdot_ticks(k0, k1, k_last, q, w, tick_ns, steps, dt_ns, J, Jinv, orbit, field, r_ref_m,
                field_mode, mu, gg_on, held, mag_gain, noise, prev, has_prev, gain, period_s,
                limit, sat_mode, dipole, max_dip, applied, sat_count, rec_every, row0, rec_q,
                rec_w, rec_r, rec_v, rec_be, rec_bb, rec_gg, rec_mag, rec_dip, rec_app, recording):
    """Ticks k0 .. k1 - 1 of N runs (stops after evaluating k_last, integrating nothing past it).

    q (N, 4), w (N, 3), prev (N, 3) [T] (the last magnetometer sample) and dipole (N, 3)
    [A m^2] are updated in place; noise (N, k1 - k0, 3, 3) is the block's white noise;
    mag_gain (N, 3) = 1 + magnetometer scale error; held (N, 3) [N m] the constant environment
    torques. Ticks with k % rec_every == 0 are written at row k // rec_every - row0 of the
    rec_* arrays (N, rows, 3 or 4) when `recording`. The plant's magnetorquer limit max_dip (3,)
    [A m^2] turns the command into the applied dipole (N, 3) as plant.saturate_commanded_dipole
    does (per axis, the same rounding margin), counting integrated clipped ticks in sat_count
    (N, 3). Returns (has_prev, k): k the tick after whose integration some state became
    non-finite (the run stops there), else -1."""
    n = q.shape[0]
    for k in range(k0, k1):
        t = (k * tick_ns) / 1e9
        b = k - k0
        rec = recording and k % rec_every == 0
        row = k // rec_every - row0
        for i in range(n):
            o = orbit[i]
            f = field[i]
            qx, qy, qz, qw = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
            rx, ry, rz, vx, vy, vz = K.circular_orbit(t, o[0], o[1], o[2], o[3], o[4])
            bex, bey, bez = K.field_eci(t, rx, ry, rz, f[0], f[1], f[2], f[3], f[4], r_ref_m,
                                        field_mode)
            bbx, bby, bbz = K.rotate_eci_to_body(qx, qy, qz, qw, bex, bey, bez)
            mx = mag_gain[i, 0] * bbx + noise[i, b, 0, 0]
            my = mag_gain[i, 1] * bby + noise[i, b, 0, 1]
            mz = mag_gain[i, 2] * bbz + noise[i, b, 0, 2]
            if has_prev:
                dx = -gain * (mx - prev[i, 0]) / period_s
                dy = -gain * (my - prev[i, 1]) / period_s
                dz = -gain * (mz - prev[i, 2]) / period_s
                if sat_mode == 0:
                    dx = min(max(dx, -limit), limit)
                    dy = min(max(dy, -limit), limit)
                    dz = min(max(dz, -limit), limit)
                else:
                    peak = max(abs(dx), max(abs(dy), abs(dz)))
                    s = min(1.0, limit / (peak if peak > 0 else 1.0))
                    dx *= s
                    dy *= s
                    dz *= s
            else:
                dx, dy, dz = 0.0, 0.0, 0.0
            prev[i, 0], prev[i, 1], prev[i, 2] = mx, my, mz
            dipole[i, 0], dipole[i, 1], dipole[i, 2] = dx, dy, dz
            for c in range(3):
                d = dipole[i, c]
                if abs(d) > max_dip[c] * (1.0 + DIPOLE_LIMIT_ROUNDING):
                    applied[i, c] = math.copysign(max_dip[c], d)
                    if k != k_last:
                        sat_count[i, c] += 1
                else:
                    applied[i, c] = d
            if rec:
                for c in range(4):
                    rec_q[i, row, c] = q[i, c]
                for c in range(3):
                    rec_w[i, row, c] = w[i, c]
                rec_r[i, row, 0], rec_r[i, row, 1], rec_r[i, row, 2] = rx, ry, rz
                rec_v[i, row, 0], rec_v[i, row, 1], rec_v[i, row, 2] = K.rotate_eci_to_body(
                    qx, qy, qz, qw, vx, vy, vz)
                rec_be[i, row, 0], rec_be[i, row, 1], rec_be[i, row, 2] = bex, bey, bez
                rec_bb[i, row, 0], rec_bb[i, row, 1], rec_bb[i, row, 2] = bbx, bby, bbz
                if gg_on:
                    rbx, rby, rbz = K.rotate_eci_to_body(qx, qy, qz, qw, rx, ry, rz)
                    rec_gg[i, row, 0], rec_gg[i, row, 1], rec_gg[i, row, 2] = K.gravity_gradient(
                        rbx, rby, rbz, J[i], mu)
                rec_mag[i, row, 0], rec_mag[i, row, 1], rec_mag[i, row, 2] = mx, my, mz
                rec_dip[i, row, 0], rec_dip[i, row, 1], rec_dip[i, row, 2] = dx, dy, dz
                for c in range(3):
                    rec_app[i, row, c] = applied[i, c]
        has_prev = True
        if k == k_last:
            break
        _propagate(q, w, k * steps, steps, dt_ns, applied, held, J, Jinv, orbit, field, r_ref_m,
                   field_mode, mu, gg_on, None, None, None, None, 1.0)
        for i in range(n):
            for c in range(4):
                if not math.isfinite(q[i, c]):
                    return has_prev, k
            for c in range(3):
                if not math.isfinite(w[i, c]):
                    return has_prev, k
    return has_prev, -1


def block_ticks(n_runs):
    """Ticks per block for `n_runs` runs: long blocks, bounded memory."""
    return max(16, min(TICKS_PER_BLOCK, BLOCK_VALUES // max(1, n_runs)))


def run_compiled(driver, record=True, record_every=1, on_block=None):
    """Run all ticks of `driver` (an InProcessDriver at tick 0 that `unsupported_reason` accepts)
    on the compiled loop; returns what `InProcessDriver.run` returns (the same arrays, the same
    bits) and leaves the driver's state (q, w, the controller's last sample, the noise
    generators) where the Python loop leaves it.

    on_block(t_s, truth): called after every block of ticks with the tick times (T,) [s] and the
    truth at those ticks, before their integration, as the per-tick observer of the Python loop
    sees it: dict q (N, T, 4), omega (N, T, 3) [rad/s], r_eci (N, T, 3) [m], v_body (N, T, 3)
    [m/s] (campaign metrics, sat_campaign.batch). Only with record=False."""
    if on_block is not None and record:
        raise ValueError("on_block takes record=False")
    plant, sensors, ctl = driver.plant, driver.sensors, driver.controller
    n, k_last = plant.n_runs, driver.n_ticks
    env0 = driver.env.evaluate(0.0, orbit_state(plant, 0.0)[0], driver.q)
    held = np.ascontiguousarray(env0.held, dtype=np.float64)   # constant: checked above
    nb = block_ticks(n)
    if on_block is not None:
        record_every, rows = 1, nb
    else:
        rows = k_last // record_every + 1 if record else 0
    rec = {key: np.zeros((n, rows, 4 if key == "q" else 3))
           for key in ("q", "omega", "r_eci", "v_body", "field_eci", "field_body",
                       "gravity_gradient", "magnetometer", "dipole", "dipole_applied")}
    noise_rec = np.zeros((n, rows if record else 0, 3, 3))
    prev = np.zeros((n, 3))
    dipole = np.zeros((n, 3))
    applied = np.zeros((n, 3))
    sat_count = np.zeros((n, 3), dtype=np.int64)
    max_dip = np.ascontiguousarray(plant.max_dipole_Am2, dtype=np.float64)
    mag_gain = np.ascontiguousarray(1.0 + sensors.mag_scale)
    has_prev = False
    for k0 in range(0, k_last + 1, nb):
        k1 = min(k0 + nb, k_last + 1)
        noise = sensors.draw_noise_block(k1 - k0)
        has_prev, bad_tick = _bdot_ticks(
            k0, k1, k_last, driver.q, driver.w, int(plant.tick_ns), int(plant.steps_per_tick),
            int(plant.dt_ns), plant.inertia, plant.inertia_inv, plant.orbit, plant.field,
            float(plant.r_ref_m), int(plant.field_mode), float(plant.mu),
            bool(plant.gravity_gradient), held, mag_gain, noise, prev, has_prev,
            float(ctl.gain), float(ctl.period_s), float(ctl.limit),
            SATURATION_CODES[ctl.saturation], dipole, max_dip, applied, sat_count,
            int(record_every), k0 if on_block is not None else 0, rec["q"], rec["omega"],
            rec["r_eci"], rec["v_body"], rec["field_eci"], rec["field_body"],
            rec["gravity_gradient"], rec["magnetometer"], rec["dipole"], rec["dipole_applied"],
            bool(record or on_block is not None))
        if bad_tick >= 0:
            driver.dipole_saturations += sat_count
            raise nonfinite_state(driver, bad_tick)
        if on_block is not None:
            m = k1 - k0
            on_block(tick_times(plant, range(k0, k1)),
                     {key: rec[key][:, :m] for key in ("q", "omega", "r_eci", "v_body")})
        elif record:
            ks = np.arange(k0, k1)
            ks = ks[ks % record_every == 0]
            noise_rec[:, ks // record_every] = noise[:, ks - k0]
    ctl._prev = prev.copy()
    driver.dipole_saturations += sat_count
    if not record:
        return None
    return _assemble(driver, rec, noise_rec, env0, rows, record_every)


def tick_times(plant, ticks):
    """t_k = k T [s] of the ticks, computed as the Python loop computes them, (len(ticks),)."""
    return np.array([(k * plant.tick_ns) / 1e9 for k in ticks])


def _assemble(driver, rec, noise_rec, env0, rows, record_every):
    """The record dict of `InProcessDriver.run`: the loop's arrays plus the sensors that do not
    act on the loop (applied here, vectorised over the recorded ticks, by `SensorSuite.apply`)."""
    n = driver.plant.n_runs
    flat = {k: v.reshape(n * rows, -1) for k, v in rec.items()}
    run_of_row = np.repeat(np.arange(n), rows)
    v_eci = quat_rotate(flat["q"], flat["v_body"]).reshape(-1, 3)
    nz = noise_rec.reshape(n * rows, 3, 3)
    meas = driver.sensors.apply((nz[:, 0], nz[:, 1], nz[:, 2]), flat["field_body"], flat["q"],
                                flat["omega"], flat["r_eci"], v_eci, runs=run_of_row)
    out = dict(rec)
    out["t_s"] = tick_times(driver.plant, range(0, rows * record_every, record_every))
    for key in ("gyro", "attitude", "orbit_position", "orbit_velocity"):
        out[key] = getattr(meas, key).reshape(n, rows, -1)
    const = {key: np.broadcast_to(getattr(env0, key)[:, None, :], (n, rows, 3)).copy()
             for key in ("held", "aerodynamic", "solar_pressure", "body_magnetism")}
    out.update(const)
    out["mode"] = np.broadcast_to(driver.controller.mode[:, None], (n, rows)).copy()
    return out
