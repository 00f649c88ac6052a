"""Text table of a plan (degrees and km at this edge)."""
from __future__ import annotations

import math

import numpy as np

__all__ = ["plan_table"]


def plan_table(plan) -> str:
    """Human-readable table of a plan: task, timeline, per-image angles, slew accelerations, verdict.

    Parameters
    ----------
    plan : StereoPlan
        The plan.

    Returns
    -------
    str
        The table (degrees, km, seconds).
    """
    t = plan.task
    lines = [
        f"stereo pair plan (paper B), method '{plan.options.method}'",
        f"  orbit h = {t.altitude_m / 1e3:.1f} km, i = {math.degrees(t.inclination_rad):.2f} deg, "
        f"u(t=0) = {math.degrees(t.start_arg_lat_rad):.2f} deg, Earth rotation "
        f"{'on' if t.earth_rotation else 'off'}",
        f"  strip: latitude {math.degrees(t.latitude_rad):.3f} deg, offset p = {t.offset_m / 1e3:.1f} km"
        f" ({'left' if t.offset_m >= 0 else 'right'}), length L_u = {t.length_m / 1e3:.1f} km",
        f"  feasible: {'yes' if plan.feasibility.feasible else 'NO - ' + plan.feasibility.reason}",
    ]
    tl = plan.timeline
    if tl is None:
        return "\n".join(lines)
    lines += [
        f"  look angle x (root of (11)) {math.degrees(tl.look_angle_rad):9.4f} deg, "
        f"nadir roll P (12) {math.degrees(tl.nadir_roll_rad):8.4f} deg",
        f"  ground speed {tl.ground_speed_m_s:9.2f} m/s, {tl.n_lines} lines of 100 m, "
        f"line interval {tl.line_interval_s * 1e3:.3f} ms",
        "  timeline [s from t = 0]:",
        f"    t_z  {tl.t_z_s:10.3f}   t_n1 {tl.t_n1_s:10.3f}   t_k1 {tl.t_k1_s:10.3f}",
        f"    t_n2 {tl.t_n2_s:10.3f}   t_k2 {tl.t_k2_s:10.3f}",
        f"    image {tl.image_duration_s:8.3f} s   slew T_2 {tl.slew_duration_s:8.3f} s   "
        f"total {tl.total_s:8.3f} s",
        "  programmed angles [deg]      pitch      roll       yaw",
    ]
    for j, im in enumerate(plan.images):
        a = np.degrees(im.angles_rad)
        lines.append(f"    image {j + 1} line 1      " + " ".join(f"{v:9.4f}" for v in a[0]))
        lines.append(f"    image {j + 1} line m      " + " ".join(f"{v:9.4f}" for v in a[-1]))
    lv = np.degrees(plan.slew.accel_levels_rad_s2)
    lines.append("  slew accelerations [deg/s^2]")
    lines.append("    first half             " + " ".join(f"{v:9.5f}" for v in lv[0]))
    lines.append("    second half            " + " ".join(f"{v:9.5f}" for v in lv[1]))
    return "\n".join(lines)
