"""Logged rig data (CSV time series, units in the column names or given) -> rosbag2-style MCAP bag.

Each mapped column becomes a std_msgs/msg/Float64 topic, converted with pint to the canonical unit of its
quantity (drill_twin.bag.topics) or, for other topics, to SI base units. Log time = publish time = the
row's time. Empty or non-finite cells publish nothing (counted in the result), never NaN.
"""
from __future__ import annotations

import csv
import json
import math
import os
import re
import sys
from dataclasses import dataclass, field
from datetime import datetime, timedelta, timezone
from pathlib import Path
from typing import Iterator

import pint

from drill_twin.bag import topics as T
from drill_twin.errors import InputError
from drill_twin.scene.input_gate import check_expression, check_number, output_path
from drill_twin.scene.safe_write import atomic_output
from drill_twin.scene.units import registry

# Unit suffixes of snake-case column names (`bit_torque_nm`, `hook_velocity_m_s`), longest match wins.
# Lower-case names are ambiguous for pint (`nm` is nanometre there), so they are spelled out here.
SUFFIX_UNITS: dict[str, str] = {
    "s": "s", "sec": "s", "ms": "ms", "us": "us", "min": "min", "h": "hour", "hr": "hour",
    "rpm": "rpm", "rev_min": "rpm", "rad_s": "rad/s", "rps": "revolution/s",
    "n": "N", "kn": "kN", "dan": "daN", "kdan": "1000*daN", "lbf": "lbf", "klbf": "klbf", "kip": "kip",
    "kgf": "kgf", "tf": "tf",
    "nm": "N*m", "n_m": "N*m", "knm": "kN*m", "kn_m": "kN*m", "ft_lbf": "ft*lbf", "ftlbf": "ft*lbf",
    "lbf_ft": "ft*lbf", "kft_lbf": "kft_lbf", "kftlbf": "kft_lbf", "klbf_ft": "kft_lbf",
    "m": "m", "mm": "mm", "cm": "cm", "km": "km", "ft": "ft", "in": "inch",
    "m_s": "m/s", "mm_s": "mm/s", "m_h": "m/hour", "m_hr": "m/hour", "ft_h": "ft/hour", "ft_hr": "ft/hour",
    "ft_s": "ft/s", "ft_min": "ft/min",
    "a": "A", "v": "V", "w": "W", "kw": "kW",
    "pa": "Pa", "kpa": "kPa", "mpa": "MPa", "bar": "bar", "psi": "psi",
    "deg": "deg", "rad": "rad",
}
_MAX_SUFFIX_TOKENS = max(k.count("_") + 1 for k in SUFFIX_UNITS)
_BRACKET = re.compile(r"^(?P<base>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")
_TIME_NAMES = {"time", "t", "timestamp", "elapsed", "elapsed_time", "datetime", "date_time", "time_stamp"}
_EPOCH = datetime(1970, 1, 1, tzinfo=timezone.utc)
DEFAULT_NULLS = ("", "nan", "na", "n/a", "null", "none")

# Oilfield spellings pint reads differently or not at all, fixed before pint sees a bracketed unit.
_UNIT_FIXES = [
    (re.compile(r"^(k?)N\.?m$"), r"\1N*m"),
    (re.compile(r"^kft[-.*]?lbf$|^klbf[-.*]?ft$"), "kft_lbf"),
    (re.compile(r"^ft[-.]lbf$|^lbf[-.*]ft$"), "ft*lbf"),
    (re.compile(r"^kdaN$"), "1000*daN"),
    (re.compile(r"^(RPM|r/min|rev/min|1/min|c/min)$"), "rpm"),
    (re.compile(r"\brev\b"), "revolution"),
    (re.compile(r"\bhr\b"), "hour"),
]


def _fix_unit(text: str) -> str:
    text = text.strip()
    for pattern, repl in _UNIT_FIXES:
        text = pattern.sub(repl, text)
    return text


