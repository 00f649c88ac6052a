"""The ROS 2 wire format (CDR, XCDR1 little endian, encapsulation 0x0001) of the messages the
nodes exchange every tick, written and read by hand straight from and to the numbers the cores
use, without rclpy's Python message objects: converting a Python message to C and serialising it
was 40-46 % of every node's CPU (docs/performance.md), and rclpy's `Publisher.publish` takes the
serialised bytes (as does a `raw=True` subscription's callback). The recorder (sat_sim.cdr) uses
the same writer for the topics it derives. `tests/unit/sat_common/test_cdr.py` checks every
encoder against rclpy's and rosbags' serialisers byte for byte, and every decoder against what
they write, so a third-party node or the recorder sees the same bytes as before.

Rules (OMG CDR): a primitive of size n starts at a multiple of n counted from the end of the
4-byte encapsulation header; a string is its uint32 length (with the terminating NUL) and bytes;
a sequence its uint32 count and elements (a sequence of doubles is aligned to 8 before its first
element only when it has one). The fixed layouts (a header, its frame strings and float64 fields)
are built once per frame combination as one `struct.Struct`, so encoding or decoding a message
is one `pack` or `unpack_from`. Values pass as IEEE doubles both ways: a quantity arrives with
the bits it left with.

Decoders raise CdrError (a ValueError) on a message they cannot read (big-endian encapsulation,
too short): the nodes count it as a rejected input.
"""
import struct

from .simtime import ns_from_stamp, stamp_from_ns

ENCAPSULATION = b"\x00\x01\x00\x00"
_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")


class CdrError(ValueError):
    """A message that is not little-endian CDR of the expected type (or is truncated)."""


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


class Layout:
    """A fixed CDR layout built once (per frame-id combination): a struct format whose padding
    follows the alignment rules, so a message of it is one `pack` (a few us instead of the
    generic writer's tens). Offsets count from the end of the encapsulation header."""

    def __init__(self):
        self.fmt = ["<"]
        self.rel = 0                # offset after the encapsulation header

    def _pad(self, n):
        pad = -self.rel % n
        if pad:
            self.fmt.append(f"{pad}x")
            self.rel += pad

    def u32(self):
        """Add an aligned uint32."""
        self._pad(4)
        self.fmt.append("I")
        self.rel += 4

    def stamp(self):
        """Add a builtin_interfaces/Time (int32 sec, uint32 nanosec)."""
        self._pad(4)
        self.fmt.append("iI")
        self.rel += 8

    def string(self, s):
        """Add a string of fixed content `s` (its uint32 length and its bytes with the NUL).

        Parameters
        ----------
        s : str
            The text the layout will always carry.
        """
        self.u32()
        n = len(s.encode()) + 1
        self.fmt.append(f"{n}s")
        self.rel += n

    def f64(self, n):
        """Add `n` aligned float64 values (n = 0 adds nothing, not even the alignment).

        Parameters
        ----------
        n : int
            Number of values.
        """
        if n:
            self._pad(8)
            self.fmt.append(f"{n}d")
            self.rel += 8 * n

    def struct(self):
        """The struct of the layout so far.

        Returns
        -------
        struct.Struct
            Little endian, padding included.
        """
        return struct.Struct("".join(self.fmt))


def _cstr(s):
    """(uint32 length, bytes with NUL) of a CDR string."""
    e = s.encode() + b"\x00"
    return len(e), e


class StampedDoubles:
    """A message that is a std_msgs/Header, optionally further fixed strings, then `n` float64
    (Vector3Stamped, WrenchStamped, MagneticField, Imu, QuaternionStamped, Odometry): one struct.

    Parameters
    ----------
    strings : tuple of str
        header.frame_id, then any further strings in order (Odometry's child_frame_id).
    n : int
        Number of float64 after them (every field of the message from there on is a double).
    """

    __slots__ = ("st", "prefix", "n")

    def __init__(self, strings, n):
        lay = Layout()
        lay.stamp()
        prefix = []
        for s in strings:
            lay.string(s)
            prefix += _cstr(s)
        lay.f64(n)
        self.st, self.prefix, self.n = lay.struct(), tuple(prefix), n

    def pack(self, t_ns, values):
        """The CDR message of a stamp and the doubles.

        Parameters
        ----------
        t_ns : int
            header.stamp [ns], >= 0.
        values : sequence of float
            The `n` doubles, in message order.

        Returns
        -------
        bytes
            Encapsulation header and payload.
        """
        sec, nsec = stamp_from_ns(t_ns)
        return ENCAPSULATION + self.st.pack(sec, nsec, *self.prefix, *values)


_LAYOUTS = {}


