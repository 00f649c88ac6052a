#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
DESCRIPTION = """Plan one stereo pair (paper B) and write its table, JSON, products and the Fig. 1-5 plots.

Defaults are the paper's conditions: h = 650 km, i = 98 deg, u = 60 deg, 70 deg in 45 s, the
Fig. 3-5 strip (L_u = 550 km, p = 200 km left, latitude 45 deg). Output into --out DIR:
plan.json, program.aem (CCSDS AEM), program.csv, metrics.csv/.json, fig3_5_program_<method>.png,
fig1_max_length.png, fig2_roll_vs_offset.png. With --targets FILE instead: the listed targets on
the real orbit (default the realistic scenario's TLE) over --window-days, a schedule, and per
scheduled acquisition a directory NN_<name>/ with program.aem, program.csv, footprints.geojson,
metrics.csv/.json, map.png, plan.json; schedule.csv/.json (every target, scheduled or why not)
and targets.json. --acquisition triplet plans tri-stereo triplets (forward, near-nadir, backward;
metrics per image pair 1-2, 2-3, 1-3), prefer_triplet a triplet where feasible, else a pair. Exit 2 when the file is malformed (nothing done) or any target is at fault
(out of range, strip too long, no pass: one stderr line each, the rest still planned).
"""
import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SCENARIO = "ros_ws/scenarios/realistic.yaml"


def _floats(text):
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


class _OneLineErrors(argparse.ArgumentParser):
    """Bad options (an unknown choice, a non-number) as one stderr line and exit 2, like every
    other input error of the script (argparse's default prints the whole usage first)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def parse_args(argv):
    ap = _OneLineErrors(prog="plan_stereo", description=DESCRIPTION,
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
    tg = ap.add_argument_group("target list on the real orbit (with --targets; the paper's case is then not planned)")
    tg.add_argument("--targets", default=None, metavar="FILE",
                    help="CSV or GeoJSON target list: pass finder and schedule over --window-days "
                         "from --epoch on the real orbit; per scheduled acquisition one directory "
                         "of products, plus schedule.csv/.json and targets.json")
    tg.add_argument("--scenario", default=DEFAULT_SCENARIO,
                    help="scenario YAML whose orbit.tle_line1/2 is the default orbit (a relative "
                         "path is also looked up in the repository)")
    tg.add_argument("--tle-file", default=None, metavar="FILE",
                    help="TLE file (the lines starting '1 ' and '2 '; a name line is ignored)")
    tg.add_argument("--tle-line1", default=None, help="TLE line 1 (with --tle-line2; none: --scenario's)")
    tg.add_argument("--tle-line2", default=None, help="TLE line 2")
    tg.add_argument("--state-vector", type=_floats, default=None, metavar="X,Y,Z,VX,VY,VZ",
                    help="GCRS position [m] and velocity [m/s] at --epoch, propagated with point "
                         "mass + zonal terms (instead of a TLE)")
    tg.add_argument("--zonal-degree", type=int, default=2, choices=(0, 2, 3, 4),
                    help="zonal terms J2..Jn of the state-vector propagation")
    tg.add_argument("--window-days", type=float, default=1.0,
                    help="time window from --epoch in which passes are searched [days]")
    tg.add_argument("--min-elevation-deg", type=float, default=10.0,
                    help="access: spacecraft elevation above the target's horizon >= this")
    tg.add_argument("--max-off-nadir-deg", type=float, default=40.0,
                    help="access and plan: look angle (off nadir) of every line <= this")
    tg.add_argument("--min-sun-elevation-deg", type=float, default=10.0,
                    help="access: Sun elevation at the target >= this (-90: no Sun constraint)")
    tg.add_argument("--earth-model", choices=("wgs84", "sphere"), default="wgs84",
                    help="strip on the WGS-84 ellipsoid or on the paper's sphere (a negative control)")
    tg.add_argument("--point-strip-length-km", type=float, default=20.0,
                    help="a point target is imaged as a strip of this length along the ground "
                         "track of its first pass, centred on it")
    tg.add_argument("--max-body-rate-deg-s", type=float, default=4.0, help="agility: inertial body rate limit")
    tg.add_argument("--wheel-torque-n-m", type=float, default=0.1, help="agility: torque of each of 3 orthogonal wheels")
    tg.add_argument("--wheel-momentum-n-m-s", type=float, default=1.5,
                    help="agility: momentum capacity of each wheel")
    tg.add_argument("--acquisition", choices=("pair", "triplet", "prefer_triplet"), default="pair",
                    help="per pass: a stereo pair, a tri-stereo triplet (forward, near-nadir, "
                         "backward), or the triplet where feasible and else the pair (saying why)")
    tg.add_argument("--min-gap-s", type=float, default=10.0,
                    help="schedule: margin on top of the retarget time between acquisitions")
    tg.add_argument("--cross-fov-deg", type=float, default=1.65,
                    help="camera field of view across the detector line, for the footprints "
                         "(1.65 deg: a 20 km swath from 694 km)")
    tg.add_argument("--camera-focal-length-m", type=float, default=12.9,
                    help="targets' stereo metrics: focal length when --focal-length-m is not given")
    tg.add_argument("--camera-pixel-pitch-um", type=float, default=13.0,
                    help="targets' stereo metrics: pixel pitch when --pixel-pitch-um is not given")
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
    if args.targets is not None:
        return run_targets(args, table)
    epoch = None
    if not args.no_products:
        from stereo_planner.products import _epoch, check_kvn_value
        epoch = _epoch(args.epoch)                  # a bad epoch or name fails before any work
        check_kvn_value("object_name", args.object_name)
        check_kvn_value("object_id", args.object_id)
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


def _scenario_tle(path):
    """(line1, line2) of a scenario YAML's ``orbit.tle_line1/2`` (ROS parameter file layout)."""
    import yaml
    if not os.path.isabs(path) and not os.path.exists(path):
        path = os.path.join(ROOT, path)
    try:
        with open(path, encoding="utf-8") as fh:
            doc = yaml.safe_load(fh)
        orbit = doc["/**"]["ros__parameters"]["orbit"]
        return orbit["tle_line1"], orbit["tle_line2"]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise_input(f"--scenario {path}: no orbit.tle_line1/tle_line2 ({type(exc).__name__}: "
                    f"{str(exc).splitlines()[0] if str(exc) else ''})")


