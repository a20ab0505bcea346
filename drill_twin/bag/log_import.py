"""Well logs (LAS 2.0 via lasio, DLIS / RP66 v1 via dlisio) of rig sensors -> the same rosbag2-style MCAP
bag as the CSV import (drill_twin.bag.csv_import): one std_msgs/msg/Float64 topic per mapped curve, in
the canonical unit of its quantity (drill_twin.bag.topics), log time = publish time = the row's time.

The twin runs in time, so only time-indexed logs are imported (index curve in a unit of time, e.g.
LAS `TIME.S`, a DLIS frame indexed by `TIME` in ms); a depth-indexed log is refused with one line, or,
where it carries a time curve, imported by that curve with `time_curve`. Curves are mapped by mnemonic
(drill_twin.bag.log_mnemonics), units converted by pint (the project's registry, drill_twin.scene.units).
Null samples (the LAS NULL value, -999.25 in DLIS, values given) and non-finite ones publish nothing.
"""
from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pint

from drill_twin.bag import topics as T
from drill_twin.bag.csv_import import ColumnPlan, ImportResult
from drill_twin.bag.log_mnemonics import (DEPTH_INDEX, MNEMONICS, TIME_INDEX, normalise_mnemonic, pint_unit,
                                          quantity_for_mnemonic)
from drill_twin.errors import InputError
from drill_twin.scene.units import registry

LOG_SUFFIXES = {".las": "LAS", ".dlis": "DLIS"}
DLIS_NULL = -999.25
DEPTH_INDEX_TYPES = {"BOREHOLE-DEPTH", "VERTICAL-DEPTH"}


@dataclass(eq=False)
class LogCurve:
    """One curve (LAS) or channel (DLIS): mnemonic, unit as written in the file, description, samples."""

    mnemonic: str
    unit: str
    description: str
    values: np.ndarray


@dataclass
class LogTable:
    """A log as read: its index curve and the other curves, all of one length."""

    path: Path
    format: str               # "LAS 2.0", "DLIS"
    index: LogCurve
    curves: list[LogCurve]
    index_type: str = ""      # DLIS frame index type (BOREHOLE-DEPTH, ...); "" for LAS
    frame: str = ""           # DLIS frame name
    notes: list[str] = field(default_factory=list)

    def curve(self, mnemonic: str) -> LogCurve | None:
        """The curve named exactly so, else the one whose normalised mnemonic matches."""
        for c in (self.index, *self.curves):
            if c.mnemonic == mnemonic:
                return c
        key = normalise_mnemonic(mnemonic)
        hits = [c for c in (self.index, *self.curves) if normalise_mnemonic(c.mnemonic) == key]
        return hits[0] if len(hits) == 1 else None

    def names(self) -> str:
        return ", ".join(c.mnemonic for c in (self.index, *self.curves))


# -- readers ---------------------------------------------------------------------------------------------
def _float_values(values, what: str) -> np.ndarray:
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what} holds text, not numbers") from None


def read_las(path: Path) -> LogTable:
    """LAS 1.2/2.0 (lasio): first curve is the index; the ~Well NULL value is NaN already."""
    import lasio

    try:
        las = lasio.read(str(path), ignore_header_errors=False)
    except Exception as exc:  # noqa: BLE001 - lasio raises many kinds; the user gets one line
        raise InputError(f"{path}: not a readable LAS file ({type(exc).__name__}: {str(exc).splitlines()[0]})") \
            from None
    if not las.curves:
        raise InputError(f"{path}: LAS file without curves (~Curve section empty)")
    try:
        version = str(las.version["VERS"].value)
    except (KeyError, AttributeError):
        version = "?"
    curves = []
    for c in las.curves:
        data = np.asarray(c.data)
        curves.append(LogCurve(c.mnemonic, str(c.unit or "").strip(), str(c.descr or "").strip(), data))
    if len(curves[0].values) == 0:
        raise InputError(f"{path}: LAS file without data rows (~ASCII section empty)")
    return LogTable(path, f"LAS {version}", curves[0], curves[1:])


