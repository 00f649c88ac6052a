#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
DESCRIPTION = """Plan one stereo pair (paper B) and write its table, JSON, products and the Fig. 1-5 plots.

Defaults are the paper's conditions: h = 650 km, i = 98 deg, u = 60 deg, 70 deg in 45 s, the
Fig. 3-5 strip (L_u = 550 km, p = 200 km left, latitude 45 deg). Output into --out DIR:
plan.json, program.aem (CCSDS AEM), program.csv, metrics.csv/.json, fig3_5_program_<method>.png,
fig1_max_length.png, fig2_roll_vs_offset.png; with --targets FILE also targets.json.
"""
import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402


def _floats(text):
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="plan_stereo", description=DESCRIPTION,
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    o = ap.add_argument_group("orbit and task (paper's defaults)")
    o.add_argument("--altitude-km", type=float, default=650.0, help="circular orbit altitude h")
    o.add_argument("--inclination-deg", type=float, default=98.0, help="orbit inclination i")
    o.add_argument("--u0-deg", type=float, default=60.0, help="argument of latitude at t = 0 (B-2)")
    o.add_argument("--latitude-deg", type=float, default=45.0, help="latitude of the strip centre")
    o.add_argument("--offset-km", type=float, default=200.0, help="p: + left, - right of the track")
    o.add_argument("--length-km", type=float, default=550.0, help="strip length L_u")
    o.add_argument("--no-earth-rotation", action="store_true", help="plan on a non-rotating Earth")
    r = ap.add_argument_group("retarget capability W")
    r.add_argument("--retarget-angle-deg", type=float, default=70.0,
                   help="reference angle of the bang-bang table (B-3)")
    r.add_argument("--retarget-time-s", type=float, default=45.0, help="time of the reference angle (B-3)")
    r.add_argument("--table-angles-deg", type=_floats, default=None,
                   help="user table angles (comma-separated, ascending); with --table-times-s")
    r.add_argument("--table-times-s", type=_floats, default=None,
                   help="user table times (comma-separated), one per angle")
    m = ap.add_argument_group("method and reconstructions (defaults = spec's)")
    m.add_argument("--method", choices=("exact", "printed"), default="exact",
                   help="exact: offset carried through the chain; printed: the paper as printed")
    m.add_argument("--timeline", choices=("centred", "as_printed"), default="centred",
                   help="time base of (24), (29), (46) (B-7)")
    m.add_argument("--u-mode", choices=("offset", "as_printed"), default="offset",
                   help="U(t) = u + du t, or du t (B-2)")
    m.add_argument("--ground-rate", choices=("geocentric", "as_printed"), default="geocentric",
                   help="Z + r in (49)-(51) (B-9)")
    m.add_argument("--yaw-sign", choices=("positive", "negative"), default="positive",
                   help="sign of the yaw (B-10)")
    m.add_argument("--yaw-end", choices=("first_line", "as_printed"), default="first_line",
                   help="yaw at the end of the retarget: psi_(1,1) or psi_(2,1) (B-14)")
    m.add_argument("--ground-speed", choices=("method", "printed", "exact"), default="method",
                   help="ground speed V_c (B-5); method: (8) for printed, exact for exact")
    m.add_argument("--centre-latitude", choices=("method", "strip_centre", "track_point"), default="method",
                   help="what delta_z is the latitude of (method: track point for printed, strip "
                        "centre for exact)")
    m.add_argument("--criterion", choices=("eigen_axis", "channels", "pitch"), default="eigen_axis",
                   help="retarget feasibility criterion (B-16)")
    m.add_argument("--no-descending", action="store_true", help="drop the descending-half check")
    m.add_argument("--max-roll-deg", type=float, default=None, help="roll limit of the plan (none: no limit)")
    m.add_argument("--max-look-deg", type=float, default=None,
                   help="look cone of the plan: largest off-nadir angle of the boresight (B-16 (b); "
                        "none: no cone)")
    out = ap.add_argument_group("output")
    out.add_argument("--step-s", type=float, default=1.0,
                     help="sampling step of the attitude programme: program.aem, program.csv and "
                          "the Fig. 3-5 plot [s]")
    out.add_argument("--out", default="out/stereo", help="output directory")
    out.add_argument("--no-plots", action="store_true", help="write no PNG plots")
    out.add_argument("--no-maps", action="store_true", help="skip the Fig. 1 and Fig. 2 maps")
    out.add_argument("--map-offsets-km", type=_floats,
                     default=[0.0, 150.0, 300.0, 400.0, 450.0, -400.0, -450.0],
                     help="Fig. 1 offsets p (comma-separated)")
    out.add_argument("--map-step-deg", type=float, default=1.0,
                     help="Fig. 1 latitude step (plus 0.5 ... 0.02 deg below pi - i)")
    out.add_argument("--fig1-look-cone-deg", type=float, default=40.0,
                     help="Fig. 1 criterion: look cone on top of the plan options (0: none)")
    out.add_argument("--fig1-centre-latitude", choices=("track_point", "method", "strip_centre"),
                     default="track_point",
                     help="Fig. 1: what the latitude axis is the latitude of (track_point = eq. (2))")
    pr = ap.add_argument_group("products (program.aem, program.csv, metrics.csv/.json)")
    pr.add_argument("--no-products", action="store_true", help="write no AEM, CSV or metrics files")
    pr.add_argument("--epoch", default="2026-03-20T12:00:00Z",
                    help="UTC instant of the plan's t = 0 (u = --u0-deg), for the AEM and CSV time tags")
    pr.add_argument("--object-name", default="SATSIM", help="AEM OBJECT_NAME")
    pr.add_argument("--object-id", default="UNKNOWN", help="AEM OBJECT_ID (international designator)")
    pr.add_argument("--focal-length-m", type=float, default=None,
                    help="camera focal length, for the ground sample distance (with --pixel-pitch-um)")
    pr.add_argument("--pixel-pitch-um", type=float, default=None,
                    help="detector pixel pitch, for the ground sample distance")
    tg = ap.add_argument_group("target list")
    tg.add_argument("--targets", default=None, metavar="FILE",
                    help="CSV or GeoJSON target list: read, validate and list it (targets.json); "
                         "per-target planning needs the pass finder (docs/stereo_planner.md)")
    return ap.parse_args(argv)


