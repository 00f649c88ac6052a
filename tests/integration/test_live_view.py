"""Issue 15 item 4, the live view: `run_sim.sh --foxglove PORT` streams the running graph over the
Foxglove WebSocket protocol. A protocol client of the tests' own (tests/foxglove_ws_client.py)
subscribes during a run and receives the truth and the frame tree; the run's bag is the same as
without the live view (bit-identical truth and every simulation message); a bad port is one line
and exit 2 before anything starts; SIGTERM still leaves a readable bag. Every run_sim.sh reserves
its own ROS_DOMAIN_ID (the launcher's domain lock)."""
import glob
import os
import signal
import socket

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from foxglove_ws_client import SUBPROTOCOLS, connect_when_up, record
from integration.conftest import finish, start_run_sim, wait_for_tick
from sat_common.interface import TOPIC_BY_NAME
from sat_sim import bag as B

ARGS = ["--seed", "7", "--set", "run.duration_s=300"]
STORE = get_typestore(Stores.ROS2_JAZZY)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def raw_messages(bag):
    """{topic: [(log time, raw CDR bytes)]} of every topic of a bag, in log-time order."""
    out = {}
    with B._reader(bag) as r:
        for conn, t, raw in r.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same run with the live view (a client recording what it streams) and without."""
    port = free_port()
    live_out = tmp_path_factory.mktemp("live")
    proc = start_run_sim(live_out, ARGS + ["--foxglove", str(port)])
    ws = connect_when_up(f"ws://127.0.0.1:{port}", timeout_s=180, stop=lambda: proc.poll() is not None)
    assert ws is not None, "the run ended before its live view accepted a client"
    with ws:
        seen = record(ws, {"/truth/odom", "/tf", "/tf_static", "/viewer/scene", "/attitude/angles"}, timeout_s=300)
    out, err = finish(proc)
    assert proc.returncode == 0, err
    plain_out = tmp_path_factory.mktemp("plain")
    proc = start_run_sim(plain_out, ARGS)
    _, err2 = finish(proc)
    assert proc.returncode == 0, err2
    bags = [glob.glob(os.path.join(str(d), "*", "bag"))[0] for d in (live_out, plain_out)]
    return {"client": seen, "live_bag": bags[0], "plain_bag": bags[1], "stdout": out}


def test_a_client_receives_the_truth_and_the_frames_during_the_run(runs):
    seen = runs["client"]
    assert seen.subprotocol in SUBPROTOCOLS and "time" in seen.server_info["capabilities"]
    ch = seen.channels["/truth/odom"]
    assert (ch["encoding"], ch["schemaEncoding"], ch["schemaName"]) == ("cdr", "ros2msg", "nav_msgs/msg/Odometry")
    assert seen.channels["/tf"]["schemaName"] == "tf2_msgs/msg/TFMessage"
    assert "MSG: geometry_msgs/TransformStamped" in seen.channels["/tf"]["schema"]
    # the channels a client can list: the run's DDS topics and the derived ones
    assert {"/clock", "/sensors/magnetometer", "/actuators/dipole_cmd", "/viewer/vectors"} <= set(seen.channels)
    assert len(seen.messages["/truth/odom"]) > 200 and len(seen.messages["/tf"]) > 200
    assert len(seen.messages["/tf_static"]) >= 1 and len(seen.messages["/viewer/scene"]) >= 1
    # the server's time is the sim time of the run: ends at its last tick
    assert seen.times == sorted(seen.times) and seen.times[-1] == 300 * 10**9
    assert "ws://127.0.0.1:" in runs["stdout"]


def test_live_messages_are_the_recorded_ones(runs):
    """The truth streamed is the bag's, byte for byte, at the same log time; the derived /tf and
    attitude are the recorder's (the same code, sat_sim.viewer_stream), compared decoded."""
    recorded = raw_messages(runs["live_bag"])
    bag_odom = dict(recorded["/truth/odom"])
    for t_ns, data in runs["client"].messages["/truth/odom"]:
        assert bag_odom[t_ns] == data
    bag_tf = dict(recorded["/tf"])
    for t_ns, data in runs["client"].messages["/tf"]:
        live = STORE.deserialize_cdr(data, "tf2_msgs/msg/TFMessage")
        rec = STORE.deserialize_cdr(bag_tf[t_ns], "tf2_msgs/msg/TFMessage")
        assert [x.child_frame_id for x in live.transforms] == [x.child_frame_id for x in rec.transforms]
        for a, b in zip(live.transforms, rec.transforms):
            qa, qb = a.transform.rotation, b.transform.rotation
            assert np.allclose([qa.x, qa.y, qa.z, qa.w], [qb.x, qb.y, qb.z, qb.w], rtol=0, atol=1e-12)
    bag_att = dict(recorded["/attitude/angles"])
    for t_ns, data in runs["client"].messages["/attitude/angles"]:
        a = STORE.deserialize_cdr(data, "geometry_msgs/msg/Vector3Stamped").vector
        b = STORE.deserialize_cdr(bag_att[t_ns], "geometry_msgs/msg/Vector3Stamped").vector
        assert np.allclose([a.x, a.y, a.z], [b.x, b.y, b.z], rtol=0, atol=1e-12)


