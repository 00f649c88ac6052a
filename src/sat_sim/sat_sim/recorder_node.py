"""Recorder node: writes every simulation topic into a rosbag2 bag with MCAP storage (a folder
with metadata.yaml and the .mcap; rosbags' Writer fed with the raw CDR bytes), log time = the
message's sim-time stamp (header stamp, or /clock time for messages without a header).

It reports progress on /satsim/recorder_progress (the dynamics' back-pressure, so a slow disk
cannot make the graph lose messages) every PROGRESS_EVERY_TICKS ticks, and as soon as nothing has
arrived for PROGRESS_IDLE_S (the dynamics waits on it): not every tick, as each report is a
message the dynamics takes on its critical path, and closes the bag once every node's exit stats have
arrived and it holds as many messages per topic as their publishers sent (or after a timeout).
SIGINT/SIGTERM close the bag cleanly. Each topic's offered QoS (the contract's) goes into the
bag's metadata (`sat_sim.bag_qos`), so a replay latches again what was latched.

It also writes the contract's derived topics (`Topic.derived_from`: /tf, /tf_static, the attitude
relative to the orbital frame and its margins, the viewer's markers), computed from the truth it
records by `sat_sim.viewer_stream`, never published on DDS: the graph's own topics, and so the
bit-identity of DDS and in-process runs, are untouched.
"""
import bisect
import json
import struct
import time

from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from sat_common.interface import META_TOPICS, STREAM, TOPIC_BY_NAME, default_recorded_topics
from sat_common.node_support import STOP_DEFERRED, RawSubscriptionBatch, SimNode, msg_class, run_node
from sat_common.parameters import ParameterError
from sat_common.simtime import ns_from_stamp, tick_of_ns
from sat_common.shared_parameters import SHARED

from .bag_append import BagAppender
from .bag_qos import offered_qos_profiles
from .schemas import RECORDER
from .viewer_stream import ViewerStream

String = msg_class("std_msgs/msg/String")
_UNSTAMPED = {"std_msgs/msg/String"}
_TIME = struct.Struct("<iI")
# recorder parameter `compression` -> rosbags' mode (STORAGE: the MCAP writer's chunk compression)
COMPRESSION = {"chunk": CompressionMode.STORAGE, "message": CompressionMode.MESSAGE}
PROGRESS_EVERY_TICKS = 25     # report every 25 ticks recorded ...
PROGRESS_IDLE_S = 0.02        # ... and whenever nothing arrived for 20 ms of wall time


def cdr_stamp_ns(data):
    """Sim-time stamp of a CDR message whose first field is a builtin_interfaces/Time (every
    Header-first message and rosgraph_msgs/Clock), or None.

    Parameters
    ----------
    data : bytes
        The CDR message (encapsulation header first).

    Returns
    -------
    int or None
        The stamp [ns].
    """
    if len(data) < 12 or data[1] not in (0, 1):
        return None
    sec, nsec = _TIME.unpack_from(data, 4) if data[1] == 1 else struct.unpack_from(">iI", data, 4)
    return ns_from_stamp(sec, nsec) if sec >= 0 and nsec < 1_000_000_000 else None


CLOCK_SOURCES_KEPT = 4096     # /clock source stamps kept for the unstamped messages' log times


def log_time_ns(node, topic, data, stamped, source_ns=None):
    """Log time [ns] of a raw message as the bag holds it: its header stamp, or for a message
    without one (`stamped` false, or no valid stamp) the sim time of the last /clock published
    before it, by the source stamps (`node.clock_sources`, kept when `source_ns` is given: a
    reader's delivery of one writer can lag behind another's, so what was taken last is not
    what was published last), else of the last /clock taken (`node.clock_ns`).

    Parameters
    ----------
    node : RecorderNode
        The recorder (its `clock_ns` is read, and set by a /clock message).
    topic : str
        The message's topic.
    data : bytes
        The serialized (CDR) message.
    stamped : bool
        Whether the message type has a header stamp (or, for /clock, a time) first.
    source_ns : int, optional
        The message's source stamp [ns] (the system clock's at its publication).

    Returns
    -------
    int
        Log time [ns] of sim time.
    """
    t_ns = cdr_stamp_ns(data) if stamped else None
    sources = getattr(node, "clock_sources", None) if source_ns else None
    if t_ns is None:
        if sources:
            i = bisect.bisect_right(sources, source_ns, key=lambda c: c[0])
            if i > 0:
                return sources[i - 1][1]
        return node.clock_ns
    if topic == "/clock":
        node.clock_ns = t_ns
        if sources is not None:
            sources.append((source_ns, t_ns))
            if len(sources) > 2 * CLOCK_SOURCES_KEPT:
                del sources[:-CLOCK_SOURCES_KEPT]
    return t_ns


