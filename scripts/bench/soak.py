#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
"""Soak benchmark (issue 6 item 5): the default scenario (noise on) for 10 orbits over DDS;
published == recorded per topic, and each node's RSS growth from orbit 2 to orbit 10 (< 5 MB).

    scripts/bench/soak.py [--orbits 10] [--out DIR]
"""
import argparse  # noqa: E402
import json  # noqa: E402
import tempfile  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--orbits", type=float, default=10.0)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    from sat_sim.soak import rss_growth, soak
    out = a.out or tempfile.mkdtemp(prefix="satsim-soak-")
    s = soak(os.path.join(ROOT, "ros_ws", "scenarios", "default.yaml"), os.path.join(out, "run"), a.orbits)
    lost = sum(s["messages_lost"].values())
    print(f"soak: {a.orbits} orbits, {s['sim_time_s']:.0f} s sim in {s['wall_s']:.0f} s wall "
          f"({s['real_time_factor']}x); recorded {s['messages_recorded']} messages, lost {lost}; "
          f"lockstep timeouts {s['lockstep_timeouts']}")
    ok = lost == 0
    start = 2.0 if a.orbits >= 4 else a.orbits * 0.3
    for node, smp in sorted(s["rss_samples"].items()):
        g = rss_growth(smp, start, a.orbits - 0.25)
        peak = max(r for _, r in smp)
        verdict = "" if g is None else ("ok" if g < 5.0 else "OVER 5 MB")
        print(f"  {node:12s} peak RSS {peak:7.1f} MB, growth orbit {start:g} -> {a.orbits - 0.25:g}: "
              f"{'n/a' if g is None else f'{g:+.2f} MB'} {verdict}")
        ok = ok and (g is None or g < 5.0)
    with open(os.path.join(out, "soak.json"), "w") as f:
        json.dump(s, f, indent=1)
    print(f"soak: {'PASS' if ok else 'FAIL'}; details in {out}/soak.json")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
