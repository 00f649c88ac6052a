"""Requirement Monte Carlo (issue 4, deliverable 5; sat_campaign.requirement and its command
line scripts/requirement_montecarlo.py): tiny runs (few runs, a fraction of an orbit) whose
outputs are checked for structure and for consistency with the per-run rows and with the
initial-state stream, and the per-run TLE regeneration. The binomial intervals and the pooled
3-sigma are tested by hand in test_campaign_statistics.py."""
import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from sat_campaign.statistics import clopper_pearson_interval, wilson_interval

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SCRIPT = os.path.join(ROOT, "scripts", "requirement_montecarlo.py")


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("mc")
    env = dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix)
    cmd = [sys.executable, SCRIPT, "-n", "5", "--orbits", "0.05", "--seed", "7", "--chunk", "3",
           "--disturbance", "constant", "--window-start-s", "200", "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    return out, r.stdout


def test_smoke_outputs(smoke):
    out, stdout = smoke
    s = json.load(open(out / "montecarlo.json"))
    assert s["runs"] == 5 and s["config"]["seeds"] == [7, 11]
    assert s["config"]["disturbance"] == "constant" and s["config"]["aerodynamic.model"] == "constant"
    assert 0 <= s["passed"] <= 5 and s["success_rate"] == s["passed"] / 5
    assert s["ci95_wilson"] == pytest.approx(list(wilson_interval(s["passed"], 5)))
    assert s["ci95_clopper_pearson"] == pytest.approx(list(clopper_pearson_interval(s["passed"], 5)))
    for key in ("angle_deg", "rate_deg_s"):
        assert len(s[key]["pooled_three_sigma"]) == 3
    assert set(s["acquisition_time"]) >= {"acquired_for_good", "never", "within_250_min"}
    assert set(s["first_box_entry"]) >= {"entered", "within_250_min", "median_box_fraction_after_entry"}
    assert s["ci95_first_entry_within_250_min_wilson"] == pytest.approx(
        list(wilson_interval(s["first_box_entry"]["within_250_min"], 5)))
    assert "first entry into the box" in stdout
    assert (out / "montecarlo.png").stat().st_size > 1000
    assert "95 % CI Wilson" in stdout and "3-sigma" in stdout
    rows = list(csv.DictReader(open(out / "runs.csv")))
    assert [int(r["seed"]) for r in rows] == [7, 8, 9, 10, 11]
    # 3 minutes of tumbling from the R4/R5 envelope: nobody meets the 0.01 deg/s requirement
    assert s["passed"] == 0 and all(r["passed"] == "0" for r in rows)
    # a run that acquired for good entered the box no later than that
    for r in rows:
        if r["acquisition_time_s"]:
            assert r["first_box_entry_s"] and float(r["first_box_entry_s"]) <= float(r["acquisition_time_s"])
    assert sum(bool(r["first_box_entry_s"]) for r in rows) == s["first_box_entry"]["entered"]
    # the per-run maxima are what the pooled figures are made of
    mx = np.array([[float(r[f"angle_deg_max_abs_{a}"]) for a in ("roll", "pitch", "yaw")] for r in rows])
    assert s["angle_deg"]["per_run_max_abs_max"] == pytest.approx(mx.max(0).tolist())


def test_smoke_initial_state_from_the_seed_stream(smoke):
    """The initial rates of each row are the 'initial_state' stream of its seed, in the R4/R5
    envelope (so seeds map reproducibly to the draws)."""
    from sat_common.random_streams import stream_rng
    out, _ = smoke
    T = 2 * np.pi / np.radians(0.0612)
    for r in csv.DictReader(open(out / "runs.csv")):
        rng = stream_rng(int(r["seed"]), "initial_state")
        tau = rng.uniform(0.0, T)
        rng.standard_normal(4)
        w = rng.uniform(-1.0, 1.0, 3) * np.array([4.0, 4.0, 2.0])
        got = [float(r[f"omega0_{a}_deg_s"]) for a in "xyz"]
        assert got == pytest.approx(w.tolist(), rel=1e-12)
        assert abs(got[0]) <= 4 and abs(got[1]) <= 4 and abs(got[2]) <= 2
        assert float(r["tau_s"]) == pytest.approx(tau, rel=1e-12)


def test_smoke_momentum_bias_wheel(tmp_path):
    """Issue 7: the wheel scenario of the Monte Carlo (pitch bias wheel + momentum_bias
    controller) on seed 4 (acquires in about 75 min) over 1.3 orbits, judged from 90 min: it
    passes, the wheel spun up to about h0 and stayed inside its limits, the report has the
    wheel peaks."""
    env = dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix)
    cmd = [sys.executable, SCRIPT, "-n", "1", "--orbits", "1.3", "--seed", "4", "--disturbance",
           "constant", "--controller", "momentum_bias", "--window-start-s", "5400", "--out", str(tmp_path)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    s = json.load(open(tmp_path / "montecarlo.json"))
    assert s["config"]["controller"] == "momentum_bias"
    assert s["passed"] == 1, s["reasons"]
    w = s["wheels"]
    h0 = w["limits"]["bias_momentum_Nms"]
    assert 0.9 * h0 < w["momentum_peak_Nms"]["window_max"] < 1.2 * h0
    assert w["momentum_peak_Nms"]["before_window_max"] <= w["limits"]["max_momentum_Nms"]
    assert w["torque_peak_Nm"]["before_window_max"] <= w["limits"]["max_torque_Nm"] + 1e-15
    assert "wheel |h| peak" in r.stdout


def test_physical_model_flies_the_issue_geometry(tmp_path):
    """--disturbance physical: physical aero and solar models and the ascending node at 10:30
    local time (RAAN 337.5 deg at the 12:00 UTC equinox epoch of the default scenario);
    --set still overrides it."""
    env = dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix)
    for extra, raan in (([], 337.5), (["--set", "orbit.raan_deg=10"], 10.0)):
        out = tmp_path / f"raan{raan}"
        cmd = [sys.executable, SCRIPT, "-n", "2", "--orbits", "0.01", "--chunk", "2", "--disturbance",
               "physical", "--window-start-s", "30", "--out", str(out)] + extra
        r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
        assert r.returncode == 0, r.stderr[-3000:]
        c = json.load(open(out / "montecarlo.json"))["config"]
        assert c["aerodynamic.model"] == "physical" and c["solar.model"] == "physical"
        assert c["orbit.raan_deg"] == raan
    out = tmp_path / "constant"
    r = subprocess.run([sys.executable, SCRIPT, "-n", "1", "--orbits", "0.005", "--disturbance", "constant",
                        "--window-start-s", "10", "--out", str(out)], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    c = json.load(open(out / "montecarlo.json"))["config"]
    assert c["aerodynamic.model"] == "constant" and c["solar.model"] == "constant" and c["orbit.raan_deg"] == 0.0


# ------------------------------------------------------------------ the real world (issue 14)
def _run(tmp, name, *args):
    env = dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix)
    out = tmp / name
    cmd = [sys.executable, SCRIPT, "--orbits", "0.04", "--window-start-s", "150",
           "--set", "trajectory.mode=table", "--out", str(out)] + list(args)
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    return r, out


