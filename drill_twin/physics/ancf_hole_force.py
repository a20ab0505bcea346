"""The net force of the ANCF string in the hole on the residual path, in one kernel: f = f_int(q) - Q_const + D v
- Q_wall(q, v) + wellhead spring + spin drive (drill_twin.models.ancf_hole.AncfInHole.forces without the
Jacobian; paper section 2.3, M q'' + D q' + f(q) - Q(q, q') = 0, wall contact eqs. 13-15). The terms and their
order of summation are those of the step-by-step path, so the two agree to rounding; one call in place of
about ten saves the Python and dispatch overhead of a residual (bench ancf-twin, case 3).

Parameter vectors: wellhead WH_* (node < 0: none), drive DR_* (node < 0: none). Numba kernel, cache=True.
"""
from __future__ import annotations

from numba import njit

from drill_twin.physics.ancf_assembly import BAND, assemble_force, band_matvec
from drill_twin.physics.ancf_contact import assemble_contact
from drill_twin.physics.ancf_element import NDOF_NODE, NODE_TWIST
from drill_twin.physics.kernel_cache import drop_stale_cache

drop_stale_cache(__file__, ("ancf_assembly.py", "ancf_contact.py", "contact.py", "smooth.py", "ancf_element.py",
                            "ancf_generated.py"))

WH_NODE, WH_K, WH_COLS = 0, 1, 2  # wellhead: node pulled to the hole axis, lateral stiffness N/m
DR_NODE, DR_K, DR_C, DR_W, DR_COLS = 0, 1, 2, 3, 4  # drive on a node's twist: N m/rad, N m s/rad, rad/s


@njit(cache=True)
def hole_net_force(t, q, v, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, Qc, D, cp, seg, pts, dirs, lens, prm,
                   wh, whP, dr, f, Dv, Q, abK, fn_out, delta_out, tq_out):
    """f = f_int(q) - Qc + D v - Q_wall + k P (x_wh - a_0) - (k_d (w t - theta_d) + c_d (w - theta_d')) into f
    (overwritten); Dv, Q scratch (D v and the wall's generalised force on return); the contact's per-point
    fn_out, delta_out, tq_out and segment guesses seg updated as by assemble_contact. abK: any band array (not
    written: no Jacobian)."""
    n = f.shape[0]
    assemble_force(q, L, EA, GJ, EIm, EIn, mode, t0, m0, ref, gs, gw, f)
    for i in range(n):
        f[i] -= Qc[i]
    band_matvec(D, v, Dv)
    for i in range(n):
        f[i] += Dv[i]
        Q[i] = 0.0
    assemble_contact(q, v, L, cp, seg, pts, dirs, lens, prm, Q, abK, abK, False, fn_out, delta_out, tq_out)
    for i in range(n):
        f[i] -= Q[i]
    add_rig_springs(t, q, v, wh, whP, pts, dr, f, abK, abK, False)


@njit(cache=True)
def add_rig_springs(t, q, v, wh, whP, pts, dr, f, abK, abC, want_jac):
    """Add the wellhead spring k P (x_wh - a_0) and the spin drive -(k_d (w t - theta_d) + c_d (w - theta_d')) to f,
    and with want_jac their bands to abK (d/dq) and abC (d/dv) (band row BAND + i - j holds entry (i, j)). The one
    place these two terms are written: the residual kernel above and AncfInHole.forces both call it."""
    if wh[WH_NODE] >= 0.0:
        o = NDOF_NODE * int(wh[WH_NODE])
        k = wh[WH_K]
        for i in range(3):
            acc = 0.0
            for j in range(3):
                acc += whP[i, j] * (q[o + j] - pts[0, j])
            f[o + i] += k * acc
            if want_jac:
                for j in range(3):
                    abK[BAND + i - j, o + j] += k * whP[i, j]
    if dr[DR_NODE] >= 0.0:
        o = NDOF_NODE * int(dr[DR_NODE]) + NODE_TWIST
        kd, cd, w = dr[DR_K], dr[DR_C], dr[DR_W]
        f[o] -= kd * (w * t - q[o]) + cd * (w - v[o])
        if want_jac:
            abK[BAND, o] += kd
            abC[BAND, o] += cd


@njit(cache=True)
def drive_force(t, q, v, dr, j):
    """The spin drive's term in row j of the net force (0 where j is not the driven twist): the end-twist outputs
    read it without the whole force."""
    if dr[DR_NODE] < 0.0 or NDOF_NODE * int(dr[DR_NODE]) + NODE_TWIST != j:
        return 0.0
    return -(dr[DR_K] * (dr[DR_W] * t - q[j]) + dr[DR_C] * (dr[DR_W] - v[j]))
