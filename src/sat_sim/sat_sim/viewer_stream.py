"""The derived topics of a bag (the contract's `Topic.derived_from`): what the recorder computes
from the truth it records and writes beside it, so a bag opens in Foxglove with something to look
at and plots need no offline step. ROS-agnostic: raw CDR in, (topic, log time [ns], raw CDR) out;
the geometry is `sat_sim.viewer`'s, the wire format `sat_sim.cdr`'s.

- /tf_static (once, at the first truth tick): the body-fixed mounts (`viewer.static_mounts`);
- /tf: eci -> ecef, eci -> orbital, orbital -> body, at the ticks that start each
  `viewer.tf_period_s` of sim time (0: every tick);
- /attitude/angles, /attitude/rates, /attitude/margin/angle, /attitude/margin/rate: every tick
  (R1-R3 are judged per tick), from `viewer.attitude_series`;
- /viewer/scene: the Earth (sphere and graticule, ecef), the osculating orbit (eci), the body
  shape and axes (body) and, with a camera, its boresight, at the first tick and every
  `viewer.scene_period_s` (the same markers again, so a view that seeks finds them);
- /viewer/vectors: field, Sun and dipole arrows in the orbital frame and, with a camera, the
  boresight ray to the ground and its ground point, every `viewer.marker_period_s`.

Ticks are processed in batches (vectorised) once the truth is `LAG_TICKS` ahead of them, so the
field and dipole of the tick have arrived; `flush(final=True)` (the recorder's close) processes
the rest. A batch not yet written when the recorder is killed is lost with it (the recorded truth
is not: the derived topics can be recomputed from it).
"""
import numpy as np

from sat_common.cdr import decode_odometry, decode_vector3_stamped
from sat_common.requirement import REQUIREMENT
from sat_common.simtime import seconds_to_ns

from . import cdr
from . import viewer as V

BATCH_TICKS = 100
LAG_TICKS = 5
TRUTH = "/truth/odom"
FIELD = "/environment/magnetic_field"
DIPOLE = "/actuators/dipole_cmd"
ATTITUDE_TOPICS = {"/attitude/angles": ("angles_deg", "orbital"), "/attitude/rates": ("rates_deg_s", "body"),
                   "/attitude/margin/angle": ("angle_margin", "orbital"),
                   "/attitude/margin/rate": ("rate_margin", "body")}
AXIS_LENGTH_M = 1.5
ARROW_SCALE = (0.03, 0.08, 0.15)      # shaft diameter, head diameter, head length [m]
FIELD_ARROW_M = 2.5
SUN_ARROW_M = 3.0
DIPOLE_M_PER_AM2 = 0.2                # 10 A m^2 (the paper's limit) draws 2 m
COLORS = {"x": (0.9, 0.1, 0.1, 1.0), "y": (0.1, 0.8, 0.1, 1.0), "z": (0.2, 0.4, 1.0, 1.0),
          "field": (0.9, 0.2, 0.9, 1.0), "sun": (1.0, 0.85, 0.1, 1.0), "eclipse": (0.4, 0.4, 0.4, 1.0),
          "dipole": (0.1, 0.9, 0.9, 1.0), "camera": (1.0, 0.5, 0.0, 1.0),
          "earth": (0.15, 0.35, 0.75, 1.0), "graticule": (0.85, 0.85, 0.85, 0.7),
          "orbit": (1.0, 0.85, 0.2, 1.0)}


