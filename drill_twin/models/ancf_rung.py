"""The ANCF rung of the twin (model.fidelity: ancf): the paper's string of ANCF elements inside the wellbore
(section 2, drill_twin.models.ancf_hole: beam, wall contact at check points, wellhead lateral spring) with
the rig boundaries of the axial-torsional rung, in the residual form IDA integrates (drill_twin.models.rung
TwinModel, form = "residual"):

- hook through the drill line (drill_twin.physics.hoist): line stretch d' = t0 . v_top - v_hook, line force
  k d + c (t0 . v_top - v_hook) up the top node's tangent t0, block weight down, block mass along t0;
- top drive eqs. 16-17 on the top node's twist (drill_twin.physics.top_drive): voltage, rpm (PI) and
  kinematic modes, the converter's current limit; motor current and PI integral are states;
- bit-rock eqs. 18-19 on the bottom node (drill_twin.physics.bit_rock, friction_laws): WOB from the gap
  (bit axial displacement along the hole minus the drilled length; lobes, bounce, contact damping), bit
  torque from the scene's law, ROP moving the hole bottom (drilled length is a state, lobe phase (c, s)
  too); the bit held laterally by the hole bottom (a spring of bit_rock.contact_stiffness to the hole axis
  while the bit is on bottom, switched with the contact's smooth onset);
- buoyed weight, added fluid mass normal to the current tangent (drill_twin.physics.ancf_residual.
  added_mass_band, fluid.added_mass_coefficient x the displaced mud per metre), damping: structural
  (model.structural_damping x the reference stiffness) and mud (model.axial_damping on the node positions,
  model.torsional_damping on the twist, per metre of tributary length).
- lateral excitation from the scene's `excitation:` section (drill_twin.models.ancf_excitation, laws of
  drill_twin.physics.lateral_excitation), in the residual and its analytic band Jacobian; the static start
  leaves it out (the rotating load starts at t = 0 from the unexcited steady state).

State layout (offsets by name, OFFSETS): [motor_current, pi_integral, line_stretch | (u_j, v_j) for the
7 (n_el + 1) beam coordinates, interleaved | lobe_c, lobe_s, drilled]: the extra states sit next to the
nodes they couple to, so the band stays 27 wide. Unknowns are displacements from the hole axis; the pipe is
straight when unloaded (stiff string: it carries the dogleg's bending moment). The top of the well must be
vertical (the quill holds the top slope vertical).

Jacobian: the beam and contact block analytic (compact band, drill_twin.physics.ancf_residual), the rig
boundaries by forward differences over the few unknowns they touch (20 columns), the added mass's
q-derivative left out.

model.mass: lumped (use_lumped_mass): the HRZ lumped mass in place of the consistent one and the explicit form
y' = f(t, y) with its band Jacobian (drill_twin.models.ancf_explicit), so the twin runs the rung on CVODE.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from drill_twin.errors import ConfigError, SolverError
from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.models import ancf_static
from drill_twin.models.ancf_excitation import excitation_from_scene
from drill_twin.models.ancf_lateral import LateralOutputs
from drill_twin.models.ancf_hole import AncfInHole
from drill_twin.models.axial_torsional import AxialTorsionalModel
from drill_twin.models.rig_inputs import RigInputs
from drill_twin.models.outputs import RUNG_OUTPUTS
from drill_twin.physics import ancf_contact as AC
from drill_twin.physics import ancf_rig_boundary as RB
from drill_twin.physics import axial_torsional as K
from drill_twin.physics import contact as C
from drill_twin.physics import friction_laws as FL
from drill_twin.physics.ancf_assembly import BAND
from drill_twin.physics.ancf_element import MODE_ISO, NDOF_NODE, NODE_TWIST, element_strains
from drill_twin.physics.ancf_residual import (HALF_BAND, added_mass_band, added_mass_residual, block_band_jacobian,
                                             block_residual)
from drill_twin.physics.top_drive import MODE_KINEMATIC

RAD_S_TO_RPM = 30.0 / np.pi
TOP_STATES = ("motor_current", "pi_integral", "line_stretch")
BIT_STATES = ("lobe_c", "lobe_s", "drilled")
AXIS_SPACING_M = 0.25  # hole-axis polyline chords (sag l^2 / 8 R_b: 27 um at 6 deg/30 m)
GAUGE_CLEARANCE_M = 1.0e-3  # least radial clearance of a check point (full-gauge bit, stabilisers)
LUMPED_DEFAULT_MAX_ORDER = 2  # model.mass: lumped on CVODE (bench ancf-forms)


def _axis_segment_of(axis_md, md):
    """Index of the hole-axis polyline segment holding each MD."""
    return np.clip(np.searchsorted(axis_md, md, side="right") - 1, 0, len(axis_md) - 2).astype(np.int64)


def _bit_gauge_at_bit_node(cp, segs, comps) -> None:
    """The bit's full gauge checks at the bit node only (where the hole bottom centres the bit on bottom):
    the other check points of the bit's elements (the bit's top node, its body) take the contact radius of
    the component above. At full gauge they were a second support GAUGE_CLEARANCE_M off the wall a bit length
    above the hole bottom's frictionless hold, and the share of the BHA's side force (with its friction
    torque) it took from that hold grew without bound with contact.stiffness (case 2: surface torque 6.29,
    6.54, 6.75, 6.91 kN m at 1, 3, 10, 30 x 1e7 N/m; bench ancf-twin). cp is changed in place."""
    owner = np.asarray(segs.component)
    bit = np.array([comps[i].kind == "bit" for i in owner], dtype=bool)
    if not bit.any() or bit.all():
        return
    above = int(np.flatnonzero(~bit)[-1])  # the lowest element that is not the bit
    e = cp[:, AC.CP_ELEM].astype(int)
    last = len(owner) - 1
    sel = bit[e] & ~((e == last) & (cp[:, AC.CP_S] == 1.0))
    cp[sel, AC.CP_RC] = np.minimum(segs.contact_radius_m[above], cp[sel, AC.CP_RH] - GAUGE_CLEARANCE_M)


def string_in_hole(scene, path, segs, beam, wellhead_stiffness_n_m, *, hold_lateral=False):
    """The ANCF string `beam` (segments `segs`, from their top node down to the bit) in the scene's hole (eqs.
    13-15): round pipe stress-free straight, structural and mud damping, added fluid mass, the hole axis from
    the top node's MD down, the check points (full gauge only at the bit node) and their contact law, the top
    node's lateral spring. Returns (AncfInHole, added mass per metre, hole-axis MDs, check-point MDs).
    hold_lateral (tests): hold every node's lateral position and slope (vertical wells only)."""
    mod, con = scene.section("model"), scene.section("contact")
    # a drill pipe is straight when unloaded: bent into the hole it carries the dogleg's bending moment, and
    # its round section makes the bending energy independent of the twist (MODE_ISO: the reference keeps
    # only the axial strain and the path frame's twist). A pre-curved stress-free shape would be a bent
    # shaft that stores bending energy as it spins (the torque would not reach the bit).
    beam.mode[np.abs(beam.EIm - beam.EIn) <= 1e-12 * beam.EIm] = MODE_ISO
    beam.ref[:, :, 2:] = 0.0
    length = segs.length_m
    trib = np.zeros(beam.nn)
    trib[:-1] += 0.5 * length
    trib[1:] += 0.5 * length
    beam.set_rayleigh_damping(0.0, mod.structural_damping_s)
    # added fluid mass for lateral motion: C_a x mud displaced by the pipe body per metre
    added_a = scene.fluid.added_mass_coefficient * scene.fluid.density_kg_m3 * np.pi / 4 * segs.od_m ** 2
    # the bit and BHA lumped inertias the segments do not carry: none (segments carry the BHA's mass)
    top = float(segs.nodes_md_m[0])
    axis_md = np.arange(top, path.total_md_m + AXIS_SPACING_M, AXIS_SPACING_M)
    axis_md = np.unique(np.clip(axis_md, top, path.total_md_m))
    axis = C.hole_axis_polyline(path, axis_md)
    cp = AC.check_point_table(length, segs.od_m, segs.contact_radius_m, segs.hole_diameter_m, segs.friction,
                              segs.static_friction, con.pipe_body_points)
    # a full-gauge bit (or stabiliser) has no clearance: the wall's normal is undefined on the hole axis,
    # so check radii stop GAUGE_CLEARANCE_M short of the hole radius
    cp[:, AC.CP_RC] = np.minimum(cp[:, AC.CP_RC], cp[:, AC.CP_RH] - GAUGE_CLEARANCE_M)
    _bit_gauge_at_bit_node(cp, segs, scene.string)
    e = cp[:, AC.CP_ELEM].astype(int)
    cp_md = segs.md_top_m[e] + 0.5 * (cp[:, AC.CP_S] + 1.0) * length[e]
    prm = C.contact_parameters_from_section(con, mod.friction_regularisation_m_s, mod.stribeck_velocity_m_s)
    if hold_lateral:
        if np.abs(axis[1][:, 2]).min() < 1.0 - 1e-9:
            raise ConfigError("model", "hold_lateral holds x, y: vertical wells only")
        for i in range(beam.nn):
            beam.hold(i, ("x", "y", "dx", "dy"))
    hole = AncfInHole(beam, cp, axis, prm, wellhead=(0, wellhead_stiffness_n_m),
                      seg=_axis_segment_of(axis_md, cp_md))
    # mud damping: axial_damping on the node positions, torsional_damping on the twist (per metre)
    hole.D[BAND, 0::NDOF_NODE] += mod.axial_damping_n_s_m_m * trib
    hole.D[BAND, 1::NDOF_NODE] += mod.axial_damping_n_s_m_m * trib
    hole.D[BAND, 2::NDOF_NODE] += mod.axial_damping_n_s_m_m * trib
    hole.D[BAND, 3::NDOF_NODE] += mod.torsional_damping_nm_s_rad_m * trib
    return hole, added_a, axis_md, cp_md


