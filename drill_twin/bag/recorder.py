"""Record topics to MCAP the way rosbag2 (Jazzy, rosbag2_storage_mcap) does, so ROS tools read our bags.

Profile `ros2`; one `ros2msg` schema per type with its dependencies; `cdr` messages; channel metadata
`offered_qos_profiles` (rosbag2's YAML) and `topic_type_hash` (RIHS01); a `rosbag2` metadata record with
`serialized_metadata` (rosbag2 metadata version 9) written at open and again at close, as rosbag2 does.
Log time = receive time, publish time = message stamp. Chunks are flushed by time (default every 0.5 s,
from `write` and from a timer thread), so a process killed with SIGKILL leaves a file whose messages are
readable up to the last flush; `close()` writes the summary and indexes.
"""
from __future__ import annotations

import atexit
import json
import math
import os
import threading
import time
import weakref
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Mapping

from mcap.writer import CompressionType, Writer

from drill_twin import interfaces
from drill_twin.errors import InputError

PROFILE = "ros2"
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"
METADATA_VERSION = 9  # rosbag2 metadata version of ROS 2 Jazzy
ROS_DISTRO = "jazzy"
LIBRARY = "drill_twin"

# rmw's RMW_DURATION_INFINITE {9223372036 s, 854775807 ns}: what Jazzy rmw layers report for an
# unset deadline / lifespan / lease, and hence what `ros2 bag record` writes.
INFINITE_S = 9223372036
INFINITE_NS = 854775807


@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile as rosbag2 stores it (rmw_qos_profile_t with string policies)."""

    history: str = "keep_last"          # keep_last | keep_all | system_default | unknown
    depth: int = 10
    reliability: str = "reliable"       # reliable | best_effort | system_default | unknown
    durability: str = "volatile"        # volatile | transient_local | system_default | unknown
    deadline: tuple[int, int] = (INFINITE_S, INFINITE_NS)
    lifespan: tuple[int, int] = (INFINITE_S, INFINITE_NS)
    liveliness: str = "automatic"       # automatic | manual_by_topic | system_default | unknown
    liveliness_lease_duration: tuple[int, int] = (INFINITE_S, INFINITE_NS)
    avoid_ros_namespace_conventions: bool = False

    def to_yaml_dict(self) -> dict[str, Any]:
        return {
            "history": self.history, "depth": self.depth, "reliability": self.reliability,
            "durability": self.durability,
            "deadline": {"sec": self.deadline[0], "nsec": self.deadline[1]},
            "lifespan": {"sec": self.lifespan[0], "nsec": self.lifespan[1]},
            "liveliness": self.liveliness,
            "liveliness_lease_duration": {"sec": self.liveliness_lease_duration[0],
                                          "nsec": self.liveliness_lease_duration[1]},
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }


QOS_PRESETS: dict[str, QosProfile] = {
    "default": QosProfile(),                                                  # rclcpp/rclpy default, depth 10
    "sensor_data": QosProfile(depth=5, reliability="best_effort"),
    "latched": QosProfile(depth=1, durability="transient_local"),
    "clock": QosProfile(depth=1, reliability="best_effort"),
}

_QOS_CHOICES = {
    "history": {"keep_last", "keep_all", "system_default", "unknown"},
    "reliability": {"reliable", "best_effort", "system_default", "unknown", "best_available"},
    "durability": {"volatile", "transient_local", "system_default", "unknown", "best_available"},
    "liveliness": {"automatic", "manual_by_topic", "system_default", "unknown", "best_available"},
}


def make_qos(qos: QosProfile | str | Mapping[str, Any] | None) -> QosProfile:
    """A QosProfile from a profile, a preset name (default, sensor_data, latched, clock) or a dict of overrides."""
    if qos is None:
        return QOS_PRESETS["default"]
    if isinstance(qos, QosProfile):
        return qos
    if isinstance(qos, str):
        if qos not in QOS_PRESETS:
            raise InputError(f"unknown QoS preset {qos!r} (known: {', '.join(QOS_PRESETS)})")
        return QOS_PRESETS[qos]
    base = QOS_PRESETS[qos.get("preset", "default")] if isinstance(qos, Mapping) else QOS_PRESETS["default"]
    kw = {k: v for k, v in dict(qos).items() if k != "preset"}
    for key, allowed in _QOS_CHOICES.items():
        if key in kw and kw[key] not in allowed:
            raise InputError(f"QoS {key}={kw[key]!r}: expected one of {', '.join(sorted(allowed))}")
    try:
        return replace(base, **kw)
    except TypeError as exc:
        raise InputError(f"bad QoS {dict(qos)!r}: {exc}") from None


# --- YAML in the block style yaml-cpp (rosbag2) emits ------------------------------------------------

def _scalar(v: Any) -> str:
    if v is None:
        return "~"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    s = str(v)
    plain_ok = (
        s != "" and s.strip() == s and not any(c in s for c in ":#{}[],&*!|>'\"%@`\n\t")
        and s[0] not in "-?" and s.lower() not in ("~", "null", "true", "false", "yes", "no", "on", "off")
    )
    if plain_ok:
        try:
            float(s)
        except ValueError:
            return s
    return json.dumps(s)  # a JSON string is a valid YAML double-quoted scalar


def _emit(v: Any, indent: int) -> list[str]:
    pad = " " * indent
    out: list[str] = []
    if isinstance(v, dict):
        for k, x in v.items():
            if isinstance(x, dict) and x:
                out.append(f"{pad}{k}:")
                out += _emit(x, indent + 2)
            elif isinstance(x, list):
                out.append(f"{pad}{k}:")
                out += _emit(x, indent + 2) if x else [f"{pad}  []"]
            else:
                out.append(f"{pad}{k}: {_scalar(x) if not isinstance(x, dict) else '{}'}")
    elif isinstance(v, list):
        for x in v:
            if isinstance(x, (dict, list)) and x:
                sub = _emit(x, indent + 2)
                sub[0] = f"{pad}- " + sub[0][indent + 2:]
                out += sub
            else:
                out.append(f"{pad}- {_scalar(x)}")
    else:
        out.append(pad + _scalar(v))
    return out


def to_yaml(v: Any) -> str:
    """YAML text of nested dicts/lists, laid out like yaml-cpp's YAML::Dump (no trailing newline)."""
    return "\n".join(_emit(v, 0))


