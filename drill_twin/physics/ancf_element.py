"""ANCF drillstring beam element (paper section 1): 7 coordinates per node [r (3), twist theta, r' (3)],
Hermite cubic position and linear twist (eq. 4), elastic energy of eq. 11, its exact gradient and Hessian,
constant mass matrix with rotary inertia and added fluid mass, the exact q-dependent spin inertia with its
quadratic-velocity force (eqs. 6, 21; element_rotary), gravity with buoyancy.

Material frame (replaces the paper's Euler-angle frame of eq. 1, singular for vertical pipe): the twist
angle is measured from a frame carried from the string's reference tangent t0 (director m0) onto the
current tangent t by the smallest rotation (Rodrigues). That frame is regular for every tangent except
t = -t0 (the string turned fully back on itself), so vertical, inclined and horizontal pipe are alike.
Its geometric twist rate tau = -t0.(r' x r'') / (|r'| (|r'| + t0.r')) enters k1 = theta' + tau.
All strains are per unit reference length l: eps = |r'| - 1, kappa = r' x r'' / |r'|^2, k2 = kappa.m,
k3 = kappa.n. Reference (stress-free) strains are subtracted at each Gauss point, so an element may be
curved when stress free (mode GEN); straight isotropic pipe uses the frame-free |kappa|^2 (mode ISO).

Pure numba kernels over flat arrays, cache=True; no Python objects. Element DOF order (local 0..13):
r_i(0-2) theta_i(3) r'_i(4-6) r_j(7-9) theta_j(10) r'_j(11-13).
"""
from math import sqrt

import numpy as np
from numba import njit

from drill_twin.physics.ancf_generated import grad_gen, hess_gen, strains_gen
from drill_twin.physics.kernel_cache import drop_stale_cache

drop_stale_cache(__file__, ("ancf_generated.py",))

NDOF_NODE = 7  # coordinates per node: r (3), twist theta, r' (3)
NODE_TWIST = 3  # offset of the twist theta in a node's coordinates
NDOF_ELEM = 14
MODE_ISO = 0
MODE_GEN = 1
# fastmath flags of the hot kernels: reassociation, contraction (FMA), reciprocal and signed-zero freedom only
# (changes at round-off level); no "nnan"/"ninf" (NaN and Inf still propagate and checks on them stay) and no
# "afn" (sqrt and division stay correctly rounded)
FASTMATH = {"reassoc", "contract", "arcp", "nsz"}

# Offsets of the four Hermite shape functions' coordinates in the element vector: N1 r_i, N3 r'_i, N2 r_j, N4 r'_j.
_POS_OFF = np.array([0, 4, 7, 11], dtype=np.int64)


