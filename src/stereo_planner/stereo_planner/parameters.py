"""Parameter schema of the stereo planner node and the conversion of its parameters into the
planner core's inputs (no rclpy here).

The schema (`STEREO_PLANNER`, a `sat_common.parameters.ParameterSchema` like every node's)
checks names, types and the option choices (`planner.OPTION_CHOICES`); the values' meaning and
ranges are checked by the core (`build_inputs`, `PlannerOptions`, `StereoTask`: one-line
`StereoInputError`). Units: degrees, km and s at this edge (the scenario's), SI radians and
metres inside the core. Plan time t = 0 is `ascending_node_time_s` [s of sim time], the instant
the spacecraft's argument of latitude is `start_argument_of_latitude_deg` (B-2).
"""
from __future__ import annotations

import math

from sat_common.parameters import Param, ParameterSchema
from sat_common.shared_parameters import SHARED

from .errors import StereoInputError
from .planner import OPTION_CHOICES, PlannerOptions, StereoTask, plan_stereo_pair
from .retarget import RetargetTable, bang_bang_retarget_table


#: The shared `/**` parameters the planner reads in target_mode real (the simulation's orbit,
#: epoch and run length: plan and truth fly the same orbit).
REAL_ORBIT_PARAMETERS = ("epoch_utc", "earth.rotation", "earth.dut1_s", "earth.mu_m3_s2",
                         "orbit.source", "orbit.tle_line1", "orbit.tle_line2", "orbit.state_form",
                         "orbit.state_gcrs", "orbit.state_elements", "orbit.zonal_degree",
                         "run.duration_s", "run.orbits")
#: The shared parameters of the spacecraft's agility the real target's scheduler checks.
REAL_AGILITY_PARAMETERS = ("plant.inertia_kg_m2", "wheels.max_torque_Nm", "wheels.max_momentum_Nms")
#: Every shared ('/**') parameter the planner node reads.
PLANNER_SHARED_PARAMETERS = REAL_ORBIT_PARAMETERS + REAL_AGILITY_PARAMETERS


def _option(name, description):
    return Param(name, OPTION_CHOICES[name][0], description, choices=OPTION_CHOICES[name])


STEREO_PLANNER = ParameterSchema("stereo_planner", [
    Param("target_latitude_deg", 45.0, "latitude delta_z of the strip (of its centre or its track "
          "point: centre_latitude)", "deg"),
    Param("cross_track_offset_km", 200.0, "cross-track offset of the strip from the ground track", "km"),
    Param("strip_length_km", 550.0, "strip length along track", "km"),
    Param("ascending_node_time_s", 0.0, "sim time of the plan's t = 0 (B-2)", "s"),
    Param("altitude_km", 650.0, "circular orbit altitude", "km"),
    Param("inclination_deg", 98.0, "orbit inclination", "deg"),
    Param("start_argument_of_latitude_deg", 60.0, "argument of latitude at t = 0 (B-2)", "deg"),
    Param("earth_rotation", True, "account for the Earth's rotation under the strip"),
    _option("method", "exact or the paper's printed method"),
    Param("program_step_s", 1.0, "step of the published programme (> 0)", "s"),
    _option("timeline", "ground time base (B-7)"),
    _option("u_mode", "U(t) = u + du t or du t as printed (B-2)"),
    _option("ground_rate", "Z + r or Z in (49)-(51) (B-9)"),
    _option("yaw_sign", "direction of positive yaw (B-10)"),
    _option("yaw_end", "end angle psi_(1,1) or psi_(2,1) (B-14)"),
    _option("ground_speed", "ground speed of the method, the printed (8) or the exact (B-5)"),
    _option("centre_latitude", "what target_latitude_deg is the latitude of (B-16 (c))"),
    _option("retarget_criterion", "feasibility criterion of the retarget (B-16)"),
    Param("require_descending", True, "every line on the descending half of the pass (B-16 (c))"),
    Param("max_roll_deg", 0.0, "roll limit (0: none)", "deg"),
    Param("max_look_angle_deg", 0.0, "look cone of the payload (0: none; B-16 (b))", "deg"),
    Param("slew_step_s", 1.0, "step of the retarget grid (56)", "s"),
    Param("retarget_ref_angle_deg", 70.0, "bang-bang default table: reference retarget angle", "deg"),
    Param("retarget_ref_time_s", 45.0, "bang-bang default table: time of the reference retarget", "s"),
    Param("retarget_table_angles_deg", [0.0], "retarget table angles (one element: the bang-bang "
          "default table)", "deg"),
    Param("retarget_table_times_s", [0.0], "retarget table times (one element: the bang-bang "
          "default table)", "s"),
    # issue 17: a real target (stereo_planner.real_target); paper B's task stays the default
    Param("target_mode", "paper", "paper: paper B's task on the sphere (the parameters above); "
          "real: a WGS-84 strip (strip_*) on the simulation's own orbit and epoch (the shared "
          "orbit.source, epoch_utc, ...)", choices=("paper", "real")),
    Param("strip_name", "target", "target_mode real: the target's name (logs, analysis)"),
    Param("strip_latitude_deg", 45.0, "target_mode real: geodetic latitude of the strip centre", "deg"),
    Param("strip_longitude_deg", 0.0, "target_mode real: longitude of the strip centre", "deg"),
    Param("strip_height_m", 0.0, "target_mode real: ellipsoidal height of the strip", "m"),
    Param("strip_azimuth_deg", 0.0, "target_mode real: direction of the strip at its centre, "
          "clockwise from north (its length: strip_length_km)", "deg"),
    Param("window_start_s", 0.0, "target_mode real: start of the pass search (sim time, t = 0 at "
          "epoch_utc)", "s"),
    Param("window_end_s", 0.0, "target_mode real: end of the pass search (0: the run's end)", "s"),
    Param("min_elevation_deg", 10.0, "target_mode real: least elevation of the spacecraft seen "
          "from the strip", "deg"),
    Param("min_sun_elevation_deg", 10.0, "target_mode real: least Sun elevation at the strip "
          "centre", "deg"),
    Param("program_ramp_s", 10.0, "target_mode real: run-up before the first and run-down after "
          "the last programme point, from rest to the programme's rate (messages.with_rate_ramps)",
          "s"),
    Param("max_body_rate_deg_s", 4.0, "target_mode real: the scheduler's body-rate limit (with the "
          "shared plant.inertia_kg_m2 and wheels.max_torque_Nm / max_momentum_Nms)", "deg/s"),
]).merged(ParameterSchema("/**", [SHARED[n] for n in PLANNER_SHARED_PARAMETERS]))

