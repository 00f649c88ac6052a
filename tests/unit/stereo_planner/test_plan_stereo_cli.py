"""scripts/plan_stereo.py as a user runs it (subprocess): products, --step-s, --targets, defaults in
--help, one-line errors with exit 2 (issue 17 items 3, 4, 6)."""
import csv
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import stereo_planner
from stereo_planner.products import read_aem

from real_cases import point_in_ring

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SCRIPT = os.path.join(ROOT, "scripts", "plan_stereo.py")
ENV = dict(os.environ, SATSIM_ENV_READY="1", SATSIM_VENV=sys.prefix,
           PYTHONPATH=os.path.dirname(os.path.dirname(stereo_planner.__file__)),
           MPLCONFIGDIR=os.path.join(sys.prefix, ".cache", "matplotlib"))
FAST = ["--no-maps", "--no-plots"]


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, env=ENV,
                          timeout=120)


def test_help_shows_every_default():
    res = run("--help")
    assert res.returncode == 0
    body = res.stdout[res.stdout.index("options:"):]
    entries, cur = {}, None                  # option -> its help text (joined lines)
    for line in body.splitlines():
        if line.startswith("  -"):
            cur = line.split()[0].rstrip(",")
            entries[cur] = line
        elif cur and line.startswith("     "):
            entries[cur] += " " + line.strip()
        else:
            cur = None
    entries.pop("-h")
    assert len(entries) > 30
    for opt, text in entries.items():        # every option shows its default
        assert "(default: " in " ".join(text.split()), opt
    for opt, default in (("--step-s", "1.0"), ("--altitude-km", "650.0"), ("--epoch", "2026-03-20T12:00:00Z"),
                         ("--map-step-deg", "1.0"), ("--out", "out/stereo"), ("--method", "exact")):
        assert f"(default: {default})" in " ".join(entries[opt].split()), opt


def test_products_and_step(tmp_path):
    res = run(*FAST, "--out", str(tmp_path), "--step-s", "5", "--epoch", "2026-06-01T00:00:00Z",
              "--object-id", "2026-123A", "--focal-length-m", "12.9", "--pixel-pitch-um", "13")
    assert res.returncode == 0, res.stderr
    seg = read_aem(tmp_path / "program.aem").segments[0]
    t = seg.t_s("2026-06-01T00:00:00Z")
    plan = json.loads((tmp_path / "plan.json").read_text())
    tl = plan["timeline"]
    assert t[0] == pytest.approx(tl["t_n1_s"], abs=1e-6) and t[-1] == pytest.approx(tl["t_k2_s"], abs=1e-6)
    assert t[1] - t[0] == pytest.approx(5.0, abs=1e-6)                 # --step-s is used
    assert seg.metadata["OBJECT_ID"] == "2026-123A"
    rows = (tmp_path / "program.csv").read_text().splitlines()
    assert len(rows) == 1 + len(t)
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["gsd_1_m"] == pytest.approx(m["slant_range_1_m"] * 13e-6 / 12.9)
    assert (tmp_path / "metrics.csv").exists()
    res = run(*FAST, "--out", str(tmp_path / "b"), "--step-s", "20")
    assert len(read_aem(tmp_path / "b" / "program.aem").segments[0].epochs_utc) < len(t) / 3


def test_no_products(tmp_path):
    assert run(*FAST, "--out", str(tmp_path), "--no-products").returncode == 0
    assert sorted(os.listdir(tmp_path)) == ["plan.json"]


@pytest.mark.parametrize("args, word", [
    (["--step-s", "0"], "--step-s must be > 0"),
    (["--epoch", "yesterday"], "not an ISO 8601 UTC date-time"),
    (["--epoch", "2026-03-20T12:00:00+02:00"], "not UTC"),
    (["--object-name", "A = B"], "object_name must be a non-empty single line"),
    (["--focal-length-m", "10"], "give both --focal-length-m and --pixel-pitch-um"),
    (["--focal-length-m", "-1", "--pixel-pitch-um", "10"], "--focal-length-m must be > 0"),
    (["--targets", "nothing.csv"], "cannot read"),
    (["--targets", "t.txt"], "unknown target file type"),
])
def test_bad_input_one_line_exit_2(tmp_path, args, word):
    res = run(*FAST, "--out", str(tmp_path / "o"), *args)
    assert res.returncode == 2
    assert res.stderr.startswith("plan_stereo: error: ") and word in res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    assert not (tmp_path / "o").exists()                               # nothing done


