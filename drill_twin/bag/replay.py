"""Replay a bag through the twin: drive it with the setpoint topics the bag holds (hook velocity, motor
voltage, RPM setpoint, or the measured top-drive RPM imposed kinematically), compare its outputs with the
measured topics (hookload, surface torque, bit RPM, bit torque, WOB) and report metrics per output.

Times in a replay are seconds from the bag's first message. Commands (`/drill_twin/cmd/*`) hold from their
log time on and are applied at the frame they fall in; measured signals (`/drill_twin/measured/*`) are
interpolated (optionally despiked and low-passed) and followed by the scene's setpoint ramps. References
are `/drill_twin/measured/<quantity>` (std_msgs/Float64) or, for bags the twin recorded, the fields of
`/drill_twin/state` (DrillState). `record_twin` writes such bags: the commands it applied, the state
every frame and the stick-slip indicators.
"""
from __future__ import annotations

import copy
import json
import math
import struct
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from drill_twin.bag import topics as T
from drill_twin.bag.metrics import compare
from drill_twin.bag.reader import BagReader
from drill_twin.errors import ConfigError, InputError
from drill_twin.scene.loader import read_scene_yaml

# The surface RPM a kinematic top drive imposes, as a command (the twin records what it imposed here);
# logged rig data carry it as the measured top-drive RPM instead.
CMD_SURFACE_RPM_TOPIC = f"{T.NAMESPACE}/cmd/surface_rpm"

# setpoint -> candidate topics in order of preference (kind, topic)
DRIVE_TOPICS: dict[str, list[tuple[str, str]]] = {
    "hook_velocity_m_s": [("cmd", T.CMD_HOOK_VELOCITY_TOPIC), ("measured", T.QUANTITIES["hook_velocity"].topic)],
    "motor_voltage_v": [("cmd", T.CMD_MOTOR_VOLTAGE_TOPIC), ("measured", T.QUANTITIES["motor_voltage"].topic)],
    "rpm_setpoint": [("cmd", T.CMD_RPM_TOPIC)],
    "surface_rpm": [("cmd", CMD_SURFACE_RPM_TOPIC), ("measured", T.QUANTITIES["top_drive_rpm"].topic)],
}
TOP_DRIVE_SETPOINTS = ("motor_voltage_v", "rpm_setpoint", "surface_rpm")
MODE_OF_SETPOINT = {"motor_voltage_v": "voltage", "rpm_setpoint": "rpm", "surface_rpm": "kinematic"}
DRIVE_CHOICES = ("auto", "voltage", "rpm", "kinematic")

# twin output -> measured quantity whose topic is its reference
COMPARED = {
    "hookload_n": "hookload", "surface_torque_nm": "surface_torque", "bit_rpm": "bit_rpm",
    "bit_torque_nm": "bit_torque", "wob_n": "wob", "top_drive_rpm": "top_drive_rpm",
    "motor_current_a": "motor_current",
}
OSCILLATING = {"bit_rpm", "bit_torque_nm", "surface_torque_nm", "top_drive_rpm", "wob_n"}
STATE_FIELDS = ("hookload_n", "surface_torque_nm", "top_drive_rpm", "bit_rpm", "wob_n", "bit_torque_nm",
                "bit_depth_m", "hole_depth_m", "motor_current_a", "hook_velocity_m_s")


# --- scenes as raw mappings with parameters addressed by path ------------------------------------------

def load_raw_scene(scene: str | Path | Mapping) -> tuple[dict, str]:
    """(raw mapping, source) of a scene file or an already parsed mapping (deep-copied)."""
    if isinstance(scene, Mapping):
        return copy.deepcopy(dict(scene)), ""
    path = Path(scene)
    raw = read_scene_yaml(path)
    if not isinstance(raw, dict):
        raise ConfigError("", f"{path}: a scene must be a YAML mapping")
    return raw, str(path)


