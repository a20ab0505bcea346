"""Foxglove WebSocket server for the twin's topics (the `foxglove-sdk` package, protocol subprotocol
`foxglove.sdk.v1`): every channel carries ROS 2 CDR with its ros2msg schema (interfaces.msgdef), so the
Foxglove app, the driller's page (live/web) or any client of the protocol decodes it.

The publishing side never waits for a viewer: `publish()` only puts (topic, message, stamp) into a
bounded queue (a full queue drops the message and counts it; a topic no viewer subscribes to costs
nothing); one worker thread serializes (live.cdr's fast encoder for flat types) and hands the bytes to
the SDK, whose per-client queues (message_backlog_size) drop the oldest message for a client
that cannot keep up. A stalled or slow viewer therefore loses messages, never the twin its real time.
"""
from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from drill_twin.errors import ConfigError

DEFAULT_PORT = 8765
DEFAULT_HOST = "127.0.0.1"
QUEUE_SIZE = 2048        # messages between the publisher and the worker (about 4 s of the node's topics)
CLIENT_BACKLOG = 1024    # per-viewer queue inside the SDK; the oldest data message goes first


@dataclass(frozen=True)
class LiveOptions:
    """Where the live view listens: the WebSocket port (0: any free port) and host, and the driller's
    page (dashboard_port: HTTP port of the page; None: no page; scene: its default for bag replays)."""

    port: int = DEFAULT_PORT
    host: str = DEFAULT_HOST
    dashboard_port: int | None = None
    name: str = "drill_twin"
    scene: str | None = None     # the page replays opened bags through this scene unless told another
    page_bags: bool = True       # the page may open and replay bags (not in the real-time node)


def _cdr_of_dict(typename: str) -> Callable[[Any], bytes]:
    from drill_twin.interfaces import serialize

    return lambda msg: serialize(msg, typename)


class LiveServer:
    """Foxglove WebSocket server with one channel per topic.

    `topics`: {topic: typename}; `serializer(msg, typename) -> CDR bytes` turns what the caller hands to
    `publish` into bytes (default: interfaces.serialize, for dicts and rosbags messages); it runs in the
    worker thread, off the caller's loop."""

    def __init__(self, topics: Mapping[str, str], options: LiveOptions = LiveOptions(),
                 serializer: Callable[[Any, str], bytes] | None = None):
        import foxglove
        from foxglove import Channel, Context, Schema

        from drill_twin.interfaces import msgdef, normalize

        self.options = options
        self._context = Context()
        self._types: dict[str, str] = {}
        self._channels: dict[str, Any] = {}
        for topic, typename in topics.items():
            self._add(topic, typename, Channel, Schema, msgdef, normalize)
        self._serialize = serializer or (lambda msg, typename: _cdr_of_dict(typename)(msg))
        from drill_twin.live.cdr import encoder

        self._fast = {topic: encoder(typename) for topic, typename in self._types.items()}
        try:
            self._server = foxglove.start_server(name=options.name, host=options.host, port=int(options.port),
                                                 context=self._context, message_backlog_size=CLIENT_BACKLOG)
        except Exception as exc:  # noqa: BLE001 - the SDK raises RuntimeError (FoxgloveError) on bind
            text = str(exc).split(":", 1)[-1].strip() if "bind" in str(exc) else str(exc)
            raise ConfigError("live port", f"cannot serve the live view on {options.host}:{options.port}: "
                              f"{text}") from None
        self.port = self._server.port
        self.dropped = 0
        self.sent = 0
        self._queue: queue.Queue = queue.Queue(maxsize=QUEUE_SIZE)
        self._stop = threading.Event()
        self._worker = threading.Thread(target=self._run, name="live-view", daemon=True)
        self._worker.start()
        self.page = None
        if options.dashboard_port is not None:
            from drill_twin.live.page import PageServer

            try:
                self.page = PageServer(port=options.dashboard_port, host=options.host, ws_port=self.port,
                                       scene=options.scene, bags=options.page_bags)
            except ConfigError:
                self._close_ws()
                raise

    def add_topic(self, topic: str, typename: str) -> None:
        """Serve one more topic (advertised to the viewers already connected)."""
        from foxglove import Channel, Schema

        from drill_twin.interfaces import msgdef, normalize
        from drill_twin.live.cdr import encoder

        if topic not in self._channels:
            self._add(topic, typename, Channel, Schema, msgdef, normalize)
            self._fast[topic] = encoder(self._types[topic])

    def _add(self, topic, typename, Channel, Schema, msgdef, normalize) -> None:
        name = normalize(typename)
        schema = Schema(name=name, encoding="ros2msg", data=msgdef(name).encode())
        self._channels[topic] = Channel(topic, schema=schema, message_encoding="cdr", context=self._context)
        self._types[topic] = name

    @property
    def topics(self) -> dict[str, str]:
        return dict(self._types)

    @property
    def topics_set(self):
        """The served topic names (a live view of the keys, no copy)."""
        return self._types.keys()

    @property
    def ws_url(self) -> str:
        return f"ws://{self.options.host}:{self.port}"

    @property
    def page_url(self) -> str | None:
        return None if self.page is None else self.page.url

    def publish(self, topic: str, msg: Any, stamp_ns: int) -> None:
        """Queue one message (never blocks; a full queue drops it); nothing to do while no viewer is
        subscribed to the topic. Unknown topics are an error."""
        channel = self._channels.get(topic)
        if channel is None:
            raise KeyError(f"live view: topic {topic} was not declared")
        if not channel.has_sinks():
            return
        try:
            self._queue.put_nowait((topic, msg, int(stamp_ns)))
        except queue.Full:
            self.dropped += 1

    def publish_many(self, items: Iterable[tuple[str, Any, int]]) -> None:
        for topic, msg, stamp_ns in items:
            self.publish(topic, msg, stamp_ns)

    def _run(self) -> None:
        get = self._queue.get
        while True:
            item = get()
            if item is None:
                return
            topic, msg, stamp_ns = item
            try:
                fast = self._fast[topic]
                if isinstance(msg, (bytes, bytearray)):
                    data = msg
                elif fast is not None:
                    try:
                        data = fast(msg)
                    except (KeyError, AttributeError):   # a dict that leaves fields to their defaults
                        data = self._serialize(msg, self._types[topic])
                else:
                    data = self._serialize(msg, self._types[topic])
                self._channels[topic].log(bytes(data), log_time=stamp_ns)
                self.sent += 1
            except Exception:  # noqa: BLE001 - a message that does not serialize must not stop the viewer
                self.dropped += 1

    def stats(self) -> dict:
        return {"sent": self.sent, "dropped": self.dropped, "queued": self._queue.qsize(), "port": self.port}

    def _close_ws(self) -> None:
        try:
            self._queue.put_nowait(None)
        except queue.Full:
            with self._queue.mutex:
                self._queue.queue.clear()
            self._queue.put_nowait(None)
        self._worker.join(timeout=2.0)
        self._server.stop()

    def close(self) -> None:
        """Stop the worker, the WebSocket server and the page (idempotent)."""
        if self._stop.is_set():
            return
        self._stop.set()
        self._close_ws()
        if self.page is not None:
            self.page.close()

    def __enter__(self) -> "LiveServer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
