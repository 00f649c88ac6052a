"""ROS 2 node ``stereo_planner``: publishes the stereo-imaging programme of paper B.

Thin wrapper: holds parameters, calls :func:`stereo_planner.planner.plan_stereo_pair`, converts
the plan to messages. Topics (QoS: reliable, TRANSIENT_LOCAL, KEEP_LAST depth 1):

* ``/stereo/program`` (trajectory_msgs/MultiDOFJointTrajectory): header.stamp = sim time of the
  plan's t = 0 (``ascending_node_time_s``), frame_id "orbital", joint "body"; one point per
  ``program_step_s`` over [t_n1, t_k2]: rotation = attitude of the body relative to the orbital
  frame (maps body vectors to orbital vectors, x, y, z, w), velocities/accelerations angular =
  body rate/acceleration relative to the orbital frame in body axes; time_from_start relative to
  header.stamp.
* ``/stereo/timeline`` (std_msgs/String, JSON): t_n1, t_k1, t_n2, t_k2 in sim seconds, slew
  duration, total time, feasibility and reason, method and options.

A parameter change is validated (rejected with the reason if invalid), then the node replans and
republishes. Plan time t = 0 is the instant ``ascending_node_time_s`` at which the spacecraft's
argument of latitude is ``start_argument_of_latitude_deg`` (B-2).
"""
from __future__ import annotations

import json
import math
import sys


from .attitude import body_acceleration, body_quaternion, body_rate
from .errors import StereoInputError
from .planner import PlannerOptions, StereoPlan, StereoTask, plan_stereo_pair
from .retarget import RetargetTable, bang_bang_retarget_table

NODE_NAME = "stereo_planner"
PROGRAM_TOPIC = "/stereo/program"
TIMELINE_TOPIC = "/stereo/timeline"

#: Parameter name -> default (types follow the defaults).
PARAMETERS = {
    "target_latitude_deg": 45.0,
    "cross_track_offset_km": 200.0,
    "strip_length_km": 550.0,
    "ascending_node_time_s": 0.0,
    "altitude_km": 650.0,
    "inclination_deg": 98.0,
    "start_argument_of_latitude_deg": 60.0,
    "earth_rotation": True,
    "method": "exact",
    "program_step_s": 1.0,
    "timeline": "centred",
    "u_mode": "offset",
    "ground_rate": "geocentric",
    "yaw_sign": "positive",
    "yaw_end": "first_line",
    "ground_speed": "method",
    "centre_latitude": "method",
    "retarget_criterion": "eigen_axis",
    "require_descending": True,
    "max_roll_deg": 0.0,            # 0: no limit
    "max_look_angle_deg": 0.0,      # 0: no look cone (B-16 (b))
    "slew_step_s": 1.0,
    "retarget_ref_angle_deg": 70.0,
    "retarget_ref_time_s": 45.0,
    "retarget_table_angles_deg": [0.0],   # one element: use the bang-bang default table
    "retarget_table_times_s": [0.0],
}


def build_inputs(p: dict):
    """(task, options, table, step_s, t0_s) from a parameter dict (raises StereoInputError)."""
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


def _time_msg(t_s: float):
    from builtin_interfaces.msg import Time
    sec = math.floor(t_s)
    ns = int(round((t_s - sec) * 1e9))
    if ns >= 1_000_000_000:
        sec, ns = sec + 1, ns - 1_000_000_000
    return Time(sec=int(sec), nanosec=ns)


def _duration_msg(t_s: float):
    from builtin_interfaces.msg import Duration
    sec = math.floor(t_s)
    ns = int(round((t_s - sec) * 1e9))
    if ns >= 1_000_000_000:
        sec, ns = sec + 1, ns - 1_000_000_000
    return Duration(sec=int(sec), nanosec=ns)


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


def main(args=None):
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.exceptions import ParameterException
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    class PlannerNode(Node):
        def __init__(self):
            super().__init__(NODE_NAME)
            for name, default in PARAMETERS.items():
                self.declare_parameter(name, default)
            qos = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self._pub_prog = self.create_publisher(MultiDOFJointTrajectory, PROGRAM_TOPIC, qos)
            self._pub_tl = self.create_publisher(String, TIMELINE_TOPIC, qos)
            self._inputs = build_inputs(self._params())      # raises StereoInputError
            self.add_on_set_parameters_callback(self._validate)
            self.add_post_set_parameters_callback(self._changed)
            self.replan()

        def _params(self, override=None):
            p = {n: self.get_parameter(n).value for n in PARAMETERS}
            for prm in override or ():
                p[prm.name] = prm.value
            return p

        def _validate(self, params):
            try:
                build_inputs(self._params(params))
            except (StereoInputError, TypeError, KeyError) as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            return SetParametersResult(successful=True)

        def _changed(self, params):
            self._inputs = build_inputs(self._params())
            self.replan()

        def replan(self):
            task, options, table, step, t0 = self._inputs
            plan = plan_stereo_pair(task, options, table)
            self._pub_prog.publish(program_to_msg(plan, step, t0))
            self._pub_tl.publish(timeline_to_msg(plan, t0))
            tl = plan.timeline
            if plan.feasibility.feasible:
                self.get_logger().info(
                    f"stereo plan ({options.method}): t_n1={t0 + tl.t_n1_s:.2f} s, "
                    f"t_k2={t0 + tl.t_k2_s:.2f} s, slew {tl.slew_duration_s:.2f} s")
            else:
                self.get_logger().warning(f"stereo plan infeasible: {plan.feasibility.reason}")

    rclpy.init(args=args)
    node = None
    rc = 0
    try:
        try:
            node = PlannerNode()
        except (StereoInputError, ParameterException, ValueError, TypeError) as exc:
            print(f"{NODE_NAME}: error: {exc}", file=sys.stderr)
            rc = 2
        else:
            executor = SingleThreadedExecutor()
            executor.add_node(node)
            while rclpy.ok():
                executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if rc:
        sys.exit(rc)


if __name__ == "__main__":
    main()
