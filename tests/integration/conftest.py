"""Integration helpers: run real node processes over real DDS, one ROS_DOMAIN_ID per graph."""
import os
import re
import subprocess
import sys

import pytest

from satsim_testing import SCENARIOS

@pytest.fixture
def dds_env(tmp_path, monkeypatch):
    from sat_sim.domain import reserve_domain_id
    reservation = reserve_domain_id()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(reservation.domain_id))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "roslog"))
    yield tmp_path
    reservation.release()


def run_dds(run_dir, scenario, overrides=(), **kw):
    """Run a scenario over DDS with the launcher; asserts every process has exited."""
    from sat_sim.launcher import run_graph
    from sat_sim.scenario import resolve_scenario
    resolved = resolve_scenario(os.path.join(SCENARIOS, f"{scenario}.yaml"), list(overrides))
    os.makedirs(run_dir, exist_ok=True)
    result = run_graph(resolved, str(run_dir), scenario, **kw)
    for name, code in result["exit_codes"].items():
        assert code is not None, f"{name} still running"
    assert_no_leftover_processes(result["pids"])
    return resolved, result


def assert_no_leftover_processes(pids):
    for pid in pids:
        try:
            os.killpg(pid, 0)
        except ProcessLookupError:
            continue
        except PermissionError:
            pass
        raise AssertionError(f"process group {pid} left behind")


def zombie_shared_memory():
    """Fast DDS segments/ports of dead processes: what `fastdds shm clean` had to remove."""
    out = subprocess.run([os.path.join(os.path.dirname(sys.executable), "fastdds"), "shm", "clean"],
                         capture_output=True, text=True, timeout=60).stdout
    return {k: int(n) for n, k in re.findall(r"(\d+) zombie (ports|segments) cleaned", out)}
