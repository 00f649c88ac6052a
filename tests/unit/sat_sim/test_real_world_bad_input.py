"""Issue 14 "Bad input": run_sim.sh (the real entry point) stops before starting any node, with
one line naming the problem and exit 2, for an unparsable TLE, a TLE far from the epoch, an epoch
outside the field model's validity over the run, a space-weather file with a gap over the run,
a facet with a zero area or a non-unit normal, and an Earth rotation angle typed apart from the
epoch."""
import os
import subprocess

import pytest

from satsim_testing import ROOT
from sat_dynamics.geometry import default_papers_geometry

GEOMETRY = default_papers_geometry().to_parameters()
TLE1 = "1 99999U          26079.50000000  .00000000  00000-0  10000-4 0    02"


def flat(values):
    return "[" + ", ".join(repr(float(x)) for x in values) + "]"


def zero_area():
    a = list(GEOMETRY["geometry.facet_areas_m2"])
    a[3] = 0.0
    return f"environment:geometry.facet_areas_m2={flat(a)}"


def long_normal():
    n = list(GEOMETRY["geometry.facet_normals"])
    n[6:9] = [0.0, 1.01, 0.0]
    return f"environment:geometry.facet_normals={flat(n)}"


def gappy_file(tmp_path):
    f = tmp_path / "sw.csv"
    days = ["2026-03-17", "2026-03-18", "2026-03-19", "2026-03-21", "2026-03-22"]    # no 03-20
    f.write_text("date,f107_sfu,f107a_sfu,ap\n" + "".join(f"{d},140,140,15\n" for d in days))
    return ["--set", "space_weather.preset=file", "--set", f"space_weather.file={f}"]


CASES = {
    "unparsable TLE": (lambda tmp: ["--set", "orbit.tle_line1=" + TLE1[:-1] + "7"],
                       "TLE line 1: checksum"),
    "TLE far from the epoch": (lambda tmp: ["--set", "epoch_utc='2026-05-20T12:00:00Z'"],
                               "61.0 days before the scenario epoch"),
    "epoch outside the field model": (
        lambda tmp: ["--set", "epoch_utc='2029-12-31T18:00:00Z'", "--set", "orbit.tle_max_age_days=2000"],
        "is outside the validity of igrf14 (1900.0-2030.0)"),
    "wmm before 2025": (
        lambda tmp: ["--set", "field.model=wmm2025", "--set", "epoch_utc='2024-06-01T00:00:00Z'",
                     "--set", "orbit.tle_max_age_days=2000"], "outside the validity of wmm2025"),
    "space-weather gap": (gappy_file, "gap, day 2026-03-20 missing"),
    "facet with zero area": (lambda tmp: ["--set", zero_area()], "facet 3 has area 0 m^2"),
    "non-unit facet normal": (lambda tmp: ["--set", long_normal()], "facet 2 normal"),
    "unparsable epoch": (lambda tmp: ["--set", "epoch_utc=garbage"],
                         "parameter 'epoch_utc': must be an ISO 8601 UTC time"),
    "angle typed apart from the epoch": (
        lambda tmp: ["--set", "earth.rotation_angle_at_epoch_deg=357.698277"],
        "is inconsistent with the epoch 2026-03-20T12:00:00.000000Z"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_realistic_bad_input_is_one_line_exit_2(case, tmp_path):
    make_args, needle = CASES[case]
    out_dir = tmp_path / "runs"
    out_dir.mkdir()
    args = ["--scenario", "realistic", "--out", str(out_dir)] + make_args(tmp_path)
    out = subprocess.run([os.path.join(ROOT, "scripts", "run_sim.sh")] + args,
                         capture_output=True, text=True, timeout=120)
    err = [ln for ln in out.stderr.splitlines() if ln.strip() and not ln.startswith("satsim: ")]
    assert out.returncode == 2, out.stderr
    assert len(err) == 1 and err[0].startswith("run_sim: error:") and needle in err[0], err
    assert "Traceback" not in out.stderr
    assert not any(out_dir.iterdir())          # nothing started, nothing written
