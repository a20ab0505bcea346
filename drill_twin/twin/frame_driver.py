"""The one frame loop of the twin: schedule -> advance -> record. `Twin.run`, `drill-twin simulate`,
`bag.twin_bag.record_twin` and `bag.replay.replay` all step the twin through `run_frames`; they differ only
in where the setpoints come from (a schedule callback) and what they do with each frame (a frame callback).
"""
from __future__ import annotations

import time
from typing import Callable, Mapping

import numpy as np

Schedule = Callable[[int, float], Mapping[str, float] | None]  # (frame index, twin time at its start)
FrameHook = Callable[[int, dict], None]  # (frame index, outputs at its end)


def schedule_from_rows(rows, initial: Mapping[str, float] | None = None) -> Schedule:
    """A schedule from [(t_s, {setpoint: value}), ...] (sorted here): each row applies at the first frame
    starting at or after its time; `initial` is merged into the first frame's setpoints."""
    rows = sorted(rows, key=lambda r: r[0])
    state = {"j": 0}

    def at(k: int, t: float):
        sp = dict(initial or {}) if k == 0 else {}
        while state["j"] < len(rows) and rows[state["j"]][0] <= t + 1e-9:
            sp.update(rows[state["j"]][1])
            state["j"] += 1
        return sp

    return at


def run_frames(twin, n_frames: int, schedule: Schedule | None = None, *, dt: float | None = None,
               on_setpoints: Callable[[float, Mapping[str, float]], None] | None = None,
               on_frame: FrameHook | None = None, progress: str | None = None, speed: float | None = None,
               names=None) -> dict[str, np.ndarray]:
    """Step `twin` n_frames frames of dt (default twin.frame_s): setpoints = schedule(k, t) at each frame
    start (on_setpoints sees them with the time they apply), then twin.advance, then the numeric outputs
    are recorded (or only `names`) and on_frame(k, out) runs. `progress`: a tqdm bar with that label;
    `speed`: pace to that multiple of real time (None: as fast as possible). Returns {name: array}."""
    dt = twin.frame_s if dt is None else float(dt)
    rec: dict[str, np.ndarray] = {}
    bar = None
    if progress:
        import sys

        from tqdm import tqdm

        bar = tqdm(total=n_frames, unit="frame", file=sys.stderr, desc=progress, mininterval=0.5)
    wall0 = time.perf_counter()
    try:
        for k in range(n_frames):
            sp = schedule(k, twin.t) if schedule is not None else None
            if sp and on_setpoints is not None:
                on_setpoints(twin.t, sp)
            out = twin.advance(dt, sp or None)
            if k == 0:
                keys = names if names is not None else [n for n, v in out.items() if isinstance(v, (int, float))]
                rec = {n: np.empty(n_frames) for n in keys}
            for n in rec:
                rec[n][k] = out[n]
            if on_frame is not None:
                on_frame(k, out)
            if bar is not None:
                bar.update(1)
            if speed:
                lag = (k + 1) * dt / speed - (time.perf_counter() - wall0)
                if lag > 0:
                    time.sleep(lag)
    finally:
        if bar is not None:
            bar.close()
    return rec


__all__ = ["run_frames", "schedule_from_rows"]