def consistent_yp_banded(model, t, y, held=None) -> np.ndarray:
    """y' that zeroes a residual linear in y' (res = A y' + b, A = d res / d y' banded): one band solve, refined
    up to three times on the exact residual (A's rig-boundary rows are difference quotients); the rows `held`
    (unknowns held fixed) get y' = 0. model: a residual-form rung (residual, residual_band_jacobian, lband,
    uband, neq)."""
    n = model.neq
    zero = np.zeros(n)
    b = np.empty(n)
    model.residual(t, y, zero, b)
    n_ab = model.lband + model.uband + 1
    a1 = np.zeros((n_ab, n), order="F")
    a0 = np.zeros((n_ab, n), order="F")
    model.residual_band_jacobian(t, y, zero, 1.0, a1)
    model.residual_band_jacobian(t, y, zero, 0.0, a0)
    A = a1 - a0
    U = model.uband
    held = np.asarray([] if held is None else held, dtype=int)
    for r in held:
        for c in range(max(0, r - model.lband), min(n, r + U + 1)):
            A[U + r - c, c] = 0.0
        A[U, r] = 1.0
    rhs = -b
    rhs[held] = 0.0
    try:
        lu = (model.lband, model.uband)
        yp = scipy.linalg.solve_banded(lu, A, rhs, check_finite=False)
        res = np.empty(n)
        for _ in range(3):
            model.residual(t, y, yp, res)
            res[held] = 0.0
            if not np.abs(res).max() > 1e-12 * max(float(np.abs(b).max()), 1.0):
                break
            yp = yp - scipy.linalg.solve_banded(lu, A, res, check_finite=False)
        return yp
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise SolverError(f"t={t:.6g} s: no consistent initial derivative ({exc})") from None