# ---- hand-written ISO density (straight, round pipe): gradient and Hessian, checked against SymPy (ancf_generated.hess_iso) ----
@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _iso_grad(a0, a1, a2, b0, b1, b2, t00, t01, t02, EA, EI, er):
    """Gradient part of _iso_terms in its averaged-twist form (torsion multiplier 0), on scalars so the
    caller keeps everything in registers. Returns (g_a (3), g_b (3), grad_a tau (3), grad_b tau (3), tau)."""
    S = a0 * a0 + a1 * a1 + a2 * a2
    ell = sqrt(S)
    il = 1.0 / ell
    iS = il * il
    ab = a0 * b0 + a1 * b1 + a2 * b2
    bb = b0 * b0 + b1 * b1 + b2 * b2
    C = S * bb - ab * ab
    iS2 = iS * iS
    ax = EA * (ell - 1.0 - er) * il  # axial: EA (|a| - 1 - er) a / |a|
    # bending 1/2 EI C / S^2: d/da = EI ((bb a - ab b) / S^2 - 2 C a / S^3), d/db = EI (S b - ab a) / S^2
    hb = EI * iS2
    fb = 2.0 * EI * C * iS2 * iS
    ga0 = ax * a0 + hb * (bb * a0 - ab * b0) - fb * a0
    ga1 = ax * a1 + hb * (bb * a1 - ab * b1) - fb * a1
    ga2 = ax * a2 + hb * (bb * a2 - ab * b2) - fb * a2
    gb0 = hb * (S * b0 - ab * a0)
    gb1 = hb * (S * b1 - ab * a1)
    gb2 = hb * (S * b2 - ab * a2)
    # torsion: tau = -u / D, u = t0 . (a x b), D = S + |a| t0.a
    ta = t00 * a0 + t01 * a1 + t02 * a2
    iD = 1.0 / (S + ell * ta)
    ua0 = b1 * t02 - b2 * t01; ua1 = b2 * t00 - b0 * t02; ua2 = b0 * t01 - b1 * t00
    ub0 = t01 * a2 - t02 * a1; ub1 = t02 * a0 - t00 * a2; ub2 = t00 * a1 - t01 * a0
    u = ub0 * b0 + ub1 * b1 + ub2 * b2
    ct = 2.0 + ta * il
    uD2 = u * iD * iD
    tA0 = -ua0 * iD + uD2 * (ct * a0 + ell * t00)
    tA1 = -ua1 * iD + uD2 * (ct * a1 + ell * t01)
    tA2 = -ua2 * iD + uD2 * (ct * a2 + ell * t02)
    return (ga0, ga1, ga2, gb0, gb1, gb2, tA0, tA1, tA2, -ub0 * iD, -ub1 * iD, -ub2 * iD, -u * iD)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _iso_terms(x, t00, t01, t02, EA, GJ, EI, er, k1r, g, H, want_h, avg, kt_avg, tv):
    """Gradient g (8) and, if want_h, Hessian H (8, 8) of the ISO density
    1/2 [EA (|a| - 1 - er)^2 + GJ (dp + tau - k1r)^2 + EI |a x b|^2 / |a|^4].
    avg: the element's twist rate is averaged (see element_force_core): the torsion multiplier
    GJ (k1 - k1r) is the element constant kt_avg and the GJ grad k1 grad k1^T part is left to the caller.
    tv receives grad tau (d/da, d/db). Returns tau."""
    a0 = x[0]; a1 = x[1]; a2 = x[2]
    b0 = x[3]; b1 = x[4]; b2 = x[5]
    S = a0 * a0 + a1 * a1 + a2 * a2
    ell = sqrt(S)
    il = 1.0 / ell
    iS = il * il
    ab = a0 * b0 + a1 * b1 + a2 * b2
    bb = b0 * b0 + b1 * b1 + b2 * b2
    C = S * bb - ab * ab
    # axial
    ea = EA * (ell - 1.0 - er)
    # bending: f = C / S^2
    iS2 = iS * iS
    iS3 = iS2 * iS
    Ca0 = 2.0 * (bb * a0 - ab * b0); Ca1 = 2.0 * (bb * a1 - ab * b1); Ca2 = 2.0 * (bb * a2 - ab * b2)
    Cb0 = 2.0 * (S * b0 - ab * a0); Cb1 = 2.0 * (S * b1 - ab * a1); Cb2 = 2.0 * (S * b2 - ab * a2)
    hEI = 0.5 * EI
    # torsion: tau = -u / D
    ta = t00 * a0 + t01 * a1 + t02 * a2
    D = S + ell * ta
    iD = 1.0 / D
    # u = t0 . (a x b); u_a = b x t0, u_b = t0 x a
    ua0 = b1 * t02 - b2 * t01; ua1 = b2 * t00 - b0 * t02; ua2 = b0 * t01 - b1 * t00
    ub0 = t01 * a2 - t02 * a1; ub1 = t02 * a0 - t00 * a2; ub2 = t00 * a1 - t01 * a0
    u = ub0 * b0 + ub1 * b1 + ub2 * b2
    tau = -u * iD
    ct = ta * il
    Da0 = 2.0 * a0 + ct * a0 + ell * t00; Da1 = 2.0 * a1 + ct * a1 + ell * t01; Da2 = 2.0 * a2 + ct * a2 + ell * t02
    uD2 = u * iD * iD
    tA0 = -ua0 * iD + uD2 * Da0; tA1 = -ua1 * iD + uD2 * Da1; tA2 = -ua2 * iD + uD2 * Da2
    tB0 = -ub0 * iD; tB1 = -ub1 * iD; tB2 = -ub2 * iD
    kt = kt_avg if avg else GJ * (x[7] + tau - k1r)
    gp = 0.0 if avg else GJ
    ax = ea * il
    fb = 4.0 * C * iS3
    g[0] = ax * a0 + hEI * (Ca0 * iS2 - fb * a0) + kt * tA0
    g[1] = ax * a1 + hEI * (Ca1 * iS2 - fb * a1) + kt * tA1
    g[2] = ax * a2 + hEI * (Ca2 * iS2 - fb * a2) + kt * tA2
    g[3] = hEI * Cb0 * iS2 + kt * tB0
    g[4] = hEI * Cb1 * iS2 + kt * tB1
    g[5] = hEI * Cb2 * iS2 + kt * tB2
    g[6] = 0.0
    g[7] = kt
    tv[0] = tA0
    tv[1] = tA1
    tv[2] = tA2
    tv[3] = tB0
    tv[4] = tB1
    tv[5] = tB2
    if not want_h:
        return tau
    il3 = il * iS
    iS4 = iS2 * iS2
    iD2 = iD * iD
    iD3 = iD2 * iD
    r = ea
    c4 = 4.0 * C * iS3
    c24 = 24.0 * C * iS4
    kD2 = kt * iD2
    kuD2 = kt * u * iD2
    kuD3 = 2.0 * kt * u * iD3
    kD = kt * iD
    h2 = 2.0 * hEI * iS2
    h4 = 4.0 * hEI * iS3
    ab2 = 2.0 * ab
    tail = ta * il
    tail3 = ta * il3
    EAiS = EA * iS
    ril = r * il
    ril3 = r * il3
    H[0, 0] = EAiS * a0 * a0 - ril3 * a0 * a0 + ril + h2 * (bb - b0 * b0) - h4 * (Ca0 * a0 + a0 * Ca0) - hEI * c4 + hEI * c24 * a0 * a0 + gp * tA0 * tA0 + kD2 * (ua0 * Da0 + Da0 * ua0) + kuD2 * (2.0 + (a0 * t00 + t00 * a0) * il + tail - tail3 * a0 * a0) - kuD3 * Da0 * Da0
    H[3, 3] = h2 * (S - a0 * a0) + gp * tB0 * tB0
    H[0, 3] = 0.5 * h2 * (4.0 * a0 * b0 - 2.0 * b0 * a0 - ab2) - h4 * a0 * Cb0 + gp * tA0 * tB0 + kD2 * Da0 * ub0
    H[3, 0] = H[0, 3]
    H[0, 1] = EAiS * a0 * a1 - ril3 * a0 * a1 + h2 * (-b0 * b1) - h4 * (Ca0 * a1 + a0 * Ca1) + hEI * c24 * a0 * a1 + gp * tA0 * tA1 + kD2 * (ua0 * Da1 + Da0 * ua1) + kuD2 * ((a0 * t01 + t00 * a1) * il - tail3 * a0 * a1) - kuD3 * Da0 * Da1
    H[1, 0] = H[0, 1]
    H[3, 4] = h2 * (-a0 * a1) + gp * tB0 * tB1
    H[4, 3] = H[3, 4]
    H[0, 4] = 0.5 * h2 * (4.0 * a0 * b1 - 2.0 * b0 * a1) - h4 * a0 * Cb1 + gp * tA0 * tB1 - kD * t02 + kD2 * Da0 * ub1
    H[4, 0] = H[0, 4]
    H[0, 2] = EAiS * a0 * a2 - ril3 * a0 * a2 + h2 * (-b0 * b2) - h4 * (Ca0 * a2 + a0 * Ca2) + hEI * c24 * a0 * a2 + gp * tA0 * tA2 + kD2 * (ua0 * Da2 + Da0 * ua2) + kuD2 * ((a0 * t02 + t00 * a2) * il - tail3 * a0 * a2) - kuD3 * Da0 * Da2
    H[2, 0] = H[0, 2]
    H[3, 5] = h2 * (-a0 * a2) + gp * tB0 * tB2
    H[5, 3] = H[3, 5]
    H[0, 5] = 0.5 * h2 * (4.0 * a0 * b2 - 2.0 * b0 * a2) - h4 * a0 * Cb2 + gp * tA0 * tB2 + kD * t01 + kD2 * Da0 * ub2
    H[5, 0] = H[0, 5]
    H[1, 3] = 0.5 * h2 * (4.0 * a1 * b0 - 2.0 * b1 * a0) - h4 * a1 * Cb0 + gp * tA1 * tB0 + kD * t02 + kD2 * Da1 * ub0
    H[3, 1] = H[1, 3]
    H[1, 1] = EAiS * a1 * a1 - ril3 * a1 * a1 + ril + h2 * (bb - b1 * b1) - h4 * (Ca1 * a1 + a1 * Ca1) - hEI * c4 + hEI * c24 * a1 * a1 + gp * tA1 * tA1 + kD2 * (ua1 * Da1 + Da1 * ua1) + kuD2 * (2.0 + (a1 * t01 + t01 * a1) * il + tail - tail3 * a1 * a1) - kuD3 * Da1 * Da1
    H[4, 4] = h2 * (S - a1 * a1) + gp * tB1 * tB1
    H[1, 4] = 0.5 * h2 * (4.0 * a1 * b1 - 2.0 * b1 * a1 - ab2) - h4 * a1 * Cb1 + gp * tA1 * tB1 + kD2 * Da1 * ub1
    H[4, 1] = H[1, 4]
    H[1, 2] = EAiS * a1 * a2 - ril3 * a1 * a2 + h2 * (-b1 * b2) - h4 * (Ca1 * a2 + a1 * Ca2) + hEI * c24 * a1 * a2 + gp * tA1 * tA2 + kD2 * (ua1 * Da2 + Da1 * ua2) + kuD2 * ((a1 * t02 + t01 * a2) * il - tail3 * a1 * a2) - kuD3 * Da1 * Da2
    H[2, 1] = H[1, 2]
    H[4, 5] = h2 * (-a1 * a2) + gp * tB1 * tB2
    H[5, 4] = H[4, 5]
    H[1, 5] = 0.5 * h2 * (4.0 * a1 * b2 - 2.0 * b1 * a2) - h4 * a1 * Cb2 + gp * tA1 * tB2 - kD * t00 + kD2 * Da1 * ub2
    H[5, 1] = H[1, 5]
    H[2, 3] = 0.5 * h2 * (4.0 * a2 * b0 - 2.0 * b2 * a0) - h4 * a2 * Cb0 + gp * tA2 * tB0 - kD * t01 + kD2 * Da2 * ub0
    H[3, 2] = H[2, 3]
    H[2, 4] = 0.5 * h2 * (4.0 * a2 * b1 - 2.0 * b2 * a1) - h4 * a2 * Cb1 + gp * tA2 * tB1 + kD * t00 + kD2 * Da2 * ub1
    H[4, 2] = H[2, 4]
    H[2, 2] = EAiS * a2 * a2 - ril3 * a2 * a2 + ril + h2 * (bb - b2 * b2) - h4 * (Ca2 * a2 + a2 * Ca2) - hEI * c4 + hEI * c24 * a2 * a2 + gp * tA2 * tA2 + kD2 * (ua2 * Da2 + Da2 * ua2) + kuD2 * (2.0 + (a2 * t02 + t02 * a2) * il + tail - tail3 * a2 * a2) - kuD3 * Da2 * Da2
    H[5, 5] = h2 * (S - a2 * a2) + gp * tB2 * tB2
    H[2, 5] = 0.5 * h2 * (4.0 * a2 * b2 - 2.0 * b2 * a2 - ab2) - h4 * a2 * Cb2 + gp * tA2 * tB2 + kD2 * Da2 * ub2
    H[5, 2] = H[2, 5]
    H[0, 6] = 0.0; H[6, 0] = 0.0; H[3, 6] = 0.0; H[6, 3] = 0.0
    H[0, 7] = gp * tA0; H[7, 0] = gp * tA0
    H[3, 7] = gp * tB0; H[7, 3] = gp * tB0
    H[1, 6] = 0.0; H[6, 1] = 0.0; H[4, 6] = 0.0; H[6, 4] = 0.0
    H[1, 7] = gp * tA1; H[7, 1] = gp * tA1
    H[4, 7] = gp * tB1; H[7, 4] = gp * tB1
    H[2, 6] = 0.0; H[6, 2] = 0.0; H[5, 6] = 0.0; H[6, 5] = 0.0
    H[2, 7] = gp * tA2; H[7, 2] = gp * tA2
    H[5, 7] = gp * tB2; H[7, 5] = gp * tB2
    H[6, 6] = 0.0; H[6, 7] = 0.0; H[7, 6] = 0.0
    H[7, 7] = gp
    return tau


