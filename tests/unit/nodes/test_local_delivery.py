"""sat_common.node_support.LocalDelivery and ComposedExecutor (the composed layout's delivery
within the process, like rclcpp's intra-process communication): which subscriptions it serves,
the order it hands messages on in (publication order, what the callbacks publish meanwhile
included), a node removed takes nothing more, and with real rclpy nodes the subscriber gets
the publisher's very bytes with no DDS reader while the message still goes out over DDS."""
import time

import pytest
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from sat_common import cdr
from sat_common.node_support import (_LOCAL, ComposedExecutor, LocalDelivery, LocalSubscription,
                                     SimNode, msg_class, qos_profile)
from sat_common.interface import TOPIC_BY_NAME
from sat_common.shared_parameters import SHARED

FIELD = "/environment/magnetic_field"      # published by environment, taken by sensors


class FakeNode:
    pass


def test_serves_a_topic_whose_publisher_is_another_node_of_the_process():
    local = LocalDelivery(["environment", "sensors", "dynamics"])
    assert local.serves(FIELD, "sensors")
    assert local.serves("/truth/odom", "environment")
    assert not local.serves(FIELD, "environment")                  # its own publication
    assert not local.serves("/actuators/dipole_cmd", "dynamics")    # the controller is elsewhere
    assert not local.serves("/satsim/recorder_progress", "dynamics")
    assert not local.serves("/not/in/the/contract", "dynamics")


def test_hands_on_in_publication_order_with_what_callbacks_publish():
    local = LocalDelivery(["dynamics", "environment", "sensors"])
    a, b = FakeNode(), FakeNode()
    seen = []

    def on_odom(data):
        seen.append(("env", "/truth/odom", data))
        local.offer(FIELD, b"field-of-" + data)       # published from within a callback

    local.subscribe(a, "/truth/odom", on_odom)
    local.subscribe(b, "/truth/odom", lambda d: seen.append(("sensors", "/truth/odom", d)))
    local.subscribe(b, FIELD, lambda d: seen.append(("sensors", FIELD, d)))
    local.offer("/truth/odom", b"k0")
    local.offer("/truth/odom", b"k1")
    local.offer("/environment/torque/total", b"nobody")           # no subscriber: not queued
    assert len(local.queue) == 2 and local.subscribers("/truth/odom") == 2
    assert local.dispatch() == 4
    assert seen == [("env", "/truth/odom", b"k0"), ("sensors", "/truth/odom", b"k0"),
                    ("env", "/truth/odom", b"k1"), ("sensors", "/truth/odom", b"k1"),
                    ("sensors", FIELD, b"field-of-k0"), ("sensors", FIELD, b"field-of-k1")]
    assert local.dispatch() == 0


def test_a_removed_node_takes_nothing_more_and_a_queued_message_wakes_the_spin():
    local = LocalDelivery(["dynamics", "environment"])
    a, b = FakeNode(), FakeNode()
    got = []
    local.subscribe(a, "/truth/odom", lambda d: got.append(("a", d)))
    local.subscribe(b, "/environment/torque/held", lambda d: got.append(("b", d)))
    wakes = []
    local.wake = lambda: wakes.append(1)
    local.offer("/environment/torque/held", b"x")
    local.remove_node(b)
    assert local.subscribers("/environment/torque/held") == 0
    local.offer("/environment/torque/held", b"y")
    local.offer("/truth/odom", b"z")
    local.dispatch()
    assert got == [("a", b"z")] and len(wakes) == 2


class _Node(SimNode):
    def __init__(self, name):
        super().__init__(name, SHARED)


def composed_pair():
    """An environment and a sensors node built as run_nodes builds a composed process's nodes."""
    local = LocalDelivery(["environment", "sensors"])
    _LOCAL["delivery"] = local
    try:
        return local, _Node("environment"), _Node("sensors")
    finally:
        _LOCAL["delivery"] = None


