"""Compiled tick loop: the in-process driver's ticks run inside one numba loop.

`InProcessDriver.run` (sat_sim.driver) chooses this path by itself when the scenario allows it
(`unsupported_reason` returns None, else the reason): a B-dot controller
(sat_controller.bdot.BdotController), no reaction wheels, and environment torques the loop
evaluates itself: body magnetism [A, eq. (4)], the aerodynamic and solar torques off, of the
constant-coefficient model, or (`trajectory.mode: table`) faceted with the conical shadow. The
papers' `reference_bdot` and the real-world `realistic` scenario with `mode: bdot` are such cases.
The `auto`, `momentum_bias` and wheel controllers are large stateful Python laws and keep the
per-tick Python loop; so do the calibrated `physical` torque models, facets in the analytic mode
(their exponential atmosphere and analytic Sun are numpy code), other shadow models and the sgp4
orbit knowledge.

What runs where, and why the result is bit-identical to the Python loop (and so to the DDS
graph, which evaluates the same functions):

- inside the compiled loop, per tick and run, in the Python loop's order: the orbit
  (`kernels.circular_orbit`, or in table mode the trajectory table's cubic Hermite state
  `kernels.hermite_state`), the truth odometry's body-axes velocity, the ECI field
  (`kernels.field_eci`, or the table's 4-point Lagrange `kernels.lagrange_vector`), its
  body-axes value and the gravity-gradient torque (`kernels.rotate_eci_to_body`,
  `kernels.gravity_gradient`: the kernels `EnvironmentModel.evaluate` calls), the held
  environment torques of the tick (`_tick_torques`: body magnetism, facet aero from the flow
  relative to the co-rotating atmosphere and the tabulated density, facet solar pressure from
  the tabulated Sun and the conical shadow's lit fraction at the tick's position, each scaled
  by the run's Table 2 #7/#8 spread: `EnvironmentModel`'s arithmetic through the same plate
  kernels, `facets.aero_plate_loads` / `facets.srp_plate_loads`, and
  `sun.illuminated_fraction_point`), the magnetometer sample ((1 + scale) B + noise,
  `SensorSuite.apply`'s arithmetic), the B-dot law with its saturation (`bdot_dipole`,
  `saturate_dipole`'s arithmetic) and the RK4 integration of the tick (`rigid_body._propagate`,
  the propagator itself, with the same table interpolation in its stages);
- the white noise is drawn in blocks of ticks before the loop (`SensorSuite.draw_noise_block`):
  the generators advance exactly as the per-tick draws advance them;
- the other sensors (gyro, attitude determination, orbit knowledge) do not act on the B-dot loop;
  when a record is asked for they are applied afterwards, vectorised over the recorded ticks, by
  the same function as the Python loop (`SensorSuite.apply`).

Element-wise IEEE arithmetic in numba (fastmath off) equals numpy's when the operations and
their order are the same; where numpy reduces (np.linalg.norm over 3 components: sequential;
np.einsum of the induced magnetism K B: (K_0 B_0 + K_2 B_2) + K_1 B_1 on this numpy build)
the loop writes that order out. Tests compare the two paths bit for bit on both scenarios
(tests/unit/sat_sim/test_compiled_driver.py).
"""
import math

import numpy as np
from numba import njit

from sat_controller.bdot import BdotController
from sat_dynamics import kernels as K
from sat_dynamics.attitude import quat_rotate
from sat_dynamics.environment import orbit_state
from sat_dynamics.facets import (AU_M, SOLAR_PRESSURE_1AU_N_M2, aero_plate_loads,
                                 srp_plate_loads)
from sat_dynamics.kernels import JIT
from sat_dynamics.plant import DIPOLE_LIMIT_ROUNDING
from sat_dynamics.real_world import conical_shadow_provider
from sat_dynamics.rigid_body import _propagate, trajectory_arguments
from sat_dynamics.sun import EARTH_RADIUS_M, SUN_RADIUS_M, illuminated_fraction_point
from sat_dynamics.trajectory import provider

from .driver import nonfinite_state

SATURATION_CODES = {"clip": 0, "scale": 1}
TICKS_PER_BLOCK = 2048          # ticks drawn / observed at once (per run: 2048 x 9 noise doubles)
BLOCK_VALUES = 2 ** 18          # at most this many (run, tick) pairs per block
# the per-tick arrays the loop records, in the order of its `recs` tuple
REC_KEYS = ("q", "omega", "r_eci", "v_body", "field_eci", "field_body", "gravity_gradient",
            "magnetometer", "dipole", "dipole_applied", "held", "aerodynamic", "solar_pressure",
            "body_magnetism")


