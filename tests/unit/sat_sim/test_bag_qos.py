"""Offered QoS profiles in the bag (issue 15 item 6; sat_sim.bag_qos): written as rosbag2 writes
them (metadata.yaml `offered_qos_profiles`, version 9: names in lower case), read back by the
rosbags reader, and what a replay publishes with (sat_sim.replay.publisher_qos): a topic the
bag recorded as transient local is latched again, whatever the contract says."""
import yaml
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from sat_common.interface import LATCHED, LATCHED_MANY, STREAM, TOPIC_BY_NAME, Qos
from sat_sim.bag import open_reader
from sat_sim.bag_qos import offered_qos_profiles, recorded_qos
from sat_sim.replay import publisher_qos

STORE = get_typestore(Stores.ROS2_JAZZY)


def write(path, topics):
    w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    for topic, qos in topics:
        w.add_connection(topic, TOPIC_BY_NAME[topic].type, typestore=STORE,
                         offered_qos_profiles=offered_qos_profiles(qos) if qos is not None else ())
    w.close()


def test_metadata_holds_rosbag2s_offered_qos_profiles(tmp_path):
    write(tmp_path / "bag", [("/truth/odom", STREAM), ("/satsim/provenance", LATCHED),
                             ("/satsim/node_stats", LATCHED_MANY)])
    meta = yaml.safe_load(open(tmp_path / "bag" / "metadata.yaml"))["rosbag2_bagfile_information"]
    by_topic = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
                for t in meta["topics_with_message_count"]}
    odom, = by_topic["/truth/odom"]
    assert (odom["history"], odom["depth"], odom["reliability"], odom["durability"]) == \
        ("keep_last", 5000, "reliable", "volatile")
    assert odom["deadline"] == {"sec": 9223372036, "nsec": 854775807} and odom["liveliness"] == "automatic"
    prov, = by_topic["/satsim/provenance"]
    assert (prov["durability"], prov["depth"]) == ("transient_local", 1)
    assert by_topic["/satsim/node_stats"][0]["depth"] == 50


def test_what_the_bag_recorded_is_what_a_replay_publishes_with(tmp_path):
    odd = Qos(reliable=True, transient_local=True, depth=3)      # /controller/mode latched, unlike the contract
    write(tmp_path / "bag", [("/controller/mode", odd), ("/truth/odom", STREAM), ("/sensors/gyro", None)])
    r = open_reader(str(tmp_path / "bag"))
    try:
        conns = {c.topic: c for c in r.connections}
        assert recorded_qos(conns["/controller/mode"]) == odd
        assert publisher_qos(conns["/controller/mode"]) == odd
        assert publisher_qos(conns["/truth/odom"]) == STREAM
        assert recorded_qos(conns["/sensors/gyro"]) is None           # no profile: the contract's
        assert publisher_qos(conns["/sensors/gyro"]) == TOPIC_BY_NAME["/sensors/gyro"].qos
    finally:
        r.close()
    assert publisher_qos(type("C", (), {"topic": "/not/in/contract", "ext": None})()) == STREAM
