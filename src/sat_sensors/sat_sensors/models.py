"""Sensor error models with a leading run axis (Table 2 of paper A, A-21).

Constant errors (biases, scale factors) are drawn once per run from the "sensors.bias" stream;
white noise is drawn per sample from the "sensors.noise" stream, always in the same order
(magnetometer, gyro, attitude), so the DDS node and the drivers produce bit-identical samples.

Where each error acts:
- magnetometer: B_meas = (1 + eps) * B_true + noise, eps per axis within +-10 % (#5);
- gyro: omega_meas = omega_true + bias + noise, bias within +-0.001 deg/s (#4);
- attitude determination: q_meas = q_true * dq(err), a small body-axis rotation by the roll,
  pitch, yaw errors within +-0.1 deg (#3), relative to the true orbital frame;
- orbit knowledge (`orbit_knowledge.model`): `table2` (default), the estimated ECI position has
  |r| + dr (#1) and is rotated, with the velocity, by di about the true line of nodes (#2); the
  onboard orbital frame derives from it. `sgp4` (issue 14 item 2): the estimate is the on-board
  TLE (`orbit_knowledge.tle_line1/2`; empty: the truth TLE `orbit.tle_line1/2`) propagated with
  SGP4 to the GCRS, independent of the truth (`OnboardSgp4Orbit`); the estimate's error against
  the truth (estimate - truth) is returned with the measurements and published on
  /sensors/orbit_error.
"""
import math

from dataclasses import dataclass, field

import numpy as np
from sat_common.random_streams import bounded_draw, stream_rng
from sat_common.records import Measurements
from numba import njit
from sat_dynamics import kernels as K
from sat_dynamics.attitude import _as2d, _rows, attitude_to_orbital, quat_from_rotvec, quat_multiply
from sat_dynamics.kernels import JIT

DEG = np.pi / 180.0


