"""A stop signal sent straight to the ticking process (the dynamics, or composed the tick_chain
process), not to run_sim: the process stops cleanly and exits 0, exactly as at the end of a run,
so the launcher reads the dynamics' last line of its tick file to tell the two apart. The run is
reported as ended early (exit 1, one error line naming the node and the tick), the bag is closed
and holds the ticks published, and nothing is left behind."""
import json
import os
import signal

import pytest

from integration.conftest import (assert_no_leftover_processes, finish, graph_processes,
                                  run_folder, start_run_sim, wait_for_tick)
from sat_sim import bag as B

N = 400
STOP_AT = 100


@pytest.mark.parametrize("layout,victim,n_procs", [("processes", "dynamics", 5), ("composed", "tick_chain", 2)])
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_stop_signal_to_the_ticking_process_ends_the_run_early_and_fails_it(tmp_path, layout, victim, n_procs, sig):
    out = tmp_path / "runs"
    proc = start_run_sim(out, ["--scenario", "reference_bdot", "--set", f"run.duration_s={N}",
                               "--layout", layout])
    try:
        run_dir = wait_for_tick(proc, out, STOP_AT)
        nodes = graph_processes(proc.pid, n=n_procs)
        os.kill(nodes[victim].pid, sig)
    finally:
        stdout, stderr = finish(proc)
    assert "Traceback" not in stderr, stderr
    assert proc.returncode == 1, (stdout, stderr)
    err = [ln for ln in stderr.splitlines() if ln.startswith("run_sim: error:")]
    assert len(err) == 1 and f"node {victim} ended the run early, at tick " in err[0] \
        and f" of {N}: a stop signal was sent to it" in err[0], stderr
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
        s = json.load(f)
    (fail,) = s["node_failures"]
    assert fail["node"] == victim and fail["end"] == "stopped" and fail["exit_code"] == 0, fail
    # the bag was closed with every node's stats and holds the ticks the dynamics published
    assert s["missing_stats"] == [] and s["messages_lost_total"] == 0, s
    t = B.truth_arrays(os.path.join(run_dir, "bag"))["t_s"]
    assert STOP_AT <= fail["at_tick"] < N and len(t) == fail["at_tick"] + 1, (fail, len(t))
    assert_no_leftover_processes([p.pid for p in nodes.values()])


def _started(log_path):
    try:
        with open(log_path, encoding="utf-8", errors="replace") as f:
            return "started: pid" in f.read()
    except OSError:
        return False


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_stop_signal_before_tick_0_is_an_early_end_too(tmp_path, sig):
    """Stopped while it waits for the graph (here: for a controller that never publishes), the
    dynamics exits 0 having published no tick: the run ended early all the same, and says so
    (before: no failure named, only "cannot analyse the bag: no /truth/odom messages")."""
    import time
    out = tmp_path / "runs"
    proc = start_run_sim(out, ["--scenario", "reference_bdot", "--set", "run.duration_s=60",
                               "--controller-cmd", "sh -c 'sleep 600'"])
    try:
        nodes = graph_processes(proc.pid, n=5)
        deadline = time.monotonic() + 120
        while not (run_folder(out) and _started(os.path.join(run_folder(out), "logs", "dynamics.log"))):
            assert time.monotonic() < deadline and proc.poll() is None, "the dynamics never started"
            time.sleep(0.02)
        os.kill(nodes["dynamics"].pid, sig)
    finally:
        stdout, stderr = finish(proc)
    assert "Traceback" not in stderr, stderr
    assert proc.returncode == 1, (stdout, stderr)
    err = [ln for ln in stderr.splitlines() if ln.startswith("run_sim: error:")]
    assert any("node dynamics ended the run early, before tick 0 of 60: a stop signal was sent to it"
               in ln for ln in err), stderr
    assert_no_leftover_processes([p.pid for p in nodes.values()])
