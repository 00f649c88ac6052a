"""Issue 6 item 1: replay a recorded run's sensor data into a fresh controller process, open
loop; its commands equal the recorded ones bit for bit (the B-dot controller is deterministic)."""
import os
import signal
import subprocess
import sys

import numpy as np
import yaml

from satsim_testing import ROOT, reserve_test_domain
from integration.conftest import run_dds
from sat_sim import bag as B


def start(cmd, log, env):
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)


def test_replayed_sensor_data_reproduces_the_commands(dds_env):
    _, result = run_dds(dds_env / "run", "reference_bdot", [("run.duration_s", 300.0)])
    run_dir = os.path.dirname(result["bag"])
    params = yaml.safe_load(open(os.path.join(run_dir, "params.yaml")))
    out_bag = str(dds_env / "replayed")
    params["recorder"]["ros__parameters"].update(
        output_dir=out_bag, provenance_file="", topics=["/actuators/dipole_cmd", "/sensors/magnetometer"],
        expect_stats_from=[""])
    for sec in params.values():      # a different graph: no launcher manifest to wait for
        sec["ros__parameters"]["startup.expected_subscribers"] = ""
    pfile = dds_env / "replay_params.yaml"
    pfile.write_text(yaml.safe_dump(params))
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(reserve_test_domain())   # a fresh graph
    bindir = os.path.dirname(sys.executable)
    args = ["--ros-args", "--params-file", str(pfile)]
    log = open(dds_env / "replay.log", "wb")
    procs = [start([os.path.join(bindir, "recorder_node")] + args, log, env),
             start([os.path.join(bindir, "controller_node")] + args, log, env)]
    try:
        rep = subprocess.run([os.path.join(ROOT, "scripts", "replay_bag.py"), result["bag"], "--topics",
                              "/sensors/magnetometer", "/clock"], capture_output=True, text=True,
                             timeout=120, env=env)
        assert rep.returncode == 0, rep.stderr
        assert "/sensors/magnetometer 301" in rep.stdout
    finally:
        for p in procs[::-1]:
            os.killpg(p.pid, signal.SIGINT)
        for p in procs:
            p.wait(timeout=30)
        log.close()
    t_rec, m_rec = B.vector_arrays(result["bag"], "/actuators/dipole_cmd")
    t_rep, m_rep = B.vector_arrays(out_bag, "/actuators/dipole_cmd")
    assert len(t_rep) == 301
    assert np.array_equal(t_rep, t_rec) and np.array_equal(m_rep, m_rec)
    assert np.abs(m_rec).max() > 1.0                     # a real, non-trivial command history


def test_replay_rejects_bad_bags(tmp_path):
    (tmp_path / "notabag").mkdir()
    (tmp_path / "notabag" / "metadata.yaml").write_text("hello: world\n")
    for target, needle in ((tmp_path / "notabag", "not a readable"), (tmp_path / "nothing", "no such")):
        r = subprocess.run([os.path.join(ROOT, "scripts", "replay_bag.py"), str(target)], capture_output=True,
                           text=True, timeout=60)
        err = [ln for ln in r.stderr.splitlines() if not ln.startswith("satsim: ")]   # env set-up lines
        assert r.returncode == 2 and len(err) == 1 and err[0].startswith("replay_bag: error:") and needle in err[0]
        assert "Traceback" not in r.stderr


def _bag_with(tmp_path, name, topics):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    path = tmp_path / name
    w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    for topic, msgtype, msgdef in topics:
        if msgdef:
            from rosbags.typesys import get_types_from_msg
            store.register(get_types_from_msg(msgdef, msgtype))
        c = w.add_connection(topic, msgtype, typestore=store)
        if msgdef:
            w.write(c, 0, b"\x00\x01\x00\x00" + b"\x00" * 8)
    w.close()
    return path


def test_replay_rejects_empty_truncated_and_foreign_bags(tmp_path):
    empty = _bag_with(tmp_path, "empty", [])
    foreign = _bag_with(tmp_path, "foreign", [("/x", "acme_msgs/msg/Gadget", "float64 a\nfloat64 b\n")])
    truncated = tmp_path / "truncated"
    truncated.mkdir()
    src = _bag_with(tmp_path, "full", [("/x", "acme_msgs/msg/Gadget", "float64 a\nfloat64 b\n")])
    (truncated / "metadata.yaml").write_text((src / "metadata.yaml").read_text().replace("full.mcap", "truncated.mcap"))
    data = (src / "full.mcap").read_bytes()
    (truncated / "truncated.mcap").write_bytes(data[: len(data) // 2])
    for target, needle in ((empty, "no topics"), (foreign, "unknown here"), (truncated, "not a readable")):
        r = subprocess.run([os.path.join(ROOT, "scripts", "replay_bag.py"), str(target)], capture_output=True,
                           text=True, timeout=60)
        err = [ln for ln in r.stderr.splitlines() if not ln.startswith("satsim: ")]
        assert r.returncode == 2 and len(err) == 1 and needle in err[0], (target, r.stderr)
