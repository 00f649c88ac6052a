#!/usr/bin/env python3
"""A third-party magnetorquer controller for satsim, written ONLY against the topic contract of
satsim's docs/architecture.md ("Interface contract" and "Replacing the controller"): rclpy and
standard ROS 2 messages, no satsim package imported.

Laws (dipole m in body axes [A m^2], torque m x B):
  bdot  m = -k (B_k - B_{k-1}) / T            from /sensors/magnetometer only
  rate  m =  k (omega_k x B_k)                 from /sensors/gyro + /sensors/magnetometer
        (the "ideal" B-dot: for a field fixed in inertial space dB/dt|body = -omega x B; the
        torque (omega x B) x B = -|B|^2 omega_perp always opposes the rate)
  blend the mean of the two
each saturated by scaling the vector so that its largest axis is <= the limit (keeps the
direction). One command per tick: for the tick stamped t_k, once every input of the law has
arrived with stamp t_k, publish geometry_msgs/Vector3Stamped on /actuators/dipole_cmd with
header.stamp = t_k, frame_id = "body", reliable QoS.

Usage:  rate_damping_controller.py [--law bdot|rate|blend] [--gain K] [--limit L]
                                   [--period T] [--ros-args ...]
The graph appends `--ros-args --params-file FILE`; rclpy consumes those arguments and our own
options are parsed from what remains. When the params file holds `controller` parameters with
the names below, they override the defaults (not the command-line options).
"""
import argparse
import json
import math
import sys
import time

import rclpy
from geometry_msgs.msg import Vector3Stamped
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import Imu, MagneticField

QOS = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
LAWS = ("bdot", "rate", "blend")


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def saturate(m, limit):
    peak = max(abs(c) for c in m)
    s = min(1.0, limit / peak) if peak > 0 else 1.0
    return tuple(c * s for c in m)


def dipole(law, gain, period, B, B_prev, omega):
    """The law's unsaturated dipole [A m^2] (see the module docstring)."""
    if B_prev is None:
        m_b = (0.0, 0.0, 0.0)
    else:
        m_b = tuple(-gain * (B[i] - B_prev[i]) / period for i in range(3))
    if law == "bdot":
        return m_b
    m_r = tuple(gain * c for c in cross(omega, B))
    if law == "rate":
        return m_r
    return tuple(0.5 * (m_b[i] + m_r[i]) for i in range(3))


def stamp_key(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def parse(argv):
    ap = argparse.ArgumentParser(prog="rate_damping_controller")
    ap.add_argument("--law", choices=LAWS, default="rate")
    ap.add_argument("--gain", type=float, default=None, help="k [A m^2 s/T] (default 1e7)")
    ap.add_argument("--limit", type=float, default=None, help="per-axis limit [A m^2] (default 10)")
    ap.add_argument("--period", type=float, default=None, help="control period [s] (default 1)")
    return ap.parse_args(remove_ros_args(argv)[1:])


def main(argv=None):
    argv = list(sys.argv if argv is None else argv)
    opts = parse(argv)
    rclpy.init(args=argv)
    node = rclpy.create_node("controller")
    # the names of the satsim controller's params file (optional: defaults if absent)
    gain = node.declare_parameter("bdot.gain_Am2_s_per_T", 1.0e7).value
    limit = node.declare_parameter("dipole_limit_Am2", 10.0).value
    period = node.declare_parameter("time.control_period_s", 1.0).value
    gain = opts.gain if opts.gain is not None else float(gain)
    limit = opts.limit if opts.limit is not None else float(limit)
    period = opts.period if opts.period is not None else float(period)
    law = opts.law
    need_gyro = law in ("rate", "blend")
    pub = node.create_publisher(Vector3Stamped, "/actuators/dipole_cmd", QOS)
    pending = {}          # stamp ns -> {"B": (...), "w": (...)}
    state = {"B_prev": None, "last": -1, "armed": False}

    # how many subscriptions the graph has on our command topic (the dynamics, the recorder):
    # the launcher writes it into the params file (JSON {topic: n}); absent, what the graph shows
    expected = node.declare_parameter("startup.expected_subscribers", "").value
    try:
        need = int(json.loads(expected).get("/actuators/dipole_cmd", 0)) if expected else 0
    except (ValueError, TypeError, AttributeError):
        need = 0

    def wait_matched():
        # A reliable, volatile writer delivers only to the readers it has matched. Before the
        # first command, wait (at most 5 s) until that many subscriptions are matched, or the
        # first commands can be missing from the bag.
        deadline = time.monotonic() + 5.0
        while (pub.get_subscription_count() < max(need, node.count_subscribers("/actuators/dipole_cmd"))
               and time.monotonic() < deadline):
            time.sleep(0.002)
        state["armed"] = True

    def try_answer(key):
        got = pending.get(key, {})
        if "B" not in got or (need_gyro and "w" not in got):
            return
        del pending[key]
        for old in [k for k in pending if k < key]:
            del pending[old]          # a tick whose inputs never completed
        if key <= state["last"]:
            return
        m = saturate(dipole(law, gain, period, got["B"], state["B_prev"], got.get("w")), limit)
        if not all(math.isfinite(c) for c in m):
            m = (0.0, 0.0, 0.0)
        state["B_prev"] = got["B"]
        state["last"] = key
        cmd = Vector3Stamped()
        cmd.header.stamp = got["stamp"]
        cmd.header.frame_id = "body"
        cmd.vector.x, cmd.vector.y, cmd.vector.z = (float(c) for c in m)
        if not state["armed"]:
            wait_matched()
        pub.publish(cmd)

    def on_mag(msg):
        key = stamp_key(msg.header.stamp)
        f = msg.magnetic_field
        pending.setdefault(key, {}).update(B=(f.x, f.y, f.z), stamp=msg.header.stamp)
        try_answer(key)

    def on_gyro(msg):
        key = stamp_key(msg.header.stamp)
        w = msg.angular_velocity
        pending.setdefault(key, {}).update(w=(w.x, w.y, w.z), stamp=msg.header.stamp)
        try_answer(key)

    if need_gyro:
        node.create_subscription(Imu, "/sensors/gyro", on_gyro, QOS)
    node.create_subscription(MagneticField, "/sensors/magnetometer", on_mag, QOS)
    node.get_logger().info(f"law {law}, k = {gain:g} A m^2 s/T, limit {limit:g} A m^2, "
                           f"inputs {'magnetometer + gyro' if need_gyro else 'magnetometer'}")
    try:
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
