#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Benchmark of the stereo schedule (issue 17): 100 random strips (latitude -60..60 deg, any
longitude and azimuth, 50-300 km) over 7 days of a sun-synchronous TLE (SGP4, epoch
2026-03-20T12:00:00Z), default access constraints and agility limits (target <= 30 s)."""
import argparse  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402


def main():
    ap = argparse.ArgumentParser(prog="bench_stereo_schedule",
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--targets", type=int, default=100, help="number of strips")
    ap.add_argument("--days", type=float, default=7.0, help="window")
    ap.add_argument("--seed", type=int, default=1, help="random strips")
    a = ap.parse_args()
    warnings.filterwarnings("ignore", module="erfa")
    import numpy as np

    from sat_dynamics.orbits import make_sso_tle
    from stereo_planner.ellipsoid import GroundStrip
    from stereo_planner.ephemeris import OrbitEphemeris, OrbitSource
    from stereo_planner.schedule import plan_schedule

    rng = np.random.default_rng(a.seed)
    strips = [GroundStrip.from_degrees(rng.uniform(-60, 60), rng.uniform(-180, 180),
                                       rng.uniform(0, 360), rng.uniform(50e3, 300e3), name=f"T{k}")
              for k in range(a.targets)]
    epoch = "2026-03-20T12:00:00Z"
    src = OrbitSource.from_tle(make_sso_tle(epoch, 650e3, 10.5), None, epoch)
    t0, c0 = time.perf_counter(), time.process_time()
    eph = OrbitEphemeris(src, 0.0, a.days * 86400.0 + 1800.0)
    sch = plan_schedule(strips, eph, 0.0, a.days * 86400.0)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"{a.days:g}-day schedule of {a.targets} strips: {wall:7.2f} s wall, {cpu:7.2f} s CPU; "
          f"target 30 s; ratio {wall / 30.0:.3f} (wall), {cpu / 30.0:.3f} (CPU)")
    print(f"  scheduled {len(sch.acquisitions)}, left out {len(sch.unscheduled)}"
          + "".join(f"; {name}: {why}" for _, name, why in sch.unscheduled[:3]))
    if sch.acquisitions:
        mom = max(x.peak_wheel_momentum_n_m_s for x in sch.acquisitions)
        tq = max(x.peak_wheel_torque_n_m for x in sch.acquisitions)
        print(f"  peak wheel momentum {mom:.3f} N m s (limit 1.5), torque {tq:.4f} N m (limit 0.1)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
