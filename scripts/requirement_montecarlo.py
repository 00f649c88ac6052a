#!/usr/bin/env python3
"""Requirement Monte Carlo of the magnetorquer controller: the command line of
sat_campaign.requirement (the method is its module docstring, which is also --help).

Exit codes: 0 done, 2 bad arguments, scenario or override (one line on stderr)."""
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
import argparse  # noqa: E402

from sat_campaign import requirement  # noqa: E402

SCENARIO_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "ros_ws", "scenarios")


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="requirement_montecarlo", description=requirement.__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-n", "--runs", type=int, default=300, help="number of runs (default 300)")
    ap.add_argument("--orbits", type=float, default=10.0, help="run length in orbits (default 10, A-13)")
    ap.add_argument("--seed", type=int, default=0, help="first run seed (default 0)")
    ap.add_argument("--disturbance", choices=("constant", "physical"), default="physical",
                    help="aero/solar torque models: the paper's constant-in-body-axes ones "
                         "(Table 1 worst signs) or the physical ones (default)")
    ap.add_argument("--controller", choices=("auto", "momentum_bias"), default="auto",
                    help="auto: the magnetorquer controller of the default scenario; momentum_bias: "
                         "pitch bias wheel + magnetorquers (issue 7)")
    ap.add_argument("--scenario", default=None, help="scenario name under ros_ws/scenarios or a "
                    "YAML path (default: default, or momentum_bias with --controller momentum_bias); "
                    "the --disturbance overrides apply to the papers' scenarios only")
    ap.add_argument("--epoch-spread-days", type=float, default=0.0, metavar="D",
                    help="draw each run's epoch uniformly over D days after the scenario epoch "
                         "(needs trajectory.mode table; default 0)")
    ap.add_argument("--space-weather", choices=("solar_min", "moderate", "solar_max"), default=None,
                    help="NRLMSIS space-weather preset (space_weather.preset; real-world scenarios)")
    ap.add_argument("--out", default="out/requirement_montecarlo", help="output folder")
    ap.add_argument("--chunk", type=int, default=100, help="runs stepped together (default 100)")
    ap.add_argument("--window-start-s", type=float, default=None,
                    help="start of the steady-state window (default: the 250 min of R3/A-13; "
                         "smaller values only for smoke tests)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="extra scenario parameter override (YAML value), repeatable")
    a = ap.parse_args(argv)
    if a.runs < 1 or a.chunk < 1 or a.orbits <= 0:
        ap.error("-n, --chunk and --orbits must be positive")
    bad = None
    if a.seed < 0 or a.seed + a.runs - 1 >= 2 ** 63:
        bad = "--seed: run seeds (seed .. seed + n - 1) must be in 0 .. 2**63 - 1"
    elif a.window_start_s is not None and not 0 <= a.window_start_s <= 1e8:
        bad = "--window-start-s must be in [0, 1e8] s"
    if bad:
        print(f"requirement_montecarlo: error: {bad}", file=sys.stderr)
        raise SystemExit(2)
    if not 0.0 <= a.epoch_spread_days <= 3660.0:
        ap.error("--epoch-spread-days must be in [0, 3660]")
    return a



def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    c = requirement.RequirementCampaign(
        runs=a.runs, orbits=a.orbits, seed=a.seed, disturbance=a.disturbance, controller=a.controller,
        scenario=a.scenario, epoch_spread_days=a.epoch_spread_days, space_weather=a.space_weather,
        chunk=a.chunk, window_start_s=a.window_start_s, overrides=tuple(a.set))
    return requirement.main(c, SCENARIO_DIR, a.out, prog="requirement_montecarlo")


if __name__ == "__main__":
    raise SystemExit(main())
