"""Fixed-period pacing: deadlines on a monotonic clock, one twin frame per tick, and the numbers that say
whether the loop keeps up (real-time factor, load, lateness percentiles, overruns).

Pure Python (no DDS, no sleeping of its own): the caller asks `time_to_deadline_s()`, waits that long
however it likes (the ROS node spins its executor meanwhile, so setpoints arrive while it waits), then
brackets the frame with `begin_tick()` / `end_tick()`. When a tick starts late by whole periods the loop
never queues them: `fall_behind` drops the missed periods (simulation time falls behind wall time, as an
rcl timer skips), `merge_frames` advances up to `max_merge_frames` periods in one frame so simulation time
keeps up with the wall clock (fewer, longer frames) and drops only what lies beyond that.
"""
from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass

import numpy as np

POLICIES = ("fall_behind", "merge_frames")

# whole-run lateness histogram: 0.1 ms bins up to 100 ms, one overflow bin (bounded memory for any run)
HIST_BIN_S = 1e-4
HIST_BINS = 1000


@dataclass(frozen=True)
class Tick:
    """What one tick has to do: advance `periods` periods (dt_s in total) of simulation time."""

    index: int
    periods: int
    dt_s: float
    lateness_s: float     # start of the tick after its scheduled deadline (0 when not real time)
    skipped: int          # periods dropped before this tick (never simulated)


