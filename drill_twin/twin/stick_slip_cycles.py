"""Stick-slip as drillers see it, from a bit-speed series: when the bit is stuck, the cycles from slip onset
to slip onset, and per-cycle peak and trough statistics. One implementation for the twin's live indicators
(twin.indicators.StickSlipMonitor) and the replay metrics (bag.metrics), so both give the same numbers on
the same signal.

Definitions (bit speed in rpm, as drillers read it):
- Stuck: the bit is physically stopped. Hysteresis: it becomes stuck when |rpm| falls below
  STICK_ENTER_RPM (1 rpm) and counts as stuck until |rpm| rises above STICK_LEAVE_RPM (3 rpm), so sensor
  noise around zero (about +-1.5 rpm on the test rig) does not split a stuck spell.
- Stick fraction: the share of samples (time, for even sampling) that are stuck.
- Slip onset: the end of a stuck spell, timed where |rpm| crosses STICK_LEAVE_RPM (linear interpolation).
  Where the bit never sticks in the record, a cycle starts where the speed rises through its mean after
  having been below mean - h (h = max(5 % of |mean|, 0.5 rpm)): the oscillation's own cycle, still from
  the time series and not from a spectral peak that a long stall can take over.
- Cycle: slip onset to the next slip onset; period = median cycle duration.
- Per cycle: peak = max rpm, trough = min rpm over the cycle; statistics: median and 95th percentile of
  the per-cycle values, next to the single-sample max and min.
"""
from __future__ import annotations

import math

import numpy as np

STICK_ENTER_RPM = 1.0
STICK_LEAVE_RPM = 3.0


def stuck_mask(rpm: np.ndarray, enter_rpm: float = STICK_ENTER_RPM, leave_rpm: float = STICK_LEAVE_RPM) -> np.ndarray:
    """True where the bit is stuck (hysteresis: enters below enter_rpm, leaves above leave_rpm)."""
    a = np.abs(np.asarray(rpm, float))
    out = np.zeros(a.size, bool)
    stuck = False
    for k in range(a.size):
        if stuck:
            stuck = a[k] <= leave_rpm
        else:
            stuck = a[k] < enter_rpm
        out[k] = stuck
    return out


def _crossing(t, x, k, level):
    """Time where x crosses `level` between samples k-1 and k (linear)."""
    x0, x1 = x[k - 1], x[k]
    if x1 == x0:
        return float(t[k])
    f = (level - x0) / (x1 - x0)
    return float(t[k - 1] + min(max(f, 0.0), 1.0) * (t[k] - t[k - 1]))


def slip_onsets(t: np.ndarray, rpm: np.ndarray, stuck: np.ndarray | None = None) -> tuple[np.ndarray, str]:
    """(onset times, basis): ends of stuck spells ('stick'), or mean up-crossings with hysteresis when
    the bit never sticks ('mean_crossing')."""
    t = np.asarray(t, float)
    x = np.asarray(rpm, float)
    stuck = stuck_mask(x) if stuck is None else stuck
    if stuck.any():
        ends = np.flatnonzero(stuck[:-1] & ~stuck[1:]) + 1
        a = np.abs(x)
        return np.array([_crossing(t, a, k, STICK_LEAVE_RPM) for k in ends]), "stick"
    if x.size < 4:
        return np.array([]), "mean_crossing"
    mean = float(np.mean(x))
    h = max(0.05 * abs(mean), 0.5)
    out = []
    armed = False
    for k in range(1, x.size):
        if x[k] < mean - h:
            armed = True
        elif armed and x[k] >= mean and x[k - 1] < mean:
            out.append(_crossing(t, x, k, mean))
            armed = False
    return np.array(out), "mean_crossing"


def _pct(v, q):
    return float(np.percentile(v, q)) if len(v) else math.nan


def cycle_stats(t: np.ndarray, rpm: np.ndarray) -> dict:
    """Stick fraction, cycles, period and per-cycle peak/trough statistics of a bit-speed series (rpm)."""
    t = np.asarray(t, float)
    x = np.asarray(rpm, float)
    nan = math.nan
    if x.size == 0:
        return {"stick_fraction": nan, "cycles": 0, "period_s": nan, "cycle_basis": "none",
                "peak_rpm_median": nan, "peak_rpm_p95": nan, "trough_rpm_median": nan, "trough_rpm_p95": nan,
                "max_rpm": nan, "min_rpm": nan, "stick_enter_rpm": STICK_ENTER_RPM,
                "stick_leave_rpm": STICK_LEAVE_RPM}
    stuck = stuck_mask(x)
    onsets, basis = slip_onsets(t, x, stuck)
    peaks, troughs = [], []
    for a, b in zip(onsets[:-1], onsets[1:]):
        sel = (t >= a) & (t < b)
        if sel.any():
            peaks.append(float(x[sel].max()))
            troughs.append(float(x[sel].min()))
    durations = np.diff(onsets)
    return {
        "stick_fraction": float(np.mean(stuck)),
        "cycles": int(durations.size),
        "period_s": float(np.median(durations)) if durations.size else nan,
        "cycle_basis": basis,
        "peak_rpm_median": _pct(peaks, 50), "peak_rpm_p95": _pct(peaks, 95),
        "trough_rpm_median": _pct(troughs, 50), "trough_rpm_p95": _pct(troughs, 95),
        "max_rpm": float(x.max()), "min_rpm": float(x.min()),
        "stick_enter_rpm": STICK_ENTER_RPM, "stick_leave_rpm": STICK_LEAVE_RPM,
    }


__all__ = ["STICK_ENTER_RPM", "STICK_LEAVE_RPM", "stuck_mask", "slip_onsets", "cycle_stats"]