def test_table_mode_per_run_epochs_reproducible_per_seed(tmp_path):
    """trajectory.mode table: each run flies from its own epoch (scenario epoch + spread draw +
    separation time tau), the epochs differ and lie in the spread; a run alone gives the same
    row as the same seed inside a batch (its plant, sensors and on-board design are its own)."""
    from sat_common.random_streams import stream_rng
    from sat_dynamics.trajectory import parse_epoch_utc
    r, out = _run(tmp_path, "batch", "-n", "2", "--seed", "7", "--chunk", "2", "--epoch-spread-days", "365")
    assert r.returncode == 0, r.stderr[-3000:]
    r1, out1 = _run(tmp_path, "alone", "-n", "1", "--seed", "8", "--epoch-spread-days", "365")
    assert r1.returncode == 0, r1.stderr[-3000:]
    rows = list(csv.DictReader(open(out / "runs.csv")))
    alone = list(csv.DictReader(open(out1 / "runs.csv")))
    assert rows[1] == alone[0]
    c = json.load(open(out / "montecarlo.json"))["config"]
    assert c["trajectory.mode"] == "table" and c["epoch_spread_days"] == 365.0
    epoch0 = parse_epoch_utc(c["epoch_utc"])
    assert rows[0]["epoch_utc"] != rows[1]["epoch_utc"]
    T = 2 * np.pi / np.radians(0.0612)
    for row in rows:
        seed = int(row["seed"])
        d = stream_rng(seed, "montecarlo.epoch").uniform(0.0, 365 * 86400.0)
        got = (parse_epoch_utc(row["epoch_utc"]) - epoch0).total_seconds()
        assert got == pytest.approx(d + float(row["tau_s"]), abs=1e-6)
        assert 0 <= float(row["tau_s"]) < T


