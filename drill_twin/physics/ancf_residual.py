"""Residual and Jacobian of the ANCF string's equations of motion in first-order residual form (paper
section 2.3, M q'' + D q' + f(q) - Q(q, q') = 0), over flat arrays in compact band storage: what IDA
(drill_twin.solve.residual_bdf) factors, with no (N, N) array anywhere.

The n beam coordinates sit interleaved with their velocities from state offset `off`,
y[off + 2j] = u_j (displacement from the reference configuration), y[off + 2j + 1] = v_j, so

    res[off + 2j]     = u_j' - v_j
    res[off + 2j + 1] = (M v')_j + f_j(q, v)           (held coordinates: res = v_j)

with f the net generalised force f_int + D v - Q. The Jacobian dres/dy + cj dres/dy' of that block is

    rows 2j:     cj at (2j, 2j), -1 at (2j, 2j + 1)
    rows 2r + 1: K_rc at (2r + 1, 2c), cj M_rc + C_rc at (2r + 1, 2c + 1)

from the bands K = df/dq, C = df/dv, M (drill_twin.physics.ancf_assembly storage, half band BAND = 13):
half band 2 BAND + 1 = 27 in the interleaved layout. Output storage: ab[U + i - j, j] = J[i, j] (SUNDIALS'
and drill_twin.solve.bdf's compact band, U the upper half band of the whole system, which may exceed 27
when a rung places extra states around the block). Numba kernels, cache=True.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from drill_twin.physics.ancf_assembly import BAND
from drill_twin.physics.ancf_element import NDOF_NODE, hermite
from drill_twin.physics.kernel_cache import drop_stale_cache

drop_stale_cache(__file__, ("ancf_assembly.py", "ancf_element.py", "ancf_generated.py"))

_POS_OFF = (0, 4, 7, 11)  # element offsets of the (N1, N3, N2, N4) coordinate triples

HALF_BAND = 2 * BAND + 1  # 27: half band of the interleaved (u, v) block


@njit(cache=True)
def block_residual(off, n, y, yp, M, f, fixed, res):
    """res[off : off + 2n] of the block from y, yp, the mass band M and the net force f (length n).
    (M v')_j = sum_c M[BAND + j - c, c] v'_c is swept band row by band row (contiguous in memory), each sum in
    the order of ascending c."""
    a = np.zeros(n)
    acc = np.empty(n)  # v' contiguous
    for c in range(n):
        acc[c] = yp[off + 2 * c + 1]
    for d in range(BAND, -BAND - 1, -1):  # d = j - c; slices with a non-negative index vectorise
        lo, hi = max(0, d), min(n, n + d)
        ar, mr, xr = a[lo:hi], M[BAND + d, lo - d:hi - d], acc[lo - d:hi - d]
        for k in range(hi - lo):
            ar[k] += mr[k] * xr[k]
    for j in range(n):
        v = y[off + 2 * j + 1]
        res[off + 2 * j] = yp[off + 2 * j] - v
        res[off + 2 * j + 1] = v if fixed[j] else a[j] + f[j]


@njit(cache=True)
def block_band_jacobian(off, n, cj, K, C, M, fixed, U, ab):
    """Add the block's dres/dy + cj dres/dy' into the compact band ab (shape (L + U + 1, N)); the block's
    entries are overwritten (the caller zeroes ab once and adds its other terms after). Every entry is written
    once; the sweep goes band row by band row (d = r - j), contiguous in K, C, M."""
    for j in range(n):
        cu = off + 2 * j  # column of u_j
        ab[U, cu] = cj  # row u_j: u_j' - v_j
        ab[U - 1, cu + 1] = -1.0
    for d in range(-BAND, BAND + 1):
        ru = U + 2 * d + 1  # band row of (force row r = j + d, column u_j); (r, v_j) is band row ru - 1
        for j in range(max(0, -d), min(n, n - d)):
            r = j + d
            cu = off + 2 * j
            if fixed[r]:
                ab[ru, cu] = 0.0
                ab[ru - 1, cu + 1] = 1.0 if d == 0 else 0.0
            else:
                ab[ru, cu] = K[BAND + d, j]
                ab[ru - 1, cu + 1] = cj * M[BAND + d, j] + C[BAND + d, j]


@njit(cache=True, inline="always")
def _unit_tangent(q, base, dN, t):
    """t = r'(s) / |r'(s)|, the deformed axis's unit tangent at a point of the element whose coordinates start
    at q[base], from the Hermite shape derivatives dN there (the added mass acts normal to it)."""
    for i in range(3):
        t[i] = 0.0
    for k in range(4):
        o = base + _POS_OFF[k]
        for i in range(3):
            t[i] += dN[k] * q[o + i]
    ln = np.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
    for i in range(3):
        t[i] /= ln


@njit(cache=True)
def added_mass_band(q, L, added_a, gs, gw, ab):
    """Band (2 BAND + 1, n) of the fluid's added mass for lateral motion, normal to the CURRENT tangent:
    M_a(q) = sum_e int added_a N^T (I - t t^T) N ds, t = r'(s) / |r'(s)| of the deformed axis at each Gauss
    point (the paper's added mass acts on the motion normal to the pipe; the constant mass of
    drill_twin.physics.ancf_element.element_mass uses the reference tangent instead). Overwrites ab; q-dependent,
    so a residual evaluates it with q (its q-derivative is left out of the Jacobian: IDA's Newton tolerates it)."""
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    a = np.empty(3)
    for r in range(ab.shape[0]):
        for c in range(ab.shape[1]):
            ab[r, c] = 0.0
    for e in range(L.shape[0]):
        if added_a[e] == 0.0:
            continue
        base = NDOF_NODE * e
        for g in range(gs.shape[0]):
            hermite(gs[g], L[e], N, dN, ddN)
            _unit_tangent(q, base, dN, a)
            w = gw[g] * 0.5 * L[e] * added_a[e]
            for k in range(4):
                ok = base + _POS_OFF[k]
                for m in range(4):
                    om = base + _POS_OFF[m]
                    nn = w * N[k] * N[m]
                    for i in range(3):
                        for j in range(3):
                            lat = (1.0 if i == j else 0.0) - a[i] * a[j]
                            ab[BAND + ok + i - (om + j), om + j] += nn * lat


@njit(cache=True)
def added_mass_residual(off, q, yp, L, added_a, gs, gw, fixed, res):
    """Add M_a(q) v' to the force rows res[off + 2j + 1] of the free coordinates, M_a the fluid's added mass
    normal to the current tangent (added_mass_band's matrix) and v'_j = yp[off + 2j + 1], without forming the
    band: per Gauss point the interpolated acceleration a_x = sum_k N_k v'_k, its part normal to the tangent
    (I - t t^T) a_x, spread back with N_k (O(elements x Gauss points), against O(... x 144) for the band)."""
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    a = np.empty(3)
    acc = np.empty(3)
    for e in range(L.shape[0]):
        if added_a[e] == 0.0:
            continue
        base = NDOF_NODE * e
        for g in range(gs.shape[0]):
            hermite(gs[g], L[e], N, dN, ddN)
            _unit_tangent(q, base, dN, a)
            for i in range(3):
                acc[i] = 0.0
            for k in range(4):
                o = base + _POS_OFF[k]
                for i in range(3):
                    acc[i] += N[k] * yp[off + 2 * (o + i) + 1]
            ta = a[0] * acc[0] + a[1] * acc[1] + a[2] * acc[2]
            w = gw[g] * 0.5 * L[e] * added_a[e]
            for k in range(4):
                o = base + _POS_OFF[k]
                for i in range(3):
                    if not fixed[o + i]:
                        res[off + 2 * (o + i) + 1] += w * N[k] * (acc[i] - ta * a[i])