TARGETS_CSV = ("name,lat_deg,lon_deg,height_m,strip_azimuth_deg,strip_length_m\n"
               "Toulouse,43.6045,1.444,146,,\n"            # a point: a 20 km strip along the track
               "Bad,95,0,0,,\n"                            # out of range: rejected by the reader
               "Etna,37.75,14.99,3000,190,60000\n"         # a strip against the track
               "Pole,89.5,0,0,,\n"                         # beyond the orbit's reach: no pass
               "Huge,40,-3.7,600,0,1500000\n")             # longer than any stereo strip


@pytest.fixture(scope="module")
def targets_run(tmp_path_factory):
    """The realistic scenario's TLE (the default orbit) over 3 days from the scenario epoch."""
    d = tmp_path_factory.mktemp("targets")
    f = d / "t.csv"
    f.write_text(TARGETS_CSV)
    res = run("--targets", str(f), "--out", str(d / "o"), "--window-days", "3", "--step-s", "2")
    return f, d / "o", res


def _great_circle_m(lat1, lon1, lat2, lon2):
    p1, p2, dl = math.radians(lat1), math.radians(lat2), math.radians(lon2 - lon1)
    c = math.sin(p1) * math.sin(p2) + math.cos(p1) * math.cos(p2) * math.cos(dl)
    return 6371e3 * math.acos(max(-1.0, min(1.0, c)))


def test_targets_schedule_summary_and_errors(targets_run):
    f, out, res = targets_run
    assert res.returncode == 2, res.stderr                              # targets at fault
    err = res.stderr.splitlines()
    assert len(err) == 3 and all(e.startswith("plan_stereo: error: ") for e in err), err
    assert f"{f}:3 (name 'Bad'): latitude 95 deg outside [-90, 90]" in err[0]
    assert "target 'Pole': no pass in the window" in err[1]
    assert "target 'Huge': strip length 1500.0 km exceeds the longest stereo strip" in err[2]
    assert "Traceback" not in res.stderr
    with open(out / "schedule.csv", newline="") as fh:
        rows = {r["name"]: r for r in csv.DictReader(fh)}
    assert rows["Etna"]["status"] == rows["Toulouse"]["status"] == "scheduled"
    assert rows["Pole"]["kind"] == "no_pass" and rows["Huge"]["kind"] == "strip_too_long"
    assert "name 'Bad'" in rows[""]["reason"] and rows[""]["kind"] == "bad_row"
    js = json.loads((out / "schedule.json").read_text())
    assert js["epoch_utc"].startswith("2026-03-20T12:00:00") and js["orbit_kind"] == "tle"
    assert len(js["targets"]) == 5
    starts = [r["start_utc"] for r in js["targets"] if r["status"] == "scheduled"]
    assert starts == sorted(starts)                                     # in time order
    assert sorted(os.listdir(out)) == ["01_Etna", "02_Toulouse", "schedule.csv", "schedule.json",
                                       "targets.json"]
    assert not (out / "program.aem").exists()                          # the paper's case is not planned


@pytest.mark.parametrize("name, lat, lon, length_m", [("01_Etna", 37.75, 14.99, 60e3),
                                                      ("02_Toulouse", 43.6045, 1.444, 20e3)])