def read_dlis(path: Path, frame: str | None = None) -> LogTable:
    """DLIS (dlisio): one frame of one logical file; its index channel (first channel) and the others."""
    from dlisio import dlis

    try:
        files = dlis.load(str(path))
    except Exception as exc:  # noqa: BLE001
        raise InputError(f"{path}: not a readable DLIS file ({type(exc).__name__}: {str(exc).splitlines()[0]})") \
            from None
    try:
        frames = [fr for lf in files for fr in lf.frames]
        if not frames:
            raise InputError(f"{path}: DLIS file without frames (no logged data)")
        names = ", ".join(str(fr.name) for fr in frames)
        if frame is not None:
            chosen = [fr for fr in frames if fr.name == frame]
            if not chosen:
                raise InputError(f"--frame {frame}: no such frame in {path.name} (frames: {names})")
            if len(chosen) > 1:
                raise InputError(f"--frame {frame}: {len(chosen)} frames of that name in {path.name}")
            fr = chosen[0]
        elif len(frames) == 1:
            fr = frames[0]
        else:
            timed = [f for f in frames if _dlis_time_indexed(f)]
            if len(timed) != 1:
                raise InputError(f"{path}: {len(frames)} frames ({names}): give --frame NAME")
            fr = timed[0]
        try:
            data = fr.curves()
        except Exception as exc:  # noqa: BLE001
            raise InputError(f"{path}: frame {fr.name}: unreadable ({type(exc).__name__}: {exc})") from None
        channels = list(fr.channels)
        if not channels:
            raise InputError(f"{path}: frame {fr.name} has no channels")
        curves = []
        notes = []
        for ch in channels:
            values = data[ch.name]
            if values.ndim != 1:
                notes.append(f"channel {ch.name!r} has {values.shape[1:]} samples per row: not imported")
                continue
            curves.append(LogCurve(str(ch.name), str(ch.units or "").strip(), str(ch.long_name or "").strip(),
                                   values))
        if len(curves[0].values) == 0:
            raise InputError(f"{path}: frame {fr.name} has no data rows")
        return LogTable(path, "DLIS", curves[0], curves[1:], index_type=str(fr.index_type or ""),
                        frame=str(fr.name), notes=notes)
    finally:
        files.close()


def _dlis_time_indexed(fr) -> bool:
    if str(fr.index_type or "") in DEPTH_INDEX_TYPES:
        return False
    try:
        ch = fr.channels[0]
    except IndexError:
        return False
    return _dimension(str(ch.units or "")) == "[time]" or normalise_mnemonic(str(ch.name)) in TIME_INDEX


