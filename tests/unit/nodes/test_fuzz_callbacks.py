"""Issue 6 item 4: fuzz every subscription callback of every node with hypothesis-generated
messages of the subscribed type (NaN/Inf, huge values, wrong frames, out-of-order and off-tick
stamps), serialised for the raw (CDR bytes) subscriptions of the tick chain; random bytes for
every raw subscription. A callback must never raise: it publishes, holds the message for its
tick, or counts a rejection."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message

SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                   st.floats(min_value=-1e8, max_value=1e8),
                   st.sampled_from([0.0, 1.0, -1.0, 7.0e6, 3.0e-5, 1e300]))
FRAMES = st.sampled_from(["eci", "body", "orbital", "", "map"])


@pytest.fixture(scope="module")
def nodes(ros_context, tmp_path_factory):
    from sat_controller.controller_node import ControllerNode
    from sat_dynamics.dynamics_node import DynamicsNode
    from sat_dynamics.environment_node import EnvironmentNode
    from sat_sensors.sensors_node import SensorsNode
    from sat_sim.recorder_node import RecorderNode
    out = str(tmp_path_factory.mktemp("fuzzbag") / "bag")
    made = [EnvironmentNode(), SensorsNode(), ControllerNode(), DynamicsNode(),
            RecorderNode(parameter_overrides=[Parameter("output_dir", value=out)])]
    yield {n.get_name(): n for n in made}
    for n in made:
        n.destroy_node()


def fill(msg, draw):
    """Fill every field of a ROS message recursively with drawn values."""
    for name, ftype in msg.get_fields_and_field_types().items():
        cur = getattr(msg, name)
        if ftype == "double" or ftype == "float":
            setattr(msg, name, draw(FLOATS) if ftype == "double" else 0.0)
        elif ftype == "string":
            setattr(msg, name, draw(FRAMES))
        elif ftype.startswith("double["):
            setattr(msg, name, [draw(FLOATS) for _ in range(len(cur))])
        elif ftype == "builtin_interfaces/Time":
            cur.sec = draw(st.integers(0, 2 ** 31 - 1) | st.integers(0, 50))
            cur.nanosec = draw(st.sampled_from([0, 0, 1, 500_000_000, 999_999_999]))
        elif hasattr(cur, "get_fields_and_field_types"):
            fill(cur, draw)
    return msg


def subscriptions(node):
    return [s for s in node.subscriptions if s.topic_name != "/parameter_events"]


@pytest.mark.parametrize("name", ["environment", "sensors", "controller", "dynamics"])
@given(data=st.data())
@SETTINGS
def test_typed_callbacks_never_raise(nodes, name, data):
    node = nodes[name]
    subs = subscriptions(node)
    assert subs, f"{name} subscribes to nothing?"
    for sub in subs:
        msg = fill(sub.msg_type(), data.draw)
        before = sum(node.published.values()) + sum(node.faults.values())
        sub.callback(serialize_message(msg) if sub.raw else msg)
        after = sum(node.published.values()) + sum(node.faults.values())
        assert after >= before


@pytest.mark.parametrize("name", ["environment", "sensors", "controller", "dynamics"])
@given(blob=st.binary(max_size=120), data=st.data())
@SETTINGS
def test_raw_tick_callbacks_count_what_they_cannot_read(nodes, name, blob, data):
    """Bytes that are not CDR of the topic's type (random, cut short, big-endian) are counted as
    rejected, never raise."""
    node = nodes[name]
    subs = [s for s in subscriptions(node) if s.raw]
    assert subs, f"{name} reads no topic as bytes?"
    sub = data.draw(st.sampled_from(subs))
    good = serialize_message(fill(sub.msg_type(), data.draw))
    # cut to at most 30 bytes: shorter than any message of these types (rclpy's serialisation may
    # carry trailing bytes, so a cut near its end could still hold the whole message)
    payload = data.draw(st.sampled_from([blob, good[:data.draw(st.integers(0, 30))], b"\x00\x00" + good[2:]]))
    before = sum(node.faults.values())
    sub.callback(payload)
    assert sum(node.faults.values()) == before + 1


@given(blob=st.binary(max_size=80), text=st.text(max_size=60), data=st.data())
@SETTINGS
def test_recorder_raw_callbacks_never_raise(nodes, blob, text, data):
    from std_msgs.msg import String
    node = nodes["recorder"]
    subs = [s for s in subscriptions(node) if s.raw]
    assert len(subs) > 10
    sub = data.draw(st.sampled_from(subs))
    payload = data.draw(st.sampled_from([blob, serialize_message(String(data=text))]))
    before = node.count[sub.topic_name]
    sub.callback(payload)
    assert node.count[sub.topic_name] == before + 1
    node.expected_counts()
    node.done()


@pytest.mark.parametrize("payload", [
    bytes([0, 1, 0, 0]) + b"\x00" * 5,                       # little-endian, header cut short
    bytes([0, 1, 0, 0]) + b"\x00" * 8,                       # stamp, no frame_id length
    bytes([0, 1, 0, 0]) + b"\x00" * 8 + b"\xff\xff\x7f\x00",   # frame_id length past the end
])
def test_recorder_records_undecodable_viewer_sources_and_counts_them(nodes, payload):
    """The cases hypothesis found: truth odometry too short for the viewer's decoder is recorded
    as it came, yields no derived topic and counts one viewer_undecodable fault."""
    node = nodes["recorder"]
    sub = next(s for s in subscriptions(node) if s.raw and s.topic_name == "/truth/odom")
    before = node.count["/truth/odom"]
    faults = node.faults.get("viewer_undecodable", 0)
    sub.callback(payload)
    assert node.count["/truth/odom"] == before + 1
    assert node.faults.get("viewer_undecodable", 0) == faults + 1


def test_rejections_are_counted(nodes):
    """The catalogue, spelled out once: NaN, wrong frame and out-of-order stamps are counted."""
    from nav_msgs.msg import Odometry
    env = nodes["environment"]
    good = Odometry()
    good.header.frame_id = "eci"
    good.header.stamp.sec = 10
    good.pose.pose.position.x = 7.0e6
    good.pose.pose.orientation.w = 1.0
    env.on_odom(serialize_message(good))
    f0 = dict(env.faults)
    env.on_odom(serialize_message(good))                                   # same stamp again: out of order
    bad = Odometry()
    bad.header.frame_id = "body"
    bad.header.stamp.sec = 11
    env.on_odom(serialize_message(bad))                                    # wrong frame
    nan = Odometry()
    nan.header.frame_id = "eci"
    nan.header.stamp.sec = 12
    nan.pose.pose.position.x = float("nan")
    env.on_odom(serialize_message(nan))
    assert env.faults.get("truth_odom:rejected_out_of_order", 0) == f0.get("truth_odom:rejected_out_of_order", 0) + 1
    assert env.faults.get("truth_odom:rejected_invalid", 0) == f0.get("truth_odom:rejected_invalid", 0) + 2
