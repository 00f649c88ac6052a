#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""satsim beside Basilisk on this machine, in one invocation: the `reference_bdot` case
(tests/data/basilisk_bdot_README.md; 17,650 s, RK4 0.1 s, B-dot at 1 Hz) run by both, interleaved.

    scripts/bench/bench_vs_basilisk.py --with-basilisk [--pairs 5] [--dds-runs 3]
        [--mc-runs-per-core 4] [--campaign-n 1000] [--skip-dds] [--skip-mc]
        [--dds-layout processes|composed|both]

1. Single run, in-process: Basilisk and satsim alternately (B A B A ..., --pairs pairs after one
   untimed warm-up of each), each a fresh process. "whole process" = interpreter start to exit
   (imports, build, run with the state recorded at 1 Hz, detumble summary); "loop only" = the
   simulation call (Basilisk ExecuteSimulation, satsim InProcessDriver.run). Target: satsim
   >= 2x faster on both.
2. DDS: the satsim node graph (sat_sim.launcher.run_graph, bag recorded), real-time factor =
   simulated 17,650 s / wall (the whole run_graph call: run files, start-up, discovery, the
   ticks, the stats, the bag's close, every process gone), in both layouts (--dds-layout): a process per node, and the tick
   chain composed into one process (`run_sim --layout composed`), interleaved. Target >= 800x
   real time.
3. Monte Carlo: Basilisk's own Monte Carlo (utilities.MonteCarlo.Controller, a process per core,
   --mc-runs-per-core runs per core) and satsim's Dask campaign (sat_campaign, scripts/bench/
   bench_campaign.py, --campaign-n runs on the same number of workers), alternately; run-steps
   per second of both. Target: satsim >= 30x.