def split_column_name(name: str) -> tuple[str, str | None]:
    """`Hookload [klbf]` -> (`Hookload`, `klbf`); `bit_torque_nm` -> (`bit_torque`, `N*m`); else (name, None)."""
    m = _BRACKET.match(name)
    if m and m.group("unit").strip():
        return m.group("base").strip(), _fix_unit(m.group("unit"))
    norm = T.normalise_name(name)
    tokens = norm.split("_")
    for n in range(min(_MAX_SUFFIX_TOKENS, len(tokens)), 0, -1):
        suffix = "_".join(tokens[-n:])
        if suffix in SUFFIX_UNITS:
            return "_".join(tokens[:-n]), SUFFIX_UNITS[suffix]
    return name, None


def _scale(unit: str, target: str, what: str) -> float:
    """Factor from `unit` to `target` (both pint expressions); InputError naming `what` if impossible."""
    ureg = registry()
    check_expression(unit, what, InputError)
    try:
        q = ureg.parse_expression(unit)
        if not isinstance(q, pint.Quantity):
            q = ureg.Quantity(float(q), "")
        if target == "rpm" and "radian" not in str(q.to_base_units().units):
            q = q * ureg.revolution  # Hz or 1/s on a rotary speed means revolutions per second
        return float((q / ureg.parse_expression(target)).to("dimensionless").magnitude)
    except pint.errors.DimensionalityError:
        raise InputError(f"{what}: unit {unit!r} cannot be converted to {target}") from None
    except pint.errors.OffsetUnitCalculusError:
        raise InputError(f"{what}: offset unit {unit!r} is not supported") from None
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, AttributeError,
            TypeError, ValueError, SyntaxError) as exc:
        raise InputError(f"{what}: unknown unit {unit!r} ({exc}); give --unit COLUMN=UNIT") from None


def _si_unit(unit: str) -> str:
    """SI base unit of a pint expression, e.g. `klbf` -> `kilogram * meter / second ** 2`."""
    check_expression(unit, f"unit {unit!r}", InputError)
    q = registry().parse_expression(unit)
    return str(q.to_base_units().units) if isinstance(q, pint.Quantity) else ""


@dataclass
class ColumnPlan:
    """How one CSV column becomes one topic."""

    column: str
    index: int
    topic: str
    source_unit: str
    target_unit: str
    factor: float


@dataclass
class ImportResult:
    """What `import_csv` wrote: rows read, messages per topic, skipped (empty/non-finite) cells per topic."""

    out: Path
    rows: int
    t_first_s: float
    t_last_s: float
    columns: list[ColumnPlan]
    messages: dict[str, int] = field(default_factory=dict)
    skipped: dict[str, int] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


class _CountingLines:
    """Decoded text lines of a binary file, counting bytes read (for the progress bar)."""

    def __init__(self, raw, encoding: str, on_bytes):
        self.raw, self.encoding, self.on_bytes = raw, encoding, on_bytes

    def __iter__(self) -> Iterator[str]:
        for line in self.raw:
            self.on_bytes(len(line))
            yield line.decode(self.encoding)


def _parse_float(cell: str, decimal_comma: bool) -> float:
    if decimal_comma:
        cell = cell.replace(",", ".")
    return float(cell)


MAX_TIME_S = 9.2e9  # int64 nanoseconds (the year 2261)


def _parse_time_ns(cell: str, factor: float, where: str, decimal_comma: bool = False) -> int:
    """Nanoseconds from a numeric cell (times `factor` s per unit) or an ISO 8601 date-time (UTC if naive)."""
    try:
        t_s = _parse_float(cell, decimal_comma) * factor
    except ValueError:
        pass
    else:
        if not math.isfinite(t_s):
            raise InputError(f"{where}: time {cell!r} is not finite")
        if abs(t_s) > MAX_TIME_S:
            raise InputError(f"{where}: time {cell!r} ({t_s:.4g} s) is beyond what a bag can hold "
                             f"(|t| <= {MAX_TIME_S:.3g} s, nanoseconds in 64 bits)")
        return round(t_s * 1e9)
    try:
        dt = datetime.fromisoformat(cell.strip())
    except ValueError:
        raise InputError(f"{where}: time {cell!r} is neither a number nor an ISO 8601 date-time") from None
    if dt.tzinfo is None:
        dt = dt.replace(tzinfo=timezone.utc)
    return (dt - _EPOCH) // timedelta(microseconds=1) * 1000