def test_targets_products_per_acquisition(targets_run, name, lat, lon, length_m):
    _, out, _ = targets_run
    d = out / name
    assert sorted(os.listdir(d)) == ["footprints.geojson", "map.png", "metrics.csv", "metrics.json",
                                     "plan.json", "program.aem", "program.csv"]
    assert (d / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    plan = json.loads((d / "plan.json").read_text())
    tl, epoch = plan["timeline"], plan["epoch_utc"]
    assert plan["feasible"] and plan["orbit_source"] == "tle"
    # AEM: the program CSV's times and angles, the quaternion = (R_OB from the B-4 angles)^-1
    seg = read_aem(d / "program.aem").segments[0]
    with open(d / "program.csv", newline="") as fh:
        prog = list(csv.DictReader(fh))
    t_csv = np.array([float(r["t_s"]) for r in prog])
    assert seg.t_s(epoch) == pytest.approx(t_csv, abs=1e-6)
    assert t_csv[0] == pytest.approx(tl["t_n1_s"], abs=1e-9) and t_csv[-1] == pytest.approx(tl["t_k2_s"], abs=1e-9)
    assert t_csv[1] - t_csv[0] == pytest.approx(2.0)                   # --step-s
    ang = np.radians([[float(r[k]) for k in ("pitch_deg", "roll_deg", "yaw_deg")] for r in prog])
    r_ob = Rotation.from_euler("YXZ", ang)
    assert np.max((Rotation.from_quat(seg.rotation_orbital_from_body()) * r_ob.inv()).magnitude()) < 1e-9
    assert seg.metadata["REF_FRAME_A"] == "SATSIM_ORBITAL" and seg.metadata["ATTITUDE_DIR"] == "A2B"
    # footprints: two image polygons containing the target, the strip centred on it
    fc = json.loads((d / "footprints.geojson").read_text())
    polys = [ft for ft in fc["features"] if ft["geometry"]["type"] == "Polygon"]
    line, = [ft for ft in fc["features"] if ft["geometry"]["type"] == "LineString"]
    assert [p["properties"]["image"] for p in polys] == [1, 2]
    assert all(point_in_ring((lon, lat), p["geometry"]["coordinates"][0]) for p in polys)
    (lo1, la1), (lo2, la2) = line["geometry"]["coordinates"]
    assert _great_circle_m(la1, lo1, la2, lo2) == pytest.approx(length_m - 100.0, rel=5e-3)
    assert _great_circle_m(0.5 * (la1 + la2), 0.5 * (lo1 + lo2), lat, lon) < 300.0
    # metrics: Sun at the target in daylight (the default 10 deg constraint), B/H = base / height
    m = json.loads((d / "metrics.json").read_text())
    assert 10.0 <= m["sun_elevation_deg"] <= 90.0 and 0.0 <= m["sun_azimuth_deg"] < 360.0
    assert m["base_to_height"] == pytest.approx(m["base_m"] / m["height_m"])
    assert 600e3 < m["height_m"] < 700e3                              # the TLE's ~665 km orbit
    assert m["image1_gsd_los_m"] == pytest.approx(m["image1_slant_range_m"] * 13e-6 / 12.9)
    assert m["image1_look_angle_deg"] <= 40.0 and m["image2_look_angle_deg"] <= 40.0


def test_targets_orbit_from_tle_file_and_lines(targets_run, tmp_path):
    """The scenario's TLE given as a file (with a name line) or as two options: the same schedule."""
    f, out, _ = targets_run
    import yaml
    with open(os.path.join(ROOT, "ros_ws", "scenarios", "realistic.yaml")) as fh:
        orbit = yaml.safe_load(fh)["/**"]["ros__parameters"]["orbit"]
    tle = tmp_path / "sat.tle"
    tle.write_text(f"SATSIM\n{orbit['tle_line1']}\n{orbit['tle_line2']}\n")
    res = run("--targets", str(f), "--out", str(tmp_path / "a"), "--window-days", "3",
              "--tle-file", str(tle), "--no-plots")
    assert res.returncode == 2
    ref = [(r["name"], r["status"], r.get("start_utc")) for r in
           json.loads((out / "schedule.json").read_text())["targets"]]
    got = json.loads((tmp_path / "a" / "schedule.json").read_text())["targets"]
    assert [(r["name"], r["status"], r.get("start_utc")) for r in got] == ref
    assert not (tmp_path / "a" / "01_Etna" / "map.png").exists()       # --no-plots


def test_targets_orbit_from_a_state_vector(targets_run, tmp_path):
    """The TLE's GCRS state at the epoch (SGP4), propagated with J2: the same acquisitions, their
    start within 2 s of the TLE's (J2 alone against SGP4's secular terms over 2 days)."""
    f, out, _ = targets_run
    import yaml
    from sat_dynamics.orbits import Tle, tle_state_gcrs
    from sat_dynamics.timescales import Epoch
    with open(os.path.join(ROOT, "ros_ws", "scenarios", "realistic.yaml")) as fh:
        orbit = yaml.safe_load(fh)["/**"]["ros__parameters"]["orbit"]
    r, v = tle_state_gcrs(Tle.parse(orbit["tle_line1"], orbit["tle_line2"]),
                          Epoch.from_iso("2026-03-20T12:00:00Z"), [0.0])
    sv = ",".join(repr(float(x)) for x in (*r[0], *v[0]))
    res = run("--targets", str(f), "--out", str(tmp_path / "a"), "--window-days", "3",
              f"--state-vector={sv}", "--no-plots")
    assert res.returncode == 2 and res.stderr.count("\n") == 3
    got = json.loads((tmp_path / "a" / "schedule.json").read_text())
    ref = json.loads((out / "schedule.json").read_text())["targets"]
    assert got["orbit_kind"] == "state_vector"
    assert [(r["name"], r["status"]) for r in got["targets"]] == [(r["name"], r["status"]) for r in ref]
    for a, b in zip(got["targets"], ref):
        if a["status"] == "scheduled":
            dt = (np.datetime64(a["start_utc"][:-1]) - np.datetime64(b["start_utc"][:-1])) / np.timedelta64(1, "s")
            assert 0.0 < abs(dt) < 2.0


def test_targets_geojson_strip_by_its_ends_all_scheduled_exit_0(tmp_path):
    """GeoJSON: a point and a strip given by its two ends; both planned, no error, exit 0."""
    g = tmp_path / "t.geojson"
    g.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [1.444, 43.6045, 146.0]},
         "properties": {"name": "Toulouse"}},
        {"type": "Feature", "geometry": {"type": "LineString",
                                         "coordinates": [[14.93, 37.48, 3000.0], [15.05, 38.02, 3000.0]]},
         "properties": {"name": "Etna ends"}}]}))
    res = run("--targets", str(g), "--out", str(tmp_path / "o"), "--window-days", "3", "--no-plots")
    assert res.returncode == 0 and res.stderr == "", res.stderr
    rows = json.loads((tmp_path / "o" / "schedule.json").read_text())["targets"]
    assert sorted(r["name"] for r in rows if r["status"] == "scheduled") == ["Etna ends", "Toulouse"]
    d, = [r["directory"] for r in rows if r["name"] == "Etna ends"]
    assert d.endswith("_Etna_ends")
    (lo1, la1), (lo2, la2) = [ft for ft in json.loads((tmp_path / "o" / d / "footprints.geojson").read_text())[
        "features"] if ft["geometry"]["type"] == "LineString"][0]["geometry"]["coordinates"]
    length = _great_circle_m(37.48, 14.93, 38.02, 15.05)              # the ends as given, ~61 km
    assert _great_circle_m(la1, lo1, la2, lo2) == pytest.approx(length, abs=0.005 * length)


