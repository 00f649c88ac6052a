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


def program_to_msg(plan: StereoPlan, step_s: float, t0_s: float):
    """/stereo/program of a plan: its whole-pass programme as a MultiDOFJointTrajectory.

    The programme (`StereoPlan.program`, one point per `step_s` over [t_n1, t_k2]) in the body
    quaternion, rate and acceleration relative to the orbital frame (`stereo_planner.attitude`),
    encoded by the one codec of the topic (`sat_common.codecs.stereo_program_msg`).

    Parameters
    ----------
    plan : StereoPlan
        The planner's result (`planner.plan_stereo_pair`).
    step_s : float
        Spacing of the programme's points [s] (`program_step_s`).
    t0_s : float
        Sim time of the plan's t = 0 [s] (`ascending_node_time_s`), the header stamp.

    Returns
    -------
    trajectory_msgs/MultiDOFJointTrajectory
        The message; no points when the plan has no timeline (infeasible).
    """
    if plan.timeline is None:
        return stereo_program_msg(t0_s, np.zeros(0), np.zeros((0, 4)), np.zeros((0, 3)),
                                  np.zeros((0, 3)))
    prog = plan.program(step_s)
    q = body_quaternion(prog.angles_rad)
    w = body_rate(prog.angles_rad, prog.rates_rad_s)
    dw = body_acceleration(prog.angles_rad, prog.rates_rad_s, prog.accels_rad_s2)
    return stereo_program_msg(t0_s, prog.t_s, q, w, dw)


def timeline_to_json(plan: StereoPlan, t0_s: float) -> str:
    """/stereo/timeline text: the timeline in sim seconds, feasibility, method and options.

    Parameters
    ----------
    plan : StereoPlan
        The planner's result.
    t0_s : float
        Sim time of the plan's t = 0 [s], added to the plan's times.

    Returns
    -------
    str
        JSON: t_n1, t_k1, t_n2, t_k2 [s] (None when infeasible), slew_duration_s,
        total_time_s, image_duration_s, look_angle_deg, n_lines, feasible, reason, method,
        options, ascending_node_time_s.
    """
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
