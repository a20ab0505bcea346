"""Linear stability of steady drilling: a torsional string with top drive, PI speed controller and a
velocity-weakening bit, linearised by hand about steady rotation (independent of the twin's right-hand
side and its finite-difference Jacobian), and the RPM where stick-slip sets in.

Linear model (deviations from steady rotation at w0, WOB held constant):
    J_i dw_i/dt = T_i - T_(i-1) - (c_i + s_f,i) w_i          node i = 0..n (0: quill, n: bit)
    T_e = k_e psi_e + beta k_e (w_(e+1) - w_e),  dpsi_e/dt = w_(e+1) - w_e
    node 0:  + n K_m I - c_r w_0;   L dI/dt = -(K_p + K_m n) w_0 + K_i e - R I;   de/dt = -w_0
    node n:  - s_b w_n,  s_b = dTOB/dw at w0, by the scene's bit_rock.friction_law:
      eq19:    s_b = WOB r_b mu_d f'(w0 / w_ref) / w_ref, f(x) = tanh(x) + a1 x / (1 + a2 x^2) (paper eq. 19),
               f'(x) = sech^2(x) + a1 (1 - a2 x^2) / (1 + a2 x^2)^2;
      karnopp: sliding on g(w) = WOB r_b (mu_k + (mu_s - mu_k) exp(-w / w_s)) (steady drilling is far above
               the stick band), s_b = -WOB r_b (mu_s - mu_k) exp(-w0 / w_s) / w_s;
with
s_f,i the slope of the wall-friction torque (Stribeck, against the soft-string normal force) and J_i, k_e,
c_i lumped by hand from the string segments (half of each adjacent segment), beta the Kelvin-Voigt time.
Negative s_b is the bit's negative damping; steady drilling is stable when every eigenvalue of the linear
system has a negative real part. Axial coupling (WOB changing through the depth-of-cut ROP law) is left
out: at the default scene it changes the bit torque by < 1 % of s_b per rad/s (see `axial_coupling_ratio`).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg


def _bit_torque_per_wob(br, r_b: float, w0: float) -> float:
    """Bit torque per newton of WOB in steady sliding at w0 (the laws of physics/friction_laws, by hand)."""
    if br.friction_law == "karnopp":
        return r_b * (br.mu_k + (br.mu_s - br.mu_k) * np.exp(-w0 / br.stribeck_velocity_rad_s))
    x = w0 / br.velocity_scale_rad_s
    return r_b * br.mu_d * (np.tanh(x) + br.a1 * x / (1 + br.a2 * x * x))


def _bit_slope(scene, wob_n: float, w0: float) -> float:
    br = scene.section("bit_rock")
    r_b = br.bit_radius_m or scene.string[0].od_m / 2.0
    if br.friction_law == "karnopp":
        w_s = br.stribeck_velocity_rad_s
        return -wob_n * r_b * (br.mu_s - br.mu_k) * np.exp(-w0 / w_s) / w_s
    if br.friction_law != "eq19":
        raise ValueError(f"no hand-derived slope for bit friction law {br.friction_law!r}")
    x = w0 / br.velocity_scale_rad_s
    fprime = 1.0 / np.cosh(x) ** 2 + br.a1 * (1.0 - br.a2 * x * x) / (1.0 + br.a2 * x * x) ** 2
    return wob_n * r_b * br.mu_d * fprime / br.velocity_scale_rad_s


def _wall_slope(scene, segs, w0: float) -> np.ndarray:
    """d(friction torque)/dw per node from the soft-string normal force of drilling (0 in a vertical well)."""
    from drill_twin.models.soft_string import SoftStringModel
    from drill_twin.well import WellPath

    mod = scene.section("model")
    ss = SoftStringModel(scene, path=WellPath.from_spec(scene.well), segments=segs).run("drilling")
    fn_seg = ss.normal_n_m * segs.length_m
    eps, v_s = mod.friction_regularisation_m_s, mod.stribeck_velocity_m_s
    out = np.zeros(len(segs) + 1)
    for k in range(len(segs)):
        r, muk, mus = segs.contact_radius_m[k], segs.friction[k], segs.static_friction[k]
        vt = r * w0
        mu = muk + (mus - muk) * np.exp(-abs(vt) / v_s)
        dmu = -(mus - muk) / v_s * np.exp(-abs(vt) / v_s)
        g = vt / np.sqrt(vt * vt + eps * eps)
        dg = eps * eps / (vt * vt + eps * eps) ** 1.5
        slope = fn_seg[k] * r * r * (dmu * g + mu * dg)
        out[k] += 0.5 * slope
        out[k + 1] += 0.5 * slope
    return out


def state_matrix(scene, rpm: float, wob_n: float | None = None) -> np.ndarray:
    """A of dx/dt = A x, x = (w_0..w_n, psi_0..psi_(n-1), I, e), about steady rotation at `rpm`."""
    from drill_twin.string import discretise

    mod, rig = scene.section("model"), scene.section("rig")
    wob = scene.operation.wob_n if wob_n is None else float(wob_n)
    w0 = rpm * np.pi / 30.0
    segs = discretise(scene, mod.segment_length_m, min(mod.bha_segment_length_m, mod.segment_length_m))
    L = segs.length_m
    n = len(L)
    J = np.zeros(n + 1)
    J[:-1] += 0.5 * segs.polar_inertia_kg_m * L
    J[1:] += 0.5 * segs.polar_inertia_kg_m * L
    J[0] += rig.quill_inertia_kg_m2 + rig.gear_ratio ** 2 * rig.rotor_inertia_kg_m2
    c = np.zeros(n + 1)
    c[:-1] += 0.5 * mod.torsional_damping_nm_s_rad_m * L
    c[1:] += 0.5 * mod.torsional_damping_nm_s_rad_m * L
    c += _wall_slope(scene, segs, w0)
    c[0] += rig.rotor_damping_nm_s_rad
    c[-1] += _bit_slope(scene, wob, w0)
    k = segs.gj_nm2 / L
    beta = mod.structural_damping_s
    nw, ns = n + 1, n
    N = nw + ns + 2
    A = np.zeros((N, N))
    iI, ie = nw + ns, nw + ns + 1
    for e in range(n):  # element e between nodes e and e+1: torque T_e = k psi + beta k (w_(e+1) - w_e)
        p = nw + e
        A[p, e + 1] += 1.0
        A[p, e] -= 1.0
        for node, sign in ((e, 1.0), (e + 1, -1.0)):  # +T_e on the node above, -T_e on the node below
            A[node, p] += sign * k[e] / J[node]
            A[node, e + 1] += sign * beta * k[e] / J[node]
            A[node, e] -= sign * beta * k[e] / J[node]
    for i in range(nw):
        A[i, i] -= c[i] / J[i]
    km_n = rig.motor_constant_nm_a * rig.gear_ratio
    A[0, iI] += km_n / J[0]
    A[iI, 0] = -(rig.speed_kp_v_s_rad + km_n) / rig.motor_inductance_h
    A[iI, ie] = rig.speed_ki_v_rad / rig.motor_inductance_h
    A[iI, iI] = -rig.motor_resistance_ohm / rig.motor_inductance_h
    A[ie, 0] = -1.0
    return A


def first_mode_rad_s(scene) -> float:
    """Rayleigh estimate of the first torsional frequency (rad/s) of the string clamped at the top, from
    its static twist shape under a bit torque (the shift of the sparse eigen-solve)."""
    from drill_twin.string import discretise

    mod = scene.section("model")
    segs = discretise(scene, mod.segment_length_m, min(mod.bha_segment_length_m, mod.segment_length_m))
    L = segs.length_m
    phi = np.concatenate([[0.0], np.cumsum(L / segs.gj_nm2)])  # twist under a unit bit torque
    J = np.zeros(len(L) + 1)
    J[:-1] += 0.5 * segs.polar_inertia_kg_m * L
    J[1:] += 0.5 * segs.polar_inertia_kg_m * L
    return float(np.sqrt(phi[-1] / np.sum(J * phi ** 2)))


def growth_rate(scene, rpm: float, wob_n: float | None = None, method: str = "sparse") -> float:
    """Largest real part of the eigenvalues (1/s): > 0 unstable (stick-slip grows), < 0 stable.
    method dense: all eigenvalues (scipy.linalg.eigvals); sparse: the 12 nearest to i w1 and the 6
    nearest to 0 by shift-invert Arnoldi (the low torsional modes and the drive's own modes, where
    velocity weakening can win: higher modes carry more Kelvin-Voigt damping)."""
    A = state_matrix(scene, rpm, wob_n)
    if method == "dense":
        return float(np.max(scipy.linalg.eigvals(A).real))
    from scipy.sparse import csc_matrix
    from scipy.sparse.linalg import eigs

    As = csc_matrix(A.astype(complex))
    w1 = first_mode_rad_s(scene)
    vals = np.concatenate([eigs(As, k=12, sigma=1j * w1, return_eigenvectors=False),
                           eigs(As, k=6, sigma=0.05 * w1, return_eigenvectors=False)])
    return float(np.max(vals.real))


def stability_boundary_rpm(scene, wob_n: float | None = None, lo: float = 20.0, hi: float = 400.0,
                           tol_rpm: float = 0.05) -> float:
    """The RPM above which steady drilling is linearly stable: the root of the growth rate in [lo, hi]
    (Brent's method), with lo in the velocity-weakening range where it is unstable; nan when the growth
    rate does not change sign there. (At very low RPM, below the peak of eq. 19, the bit damps again.)"""
    import scipy.optimize

    g_lo, g_hi = growth_rate(scene, lo, wob_n), growth_rate(scene, hi, wob_n)
    if not (g_lo > 0 > g_hi):
        return float("nan")
    return float(scipy.optimize.brentq(lambda r: growth_rate(scene, r, wob_n), lo, hi, xtol=tol_rpm))


def axial_coupling_ratio(scene, rpm: float, wob_n: float | None = None, period_s: float = 7.0) -> float:
    """Bound on the left-out axial coupling: the bit-torque change through WOB per rad/s of bit-speed swing
    (the ROP swing k_rop WOB dw / 2 pi, integrated over a quarter period against the string's axial
    stiffness) over |s_b|. Small means the torsional linear model suffices."""
    from drill_twin.string import discretise

    br = scene.section("bit_rock")
    wob = scene.operation.wob_n if wob_n is None else float(wob_n)
    w0 = rpm * np.pi / 30.0
    segs = discretise(scene, 10.0)
    k_axial = 1.0 / float(np.sum(segs.length_m / segs.ea_n))
    d_rop = br.rop_coefficient_m_n * wob / (2 * np.pi)  # m/s per rad/s
    d_wob = k_axial * d_rop * period_s / (2 * np.pi)  # N per rad/s, amplitude at the oscillation
    r_b = br.bit_radius_m or scene.string[0].od_m / 2.0
    return float(abs(d_wob * _bit_torque_per_wob(br, r_b, w0)) / abs(_bit_slope(scene, wob, w0)))