def _split_path(path: str) -> list[str | int]:
    """`string[1].od` -> ['string', 1, 'od']."""
    out: list[str | int] = []
    for part in path.split("."):
        while "[" in part:
            head, rest = part.split("[", 1)
            if head:
                out.append(head)
            idx, part = rest.split("]", 1)
            try:
                out.append(int(idx))
            except ValueError:
                raise ConfigError(path, "list index must be an integer") from None
        if part:
            out.append(part)
    if not out:
        raise ConfigError(path, "empty parameter name")
    return out


def param_field(path: str):
    """The scene Field (unit, check) of a parameter path such as `bit_rock.mu_d` or `string[1].od`."""
    from drill_twin.scene import model as m

    parts = _split_path(path)
    tables = {"operation": m.OPERATION_FIELDS, "fluid": m.FLUID_FIELDS, "string": m.COMPONENT_FIELDS,
              "hole": m.HOLE_FIELDS, **m.EXTRA_SECTIONS}
    sec = parts[0]
    if sec not in tables:
        raise ConfigError(path, f"unknown scene section {sec!r} (parameters: section.key or string[i].key)")
    rest = parts[1:]
    if sec in ("string", "hole"):
        if not rest or not isinstance(rest[0], int):
            raise ConfigError(path, f"{sec} is a list: give {sec}[i].key")
        rest = rest[1:]
    if len(rest) != 1 or not isinstance(rest[0], str):
        raise ConfigError(path, "expected section.key (or string[i].key)")
    for f in tables[sec]:
        if f.key == rest[0]:
            if f.unit is None and f.kind is not float:
                raise ConfigError(path, "not a numeric parameter")
            return f
    raise ConfigError(path, f"unknown key {rest[0]!r} in {sec}")


def get_param(raw: Mapping, path: str) -> float:
    """SI value of a scene parameter (its default when the scene does not set it)."""
    from drill_twin.scene.schema import REQUIRED, read_value

    f = param_field(path)
    node: Any = raw
    for p in _split_path(path):
        try:
            node = node[p]
        except (KeyError, IndexError, TypeError):
            node = None
            break
    if node is None:
        if f.default is REQUIRED or f.default is None:
            raise ConfigError(path, "not set in the scene and has no numeric default; give a start value")
        return float(f.default)
    return float(read_value(node, f, path))


def set_param(raw: dict, path: str, value_si: float) -> None:
    """Set a scene parameter to an SI value, written with its SI unit so the scene stays self-describing."""
    f = param_field(path)
    parts = _split_path(path)
    node: Any = raw
    for p in parts[:-1]:
        if isinstance(p, int):
            try:
                node = node[p]
            except (IndexError, TypeError):
                raise ConfigError(path, "list index out of range") from None
        else:
            if node.get(p) is None:
                node[p] = {}
            node = node[p]
    v = float(value_si)
    node[parts[-1]] = v if f.unit in (None, "dimensionless", "") else f"{v!r} {f.unit}"


def build_scene(raw: Mapping, source: str = ""):
    from drill_twin.scene.loader import scene_from_dict

    return scene_from_dict(copy.deepcopy(dict(raw)), source=source)


# --- bag signals ---------------------------------------------------------------------------------------

@dataclass
class Signal:
    """A numeric series of one topic (times in s from the bag start)."""

    name: str
    topic: str
    kind: str  # cmd | measured | state
    t: np.ndarray
    v: np.ndarray

    def describe(self) -> dict:
        return {"topic": self.topic, "kind": self.kind, "messages": int(self.t.size),
                "t0_s": float(self.t[0]), "t1_s": float(self.t[-1])}


def _float64_series(reader: BagReader, topic: str) -> tuple[np.ndarray, np.ndarray]:
    """Fast path for std_msgs/Float64 (12 bytes of CDR), else the reader's generic decoding."""
    t_out, v_out = [], []
    for m in reader.messages([topic], decode=False):
        d = m.msg
        if len(d) != 12 or d[0] != 0 or d[1] not in (0, 1):
            return reader.series(topic)
        v_out.append(struct.unpack("<d" if d[1] == 1 else ">d", d[4:12])[0])
        t_out.append(m.log_time_ns)
    return np.asarray(t_out, dtype=np.int64) * 1e-9, np.asarray(v_out, float)


