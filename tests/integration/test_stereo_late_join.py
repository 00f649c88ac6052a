"""Issue 7: the wheel_track controller subscribes to the latched (TRANSIENT_LOCAL) stereo
program and timeline, so a controller that starts after the planner has published still gets
both (real node processes over DDS)."""
import os
import signal
import subprocess
import sys
import time

from satsim_testing import SCENARIOS
from sat_common.parameters import dump_parameter_file
from sat_sim.launcher import fastdds_profile
from sat_sim.scenario import planner_section, resolve_scenario


def _wait_for(path, text, timeout_s):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if os.path.exists(path) and text in open(path, encoding="utf-8", errors="replace").read():
            return True
        time.sleep(0.1)
    return False


def test_controller_started_after_the_planner_gets_the_program(dds_env):
    scenario = os.path.join(SCENARIOS, "stereo.yaml")
    params = dds_env / "params.yaml"
    dump_parameter_file({"controller": resolve_scenario(scenario)["controller"],
                         "stereo_planner": planner_section(scenario)}, str(params))
    env = dict(os.environ, FASTRTPS_DEFAULT_PROFILES_FILE=fastdds_profile(), PYTHONUNBUFFERED="1")
    bindir = os.path.dirname(sys.executable)
    logs = {n: dds_env / f"{n}.log" for n in ("planner", "controller")}
    procs = {}
    try:
        procs["planner"] = subprocess.Popen([os.path.join(bindir, "planner_node"), "--ros-args", "--params-file", str(params)],
                                            stdout=open(logs["planner"], "wb"), stderr=subprocess.STDOUT, env=env,
                                            start_new_session=True)
        assert _wait_for(logs["planner"], "stereo plan (exact)", 60), "planner did not publish"
        time.sleep(1.0)                   # published well before the controller exists
        procs["controller"] = subprocess.Popen([os.path.join(bindir, "controller_node"), "--ros-args", "--params-file", str(params)],
                                               stdout=open(logs["controller"], "wb"), stderr=subprocess.STDOUT, env=env,
                                               start_new_session=True)
        assert _wait_for(logs["controller"], "tracking the stereo program: 204 points", 60), \
            open(logs["controller"]).read()
        assert _wait_for(logs["controller"], "stereo image windows: 1101.51-1181.12 s, 1224.54-1304.15 s", 10)
    finally:
        for p in procs.values():
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGINT)
        for p in procs.values():
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
