#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Gyrostat conservation figures of docs/wheels.md (issue 7): for every wheel configuration, one
orbit of the default scenario's spacecraft (inertia spread drawn, seeds 1 and 2, rates (4, 4, 2)
deg/s, wheels at 0.3 N m s) with no external torque and the varying wheel torque profile of
tests/unit/sat_dynamics/test_wheels.py: relative drift of the ECI momentum R(q)(J omega + A h),
energy change against the motors' work, at RK4 steps 0.2, 0.1 and 0.05 s.

    scripts/bench/gyrostat_conservation.py [--steps 0.2 0.1 0.05]
"""
import argparse  # noqa: E402

import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tests"))


def main(argv=None):
    ap = argparse.ArgumentParser(prog="gyrostat_conservation")
    ap.add_argument("--steps", type=float, nargs="+", default=[0.2, 0.1, 0.05])
    a = ap.parse_args(argv)
    from unit.sat_dynamics.test_wheels import CONFIGS, eci_momentum, fly_one_orbit, free_plant
    print("configuration  step [s]  max rel. momentum drift  max rel. |dE - work| / |dE|")
    for cfg in CONFIGS:
        for dt in a.steps:
            plant, q, w, h = free_plant(cfg, [("time.integration_step_s", dt)])
            H0 = eci_momentum(plant, q, w, h)
            E0 = plant.wheels.kinetic_energy(plant.inertia, w, h)
            work = fly_one_orbit(plant, q, w, h)
            rel = np.linalg.norm(eci_momentum(plant, q, w, h) - H0, axis=1) / np.linalg.norm(H0, axis=1)
            dE = plant.wheels.kinetic_energy(plant.inertia, w, h) - E0
            # the work quadrature (Simpson on half ticks) needs an even number of steps per tick
            ew = (f"{np.max(np.abs(dE - work) / np.abs(dE)):.2e}" if plant.steps_per_tick % 2 == 0
                  else "n/a (odd steps per tick)")
            print(f"{cfg:13s}  {dt:8.3f}  {rel.max():23.2e}  {ew}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
