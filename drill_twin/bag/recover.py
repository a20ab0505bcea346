"""Recover a cut-short or partly corrupt MCAP bag: every readable message (BagReader's scan, which stops at
the cut and skips corrupt chunks) rewritten by BagRecorder as a complete, indexed rosbag2 MCAP (summary,
chunk indexes, statistics, rosbag2 metadata), with the topics' types and offered QoS kept."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml

from drill_twin.errors import InputError
from drill_twin.scene.safe_write import atomic_output


@dataclass
class RecoverResult:
    out: Path
    messages: int
    topics: int
    problem: str | None  # what was wrong with the input (None: it was complete)


def _qos(text: str):
    """The first offered QoS profile of a channel's metadata, as make_qos overrides (None: default)."""
    from drill_twin.bag.recorder import QosProfile

    try:
        profiles = yaml.safe_load(text) if text else None
    except yaml.YAMLError:
        return None
    if not isinstance(profiles, list) or not profiles or not isinstance(profiles[0], dict):
        return None
    p = profiles[0]
    keep = {}
    for key in ("history", "reliability", "durability", "liveliness"):
        if isinstance(p.get(key), str):
            keep[key] = p[key]
    if isinstance(p.get("depth"), int):
        keep["depth"] = p["depth"]
    try:
        QosProfile(**keep)
    except TypeError:
        return None
    return keep


def recover(src: str | Path, dst: str | Path) -> RecoverResult:
    from drill_twin.bag.reader import BagReader
    from drill_twin.bag.recorder import BagRecorder

    src, dst = Path(src), Path(dst)
    if dst.resolve() == src.resolve():
        raise InputError(f"OUT {dst} is the input bag; give another file")
    reader = BagReader(src, allow_truncated=True)
    if reader.message_count == 0:
        raise InputError(f"{reader.path}: nothing readable to recover" +
                         (f" ({reader.truncated})" if reader.truncated else ""))
    custom = {k: v for k, v in reader.custom_data.items()} if hasattr(reader, "custom_data") else {}
    custom["drill_twin.recovered_from"] = src.name
    with atomic_output(dst, "OUT") as tmp, \
            BagRecorder(tmp, flush_period_s=None, custom_data=custom) as rec:
        for name, info in reader.topics.items():
            if info.count:
                try:
                    rec.add_topic(name, info.typename, _qos(info.offered_qos_profiles))
                except Exception as exc:  # noqa: BLE001 - a type our typestore does not know
                    raise InputError(f"{reader.path}: topic {name} of type {info.typename} cannot be "
                                     f"rewritten ({type(exc).__name__}: {exc})") from None
        for m in reader.messages(decode=False):
            rec.write(m.topic, m.msg, m.log_time_ns, m.publish_time_ns)
    return RecoverResult(dst, reader.message_count, sum(1 for i in reader.topics.values() if i.count),
                         reader.truncated)


__all__ = ["recover", "RecoverResult"]
