#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
DESCRIPTION = """Linear periodic (Floquet) bound of the three-axis hold (issue 4).

The closed-loop hold of sat_controller (time-varying LQR, hold weights of the scenario) is
linearised about the orbital frame along one orbit of a periodic field: the scenario's tilted
IGRF-2020 dipole with the Earth frozen at --longitudes node longitudes (the field pattern of an
orbit depends on where the node lies; the rotating Earth moves it by 24.5 deg per orbit), and
the paper's axial dipole [A, eq. (10)]. For each: the monodromy matrix and its multipliers
(stability), and the periodic steady-state roll/pitch/yaw error and rate relative to the
orbital frame under
  constant: the Table 1 aero + solar magnitudes held constant in body axes at their worst
            (same) signs, (7.26, 7.45, 0.53)e-6 N m (the paper's model);
  physical: the physical aero and solar models of the environment (calibrated to Table 1)
            evaluated along the orbit with the body in the orbital hold;
for the feed-forward variants none / estimator (the controller as designed: the low-passed
torque residual fed forward) / perfect (the disturbance known exactly and cancelled
instantaneously; only its part along B remains) / preview (the disturbance known exactly over
the orbit and fed forward by the LQR tracking solution u = -K x - R^-1 G' g, the adjoint g
integrated backwards along the predicted field: it can counter the along-B part earlier or
later while the field sweeps) / model_preview (the preview of the on-board model's prediction,
the least-squares projection of d(t) onto the regressors of sat_controller.disturbance_model;
model_preview_err: every coefficient off by --model-error). Output: a table on stdout and floquet.json in --out.
"""
import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="floquet_bound", description=DESCRIPTION,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="default")
    ap.add_argument("--longitudes", type=int, default=12, help="node longitudes of the frozen IGRF dipole")
    ap.add_argument("--steps", type=int, default=1440, help="closed-loop RK4 steps per orbit (4.1 s)")
    ap.add_argument("--orbits", type=int, default=10, help="backward Riccati periods")
    ap.add_argument("--model-error", type=float, default=0.2,
                    help="relative coefficient error of the model_preview_err variant")
    ap.add_argument("--out", default="out/floquet")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    return ap.parse_args(argv)


def params(a, extra=()):
    from sat_sim.scenario import merged_node_parameters, parse_overrides, resolve_scenario
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    path = a.scenario if a.scenario.endswith(".yaml") else os.path.join(root, "ros_ws", "scenarios", f"{a.scenario}.yaml")
    res = resolve_scenario(path, list(extra) + parse_overrides(a.set))
    return merged_node_parameters(res)


def physical_disturbance(a, t, with_regressors=False):
    """Aero + solar torque [N m] (len(t), 3) of the physical models (no spread) in the orbital
    hold along the nominal orbit (and the on-board model's regressors phi (len(t), 5) there,
    sat_controller.disturbance_model, if with_regressors)."""
    from sat_controller.disturbance_model import regressors
    from sat_dynamics.environment import sun_direction_eci
    from sat_dynamics.attitude import orbital_frame, quat_from_matrix
    from sat_dynamics.environment import EnvironmentModel, orbit_state
    from sat_dynamics.plant import build_plant
    p = params(a, [("aerodynamic.model", "physical"), ("solar.model", "physical"),
                   ("aerodynamic.spread_distribution", "none"), ("solar.spread_distribution", "none")])
    plant = build_plant(p, [0])
    env = EnvironmentModel.from_parameters(p, plant, [0])
    out = np.zeros((len(t), 3))
    phi = np.zeros((len(t), 5))
    for k, tk in enumerate(t):
        r, v = orbit_state(plant, tk)
        q = quat_from_matrix(np.transpose(orbital_frame(r, v), (0, 2, 1)))
        e = env.evaluate(tk, r, q)
        out[k] = (e["aerodynamic"] + e["solar_pressure"])[0]
        phi[k] = regressors(r, v, sun_direction_eci(p["epoch_utc"], tk)[None])[0]
    return (out, phi) if with_regressors else out


