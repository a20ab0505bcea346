"""Rig boundaries of the ANCF string in the hole (drill_twin.models.ancf_rung) as one numba kernel over flat
arrays, with its forward-difference Jacobian columns: the drill line on the top node (hoist), the top drive
(paper eqs. 16-17) on its twist, the bit-rock law (eqs. 18-19, drill_twin.physics.bit_rock and
friction_laws) and the hole bottom's lateral hold on the bit node.

State layout (drill_twin.models.ancf_rung): [motor_current, pi_integral, line_stretch | (u_j, v_j) of the nb
beam coordinates interleaved from `off` | lobe_c, lobe_s, drilled]; node k's coordinates start at beam index
7 k (r, theta, r'). The kernel writes g (the boundary terms: rows of the top and bit extras, of node 0's and
the bit node's seven force rows; every other entry is left alone) and diag (DG_* below).

top_rig = False leaves the hoist and the top drive out (their rows 0..2 and node 0's rows stay zero): the
hybrid rung's ANCF part, whose top node is coupled to the axial-torsional string instead.

Numba kernels, cache=True.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from drill_twin.physics import axial_torsional as K
from drill_twin.physics import friction_laws as FL
from drill_twin.physics.ancf_element import NDOF_NODE, NODE_TWIST
from drill_twin.physics.bit_rock import lobe_profile, rop, wob_static
from drill_twin.physics.hoist import line_force
from drill_twin.physics.kernel_cache import drop_stale_cache
from drill_twin.physics.smooth import sigmoid
from drill_twin.physics.top_drive import (MODE_KINEMATIC, MODE_RPM, current_rate, integral_rate, limited_voltage,
                                          pi_voltage, quill_torque)

drop_stale_cache(__file__, ("ancf_element.py", "axial_torsional.py", "friction_laws.py", "bit_rock.py", "hoist.py",
                            "smooth.py", "top_drive.py"))

# diag slots
DG_HOOKLOAD = 0
DG_V_HOOK = 1
DG_VOLT = 2
DG_MOTOR_TORQUE = 3  # NaN in kinematic mode (the rung fills it from the string torque)
DG_WOB = 4
DG_TOB = 5
DG_ROP = 6
DG_GAP = 7
DG_COLS = 8
DIAG_NAMES = ("hookload_n", "hook_velocity_m_s", "motor_voltage_v", "motor_torque_nm", "wob_n", "bit_torque_nm",
              "rop_m_s", "gap_m")
"""The rung's _diag names of the DG_* slots, in order."""


