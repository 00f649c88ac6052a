"""The planner node's real target (issue 17, item 5): its parameters -> a real-geometry plan on the
simulation's own orbit (no rclpy here).

With ``target_mode: real`` the node plans `real_planner.plan_real_stereo_pair` for the WGS-84
strip ``strip_latitude_deg``, ``strip_longitude_deg``, ``strip_height_m``, ``strip_azimuth_deg``,
``strip_length_km`` on the orbit of the shared ``/**`` parameters the truth flies
(``orbit.source`` tle: SGP4 of ``orbit.tle_line1/2`` -> GCRS; state_vector: ``orbit.state_*`` with
the zonal terms ``orbit.zonal_degree``), with the Earth rotation of ``epoch_utc`` and
``earth.dut1_s`` (`ephemeris.OrbitSource`: the same functions as `sat_dynamics.real_world`'s
providers). Plan time = sim time: t = 0 at ``epoch_utc`` (t0 = 0).

The pass: the pair the scheduler would take for this one target in [``window_start_s``,
``window_end_s``] (0: the run's end, ``run.duration_s`` or ``run.orbits`` periods), by its own
checks (`schedule.acquisition_demand`, `schedule.agility_violation`, as `schedule.plan_schedule`
and `plan_stereo.py --targets` run them): the earliest pass whose pair is feasible, imaged
inside the window (t_n1 >= start, t_k2 <= end; a pair outside it is infeasible) and within the
spacecraft's agility (`agility_limits`: the run's own inertia ``plant.inertia_kg_m2``, the
wheel limits ``wheels.max_torque_Nm`` and ``wheels.max_momentum_Nms`` per wheel applied to each
body axis, and ``max_body_rate_deg_s``); the ephemeris is
sampled over the window and 1200 s beyond its ends (a pair reaches ~10 min from the closest
approach). Errors that no pass can cure (no pass in the window, a strip longer than any pair, a
bad TLE or strip, the Earth not rotating) are `errors.StereoInputError` (the node: one line,
exit 2 at start); passes whose pairs are all infeasible give the first pass's infeasible plan
(logged by the node, as paper mode logs an infeasible plan; the node then publishes an empty
program, so nothing infeasible is flown).

Not modelled by the planner: the state-vector orbit's drag (``orbit.drag``); use tle or no drag.
"""
from __future__ import annotations

import math
from dataclasses import replace

from .access import AccessConstraints
from .ellipsoid import GroundStrip
from .ephemeris import OrbitEphemeris, OrbitSource
from .errors import StereoInputError
from .planner import Feasibility
from .real_planner import RealPlannerOptions, plan_real_stereo_pairs
from .schedule import AgilityLimits, acquisition_demand, agility_violation

__all__ = ["real_run_end_s", "real_orbit_source", "build_real_inputs", "agility_limits",
           "plan_real_target"]

#: Margin of the ephemeris beyond the pass-search window [s]: a pair's images are within
#: ~10 min of the closest approach.
EPHEMERIS_MARGIN_S = 1200.0


def real_orbit_source(p: dict) -> OrbitSource:
    """The truth's orbit as a planner source, from the shared parameters.

    Parameters
    ----------
    p : dict
        Planner parameters (`parameters.STEREO_PLANNER`, with the shared `REAL_ORBIT_PARAMETERS`).

    Returns
    -------
    OrbitSource
        TLE (SGP4 -> GCRS) or state vector (J2..J4) at ``epoch_utc`` with ``earth.dut1_s``.

    Raises
    ------
    StereoInputError
        orbit.source circular (the paper's orbit: use target_mode paper), a malformed TLE.
    """
    kind = p["orbit.source"]
    if kind == "tle":
        return OrbitSource.from_tle(p["orbit.tle_line1"], p["orbit.tle_line2"], p["epoch_utc"],
                                    p["earth.dut1_s"])
    if kind == "state_vector":
        from sat_dynamics.real_world import initial_state_gcrs
        r0, v0 = initial_state_gcrs(p)
        return OrbitSource.from_state_vector(r0, v0, p["epoch_utc"], p["earth.mu_m3_s2"],
                                             p["orbit.zonal_degree"], p["earth.dut1_s"])
    raise StereoInputError(f"target_mode real needs orbit.source tle or state_vector (got {kind!r}; "
                           "the circular orbit is paper B's: target_mode paper)")


def real_run_end_s(p: dict, source: OrbitSource) -> float:
    """The run's end [s]: ``run.duration_s``, or ``run.orbits`` periods of the source's orbit
    (the TLE's mean motion; the state's osculating Kepler period), as the simulation counts them.

    Parameters
    ----------
    p : dict
        Planner parameters.
    source : OrbitSource
        The orbit.

    Returns
    -------
    float
        Sim time of the run's end [s].
    """
    if p["run.duration_s"] > 0.0:
        return float(p["run.duration_s"])
    if source.kind == "tle":
        period = 2.0 * math.pi / (source.tle.satrec.no_kozai / 60.0)
    else:
        from sat_dynamics.real_world import state_vector_period_s
        period = state_vector_period_s(p)
    return float(p["run.orbits"]) * period


