"""wheel_track core (sat_controller.wheel_control): torque distribution, feed-forward tracking of
the stereo program in a small closed loop, magnetorquer momentum dumping.

The closed loop here is the test's own gyrostat (scipy rotations, RK4), independent of
sat_dynamics: J w' = T_ext - w x (J w + A h) - A u, h' = u, q' body -> inertial; circular orbit;
gravity gradient [A, eq. (2)]; field = the axial dipole [A, eq. (10)] fixed in the orbital frame
along the orbit; torque m x B."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sat_controller.lqr_design import design_field_orbital
from sat_controller.wheel_control import AttitudeProgram, WheelTrackController, distribute_torque
from sat_dynamics.wheels import spin_axes

MU = 3.986004418e14
R = 6371e3 + 650e3
N_ORB = math.sqrt(MU / R ** 3)
INC = math.radians(98.0)
U0 = math.radians(60.0)
J = np.diag([14.151, 15.200, 12.454])


def orbit(t):
    u = U0 + N_ORB * t
    ci, si = math.cos(INC), math.sin(INC)
    r = R * np.array([math.cos(u), math.sin(u) * ci, math.sin(u) * si])
    v = R * N_ORB * np.array([-math.sin(u), math.cos(u) * ci, math.cos(u) * si])
    return r, v, u


def orbital_rows(r, v):
    z = r / np.linalg.norm(r)
    y = np.cross(r, v)
    y /= np.linalg.norm(y)
    return np.stack([np.cross(y, z), y, z])        # maps inertial -> orbital components


class World:
    def __init__(self, axes, Is, q_bi, w, h):
        self.A, self.Is = axes, Is
        self.q, self.w, self.h = Rotation.from_quat(q_bi), np.array(w, float), np.array(h, float)

    def field_body(self, t, rot):
        r, v, u = orbit(t)
        B_o = design_field_orbital(np.array([u]), INC, R)[0]
        return rot.inv().apply(orbital_rows(r, v).T @ B_o)

    def rates(self, t, rot, w, h, u_cmd, m):
        r, _, _ = orbit(t)
        rb = rot.inv().apply(r)
        zb = rb / np.linalg.norm(rb)
        gg = 3 * MU / np.linalg.norm(r) ** 3 * np.cross(zb, J @ zb)
        T = gg + np.cross(m, self.field_body(t, rot))
        wd = np.linalg.solve(J, T - np.cross(w, J @ w + self.A @ h) - self.A @ u_cmd)
        return wd, u_cmd

    def step(self, t, dt, u_cmd, m):
        def f(tt, rot, w, h):
            wd, hd = self.rates(tt, rot, w, h, u_cmd, m)
            return w, wd, hd
        rot, w, h = self.q, self.w, self.h
        k1 = f(t, rot, w, h)
        r2 = rot * Rotation.from_rotvec(0.5 * dt * k1[0])
        k2 = f(t + dt / 2, r2, w + 0.5 * dt * k1[1], h + 0.5 * dt * k1[2])
        r3 = rot * Rotation.from_rotvec(0.5 * dt * k2[0])
        k3 = f(t + dt / 2, r3, w + 0.5 * dt * k2[1], h + 0.5 * dt * k2[2])
        r4 = rot * Rotation.from_rotvec(dt * k3[0])
        k4 = f(t + dt, r4, w + dt * k3[1], h + dt * k3[2])
        self.q = rot * Rotation.from_rotvec(dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]))
        self.w = w + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        self.h = h + dt / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])

    def measure(self, t):
        r, v, _ = orbit(t)
        q_bo = Rotation.from_matrix(orbital_rows(r, v)) * self.q
        return {"t_s": t, "magnetometer": self.field_body(t, self.q)[None],
                "gyro": self.w[None], "attitude": q_bo.as_quat()[None],
                "orbit_position": r[None], "orbit_velocity": v[None],
                "wheel_speed": (self.h / self.Is - self.A.T @ self.w)[None]}


def start_in_orbital_hold(t, axes, Is, h0):
    """Body aligned with the orbital frame, turning with it (omega = n Y0)."""
    r, v, _ = orbit(t)
    q_bi = Rotation.from_matrix(orbital_rows(r, v).T).as_quat()
    w = np.array([0.0, N_ORB, 0.0])
    return World(axes, Is, q_bi, w, h0 + Is * (axes.T @ w))


def run(world, ctrl, t0, t1, dt=0.5, T=1.0):
    """Closed loop at tick T (zero-order hold); returns per-tick (t, error angle [rad], |h|)."""
    out = []
    t = t0
    while t <= t1 + 1e-9:
        meas = world.measure(t)
        m = ctrl.step_measurements(meas)[0]
        u = ctrl.wheel_torque[0]
        q_ref = Rotation.from_quat(ctrl.reference(t)[0])
        err = (q_ref.inv() * Rotation.from_quat(meas["attitude"][0])).magnitude()
        out.append((t, err, np.linalg.norm(world.A @ world.h), u.copy(), m.copy()))
        for j in range(int(round(T / dt))):
            world.step(t + j * dt, dt, u, m)
        t += T
    return out


@pytest.fixture(scope="module")
def stereo_program():
    from stereo_planner.parameters import PARAMETERS, build_inputs
    from stereo_planner.planner import plan_stereo_pair
    from stereo_planner.attitude import body_acceleration, body_quaternion, body_rate
    task, options, table, step, t0 = build_inputs(dict(PARAMETERS))
    plan = plan_stereo_pair(task, options, table)
    prog = plan.program(step)
    tl = plan.timeline
    return (prog.t_s + t0, body_quaternion(prog.angles_rad),
            body_rate(prog.angles_rad, prog.rates_rad_s),
            body_acceleration(prog.angles_rad, prog.rates_rad_s, prog.accels_rad_s2),
            [(tl.t_n1_s, tl.t_k1_s), (tl.t_n2_s, tl.t_k2_s)])


# --------------------------------------------------------------------------- distribution
@pytest.mark.parametrize("config", ["orthogonal3", "pyramid4"])
def test_distribution_reproduces_the_commanded_body_torque(config):
    A = spin_axes(config, 30.0)
    rng = np.random.default_rng(7)
    tau = rng.normal(0.0, 0.01, (50, 3))
    u, scale = distribute_torque(A, tau)
    assert np.all(scale == 1.0)
    assert np.allclose(-u @ A.T, tau, rtol=0, atol=1e-15)
    if A.shape[1] == 4:     # minimum norm: no component along the null space of A
        null = np.linalg.svd(A)[2][-1]
        assert np.allclose(u @ null, 0.0, atol=1e-15)
    # limited: the direction of the body torque is kept and the largest wheel meets the limit
    u_l, scale = distribute_torque(A, tau * 100, max_torque_Nm=0.05)
    assert np.all(scale < 1.0)
    assert np.allclose(np.abs(u_l).max(1), 0.05)
    t_l = -u_l @ A.T
    cosang = np.sum(t_l * tau, 1) / np.linalg.norm(t_l, axis=1) / np.linalg.norm(tau, axis=1)
    assert np.allclose(cosang, 1.0)


def test_pyramid_axes_follow_the_contract():
    A = spin_axes("pyramid4", 30.0)
    assert np.allclose(np.linalg.norm(A, axis=0), 1.0)
    assert np.allclose(np.degrees(np.arcsin(A[2])), 30.0)
    assert np.allclose(np.degrees(np.arctan2(A[1], A[0])) % 360, [45, 135, 225, 315])


# --------------------------------------------------------------------------- the reference
def test_program_interpolation_is_consistent_with_its_rates(stereo_program):
    t, q, w, dw, imaging = stereo_program
    p = AttitudeProgram(t, q, w, dw, imaging=imaging)
    assert np.allclose(p.at(t[5])[0] * np.sign(p.at(t[5])[0][3]), q[5] * np.sign(q[5][3]), atol=1e-12)
    # the rate of the interpolated attitude matches the interpolated rate (the slew included)
    # (1 s points of a bang-bang slew: where the acceleration switches inside a segment the
    # linear rate cuts the corner, up to 2 % of the 0.05 rad/s peak; inside the images 2e-6 (the rates are the backward differences (54)-(55)),
    # the segments across t_k1 and t_n2 included)
    t_img = [(a, b) for a, b in stereo_program[4]]
    for tt in np.linspace(t[0] + 0.1, t[-1] - 0.1, 301):
        r0, r1 = Rotation.from_quat(p.at(tt - 1e-3)[0]), Rotation.from_quat(p.at(tt + 1e-3)[0])
        w_fd = (r0.inv() * r1).as_rotvec() / 2e-3
        imaging = any(a <= tt <= b for a, b in t_img)
        assert np.linalg.norm(w_fd - p.at(tt)[1]) < (2e-6 if imaging else 1e-3)
    # lead-in and lead-out: rest-to-rest from / to orbital hold, continuous attitude
    t_a, t_b = p.span_s
    assert p.at(t_a - 1)[3] == p.at(t_b + 1)[3] == 10
    ang = Rotation.from_quat(p.at(t[0] - p.settle_s - 1e-6)[0]).inv() * Rotation.from_quat(q[0])
    assert ang.magnitude() < 1e-6
    assert np.linalg.norm(p.at(t_a + 1e-6)[1]) < 1e-9 and np.linalg.norm(p.at(t_b - 1e-6)[1]) < 1e-9


# --------------------------------------------------------------------------- closed loops
def _controller(axes, Is, **kw):
    return WheelTrackController(1, J, axes, Is, max_torque_Nm=0.1, period_s=1.0, **kw)


@pytest.mark.parametrize("config", ["orthogonal3", "pyramid4"])
def test_feed_forward_alone_tracks_the_stereo_program(stereo_program, config):
    """Feedback off (bandwidth ~0): starting on the reference at the lead-in, the program's
    feed-forward alone flies the lead-in, both images and the 65 deg retarget; with feedback on,
    tighter still; without feed-forward the same PD lags by degrees."""
    t, q, w, dw, imaging = stereo_program
    axes = spin_axes(config, 30.0)
    Is = np.full(axes.shape[1], 0.01)
    results = {}
    for name, kw in (("ff", dict(bandwidth_rad_s=1e-9, dump_gain_per_s=0.0)),
                     ("ff+pd", dict(dump_gain_per_s=0.0)),
                     ("pd", dict(feed_forward=False, dump_gain_per_s=0.0))):
        ctrl = _controller(axes, Is, **kw)
        ctrl.set_program(t, q, w, dw, imaging)
        t0 = ctrl.program.span_s[0] - 2.0
        world = start_in_orbital_hold(t0, axes, Is, np.zeros(axes.shape[1]))
        out = run(world, ctrl, t0, t[-1])
        err = np.array([o[1] for o in out])
        results[name] = np.degrees(err.max())
        tt = np.array([o[0] for o in out])
        img = np.zeros(len(tt), bool)
        for a, b in imaging:
            img |= (tt >= a) & (tt <= b)
        results[name + "_img"] = np.degrees(err[img].max())
        results[name + "_u"] = max(np.abs(o[3]).max() for o in out)
    # deg; over the whole program the peak is at the retarget's acceleration switch, which a
    # torque held over the 1 s tick cannot follow (alpha T^2 / 4 = 6e-4 rad)
    assert results["ff"] < 0.03, results          # feedback off
    assert results["ff_img"] < 0.02, results
    assert results["ff+pd"] < 0.04, results
    assert results["ff+pd_img"] < 0.005, results
    assert results["pd"] > 10 * results["ff+pd"], results
    assert results["pd_img"] > 10 * results["ff+pd_img"], results
    assert results["ff+pd_u"] < 0.1            # the torque limit was not needed


def test_dumping_reduces_wheel_momentum():
    """Orbital hold with 0.4 N m s of stored wheel momentum: the cross-product law dumps it over
    an orbit (the field turns in body axes, so every direction is perpendicular to B at times);
    with the gain 0 the momentum stays."""
    axes = spin_axes("orthogonal3")
    Is = np.full(3, 0.01)
    h0 = np.array([0.25, -0.2, 0.25])
    period = 2 * math.pi / N_ORB
    final = {}
    for k in (0.0, 0.002):
        world = start_in_orbital_hold(0.0, axes, Is, h0)
        ctrl = _controller(axes, Is, dump_gain_per_s=k)
        out = run(world, ctrl, 0.0, period, dt=1.0, T=1.0)
        final[k] = out[-1][2]
        assert max(o[1] for o in out) < math.radians(0.01)    # the wheels hold the attitude
    h_start = np.linalg.norm(axes @ h0)
    assert final[0.0] == pytest.approx(h_start, rel=0.05)
    assert final[0.002] < 0.2 * h_start, final


def test_wheel_track_without_three_axis_wheels_is_a_parameter_error():
    from sat_common.parameters import ParameterError
    from satsim_testing import scenario_params
    with pytest.raises(ParameterError, match="wheel_track needs wheels spanning three axes"):
        scenario_params("stereo", [("wheels.configuration", "pitch_bias")])
    p = scenario_params("stereo")
    ctrl = WheelTrackController.from_parameters(p, 2)
    assert ctrl.A.shape == (3, 3) and ctrl.T == 0.2 and ctrl.wn == 1.0 and ctrl.Ti == 60.0
    with pytest.raises(ParameterError):
        WheelTrackController.from_parameters(dict(p, **{"wheels.configuration": "none"}), 1)


def test_invalid_programs_are_rejected(stereo_program):
    t, q, w, dw, _ = stereo_program
    for bad in ((np.r_[t[:-1], np.nan], q, w, dw), (t, q * 0.0, w, dw),
                (t, q, np.where(np.arange(len(t))[:, None] == 3, np.inf, w), dw), (t[::-1], q, w, dw),
                # finite but absurd (the hypothesis fuzz of the node's callbacks found 1e240 rad/s
                # accepted, and the interpolated quaternion then overflowed to zero norm)
                (t, q, np.where(np.arange(len(t))[:, None] == 3, -1.2e240, w), dw),
                (t, q, w, np.where(np.arange(len(t))[:, None] == 3, 1e3, dw))):
        with pytest.raises(ValueError):
            AttitudeProgram(*bad)


def test_integral_is_frozen_while_the_torque_limit_cuts_in():
    axes = spin_axes("orthogonal3")
    Is = np.full(3, 0.01)
    world = start_in_orbital_hold(0.0, axes, Is, np.zeros(3))
    meas = world.measure(0.0)
    meas["attitude"] = (Rotation.from_rotvec([0.0, 0.3, 0.0]) * Rotation.from_quat(meas["attitude"][0])).as_quat()[None]
    for limit, grows in ((1e-4, False), (10.0, True)):
        ctrl = WheelTrackController(1, J, axes, Is, max_torque_Nm=limit, period_s=1.0, integral_time_s=60.0)
        for _ in range(3):
            ctrl.step_measurements(meas)
        assert (np.abs(ctrl.integral).max() > 0) == grows
        assert np.abs(ctrl.wheel_torque).max() <= limit * (1 + 1e-12)
