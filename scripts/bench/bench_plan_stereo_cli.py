#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Benchmark of the default `scripts/plan_stereo.py` run, before and after issue 17 item 6, in one
run: each variant is a fresh CLI process (interpreter start-up and imports included; the venv
check of scripts/_bootstrap.py, ~0.3 s, is skipped in both because the benchmark itself runs in
the venv), wall and CPU time (user + sys of the child).

before: the CLI and the stereo_planner package of ``--before-ref`` (default a82681d, the last
        commit before issue 17), extracted with ``git archive`` into a temporary directory and
        run with the venv's python, that package first on PYTHONPATH;
after:  the default run of this checkout (batched Fig. 1 map, centre-line Fig. 2, products).

Both must give the same plan.json (Fig. 1 and Fig. 2 data included; only the map's own compute
time differs): the benchmark checks it and fails (exit 1) otherwise. The figures depend on the
load of the 2 shared cores; the load average is printed with them.
"""
import argparse  # noqa: E402
import json  # noqa: E402
import resource  # noqa: E402
import subprocess  # noqa: E402
import tarfile  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "plan_stereo.py")


def timed_run(cmd, out_dir, env=None):
    """Wall and CPU (user + sys) seconds of one CLI run in a fresh process, and its plan.json."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run([*cmd, "--out", out_dir], capture_output=True, text=True, timeout=900, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode != 0:
        sys.exit(f"bench_plan_stereo_cli: {' '.join(cmd)} failed: {res.stderr.strip()[-300:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with open(os.path.join(out_dir, "plan.json")) as fh:
        plan = json.load(fh)
    return wall, cpu, plan


def extract(ref, dest):
    """scripts/ and src/stereo_planner of git ref ``ref`` into ``dest``."""
    git = subprocess.run(["git", "-C", ROOT, "archive", "--format=tar", ref, "scripts", "src/stereo_planner"],
                         capture_output=True, timeout=120)
    if git.returncode != 0:
        sys.exit(f"bench_plan_stereo_cli: cannot extract {ref!r}: {git.stderr.decode().strip()[:200]}")
    with tarfile.open(fileobj=__import__("io").BytesIO(git.stdout)) as tar:
        tar.extractall(dest, filter="data")


def main():
    ap = argparse.ArgumentParser(prog="bench_plan_stereo_cli", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=1, help="runs of each variant (median reported)")
    ap.add_argument("--before-ref", default="a82681d", help="git ref of the 'before' code")
    a = ap.parse_args()
    res = {"before": [], "after": []}
    print(f"load average at start: {os.getloadavg()[0]:.2f} (2 cores)")
    with tempfile.TemporaryDirectory() as tmp:
        old = os.path.join(tmp, "before_src")
        extract(a.before_ref, old)
        env_old = dict(os.environ, PYTHONPATH=os.path.join(old, "src", "stereo_planner"))
        variants = {"before": ([sys.executable, os.path.join(old, "scripts", "plan_stereo.py")], env_old),
                    "after": ([SCRIPT], None)}
        for k in range(max(1, a.repeats)):
            for name, (cmd, env) in variants.items():
                res[name].append(timed_run(cmd, os.path.join(tmp, f"{name}{k}"), env))
    plans = {}
    for name, runs in res.items():
        runs.sort(key=lambda r: r[0])
        wall, cpu, plan = runs[len(runs) // 2]
        plans[name] = plan
        print(f"{name:6s}: wall {wall:7.2f} s, CPU {cpu:7.2f} s, Fig. 1 map {plan['fig1']['compute_s']:6.2f} s "
              f"(median of {len(runs)})")
    rb, ra = res["before"][len(runs) // 2], res["after"][len(runs) // 2]
    print(f"ratio before/after: wall {rb[0] / ra[0]:.2f}, CPU {rb[1] / ra[1]:.2f}, Fig. 1 map "
          f"{plans['before']['fig1']['compute_s'] / plans['after']['fig1']['compute_s']:.2f}")
    print(f"load average at end: {os.getloadavg()[0]:.2f}")
    for p in plans.values():
        p["fig1"].pop("compute_s")
    same = plans["before"] == plans["after"]
    print(f"plan.json identical (Fig. 1 and Fig. 2 data included): {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