def gauss_points(n: int):
    """Gauss-Legendre points and weights on [-1, 1]."""
    s, w = np.polynomial.legendre.leggauss(int(n))
    return np.ascontiguousarray(s), np.ascontiguousarray(w)


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _tau(x, t00, t01, t02):
    """Geometric twist rate of the transported frame, tau = -t0.(a x b) / (|a| (|a| + t0.a))."""
    a0 = x[0]; a1 = x[1]; a2 = x[2]
    b0 = x[3]; b1 = x[4]; b2 = x[5]
    ell = sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    u = t00 * (a1 * b2 - a2 * b1) + t01 * (a2 * b0 - a0 * b2) + t02 * (a0 * b1 - a1 * b0)
    return -u / (ell * (ell + t00 * a0 + t01 * a1 + t02 * a2))


@njit(cache=True, error_model="numpy")
def hermite(s, L, N, dN, ddN):
    """Hermite cubics of eq. 4 at s in [-1, 1] in the order (N1, N3, N2, N4) and their derivatives per
    unit reference length l = (s + 1) L / 2."""
    sm = s - 1.0
    sp = s + 1.0
    N[0] = sm * sm * (2.0 + s) / 4.0
    N[1] = L * sm * sm * sp / 8.0
    N[2] = sp * sp * (2.0 - s) / 4.0
    N[3] = L * sp * sp * sm / 8.0
    j = 2.0 / L
    dN[0] = j * 0.75 * (s * s - 1.0)
    dN[1] = j * L * sm * (3.0 * s + 1.0) / 8.0
    dN[2] = -dN[0]
    dN[3] = j * L * sp * (3.0 * s - 1.0) / 8.0
    j2 = j * j
    ddN[0] = j2 * 1.5 * s
    ddN[1] = j2 * L * (3.0 * s - 1.0) / 4.0
    ddN[2] = -ddN[0]
    ddN[3] = j2 * L * (3.0 * s + 1.0) / 4.0


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _locals(qe, o, s, L, N, dN, ddN, x):
    """Local variables of the density at s: x = [r' (3), r'' (3), phi, phi'], and the per-length
    derivatives dN, ddN of (N1, N3, N2, N4). Unrolled; one division per call. N is not filled."""
    iL = 1.0 / L
    d0 = 1.5 * (s * s - 1.0) * iL
    d1 = 0.25 * (s - 1.0) * (3.0 * s + 1.0)
    d3 = 0.25 * (s + 1.0) * (3.0 * s - 1.0)
    e0 = 6.0 * s * iL * iL
    e1 = (3.0 * s - 1.0) * iL
    e3 = (3.0 * s + 1.0) * iL
    dN[0] = d0
    dN[1] = d1
    dN[2] = -d0
    dN[3] = d3
    ddN[0] = e0
    ddN[1] = e1
    ddN[2] = -e0
    ddN[3] = e3
    for c in range(3):
        dr = qe[o + c] - qe[o + 7 + c]
        x[c] = d0 * dr + d1 * qe[o + 4 + c] + d3 * qe[o + 11 + c]
        x[3 + c] = e0 * dr + e1 * qe[o + 4 + c] + e3 * qe[o + 11 + c]
    x[6] = 0.5 * (1.0 - s) * qe[o + 3] + 0.5 * (1.0 + s) * qe[o + 10]
    x[7] = (qe[o + 10] - qe[o + 3]) * iL


