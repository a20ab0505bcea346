"""Wall-clock pacing of `simulate --live` and `replay --live`: frame k ends no earlier than k dt / speed
after the start, and the lateness of each frame end against that deadline is kept for the report."""
from __future__ import annotations

import time

import numpy as np


class WallPacer:
    """speed: factor of real time (1.0: real time); None: as fast as possible (no sleeping)."""

    def __init__(self, frame_s: float, speed: float | None = 1.0):
        if speed is not None and not speed > 0:
            raise ValueError("speed must be positive")
        self.frame_s = float(frame_s)
        self.speed = speed
        self.t0 = time.perf_counter()
        self.frames = 0
        self.lateness: list[float] = []

    def wait(self) -> None:
        """End of one frame: sleep to its deadline (or note how late it is)."""
        self.frames += 1
        if self.speed is None:
            return
        deadline = self.t0 + self.frames * self.frame_s / self.speed
        lag = deadline - time.perf_counter()
        if lag > 0:
            time.sleep(lag)
        self.lateness.append(max(time.perf_counter() - deadline, 0.0))

    def stats(self) -> dict:
        wall = time.perf_counter() - self.t0
        late = np.asarray(self.lateness[-6000:]) if self.lateness else np.zeros(1)
        return {"rtf": self.frames * self.frame_s / wall if wall > 0 else 0.0,
                "speed": self.speed if self.speed is not None else 0.0,
                "lateness_p99_ms": float(np.percentile(late, 99) * 1e3),
                "frames": self.frames, "wall_s": wall}
