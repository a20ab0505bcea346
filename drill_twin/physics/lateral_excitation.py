"""Lateral excitation laws of the ANCF string (scene section `excitation:`), chosen by name from
EXCITATION_LAWS: one numba residual function and one band-Jacobian function per law, over flat arrays in
the interleaved (u, v) layout of drill_twin.physics.ancf_residual (coordinate j of the beam at state index
off + 2j, its velocity at off + 2j + 1; residual rows off + 2j + 1 hold (M v')_j + f_j).

Law `mass_imbalance` (a BHA / collar section whose centre of mass sits e off its axis: bent or eccentric-bore
collars, an offset MWD or motor rotor; Jansen 1991, Vlajic et al. 2014 for the rotor-stator rig). Point p
lumps an eccentric mass m at node i: its centre of mass is at r + e d(theta), with r the node position,
theta the node's twist (the pipe's own spin angle, ANCF coordinate 7 i + 3) and

    d(theta)  = cos(theta + phi) n1 + sin(theta + phi) n2,   d_perp = dd/dtheta = -sin(.) n1 + cos(.) n2,

(n1, n2, t) a right-handed frame of the hole cross-section at the node (t the downhole hole-axis tangent:
positive spin turns d forward), theta the node's twist from the reference configuration (state y), phi the
phase of the heavy side from n1 there. The mass m itself is already in the
string's mass (a section's weight does not change when its centre of mass moves); the offset adds to the
kinetic energy T = 1/2 m |r' + e theta' d_perp|^2 and to the potential V = -m e g . d. Lagrange's equations
give the terms added to the residual (inertia and internal force on the left, U = m e, I_e = m e^2):

    rows of r (x, y, z):  U (theta'' d_perp - theta'^2 d)                  (centrifugal force U theta'^2 d)
    row of theta:         U d_perp . r'' + I_e theta'' - U g . d_perp       (inertial coupling, gravity torque)

In steady spin at Omega the node feels the rotating centrifugal force m e Omega^2 d exactly. The frame
(n1, n2) is the hole's, fixed in time: the force is normal to the hole axis rather than to the bent pipe's
tangent (the difference is the pipe's slope against the hole axis, a few mrad). Buoyancy acts on the
section's geometric centre and gives no torque; g is the gravity vector (m/s^2, in the model frame).

Per-point parameter rows (EX_* columns of a (n_points, EX_COLS) array): node, U, I_e, phi, n1 (3), n2 (3).

Law `lateral_kick` (a lateral shock on the BHA: the bit catching a ledge, a stabiliser hitting a washout's
edge, the blow that sets a collar whirling). Point p pushes node i with a force pulse of peak F over
t0 <= t <= t0 + T, a raised cosine (Hann) in time,

    f(t) = F s(t) d,   s(t) = 1/2 (1 - cos(2 pi (t - t0) / T))  inside the pulse, 0 outside,

whose impulse is F T / 2 per point. The raised cosine is chosen over a half-sine or a rectangle because s and
its first derivative are continuous at both ends (s = s' = 0): a jump in the load (rectangle) or in its rate
(half-sine) is a discontinuity the BDF integrator resolves only by cutting its step and its order there; with
s in C^1 the pulse is one smooth input that the step control resolves like any other fast load (keep
T a few steps long: the solver still has to see it, so T >= ~5 ms). The direction d lies in the hole
cross-section, either
- fixed (mode 0): at angle a from the high side, positive in the pipe's spin sense (right-handed about the
  downhole tangent t, clockwise looking downhole): d = cos(a) h + sin(a) t x h with h = -n1 (the high side),
  i.e. d = -cos(a) n1 - sin(a) n2; or
- tangential (mode 1, sense sigma = +1 forward with the spin, -1 backward against it): normal to the node's
  lateral offset (u, v) from the hole axis, d = sigma (-v n1 + u n2) / rho with rho = sqrt(u^2 + v^2 + eps^2);
  eps (a fraction of the clearance) keeps d smooth through the axis, where the tangent has no direction.
  (u, v) = (u0 + delta . n1, v0 + delta . n2): the reference node's offset (u0, v0) from the hole axis point
  where the frame was taken plus the node's displacement delta (state rows off + 2 (7 i + k), k = 0, 1, 2);
  exact where the hole axis is straight across the node's axial motion.
The load enters the residual as -f on the rows of r (residual = inertia + internal force - load); it does
not depend on y' (no inertial terms), and the fixed direction not on y either (its Jacobian is zero).

Per-point parameter rows (KX_* columns of a (n_points, KX_COLS) array): node, F, t0, T, mode, a or sigma,
n1 (3), n2 (3), u0, v0, eps.

To add a law: its two functions here and a row in EXCITATION_LAWS; the scene's `excitation.law` choices
and drill_twin.models.ancf_excitation read the table. Every law's residual kernel is
f(off, t, y, yp, fixed, ex, g, res) and its band-Jacobian kernel f(off, t, y, yp, fixed, ex, g, cj, uband, ab),
t the residual's time (s).
"""
from __future__ import annotations

