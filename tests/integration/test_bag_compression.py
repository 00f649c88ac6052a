"""Bag compression (issue 15 item 6): the recorder's `compression` (run_sim.sh --compression)
zstd-compresses each MCAP chunk (as rosbag2's MCAP storage does) or each message (rosbag2's
compression_mode message); the default stays uncompressed. The same short run three ways over
DDS: every bag reads back to the same truth, bit for bit, and says how it is compressed."""
import os

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader

from integration.conftest import run_dds
from sat_sim import bag as B
from sat_sim.launcher import summarize

OVER = [("run.duration_s", 120.0), ("seed", 7)]


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    from satsim_testing import reserve_test_domain
    os.environ["ROS_DOMAIN_ID"] = str(reserve_test_domain())
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    out = {}
    for mode in ("none", "chunk", "message"):
        over = OVER + ([("recorder:compression", mode)] if mode != "none" else [])
        _, result = run_dds(tmp_path_factory.mktemp(mode) / "run", "default", over)
        assert summarize(result, "default")["messages_lost"] == {}
        out[mode] = result["bag"]
    return out


def info(bag):
    meta = yaml.safe_load(open(os.path.join(bag, "metadata.yaml")))["rosbag2_bagfile_information"]
    mcap = os.path.join(bag, meta["relative_file_paths"][0])
    with open(mcap, "rb") as f:
        chunks = {c.compression for c in make_reader(f).get_summary().chunk_indexes}
    return meta, chunks, os.path.getsize(mcap)


def test_every_mode_reads_back_to_the_same_truth(bags):
    ref = B.truth_arrays(bags["none"])
    assert len(ref["t_s"]) == 121
    for mode in ("chunk", "message"):
        got = B.truth_arrays(bags[mode])
        for key in ("t_s", "q", "omega", "r_eci", "v_body"):
            assert np.array_equal(got[key], ref[key]), (mode, key)
        assert B.topic_counts(bags[mode]) == B.topic_counts(bags["none"])
        _, a = B.vector_arrays(bags[mode], "/sensors/magnetometer")
        _, b = B.vector_arrays(bags["none"], "/sensors/magnetometer")
        assert np.array_equal(a, b)


def test_the_bags_say_how_they_are_compressed(bags):
    meta, chunks, size_none = info(bags["none"])
    assert (meta["compression_mode"], meta["compression_format"]) == ("", "") and chunks == {""}
    meta, chunks, size_chunk = info(bags["chunk"])
    assert chunks == {"zstd"} and meta["compression_mode"] == ""      # storage-level, as rosbag2's MCAP
    meta, chunks, _ = info(bags["message"])
    assert (meta["compression_mode"], meta["compression_format"]) == ("message", "zstd") and chunks == {""}
    assert size_chunk < 0.6 * size_none