def test_sensor_messages_carry_the_noise_covariance(runs):
    """(issue 15 item 6, checked on this run's bag) the magnetometer and gyro messages carry
    diag(std^2) of the default scenario's white noise."""
    from satsim_testing import scenario_params
    p = scenario_params("default")
    msgs = B.read_messages(runs["plain_bag"], ["/sensors/magnetometer", "/sensors/gyro"])
    mag = np.array(msgs["/sensors/magnetometer"][-1][1].magnetic_field_covariance).reshape(3, 3)
    gyro = np.array(msgs["/sensors/gyro"][-1][1].angular_velocity_covariance).reshape(3, 3)
    assert p["magnetometer.noise_std_T"] > 0
    assert np.array_equal(mag, np.diag([p["magnetometer.noise_std_T"] ** 2] * 3))
    assert np.allclose(gyro, np.diag([np.radians(p["gyro.noise_std_deg_s"]) ** 2] * 3), rtol=1e-14, atol=0)


def test_the_recorded_bag_offers_the_contract_qos(runs):
    """(issue 15 item 6) metadata.yaml records each topic's offered QoS from the contract: the
    latched topics transient local, so a replay latches them again."""
    import yaml
    meta = yaml.safe_load(open(os.path.join(runs["plain_bag"], "metadata.yaml")))["rosbag2_bagfile_information"]
    qos = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"][0]
           for t in meta["topics_with_message_count"]}
    for topic in ("/tf_static", "/satsim/provenance", "/satsim/node_stats"):
        assert qos[topic]["durability"] == "transient_local", topic
    for topic in ("/truth/odom", "/tf", "/sensors/magnetometer"):
        assert (qos[topic]["durability"], qos[topic]["reliability"]) == ("volatile", "reliable"), topic
    assert set(qos) == set(B.topic_counts(runs["plain_bag"]))


def test_the_bag_is_unchanged_by_the_live_view(runs):
    live, plain = runs["live_bag"], runs["plain_bag"]
    t_live, t_plain = B.truth_arrays(live), B.truth_arrays(plain)
    assert len(t_live["t_s"]) == 301
    for key in ("t_s", "q", "omega", "r_eci", "v_body"):
        assert np.array_equal(t_live[key], t_plain[key]), key
    assert B.topic_counts(live) == B.topic_counts(plain)
    a, b = raw_messages(live), raw_messages(plain)
    # every simulation message, byte for byte (the bookkeeping topics carry wall times, pids and
    # the run's own parameters: the live run's start-up waits count the bridge); a message
    # without a header (/controller/mode) is logged at the recorder's last /clock, which depends
    # on the arrival order in any two runs: its payloads are compared, in order
    for topic in a:
        if topic.startswith("/satsim/"):
            continue
        if TOPIC_BY_NAME[topic].type == "std_msgs/msg/String":
            assert [d for _, d in a[topic]] == [d for _, d in b[topic]], topic
        else:
            assert a[topic] == b[topic], topic


@pytest.mark.parametrize("port", ["70000", "0", "http"])
def test_a_port_out_of_range_is_one_line_and_exit_2(tmp_path, port):
    proc = start_run_sim(tmp_path, ARGS + ["--foxglove", port])
    out, err = finish(proc, timeout=120)
    assert proc.returncode == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("run_sim: error: --foxglove: port"), err
    assert not os.listdir(tmp_path)            # nothing started, nothing to lose


def test_a_port_in_use_is_one_line_and_exit_2(tmp_path):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        proc = start_run_sim(tmp_path, ARGS + ["--foxglove", str(port)])
        out, err = finish(proc, timeout=120)
    assert proc.returncode == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and f"cannot listen on 127.0.0.1:{port}" in lines[0], err
    assert not os.listdir(tmp_path)


def test_sigterm_during_a_live_run_leaves_a_readable_bag(tmp_path):
    proc = start_run_sim(tmp_path, ["--seed", "7", "--set", "run.duration_s=3000", "--foxglove", str(free_port())])
    run = wait_for_tick(proc, tmp_path, 50)
    proc.send_signal(signal.SIGTERM)
    out, err = finish(proc)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "interrupted by SIGTERM" in err
    truth = B.truth_arrays(os.path.join(run, "bag"))
    assert len(truth["t_s"]) > 50 and np.all(np.diff(truth["t_s"]) > 0)
    assert os.path.exists(os.path.join(run, "logs", "foxglove_bridge.log"))