@njit(cache=True, error_model="numpy")
def element_strains(qe, L, t0, m0, gs, out):
    o = 0
    """Strains (eps, k1, k2, k3) at the Gauss points gs of one element; out has shape (len(gs), 4).
    Used once on the stress-free configuration to get the reference strains."""
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    x = np.empty(8)
    st = np.empty(4)
    for g in range(gs.shape[0]):
        _locals(qe, o, gs[g], L, N, dN, ddN, x)
        strains_gen(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7],
                     t0[0], t0[1], t0[2], m0[0], m0[1], m0[2], st)
        for i in range(4):
            out[g, i] = st[i]


@njit(cache=True, error_model="numpy")
def element_energy(qe, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw):
    """Elastic energy of eq. 11 of one element (reference strains ref[g] subtracted). ISO mode: the
    torsion term uses the element's mean twist rate, 1/2 GJ L (kbar - kbar_ref)^2 (see element_force_core)."""
    o = 0
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    x = np.empty(8)
    st = np.empty(4)
    U = 0.0
    kbar = 0.0
    for g in range(gs.shape[0]):
        _locals(qe, o, gs[g], L, N, dN, ddN, x)
        strains_gen(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7],
                     t0[0], t0[1], t0[2], m0[0], m0[1], m0[2], st)
        e = EA * (st[0] - ref[g, 0]) ** 2
        if mode == MODE_ISO:
            e += EIm * (st[2] ** 2 + st[3] ** 2)
            kbar += 0.5 * gw[g] * (st[1] - ref[g, 1])
        else:
            e += GJ * (st[1] - ref[g, 1]) ** 2
            e += EIm * (st[2] - ref[g, 2]) ** 2 + EIn * (st[3] - ref[g, 3]) ** 2
        U += 0.5 * e * gw[g] * 0.5 * L
    if mode == MODE_ISO:
        U += 0.5 * GJ * L * kbar * kbar
    return U


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _gauss_coeffs(s, iL):
    """Per-length Hermite derivatives at s in the reduced form used by the ISO kernels: with dr = r_i - r_j,
    r' = d0 dr + d1 r'_i + d3 r'_j and r'' = e0 dr + e1 r'_i + e3 r'_j (N2 = 1 - N1, so dN2 = -dN1)."""
    return (1.5 * (s * s - 1.0) * iL, 0.25 * (s - 1.0) * (3.0 * s + 1.0), 0.25 * (s + 1.0) * (3.0 * s - 1.0),
            6.0 * s * iL * iL, (3.0 * s - 1.0) * iL, (3.0 * s + 1.0) * iL)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def element_force_iso(qe, o, L, EA, GJ, EI, t0, ref, e, gs, gw, f):
    """ISO-mode element force (see element_force_core), accumulated into f[o:o+14]. One pass over the Gauss
    points, all in registers: the axial and bending force and the mean twist rate kbar with its gradient
    vk are accumulated in the reduced coordinates (dr = r_i - r_j, r'_i, r'_j) and GJ L kbar vk is added
    at the end; the r_j force is minus the dr force."""
    t00 = t0[0]; t01 = t0[1]; t02 = t0[2]
    iL = 1.0 / L
    d0x = qe[o] - qe[o + 7]; d0y = qe[o + 1] - qe[o + 8]; d0z = qe[o + 2] - qe[o + 9]
    pix = qe[o + 4]; piy = qe[o + 5]; piz = qe[o + 6]
    pjx = qe[o + 11]; pjy = qe[o + 12]; pjz = qe[o + 13]
    kbar = (qe[o + 10] - qe[o + 3]) * iL
    Fdx = 0.0; Fdy = 0.0; Fdz = 0.0; Fix = 0.0; Fiy = 0.0; Fiz = 0.0; Fjx = 0.0; Fjy = 0.0; Fjz = 0.0
    Vdx = 0.0; Vdy = 0.0; Vdz = 0.0; Vix = 0.0; Viy = 0.0; Viz = 0.0; Vjx = 0.0; Vjy = 0.0; Vjz = 0.0
    for g in range(gs.shape[0]):
        c0, c1, c3, e0, e1, e3 = _gauss_coeffs(gs[g], iL)
        (ga0, ga1, ga2, gb0, gb1, gb2, tA0, tA1, tA2, tB0, tB1, tB2, tau) = _iso_grad(
            c0 * d0x + c1 * pix + c3 * pjx, c0 * d0y + c1 * piy + c3 * pjy, c0 * d0z + c1 * piz + c3 * pjz,
            e0 * d0x + e1 * pix + e3 * pjx, e0 * d0y + e1 * piy + e3 * pjy, e0 * d0z + e1 * piz + e3 * pjz,
            t00, t01, t02, EA, EI, ref[e, g, 0])
        hw = 0.5 * gw[g]
        kbar += hw * (tau - ref[e, g, 1])
        w = hw * L
        ga0 *= w; ga1 *= w; ga2 *= w; gb0 *= w; gb1 *= w; gb2 *= w
        Fdx += c0 * ga0 + e0 * gb0; Fdy += c0 * ga1 + e0 * gb1; Fdz += c0 * ga2 + e0 * gb2
        Fix += c1 * ga0 + e1 * gb0; Fiy += c1 * ga1 + e1 * gb1; Fiz += c1 * ga2 + e1 * gb2
        Fjx += c3 * ga0 + e3 * gb0; Fjy += c3 * ga1 + e3 * gb1; Fjz += c3 * ga2 + e3 * gb2
        tA0 *= hw; tA1 *= hw; tA2 *= hw; tB0 *= hw; tB1 *= hw; tB2 *= hw
        Vdx += c0 * tA0 + e0 * tB0; Vdy += c0 * tA1 + e0 * tB1; Vdz += c0 * tA2 + e0 * tB2
        Vix += c1 * tA0 + e1 * tB0; Viy += c1 * tA1 + e1 * tB1; Viz += c1 * tA2 + e1 * tB2
        Vjx += c3 * tA0 + e3 * tB0; Vjy += c3 * tA1 + e3 * tB1; Vjz += c3 * tA2 + e3 * tB2
    kt = GJ * kbar
    gl = kt * L
    Fdx += gl * Vdx; Fdy += gl * Vdy; Fdz += gl * Vdz
    f[o] += Fdx; f[o + 1] += Fdy; f[o + 2] += Fdz
    f[o + 3] -= kt
    f[o + 4] += Fix + gl * Vix; f[o + 5] += Fiy + gl * Viy; f[o + 6] += Fiz + gl * Viz
    f[o + 7] -= Fdx; f[o + 8] -= Fdy; f[o + 9] -= Fdz
    f[o + 10] += kt
    f[o + 11] += Fjx + gl * Vjx; f[o + 12] += Fjy + gl * Vjy; f[o + 13] += Fjz + gl * Vjz


