#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Republish a recorded bag over DDS with /clock (e.g. to feed a controller open-loop).

    scripts/replay_bag.py BAG [--topics T ...] [--remap FROM:=TO ...] [--rate RTF] [--wait S]

--rate 0 (default) replays as fast as the subscribers take it, without loss."""
import argparse  # noqa: E402


def main():
    ap = argparse.ArgumentParser(prog="replay_bag")
    ap.add_argument("bag")
    ap.add_argument("--topics", nargs="+", help="topics to replay (default: all)")
    ap.add_argument("--remap", nargs="+", default=[], metavar="FROM:=TO")
    ap.add_argument("--rate", type=float, default=0.0, help="real-time factor; 0 = as fast as possible")
    ap.add_argument("--wait", type=float, default=10.0, help="seconds to wait for subscribers")
    a = ap.parse_args()
    if a.rate < 0:
        print("replay_bag: error: --rate must be >= 0", file=sys.stderr)
        return 2
    from sat_sim.bag import BagError
    from sat_sim.replay import plan_replay, replay
    try:
        plan_replay(a.bag, a.topics, a.remap)
    except BagError as e:
        print(f"replay_bag: error: {e}", file=sys.stderr)
        return 2
    import rclpy
    rclpy.init()
    try:
        counts = replay(a.bag, a.topics, a.remap, a.rate, a.wait)
    except KeyboardInterrupt:
        print("replay_bag: interrupted", file=sys.stderr)
        return 130
    except BagError as e:
        print(f"replay_bag: error: {e}", file=sys.stderr)
        return 2
    finally:
        rclpy.try_shutdown()
    print("replay_bag: " + ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