def raise_input(msg):
    from stereo_planner.errors import StereoInputError
    raise StereoInputError(msg)


def orbit_source(args, epoch):
    """The orbit of --state-vector, --tle-file, --tle-line1/2 or the --scenario's TLE."""
    from stereo_planner.ephemeris import OrbitSource
    if args.state_vector is not None:
        if len(args.state_vector) != 6:
            raise_input(f"--state-vector needs 6 numbers (got {len(args.state_vector)})")
        return OrbitSource.from_state_vector(args.state_vector[:3], args.state_vector[3:], epoch,
                                             zonal_degree=args.zonal_degree), "state vector"
    if (args.tle_line1 is None) != (args.tle_line2 is None):
        raise_input("TLE: give both --tle-line1 and --tle-line2")
    if args.tle_file is not None:
        try:
            with open(args.tle_file, encoding="ascii", errors="replace") as fh:
                lines = [ln.rstrip("\r\n") for ln in fh]
        except OSError as exc:
            raise_input(f"--tle-file {args.tle_file}: cannot read ({exc.strerror})")
        l1 = [ln for ln in lines if ln.startswith("1 ")]
        l2 = [ln for ln in lines if ln.startswith("2 ")]
        if len(l1) != 1 or len(l2) != 1:
            raise_input(f"--tle-file {args.tle_file}: needs exactly one line 1 and one line 2")
        return OrbitSource.from_tle(l1[0], l2[0], epoch), f"TLE of {args.tle_file}"
    if args.tle_line1 is not None:
        return OrbitSource.from_tle(args.tle_line1, args.tle_line2, epoch), "TLE of --tle-line1/2"
    l1, l2 = _scenario_tle(args.scenario)
    return OrbitSource.from_tle(l1, l2, epoch), f"TLE of {args.scenario}"


def _positive_arg(args, name, lo=0.0, strict=True):
    v = getattr(args, name)
    if not (math.isfinite(v) and (v > lo if strict else v >= lo)):
        raise_input(f"--{name.replace('_', '-')} must be {'>' if strict else '>='} {lo:g} (got {v!r})")
    return v


