"""Messages of the stereo planner's topics (the wire format of the contract's /stereo/program and
/stereo/timeline, sat_common.interface), from a plan of the core; used by the planner node and
by the in-process driver, which hands a tracking controller the same messages. The program's
wire format is the codec pair `sat_common.codecs.stereo_program_msg` / `stereo_program_arrays`
(the controllers decode with the latter).

* ``/stereo/program`` (trajectory_msgs/MultiDOFJointTrajectory): header.stamp = sim time of the
  plan's t = 0 (``ascending_node_time_s``), frame_id "orbital", joint "body"; one point per
  ``program_step_s`` over [t_n1, t_k2]: rotation = attitude of the body relative to the orbital
  frame (maps body vectors to orbital vectors, x, y, z, w), velocities/accelerations angular =
  body rate/acceleration relative to the orbital frame in body axes; time_from_start relative to
  header.stamp.
* ``/stereo/timeline`` (std_msgs/String, JSON): t_n1, t_k1, t_n2, t_k2 in sim seconds, slew
  duration, total time, feasibility and reason, method and options.
"""
from __future__ import annotations

import json
import math

import numpy as np

from sat_common.codecs import stereo_program_msg

from .attitude import body_acceleration, body_quaternion, body_rate
from .planner import StereoPlan
from .real_planner import RealStereoPlan


def program_to_msg(plan: StereoPlan, step_s: float, t0_s: float):
    """/stereo/program of a plan: its whole-pass programme as a MultiDOFJointTrajectory.

    The programme (`StereoPlan.program`, one point per `step_s` over [t_n1, t_k2]) in the body
    quaternion, rate and acceleration relative to the orbital frame (`stereo_planner.attitude`),
    encoded by the one codec of the topic (`sat_common.codecs.stereo_program_msg`).

    Parameters
    ----------
    plan : StereoPlan or RealStereoPlan or None
        The planner's result (`planner.plan_stereo_pair`, `real_planner.plan_real_stereo_pair`:
        both give angles relative to the orbital frame); None: an empty programme.
    step_s : float
        Spacing of the programme's points [s] (`program_step_s`).
    t0_s : float
        Sim time of the plan's t = 0 [s] (`ascending_node_time_s`), the header stamp.

    Returns
    -------
    trajectory_msgs/MultiDOFJointTrajectory
        The message; no points when the plan has no timeline (infeasible).
    """
    if plan is None or plan.timeline is None:
        return stereo_program_msg(t0_s, np.zeros(0), np.zeros((0, 4)), np.zeros((0, 3)),
                                  np.zeros((0, 3)))
    return stereo_program_msg(t0_s, *program_points(plan, step_s))


def program_points(plan, step_s: float):
    """The programme's points: times [s of plan time], body -> orbital quaternions (x, y, z, w),
    body rates [rad/s] and accelerations [rad/s^2] relative to the orbital frame, body axes
    (`StereoPlan.program` at `step_s` through `stereo_planner.attitude`).

    Parameters
    ----------
    plan : StereoPlan or RealStereoPlan
        A plan with a timeline.
    step_s : float
        Spacing of the points [s].

    Returns
    -------
    t_s, q_xyzw, w_rad_s, dw_rad_s2 : ndarray
        Shapes (K,), (K, 4), (K, 3), (K, 3).
    """
    prog = plan.program(step_s)
    q = body_quaternion(prog.angles_rad)
    w = body_rate(prog.angles_rad, prog.rates_rad_s)
    dw = body_acceleration(prog.angles_rad, prog.rates_rad_s, prog.accels_rad_s2)
    return prog.t_s, q, w, dw


def with_rate_ramps(t_s, q_xyzw, w_rad_s, dw_rad_s2, ramp_s: float, step_s: float):
    """A programme extended by a run-up before its first point and a run-down after its last:
    constant angular acceleration about the first (last) point's rate axis, from rest relative to
    the orbital frame to that rate in `ramp_s` (and back). With the controller's rest-to-rest
    lead-in into the first point, a programme whose first rate is not zero (a real target's
    lines sweep the look across the track at ~0.5 deg/s) would otherwise start with a rate step,
    which the loop answers with a transient of ~rate / bandwidth in the first image.

    Before the first point (tau = t - t_1 in [-ramp_s, 0]):
    q(tau) = q_1 exp(w_1 (tau + tau^2 / (2 ramp_s))), rate w_1 (1 + tau / ramp_s), acceleration
    w_1 / ramp_s (a rotation about a fixed body axis: the body rate is the rotation angle's rate
    along it); after the last point symmetrically with the signs of a deceleration. The points are
    `step_s` apart (ramp_s rounded up to whole steps), so the programme's ends stay on its grid.

    Parameters
    ----------
    t_s : ndarray, shape (K,)
        Times [s].
    q_xyzw : ndarray, shape (K, 4)
        Body -> orbital attitudes.
    w_rad_s, dw_rad_s2 : ndarray, shape (K, 3)
        Body rates [rad/s] and accelerations [rad/s^2] relative to the orbital frame, body axes.
    ramp_s : float
        Run-up and run-down duration [s] (<= 0: unchanged).
    step_s : float
        Spacing of the added points [s].

    Returns
    -------
    t_s, q_xyzw, w_rad_s, dw_rad_s2 : ndarray
        The extended programme.
    """
    if ramp_s <= 0.0:
        return t_s, q_xyzw, w_rad_s, dw_rad_s2
    from scipy.spatial.transform import Rotation
    n = int(math.ceil(ramp_s / step_s - 1e-9))
    tr = n * step_s
    tau = -step_s * np.arange(n, 0, -1)                      # -tr .. -step, before the first point
    parts = []
    for k, taus, sign in ((0, tau, 1.0), (-1, -tau[::-1], -1.0)):
        w = w_rad_s[k]
        ang = taus + sign * taus * taus / (2.0 * tr)
        rate = 1.0 + sign * taus / tr
        q = (Rotation.from_quat(q_xyzw[k]) * Rotation.from_rotvec(ang[:, None] * w)).as_quat()
        parts.append((t_s[k] + taus, q, rate[:, None] * w, np.tile(sign * w / tr, (n, 1))))
    (ta, qa, wa, da), (tb, qb, wb, db) = parts
    return (np.concatenate([ta, t_s, tb]), np.concatenate([qa, q_xyzw, qb]),
            np.concatenate([wa, w_rad_s, wb]), np.concatenate([da, dw_rad_s2, db]))