@dataclass
class SensorSuite:
    """The sensor models of N runs: magnetometer, gyro, attitude determination, orbit knowledge
    and wheel tachometers, with per-run constant errors (paper A Table 2) and white noise.

    Built by `from_parameters`; `measure` gives one tick's samples.

    Parameters
    ----------
    n_runs : int
        Number of runs N.
    mag_scale : ndarray, shape (N, 3)
        Magnetometer scale error per axis [-].
    gyro_bias : ndarray, shape (N, 3)
        Gyro bias [rad/s].
    att_error : ndarray, shape (N, 3)
        Constant attitude-determination error, a rotation vector in body axes [rad].
    dr : ndarray, shape (N,)
        Orbit knowledge's radius error [m].
    di : ndarray, shape (N,)
        Orbit knowledge's inclination error [rad].
    mag_noise : float
        Magnetometer white-noise std [T].
    gyro_noise : float
        Gyro white-noise std [rad/s].
    att_noise : float
        Attitude white-noise std [rad].
    noise_rngs : list of numpy.random.Generator
        Each run's "sensors.noise" stream.
    wheel_noise : float, optional
        Tachometer white-noise std [rad/s].
    wheel_rngs : list of numpy.random.Generator, optional
        Each run's "sensors.wheel_noise" stream.
    onboard_orbit : OnboardSgp4Orbit, optional
        The SGP4 orbit knowledge (orbit_knowledge.model: sgp4); None: the Table 2 errors.
    noise_block_ticks : int, optional
        Ticks of white noise each run's stream is drawn ahead by.
    _noise_buffer : ndarray, shape (N, B, 3, 3), optional
        The noise drawn ahead (internal).
    _noise_used : int, optional
        Ticks of `_noise_buffer` already handed out (internal).
    """

    n_runs: int
    mag_scale: np.ndarray      # (N, 3)
    gyro_bias: np.ndarray      # (N, 3) rad/s
    att_error: np.ndarray      # (N, 3) rad (rotation vector in body axes)
    dr: np.ndarray             # (N,) m
    di: np.ndarray             # (N,) rad
    mag_noise: float
    gyro_noise: float
    att_noise: float
    noise_rngs: list
    wheel_noise: float = 0.0
    wheel_rngs: list = None
    onboard_orbit: object = None    # OnboardSgp4Orbit (orbit_knowledge.model: sgp4) or None
    noise_block_ticks: int = 64     # ticks of white noise each run's stream is drawn ahead by
    _noise_buffer: np.ndarray = field(default=None, repr=False)   # (N, B, 3, 3) drawn ahead
    _noise_used: int = 0            # ticks of _noise_buffer already handed out

    @classmethod
    def from_parameters(cls, p, seeds, run_parameters=None):
        """Per-run constant errors drawn from the seeds' "sensors.bias" streams.

        Parameters
        ----------
        p : dict
            Resolved sensors parameters (magnetometer.*, gyro.*, attitude.*, orbit_knowledge.*).
        seeds : sequence of int
            One seed per run (N).
        run_parameters : sequence of dict, optional
            One dict per run: each run's own epoch and TLEs for the sgp4 orbit knowledge
            (default: p for every run).

        Returns
        -------
        SensorSuite
            The sensors of the N runs.
        """
        n = len(seeds)
        arr = {k: np.zeros((n, 3)) for k in ("mag", "gyro", "att")}
        dr = np.zeros(n)
        di = np.zeros(n)
        for i, s in enumerate(seeds):
            rng = stream_rng(s, "sensors.bias")
            arr["mag"][i] = bounded_draw(rng, p["magnetometer.scale_error_bound"], 3,
                                         p["magnetometer.scale_error_distribution"])
            arr["gyro"][i] = bounded_draw(rng, np.multiply(p["gyro.bias_bound_deg_s"], DEG), 3,
                                          p["gyro.bias_distribution"])
            arr["att"][i] = bounded_draw(rng, np.multiply(p["attitude.error_bound_deg"], DEG), 3,
                                         p["attitude.error_distribution"])
            dist = p["orbit_knowledge.error_distribution"]
            dr[i] = bounded_draw(rng, p["orbit_knowledge.radius_error_bound_m"], 1, dist)[0]
            di[i] = bounded_draw(rng, p["orbit_knowledge.inclination_error_bound_deg"] * DEG, 1, dist)[0]
        onboard = None
        if p.get("orbit_knowledge.model", "table2") == "sgp4":
            onboard = OnboardSgp4Orbit([p] * n if run_parameters is None else list(run_parameters))
        return cls(n, arr["mag"], arr["gyro"], arr["att"], dr, di,
                   p["magnetometer.noise_std_T"], p["gyro.noise_std_deg_s"] * DEG,
                   p["attitude.noise_std_deg"] * DEG,
                   [stream_rng(s, "sensors.noise") for s in seeds],
                   p.get("wheel_speed_noise_std_rad_s", 0.0),
                   [stream_rng(s, "sensors.wheel_noise") for s in seeds], onboard)

    @property
    def noise_stds(self):
        """White-noise standard deviations in the order a tick draws them (magnetometer [T],
        gyro [rad/s], attitude [rad]); a zero std draws nothing."""
        return (self.mag_noise, self.gyro_noise, self.att_noise)

    @property
    def noise_covariances(self):
        """{"magnetometer": (3, 3) [T^2], "gyro": (3, 3) [(rad/s)^2]}: the covariance of each
        sample's white noise, diag(std^2) (independent axes; what the sensor messages carry in
        their covariance fields). The constant errors of a run (scale factor, bias) are not in
        it: they are fixed for the run, not noise of the sample."""
        return {"magnetometer": np.eye(3) * self.mag_noise ** 2, "gyro": np.eye(3) * self.gyro_noise ** 2}

    def _draw_noise(self, n_ticks):
        """Draw the white noise of `n_ticks` ticks from each run's stream: (N, n_ticks, 3, 3)."""
        stds = self.noise_stds
        on = [j for j, s in enumerate(stds) if s != 0.0]
        out = np.zeros((self.n_runs, n_ticks, 3, 3))
        if on:
            for i, g in enumerate(self.noise_rngs):
                out[i][:, on] = g.standard_normal((n_ticks, len(on), 3))
            for j in on:
                out[:, :, j] *= stds[j]
        return out

    def _next_noise(self, n_ticks):
        """The white noise of the next `n_ticks` ticks, (N, n_ticks, 3, 3), a read-only view of
        the buffer drawn ahead. The streams are drawn in whole blocks of `noise_block_ticks`
        ticks, only when the buffer runs out: one generator call per run and block instead of
        three per run and tick (the per-run loop was the sensors' main cost per tick), and after
        T ticks handed out every stream has advanced by ceil(T / B) B ticks of draws whatever
        the sizes asked for (the Python and the compiled loops leave the streams alike)."""
        buf, used = self._noise_buffer, self._noise_used
        have = 0 if buf is None else buf.shape[1] - used
        if have < n_ticks:
            b = self.noise_block_ticks
            fresh = self._draw_noise(b * -(-(n_ticks - have) // b))
            buf = np.concatenate([buf[:, used:], fresh], axis=1) if have else fresh
            buf.setflags(write=False)
            self._noise_buffer, used = buf, 0
        self._noise_used = used + n_ticks
        return buf[:, used:used + n_ticks]

    def draw_noise_block(self, n_ticks):
        """The white noise of the next `n_ticks` ticks at once: (N, n_ticks, 3, 3) [sensor units],
        axis 2 = (magnetometer, gyro, attitude), zeros where a std is zero. Each run's stream
        gives the samples `n_ticks` calls of `measure` would get (one standard-normal draw of 3
        per sensor with a non-zero std, in that order, per tick), so samples stay bit-identical;
        measure and draw_noise_block share the buffer drawn ahead (_next_noise).

        Parameters
        ----------
        n_ticks : int
            Number of ticks.

        Returns
        -------
        ndarray, shape (N, n_ticks, 3, 3)
            The noise (a copy).
        """
        return np.array(self._next_noise(n_ticks))

    def tachometer(self, wheel_speed):
        """Measured wheel speeds relative to the body [rad/s] (N, n_w): truth + white noise
        (its own stream, so wheels never change the other sensors' noise).

        Parameters
        ----------
        wheel_speed : ndarray, shape (N, n_w)
            True wheel speeds relative to the body [rad/s].

        Returns
        -------
        ndarray, shape (N, n_w)
            Measured speeds [rad/s].
        """
        speed = np.asarray(wheel_speed, dtype=float)
        if self.wheel_noise == 0.0:
            return speed.copy()
        return speed + np.stack([g.standard_normal(speed.shape[1]) for g in self.wheel_rngs]) * self.wheel_noise

    def measure(self, field_body_T, q_body_to_eci, omega_body, r_eci, v_eci, t_s=None):
        """All measurements of one tick, from the truth as the messages carry it. Returns a
        sat_common.records.Measurements: magnetometer (N,3) [T], gyro (N,3) [rad/s], attitude (N,4) body->orbital quaternion,
        orbit_position (N,3) [m], orbit_velocity (N,3) [m/s], and the orbit estimate's error
        against the truth orbit_position_error (N,3) [m], orbit_velocity_error (N,3) [m/s].
        t_s [s since the epoch]: needed by the sgp4 orbit knowledge.

        Parameters
        ----------
        field_body_T : ndarray, shape (N, 3)
            True field, body axes [T].
        q_body_to_eci : ndarray, shape (N, 4)
            True attitude body -> ECI (x, y, z, w).
        omega_body : ndarray, shape (N, 3)
            True body rate [rad/s].
        r_eci : ndarray, shape (N, 3)
            True position [m].
        v_eci : ndarray, shape (N, 3)
            True velocity [m/s].
        t_s : float, optional
            Tick time [s since the epoch].

        Returns
        -------
        sat_common.records.Measurements
            The tick's samples.
        """
        noise = self._next_noise(1)[:, 0]
        return self.apply((noise[:, 0], noise[:, 1], noise[:, 2]), field_body_T, q_body_to_eci, omega_body, r_eci, v_eci, t_s=t_s)

    def apply(self, noise, field_body_T, q_body_to_eci, omega_body, r_eci, v_eci, runs=None,
              t_s=None):
        """The error models of `measure` for given white noise (magnetometer, gyro, attitude),
        each (M, 3). Rows are runs (M = N), or, with `runs` (M,) the run index of every row,
        any set of (run, tick) samples (the compiled driver applies a whole run at once; the
        sgp4 orbit knowledge, a function of the tick time, needs rows = runs).

        Parameters
        ----------
        noise : tuple of 3 ndarray, shape (M, 3)
            White noise of the magnetometer [T], gyro [rad/s] and attitude [rad].
        field_body_T, q_body_to_eci, omega_body, r_eci, v_eci : ndarray, shape (M, ...)
            The truth as for `measure`.
        runs : ndarray of int, shape (M,), optional
            Run index of every row (default: rows are the runs).
        t_s : float, optional
            Tick time [s since the epoch] (the sgp4 orbit knowledge needs it, rows = runs).

        Returns
        -------
        sat_common.records.Measurements
            The samples of the M rows.
        """
        sel = slice(None) if runs is None else runs
        mag = (1.0 + self.mag_scale[sel]) * field_body_T + noise[0]
        gyro = omega_body + self.gyro_bias[sel] + noise[1]
        err = self.att_error[sel] + noise[2]
        q_bo = quat_multiply(attitude_to_orbital(q_body_to_eci, r_eci, v_eci), quat_from_rotvec(err))
        if self.onboard_orbit is None:
            r_est, v_est = orbit_knowledge(r_eci, v_eci, self.dr[sel], self.di[sel])
        else:
            if t_s is None or runs is not None:
                raise ValueError("orbit_knowledge.model sgp4: measure() needs the time t_s, per tick")
            r_est, v_est = self.onboard_orbit.state(t_s)
        return Measurements(magnetometer=mag, gyro=gyro, attitude=q_bo, orbit_position=r_est,
                            orbit_velocity=v_est, t_s=t_s,
                            orbit_position_error=r_est - np.reshape(r_eci, (-1, 3)),
                            orbit_velocity_error=v_est - np.reshape(v_eci, (-1, 3)))


def orbit_knowledge(r_eci, v_eci, dr_m, di_rad):
    """On-board orbit estimate from the truth with the Table 2 orbit errors (#1, #2; A-21).

    The radius error dr scales r along itself; the inclination error di rotates r and v about the
    line of nodes; the speed is kept circular for |r| + dr.

    Parameters
    ----------
    r_eci : array_like, shape (N, 3)
        True position in ECI [m].
    v_eci : array_like, shape (N, 3)
        True velocity in ECI [m/s].
    dr_m : array_like, shape (N,) or float
        Radius error [m].
    di_rad : array_like, shape (N,) or float
        Inclination error [rad].

    Returns
    -------
    r_est : ndarray, shape (N, 3)
        Estimated position in ECI [m].
    v_est : ndarray, shape (N, 3)
        Estimated velocity in ECI [m/s].
    """
    r, v = _as2d(r_eci, 3)[0], _as2d(v_eci, 3)[0]
    n = max(len(r), len(v))
    r, v = _rows(r, n), _rows(v, n)
    dr, di = (_rows(_as2d(x, 1)[0], n).reshape(n) for x in (dr_m, di_rad))
    r_est, v_est = np.empty((n, 3)), np.empty((n, 3))
    _orbit_knowledge_rows(r, v, dr, di, r_est, v_est)
    return r_est, v_est


@njit(error_model="numpy", **JIT)   # a zero radius gives nan, as numpy's arithmetic did
def _orbit_knowledge_rows(r, v, dr, di, r_est, v_est):
    """`orbit_knowledge` row by row (numba: the sensors node calls it every tick at N = 1). The
    arithmetic, in order, of the numpy form it replaced (norms summed in order, the node line
    falling back to +X when r x v is along Z): bit-identical to it
    (tests/unit/sat_sensors/test_orbit_knowledge_kernel.py)."""
    for i in range(r.shape[0]):
        rx, ry, rz, vx, vy, vz = r[i, 0], r[i, 1], r[i, 2], v[i, 0], v[i, 1], v[i, 2]
        hx, hy, hz = K.cross(rx, ry, rz, vx, vy, vz)
        nx, ny, nz = K.cross(0.0, 0.0, 1.0, hx, hy, hz)
        nn = math.sqrt((nx * nx + ny * ny) + nz * nz)
        if nn > 0.0:
            nx, ny, nz = nx / nn, ny / nn, nz / nn
        else:
            nx, ny, nz = 1.0, 0.0, 0.0
        qx, qy, qz, qw = K.rotvec_quaternion(nx * di[i], ny * di[i], nz * di[i])
        rn = math.sqrt((rx * rx + ry * ry) + rz * rz)
        scale = (rn + dr[i]) / rn
        r_est[i, 0], r_est[i, 1], r_est[i, 2] = K.rotate_body_to_eci(qx, qy, qz, qw, rx * scale,
                                                                     ry * scale, rz * scale)
        root = math.sqrt(scale)
        v_est[i, 0], v_est[i, 1], v_est[i, 2] = K.rotate_body_to_eci(qx, qy, qz, qw, vx / root,
                                                                     vy / root, vz / root)


def knowledge_tle(p):
    """The TLE the SGP4 orbit knowledge propagates.

    Parameters
    ----------
    p : dict
        One run's resolved parameters: `orbit_knowledge.tle_line1/2`, or when both are empty the
        scenario's truth TLE `orbit.tle_line1/2`.

    Returns
    -------
    sat_dynamics.orbits.Tle
        The carried TLE (`sat_controller.onboard.carried_tle`); a one-line ValueError if there is
        none or it does not parse.
    """
    from sat_controller.onboard import carried_tle
    return carried_tle(p, "orbit_knowledge", "orbit_knowledge.model: sgp4")


class OnboardSgp4Orbit:
    """The on-board SGP4 orbit of each run (its TLE, its epoch), GCRS (sat_dynamics.orbits
    .tle_state_gcrs) evaluated at nodes t_j = j h (h = `trajectory.node_step_s`) and read by
    the cubic Hermite of the trajectory tables (sat_dynamics.trajectory.Trajectory.state: within 2.2 cm and 2.2 cm/s
    of SGP4 evaluated at the tick, measured, because SGP4's velocity differs from its position's
    derivative by mm/s; SGP4 itself is km-level). The table covers the run plus one
    orbit and is rebuilt longer if asked past its end; the nodes, and so every value, do not
    depend on how far it reaches, so the DDS node and the batch driver agree bit for bit.

    Parameters
    ----------
    run_parameters : sequence of dict
        One resolved parameter dict per run (epoch_utc, orbit_knowledge TLE, earth.dut1_s,
        trajectory.node_step_s of the first).
    """

    def __init__(self, run_parameters):
        from sat_dynamics.plant import duration_s
        from sat_dynamics.timescales import Epoch
        p = run_parameters[0]
        self.h = float(p["trajectory.node_step_s"])
        self.tles = [knowledge_tle(q) for q in run_parameters]
        self.epochs = [Epoch.from_iso(q["epoch_utc"]) for q in run_parameters]
        self.dut1 = [q.get("earth.dut1_s", 0.0) for q in run_parameters]
        self.epochs_utc = tuple(q["epoch_utc"] for q in run_parameters)
        period = 2 * math.pi / (float(self.tles[0].satrec.no_kozai) / 60.0)
        self.table = None
        self._build(duration_s(p) + period)

    def _build(self, end_s):
        from sat_dynamics.orbits import tle_state_gcrs
        from sat_dynamics.trajectory import Trajectory
        m = max(int(math.ceil(end_s / self.h)) + 3, 4)
        t = np.arange(m) * self.h
        rv = [tle_state_gcrs(tle, ep, t, d) for tle, ep, d in zip(self.tles, self.epochs, self.dut1)]
        n = len(rv)
        self.table = Trajectory(p=None, node_step_s=self.h, n_nodes=m, epochs_utc=self.epochs_utc,
                                run_row=np.arange(n, dtype=np.int64),
                                r_eci_m=np.ascontiguousarray(np.stack([x[0] for x in rv])),
                                v_eci_m_s=np.ascontiguousarray(np.stack([x[1] for x in rv])))

    def state(self, t_s):
        """On-board position and velocity of every run.

        Parameters
        ----------
        t_s : float
            Time [s after each run's epoch].

        Returns
        -------
        r_m, v_m_s : ndarray, shape (N, 3)
            Position [m] and velocity [m/s] in GCRS.
        """
        if t_s > self.table.end_s:
            self._build(2.0 * t_s)
        return self.table.state(t_s)


def check_orbit_knowledge_parameters(p):
    """Cross-parameter check of the SGP4 orbit knowledge: the TLE parses and is within 30 days of the
    epoch.

    Parameters
    ----------
    p : dict
        One run's resolved parameters.

    Returns
    -------
    str or None
        A one-line error text, or None when the parameters are consistent (or the model is not sgp4).
    """
    if p.get("orbit_knowledge.model", "table2") != "sgp4":
        return None
    try:
        from sat_dynamics.orbits import check_tle_epoch
        check_tle_epoch(knowledge_tle(p), p["epoch_utc"])
    except ValueError as exc:
        return f"orbit knowledge: {exc}"
    return None
