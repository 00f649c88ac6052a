"""Timeline identities, Q1-Q10 of the spec (section 8) and bad-input errors."""
import dataclasses
import math

import numpy as np
import pytest

from stereo_planner import geometry as g
from stereo_planner.constants import EARTH_RADIUS_M as R
from stereo_planner.errors import StereoInputError
from stereo_planner.maps import FIG1_OPTIONS, max_strip_length, max_strip_length_map, roll_vs_offset
from stereo_planner.planner import (PlannerOptions, StereoTask, look_angle, plan_stereo_pair,
                                    pitch_retarget_angle)
from stereo_planner.retarget import bang_bang_retarget_table

DEG = math.radians(1.0)
W = bang_bang_retarget_table()


def test_timeline_identities(fig35_exact):
    tl = fig35_exact.timeline
    assert tl.t_n2_s - tl.t_k1_s == pytest.approx(tl.slew_duration_s, abs=1e-9)   # (14)-(20)
    assert tl.t_k1_s - tl.t_n1_s == pytest.approx(tl.image_duration_s, abs=1e-9)
    assert tl.t_k2_s - tl.t_n2_s == pytest.approx(tl.image_duration_s, abs=1e-9)
    assert (tl.t_n1_s + tl.t_k2_s) / 2 == pytest.approx(tl.t_z_s, abs=1e-9)
    assert tl.image_duration_s == pytest.approx(550e3 / tl.ground_speed_m_s)
    assert tl.slew_duration_s == pytest.approx(45.0 * math.sqrt(2 * tl.look_angle_rad / math.radians(70)), rel=1e-3)
    assert tl.n_lines == 5500
    im0, im1 = fig35_exact.images
    assert im0.t_s[0] == pytest.approx(tl.t_n1_s) and im1.t_s[0] == pytest.approx(tl.t_n2_s)


def test_root_of_11_satisfies_the_equation():
    r = R + 650e3
    x = pitch_retarget_angle(550e3, 6900.0, r, W)
    lhs = 2 * R * (math.asin(r / R * math.sin(x)) - x)
    assert lhs == pytest.approx(550e3 + 6900.0 * W(2 * x), rel=1e-10)
    assert 0 < x <= math.radians(35)


def test_infeasible_is_a_verdict_not_an_exception():
    plan = plan_stereo_pair(StereoTask(length_m=640e3))
    assert not plan.feasibility.feasible and "(11)" in plan.feasibility.reason
    assert plan.timeline is None


def _fig1(lats_deg, offs_km, options=None):
    return max_strip_length_map(np.radians(lats_deg), np.asarray(offs_km) * 1e3, options=options)


#: Fig. 1 sample: latitudes up to just below pi - i = 82 deg, offsets on both sides of the track.
LATS = [0, 30, 60, 75, 80, 81.5, 81.9]
OFFS = [-450, -400, -300, 0, 300, 400, 450]


@pytest.fixture(scope="module")
def fig1_map():
    """Default Fig. 1 criterion (FIG1_OPTIONS: full verdict + 40 deg look cone), km."""
    return _fig1(LATS, OFFS) / 1e3


def test_q1_max_length_depends_on_latitude_and_offset(fig1_map):
    m = fig1_map
    assert np.all(np.isfinite(m))
    assert np.all(np.ptp(m[:, :4], axis=0) > 100)     # offset matters at every latitude
    assert np.all(np.ptp(m, axis=1) > 100)            # latitude matters for every offset