def test_nodes_of_one_process_exchange_the_bytes_without_a_dds_reader(ros_context):
    local, env, sensors = composed_pair()
    outside = Node("local_delivery_outside")       # another process's view: a plain DDS reader
    heard = []
    outside.create_subscription(msg_class(TOPIC_BY_NAME[FIELD].type), FIELD, heard.append,
                                qos_profile(TOPIC_BY_NAME[FIELD].qos), raw=True)
    got = []
    sub = sensors.make_subscription(FIELD, got.append, raw=True)
    assert isinstance(sub, LocalSubscription) and sub.get_publisher_count() == 0   # none yet
    pub = env.make_publisher(FIELD)
    assert sub.get_publisher_count() == 1
    assert env.local_subscribers(FIELD) == 1
    executor = ComposedExecutor(local)
    for n in (env, sensors, outside):
        executor.add_node(n)
    try:
        deadline = time.monotonic() + 20.0
        while pub.get_subscription_count() < 1:       # only the outside reader exists on DDS
            assert time.monotonic() < deadline, "the outside reader never matched"
            executor.spin_once(timeout_sec=0.05)
        data = cdr.magnetic_field(7_000_000_000, "body", (1e-5, -2e-5, 3e-5))
        env.publish(FIELD, data)
        executor.spin_once(timeout_sec=0.0)
        assert got == [data]                          # the publisher's very bytes
        while not heard:
            assert time.monotonic() < deadline, "the message did not go out over DDS"
            executor.spin_once(timeout_sec=0.05)
        assert bytes(heard[0]) == data
        assert pub.get_subscription_count() == 1      # sensors has no DDS reader of it
        # a message object goes to the process's subscribers serialised
        msg = msg_class(TOPIC_BY_NAME[FIELD].type)()
        msg.magnetic_field.x = 4e-5
        env.publish(FIELD, msg)
        executor.spin_once(timeout_sec=0.0)
        assert len(got) == 2        # (CDR padding bytes are not defined: compare the values)
        back = deserialize_message(got[1], type(msg))
        assert back.magnetic_field.x == 4e-5 and back.header.frame_id == ""
    finally:
        for n in (env, sensors, outside):
            executor.remove_node(n)
            n.destroy_node()


def test_messages_from_outside_are_taken_while_the_chain_keeps_every_spin_busy(ros_context):
    # the composed chain's own messages complete every lockstep wait at once; a message that
    # comes over DDS (the stereo program, the recorder's progress) must still be taken
    from rclpy.task import Future
    local, env, sensors = composed_pair()
    progress = "/satsim/recorder_progress"           # published by the recorder: over DDS
    outside = Node("local_delivery_outside_pub")
    out_pub = outside.create_publisher(msg_class(TOPIC_BY_NAME[progress].type), progress,
                                       qos_profile(TOPIC_BY_NAME[progress].qos))
    from_outside = []
    sensors.make_subscription(progress, from_outside.append)
    wake = []
    sensors.make_subscription(FIELD, lambda d: wake[-1].set_result(None), raw=True)
    env.make_publisher(FIELD)
    executor = ComposedExecutor(local)
    for n in (env, sensors):
        executor.add_node(n)
    try:
        deadline = time.monotonic() + 20.0
        while out_pub.get_subscription_count() < 1:
            assert time.monotonic() < deadline, "not matched"
            time.sleep(0.01)
        out_pub.publish(msg_class("std_msgs/msg/String")(data="{}"))
        for _ in range(2000):                        # ticks whose waits the chain completes
            wake.append(Future())
            env.publish(FIELD, cdr.magnetic_field(0, "body", (0.0, 0.0, 1e-5)))
            executor.spin_until_future_complete(wake[-1], timeout_sec=1.0)
            assert wake[-1].done()
            if from_outside:
                break
            time.sleep(0.001)
        assert from_outside, "a DDS message was never taken"
    finally:
        for n in (env, sensors):
            executor.remove_node(n)
            n.destroy_node()
        outside.destroy_node()
