"""Reading satsim bags (rosbag2 folders with MCAP storage) into numpy arrays."""
import json
import os

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from sat_common.simtime import ns_from_stamp


class BagError(ValueError):
    """The path is not a readable satsim bag; str() is one line."""


def open_reader(path):
    if not os.path.exists(path):
        raise BagError(f"{path}: no such file or directory")
    try:
        reader = AnyReader([__import__("pathlib").Path(path)],
                           default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except Exception as e:  # noqa: BLE001 - rosbags raises several types
        raise BagError(f"{path}: not a readable rosbag2 bag ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})") from None
    return reader


def topic_counts(path):
    """{topic: message count} from the bag's index."""
    with _reader(path) as r:
        return {c.topic: c.msgcount for c in r.connections}


class _reader:
    def __init__(self, path):
        self.path = path

    def __enter__(self):
        self.r = open_reader(self.path)
        return self.r

    def __exit__(self, *exc):
        self.r.close()


def read_messages(path, topics):
    """{topic: [(log_time_ns, msg), ...]} for the requested topics (deserialised)."""
    out = {t: [] for t in topics}
    with _reader(path) as r:
        conns = [c for c in r.connections if c.topic in out]
        for conn, t, raw in r.messages(connections=conns):
            out[conn.topic].append((t, r.deserialize(raw, conn.msgtype)))
    return out


def strings(path, topic):
    """JSON payloads of a std_msgs/String topic."""
    return [json.loads(m.data) for _, m in read_messages(path, [topic])[topic]]


def _stamp(m):
    return ns_from_stamp(m.header.stamp.sec, m.header.stamp.nanosec)


def truth_arrays(path):
    """/truth/odom as arrays: t_s (K,), r_eci (K,3), q (K,4) body->ECI, omega (K,3), v_body (K,3)."""
    msgs = read_messages(path, ["/truth/odom"])["/truth/odom"]
    if not msgs:
        raise BagError(f"{path}: no /truth/odom messages")
    t = np.array([_stamp(m) for _, m in msgs]) / 1e9
    pos = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z] for _, m in msgs])
    q = np.array([[m.pose.pose.orientation.x, m.pose.pose.orientation.y, m.pose.pose.orientation.z,
                   m.pose.pose.orientation.w] for _, m in msgs])
    w = np.array([[m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z] for _, m in msgs])
    v = np.array([[m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z] for _, m in msgs])
    return {"t_s": t, "r_eci": pos, "q": q, "omega": w, "v_body": v}


def vector_arrays(path, topic):
    """(t_s, (K, 3)) of a Vector3Stamped / MagneticField / WrenchStamped topic."""
    msgs = read_messages(path, [topic])[topic]
    vals = []
    for _, m in msgs:
        v = getattr(m, "vector", None) or getattr(m, "magnetic_field", None) or m.wrench.torque
        vals.append([v.x, v.y, v.z])
    return np.array([_stamp(m) for _, m in msgs]) / 1e9, np.array(vals).reshape(-1, 3)


def joint_arrays(path, topic):
    """(t_s (K,), velocity (K, n), effort (K, n)) of a sensor_msgs/JointState topic (wheels)."""
    return joint_fields(read_messages(path, [topic])[topic])


def joint_fields(msgs):
    """(t_s, velocity, effort) of already read JointState messages [(t, msg), ...]; a field a
    message leaves empty is NaN."""
    t = np.array([_stamp(m) for _, m in msgs]) / 1e9
    n = len(msgs[0][1].name) if msgs else 0
    vel = np.array([list(m.velocity) if len(m.velocity) else [np.nan] * n for _, m in msgs]).reshape(-1, n)
    eff = np.array([list(m.effort) if len(m.effort) else [np.nan] * n for _, m in msgs]).reshape(-1, n)
    return t, vel, eff
