"""scripts/plan_stereo.py as a user runs it (subprocess): products, --step-s, --targets, defaults in
--help, one-line errors with exit 2 (issue 17 items 3, 4, 6)."""
import json
import os
import subprocess
import sys

import pytest

import stereo_planner
from stereo_planner.products import read_aem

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


def test_targets_listed_bad_rows_reported_rest_kept(tmp_path):
    f = tmp_path / "t.csv"
    f.write_text("name,lat_deg,lon_deg,height_m,strip_azimuth_deg,strip_length_m\n"
                 "Toulouse,43.6045,1.444,146,,\nBad,95,0,0,,\nEtna,37.75,14.99,3000,190,60000\n"
                 "Toulouse,1,1,0,,\n")
    res = run(*FAST, "--out", str(tmp_path / "o"), "--targets", str(f))
    assert res.returncode == 2                                          # some targets rejected
    err = res.stderr.splitlines()
    assert len(err) == 2 and all(e.startswith("plan_stereo: error: ") for e in err)
    assert f"{f}:3 (name 'Bad'): latitude 95 deg outside [-90, 90]" in err[0]
    assert "duplicate name, first at" in err[1] and "Traceback" not in res.stderr
    assert "Toulouse: point at 43.60450, 1.44400 deg" in res.stdout
    assert "Etna: strip at 37.75000, 14.99000 deg" in res.stdout
    listing = json.loads((tmp_path / "o" / "targets.json").read_text())
    assert [t["name"] for t in listing["targets"]] == ["Toulouse", "Etna"]
    assert len(listing["rejected"]) == 2 and not any(p["planned"] for p in listing["plans"])
    assert (tmp_path / "o" / "program.aem").exists()                  # the paper's case still written
    good = tmp_path / "g.geojson"
    good.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [1.444, 43.6045]},
         "properties": {"name": "Toulouse"}}]}))
    res = run(*FAST, "--out", str(tmp_path / "g"), "--targets", str(good))
    assert res.returncode == 0 and res.stderr == ""


def test_malformed_target_file_one_line_exit_2(tmp_path):
    f = tmp_path / "t.csv"
    f.write_text("name,lat,lon\nA,1,2\n")
    res = run(*FAST, "--out", str(tmp_path / "o"), "--targets", str(f))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert "header lacks column(s) lat_deg, lon_deg, height_m" in res.stderr
    assert not (tmp_path / "o").exists()
