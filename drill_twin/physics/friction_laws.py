"""Bit friction laws, chosen by name in the scene (`bit_rock.friction_law`), and the smooth clip they use.

A law is one numba function `law(wob_n, w_rad_s, t_app_nm, j_kg_m2, p) -> torque on bit (N m, opposing
rotation)`: wob_n the weight on bit, w_rad_s the bit speed, t_app_nm the torque everything else applies to
the bit node (string above, mud, wall), j_kg_m2 the bit node's inertia, p the kernel's parameter vector
(physics.axial_torsional P_*). A row of BIT_FRICTION_LAWS names it. To add a law: write its function here,
add its row to BIT_FRICTION_LAWS and its line to `bit_friction` (a test checks every row is dispatched);
the scene, the model and the docs read the table, nothing else changes. A law that needs a new parameter
adds its slot and SCENE_PARAMS row here and its Field in the bit_rock table of scene/twin_sections.py
(then `drill-twin scene --format > docs/SCENE_FORMAT.md`).

Laws:
- `eq19` (the paper's eq. 19, default): WOB r_b mu_d (tanh(w) + a1 w / (1 + a2 w^2)). Zero torque at zero
  speed: it cannot hold a wound-up string (the bit creeps at T / slope of the law at 0).
- `karnopp`: static and kinetic friction (Karnopp 1985, as in Navarro-Lopez & Cortes 2007), made smooth.
  Sliding torque g(w) = WOB r_b (mu_k + (mu_s - mu_k) exp(-|w| / w_s)) (Stribeck); static limit
  T_s = WOB r_b mu_s. Inside the stick band |w| ~< w_st the friction is the holding torque
  T_h = T_app + J w / tau clipped at +-T_s: the bit's equation becomes dw/dt = -w / tau, so a bit at rest
  stays exactly at rest while |T_app| < T_s and breaks away when T_app exceeds T_s; outside the band it
  slides on g(w). The two are blended by s = exp(-(w / w_st)^2):
      TOB = s clip(T_h, T_s) + (1 - s) g(w) w / sqrt(w^2 + (0.01 w_st)^2).
  Why BDF can integrate it: every piece is C-infinity (Gaussian blend, smoothed sign, softplus clip with a
  corner 0.2 % of T_s wide, exact to 1e-13 more than 30 corner widths away), so the right-hand side and its
  finite-difference Jacobian are smooth and the Newton iteration converges; the stick dynamics are one
  real, stable eigenvalue -1/tau (tau = bit_rock.stick_time, default 1 ms), stiff but harmless to an
  implicit method. What it costs: while stuck the solution is smooth and the solver takes large steps;
  each capture (slip -> stick) and breakaway resolves the blend over a few tau and a few w_st / |dw/dt|,
  and the torsional waves the sudden stop sends up the string need short steps for a while. Measured on
  the 5000 m goal case (`drill-twin bench twin`, 30 s, rtol 1e-4): 4802 steps against eq. 19's 3512
  (1.37x, about 330 more per 7.8 s cycle). No event location and no solver restart is needed. Stick band
  w_st (bit_rock.stick_velocity, default 0.05 rad/s) well below the indicators' 1 rpm (0.105 rad/s): a
  narrower band costs more steps (0.01 rad/s: 1.8x), a wider one holds no better.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from drill_twin.physics.kernel_cache import drop_stale_cache
from drill_twin.physics.smooth import softplus

drop_stale_cache(__file__, ("smooth.py",))

# parameter slots of the kernels' prm vector this module reads (physics.axial_torsional re-exports them)
P_R_BIT = 19
P_MU_D = 20
P_W_REF = 21
P_A1 = 22
P_A2 = 23
P_BIT_LAW = 36  # index of the law in BIT_FRICTION_LAWS
P_MU_S = 37  # static friction coefficient of the bit
P_MU_K = 38  # kinetic friction coefficient of the bit
P_W_STRIBECK = 39  # static -> kinetic decay speed, rad/s
P_W_STICK = 40  # width of the stick band, rad/s
P_TAU_STICK = 41  # time constant with which a stuck bit is held at rest, s
N_SLOTS = 42
# slot <- attribute of the scene's bit_rock section (scene/twin_sections.py), filled by the model for every
# law (eq. 19's mu_d, a1, a2, velocity_scale are filled with the rest of bit_rock)
SCENE_PARAMS = {
    P_MU_S: "mu_s",
    P_MU_K: "mu_k",
    P_W_STRIBECK: "stribeck_velocity_rad_s",
    P_W_STICK: "stick_velocity_rad_s",
    P_TAU_STICK: "stick_time_s",
}


@njit(cache=True, inline="always")
def clip_smooth(x, limit, corner):
    """x clipped to [-limit, limit] with softplus corners of width `corner` (exact far from the corners)."""
    return x - softplus(x - limit, corner) + softplus(-x - limit, corner)


@njit(cache=True, inline="always")
def eq19(wob_n, w, t_app, j, p):
    """Eq. 19: TOB = WOB r_b mu_d (tanh(w / w_ref) + a1 (w / w_ref) / (1 + a2 (w / w_ref)^2))."""
    x = w / p[P_W_REF]
    return wob_n * p[P_R_BIT] * p[P_MU_D] * (np.tanh(x) + p[P_A1] * x / (1.0 + p[P_A2] * x * x))


@njit(cache=True, inline="always")
def karnopp(wob_n, w, t_app, j, p):
    """Smooth Karnopp stick/slip law with a Stribeck sliding curve (module docstring)."""
    t_s = wob_n * p[P_R_BIT] * p[P_MU_S]
    w_st = p[P_W_STICK]
    hold = clip_smooth(t_app + j * w / p[P_TAU_STICK], t_s, 0.002 * t_s + 1e-12)
    g = wob_n * p[P_R_BIT] * (p[P_MU_K] + (p[P_MU_S] - p[P_MU_K]) * np.exp(-abs(w) / p[P_W_STRIBECK]))
    x = w / w_st
    s = np.exp(-x * x) if x * x < 700.0 else 0.0
    return s * hold + (1.0 - s) * g * w / np.sqrt(w * w + (0.01 * w_st) ** 2)


# name -> law; the code the kernel sees is the row's position
BIT_FRICTION_LAWS = {
    "eq19": eq19,
    "karnopp": karnopp,
}
BIT_LAW_CODES = {name: float(i) for i, name in enumerate(BIT_FRICTION_LAWS)}


@njit(cache=True, inline="always")
def bit_friction(wob_n, w, t_app, j, p):
    """The scene's bit friction law (p[P_BIT_LAW], a row of BIT_FRICTION_LAWS)."""
    code = p[P_BIT_LAW]
    if code == 1.0:
        return karnopp(wob_n, w, t_app, j, p)
    return eq19(wob_n, w, t_app, j, p)


@njit(cache=True)
def bit_friction_call(wob_n, w, t_app, j, p):
    """bit_friction for Python callers (initial state, tests)."""
    return bit_friction(wob_n, w, t_app, j, p)


def law_code(name: str) -> float:
    """Kernel code of a law name; KeyError lists the known names."""
    if name not in BIT_LAW_CODES:
        raise KeyError(f"unknown friction law {name!r} (known: {', '.join(BIT_FRICTION_LAWS)})")
    return BIT_LAW_CODES[name]
