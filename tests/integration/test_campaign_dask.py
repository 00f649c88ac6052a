"""A campaign on a Dask cluster started as separate local processes (`dask scheduler`,
`dask worker` from the venv), through --scheduler ADDRESS; the results equal a serial run."""
import os
import socket
import subprocess
import sys
import time

from sat_campaign.cli import main
from sat_campaign.distributed import read_rows, table_columns
from sat_campaign.models import PitchModel
from sat_campaign.pitch_model import PitchOptions

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SRC = [os.path.join(ROOT, "src", p) for p in ("sat_common", "sat_dynamics", "sat_sensors", "sat_controller",
                                             "sat_sim", "sat_campaign")]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_port(port, timeout=30):
    t0 = time.time()
    while time.time() - t0 < timeout:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.1)
    raise AssertionError("dask scheduler did not start")


def test_campaign_on_separate_scheduler_and_workers(tmp_path):
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(SRC + [os.environ.get("PYTHONPATH", "")]))
    logs = open(tmp_path / "dask.log", "w")
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], env=env, stdout=logs, stderr=logs)]
    try:
        _wait_port(port)
        procs += [subprocess.Popen([dask, "worker", addr, "--nthreads", "1", "--nworkers", "1",
                                    "--no-nanny", "--no-dashboard"], env=env, stdout=logs, stderr=logs)
                  for _ in range(2)]
        args = ["montecarlo", "--model", "pitch", "-n", "12", "--orbits", "0.2", "--window-start-s", "600",
                "--chunk", "4", "--no-progress", "--no-plots"]
        assert main(args + ["--scheduler", addr, "--out", str(tmp_path / "remote")]) == 0
        assert main(args + ["--workers", "0", "--out", str(tmp_path / "serial")]) == 0
        cols = table_columns(PitchModel(PitchOptions(orbits=0.2, window_start_s=600.0)))
        remote = sorted(read_rows(str(tmp_path / "remote" / "runs.csv"), cols), key=lambda r: r["run_id"])
        serial = sorted(read_rows(str(tmp_path / "serial" / "runs.csv"), cols), key=lambda r: r["run_id"])
        assert len(remote) == 37 and remote == serial
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        logs.close()
    assert all(p.poll() is not None for p in procs)
