"""Axial-torsional lumped-mass string kernels (numba): right-hand side, coloured finite-difference band
Jacobian, energy and load profiles over flat arrays.

Unknowns node by node so the Jacobian is banded (half-bandwidth 4):
    y = [I, e_int, d_line,  v_0, w_0, e_0, psi_0,  v_1, w_1, e_1, psi_1, ...,  v_n, w_n,  c, s, gap, drilled (, z)]
I motor current, e_int PI-controller integral, d_line drill-line stretch; per node i axial velocity v_i
(m/s, + down) and angular velocity w_i (rad/s); per element i (node i to i+1) stretch e_i (m) and twist
psi_i = phi_(i+1) - phi_i (rad); at the bit the unit vector (c, s) = (cos, sin)(n_lobes phi_bit), the gap
bit MD - hole-bottom MD and the drilled length; z the bit friction law's own state when it has one
(friction_laws.BitLaw.state; its index in prm[P_BIT_STATE], half-bandwidth then 5: it is 5 from w_n) and its
second state after it when it has two (BitLaw.state2, prm[P_BIT_STATE2], half-bandwidth 6). Strain-type unknowns (stretch, twist, gap) stay small
however far the string turns or moves, so CVODE's relative tolerance acts on what matters.

Element forces: F = EA/L e + c_int de/dt (tension +), T = GJ/L psi + c_int dpsi/dt. Node i:
    M_i dv_i/dt = W_i + F_i - F_(i-1) - c_a v_i - f_a,i (+ boundary terms)
    J_i dw_i/dt =       T_i - T_(i-1) - c_t w_i - f_t,i
Wall friction from the normal force N_i (per node, N) acts against the pipe surface's slip
velocity (v, r w), by the scene's wall law (physics.wall_friction_laws; default `stribeck`: magnitude
mu(|slip|) N_i |slip| / sqrt(|slip|^2 + eps^2), mu = mu_k + (mu_s - mu_k) exp(-|slip| / v_s); `karnopp`
holds a node at rest below mu_s N_i); so rotation turns most of the friction into torque and
axial drag falls as v / (r w), as on a rig. N_i follows the live axial force (P_CONTACT_LIVE = 1):
Johancsik's soft-string normal force in vector form over the node's tributary length,
    N_i = |F_i d_i + W_i|  (smoothed: sqrt(|.|^2 + eps_N^2) - eps_N),
d_i = t_(i+1/2) - t_(i-1/2) the dogleg vector and W_i the lateral buoyed weight, both in the hole's normal
plane at the node (constant geometry, columns N_DU..N_WV), F_i the mean elastic tension EA/L e of the
adjacent elements. Only the elastic part: the internal damper would couple w_i to v_(i-1), outside the
band. P_CONTACT_LIVE = 0 keeps N_i frozen at N_FN.

Top drive (drill_twin.physics.top_drive): eq. 17 with the converter's smooth current limit (torque limit
n K_m I_max) in voltage and RPM modes, the PI speed controller with conditional-integration anti-windup.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from drill_twin.physics.bit_rock import lobe_profile, rop, wob_static
from drill_twin.physics.friction_laws import (N_SLOTS, P_BIT_LAW, P_BIT_STATE, P_BIT_STATE2, P_MU_K,  # noqa: F401
                                              P_MU_S, P_TAU_STICK, P_W_STICK, P_W_STRIBECK, bit_friction_states)
from drill_twin.physics.hoist import MODE_KINEMATIC as HOIST_KINEMATIC
from drill_twin.physics.hoist import line_force
from drill_twin.physics.kernel_cache import drop_stale_cache
from drill_twin.physics.smooth import sigmoid
from drill_twin.physics.top_drive import MODE_KINEMATIC as TD_KINEMATIC
from drill_twin.physics.top_drive import MODE_RPM as TD_RPM
from drill_twin.physics.top_drive import current_rate, integral_rate, limited_voltage, pi_voltage, quill_torque
from drill_twin.physics.wall_friction_laws import N_SLOTS as WALL_SLOTS
from drill_twin.physics.wall_friction_laws import (P_WALL_LAW, P_WALL_TAU_STICK, P_WALL_V_STICK,  # noqa: F401
                                                   wall_friction)


drop_stale_cache(__file__, ("bit_rock.py", "friction_laws.py", "hoist.py", "top_drive.py", "smooth.py",
                            "wall_friction_laws.py"))

# --- node property columns (nodes array, shape (n+1, N_COLS)) ---
N_M = 0  # axial mass, kg (node 0 includes the block, fluid added mass included)
N_J = 1  # rotary inertia, kg m^2 (node 0 includes the top drive, J_r + n^2 J_m)
N_W = 2  # gravity force along the path, N (buoyed weight * cos(inc); node 0 includes block weight)
N_FN = 3  # wall normal force on the node's tributary length, N
N_R = 4  # contact radius, m
N_MUK = 5  # sliding friction
N_MUS = 6  # static friction
N_CA = 7  # axial viscous damping to the mud, N s/m
N_CT = 8  # torsional viscous damping to the mud, N m s/rad
N_DU = 9  # dogleg vector t_(i+1/2) - t_(i-1/2) in the node's normal plane, component along u (-)
N_DV = 10  # ... along v = t x u
N_WU = 11  # lateral buoyed weight of the tributary length along u, N
N_WV = 12  # ... along v
N_COLS = 13
# --- element columns (elems, shape (n, E_COLS)) ---
E_KA = 0  # EA/L, N/m
E_KT = 1  # GJ/L, N m/rad
E_CA = 2  # internal axial damping, N s/m
E_CT = 3  # internal torsional damping, N m s/rad
E_L = 4  # length, m
E_COLS = 5
# --- scalar parameters (prm) ---
P_FRIC_EPS = 0  # friction regularisation velocity, m/s
P_V_STRIBECK = 1  # static -> kinetic decay velocity, m/s
P_HOIST_MODE = 2
P_K_LINE = 3
P_C_LINE = 4
P_TAU_KIN = 5  # tracking time constant of kinematic boundaries, s
P_TD_MODE = 6
P_R_M = 7
P_L_M = 8
P_K_M = 9
P_GEAR = 10
P_C_ROTOR = 11
P_KP = 12
P_KI = 13
P_K_C = 14
P_C_C = 15
P_EPS_C = 16
P_S0 = 17
P_N_LOBES = 18
P_R_BIT = 19
P_MU_D = 20
P_W_REF = 21
P_A1 = 22
P_A2 = 23
P_K_ROP = 24
P_WOB0 = 25
P_W_EPS = 26
P_BIT_ON = 27
P_M_BLOCK = 28
P_W_BLOCK = 29
P_J_TD = 30
P_I_MAX = 31  # armature current limit, A (the top drive's torque limit / (n K_m)); <= 0: none
P_LIM_SMOOTH = 32  # corner width of the smooth current limit, fraction of (R + K_c) I_max volts
P_TAU_LIM = 33  # time constant of the current-limit loop, s
P_CONTACT_LIVE = 34  # 1: N_i from the live axial force; 0: frozen at N_FN
P_FN_EPS = 35  # smoothing of |F d + W| near zero, N
# P_BIT_LAW .. friction_laws.N_SLOTS - 1 = 36 ..: the bit friction law, its parameters and the indices of its
#   states in y (physics.friction_laws; 0: none)
# P_WALL_LAW .. P_WALL_TAU_STICK = friction_laws.N_SLOTS + 0 .. 2: the wall friction law and its parameters (physics.wall_friction_laws)
P_WOB_IMPOSED = WALL_SLOTS  # 1: the WOB is the input IN_WOB (e.g. a measured one), not the contact law
P_COLS = P_WOB_IMPOSED + 1
# --- inputs (inp): IN_COUNT inputs x [old, new, t0, t1]: linear ramp old -> new over [t0, t1] ---
IN_V_HOOK = 0
IN_VOLT = 1
IN_W_SET = 2
IN_W_SURF = 3
IN_WOB = 4  # imposed WOB, N (used while P_WOB_IMPOSED = 1)
IN_COUNT = 5
# --- diagnostics written by the kernel ---
D_HOOKLOAD = 0  # drill-line tension incl. block weight, N
D_SURF_TORQUE = 1  # torque the top drive puts into the string, N m
D_MOTOR_TORQUE = 2  # n K_m I at the quill, N m
D_VOLT = 3
D_WOB = 4
D_TOB = 5
D_ROP = 6
D_V_HOOK = 7
D_W_SET = 8
D_COLS = 9

TOP = 3  # states before node 0
NODE = 4  # states per node (v, w, e, psi)
BIT_EXTRA = 4  # c, s, gap, drilled after the bit node's v, w
LBAND = 4
UBAND = 4


def n_states(n_elements: int) -> int:
    return TOP + NODE * n_elements + 2 + BIT_EXTRA


@njit(cache=True, inline="always")
def input_value(inp, k, t):
    """Value and slope of input k at time t (ramp from old to new over [t0, t1], else constant)."""
    old = inp[4 * k]
    new = inp[4 * k + 1]
    t0 = inp[4 * k + 2]
    t1 = inp[4 * k + 3]
    if t1 <= t0 or t >= t1:
        return new, 0.0
    if t <= t0:
        return old, 0.0
    slope = (new - old) / (t1 - t0)
    return old + slope * (t - t0), slope


@njit(cache=True, inline="always")
def normal_force(nodes, i, f_node, live, eps_n):
    """Wall normal force on node i (N): |F d_i + W_i| smoothed near zero, or the frozen N_FN."""
    if live == 0.0:
        return nodes[i, N_FN]
    a = f_node * nodes[i, N_DU] + nodes[i, N_WU]
    b = f_node * nodes[i, N_DV] + nodes[i, N_WV]
    return np.sqrt(a * a + b * b + eps_n * eps_n) - eps_n


@njit(cache=True, inline="always")
def node_tension(fe_above, fe_below, i, n):
    """Mean elastic tension of the elements next to node i (the one element at the ends)."""
    if n == 0:
        return 0.0
    if i == 0:
        return fe_below
    if i == n:
        return fe_above
    return 0.5 * (fe_above + fe_below)


@njit(cache=True)
def normal_forces(y, nodes, elems, prm):
    """Wall normal force per node (N) in state y, as the right-hand side uses it."""
    n = elems.shape[0]
    out = np.empty(n + 1)
    fe_above = 0.0
    for i in range(n + 1):
        fe_below = elems[i, E_KA] * y[TOP + NODE * i + 2] if i < n else 0.0
        out[i] = normal_force(nodes, i, node_tension(fe_above, fe_below, i, n), prm[P_CONTACT_LIVE], prm[P_FN_EPS])
        fe_above = fe_below
    return out


@njit(cache=True)
def evaluate(t, y, yd, nodes, elems, prm, inp, diag):
    """Right-hand side dy/dt = f(t, y) into yd; boundary quantities into diag (see D_*)."""
    n = elems.shape[0]
    tau = prm[P_TAU_KIN]
    live = prm[P_CONTACT_LIVE]
    eps_n = prm[P_FN_EPS]
    v_hook, dv_hook = input_value(inp, IN_V_HOOK, t)
    f_above = 0.0
    t_above = 0.0
    fe_above = 0.0
    bit = TOP + NODE * n
    wob = 0.0
    tq_bit = 0.0
    rate = 0.0
    for i in range(n + 1):
        b = TOP + NODE * i
        v = y[b]
        w = y[b + 1]
        f_below = 0.0
        t_below = 0.0
        fe_below = 0.0
        if i < n:
            vn = y[b + NODE]
            wn = y[b + NODE + 1]
            fe_below = elems[i, E_KA] * y[b + 2]
            f_below = fe_below + elems[i, E_CA] * (vn - v)
            t_below = elems[i, E_KT] * y[b + 3] + elems[i, E_CT] * (wn - w)
            yd[b + 2] = vn - v
            yd[b + 3] = wn - w
        fn = normal_force(nodes, i, node_tension(fe_above, fe_below, i, n), live, eps_n)
        # force and torque everything but the wall applies (for wall laws that hold a stuck node)
        fw_app = nodes[i, N_W] + f_below - f_above - nodes[i, N_CA] * v
        tw_app = t_below - t_above - nodes[i, N_CT] * w
        fa, ft = wall_friction(v, w, fn, nodes[i, N_R], nodes[i, N_MUK], nodes[i, N_MUS], fw_app, tw_app,
                               nodes[i, N_M], nodes[i, N_J], prm)
        fsum = nodes[i, N_W] + f_below - f_above - nodes[i, N_CA] * v - fa
        tsum = t_below - t_above - nodes[i, N_CT] * w - ft
        if i == 0:
            # --- hoist ---
            if prm[P_HOIST_MODE] == HOIST_KINEMATIC:
                yd[2] = 0.0
                a0 = dv_hook + (v_hook - v) / tau
                yd[b] = a0
                diag[D_HOOKLOAD] = fsum - nodes[0, N_M] * a0
            else:
                fl = line_force(y[2], v, v_hook, prm[P_K_LINE], prm[P_C_LINE])
                yd[2] = v - v_hook
                yd[b] = (fsum - fl) / nodes[0, N_M]
                diag[D_HOOKLOAD] = fl
            # --- top drive ---
            mode = prm[P_TD_MODE]
            if mode == TD_KINEMATIC:
                ws, dws = input_value(inp, IN_W_SURF, t)
                alpha = dws + (ws - w) / tau
                yd[b + 1] = alpha
                yd[0] = 0.0
                yd[1] = 0.0
                diag[D_VOLT] = 0.0
                diag[D_W_SET] = ws
                diag[D_MOTOR_TORQUE] = nodes[0, N_J] * alpha - tsum
                diag[D_SURF_TORQUE] = (nodes[0, N_J] - prm[P_J_TD]) * alpha - tsum
            else:
                km = prm[P_K_M]
                gear = prm[P_GEAR]
                if mode == TD_RPM:
                    wset, _ = input_value(inp, IN_W_SET, t)
                    vcmd = pi_voltage(wset, w, y[1], km, gear, prm[P_KP], prm[P_KI])
                    volt, slope = limited_voltage(vcmd, y[0], w, prm[P_R_M], prm[P_L_M], km, gear, prm[P_I_MAX],
                                                  prm[P_TAU_LIM], prm[P_LIM_SMOOTH])
                    yd[1] = integral_rate(wset, w, slope)
                else:
                    vcmd, _ = input_value(inp, IN_VOLT, t)
                    volt, _ = limited_voltage(vcmd, y[0], w, prm[P_R_M], prm[P_L_M], km, gear, prm[P_I_MAX],
                                              prm[P_TAU_LIM], prm[P_LIM_SMOOTH])
                    wset = w
                    yd[1] = 0.0
                yd[0] = current_rate(volt, y[0], w, prm[P_R_M], prm[P_L_M], km, gear)
                tq = quill_torque(y[0], km, gear)
                alpha = (tsum + tq - prm[P_C_ROTOR] * w) / nodes[0, N_J]
                yd[b + 1] = alpha
                diag[D_VOLT] = volt
                diag[D_W_SET] = wset
                diag[D_MOTOR_TORQUE] = tq
                diag[D_SURF_TORQUE] = (nodes[0, N_J] - prm[P_J_TD]) * alpha - tsum
            diag[D_V_HOOK] = v_hook
            if n > 0:
                f_above = f_below
                t_above = t_below
                fe_above = fe_below
                continue
        if i == n:
            # --- bit-rock (eqs. 18-19) ---
            c = y[bit + 2]
            s = y[bit + 3]
            gap = y[bit + 4]
            nl = prm[P_N_LOBES]
            if prm[P_S0] == 0.0:
                nl = 0.0  # flat bottom: the lobe phase is not needed, do not make the solver track it
            zi = int(prm[P_BIT_STATE])
            zi2 = int(prm[P_BIT_STATE2])
            relax = 1.0 - (c * c + s * s)
            yd[bit + 2] = -nl * w * s + relax * c
            yd[bit + 3] = nl * w * c + relax * s
            # torque the rest of the system applies to the bit node (for laws that hold a stuck bit)
            t_app = tsum if n > 0 else nodes[0, N_J] * yd[b + 1]
            if prm[P_BIT_ON] != 0.0:
                prof = lobe_profile(c, s)
                wst = wob_static(gap, prof, prm[P_K_C], prm[P_S0], prm[P_EPS_C])
                rate = rop(wst, w, prm[P_K_ROP], prm[P_WOB0], prm[P_W_EPS])
                dgap = v - rate
                wob = wst
                if prm[P_C_C] != 0.0:
                    wob = max(wst + prm[P_C_C] * dgap * sigmoid(gap - prm[P_S0] * prof, prm[P_EPS_C]), 0.0)
                if prm[P_WOB_IMPOSED] != 0.0:  # the WOB is given (a brake pad, a measured log)
                    wob_in, _ = input_value(inp, IN_WOB, t)
                    wob = max(wob_in, 0.0)
                    rate = rop(wob, w, prm[P_K_ROP], prm[P_WOB0], prm[P_W_EPS])
                    dgap = v - rate
                tq_bit, dz, dz2 = bit_friction_states(wob, w, t_app, nodes[n, N_J], prm, y[zi] if zi > 0 else 0.0,
                                                      y[zi2] if zi2 > 0 else 0.0)
            else:
                dgap = v
                dz = 0.0
                dz2 = 0.0
            if zi > 0:  # the law's own state (the model adds it after the bit's unknowns)
                yd[zi] = dz
            if zi2 > 0:  # its second state, after the first
                yd[zi2] = dz2
            yd[bit + 4] = dgap
            yd[bit + 5] = rate
            fsum -= wob
            tsum -= tq_bit
            if n == 0:  # single node: boundaries above already wrote yd[b], yd[b+1]
                yd[b] += -wob / nodes[0, N_M]
                yd[b + 1] += -tq_bit / nodes[0, N_J]
                break
        yd[b] = fsum / nodes[i, N_M]
        yd[b + 1] = tsum / nodes[i, N_J]
        f_above = f_below
        t_above = t_below
        fe_above = fe_below
    diag[D_WOB] = wob
    diag[D_TOB] = tq_bit
    diag[D_ROP] = rate


@njit(cache=True)
def rhs(t, y, yd, nodes, elems, prm, inp, diag):
    evaluate(t, y, yd, nodes, elems, prm, inp, diag)


@njit(cache=True)
def _band_fd_fill(t, y, f0, out, compact, nodes, elems, prm, inp, diag, ytyp, lband, uband, ywork, fwork):
    """Coloured forward differences of the band of df/dy into out: out[i, j] (compact False, an (N, N)
    array) or out[uband + i - j, j] (compact True, LAPACK band storage). Shared by the two kernels below."""
    neq = y.shape[0]
    width = lband + uband + 1
    srur = 1.4901161193847656e-08
    for i in range(neq):
        ywork[i] = y[i]
    for k in range(min(width, neq)):
        for j in range(k, neq, width):
            h = srur * max(abs(y[j]), ytyp[j])
            ywork[j] = y[j] + h
        evaluate(t, ywork, fwork, nodes, elems, prm, inp, diag)
        for j in range(k, neq, width):
            h = ywork[j] - y[j]
            lo = max(0, j - uband)
            hi = min(neq, j + lband + 1)
            row0 = uband - j if compact else 0
            for i in range(lo, hi):
                out[row0 + i, j] = (fwork[i] - f0[i]) / h
            ywork[j] = y[j]


@njit(cache=True)
def band_jacobian_fd(t, y, f0, jac, nodes, elems, prm, inp, diag, ytyp, lband, uband, ywork, fwork):
    """Band Jacobian df/dy by coloured forward differences: columns j = k mod (lband+uband+1) share one
    right-hand-side evaluation, as they touch disjoint rows. Writes only the band of the (N, N) array.
    Every dependency must lie in the band: the live normal force of node i reads e_(i-1) and e_i (rows of
    v_i, w_i: at most 3 columns away), so it does."""
    _band_fd_fill(t, y, f0, jac, False, nodes, elems, prm, inp, diag, ytyp, lband, uband, ywork, fwork)


@njit(cache=True)
def band_jacobian_fd_compact(t, y, f0, ab, nodes, elems, prm, inp, diag, ytyp, lband, uband, ywork, fwork):
    """The band Jacobian of band_jacobian_fd in compact (LAPACK band) storage, O(N x bandwidth) memory:
    ab[uband + i - j, j] = df_i/dy_j, ab of shape (lband + uband + 1, N); entries outside the matrix stay."""
    _band_fd_fill(t, y, f0, ab, True, nodes, elems, prm, inp, diag, ytyp, lband, uband, ywork, fwork)


@njit(cache=True)
def energy(y, nodes, elems, prm, z_hook_m):
    """Mechanical energy: kinetic + strain + drill line - gravity work potential (J). Contact energy at
    the bit is not included (use off bottom). z_hook_m: drawworks end position (integral of hook velocity)."""
    n = elems.shape[0]
    ke = 0.0
    pe = 0.0
    u = z_hook_m + y[2]
    for i in range(n + 1):
        b = TOP + NODE * i
        ke += 0.5 * nodes[i, N_M] * y[b] ** 2 + 0.5 * nodes[i, N_J] * y[b + 1] ** 2
        pe -= nodes[i, N_W] * u
        if i < n:
            pe += 0.5 * elems[i, E_KA] * y[b + 2] ** 2 + 0.5 * elems[i, E_KT] * y[b + 3] ** 2
            u += y[b + 2]
    pe += 0.5 * prm[P_K_LINE] * y[2] ** 2
    return ke + pe


@njit(cache=True)
def element_loads(y, elems):
    """Axial force (tension +, N) and torque (drilling sense +, N m) in each element (elastic + internal
    damping)."""
    n = elems.shape[0]
    force = np.empty(n)
    torque = np.empty(n)
    for i in range(n):
        b = TOP + NODE * i
        force[i] = elems[i, E_KA] * y[b + 2] + elems[i, E_CA] * (y[b + NODE] - y[b])
        torque[i] = -(elems[i, E_KT] * y[b + 3] + elems[i, E_CT] * (y[b + NODE + 1] - y[b + 1]))
    return force, torque
