"""Products of a planned stereo acquisition: the attitude programme as a CCSDS AEM and as CSV,
the stereo metrics as CSV/JSON (issue 17, item 4).

AEM (CCSDS 504.0-B-1, "Attitude Data Messages", KVN; version 1.0 because the B-1 keyword
QUATERNION_TYPE is written, which B-2 removed when it fixed the order to Q1 Q2 Q3 QC):

* header ``CCSDS_AEM_VERS = 1.0``, ``CREATION_DATE``, ``ORIGINATOR``;
* one segment: ``META_START`` ... ``META_STOP`` with OBJECT_NAME, OBJECT_ID, CENTER_NAME,
  REF_FRAME_A, REF_FRAME_B, ATTITUDE_DIR, TIME_SYSTEM = UTC, START_TIME, STOP_TIME,
  ATTITUDE_TYPE = QUATERNION, QUATERNION_TYPE = LAST, INTERPOLATION_METHOD/DEGREE;
  ``DATA_START`` ... ``DATA_STOP`` with one line per sample: UTC time tag, Q1 Q2 Q3 QC.

Frames and direction written: REF_FRAME_A = :data:`ORBITAL_FRAME_NAME`, the planner's orbital
frame (X along-track, Y orbit normal, Z zenith; paper B, section 4), REF_FRAME_B = SC_BODY_1,
ATTITUDE_DIR = A2B: the quaternion transforms vector components in A into components in B,
``v_B = q v_A q*`` (so it is the inverse of the planner's ``R_OB``,
`stereo_planner.attitude.body_quaternion`, which maps body components to orbital ones). The
orbital frame is not one of the standard's named frames; its name and axes are in the
segment's COMMENT lines, as the standard allows for frames agreed between the parties.

Times: the plan's t [s] (t = 0 when the argument of latitude is u, B-2) is placed at
``epoch + t`` (a `sat_dynamics.timescales.Epoch`); labels are UTC with microseconds. The
parser returns the labels' offsets from an epoch on the TAI scale (leap seconds counted).
"""
from __future__ import annotations

import csv
import datetime
import io
import json
import math
import os
import re
from dataclasses import dataclass, field

import numpy as np

from .attitude import body_quaternion
from .errors import StereoInputError
from .planner import StereoPlan, sample_program

__all__ = ["AemFormatError", "AemSegment", "check_kvn_value", "AemMessage", "ORBITAL_FRAME_NAME", "write_aem",
           "aem_text", "parse_aem", "read_aem", "program_csv_text", "write_program_csv",
           "pair_metrics", "stereo_metrics", "metrics_csv_text", "write_metrics"]

#: REF_FRAME_A of the AEM: the planner's orbital frame (X along-track, Y orbit normal, Z zenith).
ORBITAL_FRAME_NAME = "SATSIM_ORBITAL"

#: Metadata keywords of an AEM segment in the order of CCSDS 504.0-B-1 table 4-3.
_META_ORDER = ("OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME_A", "REF_FRAME_B",
               "ATTITUDE_DIR", "TIME_SYSTEM", "START_TIME", "USEABLE_START_TIME",
               "USEABLE_STOP_TIME", "STOP_TIME", "ATTITUDE_TYPE", "QUATERNION_TYPE",
               "EULER_ROT_SEQ", "RATE_FRAME", "INTERPOLATION_METHOD", "INTERPOLATION_DEGREE")
_META_REQUIRED = ("OBJECT_NAME", "OBJECT_ID", "REF_FRAME_A", "REF_FRAME_B", "ATTITUDE_DIR",
                  "TIME_SYSTEM", "START_TIME", "STOP_TIME", "ATTITUDE_TYPE")
_HEADER_REQUIRED = ("CCSDS_AEM_VERS", "CREATION_DATE", "ORIGINATOR")
_TIME_RE = re.compile(r"^(\d{4})-(\d{2})-(\d{2})T(\d{2}):(\d{2}):(\d{2}(?:\.\d*)?)Z?$")
_KVN_RE = re.compile(r"^([A-Z][A-Z0-9_]*)\s*=\s*(.*?)\s*$")


