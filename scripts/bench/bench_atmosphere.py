#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Cost of the real atmosphere and of the faceted torques (issue 14, items 4 and 6).

Prints microseconds per point for NRLMSIS (density_kg_m3) and the geodetic conversion in batches
of 1, 100 and 6000 points, and microseconds per tick per run for the faceted aerodynamic and
solar-pressure torques of the papers' 10-facet geometry.

    scripts/bench/bench_atmosphere.py [--repeats N]
"""
import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402


def per_call(fn, repeats):
    fn()
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    ap = argparse.ArgumentParser(description="cost of NRLMSIS, geodetic conversion and faceted torques")
    ap.add_argument("--repeats", type=int, default=20)
    a = ap.parse_args()
    from sat_dynamics.atmosphere import (SpaceWeather, density_kg_m3, ecef_from_geodetic,
                                         geodetic_from_ecef)
    from sat_dynamics.facets import aerodynamic_force_torque, solar_force_torque
    from sat_dynamics.geometry import default_papers_geometry
    rng = np.random.default_rng(0)
    sw = SpaceWeather.preset("moderate")
    print("best of", a.repeats, "calls")
    for n in (1, 100, 6000):
        d = np.datetime64("2025-06-01T00:00:00") + rng.integers(0, 86400 * 30, n).astype("timedelta64[s]")
        lat, lon, alt = rng.uniform(-90, 90, n), rng.uniform(-180, 180, n), rng.uniform(600, 700, n)
        r = ecef_from_geodetic(np.radians(lat), np.radians(lon), alt * 1e3)
        t_rho = per_call(lambda: density_kg_m3(d, lat, lon, alt, sw), a.repeats)
        t_geo = per_call(lambda: geodetic_from_ecef(r), a.repeats)
        print(f"  {n:5d} points: NRLMSIS 2.1 density {t_rho / n * 1e6:9.2f} us/point "
              f"({t_rho * 1e3:8.3f} ms/call); geodetic_from_ecef {t_geo / n * 1e6:8.3f} us/point")
    f = default_papers_geometry()
    print(f"faceted torques, {f.n_facets} facets:")
    for n in (1, 100, 1000):
        v = rng.normal(size=(n, 3)) * 7500.0
        s = rng.normal(size=(n, 3))
        rho = np.full(n, 2e-13)
        pr = np.full(n, 4.56e-6)
        ta = per_call(lambda: aerodynamic_force_torque(f, v, rho), a.repeats * 10)
        ts = per_call(lambda: solar_force_torque(f, s, pr), a.repeats * 10)
        print(f"  {n:5d} runs: aerodynamic {ta / n * 1e6:8.3f} us/tick/run ({ta * 1e6:8.1f} us/call), "
              f"solar {ts / n * 1e6:8.3f} us/tick/run ({ts * 1e6:8.1f} us/call)")


if __name__ == "__main__":
    main()
