"""Issue 17, item 5: the planner node's real target (stereo_planner.real_target): its parameters
(with the shared orbit of the scenario) -> a real-geometry plan on the truth's own orbit, the
published programme (run-up / run-down ramps) and timeline, and one-line errors for bad input."""
import json
import math
import os

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from satsim_testing import SCENARIOS
from sat_sim.scenario import planner_section, resolve_scenario
from stereo_planner.errors import StereoInputError

PATH = os.path.join(SCENARIOS, "stereo_real.yaml")


@pytest.fixture(scope="module")
def planned():
    from stereo_planner.parameters import plan_from_parameters
    p = planner_section(PATH)
    plan, step, t0 = plan_from_parameters(p)
    return p, plan, step, t0


def test_the_planner_reads_the_truths_orbit_and_plans_a_feasible_pass_inside_the_run(planned):
    p, plan, step, t0 = planned
    dyn = resolve_scenario(PATH)["dynamics"]
    for k in ("epoch_utc", "orbit.source", "orbit.tle_line1", "orbit.tle_line2", "earth.dut1_s",
              "run.duration_s"):
        assert p[k] == dyn[k], k
    assert p["target_mode"] == "real" and t0 == 0.0 and step == 1.0
    assert plan.feasibility.feasible, plan.feasibility.reason
    tl = plan.timeline
    # t = 0 at the epoch: the whole pair, the lead-in (180 s) and the run-up inside the 420 s run
    assert 180.0 + 10.0 < tl.t_n1_s < tl.t_k2_s < 420.0 - 120.0 - 10.0
    assert plan.strip.name == "Pico" and plan.ephemeris.source.kind == "tle"
    assert plan.ephemeris.epoch.iso.startswith("2026-03-20T12:06:00")
    # an un-prefixed --set of a shared parameter reaches the planner too (its window is the run)
    short = planner_section(PATH, [("run.duration_s", 100.0)])
    assert short["run.duration_s"] == 100.0


def test_planned_attitude_in_the_sims_orbital_frame_is_the_planners_inertial_attitude(planned):
    """The controller tracks the programme relative to the orbital frame of the sim's orbit (the
    attitude sensor's, `sat_dynamics.attitude.orbital_frame` of the truth r, v); that attitude
    turned to the GCRS with the sim's own orbit provider must be the planner's body -> GCRS
    attitude (built from its ITRS ephemeris and Earth rotation)."""
    from sat_dynamics.attitude import attitude_from_orbital
    from sat_dynamics.real_world import tle_orbit_provider
    _, plan, _, _ = planned
    dyn = resolve_scenario(PATH)["dynamics"]
    for im in plan.images:
        r, v = tle_orbit_provider(dyn, dyn["epoch_utc"], im.t_s)
        q_sim = attitude_from_orbital(im.q_body_to_orbital, r, v)
        ang = (Rotation.from_quat(q_sim).inv() * Rotation.from_quat(im.q_body_to_gcrs)).magnitude()
        assert ang.max() < 1e-7          # rad (0.7 m at 700 km)


def test_published_programme_has_ramps_from_rest_and_the_plan_between(planned):
    from sat_common.codecs import stereo_program_arrays
    from stereo_planner.messages import program_points, published_program_msg, timeline_to_json
    p, plan, step, t0 = planned
    ramp = p["program_ramp_s"]
    msg = published_program_msg(plan, step, t0, ramp)
    t, q, w, dw = stereo_program_arrays(msg)
    assert msg.header.stamp.sec == 0 and msg.header.stamp.nanosec == 0
    t_p, q_p, w_p, _ = program_points(plan, step)
    n = int(ramp / step)
    assert np.allclose(t[n:-n], t_p) and np.allclose(q[n:-n], q_p) and np.allclose(w[n:-n], w_p)
    assert t[0] == pytest.approx(plan.timeline.t_n1_s - ramp) and t[-1] == pytest.approx(plan.timeline.t_k2_s + ramp)
    assert np.allclose(w[0], 0.0) and np.allclose(w[-1], 0.0)      # rest relative to the orbital frame
    # by hand: a constant acceleration from rest to w_1 in T turns by |w_1| T / 2 about w_1
    for k_ramp, k_prog in ((0, n), (-1, -n - 1)):
        rel = (Rotation.from_quat(q[k_ramp]).inv() * Rotation.from_quat(q[k_prog])).as_rotvec()
        w1 = w[k_prog]
        sign = 1.0 if k_ramp == 0 else -1.0
        assert np.allclose(rel, sign * w1 * ramp / 2.0, atol=1e-10)
    tl = json.loads(timeline_to_json(plan, t0))
    assert tl["target_mode"] == "real" and tl["feasible"] and tl["summary"]["strip"]["name"] == "Pico"
    assert tl["t_n1"] == plan.timeline.t_n1_s and tl["n_lines"] == 450