def _float_signal(reader: BagReader, name: str, topic: str, kind: str, t_base_s: float) -> Signal:
    reader.require({topic: T.FLOAT64}, min_messages=1)
    t, v = _float64_series(reader, topic)
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        raise InputError(f"{reader.path}: topic {topic} holds a non-finite value ({v[bad[0]]}) at "
                         f"{t[bad[0]] - t_base_s:.6g} s")
    return Signal(name, topic, kind, t - t_base_s, v)


def _state_signals(reader: BagReader, t_base_s: float) -> dict[str, Signal]:
    reader.require({T.STATE_TOPIC: T.DRILL_STATE}, min_messages=1)
    t, cols = [], {f: [] for f in STATE_FIELDS}
    for m in reader.messages([T.STATE_TOPIC]):
        t.append(m.log_time_ns)
        for f in STATE_FIELDS:
            cols[f].append(float(getattr(m.msg, f)))
    tt = np.asarray(t, dtype=np.int64) * 1e-9 - t_base_s
    return {f: Signal(f, f"{T.STATE_TOPIC}.{f}", "state", tt, np.asarray(v)) for f, v in cols.items()}


def despike(t: np.ndarray, v: np.ndarray, window_s: float, n_sigma: float = 4.0) -> np.ndarray:
    """Hampel filter: a sample further than n_sigma robust deviations (1.4826 x the running median absolute
    deviation over window_s, and at least 1 % of the signal's 1-99 % range) from the running median is a
    spike and takes the median's value; all other samples are kept unchanged."""
    if window_s <= 0 or v.size < 3:
        return v
    from scipy.ndimage import median_filter

    dt = float(np.median(np.diff(t)))
    n = int(round(window_s / dt)) | 1
    if n < 3:
        return v
    med = median_filter(v, size=n, mode="nearest")
    dev = np.abs(v - med)
    mad = median_filter(dev, size=n, mode="nearest")
    floor = 0.01 * float(np.subtract(*np.percentile(v, [99, 1])))  # smooth turning points are not spikes
    spike = dev > np.maximum(n_sigma * 1.4826 * mad, floor)
    out = v.copy()
    out[spike] = med[spike]
    return out


