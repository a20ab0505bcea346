"""Wellbore contact on the ANCF string: the point law of drill_twin.physics.contact at check points of the
elements, assembled into generalised forces and their band Jacobians (eqs. 13-15 on the coordinates of
drill_twin.physics.ancf_element, 7 per node [r, theta, r']).

A check point sits on element e at s in [-1, 1] (s = -1: node e, a tool joint; Gauss points for the pipe
body) with check radius r_c, friction mu_k/mu_s and the hole radius R there. Its position and velocity are
the Hermite interpolations x = sum N_k q_k, its spin w the linear interpolation of the twist rates (eq. 4);
the generalised force is Q = N^T F on the position/slope coordinates and W^T T on the twist coordinates, and
the Jacobians are N^T (dF/dx) N and so on: exact, because the point law's derivatives are.

Band storage as drill_twin.physics.ancf_assembly: ab[BAND + i - j, j] = A[i, j].
"""
from __future__ import annotations

import numpy as np
from numba import njit

from drill_twin.physics.ancf_assembly import BAND
from drill_twin.physics.ancf_element import NDOF_NODE, hermite
from drill_twin.physics.contact import nearest_segment, point_contact
from drill_twin.physics.kernel_cache import drop_stale_cache

drop_stale_cache(__file__, ("contact.py", "smooth.py", "ancf_element.py", "ancf_generated.py"))

# check-point table columns (cp, shape (n_points, CP_COLS))
CP_ELEM = 0  # element index
CP_S = 1  # local coordinate in [-1, 1]
CP_RC = 2  # check radius r_c, m
CP_RH = 3  # hole radius R there, m
CP_MUK = 4
CP_MUS = 5
CP_COLS = 6

_POS_OFF = (0, 4, 7, 11)  # element offsets of the (N1, N3, N2, N4) coordinate triples


@njit(cache=True)
def assemble_contact(q, v, L, cp, seg, pts, dirs, lens, prm, Q, abK, abC, want_jac, fn_out, delta_out, tq_out):
    """Add the wall's generalised forces of all check points to Q; with want_jac subtract dQ/dq from abK and
    dQ/dv from abC (the Jacobian of the residual f_int - Q). seg (int, per point) holds each point's hole-
    axis segment guess and is updated. fn_out, delta_out, tq_out: per point normal force, penetration and
    torque about the hole axis. Returns the summed normal force. (The loop is compiled twice, with want_jac a
    constant, so the residual's loop carries none of the Jacobian code.)"""
    if want_jac:
        return _assemble(q, v, L, cp, seg, pts, dirs, lens, prm, Q, abK, abC, True, fn_out, delta_out, tq_out)
    return _assemble(q, v, L, cp, seg, pts, dirs, lens, prm, Q, abK, abC, False, fn_out, delta_out, tq_out)


@njit(cache=True, inline="always")
def _assemble(q, v, L, cp, seg, pts, dirs, lens, prm, Q, abK, abC, want_jac, fn_out, delta_out, tq_out):
    """assemble_contact's loop (inlined into it twice)."""
    N = np.empty(4)
    dN = np.empty(4)
    ddN = np.empty(4)
    x = np.empty(3)
    xv = np.empty(3)
    F = np.empty(3)
    dF_dx = np.empty((3, 3))
    dF_dv = np.empty((3, 3))
    dF_dw = np.empty(3)
    dT_dx = np.empty(3)
    dT_dv = np.empty(3)
    a = np.empty(3)
    t = np.empty(3)
    Wt = np.empty(2)
    total = 0.0
    for p in range(cp.shape[0]):
        e = int(cp[p, CP_ELEM])
        s = cp[p, CP_S]
        base = NDOF_NODE * e
        hermite(s, L[e], N, dN, ddN)
        Wt[0] = 0.5 * (1.0 - s)
        Wt[1] = 0.5 * (1.0 + s)
        for i in range(3):
            x[i] = 0.0
            xv[i] = 0.0
        for k in range(4):
            o = base + _POS_OFF[k]
            for i in range(3):
                x[i] += N[k] * q[o + i]
                xv[i] += N[k] * v[o + i]
        w = Wt[0] * v[base + 3] + Wt[1] * v[base + 10]
        k_seg = nearest_segment(x, pts, dirs, lens, seg[p], 2)
        seg[p] = k_seg
        for i in range(3):
            a[i] = pts[k_seg, i]
            t[i] = dirs[k_seg, i]
        tq, fn, delta, dT_dw = point_contact(x, xv, w, a, t, cp[p, CP_RH], cp[p, CP_RC], cp[p, CP_MUK],
                                             cp[p, CP_MUS], prm, F, dF_dx, dF_dv, dF_dw, dT_dx, dT_dv, want_jac)
        fn_out[p] = fn
        delta_out[p] = delta
        tq_out[p] = tq
        total += fn
        if fn == 0.0:
            continue
        for k in range(4):
            o = base + _POS_OFF[k]
            for i in range(3):
                Q[o + i] += N[k] * F[i]
        Q[base + 3] += Wt[0] * tq
        Q[base + 10] += Wt[1] * tq
        if not want_jac:
            continue
        for k in range(4):
            ok = base + _POS_OFF[k]
            for m in range(4):
                om = base + _POS_OFF[m]
                nn = N[k] * N[m]
                for i in range(3):
                    for j in range(3):
                        abK[BAND + ok + i - (om + j), om + j] -= nn * dF_dx[i, j]
                        abC[BAND + ok + i - (om + j), om + j] -= nn * dF_dv[i, j]
            for m in range(2):
                om = base + 3 + 7 * m
                for i in range(3):
                    # force on positions from the spin rate; torque from positions and velocities
                    abC[BAND + ok + i - om, om] -= N[k] * Wt[m] * dF_dw[i]
                    abK[BAND + om - (ok + i), ok + i] -= Wt[m] * N[k] * dT_dx[i]
                    abC[BAND + om - (ok + i), ok + i] -= Wt[m] * N[k] * dT_dv[i]
        for m in range(2):
            om = base + 3 + 7 * m
            for n in range(2):
                on = base + 3 + 7 * n
                abC[BAND + om - on, on] -= Wt[m] * Wt[n] * dT_dw
    return total


def check_point_table(lengths_m, od_m, contact_radius_m, hole_diameter_m, friction, static_friction,
                      pipe_body_points: int = 2) -> np.ndarray:
    """Check points of a string of elements (one value per element of each array): one at each element's top
    node (s = -1) and one at the bottom node of the last element (the bit) with the element's contact radius
    (tool-joint OD / 2 for pipe; collar, stabiliser or bit OD / 2 in the BHA), and pipe_body_points Gauss
    points per element with the body OD / 2. Hole radius and friction of the element's hole section."""
    from drill_twin.physics.ancf_element import gauss_points

    n = len(lengths_m)
    od, rc, hd = (np.asarray(a, float) for a in (od_m, contact_radius_m, hole_diameter_m))
    mk, ms = np.asarray(friction, float), np.asarray(static_friction, float)
    rows = []
    gs = gauss_points(pipe_body_points)[0] if pipe_body_points > 0 else np.zeros(0)
    for e in range(n):
        rows.append((e, -1.0, rc[e], 0.5 * hd[e], mk[e], ms[e]))
        for s in gs:
            rows.append((e, float(s), 0.5 * od[e], 0.5 * hd[e], mk[e], ms[e]))
    rows.append((n - 1, 1.0, rc[-1], 0.5 * hd[-1], mk[-1], ms[-1]))
    return np.ascontiguousarray(np.array(rows, dtype=float).reshape(-1, CP_COLS))
