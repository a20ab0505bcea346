"""Top drive boundary (paper eqs. 16-17, after Yigit & Christoforou 2006): armature-controlled DC motor
through a gearbox, driven by a voltage, by the drive's PI speed controller, or by an imposed surface RPM.

The drive's converter limits the armature current (the top drive's torque limit, n K_m I_max at the
quill): a current-limit loop overrides the voltage command whenever it would drive |I| past I_max and
holds the current there (time constant tau_lim); inside the limit eq. 17 runs as published. The override
has smooth (softplus) corners so that CVODE's Newton iteration sees a C-infinity right-hand side. The PI
speed controller stops integrating while the limit holds (conditional-integration anti-windup).
"""
from __future__ import annotations

from numba import njit

from drill_twin.physics.kernel_cache import drop_stale_cache
from drill_twin.physics.smooth import sigmoid, softplus

drop_stale_cache(__file__, ("smooth.py",))

MODE_VOLTAGE = 0
MODE_RPM = 1
MODE_KINEMATIC = 2


@njit(cache=True, inline="always")
def smooth_clip(x, lim, width):
    """min(max(x, -lim), lim) with softplus corners of `width` (x's units): exact to 1e-13 relative
    for |x| < lim - 30 width, within 0.7 width of the sharp clip everywhere."""
    return x - softplus(x - lim, width) + softplus(-x - lim, width)


@njit(cache=True, inline="always")
def current_rate(volt_v, current_a, w_quill_rad_s, r_ohm, l_h, k_m, gear):
    """Eq. 17: L dI/dt + R I + K_m n w = V (w: quill speed, n w: motor speed)."""
    return (volt_v - r_ohm * current_a - k_m * gear * w_quill_rad_s) / l_h


@njit(cache=True, inline="always")
def quill_torque(current_a, k_m, gear):
    """Eq. 16 drive torque at the quill, n K_m I."""
    return gear * k_m * current_a


@njit(cache=True, inline="always")
def pi_voltage(w_set, w_quill, e_int, k_m, gear, kp, ki):
    """PI speed controller with back-EMF feed-forward: V = K_m n w_set + Kp (w_set - w) + Ki int(w_set - w)."""
    return k_m * gear * w_set + kp * (w_set - w_quill) + ki * e_int


@njit(cache=True, inline="always")
def limited_voltage(volt_v, current_a, w_quill_rad_s, r_ohm, l_h, k_m, gear, i_max_a, tau_lim_s, smooth):
    """Converter current limit as an override of the voltage command (eq. 17 untouched inside the limit):
    V = min(max(V_cmd, V_lo), V_hi), V_hi/lo = E +- R I_max + K_c (+-I_max - I), E = K_m n w, with the
    limiter gain K_c = L / tau_lim - R, so at the limit L dI/dt = (R + K_c)(+-I_max - I) and the current
    settles on +-I_max within tau_lim. Smooth min/max (softplus corners of `smooth` x (R + K_c) I_max volts).
    Returns (applied voltage, dV/dV_cmd): the slope is 1 inside the limit and 0 while it holds.
    i_max_a <= 0: no limit."""
    if i_max_a <= 0.0:
        return volt_v, 1.0
    k_c = max(l_h / tau_lim_s - r_ohm, 0.0)
    emf = k_m * gear * w_quill_rad_s
    v_hi = emf + r_ohm * i_max_a + k_c * (i_max_a - current_a)
    v_lo = emf - r_ohm * i_max_a - k_c * (i_max_a + current_a)
    width = smooth * (r_ohm + k_c) * i_max_a
    over = (volt_v - v_hi) / width
    under = (v_lo - volt_v) / width
    v = volt_v - softplus(volt_v - v_hi, width) + softplus(v_lo - volt_v, width)
    return v, 1.0 - sigmoid(over, 1.0) - sigmoid(under, 1.0)


@njit(cache=True, inline="always")
def integral_rate(w_set, w_quill, limit_slope):
    """PI integral with conditional-integration anti-windup: d/dt int = (w_set - w) while the current
    limit is inactive, frozen while it holds (smoothly, through the limit's slope 1..0), so a start from
    rest accelerates at the torque limit and settles without the overshoot of a wound-up integral."""
    return (w_set - w_quill) * limit_slope
