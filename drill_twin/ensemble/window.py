"""Operating window and advisory setpoint from a sweep map over RPM (operation.rpm) and WOB (operation.wob).

Window: the map's points (no error) with stick-slip severity below a threshold. Advice for a current
setpoint (rpm, WOB): among the window's points, those no farther than the nearest one plus `reach` grid
steps (distances in grid steps of each axis, so RPM and WOB weigh alike), the one with the highest mean
ROP; ties go to the nearer. A map over RPM alone advises RPM and keeps the WOB."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_twin.ensemble.table import SweepTable
from drill_twin.errors import InputError

RPM_KEY = "operation.rpm"
WOB_KEY = "operation.wob"
RAD_S_TO_RPM = 30.0 / np.pi


@dataclass
class Advice:
    rpm: float  # recommended top-drive RPM setpoint
    wob_n: float  # recommended WOB, N
    expected_severity: float
    expected_rop_m_h: float
    in_window: bool  # the current setpoint is already in the window
    reason: str


def _axes(table: SweepTable):
    if RPM_KEY not in table.keys:
        raise InputError(f"the map does not vary {RPM_KEY} (it varies {', '.join(table.keys)})")
    ok = table.ok() & np.isfinite(table.column("severity"))
    rpm = table.to_si(RPM_KEY) * RAD_S_TO_RPM
    wob = table.to_si(WOB_KEY) if WOB_KEY in table.keys else None
    return ok, rpm, wob


def _step(x: np.ndarray) -> float:
    u = np.unique(np.round(x[np.isfinite(x)], 9))
    if u.size < 2:
        return 1.0
    return float(np.median(np.diff(u)))


def operating_window(table: SweepTable, threshold: float) -> np.ndarray:
    """Boolean mask of the rows in the window (severity < threshold, point ran)."""
    ok, _, _ = _axes(table)
    return ok & (table.column("severity") < threshold)


def advise(table: SweepTable, rpm: float, wob_n: float, threshold: float = 0.2, reach: float = 1.0) -> Advice:
    """Advisory setpoint for the current (rpm, wob_n); see the module docstring."""
    ok, r, w = _axes(table)
    sev = table.column("severity")
    rop = table.column("mean_rop_m_h")
    win = ok & (sev < threshold)
    if not win.any():
        raise InputError(f"the map has no point with severity below {threshold:g}")
    dr = (r - rpm) / _step(r)
    dw = (w - wob_n) / _step(w) if w is not None else np.zeros_like(r)
    d = np.hypot(dr, dw)
    here = int(np.argmin(np.where(ok, d, np.inf)))
    cur_sev = sev[here]
    cand = np.flatnonzero(win & (d <= d[win].min() + reach + 1e-9))
    best = cand[np.lexsort((d[cand], -np.nan_to_num(rop[cand], nan=-np.inf)))[0]]
    wob_best = float(w[best]) if w is not None else float(wob_n)
    inside = bool(win[here] and d[here] < 0.5)
    if inside:
        reason = (f"{rpm:.0f} rpm / {wob_n / 1e3:.0f} kN is in the operating window (map severity "
                  f"{cur_sev:.2f} < {threshold:g}); highest-ROP point close by: {r[best]:.0f} rpm / "
                  f"{wob_best / 1e3:.0f} kN, ROP {rop[best]:.1f} m/h")
    else:
        reason = (f"stick-slip: map severity {cur_sev:.2f} at {r[here]:.0f} rpm / "
                  f"{(w[here] if w is not None else wob_n) / 1e3:.0f} kN is above {threshold:g}; nearest point "
                  f"of the window with the highest ROP: {r[best]:.0f} rpm / {wob_best / 1e3:.0f} kN (severity "
                  f"{sev[best]:.2f}, ROP {rop[best]:.1f} m/h)")
    return Advice(float(r[best]), wob_best, float(sev[best]), float(rop[best]), inside, reason)