class _Sampler:
    """Selects the first tick at or after every multiple of a period [ns] (0: every tick)."""

    def __init__(self, period_ns):
        self.period_ns = int(period_ns)
        self.next_ns = None

    def take(self, t_ns):
        if self.next_ns is not None and t_ns < self.next_ns:
            return False
        self.next_ns = (t_ns // self.period_ns + 1) * self.period_ns if self.period_ns > 0 else t_ns + 1
        return True


def _arrow(ns, mid, frame, vec, color, text_id=None, label=""):
    out = [cdr.Marker(ns, mid, cdr.ARROW, frame, scale=ARROW_SCALE, color=color,
                      points=[(0.0, 0.0, 0.0), tuple(vec)])]
    if text_id is not None:
        out.append(cdr.Marker(ns, text_id, cdr.TEXT_VIEW_FACING, frame, scale=(0.0, 0.0, 0.25), color=color,
                              position=tuple(1.08 * np.asarray(vec, dtype=float)), text=label))
    return out


class ViewerStream:
    """Derived topics from the recorded raw truth, field and dipole (see the module docstring).

    Parameters
    ----------
    p : dict
        The recorder's resolved parameters (shared `/**` ones: epoch_utc, earth.*, and
        viewer.tf_period_s, viewer.marker_period_s, viewer.scene_period_s).
    topics : iterable of str
        The derived topics to produce (the others are not computed).
    camera : bool
        Draw the camera's boresight and ground point (a run with an imaging program).
    req : sat_common.requirement constants, optional
        The pointing requirement the markers colour against.
    batch_ticks : int
        Ticks processed at once (the recorder: BATCH_TICKS; the live view fewer, so a watcher
        sees the frames within a few ticks of the truth).
    """

    def __init__(self, p, topics, camera=False, req=REQUIREMENT, batch_ticks=BATCH_TICKS):
        self.topics = set(topics)
        self.batch_ticks = int(batch_ticks)
        self.camera = bool(camera)
        self.req = req
        self.epoch_utc = p["epoch_utc"]
        self.mu = p["earth.mu_m3_s2"]
        self.theta0, self.earth_rate = V.earth_rotation(p)
        self.tick_ns = seconds_to_ns(p["time.control_period_s"])
        self.tf = _Sampler(seconds_to_ns(p["viewer.tf_period_s"]))
        self.vectors = _Sampler(seconds_to_ns(p["viewer.marker_period_s"]))
        self.scene = _Sampler(seconds_to_ns(p["viewer.scene_period_s"]))
        self.rows = []              # (t_ns, r, q, v_body, omega) not yet processed
        self.field = {}             # t_ns -> field in body axes [T]
        self.dipole = {}            # t_ns -> dipole command in body axes [A m^2]
        self.latest_ns = None
        self.started = False
        self.geometry = V.default_papers_geometry(details=True)
        self._body = V.body_shape(self.geometry)

    def add(self, topic, data):
        """Feed one raw CDR message of a source topic.

        Parameters
        ----------
        topic : str
            The source topic (/truth/odom, the field or the dipole).
        data : bytes
            The CDR message.

        Returns
        -------
        list of (str, int, bytes)
            Derived messages ready (topic, t_ns, CDR), in time order.
        """
        if not cdr.little_endian(data):
            return []
        if topic == TRUTH:
            t_ns, _, _, pos, ori, lin, ang = decode_odometry(data)
            self.rows.append((t_ns, pos, ori, lin, ang))
            self.latest_ns = t_ns if self.latest_ns is None else max(self.latest_ns, t_ns)
            if len(self.rows) >= self.batch_ticks + LAG_TICKS:
                return self.flush()
        elif topic in (FIELD, DIPOLE):
            t_ns, _, vec = decode_vector3_stamped(data)   # MagneticField: the same head
            (self.field if topic == FIELD else self.dipole)[t_ns] = vec
        return []

    def flush(self, final=False):
        """Process the buffered ticks (all of them when `final`, else those LAG_TICKS behind the
        newest truth).

        Parameters
        ----------
        final : bool, optional
            Process every buffered tick (at the end of the run).

        Returns
        -------
        list of (str, int, bytes)
            Derived messages (topic, t_ns, CDR), in time order.
        """
        if not self.rows:
            return []
        self.rows.sort(key=lambda row: row[0])
        horizon = None if final else self.latest_ns - LAG_TICKS * self.tick_ns
        n = len(self.rows) if final else sum(1 for row in self.rows if row[0] <= horizon)
        batch, self.rows = self.rows[:n], self.rows[n:]
        if not batch:
            return []
        out = self._process(batch)
        last = batch[-1][0]
        for d in (self.field, self.dipole):
            for k in [k for k in d if k <= last]:
                del d[k]
        return out

    # --- the topics ---------------------------------------------------------------------------
    def _process(self, batch):
        t_ns = np.array([row[0] for row in batch], dtype=np.int64)
        t_s = t_ns / 1e9
        r = np.array([row[1] for row in batch])
        q = np.array([row[2] for row in batch])
        v_body = np.array([row[3] for row in batch])
        omega = np.array([row[4] for row in batch])
        v_eci = V.quat_rotate(q, v_body).reshape(-1, 3)
        per_tick = [[] for _ in batch]
        if not self.started:
            self.started = True
            if "/tf_static" in self.topics:
                per_tick[0].append(("/tf_static", cdr.tf_message(int(t_ns[0]), V.static_mounts(self.geometry))))
        if self.topics & set(ATTITUDE_TOPICS):
            att = V.attitude_series(r, q, omega, v_body, self.req)
            for topic, (key, frame) in ATTITUDE_TOPICS.items():
                if topic in self.topics:
                    for i, row in enumerate(att[key]):
                        per_tick[i].append((topic, cdr.vector3_stamped(int(t_ns[i]), frame, row)))
        if "/tf" in self.topics:
            sel = [i for i in range(len(batch)) if self.tf.take(int(t_ns[i]))]
            if sel:
                frames = V.frame_transforms(t_s[sel], r[sel], v_eci[sel], q[sel], self.theta0, self.earth_rate)
                for j, i in enumerate(sel):
                    tfs = [(pa, ch, tr[j], rot[j]) for pa, ch, tr, rot in frames]
                    per_tick[i].append(("/tf", cdr.tf_message(int(t_ns[i]), tfs)))
        if "/viewer/scene" in self.topics:
            for i in range(len(batch)):
                if self.scene.take(int(t_ns[i])):
                    per_tick[i].append(("/viewer/scene", cdr.marker_array(int(t_ns[i]), self._scene(r[i], v_eci[i]))))
        if "/viewer/vectors" in self.topics:
            sel = [i for i in range(len(batch)) if self.vectors.take(int(t_ns[i]))]
            if sel:
                nan3 = (np.nan, np.nan, np.nan)
                field = np.array([self.field.get(int(t_ns[i]), nan3) for i in sel])
                dip = np.array([self.dipole.get(int(t_ns[i]), nan3) for i in sel])
                vec = V.scene_vectors(t_s[sel], r[sel], v_eci[sel], q[sel], field, dip, self.epoch_utc)
                for j, i in enumerate(sel):
                    per_tick[i].append(("/viewer/vectors", cdr.marker_array(int(t_ns[i]), self._vectors(vec, j))))
        return [(topic, int(t_ns[i]), data) for i, msgs in enumerate(per_tick) for topic, data in msgs]

    def _scene(self, r, v):
        R = V.R_EARTH_M
        m = [cdr.Marker("earth", 0, cdr.SPHERE, "ecef", scale=(2 * R, 2 * R, 2 * R), color=COLORS["earth"]),
             cdr.Marker("earth", 1, cdr.LINE_LIST, "ecef", scale=(15e3, 0.0, 0.0), color=COLORS["graticule"],
                        points=V.graticule(R)),
             cdr.Marker("orbit", 0, cdr.LINE_STRIP, "eci", scale=(10e3, 0.0, 0.0), color=COLORS["orbit"],
                        points=V.osculating_orbit(r, v, self.mu)),
             cdr.Marker("body", 0, cdr.TRIANGLE_LIST, "body", color=(1.0, 1.0, 1.0, 1.0),
                        points=self._body[0], colors=self._body[1])]
        for k, axis in enumerate("xyz"):
            tip = np.zeros(3)
            tip[k] = AXIS_LENGTH_M
            m += _arrow("body_axes", k, "body", tip, COLORS[axis], 10 + k, axis)
        if self.camera:
            m += _arrow("camera", 0, "camera", (0.0, 0.0, AXIS_LENGTH_M), COLORS["camera"], 10, "camera")
        return m

    def _vectors(self, vec, j):
        m = []
        if np.all(np.isfinite(vec["field_orbital"][j])):
            m += _arrow("vectors", 0, "orbital", FIELD_ARROW_M * vec["field_orbital"][j], COLORS["field"], 10, "B")
        lit = bool(vec["sunlit"][j])
        m += _arrow("vectors", 1, "orbital", SUN_ARROW_M * vec["sun_orbital"][j], COLORS["sun" if lit else "eclipse"],
                    11, "Sun" if lit else "Sun (eclipse)")
        dip = vec["dipole_orbital"][j]
        if np.all(np.isfinite(dip)) and np.linalg.norm(dip) > 1e-9:
            m += _arrow("vectors", 2, "orbital", DIPOLE_M_PER_AM2 * dip, COLORS["dipole"], 12, "m")
        else:
            m += [cdr.Marker("vectors", k, cdr.ARROW, "orbital", action=cdr.DELETE) for k in (2, 12)]
        if self.camera:
            rng = vec["boresight_range_m"][j]
            if np.isfinite(rng):
                m += [cdr.Marker("footprint", 0, cdr.LINE_LIST, "camera", scale=(2e3, 0.0, 0.0),
                                 color=COLORS["camera"], points=[(0.0, 0.0, 0.0), (0.0, 0.0, rng)]),
                      cdr.Marker("footprint", 1, cdr.SPHERE, "camera", scale=(20e3, 20e3, 20e3),
                                 color=COLORS["camera"], position=(0.0, 0.0, rng))]
            else:
                m += [cdr.Marker("footprint", k, cdr.SPHERE, "camera", action=cdr.DELETE) for k in (0, 1)]
        return m
