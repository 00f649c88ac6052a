#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
DESCRIPTION = """Analyse a satsim run from its bag alone: attitude relative to the orbital frame,
detumbling/acquisition times, steady-state statistics and requirement R1-R3 pass/fail; writes
analysis.json, analysis.md and PNG plots next to the bag (or to --out)."""
import argparse  # noqa: E402
import json  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(prog="analyze_bag", description=DESCRIPTION)
    ap.add_argument("bag", help="rosbag2 folder (or .mcap file)")
    ap.add_argument("--out", help="output folder (default: the folder holding the bag)")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--json", action="store_true", help="print the JSON summary")
    a = ap.parse_args(argv)
    from sat_sim.analysis import analyse_bag, format_summary
    from sat_sim.bag import BagError
    try:
        s = analyse_bag(a.bag, a.out, plots=not a.no_plots)
    except BagError as e:
        print(f"analyze_bag: error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(s, indent=1, default=str) if a.json else format_summary(s))
    return 0 if s["passed"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
