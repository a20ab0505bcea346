"""Assembly of a chain of ANCF elements (element e joins nodes e and e+1), coordinates node by node,
7 per node, so every system matrix is banded with KL = KU = 13.

Band storage is LAPACK's general form used by scipy.linalg.solve_banded: ab[BAND + i - j, j] = A[i, j],
shape (2 BAND + 1, n). Numba kernels over flat arrays, scratch allocated once per call.
"""
import numpy as np
from numba import njit

from drill_twin.physics.ancf_element import (
    FASTMATH,
    MODE_ISO,
    NDOF_NODE,
    element_force_iso,
    iso_expand,
    iso_jacobian_reduced,
    element_force_core,
    element_force_jacobian_core,
    element_line_load,
    element_mass,
    element_rotary,
    element_strains,
    rotary_point,
)
from drill_twin.physics.kernel_cache import drop_stale_cache

drop_stale_cache(__file__, ("ancf_element.py", "ancf_generated.py"))

BAND = 2 * NDOF_NODE - 1  # 13: half bandwidth of a chain of 14-coordinate elements


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def assemble_force(q, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, f):
    """Global elastic force dU/dq into f (overwritten). Per-element arrays L, EA, GJ, EIm, EIn, mode (int),
    ref (ne, ng, 4) reference strains; t0, m0 the string's frame reference tangent and director."""
    for i in range(f.shape[0]):
        f[i] = 0.0
    _add_element_forces(np.arange(L.shape[0]), q, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, f)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def assemble_force_of(elems, q, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, f):
    """assemble_force restricted to the elements `elems` (int array): their coordinates of f are zeroed, then
    their elastic forces added; f elsewhere is left alone (complete only at coordinates no other element
    touches, e.g. the string's end nodes with elems [0, ne - 1])."""
    for k in range(elems.shape[0]):
        o = NDOF_NODE * elems[k]
        for i in range(14):
            f[o + i] = 0.0
    _add_element_forces(elems, q, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, f)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _add_element_forces(elems, q, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, f):
    """Add the elastic forces of the elements `elems` to f (the loop of assemble_force / assemble_force_of)."""
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    x = np.empty(8)
    gr = np.empty(8)
    H = np.empty((8, 8))
    tv = np.empty(6)
    for k in range(elems.shape[0]):
        e = elems[k]
        o = NDOF_NODE * e
        if mode[e] == MODE_ISO:
            element_force_iso(q, o, L[e], EA[e], GJ[e], EIm[e], t0, ref, e, gs, gw, f)
        else:
            element_force_core(q, o, L[e], EA[e], GJ[e], EIm[e], EIn[e], mode[e], t0, m0, ref, e,
                               gs, gw, f, N, dN, ddN, x, gr, H, tv)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def assemble_force_jacobian(q, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, f, ab):
    """Global elastic force into f and its exact Jacobian into the band ab (2 BAND + 1, n), overwritten."""
    ne = L.shape[0]
    fe = np.empty(14)
    Ke = np.empty((14, 14))
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    x = np.empty(8)
    gr = np.empty(8)
    H = np.zeros((8, 8))
    Bt = np.empty((14, 2))
    Bi = np.empty((14, 2), dtype=np.int64)
    tv = np.empty(6)
    vk = np.empty(14)
    Kz = np.empty((9, 9))
    Fz = np.empty(9)
    Vz = np.empty(9)
    cz = np.empty(6)
    for i in range(f.shape[0]):
        f[i] = 0.0
    for r in range(ab.shape[0]):
        for c in range(ab.shape[1]):
            ab[r, c] = 0.0
    for e in range(ne):
        o = NDOF_NODE * e
        if mode[e] == MODE_ISO:
            kt = iso_jacobian_reduced(q, o, L[e], EA[e], GJ[e], EIm[e], t0, ref, e, gs, gw, x, gr, H, tv,
                                       Kz, Fz, Vz, cz)
            iso_expand(L[e], GJ[e], kt, Kz, Fz, Vz, fe, Ke)
        else:
            element_force_jacobian_core(q, o, L[e], EA[e], GJ[e], EIm[e], EIn[e], mode[e], t0, m0, ref, e,
                                        gs, gw, fe, Ke, N, dN, ddN, x, gr, H, Bt, Bi, tv, vk)
        for p in range(14):
            f[o + p] += fe[p]
            for qq in range(14):
                ab[13 + p - qq, o + qq] += Ke[p, qq]


@njit(cache=True, error_model="numpy")
def assemble_mass_band(L, rho_a, rho_j, rho_i, added_a, t_lat, gs, gw, n, ab):
    """Constant global mass matrix in band form into ab (2 BAND + 1, n), overwritten. t_lat (ne, 3)."""
    Me = np.empty((14, 14))
    for r in range(ab.shape[0]):
        for c in range(ab.shape[1]):
            ab[r, c] = 0.0
    for e in range(L.shape[0]):
        o = NDOF_NODE * e
        element_mass(L[e], rho_a[e], rho_j[e], rho_i[e], added_a[e], t_lat[e], gs, gw, Me)
        for p in range(14):
            for qq in range(14):
                ab[13 + p - qq, o + qq] += Me[p, qq]


