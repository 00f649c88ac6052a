"""Recovering a bag whose recorder was killed (SIGKILL, power loss): the .mcap has no summary
and there is no metadata.yaml. mcap's StreamReader reads every complete record up to the cut;
the messages of complete chunks are rewritten into a new, valid rosbag2 bag. Loss bound: the
recorder closes and flushes a chunk every `chunk_kib` (32 KiB by default), so at most the last,
open chunk (<= 32 KiB of serialized messages) is lost.

Recovery cannot lose data:

- The new bag is written into a temporary folder beside the bag (``.recover-<pid>``), fsynced,
  and only then renamed over the original file (atomic); a crash, a full disk or a kill at any
  moment leaves the original file (or, after the rename, the recovered one) in place, and a
  rerun removes the stale temporary folder of a dead run and starts again.
- The original file is kept as ``<file>.orig`` (a hard link made before the rename); a backup
  that exists is never overwritten: the next free ``<file>.orig.N`` is used, and a backup that
  already holds the same bytes is reused.
- A bag that is already valid (metadata.yaml and a readable MCAP summary) is refused unless
  `force`; the `custom_data` of an existing metadata.yaml is carried over, the recorded
  /satsim/provenance message becomes `custom_data` "satsim.provenance", and each recovery appends
  a record (source file, its size and SHA-256, messages kept) to "satsim.recovery".
- Message types come from the schemas stored in the MCAP file (ros2msg or ros2idl), so custom
  types recover too; the serialized messages are copied unchanged.
"""
import filecmp
import hashlib
import json
import os
import shutil
import time

from mcap.stream_reader import StreamReader
from mcap.records import Channel, Message, Schema
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore

from .bag import BagError, open_reader

# Test-only hook (tests/unit/sat_sim/test_recover.py): a file path; after writing half of the
# messages into the temporary bag the recovery creates that file and holds (up to 120 s) so the
# test can SIGKILL it midway. Never set it otherwise.
TEST_HOLD_ENV = "SATSIM_TEST_RECOVER_HOLD_FILE"
TMP_PREFIX = ".recover-"


def find_mcap(bag_dir):
    """The MCAP file of a bag folder (the first by name), or the file itself.

    Parameters
    ----------
    bag_dir : str
        A bag folder or an .mcap file.

    Returns
    -------
    str
        Path of the MCAP file (BagError when there is none).
    """
    if os.path.isfile(bag_dir) and bag_dir.endswith(".mcap"):
        return bag_dir
    if not os.path.isdir(bag_dir):
        raise BagError(f"{bag_dir}: no such bag folder")
    files = sorted(f for f in os.listdir(bag_dir) if f.endswith(".mcap"))
    if not files:
        raise BagError(f"{bag_dir}: no .mcap file in the folder")
    return os.path.join(bag_dir, files[0])


def read_complete_records(path):
    """Every complete record of a possibly truncated MCAP file.

    Parameters
    ----------
    path : str
        The MCAP file.

    Returns
    -------
    schemas : dict
        {id: mcap Schema}.
    channels : dict
        {id: mcap Channel}.
    messages : list of (int, int, bytes)
        (channel id, log time [ns], CDR data) in file order.
    """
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


def is_valid_bag(folder):
    """True if `folder` opens as a rosbag2 bag (metadata.yaml and a complete MCAP file).

    Parameters
    ----------
    folder : str
        The bag folder.

    Returns
    -------
    bool
        Valid.
    """
    if not os.path.isfile(os.path.join(folder, "metadata.yaml")):
        return False
    try:
        open_reader(folder).close()
    except BagError:
        return False
    return True


