"""rclpy plumbing shared by every satsim node (the only sat_common module importing rclpy).

`SimNode` declares its parameters from a ParameterSchema (dynamically typed, then validated by
the schema, so a bad value gives one line naming it), creates publishers/subscriptions with the
contract's QoS, counts what it publishes and rejects, publishes its resolved parameters (latched)
and, at exit, its counts on /satsim/node_stats. `run_node` is the common main(): no traceback on
bad parameters or signals, clean shutdown on SIGINT/SIGTERM with the stats delivered.
"""
from collections import deque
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
from rclpy.serialization import serialize_message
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
        self._local = _LOCAL["delivery"]     # a composed process's LocalDelivery, else None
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
        if self._local is not None:
            self._local.publishers.add(topic)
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
        local = self._local
        if local is not None and topic in local.callbacks:
            local.offer(topic, msg if isinstance(msg, bytes) else serialize_message(msg))

    def wait_matched(self, topics):
        """Before the first message on each of `topics`, the wait `publish` does (a no-op for a
        topic already published on): to do every wait of a group of messages before the first
        of them goes out.

        Parameters
        ----------
        topics : iterable of str
            Topics made by `make_publisher`.
        """
        for topic in topics:
            if topic not in self._armed:
                self._wait_matched(topic, self._pubs[topic])

    def _wait_matched(self, topic, pub):
        """Before the first message on a topic, wait (bounded) until the subscriptions the graph
        expects are matched at the DDS level: a reliable volatile writer only delivers to readers
        it has matched, so this closes the start-up race without a fixed sleep."""
        self._armed.add(topic)
        need = self._expected_subs.get(topic, 0) - self.local_subscribers(topic)
        deadline = time.monotonic() + self.params.get("startup.match_timeout_s", 20.0)
        while pub.get_subscription_count() < need:
            if stop_requested():
                raise StopRequested()      # (inside a STOP_DEFERRED block the signal only set the flag)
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
        rclpy.subscription.Subscription or LocalSubscription
            The subscription (a LocalSubscription when another node of a composed process
            publishes the topic, `LocalDelivery`).
        """
        local = self._local
        if raw and local is not None and local.serves(topic, self.get_name()):
            return local.subscribe(self, topic, callback)
        t = TOPIC_BY_NAME.get(topic)
        type_name = type_name or t.type
        return self.create_subscription(msg_class(type_name), topic, callback,
                                        qos_profile(qos or (t.qos if t else Qos())), raw=raw)

    def local_subscribers(self, topic):
        """Subscriptions of the node's composed process that take `topic` from within the process
        (`LocalDelivery`): they have no DDS reader, so the graph counts them nowhere.

        Parameters
        ----------
        topic : str
            Topic name.

        Returns
        -------
        int
            Their number (0 outside a composed process).
        """
        return 0 if self._local is None else self._local.subscribers(topic)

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

    def publish_stats(self):
        """Publish the exit stats (`stats`) on /satsim/node_stats; an observer publishes nothing.
        `run_nodes` then waits for every node's acknowledgements at once (`wait_acknowledged`),
        so the recorder gets them before the process exits.
        """
        if self.observer:
            return
        String = msg_class("std_msgs/msg/String")
        self._stats_pub.publish(String(data=json.dumps(self.stats(), sort_keys=True)))

    def wait_acknowledged(self, timeout_s=5.0):
        """Wait, best effort, until every publisher's messages are acknowledged by the readers
        matched to it.

        Parameters
        ----------
        timeout_s : float, optional
            Longest wait per publisher [s].
        """
        if self.observer:
            return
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


_STOP = {"flag": False, "deferred": 0}
_LOCAL = {"delivery": None}     # the LocalDelivery of the process's nodes while run_nodes builds them


class LocalSubscription:
    """A subscription served within a composed process (`LocalDelivery.subscribe`).

    Parameters
    ----------
    delivery : LocalDelivery
        The process's delivery.
    topic : str
        Topic name.
    """

    def __init__(self, delivery, topic):
        self.delivery = delivery
        self.topic_name = topic

    def get_publisher_count(self):
        """Publishers of the topic the subscription hears: 1 once a node of the process made
        the topic's publisher (`SimNode.make_publisher`), else 0 (a node that does not publish
        what the graph expects of it: the start-up wait says so).

        Returns
        -------
        int
            0 or 1.
        """
        return int(self.topic_name in self.delivery.publishers)


class LocalDelivery:
    """Delivery within a composed process, as rclcpp's intra-process communication does in a
    component container: a raw subscription of one of the process's nodes to a topic whose
    contract publisher (sat_common.interface.TOPICS) is another of them has no DDS reader; the
    publisher hands it the message's CDR bytes itself, queued in publication order and handed on
    when the executor next spins (`ComposedExecutor`). Every message still goes out over DDS to
    the subscribers outside the process (the recorder, a replacement node, a viewer), so the bag
    and the graph seen from outside are the same. Saved per message: Fast DDS's delivery to an
    in-process reader, the executor's event, take and dispatch. A publisher outside the process
    on such a topic is not heard by it: in the composed layout the chain's nodes are their
    topics' only publishers (faults aimed at them are refused).

    Parameters
    ----------
    names : collection of str
        The names of the process's nodes.
    """

    def __init__(self, names):
        self.names = frozenset(names)
        self.callbacks = {}       # topic -> [(node, callback(bytes))]
        self.publishers = set()   # topics a node of the process publishes
        self.queue = deque()      # (topic, bytes) published, not yet handed on
        self.wake = None          # called when a message is queued (`ComposedExecutor`)

    def serves(self, topic, node_name):
        """Whether a subscription of node `node_name` to `topic` is served within the process.

        Parameters
        ----------
        topic : str
            Topic name.
        node_name : str
            The subscribing node.

        Returns
        -------
        bool
            True when the topic's contract publisher is another node of the process.
        """
        t = TOPIC_BY_NAME.get(topic)
        return t is not None and t.publisher in self.names and t.publisher != node_name

    def subscribe(self, node, topic, callback):
        """Add a subscription of `node` served within the process.

        Parameters
        ----------
        node : SimNode
            The subscribing node.
        topic : str
            Topic name.
        callback : callable
            callback(bytes) for every message (the CDR the publisher sent).

        Returns
        -------
        LocalSubscription
            The subscription.
        """
        self.callbacks.setdefault(topic, []).append((node, callback))
        return LocalSubscription(self, topic)

    def subscribers(self, topic):
        """Subscriptions to `topic` served within the process.

        Parameters
        ----------
        topic : str
            Topic name.

        Returns
        -------
        int
            Their number.
        """
        return len(self.callbacks.get(topic, ()))

    def offer(self, topic, data):
        """Queue a message published on `topic` for the process's subscriptions to it.

        Parameters
        ----------
        topic : str
            Topic name.
        data : bytes
            The message's CDR.
        """
        if topic in self.callbacks:
            self.queue.append((topic, data))
            if self.wake is not None:
                self.wake()

    def remove_node(self, node):
        """Stop handing messages to `node` (the driver at the end of the run takes nothing more).

        Parameters
        ----------
        node : SimNode
            The node.
        """
        for topic in list(self.callbacks):
            kept = [(n, cb) for n, cb in self.callbacks[topic] if n is not node]
            if kept:
                self.callbacks[topic] = kept
            else:
                del self.callbacks[topic]

    def dispatch(self):
        """Hand every queued message on, in publication order, with what the callbacks publish
        meanwhile (a tick of the chain runs to its end here).

        Returns
        -------
        int
            Messages handed on.
        """
        n = 0
        queue = self.queue
        while queue:
            topic, data = queue.popleft()
            for _node, cb in self.callbacks.get(topic, ()):
                cb(data)
            n += 1
        return n


class ComposedExecutor:
    """The executor of a composed process: an EventsExecutor for what comes over DDS, and the
    process's `LocalDelivery`, handed on first at every spin; every spin also gives DDS at least
    one pass (a non-blocking one when in-process messages were handed on), so what comes from
    outside the process (the stereo program, the recorder's progress, a replacement
    controller's commands) is taken while the chain's own messages keep every tick busy. A
    message queued during a spin
    (published by a callback of a DDS message) ends a `spin_until_future_complete` by
    completing its future, as a callback that completes the tick does; the callers' loops check
    their condition again (DynamicsNode.wait_lockstep).

    Parameters
    ----------
    local : LocalDelivery
        The process's delivery.
    """

    def __init__(self, local):
        from rclpy.experimental import EventsExecutor
        self.events = EventsExecutor()
        self.local = local
        self._future = None
        local.wake = self._wake

    def _wake(self):
        f = self._future
        if f is not None and not f.done():
            f.set_result(None)

    def add_node(self, node):
        """Add a node (its DDS entities).

        Parameters
        ----------
        node : rclpy.node.Node
            The node.
        """
        self.events.add_node(node)

    def remove_node(self, node):
        """Remove a node: neither DDS nor the process hands it anything more.

        Parameters
        ----------
        node : rclpy.node.Node
            The node.
        """
        self.events.remove_node(node)
        self.local.remove_node(node)

    def get_nodes(self):
        """The nodes added.

        Returns
        -------
        list of rclpy.node.Node
            The nodes.
        """
        return self.events.get_nodes()

    def spin_once(self, timeout_sec=None):
        """Hand on the queued in-process messages; if there were none, one EventsExecutor spin.

        Parameters
        ----------
        timeout_sec : float, optional
            Longest wait of the EventsExecutor [s].
        """
        handed_on = self.local.dispatch()
        self.events.spin_once(timeout_sec=0.0 if handed_on else timeout_sec)

    def spin_until_future_complete(self, future, timeout_sec=None):
        """Hand on the queued in-process messages, then spin the EventsExecutor until `future`
        is done, a message is queued in the process, or `timeout_sec` passes (once without
        waiting when the in-process messages completed the future).

        Parameters
        ----------
        future : rclpy.task.Future
            The future.
        timeout_sec : float, optional
            Longest wait [s].
        """
        self.local.dispatch()
        if future.done():
            self.events.spin_once(timeout_sec=0.0)
            return
        self._future = future
        try:
            self.events.spin_until_future_complete(future, timeout_sec=timeout_sec)
        finally:
            self._future = None


def _request_stop(signum, frame):  # noqa: ARG001
    _STOP["flag"] = True
    if not _STOP["deferred"]:
        raise StopRequested()


class StopDeferred:
    """Context manager: a stop signal inside it only sets the flag (`stop_requested`), so the
    block finishes (the recorder's write of a message into the bag is never cut in the middle);
    `run_node` stops at its next loop turn. Re-entrant: the outermost block ends the deferral."""

    __slots__ = ()

    def __enter__(self):
        _STOP["deferred"] += 1

    def __exit__(self, *exc):
        _STOP["deferred"] -= 1


STOP_DEFERRED = StopDeferred()


class RawSubscriptionBatch:
    """Waits on a node's raw subscriptions and hands every message that arrived on any of them to
    its callback, in the order the messages were published (their source stamps), without an
    executor.

    For a node that only takes messages and takes many (the recorder: every topic of the graph):
    one wait for many messages instead of the EventsExecutor's event and dispatch per message.
    The order across topics matters (the bag stamps a message without a header with the
    last /clock handed on), and a take visits the subscriptions one after the other, so it could
    hold a later /clock but not an earlier message of a topic visited after it: each round
    therefore takes every subscription and hands on only what arrived more than HOLD_NS before
    the round began; the rest waits, already taken, for the next round (`flush` hands it on
    at the end). The order is the source stamps', not the reception stamps': a reader starved
    of CPU stamps a burst on reception writer by writer (every /clock of it, then every
    /controller/mode), so reception order is not publication order; the graph's writers are
    on one host, one clock. The take and the callbacks run inside STOP_DEFERRED, so a stop signal never
    falls between taking a message and handing it on (it would be lost). Uses rclpy's wait set
    (the low-level binding rclpy's own executors use; rclpy is pinned).

    Parameters
    ----------
    node : rclpy.node.Node
        The node (its context).
    entries : sequence of (rclpy.subscription.Subscription, callable)
        Raw subscriptions and their callback(bytes).
    """

    HOLD_NS = 2_000_000     # a message younger than this at the round's start waits a round
    TAKE_MAX = 4096         # most messages taken from one subscription in a round

    def __init__(self, node, entries):
        from rclpy.impl.implementation_singleton import rclpy_implementation
        self._entries = [(sub, sub.handle, cb) for sub, cb in entries]
        self._wait_set = rclpy_implementation.WaitSet(len(self._entries), 0, 0, 0, 0, 0,
                                                      node.context.handle)
        self._held = []          # taken, not yet handed on: (source ns, received ns, entry, bytes)
        self.source_ns = None    # the source stamp [ns] of the message being handed on

    def dispatch(self, timeout_s):
        """Wait up to `timeout_s` for a message (HOLD_NS while some are held), then take every
        message and hand on, in publication order, those up to the first that arrived after
        the round's cut.

        Parameters
        ----------
        timeout_s : float
            Longest wait for the first message [s].

        Returns
        -------
        int
            Messages handed on.
        """
        ws = self._wait_set
        ws.clear_entities()
        for _sub, handle, _cb in self._entries:
            ws.add_subscription(handle)
        ws.wait(int((min(timeout_s, 2 * self.HOLD_NS / 1e9) if self._held else timeout_s) * 1e9))
        with STOP_DEFERRED:
            # (the source and reception stamps are the system clock's, as time_ns)
            cut = time.time_ns() - self.HOLD_NS
            batch = self._held
            for i, (sub, handle, _cb) in enumerate(self._entries):
                for _ in range(self.TAKE_MAX):      # (a flooded topic cannot starve the rest)
                    taken = handle.take_message(sub.msg_type, True)
                    if taken is None:
                        break
                    info = taken[1]
                    batch.append((info["source_timestamp"] or info["received_timestamp"],
                                  info["received_timestamp"], i, taken[0]))
            if not batch:
                return 0
            batch.sort(key=lambda m: (m[0], m[2]))
            n = 0
            while n < len(batch) and batch[n][1] <= cut:
                n += 1
            ready, self._held = batch[:n], batch[n:]
            self._hand_on(ready)
        return n

    def _hand_on(self, ready):
        # a callback that raises (the bag's write failing) loses none of the messages taken
        # with it: they wait, first in line, for the next round or `flush`
        for j, (src, _rcv, i, data) in enumerate(ready):
            self.source_ns = src        # the message's source stamp, for the callback
            try:
                self._entries[i][2](data)
            except BaseException:
                self._held = ready[j + 1:] + self._held
                raise

    def flush(self):
        """Hand on every held message, in arrival order (at the end of the recording).

        Returns
        -------
        int
            Messages handed on.
        """
        with STOP_DEFERRED:
            held, self._held = self._held, []
            self._hand_on(held)
        return len(held)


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
    until done or SIGINT/SIGTERM, publish exit stats, shut down cleanly (`run_nodes` of one).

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
    return run_nodes([factory], args)


QUIET_S = 0.05      # composed: the nodes are idle once a spin this long changes no count


def _published_total(nodes):
    return sum(sum(n.published.values()) + sum(n.faults.values()) for n in nodes)


def drain(executor, nodes, limit_s=5.0):
    """Let the other nodes of a composed process answer what the driver published last: spin
    until a spin of QUIET_S changes none of their publish or fault counts (at most `limit_s`).

    Parameters
    ----------
    executor : rclpy.executors.Executor
        The process's executor.
    nodes : sequence of SimNode
        The nodes whose counts are watched.
    limit_s : float, optional
        Longest drain [s].
    """
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        before = _published_total(nodes)
        end = time.monotonic() + QUIET_S
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=max(0.0, end - time.monotonic()))
        if _published_total(nodes) == before:
            return


def run_nodes(factories, args=None, names=None):
    """main() of a process holding one node or several (composed, like a ROS 2 component
    container): init once, build the nodes in order (one-line error, exit 2, on bad parameters),
    add them to one EventsExecutor and let the last one, the driver, step it until it is done or
    SIGINT/SIGTERM arrives; the others run in its spins (their callbacks). At the end the others
    answer the driver's last messages (`drain`), then every node publishes its exit stats (the
    driver first, as the launcher stops the ticking node first) and the process shuts down.

    Each node keeps its own name, parameters (its section of the parameter file), topics and
    QoS. Composed (several nodes and their `names`), a message from one of them to another is
    handed over within the process (`LocalDelivery`, `ComposedExecutor`) and still goes out over
    DDS, so a recorder or a replacement node in another process sees the same graph.

    Parameters
    ----------
    factories : sequence of callable
        factory() -> SimNode for each node; the last is the driver.
    args : list of str, optional
        Command-line arguments for rclpy.init (ROS arguments).
    names : sequence of str, optional
        The nodes' names, for the one-line error of a node with bad parameters.

    Returns
    -------
    int
        Exit status: 2 for bad parameters (ParameterError), else the driver's ``exit_code``
        attribute (0 when it has none).
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _request_stop)
    signal.signal(signal.SIGTERM, _request_stop)
    nodes = []
    code = 0
    local = LocalDelivery(names) if len(factories) > 1 and names else None
    try:
        try:
            _LOCAL["delivery"] = local
            for factory in factories:
                nodes.append(factory())
        except ParameterError as e:
            # composed, the line names the node (the process is not named after it)
            where = f"node {names[len(nodes)]}: " if names else ""
            print(f"{sys.argv[0].rsplit('/', 1)[-1]}: error: {where}{e}", file=sys.stderr, flush=True)
            return 2
        node = nodes[-1]
        for n in nodes:
            n.get_logger().info(f"started: pid {os.getpid()}, ROS_DOMAIN_ID "
                                f"{os.environ.get('ROS_DOMAIN_ID', '0')}"
                                + (f", composed with {len(nodes) - 1} other nodes" if len(nodes) > 1 else ""))
        from rclpy.experimental import EventsExecutor
        # a node that waits on its subscriptions itself (`takes_own_messages`, the recorder)
        # is not given an executor: one would queue an event per message it never dispatches
        if local is not None:
            executor = ComposedExecutor(local)
        elif len(nodes) == 1 and getattr(node, "takes_own_messages", False):
            executor = None
        else:
            executor = EventsExecutor()
        if executor is not None:
            for n in nodes:
                executor.add_node(n)
        try:
            while rclpy.ok() and not node.done() and not stop_requested():
                # (the flag as well as the exception: a callback that catches broadly must not
                # swallow a stop request)
                node.step(executor)
            if len(nodes) > 1 and not stop_requested():
                # the driver is done: it takes nothing more (what the others answer to its last
                # message would reach it as stale), the others answer that message
                executor.remove_node(node)
                drain(executor, nodes[:-1])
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
        for n in [node] + nodes[:-1]:
            log = n.get_logger()
            log.info(f"stopping ({'stop signal' if stop_requested() else 'run complete'}), exit status "
                     f"{getattr(n, 'exit_code', 0)}")
            n.on_exit()
            n.publish_stats()
            log.info("exit stats: " + json.dumps(n.stats(), sort_keys=True))
        for n in [node] + nodes[:-1]:
            # one wait for every node's acknowledgements (composed: not one after the other)
            n.wait_acknowledged()
        if executor is not None:
            for n in nodes:
                if n in executor.get_nodes():
                    executor.remove_node(n)
    except StopRequested:
        code = 0
    finally:
        _LOCAL["delivery"] = None
        for n in nodes:
            try:
                n.destroy_node()
            except Exception:  # noqa: BLE001
                pass
        rclpy.try_shutdown()
    return code