class Pacer:
    """Deadline scheduler and statistics for a fixed-period loop.

    `clock_ns` is any monotonic nanosecond clock (time.monotonic_ns; the ROS clock under use_sim_time).
    With real_time False there are no deadlines: every call is due at once (as fast as possible) and the
    real-time factor says how much faster than real time the loop runs.
    """

    def __init__(self, period_s: float, *, real_time: bool = True, policy: str = "fall_behind",
                 max_merge_frames: int = 5, warmup_s: float = 2.0, window: int = 6000, clock_ns=time.monotonic_ns):
        if not (period_s > 0 and math.isfinite(period_s)):
            raise ValueError(f"period must be a positive number of seconds, got {period_s!r}")
        if policy not in POLICIES:
            raise ValueError(f"overrun policy {policy!r} is not one of {', '.join(POLICIES)}")
        if max_merge_frames < 1:
            raise ValueError("max_merge_frames must be at least 1")
        self.period_ns = int(round(period_s * 1e9))
        self.period_s = self.period_ns * 1e-9
        self.real_time = real_time
        self.policy = policy
        self.max_merge_frames = int(max_merge_frames)
        self.warmup_ns = int(warmup_s * 1e9)
        self.clock_ns = clock_ns
        self._lateness = deque(maxlen=window)   # recent ticks only: bounded
        self._work = deque(maxlen=window)
        self._hist = np.zeros(HIST_BINS + 1, dtype=np.int64)
        self.started = False
        self.reset_counters()

    # -- schedule --------------------------------------------------------------------------------------
    def reset_counters(self) -> None:
        self.ticks = 0
        self.sim_advanced_ns = 0
        self.busy_ns = 0
        self.overruns = 0
        self.overruns_after_warmup = 0
        self.skipped_periods = 0
        self.merged_periods = 0
        self.max_lateness_s = 0.0
        self.max_work_s = 0.0
        self._lateness.clear()
        self._work.clear()
        self._hist[:] = 0
        self._window_mark = None
        self._warm_mark = None

    def start(self, now_ns: int | None = None) -> None:
        """First deadline one period from now (the first frame covers [0, period])."""
        now = self.clock_ns() if now_ns is None else int(now_ns)
        self.t_start_ns = now
        self.deadline_ns = now + self.period_ns
        self.started = True
        self._tick_start = None
        self._window_mark = (now, 0, 0, 0, 0, 0)

    def time_to_deadline_s(self, now_ns: int | None = None) -> float:
        """Seconds until the next tick is due (<= 0: due now)."""
        if not self.started:
            self.start(now_ns)
        if not self.real_time:
            return 0.0
        now = self.clock_ns() if now_ns is None else int(now_ns)
        return (self.deadline_ns - now) * 1e-9

    def begin_tick(self, now_ns: int | None = None) -> Tick:
        """Start the due tick: how many periods it advances and how late it starts."""
        if not self.started:
            self.start(now_ns)
        now = self.clock_ns() if now_ns is None else int(now_ns)
        self._tick_start = now
        if not self.real_time:
            self._current = Tick(self.ticks, 1, self.period_s, 0.0, 0)
            return self._current
        late_ns = max(now - self.deadline_ns, 0)
        missed = late_ns // self.period_ns          # whole periods whose deadline also passed
        periods = 1
        if self.policy == "merge_frames":
            periods = int(min(1 + missed, self.max_merge_frames))
        skipped = int(1 + missed - periods)
        self.deadline_ns += missed * self.period_ns   # this tick is for the latest passed deadline
        self.skipped_periods += skipped
        self.merged_periods += periods - 1
        late_s = late_ns * 1e-9
        self._lateness.append(late_s)
        self._hist[min(int(late_s / HIST_BIN_S), HIST_BINS)] += 1
        self.max_lateness_s = max(self.max_lateness_s, late_s)
        self._current = Tick(self.ticks, periods, periods * self.period_s, late_s, skipped)
        return self._current

    def end_tick(self, now_ns: int | None = None) -> bool:
        """Finish the tick; True when its work ran past the next deadline (a frame overrun)."""
        now = self.clock_ns() if now_ns is None else int(now_ns)
        work = max(now - self._tick_start, 0)
        self.busy_ns += work
        self._work.append(work * 1e-9)
        self.max_work_s = max(self.max_work_s, work * 1e-9)
        self.sim_advanced_ns += self._current.periods * self.period_ns
        self.ticks += 1
        if self._warm_mark is None and now - self.t_start_ns >= self.warmup_ns:
            self._warm_mark = (now, self.sim_advanced_ns, self.busy_ns)
        overrun = False
        if self.real_time:
            self.deadline_ns += self.period_ns
            overrun = now > self.deadline_ns
            if overrun:
                self.overruns += 1
                if now - self.t_start_ns > self.warmup_ns:
                    self.overruns_after_warmup += 1
        return overrun

    # -- statistics ------------------------------------------------------------------------------------
    def elapsed_s(self, now_ns: int | None = None) -> float:
        if not self.started:
            return 0.0
        now = self.clock_ns() if now_ns is None else int(now_ns)
        return (now - self.t_start_ns) * 1e-9

    def summary(self, now_ns: int | None = None) -> dict:
        """Whole-run numbers (and RTF, load after warm-up): RTF = simulated / elapsed time, load = busy /
        elapsed time, lateness
        percentiles (0.1 ms resolution) from the run histogram, overruns, merged and skipped periods."""
        now = self.clock_ns() if now_ns is None else int(now_ns)
        elapsed = self.elapsed_s(now)
        pct = self.histogram_percentiles((50, 90, 99, 99.9))
        rtf_w = load_w = float("nan")
        if self._warm_mark is not None and now > self._warm_mark[0]:
            t_w, sim_w, busy_w = self._warm_mark
            rtf_w = (self.sim_advanced_ns - sim_w) / (now - t_w)
            load_w = (self.busy_ns - busy_w) / (now - t_w)
        return {
            "ticks": self.ticks, "period_s": self.period_s, "policy": self.policy, "real_time": self.real_time,
            "elapsed_s": elapsed, "sim_time_s": self.sim_advanced_ns * 1e-9,
            "rtf": self.sim_advanced_ns * 1e-9 / elapsed if elapsed > 0 else float("nan"),
            "load": self.busy_ns * 1e-9 / elapsed if elapsed > 0 else float("nan"),
            "rtf_after_warmup": rtf_w, "load_after_warmup": load_w,
            "lateness_p50_s": pct[0], "lateness_p90_s": pct[1], "lateness_p99_s": pct[2],
            "lateness_p999_s": pct[3], "lateness_max_s": self.max_lateness_s,
            "work_max_s": self.max_work_s,
            "overruns": self.overruns, "overruns_after_warmup": self.overruns_after_warmup,
            "skipped_periods": self.skipped_periods, "merged_periods": self.merged_periods,
        }

    def histogram_percentiles(self, qs) -> list[float]:
        """Percentiles of the whole-run lateness (upper bin edge; inf when in the overflow bin)."""
        total = int(self._hist.sum())
        if total == 0 or not self.real_time:
            return [float("nan")] * len(qs)
        cum = np.cumsum(self._hist)
        out = []
        for q in qs:
            k = int(np.searchsorted(cum, math.ceil(q / 100.0 * total)))
            out.append(float("inf") if k >= HIST_BINS else (k + 1) * HIST_BIN_S)
        return out

    def recent(self) -> dict:
        """Percentiles over the recent window of ticks (the last `window` ticks)."""
        lat = np.fromiter(self._lateness, float) if self._lateness else np.array([np.nan])
        work = np.fromiter(self._work, float) if self._work else np.array([np.nan])
        p = np.percentile(lat, [50, 99]) if self.real_time else [np.nan, np.nan]
        return {"lateness_p50_s": float(p[0]), "lateness_p99_s": float(p[1]),
                "work_p50_s": float(np.percentile(work, 50)), "work_p99_s": float(np.percentile(work, 99))}

    def window_rates(self, now_ns: int | None = None) -> dict:
        """RTF, load and counter increments since the previous call (for periodic diagnostics)."""
        now = self.clock_ns() if now_ns is None else int(now_ns)
        if self._window_mark is None:
            self._window_mark = (now, 0, 0, 0, 0, 0)
        t0, sim0, busy0, over0, skip0, merge0 = self._window_mark
        self._window_mark = (now, self.sim_advanced_ns, self.busy_ns, self.overruns, self.skipped_periods,
                             self.merged_periods)
        wall = (now - t0) * 1e-9
        return {
            "rtf": (self.sim_advanced_ns - sim0) * 1e-9 / wall if wall > 0 else float("nan"),
            "load": (self.busy_ns - busy0) * 1e-9 / wall if wall > 0 else float("nan"),
            "overruns": self.overruns - over0, "skipped_periods": self.skipped_periods - skip0,
            "merged_periods": self.merged_periods - merge0, "wall_s": wall,
        }

    def lateness_samples(self) -> list[float]:
        """The recent-window lateness samples, seconds (for plots)."""
        return list(self._lateness)

    def work_samples(self) -> list[float]:
        return list(self._work)