def plan_columns(
    header: list[str],
    mapping: dict[str, str] | None,
    units: dict[str, str],
    time_column: str | None,
    unit_row: list[str] | None = None,
) -> tuple[int, float, list[ColumnPlan], list[str]]:
    """Resolve time column, target topics and unit factors. Returns (time index, s per time unit, plans, notes)."""
    notes: list[str] = []
    names = [h.strip() for h in header]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InputError(f"CSV header repeats column names {dup}")

    def col_unit(i: int) -> str | None:
        if names[i] in units:
            return _fix_unit(units[names[i]])
        if unit_row is not None and unit_row[i].strip():
            return _fix_unit(unit_row[i].strip())
        return split_column_name(names[i])[1]

    for key in units:
        if key not in names:
            raise InputError(f"--unit {key}=...: no column {key!r} in the CSV (columns: {', '.join(names)})")

    if time_column is not None:
        if time_column not in names:
            raise InputError(f"--time-column {time_column!r}: no such column (columns: {', '.join(names)})")
        ti = names.index(time_column)
    else:
        found = [i for i, n in enumerate(names)
                 if T.normalise_name(split_column_name(n)[0]) in _TIME_NAMES or T.normalise_name(n) in _TIME_NAMES]
        if not found:
            raise InputError(f"no time column found among {', '.join(names)}: give --time-column NAME")
        ti = found[0]
    tu = col_unit(ti)
    if tu is None:
        tu = "s"
        notes.append(f"time column {names[ti]!r} has no unit: taken as seconds")
    t_factor = _scale(tu, "s", f"time column {names[ti]!r}")

    if mapping is None:
        mapping = {}
        for i, n in enumerate(names):
            if i == ti:
                continue
            base, _ = split_column_name(n)
            q = T.quantity_for_name(base) or T.quantity_for_name(n)
            if q is None:
                notes.append(f"column {n!r} is not a known quantity: not imported (map it with --map)")
                continue
            mapping[n] = q.topic
        if not mapping:
            raise InputError("no column maps to a known quantity: give --map COLUMN=TOPIC")

    plans: list[ColumnPlan] = []
    topics_seen: dict[str, str] = {}
    for column, target in mapping.items():
        if column not in names:
            raise InputError(f"--map {column}=...: no column {column!r} in the CSV (columns: {', '.join(names)})")
        i = names.index(column)
        if i == ti:
            raise InputError(f"--map {column}=...: {column!r} is the time column")
        try:
            topic = T.resolve_topic(target)
        except KeyError:
            known = ", ".join(sorted(T.QUANTITIES))
            raise InputError(f"--map {column}={target}: not a topic (/...) nor a known quantity ({known})") from None
        if topic in topics_seen:
            raise InputError(f"--map: columns {topics_seen[topic]!r} and {column!r} both go to {topic}")
        topics_seen[topic] = column
        unit = col_unit(i)
        if unit is None:
            raise InputError(f"column {column!r} has no unit in its name: give --unit {column}=UNIT")
        q = T.quantity_for_topic(topic)
        target_unit = q.unit if q is not None else _si_unit(unit)
        factor = _scale(unit, target_unit, f"column {column!r} -> {topic}")
        plans.append(ColumnPlan(column, i, topic, unit, target_unit, factor))
    return ti, t_factor, plans, notes


def _sniff_delimiter(line: str) -> str:
    counts = {d: line.count(d) for d in (",", ";", "\t")}
    best = max(counts, key=counts.get)
    return best if counts[best] else ","


