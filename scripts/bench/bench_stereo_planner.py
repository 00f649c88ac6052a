#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Benchmark of the stereo planner: one plan (target <= 50 ms, median) and the Fig. 1 map over
latitudes 0-82 deg at 1 deg for 4 offsets (target <= 10 s)."""
import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402


def main():
    ap = argparse.ArgumentParser(prog="bench_stereo_planner")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--offsets-km", default="0,150,300,450")
    a = ap.parse_args()
    import numpy as np

    from stereo_planner.maps import FIG1_LOOK_CONE_RAD, max_strip_length_map
    from stereo_planner.planner import StereoTask, plan_stereo_pair

    task = StereoTask()
    plan_stereo_pair(task)                              # warm-up
    times = []
    for _ in range(max(1, a.repeats)):
        t0 = time.perf_counter()
        plan_stereo_pair(task)
        times.append(time.perf_counter() - t0)
    t_plan = statistics.median(times)
    offs = np.array([float(v) for v in a.offsets_km.split(",")]) * 1e3
    lats = np.radians(np.arange(0.0, 82.0 + 1e-9, 1.0))
    t0 = time.perf_counter()
    lmax = max_strip_length_map(lats, offs, task)
    t_map = time.perf_counter() - t0
    print(f"one plan (Fig. 3-5 case, 2 x 5500 lines): median {t_plan * 1e3:8.2f} ms over "
          f"{len(times)} runs; target 50 ms; ratio {t_plan / 0.050:.3f}")
    print(f"Fig. 1 map ({lats.size} latitudes x {offs.size} offsets, default criterion: "
          f"look cone {math.degrees(FIG1_LOOK_CONE_RAD):g} deg): {t_map:8.3f} s; "
          f"target 10 s; ratio {t_map / 10.0:.3f}")
    print(f"  max strip length at 45 deg [km]: " + ", ".join(
        f"p={p / 1e3:.0f}: {v / 1e3:.1f}" for p, v in zip(offs, lmax[:, 45])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