def test_targets_point_at_a_pole_is_rejected_rest_planned(tmp_path):
    """A point target at the pole is no strip (no azimuth): one line naming it, the next target
    is still planned and reported (here: no pass in 2.4 h), rows in file order, exit 2."""
    f = tmp_path / "t.csv"
    f.write_text("name,lat_deg,lon_deg,height_m,strip_azimuth_deg,strip_length_m\n"
                 "NP,90,0,0,,\nEtna,37.75,14.99,3000,190,60000\n")
    res = run("--targets", str(f), "--out", str(tmp_path / "o"), "--window-days", "0.1", "--no-plots")
    assert res.returncode == 2
    err = res.stderr.splitlines()
    assert len(err) == 2 and "target 'NP'" in err[0] and "pole has no azimuth" in err[0]
    assert "target 'Etna': no pass in the window" in err[1]
    rows = json.loads((tmp_path / "o" / "schedule.json").read_text())["targets"]
    assert [(r["name"], r["kind"]) for r in rows] == [("NP", "bad_target"), ("Etna", "no_pass")]


def test_targets_no_pass_in_a_short_window(targets_run, tmp_path):
    """A window of 2 h: nothing scheduled, every valid target named on stderr, still exit 2."""
    f, _, _ = targets_run
    res = run("--targets", str(f), "--out", str(tmp_path / "o"), "--window-days", str(2 / 24), "--no-plots")
    assert res.returncode == 2
    err = res.stderr.splitlines()
    assert len(err) == 5 and sum("no pass in the window" in e for e in err) == 4
    rows = json.loads((tmp_path / "o" / "schedule.json").read_text())["targets"]
    assert [r["status"] for r in rows].count("not scheduled") == 4


@pytest.mark.parametrize("args, word", [
    (["--tle-line1", "1 bad"], "give both --tle-line1 and --tle-line2"),
    (["--tle-line1", "1 bad", "--tle-line2", "2 bad"], "TLE: "),
    (["--tle-file", "missing.tle"], "cannot read"),
    (["--state-vector", "1,2,3"], "--state-vector needs 6 numbers"),
    (["--window-days", "0"], "--window-days must be > 0"),
    (["--min-elevation-deg", "95"], "min_elevation must be in [0, 90] deg"),
    (["--scenario", "nothing.yaml"], "--scenario"),
])
def test_targets_bad_options_one_line_exit_2(targets_run, tmp_path, args, word):
    f, _, _ = targets_run
    res = run("--targets", str(f), "--out", str(tmp_path / "o"), *args)
    assert res.returncode == 2
    assert res.stderr.startswith("plan_stereo: error: ") and word in res.stderr, res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    assert not (tmp_path / "o").exists()                               # nothing done