def lowpass(t: np.ndarray, v: np.ndarray, cutoff_hz: float | None) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass (no lag, so it does not shift the drive in time)."""
    if not cutoff_hz or v.size < 16:
        return v
    from scipy.signal import butter, sosfiltfilt

    dt = float(np.median(np.diff(t)))
    nyq = 0.5 / dt
    if cutoff_hz >= nyq:
        return v
    sos = butter(4, cutoff_hz / nyq, output="sos")
    return sosfiltfilt(sos, v)


def hold(sig: Signal, t: float, tol: float = 1e-6) -> float | None:
    """Last value at or before t (None before the first message)."""
    k = int(np.searchsorted(sig.t, t + tol, side="right")) - 1
    return None if k < 0 else float(sig.v[k])


# --- the replay ------------------------------------------------------------------------------------------

@dataclass
class ReplayOptions:
    window: tuple[float | None, float | None] = (None, None)  # s from the bag start
    warmup_s: float = 0.0  # run the twin this long before the window (metrics only inside it)
    drive: str = "auto"  # auto | voltage | rpm | kinematic: which top-drive input to take from the bag
    outputs: Sequence[str] | None = None  # twin outputs to compare (default: all with a reference)
    despike_s: float = 0.0  # running median of measured drive signals
    lowpass_hz: float | None = None  # zero-phase low-pass of measured drive signals
    frame_s: float | None = None  # default: the scene's solver.frame
    speed: float | None = None  # None: as fast as possible; 1.0: real time
    allow_truncated: bool = False
    match_initial_rpm: bool = True  # kinematic drive: start the string rotating at the first drive value
    params: Mapping[str, float] = field(default_factory=dict)  # scene parameter overrides (SI)


@dataclass
class ReplayResult:
    t_s: np.ndarray  # output times, s from the bag start
    outputs: dict[str, np.ndarray]  # twin outputs at t_s
    references: dict[str, Signal]
    measured: dict[str, np.ndarray]  # references interpolated at t_s (nan outside their span)
    drive: dict[str, Signal]
    metrics: dict[str, dict]
    info: dict

    def summary(self) -> dict:
        return {**self.info, "metrics": self.metrics}

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(_clean(self.summary()), indent=indent)


def _clean(x):
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, (np.floating, np.integer)):
        return _clean(x.item())
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    return x


def open_replay_bag(path: str | Path, allow_truncated: bool = False) -> BagReader:
    """Open a bag for replay; a truncated bag is an error unless allow_truncated."""
    reader = BagReader(path, allow_truncated=True)
    if reader.truncated and not allow_truncated:
        raise InputError(reader.truncated + " (--allow-truncated replays what is readable)")
    if reader.message_count == 0:
        raise InputError(f"{reader.path} holds no messages")
    return reader


def bag_signals(reader: BagReader, opts: ReplayOptions, scene_mode: str) -> tuple[dict, dict, float]:
    """(drive signals by setpoint, reference signals by twin output, bag start s) after the checks."""
    t_base = reader.time_range_ns()[0] * 1e-9
    drive: dict[str, Signal] = {}
    def has(topic):
        return topic in reader.topics and reader.topics[topic].count > 0

    present = {sp: [(k, tp) for k, tp in cands if has(tp)] for sp, cands in DRIVE_TOPICS.items()}
    if opts.drive not in DRIVE_CHOICES:
        raise InputError(f"--drive must be one of {', '.join(DRIVE_CHOICES)}, got {opts.drive!r}")
    want_mode = scene_mode if opts.drive == "auto" else opts.drive
    order = [sp for sp in TOP_DRIVE_SETPOINTS if MODE_OF_SETPOINT[sp] == want_mode]
    if opts.drive == "auto":
        order += [sp for sp in TOP_DRIVE_SETPOINTS if sp not in order]
    td = next((sp for sp in order if present[sp]), None)
    if td is None and opts.drive != "auto":
        cands = ", ".join(tp for sp in order for _, tp in DRIVE_TOPICS[sp])
        raise InputError(f"{reader.path}: --drive {opts.drive} needs topic {cands}")
    chosen = ["hook_velocity_m_s"] + ([td] if td else [])
    for sp in chosen:
        if present[sp]:
            kind, topic = present[sp][0]
            drive[sp] = _float_signal(reader, sp, topic, kind, t_base)
    if not drive:
        cands = sorted({tp for c in DRIVE_TOPICS.values() for _, tp in c})
        raise InputError(f"{reader.path} has none of the setpoint topics the twin can be driven with "
                         f"({', '.join(cands)}); its topics: {', '.join(sorted(reader.topics)) or 'none'}")
    refs: dict[str, Signal] = {}
    for out, q in COMPARED.items():
        topic = T.QUANTITIES[q].topic
        if has(topic):
            refs[out] = _float_signal(reader, out, topic, "measured", t_base)
    if has(T.STATE_TOPIC):
        for out, sig in _state_signals(reader, t_base).items():
            if out in COMPARED and out not in refs:
                refs[out] = sig
    if "surface_rpm" in drive:
        refs.pop("top_drive_rpm", None)  # imposed, not predicted
    if opts.outputs:
        unknown = [o for o in opts.outputs if o not in COMPARED]
        if unknown:
            raise InputError(f"unknown output(s) {', '.join(unknown)} (known: {', '.join(COMPARED)})")
        missing = [o for o in opts.outputs if o not in refs]
        if missing:
            raise InputError(f"{reader.path} has no measured topic for {', '.join(missing)} "
                             f"(expected {', '.join(T.QUANTITIES[COMPARED[o]].topic for o in missing)})")
        refs = {o: refs[o] for o in opts.outputs}
    if not refs:
        cands = ", ".join(T.QUANTITIES[q].topic for q in COMPARED.values())
        raise InputError(f"{reader.path} has no measured topic to compare the twin with ({cands}, or "
                         f"{T.STATE_TOPIC})")
    reader.check_times([s.topic.split(".")[0] for s in (*drive.values(), *refs.values())])
    for sig in drive.values():
        if sig.kind == "measured":
            sig.v = lowpass(sig.t, despike(sig.t, sig.v, opts.despike_s), opts.lowpass_hz)
    return drive, refs, t_base


def prepare(bag: str | Path | BagReader, scene: str | Path | Mapping, opts: ReplayOptions) -> tuple:
    """(reader, drive signals, reference signals) of a bag for replays of a scene with these options."""
    reader = bag if isinstance(bag, BagReader) else open_replay_bag(bag, opts.allow_truncated)
    raw, _ = load_raw_scene(scene)
    mode = (raw.get("rig") or {}).get("top_drive_mode", "rpm")
    drive, refs, _t_base = bag_signals(reader, opts, mode)
    return reader, drive, refs


def _resolve_window(opts: ReplayOptions, drive: dict, refs: dict) -> tuple[float, float]:
    t_end = max(float(s.t[-1]) for s in refs.values())
    t0 = 0.0 if opts.window[0] is None else float(opts.window[0])
    t1 = t_end if opts.window[1] is None else float(opts.window[1])
    if not (math.isfinite(t0) and math.isfinite(t1)) or t1 <= t0:
        raise InputError(f"window {t0:g}:{t1:g} s is empty")
    if t0 < 0 or t0 >= t_end:
        raise InputError(f"window start {t0:g} s lies outside the bag (0 to {t_end:g} s)")
    if t_end < t1 <= t_end + max(0.01, 1e-3 * (t1 - t0)):
        t1 = t_end  # e.g. 20:30 on a log whose last sample is at 29.999 s
    if t1 > t_end + 1e-9:
        raise InputError(f"window end {t1:g} s lies beyond the bag's last measurement at {t_end:g} s")
    if t0 - opts.warmup_s < -1e-12:
        raise InputError(f"warm-up of {opts.warmup_s:g} s reaches before the bag start (window starts at {t0:g} s)")
    return t0, t1


def replay(bag: str | Path | BagReader, scene: str | Path | Mapping, opts: ReplayOptions | None = None,
           *, record: str | Path | None = None, progress: bool = False,
           callback: Callable[[float, dict], None] | None = None, prepared: tuple | None = None,
           observer=None) -> ReplayResult:
    """Drive the twin with the bag's setpoints over the window and compare it with the bag's measurements.

    `prepared`: (reader, drive, refs) from `prepare` (calibration replays one bag many times).
    `observer`: an object with setpoints(t_s, sp) and frame(t_s, outputs, twin), called every frame
    (the live view, live.run.LiveRun)."""
    from drill_twin.twin import Twin

    opts = opts or ReplayOptions()
    raw, source = load_raw_scene(scene)
    for name, value in opts.params.items():
        set_param(raw, name, value)
    if prepared is None:
        prepared = prepare(bag, raw, opts)
    reader, drive, refs = prepared
    t0, t1 = _resolve_window(opts, drive, refs)
    t_start = t0 - opts.warmup_s

    sp_td = next((sp for sp in TOP_DRIVE_SETPOINTS if sp in drive), None)
    if sp_td is not None:
        raw.setdefault("rig", {})
        raw["rig"] = {**(raw["rig"] or {}), "top_drive_mode": MODE_OF_SETPOINT[sp_td]}
    initial_rpm = None
    if sp_td == "surface_rpm" and opts.match_initial_rpm:
        initial_rpm = float(np.interp(t_start, drive["surface_rpm"].t, drive["surface_rpm"].v))
        raw.setdefault("operation", {})
        raw["operation"] = {**(raw["operation"] or {}), "rpm": f"{max(initial_rpm, 0.0)!r} rpm"}
        raw.setdefault("setpoints", {})
        raw["setpoints"] = {**(raw["setpoints"] or {}), "rpm": f"{max(initial_rpm, 0.0)!r} rpm"}
    scene_obj = build_scene(raw, source)
    overrides = {} if opts.frame_s is None else {"frame_s": float(opts.frame_s)}
    twin = Twin.from_scene(scene_obj, **overrides)
    dt = twin.frame_s
    ramp = getattr(twin, "setpoint_ramp_s", 0.0) or 0.0
    n = int(math.floor((t1 - t_start) / dt + 1e-9))
    if n < 1:
        raise InputError(f"window {t0:g}:{t1:g} s is shorter than one frame ({dt:g} s)")

    rec = None
    if record is not None:
        rec = TwinBagWriter(record, scene_name=scene_obj.name, custom={"drill_twin.replay_of": str(reader.path)})
    ts = np.empty(n)
    outs: dict[str, np.ndarray] = {}
    last: dict[str, float] = {}
    wall0 = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, unit="frame", desc="replay", mininterval=0.5)
    try:
        for k in range(n):
            t_k = t_start + k * dt
            sp: dict[str, float] = {}
            for name, sig in drive.items():
                if sig.kind == "cmd":
                    v = hold(sig, t_k)
                else:
                    look = ramp if ramp > 0 else 0.5 * dt
                    v = float(np.interp(t_k + look, sig.t, sig.v))
                if v is not None and last.get(name) != v:
                    sp[name] = v
                    last[name] = v
            if rec is not None and sp:
                rec.write_setpoints(t_k, sp)
            if observer is not None and sp:
                observer.setpoints(t_k, sp)
            out = twin.advance(dt, sp or None)
            ts[k] = t_start + (k + 1) * dt
            if k == 0:
                outs = {name: np.empty(n) for name, val in out.items() if isinstance(val, (int, float))}
            for name in outs:
                outs[name][k] = out[name]
            if rec is not None:
                rec.write_state(ts[k], out, twin)
            if callback is not None:
                callback(ts[k], out)
            if observer is not None:
                observer.frame(ts[k], out, twin)
            if bar is not None:
                bar.update(1)
            if opts.speed:
                lag = (k + 1) * dt / opts.speed - (time.perf_counter() - wall0)
                if lag > 0:
                    time.sleep(lag)
    finally:
        if bar is not None:
            bar.close()
        if rec is not None:
            rec.close()
    wall = time.perf_counter() - wall0

    inside = ts >= t0 - 1e-9
    measured: dict[str, np.ndarray] = {}
    metrics: dict[str, dict] = {}
    for name, sig in refs.items():
        m = np.interp(ts, sig.t, sig.v)
        m[(ts < sig.t[0] - 1e-9) | (ts > sig.t[-1] + 1e-9)] = np.nan
        measured[name] = m
        pred = outs.get(name)
        if pred is None:
            continue
        sel = inside & np.isfinite(m)
        if sel.sum() < 2:
            continue
        metrics[name] = compare(ts[sel], pred[sel], m[sel], oscillating=name in OSCILLATING)
    ind = twin.indicators()
    info = {
        "bag": str(reader.path), "scene": scene_obj.name, "window_s": [t0, t1], "warmup_s": opts.warmup_s,
        "frame_s": dt, "frames": n, "wall_s": wall, "rtf": (n * dt / wall) if wall > 0 else None,
        "top_drive_mode": MODE_OF_SETPOINT.get(sp_td, (raw.get("rig") or {}).get("top_drive_mode", "rpm")),
        "initial_rpm": initial_rpm,
        "drive": {k: v.describe() for k, v in drive.items()},
        "references": {k: v.describe() for k, v in refs.items()},
        "drive_filter": {"despike_s": opts.despike_s, "lowpass_hz": opts.lowpass_hz},
        "params": dict(opts.params),
        "stick_slip": ind.as_dict() if hasattr(ind, "as_dict") else {},
        "warnings": list(reader.warnings),
    }
    if record is not None:
        info["recorded"] = str(record)
    return ReplayResult(ts, outs, refs, measured, drive, metrics, info)


# --- recording the twin ----------------------------------------------------------------------------------

class TwinBagWriter:
    """Record a twin run as a rosbag2 MCAP with the node's topics: the commands applied
    (`/drill_twin/cmd/*`, the imposed surface RPM of a kinematic top drive as `/drill_twin/cmd/surface_rpm`),
    `/drill_twin/state` (DrillState) and the Float64 hookload, surface_torque and bit_rpm every frame, and
    `/drill_twin/stick_slip` once a second. Messages come from interfaces.twin_messages, the mapping the
    node publishes with. Log time = publish time = simulation time + t0_ns."""

    CMD = {"hook_velocity_m_s": T.CMD_HOOK_VELOCITY_TOPIC, "motor_voltage_v": T.CMD_MOTOR_VOLTAGE_TOPIC,
           "rpm_setpoint": T.CMD_RPM_TOPIC, "surface_rpm": CMD_SURFACE_RPM_TOPIC}
    SCALARS = {T.HOOKLOAD_TOPIC: "hookload", T.SURFACE_TORQUE_TOPIC: "surface_torque", T.BIT_RPM_TOPIC: "bit_rpm"}

    def __init__(self, path: str | Path, *, scene_name: str = "", t0_ns: int = 0, custom: Mapping | None = None,
                 stick_slip_period_s: float = 1.0, model: str = "axial_torsional", frame_id: str | None = None):
        from drill_twin.bag.recorder import BagRecorder
        from drill_twin.interfaces.twin_messages import DEFAULT_FRAME_ID

        self.t0_ns = int(t0_ns)
        self.rec = BagRecorder(path, custom_data={"drill_twin.scene": scene_name, **(custom or {})})
        for topic in self.CMD.values():  # every input topic, even one never commanded (as the node records)
            self.rec.add_topic(topic, T.FLOAT64)
        self.rec.add_topic(T.STATE_TOPIC, T.DRILL_STATE)
        for topic in self.SCALARS:
            self.rec.add_topic(topic, T.FLOAT64)
        self.rec.add_topic(T.STICK_SLIP_TOPIC, T.STICK_SLIP)
        self.period = stick_slip_period_s
        self._next_ss = stick_slip_period_s
        self.frame_id = DEFAULT_FRAME_ID if frame_id is None else frame_id
        self.model = model

    def _ns(self, t_s: float) -> int:
        return self.t0_ns + int(round(t_s * 1e9))

    def write_setpoints(self, t_s: float, sp: Mapping[str, float]) -> None:
        ns = self._ns(t_s)
        for name, v in sp.items():
            if v is not None:
                self.rec.write(self.CMD[name], {"data": float(v)}, ns, ns)

    def write_state(self, t_s: float, out: Mapping[str, float], twin=None) -> None:
        """One frame's outputs (Twin.advance) at time t_s; the stick-slip indicators of `twin` when due."""
        from drill_twin.interfaces.twin_messages import (SCALAR_OUTPUTS, drill_state_fields, stick_slip_fields,
                                                         with_header)

        ns = self._ns(t_s)
        self.rec.write(T.STATE_TOPIC, with_header(drill_state_fields(out, self.model), ns, self.frame_id), ns, ns)
        for topic, key in self.SCALARS.items():
            self.rec.write(topic, {"data": float(out[SCALAR_OUTPUTS[key]])}, ns, ns)
        if twin is not None and t_s + 1e-9 >= self._next_ss:
            self._next_ss += self.period
            self.rec.write(T.STICK_SLIP_TOPIC, with_header(stick_slip_fields(twin.indicators()), ns, self.frame_id),
                           ns, ns)

    def close(self) -> None:
        self.rec.close()