def stamped_layout(strings, n):
    """The cached StampedDoubles of a frame combination and a number of doubles.

    Parameters
    ----------
    strings : tuple of str
        header.frame_id and any further fixed strings.
    n : int
        Number of float64 fields after them.

    Returns
    -------
    StampedDoubles
        The layout.
    """
    key = (strings, n)
    lay = _LAYOUTS.get(key)
    if lay is None:
        lay = _LAYOUTS[key] = StampedDoubles(strings, n)
    return lay


def _floats(v, n=None):
    """Python floats of an array_like (any shape), n of them when n is given."""
    out = v.ravel().tolist() if hasattr(v, "ravel") else [float(x) for x in v]
    if n is not None and len(out) != n:
        raise ValueError(f"expected {n} values, got {len(out)}")
    return out


_ZERO9 = (0.0,) * 9
_ZERO36 = (0.0,) * 36
_ABSENT9 = (-1.0,) + (0.0,) * 8         # REP 145: covariance[0] = -1, the field is not given


# --- encoders --------------------------------------------------------------------------------
_CLOCK = struct.Struct("<iI")


def clock(t_ns):
    """rosgraph_msgs/msg/Clock.

    Parameters
    ----------
    t_ns : int
        clock [ns of sim time], >= 0.

    Returns
    -------
    bytes
        The CDR message.
    """
    return ENCAPSULATION + _CLOCK.pack(*stamp_from_ns(t_ns))


def vector3_stamped(t_ns, frame_id, xyz):
    """geometry_msgs/msg/Vector3Stamped.

    Parameters
    ----------
    t_ns : int
        header.stamp [ns of sim time].
    frame_id : str
        header.frame_id.
    xyz : array_like, shape (3,) or (1, 3)
        The vector.

    Returns
    -------
    bytes
        The CDR message.
    """
    return stamped_layout((frame_id,), 3).pack(t_ns, _floats(xyz, 3))


def wrench_stamped(t_ns, frame_id, force, torque):
    """geometry_msgs/msg/WrenchStamped.

    Parameters
    ----------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    force : array_like, shape (3,)
        Force [N].
    torque : array_like, shape (3,) or (1, 3)
        Torque [N m].

    Returns
    -------
    bytes
        The CDR message.
    """
    return stamped_layout((frame_id,), 6).pack(t_ns, _floats(force, 3) + _floats(torque, 3))


def magnetic_field(t_ns, frame_id, field_T, covariance_T2=None):
    """sensor_msgs/msg/MagneticField.

    Parameters
    ----------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    field_T : array_like, shape (3,) or (1, 3)
        magnetic_field [T].
    covariance_T2 : array_like, shape (3, 3), optional
        magnetic_field_covariance, row-major [T^2] (default zeros: unknown).

    Returns
    -------
    bytes
        The CDR message.
    """
    cov = _ZERO9 if covariance_T2 is None else _floats(covariance_T2, 9)
    return stamped_layout((frame_id,), 12).pack(t_ns, (*_floats(field_T, 3), *cov))


def imu(t_ns, frame_id, angular_velocity_rad_s, angular_velocity_covariance=None,
        orientation_xyzw=None, linear_acceleration_m_s2=None):
    """sensor_msgs/msg/Imu; a field not given is marked absent as REP 145 says (orientation
    (0, 0, 0, 1) with orientation_covariance[0] = -1; acceleration zero with
    linear_acceleration_covariance[0] = -1), as the gyro sample `sat_common.codecs.gyro_msg`
    builds it.

    Parameters
    ----------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    angular_velocity_rad_s : array_like, shape (3,) or (1, 3)
        angular_velocity [rad/s].
    angular_velocity_covariance : array_like, shape (3, 3), optional
        Row-major [(rad/s)^2] (default zeros: unknown).
    orientation_xyzw : array_like, shape (4,), optional
        orientation (x, y, z, w); its covariance is then zeros.
    linear_acceleration_m_s2 : array_like, shape (3,), optional
        linear_acceleration [m/s^2]; its covariance is then zeros.

    Returns
    -------
    bytes
        The CDR message.
    """
    if orientation_xyzw is None:
        ori, ori_cov = (0.0, 0.0, 0.0, 1.0), _ABSENT9
    else:
        ori, ori_cov = _floats(orientation_xyzw, 4), _ZERO9
    if linear_acceleration_m_s2 is None:
        acc, acc_cov = (0.0, 0.0, 0.0), _ABSENT9
    else:
        acc, acc_cov = _floats(linear_acceleration_m_s2, 3), _ZERO9
    av_cov = _ZERO9 if angular_velocity_covariance is None else _floats(angular_velocity_covariance, 9)
    return stamped_layout((frame_id,), 37).pack(
        t_ns, (*ori, *ori_cov, *_floats(angular_velocity_rad_s, 3), *av_cov, *acc, *acc_cov))


