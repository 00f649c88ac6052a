#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Benchmark of the real-geometry stereo planner (issue 17): one pair plan on a pass of a WGS-84
strip from a sun-synchronous TLE (SGP4, epoch 2026-03-20T12:00:00Z; target <= 20 ms, median wall
and CPU time), plus the one-off costs: sampling the orbit over the window and finding the passes,
and the independent ellipsoid ray cast of the plan (printed with its miss); then one tri-stereo
triplet plan (`tri_stereo.plan_real_stereo_triplet`, three images and two retargets) of a
--triplet-length-km strip on the same pass, timed the same way (no target of its own; its ratio
to the pair plan is printed)."""
import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402


def _timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def _repeated(fn, repeats):
    """A warm-up call, then `repeats` timed calls: (result, wall times, CPU times) [s]."""
    out = fn()
    walls, cpus = [], []
    for _ in range(max(1, repeats)):
        _, w, c = _timed(fn)
        walls.append(w)
        cpus.append(c)
    return out, walls, cpus


def main():
    ap = argparse.ArgumentParser(prog="bench_real_stereo_pair",
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--repeats", type=int, default=15, help="timed plans")
    ap.add_argument("--length-km", type=float, default=550.0, help="strip length")
    ap.add_argument("--latitude-deg", type=float, default=45.0, help="strip centre latitude")
    ap.add_argument("--window-days", type=float, default=1.0, help="pass-search window")
    ap.add_argument("--triplet-length-km", type=float, default=200.0,
                    help="strip length of the timed tri-stereo triplet (feasible up to ~330 km)")
    a = ap.parse_args()
    warnings.filterwarnings("ignore", module="erfa")
    import numpy as np

    from sat_dynamics.orbits import make_sso_tle
    from stereo_planner.access import AccessConstraints, find_passes
    from stereo_planner.ellipsoid import GroundStrip, ecef_to_geodetic, enu_basis
    from stereo_planner.ephemeris import OrbitEphemeris, OrbitSource
    from stereo_planner.real_planner import plan_real_stereo_pair
    from stereo_planner.real_verification import real_boresight_miss
    from stereo_planner.tri_stereo import plan_real_stereo_triplet

    epoch = "2026-03-20T12:00:00Z"
    src = OrbitSource.from_tle(make_sso_tle(epoch, 650e3, 10.5), None, epoch)
    eph, w_eph, _ = _timed(lambda: OrbitEphemeris(src, 0.0, a.window_days * 86400.0))
    # a strip 1.5 deg east of the first descending crossing of the latitude, along the track
    t = eph.t_nodes_s
    lat = np.degrees(ecef_to_geodetic(eph.state_itrs(t)[0])[0])
    k = int(np.flatnonzero((lat[:-1] > a.latitude_deg) & (lat[1:] <= a.latitude_deg))[0])
    r, v = eph.state_itrs(t[k:k + 1])
    la, lo, _ = ecef_to_geodetic(r)
    e, n, _ = enu_basis(la, lo)
    az = math.degrees(math.atan2(float(v[0] @ e[0]), float(v[0] @ n[0])))
    strip = GroundStrip.from_degrees(a.latitude_deg, math.degrees(lo[0]) + 1.5, az, a.length_km * 1e3)
    strip3 = GroundStrip.from_degrees(a.latitude_deg, math.degrees(lo[0]) + 1.5, az,
                                      a.triplet_length_km * 1e3)
    cons = AccessConstraints(min_sun_elevation_rad=math.radians(-90.0))
    g = strip.line_centres_ecef()
    passes, w_pass, _ = _timed(lambda: find_passes(eph, g[len(g) // 2], strip.latitude_rad,
                                                   strip.longitude_rad, cons))
    p = min(passes, key=lambda x: abs(x.t_closest_s - t[k]))
    plan, walls, cpus = _repeated(lambda: plan_real_stereo_pair(strip, eph, p, constraints=cons),
                                  a.repeats)
    rep, w_ray, _ = _timed(lambda: real_boresight_miss(plan))
    tri, walls3, cpus3 = _repeated(lambda: plan_real_stereo_triplet(strip3, eph, p, constraints=cons),
                                   a.repeats)
    rep3 = real_boresight_miss(tri) if tri.images is not None else None
    t_w, t_c = statistics.median(walls), statistics.median(cpus)
    print(f"one real pair plan ({strip.n_lines} lines x 2, {a.length_km:g} km at "
          f"{a.latitude_deg:g} deg, TLE/SGP4 + epoch rotation): median wall {t_w * 1e3:7.2f} ms, "
          f"CPU {t_c * 1e3:7.2f} ms over {len(walls)} runs; target 20 ms; ratio {t_w / 0.020:.3f} "
          f"(wall), {t_c / 0.020:.3f} (CPU); feasible {plan.feasibility.feasible}")
    print(f"orbit sampled over {a.window_days:g} day(s): {w_eph:6.3f} s; {len(passes)} passes found "
          f"in {w_pass:6.3f} s; ellipsoid ray cast of the plan {w_ray:6.3f} s, miss max "
          f"{rep.max_m * 1e3:.2f} mm (limit 50 m)")
    t3_w, t3_c = statistics.median(walls3), statistics.median(cpus3)
    print(f"one real tri-stereo triplet plan ({strip3.n_lines} lines x 3, {a.triplet_length_km:g} km "
          f"at {a.latitude_deg:g} deg, same pass): median wall {t3_w * 1e3:7.2f} ms, CPU "
          f"{t3_c * 1e3:7.2f} ms over {len(walls3)} runs; ratio to the pair plan {t3_w / t_w:.2f} "
          f"(wall); feasible {tri.feasibility.feasible}"
          + (f", T_2 {tri.timeline.slew_durations_s[0]:.2f} / {tri.timeline.slew_durations_s[1]:.2f} s, "
             f"ray-cast miss max {rep3.max_m * 1e3:.2f} mm" if rep3 is not None else
             f" ({tri.feasibility.reason})"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