@pytest.mark.parametrize("side", [1, -1], ids=["left", "right"])
def test_q4_shorter_with_distance_and_latitude(fig1_map, side):
    m = fig1_map
    rows = [OFFS.index(0)] + [OFFS.index(side * p) for p in (300, 400, 450)]
    mm = m[rows]                                      # |p| = 0, 300, 400, 450 km on one side
    # distance from the track: non-increasing with |p| (100 m bisection), strictly at 400, 450
    assert np.all(np.diff(mm, axis=0) <= 0.2)
    assert np.all(mm[2, :-1] < mm[0, :-1] - 80) and np.all(mm[3, :-1] < mm[2, :-1] - 60)
    # latitude: non-increasing up to 0.3 % (the on-track limit of (11) creeps up by 0.1 %
    # through V_c, right strips by 0.25 %: not reproduced at mid latitudes, see the doc), and
    # much shorter near pi - i
    assert np.all(np.diff(mm, axis=1) <= 0.003 * mm[:, :-1])
    assert np.all(mm[:, -1] < mm[:, LATS.index(80)] - 100)
    if side > 0:   # left strips do fall with latitude (Earth rotation, image 2 binds): > 1 %
        assert np.all(mm[2:, LATS.index(80)] < 0.995 * mm[2:, 0])


def test_q2_on_track_length_nearly_independent_of_latitude():
    m = _fig1(np.arange(0, 81, 10), [0])[0]
    assert np.all(np.isfinite(m))
    assert np.ptp(m) / np.mean(m) < 0.003        # "nearly": through V_c of (8) only
    # the same with the earlier criterion (no look cone, delta_z = strip centre)
    m_old = _fig1(np.arange(0, 81, 10), [0], PlannerOptions())[0]
    np.testing.assert_allclose(m_old, m, atol=0.2e3)
    # and limited by the agility: with a 2x slower table the length drops
    slow = bang_bang_retarget_table(ref_time_s=90.0)
    assert max_strip_length(StereoTask(offset_m=0.0), table=slow) < 0.8 * m[4]


def test_earlier_fig1_criterion_stays_selectable():
    """PlannerOptions() (no cone, delta_z = strip centre): flat in p at mid latitude, falls only
    for left strips near pi - i (candidate (c))."""
    m = _fig1([45, 80], [0, 450, -450], PlannerOptions()) / 1e3
    assert np.ptp(m[:, 0]) < 1.0
    assert np.isnan(m[1, 1]) and m[2, 1] > 600


def test_look_cone_criterion_of_the_map_matches_the_plan():
    """The map samples 19 lines per image; its maximum length is feasible for a full plan (every
    line) and 200 m more is not, with the cone as the reason."""
    for lat, p in ((0.0, -400e3), (20.0, 450e3), (45.0, 450e3), (80.0, 400e3), (80.0, -450e3)):
        t = StereoTask(latitude_rad=math.radians(lat), offset_m=p)
        lmax = max_strip_length(t)
        ok = plan_stereo_pair(dataclasses.replace(t, length_m=lmax), FIG1_OPTIONS)
        bad = plan_stereo_pair(dataclasses.replace(t, length_m=lmax + 200.0), FIG1_OPTIONS)
        assert ok.feasibility.feasible
        assert not bad.feasibility.feasible and "look cone" in bad.feasibility.reason


def test_look_angle_is_the_boresight_angle_from_nadir():
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(3)
    a = rng.uniform(-0.7, 0.7, size=(50, 3))
    b = Rotation.from_euler("YXZ", a).apply([0.0, 0.0, -1.0])
    np.testing.assert_allclose(look_angle(a[:, 0], a[:, 1]), np.arccos(-b[:, 2]), atol=1e-12)


def test_q3_track_turns_towards_the_parallel_and_velocities_oppose():
    # angle between the Earth-relative ground track and the local parallel, and between the
    # Earth-surface velocity (east) and the SC velocity, at the track point of latitude lat
    inc, r = math.radians(98), R + 650e3
    du = math.sqrt(3.986005e14 / r**3)
    to_parallel, vel_angle = [], []
    for lat in np.radians([0, 20, 40, 60, 75, 81.9, 81.999]):
        u = g.argument_of_latitude_at_latitude(lat, inc)
        # SC velocity direction in local (east, north) components
        v_north = math.sin(inc) * math.cos(u) / math.cos(lat)
        v_east = math.copysign(math.sqrt(max(0.0, 1 - v_north**2)), math.cos(inc))
        rel_e = v_east * du * r - 7.29211e-5 * R * math.cos(lat) * r / R
        rel = np.array([rel_e, v_north * du * r])
        to_parallel.append(abs(math.degrees(math.atan2(abs(rel[1]), abs(rel[0])))))
        vel_angle.append(math.degrees(math.acos(np.clip(v_east, -1, 1))))
    assert np.all(np.diff(to_parallel) < 0)                 # track -> parallel
    assert np.all(np.diff(vel_angle) > 0) and vel_angle[-1] > 170   # -> antiparallel