def quaternion_stamped(t_ns, frame_id, q_xyzw):
    """geometry_msgs/msg/QuaternionStamped.

    Parameters
    ----------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    q_xyzw : array_like, shape (4,) or (1, 4)
        (x, y, z, w).

    Returns
    -------
    bytes
        The CDR message.
    """
    return stamped_layout((frame_id,), 4).pack(t_ns, _floats(q_xyzw, 4))


def odometry_msg(t_ns, frame_id, child_frame_id, position_m, orientation_xyzw, linear_m_s,
                 angular_rad_s):
    """nav_msgs/msg/Odometry with zero pose and twist covariances.

    Parameters
    ----------
    t_ns : int
        header.stamp [ns].
    frame_id, child_frame_id : str
        Frames.
    position_m : array_like, shape (3,) or (1, 3)
        pose.pose.position [m].
    orientation_xyzw : array_like, shape (4,) or (1, 4)
        pose.pose.orientation (x, y, z, w).
    linear_m_s : array_like, shape (3,) or (1, 3)
        twist.twist.linear [m/s].
    angular_rad_s : array_like, shape (3,) or (1, 3)
        twist.twist.angular [rad/s].

    Returns
    -------
    bytes
        The CDR message.
    """
    return stamped_layout((frame_id, child_frame_id), 85).pack(
        t_ns, (*_floats(position_m, 3), *_floats(orientation_xyzw, 4), *_ZERO36,
               *_floats(linear_m_s, 3), *_floats(angular_rad_s, 3), *_ZERO36))


_JOINT = {}


def joint_state(t_ns, frame_id, names, position=None, velocity=None, effort=None):
    """sensor_msgs/msg/JointState (a field given as None is an empty sequence).

    Parameters
    ----------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    names : sequence of str
        name, one per joint.
    position, velocity, effort : array_like, shape (n,), optional
        The joint values (rad, rad/s, N m).

    Returns
    -------
    bytes
        The CDR message.
    """
    vals = [[] if a is None else _floats(a) for a in (position, velocity, effort)]
    key = (frame_id, tuple(names), *(len(v) for v in vals))
    st = _JOINT.get(key)
    if st is None:
        lay = Layout()
        lay.stamp()
        lay.string(frame_id)
        lay.u32()
        prefix = [*_cstr(frame_id), len(names)]
        for s in names:
            lay.string(s)
            prefix += _cstr(s)
        for v in vals:
            lay.u32()
            lay.f64(len(v))
        st = _JOINT[key] = (lay.struct(), tuple(prefix))
    fmt, prefix = st
    sec, nsec = stamp_from_ns(t_ns)
    out = [sec, nsec, *prefix]
    for v in vals:
        out.append(len(v))
        out += v
    return ENCAPSULATION + fmt.pack(*out)


_STRINGS = {}


def string_msg(text):
    """std_msgs/msg/String (cached: the controller's few mode names).

    Parameters
    ----------
    text : str
        data.

    Returns
    -------
    bytes
        The CDR message.
    """
    b = _STRINGS.get(text)
    if b is None:
        n, e = _cstr(text)
        b = ENCAPSULATION + _U32.pack(n) + e
        if len(_STRINGS) < 64:
            _STRINGS[text] = b
    return b


# --- decoders --------------------------------------------------------------------------------
def _aligned(off, n):
    """The offset (from the start of the message) of the next multiple of n in the payload."""
    return off + (-(off - 4) % n)


def _string_at(data, off):
    """(text, offset after it) of the CDR string at `off` (aligned there)."""
    off = _aligned(off, 4)
    if off + 4 > len(data):
        raise CdrError("string beyond the end of the message")
    n = _U32.unpack_from(data, off)[0]
    end = off + 4 + n
    if n < 1 or end > len(data):
        raise CdrError("string beyond the end of the message")
    return data[off + 4:end - 1].decode(), end


def header(data):
    """The std_msgs/Header a message starts with.

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    offset : int
        Offset of the next field (unaligned).

    Raises
    ------
    CdrError
        Not little-endian CDR, or too short.
    """
    if not little_endian(data) or len(data) < 16:
        raise CdrError("not a little-endian CDR message with a header")
    sec, nsec = _STAMP.unpack_from(data, 4)
    frame, off = _string_at(data, 12)
    return ns_from_stamp(sec, nsec), frame, off


