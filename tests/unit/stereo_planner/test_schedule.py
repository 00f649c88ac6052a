"""The first version of the schedule (stereo_planner.schedule): wheel demand of a pair against the
documented sizing of the stereo closed loop and against the test's own rigid-body check, the
selection without conflicts, and the reasons of what is left out."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from real_cases import NO_SUN, ephemeris_around, one_day, paper_pair, strip_near_track, tle_source
from stereo_planner.ellipsoid import GroundStrip
from stereo_planner.errors import StereoInputError
from stereo_planner.schedule import AgilityLimits, acquisition_demand, plan_schedule

pytestmark = pytest.mark.filterwarnings("ignore::erfa.ErfaWarning")


@pytest.fixture(scope="module")
def day():
    return one_day()


@pytest.fixture(scope="module")
def pair550():
    return paper_pair()


def test_wheel_demand_of_the_paper_s_pair_matches_the_documented_sizing(pair550):
    # docs/stereo_closed_loop.md: a 65 deg retarget in 43.4 s needs J_y alpha = 0.0367 N m and
    # J_y w = 0.797 N m s on the pitch wheel (bang-bang); this pair retargets 63 deg in 42.7 s
    rate, mom, tq = acquisition_demand(pair550, AgilityLimits())
    assert 0.65 < mom < 0.85
    assert 0.030 < tq < 0.045
    assert 2.5 < math.degrees(rate) < 3.5


def test_wheel_momentum_is_the_rigid_body_balance(pair550):
    # the test's own check at the middle of the retarget: total momentum (body + wheels) in the
    # inertial frame equals the orbital hold's J n Y0
    lim = AgilityLimits()
    j = np.asarray(lim.inertia_kg_m2)
    prog = pair550.program(1.0)
    k = int(np.argmin(np.abs(prog.t_s - 0.5 * (pair550.timeline.t_k1_s + pair550.timeline.t_n2_s))))
    t = prog.t_s[[0, k]]
    r, v = tle_source().state_gcrs(t)
    frames = []
    for ri, vi in zip(r, v):
        z = ri / np.linalg.norm(ri)
        y = np.cross(ri, vi); y /= np.linalg.norm(y)
        frames.append(np.stack([np.cross(y, z), y, z], -1))
    n = np.linalg.norm(np.cross(r[0], v[0])) / (r[0] @ r[0])
    hold = frames[0] @ (j @ np.array([0.0, n, 0.0]))
    # body rate by finite differences of the inertial attitude (not attitude.body_rate)
    def r_ib(tt):
        rr, vv = tle_source().state_gcrs([tt])
        z = rr[0] / np.linalg.norm(rr[0]); y = np.cross(rr[0], vv[0]); y /= np.linalg.norm(y)
        ang = [np.interp(tt, prog.t_s, prog.angles_rad[:, c]) for c in range(3)]
        return Rotation.from_matrix(np.stack([np.cross(y, z), y, z], -1)) * Rotation.from_euler("YXZ", ang)
    h = 1e-3
    w = (r_ib(t[1] - h).inv() * r_ib(t[1] + h)).as_rotvec() / (2 * h)     # body axes
    h_w = r_ib(t[1]).inv().apply(hold) - j @ w
    # the schedule's peak momentum bounds this mid-slew value, which is most of it
    _, mom, _ = acquisition_demand(pair550, lim)
    assert np.max(np.abs(h_w)) <= mom + 1e-3
    assert np.max(np.abs(h_w)) > 0.8 * mom


def test_small_wheels_and_a_slow_body_leave_the_strip_out_with_the_reason(day):
    strip, _ = strip_near_track(day, 45.0, 1.0, 0.0, 300e3)
    for lim, text in ((AgilityLimits(max_wheel_momentum_n_m_s=0.05), "wheel momentum"),
                      (AgilityLimits(max_wheel_torque_n_m=0.005), "wheel torque"),
                      (AgilityLimits(max_body_rate_rad_s=math.radians(0.5)), "body rate")):
        sch = plan_schedule([strip], day, constraints=NO_SUN, limits=lim)
        assert not sch.acquisitions
        assert sch.unscheduled[0][0] == 0 and text in sch.unscheduled[0][2]


def test_schedule_has_no_conflicts_and_each_strip_once(day):
    rng = np.random.default_rng(7)
    strips = [GroundStrip.from_degrees(rng.uniform(-60, 60), rng.uniform(-180, 180),
                                       rng.uniform(0, 360), rng.uniform(50e3, 200e3), name=f"T{k}")
              for k in range(25)]
    sch = plan_schedule(strips, day, constraints=NO_SUN)
    idx = [a.index for a in sch.acquisitions]
    assert len(idx) == len(set(idx))
    assert len(sch.acquisitions) + len(sch.unscheduled) == len(strips)
    for a, b in zip(sch.acquisitions[:-1], sch.acquisitions[1:]):
        assert b.plan.timeline.t_n1_s - a.plan.timeline.t_k2_s >= AgilityLimits().min_gap_s
    for a in sch.acquisitions:
        assert a.plan.feasibility.feasible
    assert all(r for _, _, r in sch.unscheduled)


def test_two_strips_on_the_same_pass_conflict(day):
    s0, tc = strip_near_track(day, 45.0, 1.0, 0.0, 300e3)
    s1 = GroundStrip.from_degrees(45.3, math.degrees(s0.longitude_rad) + 0.2,
                                  math.degrees(s0.azimuth_rad), 300e3, name="twin")
    eph = ephemeris_around(tle_source(), tc, 3000.0)
    sch = plan_schedule([s0, s1], eph, tc - 1500.0, tc + 1500.0, constraints=NO_SUN)
    assert len(sch.acquisitions) == 1
    (k, name, reason), = sch.unscheduled
    assert "conflicts with" in reason and "needs" in reason


def test_bad_limits_are_input_errors():
    with pytest.raises(StereoInputError, match="max_wheel_torque_n_m"):
        AgilityLimits(max_wheel_torque_n_m=0.0)
    with pytest.raises(StereoInputError, match="inertia"):
        AgilityLimits(inertia_kg_m2=((1, 0, 0), (0, -1, 0), (0, 0, 1)))


# ----------------------------------------------------------------------- tri-stereo triplets
def _inertial_rates(plan, step_s):
    """Body rates [rad/s] of a programme by finite differences of the inertial attitude built by
    hand: orbital frame from the SGP4 state itself, body from the angles (scipy, B-4)."""
    prog = plan.program(step_s)
    r, v = plan.ephemeris.source.state_gcrs(prog.t_s)
    z0 = r / np.linalg.norm(r, axis=1, keepdims=True)
    y0 = np.cross(r, v)
    y0 /= np.linalg.norm(y0, axis=1, keepdims=True)
    r_io = Rotation.from_matrix(np.stack([np.cross(y0, z0), y0, z0], -1))
    r_ib = r_io * Rotation.from_euler("YXZ", prog.angles_rad)
    w = (r_ib[:-1].inv() * r_ib[1:]).as_rotvec() / np.diff(prog.t_s)[:, None]
    return np.linalg.norm(w, axis=1), prog.phase[1:]


def test_triplet_mode_checks_the_whole_triplet_programme(day):
    strip, tc = strip_near_track(day, 45.0, 1.0, 0.0, 150e3)
    eph = ephemeris_around(tle_source(), tc)
    sch = plan_schedule([strip], eph, constraints=NO_SUN, mode="triplet")
    (acq,) = sch.acquisitions
    assert acq.kind == "triplet" and len(acq.plan.images) == 3 and acq.note == ""
    w, phase = _inertial_rates(acq.plan, 0.25)
    # the demand's peak rate is the programme's, found in the retargets, both of them present
    assert acq.peak_body_rate_rad_s == pytest.approx(np.max(w), rel=0.02)
    assert np.max(w[phase == 3]) > 0.8 * np.max(w) and np.max(w[phase == 1]) > 0.8 * np.max(w)
    assert acq.peak_body_rate_rad_s == pytest.approx(acquisition_demand(acq.plan, AgilityLimits())[0])
    # small wheels: the triplet is left out with the limit named, as a pair would be
    sch = plan_schedule([strip], eph, constraints=NO_SUN, mode="triplet",
                        limits=AgilityLimits(max_wheel_momentum_n_m_s=0.05))
    assert not sch.acquisitions
    assert sch.kinds[0] == "actuator_limit" and "triplet: wheel momentum" in sch.unscheduled[0][2]


def test_prefer_triplet_falls_back_to_the_pair_and_says_why(day):
    strip, tc = strip_near_track(day, 45.0, 2.0, 0.0, 550e3)     # a pair, too long for a triplet
    eph = ephemeris_around(tle_source(), tc)
    sch = plan_schedule([strip], eph, constraints=NO_SUN, mode="prefer_triplet")
    (acq,) = sch.acquisitions
    assert acq.kind == "pair" and len(acq.plan.images) == 2
    assert acq.note.startswith("triplet not feasible (line outside the look cone")
    sch = plan_schedule([strip], eph, constraints=NO_SUN, mode="triplet")
    assert not sch.acquisitions and sch.kinds[0] == "infeasible"
    assert sch.unscheduled[0][2].startswith("triplet: line outside the look cone")
    short, tc = strip_near_track(day, 45.0, 1.0, 0.0, 100e3)      # a triplet where it is feasible
    sch = plan_schedule([short], ephemeris_around(tle_source(), tc), constraints=NO_SUN,
                        mode="prefer_triplet")
    assert [a.kind for a in sch.acquisitions] == ["triplet"]


def test_triplets_on_the_same_pass_conflict_and_gaps_count_to_the_third_image(day):
    s0, tc = strip_near_track(day, 45.0, 1.0, 0.0, 100e3)
    s1 = GroundStrip.from_degrees(45.3, math.degrees(s0.longitude_rad) + 0.2,
                                  math.degrees(s0.azimuth_rad), 100e3, name="twin")
    eph = ephemeris_around(tle_source(), tc, 3000.0)
    sch = plan_schedule([s0, s1], eph, tc - 1500.0, tc + 1500.0, constraints=NO_SUN, mode="triplet")
    assert len(sch.acquisitions) == 1
    (k, name, reason), = sch.unscheduled
    assert "conflicts with" in reason and sch.kinds[k] == "conflict"
    # far apart on one day: every gap from the end of image 3 to the next start >= min_gap
    rng = np.random.default_rng(3)
    strips = [GroundStrip.from_degrees(rng.uniform(-60, 60), rng.uniform(-180, 180),
                                       rng.uniform(0, 360), rng.uniform(30e3, 120e3), name=f"T{j}")
              for j in range(15)]
    sch = plan_schedule(strips, day, constraints=NO_SUN, mode="triplet")
    assert sch.acquisitions and all(a.kind == "triplet" for a in sch.acquisitions)
    for a, b in zip(sch.acquisitions[:-1], sch.acquisitions[1:]):
        assert b.plan.timeline.t_n1_s - a.plan.timeline.t_k3_s >= AgilityLimits().min_gap_s


def test_bad_mode_is_an_input_error(day):
    with pytest.raises(StereoInputError, match="mode must be one of pair, triplet, prefer_triplet"):
        plan_schedule([], day, mode="triple")