@njit(cache=True, fastmath=True, error_model="numpy")
def element_force_core(qe, o, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, e, gs, gw, f, N, dN, ddN, x, gr, H, tv):
    """Add the elastic force dU/dq of the element whose 14 coordinates start at qe[o] into f[o:o+14]
    (eq. 11). ref[e] holds its reference strains; N..tv are scratch. Offsets, not slices: no array views.

    ISO mode (straight round pipe) uses the element's mean twist rate kbar = (theta_j - theta_i)/L + mean(tau)
    in the torsion energy 1/2 GJ L (kbar - kbar_ref)^2. With a uniform section this is what a free interior
    twist field would give (uniform k1 minimises int k1^2 for fixed ends) and it removes the spurious
    bending-torsion coupling of a linear theta against the cubic geometric twist tau (bending would stiffen
    when t0 is far from the pipe axis)."""
    if mode == MODE_ISO:
        element_force_iso(qe, o, L, EA, GJ, EIm, t0, ref, e, gs, gw, f)
        return
    iL = 1.0 / L
    for g in range(gs.shape[0]):
        _locals(qe, o, gs[g], L, N, dN, ddN, x)
        grad_gen(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], t0[0], t0[1], t0[2],
                  m0[0], m0[1], m0[2], EA, GJ, EIm, EIn, ref[e, g, 0], ref[e, g, 1], ref[e, g, 2],
                  ref[e, g, 3], gr)
        w = gw[g] * 0.5 * L
        for c in range(3):
            ga = w * gr[c]
            gb = w * gr[3 + c]
            f[o + c] += dN[0] * ga + ddN[0] * gb
            f[o + 4 + c] += dN[1] * ga + ddN[1] * gb
            f[o + 7 + c] += dN[2] * ga + ddN[2] * gb
            f[o + 11 + c] += dN[3] * ga + ddN[3] * gb
        s = gs[g]
        f[o + 3] += w * (0.5 * (1.0 - s) * gr[6] - gr[7] * iL)
        f[o + 10] += w * (0.5 * (1.0 + s) * gr[6] + gr[7] * iL)


@njit(cache=True, error_model="numpy")
def element_force(qe, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, f):
    """Elastic force dU/dq (14) of one element, eq. 11, into f (overwritten)."""
    for p in range(14):
        f[p] = 0.0
    element_force_core(qe, 0, L, EA, GJ, EIm, EIn, mode, t0, m0, ref.reshape((1, ref.shape[0], 4)), 0, gs, gw,
                       f, np.empty(4), np.empty(4), np.empty(4), np.empty(8), np.empty(8), np.empty((8, 8)),
                       np.empty(6))


