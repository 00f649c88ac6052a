"""The live view's ROS-free parts (sat_sim.live_view) and its place in the run's files
(sat_sim.run_files with live_view): the port check, the channels, the latched re-send and the
start-up waits that count the bridge."""
import json
import socket

import pytest
from rosbags.typesys import Stores, get_typestore

from satsim_testing import SCENARIOS
from sat_sim.live_view import LiveChannels, PortError, check_port, live_topics
from sat_sim.run_files import BRIDGE_NODE, recorded_topics, write_run_files
from sat_sim.scenario import resolve_scenario

STORE = get_typestore(Stores.ROS2_JAZZY)


class StubChannel:
    def __init__(self, topic, type_name, definition):
        self.topic, self.type_name, self.definition, self.logged = topic, type_name, definition, []

    def log(self, data, log_time):
        self.logged.append((log_time, data))


@pytest.mark.parametrize("port", [0, -1, 65536, 70000, True, "8765"])
def test_a_port_out_of_range_is_refused(port):
    with pytest.raises(PortError, match=r"must be in \[1, 65535\]"):
        check_port("127.0.0.1", port)


def test_a_port_someone_listens_on_is_refused_and_a_free_one_accepted():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        with pytest.raises(PortError, match=f"cannot listen on 127.0.0.1:{port}"):
            check_port("127.0.0.1", port)
    check_port("127.0.0.1", port)          # closed again: free


def test_live_topics_split_the_recorded_set_in_contract_order():
    forwarded, derived = live_topics({"/tf", "/truth/odom", "/clock", "/attitude/angles"})
    assert forwarded == ["/clock", "/truth/odom"]
    assert derived == ["/tf", "/attitude/angles"]


def test_channels_carry_the_ros2msg_definition_and_resend_latched_messages():
    live = LiveChannels(StubChannel, STORE, ["/truth/odom", "/tf_static", "/satsim/node_stats"])
    odom = live.channels["/truth/odom"]
    assert odom.type_name == "nav_msgs/msg/Odometry"
    # the definition rosbag2 writes: the type's fields, then each dependency after a '=' line
    assert odom.definition.startswith("std_msgs/Header header\nstring child_frame_id\n")
    assert "\nMSG: geometry_msgs/PoseWithCovariance\n" in odom.definition
    live.log("/truth/odom", 5, b"\x00\x01\x00\x00a")
    live.log("/tf_static", 0, bytearray(b"\x00\x01\x00\x00s"))
    live.subscribed("/truth/odom")          # not latched: nothing again
    live.subscribed("/tf_static")
    live.send_latched()
    assert odom.logged == [(5, b"\x00\x01\x00\x00a")]
    assert live.channels["/tf_static"].logged == [(0, b"\x00\x01\x00\x00s")] * 2
    assert live.sent == {"/truth/odom": 1, "/tf_static": 2, "/satsim/node_stats": 0}
    live.send_latched()                     # once per subscription
    assert len(live.channels["/tf_static"].logged) == 2


def test_the_bridge_is_counted_in_both_start_up_waits(tmp_path):
    for d in ("a", "b"):
        (tmp_path / d).mkdir()
    resolved = resolve_scenario(f"{SCENARIOS}/default.yaml")
    plain = write_run_files(resolve_scenario(f"{SCENARIOS}/default.yaml"), str(tmp_path / "a"), "default")
    live = write_run_files(resolved, str(tmp_path / "b"), "default",
                           live_view={"foxglove.port": 8765, "foxglove.host": "127.0.0.1"})
    assert BRIDGE_NODE not in plain.start_order
    assert live.start_order[:2] == ["recorder", BRIDGE_NODE] and live.start_order[-1] == "dynamics"
    forwarded = set(live_topics(recorded_topics(resolved["recorder"]))[0])
    w0 = json.loads(plain.sections["dynamics"]["lockstep.wait_topics"])
    w1 = json.loads(live.sections["dynamics"]["lockstep.wait_topics"])
    assert set(w0) == set(w1) and w0
    for topic, (npub, nsub) in w0.items():
        assert w1[topic] == [npub, nsub + (topic in forwarded)], topic
    e0 = json.loads(plain.sections["sensors"]["startup.expected_subscribers"])
    e1 = json.loads(live.sections["sensors"]["startup.expected_subscribers"])
    assert e1["/sensors/magnetometer"] == e0["/sensors/magnetometer"] + 1
    assert e1["/satsim/recorder_progress"] == e0["/satsim/recorder_progress"]   # not recorded: not bridged
    bridge = live.sections[BRIDGE_NODE]
    assert bridge["foxglove.port"] == 8765 and bridge["foxglove.camera"] is False
    for name in ("viewer.tf_period_s", "epoch_utc", "time.control_period_s", "topics"):
        assert bridge[name] == resolved["recorder"][name], name
    assert "/truth/odom" in forwarded and "/tf" not in forwarded