def target_strips(targets, ephemeris, samples, options, constraints, point_length_m):
    """GroundStrips of the targets; a target that is not a strip is rejected with one line.

    A point target becomes a strip of ``point_length_m`` centred on it along the ground track of
    its first pass (the azimuth of the spacecraft's Earth-fixed velocity in the target's local
    horizontal at the closest approach; north if it has no pass, which the schedule reports).
    """
    import numpy as np

    from stereo_planner.access import find_passes
    from stereo_planner.ellipsoid import GroundStrip, enu_basis, geodetic_to_ecef
    from stereo_planner.errors import StereoInputError

    strips, bad = [], []
    for t in targets:
        try:
            if t.kind == "strip_ends":
                s = GroundStrip.from_ends(t.latitude_rad, t.longitude_rad, t.strip_end[0],
                                          t.strip_end[1], t.height_m, t.name)
            elif t.kind == "strip":
                s = GroundStrip(t.latitude_rad, t.longitude_rad, t.strip_azimuth_rad,
                                t.strip_length_m, t.height_m, t.name)
            else:
                g = np.reshape(geodetic_to_ecef(t.latitude_rad, t.longitude_rad, t.height_m), 3)
                passes = find_passes(ephemeris, g, t.latitude_rad, t.longitude_rad, constraints,
                                     raise_if_none=False, samples=samples)
                az = 0.0
                if passes:
                    v = ephemeris.state_itrs(np.array([passes[0].t_closest_s]))[1][0]
                    e, n, _ = enu_basis(t.latitude_rad, t.longitude_rad)
                    az = math.atan2(float(np.dot(v, np.reshape(e, 3))), float(np.dot(v, np.reshape(n, 3))))
                s = GroundStrip(t.latitude_rad, t.longitude_rad, az, point_length_m, t.height_m, t.name)
        except StereoInputError as exc:
            bad.append((t.name, f"target {t.name!r} ({t.source}): {exc}"))
            continue
        strips.append(s)
    return strips, bad


