"""Top drive boundary (paper eqs. 16-17, after Yigit & Christoforou 2006): armature-controlled DC motor
through a gearbox, driven by a voltage, by the drive's PI speed controller, or by an imposed surface RPM."""
from __future__ import annotations

from numba import njit

MODE_VOLTAGE = 0
MODE_RPM = 1
MODE_KINEMATIC = 2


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