def build(args):
    from stereo_planner.planner import PlannerOptions, StereoTask
    from stereo_planner.retarget import RetargetTable, bang_bang_retarget_table
    from stereo_planner.errors import StereoInputError

    task = StereoTask(altitude_m=args.altitude_km * 1e3,
                      inclination_rad=math.radians(args.inclination_deg),
                      start_arg_lat_rad=math.radians(args.u0_deg),
                      latitude_rad=math.radians(args.latitude_deg),
                      offset_m=args.offset_km * 1e3, length_m=args.length_km * 1e3,
                      earth_rotation=not args.no_earth_rotation)
    opts = PlannerOptions(method=args.method, timeline=args.timeline, u_mode=args.u_mode,
                          ground_rate=args.ground_rate, yaw_sign=args.yaw_sign, yaw_end=args.yaw_end,
                          ground_speed=args.ground_speed, centre_latitude=args.centre_latitude,
                          retarget_criterion=args.criterion, require_descending=not args.no_descending,
                          max_roll_rad=math.inf if args.max_roll_deg is None else math.radians(args.max_roll_deg),
                          max_look_angle_rad=math.inf if args.max_look_deg is None else math.radians(args.max_look_deg))
    if (args.table_angles_deg is None) != (args.table_times_s is None):
        raise StereoInputError("retarget table: give both --table-angles-deg and --table-times-s")
    if args.table_angles_deg is not None:
        table = RetargetTable(tuple(math.radians(a) for a in args.table_angles_deg),
                              tuple(args.table_times_s))
    else:
        table = bang_bang_retarget_table(math.radians(args.retarget_angle_deg), args.retarget_time_s)
    if not (math.isfinite(args.step_s) and args.step_s > 0):
        raise StereoInputError(f"--step-s must be > 0 s (got {args.step_s!r})")
    if not (math.isfinite(args.fig1_look_cone_deg) and args.fig1_look_cone_deg >= 0):
        raise StereoInputError(f"--fig1-look-cone-deg must be >= 0 deg (got {args.fig1_look_cone_deg!r})")
    if not (math.isfinite(args.map_step_deg) and args.map_step_deg > 0):
        raise StereoInputError(f"--map-step-deg must be > 0 deg (got {args.map_step_deg!r})")
    if (args.focal_length_m is None) != (args.pixel_pitch_um is None):
        raise StereoInputError("ground sample distance: give both --focal-length-m and --pixel-pitch-um")
    for name in ("focal_length_m", "pixel_pitch_um"):
        v = getattr(args, name)
        if v is not None and not (math.isfinite(v) and v > 0):
            raise StereoInputError(f"--{name.replace('_', '-')} must be > 0 (got {v!r})")
    return task, opts, table


