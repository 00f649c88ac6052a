"""A campaign killed halfway keeps its finished runs and resumes without redoing them."""
import json
import os
import signal
import subprocess
import sys
import time

from sat_campaign.cli import main
from sat_campaign.distributed import read_rows, table_columns
from sat_campaign.models import PitchModel, run_chunk
from sat_campaign.pitch_model import PitchOptions

ARGS = ["montecarlo", "--model", "pitch", "-n", "400", "--orbits", "3", "--workers", "0",
        "--chunk", "20", "--no-progress", "--no-plots"]


def _rows(path):
    with open(path, encoding="utf-8") as f:
        return max(0, sum(1 for _ in f) - 1)


def test_kill_then_resume(tmp_path):
    out = str(tmp_path / "mc")
    csv_path = os.path.join(out, "runs.csv")
    code = f"import sys; from sat_campaign.cli import main; sys.exit(main({ARGS + ['--out', out]!r}))"
    proc = subprocess.Popen([sys.executable, "-c", code], env=dict(os.environ),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        t0 = time.time()
        while time.time() - t0 < 60:
            if os.path.exists(csv_path) and _rows(csv_path) >= 60:
                break
            assert proc.poll() is None, "campaign ended before it could be killed"
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    model = PitchModel(PitchOptions(orbits=3.0))
    kept = read_rows(csv_path, table_columns(model))
    n_kept = len(kept)
    assert 60 <= n_kept < 425 and n_kept % 20 in (0, 5)     # whole chunks (the budget's 25 + MC chunks of 20)
    assert main(ARGS + ["--out", out]) == 0
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        info = json.load(f)["execution"]
    assert info["reused"] == n_kept and info["computed"] == 425 - n_kept
    rows = {r["run_id"]: r for r in read_rows(csv_path, table_columns(model))}
    assert len(rows) == 425
    # kept and resumed rows are what a run from scratch gives
    specs = [s for s in model.mc_specs(400, 0) if s["run_id"] in ("mc0000000", "mc0000399")]
    for new in run_chunk(model, specs):
        assert new == rows[new["run_id"]]


def test_torn_last_line_is_dropped_and_redone(tmp_path):
    out = str(tmp_path / "b")
    args = ["budget", "--model", "pitch", "--orbits", "0.2", "--window-start-s", "600", "--workers", "0",
            "--chunk", "5", "--no-progress", "--no-plots", "--out", out]
    assert main(args) == 0
    path = os.path.join(out, "runs.csv")
    with open(path, encoding="utf-8") as f:
        lines = f.readlines()
    with open(path, "w", encoding="utf-8") as f:
        f.writelines(lines[:-3])
        f.write(lines[-3][: len(lines[-3]) // 2])          # a kill in the middle of a write
    assert main(args) == 0
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        info = json.load(f)["execution"]
    assert info["computed"] == 3 and info["reused"] == 22
    with open(path, encoding="utf-8") as f:
        assert f.read().count("\n") == 26


def test_resume_with_other_configuration_is_refused(tmp_path, capsys):
    out = str(tmp_path / "c")
    base = ["budget", "--model", "pitch", "--orbits", "0.2", "--window-start-s", "600", "--workers", "0",
            "--no-progress", "--no-plots", "--out", out]
    assert main(base) == 0
    capsys.readouterr()
    assert main(base + ["--gg-sign", "as_printed"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "different campaign configuration" in err[0]
