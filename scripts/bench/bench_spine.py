#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Spine benchmark (issue 2, acceptance 6): reference_bdot (1 Hz control, 0.1 s RK4, 17,650 s)
over DDS and in-process (the compiled tick loop and the per-tick Python loop); and what holding the
environment torques over a control tick costs compared with evaluating them at every integration
step. Basilisk timed beside satsim in the same invocation: scripts/bench/bench_vs_basilisk.py.

    scripts/bench/bench_spine.py [--repeats N] [--skip-dds] [--skip-in-process] [--skip-held]
                                 [--layout processes|composed|both]

The DDS runs also print the steady state (ticks 1000 to the end, start-up and shutdown left out):
wall time and the CPU time of all node processes per tick, read from /proc by the launcher's
monitor; CPU time per tick is the figure that compares best on a shared machine.
"""
import argparse  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCEN = os.path.join(ROOT, "ros_ws", "scenarios")


def merged(name, overrides=()):
    from sat_sim.scenario import merged_node_parameters, resolve_scenario
    res = resolve_scenario(os.path.join(SCEN, f"{name}.yaml"), list(overrides))
    return res, merged_node_parameters(res)


def bench_in_process(repeats):
    from sat_sim.driver import InProcessDriver
    _, p = merged("reference_bdot")
    for compiled in (True, False):
        InProcessDriver(p, [0]).run(record=False, compiled=compiled)     # JIT cache warm-up
        times = []
        for _ in range(repeats):
            d = InProcessDriver(p, [0])
            t0 = time.perf_counter()
            d.run(record=False, compiled=compiled)
            times.append(time.perf_counter() - t0)
        steps = d.n_ticks * d.plant.steps_per_tick
        med = statistics.median(times)
        print(f"in-process driver ({'compiled tick loop' if compiled else 'per-tick Python loop'}), "
              f"reference_bdot: {steps} RK4 steps, median {med:.3f} s over {repeats} "
              f"({steps / med:,.0f} steps/s)")


def _stat_cpu_s(path):
    with open(path) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _proc_cpu_s(pids):
    """CPU time [s] (user + system) of each process {name: pid}, and of its main thread (the
    Python interpreter's: the nodes' callbacks and rclpy) as "name:main"; the rest of a
    process's CPU is its other threads' (Fast DDS's receive, event and discovery threads).
    None when a process is gone."""
    out = {}
    for name, pid in pids.items():
        try:
            out[name] = _stat_cpu_s(f"/proc/{pid}/stat")
            out[f"{name}:main"] = _stat_cpu_s(f"/proc/{pid}/task/{pid}/stat")
        except (OSError, IndexError, ValueError):
            return None
    return out


PROCESSES = {"processes": 5, "composed": 2}     # graph processes of each layout, reference_bdot


def bench_dds(repeats, layouts=("processes",)):
    """reference_bdot (3 orbits, 17,650 ticks) over DDS, bag recorded, in each layout,
    interleaved; wall time, real-time factor, and in the steady state (from tick 1000) the wall
    and the CPU per tick of each graph process. Returns {layout: [wall s]}."""
    from sat_sim.launcher import run_graph, summarize
    walls = {lay: [] for lay in layouts}
    for i in range(repeats):
        for layout in layouts:
            res, _ = merged("reference_bdot")
            steady = []

            def monitor(pids, tick):
                if tick is not None and tick >= 1000 and len(pids) >= PROCESSES[layout]:
                    cpu = _proc_cpu_s(pids)
                    if cpu is not None:
                        steady.append((tick, time.monotonic(), cpu))
            with tempfile.TemporaryDirectory() as d:
                os.environ["ROS_DOMAIN_ID"] = str(90 + i)
                os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
                load = os.getloadavg()[0]
                t0 = time.perf_counter()
                r = run_graph(res, d, "reference_bdot", monitor=monitor, layout=layout)
                total = time.perf_counter() - t0
                s = summarize(r, "reference_bdot")
            walls[layout].append(total)
            print(f"  DDS run {i + 1}, layout {layout}: {total:.1f} s wall to the bag closed and every "
                  f"process gone ({17650 / total:.0f}x real time; run_sim's figure, processes start to "
                  f"the dynamics' exit: {r['wall_s']:.1f} s, {s['real_time_factor']}x), "
                  f"{17650 / total:,.0f} ticks/s, "
                  f"{s['messages_recorded']} messages, lost {sum(s['messages_lost'].values())}, "
                  f"lockstep timeouts {s['lockstep_timeouts']}, detumbled at {s['detumble_time_s']} s; "
                  f"load average {load:.2f} -> {os.getloadavg()[0]:.2f}", flush=True)
            if len(steady) >= 2 and steady[-1][0] > steady[0][0]:
                (k0, t0, c0), (k1, t1, c1) = steady[0], steady[-1]
                per = {n: 1e3 * (c1[n] - c0[n]) / (k1 - k0) for n in c0 if n in c1}
                procs = [n for n in per if ":" not in n]
                print(f"    steady state, ticks {k0}..{k1}: {1e3 * (t1 - t0) / (k1 - k0):.2f} ms wall per "
                      f"tick ({(k1 - k0) / (t1 - t0):.0f}x real time), CPU per tick "
                      f"{sum(per[n] for n in procs):.2f} ms: "
                      + ", ".join(f"{n} {per[n]:.2f} (main thread {per[n + ':main']:.2f}, other threads "
                                  f"{per[n] - per[n + ':main']:.2f})" for n in procs)
                      + " (target 800x = 1.25 ms wall per tick)", flush=True)
    for layout in layouts:
        med = statistics.median(walls[layout])
        print(f"DDS graph, layout {layout}, reference_bdot 3 orbits: median {med:.1f} s wall, "
              f"{17650 / med:.0f}x real time (target 800x)")
    return walls


def bench_held_torques():
    """Default scenario, 1 orbit: environment torques held over the 1 s tick (the graph's
    semantics) vs re-evaluated at every 0.1 s step, same dipole commands."""
    from sat_dynamics.rigid_body import propagate
    from sat_sim.driver import InProcessDriver
    _, p = merged("default", [("run.orbits", 1.0)])
    held = InProcessDriver(p, [1])
    fine = InProcessDriver(p, [1])
    S = held.plant.steps_per_tick
    dq, dw, dtq = 0.0, 0.0, 0.0
    for k in range(held.n_ticks):
        _, _, _, env, _, m = held.tick_io(k)
        propagate(held.q, held.w, k * S, S, held.plant, m.dipole, env.held)
        _, _, _, env_f, _, m_f = fine.tick_io(k)
        for j in range(S):
            t_s = ((k * S + j) * fine.plant.dt_ns) / 1e9
            from sat_dynamics.environment import orbit_state
            r, _ = orbit_state(fine.plant, t_s)
            tq = fine.env.evaluate(t_s, r, fine.q).held if j else env_f.held
            dtq = max(dtq, float(np.abs(tq - env_f.held).max()))
            propagate(fine.q, fine.w, k * S + j, 1, fine.plant, m_f.dipole, tq)
        dw = max(dw, float(np.abs(held.w - fine.w).max()))
        dq = max(dq, float(np.degrees(2 * np.arccos(min(1.0, abs(np.sum(held.q * fine.q)))))))
    print(f"holding body-magnetism + aero + solar torques over the 1 s tick vs every 0.1 s step, "
          f"default scenario, 1 orbit: torque change within a tick up to {dtq:.2e} N m; "
          f"max rate difference {np.degrees(dw):.2e} deg/s, max attitude difference {dq:.2e} deg")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-dds", action="store_true")
    ap.add_argument("--skip-in-process", action="store_true")
    ap.add_argument("--skip-held", action="store_true")
    ap.add_argument("--layout", choices=("processes", "composed", "both"), default="both",
                    help="DDS graph layout(s) to time (both: interleaved)")
    a = ap.parse_args()
    if not a.skip_in_process:
        bench_in_process(a.repeats)
    if not a.skip_dds:
        bench_dds(a.repeats, ("processes", "composed") if a.layout == "both" else (a.layout,))
    if not a.skip_held:
        bench_held_torques()


if __name__ == "__main__":
    main()
