"""The ROS 2 wire format (CDR, XCDR1 little endian, encapsulation 0x0001) of the few messages the
recorder reads from the raw stream and writes itself (`sat_sim.viewer_stream`): written by hand
because the rosbags type store's generic (de)serialiser costs about 100 us a message, too much for
several messages per tick in the process that paces the graph; `tests/unit/sat_sim/test_cdr.py`
checks every encoder against rosbags' serialiser, byte for byte.

Rules (OMG CDR): a primitive of size n starts at a multiple of n counted from the end of the
4-byte encapsulation header; a string is its uint32 length (with the terminating NUL) and bytes;
a sequence its uint32 count and elements.
"""
import struct
from dataclasses import dataclass

import numpy as np

from sat_common.simtime import ns_from_stamp, stamp_from_ns

ENCAPSULATION = b"\x00\x01\x00\x00"
_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
# visualization_msgs/msg/Marker type and action constants
ARROW, CUBE, SPHERE, LINE_STRIP, LINE_LIST, SPHERE_LIST, TEXT_VIEW_FACING, TRIANGLE_LIST = 0, 1, 2, 4, 5, 7, 9, 11
ADD, DELETE = 0, 2


class CdrWriter:
    """Appends CDR fields to a bytearray (starting with the encapsulation header)."""

    __slots__ = ("b",)

    def __init__(self):
        self.b = bytearray(ENCAPSULATION)

    def align(self, n):
        """Pad with zeros to a multiple of `n` bytes from the start of the payload.

        Parameters
        ----------
        n : int
            Alignment [bytes] (CDR: the primitive's size).
        """
        pad = -(len(self.b) - 4) % n
        if pad:
            self.b += b"\x00" * pad

    def u32(self, v):
        """Append an aligned little-endian uint32.

        Parameters
        ----------
        v : int
            Value.
        """
        self.align(4)
        self.b += _U32.pack(v)

    def i32(self, v):
        """Append an aligned little-endian int32.

        Parameters
        ----------
        v : int
            Value.
        """
        self.align(4)
        self.b += struct.pack("<i", v)

    def u8(self, v):
        """Append one byte.

        Parameters
        ----------
        v : int
            Value in [0, 255].
        """
        self.b.append(v)

    def f64(self, *values):
        """Append aligned little-endian float64 values.

        Parameters
        ----------
        *values : float
            Values, in order.
        """
        self.align(8)
        self.b += struct.pack(f"<{len(values)}d", *values)

    def f32(self, *values):
        """Append aligned little-endian float32 values.

        Parameters
        ----------
        *values : float
            Values, in order.
        """
        self.align(4)
        self.b += struct.pack(f"<{len(values)}f", *values)

    def string(self, s):
        """Append a CDR string: uint32 length (with the NUL), UTF-8 bytes, NUL.

        Parameters
        ----------
        s : str
            Text.
        """
        e = s.encode() + b"\x00"
        self.u32(len(e))
        self.b += e

    def stamp(self, t_ns):
        """Append a builtin_interfaces/Time (sec int32, nanosec uint32).

        Parameters
        ----------
        t_ns : int
            Time [ns].
        """
        self.align(4)
        self.b += _STAMP.pack(*stamp_from_ns(int(t_ns)))

    def header(self, t_ns, frame_id):
        """Append a std_msgs/Header.

        Parameters
        ----------
        t_ns : int
            Stamp [ns].
        frame_id : str
            Frame.
        """
        self.stamp(t_ns)
        self.string(frame_id)

    def bytes(self):
        """The serialised message.

        Returns
        -------
        bytes
            Encapsulation header and payload.
        """
        return bytes(self.b)


class _Layout:
    """A fixed CDR layout built once per frame-id combination: a struct format whose padding
    follows the alignment rules, so a message of it is one `pack` (a few us instead of the
    generic writer's tens)."""

    def __init__(self):
        self.fmt = ["<"]
        self.rel = 0                # offset after the encapsulation header

    def _pad(self, n):
        pad = -self.rel % n
        if pad:
            self.fmt.append(f"{pad}x")
            self.rel += pad

    def u32(self):
        self._pad(4)
        self.fmt.append("I")
        self.rel += 4

    def stamp(self):
        self._pad(4)
        self.fmt.append("iI")
        self.rel += 8

    def string(self, s):
        self.u32()
        n = len(s.encode()) + 1
        self.fmt.append(f"{n}s")
        self.rel += n

    def f64(self, n):
        self._pad(8)
        self.fmt.append(f"{n}d")
        self.rel += 8 * n

    def struct(self):
        return struct.Struct("".join(self.fmt))


_VECTOR3_STAMPED = {}
_TF = {}


def vector3_stamped(t_ns, frame_id, xyz):
    """geometry_msgs/msg/Vector3Stamped.

    Parameters
    ----------
    t_ns : int
        header.stamp [ns of sim time].
    frame_id : str
        header.frame_id.
    xyz : sequence of float
        The vector (3 values).

    Returns
    -------
    bytes
        The CDR message.
    """
    st = _VECTOR3_STAMPED.get(frame_id)
    if st is None:
        lay = _Layout()
        lay.stamp()
        lay.string(frame_id)
        lay.f64(3)
        st = _VECTOR3_STAMPED[frame_id] = (lay.struct(), frame_id.encode() + b"\x00")
    fmt, name = st
    sec, nsec = stamp_from_ns(int(t_ns))
    return ENCAPSULATION + fmt.pack(sec, nsec, len(name), name, float(xyz[0]), float(xyz[1]), float(xyz[2]))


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
        lay = _Layout()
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


# --- decoders of the recorded topics the view reads ----------------------------------------------
def _after_header(data):
    """(stamp [ns], offset after header.frame_id) of a Header-first message."""
    sec, nsec = _STAMP.unpack_from(data, 4)
    n = _U32.unpack_from(data, 12)[0]
    return ns_from_stamp(sec, nsec), 16 + n


def _aligned(off, n):
    return off + (-(off - 4) % n)


def odometry(data):
    """Decode a little-endian nav_msgs/msg/Odometry.

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    tuple
        (stamp [ns], position (3), orientation (4), twist linear (3), twist angular (3)).
    """
    t_ns, off = _after_header(data)
    off = _aligned(off, 4)
    off += 4 + _U32.unpack_from(data, off)[0]          # child_frame_id
    off = _aligned(off, 8)
    pose = struct.unpack_from("<7d", data, off)
    off += 7 * 8 + 36 * 8                               # pose, covariance
    twist = struct.unpack_from("<6d", data, off)
    return t_ns, pose[:3], pose[3:], twist[:3], twist[3:]


def vector_after_header(data):
    """Decode a little-endian message whose header is followed by a Vector3
    (geometry_msgs/msg/Vector3Stamped, sensor_msgs/msg/MagneticField).

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    tuple
        (stamp [ns], (x, y, z)).
    """
    t_ns, off = _after_header(data)
    return t_ns, struct.unpack_from("<3d", data, _aligned(off, 8))


def little_endian(data):
    """Whether a message has the CDR_LE encapsulation (what every rmw here sends).

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    bool
    """
    return len(data) >= 4 and data[1] == 1


__all__ = ["CdrWriter", "Marker", "vector3_stamped", "tf_message", "marker_array", "odometry",
           "vector_after_header", "little_endian"]
