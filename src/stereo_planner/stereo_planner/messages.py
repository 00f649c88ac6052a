"""Messages of the stereo planner's topics (the wire format of the contract's /stereo/program and
/stereo/timeline, sat_common.interface), from a plan of the core; used by the planner node and
by the in-process driver, which hands a tracking controller the same messages.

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

from .attitude import body_acceleration, body_quaternion, body_rate
from .planner import StereoPlan


def _sec_nanosec(t_s: float):
    """(whole seconds, nanoseconds in [0, 1e9)) of t_s [s], the ns rounded to nearest."""
    sec = math.floor(t_s)
    ns = int(round((t_s - sec) * 1e9))
    if ns >= 1_000_000_000:
        sec, ns = sec + 1, ns - 1_000_000_000
    return int(sec), ns


def _time_msg(t_s: float):
    from builtin_interfaces.msg import Time
    sec, ns = _sec_nanosec(t_s)
    return Time(sec=sec, nanosec=ns)


def _duration_msg(t_s: float):
    from builtin_interfaces.msg import Duration
    sec, ns = _sec_nanosec(t_s)
    return Duration(sec=sec, nanosec=ns)


def program_to_msg(plan: StereoPlan, step_s: float, t0_s: float):
    """MultiDOFJointTrajectory of the whole-pass programme (empty points if no timeline)."""
    from geometry_msgs.msg import Quaternion, Transform, Twist, Vector3
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

    msg = MultiDOFJointTrajectory()
    msg.header.stamp = _time_msg(t0_s)
    msg.header.frame_id = "orbital"
    msg.joint_names = ["body"]
    if plan.timeline is None:
        return msg
    prog = plan.program(step_s)
    q = body_quaternion(prog.angles_rad)
    w = body_rate(prog.angles_rad, prog.rates_rad_s)
    dw = body_acceleration(prog.angles_rad, prog.rates_rad_s, prog.accels_rad_s2)
    for k in range(prog.t_s.size):
        pt = MultiDOFJointTrajectoryPoint()
        tr = Transform()
        tr.rotation = Quaternion(x=float(q[k, 0]), y=float(q[k, 1]), z=float(q[k, 2]), w=float(q[k, 3]))
        vel = Twist(); vel.angular = Vector3(x=float(w[k, 0]), y=float(w[k, 1]), z=float(w[k, 2]))
        acc = Twist(); acc.angular = Vector3(x=float(dw[k, 0]), y=float(dw[k, 1]), z=float(dw[k, 2]))
        pt.transforms = [tr]
        pt.velocities = [vel]
        pt.accelerations = [acc]
        pt.time_from_start = _duration_msg(float(prog.t_s[k]))
        msg.points.append(pt)
    return msg


def timeline_to_json(plan: StereoPlan, t0_s: float) -> str:
    """JSON of the timeline in sim seconds, feasibility, method and options."""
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
    from std_msgs.msg import String
    return String(data=timeline_to_json(plan, t0_s))