def stored_types(schemas, channels):
    """The message types of the channels from the file's own schemas (no type store guess).

    Parameters
    ----------
    schemas : dict
        {id: mcap Schema}.
    channels : dict
        {id: mcap Channel}.

    Returns
    -------
    dict
        {channel id: (msgtype, msgdef, rihs01)} (BagError for a channel without a schema).
    """
    store = get_typestore(Stores.EMPTY)
    out = {}
    for cid, ch in sorted(channels.items()):
        schema = schemas.get(ch.schema_id)
        if schema is None or not schema.data:
            raise BagError(f"topic {ch.topic}: no schema stored for its type, cannot recover it")
        text = schema.data.decode("utf-8", errors="strict")
        sep = "=" * 80 + "\n"
        try:
            if schema.encoding == "ros2msg":
                typs = get_types_from_msg(text, schema.name)
            elif schema.encoding == "ros2idl":
                typs = {}
                for part in (text.split(sep)[1:] if text.startswith(f"{sep}IDL: ") else [text]):
                    typs.update(get_types_from_idl(part.split("\n", 1)[1] if part.startswith("IDL: ") else part))
            else:
                raise BagError(f"topic {ch.topic}: schema encoding {schema.encoding!r} not supported")
            store.register({k: v for k, v in typs.items() if k not in store.fielddefs})
            out[cid] = (schema.name, text, store.hash_rihs01(schema.name))
        except BagError:
            raise
        except Exception as e:  # noqa: BLE001 - rosbags raises several types on a bad schema
            raise BagError(f"topic {ch.topic}: unreadable schema for {schema.name} ({type(e).__name__})") from None
    return out, store


def _qos(channel):
    from rosbags.rosbag2.metadata import parse_qos
    try:
        return parse_qos(channel.metadata.get("offered_qos_profiles", "")) if channel.metadata else []
    except Exception:  # noqa: BLE001 - QoS is informative; never a reason to lose the data
        return []