class UntilNextClock:
    """Messages without a header (/controller/mode) held until a /clock published after them has
    been taken, so that the /clock published just before them (their log time, `log_time_ns`)
    is sure to have been taken too: one writer's messages reach a reader in order, so once a
    later /clock is in, every earlier one is. Without the hold, a /clock delivered after the
    mode that follows it (seen with two composed runs side by side on 2 cores) logged the mode
    one tick early.
    """

    def __init__(self):
        self.held = []              # (topic, source ns, bytes), in hand-on order
        self.newest_clock_ns = None  # source stamp of the newest /clock taken

    def hold(self, topic, source_ns, data):
        """Hold a message without a header unless a /clock published after it is already in.

        Parameters
        ----------
        topic : str
            Its topic.
        source_ns : int or None
            Its source stamp [ns] (None: cannot be ordered, not held).
        data : bytes
            The CDR message.

        Returns
        -------
        bool
            True when held (the caller records it later, from `clock_taken` or `release`).
        """
        if source_ns is None or (self.newest_clock_ns is not None and source_ns < self.newest_clock_ns):
            return False
        self.held.append((topic, source_ns, data))
        return True

    def clock_taken(self, source_ns):
        """A /clock was taken: the held messages published before it, now ready to record.

        Parameters
        ----------
        source_ns : int
            The /clock's source stamp [ns].

        Returns
        -------
        list of (str, int, bytes)
            (topic, source ns, bytes) released, in hand-on order.
        """
        if self.newest_clock_ns is None or source_ns > self.newest_clock_ns:
            self.newest_clock_ns = source_ns
        ready = [m for m in self.held if m[1] < source_ns]
        if ready:
            self.held = [m for m in self.held if m[1] >= source_ns]
        return ready

    def release(self):
        """Every held message (no later /clock will come: the end of the recording).

        Returns
        -------
        list of (str, int, bytes)
            (topic, source ns, bytes), in hand-on order.
        """
        ready, self.held = self.held, []
        return ready


def derived_messages(node, topic, data):
    """[(topic, t_ns, bytes)] that `node.viewer` (a ViewerStream) derives from one raw source
    message. A malformed one yields none and is counted (`viewer_undecodable`): the source is
    recorded or forwarded as it came. A narrow catch: a stop request raised by the signal
    handler inside the callback must reach run_node.

    Parameters
    ----------
    node : RecorderNode
        The recorder (its `viewer` derives, its fault counts take the malformed ones).
    topic : str
        The source message's topic.
    data : bytes
        The serialized (CDR) source message.

    Returns
    -------
    list of (str, int, bytes)
        The derived messages: topic, log time [ns], serialized message.
    """
    try:
        return node.viewer.add(topic, data)
    except (struct.error, ValueError, IndexError):
        node.count_fault("viewer_undecodable")
        return []


