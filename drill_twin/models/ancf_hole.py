"""ANCF string dynamics inside the wellbore (paper section 2.3, M q'' + D q' + f(q) - Q(q, q') = 0) in the
residual form IDA integrates (drill_twin.solve.residual_bdf): the beam of drill_twin.models.ancf_beam, the
wall contact of drill_twin.physics.ancf_contact at its check points, a wellhead lateral spring and a spin
drive on one node's twist.

Unknowns are displacements from the reference configuration, u = q - q_ref, and velocities v, interleaved
per coordinate y = [u_0, v_0, u_1, v_1, ...] so the Jacobian stays banded (half band 2 x 13 + 1 = 27).
Absolute positions of kilometres would make rtol meaningless for millimetre lateral motion; u keeps it.

    res[2j]     = u_j' - v_j
    res[2j + 1] = (M v')_j + (D v)_j + f_int,j(q) - Q_j(q, v)        (held coordinates: v_j = 0)

This is the dynamic core of the ANCF rung; the rig boundaries of the twin (hook via drill line, top drive
eqs. 16-17, bit-rock eqs. 18-19) are not on it yet: the spin drive is a kinematic stand-in (a torsional
spring-damper to the commanded angle) and the axial load is whatever the beam's holds and loads give.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from drill_twin.physics import ancf_contact as AC
from drill_twin.physics import ancf_hole_force as HF
from drill_twin.physics.ancf_assembly import BAND, band_matvec
from drill_twin.physics.ancf_assembly import assemble_force_of as asm_force_of
from drill_twin.physics.ancf_element import NDOF_NODE, NODE_TWIST
from drill_twin.physics.ancf_residual import HALF_BAND, block_band_jacobian, block_residual


class AncfInHole:
    """beam: AncfBeam (loads, holds, damping set); cp: check points (physics.ancf_contact.check_point_table);
    axis: (points, unit directions, lengths) of the hole-axis polyline (physics.contact.hole_axis_polyline);
    contact_prm: physics.contact parameter vector. wellhead: (node, lateral stiffness N/m) pulling that node
    to the hole axis; drive: (node, stiffness N m/rad, damping N m s/rad, speed rad/s) on that node's twist."""

    def __init__(self, beam, cp, axis, contact_prm, *, wellhead=None, drive=None, seg=None):
        self.beam = beam
        self.n = beam.n
        self.neq = 2 * self.n
        self.lband = self.uband = HALF_BAND
        self.cp = np.ascontiguousarray(cp, dtype=float)
        self.pts, self.dirs, self.lens = (np.ascontiguousarray(a, dtype=float) for a in axis)
        self.prm = np.ascontiguousarray(contact_prm, dtype=float)
        self.seg = np.zeros(self.cp.shape[0], dtype=np.int64)
        if seg is None:
            self._init_segments()
        else:  # the caller knows each point's hole-axis segment (e.g. from its MD)
            self.seg[:] = seg
        self.M = beam.mass_band()
        self.D = beam.damping_band()
        self._wh = np.full(HF.WH_COLS, -1.0)
        self._dr = np.full(HF.DR_COLS, -1.0)
        self.wellhead = wellhead
        self.drive = drive
        self.excitation = None  # optional drill_twin.models.ancf_excitation.LateralExcitation (y'-dependent)
        self.fixed = beam.fixed.copy()
        npt = self.cp.shape[0]
        self.fn = np.zeros(npt)
        self.delta = np.zeros(npt)
        self.torque = np.zeros(npt)
        self._q = np.empty(self.n)
        self._v = np.empty(self.n)
        self._a = np.empty(self.n)
        self._Q = np.empty(self.n)
        self.net_force = np.empty(self.n)
        self._Mv = np.empty(self.n)
        self._Dv = np.empty(self.n)
        self.stiffness_band = np.empty((2 * BAND + 1, self.n))
        self.damping_band = np.empty((2 * BAND + 1, self.n))
        self._wellhead_P = np.eye(3) - np.outer(self.dirs[0], self.dirs[0])  # normal to the hole axis at the top

    @property
    def wellhead(self):
        """(node, lateral stiffness N/m) or None."""
        return self._wellhead

    @wellhead.setter
    def wellhead(self, value):
        self._wellhead = value
        self._wh[:] = -1.0
        if value is not None:
            self._wh[HF.WH_NODE], self._wh[HF.WH_K] = value[0], value[1]

    @property
    def drive(self):
        """(node, stiffness N m/rad, damping N m s/rad, speed rad/s) or None."""
        return self._drive

    @drive.setter
    def drive(self, value):
        self._drive = value
        self._dr[:] = -1.0
        if value is not None:
            self._dr[HF.DR_NODE], self._dr[HF.DR_K], self._dr[HF.DR_C], self._dr[HF.DR_W] = value

    def _init_segments(self):
        """Each check point's hole-axis segment from its reference position (then tracked in the kernel)."""
        from drill_twin.physics.ancf_element import hermite

        N, dN, ddN = np.empty(4), np.empty(4), np.empty(4)
        q = self.beam.q_ref
        for p, row in enumerate(self.cp):
            e, s = int(row[AC.CP_ELEM]), row[AC.CP_S]
            hermite(s, self.beam.L[e], N, dN, ddN)
            o = NDOF_NODE * e
            x = N[0] * q[o:o + 3] + N[1] * q[o + 4:o + 7] + N[2] * q[o + 7:o + 10] + N[3] * q[o + 11:o + 14]
            d = []
            for k in range(self.dirs.shape[0]):
                sc = np.clip((x - self.pts[k]) @ self.dirs[k], 0.0, self.lens[k])
                d.append(np.linalg.norm(x - self.pts[k] - sc * self.dirs[k]))
            self.seg[p] = int(np.argmin(d))

    # -- state ----------------------------------------------------------------------------------------
    def split(self, y):
        """(q, v) of a state vector."""
        return self.beam.q_ref + y[0::2], y[1::2]

    def state(self, q, v) -> np.ndarray:
        y = np.empty(self.neq)
        y[0::2] = np.asarray(q, float) - self.beam.q_ref
        y[1::2] = v
        return y

    def forces(self, t, q, v, want_jac):
        """Net force f_int + D v - Q (Q: loads, contact, wellhead, drive) in self.net_force; with want_jac the band
        of d/dq in self.stiffness_band (stiffness incl. contact) and of d/dv in self.damping_band (damping incl.
        contact). These three arrays are the hole model's public outputs, overwritten by each call."""
        b = self.beam
        f = self.net_force
        if not want_jac and not b.moments:  # the same terms in one kernel (drill_twin.physics.ancf_hole_force)
            HF.hole_net_force(t, q, v, b.L, b.EA, b.GJ, b.EIm, b.EIn, b.mode, b.t0, b.m0, b.ref, b.gs, b.gw,
                              b.Q_const, self.D, self.cp, self.seg, self.pts, self.dirs, self.lens, self.prm, self._wh,
                              self._wellhead_P, self._dr, f, self._Dv, self._Q, self.stiffness_band, self.fn,
                              self.delta, self.torque)
            return
        if want_jac:
            fi, abK = b.internal_force_jacobian(q)
            f[:] = fi
            self.stiffness_band[:] = abK
        else:
            b.internal_force(q, out=f)
        f -= b.external_force(q)
        band_matvec(self.D, v, self._Dv)
        f += self._Dv
        Q = self._Q
        Q[:] = 0.0
        if want_jac:  # (without it the bands are neither read nor written: no zero fill per residual)
            self.damping_band[:] = self.D
        AC.assemble_contact(q, v, b.L, self.cp, self.seg, self.pts, self.dirs, self.lens, self.prm, Q,
                            self.stiffness_band, self.damping_band, want_jac, self.fn, self.delta, self.torque)
        f -= Q
        HF.add_rig_springs(t, q, v, self._wh, self._wellhead_P, self.pts, self._dr, f, self.stiffness_band,
                           self.damping_band, want_jac)

    def end_twist_forces(self, t, q, v):
        """(f_3, f_(7 (nn - 1) + 3)): the net force f_int + D v - Q (as forces gives it) on the twist of the first
        and of the last node only, from the two end elements and their check points instead of the whole string
        (a rung's outputs read just these: the torque into the string's top and the torque on the bit). No
        side effect on the contact state (each point starts from its current hole-axis segment guess)."""
        b = self.beam
        if getattr(self, "_ends", None) is None:
            elems = np.unique(np.array([0, b.ne - 1], dtype=np.int64))
            rows = np.flatnonzero(np.isin(self.cp[:, AC.CP_ELEM].astype(np.int64), elems))
            self._ends = (elems, rows, np.ascontiguousarray(self.cp[rows]), np.zeros(rows.size, dtype=np.int64),
                          np.empty(b.n), np.zeros(b.n), np.empty(rows.size), np.empty(rows.size),
                          np.empty(rows.size))
        elems, rows, cp, seg, f, Q, fn, delta, tq = self._ends
        seg[:] = self.seg[rows]
        asm_force_of(elems, q, b.L, b.EA, b.GJ, b.EIm, b.EIn, b.mode, b.t0, b.m0, b.ref, b.gs, b.gw, f)
        Q[:] = 0.0
        AC.assemble_contact(q, v, b.L, cp, seg, self.pts, self.dirs, self.lens, self.prm, Q, self.stiffness_band, self.damping_band,
                            False, fn, delta, tq)
        ext = b.external_force(q)
        out = []
        for j in (NODE_TWIST, NDOF_NODE * (b.nn - 1) + NODE_TWIST):
            lo, hi = max(0, j - BAND), min(self.n, j + BAND + 1)
            dv = float(self.D[BAND + j - np.arange(lo, hi), np.arange(lo, hi)] @ v[lo:hi])
            out.append(float(f[j] - ext[j] + dv - Q[j] + HF.drive_force(t, q, v, self._dr, j)))
        return out[0], out[1]

    # -- residual form ---------------------------------------------------------------------------------
    def residual(self, t, y, yp, res):
        q, v = self.split(y)
        self.forces(t, q, v, False)
        block_residual(0, self.n, y, yp, self.M, self.net_force, self.fixed, res)
        if self.excitation is not None:
            self.excitation.add_residual(0, t, y, yp, self.fixed, res)

    def residual_band_jacobian(self, t, y, yp, cj, ab):
        """dres/dy + cj dres/dyp into compact band storage ab[uband + i - j, j], shape (2 HALF_BAND + 1, 2n):
        O(n x bandwidth) memory and fill (drill_twin.physics.ancf_residual)."""
        q, v = self.split(y)
        self.forces(t, q, v, True)
        ab[:] = 0.0
        block_band_jacobian(0, self.n, cj, self.stiffness_band, self.damping_band, self.M, self.fixed, self.uband, ab)
        if self.excitation is not None:
            self.excitation.add_band_jacobian(0, t, y, yp, self.fixed, cj, self.uband, ab)

    def jacobian(self, t, y, yp, cj, J):
        """J = dres/dy + cj dres/dyp in the band of a dense (2n, 2n) array (small models, tests; the
        integrator takes residual_band_jacobian)."""
        ab = np.zeros((self.lband + self.uband + 1, self.neq))
        self.residual_band_jacobian(t, y, yp, cj, ab)
        U = self.uband
        for j in range(self.neq):
            lo, hi = max(0, j - U), min(self.neq, j + self.lband + 1)
            J[lo:hi, j] = ab[U + lo - j:U + hi - j, j]

    residual_jacobian = jacobian  # dense form of drill_twin.models.rung.TwinModel's residual form

    def consistent_yp(self, t, y) -> np.ndarray:
        """y' with u' = v and M v' = Q - f (held coordinates at rest)."""
        q, v = self.split(y)
        self.forces(t, q, v, False)
        Mh = self.M.copy()  # held coordinates: identity rows and columns (at rest)
        for j in np.flatnonzero(self.fixed):
            lo, hi = max(0, j - BAND), min(self.n, j + BAND + 1)
            for i in range(lo, hi):
                Mh[BAND + i - j, j] = 0.0
                Mh[BAND + j - i, i] = 0.0
            Mh[BAND, j] = 1.0
        rhs = np.where(self.fixed, 0.0, -self.net_force)
        acc = scipy.linalg.solve_banded((BAND, BAND), Mh, rhs, check_finite=False)
        yp = np.empty(self.neq)
        yp[0::2] = v
        yp[1::2] = acc
        if self.excitation is not None:  # its terms are linear in y': Newton on res(y') with A = d res / d y'
            n_ab = self.lband + self.uband + 1
            a1, a0 = np.zeros((n_ab, self.neq)), np.zeros((n_ab, self.neq))
            self.residual_band_jacobian(t, y, yp, 1.0, a1)
            self.residual_band_jacobian(t, y, yp, 0.0, a0)
            A = a1 - a0
            U = self.uband
            held = 2 * np.flatnonzero(self.fixed) + 1
            for r in held:
                for c in range(max(0, r - self.lband), min(self.neq, r + U + 1)):
                    A[U + r - c, c] = 0.0
                A[U, r] = 1.0
            res = np.empty(self.neq)
            for _ in range(2):
                self.residual(t, y, yp, res)
                res[held] = 0.0
                yp = yp - scipy.linalg.solve_banded((self.lband, self.uband), A, res, check_finite=False)
        return yp

    def contact_state(self, y):
        """(normal force, penetration, torque) per check point at y."""
        q, v = self.split(y)
        self.forces(0.0, q, v, False)
        return self.fn.copy(), self.delta.copy(), self.torque.copy()
