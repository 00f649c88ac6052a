"""Smoke versions of budget and montecarlo for both models (tiny sizes), outputs, bad input."""
import csv
import json
import os
import subprocess
import sys

import pytest

from sat_campaign.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
PITCH = ["--model", "pitch", "--orbits", "0.2", "--window-start-s", "600", "--workers", "0", "--no-progress"]
THREE = ["--model", "threeaxis", "--set", "run.duration_s=60", "--window-start-s", "30", "--workers", "0",
         "--no-progress"]


def _summary(out):
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        return json.load(f)


@pytest.mark.parametrize("model_args,n_factors,channels", [(PITCH, 12, 2), (THREE, 20, 6)])
def test_budget_smoke(tmp_path, capsys, model_args, n_factors, channels):
    out = str(tmp_path / "b")
    assert main(["budget", "--out", out] + model_args) == 0
    text = capsys.readouterr().out
    assert "D_lim (12)" in text and "sigma pop" in text
    s = _summary(out)
    assert s["n_factors"] == n_factors and len(s["budget"]) == channels
    for ch, b in s["budget"].items():
        if b["D_lim"] is not None:
            assert b["D_lim"] == pytest.approx(b["D_nom"] * (1 + (b["M"] + 3 * b["sigma_population"]) / 100))
    with open(os.path.join(out, "budget_table.csv"), encoding="utf-8") as f:
        assert len(list(csv.DictReader(f))) == n_factors
    with open(os.path.join(out, "runs.csv"), encoding="utf-8") as f:
        assert len(list(csv.DictReader(f))) == 1 + 2 * n_factors
    assert os.path.getsize(os.path.join(out, "budget_xi.png")) > 1000


@pytest.mark.parametrize("model_args", [PITCH, THREE + ["--no-budget"]])
def test_montecarlo_smoke(tmp_path, capsys, model_args):
    # (the three-axis budget is smoke-tested above; a three-axis driver costs ~0.5 s to build)
    out = str(tmp_path / "m")
    assert main(["montecarlo", "-n", "6", "--seed", "5", "--out", out] + model_args) == 0
    assert "q99.73" in capsys.readouterr().out
    s = _summary(out)
    for c in s["compare"]:
        assert c["mc_n"] == 6 and c["mc_ci_upper"] is None       # 6 runs bound nothing above
    assert os.path.getsize(os.path.join(out, "montecarlo_hist.png")) > 1000
    with open(os.path.join(out, "runs.csv"), encoding="utf-8") as f:
        seeds = sorted(int(r["seed"]) for r in csv.DictReader(f) if r["kind"] == "mc")
    assert seeds == list(range(5, 11))


def test_rerun_pitch_in_process(tmp_path, capsys):
    out = str(tmp_path / "m")
    assert main(["montecarlo", "-n", "3", "--out", out, "--no-plots"] + PITCH) == 0
    capsys.readouterr()
    assert main(["rerun", "--out", out, "--run-id", "mc0000002"]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert line.endswith("difference from the table: 0")


@pytest.mark.parametrize("args,needle", [
    (["budget", "--model", "pitch", "--dt", "-1"], "--dt"),
    (["budget", "--model", "threeaxis", "--set", "no.such=1"], "no.such"),
    (["budget", "--model", "threeaxis", "--scenario", "nope"], "nope"),
    (["montecarlo", "-n", "0"], "-n"),
    (["budget", "--model", "pitch", "--set", "seed=1"], "threeaxis only"),
    (["rerun", "--out", "/nonexistent/x", "--run-id", "nominal"], "no campaign"),
    (["budget", "--scheduler", "tcp://127.0.0.1:1", "--orbits", "0.01", "--window-start-s", "1"], "scheduler"),
])
def test_bad_input_one_line_exit_2(tmp_path, capsys, args, needle):
    assert main(args + ["--out", str(tmp_path / "x")] if args[0] != "rerun" else args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("accuracy_campaign: error:") and needle in err[0]


def test_script_bad_option_exit_2_no_traceback():
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "accuracy_campaign.py"), "budget",
                        "--model", "nope"], capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode == 2 and "Traceback" not in r.stderr