class RecorderNode(SimNode):
    """ROS 2 node ``recorder``: records the run's topics into an MCAP bag in rosbag2 layout (raw CDR,
    stamped with sim time), computes the viewer's derived topics (sat_sim.viewer_stream) and
    closes once every node's exit stats are in and their published counts are recorded (or after
    close_timeout_s).

    Parameters
    ----------
    **node_kwargs
        Keyword arguments of rclpy.node.Node (parameter_overrides, ...).
    """
    # it waits on its subscriptions itself (RawSubscriptionBatch), so `run_node` gives it no
    # executor, and it serves no parameter services (nothing would answer them; its resolved
    # parameters are on /satsim/node_parameters)
    takes_own_messages = True

    def __init__(self, **node_kwargs):
        node_kwargs.setdefault("start_parameter_services", False)
        super().__init__("recorder", SHARED.merged(RECORDER), **node_kwargs)
        p = self.params
        if not p["output_dir"]:
            raise ParameterError("parameter 'output_dir': must be set")
        topics = [t for t in p["topics"] if t] or default_recorded_topics()
        unknown = [t for t in topics if t not in TOPIC_BY_NAME]
        if unknown:
            raise ParameterError(f"parameter 'topics': unknown topic {unknown[0]}")
        derived = [t for t in topics if TOPIC_BY_NAME[t].derived_from]
        subscribed = [t for t in topics if t not in derived]
        for topic in derived:
            missing = [s for s in TOPIC_BY_NAME[topic].derived_from if s not in subscribed]
            if missing:
                raise ParameterError(f"parameter 'topics': {topic} is computed from {missing[0]}, "
                                     "which is not recorded")
        self.tick_ns = int(round(p["time.control_period_s"] * 1e9))
        self.chunk_bytes = int(p["chunk_kib"] * 1024)
        self.writer = Writer(p["output_dir"], version=9, storage_plugin=StoragePlugin.MCAP)
        if p["compression"] != "none":
            self.writer.set_compression(COMPRESSION[p["compression"]], CompressionFormat.ZSTD)
        try:
            self.writer.open()
        except Exception as e:  # noqa: BLE001
            raise ParameterError(f"parameter 'output_dir': cannot create bag: {e}") from None
        self.appender = BagAppender(self.writer)     # writer.write's bytes, cheaper per message
        store = get_typestore(Stores.ROS2_JAZZY)
        self.conn = {}
        self.count = {}
        self.last_tick = {}
        self.clock_ns = 0
        self.clock_sources = []              # (source ns, sim ns) of the /clock taken
        self.viewer = ViewerStream(p, derived, camera="/stereo/program" in subscribed) if derived else None
        self.viewer_sources = {s for t in derived for s in TOPIC_BY_NAME[t].derived_from}
        self.stream_topics = {t for t in subscribed if TOPIC_BY_NAME[t].qos == STREAM}
        self.unclocked = UntilNextClock()
        self.subs = {}
        self.matched_reported = None   # the publishers matched per stream topic, last reported
        entries = []
        for topic in topics:
            ttype = TOPIC_BY_NAME[topic].type
            self.conn[topic] = self.writer.add_connection(
                topic, ttype, typestore=store, offered_qos_profiles=offered_qos_profiles(TOPIC_BY_NAME[topic].qos))
            self.count[topic] = 0
            if topic in subscribed:
                cb = self._writer_cb(topic, ttype not in _UNSTAMPED)
                entries.append((self.make_subscription(topic, cb, raw=True), cb))
                self.subs[topic] = entries[-1][0]
        self.batch = RawSubscriptionBatch(self, entries)
        self.make_publisher("/satsim/recorder_progress")
        self.progress_tick = -1
        self.expect = {n for n in p["expect_stats_from"] if n}
        self.stats_seen = {}
        self.all_stats_at = None
        if p["provenance_file"]:
            with open(p["provenance_file"], encoding="utf-8") as f:
                prov = f.read()
            self.writer.set_custom_data("satsim.provenance", prov)
            if "/satsim/provenance" in self.conn:
                from rclpy.serialization import serialize_message
                self._write("/satsim/provenance", 0, serialize_message(String(data=prov)))
        self.closed = False

    def _write(self, topic, t_ns, data):
        self.appender.write(self.conn[topic], t_ns, data)
        self.count[topic] += 1
        storage = self.writer.storage
        if storage.chunk.bio.tell() >= self.chunk_bytes:
            # Bounded loss on SIGKILL: rosbags closes chunks only at 1 MiB and keeps the open
            # chunk in memory; close and flush small chunks so at most one of them is lost.
            storage.close_chunk()
            storage.bio.flush()

    def _writer_cb(self, topic, stamped):
        hold = not stamped and topic in self.stream_topics and "/clock" in self.stream_topics

        def cb(data):
            src = self.batch.source_ns
            if hold and self.unclocked.hold(topic, src, data):
                return
            self._record(topic, data, stamped, src)
            if topic == "/clock" and src is not None:
                for t, s, d in self.unclocked.clock_taken(src):
                    self._record(t, d, False, s)
            if topic == "/satsim/node_stats":
                self._on_stats(data)
        return cb

    def _record(self, topic, data, stamped, source_ns):
        with STOP_DEFERRED:        # a stop signal must not cut a record of the bag in two
            t_ns = log_time_ns(self, topic, data, stamped, source_ns)
            self._write(topic, t_ns, data)
            if topic in self.viewer_sources:
                for out in derived_messages(self, topic, data):
                    self._write(*out)
        if topic in self.stream_topics:
            k = tick_of_ns(t_ns, self.tick_ns)
            if k is not None:
                self.last_tick[topic] = k

    def _release_unclocked(self):
        for t, s, d in self.unclocked.release():
            self._record(t, d, False, s)

    def _report_progress(self, idle=False):
        k = min(self.last_tick.values())
        if k > self.progress_tick and (idle or k >= self.progress_tick + PROGRESS_EVERY_TICKS):
            self.progress_tick = k
            self.publish("/satsim/recorder_progress", String(data=json.dumps({"tick": k})))

    def _on_stats(self, data):
        from rclpy.serialization import deserialize_message
        try:
            s = json.loads(deserialize_message(bytes(data), String).data)
        except Exception:  # noqa: BLE001 - any malformed payload is counted, never fatal
            self.count_fault("node_stats:malformed")
            return
        if not isinstance(s, dict) or not isinstance(s.get("node"), str):
            self.count_fault("node_stats:malformed")
            return
        self.stats_seen[s["node"]] = s
        if self.expect and self.expect <= set(self.stats_seen) and self.all_stats_at is None:
            self.all_stats_at = time.monotonic()

    def expected_counts(self):
        """Messages the nodes say they published, per topic (from their /satsim/node_stats).

        Returns
        -------
        dict
            {topic: count}.
        """
        exp = {}
        for s in self.stats_seen.values():
            pub = s.get("published")
            for topic, n in (pub.items() if isinstance(pub, dict) else ()):
                if isinstance(n, int):
                    exp[topic] = exp.get(topic, 0) + n
        return exp

    def step(self, executor):  # noqa: ARG002 - it takes its messages itself
        """Take and record every message that arrived (waiting up to PROGRESS_IDLE_S for one), in
        publication order, and report the recording progress (every PROGRESS_EVERY_TICKS ticks, or at
        once when nothing arrived).

        Parameters
        ----------
        executor : rclpy.executors.Executor or None
            Not used: the recorder waits on its subscriptions itself (`RawSubscriptionBatch`).
        """
        n = self.batch.dispatch(PROGRESS_IDLE_S)
        if self.last_tick and self.stream_topics:
            self._report_progress(idle=n == 0)
        elif not self.last_tick:
            self._report_matched()

    def _report_matched(self):
        """Before the first tick: report how many publishers each stream topic's reader has
        matched, on /satsim/recorder_progress, each time that changes. The dynamics waits for
        them before tick 0 (lockstep.recorder_matched), so that no publisher's first messages
        (a replacement controller's) go out before the recorder can take them. Sent only once
        the dynamics' subscription is matched, which a volatile message needs."""
        matched = {t: self.subs[t].get_publisher_count() for t in sorted(self.stream_topics)}
        if matched == self.matched_reported:
            return
        pub = self._pubs["/satsim/recorder_progress"]
        if pub.get_subscription_count() < max(1, self._expected_subs.get("/satsim/recorder_progress", 0)):
            return
        self.matched_reported = matched
        self.publish("/satsim/recorder_progress", String(data=json.dumps({"tick": -1, "matched": matched})))

    def done(self):
        """Whether every expected node's stats arrived and their messages are recorded (or the close
        timeout passed since the stats).

        Returns
        -------
        bool
            True when the bag can be closed.
        """
        if self.all_stats_at is None:
            return False
        exp = self.expected_counts()
        if self.unclocked.held and self.count.get("/clock", 0) >= exp.get("/clock", 0):
            self._release_unclocked()      # every /clock is in: nothing will release them
        complete = all(self.count.get(t, 0) >= n for t, n in exp.items()
                       if t in self.count and t not in META_TOPICS)
        return complete or time.monotonic() - self.all_stats_at > self.params["close_timeout_s"]

    def close(self):
        """Flush the derived topics and close the bag (once; a failing view never loses the recording)."""
        if not self.closed:
            self.batch.flush()         # the messages taken but held for their order
            self._release_unclocked()
            self.closed = True
            if self.viewer is not None:
                try:
                    for out in self.viewer.flush(final=True):
                        self._write(*out)
                except Exception as e:  # noqa: BLE001 - never lose the recorded run over a view
                    self.get_logger().error(f"derived topics: last batch not written ({type(e).__name__}: {e})")
            self.writer.close()

    def on_exit(self):
        """Close the bag before the exit stats are published."""
        self.close()

    def stats(self):
        """The exit stats with the recorded count per topic.

        Returns
        -------
        dict
            `SimNode.stats` plus "recorded" {topic: count}.
        """
        s = super().stats()
        s["recorded"] = dict(self.count)
        return s

    def destroy_node(self):
        """Close the bag, then destroy the node (rclpy).

        Returns
        -------
        object
            rclpy's Node.destroy_node result.
        """
        self.close()
        return super().destroy_node()


def main(args=None):
    """Console entry point of the recorder node (`run_node`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        ROS command-line arguments (default: sys.argv).
    """
    raise SystemExit(run_node(RecorderNode, args))
