"""rclpy plumbing shared by every satsim node (the only sat_common module importing rclpy).

`SimNode` declares its parameters from a ParameterSchema (dynamically typed, then validated by
the schema, so a bad value gives one line naming it), creates publishers/subscriptions with the
contract's QoS, counts what it publishes and rejects, publishes its resolved parameters (latched)
and, at exit, its counts on /satsim/node_stats. `run_node` is the common main(): no traceback on
bad parameters or signals, clean shutdown on SIGINT/SIGTERM with the stats delivered.
"""
import json
import os
import signal
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

# the message helpers live with the codecs (no rclpy there); re-exported for the nodes
from .codecs import finite, msg_class, set_stamp, stamp_ns  # noqa: F401
from .interface import TOPIC_BY_NAME, Qos
from .parameters import ParameterError


def qos_profile(q: Qos):
    """The rclpy QoSProfile of a contract QoS (KEEP_LAST history).

    Parameters
    ----------
    q : sat_common.interface.Qos
        Reliability, durability and depth.

    Returns
    -------
    rclpy.qos.QoSProfile
        The profile.
    """
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=q.depth,
        reliability=ReliabilityPolicy.RELIABLE if q.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if q.transient_local else DurabilityPolicy.VOLATILE)


class StopRequested(Exception):
    """Raised by the SIGINT/SIGTERM handler inside the spin: `run_node` stops the node cleanly."""


class SimNode(Node):
    """Base class: schema-declared parameters, counted publishers, exit stats. An `observer`
    (the live view's bridge) publishes neither its parameters nor its exit stats: it only
    listens, so the graph and its bag are the same with or without it.

    Parameters
    ----------
    name : str
        Node name.
    schema : object
        The node's parameter schema (its `params` are declared as ROS parameters, `resolve`
        validates them and raises ParameterError with a one-line message).
    cross_check : callable, optional
        Called with the resolved parameters; raises ParameterError when they do not agree.
    observer : bool, optional
        An observer publishes neither /satsim/node_parameters nor /satsim/node_stats.
    **node_kwargs
        Passed to rclpy.node.Node.
    """

    def __init__(self, name, schema, cross_check=None, observer=False, **node_kwargs):
        super().__init__(name, **node_kwargs)
        self.schema = schema
        values = {}
        for p in schema.params:
            desc = ParameterDescriptor(description=f"{p.description} [{p.unit}]".strip(),
                                       dynamic_typing=True)
            par = self.declare_parameter(p.name, p.default, desc)
            values[p.name] = par.value
        self.params = schema.resolve(values)  # raises ParameterError with a one-line message
        if cross_check is not None:
            cross_check(self.params)
        self.published = {}
        self.faults = {}
        self._pubs = {}
        self._armed = set()
        spec = self.params.get("startup.expected_subscribers", "")
        try:
            self._expected_subs = {str(k): int(v) for k, v in json.loads(spec).items()} if spec else {}
        except (ValueError, AttributeError, TypeError):
            raise ParameterError("parameter 'startup.expected_subscribers': must be a JSON object "
                                 "{topic: count}") from None
        self.observer = bool(observer)
        if self.observer:
            return
        self._stats_pub = self.create_publisher(msg_class("std_msgs/msg/String"), "/satsim/node_stats",
                                                qos_profile(TOPIC_BY_NAME["/satsim/node_stats"].qos))
        self._param_pub = self.create_publisher(msg_class("std_msgs/msg/String"),
                                                "/satsim/node_parameters",
                                                qos_profile(TOPIC_BY_NAME["/satsim/node_parameters"].qos))
        String = msg_class("std_msgs/msg/String")
        self._param_pub.publish(String(data=json.dumps({"node": name, "parameters": self.params},
                                                       sort_keys=True)))

    # --- topics -----------------------------------------------------------------------------
    def make_publisher(self, topic):
        """Create the publisher of a contract topic (its type and QoS from sat_common.interface).

        Parameters
        ----------
        topic : str
            A name of TOPIC_BY_NAME.

        Returns
        -------
        rclpy.publisher.Publisher
            The publisher, counted in `published`.
        """
        t = TOPIC_BY_NAME[topic]
        pub = self.create_publisher(msg_class(t.type), topic, qos_profile(t.qos))
        self._pubs[topic] = pub
        self.published[topic] = 0
        return pub

    def publish(self, topic, msg):
        """Publish on a topic made by `make_publisher` and count it.

        Before the first message on a topic it waits (bounded by startup.match_timeout_s) until the
        subscriptions the graph expects (startup.expected_subscribers) are matched.

        Parameters
        ----------
        topic : str
            Topic name.
        msg : message
            A message of the topic's type.
        """
        pub = self._pubs[topic]
        if topic not in self._armed:
            self._wait_matched(topic, pub)
        pub.publish(msg)
        self.published[topic] += 1

    def _wait_matched(self, topic, pub):
        """Before the first message on a topic, wait (bounded) until the subscriptions the graph
        expects are matched at the DDS level: a reliable volatile writer only delivers to readers
        it has matched, so this closes the start-up race without a fixed sleep."""
        self._armed.add(topic)
        need = self._expected_subs.get(topic, 0)
        deadline = time.monotonic() + self.params.get("startup.match_timeout_s", 20.0)
        while pub.get_subscription_count() < need:
            if time.monotonic() > deadline:
                self.count_fault(f"{topic}:startup_unmatched")
                self.get_logger().warning(f"{topic}: only {pub.get_subscription_count()} of {need} "
                                          "subscriptions matched at the first message")
                return
            time.sleep(0.005)

    def make_subscription(self, topic, callback, type_name=None, qos=None, raw=False):
        """Subscribe to a topic with the contract's type and QoS (or the given ones).

        Parameters
        ----------
        topic : str
            Topic name.
        callback : callable
            callback(msg) for every message.
        type_name : str, optional
            ROS type pkg/msg/Name (default: the contract's).
        qos : sat_common.interface.Qos, optional
            QoS (default: the contract's, or the default Qos for a topic outside it).
        raw : bool, optional
            Hand the callback the serialised bytes instead of a message.

        Returns
        -------
        rclpy.subscription.Subscription
            The subscription.
        """
        t = TOPIC_BY_NAME.get(topic)
        type_name = type_name or t.type
        return self.create_subscription(msg_class(type_name), topic, callback,
                                        qos_profile(qos or (t.qos if t else Qos())), raw=raw)

    def count_fault(self, kind, n=1):
        """Count a rejected input or a fault, reported in the exit stats.

        Parameters
        ----------
        kind : str
            "topic:reason" (e.g. "gyro:rejected_invalid").
        n : int, optional
            Increment.
        """
        self.faults[kind] = self.faults.get(kind, 0) + n

    # --- exit ---------------------------------------------------------------------------------
    def stats(self):
        """The node's counts, as /satsim/node_stats carries them.

        Returns
        -------
        dict
            {"node": name, "published": {topic: count}, "faults": {kind: count}}.
        """
        return {"node": self.get_name(), "published": dict(self.published), "faults": dict(self.faults)}

    def publish_stats(self, timeout_s=5.0):
        """Publish the exit stats (`stats`) on /satsim/node_stats and wait, best effort, until
        every publisher's messages are acknowledged, so the recorder gets them before the
        node exits; an observer publishes nothing.

        Parameters
        ----------
        timeout_s : float, optional
            Longest wait per publisher for the acknowledgements [s].
        """
        if self.observer:
            return
        String = msg_class("std_msgs/msg/String")
        self._stats_pub.publish(String(data=json.dumps(self.stats(), sort_keys=True)))
        for pub in list(self._pubs.values()) + [self._stats_pub]:
            try:
                pub.wait_for_all_acked(rclpy.duration.Duration(seconds=timeout_s))
            except Exception:  # noqa: BLE001 - best effort at exit
                pass

    def step(self, executor):
        """One unit of work; default: process callbacks for up to 0.1 s.

        Parameters
        ----------
        executor : rclpy.executors.Executor
            The executor `run_node` spins the node with.
        """
        executor.spin_once(timeout_sec=0.1)

    def done(self):
        """Whether the node has finished its work (`run_node` then exits with 0); default never.

        Returns
        -------
        bool
            False.
        """
        return False

    def on_exit(self):
        """Hook called once before the exit stats are published."""