def unsupported_reason(driver):
    """None if `driver` (an InProcessDriver at tick 0) can run on the compiled loop, else why not.

    Parameters
    ----------
    driver : sat_sim.driver.InProcessDriver
        The driver.

    Returns
    -------
    str or None
        The reason (one line), or None.
    """
    env = driver.env
    if type(driver.controller) is not BdotController:
        return f"controller {type(driver.controller).__name__} is Python-only"
    if driver.controller.saturation not in SATURATION_CODES:
        return f"saturation {driver.controller.saturation!r}"
    if driver.controller._prev is not None:
        return "controller already stepped"
    if driver.wheels.n:
        return "reaction wheels"
    if env.aero and env.aero_model == "physical":
        return "physical aerodynamic torque"
    if env.solar and env.solar_model == "physical":
        return "physical solar torque"
    facets = (env.aero and env.aero_model == "facets") or (env.solar and env.solar_model == "facets")
    traj = driver.plant.trajectory
    if facets and traj is None:
        return ("facet torques in trajectory.mode analytic (the exponential atmosphere and the "
                "analytic Sun are numpy-only)")
    if env.solar and env.solar_model == "facets" and provider(traj.p, "shadow") is not conical_shadow_provider:
        return (f"shadow model {traj.sources.get('shadow')!r} (the loop evaluates the conical "
                "shadow only)")
    if driver.sensors.onboard_orbit is not None:
        return "orbit knowledge sgp4 (an on-board table evaluated per tick)"
    return None


@njit(**JIT)
def _tick_torques(i, t, q, r, v, bb, row, node_s, tab_sun, tab_rho, models, residual, induced,
                  const_aero, const_solar, aero_scale, solar_scale, earth_rate, facets):
    """The held environment torques of run i at tick time t [s], EnvironmentModel.evaluate's
    arithmetic: returns (body magnetism, aerodynamic, solar pressure), 3 tuples of 3 [N m].

    q (qx, qy, qz, qw), r, v (ECI position [m], velocity [m/s]) and bb (body-axes field [T]) of
    the tick; models = (body magnetism on, facet aero, facet solar); without facets the aero and
    solar torques are the run's constant rows const_aero / const_solar (N, 3) (zero when off).
    Table mode (row, node_s: the run's row and node step): tab_sun (U, M, 3) Earth -> Sun [m],
    tab_rho (U, M) density [kg/m^3]. facets = (areas, normals, centres, Cd, rho_s, rho_d)."""
    qx, qy, qz, qw = q
    rx, ry, rz = r
    bbx, bby, bbz = bb
    bm = (0.0, 0.0, 0.0)
    if models[0]:      # (m + K B) x B; K B in np.einsum's summation order
        Ki = induced[i]
        m0 = residual[i, 0] + ((Ki[0, 0] * bbx + Ki[0, 2] * bbz) + Ki[0, 1] * bby)
        m1 = residual[i, 1] + ((Ki[1, 0] * bbx + Ki[1, 2] * bbz) + Ki[1, 1] * bby)
        m2 = residual[i, 2] + ((Ki[2, 0] * bbx + Ki[2, 2] * bbz) + Ki[2, 1] * bby)
        bm = K.cross(m0, m1, m2, bbx, bby, bbz)
    area, normal, center, cd, spec, diff = facets
    if models[1]:      # flow relative to the co-rotating atmosphere, v - omega_E x r, body axes
        cx, cy, cz = K.cross(0.0, 0.0, earth_rate, rx, ry, rz)
        fbx, fby, fbz = K.rotate_eci_to_body(qx, qy, qz, qw, v[0] - cx, v[1] - cy, v[2] - cz)
        rho = K.lagrange_scalar(tab_rho, row, t, node_s)
        _, _, _, tx, ty, tz = aero_plate_loads(fbx, fby, fbz, rho, area, normal, center, cd)
        aero = (aero_scale[i, 0] * tx, aero_scale[i, 1] * ty, aero_scale[i, 2] * tz)
    else:
        aero = (const_aero[i, 0], const_aero[i, 1], const_aero[i, 2])
    if models[2]:      # spacecraft -> Sun, light pressure (1 AU / d)^2 times the lit fraction
        sx, sy, sz = K.lagrange_vector(tab_sun, row, t, node_s)
        lit = illuminated_fraction_point(rx, ry, rz, sx, sy, sz, EARTH_RADIUS_M, SUN_RADIUS_M)
        dx, dy, dz = sx - rx, sy - ry, sz - rz
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        ubx, uby, ubz = K.rotate_eci_to_body(qx, qy, qz, qw, dx / dist, dy / dist, dz / dist)
        au = AU_M / dist
        pressure = SOLAR_PRESSURE_1AU_N_M2 * (au * au) * lit
        _, _, _, tx, ty, tz = srp_plate_loads(ubx, uby, ubz, pressure, area, normal, center,
                                              spec, diff)
        solar = (solar_scale[i, 0] * tx, solar_scale[i, 1] * ty, solar_scale[i, 2] * tz)
    else:
        solar = (const_solar[i, 0], const_solar[i, 1], const_solar[i, 2])
    return bm, aero, solar