Basilisk (bsk==2.12.1, pinned below) lives in its own venv, created on first use with
--with-basilisk under ${XDG_CACHE_HOME:-~/.cache}/satsim/bench-basilisk-venv (about 50 s, from
the package index); never in the project's venv. Without --with-basilisk only satsim is timed.
"""
import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BASILISK_PINS = ("bsk==2.12.1", "numpy==2.4.6", "numba==0.68.1", "llvmlite==0.50.0",
                 "pytest==9.2.0", "platformdirs==4.15.0")
SIM_S = 17650.0
TARGET_SINGLE = 2.0
TARGET_DDS_RTF = 800.0
TARGET_MC = 30.0


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            names = [ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")]
    except OSError:
        names = []
    return f"{names[0] if names else 'unknown CPU'} x {len(names) or os.cpu_count()} logical CPUs"


def load():
    try:
        return open("/proc/loadavg").read().split()[:3]
    except OSError:
        return ["?"] * 3


def basilisk_venv():
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(cache, "satsim", "bench-basilisk-venv")


def ensure_basilisk():
    """Python of the Basilisk venv, creating it (pinned) if missing."""
    venv = basilisk_venv()
    py = os.path.join(venv, "bin", "python")
    stamp = os.path.join(venv, ".satsim_pins")
    pins = "\n".join(BASILISK_PINS)
    if os.path.exists(py) and os.path.exists(stamp) and open(stamp).read() == pins:
        return py
    base = subprocess.run(["bash", "-c", 'source "$0" && satsim_find_python312',
                           os.path.join(ROOT, "scripts", "_env.sh")],
                          capture_output=True, text=True).stdout.strip()
    if not base:
        sys.exit("bench_vs_basilisk: error: no CPython 3.12 found for the Basilisk venv (set PY312)")
    print(f"creating the Basilisk venv {venv} ({' '.join(BASILISK_PINS)}) ...", flush=True)
    if subprocess.call([base, "-m", "venv", "--clear", venv]) != 0 or subprocess.call(
            [py, "-m", "pip", "install", "-q", "--disable-pip-version-check", *BASILISK_PINS]) != 0:
        sys.exit("bench_vs_basilisk: error: could not install Basilisk into its venv")
    with open(stamp, "w") as f:
        f.write(pins)
    return py


def child(cmd):
    """Run one benchmark process; returns (wall s, its JSON line)."""
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        sys.exit(f"bench_vs_basilisk: error: {cmd[1]} failed:\n{out.stderr[-2000:]}")
    return wall, json.loads(out.stdout.strip().splitlines()[-1])


def spread(xs):
    return f"median {statistics.median(xs):7.3f} s  (min {min(xs):.3f}, max {max(xs):.3f})"


def verdict(ratio, target):
    return "PASS" if ratio >= target else "FAIL"


def single_run(bsk_py, pairs):
    sats = [sys.executable, os.path.join(HERE, "satsim_reference_bdot.py")]
    bsk = [bsk_py, os.path.join(HERE, "basilisk_reference_bdot.py")] if bsk_py else None
    child(sats)                                   # warm-up: numba's on-disk cache, file cache
    if bsk:
        child(bsk)
    res = {"satsim": [], "basilisk": []}
    for _ in range(pairs):
        for name, cmd in (("basilisk", bsk), ("satsim", sats)):
            if cmd:
                res[name].append(child(cmd))
    print(f"\n[1] single reference_bdot run, in-process, {pairs} interleaved pairs, fresh processes")
    for name, rows in res.items():
        if rows:
            d = rows[-1][1]
            print(f"  {name:8s} whole process {spread([w for w, _ in rows])}; loop only "
                  f"{spread([r['loop_s'] for _, r in rows])}; detumble {d['detumble_s']:.0f} s, "
                  f"final |omega| {d['final_rate_deg_s']:.4f} deg/s")
    if not bsk:
        return
    for label, key in (("whole process", None), ("loop only", "loop_s")):
        b = [w if key is None else r[key] for w, r in res["basilisk"]]
        s = [w if key is None else r[key] for w, r in res["satsim"]]
        ratio = statistics.median(b) / statistics.median(s)
        per_pair = [x / y for x, y in zip(b, s)]
        print(f"  ratio Basilisk/satsim, {label}: {ratio:.2f}x (pairs {min(per_pair):.2f}-"
              f"{max(per_pair):.2f}x); target >= {TARGET_SINGLE:g}x: {verdict(ratio, TARGET_SINGLE)}")


def dds(runs, layouts):
    from sat_sim.launcher import run_graph, summarize
    from sat_sim.scenario import resolve_scenario
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    walls = {lay: [] for lay in layouts}
    print(f"\n[2] reference_bdot over DDS (node graph + recorder), {runs} runs per layout, "
          f"interleaved: {', '.join(layouts)}")
    for i in range(runs):
        for layout in layouts:
            res = resolve_scenario(os.path.join(ROOT, "ros_ws", "scenarios", "reference_bdot.yaml"), [])
            with tempfile.TemporaryDirectory() as d:
                t0 = time.perf_counter()
                r = run_graph(res, d, "reference_bdot", layout=layout)
                total = time.perf_counter() - t0
                s = summarize(r, "reference_bdot")
            walls[layout].append(total)
            print(f"  run {i + 1}, layout {layout}: {total:.1f} s wall from the run files' writing to the "
                  f"bag closed and every process gone ({SIM_S / total:.0f}x real time; the run's own wall, "
                  f"processes start to the dynamics' exit as run_sim reports it: {r['wall_s']:.1f} s, "
                  f"{SIM_S / r['wall_s']:.0f}x), {s['messages_recorded']} messages, "
                  f"lost {sum(s['messages_lost'].values())}, lockstep timeouts {s['lockstep_timeouts']}",
                  flush=True)
    for layout in layouts:
        rtf = SIM_S / statistics.median(walls[layout])
        print(f"  DDS, layout {layout}: {spread(walls[layout])} -> {rtf:.0f}x real time; target >= "
              f"{TARGET_DDS_RTF:g}x: {verdict(rtf, TARGET_DDS_RTF)}")
    if len(layouts) == 2:
        a, b = (statistics.median(walls[lay]) for lay in layouts)
        print(f"  ratio {layouts[0]}/{layouts[1]} wall: {a / b:.2f}x")


def monte_carlo(bsk_py, runs_per_core, n, workers, pairs):
    camp = [sys.executable, os.path.join(HERE, "bench_campaign.py"), "-n", str(n), "--workers",
            str(workers), "--json"]
    bsk = ([bsk_py, os.path.join(HERE, "basilisk_reference_bdot.py"), "--monte-carlo",
            str(runs_per_core * workers), "--processes", str(workers)] if bsk_py else None)
    rates = {"satsim": [], "basilisk": []}
    for _ in range(pairs):
        if bsk:
            _, r = child(bsk)
            if r["failed"]:
                sys.exit(f"bench_vs_basilisk: error: Basilisk Monte Carlo runs failed: {r['failed']}")
            rates["basilisk"].append(r["run_steps"] / r["wall_s"])
        _, r = child(camp)
        rates["satsim"].append(r["run_steps"] / r["wall_s"])
    print(f"\n[3] Monte Carlo of reference_bdot on {workers} processes, {pairs} interleaved pairs")
    if bsk:
        print(f"  basilisk MonteCarlo.Controller, {runs_per_core * workers} runs ({runs_per_core} per "
              f"process): median {statistics.median(rates['basilisk']):,.0f} run-steps/s "
              f"(min {min(rates['basilisk']):,.0f}, max {max(rates['basilisk']):,.0f})")
    print(f"  satsim Dask campaign, {n} runs: median {statistics.median(rates['satsim']):,.0f} "
          f"run-steps/s (min {min(rates['satsim']):,.0f}, max {max(rates['satsim']):,.0f})")
    if bsk:
        ratio = statistics.median(rates["satsim"]) / statistics.median(rates["basilisk"])
        print(f"  ratio satsim/Basilisk run-steps/s: {ratio:.1f}x; target >= {TARGET_MC:g}x: "
              f"{verdict(ratio, TARGET_MC)}")


def main():
    ap = argparse.ArgumentParser(prog="bench_vs_basilisk")
    ap.add_argument("--with-basilisk", action="store_true",
                    help="time Basilisk too (creates its cached venv on first use)")
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--dds-runs", type=int, default=3)
    ap.add_argument("--skip-dds", action="store_true")
    ap.add_argument("--dds-layout", choices=("processes", "composed", "both"), default="both",
                    help="DDS graph layout(s): a process per node, the tick chain in one process, "
                         "or both interleaved (default)")
    ap.add_argument("--skip-mc", action="store_true")
    ap.add_argument("--mc-pairs", type=int, default=2)
    ap.add_argument("--mc-runs-per-core", type=int, default=4)
    ap.add_argument("--campaign-n", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    if min(a.pairs, a.dds_runs, a.mc_pairs, a.mc_runs_per_core, a.campaign_n, a.workers) < 1:
        print("bench_vs_basilisk: error: counts must be >= 1", file=sys.stderr)
        return 2
    bsk_py = ensure_basilisk() if a.with_basilisk else None
    print(f"bench_vs_basilisk: {cpu_model()}; load average at start {' '.join(load())}")
    if not bsk_py:
        print("  (Basilisk not timed: pass --with-basilisk)")
    single_run(bsk_py, a.pairs)
    if not a.skip_dds:
        dds(a.dds_runs, ("processes", "composed") if a.dds_layout == "both" else (a.dds_layout,))
    if not a.skip_mc:
        monte_carlo(bsk_py, a.mc_runs_per_core, a.campaign_n, a.workers, a.mc_pairs)
    print(f"\nload average at end {' '.join(load())} (a shared machine inflates every figure; "
          f"the ratios come from interleaved runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
