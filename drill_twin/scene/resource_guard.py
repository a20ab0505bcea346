"""Estimate memory and time before allocating, and refuse with the estimate and the key to change.

Each guard is one function of the sizes a scene or command implies (survey stations, string segments,
frames, windows); it raises ConfigError / InputError naming the key (or option) that sets the size. The
budget is `MEMORY_BUDGET_BYTES` (1 GiB, override with the environment variable DRILL_TWIN_MEMORY_BUDGET,
in bytes); the per-item costs below are measured upper bounds (bench/jacobian.py for the model).
"""
from __future__ import annotations

import math
import os

from drill_twin.errors import ConfigError, InputError

GIB = 1024.0 ** 3
MEMORY_BUDGET_BYTES = float(os.environ.get("DRILL_TWIN_MEMORY_BUDGET", GIB))

BYTES_PER_STATION = 400.0       # survey arrays, minimum-curvature tables, frames (well.survey / profiles)
MAX_STATIONS = 2_000_000
# axial-torsional model: 4 unknowns per node; the integrator keeps about 40 vectors of N and the band LU
# (3 * half-bandwidth + 2 rows); the model's node/element tables and soft-string results add ~60 numbers
BYTES_PER_ELEMENT = 8.0 * (4 * (40 + 3 * 4 + 2) + 60)
MIN_SECONDS_PER_ELEMENT_STEP = 2e-8  # right-hand side and Jacobian cost per element per internal step
BYTES_PER_FRAME_KEPT = 8.0 * 16      # outputs kept in memory per frame (simulate --out streams them)
MAX_FRAMES = 100_000_000
MIN_SECONDS_PER_FRAME = 2e-5         # the cheapest frame (one interpolation, no step) on a fast core
MAX_RUN_SECONDS = 7 * 24 * 3600.0    # refuse a run estimated to take longer than a week of wall time


def _gib(b: float) -> str:
    return f"{b / GIB:.3g} GiB" if b >= 0.1 * GIB else f"{b / 1024 ** 2:.3g} MiB"


def _hours(s: float) -> str:
    return f"{s / 3600:.3g} h" if s >= 3600 else f"{s:.3g} s"


def check_stations(total_md_m: float, interval_m: float, key: str = "well.station_interval") -> int:
    """Survey stations a generated profile needs; refuse more than MAX_STATIONS or the memory budget."""
    n = total_md_m / interval_m + 1
    need = n * BYTES_PER_STATION
    if n > MAX_STATIONS or need > MEMORY_BUDGET_BYTES:
        raise ConfigError(key, f"{interval_m:g} m on {total_md_m:g} m of well is {n:.3g} survey stations "
                               f"(about {_gib(need)}; at most {MAX_STATIONS:.3g}): give a larger {key.split('.')[-1]}")
    return int(math.ceil(n))


def check_segments(n_segments: float, key: str = "model.segment_length") -> float:
    """Memory of the axial-torsional twin with n segments; refuse beyond the memory budget."""
    need = n_segments * BYTES_PER_ELEMENT
    if need > MEMORY_BUDGET_BYTES:
        raise ConfigError(key, f"{n_segments:.3g} string segments need about {_gib(need)} (budget "
                               f"{_gib(MEMORY_BUDGET_BYTES)}): give a longer {key.split('.')[-1]}")
    return need


def check_frames(duration_s: float, frame_s: float, *, what: str, keys: str, kept_in_memory: bool = True) -> int:
    """Frames of a run of `duration_s` at `frame_s`; refuse too many frames (memory if kept, or time)."""
    n = duration_s / frame_s
    need = n * BYTES_PER_FRAME_KEPT if kept_in_memory else 0.0
    wall = n * MIN_SECONDS_PER_FRAME
    if n > MAX_FRAMES or need > MEMORY_BUDGET_BYTES or wall > MAX_RUN_SECONDS:
        parts = [f"{what} of {duration_s:g} s at frames of {frame_s:g} s is {n:.3g} frames"]
        if need:
            parts.append(f"about {_gib(need)} of outputs")
        parts.append(f"at least {_hours(wall)} of computing")
        raise InputError(", ".join(parts) + f" (at most {MAX_FRAMES:.3g} frames): change {keys}")
    return int(n)


__all__ = ["check_stations", "check_segments", "check_frames", "MEMORY_BUDGET_BYTES"]