@njit(inline="always", **JIT)
def bdot_law(mx, my, mz, px, py, pz, gain, period_s, limit, sat_mode):
    """The B-dot dipole [A m^2] of one run from the magnetometer samples m (this tick) and p (the
    last) [T]: -k (m - p) / T saturated per axis (sat_mode 0, clip) or as a vector (1, scale),
    the arithmetic of sat_controller.bdot's bdot_dipole and saturate_dipole.

    Parameters
    ----------
    mx, my, mz : float
        This tick's magnetometer sample, body axes [T].
    px, py, pz : float
        The last tick's sample [T].
    gain : float
        Gain k [A m^2 s/T].
    period_s : float
        Control period T [s].
    limit : float
        Per-axis dipole limit [A m^2].
    sat_mode : int
        0 clip, 1 scale.

    Returns
    -------
    dx, dy, dz : float
        The dipole [A m^2].
    """
    dx = -gain * (mx - px) / period_s
    dy = -gain * (my - py) / period_s
    dz = -gain * (mz - pz) / period_s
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
    return dx, dy, dz


@njit(inline="always", **JIT)
def _put3(a, i, row, x):
    a[i, row, 0], a[i, row, 1], a[i, row, 2] = x[0], x[1], x[2]


@njit(**JIT)
def _bdot_ticks(k0, k1, k_last, q, w, tick_ns, steps, dt_ns, J, Jinv, orbit, field, r_ref_m,
                field_mode, mu, gg_on, rows, tab_r, tab_v, tab_b, node_s, tab_sun, tab_rho,
                models, residual, induced, const_aero, const_solar, aero_scale, solar_scale,
                earth_rate, facets, held, mag_gain, noise, prev, has_prev, gain, period_s, limit,
                sat_mode, dipole, max_dip, applied, sat_count, rec_every, row0, recs, recording):
    """Ticks k0 .. k1 - 1 of N runs (stops after evaluating k_last, integrating nothing past it).

    q (N, 4), w (N, 3), prev (N, 3) [T] (the last magnetometer sample) and dipole (N, 3)
    [A m^2] are updated in place; noise (N, k1 - k0, 3, 3) is the block's white noise;
    mag_gain (N, 3) = 1 + magnetometer scale error; held (N, 3) [N m] receives the tick's
    environment torques (`_tick_torques`, arguments models .. facets). rows, tab_r, tab_v,
    tab_b, node_s: the trajectory tables (rigid_body.trajectory_arguments; tab_r None: the
    analytic orbit and field, a compile-time branch). Ticks with k % rec_every == 0 are written
    at row k // rec_every - row0 of the recs arrays (REC_KEYS order, each (N, rows, 3 or 4))
    when `recording`. The plant's magnetorquer limit max_dip (3,) [A m^2] turns the command
    into the applied dipole (N, 3) as plant.saturate_commanded_dipole does (per axis, the same
    rounding margin), counting integrated clipped ticks in sat_count (N, 3). Returns
    (has_prev, k): k the tick after whose integration some state became non-finite (the run
    stops there), else -1."""
    n = q.shape[0]
    for k in range(k0, k1):
        t = (k * tick_ns) / 1e9
        b = k - k0
        rec = recording and k % rec_every == 0
        row = k // rec_every - row0
        for i in range(n):
            qx, qy, qz, qw = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
            if tab_r is None:   # analytic (a compile-time branch: tab_r is None or an array)
                o = orbit[i]
                f = field[i]
                trow = 0
                rx, ry, rz, vx, vy, vz = K.circular_orbit(t, o[0], o[1], o[2], o[3], o[4])
                bex, bey, bez = K.field_eci(t, rx, ry, rz, f[0], f[1], f[2], f[3], f[4],
                                            r_ref_m, field_mode)
            else:
                trow = rows[i]
                rx, ry, rz, vx, vy, vz = K.hermite_state(tab_r, tab_v, trow, t, node_s)
                bex, bey, bez = K.lagrange_vector(tab_b, trow, t, node_s)
            bbx, bby, bbz = K.rotate_eci_to_body(qx, qy, qz, qw, bex, bey, bez)
            bm, aero, solar = _tick_torques(
                i, t, (qx, qy, qz, qw), (rx, ry, rz), (vx, vy, vz), (bbx, bby, bbz), trow, node_s,
                tab_sun, tab_rho, models, residual, induced, const_aero, const_solar, aero_scale,
                solar_scale, earth_rate, facets)
            for c in range(3):
                held[i, c] = bm[c] + aero[c] + solar[c]
            mx = mag_gain[i, 0] * bbx + noise[i, b, 0, 0]
            my = mag_gain[i, 1] * bby + noise[i, b, 0, 1]
            mz = mag_gain[i, 2] * bbz + noise[i, b, 0, 2]
            if has_prev:
                dx, dy, dz = bdot_law(mx, my, mz, prev[i, 0], prev[i, 1], prev[i, 2], gain,
                                      period_s, limit, sat_mode)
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
                rq = recs[0]
                for c in range(4):
                    rq[i, row, c] = q[i, c]
                _put3(recs[1], i, row, (w[i, 0], w[i, 1], w[i, 2]))
                _put3(recs[2], i, row, (rx, ry, rz))
                _put3(recs[3], i, row, K.rotate_eci_to_body(qx, qy, qz, qw, vx, vy, vz))
                _put3(recs[4], i, row, (bex, bey, bez))
                _put3(recs[5], i, row, (bbx, bby, bbz))
                if gg_on:
                    rbx, rby, rbz = K.rotate_eci_to_body(qx, qy, qz, qw, rx, ry, rz)
                    _put3(recs[6], i, row, K.gravity_gradient(rbx, rby, rbz, J[i], mu))
                _put3(recs[7], i, row, (mx, my, mz))
                _put3(recs[8], i, row, (dx, dy, dz))
                _put3(recs[9], i, row, (applied[i, 0], applied[i, 1], applied[i, 2]))
                _put3(recs[10], i, row, (held[i, 0], held[i, 1], held[i, 2]))
                _put3(recs[11], i, row, aero)
                _put3(recs[12], i, row, solar)
                _put3(recs[13], i, row, bm)
        has_prev = True
        if k == k_last:
            break
        _propagate(q, w, k * steps, steps, dt_ns, applied, held, J, Jinv, orbit, field, r_ref_m,
                   field_mode, mu, gg_on, rows, tab_r, tab_v, tab_b, node_s)
        for i in range(n):
            for c in range(4):
                if not math.isfinite(q[i, c]):
                    return has_prev, k
            for c in range(3):
                if not math.isfinite(w[i, c]):
                    return has_prev, k
    return has_prev, -1


