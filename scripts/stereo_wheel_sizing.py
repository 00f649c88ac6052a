#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
DESCRIPTION = """Wheel sizing of the stereo closed loop (issue 7) and its in-process check.

Prints, for a scenario with a stereo_planner section (default: stereo): the retarget of the plan
(2x, T_2), the rest-to-rest bang-bang need alpha = 4 theta / T^2 and peak rate alpha T / 2, the
body torque J_y alpha and momentum J_y w_peak about pitch, then flies the program in-process
(the same models as the DDS graph, bit-identical) for each wheel configuration and control
tick asked for, and prints the peak wheel momentum and torque per wheel against the limits, the
pointing error during each image. With --monte-carlo N: N runs of the scenario with the Table 2
spreads of the plant and environment drawn uniformly (inertia +-10 %, aero/solar +-20 %) in one
batch, each judged by the bag analysis' own metrics (line miss from the truth, 1 km criterion)."""
import argparse  # noqa: E402
import math  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(prog="stereo_wheel_sizing", description=DESCRIPTION)
    ap.add_argument("--scenario", default="stereo")
    ap.add_argument("--configurations", default="orthogonal3,pyramid4")
    ap.add_argument("--ticks", default="0.2,1.0", help="control periods to fly [s]")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--monte-carlo", type=int, default=0, metavar="N",
                    help="also fly N runs with the Table 2 plant/environment spreads")
    a = ap.parse_args(argv)
    import numpy as np
    from sat_common.parameters import ParameterError
    from sat_sim.driver import InProcessDriver
    from sat_sim.scenario import (merged_node_parameters, parse_overrides, planner_section,
                                  resolve_scenario, scenario_path)
    from sat_sim.stereo_program import attach_stereo_program
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        path = scenario_path(a.scenario, os.path.join(root, "ros_ws", "scenarios"))
        over = parse_overrides(a.set)
        planner = planner_section(path, over)
        if planner is None:
            raise ParameterError(f"scenario {a.scenario} has no stereo_planner section")
        ticks = [float(x) for x in a.ticks.split(",") if x]
    except (ParameterError, ValueError) as e:
        print(f"stereo_wheel_sizing: error: {e}", file=sys.stderr)
        return 2

    def params(extra):
        return merged_node_parameters(resolve_scenario(path, over + extra))

    p = params([])
    J = np.reshape(p["plant.inertia_kg_m2"], (3, 3))
    from stereo_planner.parameters import plan_from_parameters
    plan, step, t0 = plan_from_parameters(planner)
    tl = plan.timeline
    # paper B: the retarget turns by twice the look angle; a real target (target_mode real): by
    # the eigen angle between the end of image 1 and the start of image 2
    real = hasattr(tl, "eigen_angle_rad")
    theta = tl.eigen_angle_rad if real else 2.0 * tl.look_angle_rad
    T = tl.slew_duration_s
    alpha = 4 * theta / T ** 2
    w_pk = alpha * T / 2
    print(f"retarget: {'eigen angle' if real else '2x'} = {math.degrees(theta):.2f} deg in T_2 = {T:.2f} s; bang-bang alpha = "
          f"4 theta / T^2 = {alpha:.3e} rad/s^2, peak rate alpha T / 2 = {w_pk:.4f} rad/s "
          f"({math.degrees(w_pk):.2f} deg/s)")
    print(f"about pitch (J_y = {J[1, 1]:.3f} kg m^2): torque J_y alpha = {J[1, 1] * alpha:.4f} N m, "
          f"momentum J_y w = {J[1, 1] * w_pk:.4f} N m s")
    print(f"wheels: max torque {p['wheels.max_torque_Nm']} N m (margin x{p['wheels.max_torque_Nm'] / (J[1, 1] * alpha):.2f} "
          f"on one pitch wheel), max momentum {p['wheels.max_momentum_Nms']} N m s "
          f"(margin x{p['wheels.max_momentum_Nms'] / (J[1, 1] * w_pk):.2f})")
    windows = [(t0 + tl.t_n1_s, t0 + tl.t_k1_s), (t0 + tl.t_n2_s, t0 + tl.t_k2_s)]
    print("configuration  tick_s  peak |h| per wheel [N m s]          peak |u| per wheel [N m]"
          "            image 1 / 2 max error [deg]")
    for cfg in [c for c in a.configurations.split(",") if c]:
        for tick in ticks:
            try:
                p = params([("wheels.configuration", cfg), ("time.control_period_s", tick)])
            except ParameterError as e:
                print(f"stereo_wheel_sizing: error: {e}", file=sys.stderr)
                return 2
            d = InProcessDriver(p, [p["seed"]])
            attach_stereo_program(d.controller, planner)
            h_pk = np.zeros(d.wheels.n)
            u_pk = np.zeros(d.wheels.n)
            err = [[], []]

            def obs(k, t_s, r, v_body, env, meas, m):
                h_pk[:] = np.maximum(h_pk, np.abs(d.h_wheels[0]))
                u_pk[:] = np.maximum(u_pk, np.abs(d.controller.wheel_torque[0]))
                for i, (ta, tb) in enumerate(windows):
                    if ta <= t_s <= tb:
                        err[i].append(d.controller.last["error_angle_rad"][0])
            d.run(record=False, observer=obs)
            e = [math.degrees(max(x)) if x else float("nan") for x in err]
            print(f"{cfg:13s}  {tick:6.2f}  {np.array2string(h_pk, precision=4):34s}  "
                  f"{np.array2string(u_pk, precision=4):34s}  {e[0]:.5f} / {e[1]:.5f}")
    print("(error = principal angle of the measured attitude against the reference at the ticks; "
          "sensors as in the scenario)")
    if a.monte_carlo > 0:
        monte_carlo(a.monte_carlo, params, planner, plan, t0)
    return 0