class AncfRung(RigInputs):
    """ANCF string in the hole with the rig's boundaries (see the module doc). Build with from_scene."""

    fidelity = "ancf"
    form = "residual"
    default_max_order = 2  # measured (bench ancf-twin, case 2): about half the steps of order 5, same error
    top_rig = True  # hoist and top drive on the top node (the hybrid's ANCF part: False, its top is coupled)

    def __init__(self, hole: AncfInHole, at: AxialTorsionalModel, *, node_md_m, hole_axis_md_m, added_a,
                 block_mass_kg, bit_lateral_stiffness_n_m, hold_lateral=False):
        self.hole = hole
        self.beam = hole.beam
        self.at = at  # the axial-torsional rung of the same scene: parameter vector, indicator periods
        self.prm = at.prm  # drill_twin.physics.axial_torsional P_* layout (rig, bit_rock, model sections)
        if FL.law_state(self.prm):  # this rung does not carry a bit friction law's own state
            raise ConfigError("bit_rock.friction_law", "a law with a state (karnopp_dwell) runs on the "
                              "axial_torsional rung only")
        self.inp = np.zeros(4 * K.IN_COUNT)
        self.node_md_m = np.asarray(node_md_m, float)
        self.n_el = self.beam.ne
        nb = self.beam.n
        self.nb = nb
        self.off = len(TOP_STATES)
        self.neq = self.off + 2 * nb + len(BIT_STATES)
        self.OFFSETS = {name: k for k, name in enumerate(TOP_STATES)}
        self.OFFSETS.update({name: self.off + 2 * nb + k for k, name in enumerate(BIT_STATES)})
        self.lband = self.uband = HALF_BAND
        self.ytyp = np.ones(self.neq)
        self.added_a = np.ascontiguousarray(added_a, dtype=float)
        self.block_mass = float(block_mass_kg)
        self.k_bit_lat = float(bit_lateral_stiffness_n_m)
        self.hold_lateral = hold_lateral
        self.bit_node = self.beam.nn - 1
        # hole axis at the top and at the bit
        self.t_top = hole.dirs[0].copy()
        axis_md = np.asarray(hole_axis_md_m, float)
        self.hole_axis_md_m = axis_md
        k_bit = int(_axis_segment_of(axis_md, self.node_md_m[-1:])[0])
        self.t_bit = hole.dirs[k_bit].copy()
        self.a_bit = hole.pts[k_bit].copy()
        self.md_bit_ref = float(self.node_md_m[-1])
        self.hole_depth0_m = self.md_bit_ref
        self.z_hook_m = 0.0
        self.steady_voltage_v = 0.0
        self._abMa = np.zeros((2 * BAND + 1, nb))
        self._abMtot = np.zeros((2 * BAND + 1, nb))
        self._g = np.zeros(self.neq)
        self._res0 = np.zeros(self.neq)
        self._res1 = np.zeros(self.neq)
        self._diag = {}
        self._dg = np.zeros(RB.DG_COLS)  # rig_boundary's diagnostics (DIAG_NAMES)
        o = self.off
        b0 = 0  # node 0 coordinates start at beam index 0
        bb = NDOF_NODE * self.bit_node
        # unknowns the rig boundaries touch (forward differences): the top and bit extras, node 0's position
        # displacements and velocities and twist rate, the bit node's likewise
        cols = [0, 1, 2]
        for base in (b0, bb):
            for c in range(3):
                cols += [o + 2 * (base + c), o + 2 * (base + c) + 1]
            cols.append(o + 2 * (base + NODE_TWIST) + 1)
        cols += [self.OFFSETS[s] for s in BIT_STATES]
        self._fd_cols = np.array(sorted(set(cols)), dtype=np.int64)
        self._extra_rows = np.array([0, 1, 2] + [self.OFFSETS[s] for s in BIT_STATES], dtype=np.int64)
        self.row_theta0 = o + 2 * NODE_TWIST + 1
        self.row_theta_bit = o + 2 * (bb + NODE_TWIST) + 1
        self._has_added = bool(np.any(self.added_a > 0.0))
        self.j_bit = float(at.nodes[-1, K.N_J])  # the bit node's rotary inertia (a stuck bit's friction law)
        self.explicit = None  # model.mass: lumped -> drill_twin.models.ancf_explicit.LumpedExplicitForm

    def use_lumped_mass(self) -> None:
        """model.mass: lumped: the HRZ lumped mass in the residual, and the explicit form y' = f(t, y) for
        CVODE (drill_twin.models.ancf_explicit); the twin then integrates this rung in rhs form."""
        from drill_twin.models.ancf_explicit import LumpedExplicitForm

        if self.excitation is not None:  # its inertial coupling puts y' terms outside the lumped mass
            raise ConfigError("model.mass", "lumped does not carry the excitation section's inertial coupling; "
                              "use model.mass: consistent or excitation.law: none")
        self.explicit = LumpedExplicitForm(self)
        self.form = "rhs"
        self.outputs_with_derivative = None  # CVODE gives no y': outputs take it from rhs
        self.default_max_order = LUMPED_DEFAULT_MAX_ORDER
        self.excitation = None  # drill_twin.models.ancf_excitation.LateralExcitation (scene excitation:)

    # -- layout ---------------------------------------------------------------------------------------
    def split(self, y):
        """(q, v) of the beam in state y."""
        o = self.off
        return self.beam.q_ref + y[o:o + 2 * self.nb:2], y[o + 1:o + 2 * self.nb:2]

    def atol_vector(self, atol: float) -> np.ndarray:
        return np.full(self.neq, atol)

    # -- inputs: setpoints and modes from drill_twin.models.rig_inputs (as the axial-torsional rung) --------
    def _in(self, k, t):
        return K.input_value(self.inp, k, t)

    def end_frame(self, t0: float, t1: float) -> None:
        v0, v1 = self._in(K.IN_V_HOOK, t0)[0], self._in(K.IN_V_HOOK, t1)[0]
        self.z_hook_m += 0.5 * (v0 + v1) * (t1 - t0)

    def hook_position_m(self) -> float:
        return float(self.z_hook_m)

    def snapshot_extra(self) -> dict:
        return {"inp": self.inp.copy(), "prm": self.prm.copy(), "z_hook": self.z_hook_m,
                "seg": self.hole.seg.copy(), "lateral": self.lateral.snapshot()}

    def restore_extra(self, extra: dict) -> None:
        self.inp[:] = extra["inp"]
        self.prm[:] = extra["prm"]
        self.z_hook_m = extra["z_hook"]
        self.hole.seg[:] = extra["seg"]
        self.lateral.restore(extra["lateral"])

    def indicator_periods(self) -> dict:
        """The torsional numbers of the same string (the axial-torsional rung's lumping of the scene)."""
        return self.at.indicator_periods()

    # -- rig boundaries --------------------------------------------------------------------------------
    def _boundary_with(self, t, y, yp, f_theta_bit, g):
        """Rig-boundary contributions g (rows of the extras, of node 0 and of the bit node; zero elsewhere) at
        (t, y, yp), f_theta_bit the beam's net force on the bit's twist (the torque applied to a stuck bit).
        Returns the row overwritten instead of added (the top twist in kinematic mode) or -1, and fills
        self._diag. The terms are drill_twin.physics.ancf_rig_boundary.rig_boundary."""
        ow = self._rig(t, y, yp, f_theta_bit, g)
        self._diag.update(zip(RB.DIAG_NAMES, self._dg.tolist()))
        return ow

    def _rig(self, t, y, yp, f_theta_bit, g):
        """rig_boundary on this rung's layout and parameters (self._dg holds its diagnostics)."""
        return RB.rig_boundary(t, y, yp, self.off, self.nb, self.bit_node, self.beam.q_ref, self.t_top, self.t_bit,
                               self.a_bit, self.md_bit_ref, self.hole_depth0_m, self.block_mass, self.k_bit_lat,
                               self.j_bit, self.top_rig, self.prm, self.inp, f_theta_bit, g, self._dg)

    # -- residual form ---------------------------------------------------------------------------------
    def _mass(self, q):
        """Mass band with the added mass normal to the current tangent (lumped with model.mass: lumped)."""
        if self.explicit is not None:
            return self.explicit.band(q)
        if not self._has_added:
            return self.hole.M
        added_mass_band(q, self.beam.L, self.added_a, self.beam.gs_m, self.beam.gw_m, self._abMa)
        np.add(self.hole.M, self._abMa, out=self._abMtot)
        return self._abMtot

    def residual(self, t, y, yp, res):
        q, v = self.split(y)
        h = self.hole
        h.forces(t, q, v, False)
        if self.explicit is None and self._has_added:  # the added mass times v' without its band (same terms)
            block_residual(self.off, self.nb, y, yp, h.M, h.net_force, h.fixed, res)
            added_mass_residual(self.off, q, yp, self.beam.L, self.added_a, self.beam.gs_m, self.beam.gw_m, h.fixed,
                                res)
        else:
            block_residual(self.off, self.nb, y, yp, self._mass(q), h.net_force, h.fixed, res)
        if self.excitation is not None:  # lateral excitation law (drill_twin.models.ancf_excitation)
            self.excitation.add_residual(self.off, t, y, yp, h.fixed, res)
        self.add_boundary(t, y, yp, h.net_force, res)

    def add_boundary(self, t, y, yp, f_beam, res):
        """The rig's boundary terms (hook, top drive eqs. 16-17, bit eqs. 18-19) into res, given the beam's net force
        f_beam (its bit-node axial row is the WOB's reaction); public for the lumped explicit form."""
        g = self._g
        ow = self._rig(t, y, yp, f_beam[NDOF_NODE * self.bit_node + NODE_TWIST], g)
        # rows 0-2 and the bit states set, the free force rows of node 0 and the bit node (_boundary_rows) added
        RB.apply_boundary(res, g, self.off, self.bit_node, self.hole.fixed, self._extra_rows, ow)

    def _boundary_rows(self):
        """Force rows of node 0 and of the bit node that are not held (kept while hole.fixed there is unchanged)."""
        o = self.off
        bb = NDOF_NODE * self.bit_node
        held = np.concatenate([self.hole.fixed[0:NDOF_NODE], self.hole.fixed[bb:bb + NDOF_NODE]])
        cached = getattr(self, "_rows_cache", None)
        if cached is None or not np.array_equal(cached[0], held):
            rows = np.concatenate([o + 2 * np.arange(NDOF_NODE) + 1, o + 2 * (bb + np.arange(NDOF_NODE)) + 1])
            cached = (held, rows[~held])
            self._rows_cache = cached
        return cached[1]

    def residual_band_jacobian(self, t, y, yp, cj, ab):
        """dres/dy + cj dres/dy' into compact band ab[uband + i - j, j]: the beam block analytic, the rig
        boundaries by forward differences over the unknowns they touch."""
        q, v = self.split(y)
        h = self.hole
        h.forces(t, q, v, True)
        ab[:] = 0.0
        block_band_jacobian(self.off, self.nb, cj, h.stiffness_band, h.damping_band, self._mass(q), h.fixed, self.uband, ab)
        if self.excitation is not None:
            self.excitation.add_band_jacobian(self.off, t, y, yp, h.fixed, cj, self.uband, ab)
        f_beam = h.net_force.copy()
        U = self.uband
        mode_kin = self.prm[K.P_TD_MODE] == MODE_KINEMATIC
        if mode_kin:  # the top twist row is the tracking equation alone
            r = self.row_theta0
            for c in range(max(0, r - self.lband), min(self.neq, r + U + 1)):
                ab[U + r - c, c] = 0.0
        # forward differences of the boundary terms (drill_twin.physics.ancf_rig_boundary)
        g0 = self._res0
        g1 = self._res1
        ftb = float(f_beam[NDOF_NODE * self.bit_node + NODE_TWIST])
        self._rig(t, y, yp, ftb, g0)
        rows = np.concatenate([self._extra_rows, self._boundary_rows()])
        if mode_kin:
            rows = np.union1d(rows, [self.row_theta0])
        rows = rows.astype(np.int64)
        RB.rig_boundary_fd(t, y, yp, cj, self.ytyp, self._fd_cols, rows, U, self.off, self.nb, self.bit_node,
                           self.beam.q_ref, self.t_top, self.t_bit, self.a_bit, self.md_bit_ref, self.hole_depth0_m,
                           self.block_mass, self.k_bit_lat, self.j_bit, self.top_rig, self.prm, self.inp, ftb, ab,
                           g0, g1, y.copy(), yp.copy(), self._dg)
        # a bit law that holds a stuck bit depends on the torque the string applies to it, t_app = -f_theta_b,
        # which couples the bit row to the beam coordinates around it: chain rule through f's band
        if self.prm[K.P_BIT_LAW] != 0.0:
            rb = self.row_theta_bit
            jb = NDOF_NODE * self.bit_node + NODE_TWIST
            ht = 1e-3 * max(abs(f_beam[jb]), 1.0)
            self._rig(t, y, yp, ftb + ht, g1)
            dtq = (g1[rb] - g0[rb]) / ht  # d(bit row) / d f_theta_b
            if dtq != 0.0:
                o = self.off
                for c in range(max(0, jb - BAND), min(self.nb, jb + BAND + 1)):
                    cu, cv = o + 2 * c, o + 2 * c + 1
                    if abs(rb - cu) <= U:
                        ab[U + rb - cu, cu] += dtq * h.stiffness_band[BAND + jb - c, c]
                    if abs(rb - cv) <= U:
                        ab[U + rb - cv, cv] += dtq * h.damping_band[BAND + jb - c, c]

    def consistent_yp(self, t, y) -> np.ndarray:
        """y' that zeroes the residual: it is linear in y', res = A y' + b, A = d res / d y' (banded)."""
        if self.explicit is not None:  # lumped: A is block-diagonal
            yd = np.empty(self.neq)
            self.explicit.rhs(t, y, yd)
            return yd
        return consistent_yp_banded(self, t, y, held=self.off + 2 * np.flatnonzero(self.hole.fixed) + 1)

    # -- explicit form (the protocol's rhs side) ---------------------------------------------------------
    def rhs(self, t, y, yd) -> None:
        """y' = f(t, y): with model.mass: lumped the explicit form (drill_twin.models.ancf_explicit, no band
        solve); with the consistent mass the consistent derivative of the residual form (a band solve with the
        mass matrix per call: correct but costly; the twin integrates that rung in residual form on IDA)."""
        if self.explicit is not None:
            self.explicit.rhs(t, y, yd)
        else:
            yd[:] = self.consistent_yp(t, y)

    def jac_band(self, t, y, f, ab) -> None:
        """df/dy in compact band (model.mass: lumped only: drill_twin.models.ancf_explicit)."""
        if self.explicit is None:
            raise SolverError("the ancf rung with the consistent mass runs in residual form on IDA "
                              "(residual_band_jacobian); model.mass: lumped gives the rhs Jacobian")
        self.explicit.jac_band(t, y, f, ab)

    # -- outputs ----------------------------------------------------------------------------------------
    def outputs(self, t: float, y: np.ndarray, yp: np.ndarray | None = None) -> dict:
        """RUNG_OUTPUTS at (t, y); yp (the integrator's y') gives the inertial part of the surface torque
        (computed from y when not given)."""
        if yp is None:
            yp = self.consistent_yp(t, y)
        q, v = self.split(y)
        h = self.hole
        f_top, f_bit = h.end_twist_forces(t, q, v)  # the net force on the top and bit twists (not the whole f)
        d = self.bit_diagnostics(t, y, yp, f_bit)
        # torque the top drive applies to the string: the string's own top-twist equation (M v' + f)_theta0
        # (the added mass acts on positions only: its twist rows are zero, so the constant mass gives that row)
        M = self.hole.M if self.explicit is None else self._mass(q)
        o = self.off
        r = 3
        acc = sum(M[BAND + r - c, c] * yp[o + 2 * c + 1] for c in range(0, min(self.nb, r + BAND + 1)))
        surf = float(acc + f_top)
        motor_tq = d["motor_torque_nm"]
        if not np.isfinite(motor_tq):
            motor_tq = surf + self.prm[K.P_J_TD] * yp[self.row_theta0] + self.prm[K.P_C_ROTOR] * v[NODE_TWIST]
        bb = NDOF_NODE * self.bit_node
        drilled = y[self.OFFSETS["drilled"]]
        out = {
            "hookload_n": float(d["hookload_n"]),
            "surface_torque_nm": surf,
            "top_drive_rpm": float(v[NODE_TWIST] * RAD_S_TO_RPM),
            "bit_rpm": float(v[bb + NODE_TWIST] * RAD_S_TO_RPM),
            "wob_n": float(d["wob_n"]),
            "bit_torque_nm": float(d["bit_torque_nm"]),
            "bit_depth_m": float(self.hole_depth0_m + drilled + d["gap_m"]),
            "hole_depth_m": float(self.hole_depth0_m + drilled),
            "motor_current_a": float(y[0]),
            "motor_voltage_v": float(d["motor_voltage_v"]),
            "motor_torque_nm": float(motor_tq),
            "rop_m_h": float(d["rop_m_s"] * 3600.0),
            "hook_velocity_m_s": float(d["hook_velocity_m_s"]),
        }
        assert tuple(out) == RUNG_OUTPUTS or set(out) == set(RUNG_OUTPUTS)
        self.record_whirl(t, y)
        return out

    def bit_diagnostics(self, t, y, yp, f_theta_bit) -> dict:
        """The rig boundary's named values at (t, y, y') (hookload, WOB, bit torque, bit gap, ROP, motor;
        drill_twin.physics.ancf_rig_boundary.DIAG_NAMES), given the net force on the bit's twist."""
        self._boundary_with(t, y, yp, f_theta_bit, self._g)
        return self._diag

    def record_whirl(self, t, y) -> None:
        """Add the state y at time t to the whirl window of the lateral outputs (called once per frame)."""
        self.lateral.record(t, np.ascontiguousarray(self._beam_state(y)))

    outputs_with_derivative = outputs  # drill_twin.twin.Twin hands the integrator's y' to a residual rung

    def lateral_outputs(self, t: float, y: np.ndarray) -> dict:
        """Lateral outputs at (t, y) (drill_twin.models.ancf_lateral.LateralOutputs on the string in the hole):
        orbits at outputs.orbit_md with whirl over the window the frames recorded, contact force along MD,
        buckled ranges; names and units: drill_twin.models.lateral_outputs."""
        return self.lateral.outputs(t, np.ascontiguousarray(self._beam_state(y)), record=False)

    def orbit(self, y):
        """(u, v, spin) at outputs.orbit_md at state y: the pipe centre's lateral displacement (m) in the hole
        frame (u toward the low side) and the twist rate (rad/s), without touching the whirl window."""
        return self.lateral.orbit(np.ascontiguousarray(self._beam_state(y)))

    def lateral_shape(self, y) -> dict:
        """The lateral shape at the check points (drill_twin.models.ancf_lateral.LateralOutputs.shape)."""
        return self.lateral.shape(np.ascontiguousarray(self._beam_state(y)))

    def contact_state(self, y):
        """(MD, normal force, penetration, torque) per check point."""
        q, v = self.split(y)
        fn, delta, tq = self.hole.contact_state(np.ascontiguousarray(self._beam_state(y)))
        return self.cp_md_m, fn, delta, tq

    def _beam_state(self, y):
        return y[self.off:self.off + 2 * self.nb]

    def profiles(self, y: np.ndarray) -> dict:
        """Axial force (tension +) and torque (drilling sense +) at element mid-points from the strains
        (EA (eps - eps_ref), -GJ (k1 - k1_ref)); wall normal force per node (the check points of each
        node's tributary length summed)."""
        q, _ = self.split(y)
        b = self.beam
        eps, k1 = self._mid_strains(q)
        md = 0.5 * (self.node_md_m[:-1] + self.node_md_m[1:])
        cp_md, fn, _, _ = self.contact_state(y)
        node_fn = np.zeros(b.nn)
        idx = np.clip(np.searchsorted(0.5 * (self.node_md_m[:-1] + self.node_md_m[1:]), cp_md), 0, b.nn - 1)
        np.add.at(node_fn, idx, fn)
        return {"md_m": md, "axial_force_n": b.EA * eps, "torque_nm": -b.GJ * k1, "node_md_m": self.node_md_m,
                "normal_force_n": node_fn, "contact_md_m": cp_md, "contact_force_n": fn}

    def _mid_strains(self, q):
        """(axial strain, twist rate) at element mid-points against the reference."""
        b = self.beam
        out = np.empty((1, 4))
        eps, k1 = np.empty(b.ne), np.empty(b.ne)
        for e in range(b.ne):
            element_strains(q[7 * e:7 * e + 14], b.L[e], b.t0, b.m0, self._gs_mid, out)
            eps[e], k1[e] = out[0, 0] - self._ref_mid[e, 0], out[0, 1] - self._ref_mid[e, 1]
        return eps, k1

    def compressed_at(self, y_beam, md):
        """True at each MD where the string is in axial compression (mid-element axial force EA eps < 0,
        interpolated along MD); y_beam the beam part of the state (LateralOutputs.compression)."""
        eps, _ = self._mid_strains(self.beam.q_ref + np.asarray(y_beam)[0::2])
        mid = 0.5 * (self.node_md_m[:-1] + self.node_md_m[1:])
        return np.interp(np.asarray(md, float), mid, self.beam.EA * eps) < 0.0

    # -- initial state (the static start lives in drill_twin.models.ancf_static) ---------------------------
    def initial_state(self) -> np.ndarray:
        """Static equilibrium in the hole as the initial state: drill_twin.models.ancf_static.initial_state."""
        return ancf_static.initial_state(self)

    # thin delegates kept for existing callers; the code is in drill_twin.models.ancf_static
    def _low_side_guess(self):
        return ancf_static.low_side_guess(self)

    def _static_residual(self, q, v, wob, tq_bit, want_jac):
        return ancf_static.static_residual(self, q, v, wob, tq_bit, want_jac)

    def _solve_static(self, q, v, wob, tq_bit, held, tol=1e-6, max_iter=200):
        return ancf_static.solve_static(self, q, v, wob, tq_bit, held, tol, max_iter)

    def attach_scene(self, scene, segs, cp_md) -> None:
        """What the rung reads from its scene beside the string in the hole (also for a part of a string: the
        hybrid rung's ANCF part): node clearances for the low-side guess, the static start's imperfection, the
        check points' MD, the lateral excitation, the lateral outputs and the reference strains."""
        con = scene.section("contact")
        md = segs.nodes_md_m
        beam, hole = self.beam, self.hole
        # node clearance for the low-side guess: hole radius - check radius at the node
        rc_node = np.append(segs.contact_radius_m, segs.contact_radius_m[-1])
        hd_node = np.append(segs.hole_diameter_m, segs.hole_diameter_m[-1])
        self.clearance_m = np.maximum(0.5 * hd_node - rc_node, GAUGE_CLEARANCE_M)
        self.imperfection_m = con.imperfection_m
        self.cp_md_m = cp_md
        self.excitation = excitation_from_scene(scene, md, hole.pts, hole.dirs, self.hole_axis_md_m,
                                               node_xyz=beam.q_ref.reshape(-1, 7)[:, :3])
        self.lateral = LateralOutputs(hole, scene.section("outputs").orbit_md_m, top_md_m=float(md[0]))
        self.lateral.compression = self.compressed_at
        self.scene = scene
        self.segments = segs
        self._gs_mid = np.zeros(1)
        self._ref_mid = np.empty((beam.ne, 4))
        tmp = np.empty((1, 4))
        for k in range(beam.ne):
            element_strains(beam.q_ref[7 * k:7 * k + 14], beam.L[k], beam.t0, beam.m0, self._gs_mid, tmp)
            self._ref_mid[k] = tmp[0]

    # -- from a scene -----------------------------------------------------------------------------------
    @classmethod
    def from_scene(cls, scene, segment_m: float | None = None, bha_segment_m: float | None = None, *,
                   hold_lateral: bool = False):
        """The scene's string in its hole. hold_lateral (tests): hold every node's lateral position and
        slope (vertical wells only), leaving the axial-torsional motion."""
        from drill_twin.well import WellPath

        rig, mod, con = scene.section("rig"), scene.section("model"), scene.section("contact")
        if rig.hoist_mode != "line":
            raise ConfigError("rig.hoist_mode", f"{rig.hoist_mode}: the ancf rung hangs the hook on the drill "
                              "line (line); the kinematic hoist is on the axial_torsional rung only")
        seg_len = segment_m or mod.segment_length_m
        bha_len = bha_segment_m or min(mod.bha_segment_length_m, seg_len)
        at = AxialTorsionalModel.from_scene(scene, seg_len, bha_len)
        beam, segs = AncfBeam.from_scene(scene, seg_len, bha_len, clamp_top=False, weight=True,
                                         rotary_inertia=True)
        path = WellPath.from_spec(scene.well)
        md = segs.nodes_md_m
        t_top = np.asarray(path.tangent(md[:1]), float)[0]
        if abs(t_top[2]) < 1.0 - 1e-9:
            raise ConfigError("well", "the ancf rung needs a vertical top of the well (the quill holds the top "
                              f"slope vertical); the path starts at inclination {np.degrees(np.arccos(t_top[2])):.3g} deg")
        beam.hold(0, ("dx", "dy"))  # top slope vertical; position through the hook and the wellhead spring
        hole, added_a, axis_md, cp_md = string_in_hole(scene, path, segs, beam, con.wellhead_lateral_stiffness_n_m,
                                                       hold_lateral=hold_lateral)
        br = scene.section("bit_rock")
        model = cls(hole, at, node_md_m=md, hole_axis_md_m=axis_md, added_a=added_a,
                    block_mass_kg=at.prm[K.P_M_BLOCK], bit_lateral_stiffness_n_m=br.contact_stiffness_n_m,
                    hold_lateral=hold_lateral)
        model.attach_scene(scene, segs, cp_md)
        if getattr(mod, "mass", None) == "lumped":
            model.use_lumped_mass()
        return model


def build(scene, segment_m=None, bha_segment_m=None):
    """drill_twin.models.rung.RUNGS["ancf"]."""
    return AncfRung.from_scene(scene, segment_m, bha_segment_m)