@njit(cache=True)
def rig_boundary(t, y, yp, off, nb, bit_node, q_ref, t_top, t_bit, a_bit, md_bit_ref, hole_depth0, block_mass,
                 k_bit_lat, j_bit, top_rig, prm, inp, f_theta_bit, g, diag):
    """Boundary terms g at (t, y, yp) (see the module doc); f_theta_bit: the beam's net force on the bit
    node's twist (the torque the string applies to the bit is its negative). Returns the row the top twist's
    tracking equation overwrites in kinematic mode, else -1."""
    p = prm
    o = off
    iI, iE, iD = 0, 1, 2
    iC, iS, iDr = o + 2 * nb, o + 2 * nb + 1, o + 2 * nb + 2
    g[iI] = 0.0
    g[iE] = 0.0
    g[iD] = 0.0
    g[iC] = 0.0
    g[iS] = 0.0
    g[iDr] = 0.0
    bb = NDOF_NODE * bit_node
    for k in range(NDOF_NODE):
        g[o + 2 * k + 1] = 0.0
        g[o + 2 * (bb + k) + 1] = 0.0
    overwrite = -1
    if top_rig:
        # --- hoist: drill line ---
        v_hook = K.input_value(inp, K.IN_V_HOOK, t)[0]
        v_ax = 0.0
        a_ax = 0.0
        for i in range(3):
            v_ax += t_top[i] * y[o + 2 * i + 1]
            a_ax += t_top[i] * yp[o + 2 * i + 1]
        fl = line_force(y[iD], v_ax, v_hook, p[K.P_K_LINE], p[K.P_C_LINE])
        g[iD] = yp[iD] - (v_ax - v_hook)
        for i in range(3):
            g[o + 2 * i + 1] += (block_mass * a_ax + fl) * t_top[i]
        g[o + 2 * 2 + 1] -= p[K.P_W_BLOCK]  # block weight down (+z)
        diag[DG_HOOKLOAD] = fl
        diag[DG_V_HOOK] = v_hook
        # --- top drive (eqs. 16-17) on the top twist ---
        w0 = y[o + 2 * NODE_TWIST + 1]
        r0 = o + 2 * NODE_TWIST + 1
        j_td = p[K.P_J_TD]
        mode = p[K.P_TD_MODE]
        km, gear = p[K.P_K_M], p[K.P_GEAR]
        if mode == MODE_KINEMATIC:
            ws, dws = K.input_value(inp, K.IN_W_SURF, t)
            scale = j_td if j_td > 0 else 1.0
            g[r0] = scale * (yp[r0] - dws - (ws - w0) / p[K.P_TAU_KIN])
            overwrite = r0
            g[iI] = yp[iI]
            g[iE] = yp[iE]
            diag[DG_VOLT] = 0.0
            diag[DG_MOTOR_TORQUE] = np.nan
        else:
            if mode == MODE_RPM:
                wset = K.input_value(inp, K.IN_W_SET, t)[0]
                vcmd = pi_voltage(wset, w0, y[iE], km, gear, p[K.P_KP], p[K.P_KI])
                volt, slope = limited_voltage(vcmd, y[iI], w0, p[K.P_R_M], p[K.P_L_M], km, gear, p[K.P_I_MAX],
                                              p[K.P_TAU_LIM], p[K.P_LIM_SMOOTH])
                g[iE] = yp[iE] - integral_rate(wset, w0, slope)
            else:
                vcmd = K.input_value(inp, K.IN_VOLT, t)[0]
                volt, slope = limited_voltage(vcmd, y[iI], w0, p[K.P_R_M], p[K.P_L_M], km, gear, p[K.P_I_MAX],
                                              p[K.P_TAU_LIM], p[K.P_LIM_SMOOTH])
                g[iE] = yp[iE]
            g[iI] = yp[iI] - current_rate(volt, y[iI], w0, p[K.P_R_M], p[K.P_L_M], km, gear)
            tq = quill_torque(y[iI], km, gear)
            g[r0] += j_td * yp[r0] + p[K.P_C_ROTOR] * w0 - tq
            diag[DG_VOLT] = volt
            diag[DG_MOTOR_TORQUE] = tq
    # --- bit-rock (eqs. 18-19) on the bit node ---
    ub_t = 0.0
    vb = 0.0
    for i in range(3):
        ub_t += t_bit[i] * y[o + 2 * (bb + i)]
        vb += t_bit[i] * y[o + 2 * (bb + i) + 1]
    wb = y[o + 2 * (bb + NODE_TWIST) + 1]
    c, s = y[iC], y[iS]
    gap = ub_t + md_bit_ref - hole_depth0 - y[iDr]
    nl = p[K.P_N_LOBES] if p[K.P_S0] != 0.0 else 0.0
    relax = 1.0 - (c * c + s * s)
    g[iC] = yp[iC] - (-nl * wb * s + relax * c)
    g[iS] = yp[iS] - (nl * wb * c + relax * s)
    wob = 0.0
    tq_bit = 0.0
    rate = 0.0
    on = 0.0
    if p[K.P_BIT_ON] != 0.0:
        prof = lobe_profile(c, s)
        wst = wob_static(gap, prof, p[K.P_K_C], p[K.P_S0], p[K.P_EPS_C])
        rate = rop(wst, wb, p[K.P_K_ROP], p[K.P_WOB0], p[K.P_W_EPS])
        on = sigmoid(gap - p[K.P_S0] * prof, p[K.P_EPS_C])
        wob = wst
        if p[K.P_C_C] != 0.0:
            wob = max(wst + p[K.P_C_C] * (vb - rate) * on, 0.0)
        if p[K.P_WOB_IMPOSED] != 0.0:
            wob = max(K.input_value(inp, K.IN_WOB, t)[0], 0.0)
            rate = rop(wob, wb, p[K.P_K_ROP], p[K.P_WOB0], p[K.P_W_EPS])
            on = 1.0
        tq_bit = FL.bit_friction(wob, wb, -f_theta_bit, j_bit, p)
    g[iDr] = yp[iDr] - rate
    # lateral hold: rho = (x_b - a_bit) normal to t_bit
    rho = np.empty(3)
    for i in range(3):
        rho[i] = q_ref[bb + i] + y[o + 2 * (bb + i)] - a_bit[i]
    rt = rho[0] * t_bit[0] + rho[1] * t_bit[1] + rho[2] * t_bit[2]
    for i in range(3):
        g[o + 2 * (bb + i) + 1] += wob * t_bit[i] + k_bit_lat * on * (rho[i] - rt * t_bit[i])
    g[o + 2 * (bb + NODE_TWIST) + 1] += tq_bit
    diag[DG_WOB] = wob
    diag[DG_TOB] = tq_bit
    diag[DG_ROP] = rate
    diag[DG_GAP] = gap
    return overwrite


