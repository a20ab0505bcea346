"""Hoisting boundary: the hook (block + top drive) hangs on the drill line; the drawworks end moves at the
hook-velocity setpoint and the line/derrick act as one spring-damper. Positive velocity = down (deeper MD)."""
from __future__ import annotations

from numba import njit

MODE_LINE = 0  # hook velocity through drill-line stiffness (normal operation)
MODE_KINEMATIC = 1  # top node velocity imposed (tests, clamped top)


@njit(cache=True, inline="always")
def line_force(stretch_m, v_top_m_s, v_hook_m_s, k_line, c_line):
    """Drill-line tension = hookload incl. block weight: k (u_top - z_hook) + c (v_top - v_hook)."""
    return k_line * stretch_m + c_line * (v_top_m_s - v_hook_m_s)
