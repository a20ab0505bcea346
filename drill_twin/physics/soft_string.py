"""Soft-string torque and drag (Johancsik et al. 1984, SPE-11380) and buckling limits, as numba kernels."""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def soft_string(tangents, length_m, w_b_n_m, mu, r_contact_m, f_bottom_n, m_bottom_nm,
                axial_dir, axial_share, rot_share):
    """Axial force, torque and normal force along a string, integrated from the bit up.

    Segments k = 0..n-1 run from the surface down; node k+1 is the bottom of segment k. For each segment
    `F_top = F_bot + w_b L cos(inc) + axial_dir mu N axial_share`, `M_top = M_bot + mu N r rot_share`,
    with N the lateral load of tension through the dogleg plus weight: `|F (t_bot - t_top) + w_b L g_perp|`,
    which is Johancsik's `sqrt((F dazi sin inc)^2 + (F dinc + w_b L sin inc)^2)` in vector form (no
    azimuth singularity in vertical hole). axial_dir = +1 pulling out, -1 running in; the per-segment shares
    split the friction between axial drag and torque by the direction of the slip velocity.
    Returns force_n (n+1), torque_nm (n+1), normal_n_m (n, per length).
    """
    n = length_m.shape[0]
    force = np.empty(n + 1)
    torque = np.empty(n + 1)
    normal = np.empty(n)
    force[n] = f_bottom_n
    torque[n] = m_bottom_nm
    for k in range(n - 1, -1, -1):
        tt = tangents[k]
        tb = tangents[k + 1]
        tm0 = tt[0] + tb[0]
        tm1 = tt[1] + tb[1]
        tm2 = tt[2] + tb[2]
        nrm = np.sqrt(tm0 * tm0 + tm1 * tm1 + tm2 * tm2)
        tm0 /= nrm
        tm1 /= nrm
        tm2 /= nrm
        f = force[k + 1]
        wl = w_b_n_m[k] * length_m[k]
        # lateral part of F (t_bot - t_top) + w L e_z  (z is down)
        v0 = f * (tb[0] - tt[0])
        v1 = f * (tb[1] - tt[1])
        v2 = f * (tb[2] - tt[2]) + wl
        d = v0 * tm0 + v1 * tm1 + v2 * tm2
        v0 -= d * tm0
        v1 -= d * tm1
        v2 -= d * tm2
        nk = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        normal[k] = nk / length_m[k]
        fric = mu[k] * nk
        force[k] = f + wl * tm2 + axial_dir * fric * axial_share[k]
        torque[k] = torque[k + 1] + fric * r_contact_m[k] * rot_share[k]
    return force, torque, normal


@njit(cache=True)
def buckling_limits(inc_rad, ei_nm2, w_b_n_m, clearance_m):
    """Compressive force at the onset of sinusoidal and helical buckling per segment (N, positive).

    Inclined hole: Dawson & Paslay (1984) `2 sqrt(E I w_b sin(inc) / r_c)` and Chen et al. (1990)
    `2 sqrt(2) sqrt(E I w_b sin(inc) / r_c)`. Near vertical these fall to zero, so the vertical-hole
    limits of Wu & Juvkam-Wold (1993), `2.55 (E I w_b^2)^(1/3)` and `5.55 (E I w_b^2)^(1/3)`, are the
    floor: each limit is the larger of the two forms.
    """
    n = inc_rad.shape[0]
    sin_lim = np.empty(n)
    hel_lim = np.empty(n)
    for k in range(n):
        w = max(w_b_n_m[k], 0.0)
        base = np.sqrt(ei_nm2[k] * w * abs(np.sin(inc_rad[k])) / clearance_m[k])
        vert = (ei_nm2[k] * w * w) ** (1.0 / 3.0)
        sin_lim[k] = max(2.0 * base, 2.55 * vert)
        hel_lim[k] = max(2.0 * np.sqrt(2.0) * base, 5.55 * vert)
    return sin_lim, hel_lim
