"""Minimum-curvature well path kernels (numba): stations -> positions, and exact lookups along the arcs.

Global frame: x north, y east, z down (TVD), metres. Between two stations the minimum-curvature path is
a circular arc, so position, tangent and a parallel-transported frame have closed forms anywhere on it.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def tangent_from_angles(inc_rad, azi_rad):
    """Unit tangent (north, east, down) for inclination/azimuth arrays."""
    n = inc_rad.shape[0]
    t = np.empty((n, 3))
    for i in range(n):
        s = np.sin(inc_rad[i])
        t[i, 0] = s * np.cos(azi_rad[i])
        t[i, 1] = s * np.sin(azi_rad[i])
        t[i, 2] = np.cos(inc_rad[i])
    return t


@njit(cache=True)
def _dogleg(t1, t2):
    """Angle between two unit tangents, robust near 0 and pi (atan2 of |cross| and dot)."""
    cx = t1[1] * t2[2] - t1[2] * t2[1]
    cy = t1[2] * t2[0] - t1[0] * t2[2]
    cz = t1[0] * t2[1] - t1[1] * t2[0]
    return np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), t1[0] * t2[0] + t1[1] * t2[1] + t1[2] * t2[2])


@njit(cache=True)
def minimum_curvature(md_m, tangents):
    """Station positions and doglegs by the minimum-curvature method (ratio factor 2/b tan(b/2))."""
    n = md_m.shape[0]
    pos = np.zeros((n, 3))
    dogleg = np.zeros(n)  # dogleg[i]: angle of the arc from station i-1 to i
    for i in range(1, n):
        b = _dogleg(tangents[i - 1], tangents[i])
        dogleg[i] = b
        rf = 1.0 if b < 1e-9 else 2.0 / b * np.tan(b / 2.0)
        dmd = md_m[i] - md_m[i - 1]
        for k in range(3):
            pos[i, k] = pos[i - 1, k] + 0.5 * dmd * (tangents[i - 1, k] + tangents[i, k]) * rf
    return pos, dogleg


@njit(cache=True)
def transport_frames(tangents, dogleg):
    """Parallel-transported normal u at each station (v = t x u): the smallest rotation carries u from one
    station's tangent to the next, so the frame is regular in vertical, inclined and horizontal hole."""
    n = tangents.shape[0]
    u = np.zeros((n, 3))
    t0 = tangents[0]
    # start from north projected off the tangent, or east if the hole starts pointing north
    r0, r1, r2 = 1.0, 0.0, 0.0
    if abs(t0[0]) > 0.9:
        r0, r1 = 0.0, 1.0
    d = r0 * t0[0] + r1 * t0[1] + r2 * t0[2]
    u0, u1, u2 = r0 - d * t0[0], r1 - d * t0[1], r2 - d * t0[2]
    nu = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    u[0, 0], u[0, 1], u[0, 2] = u0 / nu, u1 / nu, u2 / nu
    for i in range(1, n):
        u0, u1, u2 = u[i - 1, 0], u[i - 1, 1], u[i - 1, 2]
        b = dogleg[i]
        if b > 1e-12:
            a0, a1, a2 = _axis3(tangents[i - 1], tangents[i])
            c = np.cos(b)
            sb = np.sin(b)
            d = a0 * u0 + a1 * u1 + a2 * u2
            w0 = u0 * c + (a1 * u2 - a2 * u1) * sb + a0 * d * (1.0 - c)
            w1 = u1 * c + (a2 * u0 - a0 * u2) * sb + a1 * d * (1.0 - c)
            w2 = u2 * c + (a0 * u1 - a1 * u0) * sb + a2 * d * (1.0 - c)
            u0, u1, u2 = w0, w1, w2
        # remove round-off drift off the new tangent
        t = tangents[i]
        d = u0 * t[0] + u1 * t[1] + u2 * t[2]
        u0, u1, u2 = u0 - d * t[0], u1 - d * t[1], u2 - d * t[2]
        nu = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        u[i, 0], u[i, 1], u[i, 2] = u0 / nu, u1 / nu, u2 / nu
    return u


