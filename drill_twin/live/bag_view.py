"""A bag as the driller's page shows it: every numeric field of its topics as time series (seconds from
the bag's first message), thinned to at most MAX_POINTS per series, and the stick-slip states.

Reading goes through bag.reader.BagReader, so a file that is not an MCAP bag (or is broken) gives the
reader's one-line InputError, which the page shows as it is.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from drill_twin.bag.reader import BagReader
from drill_twin.errors import InputError

MAX_POINTS = 20000
_NUMERIC = (int, float)


def _flatten(d, prefix: str, out: dict) -> None:
    if isinstance(d, dict):
        for k, v in d.items():
            _flatten(v, f"{prefix}.{k}" if prefix else k, out)
    elif isinstance(d, bool):
        out[prefix] = float(d)
    elif isinstance(d, _NUMERIC):
        out[prefix] = float(d)


def _thin(t: np.ndarray, v: np.ndarray) -> tuple[list, list]:
    if len(t) > MAX_POINTS:
        idx = np.linspace(0, len(t) - 1, MAX_POINTS).round().astype(int)
        t, v = t[idx], v[idx]
    return [round(float(x), 6) for x in t], [None if not math.isfinite(x) else float(x) for x in v]


def bag_series(path: str | Path) -> dict:
    """{"path", "t_range_s", "topics": {topic: typename}, "series": {"topic" or "topic:field": {"t", "v"}},
    "states": {"t", "name"}} of the bag at `path`; InputError (one line) for a bad bag."""
    reader = BagReader(path)
    if not reader.topics:
        raise InputError(f"{path}: the bag holds no topics")
    tr = reader.time_range_ns()
    t0 = tr[0] if tr else 0
    cols: dict[str, tuple[list, list]] = {}
    states = {"t": [], "name": []}
    skipped = []
    for topic, info in reader.topics.items():
        if info.typename == "diagnostic_msgs/msg/DiagnosticArray":
            continue
        try:
            msgs = list(reader.messages([topic], decode="dict"))
        except InputError as exc:
            skipped.append(str(exc))
            continue
        for m in msgs:
            flat: dict = {}
            _flatten(m.msg, "", flat)
            flat.pop("header.stamp.sec", None)
            flat.pop("header.stamp.nanosec", None)
            t = (m.log_time_ns - t0) * 1e-9
            for field, value in flat.items():
                key = topic if field == "data" else f"{topic}:{field}"
                ts, vs = cols.setdefault(key, ([], []))
                ts.append(t)
                vs.append(value)
            if info.typename == "drill_twin_msgs/msg/StickSlip":
                states["t"].append(round(t, 6))
                states["name"].append(str(m.msg.get("state_name", "")))
    series = {k: dict(zip(("t", "v"), _thin(np.asarray(t), np.asarray(v)))) for k, (t, v) in cols.items()}
    return {"path": str(path), "name": Path(path).name,
            "t_range_s": [0.0, (tr[1] - tr[0]) * 1e-9 if tr else 0.0],
            "topics": {t: i.typename for t, i in reader.topics.items()},
            "series": series, "states": states, "warnings": list(reader.warnings) + skipped}
