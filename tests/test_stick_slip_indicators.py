"""Stick-slip indicators as drillers see them: the default 5000 m scene's bit really stops (stick fraction
> 0) and its stick-slip period, from slip onset to slip onset, sits within 5 % of the string's first
torsional period; the twin's live indicator and replay's metrics use one implementation and give the same
numbers on the same signal; the cycle statistics hold on signals with known answers."""
from pathlib import Path

import numpy as np
import pytest

from drill_twin.bag.metrics import stick_slip_compare
from drill_twin.scene import load_scene
from drill_twin.twin import Twin
from drill_twin.twin.stick_slip_cycles import STICK_ENTER_RPM, STICK_LEAVE_RPM, cycle_stats, stuck_mask

SCENE = Path(__file__).resolve().parents[1] / "config" / "scenes" / "stick_slip_vertical_5000m.yaml"


def sawtooth_stick_slip(t, period, stuck_s, peak):
    """Stuck at 0 for stuck_s, then a half-sine slip of height peak: a stick-slip cycle with known answers."""
    ph = np.mod(t, period)
    slip = period - stuck_s
    return np.where(ph < stuck_s, 0.0, peak * np.sin(np.pi * (ph - stuck_s) / slip))


def test_cycle_statistics_on_a_known_signal():
    t = np.arange(0.0, 30.0, 0.001)
    peaks = 100.0 + 10.0 * np.floor(t / 3.0)  # each cycle's own peak: 100, 110, ..., 190
    rpm = sawtooth_stick_slip(t, 3.0, 1.0, 1.0) * peaks
    rng = np.random.default_rng(1)
    noisy = rpm + np.where(rpm == 0.0, rng.uniform(-1.4, 1.4, t.size), 0.0)  # test-rig-like sensor noise
    c = cycle_stats(t, noisy)
    assert c["cycle_basis"] == "stick"
    assert c["period_s"] == pytest.approx(3.0, abs=2e-3)
    assert c["cycles"] == 9
    # stuck: 1 s per cycle plus the time the slip takes to climb above 3 rpm and fall below 1 rpm
    extra = (np.arcsin(STICK_LEAVE_RPM / 100) + np.arcsin(STICK_ENTER_RPM / 100)) / np.pi * 2.0
    assert c["stick_fraction"] == pytest.approx((1.0 + extra) / 3.0, abs=0.02)
    # onsets at 1, 4, ..., 28 s; each cycle holds its onset's slip: peaks 100 ... 180 -> median 140
    assert c["peak_rpm_median"] == pytest.approx(140.0, rel=1e-3)
    assert c["peak_rpm_p95"] == pytest.approx(np.percentile(np.arange(100, 190, 10), 95), rel=1e-3)
    assert c["trough_rpm_median"] == pytest.approx(0.0, abs=1.5)


def test_hysteresis_keeps_a_noisy_stuck_spell_in_one_piece():
    x = np.array([50, 0.5, 1.5, 2.9, 0.2, 2.5, 3.5, 50, 0.9, 60])
    assert stuck_mask(x).tolist() == [False, True, True, True, True, True, False, False, True, False]


@pytest.mark.slow
def test_default_scene_really_sticks_with_period_of_the_first_torsional_mode():
    """60 s of the default scene (as a new user runs it). First torsional period of the string with its BHA:
    7.44 s (README); the stick-slip period from cycles within 5 % of it, the bit at rest (0 rpm) for a real
    share of each cycle, and the live indicator equal to the replay metric on the same window."""
    twin = Twin.from_scene(load_scene(SCENE))
    rec = twin.run(60.0)
    ind = twin.indicators()
    assert twin.period_estimate_s == pytest.approx(7.44, abs=0.01)
    assert ind.stick_fraction > 0.2
    assert ind.state == "full_stick"
    assert ind.period_s == pytest.approx(twin.period_estimate_s, rel=0.05)
    t = rec["t_s"]
    win = t >= t[-1] - ind.window_s - 1e-9
    stuck = np.abs(rec["bit_rpm"][win]) < STICK_ENTER_RPM
    # stopped, not creeping: all but the breakaway and capture ramps (a few frames a cycle) at rest
    assert np.mean(np.abs(rec["bit_rpm"][win][stuck]) < 1e-3) > 0.95
    same = stick_slip_compare(t[win], rec["bit_rpm"][win], rec["bit_rpm"][win])["predicted"]
    assert same["stick_fraction"] == ind.stick_fraction
    assert same["period_s"] == ind.period_s
    assert same["peak_rpm_median"] == ind.peak_rpm_median and same["trough_rpm_p95"] == ind.trough_rpm_p95
