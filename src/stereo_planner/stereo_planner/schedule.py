"""A conflict-free schedule of stereo pairs for a list of strips over a time window (issue 17,
item 3, a first version).

For every strip: its passes in the window (`access.find_passes`, one orbit scan shared by all
strips), a pair planned on each (`real_planner.plan_real_stereo_pair`), the feasible ones checked
against the spacecraft's agility (:class:`AgilityLimits`):

* body rate: the largest inertial body rate of the programme (rate relative to the orbital frame,
  `attitude.body_rate`, plus the orbital frame's own rate) <= ``max_body_rate_rad_s``;
* wheels (three orthogonal wheels along the body axes): the spacecraft starts the acquisition from
  orbital hold with the wheels at rest, so the total angular momentum is the hold's ``J n Y0``,
  constant in inertial space (no external torque, no dumping during the pair); the wheels hold
  ``h_w = R_BI H - J w`` and apply ``-(J w' + w x (J w + h_w))`` (`sat_dynamics.wheels.wheel_demand`,
  shared with `sat_sim.stereo_analysis.program_demand`, here on the plan instead of a flown trajectory); each
  component <= the wheel's momentum and torque limit.

Selection: the candidates in order of their end time t_k2 (earliest end first, optimal for
interval scheduling without transitions), each strip at most once; a candidate is taken when it
starts after the last taken one ends plus the rest-to-rest retarget time W of the eigen-axis
rotation between the two attitudes (inertial; beyond the table's largest angle q_max, k slews of
angle / k), plus ``min_gap_s``. What is not scheduled is
reported with the reason. Not modelled yet: momentum dumping between acquisitions, wheel limits
during the transitions.

Tri-stereo (``mode``): "pair" (default, the above), "triplet" (a tri-stereo triplet per pass,
`tri_stereo.plan_real_stereo_triplet`, its whole programme checked by :func:`acquisition_demand`
like a pair's; a pass whose triplet is infeasible or beyond the limits gives no candidate, the
reason is reported), "prefer_triplet" (the triplet where it is feasible and within the limits,
else the pair of the same pass, the acquisition's ``note`` saying why the triplet was not taken).
The transitions are checked between the last image of one acquisition and the first of the next
whatever their kind.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from sat_dynamics.wheels import wheel_demand

from .access import AccessConstraints, find_passes, pass_search_samples
from .attitude import body_rate
from .errors import StereoInputError
from .real_planner import RealPlannerOptions, StripTooLongError, plan_real_stereo_pair
from .retarget import RetargetTable, bang_bang_retarget_table
from .tri_stereo import plan_real_stereo_triplet

__all__ = ["AgilityLimits", "Acquisition", "Schedule", "plan_schedule", "acquisition_demand", "agility_violation",
           "UNSCHEDULED_KINDS", "ACQUISITION_MODES"]

#: What the schedule plans per pass (module docstring).
ACQUISITION_MODES = ("pair", "triplet", "prefer_triplet")

#: Why a strip was left out: no pass meets the access constraints; the strip is longer than any
#: stereo pair of the orbit (`StripTooLongError`); no pass gives a feasible plan (the plan's
#: verdict); the pairs exceed the body rate or the wheels' momentum or torque; a feasible pair
#: conflicts in time with an acquisition taken earlier.
UNSCHEDULED_KINDS = ("no_pass", "strip_too_long", "infeasible", "actuator_limit", "conflict")

#: paper A's nominal inertia [A, sec. 10.2] (`plant.inertia_kg_m2`), kg m^2
DEFAULT_INERTIA_KG_M2 = ((14.151, 0.0, 0.0), (0.0, 15.200, 0.0), (0.0, 0.0, 12.454))


@dataclass(frozen=True)
class AgilityLimits:
    """Agility of the spacecraft. Defaults: paper A's inertia, the stereo scenario's wheels
    (orthogonal, 0.1 N m and 1.5 N m s each, docs/stereo_closed_loop.md), a 4 deg/s body rate.

    Parameters
    ----------
    max_body_rate_rad_s : float, optional
        Largest inertial body rate [rad/s], > 0.
    max_wheel_torque_n_m : float, optional
        Torque limit of each wheel [N m], > 0.
    max_wheel_momentum_n_m_s : float, optional
        Momentum limit of each wheel [N m s], > 0.
    inertia_kg_m2 : array_like, shape (3, 3), optional
        Spacecraft inertia [kg m^2], symmetric positive definite.
    min_gap_s : float, optional
        Rest added to the retarget time between two acquisitions [s], >= 0.
    """

    max_body_rate_rad_s: float = math.radians(4.0)
    max_wheel_torque_n_m: float = 0.1
    max_wheel_momentum_n_m_s: float = 1.5
    inertia_kg_m2: tuple = DEFAULT_INERTIA_KG_M2
    min_gap_s: float = 10.0

    def __post_init__(self):
        for name in ("max_body_rate_rad_s", "max_wheel_torque_n_m", "max_wheel_momentum_n_m_s"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0.0):
                raise StereoInputError(f"{name} must be > 0 (got {getattr(self, name)!r})")
        j = np.asarray(self.inertia_kg_m2, dtype=float)
        if j.shape != (3, 3) or not np.allclose(j, j.T) or np.any(np.linalg.eigvalsh(j) <= 0.0):
            raise StereoInputError("inertia_kg_m2 must be a symmetric positive definite 3 x 3 matrix")
        if not (math.isfinite(self.min_gap_s) and self.min_gap_s >= 0.0):
            raise StereoInputError(f"min_gap_s must be >= 0 s (got {self.min_gap_s!r})")


@dataclass(frozen=True, eq=False)
class Acquisition:
    """A scheduled pair: the strip's index in the input list, its plan and its demand peaks.

    Parameters
    ----------
    index : int
        The strip's index in the input list.
    plan : RealStereoPlan
        The pair's plan.
    peak_body_rate_rad_s : float
        Largest inertial body rate of the programme [rad/s].
    peak_wheel_momentum_n_m_s : float
        Largest wheel component of momentum [N m s].
    peak_wheel_torque_n_m : float
        Largest wheel component of torque [N m].
    note : str, optional
        Under ``mode="prefer_triplet"``, why a pair was taken instead of the triplet.
    """

    index: int
    plan: object
    peak_body_rate_rad_s: float
    peak_wheel_momentum_n_m_s: float
    peak_wheel_torque_n_m: float
    note: str = ""

    @property
    def kind(self) -> str:
        """"pair" or "triplet"."""
        return "triplet" if getattr(self.plan, "n_views", 2) == 3 else "pair"


@dataclass(frozen=True, eq=False)
class Schedule:
    """Scheduled acquisitions in time order and the strips left out, ``(index, name, reason)``.

    Parameters
    ----------
    acquisitions : list of Acquisition
        The scheduled pairs in time order.
    unscheduled : list of (int, str, str), optional
        The strips left out: index, name, reason.
    kinds : dict, optional
        The index of each strip left out -> one of :data:`UNSCHEDULED_KINDS`.
    """

    acquisitions: list
    unscheduled: list = field(default_factory=list)
    kinds: dict = field(default_factory=dict)


def acquisition_demand(plan, limits: AgilityLimits, step_s: float = 1.0):
    """Peak body rate, wheel momentum and torque of a pair's programme (module docstring).

    Parameters
    ----------
    plan : RealStereoPlan or RealTripletPlan
        A plan with a timeline (its whole programme: both or all three images and retargets).
    limits : AgilityLimits
        Inertia used.
    step_s : float, optional
        Sample step of the programme [s].

    Returns
    -------
    rate_rad_s, momentum_n_m_s, torque_n_m : float
        Largest inertial body rate, and largest wheel component of momentum and torque.
    """
    prog = plan.program(step_s)
    t = prog.t_s
    j = np.asarray(limits.inertia_kg_m2, dtype=float)
    r, v = plan.ephemeris.state_gcrs(t)
    z0 = r / np.linalg.norm(r, axis=1, keepdims=True)
    h = np.cross(r, v)
    y0 = h / np.linalg.norm(h, axis=1, keepdims=True)
    x0 = np.cross(y0, z0)
    n = np.linalg.norm(h, axis=1) / np.sum(r * r, axis=1)            # orbital frame rate
    r_io = np.stack([x0, y0, z0], -1)                                 # orbital -> GCRS
    r_ob = Rotation.from_euler("YXZ", prog.angles_rad).as_matrix()   # body -> orbital
    r_ib = r_io @ r_ob
    w = body_rate(prog.angles_rad, prog.rates_rad_s) + r_ob[:, 1, :] * n[:, None]
    hold = r_io[0] @ (j @ np.array([0.0, n[0], 0.0]))                # hold momentum, GCRS
    h_w, tau = wheel_demand(r_ib, w, j, hold, t)
    return (float(np.max(np.linalg.norm(w, axis=1))), float(np.max(np.abs(h_w))),
            float(np.max(np.abs(tau))))


def agility_violation(rate, mom, tq, limits):
    """The first agility limit a programme's peaks exceed, as one line ("" within the limits).

    Parameters
    ----------
    rate, mom, tq : float
        The programme's peaks (`acquisition_demand`): body rate [rad/s], wheel momentum
        [N m s] and wheel torque [N m].
    limits : AgilityLimits
        The limits.

    Returns
    -------
    str
        The reason, or "" within every limit.
    """
    if rate > limits.max_body_rate_rad_s:
        return (f"body rate {math.degrees(rate):.2f} deg/s > "
                f"{math.degrees(limits.max_body_rate_rad_s):.2f} deg/s")
    if mom > limits.max_wheel_momentum_n_m_s:
        return f"wheel momentum {mom:.3f} N m s > {limits.max_wheel_momentum_n_m_s:g} N m s"
    if tq > limits.max_wheel_torque_n_m:
        return f"wheel torque {tq:.4f} N m > {limits.max_wheel_torque_n_m:g} N m"
    return ""


def _t_end(plan):
    """End of an acquisition (its last image's last line) [s after the epoch]."""
    return plan.images[-1].t_s[-1]


def _transition_s(table, q_from, q_to):
    """Rest-to-rest retarget time of the eigen-axis rotation between two inertial attitudes:
    W(angle), or k W(angle / k) in k = ceil(angle / q_max) equal slews beyond the table."""
    ang = float((Rotation.from_quat(q_from).inv() * Rotation.from_quat(q_to)).magnitude())
    k = max(1, math.ceil(ang / table.max_angle_rad - 1e-12))
    return k * float(table(ang / k))


def plan_schedule(strips, ephemeris, t_start_s=None, t_end_s=None,
                  table: RetargetTable | None = None, options: RealPlannerOptions | None = None,
                  constraints: AccessConstraints | None = None,
                  limits: AgilityLimits | None = None, mode: str = "pair") -> Schedule:
    """Schedule stereo pairs (or tri-stereo triplets) of a list of strips (module docstring).

    Parameters
    ----------
    strips : sequence of GroundStrip
        The targets.
    ephemeris : OrbitEphemeris
        Orbit and epoch over the window (and ~20 min beyond its ends for the pairs).
    t_start_s, t_end_s : float, optional
        Window [s after the epoch]; default the ephemeris window.
    table : RetargetTable, optional
        Retarget capability W (pairs and transitions).
    options : RealPlannerOptions, optional
    constraints : AccessConstraints, optional
    limits : AgilityLimits, optional
    mode : {"pair", "triplet", "prefer_triplet"}, optional
        What is planned per pass (module docstring).

    Returns
    -------
    Schedule
        Acquisitions in time order and the strips left out with the reason.
    """
    table = bang_bang_retarget_table() if table is None else table
    constraints = AccessConstraints() if constraints is None else constraints
    options = RealPlannerOptions() if options is None else options
    limits = AgilityLimits() if limits is None else limits
    if mode not in ACQUISITION_MODES:
        raise StereoInputError(f"mode must be one of {', '.join(ACQUISITION_MODES)} (got {mode!r})")
    samples = pass_search_samples(ephemeris, t_start_s, t_end_s)
    candidates, why, kind = [], {}, {}
    for k, strip in enumerate(strips):
        lat, lon = strip.line_geodetic(options.earth_model)
        g = strip.line_centres_ecef(options.earth_model, (lat, lon))
        centre = g[g.shape[0] // 2]
        passes = find_passes(ephemeris, centre, strip.latitude_rad, strip.longitude_rad,
                             constraints, raise_if_none=False, samples=samples)
        if not passes:
            why[k], kind[k] = "no pass in the window meets the access constraints", "no_pass"
            continue
        reasons, kind[k] = [], "infeasible"
        for p in passes:
            note = ""
            if mode != "pair":
                try:
                    tri = plan_real_stereo_triplet(strip, ephemeris, p, table, options, constraints)
                except StripTooLongError as exc:
                    reasons, kind[k] = [str(exc)], "strip_too_long"
                    break
                if tri.feasibility.feasible:
                    rate, mom, tq = acquisition_demand(tri, limits)
                    tri_reason = agility_violation(rate, mom, tq, limits)
                    if not tri_reason:
                        candidates.append(Acquisition(k, tri, rate, mom, tq))
                        continue
                    if mode == "triplet":
                        kind[k] = "actuator_limit"
                else:
                    tri_reason = tri.feasibility.reason
                if mode == "triplet":
                    reasons.append(f"triplet: {tri_reason}")
                    continue
                note = f"triplet not feasible ({tri_reason}): a pair instead"
            try:
                plan = plan_real_stereo_pair(strip, ephemeris, p, table, options, constraints)
            except StripTooLongError as exc:
                reasons, kind[k] = [str(exc)], "strip_too_long"
                break
            if not plan.feasibility.feasible:
                reasons.append(f"triplet: {tri_reason}; pair: {plan.feasibility.reason}" if note
                               else plan.feasibility.reason)
                continue
            rate, mom, tq = acquisition_demand(plan, limits)
            reason = agility_violation(rate, mom, tq, limits)
            if reason:
                kind[k] = "actuator_limit"
                reasons.append(f"triplet: {tri_reason}; pair: {reason}" if note else reason)
            else:
                candidates.append(Acquisition(k, plan, rate, mom, tq, note))
        why[k] = "; ".join(dict.fromkeys(reasons)) or "no feasible pass"
    taken, done = [], set()
    for c in sorted(candidates, key=lambda a: _t_end(a.plan)):
        if c.index in done:
            continue
        if taken:
            last = taken[-1].plan
            need = _transition_s(table, last.images[-1].q_body_to_gcrs[-1],
                                 c.plan.images[0].q_body_to_gcrs[0]) + limits.min_gap_s
            have = c.plan.timeline.t_n1_s - _t_end(last)
            if have < need:
                why[c.index] = (f"conflicts with {last.strip.name!r}: needs {need:.1f} s to "
                                f"retarget, has {have:.1f} s")
                kind[c.index] = "conflict"
                continue
        taken.append(c)
        done.add(c.index)
    left = [(k, strips[k].name, why.get(k, "not scheduled")) for k in range(len(strips))
            if k not in done]
    return Schedule(taken, left, {k: kind.get(k, "infeasible") for k, _, _ in left})
