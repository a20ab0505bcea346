"""Error metrics of a twin prediction against a measured series: RMSE, bias, normalised error, and for
oscillating signals the dominant period, the severity (max - min) / (2 mean) of StickSlip.msg and the
amplitude, predicted against measured. Pure numpy over arrays sampled at the same times."""
from __future__ import annotations

import math

import numpy as np

from drill_twin.errors import InputError
from drill_twin.twin.stick_slip_cycles import cycle_stats


def _finite(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def dominant_period_s(t: np.ndarray, x: np.ndarray, *, min_period_s: float | None = None,
                      max_period_s: float | None = None, pad: int = 16) -> float | None:
    """Dominant oscillation period of x(t) (uniform t) from the peak of the Hann-windowed, zero-padded
    spectrum, refined by parabolic interpolation of the log magnitude; None for a flat or too short signal.

    The band defaults to periods between 4 samples and half the record (at least two cycles)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if x.size < 8:
        return None
    dt = float(np.median(np.diff(t)))
    if not dt > 0:
        return None
    x = x - np.mean(x)
    if not np.any(np.abs(x) > 1e-12 * (1.0 + np.max(np.abs(x)))):
        return None
    x = x - np.polyval(np.polyfit(np.arange(x.size), x, 1), np.arange(x.size))  # detrend
    n = x.size
    nfft = int(2 ** math.ceil(math.log2(n * pad)))
    spec = np.abs(np.fft.rfft(x * np.hanning(n), nfft))
    freq = np.fft.rfftfreq(nfft, dt)
    lo = 1.0 / (max_period_s if max_period_s else 0.5 * n * dt)
    hi = 1.0 / (min_period_s if min_period_s else 4.0 * dt)
    band = np.flatnonzero((freq >= lo) & (freq <= hi))
    if band.size < 3:
        return None
    k = int(band[np.argmax(spec[band])])
    f = freq[k]
    if 0 < k < spec.size - 1:
        a, b, c = np.log(spec[k - 1:k + 2] + 1e-300)
        den = a - 2 * b + c
        if den < 0:
            f = freq[k] + 0.5 * (a - c) / den * (freq[1] - freq[0])
    return float(1.0 / f) if f > 0 else None


def oscillation(t: np.ndarray, x: np.ndarray, **kw) -> dict:
    """Period, severity ((max - min) / (2 |mean|), as StickSlip.msg), amplitude ((max - min) / 2), min, max,
    mean and the robust amplitude from the 1st and 99th percentiles of one signal."""
    x = np.asarray(x, float)
    mean = float(np.mean(x))
    lo, hi = float(np.min(x)), float(np.max(x))
    p1, p99 = np.percentile(x, [1.0, 99.0])
    return {
        "period_s": dominant_period_s(t, x, **kw),
        "severity": _finite((hi - lo) / (2.0 * abs(mean))) if abs(mean) > 0 else None,
        "amplitude": 0.5 * (hi - lo),
        "amplitude_p1_p99": 0.5 * float(p99 - p1),
        "mean": mean, "min": lo, "max": hi, "std": float(np.std(x)),
    }


def _rel(pred, meas):
    if pred is None or meas is None or meas == 0:
        return None
    return _finite((pred - meas) / abs(meas))


def compare(t: np.ndarray, predicted: np.ndarray, measured: np.ndarray, *, oscillating: bool = True,
            **period_kw) -> dict:
    """Metrics of `predicted` against `measured` (same times t): rmse, bias (mean predicted - measured),
    nrmse (rmse / std of measured; 1 is no better than the measured mean), mae, max_abs_error, corr;
    with `oscillating` also the period, severity and amplitude of both and their (relative) errors."""
    t = np.asarray(t, float)
    p = np.asarray(predicted, float)
    m = np.asarray(measured, float)
    if not (t.shape == p.shape == m.shape) or t.ndim != 1:
        raise InputError(f"metrics need equal 1-D arrays, got shapes {t.shape}, {p.shape}, {m.shape}")
    ok = np.isfinite(p) & np.isfinite(m)
    if ok.sum() < 2:
        raise InputError("fewer than two samples where both predicted and measured values exist")
    t, p, m = t[ok], p[ok], m[ok]
    e = p - m
    sd = float(np.std(m))
    rmse = float(np.sqrt(np.mean(e * e)))
    out = {
        "n": int(e.size),
        "t0_s": float(t[0]), "t1_s": float(t[-1]),
        "rmse": rmse,
        "bias": float(np.mean(e)),
        "nrmse": _finite(rmse / sd) if sd > 0 else None,
        "mae": float(np.mean(np.abs(e))),
        "max_abs_error": float(np.max(np.abs(e))),
        "corr": _finite(np.corrcoef(p, m)[0, 1]) if np.std(p) > 0 and sd > 0 else None,
    }
    if oscillating:
        op = oscillation(t, p, **period_kw)
        om = oscillation(t, m, **period_kw)
        out["predicted"] = op
        out["measured"] = om
        out["period_error_rel"] = _rel(op["period_s"], om["period_s"])
        out["severity_error"] = (_finite(op["severity"] - om["severity"])
                                 if op["severity"] is not None and om["severity"] is not None else None)
        out["amplitude_error_rel"] = _rel(op["amplitude"], om["amplitude"])
        out["max_error_rel"] = _rel(op["max"], om["max"])
        out["mean_error_rel"] = _rel(op["mean"], om["mean"])
        out["range_predicted"] = [op["min"], op["max"]]
        out["range_measured"] = [om["min"], om["max"]]
    return out


def stick_slip_compare(t: np.ndarray, predicted_rpm: np.ndarray, measured_rpm: np.ndarray) -> dict:
    """Stick-slip cycle statistics of predicted and measured bit speed (rpm) with the definitions of the
    twin's live indicators (twin.stick_slip_cycles.cycle_stats) and their errors: period and median peak
    relative, stick fraction in percentage points of time."""
    p = cycle_stats(t, predicted_rpm)
    m = cycle_stats(t, measured_rpm)

    def rel(k):
        a, b = _finite(p[k]), _finite(m[k])
        return _rel(a, b) if a is not None and b is not None else None

    return {"predicted": p, "measured": m, "period_error_rel": rel("period_s"),
            "peak_median_error_rel": rel("peak_rpm_median"), "peak_p95_error_rel": rel("peak_rpm_p95"),
            "stick_fraction_error_pp": _finite(100.0 * (p["stick_fraction"] - m["stick_fraction"]))}


__all__ = ["compare", "oscillation", "dominant_period_s", "stick_slip_compare"]