def run_targets(args, table):
    """--targets: pass finder and schedule of the listed targets on the real orbit, products per
    scheduled acquisition, schedule summary; exit 2 if any target is at fault (module help)."""
    from stereo_planner.access import AccessConstraints, pass_search_samples
    from stereo_planner.ephemeris import OrbitEphemeris, as_epoch
    from stereo_planner.products import check_kvn_value
    from stereo_planner.real_planner import RealPlannerOptions
    from stereo_planner.schedule import AgilityLimits, plan_schedule
    from stereo_planner.targets import read_targets

    # everything that can fail as a whole fails here, before any output
    epoch = as_epoch(args.epoch)
    check_kvn_value("object_name", args.object_name)
    check_kvn_value("object_id", args.object_id)
    days = _positive_arg(args, "window_days")
    for name in ("point_strip_length_km", "cross_fov_deg", "camera_focal_length_m",
                 "camera_pixel_pitch_um", "max_body_rate_deg_s", "wheel_torque_n_m",
                 "wheel_momentum_n_m_s"):
        _positive_arg(args, name)
    constraints = AccessConstraints(math.radians(args.min_elevation_deg),
                                    math.radians(args.max_off_nadir_deg),
                                    math.radians(args.min_sun_elevation_deg))
    limits = AgilityLimits(math.radians(args.max_body_rate_deg_s), args.wheel_torque_n_m,
                           args.wheel_momentum_n_m_s, min_gap_s=args.min_gap_s)
    options = RealPlannerOptions(earth_model=args.earth_model)
    source, orbit_name = orbit_source(args, epoch)
    target_list = read_targets(args.targets)         # a malformed file: one line, exit 2
    print_targets(target_list)

    t0 = time.perf_counter()
    window_s = days * 86400.0
    margin = 1500.0                                  # a pair reaches ~20 min beyond its pass
    ephemeris = OrbitEphemeris(source, -margin if source.kind == "tle" else 0.0, window_s + margin)
    samples = pass_search_samples(ephemeris, 0.0, window_s)
    strips, bad = target_strips(target_list.targets, ephemeris, samples, options, constraints,
                                args.point_strip_length_km * 1e3)
    sched = plan_schedule(strips, ephemeris, 0.0, window_s, table, options, constraints, limits,
                          mode=args.acquisition)
    t_plan = time.perf_counter() - t0
    print(f"orbit: {orbit_name} ({source.kind}), epoch {epoch.iso}, window {days:g} day(s): "
          f"{len(sched.acquisitions)} of {len(strips)} strip(s) scheduled in {t_plan:.2f} s")

    os.makedirs(args.out, exist_ok=True)
    focal = args.focal_length_m if args.focal_length_m is not None else args.camera_focal_length_m
    pitch_um = args.pixel_pitch_um if args.pixel_pitch_um is not None else args.camera_pixel_pitch_um
    rows, written = [], []
    for n, acq in enumerate(sched.acquisitions, 1):
        d = os.path.join(args.out, f"{n:02d}_{_safe(acq.plan.strip.name)}")
        os.makedirs(d, exist_ok=True)
        files = write_acquisition(acq, d, args, focal, pitch_um * 1e-6)
        written += files
        tl = acq.plan.timeline
        ep = ephemeris.epoch
        t_end = tl.t_k3_s if acq.kind == "triplet" else tl.t_k2_s
        rows.append({"name": acq.plan.strip.name, "status": "scheduled", "kind": "", "reason": "",
                     "directory": os.path.basename(d),
                     "start_utc": str(ep.datetime64_utc(tl.t_n1_s)) + "Z",
                     "end_utc": str(ep.datetime64_utc(t_end)) + "Z",
                     "pass": "descending" if acq.plan.pass_.descending else "ascending",
                     "peak_body_rate_deg_s": math.degrees(acq.peak_body_rate_rad_s),
                     "peak_wheel_momentum_n_m_s": acq.peak_wheel_momentum_n_m_s,
                     "peak_wheel_torque_n_m": acq.peak_wheel_torque_n_m})
        extra = ""
        if args.acquisition != "pair":
            rows[-1].update(acquisition=acq.kind, note=acq.note)
            extra = f", {acq.kind}" + (f" ({acq.note})" if acq.note else "")
        print(f"  {rows[-1]['name']}: {rows[-1]['start_utc']} .. {rows[-1]['end_utc']} "
              f"({rows[-1]['pass']}), look <= {math.degrees(acq.plan.feasibility.details['max_off_nadir_rad']):.1f} deg, "
              f"wheels {acq.peak_wheel_momentum_n_m_s:.3f} N m s / {acq.peak_wheel_torque_n_m:.4f} N m{extra}")
    errors = list(target_list.rejected) + [line for _, line in bad]
    for k, name, reason in sched.unscheduled:
        kind = sched.kinds[k]
        rows.append({"name": name, "status": "not scheduled", "kind": kind, "reason": reason})
        print(f"  {name}: not scheduled ({kind}): {reason}")
        if kind in ("no_pass", "strip_too_long"):       # the target is at fault, not the schedule
            errors.append(f"target {name!r}: {reason}")
    for name, line in bad:
        rows.append({"name": name, "status": "rejected", "kind": "bad_target", "reason": line})
    order = {t.name: k for k, t in enumerate(target_list.targets)}
    n_sched = len(sched.acquisitions)                 # scheduled in time order, the rest in file order
    rows[n_sched:] = sorted(rows[n_sched:], key=lambda r: order[r["name"]])
    for line in target_list.rejected:
        rows.append({"name": "", "status": "rejected", "kind": "bad_row", "reason": line})
    header = {"orbit": orbit_name, "orbit_kind": source.kind, "epoch_utc": epoch.iso,
              "window_days": days, "targets_file": target_list.path, "compute_s": t_plan}
    columns = _SCHEDULE_COLUMNS
    if args.acquisition != "pair":                    # the pair's files stay as they were
        header["acquisition"] = args.acquisition
        columns += ("acquisition", "note")
    written += write_schedule(rows, args.out, header, columns)
    written.append(write_targets(target_list, rows, args.out))
    for w in written:
        print(f"wrote {w}")
    for line in errors:
        print(f"plan_stereo: error: {line}", file=sys.stderr)
    return 2 if errors else 0                         # everything else was written


def _safe(name):
    """A directory-name-safe form of a target name."""
    out = "".join(c if c.isalnum() or c in "-_." else "_" for c in name).strip("._")
    return out[:60] or "target"