def import_csv(
    csv_path: str | os.PathLike,
    out_path: str | os.PathLike,
    mapping: dict[str, str] | None = None,
    *,
    time_column: str | None = None,
    units: dict[str, str] | None = None,
    null_values: tuple[str, ...] = DEFAULT_NULLS,
    time_offset_s: float = 0.0,
    max_time_s: float | None = None,
    progress: bool | None = None,
    encoding: str = "utf-8-sig",
    compression: str = "zstd",
) -> ImportResult:
    """Convert `csv_path` into the bag `out_path`; `mapping` is {column: topic or quantity} (None: auto).

    Rows whose time exceeds `max_time_s` are not imported; `time_offset_s` is added to every time.
    Raises InputError (one line, naming row and column) for anything it cannot use.
    """
    from tqdm import tqdm

    from drill_twin.bag.recorder import BagRecorder

    csv_path, out_path = Path(csv_path), Path(out_path)
    if not csv_path.is_file():
        raise InputError(f"{csv_path}: no such file")
    check_number(time_offset_s, "--time-offset", InputError, MAX_TIME_S)
    if max_time_s is not None:
        check_number(max_time_s, "--max-time", InputError, MAX_TIME_S)
    output_path(out_path)
    if out_path.resolve() == csv_path.resolve():
        raise InputError(f"--out {out_path} would overwrite the CSV")
    units = dict(units or {})
    nulls = {v.strip().lower() for v in null_values}
    size = csv_path.stat().st_size
    if progress is None:
        progress = sys.stderr.isatty() and size > 1_000_000

    with csv_path.open("rb") as raw, tqdm(total=size, unit="B", unit_scale=True, disable=not progress,
                                          desc=f"import {csv_path.name}", file=sys.stderr) as bar:
        lines = iter(_CountingLines(raw, encoding, bar.update))
        header_line = None
        lineno = 0
        try:
            for header_line in lines:
                lineno += 1
                if header_line.strip() and not header_line.lstrip().startswith("#"):
                    break
            else:
                header_line = None
        except UnicodeDecodeError as exc:
            raise InputError(f"{csv_path}: line {lineno + 1} is not {encoding} text ({exc.reason})") from None
        if header_line is None:
            raise InputError(f"{csv_path}: empty file (no header row)")
        delimiter = _sniff_delimiter(header_line)
        decimal_comma = delimiter == ";"
        header = next(csv.reader([header_line], delimiter=delimiter))
        reader = csv.reader(lines, delimiter=delimiter)

        # An optional second header row of units (all cells non-numeric) is recognised.
        first = None
        unit_row = None
        for first in reader:
            lineno += 1
            if first and any(c.strip() for c in first):
                break
        else:
            raise InputError(f"{csv_path}: header but no data rows")
        if len(first) == len(header) and all(_is_text(c, decimal_comma) for c in first) and \
                not _looks_like_datetime(first):
            unit_row, first = first, None

        ti, t_factor, plans, notes = plan_columns(header, mapping, units, time_column, unit_row)
        if unit_row is not None:
            notes.append("second header row read as units")
        result = ImportResult(out_path, 0, math.nan, math.nan, plans, notes=notes,
                              messages={p.topic: 0 for p in plans}, skipped={p.topic: 0 for p in plans})

        custom = {
            "drill_twin.source": csv_path.name,
            "drill_twin.units": json.dumps({p.topic: p.target_unit for p in plans}, sort_keys=True),
            "drill_twin.columns": json.dumps({p.topic: f"{p.column} [{p.source_unit}]" for p in plans},
                                             sort_keys=True),
        }
        ncols = len(header)
        t_prev = -(2**63)
        offset_ns = round(time_offset_s * 1e9)
        max_ns = None if max_time_s is None else round(max_time_s * 1e9)
        try:
            with atomic_output(out_path) as tmp_path, \
                    BagRecorder(tmp_path, flush_period_s=None, compression=compression, custom_data=custom) as rec:
                for p in plans:
                    rec.add_topic(p.topic, T.FLOAT64)

                def rows():
                    if first is not None:
                        yield lineno, first
                    n = lineno
                    for row in reader:
                        n += 1
                        yield n, row

                for n, row in rows():
                    if not row or not any(c.strip() for c in row):
                        continue
                    if len(row) != ncols:
                        raise InputError(f"{csv_path}: line {n} has {len(row)} cells, the header has {ncols}")
                    t_ns = _parse_time_ns(row[ti], t_factor, f"{csv_path}: line {n}", decimal_comma) + offset_ns
                    t_s = t_ns * 1e-9
                    if t_ns <= t_prev:
                        raise InputError(f"{csv_path}: line {n}: time {t_s:.9g} s does not increase "
                                         f"(previous row {t_prev * 1e-9:.9g} s)")
                    if max_ns is not None and t_ns > max_ns:
                        break
                    if t_ns < 0:
                        raise InputError(f"{csv_path}: line {n}: time {t_s:.9g} s is negative; shift it with --time-offset")
                    t_prev = t_ns
                    for p in plans:
                        cell = row[p.index].strip()
                        if cell.lower() in nulls:
                            result.skipped[p.topic] += 1
                            continue
                        try:
                            v = _parse_float(cell, decimal_comma) * p.factor
                        except ValueError:
                            raise InputError(f"{csv_path}: line {n}, column {p.column!r}: {cell!r} is not a number") from None
                        if not math.isfinite(v):
                            result.skipped[p.topic] += 1
                            continue
                        rec.write(p.topic, {"data": v}, t_ns, t_ns)
                        result.messages[p.topic] += 1
                    if result.rows == 0:
                        result.t_first_s = t_s
                        if not _is_number(row[ti], decimal_comma):  # ISO date-times carry their own unit
                            result.notes = [x for x in result.notes if not x.startswith("time column")]
                    result.rows += 1
                    result.t_last_s = t_s
                if result.rows == 0:
                    raise _NoRows()
        except (UnicodeDecodeError, csv.Error) as exc:  # the temporary bag is gone; --out is untouched
            raise InputError(f"{csv_path}: unreadable after line {lineno} ({type(exc).__name__}: {exc})") from None
        except _NoRows:
            raise InputError(f"{csv_path}: no data rows" + (f" up to {max_time_s} s" if max_time_s is not None else ""))
    return result