# Element coordinate p -> reduced coordinate (dr = r_i - r_j, r'_i, r'_j: 0..8, -1 for the twists) and its sign.
_ZMAP = np.array([0, 1, 2, -1, 3, 4, 5, 0, 1, 2, -1, 6, 7, 8], dtype=np.int64)
_ZSGN = np.array([1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, -1.0, -1.0, -1.0, 0.0, 1.0, 1.0, 1.0])


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def iso_jacobian_reduced(qe, o, L, EA, GJ, EI, t0, ref, e, gs, gw, x, gr, H, tv, Kz, Fz, Vz, cz):
    """ISO-mode element force and Jacobian in the reduced coordinates z = (dr, r'_i, r'_j) (the density
    depends on r_i, r_j only through dr): Fz (9), the symmetric Kz (9, 9), the mean-twist gradient Vz (9);
    returns the torsion multiplier kt = GJ kbar. A first pass gets kbar (the Hessian needs it), the second
    accumulates w B^T g and w B^T H B over the Gauss points for the 6 distinct 3 x 3 blocks, then
    GJ L Vz Vz^T (see element_force_core); H's twist row and column vanish in the averaged form."""
    t00 = t0[0]; t01 = t0[1]; t02 = t0[2]
    iL = 1.0 / L
    d0x = qe[o] - qe[o + 7]; d0y = qe[o + 1] - qe[o + 8]; d0z = qe[o + 2] - qe[o + 9]
    pix = qe[o + 4]; piy = qe[o + 5]; piz = qe[o + 6]
    pjx = qe[o + 11]; pjy = qe[o + 12]; pjz = qe[o + 13]
    kbar = (qe[o + 10] - qe[o + 3]) * iL
    for g in range(gs.shape[0]):
        c0, c1, c3, e0, e1, e3 = _gauss_coeffs(gs[g], iL)
        a0 = c0 * d0x + c1 * pix + c3 * pjx; a1 = c0 * d0y + c1 * piy + c3 * pjy; a2 = c0 * d0z + c1 * piz + c3 * pjz
        b0 = e0 * d0x + e1 * pix + e3 * pjx; b1 = e0 * d0y + e1 * piy + e3 * pjy; b2 = e0 * d0z + e1 * piz + e3 * pjz
        ell = sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        u = t00 * (a1 * b2 - a2 * b1) + t01 * (a2 * b0 - a0 * b2) + t02 * (a0 * b1 - a1 * b0)
        kbar += 0.5 * gw[g] * (-u / (ell * (ell + t00 * a0 + t01 * a1 + t02 * a2)) - ref[e, g, 1])
    kt = GJ * kbar
    for i in range(9):
        Fz[i] = 0.0
        Vz[i] = 0.0
        for j in range(9):
            Kz[i, j] = 0.0
    for g in range(gs.shape[0]):
        c0, c1, c3, e0, e1, e3 = _gauss_coeffs(gs[g], iL)
        x[0] = c0 * d0x + c1 * pix + c3 * pjx; x[1] = c0 * d0y + c1 * piy + c3 * pjy
        x[2] = c0 * d0z + c1 * piz + c3 * pjz
        x[3] = e0 * d0x + e1 * pix + e3 * pjx; x[4] = e0 * d0y + e1 * piy + e3 * pjy
        x[5] = e0 * d0z + e1 * piz + e3 * pjz
        _iso_terms(x, t00, t01, t02, EA, GJ, EI, ref[e, g, 0], ref[e, g, 1], gr, H, True, True, kt, tv)
        hw = 0.5 * gw[g]
        w = hw * L
        cz[0] = c0; cz[1] = c1; cz[2] = c3; cz[3] = e0; cz[4] = e1; cz[5] = e3
        for P in range(3):
            cP = w * cz[P]
            eP = w * cz[3 + P]
            for c in range(3):
                Fz[3 * P + c] += cP * gr[c] + eP * gr[3 + c]
                Vz[3 * P + c] += hw * (cz[P] * tv[c] + cz[3 + P] * tv[3 + c])
            for Q in range(P, 3):
                cQ = cz[Q]
                eQ = cz[3 + Q]
                A = cP * cQ
                B = cP * eQ
                C = eP * cQ
                D = eP * eQ
                for c in range(3):
                    for d in range(3):
                        Kz[3 * P + c, 3 * Q + d] += (A * H[c, d] + B * H[c, 3 + d] + C * H[3 + c, d]
                                                     + D * H[3 + c, 3 + d])
    gl = GJ * L
    for i in range(9):
        vi = gl * Vz[i]
        for j in range(9):
            if j // 3 >= i // 3:
                Kz[i, j] += vi * Vz[j]
            else:
                Kz[i, j] = Kz[j, i]
    return kt


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def iso_expand(L, GJ, kt, Kz, Fz, Vz, f, K):
    """Element force f (14) and Jacobian K (14 x 14), overwritten, from the reduced ones."""
    for p in range(14):
        zp = _ZMAP[p]
        if zp >= 0:
            f[p] = _ZSGN[p] * Fz[zp]
            sp = _ZSGN[p]
            for q in range(14):
                zq = _ZMAP[q]
                K[p, q] = sp * _ZSGN[q] * Kz[zp, zq] if zq >= 0 else (GJ if q == 10 else -GJ) * sp * Vz[zp]
        else:
            f[p] = kt if p == 10 else -kt
            sg = GJ if p == 10 else -GJ
            for q in range(14):
                zq = _ZMAP[q]
                K[p, q] = sg * _ZSGN[q] * Vz[zq] if zq >= 0 else (GJ / L if q == p else -GJ / L)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _element_force_jacobian_iso(qe, o, L, EA, GJ, EI, t0, ref, e, gs, gw, f, K, x, gr, H, tv, Kz, Fz, Vz, cz):
    """ISO-mode element force f (14) and Jacobian K (14 x 14), both overwritten (see element_force_core)."""
    kt = iso_jacobian_reduced(qe, o, L, EA, GJ, EI, t0, ref, e, gs, gw, x, gr, H, tv, Kz, Fz, Vz, cz)
    iso_expand(L, GJ, kt, Kz, Fz, Vz, f, K)


@njit(cache=True, error_model="numpy")
def element_force_jacobian_core(qe, o, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, e, gs, gw, f, K,
                                N, dN, ddN, x, gr, H, Bt, Bi, tv, vk):
    """Elastic force f = dU/dq (14) and its exact Jacobian K = d2U/dq2 (14 x 14), both overwritten.
    Scratch: N, dN, ddN (4), x, gr (8), H (8, 8), Bt (14, 2) float, Bi (14, 2) int64, tv (6), vk (14)."""
    if mode == MODE_ISO:
        _element_force_jacobian_iso(qe, o, L, EA, GJ, EIm, t0, ref, e, gs, gw, f, K, x, gr, H, tv,
                                    np.empty((9, 9)), np.empty(9), np.empty(9), np.empty(6))
        return
    for p in range(14):
        f[p] = 0.0
        for q in range(14):
            K[p, q] = 0.0
    for g in range(gs.shape[0]):
        _locals(qe, o, gs[g], L, N, dN, ddN, x)
        hess_gen(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], t0[0], t0[1], t0[2],
                  m0[0], m0[1], m0[2], EA, GJ, EIm, EIn, ref[e, g, 0], ref[e, g, 1], ref[e, g, 2], ref[e, g, 3], gr, H)
        for i in range(8):
            for j in range(i + 1, 8):
                H[j, i] = H[i, j]
        w = gw[g] * 0.5 * L
        s = gs[g]
        for k in range(4):
            ok = _POS_OFF[k]
            for c in range(3):
                Bi[ok + c, 0] = c
                Bi[ok + c, 1] = 3 + c
                Bt[ok + c, 0] = dN[k]
                Bt[ok + c, 1] = ddN[k]
        Bi[3, 0] = 6
        Bi[3, 1] = 7
        Bt[3, 0] = 0.5 * (1.0 - s)
        Bt[3, 1] = -1.0 / L
        Bi[10, 0] = 6
        Bi[10, 1] = 7
        Bt[10, 0] = 0.5 * (1.0 + s)
        Bt[10, 1] = 1.0 / L
        for p in range(14):
            i0 = Bi[p, 0]
            i1 = Bi[p, 1]
            u0 = w * Bt[p, 0]
            u1 = w * Bt[p, 1]
            f[p] += u0 * gr[i0] + u1 * gr[i1]
            h0 = H[i0]
            h1 = H[i1]
            for q in range(p, 14):
                j0 = Bi[q, 0]
                j1 = Bi[q, 1]
                v0 = Bt[q, 0]
                v1 = Bt[q, 1]
                K[p, q] += u0 * (h0[j0] * v0 + h0[j1] * v1) + u1 * (h1[j0] * v0 + h1[j1] * v1)
    for p in range(14):
        for q in range(p + 1, 14):
            K[q, p] = K[p, q]