class AemFormatError(StereoInputError):
    """A malformed AEM: one line naming the file, the line number and the problem."""


@dataclass(frozen=True, eq=False)
class AemSegment:
    """One AEM segment: metadata (keyword -> value strings), the UTC labels of the data lines,
    and the quaternions in (x, y, z, w) order (Q1 Q2 Q3 QC), as the file's ATTITUDE_DIR gives.

    Parameters
    ----------
    metadata : dict
        Keyword -> value strings of the segment's metadata block.
    epochs_utc : tuple of str
        UTC labels of the data lines.
    quaternions : ndarray, shape (N, 4)
        The data lines' quaternions (x, y, z, w).
    comments : tuple of str, optional
        The segment's COMMENT lines.
    """

    metadata: dict
    epochs_utc: tuple
    quaternions: np.ndarray          #: (N, 4), (x, y, z, w)
    comments: tuple = ()

    def t_s(self, epoch) -> np.ndarray:
        """Offsets of the data lines from ``epoch`` [s] (TAI difference, leap seconds counted).

        Parameters
        ----------
        epoch : sat_dynamics.timescales.Epoch or str
            Reference instant (an ISO string is parsed with ``Epoch.from_iso``).

        Returns
        -------
        ndarray, shape (N,)
        """
        return _offsets_s(self.epochs_utc, epoch)

    def rotation_orbital_from_body(self) -> np.ndarray:
        """Quaternions (x, y, z, w) of the planner's ``R_OB`` (body -> orbital components),
        whatever ATTITUDE_DIR the segment uses; requires the orbital frame and SC_BODY_1 as the
        two frames.

        Returns
        -------
        ndarray, shape (N, 4)
            Quaternions (x, y, z, w) of R_OB; `AemFormatError` for other frames.
        """
        a, b = self.metadata["REF_FRAME_A"], self.metadata["REF_FRAME_B"]
        direction = self.metadata["ATTITUDE_DIR"]
        q = self.quaternions
        inverse = np.concatenate([-q[:, :3], q[:, 3:]], axis=1)
        if {a, b} != {ORBITAL_FRAME_NAME, "SC_BODY_1"}:
            raise AemFormatError(f"AEM frames {a}/{b}: not {ORBITAL_FRAME_NAME} and SC_BODY_1")
        body_to_orbital = (a == "SC_BODY_1") == (direction == "A2B")
        return q if body_to_orbital else inverse


@dataclass(frozen=True, eq=False)
class AemMessage:
    """A parsed AEM: header (keyword -> value) and its segments.

    Parameters
    ----------
    header : dict
        Keyword -> value strings of the header.
    segments : tuple of AemSegment
        The segments in file order.
    comments : tuple of str, optional
        The header's COMMENT lines.
    """

    header: dict
    segments: tuple
    comments: tuple = field(default=())


def _epoch(epoch):
    from sat_dynamics.timescales import Epoch
    if isinstance(epoch, Epoch):
        return epoch
    try:
        return Epoch.from_iso(epoch)
    except ValueError as exc:
        raise StereoInputError(str(exc)) from None


def _offsets_s(labels, epoch):
    from sat_dynamics.timescales import Epoch
    e = _epoch(epoch)
    a1, a2 = e.jd_tai(0.0)
    out = np.empty(len(labels))
    for k, lab in enumerate(labels):
        try:
            b1, b2 = Epoch.from_iso(lab).jd_tai(0.0)
        except ValueError as exc:                     # e.g. second 60 outside a leap second
            raise AemFormatError(str(exc)) from None
        out[k] = ((b1 - a1) + (b2 - a2)) * 86400.0
    return out