def write_acquisition(acq, directory, args, focal_m, pitch_m):
    """program.aem, program.csv, footprints.geojson, metrics.csv/.json, map.png, plan.json."""
    from stereo_planner import products as pr
    from stereo_planner.footprints import footprints_geojson, stereo_metrics

    plan = acq.plan
    epoch = plan.ephemeris.epoch                     # a real plan's t = 0
    prog = plan.program(args.step_s)
    paths = [pr.write_aem(os.path.join(directory, "program.aem"), plan, epoch, program=prog,
                          object_name=args.object_name, object_id=args.object_id),
             pr.write_program_csv(os.path.join(directory, "program.csv"), plan, epoch, program=prog)]
    gj = footprints_geojson(plan, math.radians(args.cross_fov_deg), indent=1)
    p = os.path.join(directory, "footprints.geojson")
    with open(p, "w", encoding="ascii") as fh:
        fh.write(gj)
    paths.append(p)
    if acq.kind == "triplet":
        flat, title = _triplet_flat_metrics(plan, focal_m, pitch_m)
    else:
        m = stereo_metrics(plan, focal_m, pitch_m)
        flat = _flat_metrics(m)
        tl = plan.timeline
        title = (f"{plan.strip.name}: stereo pair {flat['image1_time_utc'][:19]} UTC, "
                 f"B/H {m['base_to_height']:.2f}, Sun {m['sun_elevation_deg']:.1f} deg, "
                 f"T_1 {tl.image_duration_s:.1f} s, T_2 {tl.slew_duration_s:.1f} s")
    flat.update({"peak_body_rate_deg_s": math.degrees(acq.peak_body_rate_rad_s),
                 "peak_wheel_momentum_n_m_s": acq.peak_wheel_momentum_n_m_s,
                 "peak_wheel_torque_n_m": acq.peak_wheel_torque_n_m})
    paths += list(pr.write_metrics(directory, flat))
    if not args.no_plots:
        from stereo_planner.plots import plot_footprints_map
        paths.append(plot_footprints_map(gj, os.path.join(directory, "map.png"), title))
    p = os.path.join(directory, "plan.json")
    with open(p, "w") as fh:
        json.dump(json_safe(plan.summary()), fh, indent=1, allow_nan=False)
    paths.append(p)
    return paths


def _flat_metrics(m, prefix=""):
    """A pair's `footprints.stereo_metrics` as one level: ``image<j>_<key>`` for its views."""
    flat = {prefix + k: v for k, v in m.items() if k != "images"}
    for j, im in enumerate(m["images"], 1):
        flat.update({f"{prefix}image{j}_{k}": v for k, v in im.items()})
    return flat


def _triplet_flat_metrics(plan, focal_m, pitch_m):
    """A triplet's metrics (`tri_stereo.triplet_metrics`) as one level, ``pair12_...``,
    ``pair23_...``, ``pair13_...`` (their images 1, 2 are the pair's two views), and the map
    title."""
    from stereo_planner.tri_stereo import triplet_metrics
    m = triplet_metrics(plan, focal_m, pitch_m)
    flat = {"sun_elevation_deg": m["sun_elevation_deg"], "sun_azimuth_deg": m["sun_azimuth_deg"]}
    for key, pm in m["pairs"].items():
        pm = {k: v for k, v in pm.items() if not k.startswith("sun_")}
        flat.update(_flat_metrics(pm, f"pair{key.replace('-', '')}_"))
    tl = plan.timeline
    title = (f"{plan.strip.name}: tri-stereo {flat['pair12_image1_time_utc'][:19]} UTC, B/H "
             f"{m['pairs']['1-2']['base_to_height']:.2f} / {m['pairs']['2-3']['base_to_height']:.2f}"
             f" / {m['pairs']['1-3']['base_to_height']:.2f} (1-2 / 2-3 / 1-3), Sun "
             f"{m['sun_elevation_deg']:.1f} deg, T_1 {tl.image_duration_s:.1f} s, T_2 "
             f"{tl.slew_durations_s[0]:.1f} / {tl.slew_durations_s[1]:.1f} s")
    return flat, title


_SCHEDULE_COLUMNS = ("name", "status", "kind", "reason", "directory", "start_utc", "end_utc", "pass",
                     "peak_body_rate_deg_s", "peak_wheel_momentum_n_m_s", "peak_wheel_torque_n_m")


def write_schedule(rows, out_dir, header, columns=_SCHEDULE_COLUMNS):
    """schedule.csv (one row per target, the given columns) and schedule.json (the same, with the
    run's header)."""
    import csv
    pc, pj = os.path.join(out_dir, "schedule.csv"), os.path.join(out_dir, "schedule.json")
    with open(pc, "w", newline="") as fh:
        w = csv.DictWriter(fh, columns, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in columns})
    with open(pj, "w") as fh:
        json.dump(json_safe({**header, "targets": rows}), fh, indent=1, allow_nan=False)
    return [pc, pj]


def write_targets(target_list, results, out_dir):
    path = os.path.join(out_dir, "targets.json")
    with open(path, "w") as fh:
        json.dump({"file": target_list.path, "targets": [t.to_dict() for t in target_list.targets],
                   "rejected": list(target_list.rejected), "plans": json_safe(results)}, fh, indent=1)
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
