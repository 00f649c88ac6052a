#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
DESCRIPTION = """Analyse a satsim run from its bag alone: attitude relative to the orbital frame,
detumbling/acquisition times, steady-state statistics and requirement R1-R3 pass/fail; writes
analysis.json, analysis.md, PNG plots and analysis.html (one self-contained page of them) next
to the bag (or to --out). A stereo bag (one with
/stereo/program) also gets the stereo-pair analysis (pointing error and line miss per image, wheel
margins, acquisition verdict, for a real target also the footprint check; stereo_analysis.json),
and its exit code is that verdict (both for a real target)."""
import argparse  # noqa: E402
import json  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(prog="analyze_bag", description=DESCRIPTION)
    ap.add_argument("bag", help="rosbag2 folder (or .mcap file)")
    ap.add_argument("--out", help="output folder (default: the folder holding the bag)")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--json", action="store_true", help="print the JSON summary")
    a = ap.parse_args(argv)
    import tempfile
    from sat_sim.analysis import analyse_bag, format_summary
    from sat_sim.bag import BagError
    from sat_sim.stereo_analysis import analyse_stereo_bag, format_stereo_summary, is_stereo_bag
    out = a.out or os.path.dirname(os.path.abspath(a.bag).rstrip(os.sep))
    unwritable = not_writable(out)
    scratch = tempfile.TemporaryDirectory(prefix="analyze_bag-") if unwritable else None
    if scratch is not None:   # analyse into a scratch folder, print, then say why nothing is kept
        out = scratch.name
    try:
        s = analyse_bag(a.bag, out, plots=not a.no_plots and scratch is None)
        stereo = analyse_stereo_bag(a.bag, out_dir=out, plots=not a.no_plots and scratch is None) \
            if is_stereo_bag(a.bag) else None
        if stereo is not None:
            s["stereo"] = stereo
            with open(os.path.join(out, "stereo_analysis.json"), "w", encoding="utf-8") as f:
                json.dump(stereo, f, indent=1)
    except BagError as e:
        print(f"analyze_bag: error: {e}", file=sys.stderr)
        return 2
    finally:
        if scratch is not None:
            scratch.cleanup()
    if scratch is not None:
        s["outputs"] = None                # nothing was kept
    if a.json:
        print(json.dumps(s, indent=1, default=str))
    else:
        print(format_summary(s))
        if stereo is not None:
            print(format_stereo_summary(stereo))
    if unwritable:
        print(f"analyze_bag: error: cannot write the analysis outputs to {unwritable}; the "
              "analysis above was printed only (choose a writable folder with --out)", file=sys.stderr)
        return 2
    if stereo is not None:
        # a real target's pair must also pass its footprint check (docs/stereo_closed_loop.md)
        return 0 if stereo.get("acquired") and stereo.get("footprint", {}).get("passed", True) else 1
    return 0 if s["passed"] else 1


def not_writable(folder):
    """None if files can be written into `folder` (created if missing), else 'folder (reason)'.
    Tried with a real file: os.access does not see read-only mounts and is wrong for root."""
    import tempfile
    try:
        os.makedirs(folder, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as e:
        return f"{folder} ({e.strerror})"
    return None


if __name__ == "__main__":
    raise SystemExit(main())