def initial_commands(twin, scene) -> dict[str, float]:
    """The setpoints a twin starts from that a replay needs as commands at t = 0: hook velocity and the
    top-drive setpoint of the scene's rig.top_drive_mode."""
    mode = scene.section("rig").top_drive_mode
    return {k: v for k, v in twin.setpoints().items()
            if k == "hook_velocity_m_s" or MODE_OF_SETPOINT.get(k) == mode}


def record_twin(scene: str | Path | Mapping, path: str | Path, duration_s: float,
                schedule: Sequence[tuple[float, Mapping[str, float]]] = (), *, frame_s: float | None = None,
                params: Mapping[str, float] | None = None, progress: bool = False) -> dict:
    """Run the twin over a scene with a setpoint schedule [(t_s, {setpoint: value}), ...] and record it.

    The initial setpoints of the scene are written at t = 0 so the bag can drive a replay on its own.
    Returns {output: array} of the frame outputs (with t_s)."""
    from drill_twin.twin import Twin

    raw, source = load_raw_scene(scene)
    for name, value in (params or {}).items():
        set_param(raw, name, value)
    sc = build_scene(raw, source)
    twin = Twin.from_scene(sc, **({} if frame_s is None else {"frame_s": float(frame_s)}))
    dt = twin.frame_s
    n = max(1, int(round(duration_s / dt)))
    sched = sorted(schedule, key=lambda r: r[0])
    writer = TwinBagWriter(path, scene_name=sc.name)
    rec: dict[str, list] = {}
    initial = initial_commands(twin, sc)
    try:
        j = 0
        for k in range(n):
            t_k = k * dt
            sp = dict(initial) if k == 0 else {}
            while j < len(sched) and sched[j][0] <= t_k + 1e-9:
                sp.update(sched[j][1])
                j += 1
            writer.write_setpoints(t_k, sp)
            out = twin.advance(dt, sp or None)
            writer.write_state((k + 1) * dt, out, twin)
            for key, val in out.items():
                rec.setdefault(key, []).append(val)
    finally:
        writer.close()
    return {k: np.asarray(v) for k, v in rec.items()}




