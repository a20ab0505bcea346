"""Bit-rock interaction (paper eqs. 18-19): lobed bottom-hole contact with bit bounce, velocity-weakening
bit torque and a depth-of-cut rate-of-penetration law that moves the hole bottom."""
from __future__ import annotations

import numpy as np
from numba import njit

from drill_twin.physics.kernel_cache import drop_stale_cache
from drill_twin.physics.smooth import softplus

drop_stale_cache(__file__, ("smooth.py",))

TWO_PI = 2.0 * np.pi


@njit(cache=True, inline="always")
def lobe_profile(c, s):
    """Bottom-hole profile f(phi) = cos(n_lobes phi) from the rotating unit vector (c, s) = (cos, sin) of
    n_lobes phi; normalised so a drift of |(c, s)| does not change the amplitude."""
    r = np.sqrt(c * c + s * s)
    if r < 1e-12:
        return 0.0
    return c / r


@njit(cache=True, inline="always")
def wob_static(gap_m, profile, k_c, s0_m, eps_m):
    """Eq. 18: WOB = k_c (x - s0 f(phi)) while positive, else 0 (bit bounce); softplus-regularised over
    eps_m so the solver sees a smooth contact onset. gap_m = bit MD - hole-bottom MD."""
    return k_c * softplus(gap_m - s0_m * profile, eps_m)


@njit(cache=True, inline="always")
def tob_factor(w_rad_s, w_ref, a1, a2):
    """Eq. 19 velocity weakening: tanh(w) + a1 w / (1 + a2 w^2), w in units of w_ref (rad/s in the paper)."""
    x = w_rad_s / w_ref
    return np.tanh(x) + a1 * x / (1.0 + a2 * x * x)


@njit(cache=True, inline="always")
def tob(wob_n, w_rad_s, r_b_m, mu_d, w_ref, a1, a2):
    """Eq. 19: TOB = WOB r_b mu_d (tanh(w) + a1 w / (1 + a2 w^2)), opposing the bit rotation."""
    return wob_n * r_b_m * mu_d * tob_factor(w_rad_s, w_ref, a1, a2)


@njit(cache=True, inline="always")
def rop(wob_n, w_rad_s, k_rop_m_per_n_rev, wob0_n, w_eps):
    """Depth-of-cut law: ROP = k_rop (WOB - WOB0)+ (w)+ / (2 pi), i.e. the depth cut per revolution grows
    linearly with the WOB above a threshold (Detournay-type cutting response); smooth ramps."""
    if k_rop_m_per_n_rev <= 0.0:
        return 0.0
    excess = max(wob_n - wob0_n, 0.0)
    return k_rop_m_per_n_rev * excess * softplus(w_rad_s, w_eps) / TWO_PI
