"""A minimal client of the Foxglove WebSocket protocol, written from the protocol's specification
(foxglove/ws-protocol, subprotocol `foxglove.websocket.v1`) for the tests, independent of the
server's SDK. foxglove-sdk's server (0.30) accepts only the subprotocol's new name
`foxglove.sdk.v1`, with the same frames; the client offers both names:

- text frames from the server are JSON objects with an `op`: `serverInfo`, `advertise`
  (`channels`: id, topic, encoding, schemaName, schema, schemaEncoding), `unadvertise`, `status`;
- the client subscribes with the text frame `{"op": "subscribe", "subscriptions": [{"id":
  subscription id, "channelId": channel id}]}`;
- binary frames: opcode byte 0x01 (message data: uint32 subscription id, uint64 log time [ns],
  payload, little endian) or 0x02 (time: uint64 timestamp [ns]).
"""
import json
import struct
import time

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")
MESSAGE_DATA, TIME = 0x01, 0x02


def connect_when_up(url, timeout_s=120.0, stop=None):
    """Connect to `url` as soon as the server accepts (retrying), or raise TimeoutError.
    `stop()` true ends the wait early (the run ended) with None."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            return connect(url, subprotocols=list(SUBPROTOCOLS), open_timeout=5, max_size=None)
        except (OSError, TimeoutError):
            if stop is not None and stop():
                return None
            if time.monotonic() > deadline:
                raise TimeoutError(f"no Foxglove server at {url} within {timeout_s} s") from None
            time.sleep(0.1)


class Recording:
    """What one client saw: the server info, the channels by topic, the messages by topic
    [(log time ns, payload bytes)], the broadcast times [ns]."""

    def __init__(self):
        self.server_info = None
        self.channels = {}
        self.messages = {}
        self.times = []
        self.subprotocol = None


def record(ws, topics, until=None, timeout_s=300.0):
    """Subscribe to every advertised channel whose topic is in `topics` (None: all), collect
    until the server closes the connection, `until(recording)` is true or `timeout_s` passes."""
    rec = Recording()
    rec.subprotocol = ws.subprotocol
    subs = {}
    deadline = time.monotonic() + timeout_s
    try:
        while time.monotonic() < deadline:
            try:
                frame = ws.recv(timeout=1.0)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg["op"] == "serverInfo":
                    rec.server_info = msg
                elif msg["op"] == "advertise":
                    new = []
                    for ch in msg["channels"]:
                        rec.channels[ch["topic"]] = ch
                        if topics is None or ch["topic"] in topics:
                            sid = len(subs) + 1
                            subs[sid] = ch["topic"]
                            new.append({"id": sid, "channelId": ch["id"]})
                    if new:
                        ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))
            else:
                if frame[0] == MESSAGE_DATA:
                    sid, t_ns = struct.unpack_from("<IQ", frame, 1)
                    rec.messages.setdefault(subs[sid], []).append((t_ns, bytes(frame[13:])))
                elif frame[0] == TIME:
                    rec.times.append(struct.unpack_from("<Q", frame, 1)[0])
            if until is not None and until(rec):
                break
    except ConnectionClosed:
        pass
    return rec
