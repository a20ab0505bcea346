"""Replay metrics against signals whose period, amplitude, severity and errors are known in closed form."""
from __future__ import annotations

import numpy as np
import pytest

from drill_twin.bag.metrics import compare, dominant_period_s, oscillation
from drill_twin.errors import InputError


@pytest.mark.parametrize("period", [0.37, 1.0, 6.5])
def test_period_of_a_sine_and_of_a_sawtooth(period):
    t = np.arange(0, 20 * period, period / 97.3)
    assert dominant_period_s(t, 3 + np.sin(2 * np.pi * t / period + 0.4)) == pytest.approx(period, rel=2e-3)
    saw = (t / period) % 1.0  # stick-slip-like relaxation wave: same fundamental
    assert dominant_period_s(t, saw) == pytest.approx(period, rel=3e-3)


def test_period_none_for_flat_or_short_signals():
    t = np.linspace(0, 1, 200)
    assert dominant_period_s(t, np.full_like(t, 5.0)) is None
    assert dominant_period_s(t[:5], np.sin(t[:5])) is None


def test_severity_and_amplitude_closed_form():
    t = np.linspace(0, 10, 10001)
    x = 80 + 60 * np.sin(2 * np.pi * t)  # StickSlip.msg severity = (max - min) / (2 mean) = 60/80
    o = oscillation(t, x)
    assert o["severity"] == pytest.approx(0.75, rel=1e-6)
    assert o["amplitude"] == pytest.approx(60.0, rel=1e-6)
    assert o["mean"] == pytest.approx(80.0, abs=1e-3)


def test_rmse_bias_nrmse_and_relative_errors():
    t = np.linspace(0, 10, 5001)
    meas = 100 + 50 * np.sin(2 * np.pi * t / 0.5)
    pred = 2.0 + 100 + 55 * np.sin(2 * np.pi * t / 0.55)  # +2 bias, +10 % amplitude, +10 % period
    m = compare(t, pred, meas)
    e = pred - meas
    assert m["rmse"] == pytest.approx(np.sqrt(np.mean(e**2)))
    assert m["bias"] == pytest.approx(np.mean(e))
    assert m["nrmse"] == pytest.approx(m["rmse"] / np.std(meas))
    assert m["period_error_rel"] == pytest.approx(0.1, abs=3e-3)
    assert m["amplitude_error_rel"] == pytest.approx(0.1, rel=1e-3)
    assert m["max_error_rel"] == pytest.approx((157.0 - 150.0) / 150.0, rel=1e-3)
    same = compare(t, meas, meas)
    assert same["rmse"] == 0 and same["period_error_rel"] == 0 and same["corr"] == pytest.approx(1.0)


def test_compare_rejects_mismatched_or_empty_input():
    with pytest.raises(InputError):
        compare(np.arange(3.0), np.arange(3.0), np.arange(4.0))
    with pytest.raises(InputError):
        compare(np.arange(3.0), np.full(3, np.nan), np.arange(3.0))


def test_drive_filters_remove_spikes_and_keep_the_signal():
    from drill_twin.bag.replay import despike, lowpass

    t = np.arange(0, 4, 1e-3)
    x = 80 + 40 * np.sin(2 * np.pi * 2.7 * t)
    spiky = x.copy()
    spiky[[500, 1700, 2900]] = -200.0  # isolated sensor spikes
    clean = despike(t, spiky, 0.011)
    np.testing.assert_allclose(clean, x, atol=1.0)  # a spike takes the running median (one sample of slope)
    np.testing.assert_array_equal(despike(t, x, 0.011), x)  # nothing replaced without spikes
    lp = lowpass(t, x + 20 * np.sin(2 * np.pi * 100 * t), 10.0)  # 100 Hz removed, 2.7 Hz kept, no lag
    np.testing.assert_allclose(lp[200:-200], x[200:-200], atol=0.5)