def _utc_labels(epoch, t_s):
    """UTC labels ``YYYY-MM-DDThh:mm:ss.ffffff`` of epoch + t_s (microseconds, rounded; a time
    inside a leap second is labelled 23:59:60.ffffff, as UTC and the AEM's time format allow)."""
    import erfa
    e = _epoch(epoch)
    u1, u2 = e.jd_utc(np.atleast_1d(np.asarray(t_s, dtype=float)))
    y, mo, d, hmsf = erfa.d2dtf("UTC", 6, u1, u2)
    return [f"{int(y[k]):04d}-{int(mo[k]):02d}-{int(d[k]):02d}T{int(h):02d}:{int(mi):02d}:{int(sec):02d}.{int(f):06d}"
            for k, (h, mi, sec, f) in enumerate(np.reshape(hmsf, (-1,)).tolist())]


def _fmt_time(label):
    return label if "." in label else label + ".000000"


def _program(plan, step_s):
    """The programme of a plan: `sample_program` of a pair, the plan's own sampler for a
    tri-stereo triplet (`tri_stereo.sample_triplet_program`, which has ``n_views = 3``)."""
    return sample_program(plan, step_s) if getattr(plan, "n_views", 2) == 2 else plan.program(step_s)


def check_kvn_value(name, value):
    """A KVN value must be a non-empty single line without '=' (else `StereoInputError`).

    Parameters
    ----------
    name : str
        The value's name in the message.
    value : object
        The value (its str() is checked).
    """
    if not str(value).strip() or any(c in str(value) for c in "\n\r="):
        raise StereoInputError(f"AEM {name} must be a non-empty single line without '=' (got {value!r})")


def aem_text(plan: StereoPlan, epoch, step_s: float = 1.0, object_name: str = "SATSIM",
             object_id: str = "UNKNOWN", originator: str = "SATSIM", creation_date=None,
             program=None) -> str:
    """The AEM (KVN, CCSDS 504.0-B-1) of a plan's attitude programme.

    Parameters
    ----------
    plan : StereoPlan or RealStereoPlan
        A plan with a timeline (a real-geometry plan's t = 0 is its ephemeris epoch).
    epoch : sat_dynamics.timescales.Epoch or str
        UTC instant of the plan's t = 0.
    step_s : float, optional
        Sampling step of the programme [s] (`sample_program`; t_k2 appended).
    object_name, object_id, originator : str, optional
        OBJECT_NAME, OBJECT_ID (international designator, or UNKNOWN), ORIGINATOR.
    creation_date : str, optional
        CREATION_DATE (UTC ISO); default now.
    program : Program, optional
        An already sampled programme (then ``step_s`` is ignored).

    Returns
    -------
    str
        The message text.
    """
    for name, v in (("object_name", object_name), ("object_id", object_id), ("originator", originator)):
        check_kvn_value(name, v)
    prog = _program(plan, step_s) if program is None else program
    q_ob = body_quaternion(prog.angles_rad)                 # R_OB: body -> orbital components
    q = np.concatenate([-q_ob[:, :3], q_ob[:, 3:]], axis=1)  # A2B with A = orbital, B = body
    labels = _utc_labels(epoch, prog.t_s)
    if creation_date is None:
        creation_date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S")
    tl = plan.timeline
    meta = {
        "OBJECT_NAME": object_name, "OBJECT_ID": object_id, "CENTER_NAME": "EARTH",
        "REF_FRAME_A": ORBITAL_FRAME_NAME, "REF_FRAME_B": "SC_BODY_1", "ATTITUDE_DIR": "A2B",
        "TIME_SYSTEM": "UTC", "START_TIME": _fmt_time(labels[0]), "STOP_TIME": _fmt_time(labels[-1]),
        "ATTITUDE_TYPE": "QUATERNION", "QUATERNION_TYPE": "LAST",
        "INTERPOLATION_METHOD": "LINEAR", "INTERPOLATION_DEGREE": "1",
    }
    # a paper plan (`planner.StereoPlan`) has a method; a real-geometry plan
    # (`real_planner.RealStereoPlan`, same timeline and programme) an Earth model
    method = getattr(plan.options, "method", None)
    kind = (f"paper B (satsim stereo_planner), method {method}" if method is not None else
            f"{plan.strip.name!r} on the real orbit (satsim stereo_planner, "
            f"{plan.options.earth_model})")
    what = "stereo pair" if getattr(plan, "n_views", 2) == 2 else "tri-stereo triplet"
    lines = ["CCSDS_AEM_VERS = 1.0",
             f"COMMENT {what} programme of {kind}, "
             f"feasible {'yes' if plan.feasibility.feasible else 'no'}",
             f"CREATION_DATE = {creation_date}", f"ORIGINATOR = {originator}", "", "META_START",
             f"COMMENT REF_FRAME_A {ORBITAL_FRAME_NAME}: X along-track, Y orbit normal, Z zenith "
             "(paper B section 4)",
             "COMMENT ATTITUDE_DIR A2B: v_B = q v_A q*, q = (Q1 Q2 Q3 QC), QC scalar",
             "COMMENT images " + _spans_text(epoch, tl)]
    lines += [f"{k} = {meta[k]}" for k in _META_ORDER if k in meta]
    lines += ["META_STOP", "", "DATA_START"]
    for lab, row in zip(labels, q):
        lines.append(_fmt_time(lab) + " " + " ".join(f"{v: .16f}" for v in row))
    lines += ["DATA_STOP", ""]
    return "\n".join(lines)


