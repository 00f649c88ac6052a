"""Issue 13: the tick chain composed into one process (`run_sim --layout composed`,
sat_sim.tick_chain) is the same graph as one process per node: the same nodes, topics and
messages, so the same bag byte for byte, and the same truth as the in-process driver; a stop
signal closes its bag like any run; a replacement controller keeps its own process beside it."""
import os
import signal
import sys
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

from integration.conftest import (assert_no_leftover_processes, finish, graph_processes, run_dds,
                                  start_run_sim, wait_for_tick)
from satsim_testing import ROOT, scenario_params
from sat_sim import bag as B
from sat_sim.driver import InProcessDriver
from sat_sim.launcher import summarize

OVERRIDES = [("run.orbits", 0.25), ("seed", 7)]
CHAIN = ("environment", "sensors", "controller", "dynamics")
# topics whose payload holds wall-clock or run-folder facts (stats, parameters with paths)
RUN_SPECIFIC = {"/satsim/node_stats", "/satsim/node_parameters", "/satsim/provenance"}


def bag_messages(bag):
    with AnyReader([Path(bag)]) as reader:
        out = {}
        for c, t, raw in reader.messages():
            out.setdefault(c.topic, []).append((t, bytes(raw)))
    return out


def test_composed_layout_records_the_bag_of_the_processes_layout(dds_env):
    _, procs = run_dds(dds_env / "processes", "default", OVERRIDES)
    _, comp = run_dds(dds_env / "composed", "default", OVERRIDES, layout="composed")
    assert procs["exit_codes"] == {n: 0 for n in ("recorder",) + CHAIN}, procs["errors"]
    assert comp["exit_codes"] == {"recorder": 0, "tick_chain": 0}, comp["errors"]
    a, b = bag_messages(procs["bag"]), bag_messages(comp["bag"])
    assert set(a) == set(b) and {"/truth/odom", "/sensors/gyro", "/controller/mode"} <= set(a)
    for topic in a:
        if topic in RUN_SPECIFIC:
            assert len(a[topic]) == len(b[topic]), topic
        elif topic == "/controller/mode":
            # no header: the bag stamps it with the last /clock the recorder took, so this checks
            # the recorder's arrival order too (the controller sends the mode before its command)
            assert a[topic] == b[topic], topic
            assert [t for t, _ in b[topic]] == [k * 1_000_000_000 for k in range(len(b[topic]))]
        else:
            assert a[topic] == b[topic], topic          # every stamp and every byte
    for result in (procs, comp):
        s = summarize(result, "default")
        assert s["lockstep_timeouts"] == 0 and s["messages_lost"] == {} and s["faults"] == {}, s
    # every node of the chain sent its stats and logged its start and stop in the one log
    stats = [m.data for _, m in B.read_messages(comp["bag"], ["/satsim/node_stats"])["/satsim/node_stats"]]
    assert {n for n in CHAIN if any(f'"node": "{n}"' in x for x in stats)} == set(CHAIN)
    log = Path(comp["logs"]["tick_chain"]).read_text()
    for n in CHAIN:
        assert f"[{n}]: started" in log and f"[{n}]: stopping (run complete)" in log, (n, log[-2000:])
    # and the truth is the in-process driver's, bit for bit
    truth = B.truth_arrays(comp["bag"])
    ref = InProcessDriver(scenario_params("default", OVERRIDES), [7]).run()
    assert len(truth["t_s"]) == ref["q"].shape[1] > 1400
    for key in ("q", "omega", "r_eci", "v_body"):
        assert np.array_equal(truth[key], ref[key][0]), key


def test_sigterm_stops_a_composed_run_and_closes_its_bag(tmp_path):
    out = tmp_path / "runs"
    proc = start_run_sim(out, ["--scenario", "reference_bdot", "--set", "run.duration_s=20000",
                               "--layout", "composed"])
    try:
        run_dir = wait_for_tick(proc, out, 100)
        nodes = graph_processes(proc.pid, n=2)
        assert set(nodes) == {"recorder", "tick_chain"}, nodes
        os.kill(proc.pid, signal.SIGTERM)
    finally:
        stdout, stderr = finish(proc)
    assert proc.returncode == 128 + signal.SIGTERM, (proc.returncode, stderr)
    assert "Traceback" not in stderr + stdout, stderr
    assert_no_leftover_processes([p.pid for p in nodes.values()])
    with AnyReader([Path(run_dir) / "bag"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        n = sum(1 for _ in reader.messages())
    assert n == sum(counts.values()) and counts["/truth/odom"] >= 101, counts
    log = (Path(run_dir) / "logs" / "tick_chain.log").read_text()
    for name in CHAIN:
        assert f"[{name}]: stopping (stop signal)" in log and f"[{name}]: exit stats" in log, name


def test_a_replacement_controller_runs_beside_the_composed_chain(dds_env):
    example = os.path.join(ROOT, "examples", "third_party_controller", "rate_damping_controller.py")
    _, result = run_dds(dds_env / "third", "reference_bdot", [("run.duration_s", 300.0)],
                        controller_cmd=[sys.executable, example, "--law", "bdot"],
                        controller_inputs=("/sensors/magnetometer",), layout="composed")
    assert result["exit_codes"]["recorder"] == 0 and result["exit_codes"]["tick_chain"] == 0, result["errors"]
    assert "controller" in result["exit_codes"]
    s = summarize(result, "reference_bdot")
    # the dynamics took the example's command for every one of the 301 ticks (a missing one is a
    # lockstep timeout, a bad one a rejection). Not asserted: that the bag holds those commands:
    # the example does not wait for the recorder's subscription before it publishes, and the
    # dynamics' start-up wait sees that both endpoints exist, not that they have matched, so a
    # run of 1.6 s can end before the recorder matched the example's writer (seen in CI, both
    # layouts; see the closing note of issue 13)
    assert s["lockstep_timeouts"] == 0 and not s["faults"].get("dynamics"), s
    truth = B.truth_arrays(result["bag"])
    assert len(truth["t_s"]) == 301


def test_a_diverging_composed_run_is_a_run_failure_not_a_start_up_failure(dds_env):
    """The dynamics stops the run on a non-finite state (exit 4) before its first progress
    report; composed, the process that exits 4 is tick_chain: still the run's own stop (a
    summary, the bag's full close), not a node that failed at start-up."""
    import json
    import subprocess
    sets = ["time.integration_step_s=60.0", "time.control_period_s=60.0",
            "initial.omega_deg_s=[500.0,500.0,500.0]", "run.duration_s=1200.0"]
    args = [os.path.join(ROOT, "scripts", "run_sim.sh"), "--scenario", "reference_bdot", "--out",
            str(dds_env / "runs"), "--layout", "composed"] + [x for s in sets for x in ("--set", s)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, (r.stdout, r.stderr)
    err = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith("satsim: ")]
    assert len(err) == 1 and err[0].startswith("run_sim: error: node tick_chain exited with status 4: "
                                                "dynamics_node: error: state non-finite at t = 120 s"), err
    (run_dir,) = [os.path.join(dds_env / "runs", x) for x in os.listdir(dds_env / "runs")]
    assert B.truth_arrays(os.path.join(run_dir, "bag"))["t_s"].tolist() == [0.0, 60.0]
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
        s = json.load(f)
    assert s["exit_codes"]["tick_chain"] == 4 and s["missing_stats"] == [], s