_STOP = {"flag": False, "deferred": False}


def _request_stop(signum, frame):  # noqa: ARG001
    _STOP["flag"] = True
    if not _STOP["deferred"]:
        raise StopRequested()


class StopDeferred:
    """Context manager: a stop signal inside it only sets the flag (`stop_requested`), so the
    block finishes (the recorder's write of a message into the bag is never cut in the middle);
    `run_node` stops at its next loop turn. Not re-entrant."""

    __slots__ = ()

    def __enter__(self):
        _STOP["deferred"] = True

    def __exit__(self, *exc):
        _STOP["deferred"] = False


STOP_DEFERRED = StopDeferred()


def stop_requested():
    """Whether SIGINT/SIGTERM has been received.

    Returns
    -------
    bool
        True after a stop signal.
    """
    return _STOP["flag"]


def run_node(factory, args=None):
    """main() of a satsim node: init, build (one-line error, exit 2, on bad parameters), spin
    until done or SIGINT/SIGTERM, publish exit stats, shut down cleanly.

    Parameters
    ----------
    factory : callable
        factory() -> SimNode (the node class).
    args : list of str, optional
        Command-line arguments for rclpy.init (ROS arguments).

    Returns
    -------
    int
        Exit status: 2 for bad parameters (ParameterError), else the node's ``exit_code``
        attribute (0 when it has none).
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _request_stop)
    signal.signal(signal.SIGTERM, _request_stop)
    node = None
    code = 0
    try:
        try:
            node = factory()
        except ParameterError as e:
            print(f"{sys.argv[0].rsplit('/', 1)[-1]}: error: {e}", file=sys.stderr, flush=True)
            return 2
        log = node.get_logger()
        log.info(f"started: pid {os.getpid()}, ROS_DOMAIN_ID {os.environ.get('ROS_DOMAIN_ID', '0')}")
        from rclpy.experimental import EventsExecutor
        executor = EventsExecutor()
        executor.add_node(node)
        try:
            while rclpy.ok() and not node.done() and not stop_requested():
                # (the flag as well as the exception: a callback that catches broadly must not
                # swallow a stop request)
                node.step(executor)
        except (StopRequested, KeyboardInterrupt, ExternalShutdownException):
            pass
        except RuntimeError:
            # a stop signal that lands inside a callback the EventsExecutor (C++) is running
            # comes back through pybind11 as "Unable to convert call argument" instead of
            # StopRequested; it is still the requested stop, so finish cleanly
            if not stop_requested():
                raise
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        code = getattr(node, "exit_code", 0)
        log.info(f"stopping ({'stop signal' if stop_requested() else 'run complete'}), exit status {code}")
        node.on_exit()
        node.publish_stats()
        log.info("exit stats: " + json.dumps(node.stats(), sort_keys=True))
        executor.remove_node(node)
    except StopRequested:
        code = 0
    finally:
        if node is not None:
            try:
                node.destroy_node()
            except Exception:  # noqa: BLE001
                pass
        rclpy.try_shutdown()
    return code