# --- overlay plots ---------------------------------------------------------------------------------------

UNITS = {"hookload_n": ("hookload", "kN", 1e-3), "surface_torque_nm": ("surface torque", "N m", 1.0),
         "bit_rpm": ("bit speed", "rpm", 1.0), "bit_torque_nm": ("bit torque", "N m", 1.0),
         "wob_n": ("WOB", "N", 1.0), "top_drive_rpm": ("top-drive speed", "rpm", 1.0),
         "motor_current_a": ("motor current", "A", 1.0)}


def plot_replay(result: ReplayResult, path: str | Path, title: str = "", t_range: tuple | None = None) -> Path:
    """One panel per compared output (measured vs twin) plus the drive signals; PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n in result.references if n in result.outputs]
    fig, axes = plt.subplots(len(names) + 1, 1, figsize=(11, 2.2 * (len(names) + 1)), sharex=True, squeeze=False)
    axes = axes[:, 0]
    ts = result.t_s
    sel = np.ones(ts.size, bool) if t_range is None else (ts >= t_range[0]) & (ts <= t_range[1])
    ax = axes[0]
    for name, sig in result.drive.items():
        v = np.interp(ts[sel], sig.t, sig.v) if sig.kind != "cmd" else \
            np.array([hold(sig, t) if hold(sig, t) is not None else np.nan for t in ts[sel]])
        ax.plot(ts[sel], v, lw=0.8, label=f"{name} ({sig.topic})")
    ax.set_ylabel("drive")
    ax.legend(loc="upper right", fontsize=7)
    for ax, name in zip(axes[1:], names):
        label, unit, f = UNITS.get(name, (name, "", 1.0))
        ax.plot(ts[sel], result.measured[name][sel] * f, lw=0.8, color="k", label="measured")
        ax.plot(ts[sel], result.outputs[name][sel] * f, lw=0.8, color="tab:red", label="twin")
        m = result.metrics.get(name)
        if m:
            ax.set_title(f"{label}: RMSE {m['rmse'] * f:.3g} {unit}, bias {m['bias'] * f:.3g} {unit}, "
                         f"NRMSE {m['nrmse'] if m['nrmse'] is not None else float('nan'):.2f}", fontsize=8)
        ax.set_ylabel(f"{label} ({unit})")
        ax.legend(loc="upper right", fontsize=7)
    w0, w1 = result.info["window_s"]
    for ax in axes:
        ax.axvline(w0, color="0.6", lw=0.6, ls="--")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time from bag start (s)")
    fig.suptitle(title or f"replay of {Path(result.info['bag']).name} through {result.info['scene']}", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    try:
        fig.savefig(path, dpi=100)
    except OSError as exc:
        raise InputError(f"cannot write plot {path}: {exc.strerror}") from None
    finally:
        plt.close(fig)
    return path


__all__ = ["replay", "prepare", "ReplayOptions", "ReplayResult", "record_twin", "initial_commands", "TwinBagWriter",
           "plot_replay", "get_param", "set_param", "param_field", "load_raw_scene", "build_scene", "open_replay_bag"]
