"""Live-view bridge node (`run_sim.sh --foxglove [PORT]`): a Foxglove WebSocket server
(`foxglove-sdk`) fed with the running graph's topics, so a user watches the run in Foxglove while
it flies (what it forwards and how: `sat_sim.live_view`).

Thin and a pure observer: raw (serialized) subscriptions, best effort on the per-tick topics (a
slow or absent viewer never holds a publisher back), the contract's QoS on the latched ones; it
publishes nothing on DDS, not even its parameters or exit stats (`SimNode(observer=True)`), so
the graph, its lockstep and the recorded bag are the same with or without it. The launcher
counts its subscriptions in the graph's start-up waits, so it never stands in for one of the
graph's own subscribers.
"""
import foxglove

from sat_common.interface import TOPIC_BY_NAME, Qos
from sat_common.node_support import SimNode, run_node
from sat_common.parameters import ParameterError

from .live_view import LiveChannels, live_topics
from .recorder_node import _UNSTAMPED, derived_messages, log_time_ns
from .run_files import recorded_topics
from .schemas import BRIDGE
from .viewer_stream import ViewerStream

NAME = "foxglove_bridge"


class _Listener(foxglove.ServerListener):
    """A client's subscription re-sends the latched messages (the other events: the SDK's
    defaults, which ignore them)."""

    def __init__(self, live):
        self.live = live

    def on_subscribe(self, client, channel):  # noqa: ARG002
        self.live.subscribed(channel.topic)


class FoxgloveBridgeNode(SimNode):
    """ROS 2 node ``foxglove_bridge``: serves the run's recorded topics (forwarded raw, and the
    viewer's derived ones computed as the recorder does) on a Foxglove WebSocket server at
    foxglove.host:foxglove.port; an observer (see the module docstring). A port it cannot serve
    on is a ParameterError (one line).

    Parameters
    ----------
    **node_kwargs
        Passed to rclpy.node.Node (e.g. parameter overrides in the tests).
    """

    def __init__(self, **node_kwargs):
        super().__init__(NAME, BRIDGE, observer=True, **node_kwargs)
        from rosbags.typesys import Stores, get_typestore
        p = self.params
        forwarded, derived = live_topics(recorded_topics(p))
        # every channel before the server: a client's first advertisement lists them all
        self.live = LiveChannels(self._channel, get_typestore(Stores.ROS2_JAZZY), forwarded + derived)
        host, port = p["foxglove.host"], p["foxglove.port"]
        try:
            self.server = foxglove.start_server(name="satsim", host=host, port=port,
                                                capabilities=[foxglove.Capability.Time],
                                                server_listener=_Listener(self.live))
        except Exception as e:  # noqa: BLE001 - the SDK raises its own error types
            raise ParameterError(f"parameter 'foxglove.port': cannot serve on {host}:{port}: "
                                 f"{str(e).splitlines()[0] if str(e) else type(e).__name__}") from None
        self.viewer = ViewerStream(p, derived, camera=p["foxglove.camera"], batch_ticks=p["foxglove.batch_ticks"])
        self.viewer_sources = {s for t in derived for s in TOPIC_BY_NAME[t].derived_from}
        self.clock_ns = 0
        for topic in forwarded:
            t = TOPIC_BY_NAME[topic]
            qos = t.qos if t.qos.transient_local else Qos(reliable=False, depth=t.qos.depth)
            self.make_subscription(topic, self._forward_cb(topic, t.type not in _UNSTAMPED), raw=True, qos=qos)
        self.get_logger().info(f"Foxglove WebSocket server on ws://{host}:{self.server.port}")

    def _channel(self, topic, type_name, definition):
        schema = foxglove.Schema(name=type_name, encoding="ros2msg", data=definition.encode())
        return foxglove.Channel(topic, schema=schema, message_encoding="cdr")

    def _forward_cb(self, topic, stamped):
        def cb(data):
            t_ns = log_time_ns(self, topic, data, stamped)       # the bag's log time
            if topic == "/clock":
                self.server.broadcast_time(t_ns)
            self.live.log(topic, t_ns, data)
            if topic in self.viewer_sources:
                for out in derived_messages(self, topic, data):
                    self.live.log(*out)
        return cb

    def step(self, executor):
        """Process callbacks for up to 0.05 s, then re-send the latched messages clients
        subscribed to meanwhile.

        Parameters
        ----------
        executor : rclpy.executors.Executor
            The executor `run_node` spins the node with.
        """
        executor.spin_once(timeout_sec=0.05)
        self.live.send_latched()

    def on_exit(self):
        """Send the viewer's last derived messages, stop the server and log the counts."""
        try:
            for out in self.viewer.flush(final=True):
                self.live.log(*out)
        finally:
            self.server.stop()
        self.get_logger().info(f"forwarded: {sum(self.live.sent.values())} messages on "
                               f"{len(self.live.sent)} topics; faults {self.faults}")


def main(args=None):
    """Console entry point of the bridge node (`run_node`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        ROS command-line arguments (default: sys.argv).
    """
    raise SystemExit(run_node(FoxgloveBridgeNode, args))
