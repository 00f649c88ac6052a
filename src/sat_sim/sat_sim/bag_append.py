"""The recorder's per-message write into an open rosbags MCAP bag, without rosbags' per-call
overhead: the same bytes and the same bookkeeping as `rosbags.rosbag2.Writer.write` followed by
`McapWriter.write` (rosbags 0.11.9, pinned), packed with one `struct` call.

Why: the recorder writes every message of the graph (about 21 a tick), and rosbags' write was a
quarter of its CPU (py-spy of a composed `reference_bdot` run): `Writer.write` tests the
connection's membership in a list by dataclass equality, and `McapWriter.write` builds every
record from five small writes into a fresh BytesIO. The recorder shares the 2 cores with the
tick chain, so its CPU is the run's speed too.

rosbags still does everything else: the layout, the chunks (closed and compressed by
`McapWriter.close_chunk`), their message indexes, the summary, metadata.yaml. With per-message
compression (`CompressionMode.MESSAGE`) every write goes through rosbags' own `Writer.write`.
`tests/unit/sat_sim/test_bag_append.py` writes the same messages both ways and compares the
bags byte for byte, so a rosbags upgrade that changes these internals fails there first.
"""
import struct

from rosbags.rosbag2 import CompressionMode

# MCAP Message record: opcode 0x05, record length (uint64), then channel id (uint16), sequence
# (uint32, rosbags writes 0), log time and publish time (uint64 each; rosbags writes the
# timestamp twice), then the data
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")
_MESSAGE_FIELDS = 2 + 4 + 8 + 8
_CHUNK_LIMIT = 2 ** 20          # McapWriter.write closes a chunk beyond 1 MiB


class BagAppender:
    """Writes messages into an open `rosbags.rosbag2.Writer` with MCAP storage.

    Parameters
    ----------
    writer : rosbags.rosbag2.Writer
        An open writer (storage plugin MCAP).
    """

    __slots__ = ("writer", "through_rosbags")

    def __init__(self, writer):
        self.writer = writer
        self.through_rosbags = writer.compression_mode == CompressionMode.MESSAGE

    def write(self, connection, t_ns, data):
        """Append one message, as `writer.write(connection, t_ns, data)` would.

        Parameters
        ----------
        connection : rosbags.interfaces.Connection
            A connection of this writer (`add_connection`).
        t_ns : int
            Log time [ns].
        data : bytes
            The serialised (CDR) message.
        """
        w = self.writer
        if self.through_rosbags:
            w.write(connection, t_ns, data)
            return
        cid = connection.id
        st = w.storage
        # McapWriter.write
        if t_ns < st.message_start_time:
            st.message_start_time = t_ns
        if t_ns > st.message_end_time:
            st.message_end_time = t_ns
        st.channel_stats[cid] += 1
        chunk = st.chunk
        if t_ns < chunk.message_start_time:
            chunk.message_start_time = t_ns
        if t_ns > chunk.message_end_time:
            chunk.message_end_time = t_ns
        bio = chunk.bio
        chunk.msgs[cid].append((t_ns, bio.tell()))
        bio.write(_MESSAGE_HEAD.pack(0x05, _MESSAGE_FIELDS + len(data), cid, 0, t_ns, t_ns))
        bio.write(data)
        if bio.tell() > _CHUNK_LIMIT:
            st.close_chunk()
        # Writer.write
        w.counts[cid] += 1
        if t_ns < w.min_timestamp:
            w.min_timestamp = t_ns
        if t_ns > w.max_timestamp:
            w.max_timestamp = t_ns
