"""Percentile summaries of timing samples for the benchmark reports ({"p50": ..., "p99.9": ..., "max": ...})."""
from __future__ import annotations

import numpy as np


def percentiles(x, qs) -> dict:
    """{"p<q>": the q-th percentile of x} for each q in qs (NaN for no samples)."""
    x = np.asarray(x, float)
    if x.size == 0:
        return {f"p{q:g}": float("nan") for q in qs}
    return {f"p{q:g}": float(np.percentile(x, q)) for q in qs}


def percentiles_max(x, qs) -> dict:
    """percentiles(x, qs) and "max" (NaN for no samples)."""
    x = np.asarray(x, float)
    return {**percentiles(x, qs), "max": float(x.max()) if x.size else float("nan")}