@pytest.mark.parametrize("side", [1, -1], ids=["left", "right"])
def test_q5_stereo_impossible_near_pi_minus_i(side):
    offs = [0, side * 150, side * 300, side * 450]
    m = _fig1([45, 81.9, 81.99, 82.0], offs)
    assert np.all(np.diff(m[:, :3], axis=1) < 0)           # -> 0 towards pi - i
    assert np.all(m[:, 2] < 0.25 * m[:, 0])
    assert np.all(np.isnan(m[:, 3]))                       # at pi - i: impossible


@pytest.mark.parametrize("method", ["exact", "printed"])
def test_q6_roll_of_image_2_vs_image_1(method):
    offs = np.array([-440e3, -200e3, -50e3, 50e3, 200e3, 440e3])
    r1, r2 = roll_vs_offset(offs, options=PlannerOptions(method=method))
    right, left = offs < 0, offs > 0
    assert np.all(np.abs(r2[right]) < np.abs(r1[right]))
    assert np.all(np.abs(r2[left]) > np.abs(r1[left]))
    assert np.all(np.sign(r1) == np.sign(offs)) and np.all(np.sign(r2) == np.sign(offs))
    # without Earth rotation the two rolls are equal in magnitude (symmetric stereo geometry)
    r1n, r2n = roll_vs_offset(offs, StereoTask(length_m=400e3, earth_rotation=False),
                              PlannerOptions(method=method))
    np.testing.assert_allclose(np.abs(r1n), np.abs(r2n), atol=1e-3 * DEG)


def test_q7_q8_q9_character_of_the_histories(fig35_exact):
    plan = fig35_exact
    im0, im1 = plan.images
    sl = plan.slew
    change = np.abs(sl.end_angles_rad - sl.start_angles_rad)
    for im in (im0, im1):
        var = np.ptp(im.angles_rad, axis=0)
        assert np.all(var < 0.5 * DEG)                       # Q8: nearly constant per image
        assert np.all(var < 0.1 * change)                    # Q7: same character in all channels
    tm = plan.timeline.t_k1_s + plan.timeline.slew_duration_s / 2
    for c in range(3):
        acc = sl.accels_rad_s2[:, c]
        lv = np.unique(acc)
        assert lv.size == 2 and lv[0] * lv[1] < 0            # Q9: two arcs, one switch
        assert np.all(acc[sl.t_s <= tm] == sl.accel_levels_rad_s2[0, c])
        rate = sl.rates_rad_s[:, c]
        inner = (sl.t_s[1:-1] < tm - 1) | (sl.t_s[1:-1] > tm + 1)
        dd = rate[2:] - 2 * rate[1:-1] + rate[:-2]
        assert np.all(np.abs(dd[inner[:dd.size]][:-1]) < 1e-12)  # rate piecewise linear
    # slew meets the images: angle continuous at t_k1 and t_n2
    np.testing.assert_allclose(sl.angles_rad[0], im0.angles_rad[-1], atol=1e-12)
    np.testing.assert_allclose(sl.angles_rad[-1, :2], im1.angles_rad[0, :2], atol=1e-10)


def test_q10_pitch_from_minus_x_to_plus_x(fig35_exact):
    x = fig35_exact.timeline.look_angle_rad
    p0 = fig35_exact.images[0].angles_rad[:, 0]
    p1 = fig35_exact.images[1].angles_rad[:, 0]
    assert np.all(p0 < 0) and np.all(p1 > 0)
    assert np.all(np.abs(p0 + x) < 1.0 * DEG) and np.all(np.abs(p1 - x) < 1.0 * DEG)
    # on the track without Earth rotation, the paper's geometry is exact: -x and +x
    plan = plan_stereo_pair(StereoTask(offset_m=0.0, earth_rotation=False), PlannerOptions(method="printed"))
    x = plan.timeline.look_angle_rad
    assert plan.images[0].angles_rad[0, 0] == pytest.approx(-x, abs=1e-6)
    assert plan.images[1].angles_rad[0, 0] == pytest.approx(x, abs=1e-6)