@njit(cache=True)
def rig_boundary_fd(t, y, yp, cj, ytyp, cols, rows, U, off, nb, bit_node, q_ref, t_top, t_bit, a_bit, md_bit_ref,
                    hole_depth0, block_mass, k_bit_lat, j_bit, top_rig, prm, inp, f_theta_bit, ab, g0, g1, yy, pp,
                    diag):
    """Add the forward differences d g[rows] / d y[c] + cj d g[rows] / d y'[c] of rig_boundary over the columns
    `cols` into the compact band ab[U + r - c, c] (entries within the half band U); step 1e-7 max(|y_c|,
    ytyp_c, 1e-8). g0 must hold rig_boundary at (t, y, yp); g1, yy, pp: scratch of the state's length (yy, pp
    copies of y, yp on entry, restored on exit)."""
    for k in range(cols.shape[0]):
        c = cols[k]
        h = 1e-7 * max(abs(y[c]), ytyp[c], 1e-8)
        yy[c] += h
        pp[c] += cj * h
        rig_boundary(t, yy, pp, off, nb, bit_node, q_ref, t_top, t_bit, a_bit, md_bit_ref, hole_depth0,
                     block_mass, k_bit_lat, j_bit, top_rig, prm, inp, f_theta_bit, g1, diag)
        yy[c] = y[c]
        pp[c] = yp[c]
        for m in range(rows.shape[0]):
            r = rows[m]
            val = (g1[r] - g0[r]) / h
            if val != 0.0 and abs(r - c) <= U:
                ab[U + r - c, c] += val


@njit(cache=True)
def apply_boundary(res, g, off, bit_node, fixed, extra_rows, overwrite):
    """The rig boundary's terms g (rig_boundary's output) into the residual res: the rows extra_rows (the top
    and bit extras) set to g, the force rows of node 0's and the bit node's free coordinates (fixed False)
    incremented by g, then the row `overwrite` (>= 0: the top twist in kinematic mode) set to g."""
    for k in range(extra_rows.shape[0]):
        r = extra_rows[k]
        res[r] = g[r]
    for node in (0, bit_node):
        for c in range(NDOF_NODE):
            j = NDOF_NODE * node + c
            if not fixed[j]:
                r = off + 2 * j + 1
                res[r] += g[r]
    if overwrite >= 0:
        res[overwrite] = g[overwrite]