def monte_carlo(n, params, planner, plan, t0):
    import numpy as np
    from sat_sim.driver import InProcessDriver
    from sat_sim.stereo_analysis import MISS_LIMIT_M, image_metrics, real_image_metrics
    from sat_sim.stereo_program import attach_stereo_program
    p = params([("plant.inertia_spread_distribution", "uniform"),
                ("environment:aerodynamic.spread_distribution", "uniform"),
                ("environment:solar.spread_distribution", "uniform")])
    seeds = list(range(p["seed"], p["seed"] + n))
    d = InProcessDriver(p, seeds)
    attach_stereo_program(d.controller, planner)
    rec = d.run()
    h = np.abs(rec["wheel_momentum"]).max(axis=(1, 2))
    u = np.abs(rec["wheel_torque_cmd"]).max(axis=(1, 2))
    miss = np.zeros((n, 2))
    err = np.zeros((n, 2))
    for i in range(n):
        truth = {k: rec[k][i] for k in ("q", "omega", "r_eci", "v_body")}
        truth["t_s"] = rec["t_s"]
        if hasattr(plan, "strip"):          # a real target: the footprint on the WGS-84 ellipsoid
            images, _, _ = real_image_metrics(plan, truth)
        else:
            images, _, _ = image_metrics(plan, t0, truth, math.radians(p["orbit.raan_deg"]))
        miss[i] = [im["miss_m"]["max"] if im["lines_off_earth"] == 0 else np.inf for im in images]
        err[i] = [im["pointing_error_deg"]["max"] for im in images]
    ok = np.all(miss <= MISS_LIMIT_M, axis=1)
    print(f"Monte Carlo, {n} runs (seeds {seeds[0]}..{seeds[-1]}; inertia, aero, solar spreads uniform; "
          f"wheels {p['wheels.configuration']}, tick {p['time.control_period_s']} s):")
    for k in range(2):
        print(f"  image {k + 1}: max line miss median {np.median(miss[:, k]):.1f} m, worst {miss[:, k].max():.1f} m; "
              f"max pointing error median {np.median(err[:, k]):.5f} deg, worst {err[:, k].max():.5f} deg")
    print(f"  wheels: peak |h| worst {h.max():.4f} N m s (limit {p['wheels.max_momentum_Nms']}), "
          f"peak |u| worst {u.max():.4f} N m (limit {p['wheels.max_torque_Nm']})")
    print(f"  pair acquired (every line within {MISS_LIMIT_M:.0f} m) in {int(ok.sum())}/{n} runs")
    if hasattr(plan, "strip"):
        from sat_sim.stereo_analysis import REAL_FOOTPRINT_LIMIT_M
        fp = np.all(miss <= REAL_FOOTPRINT_LIMIT_M, axis=1)
        print(f"  footprint check (every line within {REAL_FOOTPRINT_LIMIT_M:.0f} m) passed in "
              f"{int(fp.sum())}/{n} runs")


if __name__ == "__main__":
    raise SystemExit(main())