def block_ticks(n_runs):
    """Ticks per block for `n_runs` runs: long blocks, bounded memory.

    Parameters
    ----------
    n_runs : int
        Number of runs N.

    Returns
    -------
    int
        Ticks per block (>= 16).
    """
    return max(16, min(TICKS_PER_BLOCK, BLOCK_VALUES // max(1, n_runs)))


def run_compiled(driver, record=True, record_every=1, on_block=None):
    """Run all ticks of `driver` (an InProcessDriver at tick 0 that `unsupported_reason` accepts)
    on the compiled loop; returns what `InProcessDriver.run` returns (the same arrays, the same
    bits) and leaves the driver's state (q, w, the controller's last sample, the noise
    generators) where the Python loop leaves it.

    on_block(t_s, truth): called after every block of ticks with the tick times (T,) [s] and the
    truth at those ticks, before their integration, as the per-tick observer of the Python loop
    sees it: dict q (N, T, 4), omega (N, T, 3) [rad/s], r_eci (N, T, 3) [m], v_body (N, T, 3)
    [m/s] (campaign metrics, sat_campaign.batch). Only with record=False.

    Parameters
    ----------
    driver : sat_sim.driver.InProcessDriver
        The driver at tick 0.
    record : bool, optional
        Record the per-tick arrays.
    record_every : int, optional
        Record every this many ticks.
    on_block : callable, optional
        on_block(t_s, truth) after every block (record=False only).

    Returns
    -------
    dict or None
        As `InProcessDriver.run`.
    """
    if on_block is not None and record:
        raise ValueError("on_block takes record=False")
    plant, sensors, ctl = driver.plant, driver.sensors, driver.controller
    n, k_last = plant.n_runs, driver.n_ticks
    env0 = driver.env.evaluate(0.0, orbit_state(plant, 0.0)[0], driver.q)
    table = trajectory_arguments(plant)
    if plant.trajectory is not None:     # the Python loop's propagate checks this per tick
        plant.trajectory.check_covers(k_last * int(plant.steps_per_tick) * int(plant.dt_ns) / 1e9)
    environment = environment_arguments(driver.env, env0)
    held = np.zeros((n, 3))
    nb = block_ticks(n)
    if on_block is not None:
        record_every, rows = 1, nb
    else:
        rows = k_last // record_every + 1 if record else 0
    rec = {key: np.zeros((n, rows, 4 if key == "q" else 3)) for key in REC_KEYS}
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
            bool(plant.gravity_gradient), *table, *environment, held, mag_gain, noise, prev,
            has_prev, float(ctl.gain), float(ctl.period_s), float(ctl.limit),
            SATURATION_CODES[ctl.saturation], dipole, max_dip, applied, sat_count,
            int(record_every), k0 if on_block is not None else 0,
            tuple(rec[key] for key in REC_KEYS), bool(record or on_block is not None))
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
    return _assemble(driver, rec, noise_rec, rows, record_every)


def environment_arguments(env, env0):
    """The `_tick_torques` arguments (tab_sun .. facets) of an EnvironmentModel `env` whose
    evaluation at tick 0 is env0: the tables, switches, Table 2 scalings and plates the loop
    reads (placeholder arrays for what the scenario does not use).

    Parameters
    ----------
    env : sat_dynamics.environment.EnvironmentModel
        The driver's environment.
    env0 : sat_common.records.Environment
        Its evaluation at tick 0.

    Returns
    -------
    tuple
        The arguments, in `_tick_torques` order.
    """
    n = env.plant.n_runs
    traj = env.plant.trajectory
    aero_f = bool(env.aero and env.aero_model == "facets")
    solar_f = bool(env.solar and env.solar_model == "facets")
    tab_sun = traj.require("sun") if solar_f else np.zeros((1, 4, 3))
    tab_rho = traj.require("density") if aero_f else np.zeros((1, 4))
    fc = env.facets
    if fc is None:
        plates = (np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0),
                  np.zeros(0))
    else:
        plates = (fc.areas_m2, fc.normals, fc.centers_m, fc.drag_coefficient, fc.specular,
                  fc.diffuse)
    c = np.ascontiguousarray
    return (tab_sun, tab_rho, (bool(env.body_magnetism), aero_f, solar_f),
            c(env.residual_dipole, dtype=np.float64), c(env.induced, dtype=np.float64),
            c(env0["aerodynamic"], dtype=np.float64), c(env0["solar_pressure"], dtype=np.float64),
            c(env.aero_moment, dtype=np.float64), c(env.solar_moment, dtype=np.float64),
            float(env.plant.field[0, 3]), tuple(c(a, dtype=np.float64) for a in plates))


def tick_times(plant, ticks):
    """t_k = k T [s] of the ticks, computed as the Python loop computes them.

    Parameters
    ----------
    plant : sat_dynamics.plant.Plant
        The plant (tick_ns).
    ticks : iterable of int
        Tick indices.

    Returns
    -------
    ndarray, shape (len(ticks),)
        Times [s].
    """
    return np.array([(k * plant.tick_ns) / 1e9 for k in ticks])


def _assemble(driver, rec, noise_rec, rows, record_every):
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
        out[key] = meas[key].reshape(n, rows, -1)
    out["mode"] = np.broadcast_to(driver.controller.mode[:, None], (n, rows)).copy()
    return out