def _spans_text(epoch, tl):
    """``A to B and C to D`` (a pair) or ``A to B, C to D and E to F`` (a triplet, whose timeline
    has ``image_spans_s``): the images' first and last line times, UTC."""
    spans = getattr(tl, "image_spans_s", ((tl.t_n1_s, tl.t_k1_s), (tl.t_n2_s, tl.t_k2_s)))
    parts = [f"{_fmt_time(_utc_labels(epoch, [a])[0])} to {_fmt_time(_utc_labels(epoch, [b])[0])}"
             for a, b in spans]
    return ", ".join(parts[:-1]) + " and " + parts[-1]


def write_aem(path, plan: StereoPlan, epoch, step_s: float = 1.0, **kw):
    """Write `aem_text` to ``path``; returns ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    plan : StereoPlan
        A plan with a timeline.
    epoch : sat_dynamics.timescales.Epoch or str
        UTC instant of the plan's t = 0.
    step_s : float, optional
        Sampling step of the programme [s].
    **kw
        The other options of `aem_text`.

    Returns
    -------
    str or os.PathLike
        ``path``.
    """
    text = aem_text(plan, epoch, step_s, **kw)
    with open(path, "w", encoding="ascii") as fh:
        fh.write(text)
    return path


def parse_aem(text: str, source: str = "<aem>") -> AemMessage:
    """Parse an AEM in KVN (CCSDS 504.0-B-1 or -B-2, ATTITUDE_TYPE QUATERNION).

    Parameters
    ----------
    text : str
        The message.
    source : str, optional
        Name used in error messages.

    Returns
    -------
    AemMessage

    Raises
    ------
    AemFormatError
        One line ``<source>:<line>: <problem>`` for a malformed message: missing header or
        metadata keywords, unknown keywords, sections out of order, unsupported ATTITUDE_TYPE,
        data lines without 5 fields, non-numeric or non-unit quaternions, bad or unordered
        time tags, times outside START_TIME..STOP_TIME.
    """
    def err(n, msg):
        return AemFormatError(f"{source}:{n}: {msg}")

    header, comments, segments = {}, [], []
    state, meta, mcomm, labels, quats, vers2 = "header", None, [], [], [], False
    n = 0
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("COMMENT"):
            (comments if state == "header" else mcomm).append(line[7:].strip())
            continue
        if line in ("META_START", "META_STOP", "DATA_START", "DATA_STOP"):
            expected = {"META_START": ("header", "after_data"), "META_STOP": ("meta",),
                        "DATA_START": ("after_meta",), "DATA_STOP": ("data",)}[line]
            if state not in expected:
                raise err(n, f"{line} out of order")
            if line == "META_START":
                missing = [k for k in _HEADER_REQUIRED if k not in header]
                if missing:
                    raise err(n, f"header lacks {', '.join(missing)}")
                meta, mcomm, labels, quats, state = {}, [], [], [], "meta"
            elif line == "META_STOP":
                missing = [k for k in _META_REQUIRED if k not in meta]
                if missing:
                    raise err(n, f"metadata lacks {', '.join(missing)}")
                if meta["ATTITUDE_TYPE"] != "QUATERNION":
                    raise err(n, f"ATTITUDE_TYPE {meta['ATTITUDE_TYPE']} not supported (QUATERNION only)")
                if meta["TIME_SYSTEM"] != "UTC":
                    raise err(n, f"TIME_SYSTEM {meta['TIME_SYSTEM']} not supported (UTC only)")
                if meta["ATTITUDE_DIR"] not in ("A2B", "B2A"):
                    raise err(n, f"ATTITUDE_DIR must be A2B or B2A (got {meta['ATTITUDE_DIR']})")
                qtype = meta.get("QUATERNION_TYPE", "LAST" if vers2 else None)
                if qtype not in ("FIRST", "LAST"):
                    raise err(n, "QUATERNION_TYPE must be FIRST or LAST (required in version 1)")
                meta["QUATERNION_TYPE"] = qtype
                start, stop = (_check_time(meta[k], lambda m: err(n, f"{k}: {m}"))
                               for k in ("START_TIME", "STOP_TIME"))
                if stop < start:
                    raise err(n, "STOP_TIME before START_TIME")
                state = "after_meta"
            elif line == "DATA_START":
                state = "data"
            else:
                if not labels:
                    raise err(n, "segment without data lines")
                q = np.array(quats)
                if meta["QUATERNION_TYPE"] == "FIRST":
                    q = q[:, [1, 2, 3, 0]]
                segments.append(AemSegment(dict(meta), tuple(labels), q, tuple(mcomm)))
                state = "after_data"
            continue
        if state == "data":
            parts = line.split()
            if len(parts) != 5:
                raise err(n, f"data line needs a time and 4 quaternion components (got {len(parts)} fields)")
            t = _check_time(parts[0], lambda m: err(n, m))
            try:
                q = [float(v) for v in parts[1:]]
            except ValueError:
                raise err(n, f"non-numeric quaternion component in {' '.join(parts[1:])!r}") from None
            if not all(math.isfinite(v) for v in q):
                raise err(n, "non-finite quaternion component")
            norm = math.sqrt(sum(v * v for v in q))
            if abs(norm - 1.0) > 1e-6:
                raise err(n, f"quaternion not unit (norm {norm:.9g})")
            if labels and t <= _check_time(labels[-1], lambda m: err(n, m)):
                raise err(n, f"time {parts[0]} not after the previous line's")
            lo = _check_time(meta["START_TIME"], lambda m: err(n, m))
            hi = _check_time(meta["STOP_TIME"], lambda m: err(n, m))
            if not lo <= t <= hi:
                raise err(n, f"time {parts[0]} outside START_TIME..STOP_TIME")
            labels.append(parts[0])
            quats.append(q)
            continue
        m = _KVN_RE.match(line)
        if m is None:
            raise err(n, f"not a KEYWORD = value line: {line[:60]!r}")
        key, value = m.group(1), m.group(2)
        if state == "header":
            if key not in _HEADER_REQUIRED:
                raise err(n, f"unknown header keyword {key}")
            if key == "CCSDS_AEM_VERS":
                if value not in ("1.0", "2.0"):
                    raise err(n, f"CCSDS_AEM_VERS {value} not supported (1.0 or 2.0)")
                vers2 = value == "2.0"
            header[key] = value
        elif state == "meta":
            if key not in _META_ORDER:
                raise err(n, f"unknown metadata keyword {key}")
            if key in meta:
                raise err(n, f"metadata keyword {key} repeated")
            meta[key] = value
        else:
            raise err(n, f"keyword {key} outside header/metadata")
    if "CCSDS_AEM_VERS" not in header:
        raise err(max(n, 1), "not an AEM: no CCSDS_AEM_VERS line")
    if state != "after_data":
        raise err(n, f"incomplete message (ends inside the {state.replace('_', ' ')} section)"
                  if state != "header" else "no segment (META_START) in the message")
    return AemMessage(header, tuple(segments), tuple(comments))