def json_safe(v):
    """NaN/inf -> None, numpy scalars -> float, recursively (strict JSON)."""
    if isinstance(v, dict):
        return {k: json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [json_safe(x) for x in v]
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if isinstance(v, int):
        return v
    return f if math.isfinite(f) else None


def run(args):
    import dataclasses

    import numpy as np

    from stereo_planner.maps import fig1_options, max_strip_length_map, roll_vs_offset
    from stereo_planner.planner import plan_stereo_pair
    from stereo_planner.report import plan_table
    from stereo_planner.verification import boresight_miss

    task, opts, table = build(args)
    epoch = None
    if not args.no_products:
        from stereo_planner.products import _epoch, check_kvn_value
        epoch = _epoch(args.epoch)                  # a bad epoch or name fails before any work
        check_kvn_value("object_name", args.object_name)
        check_kvn_value("object_id", args.object_id)
    target_list = None
    if args.targets is not None:
        from stereo_planner.targets import read_targets
        target_list = read_targets(args.targets)    # a malformed file: one line, exit 2
        print_targets(target_list)
    plan = plan_stereo_pair(task, opts, table)
    print(plan_table(plan))
    summary = plan.summary()
    if plan.images is not None:
        summary["verification"] = {}
        for meth in ("exact", "printed"):
            p = plan if meth == opts.method else plan_stereo_pair(
                task, dataclasses.replace(opts, method=meth), table)
            if p.images is None:
                continue
            rep = boresight_miss(p)
            summary["verification"][meth] = {"max_miss_m": rep.max_m, "mean_miss_m": rep.mean_m}
            print(f"boresight miss ({meth:7s}): max {rep.max_m:12.3f} m, mean {rep.mean_m:12.3f} m "
                  f"over {2 * p.timeline.n_lines} lines")
    os.makedirs(args.out, exist_ok=True)
    written = []
    if not args.no_plots and plan.timeline is not None:
        from stereo_planner.plots import plot_program
        written.append(plot_program(plan, os.path.join(args.out, f"fig3_5_program_{opts.method}.png"),
                                    step_s=args.step_s))
    if not args.no_products and plan.timeline is not None:
        written += write_products(plan, args, epoch)
    if target_list is not None:
        written.append(write_targets(target_list, plan_targets(target_list.targets, args), args.out))
    if not args.no_maps:
        from stereo_planner.plots import plot_max_length_map, plot_roll_vs_offset
        reach = 90.0 - abs(90.0 - args.inclination_deg)
        # the grid, plus a few latitudes just below pi - i where the curves drop to zero
        near = [reach - d for d in (0.5, 0.2, 0.1, 0.05, 0.02) if reach - d > 0]
        lats = np.radians(np.unique(np.concatenate([np.arange(0.0, reach + 1e-9, args.map_step_deg), near])))
        offs = np.asarray(args.map_offsets_km) * 1e3
        t0 = time.perf_counter()
        cone = math.radians(args.fig1_look_cone_deg) if args.fig1_look_cone_deg > 0 else math.inf
        fig1_opts = fig1_options(opts, cone, args.fig1_centre_latitude)
        lmax = max_strip_length_map(lats, offs, task, fig1_opts, table)
        t_map = time.perf_counter() - t0
        crit = f"full plan verdict, retarget '{opts.retarget_criterion}'" + \
            (", descending half" if opts.require_descending else "") + \
            (f", look cone {args.fig1_look_cone_deg:g} deg" if math.isfinite(cone) else "") + \
            f", latitude of the {fig1_opts.centre_mode.replace('_', ' ')}"
        summary["fig1"] = {"criterion": crit, "latitudes_deg": np.degrees(lats).tolist(),
                           "offsets_km": list(args.map_offsets_km), "compute_s": t_map,
                           "max_length_km": [[None if math.isnan(v) else v / 1e3 for v in row]
                                             for row in lmax]}
        p2 = np.linspace(-440e3, 440e3, 45)
        r1, r2 = roll_vs_offset(p2, dataclasses.replace(task, length_m=400e3), opts, table)
        summary["fig2"] = {"offsets_km": (p2 / 1e3).tolist(), "roll1_deg": np.degrees(r1).tolist(),
                           "roll2_deg": np.degrees(r2).tolist()}
        if not args.no_plots:
            written.append(plot_max_length_map(lats, offs, lmax, os.path.join(args.out, "fig1_max_length.png"), crit))
            written.append(plot_roll_vs_offset(p2, r1, r2, os.path.join(args.out, "fig2_roll_vs_offset.png")))
    jpath = os.path.join(args.out, "plan.json")
    with open(jpath, "w") as fh:
        json.dump(json_safe(summary), fh, indent=1, allow_nan=False)
    written.append(jpath)
    for w in written:
        print(f"wrote {w}")
    if target_list is not None and target_list.rejected:
        for line in target_list.rejected:
            print(f"plan_stereo: error: {line}", file=sys.stderr)
        return 2                                     # everything else was written
    return 0


def write_products(plan, args, epoch):
    """program.aem, program.csv (sampled every --step-s) and metrics.csv/.json of the plan."""
    from stereo_planner.planner import sample_program
    from stereo_planner import products as pr

    prog = sample_program(plan, args.step_s)
    paths = [pr.write_aem(os.path.join(args.out, "program.aem"), plan, epoch, program=prog,
                          object_name=args.object_name, object_id=args.object_id),
             pr.write_program_csv(os.path.join(args.out, "program.csv"), plan, epoch, program=prog)]
    if plan.images is not None:
        pitch = None if args.pixel_pitch_um is None else args.pixel_pitch_um * 1e-6
        paths += list(pr.write_metrics(args.out, pr.stereo_metrics(plan, epoch, args.focal_length_m, pitch)))
    return paths


def print_targets(target_list):
    """The valid targets of a list, one line each (degrees at this edge)."""
    print(f"targets from {target_list.path}: {len(target_list.targets)} valid, "
          f"{len(target_list.rejected)} rejected")
    for t in target_list.targets:
        d = t.to_dict()
        extra = ""
        if t.kind == "strip":
            extra = f", strip azimuth {d['strip_azimuth_deg']:.3f} deg, length {t.strip_length_m / 1e3:.3f} km"
        elif t.kind == "strip_ends":
            extra = f", strip to {d['end_lat_deg']:.5f}, {d['end_lon_deg']:.5f} deg"
        print(f"  {t.name}: {t.kind} at {d['lat_deg']:.5f}, {d['lon_deg']:.5f} deg, "
              f"h {t.height_m:.1f} m{extra} ({t.source})")


def plan_targets(targets, args):
    """Seam for per-target planning (issue 17 items 1-3).

    Each `stereo_planner.targets.Target` (geodetic WGS-84, radians) will go to the pass finder
    and the pair planner on the ellipsoid (the WGS-84 work of issue 17), which return its feasible
    pairs or the reason why not; the products of each (`write_products`) then go into a
    sub-directory per target. Until then every target is listed as not planned, with that reason,
    and only the paper's case is planned.
    """
    return [{"name": t.name, "planned": False,
             "reason": "per-target planning needs the WGS-84 pass finder (issue 17 items 1-2)"}
            for t in targets]


def write_targets(target_list, results, out_dir):
    path = os.path.join(out_dir, "targets.json")
    with open(path, "w") as fh:
        json.dump({"file": target_list.path, "targets": [t.to_dict() for t in target_list.targets],
                   "rejected": list(target_list.rejected), "plans": results}, fh, indent=1)
    return path


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    from stereo_planner.errors import StereoInputError
    try:
        return run(args)
    except StereoInputError as exc:
        print(f"plan_stereo: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