def test_epoch_spread_needs_the_table_mode(tmp_path):
    env = dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix)
    r = subprocess.run([sys.executable, SCRIPT, "-n", "1", "--orbits", "0.01", "--epoch-spread-days", "10",
                        "--out", str(tmp_path)], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 2 and "trajectory.mode" in r.stderr and "Traceback" not in r.stderr
    r = subprocess.run([sys.executable, SCRIPT, "-n", "1", "--scenario", "no_such", "--out", str(tmp_path)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 2 and "no such scenario" in r.stderr


def test_sso_tle_regenerated_per_run_keeps_the_scenario_orbit():
    """The per-run TLE of a TLE source: make_sso_tle at the run's TLE epoch with the altitude,
    LTAN, e, argp, B* recovered from the scenario's TLE (inverting make_sso_tle)."""
    from sat_campaign import requirement as mc
    from sat_dynamics.orbits import make_sso_tle
    tle = make_sso_tle("2026-03-20T12:00:00Z", 665e3, 10.5)
    alt, ltan, e, argp, bstar = mc.sso_elements_of(tle)
    assert alt == pytest.approx(665e3, abs=1.0) and ltan == pytest.approx(10.5, abs=2e-3)
    assert e == pytest.approx(0.001) and argp == pytest.approx(90.0) and bstar == pytest.approx(1e-5)
    p = {"orbit.source": "tle", "orbit.tle_line1": tle.line1, "orbit.tle_line2": tle.line2,
         "epoch_utc": "2026-03-20T12:00:00Z", "orbit.argument_of_latitude_deg": 0.0,
         "orbit.mean_motion_deg_s": 0.0612, "orbit.altitude_m": 0.0, "earth.mu_m3_s2": 3.986004418e14,
         "earth.rotation": True, "earth.rotation_angle_at_epoch_deg": 358.0342}
    runs, offsets = mc.run_parameters(p, [3, 4], 5880.0, 200.0)
    for q, (d, tau) in zip(runs, offsets):
        assert q["orbit.tle_line1"] != tle.line1 and 0 <= d < 200 * 86400 and 0 <= tau < 5880
        from sat_dynamics.orbits import Tle
        own = Tle.parse(q["orbit.tle_line1"], q["orbit.tle_line2"])
        # the TLE's epoch is D after the scenario's, tau before the run's epoch
        assert (own.epoch.jd_utc1 + own.epoch.jd_utc2) - (2461120.0 + 0.0) == pytest.approx(d / 86400, abs=1e-7)
        a2, l2, *_ = mc.sso_elements_of(own)
        assert a2 == pytest.approx(665e3, abs=1.0) and l2 == pytest.approx(10.5, abs=2e-3)


def test_momentum_bias_wheel_in_the_real_world(tmp_path):
    """--scenario realistic_momentum_bias --controller momentum_bias with per-run epochs over a
    year at solar maximum (the issue 14 item 8 redesign candidate): it runs, each run flies its
    own epoch within the spread, the report names the real-world models and the wheel peaks,
    which stay inside the wheel's limits and are at least the spin-up to h0 (0.3 orbits:
    about 29 min, the wheel is at h0 after about 5 min)."""
    from sat_dynamics.trajectory import parse_epoch_utc
    env = dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix)
    cmd = [sys.executable, SCRIPT, "-n", "2", "--orbits", "0.3", "--seed", "6000", "--chunk", "2",
           "--scenario", "realistic_momentum_bias", "--controller", "momentum_bias",
           "--epoch-spread-days", "365", "--space-weather", "solar_max", "--window-start-s", "1200",
           "--out", str(tmp_path)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    s = json.load(open(tmp_path / "montecarlo.json"))
    c = s["config"]
    assert c["controller"] == "momentum_bias" and c["scenario"] == "realistic_momentum_bias"
    assert c["trajectory.mode"] == "table" and c["space_weather.preset"] == "solar_max"
    assert c["aerodynamic.model"] == "facets" and c["epoch_spread_days"] == 365.0
    rows = list(csv.DictReader(open(tmp_path / "runs.csv")))
    epoch0 = parse_epoch_utc(c["epoch_utc"])
    spread = [(parse_epoch_utc(x["epoch_utc"]) - epoch0).total_seconds() for x in rows]
    assert len(set(spread)) == 2 and all(0 <= x < 365 * 86400 + 5887 for x in spread)
    w = s["wheels"]
    h0 = w["limits"]["bias_momentum_Nms"]
    assert h0 * (1 - 1e-3) < w["momentum_peak_Nms"]["before_window_max"] <= w["limits"]["max_momentum_Nms"]
    assert w["torque_peak_Nm"]["before_window_max"] <= w["limits"]["max_torque_Nm"] * (1 + 1e-12)
    # detumbling: a tumble of up to |J omega| = 1.5 N m s against at most 10 A m^2 x 50 uT =
    # 5e-4 N m (0.6 N m s in the 20 min before the window) keeps the magnetorquers at their limit
    mq = s["magnetorquers"]
    assert mq["dipole_peak_Am2"]["before_window_max"] <= mq["limit_Am2"] * (1 + 1e-12)
    assert mq["saturated_fraction"]["before_window_median"] > 0.5
    assert "magnetorquer max |m_i|" in r.stdout
    # 29 min from the R4/R5 tumble: nobody is in the +-0.01 deg/s box yet
    assert s["passed"] == 0 and "wheel |h| peak" in r.stdout


def test_a_progress_bar_on_a_terminal_and_chunk_lines_elsewhere(tmp_path):
    """stderr a terminal (a pseudo-terminal here): a tqdm bar over the runs, no chunk lines;
    the smoke run above (pipes) prints the chunk lines and no bar."""
    import fcntl
    import pty
    import struct
    import termios
    env = dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix)
    cmd = [sys.executable, SCRIPT, "-n", "4", "--orbits", "0.02", "--seed", "7", "--chunk", "2",
           "--disturbance", "constant", "--window-start-s", "60", "--out", str(tmp_path)]
    main_fd, tty_fd = pty.openpty()
    fcntl.ioctl(tty_fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))   # a 120-column terminal
    try:
        r = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=tty_fd, text=True, env=env)
        os.close(tty_fd)
        seen = b""
        while True:
            try:
                chunk = os.read(main_fd, 4096)
            except OSError:          # the other end closed: the script has exited
                break
            if not chunk:
                break
            seen += chunk
        out, _ = r.communicate(timeout=300)
    finally:
        os.close(main_fd)
    assert r.returncode == 0, seen.decode(errors="replace")[-2000:]
    bar = seen.decode(errors="replace")
    assert "requirement_montecarlo: 100%" in bar and "4/4" in bar and "0/4 passed" in bar
    assert "2/4" in bar                    # advanced chunk by chunk
    assert "chunk seeds" not in out and "95 % CI Wilson" in out


def test_no_progress_bar_when_not_a_terminal(smoke):
    _, stdout = smoke
    assert "chunk seeds 7..9" in stdout and "chunk seeds 10..11" in stdout and "%|" not in stdout