def _check_time(label, err):
    """Ordering key of a UTC label, (year, month, day, hour, minute, second, microsecond): UTC
    labels order as these tuples, a leap second (second 60) included; a bad label raises
    ``err(message)``."""
    m = _TIME_RE.match(label)
    if m is None:
        raise err(f"time {label!r} is not YYYY-MM-DDThh:mm:ss[.f] (UTC)")
    y, mo, d, h, mi = (int(m.group(k)) for k in range(1, 6))
    sec = m.group(6)
    whole, _, frac = sec.partition(".")
    try:
        datetime.datetime(y, mo, d, h, mi, min(int(whole), 59))
    except ValueError as exc:
        raise err(f"time {label!r}: {exc}") from None
    if int(whole) > 60:
        raise err(f"time {label!r}: seconds {whole} > 60")
    us = int((frac + "000000")[:6]) if frac else 0
    return (y, mo, d, h, mi, int(whole), us)


def read_aem(path) -> AemMessage:
    """`parse_aem` of a file; an unreadable file is an `AemFormatError` (one line).

    Parameters
    ----------
    path : str or os.PathLike
        The AEM file (ASCII).

    Returns
    -------
    AemMessage
        The parsed message.
    """
    try:
        with open(path, encoding="ascii") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise AemFormatError(f"{path}: cannot read AEM ({exc.__class__.__name__}: {exc})") from None
    return parse_aem(text, os.fspath(path))


