"""The live view (`run_sim.sh --foxglove [PORT]`): what the bridge node forwards to a Foxglove
WebSocket server (foxglove.websocket.v1, the `foxglove-sdk` package), without rclpy.

- every DDS topic of the contract the run carries, as it came: the raw CDR bytes with their
  ROS 2 schema (encoding `ros2msg`, the message definition with its dependencies as rosbag2 writes
  it into MCAP; message encoding `cdr`), log time = the message's sim-time stamp (as in the bag);
- the derived topics (/tf, /tf_static, the attitude and margin topics, the markers) computed from
  the forwarded truth, field and dipole by the recorder's own code (`sat_sim.viewer_stream`);
- the server's time (the `time` capability) = the sim time of the last /clock.

The channels are the bag's topics (the recorder's list, `run_files.recorded_topics`), all
created before the server starts: a client gets them in its first advertisement (foxglove-sdk
0.30 can answer a subscription to a channel advertised while the client was connected with
"Unknown channel ID", a race; channels that never change do not meet it). Latched topics (the contract's transient-local ones and /tf_static) are sent again to a
client that subscribes after them: the protocol itself keeps nothing.
"""
import socket

from sat_common.interface import TOPIC_BY_NAME, TOPICS

LATCHED_EXTRA = ("/tf_static", "/viewer/scene")


class PortError(ValueError):
    """The live view's port cannot be used; str() is one line."""


def check_port(host, port):
    """Raise PortError (one line) when `port` is out of range or `host:port` cannot be listened
    on now (in use, no such address). The launcher checks before it starts anything, so a bad
    port costs no run.

    Parameters
    ----------
    host : str
        Address to listen on (IPv6 when it contains ':').
    port : int
        TCP port, in [1, 65535].
    """
    if not isinstance(port, int) or isinstance(port, bool) or not 1 <= port <= 65535:
        raise PortError(f"--foxglove: port {port!r} must be in [1, 65535]")
    s = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    try:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as the server binds
        s.bind((host, port))
        s.listen(1)
    except OSError as e:
        raise PortError(f"--foxglove: cannot listen on {host}:{port}: {e.strerror or e}") from None
    finally:
        s.close()


def live_topics(recorded):
    """(forwarded, derived): of the topics `recorded` (a set of names), in the contract's order,
    those the bridge subscribes to on DDS and those it computes itself (`Topic.derived_from`).

    Parameters
    ----------
    recorded : set of str
        The topics the run records.

    Returns
    -------
    forwarded : list of str
        The topics the bridge subscribes to on DDS.
    derived : list of str
        The topics it derives itself.
    """
    names = [t.name for t in TOPICS if t.name in recorded]
    return ([n for n in names if not TOPIC_BY_NAME[n].derived_from],
            [n for n in names if TOPIC_BY_NAME[n].derived_from])


def is_latched(topic):
    """Whether `topic` is latched: transient local in the contract, or /tf_static or
    /viewer/scene (sent once, so a late client needs them again).

    Parameters
    ----------
    topic : str
        Topic name.

    Returns
    -------
    bool
        True for a latched topic.
    """
    t = TOPIC_BY_NAME.get(topic)
    return topic in LATCHED_EXTRA or (t is not None and t.qos.transient_local)


def ros2msg_definition(type_name, store):
    """The ROS 2 message definition of `type_name` with its dependencies (`MSG: pkg/Name`
    sections separated by `=` lines), as rosbag2 writes it into an MCAP schema record.

    Parameters
    ----------
    type_name : str
        Message type, e.g. 'sensor_msgs/msg/Imu'.
    store : rosbags type store
        Source of the message definitions.

    Returns
    -------
    str
        The definition text.
    """
    text, _ = store.generate_msgdef(type_name, ros_version=2)
    return text


class LiveChannels:
    """Foxglove channels by topic.

    Parameters
    ----------
    make_channel : callable
        (topic, type name, ros2msg definition) -> an object with `log(data, log_time=ns)` (a
        `foxglove.Channel`; a list-backed stub in the unit tests).
    store : rosbags type store
        Source of the message definitions.
    topics : iterable of str
        The contract's topics to open a channel for, now.
    """

    def __init__(self, make_channel, store, topics):
        self.channels = {}
        self.sent = {}
        for topic in topics:
            ttype = TOPIC_BY_NAME[topic].type
            self.channels[topic] = make_channel(topic, ttype, ros2msg_definition(ttype, store))
            self.sent[topic] = 0
        self.latched = {}         # topic -> (t_ns, bytes) of the last latched message
        self.resend = set()       # latched topics a client subscribed to since: send again

    def log(self, topic, t_ns, data):
        """Send one message (raw CDR) with its log time [ns] to every subscribed client.

        Parameters
        ----------
        topic : str
            A topic with a channel.
        t_ns : int
            Log time: the message's sim-time stamp [ns].
        data : bytes-like
            The serialized (CDR) message.
        """
        ch = self.channels[topic]
        data = bytes(data)
        ch.log(data, log_time=int(t_ns))
        self.sent[topic] += 1
        if is_latched(topic):
            self.latched[topic] = (int(t_ns), data)

    def subscribed(self, topic):
        """A client subscribed to `topic` (called from the server's thread): mark its latched
        message for sending again by `send_latched` (from the node's thread).

        Parameters
        ----------
        topic : str
            The topic subscribed to.
        """
        if topic in self.latched:
            self.resend.add(topic)

    def send_latched(self):
        """Send again the last message of every latched topic a client subscribed to since the
        last call (`subscribed`)."""
        for topic in list(self.resend):
            self.resend.discard(topic)
            t_ns, data = self.latched[topic]
            self.channels[topic].log(data, log_time=t_ns)
            self.sent[topic] += 1