def stamped_doubles(data, n, strings=0):
    """Decode a header, `strings` further strings and the `n` float64 that follow.

    Parameters
    ----------
    data : bytes
        The CDR message.
    n : int
        Number of doubles to read.
    strings : int, optional
        Number of strings between the header and the doubles (Odometry: 1).

    Returns
    -------
    t_ns : int
        header.stamp [ns].
    frames : tuple of str
        header.frame_id and the further strings.
    values : tuple of float
        The doubles.

    Raises
    ------
    CdrError
        Not little-endian CDR, or too short.
    """
    t_ns, frame, off = header(data)
    frames = [frame]
    for _ in range(strings):
        s, off = _string_at(data, off)
        frames.append(s)
    off = _aligned(off, 8)
    try:
        values = struct.unpack_from(f"<{n}d", data, off)
    except struct.error:
        raise CdrError("message too short") from None
    return t_ns, tuple(frames), values


def decode_vector3_stamped(data):
    """geometry_msgs/msg/Vector3Stamped (or any message whose header a Vector3 follows:
    sensor_msgs/msg/MagneticField).

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    xyz : tuple of 3 float
        The vector.
    """
    t_ns, frames, v = stamped_doubles(data, 3)
    return t_ns, frames[0], v


def decode_wrench_stamped(data):
    """geometry_msgs/msg/WrenchStamped.

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    force, torque : tuple of 3 float
        Force [N] and torque [N m].
    """
    t_ns, frames, v = stamped_doubles(data, 6)
    return t_ns, frames[0], v[:3], v[3:]


def decode_imu(data):
    """sensor_msgs/msg/Imu (orientation and the three vectors; the covariances are skipped).

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    orientation : tuple of 4 float
        (x, y, z, w).
    angular_velocity : tuple of 3 float
        [rad/s].
    linear_acceleration : tuple of 3 float
        [m/s^2].
    """
    t_ns, frames, v = stamped_doubles(data, 37)
    return t_ns, frames[0], v[:4], v[13:16], v[25:28]


def decode_quaternion_stamped(data):
    """geometry_msgs/msg/QuaternionStamped.

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    q_xyzw : tuple of 4 float
        (x, y, z, w).
    """
    t_ns, frames, v = stamped_doubles(data, 4)
    return t_ns, frames[0], v


def decode_odometry(data):
    """nav_msgs/msg/Odometry (the covariances are skipped).

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    t_ns : int
        header.stamp [ns].
    frame_id, child_frame_id : str
        Frames.
    position : tuple of 3 float
        pose.pose.position [m].
    orientation : tuple of 4 float
        pose.pose.orientation (x, y, z, w).
    linear, angular : tuple of 3 float
        twist.twist.linear [m/s] and angular [rad/s].
    """
    t_ns, frames, v = stamped_doubles(data, 49, strings=1)
    return t_ns, frames[0], frames[1], v[:3], v[3:7], v[43:46], v[46:49]


def _f64_sequence(data, off):
    """(tuple of float, offset after) of the sequence<double> at `off`."""
    off = _aligned(off, 4)
    if off + 4 > len(data):
        raise CdrError("sequence beyond the end of the message")
    n = _U32.unpack_from(data, off)[0]
    off += 4
    if not n:
        return (), off
    off = _aligned(off, 8)
    if off + 8 * n > len(data):
        raise CdrError("sequence beyond the end of the message")
    return struct.unpack_from(f"<{n}d", data, off), off + 8 * n


def decode_joint_state(data):
    """sensor_msgs/msg/JointState.

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    t_ns : int
        header.stamp [ns].
    frame_id : str
        header.frame_id.
    names : tuple of str
        name.
    position, velocity, effort : tuple of float
        The sequences (empty when not given).
    """
    t_ns, frame, off = header(data)
    try:
        off = _aligned(off, 4)
        n = _U32.unpack_from(data, off)[0]
        off += 4
        if 4 * n > len(data) - off:
            raise CdrError("sequence beyond the end of the message")
        names = []
        for _ in range(n):
            s, off = _string_at(data, off)
            names.append(s)
        seqs = []
        for _ in range(3):
            v, off = _f64_sequence(data, off)
            seqs.append(v)
    except struct.error:
        raise CdrError("message too short") from None
    return (t_ns, frame, tuple(names), *seqs)


def decode_string(data):
    """std_msgs/msg/String.

    Parameters
    ----------
    data : bytes
        The CDR message.

    Returns
    -------
    str
        data.
    """
    if not little_endian(data) or len(data) < 8:
        raise CdrError("not a little-endian CDR string message")
    return _string_at(data, 4)[0]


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
    return len(data) >= 4 and data[0] == 0 and data[1] == 1