# ------------------------------------------------------------------------------------ CSV
_PROGRAM_COLUMNS = ("t_s", "utc", "phase", "pitch_deg", "roll_deg", "yaw_deg", "pitch_rate_deg_s",
                    "roll_rate_deg_s", "yaw_rate_deg_s", "pitch_accel_deg_s2", "roll_accel_deg_s2",
                    "yaw_accel_deg_s2", "q_ob_x", "q_ob_y", "q_ob_z", "q_ob_w")
#: phase codes of `Program.phase`: a pair uses 0-2, a tri-stereo triplet 0-4
_PHASES = ("image1", "retarget", "image2", "retarget", "image3")


def program_csv_text(plan: StereoPlan, epoch=None, step_s: float = 1.0, program=None) -> str:
    """The attitude programme as CSV: one row per sample.

    Columns: t_s (plan time, s from t = 0), utc (epoch + t; empty without an epoch), phase
    (image1, retarget, image2; a triplet: then retarget, image3), pitch/roll/yaw [deg] (B-4 sequence, relative to the orbital
    frame), their rates [deg/s] and accelerations [deg/s^2] (angle derivatives as the planner
    programmes them), q_ob_x..w: quaternion of R_OB (body -> orbital components, scalar last).

    Parameters
    ----------
    plan : StereoPlan
        A plan with a timeline.
    epoch : Epoch or str, optional
        UTC instant of t = 0.
    step_s : float, optional
        Sampling step [s].
    program : Program, optional
        An already sampled programme (then ``step_s`` is ignored).

    Returns
    -------
    str
        The CSV text, header row first.
    """
    prog = _program(plan, step_s) if program is None else program
    q = body_quaternion(prog.angles_rad)
    utc = [_fmt_time(v) + "Z" for v in _utc_labels(epoch, prog.t_s)] if epoch is not None \
        else [""] * prog.t_s.size
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(_PROGRAM_COLUMNS)
    a, r, c = np.degrees(prog.angles_rad), np.degrees(prog.rates_rad_s), np.degrees(prog.accels_rad_s2)
    for k in range(prog.t_s.size):
        w.writerow([repr(float(prog.t_s[k])), utc[k], _PHASES[int(prog.phase[k])]]
                   + [repr(float(v)) for v in (*a[k], *r[k], *c[k], *q[k])])
    return buf.getvalue()


