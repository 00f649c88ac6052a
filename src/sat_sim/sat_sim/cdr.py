"""The ROS 2 wire format (CDR, XCDR1 little endian, encapsulation 0x0001) of the few messages the
recorder reads from the raw stream and writes itself (`sat_sim.viewer_stream`): written by hand
because the rosbags type store's generic (de)serialiser costs about 100 us a message, too much for
several messages per tick in the process that paces the graph; `tests/unit/sat_sim/test_cdr.py`
checks every encoder against rosbags' serialiser, byte for byte. The writer, the fixed layouts
and the tick-chain messages are sat_common.cdr's (the nodes publish with them); this module adds
the recorder's derived types (TFMessage, MarkerArray) and re-exports what the view uses.
"""
from dataclasses import dataclass

import numpy as np

# the writer, the fixed layouts and the tick-chain messages live in sat_common (the nodes use
# them); re-exported here for the recorder's derived topics (sat_sim.viewer_stream)
from sat_common.cdr import ENCAPSULATION, CdrWriter, Layout, little_endian, vector3_stamped  # noqa: F401
from sat_common.simtime import stamp_from_ns

# visualization_msgs/msg/Marker type and action constants
ARROW, CUBE, SPHERE, LINE_STRIP, LINE_LIST, SPHERE_LIST, TEXT_VIEW_FACING, TRIANGLE_LIST = 0, 1, 2, 4, 5, 7, 9, 11
ADD, DELETE = 0, 2


_TF = {}


def tf_message(t_ns, transforms):
    """tf2_msgs/msg/TFMessage.

    Parameters
    ----------
    t_ns : int
        Stamp of every transform [ns].
    transforms : list of (parent, child, translation (3,) [m], rotation (4,) x, y, z, w)
        The transforms.

    Returns
    -------
    bytes
        The CDR message.
    """
    key = tuple((pa, ch) for pa, ch, _, _ in transforms)
    st = _TF.get(key)
    if st is None:
        lay = Layout()
        lay.u32()
        for pa, ch in key:
            lay.stamp()
            lay.string(pa)
            lay.string(ch)
            lay.f64(7)
        st = _TF[key] = (lay.struct(), [(pa.encode() + b"\x00", ch.encode() + b"\x00") for pa, ch in key])
    fmt, names = st
    sec, nsec = stamp_from_ns(int(t_ns))
    values = [len(transforms)]
    for (pa, ch), (_, _, t, q) in zip(names, transforms):
        values += [sec, nsec, len(pa), pa, len(ch), ch, float(t[0]), float(t[1]), float(t[2]),
                   float(q[0]), float(q[1]), float(q[2]), float(q[3])]
    return ENCAPSULATION + fmt.pack(*values)


@dataclass
class Marker:
    """The fields of a visualization_msgs/msg/Marker the view sets (the others empty/zero).

    Parameters
    ----------
    ns : str
        Namespace.
    id : int
        Id within the namespace.
    type : int
        Marker type (ARROW, SPHERE, LINE_STRIP, TEXT_VIEW_FACING, ... of this module).
    frame_id : str
        Frame of the pose and points.
    scale : tuple of 3 float, optional
        Scale [m].
    color : tuple of 4 float, optional
        RGBA in [0, 1].
    position : tuple of 3 float, optional
        Pose position [m].
    orientation : tuple of 4 float, optional
        Pose orientation (x, y, z, w).
    points : array_like, shape (P, 3), optional
        Points [m] (line and list types).
    colors : array_like, shape (P, 4), optional
        Per-point RGBA, or empty.
    text : str, optional
        Text of a text marker.
    action : int, optional
        ADD or DELETE.
    frame_locked : bool, optional
        Re-transform with the frame as it moves.
    """
    ns: str
    id: int
    type: int
    frame_id: str
    scale: tuple = (1.0, 1.0, 1.0)
    color: tuple = (1.0, 1.0, 1.0, 1.0)
    position: tuple = (0.0, 0.0, 0.0)
    orientation: tuple = (0.0, 0.0, 0.0, 1.0)
    points: object = ()          # (P, 3)
    colors: object = ()          # (P, 4) or empty
    text: str = ""
    action: int = ADD
    frame_locked: bool = True


def _marker(w, t_ns, m):
    w.header(t_ns, m.frame_id)
    w.string(m.ns)
    w.i32(m.id)
    w.i32(m.type)
    w.i32(m.action)
    w.f64(*(float(x) for x in m.position), *(float(x) for x in m.orientation),
          *(float(x) for x in m.scale))
    w.f32(*(float(x) for x in m.color))
    w.stamp(0)                                  # lifetime 0: until replaced
    w.u8(1 if m.frame_locked else 0)
    w.u32(len(m.points))
    if len(m.points):
        w.f64(*(float(x) for x in _flat(m.points)))
    w.u32(len(m.colors))
    if len(m.colors):
        w.f32(*(float(x) for x in _flat(m.colors)))
    w.string("")                                # texture_resource
    w.header(0, "")                             # texture: sensor_msgs/CompressedImage
    w.string("")                                # texture.format
    w.u32(0)                                    # texture.data
    w.u32(0)                                    # uv_coordinates
    w.string(m.text)
    w.string("")                                # mesh_resource
    w.string("")                                # mesh_file.filename
    w.u32(0)                                    # mesh_file.data
    w.u8(0)                                     # mesh_use_embedded_materials


def _flat(a):
    return np.asarray(a, dtype=float).reshape(-1).tolist()


def marker_array(t_ns, markers):
    """visualization_msgs/msg/MarkerArray.

    Parameters
    ----------
    t_ns : int
        Stamp of every marker [ns].
    markers : list of Marker
        The markers.

    Returns
    -------
    bytes
        The CDR message.
    """
    w = CdrWriter()
    w.u32(len(markers))
    for m in markers:
        _marker(w, t_ns, m)
    return w.bytes()


__all__ = ["CdrWriter", "Marker", "vector3_stamped", "tf_message", "marker_array", "little_endian"]
