"""Recovering a bag whose recorder was killed (SIGKILL, power loss): the .mcap has no summary
and there is no metadata.yaml. mcap's StreamReader reads every complete record up to the cut;
the messages of complete chunks are rewritten into a new, valid rosbag2 bag. Loss bound: the
recorder closes and flushes a chunk every `chunk_kib` (32 KiB by default), so at most the last,
open chunk (<= 32 KiB of serialized messages) is lost."""
import os
import shutil

from mcap.stream_reader import StreamReader
from mcap.records import Channel, Message, Schema
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from .bag import BagError


def find_mcap(bag_dir):
    if os.path.isfile(bag_dir) and bag_dir.endswith(".mcap"):
        return bag_dir
    if not os.path.isdir(bag_dir):
        raise BagError(f"{bag_dir}: no such bag folder")
    files = sorted(f for f in os.listdir(bag_dir) if f.endswith(".mcap"))
    if not files:
        raise BagError(f"{bag_dir}: no .mcap file in the folder")
    return os.path.join(bag_dir, files[0])


def read_complete_records(path):
    """(schemas, channels, messages) of every complete record of a possibly truncated file."""
    schemas, channels, messages = {}, {}, []
    with open(path, "rb") as f:
        try:
            for rec in StreamReader(f, skip_magic=False).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    messages.append((rec.channel_id, rec.log_time, rec.data))
        except Exception as e:  # noqa: BLE001 - the cut: keep what was complete
            if not messages and not channels:
                raise BagError(f"{path}: not an MCAP file or nothing recoverable ({type(e).__name__})") from None
    return schemas, channels, messages


def recover_bag(bag_dir, out_dir=None):
    """Rewrite a partial bag into a valid one. Returns (out_dir, message count). Without
    `out_dir` the bag is repaired in place (the partial file is kept as *.mcap.partial)."""
    src = find_mcap(bag_dir)
    schemas, channels, messages = read_complete_records(src)
    if not channels:
        raise BagError(f"{src}: no complete channel record, nothing to recover")
    in_place = out_dir is None
    if in_place:
        folder = os.path.dirname(src)
        kept = src + ".partial"
        os.replace(src, kept)
        meta = os.path.join(folder, "metadata.yaml")
        if os.path.exists(meta):
            os.replace(meta, meta + ".partial")
        # same folder name, so the rewritten file gets the original name (<folder>.mcap)
        tmp_parent = os.path.join(os.path.dirname(os.path.abspath(folder)),
                                  f".{os.path.basename(folder)}.recovering")
        shutil.rmtree(tmp_parent, ignore_errors=True)
        os.makedirs(tmp_parent)
        tmp = os.path.join(tmp_parent, os.path.basename(os.path.abspath(folder)))
        out_dir = tmp
    store = get_typestore(Stores.ROS2_JAZZY)
    w = Writer(out_dir, version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    conns = {}
    try:
        for cid, ch in sorted(channels.items()):
            msgtype = schemas[ch.schema_id].name
            conns[cid] = w.add_connection(ch.topic, msgtype, typestore=store)
        for cid, t, data in messages:
            w.write(conns[cid], t, data)
    finally:
        w.close()
    if in_place:
        for f in os.listdir(tmp):
            shutil.move(os.path.join(tmp, f), os.path.join(folder, f))
        os.rmdir(tmp)
        os.rmdir(tmp_parent)
        out_dir = folder
    return out_dir, len(messages)