def test_ramps_are_consistent_rates_of_their_attitudes():
    """Finite differences of the ramp's attitudes give its rates (body axes)."""
    from stereo_planner.messages import with_rate_ramps
    q1 = Rotation.from_euler("YXZ", [0.3, -0.2, 0.1]).as_quat()
    w1 = np.array([0.004, -0.006, 0.002])
    t, q, w, dw = with_rate_ramps(np.array([100.0, 101.0]), np.array([q1, q1]), np.array([w1, -w1]),
                                  np.zeros((2, 3)), 10.0, 0.5)
    assert t.size == 2 + 2 * 20 and np.all(np.diff(t) > 0)
    rot = Rotation.from_quat(q[:21])
    fd = (rot[:-1].inv() * rot[1:]).as_rotvec() / 0.5               # mean rate over each step
    assert np.allclose(fd, 0.5 * (w[:20] + w[1:21]), atol=1e-12)
    assert np.allclose(dw[:20], w1 / 10.0) and np.allclose(dw[-20:], w1 / 10.0)   # -(-w1) / T


@pytest.mark.parametrize("change,word", [
    ({"strip_latitude_deg": 95.0}, "latitude"),
    ({"orbit.source": "circular"}, "orbit.source"),
    ({"earth.rotation": False}, "earth.rotation"),
    ({"window_start_s": 1000.0, "window_end_s": 2000.0}, "no pass"),   # the night side
    ({"strip_length_km": 3000.0}, "exceeds the longest"),
    ({"window_start_s": 300.0, "window_end_s": 200.0}, "window"),
])
def test_bad_real_target_is_one_line_error(planned, change, word):
    from stereo_planner.parameters import plan_from_parameters
    p = dict(planned[0], **change)
    with pytest.raises(StereoInputError, match=word) as e:
        plan_from_parameters(p)
    assert "\n" not in str(e.value)


def test_infeasible_passes_give_a_logged_plan_and_an_empty_programme(planned):
    from stereo_planner.messages import published_program_msg
    from stereo_planner.parameters import plan_from_parameters
    # the pass qualifies (its least look angle is 10.0 deg) but the lines need up to 14.3 deg
    p = dict(planned[0], max_look_angle_deg=12.0)
    plan, step, t0 = plan_from_parameters(p)
    assert not plan.feasibility.feasible and "look cone" in plan.feasibility.reason
    assert len(published_program_msg(plan, step, t0, 10.0).points) == 0
    # a pair imaged after the window's end is not flown either (the pass starts inside it)
    plan, _, _ = plan_from_parameters(dict(planned[0], window_end_s=200.0))
    assert not plan.feasibility.feasible and "not inside the window" in plan.feasibility.reason


def test_paper_mode_is_unchanged_by_the_shared_parameters():
    """The paper plan of stereo.yaml does not depend on the shared orbit the planner now reads."""
    from stereo_planner.parameters import plan_from_parameters
    path = os.path.join(SCENARIOS, "stereo.yaml")
    a, _, _ = plan_from_parameters(planner_section(path))
    b, _, _ = plan_from_parameters(dict(planner_section(path), **{"epoch_utc": "2030-01-01T00:00:00Z",
                                                                   "orbit.source": "tle"}))
    assert a.timeline == b.timeline
    assert np.array_equal(a.images[1].angles_rad, b.images[1].angles_rad)
    assert math.isclose(a.timeline.slew_duration_s, 43.43, abs_tol=0.01)


def test_the_flown_pair_passes_the_schedulers_agility_check_with_the_runs_own_wheels(planned):
    """The node flies the pair the scheduler would take: its programme's demand is checked
    against the run's inertia and wheel limits (the shared /** parameters), and a spacecraft
    whose wheels cannot fly it gets an infeasible plan naming the limit, and nothing flown."""
    from stereo_planner.messages import published_program_msg
    from stereo_planner.parameters import plan_from_parameters
    from stereo_planner.schedule import acquisition_demand
    from stereo_planner.real_target import agility_limits
    p, plan, _, _ = planned
    dyn = resolve_scenario(PATH)["dynamics"]
    for k in ("plant.inertia_kg_m2", "wheels.max_torque_Nm", "wheels.max_momentum_Nms"):
        assert p[k] == dyn[k], k                       # the truth's own spacecraft
    lim = agility_limits(p)
    assert lim.max_wheel_torque_n_m == 0.1 and lim.max_wheel_momentum_n_m_s == 1.5
    assert np.array_equal(np.asarray(lim.inertia_kg_m2).ravel(), dyn["plant.inertia_kg_m2"])
    rate, mom, tq = acquisition_demand(plan, lim)
    assert rate < math.radians(4.0) and mom < 1.5 and tq < 0.1
    # wheels a tenth of the pair's torque demand: refused by the agility check, not flown
    weak = dict(p, **{"wheels.max_torque_Nm": tq / 10.0})
    plan2, step, t0 = plan_from_parameters(weak)
    assert not plan2.feasibility.feasible and plan2.feasibility.reason.startswith("wheel torque")
    assert len(published_program_msg(plan2, step, t0, 10.0).points) == 0
    slow = dict(p, max_body_rate_deg_s=math.degrees(rate) / 2.0)
    plan3, _, _ = plan_from_parameters(slow)
    assert not plan3.feasibility.feasible and plan3.feasibility.reason.startswith("body rate")