@njit(cache=True)
def _axis3(t1, t2):
    """Unit rotation axis t1 x t2 / |t1 x t2| as scalars (zeros when the tangents are parallel)."""
    ax = t1[1] * t2[2] - t1[2] * t2[1]
    ay = t1[2] * t2[0] - t1[0] * t2[2]
    az = t1[0] * t2[1] - t1[1] * t2[0]
    nrm = np.sqrt(ax * ax + ay * ay + az * az)
    if nrm < 1e-14:
        return 0.0, 0.0, 0.0
    return ax / nrm, ay / nrm, az / nrm


@njit(cache=True)
def path_lookup(md_query, st_md, st_pos, st_tan, st_u, dogleg):
    """Position, tangent, transported normal u and curvature (rad/m) at each queried MD (exact on the arcs).

    MD outside the stations is clamped to the ends (straight extrapolation is not done). Scalar arithmetic
    only inside the loop (no per-query allocation): this is the hot lookup of every model set-up.
    """
    m = md_query.shape[0]
    n = st_md.shape[0]
    pos = np.empty((m, 3))
    tan = np.empty((m, 3))
    nrm = np.empty((m, 3))
    kappa = np.empty(m)
    j = 1
    s_prev = -np.inf
    for q in range(m):
        s = md_query[q]
        if s <= st_md[0]:
            s = st_md[0]
        if s >= st_md[n - 1]:
            s = st_md[n - 1]
        # queries usually come sorted (nodes along the string): walk on a few stations from the last
        # hit before falling back to a binary search
        if s >= s_prev:
            steps = 0
            while j < n and st_md[j] <= s and steps < 8:
                j += 1
                steps += 1
            if j < n and st_md[j] <= s:
                j = np.searchsorted(st_md, s, side="right")
        else:
            j = np.searchsorted(st_md, s, side="right")
        s_prev = s
        if j >= n:
            j = n - 1
        if j < 1:
            j = 1
        i = j - 1
        length = st_md[j] - st_md[i]
        ds = s - st_md[i]
        b = dogleg[j]
        t1 = st_tan[i]
        if b < 1e-9:
            for k in range(3):
                pos[q, k] = st_pos[i, k] + ds * t1[k]
                tan[q, k] = t1[k]
                nrm[q, k] = st_u[i, k]
            kappa[q] = 0.0
            continue
        a0, a1, a2 = _axis3(t1, st_tan[j])
        alpha = b * ds / length
        radius = length / b
        ca = np.cos(alpha)
        sa = np.sin(alpha)
        # unit normal toward the arc's centre: axis x t1
        n0 = a1 * t1[2] - a2 * t1[1]
        n1 = a2 * t1[0] - a0 * t1[2]
        n2 = a0 * t1[1] - a1 * t1[0]
        pos[q, 0] = st_pos[i, 0] + radius * (sa * t1[0] + (1.0 - ca) * n0)
        pos[q, 1] = st_pos[i, 1] + radius * (sa * t1[1] + (1.0 - ca) * n1)
        pos[q, 2] = st_pos[i, 2] + radius * (sa * t1[2] + (1.0 - ca) * n2)
        tan[q, 0] = ca * t1[0] + sa * n0
        tan[q, 1] = ca * t1[1] + sa * n1
        tan[q, 2] = ca * t1[2] + sa * n2
        # Rodrigues rotation of the station's u about the arc axis by alpha
        u0 = st_u[i, 0]
        u1 = st_u[i, 1]
        u2 = st_u[i, 2]
        d = a0 * u0 + a1 * u1 + a2 * u2
        nrm[q, 0] = u0 * ca + (a1 * u2 - a2 * u1) * sa + a0 * d * (1.0 - ca)
        nrm[q, 1] = u1 * ca + (a2 * u0 - a0 * u2) * sa + a1 * d * (1.0 - ca)
        nrm[q, 2] = u2 * ca + (a0 * u1 - a1 * u0) * sa + a2 * d * (1.0 - ca)
        kappa[q] = b / length
    return pos, tan, nrm, kappa
