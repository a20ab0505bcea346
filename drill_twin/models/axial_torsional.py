"""Axial-torsional string model (the twin's fast rung): lumped masses and inertias on the scene's segments
along the well path, soft-string wall contact, hoist, top drive and bit-rock boundaries.

State layout, right-hand side and Jacobian live in drill_twin.physics.axial_torsional; this class builds
the flat arrays from a scene, gives the initial static equilibrium, and turns states into outputs.
"""
from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from drill_twin.errors import ConfigError
from drill_twin.models.outputs import RUNG_OUTPUTS
from drill_twin.models.rig_inputs import MODE_NAMES, SETPOINT_INPUTS, TD_MODES, RigInputs  # noqa: F401 (re-exported)
from drill_twin.physics import axial_torsional as K
from drill_twin.physics import friction_laws as FL
from drill_twin.physics import wall_friction_laws as WL
from drill_twin.physics.hoist import MODE_KINEMATIC as HOIST_KINEMATIC
from drill_twin.physics.hoist import MODE_LINE
from drill_twin.scene.model import G_ACCEL, Scene
from drill_twin.scene.schema import read_section
from drill_twin.scene.twin_sections import TWIN_SECTIONS

HOIST_MODES = {"line": MODE_LINE, "kinematic": HOIST_KINEMATIC}
RAD_S_TO_RPM = 30.0 / np.pi
FN_EPS_N = 10.0  # smoothing of the live normal force near zero (bias eps^2 / 2N: 0.02 N at N = 2.5 kN)

OUTPUT_NAMES = RUNG_OUTPUTS  # kept for callers of this module; the table is drill_twin.models.outputs


@dataclass
class InitialCondition:
    wob_n: float = 0.0  # on bottom with this WOB (0: off bottom)
    rpm: float = 0.0  # steady rotation (0: at rest)
    clearance_m: float = 0.5  # off-bottom gap


def prm_from_sections(rig, br, mod, bit_radius_m: float, block_weight_n: float = 0.0) -> np.ndarray:
    """Scalar parameter vector of the kernels from the scene's rig, bit_rock and model sections."""
    p = np.zeros(K.P_COLS)
    p[K.P_FRIC_EPS] = mod.friction_regularisation_m_s
    p[K.P_V_STRIBECK] = mod.stribeck_velocity_m_s
    p[K.P_HOIST_MODE] = HOIST_MODES[rig.hoist_mode]
    p[K.P_K_LINE] = rig.drill_line_stiffness_n_m
    p[K.P_C_LINE] = rig.drill_line_damping_n_s_m
    p[K.P_TAU_KIN] = rig.tracking_time_s
    p[K.P_TD_MODE] = TD_MODES[rig.top_drive_mode]
    p[K.P_R_M] = rig.motor_resistance_ohm
    p[K.P_L_M] = rig.motor_inductance_h
    p[K.P_K_M] = rig.motor_constant_nm_a
    p[K.P_GEAR] = rig.gear_ratio
    p[K.P_C_ROTOR] = rig.rotor_damping_nm_s_rad
    p[K.P_KP] = rig.speed_kp_v_s_rad
    p[K.P_KI] = rig.speed_ki_v_rad
    p[K.P_I_MAX] = rig.torque_limit_nm / (rig.gear_ratio * rig.motor_constant_nm_a) if rig.torque_limit_nm else 0.0
    p[K.P_TAU_LIM] = rig.current_limit_time_s
    p[K.P_LIM_SMOOTH] = 0.02
    p[K.P_K_C] = br.contact_stiffness_n_m
    p[K.P_C_C] = br.contact_damping_n_s_m
    p[K.P_EPS_C] = br.contact_smoothing_m
    p[K.P_S0] = br.lobe_amplitude_m
    p[K.P_N_LOBES] = br.lobes
    p[K.P_R_BIT] = br.bit_radius_m or bit_radius_m
    p[K.P_MU_D] = br.mu_d
    p[K.P_W_REF] = br.velocity_scale_rad_s
    p[K.P_A1] = br.a1
    p[K.P_A2] = br.a2
    try:
        p[K.P_BIT_LAW] = FL.law_code(br.friction_law)
    except KeyError as exc:
        raise ConfigError("bit_rock.friction_law", exc.args[0]) from None
    for slot, attr in FL.SCENE_PARAMS.items():
        p[slot] = getattr(br, attr)
    row = FL.BIT_FRICTION_LAWS[br.friction_law]
    if row.stribeck and br.mu_s < br.mu_k:
        raise ConfigError("bit_rock.mu_s", f"static friction {br.mu_s:g} is below the kinetic mu_k {br.mu_k:g}")
    if row.bristle and not br.mu_k > 0.0:
        raise ConfigError("bit_rock.mu_k", f"the {br.friction_law} law needs a kinetic friction mu_k > 0 (got {br.mu_k:g}): "
                                           "its bristle relaxes as |w| / g(w), g -> mu_k")
    try:
        p[K.P_WALL_LAW] = WL.law_code(mod.wall_friction_law)
    except KeyError as exc:
        raise ConfigError("model.wall_friction_law", exc.args[0]) from None
    for slot, attr in WL.SCENE_PARAMS.items():
        p[slot] = getattr(mod, attr)
    p[K.P_K_ROP] = br.rop_coefficient_m_n if br.rop_law == "depth_of_cut" else 0.0
    p[K.P_WOB0] = br.wob_threshold_n
    p[K.P_W_EPS] = 0.05
    p[K.P_BIT_ON] = 1.0
    p[K.P_M_BLOCK] = block_weight_n / G_ACCEL
    p[K.P_W_BLOCK] = block_weight_n
    p[K.P_J_TD] = rig.quill_inertia_kg_m2 + rig.gear_ratio**2 * rig.rotor_inertia_kg_m2
    p[K.P_CONTACT_LIVE] = 1.0 if mod.contact_normal == "live" else 0.0
    p[K.P_FN_EPS] = FN_EPS_N
    return p


