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
    """Open a rosbag2 bag with rosbags' AnyReader (Jazzy type store).

    Parameters
    ----------
    path : str
        The bag folder.

    Returns
    -------
    rosbags.highlevel.AnyReader
        The open reader (BagError, one line, when it cannot be read).
    """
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
    """{topic: message count} from the bag's index.

    Parameters
    ----------
    path : str
        The bag folder.

    Returns
    -------
    dict
        {topic: count}.
    """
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
    """The messages of the requested topics (deserialised).

    Parameters
    ----------
    path : str
        The bag folder.
    topics : sequence of str
        Topic names.

    Returns
    -------
    dict
        {topic: [(log_time_ns, msg), ...]} (an empty list for a topic not in the bag).
    """
    out = {t: [] for t in topics}
    with _reader(path) as r:
        conns = [c for c in r.connections if c.topic in out]
        for conn, t, raw in r.messages(connections=conns):
            out[conn.topic].append((t, r.deserialize(raw, conn.msgtype)))
    return out


def strings(path, topic):
    """JSON payloads of a std_msgs/String topic.

    Parameters
    ----------
    path : str
        The bag folder.
    topic : str
        The topic.

    Returns
    -------
    list
        The decoded payloads, in log order.
    """
    return [json.loads(m.data) for _, m in read_messages(path, [topic])[topic]]


def _stamp(m):
    return ns_from_stamp(m.header.stamp.sec, m.header.stamp.nanosec)


def truth_arrays(path):
    """/truth/odom as arrays.

    Parameters
    ----------
    path : str
        The bag folder.

    Returns
    -------
    dict
        t_s (K,) [s], r_eci (K, 3) [m], q (K, 4) body -> ECI, omega (K, 3) [rad/s], v_body
        (K, 3) [m/s].
    """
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
    """The stamps and vectors of a Vector3Stamped / MagneticField / WrenchStamped topic.

    Parameters
    ----------
    path : str
        The bag folder.
    topic : str
        The topic.

    Returns
    -------
    t_s : ndarray, shape (K,)
        Header stamps [s].
    values : ndarray, shape (K, 3)
        The vectors, in the topic's unit.
    """
    msgs = read_messages(path, [topic])[topic]
    vals = []
    for _, m in msgs:
        v = getattr(m, "vector", None) or getattr(m, "magnetic_field", None) or m.wrench.torque
        vals.append([v.x, v.y, v.z])
    return np.array([_stamp(m) for _, m in msgs]) / 1e9, np.array(vals).reshape(-1, 3)


def joint_arrays(path, topic):
    """The arrays of a sensor_msgs/JointState topic (wheels).

    Parameters
    ----------
    path : str
        The bag folder.
    topic : str
        The topic.

    Returns
    -------
    t_s, velocity, effort : ndarray
        As `joint_fields`.
    """
    return joint_fields(read_messages(path, [topic])[topic])


def joint_fields(msgs):
    """(t_s, velocity, effort) of already read JointState messages [(t, msg), ...]; a field a
    message leaves empty is NaN.

    Parameters
    ----------
    msgs : list of (int, message)
        (log time [ns], sensor_msgs/JointState).

    Returns
    -------
    t_s : ndarray, shape (K,)
        Header stamps [s].
    velocity : ndarray, shape (K, n)
        Velocities [rad/s].
    effort : ndarray, shape (K, n)
        Efforts [N m].
    """
    t = np.array([_stamp(m) for _, m in msgs]) / 1e9
    n = len(msgs[0][1].name) if msgs else 0
    vel = np.array([list(m.velocity) if len(m.velocity) else [np.nan] * n for _, m in msgs]).reshape(-1, n)
    eff = np.array([list(m.effort) if len(m.effort) else [np.nan] * n for _, m in msgs]).reshape(-1, n)
    return t, vel, eff