def write_program_csv(path, plan: StereoPlan, epoch=None, step_s: float = 1.0, program=None):
    """Write `program_csv_text` to ``path``; returns ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    plan : StereoPlan
        A plan with a timeline.
    epoch : Epoch or str, optional
        UTC instant of t = 0.
    step_s : float, optional
        Sampling step [s].
    program : Program, optional
        An already sampled programme (then ``step_s`` is ignored).

    Returns
    -------
    str or os.PathLike
        ``path``.
    """
    with open(path, "w", encoding="ascii") as fh:
        fh.write(program_csv_text(plan, epoch, step_s, program))
    return path


# -------------------------------------------------------------------------------- metrics
def pair_metrics(sat1_m, sat2_m, ground_m, up=None, focal_length_m=None, pixel_pitch_m=None) -> dict:
    """Stereo geometry of two views of one ground point (any Earth model, Earth-fixed vectors).

    Parameters
    ----------
    sat1_m, sat2_m : array_like, shape (3,)
        Spacecraft positions at the two views [m], in one Earth-fixed frame.
    ground_m : array_like, shape (3,)
        The ground point [m], same frame.
    up : array_like, shape (3,), optional
        Local vertical at the ground point (default radial, ``ground / |ground|``; give the
        ellipsoid normal on an ellipsoid).
    focal_length_m, pixel_pitch_m : float, optional
        Camera; with both, the ground sample distances are added.

    Returns
    -------
    dict
        ``convergence_angle_deg`` (angle between the two lines of sight at the ground point),
        ``base_m`` (|sat1 - sat2|), ``height_m`` (mean height of the two positions above the
        ground point along ``up``), ``base_to_height`` (B/H = base / height), per view j = 1, 2:
        ``slant_range_j_m``, ``incidence_j_deg`` (line of sight from the local vertical); with
        the camera: ``gsd_j_m`` = slant range x pixel pitch / focal length (across the line of
        sight) and ``gsd_ground_j_m`` = gsd_j / cos(incidence) (on the ground, in the plane of
        incidence).
    """
    s1, s2, gp = (np.asarray(v, dtype=float) for v in (sat1_m, sat2_m, ground_m))
    u = gp / np.linalg.norm(gp) if up is None else np.asarray(up, dtype=float) / np.linalg.norm(up)
    out = {}
    los = []
    for j, s in ((1, s1), (2, s2)):
        d = s - gp
        rng = float(np.linalg.norm(d))
        los.append(d / rng)
        out[f"slant_range_{j}_m"] = rng
        out[f"incidence_{j}_deg"] = math.degrees(math.acos(max(-1.0, min(1.0, float(d @ u) / rng))))
    out["convergence_angle_deg"] = math.degrees(math.acos(max(-1.0, min(1.0, float(los[0] @ los[1])))))
    out["base_m"] = float(np.linalg.norm(s1 - s2))
    out["height_m"] = float(0.5 * ((s1 - gp) @ u + (s2 - gp) @ u))
    out["base_to_height"] = out["base_m"] / out["height_m"]
    if focal_length_m is not None and pixel_pitch_m is not None:
        if not (focal_length_m > 0 and pixel_pitch_m > 0):
            raise StereoInputError("focal length and pixel pitch must be > 0 m")
        for j in (1, 2):
            gsd = out[f"slant_range_{j}_m"] * pixel_pitch_m / focal_length_m
            out[f"gsd_{j}_m"] = gsd
            out[f"gsd_ground_{j}_m"] = gsd / math.cos(math.radians(out[f"incidence_{j}_deg"]))
    return out