def default_prm() -> np.ndarray:
    """Scalar parameters with the scene defaults (drill_twin/scene/twin_sections.py), an 8.5 in bit, no block."""
    sec = {name: SimpleNamespace(**read_section({}, fields, name)) for name, fields in TWIN_SECTIONS.items()}
    return prm_from_sections(sec["rig"], sec["bit_rock"], sec["model"], bit_radius_m=0.108)


def contact_geometry(path, node_md_m: np.ndarray, seg_weight_n: np.ndarray) -> np.ndarray:
    """Per node (du, dv, wu, wv): the dogleg vector t_(i+1/2) - t_(i-1/2) over the node's tributary length
    and the lateral part of its buoyed weight (half of each adjacent segment's w_b L along z, down), both
    in the hole's normal plane at the node, on the parallel-transported frame (u, v). The live normal force
    is |F (du, dv) + (wu, wv)|, Johancsik's soft-string lateral load in vector form (as in
    drill_twin.physics.soft_string). Ends: the node's own tangent closes the half length."""
    md = np.asarray(node_md_m, float)
    t_n, u_n, v_n = path.frame(md)
    t_mid = path.tangent(0.5 * (md[:-1] + md[1:]))
    t_lo = np.vstack([t_n[:1], t_mid])  # tangent at the top of the tributary length
    t_hi = np.vstack([t_mid, t_n[-1:]])
    d = t_hi - t_lo
    w = np.zeros(len(md))
    w[:-1] += 0.5 * seg_weight_n
    w[1:] += 0.5 * seg_weight_n
    out = np.empty((len(md), 4))
    out[:, 0] = np.einsum("ij,ij->i", d, u_n)
    out[:, 1] = np.einsum("ij,ij->i", d, v_n)
    out[:, 2] = w * u_n[:, 2]
    out[:, 3] = w * v_n[:, 2]
    return out


