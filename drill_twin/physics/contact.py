"""Wellbore contact, "point to cylinder" (paper section 2.1, eqs. 13-15): the force and torque the hole wall
puts on one check point of the string, with their exact derivatives.

A check point is a point of the string axis with a check radius r_c (tool-joint, pipe-body, collar,
stabiliser or bit OD / 2). The hole near it is a straight cylinder of radius R about the axis line through
`a` along unit `t` (one segment of the hole-axis polyline, drill_twin.physics.contact.hole_axis_polyline
builds it from the well path). With the radial vector rho = (I - t t^T)(x - a), distance d = |rho| and
outward unit e = rho / d:

    penetration    delta = d - (R - r_c)                          (eq. 13: > 0 in contact)
    rate           delta_dot = e . v                              (the wall does not move)
    normal force   f_n = k s^e1 + c g(delta_dot) s^e3,  s = softplus(delta; eps_c)   (eq. 13, smooth onset;
                   for e3 = 0 the damper is switched on by the onset's step sigmoid(delta; eps_c) instead)
                   g(u) = u (u^2 + v_d^2)^((e2 - 1) / 2) -> sign(u) |u|^e2 (smooth at 0; = u for e2 = 1)
                   f_n is clipped at 0 (the damper never pulls the pipe onto the wall)
    contact point  x + r_c e on the pipe surface; its velocity v_c = v + w r_c (t x e), w the pipe's spin
                   about the hole axis (rad/s), so rotation enters the slip
    slip velocity  v_t = v_c - (e . v_c) e                        (eq. 14)
    friction       F_t = -mu(q) f_n v_t / q,  q = sqrt(|v_t|^2 + eps_v^2)           (eq. 15, regularised)
                   mu(q) = mu_k + (mu_s - mu_k) exp(-(q - eps_v) / v_s)  (static -> kinetic)
    force on the pipe   F = -f_n e + F_t
    torque about t      T = r_c F_t . (t x e)

The spin axis is the hole axis t, not the pipe tangent: they differ by the angle of the pipe in its
clearance (about clearance / span), and the choice keeps the point law a function of (x, v, w) alone, so
its Jacobian is exact and cheap. The friction laws follow drill_twin.physics.axial_torsional's wall
friction (same static/kinetic decay and regularisation), so the rungs agree on a pipe sliding on the wall.

Numba kernels over flat arrays, cache=True. Parameter vector layout C_* below.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from drill_twin.physics.kernel_cache import drop_stale_cache
from drill_twin.physics.smooth import sigmoid, softplus

drop_stale_cache(__file__, ("smooth.py",))

# --- contact law parameters (flat vector, C_COLS) ---
C_K = 0  # stiffness k, N/m^e1
C_E1 = 1  # stiffness exponent e1
C_C = 2  # damping c, N s^e2 / m^(e2 + e3)
C_E2 = 3  # damping velocity exponent e2
C_E3 = 4  # damping indentation exponent e3
C_EPS = 5  # contact onset width eps_c, m
C_VD = 6  # damping-velocity regularisation v_d, m/s
C_EPS_V = 7  # friction regularisation eps_v, m/s
C_V_S = 8  # static -> kinetic decay velocity v_s, m/s
C_COLS = 9


@njit(cache=True)
def normal_law(delta, ddot, prm):
    """(f_n, df_n/d delta, df_n/d delta_dot) of eq. 13 with the smooth onset (see module doc)."""
    eps = prm[C_EPS]
    s = softplus(delta, eps)
    ds = sigmoid(delta, eps)
    k, e1, c, e2, e3 = prm[C_K], prm[C_E1], prm[C_C], prm[C_E2], prm[C_E3]
    # linear exponents (the defaults) without pow: s**1 = s and s**0 = 1 exactly, so the values are the same
    if e1 == 1.0:
        fk = k * s
        dfk = k * e1 * ds
    else:
        fk = k * s**e1
        dfk = k * e1 * s ** (e1 - 1.0) * ds
    fn, dfd, dfv = fk, dfk, 0.0
    if c > 0.0:
        if e2 == 1.0:  # g = u, g' = 1 (the general form's second term is exactly 0 there)
            g = ddot
            dg = 1.0
        else:
            vd2 = prm[C_VD] ** 2
            base = ddot * ddot + vd2
            g = ddot * base ** (0.5 * (e2 - 1.0))
            dg = base ** (0.5 * (e2 - 1.0)) + ddot * (e2 - 1.0) * ddot * base ** (0.5 * (e2 - 3.0))
        if e3 > 0.0:
            h = s**e3
            dh = e3 * s ** (e3 - 1.0) * ds
        else:  # e3 = 0: plain damping, switched on with the contact (the onset's step)
            h = ds
            dh = ds * (1.0 - ds) / eps
        fn += c * g * h
        dfd += c * g * dh
        dfv = c * dg * h
    if fn <= 0.0:
        return 0.0, 0.0, 0.0
    return fn, dfd, dfv


@njit(cache=True)
def friction_coefficient(q, mu_k, mu_s, eps_v, v_s):
    """(mu(q), dmu/dq) on the regularised slip speed q >= eps_v: mu_s at rest, mu_k when sliding fast."""
    ex = np.exp(-(q - eps_v) / v_s)
    return mu_k + (mu_s - mu_k) * ex, -(mu_s - mu_k) * ex / v_s


@njit(cache=True, inline="always")  # inlined into the assembly loops: no call, no array refcounts per point
def point_contact(x, v, w, a, t, R, rc, mu_k, mu_s, prm, F, dF_dx, dF_dv, dF_dw, dT_dx, dT_dv, want_jac):
    """Wall force F (3, on the pipe) and torque about t of one check point at x (velocity v, spin w) in the
    cylinder (a, t, R); returns (torque T, f_n, delta). With want_jac the exact derivatives dF/dx, dF/dv
    (3x3), dF/dw (3), dT/dx, dT/dv (3) and dT/dw (return slot 3) are filled.

    Returns (T, f_n, delta, dT/dw)."""
    # radial geometry
    xa0, xa1, xa2 = x[0] - a[0], x[1] - a[1], x[2] - a[2]
    ax = xa0 * t[0] + xa1 * t[1] + xa2 * t[2]
    r0, r1, r2 = xa0 - ax * t[0], xa1 - ax * t[1], xa2 - ax * t[2]
    d = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    for i in range(3):
        F[i] = 0.0
    if want_jac:
        for i in range(3):
            dF_dw[i] = 0.0
            dT_dx[i] = 0.0
            dT_dv[i] = 0.0
            for j in range(3):
                dF_dx[i, j] = 0.0
                dF_dv[i, j] = 0.0
    delta = d - (R - rc)
    if d < 1e-12 * max(R, 1e-3) or delta < -30.0 * prm[C_EPS]:
        return 0.0, 0.0, delta, 0.0
    # scalars, no heap arrays on the residual path (e, s = t x e, contact-point velocity vc, slip vt)
    e0, e1, e2 = r0 / d, r1 / d, r2 / d
    ddot = e0 * v[0] + e1 * v[1] + e2 * v[2]
    fn, fn_d, fn_v = normal_law(delta, ddot, prm)
    if fn == 0.0:
        return 0.0, 0.0, delta, 0.0
    # circumferential direction s = t x e and the contact point's velocity
    s0 = t[1] * e2 - t[2] * e1
    s1 = t[2] * e0 - t[0] * e2
    s2 = t[0] * e1 - t[1] * e0
    wr = w * rc
    vc0 = v[0] + wr * s0
    vc1 = v[1] + wr * s1
    vc2 = v[2] + wr * s2
    en = e0 * vc0 + e1 * vc1 + e2 * vc2
    vt0 = vc0 - en * e0
    vt1 = vc1 - en * e1
    vt2 = vc2 - en * e2
    u2 = vt0 * vt0 + vt1 * vt1 + vt2 * vt2
    eps_v = prm[C_EPS_V]
    q = np.sqrt(u2 + eps_v * eps_v)
    mu, dmu = friction_coefficient(q, mu_k, mu_s, eps_v, prm[C_V_S])
    g = mu / q  # friction force = -fn g vt
    F[0] = -fn * e0 - fn * g * vt0
    F[1] = -fn * e1 - fn * g * vt1
    F[2] = -fn * e2 - fn * g * vt2
    tq = 0.0
    tq += -fn * g * vt0 * s0
    tq += -fn * g * vt1 * s1
    tq += -fn * g * vt2 * s2
    tq *= rc
    if not want_jac:
        return tq, fn, delta, 0.0
    # --- derivatives (small arrays: the Jacobian path is called about 15 times less often) ---
    e = np.empty(3)
    e[0], e[1], e[2] = e0, e1, e2
    s = np.empty(3)
    s[0], s[1], s[2] = s0, s1, s2
    vc = np.empty(3)
    vc[0], vc[1], vc[2] = vc0, vc1, vc2
    vt = np.empty(3)
    vt[0], vt[1], vt[2] = vt0, vt1, vt2
    # De = de/dx = (P_t - e e^T) / d (symmetric)
    De = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            De[i, j] = ((1.0 if i == j else 0.0) - t[i] * t[j] - e[i] * e[j]) / d
    # dfn/dx = fn_d e^T + fn_v v^T De ; dfn/dv = fn_v e^T
    dfn_dx = np.empty(3)
    for j in range(3):
        dfn_dx[j] = fn_d * e[j] + fn_v * (v[0] * De[0, j] + v[1] * De[1, j] + v[2] * De[2, j])
    # ds/dx = [t]x De
    Ds = np.empty((3, 3))
    for j in range(3):
        Ds[0, j] = t[1] * De[2, j] - t[2] * De[1, j]
        Ds[1, j] = t[2] * De[0, j] - t[0] * De[2, j]
        Ds[2, j] = t[0] * De[1, j] - t[1] * De[0, j]
    # dvt/dx = P_e (w rc Ds) - en De - e (vc^T De); dvt/dv = P_e; dvt/dw = rc s
    Dvt_x = np.empty((3, 3))
    for j in range(3):
        # w rc Ds[:, j] projected off e
        c0 = w * rc * Ds[0, j]
        c1 = w * rc * Ds[1, j]
        c2 = w * rc * Ds[2, j]
        ec = e[0] * c0 + e[1] * c1 + e[2] * c2
        vde = vc[0] * De[0, j] + vc[1] * De[1, j] + vc[2] * De[2, j]
        Dvt_x[0, j] = c0 - ec * e[0] - en * De[0, j] - e[0] * vde
        Dvt_x[1, j] = c1 - ec * e[1] - en * De[1, j] - e[1] * vde
        Dvt_x[2, j] = c2 - ec * e[2] - en * De[2, j] - e[2] * vde
    # dg/dvt = (dmu/q - mu/q^2) (1/q) vt^T
    gq = (dmu / q - mu / (q * q)) / q
    # dFt = -vt (g dfn + fn gq vt^T dvt) - fn g dvt
    ff = np.empty(3)  # friction force
    for i in range(3):
        ff[i] = -fn * g * vt[i]
    for j in range(3):
        # column j of d(vt)/dx and the scalar vt . dvt_j
        vdv = vt[0] * Dvt_x[0, j] + vt[1] * Dvt_x[1, j] + vt[2] * Dvt_x[2, j]
        sc = g * dfn_dx[j] + fn * gq * vdv
        for i in range(3):
            dF_dx[i, j] = -e[i] * dfn_dx[j] - fn * De[i, j] - vt[i] * sc - fn * g * Dvt_x[i, j]
    # dv: dvt/dv = P_e
    for j in range(3):
        # column j of P_e
        vdv = vt[j] - (vt[0] * e[0] + vt[1] * e[1] + vt[2] * e[2]) * e[j]  # = vt_j (vt is normal to e)
        sc = g * fn_v * e[j] + fn * gq * vdv
        for i in range(3):
            pe = (1.0 if i == j else 0.0) - e[i] * e[j]
            dF_dv[i, j] = -e[i] * fn_v * e[j] - vt[i] * sc - fn * g * pe
    # dw: dvt/dw = rc s (s is normal to e)
    vds = rc * (vt[0] * s[0] + vt[1] * s[1] + vt[2] * s[2])
    for i in range(3):
        dF_dw[i] = -vt[i] * fn * gq * vds - fn * g * rc * s[i]
    # torque T = rc ff . s: dT = rc (s^T dff + ff^T ds)
    for j in range(3):
        acc_x = 0.0
        acc_v = 0.0
        for i in range(3):
            dffx = dF_dx[i, j] + e[i] * dfn_dx[j] + fn * De[i, j]  # friction part of dF/dx
            dffv = dF_dv[i, j] + e[i] * fn_v * e[j]
            acc_x += s[i] * dffx + ff[i] * Ds[i, j]
            acc_v += s[i] * dffv
        dT_dx[j] = rc * acc_x
        dT_dv[j] = rc * acc_v
    dtw = 0.0
    for i in range(3):
        dtw += s[i] * dF_dw[i]
    return tq, fn, delta, rc * dtw


def contact_parameters(stiffness_n_m: float, *, e1: float = 1.0, damping: float = 0.0, e2: float = 1.0,
                       e3: float = 0.0, onset_m: float = 1e-4, damping_velocity_m_s: float = 1e-3,
                       friction_regularisation_m_s: float = 2e-3, stribeck_velocity_m_s: float = 0.05) -> np.ndarray:
    """Parameter vector (C_*) of the contact law."""
    p = np.zeros(C_COLS)
    p[C_K], p[C_E1], p[C_C], p[C_E2], p[C_E3] = stiffness_n_m, e1, damping, e2, e3
    p[C_EPS], p[C_VD], p[C_EPS_V], p[C_V_S] = onset_m, damping_velocity_m_s, friction_regularisation_m_s, stribeck_velocity_m_s
    return p


def contact_parameters_from_section(sec, friction_regularisation_m_s: float, stribeck_velocity_m_s: float) -> np.ndarray:
    """Parameter vector from the scene's `contact:` section (drill_twin.scene.twin_sections.CONTACT_FIELDS)."""
    return contact_parameters(sec.stiffness_n_m, e1=sec.stiffness_exponent, damping=sec.damping,
                              e2=sec.damping_velocity_exponent, e3=sec.damping_indentation_exponent,
                              onset_m=sec.onset_m, damping_velocity_m_s=sec.damping_velocity_scale_m_s,
                              friction_regularisation_m_s=friction_regularisation_m_s,
                              stribeck_velocity_m_s=stribeck_velocity_m_s)