def published_program_msg(plan, step_s: float, t0_s: float, ramp_s: float = 0.0):
    """The /stereo/program a plan is published as (node and in-process driver alike):
    `program_to_msg` for paper B's plans (their programme whenever they have a timeline, as
    before); a real target's feasible plan with the run-up and run-down of `with_rate_ramps`
    (`ramp_s`, the node's ``program_ramp_s``), an infeasible one as an empty programme (nothing
    infeasible is flown).

    Parameters
    ----------
    plan : StereoPlan or RealStereoPlan
        The plan.
    step_s : float
        Spacing of the programme's points [s].
    t0_s : float
        Sim time of the plan's t = 0 [s].
    ramp_s : float, optional
        Run-up / run-down of a real target's programme [s].

    Returns
    -------
    trajectory_msgs/MultiDOFJointTrajectory
        The message.
    """
    if not isinstance(plan, RealStereoPlan):
        return program_to_msg(plan, step_s, t0_s)
    if not plan.feasibility.feasible:
        return program_to_msg(None, step_s, t0_s)
    return stereo_program_msg(t0_s, *with_rate_ramps(*program_points(plan, step_s), ramp_s, step_s))


def timeline_to_json(plan: StereoPlan, t0_s: float) -> str:
    """/stereo/timeline text: the timeline in sim seconds, feasibility, method and options.

    Parameters
    ----------
    plan : StereoPlan or RealStereoPlan
        The planner's result (a real plan: `real_timeline_to_json`).
    t0_s : float
        Sim time of the plan's t = 0 [s], added to the plan's times.

    Returns
    -------
    str
        JSON: t_n1, t_k1, t_n2, t_k2 [s] (None when infeasible), slew_duration_s,
        total_time_s, image_duration_s, look_angle_deg, n_lines, feasible, reason, method,
        options, ascending_node_time_s.
    """
    if isinstance(plan, RealStereoPlan):
        return real_timeline_to_json(plan, t0_s)
    tl = plan.timeline
    out = {"feasible": plan.feasibility.feasible, "reason": plan.feasibility.reason,
           "method": plan.options.method, "options": plan.options.to_dict(),
           "ascending_node_time_s": t0_s}
    keys = ("t_n1", "t_k1", "t_n2", "t_k2")
    if tl is None:
        out.update({k: None for k in keys})
        out.update(slew_duration_s=None, total_time_s=None, image_duration_s=None)
    else:
        out.update({k: t0_s + getattr(tl, k + "_s") for k in keys})
        out.update(slew_duration_s=tl.slew_duration_s, total_time_s=tl.total_s,
                   image_duration_s=tl.image_duration_s,
                   look_angle_deg=math.degrees(tl.look_angle_rad), n_lines=tl.n_lines)
    return json.dumps(out)


def real_timeline_to_json(plan: RealStereoPlan, t0_s: float) -> str:
    """/stereo/timeline text of a real-target plan: the paper plan's keys that the controller and
    the analysis read (t_n1 .. t_k2 in sim seconds, slew, feasibility) and the real plan's
    summary (`RealStereoPlan.summary`: strip, epoch, pass, Sun, UTC times).

    Parameters
    ----------
    plan : RealStereoPlan
        The real planner's result.
    t0_s : float
        Sim time of the plan's t = 0 [s] (0: the epoch).

    Returns
    -------
    str
        JSON: t_n1, t_k1, t_n2, t_k2 [s] (None when infeasible), slew_duration_s, total_time_s,
        image_duration_s, n_lines, feasible, reason, target_mode "real", ascending_node_time_s
        (= t0_s) and summary.
    """
    tl = plan.timeline
    out = {"feasible": plan.feasibility.feasible, "reason": plan.feasibility.reason,
           "target_mode": "real", "ascending_node_time_s": t0_s, "summary": plan.summary()}
    keys = ("t_n1", "t_k1", "t_n2", "t_k2")
    if tl is None or not plan.feasibility.feasible:
        out.update({k: None for k in keys})
        out.update(slew_duration_s=None, total_time_s=None, image_duration_s=None)
    else:
        out.update({k: t0_s + getattr(tl, k + "_s") for k in keys})
        out.update(slew_duration_s=tl.slew_duration_s, total_time_s=tl.total_s,
                   image_duration_s=tl.image_duration_s, n_lines=tl.n_lines)
    return json.dumps(out)


def timeline_to_msg(plan: StereoPlan, t0_s: float):
    """/stereo/timeline message (std_msgs/String) of a plan.

    Parameters
    ----------
    plan : StereoPlan
        The planner's result.
    t0_s : float
        Sim time of the plan's t = 0 [s].

    Returns
    -------
    std_msgs/String
        data = `timeline_to_json(plan, t0_s)`.
    """
    from std_msgs.msg import String
    return String(data=timeline_to_json(plan, t0_s))