def main(argv=None):
    from sat_controller.lqr_design import design_field_orbital
    from sat_controller.onboard import predicted_field_orbital
    from sat_controller.floquet import (VARIANTS, hold_closed_loop, hold_weights, rk4_points, steady_error,
                                        steady_error_preview)
    from sat_dynamics.parameters import TABLE1_AERO_NM, TABLE1_SOLAR_NM
    from sat_dynamics.plant import semi_major_axis_m
    a = parse_args(sys.argv[1:] if argv is None else argv)
    t0 = time.time()
    p = params(a)
    J = np.reshape(p["plant.inertia_kg_m2"], (3, 3))
    r_m = semi_major_axis_m(p)
    n = math.sqrt(p["earth.mu_m3_s2"] / r_m ** 3)
    T = 2 * math.pi / n
    M = a.steps
    Q, R = hold_weights(p)
    tq = np.arange(4 * M + 1) * T / (4 * M)
    th = rk4_points(T, M)
    d_phys, phi = physical_disturbance(a, th, with_regressors=True)
    dist = {"constant": np.tile(TABLE1_AERO_NM + TABLE1_SOLAR_NM, (len(th), 1)), "physical": d_phys}
    # the on-board model's prediction with a converged fit: the least-squares projection of d(t)
    # onto the regressors (exact for the constant model), and with every coefficient off by
    # --model-error (the estimate's error)
    model = {}
    for dname, d in dist.items():
        C, *_ = np.linalg.lstsq(phi, d, rcond=None)
        model[dname] = phi @ C
    fields = {}
    lon0 = p["earth.rotation_angle_at_epoch_deg"]
    for k in range(a.longitudes):
        lam = (lon0 + 360.0 * k / a.longitudes) % 360.0
        q = dict(p, **{"earth.rotation": False, "earth.rotation_angle_at_epoch_deg": lam,
                       "field.model": "igrf2020_dipole"})
        fields[f"igrf_lambda{lam:06.2f}"] = predicted_field_orbital(q, tq)
    fields["paper_axial_dipole"] = design_field_orbital(n * tq, math.radians(p["orbit.inclination_deg"]), r_m)
    rows = []
    for fname, Bq in fields.items():
        for var in VARIANTS:
            Ah, Dh, info = hold_closed_loop(J, n, Bq, T, Q, R, var, p["estimator.tau_s"], a.orbits)
            for dname, d in dist.items():
                s = steady_error(Ah, Dh, d, T)
                rows.append({"field": fname, "variant": var, "disturbance": dname,
                             "multiplier_abs_max": s["multipliers_abs_max"],
                             "multipliers_abs": np.abs(s["multipliers"]).tolist(),
                             "angle_max_deg": s["angle_max_deg"], "rate_max_deg_s": s["rate_max_deg_s"],
                             "riccati_change_last_orbit": info["riccati_change"]})
                if var == "none":   # the LQR preview (tracking) feed-forward of the known d(t)
                    s = steady_error_preview(Ah, info, d, T)
                    rows.append({"field": fname, "variant": "preview", "disturbance": dname,
                                 "multiplier_abs_max": s["multipliers_abs_max"],
                                 "multipliers_abs": np.abs(s["multipliers"]).tolist(),
                                 "angle_max_deg": s["angle_max_deg"], "rate_max_deg_s": s["rate_max_deg_s"],
                                 "dipole_ff_max_Am2": s["dipole_ff_max_Am2"],
                                 "riccati_change_last_orbit": info["riccati_change"]})
                    for vname, scale in (("model_preview", 1.0), ("model_preview_err", 1.0 + a.model_error)):
                        s = steady_error_preview(Ah, info, d, T, d_ff_half=scale * model[dname])
                        rows.append({"field": fname, "variant": vname, "disturbance": dname,
                                     "multiplier_abs_max": s["multipliers_abs_max"],
                                     "multipliers_abs": np.abs(s["multipliers"]).tolist(),
                                     "angle_max_deg": s["angle_max_deg"], "rate_max_deg_s": s["rate_max_deg_s"],
                                     "dipole_ff_max_Am2": s["dipole_ff_max_Am2"], "model_error": scale - 1.0,
                                     "riccati_change_last_orbit": info["riccati_change"]})
    print(f"floquet_bound: scenario {a.scenario}, hold weights {p['hold.lqr_angle_deg']} deg, "
          f"{p['hold.lqr_rate_deg_s']} deg/s, {p['hold.lqr_dipole_Am2']} A m^2, tau {p['estimator.tau_s']} s, "
          f"T = {T:.1f} s, {M} RK4 steps/orbit")
    print(f"  physical disturbance along the hold: max |aero + solar| per axis = "
          + ", ".join(f"{x:.2e}" for x in np.abs(dist['physical']).max(0)) + " N m")
    print(f"  {'field':22s} {'feed-fwd':9s} {'disturb.':9s} {'|mu|max':>9s}   max |roll, pitch, yaw| [deg]   max |w_rel x,y,z| [deg/s]")
    for r in rows:
        print(f"  {r['field']:22s} {r['variant']:9s} {r['disturbance']:9s} {r['multiplier_abs_max']:9.3g}   "
              + " ".join(f"{x:7.3f}" for x in r["angle_max_deg"]) + "      "
              + " ".join(f"{x:8.5f}" for x in r["rate_max_deg_s"]))
    summary = {}
    for var in VARIANTS + ("preview", "model_preview", "model_preview_err"):
        for dname in dist:
            sel = [r for r in rows if r["variant"] == var and r["disturbance"] == dname and r["field"].startswith("igrf")]
            summary[f"{var}/{dname}"] = {
                "igrf_worst_angle_deg": np.max([r["angle_max_deg"] for r in sel], 0).tolist(),
                "igrf_best_angle_deg": np.min([r["angle_max_deg"] for r in sel], 0).tolist(),
                "igrf_worst_rate_deg_s": np.max([r["rate_max_deg_s"] for r in sel], 0).tolist(),
                "igrf_multiplier_abs_max": float(max(r["multiplier_abs_max"] for r in sel))}
    print("  over the IGRF node longitudes (worst per axis):")
    for k, v in summary.items():
        print(f"    {k:20s} |mu|max {v['igrf_multiplier_abs_max']:.3g}; angle "
              + ", ".join(f"{x:.2f}" for x in v["igrf_worst_angle_deg"]) + " deg (best "
              + ", ".join(f"{x:.2f}" for x in v["igrf_best_angle_deg"]) + "); rate "
              + ", ".join(f"{x:.4f}" for x in v["igrf_worst_rate_deg_s"]) + " deg/s")
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "floquet.json"), "w", encoding="utf-8") as f:
        json.dump({"scenario": a.scenario, "steps": M, "orbits": a.orbits, "period_s": T, "rows": rows,
                   "summary": summary, "wall_s": time.time() - t0}, f, indent=1)
    print(f"  wrote {a.out}/floquet.json ({time.time() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
