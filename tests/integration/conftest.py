"""Integration helpers: run real node processes over real DDS, one ROS_DOMAIN_ID per graph."""
import glob
import os
import re
import signal
import subprocess
import sys
import time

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


def own_domain_env():
    """The environment for a run_sim.sh subprocess that reserves its own domain id (the
    launcher's lock, not the test's): no ROS_DOMAIN_ID exported."""
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


def start_run_sim(out, args, env=None, sigint_ignored=False):
    """run_sim.sh in its own session (its process group is the launcher's: run_sim.sh execs
    python), stdout/stderr piped. `sigint_ignored`: as a run started in the background of a
    script (`cmd &`), which inherits SIGINT as SIG_IGN; else as from a terminal (SIG_DFL)."""
    from satsim_testing import ROOT
    disposition = signal.SIG_IGN if sigint_ignored else signal.SIG_DFL
    return subprocess.Popen([os.path.join(ROOT, "scripts", "run_sim.sh"), "--out", str(out)] + list(args),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env=env if env is not None else own_domain_env(),
                            preexec_fn=lambda: signal.signal(signal.SIGINT, disposition))


def run_folder(out):
    dirs = glob.glob(os.path.join(str(out), "*", "logs"))
    return os.path.dirname(dirs[0]) if dirs else None


def wait_for_tick(proc, out, tick, timeout=180.0):
    """Wait until the dynamics of the run under `out` has reported `tick` in its progress file
    (the graph is connected and running); the run folder. Fails if the run ends first."""
    from sat_sim.launcher import current_tick
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        d = run_folder(out)
        if d is not None and current_tick(os.path.join(d, "logs", "dynamics.tick")) >= tick:
            return d
        if proc.poll() is not None:
            raise AssertionError(f"the run ended (status {proc.returncode}) before tick {tick}: "
                                 f"{proc.stderr.read()}")
        time.sleep(0.05)
    raise AssertionError(f"tick {tick} not reached in {timeout} s")


def graph_processes(launcher_pid, n=5, timeout=60.0):
    """{node name: psutil.Process} of the launcher's node processes (its direct children)."""
    import psutil
    names = {"recorder_node": "recorder", "environment_node": "environment", "sensors_node": "sensors",
             "controller_node": "controller", "dynamics_node": "dynamics", "tick_chain": "tick_chain"}
    deadline = time.monotonic() + timeout
    while True:
        found = {}
        for c in psutil.Process(launcher_pid).children():
            try:
                cmd = c.cmdline()
            except psutil.NoSuchProcess:
                continue
            for word in cmd[:2]:
                base = os.path.basename(word)
                if base in names:
                    found[names[base]] = c
        if len(found) >= n or time.monotonic() > deadline:
            return found
        time.sleep(0.05)


def finish(proc, timeout=180.0):
    """(stdout, stderr) of a run_sim.sh subprocess; on timeout, kill its group and fail."""
    try:
        return proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise AssertionError(f"run_sim.sh did not end within {timeout} s")


def shm_files_of(pids):
    """The Fast DDS shared-memory files (/dev/shm/fastrtps_*, sem.fastrtps_*) that the
    processes `pids` have mapped or open: what their death may leave behind."""
    found = set()
    for pid in pids:
        try:
            with open(f"/proc/{pid}/maps", encoding="ascii", errors="replace") as f:
                for line in f:
                    path = line.split(None, 5)[5].strip() if len(line.split(None, 5)) == 6 else ""
                    if path.startswith("/dev/shm/") and "fastrtps" in path:
                        found.add(path.replace(" (deleted)", ""))
            for fd in os.listdir(f"/proc/{pid}/fd"):
                try:
                    target = os.readlink(f"/proc/{pid}/fd/{fd}")
                except OSError:
                    continue
                if target.startswith("/dev/shm/") and "fastrtps" in target:
                    found.add(target.replace(" (deleted)", ""))
        except OSError:
            continue
    return found
