"""Issue 6 item 2: SIGTERM of the recorder leaves a valid bag; after SIGKILL, recover_bag.py
rewrites the partial file into a valid bag that holds every message up to the stated bound
(one 32 KiB chunk)."""
import os
import subprocess

import numpy as np

from satsim_testing import ROOT, scenario_params
from integration.conftest import run_dds, zombie_shared_memory
from sat_sim import bag as B
from sat_sim.driver import InProcessDriver

RUN = [("run.duration_s", 2000.0), ("lockstep.recorder_max_lag_ticks", 20), ("lockstep.timeout_s", 2.0)]
KILL_AT = 1000


def assert_prefix_of_truth(bag):
    truth = B.truth_arrays(bag)
    n = len(truth["t_s"])
    holes = np.nonzero(np.diff(truth["t_s"]) != 1.0)[0]
    assert truth["t_s"][0] == 0.0 and len(holes) == 0, (n, truth["t_s"][holes], truth["t_s"][holes + 1])
    ref = InProcessDriver(scenario_params("reference_bdot", RUN), [0])
    ref.n_ticks = n - 1
    out = ref.run()
    assert np.array_equal(truth["q"], out["q"][0]) and np.array_equal(truth["omega"], out["omega"][0])
    return n


def test_sigterm_of_recorder_leaves_a_valid_bag(dds_env):
    _, result = run_dds(dds_env / "run", "reference_bdot", RUN, faults=[(KILL_AT, "term", "recorder")])
    assert result["exit_codes"]["dynamics"] == 0 and result["exit_codes"]["recorder"] == 0
    assert os.path.exists(os.path.join(result["bag"], "metadata.yaml"))
    n = assert_prefix_of_truth(result["bag"])
    assert KILL_AT - 20 <= n - 1 < 2000


def test_sigkill_of_recorder_then_recover(dds_env):
    _, result = run_dds(dds_env / "run", "reference_bdot", RUN, faults=[(KILL_AT, "kill", "recorder")])
    assert result["exit_codes"]["dynamics"] == 0
    bag = result["bag"]
    assert not os.path.exists(os.path.join(bag, "metadata.yaml"))
    assert zombie_shared_memory() == {"ports": 0, "segments": 0}   # the launcher cleaned up
    rec = subprocess.run([os.path.join(ROOT, "scripts", "recover_bag.py"), bag], capture_output=True,
                         text=True, timeout=120)
    assert rec.returncode == 0, rec.stderr
    assert os.path.exists(os.path.join(bag, "metadata.yaml"))
    counts = B.topic_counts(bag)
    n = assert_prefix_of_truth(bag)
    # at the kill the recorder had every message up to tick KILL_AT - 20 (back-pressure); the
    # recovered bag may miss only the last open chunk: <= 32 KiB of messages
    per_tick = os.path.getsize(os.path.join(bag, "bag.mcap")) / n
    lost_ticks = max(0, (KILL_AT - 20) - (n - 1))
    assert lost_ticks * per_tick <= 32 * 1024 + per_tick, (lost_ticks, per_tick)
    for topic in ("/clock", "/environment/magnetic_field", "/sensors/magnetometer"):
        assert abs(counts[topic] - n) <= 32 * 1024 / per_tick + 1


def test_recover_rejects_what_is_not_a_bag(tmp_path):
    (tmp_path / "x.mcap").write_bytes(b"not an mcap file at all")
    for target in (str(tmp_path), str(tmp_path / "missing")):
        r = subprocess.run([os.path.join(ROOT, "scripts", "recover_bag.py"), target], capture_output=True,
                           text=True, timeout=60)
        err = [ln for ln in r.stderr.splitlines() if not ln.startswith("satsim: ")]   # env set-up lines
        assert r.returncode == 2 and len(err) == 1 and err[0].startswith("recover_bag: error:")
        assert "Traceback" not in r.stderr