def _fsync(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def keep_backup(path):
    """Keep `path`'s current content as `<path>.orig` (or the first free `.orig.N`) without ever
    replacing an existing file; reuses a backup that already holds the same bytes.

    Parameters
    ----------
    path : str
        The file to back up.

    Returns
    -------
    str
        The backup's path.
    """
    n = 0
    while True:
        backup = path + (".orig" if n == 0 else f".orig.{n}")
        if not os.path.exists(backup):
            break
        if os.path.samefile(path, backup) or filecmp.cmp(path, backup, shallow=False):
            return backup
        n += 1
    try:
        os.link(path, backup)            # atomic, fails if the name exists: never a clobber
    except FileExistsError:
        return keep_backup(path)
    except OSError:                      # no hard links here: an exclusive copy
        with open(path, "rb") as src, open(backup, "xb") as dst:
            shutil.copyfileobj(src, dst)
            dst.flush()
            os.fsync(dst.fileno())
    _fsync(os.path.dirname(os.path.abspath(backup)))
    return backup


def _remove_stale_tmp(parent):
    """Temporary folders of recoveries whose process is gone (killed midway)."""
    for name in os.listdir(parent):
        if not name.startswith(TMP_PREFIX):
            continue
        try:
            pid = int(name[len(TMP_PREFIX):])
            os.kill(pid, 0)
            if pid != os.getpid():
                continue                 # another recovery is running: leave it alone
        except ProcessLookupError:
            pass
        except (ValueError, PermissionError):
            continue
        shutil.rmtree(os.path.join(parent, name), ignore_errors=True)


def _custom_data(folder, src, messages, channels, types, sha):
    """Provenance to keep: an existing metadata.yaml's custom_data, the recorded provenance
    message, and one more "satsim.recovery" record."""
    import yaml
    data = {}
    meta = os.path.join(folder, "metadata.yaml")
    if os.path.isfile(meta):
        try:
            info = yaml.safe_load(open(meta, encoding="utf-8"))["rosbag2_bagfile_information"]
            data.update({str(k): str(v) for k, v in (info.get("custom_data") or {}).items()})
        except Exception:  # noqa: BLE001 - a broken metadata.yaml is what recovery replaces
            pass
    prov = [cid for cid, ch in channels.items() if ch.topic == "/satsim/provenance"]
    if prov and "satsim.provenance" not in data and types[1] is not None:
        for cid, _, raw in messages:
            if cid == prov[0]:
                try:
                    data["satsim.provenance"] = types[1].deserialize_cdr(raw, types[0][cid][0]).data
                except Exception:  # noqa: BLE001 - not a String: leave it in the topic only
                    pass
                break
    history = json.loads(data.get("satsim.recovery", "[]"))
    history.append({"source": os.path.basename(src), "source_bytes": os.path.getsize(src),
                    "source_sha256": sha, "messages": len(messages),
                    "recovered_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})
    data["satsim.recovery"] = json.dumps(history)
    return data


def _write_bag(path, channels, messages, types, custom):
    """Write a rosbag2 MCAP bag at `path` (a new folder); fsync its files and the folder."""
    (typemap, _), hold = types, os.environ.get(TEST_HOLD_ENV)
    w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    try:
        conns = {cid: w.add_connection(ch.topic, typemap[cid][0], msgdef=typemap[cid][1], rihs01=typemap[cid][2],
                                       offered_qos_profiles=_qos(ch))
                 for cid, ch in sorted(channels.items())}
        for k, (cid, t, data) in enumerate(messages):
            w.write(conns[cid], t, data)
            if hold and k == len(messages) // 2:
                _test_hold(w, hold)
        for key, value in custom.items():
            w.set_custom_data(key, value)
    finally:
        w.close()
    for f in os.listdir(path):
        _fsync(os.path.join(path, f))
    _fsync(path)


def _test_hold(writer, marker):
    """Test-only (TEST_HOLD_ENV): part of the temporary file is on disk; signal and hold."""
    writer.storage.close_chunk()
    writer.storage.bio.flush()
    open(marker, "w").close()
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline:
        time.sleep(0.05)


def recover_bag(bag_dir, out_dir=None, force=False):
    """Rewrite a partial bag into a valid one. Returns (bag folder written, message count,
    backup path or None). Without `out_dir` the bag is repaired in place (see the module
    docstring); with it the source is left untouched and `out_dir` must not exist. A bag that is
    already valid is refused (BagError) unless `force`.

    Parameters
    ----------
    bag_dir : str
        The partial bag (folder or .mcap file).
    out_dir : str, optional
        Write the recovered bag here instead of in place.
    force : bool, optional
        Rewrite a bag that is already valid.

    Returns
    -------
    folder : str
        The bag folder written.
    n_messages : int
        Messages recovered.
    backup : str or None
        The backup of the original file (in-place repair), else None.
    """
    src = find_mcap(bag_dir)
    folder = os.path.dirname(os.path.abspath(src))
    if not force and is_valid_bag(folder):
        raise BagError(f"{folder}: the bag is already valid, nothing to recover (--force rewrites it)")
    if out_dir is not None and os.path.exists(out_dir):
        raise BagError(f"{out_dir}: already exists")
    schemas, channels, messages = read_complete_records(src)
    if not channels:
        raise BagError(f"{src}: no complete channel record, nothing to recover")
    types = stored_types(schemas, channels)
    custom = _custom_data(folder, src, messages, channels, types, _sha256(src))
    in_place = out_dir is None
    parent = folder if in_place else os.path.dirname(os.path.abspath(out_dir))
    _remove_stale_tmp(parent)
    tmp_parent = os.path.join(parent, f"{TMP_PREFIX}{os.getpid()}")
    shutil.rmtree(tmp_parent, ignore_errors=True)
    os.makedirs(tmp_parent)
    try:
        # the temporary bag's folder name gives its .mcap the original file's name
        name = os.path.basename(src)[:-len(".mcap")] if in_place else os.path.basename(os.path.abspath(out_dir))
        tmp = os.path.join(tmp_parent, name)
        _write_bag(tmp, channels, messages, types, custom)
        if not in_place:
            os.rename(tmp, out_dir)
            _fsync(parent)
            return out_dir, len(messages), None
        backup = keep_backup(src)
        os.replace(os.path.join(tmp, os.path.basename(src)), src)
        _fsync(folder)
        meta = os.path.join(folder, "metadata.yaml")
        if os.path.exists(meta):
            keep_backup(meta)
        os.replace(os.path.join(tmp, "metadata.yaml"), meta)
        _fsync(folder)
        return folder, len(messages), backup
    finally:
        shutil.rmtree(tmp_parent, ignore_errors=True)