@njit(cache=True, error_model="numpy")
def element_force_jacobian(qe, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, f, K):
    """Elastic force f = dU/dq (14) and its exact Jacobian K = d2U/dq2 (14 x 14), both overwritten."""
    element_force_jacobian_core(qe, 0, L, EA, GJ, EIm, EIn, mode, t0, m0, ref.reshape((1, ref.shape[0], 4)), 0,
                                gs, gw, f, K,
                                np.empty(4), np.empty(4), np.empty(4), np.empty(8), np.empty(8),
                                np.zeros((8, 8)), np.empty((14, 2)), np.empty((14, 2), dtype=np.int64),
                                np.empty(6), np.empty(14))


@njit(cache=True, error_model="numpy")
def element_mass(L, rho_a, rho_j, rho_i, added_a, t_lat, gs, gw, M):
    """Constant element mass matrix (14 x 14): rho A N^T N for the axis, added fluid mass added_a (kg/m)
    on the motion normal to t_lat (the element's reference tangent), rho I N'^T N' the section's bending
    rotary inertia, rho J_p for the twist (eq. 6 with the frame's geometric velocity terms left out, so M is
    constant and can be factored once; element_rotary has them). Use >= 4 Gauss points (exact for the cubic
    products)."""
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    for p in range(14):
        for q in range(14):
            M[p, q] = 0.0
    for g in range(gs.shape[0]):
        s = gs[g]
        hermite(s, L, N, dN, ddN)
        w = gw[g] * 0.5 * L
        for k in range(4):
            ok = _POS_OFF[k]
            for l in range(4):
                ol = _POS_OFF[l]
                nn = w * N[k] * N[l]
                dd = w * dN[k] * dN[l]
                for c in range(3):
                    for d in range(3):
                        lat = (1.0 if c == d else 0.0) - t_lat[c] * t_lat[d]
                        v = nn * added_a * lat
                        if c == d:
                            v += nn * rho_a + dd * rho_i
                        M[ok + c, ol + d] += v
        n5 = 0.5 * (1.0 - s)
        n6 = 0.5 * (1.0 + s)
        M[3, 3] += w * rho_j * n5 * n5
        M[3, 10] += w * rho_j * n5 * n6
        M[10, 3] += w * rho_j * n5 * n6
        M[10, 10] += w * rho_j * n6 * n6


@njit(cache=True, error_model="numpy")
def element_line_load(L, wvec, gs, gw, Q):
    """Consistent generalised force (14) of a distributed load wvec (N/m, e.g. buoyed weight w_b g_hat)."""
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    for p in range(14):
        Q[p] = 0.0
    for g in range(gs.shape[0]):
        hermite(gs[g], L, N, dN, ddN)
        w = gw[g] * 0.5 * L
        for k in range(4):
            for c in range(3):
                Q[_POS_OFF[k] + c] += w * N[k] * wvec[c]


# ---- velocity-dependent rotary inertia (eq. 6 J terms with their q dependence, eq. 21) --------------------
# The section's kinetic energy is 1/2 rho I |r'_dot|^2 (bending rotary inertia, constant, in element_mass) plus
# 1/2 rho J w^2 with w the spin of the material frame about the pipe axis. With the twist measured from the
# frame carried from t0 onto t by the smallest rotation (see the module docstring), that spin is
#     w = theta_dot + g(a) . a_dot,     g(a) = -(t0 x a) / (|a| (|a| + t0.a)),   a = r',
# the time analogue of the twist rate k1 = theta' + g(a) . r'' used by the elastic force (the same frame seen
# along l or along t). So rho J w^2 = q_dot^T (rho J c c^T) q_dot with c = N_theta + B_a^T g(a): the mass matrix
# depends on q through g(a) only, and the Lagrange equations give the quadratic-velocity force of eq. 21,
#     h(q, v) = M_dot v - dT/dq = rho J [w B_a^T (G - G^T) a_dot + c (a_dot . G a_dot)],   G = dg/da,
# whose first term is the gyroscopic coupling (for a straight shaft along t0, G - G^T = -[t0]x: the classical
# spin * polar-inertia gyroscopic matrix on the lateral slopes). Exact for a round section (J_yy = J_zz), as a
# drill pipe is; the m/n split of eq. 6 for non-round sections is not carried (bending rotary inertia uses
# |r'_dot|^2, the Rayleigh-beam form, which differs from rho I |t_dot|^2 by O(axial strain)).


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _spin_connection(a0, a1, a2, t0, g, G):
    """g(a) = -(t0 x a) / D, D = |a| (|a| + t0.a), and its Jacobian G[i, j] = dg_i / da_j."""
    ell = sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    ta = t0[0] * a0 + t0[1] * a1 + t0[2] * a2
    D = ell * (ell + ta)
    iD = 1.0 / D
    w0 = t0[1] * a2 - t0[2] * a1
    w1 = t0[2] * a0 - t0[0] * a2
    w2 = t0[0] * a1 - t0[1] * a0
    g[0] = -w0 * iD
    g[1] = -w1 * iD
    g[2] = -w2 * iD
    # dD/da = a (2 |a| + t0.a) / |a| + |a| t0
    f = (2.0 * ell + ta) / ell
    dD0 = a0 * f + ell * t0[0]
    dD1 = a1 * f + ell * t0[1]
    dD2 = a2 * f + ell * t0[2]
    # d(t0 x a)/da = [t0]x
    G[0, 0] = 0.0
    G[0, 1] = t0[2] * iD
    G[0, 2] = -t0[1] * iD
    G[1, 0] = -t0[2] * iD
    G[1, 1] = 0.0
    G[1, 2] = t0[0] * iD
    G[2, 0] = t0[1] * iD
    G[2, 1] = -t0[0] * iD
    G[2, 2] = 0.0
    iD2 = iD * iD
    G[0, 0] += w0 * dD0 * iD2
    G[0, 1] += w0 * dD1 * iD2
    G[0, 2] += w0 * dD2 * iD2
    G[1, 0] += w1 * dD0 * iD2
    G[1, 1] += w1 * dD1 * iD2
    G[1, 2] += w1 * dD2 * iD2
    G[2, 0] += w2 * dD0 * iD2
    G[2, 1] += w2 * dD1 * iD2
    G[2, 2] += w2 * dD2 * iD2