def point_contact_py(x, v, w, a, t, R, rc, mu_k, mu_s, prm, want_jac=True) -> dict:
    """point_contact with its outputs as a dict (tests, outputs; not for hot loops)."""
    F = np.zeros(3)
    dF_dx, dF_dv = np.zeros((3, 3)), np.zeros((3, 3))
    dF_dw, dT_dx, dT_dv = np.zeros(3), np.zeros(3), np.zeros(3)
    tq, fn, delta, dT_dw = point_contact(np.asarray(x, float), np.asarray(v, float), float(w), np.asarray(a, float),
                                         np.asarray(t, float), float(R), float(rc), float(mu_k), float(mu_s),
                                         np.asarray(prm, float), F, dF_dx, dF_dv, dF_dw, dT_dx, dT_dv, want_jac)
    return {"F": F, "T": tq, "fn": fn, "delta": delta, "dF_dx": dF_dx, "dF_dv": dF_dv, "dF_dw": dF_dw,
            "dT_dx": dT_dx, "dT_dv": dT_dv, "dT_dw": dT_dw}


def hole_axis_polyline(path, md_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hole axis as a polyline through the well path at md_m: (points (n, 3), unit directions of the
    n - 1 segments, segment lengths). Any drill_twin.well.WellPath-like object with position(md).

    A chord of length l in a bend of radius R_b sits l^2 / (8 R_b) inside the arc: 0.22 mm for 1 m chords
    at 3 deg/30 m, ten times a typical penetration N/k. Space the points so that this sag stays well below
    the penetrations that matter (0.25 m: 14 um at 3 deg/30 m)."""
    md = np.asarray(md_m, float)
    pts = np.asarray(path.position(md), float)
    d = np.diff(pts, axis=0)
    ln = np.linalg.norm(d, axis=1)
    return pts, d / ln[:, None], ln


@njit(cache=True)
def nearest_segment(x, pts, dirs, lens, guess, window):
    """Index of the hole-axis segment whose span holds the projection of x (searching guess +- window);
    the nearest by distance if none does."""
    n = dirs.shape[0]
    lo = max(0, guess - window)
    hi = min(n, guess + window + 1)
    best, best_d = guess if guess < n else n - 1, 1e300
    for k in range(lo, hi):
        s = 0.0
        for i in range(3):
            s += (x[i] - pts[k, i]) * dirs[k, i]
        sc = min(max(s, 0.0), lens[k])
        dd = 0.0
        for i in range(3):
            r = x[i] - pts[k, i] - sc * dirs[k, i]
            dd += r * r
        if dd < best_d - 1e-15:
            best_d = dd
            best = k
    return best