class AxialTorsionalModel(RigInputs):
    """Lumped axial-torsional string: nodes from the surface (0) to the bit (n), elements between them."""

    fidelity = "axial_torsional"

    def __init__(self, nodes: np.ndarray, elems: np.ndarray, prm: np.ndarray, node_md_m: np.ndarray,
                 hole_depth_m: float | None = None, initial: InitialCondition | None = None):
        self.nodes = np.ascontiguousarray(nodes, dtype=float)
        self.elems = np.ascontiguousarray(elems, dtype=float)
        self.prm = np.ascontiguousarray(prm, dtype=float)
        self.node_md_m = np.asarray(node_md_m, dtype=float)
        self.n_el = self.elems.shape[0]
        if self.n_el < 1 or self.nodes.shape != (self.n_el + 1, K.N_COLS):
            raise ConfigError("model", "need at least one element and one node more than elements")
        self.neq = K.n_states(self.n_el)
        self.lband = K.LBAND
        self.uband = K.UBAND
        self.bit = K.TOP + K.NODE * self.n_el
        # unknowns by name beyond the node layout: the bit friction law's own state, when it has one, after
        # the bit's unknowns (5 from the bit speed it depends on, so the band grows by one)
        # (a second state after the first: 6 from the bit speed, the band grows by two)
        self.OFFSETS = {}
        states = FL.law_states(self.prm)
        for slot, name in zip((K.P_BIT_STATE, K.P_BIT_STATE2), states + ("", "")):
            self.prm[slot] = 0.0
            if name:
                self.OFFSETS[name] = self.neq
                self.prm[slot] = float(self.neq)
                self.neq += 1
        self.lband = self.uband = K.LBAND + len(states)
        self.initial = initial or InitialCondition()
        self.hole_depth0_m = float(self.node_md_m[-1] if hole_depth_m is None else hole_depth_m)
        self.inp = np.zeros(4 * K.IN_COUNT)
        self.diag = np.zeros(K.D_COLS)
        self._jdiag = np.zeros(K.D_COLS)
        self._ywork = np.empty(self.neq)
        self._fwork = np.empty(self.neq)
        self.ytyp = np.ones(self.neq)
        self.z_hook_m = 0.0

    # -- layout -------------------------------------------------------------------------------------
    def idx_v(self, i):
        return K.TOP + K.NODE * np.asarray(i)

    def idx_w(self, i):
        return K.TOP + K.NODE * np.asarray(i) + 1

    @property
    def idx_gap(self) -> int:
        return self.bit + 4

    def atol_vector(self, atol: float) -> np.ndarray:
        a = np.full(self.neq, atol)
        a[self.idx_gap] = atol * 0.1
        return a

    # -- inputs ------------------------------------------------------------------------------------
    # -- the rung interface (drill_twin.models.rung.TwinModel): setpoints and modes from models.rig_inputs --
    def end_frame(self, t0: float, t1: float) -> None:
        """Drawworks end: the hook position is the integral of the hook velocity (trapezoid over the frame)."""
        v0, v1 = self.input_at(K.IN_V_HOOK, t0), self.input_at(K.IN_V_HOOK, t1)
        self.z_hook_m += 0.5 * (v0 + v1) * (t1 - t0)

    def hook_position_m(self) -> float:
        return float(self.z_hook_m)

    def snapshot_extra(self) -> dict:
        return {"inp": self.inp.copy(), "prm": self.prm.copy(), "z_hook": self.z_hook_m}

    def restore_extra(self, extra: dict) -> None:
        self.inp[:] = extra["inp"]
        self.prm[:] = extra["prm"]
        self.z_hook_m = extra["z_hook"]

    def indicator_periods(self) -> dict:
        return {"period_s": self.first_torsional_period_s(), "stiffness_nm_rad": self.torsional_stiffness_nm_rad(),
                "smoothing_s": self.torsional_wave_time_s(), "line": self.torsional_stages()}

    # -- equations ----------------------------------------------------------------------------------
    def rhs(self, t, y, yd):
        K.rhs(t, y, yd, self.nodes, self.elems, self.prm, self.inp, self.diag)

    def jac(self, t, y, f, jac):
        K.band_jacobian_fd(t, y, f, jac, self.nodes, self.elems, self.prm, self.inp, self._jdiag, self.ytyp,
                           self.lband, self.uband, self._ywork, self._fwork)

    def jac_band(self, t, y, f, ab):
        """The band Jacobian in compact storage ab[uband + i - j, j] (shape (lband + uband + 1, neq))."""
        K.band_jacobian_fd_compact(t, y, f, ab, self.nodes, self.elems, self.prm, self.inp, self._jdiag, self.ytyp,
                                   self.lband, self.uband, self._ywork, self._fwork)

    def jacobian_dense(self, t, y) -> np.ndarray:
        f = np.empty(self.neq)
        self.rhs(t, y, f)
        jac = np.zeros((self.neq, self.neq))
        self.jac(t, y, f, jac)
        return jac

    # -- initial state ------------------------------------------------------------------------------
    def initial_state(self, ic: InitialCondition | None = None) -> np.ndarray:
        """Static equilibrium of the hanging string (discrete, so it is exact for this model): element
        tension from the node weights below minus the WOB; with rpm > 0 the steady rotation, element twist
        from the wall-friction, mud-damping and bit torques below, and the motor current that holds it."""
        ic = ic or self.initial
        nd, el, p = self.nodes, self.elems, self.prm
        y = np.zeros(self.neq)
        n = self.n_el
        w = ic.rpm / RAD_S_TO_RPM
        wob = ic.wob_n
        weights_below = np.cumsum(nd[::-1, K.N_W])[::-1]  # sum_{j >= i} W_j
        force = weights_below[1:] - wob  # element e carries nodes e+1..n
        base = K.TOP + K.NODE * np.arange(n)
        y[base + 2] = force / el[:, K.E_KA]
        fn = K.normal_forces(y, nd, el, p)  # from the static tension (live) or N_FN (frozen)
        ft = np.array([WL.wall_friction_call(0.0, w, fn[i], nd[i, K.N_R], nd[i, K.N_MUK], nd[i, K.N_MUS], 0.0, 0.0,
                                             nd[i, K.N_M], nd[i, K.N_J], p)[1] for i in range(n + 1)])
        node_tq = ft + nd[:, K.N_CT] * w
        tq_bit = 0.0
        if wob > 0 and p[K.P_BIT_ON]:
            # steady rotation: the sliding torque (t_app only matters to a law holding a stuck bit: at
            # rest with no twist it applies none)
            tq_bit = float(FL.bit_friction_call(wob, w, 0.0, nd[n, K.N_J], p))
        torque = np.cumsum(node_tq[::-1])[::-1][1:] + tq_bit  # drilling-sense torque in element e
        y[base + 3] = -torque / el[:, K.E_KT]
        y[K.TOP + K.NODE * np.arange(n + 1) + 1] = w
        hook = weights_below[0] - wob
        y[2] = hook / p[K.P_K_LINE] if p[K.P_K_LINE] > 0 else 0.0
        quill = torque[0] + node_tq[0] + p[K.P_C_ROTOR] * w
        km, gear = p[K.P_K_M], p[K.P_GEAR]
        current = quill / (gear * km) if km > 0 else 0.0
        y[0] = current
        if p[K.P_KI] > 0:
            y[1] = p[K.P_R_M] * current / p[K.P_KI]
        self.steady_voltage_v = p[K.P_R_M] * current + km * gear * w
        y[self.bit + 2] = 1.0  # (c, s) at phi = 0
        y[self.bit + 3] = 0.0
        if wob > 0:
            eps, kc = p[K.P_EPS_C], p[K.P_K_C]
            x = wob / (kc * eps)
            pen = eps * (x if x > 30 else np.log(np.expm1(x)))
            y[self.idx_gap] = pen + p[K.P_S0]
        else:
            y[self.idx_gap] = -ic.clearance_m
        self.hole_depth0_m = float(self.node_md_m[-1] - y[self.idx_gap])
        if "bit_contact_age" in self.OFFSETS:  # karnopp_dwell, karnopp_rising, rate_state: steady sliding age D_c / |w|, fresh at rest
            y[self.OFFSETS["bit_contact_age"]] = p[FL.P_DWELL_SLIP] / abs(w) if w != 0 else 0.0
        if "bit_bristle_deflection" in self.OFFSETS:  # lugre: steady sliding deflection z with dz/dt = 0, 0 at rest
            g, speed = FL.lugre_stribeck(w, p)
            if "bit_contact_age" in self.OFFSETS:  # lugre_dwell: the Stribeck curve from the steady age's level
                g, speed = FL.lugre_stribeck_from(w, p, FL.lugre_dwell_level(y[self.OFFSETS["bit_contact_age"]], p))
            y[self.OFFSETS["bit_bristle_deflection"]] = w * g / (p[FL.P_BRISTLE_K] * speed) if w != 0 else 0.0
        for k, val in ((K.IN_V_HOOK, 0.0), (K.IN_VOLT, self.steady_voltage_v), (K.IN_W_SET, w), (K.IN_W_SURF, w),
                       (K.IN_WOB, wob)):
            self.inp[4 * k: 4 * k + 4] = (val, val, 0.0, 0.0)
        self.z_hook_m = 0.0
        return y

    # -- outputs ------------------------------------------------------------------------------------
    def outputs(self, t: float, y: np.ndarray) -> dict:
        yd = self._fwork
        K.rhs(t, y, yd, self.nodes, self.elems, self.prm, self.inp, self.diag)
        d = self.diag
        drilled = y[self.bit + 5]
        return {
            "hookload_n": float(d[K.D_HOOKLOAD]),
            "surface_torque_nm": float(d[K.D_SURF_TORQUE]),
            "top_drive_rpm": float(y[K.TOP + 1] * RAD_S_TO_RPM),
            "bit_rpm": float(y[self.bit + 1] * RAD_S_TO_RPM),
            "wob_n": float(d[K.D_WOB]),
            "bit_torque_nm": float(d[K.D_TOB]),
            "bit_depth_m": float(self.hole_depth0_m + drilled + y[self.idx_gap]),
            "hole_depth_m": float(self.hole_depth0_m + drilled),
            "motor_current_a": float(y[0]),
            "motor_voltage_v": float(d[K.D_VOLT]),
            "motor_torque_nm": float(d[K.D_MOTOR_TORQUE]),
            "rop_m_h": float(d[K.D_ROP] * 3600.0),
            "hook_velocity_m_s": float(d[K.D_V_HOOK]),
        }

    def profiles(self, y: np.ndarray) -> dict:
        """Axial force (tension +) and torque along MD at element mid-points; wall normal force per node."""
        force, torque = K.element_loads(y, self.elems)
        md = 0.5 * (self.node_md_m[:-1] + self.node_md_m[1:])
        return {"md_m": md, "axial_force_n": force, "torque_nm": torque, "node_md_m": self.node_md_m,
                "normal_force_n": K.normal_forces(y, self.nodes, self.elems, self.prm)}

    def energy(self, y: np.ndarray) -> float:
        return float(K.energy(y, self.nodes, self.elems, self.prm, self.z_hook_m))

    def first_torsional_period_s(self) -> float:
        """First torsional period of the string clamped at the top with its BHA (Rayleigh quotient on the
        lumped model's static twist shape under a bit torque): what the indicators' window must cover."""
        kt = self.elems[:, K.E_KT]
        jn = self.nodes[:, K.N_J].copy()
        jn[0] = 0.0
        # static twist under a unit torque at the bit: phi_i = sum_{e<i} 1/kt_e
        phi = np.concatenate([[0.0], np.cumsum(1.0 / kt)])
        # Rayleigh: w^2 = strain energy / kinetic (unit torque -> work = phi_n)
        w2 = phi[-1] / float(np.sum(jn * phi**2))
        return 2 * np.pi / np.sqrt(w2)

    def torsional_wave_time_s(self) -> float:
        """Time a torsional wave takes from the top to the bit, sum of L sqrt(rho J / GJ)."""
        j_el = 0.5 * (self.nodes[:-1, K.N_J] + self.nodes[1:, K.N_J])
        j_el[0] = 0.5 * (self.nodes[1, K.N_J]) + 0.5 * (self.nodes[0, K.N_J] - self.prm[K.P_J_TD])
        return float(np.sum(np.sqrt(j_el / self.elems[:, K.E_KT])))

    def torsional_stages(self, n_stages: int = 8) -> dict:
        """The string as a torsional transmission line for the surface-only bit-speed estimate: stages top
        down, each a lossless uniform pipe (impedance Z = sqrt(GJ rho J), N m s/rad; wave time tau, s)
        ending in the lumped mud damping (N m s/rad) and wall-contact data of its nodes. Stages break at
        every change of Z and are at most 1/n_stages of the total wave time, so the damping stays
        distributed. From the string's design, as a rig's own string model would be."""
        el, nd = self.elems, self.nodes
        j_per_m = self.segments.polar_inertia_kg_m if hasattr(self, "segments") else None
        if j_per_m is None:  # a hand-built model: the per-length inertia from the lumped nodes
            j_per_m = 0.5 * (nd[:-1, K.N_J] + nd[1:, K.N_J]) / el[:, K.E_L]
            j_per_m[0] = (0.5 * nd[1, K.N_J] + (nd[0, K.N_J] - self.prm[K.P_J_TD])) / el[0, K.E_L]
        gj = el[:, K.E_KT] * el[:, K.E_L]
        z_el = np.sqrt(gj * j_per_m)
        tau_el = el[:, K.E_L] * np.sqrt(j_per_m / gj)
        tau_max = tau_el.sum() / max(int(n_stages), 1) * (1 + 1e-9)
        z, tau, c, fn_r, mu_k, mu_s, r = [], [], [], [], [], [], []
        for e in range(self.n_el):
            new_stage = not z or abs(z[-1] - z_el[e]) > 1e-9 * z_el[e] or tau[-1] + tau_el[e] > tau_max
            if new_stage:
                z.append(z_el[e]), tau.append(0.0), c.append(0.0), fn_r.append(0.0)
                mu_k.append(0.0), mu_s.append(0.0), r.append(0.0)
            i = e + 1  # the element's lower node
            tau[-1] += tau_el[e]
            c[-1] += nd[i, K.N_CT]
            f = nd[i, K.N_FN]
            fn_r[-1] += f * nd[i, K.N_R]
            mu_k[-1] += f * nd[i, K.N_R] * nd[i, K.N_MUK]
            mu_s[-1] += f * nd[i, K.N_R] * nd[i, K.N_MUS]
            r[-1] += f * nd[i, K.N_R] ** 2
        fn_r, mu_k, mu_s, r = map(np.asarray, (fn_r, mu_k, mu_s, r))
        safe = np.where(fn_r > 0, fn_r, 1.0)
        return {
            "z": np.asarray(z), "tau_s": np.asarray(tau), "damping": np.asarray(c),
            "fn_r": fn_r, "mu_k": mu_k / safe, "mu_s": mu_s / safe, "r_m": r / safe,
            "top_damping": float(nd[0, K.N_CT]), "top_fn_r": float(nd[0, K.N_FN] * nd[0, K.N_R]),
            "top_mu_k": float(nd[0, K.N_MUK]), "top_mu_s": float(nd[0, K.N_MUS]), "top_r_m": float(nd[0, K.N_R]),
            "eps_m_s": float(self.prm[K.P_FRIC_EPS]), "v_stribeck_m_s": float(self.prm[K.P_V_STRIBECK]),
        }

    def torsional_stiffness_nm_rad(self) -> float:
        return 1.0 / float(np.sum(1.0 / self.elems[:, K.E_KT]))

    # -- from a scene ------------------------------------------------------------------------------
    @classmethod
    def from_scene(cls, scene: Scene, segment_m: float | None = None, bha_segment_m: float | None = None):
        from drill_twin.models.soft_string import SoftStringModel
        from drill_twin.string import discretise
        from drill_twin.well import WellPath

        for sec in ("rig", "bit_rock", "model"):
            if sec not in scene.sections:
                raise ConfigError(sec, "section missing from the scene format")
        rig, br, mod = scene.section("rig"), scene.section("bit_rock"), scene.section("model")
        op = scene.operation
        seg_len = segment_m or mod.segment_length_m
        bha_len = bha_segment_m or min(mod.bha_segment_length_m, seg_len)
        segs = discretise(scene, seg_len, bha_len)
        path = WellPath.from_spec(scene.well)
        on_bottom = mod.initial_state == "on_bottom"
        if on_bottom and op.bit_depth_m < scene.well.total_md_m - 1e-6:
            raise ConfigError("model.initial_state", f"on_bottom needs the bit at the hole bottom "
                              f"({scene.well.total_md_m:g} m), operation.bit_depth is {op.bit_depth_m:g} m")
        ss = SoftStringModel(scene, path=path, segments=segs)
        td = ss.run("drilling" if on_bottom else "rotating")
        length = segs.length_m
        cos_inc = np.cos(ss.inc_mid_rad)
        n = len(segs)

        def lump(per_seg):
            out = np.zeros(n + 1)
            out[:-1] += 0.5 * per_seg
            out[1:] += 0.5 * per_seg
            return out

        nodes = np.zeros((n + 1, K.N_COLS))
        nodes[:, K.N_M] = lump(segs.linear_mass_kg_m * length)
        nodes[:, K.N_J] = lump(segs.polar_inertia_kg_m * length)
        nodes[:, K.N_W] = lump(segs.buoyed_weight_n_m * length * cos_inc)
        fn_seg = td.normal_n_m * length
        fn = lump(fn_seg)
        nodes[:, K.N_FN] = fn
        safe = np.where(fn > 0, fn, 1.0)
        nodes[:, K.N_R] = np.where(fn > 0, lump(fn_seg * segs.contact_radius_m) / safe, lump(segs.contact_radius_m))
        nodes[:, K.N_MUK] = np.where(fn > 0, lump(fn_seg * segs.friction) / safe, lump(segs.friction))
        nodes[:, K.N_MUS] = np.where(fn > 0, lump(fn_seg * segs.static_friction) / safe, lump(segs.static_friction))
        nodes[:, K.N_CA] = lump(mod.axial_damping_n_s_m_m * length)
        nodes[:, K.N_CT] = lump(mod.torsional_damping_nm_s_rad_m * length)
        nodes[:, K.N_DU:K.N_WV + 1] = contact_geometry(path, segs.nodes_md_m, segs.buoyed_weight_n_m * length)
        p = prm_from_sections(rig, br, mod, scene.string[0].od_m / 2.0, op.block_weight_n)
        nodes[0, K.N_M] += p[K.P_M_BLOCK]
        nodes[0, K.N_W] += op.block_weight_n
        nodes[0, K.N_J] += p[K.P_J_TD]
        elems = np.zeros((n, K.E_COLS))
        elems[:, K.E_KA] = segs.ea_n / length
        elems[:, K.E_KT] = segs.gj_nm2 / length
        elems[:, K.E_CA] = mod.structural_damping_s * elems[:, K.E_KA]
        elems[:, K.E_CT] = mod.structural_damping_s * elems[:, K.E_KT]
        elems[:, K.E_L] = length

        clearance = scene.well.total_md_m - op.bit_depth_m
        if clearance < 1e-6:
            clearance = mod.off_bottom_clearance_m
        ic = InitialCondition(
            wob_n=op.wob_n if on_bottom else 0.0,
            rpm=op.rotary_speed_rad_s * RAD_S_TO_RPM if mod.initial_rotation else 0.0,
            clearance_m=clearance,
        )
        model = cls(nodes, elems, p, segs.nodes_md_m, initial=ic)
        model.scene = scene
        model.segments = segs
        model.soft_string = td
        return model