def qos_yaml(profiles: list[QosProfile]) -> str:
    """`offered_qos_profiles` channel metadata: rosbag2's serialize_rclcpp_qos_vector text."""
    return to_yaml([p.to_yaml_dict() for p in profiles]) if profiles else "[]"


_OPEN: "weakref.WeakSet[BagRecorder]" = weakref.WeakSet()


@atexit.register
def _close_open_recorders() -> None:
    """A normal interpreter exit (sys.exit, end of script) still finishes every bag."""
    for rec in list(_OPEN):
        try:
            rec.close()
        except Exception:
            pass


def _flush_loop(ref, stop: threading.Event, period: float) -> None:
    while not stop.wait(period / 4):
        rec = ref()
        if rec is None or not rec._flush_if_due():
            return
        del rec


_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}


@dataclass
class _Topic:
    name: str
    typename: str
    qos: QosProfile
    type_hash: str
    channel_id: int
    count: int = 0


class BagRecorder:
    """Write a rosbag2-compatible MCAP file.

    `add_topic(name, typename, qos)` then `write(topic, msg_or_bytes, log_time_ns, publish_time_ns)`;
    `close()` (or leaving the `with` block) writes the final metadata, summary and indexes.
    `flush_period_s=None` turns time-based flushing off (offline conversion: chunks close by size).
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        flush_period_s: float | None = 0.5,
        chunk_size: int = 768 * 1024,
        compression: str = "zstd",
        custom_data: Mapping[str, str] | None = None,
        overwrite: bool = True,
        flush_thread: bool = True,
        fsync: bool = False,
        flush_log_period_s: float | None = None,
    ):
        self.path = Path(path)
        if compression not in _COMPRESSION:
            raise InputError(f"unknown bag compression {compression!r} (known: {', '.join(_COMPRESSION)})")
        if flush_period_s is not None and not (flush_period_s > 0 and math.isfinite(flush_period_s)):
            raise InputError(f"flush period must be a positive number of seconds, got {flush_period_s!r}")
        if self.path.exists() and not overwrite:
            raise InputError(f"{self.path} exists; refusing to overwrite it")
        if self.path.is_dir():
            raise InputError(f"{self.path} is a directory; give a .mcap file name")
        self.custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self.flush_period_s = flush_period_s
        if flush_log_period_s is not None and not (flush_log_period_s > 0 and math.isfinite(flush_log_period_s)):
            raise InputError(f"log-time flush period must be a positive number of seconds, got {flush_log_period_s!r}")
        # also flush once the log (e.g. simulated) time advanced this much: a fast simulation killed with
        # SIGKILL then loses at most this much of its own time, whatever its real-time factor
        self._flush_log_ns = None if flush_log_period_s is None else int(flush_log_period_s * 1e9)
        self._flushed_log_ns = None
        self.fsync = fsync
        self._lock = threading.RLock()
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self._message_count = 0
        self._t_min = None
        self._t_max = None
        self._unflushed = 0
        self._last_flush = time.monotonic()
        self._closed = False
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._stream = open(self.path, "wb")
        except OSError as exc:
            raise InputError(f"cannot write bag {self.path}: {exc.strerror}") from None
        self._writer = Writer(self._stream, chunk_size=chunk_size, compression=_COMPRESSION[compression])
        self._writer.start(profile=PROFILE, library=LIBRARY)
        self._writer.add_metadata("rosbag2", {"serialized_metadata": self._serialized_metadata()})
        self._flush_locked()
        self._stop = threading.Event()
        self._thread = None
        if flush_period_s is not None and flush_thread:
            # The thread holds only a weak reference, so a recorder dropped without close() is collected.
            self._thread = threading.Thread(target=_flush_loop, args=(weakref.ref(self), self._stop, flush_period_s),
                                            name="bag-flush", daemon=True)
            self._thread.start()
        _OPEN.add(self)

    # -- topics and messages ------------------------------------------------------------------------

    def add_topic(self, name: str, typename: str, qos: QosProfile | str | Mapping | None = None) -> None:
        """Declare a topic of a ROS type (e.g. 'std_msgs/msg/Float64') with the QoS its publisher offers."""
        if not name.startswith("/"):
            raise InputError(f"topic {name!r}: bag topic names are absolute (start with '/')")
        typename = interfaces.normalize(typename)
        profile = make_qos(qos)
        with self._lock:
            self._check_open()
            if name in self._topics:
                if self._topics[name].typename != typename:
                    raise InputError(f"topic {name} already recorded as {self._topics[name].typename}, not {typename}")
                return
            schema_id = self._schemas.get(typename)
            if schema_id is None:
                schema_id = self._writer.register_schema(
                    name=typename, encoding=SCHEMA_ENCODING, data=interfaces.msgdef(typename).encode())
                self._schemas[typename] = schema_id
            thash = interfaces.type_hash(typename)
            channel_id = self._writer.register_channel(
                topic=name, message_encoding=MESSAGE_ENCODING, schema_id=schema_id,
                metadata={"offered_qos_profiles": qos_yaml([profile]), "topic_type_hash": thash})
            self._topics[name] = _Topic(name, typename, profile, thash, channel_id)

    @property
    def topics(self) -> dict[str, str]:
        """{topic: typename} declared so far."""
        return {t.name: t.typename for t in self._topics.values()}

    def write(self, topic: str, msg: Any, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        """Record one message: `msg` is CDR bytes, a rosbags message, a dict or an object with the fields.

        log_time_ns is when it was received; publish_time_ns its stamp (defaults to log_time_ns).
        """
        t = self._topics.get(topic)
        if t is None:
            raise InputError(f"topic {topic} was not added to the bag (add_topic first)")
        data = bytes(msg) if isinstance(msg, (bytes, bytearray, memoryview)) else interfaces.serialize(msg, t.typename)
        log_time_ns = int(log_time_ns)
        publish_time_ns = log_time_ns if publish_time_ns is None else int(publish_time_ns)
        if log_time_ns < 0 or publish_time_ns < 0:
            raise InputError(f"topic {topic}: negative time {min(log_time_ns, publish_time_ns)} ns")
        with self._lock:
            self._check_open()
            self._writer.add_message(channel_id=t.channel_id, log_time=log_time_ns, data=data,
                                     publish_time=publish_time_ns, sequence=t.count)
            t.count += 1
            self._message_count += 1
            self._t_min = log_time_ns if self._t_min is None else min(self._t_min, log_time_ns)
            self._t_max = log_time_ns if self._t_max is None else max(self._t_max, log_time_ns)
            self._unflushed += 1
            if self._flush_log_ns is not None:
                if self._flushed_log_ns is None:
                    self._flushed_log_ns = log_time_ns
                elif log_time_ns - self._flushed_log_ns >= self._flush_log_ns:
                    self._flush_locked()
                    self._flushed_log_ns = log_time_ns
                    return
            if self.flush_period_s is not None and time.monotonic() - self._last_flush >= self.flush_period_s:
                self._flush_locked()

    @property
    def message_count(self) -> int:
        return self._message_count

    # -- flushing and closing -----------------------------------------------------------------------

    def flush(self) -> None:
        """Close the chunk in progress and hand everything written so far to the OS."""
        with self._lock:
            self._check_open()
            self._flush_locked()

    def _flush_locked(self) -> None:
        self._writer.flush()
        if self.fsync:
            os.fsync(self._stream.fileno())
        self._unflushed = 0
        self._last_flush = time.monotonic()

    def _flush_if_due(self) -> bool:
        """Flush when messages have waited a flush period; False once closed (ends the timer thread)."""
        with self._lock:
            if self._closed:
                return False
            if self._unflushed and time.monotonic() - self._last_flush >= self.flush_period_s:
                self._flush_locked()
            return True

    def _check_open(self) -> None:
        if self._closed:
            raise InputError(f"bag {self.path} is already closed")

    def _serialized_metadata(self) -> str:
        """rosbag2 BagMetadata (version 9) in yaml-cpp layout, as rosbag2_storage_mcap stores it."""
        count = self._message_count
        start = self._t_min if self._t_min is not None else 2**63 - 1
        duration = (self._t_max - self._t_min) if self._t_min is not None else 0
        name = self.path.name
        meta = {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": t.name, "type": t.typename, "serialization_format": MESSAGE_ENCODING,
                                    "offered_qos_profiles": [t.qos.to_yaml_dict()],
                                    "type_description_hash": t.type_hash},
                 "message_count": t.count}
                for t in self._topics.values()
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [name],
            "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": count}],
            "custom_data": dict(self.custom_data) or None,
            "ros_distro": ROS_DISTRO,
        }
        return to_yaml(meta)

    def close(self) -> None:
        """Write the final rosbag2 metadata record, the summary and the indexes; idempotent."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            self._stop.set()
            try:
                self._writer.add_metadata("rosbag2", {"serialized_metadata": self._serialized_metadata()})
                self._writer.finish()
                self._stream.flush()
                if self.fsync:
                    os.fsync(self._stream.fileno())
            finally:
                self._stream.close()
                _OPEN.discard(self)
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=1.0)

    def __enter__(self) -> "BagRecorder":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):  # a recorder dropped without close() still leaves a complete file
        try:
            if not self._closed:
                self.close()
        except Exception:
            pass
