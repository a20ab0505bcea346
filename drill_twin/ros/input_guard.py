"""Setpoint guard between the command topics and the twin: rejects NaN, infinity and out-of-limit values,
handles setpoints that stop arriving (hold the last value, or ramp to a safe value), and counts it all.

Pure Python, no DDS: the node calls `offer(channel, value, now_s)` from its subscription callbacks and
`frame_setpoints(now_s)` once per frame. Times are seconds on any monotonic clock the caller picks.

Channels: `hook_velocity` (m/s, + down), `motor_voltage` (V) and `rpm` (rev/min). The last two both
command the top drive (voltage mode or speed-controller mode), so only the most recently commanded one
is in effect ("active"); the other one neither times out nor ramps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

CHANNELS = ("hook_velocity", "motor_voltage", "rpm")
DRIVE_CHANNELS = ("motor_voltage", "rpm")
TIMEOUT_ACTIONS = ("hold_last", "ramp_to_safe")
LIMIT_ACTIONS = ("reject", "clamp")
REJECT_REASONS = ("nan", "inf", "out_of_limits")


@dataclass
class Channel:
    name: str
    lo: float
    hi: float
    safe: float
    value: float | None = None      # value in effect (None: never commanded, the scene's setpoint holds)
    received: float | None = None   # last accepted value as received
    t_rx: float | None = None       # when it was accepted
    stale: bool = False
    ramp_from: float | None = None  # ramp_to_safe: value and time where the ramp started
    ramp_t0: float = 0.0
    pending: bool = False           # a new value to hand to the twin at the next frame
    accepted: int = 0
    clamped: int = 0
    timeouts: int = 0
    rejected: dict = field(default_factory=lambda: {r: 0 for r in REJECT_REASONS})
    last_rejected: float | None = None

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())


class InputGuard:
    """Validate and time-out setpoints.

    limits: {channel: (lo, hi)} inclusive; safe: {channel: value} for ramp_to_safe; timeout_s <= 0 turns
    timeouts off. limit_action 'reject' drops an out-of-limit value (the last good one stays), 'clamp'
    applies the nearest limit; NaN and infinity are always rejected.
    """

    def __init__(self, limits: dict, *, timeout_s: float = 1.0, timeout_action: str = "hold_last",
                 safe: dict | None = None, ramp_time_s: float = 5.0, limit_action: str = "reject"):
        if timeout_action not in TIMEOUT_ACTIONS:
            raise ValueError(f"timeout action {timeout_action!r} is not one of {', '.join(TIMEOUT_ACTIONS)}")
        if limit_action not in LIMIT_ACTIONS:
            raise ValueError(f"limit action {limit_action!r} is not one of {', '.join(LIMIT_ACTIONS)}")
        if not ramp_time_s >= 0:
            raise ValueError(f"ramp time must be >= 0 s, got {ramp_time_s!r}")
        safe = safe or {}
        self.channels: dict[str, Channel] = {}
        for name in CHANNELS:
            lo, hi = (float(v) for v in limits.get(name, (-math.inf, math.inf)))
            if not lo <= hi:
                raise ValueError(f"limits of {name}: lower {lo} above upper {hi}")
            s = float(safe.get(name, 0.0))
            self.channels[name] = Channel(name, lo, hi, min(max(s, lo), hi))
        self.timeout_s = float(timeout_s)
        self.timeout_action = timeout_action
        self.ramp_time_s = float(ramp_time_s)
        self.limit_action = limit_action
        self.active_drive: str | None = None
        self.events = 0   # bumped on every rejection, clamp and timeout: the node reports WARN promptly

    # -- input -----------------------------------------------------------------------------------------
    def check(self, name: str, value: float) -> str:
        """What `offer` would answer for this value, without taking or counting it (pure; safe to call
        from another thread, e.g. the OPC UA endpoint answering a client write)."""
        ch = self.channels[name]
        try:
            v = float(value)
        except (TypeError, ValueError):
            v = math.nan
        if math.isnan(v) or math.isinf(v):
            return "nan" if math.isnan(v) else "inf"
        if not ch.lo <= v <= ch.hi:
            return "out_of_limits" if self.limit_action == "reject" else "clamped"
        return "accepted"

    def offer(self, name: str, value: float, now_s: float) -> str:
        """One received setpoint: 'accepted', 'clamped', or the reject reason ('nan', 'inf', 'out_of_limits')."""
        ch = self.channels[name]
        verdict = self.check(name, value)
        v = float(value) if verdict in ("accepted", "clamped") else None
        if verdict in REJECT_REASONS:
            try:
                ch.last_rejected = float(value)
            except (TypeError, ValueError):
                ch.last_rejected = math.nan
            ch.rejected[verdict] += 1
            self.events += 1
            return verdict
        result = "accepted"
        if verdict == "clamped":
            v = min(max(v, ch.lo), ch.hi)
            ch.clamped += 1
            self.events += 1
            result = "clamped"
        ch.accepted += 1
        ch.value = ch.received = v
        ch.t_rx = now_s
        ch.stale = False
        ch.ramp_from = None
        ch.pending = True
        if name in DRIVE_CHANNELS:
            self.active_drive = name
            for other in DRIVE_CHANNELS:   # the other drive command is out of effect now
                if other != name:
                    self.channels[other].pending = False
                    self.channels[other].ramp_from = None
        return result

    # -- per frame -------------------------------------------------------------------------------------
    def _in_effect(self, ch: Channel) -> bool:
        return ch.t_rx is not None and (ch.name not in DRIVE_CHANNELS or ch.name == self.active_drive)

    def update(self, now_s: float) -> None:
        """Mark channels stale whose last value is older than the timeout; advance safe ramps."""
        for ch in self.channels.values():
            if not self._in_effect(ch):
                continue
            if self.timeout_s > 0 and not ch.stale and now_s - ch.t_rx > self.timeout_s:
                ch.stale = True
                ch.timeouts += 1
                self.events += 1
                if self.timeout_action == "ramp_to_safe":
                    ch.ramp_from, ch.ramp_t0 = ch.value, now_s
            if ch.stale and ch.ramp_from is not None:
                frac = 1.0 if self.ramp_time_s <= 0 else min(1.0, (now_s - ch.ramp_t0) / self.ramp_time_s)
                v = ch.ramp_from + (ch.safe - ch.ramp_from) * frac
                if v != ch.value:
                    ch.value = v
                    ch.pending = True
                if frac >= 1.0:
                    ch.ramp_from = None

    def frame_setpoints(self, now_s: float) -> dict:
        """{channel: value} to apply at this frame: only values that changed since the previous frame
        (new commands and ramp steps), the active drive channel only."""
        self.update(now_s)
        out = {}
        for ch in self.channels.values():
            if ch.pending and self._in_effect(ch):
                out[ch.name] = ch.value
            ch.pending = False
        return out

    # -- reporting -------------------------------------------------------------------------------------
    def age_s(self, name: str, now_s: float) -> float | None:
        ch = self.channels[name]
        return None if ch.t_rx is None else now_s - ch.t_rx

    def values_in_effect(self) -> dict:
        """{channel: value} of every commanded channel in effect (to re-apply after a state restore)."""
        return {ch.name: ch.value for ch in self.channels.values() if ch.value is not None and self._in_effect(ch)}

    def any_stale(self) -> bool:
        return any(ch.stale and self._in_effect(ch) for ch in self.channels.values())

    def totals(self) -> dict:
        return {
            "accepted": sum(c.accepted for c in self.channels.values()),
            "rejected": sum(c.rejected_total for c in self.channels.values()),
            "clamped": sum(c.clamped for c in self.channels.values()),
            "timeouts": sum(c.timeouts for c in self.channels.values()),
            **{f"rejected_{r}": sum(c.rejected[r] for c in self.channels.values()) for r in REJECT_REASONS},
        }

    def status(self, now_s: float) -> dict:
        """Per channel: value in effect, age, stale, active, counters."""
        out = {}
        for ch in self.channels.values():
            out[ch.name] = {
                "value": ch.value, "age_s": self.age_s(ch.name, now_s), "stale": ch.stale and self._in_effect(ch),
                "active": self._in_effect(ch), "accepted": ch.accepted, "clamped": ch.clamped,
                "timeouts": ch.timeouts, "rejected": dict(ch.rejected), "last_rejected": ch.last_rejected,
                "limits": (ch.lo, ch.hi),
            }
        return out