import numpy as np
from numba import njit



def column_offsets(*widths):
    """Offsets of consecutive column groups of the given widths, and the total column count last: a
    parameter row's layout from its field list, not by hand numbering."""
    out, at = [], 0
    for w in widths:
        out.append(at)
        at += int(w)
    return (*out, at)


# mass_imbalance rows: node, U = m e, I_e = m e^2, phase, n1 (3), n2 (3)
EX_NODE, EX_U, EX_IE, EX_PHASE, EX_N1, EX_N2, EX_COLS = column_offsets(1, 1, 1, 1, 3, 3)
# lateral_kick rows: node, peak force, start, duration, mode, angle or sense, n1 (3), n2 (3), u0, v0, eps
(KX_NODE, KX_F, KX_T0, KX_DUR, KX_MODE, KX_DIR, KX_N1, KX_N2, KX_U0, KX_V0, KX_EPS,
 KX_COLS) = column_offsets(1, 1, 1, 1, 1, 1, 3, 3, 1, 1, 1)
KICK_MODES = {"angle": 0, "tangential": 1}


@njit(cache=True)
def imbalance_residual(off, t, y, yp, fixed, ex, g, res):
    """Add the mass-imbalance terms (module docstring) of every row of ex to res."""
    for p in range(ex.shape[0]):
        i = int(ex[p, EX_NODE])
        U, ie, ph = ex[p, EX_U], ex[p, EX_IE], ex[p, EX_PHASE]
        jt = 7 * i + 3
        th = y[off + 2 * jt] + ph
        w = y[off + 2 * jt + 1]
        wd = yp[off + 2 * jt + 1]
        c, s = np.cos(th), np.sin(th)
        gdp = 0.0
        dpa = 0.0
        for k in range(3):
            n1, n2 = ex[p, EX_N1 + k], ex[p, EX_N2 + k]
            d = c * n1 + s * n2
            dp = -s * n1 + c * n2
            gdp += g[k] * dp
            dpa += dp * yp[off + 2 * (7 * i + k) + 1]
            if not fixed[7 * i + k]:
                res[off + 2 * (7 * i + k) + 1] += U * (wd * dp - w * w * d)
        if not fixed[jt]:
            res[off + 2 * jt + 1] += U * dpa + ie * wd - U * gdp


@njit(cache=True)
def imbalance_band_jacobian(off, t, y, yp, fixed, ex, g, cj, uband, ab):
    """Add d/dy + cj d/dy' of the mass-imbalance terms to the compact band ab[uband + r - c, c]."""
    for p in range(ex.shape[0]):
        i = int(ex[p, EX_NODE])
        U, ie, ph = ex[p, EX_U], ex[p, EX_IE], ex[p, EX_PHASE]
        jt = 7 * i + 3
        cu, cv = off + 2 * jt, off + 2 * jt + 1  # the twist's displacement and velocity columns
        th = y[cu] + ph
        w = y[cv]
        wd = yp[cv]
        c, s = np.cos(th), np.sin(th)
        gd = 0.0
        da = 0.0
        for k in range(3):
            n1, n2 = ex[p, EX_N1 + k], ex[p, EX_N2 + k]
            d = c * n1 + s * n2
            dp = -s * n1 + c * n2
            gd += g[k] * d
            ck = off + 2 * (7 * i + k) + 1  # velocity column of r_k (y' there is r_k'')
            da += d * yp[ck]
            if not fixed[7 * i + k]:
                r = ck
                ab[uband + r - cu, cu] += U * (-wd * d - w * w * dp)  # d/dtheta
                ab[uband + r - cv, cv] += -2.0 * U * w * d + cj * U * dp  # d/dtheta' + cj d/dtheta''
        if not fixed[jt]:
            r = off + 2 * jt + 1
            ab[uband + r - cu, cu] += -U * da + U * gd  # d/dtheta of U d_perp . r'' - U g . d_perp
            ab[uband + r - cv, cv] += cj * ie
            for k in range(3):
                n1, n2 = ex[p, EX_N1 + k], ex[p, EX_N2 + k]
                ck = off + 2 * (7 * i + k) + 1
                ab[uband + r - ck, ck] += cj * U * (-s * n1 + c * n2)


@njit(cache=True)
def kick_pulse(t, t0, dur):
    """s(t) of the raised-cosine pulse (module docstring): 1/2 (1 - cos(2 pi (t - t0) / T)) on [t0, t0 + T]."""
    if t <= t0 or t >= t0 + dur:
        return 0.0
    return 0.5 * (1.0 - np.cos(2.0 * np.pi * (t - t0) / dur))