#: Parameter name -> default (types follow the defaults).
PARAMETERS = STEREO_PLANNER.defaults()


def build_inputs(p: dict):
    """The core's inputs from the planner node's parameters (degrees and km at the edge).

    Parameters
    ----------
    p : dict
        Every parameter of `STEREO_PLANNER` (`PARAMETERS` names and units).

    Returns
    -------
    task : StereoTask
        The imaging task (SI).
    options : PlannerOptions
        Method and reconstruction choices.
    table : RetargetTable
        The agility table W (bang-bang from the reference angle/time when no table is given).
    step_s : float
        Programme step [s].
    t0_s : float
        Sim time of the plan's t = 0 [s] (ascending_node_time_s).

    Raises
    ------
    StereoInputError
        A parameter is not a finite number or out of range (one line naming it).
    """
    def num(name):
        v = p[name]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise StereoInputError(f"{name} must be a number (got {v!r})")
        v = float(v)
        if not math.isfinite(v):
            raise StereoInputError(f"{name} must be finite (got {v!r})")
        return v

    task = StereoTask(altitude_m=num("altitude_km") * 1e3,
                      inclination_rad=math.radians(num("inclination_deg")),
                      start_arg_lat_rad=math.radians(num("start_argument_of_latitude_deg")),
                      latitude_rad=math.radians(num("target_latitude_deg")),
                      offset_m=num("cross_track_offset_km") * 1e3,
                      length_m=num("strip_length_km") * 1e3,
                      earth_rotation=bool(p["earth_rotation"]))
    max_roll = num("max_roll_deg")
    max_look = num("max_look_angle_deg")
    options = PlannerOptions(method=p["method"], timeline=p["timeline"], u_mode=p["u_mode"],
                             ground_rate=p["ground_rate"], yaw_sign=p["yaw_sign"],
                             yaw_end=p["yaw_end"], ground_speed=p["ground_speed"],
                             centre_latitude=p["centre_latitude"],
                             retarget_criterion=p["retarget_criterion"],
                             require_descending=bool(p["require_descending"]),
                             max_roll_rad=math.radians(max_roll) if max_roll > 0 else math.inf,
                             max_look_angle_rad=math.radians(max_look) if max_look > 0 else math.inf,
                             slew_step_s=num("slew_step_s"))
    angles = list(p["retarget_table_angles_deg"])
    times = list(p["retarget_table_times_s"])
    if len(angles) <= 1 and len(times) <= 1:
        table = bang_bang_retarget_table(math.radians(num("retarget_ref_angle_deg")),
                                         num("retarget_ref_time_s"))
    else:
        table = RetargetTable(tuple(math.radians(a) for a in angles), tuple(times))
    step = num("program_step_s")
    if step <= 0.0:
        raise StereoInputError(f"program_step_s must be > 0 s (got {step!r})")
    return task, options, table, step, num("ascending_node_time_s")


def plan_with_inputs(p: dict, inputs):
    """(plan, program step [s], t0 [s]) of the node's parameters and their `build_inputs`: paper
    B's pair (`planner.plan_stereo_pair`) or, with ``target_mode: real``, the real target's
    (`real_target.plan_real_target`, t0 = 0: plan time = sim time after ``epoch_utc``).

    Parameters
    ----------
    p : dict
        Every parameter of `STEREO_PLANNER`.
    inputs : tuple
        `build_inputs(p)`.

    Returns
    -------
    plan : StereoPlan or RealStereoPlan
        The plan.
    step_s : float
        Programme step [s].
    t0_s : float
        Sim time of the plan's t = 0 [s].

    Raises
    ------
    StereoInputError
        target_mode real: bad strip or orbit parameters, no pass in the window, a strip too long.
    """
    task, options, table, step, t0 = inputs
    if p["target_mode"] == "real":
        from .real_target import plan_real_target
        return plan_real_target(p, table), step, 0.0
    return plan_stereo_pair(task, options, table), step, t0


def plan_from_parameters(params: dict):
    """(plan, program step [s], t0 [s]) of the planner node's parameters: `params` over the
    defaults (names the planner does not know are ignored), as the node plans them
    (`plan_with_inputs`).

    Parameters
    ----------
    params : dict
        Planner parameters (a scenario's planner section); missing ones take the defaults.

    Returns
    -------
    plan : StereoPlan or RealStereoPlan
        The plan (`planner.plan_stereo_pair`, or `real_target.plan_real_target` in target_mode
        real).
    step_s : float
        Programme step [s].
    t0_s : float
        Sim time of the plan's t = 0 [s].
    """
    p = dict(PARAMETERS)
    p.update({k: v for k, v in params.items() if k in PARAMETERS})
    return plan_with_inputs(p, build_inputs(p))