class _NoRows(Exception):
    pass


def _is_number(cell: str, decimal_comma: bool) -> bool:
    try:
        _parse_float(cell.strip(), decimal_comma)
        return True
    except ValueError:
        return False


def _is_text(cell: str, decimal_comma: bool) -> bool:
    c = cell.strip()
    if not c:
        return True
    try:
        _parse_float(c, decimal_comma)
        return False
    except ValueError:
        return c.lower() not in ("nan", "inf", "-inf")


def _looks_like_datetime(row: list[str]) -> bool:
    for c in row:
        try:
            datetime.fromisoformat(c.strip())
            return True
        except ValueError:
            continue
    return False


def parse_assignments(items: list[str] | None, option: str) -> dict[str, str]:
    """`["a=b", "c d=e"]` -> {"a": "b", "c d": "e"} (split at the last `=`), InputError on a bad item."""
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise InputError(f"{option} {item!r}: expected COLUMN=VALUE")
        key, value = item.rsplit("=", 1)
        key, value = key.strip(), value.strip()
        if not key or not value:
            raise InputError(f"{option} {item!r}: expected COLUMN=VALUE")
        if key in out:
            raise InputError(f"{option}: column {key!r} given twice")
        out[key] = value
    return out


__all__ = ["import_csv", "ImportResult", "ColumnPlan", "split_column_name", "plan_columns", "parse_assignments",
           "SUFFIX_UNITS"]