@njit(cache=True, error_model="numpy")
def assemble_rotary(q, v, L, rho_j, node_j, t0, gs, gw, abM, tq, hv, abC):
    """Velocity-dependent rotary inertia of the whole chain (element_rotary, plus lumped polar inertias
    node_j (nn) kg m^2 on the nodes, spinning with their slope's frame): the q-dependent rotary mass
    rho J c c^T into the band abM, dT/dq into tq, the quadratic-velocity force h = -Q_v (eq. 21) into hv and
    its velocity Jacobian dh/dv into the band abC; all overwritten. Add abM to the constant mass without
    its rho J and lumped polar terms (assemble_mass_band with rho_j = 0) to get M(q)."""
    Me = np.empty((14, 14))
    Ce = np.empty((14, 14))
    te = np.empty(14)
    he = np.empty(14)
    c = np.empty(14)
    u = np.empty(14)
    cd = np.empty(14)
    bA = np.empty(14)
    g = np.empty(3)
    G = np.empty((3, 3))
    poff = np.array([4], dtype=np.int64)
    toff = np.array([3], dtype=np.int64)
    one = np.ones(1)
    for r in range(abM.shape[0]):
        for cc in range(abM.shape[1]):
            abM[r, cc] = 0.0
            abC[r, cc] = 0.0
    for i in range(tq.shape[0]):
        tq[i] = 0.0
        hv[i] = 0.0
    for e in range(L.shape[0]):
        o = NDOF_NODE * e
        element_rotary(q, v, o, L[e], rho_j[e], t0, gs, gw, Me, te, he, Ce)
        for p in range(14):
            tq[o + p] += te[p]
            hv[o + p] += he[p]
            for qq in range(14):
                abM[13 + p - qq, o + qq] += Me[p, qq]
                abC[13 + p - qq, o + qq] += Ce[p, qq]
    for nd in range(node_j.shape[0]):
        if node_j[nd] == 0.0:
            continue
        o = NDOF_NODE * nd
        for p in range(14):
            te[p] = 0.0
            he[p] = 0.0
            for qq in range(14):
                Me[p, qq] = 0.0
                Ce[p, qq] = 0.0
        rotary_point(q, v, o, poff, one, 1, toff, one, 1, t0, node_j[nd], Me, te, he, Ce, c, u, cd, bA, g, G)
        for p in range(3, 7):
            tq[o + p] += te[p]
            hv[o + p] += he[p]
            for qq in range(3, 7):
                abM[13 + p - qq, o + qq] += Me[p, qq]
                abC[13 + p - qq, o + qq] += Ce[p, qq]


@njit(cache=True, error_model="numpy")
def assemble_line_load(L, wvec, gs, gw, Q):
    """Consistent global generalised force of per-element distributed loads wvec (ne, 3) N/m into Q."""
    Qe = np.empty(14)
    for i in range(Q.shape[0]):
        Q[i] = 0.0
    for e in range(L.shape[0]):
        o = NDOF_NODE * e
        element_line_load(L[e], wvec[e], gs, gw, Qe)
        for p in range(14):
            Q[o + p] += Qe[p]


@njit(cache=True, error_model="numpy")
def reference_strains(q_ref, L, t0, m0, gs, ref):
    """Strains of the stress-free configuration q_ref at every Gauss point into ref (ne, ng, 4)."""
    for e in range(L.shape[0]):
        o = NDOF_NODE * e
        element_strains(q_ref[o:o + 14], L[e], t0, m0, gs, ref[e])


@njit(cache=True, error_model="numpy")
def band_matvec(ab, x, y):
    """y = A x for A in band form (KL = KU = BAND). Walks the band row by row (d = i - j from +BAND down to
    -BAND, contiguous in memory), so each y[i] sums its terms in the order of ascending j, as a column sweep.
    Each sweep runs over slices with a non-negative loop index (no wraparound checks), so it vectorises; x is
    copied to a contiguous scratch first (callers pass strided views of the state)."""
    n = x.shape[0]
    xc = np.empty(n)
    for i in range(n):
        y[i] = 0.0
        xc[i] = x[i]
    for d in range(13, -14, -1):
        lo, hi = max(0, d), min(n, n + d)
        yr, ar, xr = y[lo:hi], ab[13 + d, lo - d:hi - d], xc[lo - d:hi - d]
        for k in range(hi - lo):
            yr[k] += ar[k] * xr[k]


def band_to_dense(ab):
    """Dense copy of a band-form matrix (tests, eigen-analysis of small models)."""
    n = ab.shape[1]
    A = np.zeros((n, n))
    for j in range(n):
        for i in range(max(0, j - BAND), min(n, j + BAND + 1)):
            A[i, j] = ab[BAND + i - j, j]
    return A


def dense_to_band(A):
    """Band form of a dense matrix whose entries outside the band are zero."""
    n = A.shape[0]
    ab = np.zeros((2 * BAND + 1, n))
    for j in range(n):
        for i in range(max(0, j - BAND), min(n, j + BAND + 1)):
            ab[BAND + i - j, j] = A[i, j]
    return ab