def test_malformed_target_file_one_line_exit_2(tmp_path):
    f = tmp_path / "t.csv"
    f.write_text("name,lat,lon\nA,1,2\n")
    res = run(*FAST, "--out", str(tmp_path / "o"), "--targets", str(f))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert "header lacks column(s) lat_deg, lon_deg, height_m" in res.stderr
    assert not (tmp_path / "o").exists()


def test_targets_tri_stereo_option(tmp_path):
    """--acquisition triplet: three footprints, metrics per image pair (1-3 converges most), the
    AEM = the CSV's programme with phases image1 .. image3; prefer_triplet falls back to the pair
    of a strip too long for a triplet and says why; a bad choice is one line, exit 2."""
    f = tmp_path / "t.csv"
    f.write_text("name,lat_deg,lon_deg,height_m,strip_azimuth_deg,strip_length_m\n"
                 "Toulouse,43.6045,1.444,146,,\nLong,52,-100,0,0,550000\n")
    out = tmp_path / "o"
    res = run("--targets", str(f), "--out", str(out), "--window-days", "3", "--no-plots",
              "--min-sun-elevation-deg", "-90", "--acquisition", "prefer_triplet")
    assert res.returncode == 0 and res.stderr == "", res.stderr
    with open(out / "schedule.csv", newline="") as fh:
        rows = {r["name"]: r for r in csv.DictReader(fh)}
    assert rows["Toulouse"]["acquisition"] == "triplet" and rows["Toulouse"]["note"] == ""
    assert rows["Long"]["acquisition"] == "pair"
    assert rows["Long"]["note"].startswith("triplet not feasible (line outside the look cone")
    assert json.loads((out / "schedule.json").read_text())["acquisition"] == "prefer_triplet"
    d = out / rows["Toulouse"]["directory"]
    fc = json.loads((d / "footprints.geojson").read_text())
    polys = [ft for ft in fc["features"] if ft["geometry"]["type"] == "Polygon"]
    assert [p["properties"]["image"] for p in polys] == [1, 2, 3]
    assert all(point_in_ring((1.444, 43.6045), p["geometry"]["coordinates"][0]) for p in polys)
    m = json.loads((d / "metrics.json").read_text())
    c12, c23, c13 = (m[f"pair{k}_convergence_angle_deg"] for k in ("12", "23", "13"))
    assert c13 > c12 and c13 > c23 and c13 == pytest.approx(c12 + c23, rel=0.02)
    assert m["pair13_base_to_height"] == pytest.approx(m["pair13_base_m"] / m["pair13_height_m"])
    assert m["pair12_image2_time_utc"] == m["pair23_image1_time_utc"]      # the near-nadir view
    plan = json.loads((d / "plan.json").read_text())
    assert plan["acquisition"] == "triplet" and plan["feasible"]
    seg = read_aem(d / "program.aem").segments[0]
    with open(d / "program.csv", newline="") as fh:
        prog = list(csv.DictReader(fh))
    assert list(dict.fromkeys(r["phase"] for r in prog)) == ["image1", "retarget", "image2", "image3"]
    t_csv = np.array([float(r["t_s"]) for r in prog])
    assert seg.t_s(plan["epoch_utc"]) == pytest.approx(t_csv, abs=1e-6)
    assert t_csv[-1] == pytest.approx(plan["timeline"]["t_k3_s"], abs=1e-9)
    ang = np.radians([[float(r[k]) for k in ("pitch_deg", "roll_deg", "yaw_deg")] for r in prog])
    r_ob = Rotation.from_euler("YXZ", ang)
    assert np.max((Rotation.from_quat(seg.rotation_orbital_from_body()) * r_ob.inv()).magnitude()) < 1e-9
    # the pair's files have no tri-stereo columns
    res = run("--targets", str(f), "--out", str(tmp_path / "p"), "--window-days", "3", "--no-plots",
              "--min-sun-elevation-deg", "-90")
    with open(tmp_path / "p" / "schedule.csv", newline="") as fh:
        assert "acquisition" not in next(csv.reader(fh))
    bad = run("--targets", str(f), "--out", str(tmp_path / "b"), "--acquisition", "quad")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1
    assert bad.stderr.startswith("plan_stereo: error: argument --acquisition: invalid choice")
    assert not (tmp_path / "b").exists()
    helptext = " ".join(run("--help").stdout.split())
    assert "{pair,triplet,prefer_triplet}" in helptext and "(default: pair)" in helptext
