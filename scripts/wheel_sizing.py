#!/usr/bin/env python3
import os, sys; sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # noqa: E401
import _bootstrap; _bootstrap.ensure_venv()  # noqa: E402  (re-execs in the project's 3.12 venv)
DESCRIPTION = """Sizing of the pitch momentum-bias wheel (issue 7; docs/wheels.md).

From a scenario's parameters (default: momentum_bias): the worst-case constant disturbance
torques of paper A Table 1 (aero + solar at the same signs, (7.3, 7.5, 0.5)e-6 N m, raised by
the Table 2 #7/#8 spread bound), the linear momentum-bias roll/yaw stiffness about the orbital
hold, roll = T_x / (4 n^2 (Iy - Iz) + n h), yaw = T_z / (n^2 (Iy - Ix) + n h) (gravity gradient
+ gyroscopic stiffness; the magnetic precession control adds to it, the MC measures the
total), the h needed for a roll budget, the nutation frequency h / sqrt(Ix Iz), the pitch
momentum a constant pitch torque accumulates per orbit, and the magnetorquers' dumping capacity
per orbit about the pitch axis (m_max |B perpendicular to Y0| integrated along the predicted
field of one orbit in the orbital frame), and the wheel speed at h0 and at the limit.
"""
import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402

import numpy as np  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(prog="wheel_sizing", description=DESCRIPTION,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="momentum_bias")
    ap.add_argument("--roll-budget-deg", type=float, default=1.5,
                    help="roll error allowed to the constant disturbances (default 1.5 deg)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    from sat_common.parameters import ParameterError
    from sat_controller.onboard import predicted_field_orbital
    from sat_dynamics.parameters import TABLE1_AERO_NM, TABLE1_SOLAR_NM
    from sat_dynamics.plant import build_plant
    from sat_sim.scenario import merged_node_parameters, parse_overrides, resolve_scenario, scenario_path
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        res = resolve_scenario(scenario_path(a.scenario, os.path.join(root, "ros_ws", "scenarios")),
                               parse_overrides(a.set))
    except ParameterError as e:
        print(f"wheel_sizing: error: {e}", file=sys.stderr)
        return 2
    p = merged_node_parameters(res)
    plant = build_plant(p, [0])
    n = float(plant.orbit[0, 1])
    T_orb = plant.orbital_period_s
    J = np.reshape(p["plant.inertia_kg_m2"], (3, 3))
    Ix, Iy, Iz = J[0, 0], J[1, 1], J[2, 2]
    spread = max(max(p["aerodynamic.spread_bound"]), max(p["solar.spread_bound"]))
    T_table = TABLE1_AERO_NM + TABLE1_SOLAR_NM
    T_worst = T_table * (1 + spread)
    h0 = p["bias.momentum_Nms"]
    k_roll = 4 * n * n * (Iy - Iz) + n * h0
    k_yaw = n * n * (Iy - Ix) + n * h0
    budget = math.radians(a.roll_budget_deg)
    h_needed = (T_worst[0] / budget - 4 * n * n * (Iy - Iz)) / n
    t = np.linspace(0.0, T_orb, 721)
    B = predicted_field_orbital(p, t)               # (M, 3) orbital axes
    b_perp = np.hypot(B[:, 0], B[:, 2])
    m_max = p["dipole_limit_Am2"]
    capacity = float(np.trapezoid(m_max * b_perp, t))
    accumulation = float(T_worst[1] * T_orb)
    Is = p["wheels.spin_inertia_kg_m2"]
    out = {
        "orbit_rate_rad_s": n, "orbital_period_s": T_orb,
        "table1_constant_Nm": T_table.tolist(), "worst_with_spread_Nm": T_worst.tolist(),
        "h0_Nms": h0,
        "roll_stiffness_Nm_per_rad": {"gravity_gradient": 4 * n * n * (Iy - Iz), "gyroscopic": n * h0},
        "roll_error_deg_table1": math.degrees(T_table[0] / k_roll),
        "roll_error_deg_worst": math.degrees(T_worst[0] / k_roll),
        "yaw_error_deg_worst": math.degrees(T_worst[2] / k_yaw),
        "h_for_roll_budget_Nms": h_needed, "roll_budget_deg": a.roll_budget_deg,
        "nutation_frequency_rad_s": h0 / math.sqrt(Ix * Iz),
        "nutation_period_s": 2 * math.pi * math.sqrt(Ix * Iz) / h0,
        "pitch_accumulation_per_orbit_Nms": accumulation,
        "dumping_capacity_per_orbit_Nms": capacity,
        "dumping_margin": capacity / accumulation,
        "field_perp_to_pitch_T": {"min": float(b_perp.min()), "mean": float(b_perp.mean()),
                                  "max": float(b_perp.max())},
        "wheel_speed_at_h0_rpm": h0 / Is * 60 / (2 * math.pi),
        "wheel_speed_limit_rpm": p["wheels.max_momentum_Nms"] / Is * 60 / (2 * math.pi),
        "orbits_to_saturate_without_dumping": (p["wheels.max_momentum_Nms"] - h0) / accumulation,
        "spin_up_time_at_max_torque_s": h0 / p["wheels.max_torque_Nm"],
    }
    if a.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"wheel sizing, scenario {a.scenario}: n = {n:.4e} rad/s, orbit {T_orb:.0f} s, "
          f"J = diag({Ix:.3f}, {Iy:.3f}, {Iz:.3f}) kg m^2")
    print("  constant disturbances (Table 1 aero + solar, same signs) [N m]: "
          + ", ".join(f"{x:.2e}" for x in T_table) + f"; with the +{100 * spread:.0f} % spread: "
          + ", ".join(f"{x:.2e}" for x in T_worst))
    print(f"  h0 = {h0:.3f} N m s: roll stiffness 4 n^2 (Iy - Iz) = {4 * n * n * (Iy - Iz):.2e} + n h0 = "
          f"{n * h0:.2e} N m/rad")
    print(f"  steady roll error {out['roll_error_deg_table1']:.2f} deg (Table 1), "
          f"{out['roll_error_deg_worst']:.2f} deg (worst with spread); yaw {out['yaw_error_deg_worst']:.2f} deg")
    print(f"  h for a {a.roll_budget_deg} deg roll budget at the worst torque: {h_needed:.3f} N m s")
    print(f"  nutation: {out['nutation_frequency_rad_s']:.4f} rad/s (period {out['nutation_period_s']:.0f} s)")
    print(f"  pitch: {accumulation:.4f} N m s accumulated per orbit vs dumping capacity "
          f"{capacity:.3f} N m s per orbit ({m_max:.0f} A m^2, |B perp. Y0| mean "
          f"{1e6 * b_perp.mean():.1f} uT, min {1e6 * b_perp.min():.1f} uT): margin x{capacity / accumulation:.0f}; "
          f"undumped, the wheel reaches its limit in {out['orbits_to_saturate_without_dumping']:.1f} orbits")
    print(f"  wheel: {out['wheel_speed_at_h0_rpm']:.0f} rpm at h0, limit {out['wheel_speed_limit_rpm']:.0f} rpm; "
          f"spin-up {out['spin_up_time_at_max_torque_s']:.0f} s at {p['wheels.max_torque_Nm']} N m")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
