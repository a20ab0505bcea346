"""Pacing of the node's loop (drill_twin.ros.pacing) on a scripted clock: deadlines one period apart,
lateness measured from the deadline, overruns counted, late ticks dropped (fall_behind) or merged
(merge_frames) and never queued, RTF and load from simulated, busy and elapsed time."""
import math

import pytest

from drill_twin.ros.pacing import HIST_BIN_S, Pacer

MS = 1_000_000


class FakeClock:
    def __init__(self):
        self.ns = 1_000 * MS

    def __call__(self):
        return self.ns


def run_ticks(pacer, clock, work_ns, n, late_ns=0):
    """Wait to each deadline (+ late_ns), then 'work' for work_ns(k); returns the ticks."""
    ticks = []
    for k in range(n):
        wait = pacer.time_to_deadline_s()
        if wait > 0:
            clock.ns += int(round(wait * 1e9)) + late_ns
        ticks.append(pacer.begin_tick())
        clock.ns += work_ns(k)
        pacer.end_tick()
    return ticks


def test_on_time_loop_has_rtf_one_and_load_of_the_work():
    clock = FakeClock()
    p = Pacer(0.01, clock_ns=clock)
    p.start()
    assert p.time_to_deadline_s() == pytest.approx(0.01)
    ticks = run_ticks(p, clock, lambda k: 2 * MS, 100, late_ns=300_000)
    assert all(t.periods == 1 and t.skipped == 0 for t in ticks)
    assert all(t.lateness_s == pytest.approx(3e-4) for t in ticks)
    s = p.summary()
    # 100 frames of 10 ms in 100 x 10 ms + the last tick's 0.3 ms lateness and 2 ms work
    assert s["sim_time_s"] == pytest.approx(1.0)
    assert s["rtf"] == pytest.approx(1.0 / (1.0 + 0.0023), rel=1e-9)
    assert s["load"] == pytest.approx(0.2 / 1.0023, rel=1e-9)
    assert s["overruns"] == 0 and s["skipped_periods"] == 0
    # histogram percentiles: upper edge of the 0.1 ms bin holding 0.3 ms
    assert s["lateness_p99_s"] == pytest.approx(4 * HIST_BIN_S)
    assert s["lateness_max_s"] == pytest.approx(3e-4)


def test_fall_behind_drops_missed_periods_and_counts_overruns():
    clock = FakeClock()
    p = Pacer(0.01, policy="fall_behind", warmup_s=0.0, clock_ns=clock)
    p.start()
    # tick 3 works 35 ms: it overruns and the next tick starts 25 ms after its deadline
    ticks = run_ticks(p, clock, lambda k: 35 * MS if k == 3 else 1 * MS, 10)
    t4 = ticks[4]
    assert t4.lateness_s == pytest.approx(0.025)
    assert t4.skipped == 2 and t4.periods == 1          # two whole periods passed: dropped, not queued
    assert all(t.periods == 1 for t in ticks)
    s = p.summary()
    assert s["overruns"] == 1 and s["overruns_after_warmup"] == 1 and s["skipped_periods"] == 2
    assert s["sim_time_s"] == pytest.approx(0.10)      # 10 frames of 10 ms ...
    assert s["rtf"] < 0.85                              # ... in 12 periods: simulation fell behind
    # back on the grid: the tick after the late one is on time again
    assert ticks[5].lateness_s == 0.0


def test_merge_frames_keeps_simulation_time_with_the_wall_clock():
    clock = FakeClock()
    p = Pacer(0.01, policy="merge_frames", max_merge_frames=3, clock_ns=clock)
    p.start()
    ticks = run_ticks(p, clock, lambda k: 35 * MS if k == 3 else 1 * MS, 10)
    t4 = ticks[4]
    assert t4.periods == 3 and t4.skipped == 0 and t4.dt_s == pytest.approx(0.03)
    s = p.summary()
    assert s["merged_periods"] == 2 and s["skipped_periods"] == 0
    assert s["sim_time_s"] == pytest.approx(0.12)      # every period simulated
    assert s["rtf"] == pytest.approx(1.0, abs=0.02)
    # a stall longer than max_merge_frames: the rest is dropped
    p2 = Pacer(0.01, policy="merge_frames", max_merge_frames=3, clock_ns=clock)
    p2.start()
    ticks = run_ticks(p2, clock, lambda k: 100 * MS if k == 0 else 1 * MS, 3)
    assert ticks[1].periods == 3 and ticks[1].skipped == 7


def test_as_fast_as_possible_never_waits():
    clock = FakeClock()
    p = Pacer(0.01, real_time=False, clock_ns=clock)
    ticks = run_ticks(p, clock, lambda k: 1 * MS, 50)
    assert p.time_to_deadline_s() == 0.0
    assert all(t.periods == 1 and t.lateness_s == 0.0 for t in ticks)
    s = p.summary()
    assert s["rtf"] == pytest.approx(10.0)              # 10 ms simulated per 1 ms of work
    assert math.isnan(s["lateness_p99_s"]) and s["overruns"] == 0


def test_statistics_memory_is_bounded_and_windows_reset():
    clock = FakeClock()
    p = Pacer(0.001, window=100, clock_ns=clock)
    p.start()
    run_ticks(p, clock, lambda k: 100_000, 5000)
    assert len(p.lateness_samples()) == 100 and len(p.work_samples()) == 100
    w = p.window_rates()
    assert w["rtf"] == pytest.approx(1.0, abs=1e-3) and w["load"] == pytest.approx(0.1, abs=1e-3)
    run_ticks(p, clock, lambda k: 500_000, 100)
    w = p.window_rates()                                  # only the last 100 ticks
    assert w["load"] == pytest.approx(0.5, abs=1e-2)


def test_bad_arguments():
    with pytest.raises(ValueError):
        Pacer(0.0)
    with pytest.raises(ValueError):
        Pacer(0.01, policy="queue")
    with pytest.raises(ValueError):
        Pacer(0.01, max_merge_frames=0)