@pytest.mark.parametrize("kw,word", [
    ({"length_m": -5e3}, "length_m"),
    ({"latitude_rad": math.radians(83)}, "beyond the orbit's reach"),
    ({"latitude_rad": float("nan")}, "latitude_rad"),
    ({"offset_m": float("inf")}, "offset_m"),
    ({"altitude_m": -1.0}, "altitude_m"),
    ({"inclination_rad": 0.0}, "inclination_rad"),
])
def test_bad_task_input(kw, word):
    with pytest.raises(StereoInputError, match=word) as exc:
        StereoTask(**kw)
    assert "\n" not in str(exc.value)


def test_bad_options():
    with pytest.raises(StereoInputError, match="method"):
        PlannerOptions(method="magic")
    with pytest.raises(StereoInputError, match="slew_step_s"):
        PlannerOptions(slew_step_s=0.0)
    for bad in (0.0, -1.0, float("nan"), "wide"):
        with pytest.raises(StereoInputError, match="max_look_angle_rad") as exc:
            PlannerOptions(max_look_angle_rad=bad)
        assert "\n" not in str(exc.value)


def test_options_change_the_plan():
    base = plan_stereo_pair(StereoTask())
    neg = plan_stereo_pair(StereoTask(), PlannerOptions(yaw_sign="negative"))
    np.testing.assert_allclose(neg.images[0].angles_rad[:, 2], -base.images[0].angles_rad[:, 2])
    printed_t = plan_stereo_pair(StereoTask(), PlannerOptions(timeline="as_printed"))
    shift = -(base.timeline.total_s - base.timeline.image_duration_s) / 2
    assert printed_t.images[0].t_s[0] - base.images[0].t_s[0] == pytest.approx(shift, abs=1e-6)
    as_printed_u = plan_stereo_pair(StereoTask(), PlannerOptions(u_mode="as_printed"))
    assert not np.allclose(as_printed_u.images[0].angles_rad, base.images[0].angles_rad, atol=1e-3)
    yaw_end = plan_stereo_pair(StereoTask(), PlannerOptions(yaw_end="as_printed"))
    assert yaw_end.slew.end_angles_rad[2] == pytest.approx(base.images[1].angles_rad[1, 2])


def test_program_sampling(fig35_exact):
    prog = fig35_exact.program(1.0)
    tl = fig35_exact.timeline
    assert prog.t_s[0] == pytest.approx(tl.t_n1_s) and prog.t_s[-1] == pytest.approx(tl.t_k2_s)
    assert set(np.unique(prog.phase)) == {0, 1, 2}
    d = np.abs(np.diff(prog.angles_rad, axis=0))
    assert np.all(d < 3.5 * DEG)                              # no jumps at the phase changes


def test_cli_bad_input_is_one_line_exit_2(tmp_path):
    import os
    import subprocess
    import sys

    import stereo_planner
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    env = dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix,
               PYTHONPATH=os.path.dirname(os.path.dirname(stereo_planner.__file__)))
    script = os.path.join(root, "scripts", "plan_stereo.py")
    for args, word in ((["--length-km", "-10"], "length_m"), (["--latitude-deg", "nan"], "latitude_rad"),
                       (["--latitude-deg", "84"], "reach"),
                       (["--max-look-deg", "nan"], "max_look_angle_rad"),
                       (["--table-angles-deg", "0,30,20", "--table-times-s", "0,5,6"], "ascending")):
        res = subprocess.run([sys.executable, script, *args, "--no-maps", "--out", str(tmp_path)],
                             capture_output=True, text=True, env=env, timeout=60)
        assert res.returncode == 2
        assert res.stderr.startswith("plan_stereo: error: ") and word in res.stderr
        assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