@njit(cache=True)
def _kick_lateral(off, y, ex, p, i):
    """(u, v) of node i: its offset from the hole axis in the row's frame (module docstring)."""
    u, v = ex[p, KX_U0], ex[p, KX_V0]
    for k in range(3):
        dk = y[off + 2 * (7 * i + k)]
        u += dk * ex[p, KX_N1 + k]
        v += dk * ex[p, KX_N2 + k]
    return u, v


@njit(cache=True)
def kick_residual(off, t, y, yp, fixed, ex, g, res):
    """Subtract the kick force f(t) (module docstring) of every row of ex from the force rows of its node."""
    for p in range(ex.shape[0]):
        s = kick_pulse(t, ex[p, KX_T0], ex[p, KX_DUR])
        if s == 0.0:
            continue
        i = int(ex[p, KX_NODE])
        F = ex[p, KX_F] * s
        if ex[p, KX_MODE] == 0.0:
            a = ex[p, KX_DIR]
            c1, c2 = -np.cos(a), -np.sin(a)
        else:
            u, v = _kick_lateral(off, y, ex, p, i)
            rho = np.sqrt(u * u + v * v + ex[p, KX_EPS] ** 2)
            c1, c2 = -ex[p, KX_DIR] * v / rho, ex[p, KX_DIR] * u / rho
        for k in range(3):
            if not fixed[7 * i + k]:
                res[off + 2 * (7 * i + k) + 1] -= F * (c1 * ex[p, KX_N1 + k] + c2 * ex[p, KX_N2 + k])


@njit(cache=True)
def kick_band_jacobian(off, t, y, yp, fixed, ex, g, cj, uband, ab):
    """Add d/dy of the kick terms to the compact band ab[uband + r - c, c] (tangential mode only: the fixed
    direction does not depend on the state, and no mode on y')."""
    for p in range(ex.shape[0]):
        s = kick_pulse(t, ex[p, KX_T0], ex[p, KX_DUR])
        if s == 0.0 or ex[p, KX_MODE] == 0.0:
            continue
        i = int(ex[p, KX_NODE])
        F = ex[p, KX_F] * s * ex[p, KX_DIR]
        u, v = _kick_lateral(off, y, ex, p, i)
        rho = np.sqrt(u * u + v * v + ex[p, KX_EPS] ** 2)
        r3 = rho * rho * rho
        for k in range(3):
            if fixed[7 * i + k]:
                continue
            n1k, n2k = ex[p, KX_N1 + k], ex[p, KX_N2 + k]
            dk = -v * n1k + u * n2k
            fu = F * (n2k / rho - dk * u / r3)  # d f_k / d u
            fv = F * (-n1k / rho - dk * v / r3)  # d f_k / d v
            r = off + 2 * (7 * i + k) + 1
            for j in range(3):
                c = off + 2 * (7 * i + j)
                ab[uband + r - c, c] -= fu * ex[p, KX_N1 + j] + fv * ex[p, KX_N2 + j]


def kick_impulse_ns(force_n, duration_s):
    """F T / 2: the impulse of one raised-cosine kick (N s)."""
    return 0.5 * float(force_n) * float(duration_s)


# name -> (residual kernel, band-Jacobian kernel, what it is); "none": no excitation
EXCITATION_LAWS = {
    "none": (None, None, "no lateral excitation"),
    "mass_imbalance": (imbalance_residual, imbalance_band_jacobian,
                       "eccentric mass m e at stated MDs: centrifugal force m e Omega^2 turning with the pipe's "
                       "spin angle, its inertial coupling and gravity torque"),
    "lateral_kick": (kick_residual, kick_band_jacobian,
                     "raised-cosine force pulses at stated MDs: peak force, start, duration, in a fixed direction "
                     "from the high side or tangential (forward or backward) to the node's lateral offset"),
}


def centrifugal_force_n(mass_kg, eccentricity_m, spin_rad_s):
    """m e Omega^2: the rotating force of an imbalance in steady spin (N)."""
    return float(mass_kg) * float(eccentricity_m) * float(spin_rad_s) ** 2


__all__ = ["EXCITATION_LAWS", "EX_COLS", "EX_NODE", "EX_U", "EX_IE", "EX_PHASE", "EX_N1", "EX_N2",
           "imbalance_residual", "imbalance_band_jacobian", "centrifugal_force_n", "KX_COLS", "KX_NODE", "KX_F",
           "KX_T0", "KX_DUR", "KX_MODE", "KX_DIR", "KX_N1", "KX_N2", "KX_U0", "KX_V0", "KX_EPS", "KICK_MODES",
           "kick_pulse", "kick_residual", "kick_band_jacobian", "kick_impulse_ns"]
