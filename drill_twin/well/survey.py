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
def _rotate(v, axis, angle):
    """Rodrigues rotation of v about unit axis."""
    c = np.cos(angle)
    s = np.sin(angle)
    d = axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2]
    out = np.empty(3)
    out[0] = v[0] * c + (axis[1] * v[2] - axis[2] * v[1]) * s + axis[0] * d * (1.0 - c)
    out[1] = v[1] * c + (axis[2] * v[0] - axis[0] * v[2]) * s + axis[1] * d * (1.0 - c)
    out[2] = v[2] * c + (axis[0] * v[1] - axis[1] * v[0]) * s + axis[2] * d * (1.0 - c)
    return out


@njit(cache=True)
def _arc_axis(t1, t2, b):
    axis = np.empty(3)
    axis[0] = t1[1] * t2[2] - t1[2] * t2[1]
    axis[1] = t1[2] * t2[0] - t1[0] * t2[2]
    axis[2] = t1[0] * t2[1] - t1[1] * t2[0]
    nrm = np.sqrt(axis[0] ** 2 + axis[1] ** 2 + axis[2] ** 2)
    if nrm < 1e-14:
        axis[:] = 0.0
        return axis
    return axis / nrm


@njit(cache=True)
def transport_frames(tangents, dogleg):
    """Parallel-transported normal u at each station (v = t x u): the smallest rotation carries u from one
    station's tangent to the next, so the frame is regular in vertical, inclined and horizontal hole."""
    n = tangents.shape[0]
    u = np.zeros((n, 3))
    t0 = tangents[0]
    # start from north projected off the tangent, or east if the hole starts pointing north
    ref = np.array([1.0, 0.0, 0.0])
    if abs(t0[0]) > 0.9:
        ref = np.array([0.0, 1.0, 0.0])
    d = ref[0] * t0[0] + ref[1] * t0[1] + ref[2] * t0[2]
    u0 = ref - d * t0
    u[0] = u0 / np.sqrt(u0[0] ** 2 + u0[1] ** 2 + u0[2] ** 2)
    for i in range(1, n):
        axis = _arc_axis(tangents[i - 1], tangents[i], dogleg[i])
        ui = _rotate(u[i - 1], axis, dogleg[i]) if dogleg[i] > 1e-12 else u[i - 1].copy()
        # remove round-off drift off the new tangent
        d = ui[0] * tangents[i, 0] + ui[1] * tangents[i, 1] + ui[2] * tangents[i, 2]
        ui = ui - d * tangents[i]
        u[i] = ui / np.sqrt(ui[0] ** 2 + ui[1] ** 2 + ui[2] ** 2)
    return u


@njit(cache=True)
def path_lookup(md_query, st_md, st_pos, st_tan, st_u, dogleg):
    """Position, tangent, transported normal u and curvature (rad/m) at each queried MD (exact on the arcs).

    MD outside the stations is clamped to the ends (straight extrapolation is not done).
    """
    m = md_query.shape[0]
    n = st_md.shape[0]
    pos = np.empty((m, 3))
    tan = np.empty((m, 3))
    nrm = np.empty((m, 3))
    kappa = np.empty(m)
    for q in range(m):
        s = md_query[q]
        if s <= st_md[0]:
            s = st_md[0]
        if s >= st_md[n - 1]:
            s = st_md[n - 1]
        j = np.searchsorted(st_md, s, side="right")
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
        axis = _arc_axis(t1, st_tan[j], b)
        alpha = b * ds / length
        radius = length / b
        # unit normal toward the arc's centre: axis x t1
        nc = np.empty(3)
        nc[0] = axis[1] * t1[2] - axis[2] * t1[1]
        nc[1] = axis[2] * t1[0] - axis[0] * t1[2]
        nc[2] = axis[0] * t1[1] - axis[1] * t1[0]
        for k in range(3):
            pos[q, k] = st_pos[i, k] + radius * (np.sin(alpha) * t1[k] + (1.0 - np.cos(alpha)) * nc[k])
            tan[q, k] = np.cos(alpha) * t1[k] + np.sin(alpha) * nc[k]
        uq = _rotate(st_u[i], axis, alpha)
        for k in range(3):
            nrm[q, k] = uq[k]
        kappa[q] = b / length
    return pos, tan, nrm, kappa
