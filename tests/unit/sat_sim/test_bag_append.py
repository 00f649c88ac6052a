"""BagAppender writes the bytes rosbags' own Writer.write writes: the same messages through both
into two bags give identical files (the .mcap and metadata.yaml), uncompressed, chunk-compressed
and message-compressed, across chunk boundaries, with timestamps out of order and on several
connections; and rosbags reads the appended bag back."""
import random
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from sat_common import cdr
from sat_sim.bag_append import BagAppender

TOPICS = [("/clock", "rosgraph_msgs/msg/Clock"), ("/actuators/dipole_cmd", "geometry_msgs/msg/Vector3Stamped"),
          ("/controller/mode", "std_msgs/msg/String")]


def _messages(n, seed=3):
    rng = random.Random(seed)
    out = []
    for k in range(n):
        t = k * 1_000_000_000 + rng.randrange(-5, 5) * 1_000_000     # a little out of order
        t = max(t, 0)
        out.append((0, t, cdr.clock(t)))
        out.append((1, t, cdr.vector3_stamped(t, "body", (rng.random(), -rng.random(), 1e-3 * k))))
        out.append((2, t, cdr.string_msg("x" * rng.randrange(0, 3000))))   # some big: chunks fill
    return out


def _bag(folder, messages, compression, appender):
    store = get_typestore(Stores.ROS2_JAZZY)
    w = Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP)
    if compression is not None:
        w.set_compression(compression, CompressionFormat.ZSTD)
    w.open()
    conns = [w.add_connection(t, ty, typestore=store) for t, ty in TOPICS]
    a = BagAppender(w)
    for c, t, data in messages:
        (a.write if appender else w.write)(conns[c], t, data)
    w.close()
    return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir())}


@pytest.mark.parametrize("compression", [None, CompressionMode.STORAGE, CompressionMode.MESSAGE])
def test_the_appended_bag_is_rosbags_own_byte_for_byte(tmp_path, compression):
    msgs = _messages(1500)
    ours = _bag(tmp_path / "a" / "bag", msgs, compression, appender=True)
    theirs = _bag(tmp_path / "b" / "bag", msgs, compression, appender=False)
    assert sorted(ours) == sorted(theirs) == ["bag.mcap", "metadata.yaml"]
    assert sum(len(d) for _, _, d in msgs) > 2 * 2 ** 20      # more than one chunk
    for name in ours:
        assert ours[name] == theirs[name], name


def test_rosbags_reads_the_appended_bag_back(tmp_path):
    msgs = _messages(200)
    _bag(tmp_path / "bag", msgs, None, appender=True)
    with AnyReader([tmp_path / "bag"]) as reader:
        got = sorted((c.topic, t, bytes(raw)) for c, t, raw in reader.messages())
    want = sorted((TOPICS[c][0], t, d) for c, t, d in msgs)
    assert got == want