def stereo_metrics(plan: StereoPlan, epoch=None, focal_length_m=None, pixel_pitch_m=None) -> dict:
    """Stereo metrics of a plan at the strip's centre line, from the planned attitude.

    The geometry is the verification's (`stereo_planner.verification`: circular orbit, rotating
    spherical Earth, the planned angles' body -z boresight cast to the sphere), independent of
    the planner's formulas; `pair_metrics` gives the numbers.

    Parameters
    ----------
    plan : StereoPlan
        A plan with images.
    epoch : Epoch or str, optional
        UTC instant of t = 0 (adds the UTC times of the views).
    focal_length_m, pixel_pitch_m : float, optional
        Camera, for the ground sample distances.

    Returns
    -------
    dict
        Plan verdict, view times, the programmed angles at the centre line [deg], the look
        (off-nadir) angles [deg] and the entries of `pair_metrics`.
    """
    from .planner import look_angle
    from .verification import _Scene, boresight_ground_points
    if plan.images is None:
        raise StereoInputError("plan has no images (no root of (11)): no stereo metrics")
    task = plan.task
    scene = _Scene(task)
    c = plan.images[0].angles_rad.shape[0] // 2
    out = {"feasible": plan.feasibility.feasible, "reason": plan.feasibility.reason,
           "method": plan.options.method, "centre_line": c + 1}
    sats, grounds = [], []
    for j, im in ((1, plan.images[0]), (2, plan.images[1])):
        t = float(im.t_s[c])
        p, r, y = (float(v) for v in im.angles_rad[c])
        pos, _ = scene.sc_inertial(np.array([t]))
        sats.append(scene.to_greenwich(pos, np.array([t]))[0])
        gp = boresight_ground_points(task, [t], [p], [r], [y])[0] * task.earth_radius_m
        grounds.append(gp)
        out[f"t_view_{j}_s"] = t
        if epoch is not None:
            out[f"utc_view_{j}"] = _fmt_time(_utc_labels(epoch, [t])[0]) + "Z"
        out[f"pitch_{j}_deg"], out[f"roll_{j}_deg"], out[f"yaw_{j}_deg"] = (math.degrees(v) for v in (p, r, y))
        out[f"look_angle_{j}_deg"] = math.degrees(float(look_angle(p, r)))
    out["ground_point_separation_m"] = float(np.linalg.norm(grounds[0] - grounds[1]))
    out.update(pair_metrics(sats[0], sats[1], grounds[0], None, focal_length_m, pixel_pitch_m))
    return out


def metrics_csv_text(metrics: dict) -> str:
    """Metrics as a two-column CSV (quantity, value); units are in the quantity names.

    Parameters
    ----------
    metrics : dict
        Quantity -> value (`stereo_metrics`).

    Returns
    -------
    str
        The CSV text.
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(("quantity", "value"))
    for k, v in metrics.items():
        w.writerow((k, repr(float(v)) if isinstance(v, (float, np.floating)) else v))
    return buf.getvalue()


def write_metrics(directory, metrics: dict, stem: str = "metrics"):
    """Write ``<stem>.csv`` and ``<stem>.json`` into ``directory``; returns both paths.

    Parameters
    ----------
    directory : str
        The output folder.
    metrics : dict
        Quantity -> value (`stereo_metrics`); non-finite floats become null in the JSON.
    stem : str, optional
        File name without extension.

    Returns
    -------
    csv_path, json_path : str
        The two files written.
    """
    pc, pj = os.path.join(directory, stem + ".csv"), os.path.join(directory, stem + ".json")
    with open(pc, "w", encoding="ascii") as fh:
        fh.write(metrics_csv_text(metrics))
    with open(pj, "w", encoding="ascii") as fh:
        json.dump({k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                   for k, v in metrics.items()}, fh, indent=1, allow_nan=False)
    return pc, pj
