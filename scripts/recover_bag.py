#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Rewrite the partial .mcap of a killed recorder into a valid rosbag2 bag.

    scripts/recover_bag.py BAG_DIR [--out NEW_BAG_DIR]

Without --out the bag is repaired in place (the partial file is kept as *.mcap.partial).
At most the last open chunk (32 KiB of messages by default) is lost."""
import argparse  # noqa: E402


def main():
    ap = argparse.ArgumentParser(prog="recover_bag")
    ap.add_argument("bag")
    ap.add_argument("--out")
    a = ap.parse_args()
    from sat_sim.bag import BagError
    from sat_sim.recover import recover_bag
    try:
        out, n = recover_bag(a.bag, a.out)
    except (BagError, OSError) as e:
        print(f"recover_bag: error: {e}", file=sys.stderr)
        return 2
    print(f"recover_bag: {n} messages recovered into {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