def read_log(path: str | os.PathLike, frame: str | None = None) -> LogTable:
    """A LAS or DLIS file by its suffix."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    kind = LOG_SUFFIXES.get(path.suffix.lower())
    if kind is None:
        raise InputError(f"{path}: not a well log (expected {', '.join(LOG_SUFFIXES)})")
    if kind == "LAS":
        if frame is not None:
            raise InputError("--frame applies to DLIS files only")
        return read_las(path)
    return read_dlis(path, frame)


# -- units -----------------------------------------------------------------------------------------------
def _parse(unit: str):
    ureg = registry()
    q = ureg.parse_expression(pint_unit(unit))
    if not isinstance(q, pint.Quantity):
        q = ureg.Quantity(float(q), "")
    return q


def _dimension(unit: str) -> str | None:
    """pint dimensionality of a log unit (`[time]`, `[length]`), None when unknown or empty."""
    if not unit.strip():
        return None
    try:
        return str(_parse(unit).dimensionality)
    except Exception:  # noqa: BLE001 - an unknown unit has no dimension to report
        return None


def unit_factor(unit: str, target: str, what: str, option: str) -> float:
    """Factor from a log unit to `target` (pint); one-line InputError naming `what` when impossible."""
    ureg = registry()
    if not unit.strip():
        raise InputError(f"{what}: no unit in the file; give --unit {option}=UNIT")
    try:
        q = _parse(unit)
        if target == "rpm" and "radian" not in str(q.to_base_units().units):
            q = q * ureg.revolution        # Hz or 1/s on a rotary speed means revolutions per second
        return float((q / ureg.parse_expression(target)).to("dimensionless").magnitude)
    except pint.errors.DimensionalityError:
        raise InputError(f"{what}: unit {unit!r} cannot be converted to {target}; "
                         f"give --unit {option}=UNIT if the file is wrong") from None
    except pint.errors.OffsetUnitCalculusError:
        raise InputError(f"{what}: offset unit {unit!r} is not supported") from None
    except Exception:  # noqa: BLE001 - pint's parse errors are many; the user gets one line
        raise InputError(f"{what}: unknown unit {unit!r}; give --unit {option}=UNIT") from None


# -- planning --------------------------------------------------------------------------------------------
def time_axis(table: LogTable, time_curve: str | None, unit_override: dict[str, str]) -> tuple[np.ndarray, list[str]]:
    """Seconds per row from the index (or `time_curve`); InputError for a depth-indexed log."""
    notes: list[str] = []
    where = f"{table.path.name}" + (f" frame {table.frame}" if table.frame else "")
    if time_curve is not None:
        c = table.curve(time_curve)
        if c is None:
            raise InputError(f"--time-column {time_curve}: no curve {time_curve!r} in {where} "
                             f"(curves: {table.names()})")
    else:
        c = table.index
        unit = unit_override.get(c.mnemonic, c.unit)
        dim = _dimension(unit)
        depth = (table.index_type in DEPTH_INDEX_TYPES or dim == "[length]"
                 or (dim is None and normalise_mnemonic(c.mnemonic) in DEPTH_INDEX))
        if depth:
            timed = [x.mnemonic for x in table.curves
                     if normalise_mnemonic(x.mnemonic) in TIME_INDEX or _dimension(x.unit) == "[time]"]
            hint = (f", or give --time-column {timed[0]} to order it by its time curve" if timed else
                    "; export the time-based log from the rig's data system")
            kind = f", index type {table.index_type}" if table.index_type else ""
            raise InputError(f"{where}: depth-indexed log (index {c.mnemonic} [{unit or 'no unit'}]{kind}): the "
                             f"twin needs a time-indexed log{hint}")
    unit = unit_override.get(c.mnemonic, c.unit)
    if not unit.strip():
        if normalise_mnemonic(c.mnemonic) not in TIME_INDEX and time_curve is None:
            raise InputError(f"{where}: index {c.mnemonic} has no unit and is neither time nor depth; "
                             f"give --unit {c.mnemonic}=s (or ms, min)")
        unit = "s"
        notes.append(f"time curve {c.mnemonic!r} has no unit: taken as seconds")
    factor = unit_factor(unit, "s", f"time curve {c.mnemonic!r}", c.mnemonic)
    t = _float_values(c.values, f"time curve {c.mnemonic!r}") * factor
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(f"{where}: row {bad[0] + 1}: time {c.mnemonic} is null or not finite")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = back[0] + 1
        raise InputError(f"{where}: row {i + 1}: time {t[i]:.9g} s does not increase (previous row {t[i - 1]:.9g} s)")
    return t, notes


def plan_curves(table: LogTable, mapping: dict[str, str] | None, units: dict[str, str],
                time_mnemonic: str) -> tuple[list[tuple[ColumnPlan, LogCurve]], list[str]]:
    """Resolve target topic and unit factor of every curve to import (mapping None: the mnemonic table)."""
    notes: list[str] = []
    curves = [c for c in table.curves if c.mnemonic != time_mnemonic]
    where = table.path.name + (f" frame {table.frame}" if table.frame else "")
    for key in units:
        if table.curve(key) is None:
            raise InputError(f"--unit {key}=...: no curve {key!r} in {where} (curves: {table.names()})")
    units = {table.curve(k).mnemonic: v for k, v in units.items()}
    chosen: list[tuple[LogCurve, str]] = []
    if mapping is None:
        by_quantity: dict[str, list[LogCurve]] = {}
        for c in curves:
            qname = quantity_for_mnemonic(c.mnemonic)
            if qname is None:
                q = T.quantity_for_name(c.mnemonic)
                qname = q.name if q is not None else None
            if qname is None:
                notes.append(f"curve {c.mnemonic!r} is not a known rig-sensor mnemonic: not imported "
                             f"(map it with --map)")
                continue
            by_quantity.setdefault(qname, []).append(c)
        order = list(MNEMONICS)
        for qname, cs in by_quantity.items():
            cs.sort(key=lambda c: order.index(normalise_mnemonic(c.mnemonic))
                    if normalise_mnemonic(c.mnemonic) in MNEMONICS else len(order))
            chosen.append((cs[0], T.QUANTITIES[qname].topic))
            for other in cs[1:]:
                notes.append(f"curve {other.mnemonic!r} is also {qname}: {cs[0].mnemonic!r} imported, "
                             f"map {other.mnemonic!r} with --map to use it")
        if not chosen:
            raise InputError(f"{where}: no curve has a known rig-sensor mnemonic (curves: {table.names()}); "
                             f"give --map MNEMONIC=TOPIC")
    else:
        for key, target in mapping.items():
            c = table.curve(key)
            if c is None:
                raise InputError(f"--map {key}=...: no curve {key!r} in {where} (curves: {table.names()})")
            if c.mnemonic == time_mnemonic:
                raise InputError(f"--map {key}=...: {key!r} is the time curve")
            try:
                chosen.append((c, T.resolve_topic(target)))
            except KeyError:
                known = ", ".join(sorted(T.QUANTITIES))
                raise InputError(f"--map {key}={target}: not a topic (/...) nor a known quantity ({known})") from None
    plans = []
    seen: dict[str, str] = {}
    for c, topic in chosen:
        if topic in seen:
            raise InputError(f"--map: curves {seen[topic]!r} and {c.mnemonic!r} both go to {topic}")
        seen[topic] = c.mnemonic
        unit = units.get(c.mnemonic, c.unit)
        q = T.quantity_for_topic(topic)
        if q is not None:
            target_unit = q.unit
        else:
            try:
                target_unit = str(_parse(unit).to_base_units().units) if unit.strip() else ""
            except Exception:  # noqa: BLE001
                target_unit = ""
            if not target_unit:
                raise InputError(f"curve {c.mnemonic!r} -> {topic}: unknown unit {unit!r}; "
                                 f"give --unit {c.mnemonic}=UNIT")
        factor = unit_factor(unit, target_unit, f"curve {c.mnemonic!r} -> {topic}", c.mnemonic)
        if c.values.dtype.kind not in "fiu":
            _float_values(c.values, f"curve {c.mnemonic!r}")
        plans.append((ColumnPlan(c.mnemonic, [table.index, *table.curves].index(c), topic, unit, target_unit, factor), c))
    return plans, notes


# -- import ----------------------------------------------------------------------------------------------
def import_log(
    log_path: str | os.PathLike,
    out_path: str | os.PathLike,
    mapping: dict[str, str] | None = None,
    *,
    units: dict[str, str] | None = None,
    time_curve: str | None = None,
    frame: str | None = None,
    null_values: tuple[float, ...] = (),
    time_offset_s: float = 0.0,
    max_time_s: float | None = None,
    progress: bool | None = None,
    compression: str = "zstd",
) -> ImportResult:
    """Convert the LAS or DLIS file `log_path` into the bag `out_path`; `mapping` is {mnemonic: topic or
    quantity} (None: every curve the mnemonic table knows). Same result and bag layout as import_csv."""
    from tqdm import tqdm

    from drill_twin.bag.recorder import BagRecorder

    log_path, out_path = Path(log_path), Path(out_path)
    if out_path.exists() and log_path.exists() and out_path.resolve() == log_path.resolve():
        raise InputError(f"--out {out_path} would overwrite the log")
    table = read_log(log_path, frame)
    units = dict(units or {})
    t_s, notes = time_axis(table, time_curve, units)
    time_mn = table.index.mnemonic if time_curve is None else table.curve(time_curve).mnemonic
    plans, plan_notes = plan_curves(table, mapping, units, time_mn)
    notes = table.notes + notes + plan_notes
    nulls = [float(v) for v in null_values]
    if table.format == "DLIS":
        nulls.append(DLIS_NULL)

    t_ns = np.round((t_s + time_offset_s) * 1e9).astype(np.int64)
    keep = np.ones(len(t_ns), bool) if max_time_s is None else t_ns <= round(max_time_s * 1e9)
    n = int(np.argmin(keep)) if not keep.all() else len(keep)
    if n == 0:
        raise InputError(f"{log_path}: no data rows" + (f" up to {max_time_s} s" if max_time_s is not None else ""))
    if t_ns[0] < 0:
        raise InputError(f"{log_path}: row 1: time {t_ns[0] * 1e-9:.9g} s is negative; shift it with --time-offset")

    columns = []
    result = ImportResult(out_path, n, float(t_ns[0] * 1e-9), float(t_ns[n - 1] * 1e-9), [p for p, _ in plans],
                          notes=notes, messages={p.topic: 0 for p, _ in plans},
                          skipped={p.topic: 0 for p, _ in plans})
    for p, c in plans:
        raw = _float_values(c.values[:n], f"curve {c.mnemonic!r}")
        good = np.isfinite(raw)
        for v in nulls:
            good &= raw != v
        columns.append((p.topic, raw * p.factor, good))
        result.skipped[p.topic] = int(n - good.sum())
    custom = {
        "drill_twin.source": log_path.name,
        "drill_twin.units": json.dumps({p.topic: p.target_unit for p, _ in plans}, sort_keys=True),
        "drill_twin.columns": json.dumps({p.topic: f"{p.column} [{p.source_unit}]" for p, _ in plans},
                                         sort_keys=True),
        "drill_twin.log": json.dumps({"format": table.format, "index": time_mn, "frame": table.frame},
                                     sort_keys=True),
    }
    if progress is None:
        progress = sys.stderr.isatty() and n > 200_000
    try:
        with BagRecorder(out_path, flush_period_s=None, compression=compression, custom_data=custom) as rec:
            for p, _ in plans:
                rec.add_topic(p.topic, T.FLOAT64)
            for i in tqdm(range(n), disable=not progress, unit="row", desc=f"import {log_path.name}",
                          file=sys.stderr):
                t = int(t_ns[i])
                for topic, values, good in columns:
                    if good[i]:
                        rec.write(topic, {"data": float(values[i])}, t, t)
                        result.messages[topic] += 1
    except BaseException:
        out_path.unlink(missing_ok=True)   # no half-converted bag left behind
        raise
    return result


def is_log_file(path: str | os.PathLike) -> bool:
    """True for a file name the log import reads (.las, .dlis, any case)."""
    return Path(path).suffix.lower() in LOG_SUFFIXES


__all__ = ["import_log", "read_log", "read_las", "read_dlis", "LogTable", "LogCurve", "time_axis", "plan_curves",
           "unit_factor", "is_log_file", "LOG_SUFFIXES"]