def _num(p, name):
    v = p[name]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise StereoInputError(f"{name} must be a finite number (got {v!r})")
    return float(v)


def build_real_inputs(p: dict):
    """The real planner's inputs from the node's parameters (degrees, km at the edge).

    Parameters
    ----------
    p : dict
        Every parameter of `parameters.STEREO_PLANNER` (target_mode real).

    Returns
    -------
    strip : GroundStrip
        The WGS-84 strip.
    ephemeris : OrbitEphemeris
        The truth's orbit sampled over the window +- `EPHEMERIS_MARGIN_S` (not before the epoch
        for a state vector).
    window : (float, float)
        Pass-search window [s after the epoch].
    constraints : AccessConstraints
        Elevation, look angle (``max_look_angle_deg``, 0: none) and Sun constraints.
    options : RealPlannerOptions
        ``slew_step_s``.

    Raises
    ------
    StereoInputError
        One line naming the bad parameter (strip out of range, an empty window, the Earth not
        rotating, the orbit source).
    """
    if not p["earth.rotation"]:
        raise StereoInputError("target_mode real needs earth.rotation true (the WGS-84 target "
                               "turns with the Earth)")
    strip = GroundStrip.from_degrees(_num(p, "strip_latitude_deg"), _num(p, "strip_longitude_deg"),
                                     _num(p, "strip_azimuth_deg"), _num(p, "strip_length_km") * 1e3,
                                     _num(p, "strip_height_m"), str(p["strip_name"]))
    source = real_orbit_source(p)
    a = _num(p, "window_start_s")
    b = _num(p, "window_end_s") or real_run_end_s(p, source)
    if not b > a >= 0.0:
        raise StereoInputError(f"the pass-search window must have 0 <= window_start_s < end "
                               f"(got {a:g} .. {b:g} s)")
    lo = a - EPHEMERIS_MARGIN_S if source.kind == "tle" else max(0.0, a - EPHEMERIS_MARGIN_S)
    eph = OrbitEphemeris(source, lo, b + EPHEMERIS_MARGIN_S)
    look = _num(p, "max_look_angle_deg")
    constraints = AccessConstraints(math.radians(_num(p, "min_elevation_deg")),
                                    math.radians(look) if look > 0 else math.pi / 2,
                                    math.radians(_num(p, "min_sun_elevation_deg")))
    options = RealPlannerOptions(slew_step_s=_num(p, "slew_step_s"))
    return strip, eph, (a, b), constraints, options


def plan_real_target(p: dict, table):
    """The pair the node flies: the first feasible pair of the window, else the first pass's
    (infeasible) plan (module docstring).

    Parameters
    ----------
    p : dict
        Every parameter of `parameters.STEREO_PLANNER` (target_mode real).
    table : RetargetTable
        Retarget capability W (the node's retarget_* parameters).

    Returns
    -------
    RealStereoPlan
        The plan; times in s after ``epoch_utc`` = sim time.

    Raises
    ------
    StereoInputError
        Bad parameters, no pass in the window (`access.NoPassError`), a strip longer than any pair
        (`real_planner.StripTooLongError`).
    """
    strip, eph, (a, b), constraints, options = build_real_inputs(p)
    limits = agility_limits(p)
    plans = []
    for plan in plan_real_stereo_pairs(strip, eph, a, b, table, options, constraints):
        tl = plan.timeline
        if plan.feasibility.feasible and not a <= tl.t_n1_s < tl.t_k2_s <= b:
            plan = replace(plan, feasibility=Feasibility(
                False, f"the pair ({tl.t_n1_s:.1f} .. {tl.t_k2_s:.1f} s) is not inside the window "
                       f"{a:g} .. {b:g} s", plan.feasibility.details))
        elif plan.feasibility.feasible:     # the scheduler's agility check (plan_schedule's)
            reason = agility_violation(*acquisition_demand(plan, limits), limits)
            if reason:
                plan = replace(plan, feasibility=Feasibility(False, reason, plan.feasibility.details))
        if plan.feasibility.feasible:
            return plan
        plans.append(plan)
    return plans[0]


def agility_limits(p: dict) -> AgilityLimits:
    """The scheduler's agility limits from the run's parameters: its inertia, the wheels' torque
    and momentum limits (per wheel, applied to each body axis: exact for orthogonal3,
    conservative for pyramid4) and the body-rate limit.

    Parameters
    ----------
    p : dict
        Every parameter of `parameters.STEREO_PLANNER` (with the shared plant and wheel ones).

    Returns
    -------
    AgilityLimits
        The limits; `errors.StereoInputError` if they are not positive.
    """
    j = [float(x) for x in p["plant.inertia_kg_m2"]]
    return AgilityLimits(max_body_rate_rad_s=math.radians(_num(p, "max_body_rate_deg_s")),
                         max_wheel_torque_n_m=_num(p, "wheels.max_torque_Nm"),
                         max_wheel_momentum_n_m_s=_num(p, "wheels.max_momentum_Nms"),
                         inertia_kg_m2=(tuple(j[0:3]), tuple(j[3:6]), tuple(j[6:9])))
