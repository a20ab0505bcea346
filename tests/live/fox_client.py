"""A client of the Foxglove WebSocket protocol written for the tests from the published spec
(github.com/foxglove/ws-protocol docs/spec.md; the SDK's subprotocol foxglove.sdk.v1), on the
`websockets` library, independent of drill_twin.live: JSON text frames serverInfo / advertise, the
client's {"op": "subscribe"}, binary message data (opcode 0x01, uint32 subscription id, uint64 log time
ns, payload; little endian). Payloads decode with rosbags from the ros2msg schema each channel advertises
(not with drill_twin's typestore), so a wrong schema fails here."""
from __future__ import annotations

import json
import struct
import threading
import time

from rosbags.typesys import Stores, get_typestore, get_types_from_msg
from websockets.sync.client import connect

SUBPROTOCOL = "foxglove.sdk.v1"


class FoxClient:
    def __init__(self, url: str, timeout: float = 20.0):
        self._cm = connect(url, subprotocols=[SUBPROTOCOL], open_timeout=timeout, max_size=None)
        self.ws = self._cm.__enter__()
        assert self.ws.subprotocol == SUBPROTOCOL
        self.server_info = None
        self.channels: dict[int, dict] = {}
        self.subs: dict[int, int] = {}
        self._decoders: dict[int, object] = {}
        t_end = time.monotonic() + timeout
        while (self.server_info is None or not self.channels) and time.monotonic() < t_end:
            self._handle(self.ws.recv(timeout=max(t_end - time.monotonic(), 0.01)))

    def _handle(self, frame):
        if isinstance(frame, str):
            msg = json.loads(frame)
            if msg["op"] == "serverInfo":
                self.server_info = msg
            elif msg["op"] == "advertise":
                for ch in msg["channels"]:
                    self.channels[ch["id"]] = ch
            return None
        opcode, sub_id, log_time = struct.unpack_from("<BIQ", frame, 0)
        if opcode != 1:
            return None
        return self.subs[sub_id], log_time, bytes(frame[13:])

    def by_topic(self) -> dict[str, dict]:
        return {ch["topic"]: ch for ch in self.channels.values()}

    def subscribe(self, topics) -> None:
        subs = []
        for ch in self.channels.values():
            if ch["topic"] in topics:
                sid = len(self.subs) + 1
                self.subs[sid] = ch["id"]
                subs.append({"id": sid, "channelId": ch["id"]})
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def decode(self, channel_id: int, payload: bytes):
        dec = self._decoders.get(channel_id)
        if dec is None:
            ch = self.channels[channel_id]
            assert ch["encoding"] == "cdr" and ch["schemaEncoding"] == "ros2msg"
            store = get_typestore(Stores.EMPTY)
            store.register(get_types_from_msg(ch["schema"], ch["schemaName"]))
            dec = self._decoders[channel_id] = (store, ch["schemaName"])
        store, name = dec
        return store.deserialize_cdr(payload, name)

    def receive(self, seconds: float, delay_s: float = 0.0, stop: threading.Event | None = None):
        """[(topic, log_time_ns, decoded message, wall time)] for `seconds`; delay_s: sleep after each
        message (a slow viewer)."""
        out = []
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end and not (stop and stop.is_set()):
            try:
                frame = self.ws.recv(timeout=max(min(t_end - time.monotonic(), 0.5), 0.01))
            except TimeoutError:
                continue
            got = self._handle(frame)
            if got is not None:
                cid, log_time, payload = got
                out.append((self.channels[cid]["topic"], log_time, self.decode(cid, payload), time.time()))
                if delay_s:
                    time.sleep(delay_s)
        return out

    def close(self) -> None:
        self._cm.__exit__(None, None, None)