@njit(cache=True, fastmath=True, error_model="numpy")
def rotary_point(q, v, base, poff, pw, npos, toff, tw, nth, t0, scale, M, tq, hv, C, c, u, cd, bA, g, G):
    """One quadrature point (or a lumped node) of the spin kinetic energy 1/2 scale w^2: the slope a is
    sum_k pw[k] q[base + poff[k] : +3], the twist rate theta_dot sum_k tw[k] v[base + toff[k]]. Adds to the
    local (14) arrays: M += scale c c^T, tq += dT/dq = scale w B^T G^T a_dot, hv += h (see above),
    C += dh/dv = scale [B^T A a_dot c^T + w B^T A B + c (a_dot^T (G + G^T) B)], A = G - G^T. Returns w."""
    a0 = 0.0; a1 = 0.0; a2 = 0.0
    d0 = 0.0; d1 = 0.0; d2 = 0.0
    for k in range(npos):
        o = base + poff[k]
        a0 += pw[k] * q[o]
        a1 += pw[k] * q[o + 1]
        a2 += pw[k] * q[o + 2]
        d0 += pw[k] * v[o]
        d1 += pw[k] * v[o + 1]
        d2 += pw[k] * v[o + 2]
    th = 0.0
    for k in range(nth):
        th += tw[k] * v[base + toff[k]]
    _spin_connection(a0, a1, a2, t0, g, G)
    w = th + g[0] * d0 + g[1] * d1 + g[2] * d2
    Gv0 = G[0, 0] * d0 + G[0, 1] * d1 + G[0, 2] * d2
    Gv1 = G[1, 0] * d0 + G[1, 1] * d1 + G[1, 2] * d2
    Gv2 = G[2, 0] * d0 + G[2, 1] * d1 + G[2, 2] * d2
    GT0 = G[0, 0] * d0 + G[1, 0] * d1 + G[2, 0] * d2
    GT1 = G[0, 1] * d0 + G[1, 1] * d1 + G[2, 1] * d2
    GT2 = G[0, 2] * d0 + G[1, 2] * d1 + G[2, 2] * d2
    aGa = d0 * Gv0 + d1 * Gv1 + d2 * Gv2
    for p in range(14):
        c[p] = 0.0
        u[p] = 0.0
        cd[p] = 0.0
        bA[p] = 0.0
    for k in range(nth):
        c[toff[k]] += tw[k]
    for k in range(npos):
        o = poff[k]
        c[o] += pw[k] * g[0]
        c[o + 1] += pw[k] * g[1]
        c[o + 2] += pw[k] * g[2]
        u[o] += pw[k] * GT0
        u[o + 1] += pw[k] * GT1
        u[o + 2] += pw[k] * GT2
        cd[o] += pw[k] * Gv0
        cd[o + 1] += pw[k] * Gv1
        cd[o + 2] += pw[k] * Gv2
        bA[o] += pw[k] * (Gv0 - GT0)  # B^T (G - G^T) a_dot
        bA[o + 1] += pw[k] * (Gv1 - GT1)
        bA[o + 2] += pw[k] * (Gv2 - GT2)
    sw = scale * w
    for p in range(14):
        tq[p] += sw * u[p]
        hv[p] += sw * bA[p] + scale * aGa * c[p]
        sc = scale * c[p]
        sb = scale * bA[p]
        for r in range(14):
            M[p, r] += sc * c[r]
            C[p, r] += sb * c[r] + sc * (u[r] + cd[r])
    for k in range(npos):
        ok = poff[k]
        for l in range(npos):
            ol = poff[l]
            f = sw * pw[k] * pw[l]
            for i in range(3):
                for j in range(3):
                    C[ok + i, ol + j] += f * (G[i, j] - G[j, i])
    return w


@njit(cache=True, error_model="numpy")
def element_rotary(q, v, o, L, rho_j, t0, gs, gw, M, tq, hv, C):
    """Spin kinetic energy terms of one element (coordinates q[o:o+14], velocities v[o:o+14]): the
    q-dependent rotary mass rho J c c^T (M), dT/dq (tq), the quadratic-velocity force h = -Q_v (hv) and
    dh/dv (C), all overwritten (14, 14 x 14). See the block comment above _spin_connection."""
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    c = np.empty(14)
    u = np.empty(14)
    cd = np.empty(14)
    bA = np.empty(14)
    g = np.empty(3)
    G = np.empty((3, 3))
    tw = np.empty(2)
    toff = np.array([3, 10], dtype=np.int64)
    for p in range(14):
        tq[p] = 0.0
        hv[p] = 0.0
        for r in range(14):
            M[p, r] = 0.0
            C[p, r] = 0.0
    for k in range(gs.shape[0]):
        s = gs[k]
        hermite(s, L, N, dN, ddN)
        tw[0] = 0.5 * (1.0 - s)
        tw[1] = 0.5 * (1.0 + s)
        rotary_point(q, v, o, _POS_OFF, dN, 4, toff, tw, 2, t0, rho_j * gw[k] * 0.5 * L, M, tq, hv, C,
                      c, u, cd, bA, g, G)
