"""Wellbore contact (drill_twin.physics.contact, eqs. 13-15) and its assembly on the ANCF string
(drill_twin.physics.ancf_contact): exact Jacobians against finite differences, the straight inclined hole
(normal force per node w_b sin(inc) L, penetration N / k) and a rotating pipe climbing to atan(mu)."""
from pathlib import Path

import numpy as np
import pytest

from drill_twin.physics import ancf_contact as AC
from drill_twin.physics import contact as C


def _law(**kw):
    base = dict(e1=1.5, damping=2.0e3, e2=0.6, e3=1.0, onset_m=1e-4, damping_velocity_m_s=1e-3,
                friction_regularisation_m_s=2e-3, stribeck_velocity_m_s=0.05)
    base.update(kw)
    return C.contact_parameters(3.0e8, **base)


def _fd(fun, z, h):
    cols = []
    for j in range(z.size):
        zp, zm = z.copy(), z.copy()
        zp[j] += h[j]
        zm[j] -= h[j]
        cols.append((fun(zp) - fun(zm)) / (2 * h[j]))
    return np.array(cols).T


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_point_contact_jacobian_matches_finite_differences(seed):
    rng = np.random.default_rng(seed)
    t = rng.standard_normal(3)
    t /= np.linalg.norm(t)
    a = rng.standard_normal(3)
    R, rc = 0.108, 0.084
    # a point pressed 0.5-2 mm into the wall in a random radial direction, moving and spinning
    e = rng.standard_normal(3)
    e -= (e @ t) * t
    e /= np.linalg.norm(e)
    x = a + rng.uniform(-3, 3) * t + (R - rc + rng.uniform(5e-4, 2e-3)) * e
    v = 0.2 * rng.standard_normal(3)
    w = rng.uniform(-8, 8)
    prm = _law()
    muk, mus = 0.25, 0.35
    res = C.point_contact_py(x, v, w, a, t, R, rc, muk, mus, prm)
    assert res["fn"] > 0

    def force(z):
        r = C.point_contact_py(z[:3], z[3:6], z[6], a, t, R, rc, muk, mus, prm, want_jac=False)
        return np.concatenate([r["F"], [r["T"]]])

    z = np.concatenate([x, v, [w]])
    J = _fd(force, z, np.array([1e-8] * 3 + [1e-7] * 3 + [1e-6]))
    Ja = np.zeros((4, 7))
    Ja[:3, :3], Ja[:3, 3:6], Ja[:3, 6] = res["dF_dx"], res["dF_dv"], res["dF_dw"]
    Ja[3, :3], Ja[3, 3:6], Ja[3, 6] = res["dT_dx"], res["dT_dv"], res["dT_dw"]
    scale = np.abs(J).max(axis=1, keepdims=True)
    assert np.abs(Ja - J).max() / 1.0 <= 1e-5 * scale.max()
    assert np.all(np.abs(Ja - J) <= 1e-5 * scale + 1e-9)


def test_normal_law_is_eq_13_beyond_the_onset():
    """f_n = k delta^e1 + c sign(ddot) |ddot|^e2 delta^e3 once delta >> onset and |ddot| >> v_d."""
    prm = _law(onset_m=1e-7, damping_velocity_m_s=1e-6)
    for delta, ddot in ((1e-3, 0.05), (2e-4, -0.01), (5e-3, 0.0)):
        fn, _, _ = C.normal_law(delta, ddot, prm)
        ref = 3.0e8 * delta**1.5 + 2.0e3 * np.sign(ddot) * abs(ddot) ** 0.6 * delta
        assert fn == pytest.approx(max(ref, 0.0), rel=1e-6)
    assert C.normal_law(-1e-3, 0.0, prm)[0] == pytest.approx(0.0, abs=1e-300)


def test_friction_opposes_slip_and_spin_gives_torque():
    """A pipe on the low side of a horizontal hole (t = +x), spinning: friction = mu_k N against the contact
    point's velocity w r_c (t x e), torque = -mu_k N r_c; sliding axially it is pure drag."""
    t = np.array([1.0, 0.0, 0.0])
    a = np.zeros(3)
    R, rc, k = 0.1, 0.08, 1.0e7
    prm = C.contact_parameters(k, onset_m=1e-7, friction_regularisation_m_s=1e-4)
    x = np.array([0.0, 0.0, -(R - rc) - 1e-4])  # 0.1 mm into the low side: N = 1 kN
    spin = C.point_contact_py(x, np.zeros(3), 10.0, a, t, R, rc, 0.3, 0.3, prm)
    assert spin["fn"] == pytest.approx(1.0e3, rel=1e-6)
    assert spin["F"][2] == pytest.approx(1.0e3, rel=1e-6)  # pushed up, toward the axis
    assert spin["F"][1] == pytest.approx(-0.3e3, rel=1e-4)  # contact point moves +y: friction -y
    assert spin["T"] == pytest.approx(-0.3e3 * rc, rel=1e-4)
    slide = C.point_contact_py(x, np.array([0.5, 0, 0]), 0.0, a, t, R, rc, 0.3, 0.3, prm)
    assert slide["F"][0] == pytest.approx(-0.3e3, rel=1e-4)
    assert slide["T"] == pytest.approx(0.0, abs=1e-9)


def test_static_friction_decays_to_kinetic():
    prm = C.contact_parameters(1e7, onset_m=1e-7, friction_regularisation_m_s=1e-4, stribeck_velocity_m_s=0.05)
    t, a = np.array([1.0, 0, 0]), np.zeros(3)
    x = np.array([0.0, 0.0, -0.02 - 1e-4])
    slow = C.point_contact_py(x, np.array([5e-3, 0, 0]), 0.0, a, t, 0.1, 0.08, 0.2, 0.4, prm)
    fast = C.point_contact_py(x, np.array([2.0, 0, 0]), 0.0, a, t, 0.1, 0.08, 0.2, 0.4, prm)
    mu_slow = -slow["F"][0] / slow["fn"]
    mu_fast = -fast["F"][0] / fast["fn"]
    q = np.hypot(5e-3, 1e-4)
    assert mu_slow == pytest.approx((0.2 + 0.2 * np.exp(-(q - 1e-4) / 0.05)) * 5e-3 / q, rel=1e-9)
    assert mu_fast == pytest.approx(0.2, rel=1e-6)


def test_rotating_pipe_on_the_low_side_climbs_to_atan_mu():
    """A pipe section (mass m, spin w held) in a horizontal hole: it rolls up the wall against the contact
    point's motion until the wall's friction mu N balances the weight's tangential part, at atan(mu) from
    the low side (Jansen 1991; PHYSICS.md section 4)."""
    from scipy.integrate import solve_ivp

    t_ax, a = np.array([1.0, 0.0, 0.0]), np.zeros(3)
    R, rc, mu, m, g, w = 0.108, 0.0635, 0.3, 30.0, 9.81, 6.0
    prm = C.contact_parameters(2.0e6, damping=2.0e3, onset_m=1e-6)
    c_fluid = 400.0  # N s/m, lets the motion settle

    def rhs(_, z):
        x, v = np.array([0.0, z[0], z[1]]), np.array([0.0, z[2], z[3]])
        r = C.point_contact_py(x, v, w, a, t_ax, R, rc, mu, mu, prm, want_jac=False)
        f = r["F"][1:] - c_fluid * v[1:] + np.array([0.0, -m * g])
        return np.concatenate([z[2:], f / m])

    z0 = [0.0, -(R - rc) - m * g / 2.0e6, 0.0, 0.0]
    sol = solve_ivp(rhs, (0.0, 4.0), z0, method="Radau", rtol=1e-8, atol=1e-10)
    y, z = sol.y[0, -1], sol.y[1, -1]
    assert np.hypot(sol.y[2, -1], sol.y[3, -1]) < 1e-5  # at rest
    angle = np.arctan2(-y, -z)  # from the low side toward -y (friction pushes the pipe there for w > 0)
    assert angle == pytest.approx(np.arctan(mu), rel=2e-3)


# --- on the ANCF string --------------------------------------------------------------------------------

def _straight_pipe_in_inclined_hole(n_el=20, L=1.0, inc_deg=60.0, k=5.0e7):
    """Pipe along the hole axis (global +x, downhole), gravity with its downhole part cos(inc) along +x and
    its lateral part sin(inc) along -z: the hole is inclined by inc. Check points at the nodes."""
    from drill_twin.models.ancf_beam import AncfBeam

    od, idd, E, rho = 0.127, 0.1086, 2.07e11, 7850.0
    A = np.pi / 4 * (od**2 - idd**2)
    I = np.pi / 64 * (od**4 - idd**4)
    wb = rho * A * 9.81 * (1 - 1200 / 7850)
    beam = AncfBeam.straight(np.full(n_el, L), E * A, E * I, 8.0e10 * 2 * I, rho * A, rho * 2 * I,
                             direction=(1.0, 0.0, 0.0))
    inc = np.radians(inc_deg)
    beam.add_weight(wb, (np.cos(inc), 0.0, -np.sin(inc)))
    beam.hold(0, ("x", "theta"))  # the top carries the downhole weight; laterally free
    R, rc = 0.108, od / 2
    cp = np.zeros((n_el + 1, AC.CP_COLS))
    cp[:-1, AC.CP_ELEM] = np.arange(n_el)
    cp[:-1, AC.CP_S] = -1.0
    cp[-1, AC.CP_ELEM] = n_el - 1
    cp[-1, AC.CP_S] = 1.0
    cp[:, AC.CP_RC], cp[:, AC.CP_RH] = rc, R
    pts = np.array([[-5.0, 0, 0], [n_el * L + 5.0, 0, 0]])
    dirs = np.array([[1.0, 0, 0]])
    lens = np.array([n_el * L + 10.0])
    prm = C.contact_parameters(k, onset_m=1e-8)
    return beam, cp, pts, dirs, lens, prm, wb * np.sin(inc), R - rc


def _contact(beam, cp, pts, dirs, lens, prm, q, v=None, jac=True):
    n = q.size
    v = np.zeros(n) if v is None else v
    Q = np.zeros(n)
    abK = np.zeros((2 * AC.BAND + 1, n))
    abC = np.zeros((2 * AC.BAND + 1, n))
    npt = cp.shape[0]
    fn, dl, tq = np.zeros(npt), np.zeros(npt), np.zeros(npt)
    seg = np.zeros(npt, dtype=np.int64)
    AC.assemble_contact(q, v, beam.L, cp, seg, pts, dirs, lens, prm, Q, abK, abC, jac, fn, dl, tq)
    return Q, abK, abC, fn, dl


def test_straight_inclined_hole_normal_force_per_node_and_penetration():
    """Static Newton of a straight pipe lying in a straight inclined hole: every inner node carries
    w_b sin(inc) L (uniform beam, uniform support: no bending away from the ends) and sinks N / k into the wall."""
    from drill_twin.solve.statics import newton

    beam, cp, pts, dirs, lens, prm, w_lat, gap = _straight_pipe_in_inclined_hole(n_el=30)
    k = prm[C.C_K]

    def residual(q, lam=1.0):
        r = beam.residual(q, lam) - beam.to_solver(_contact(beam, cp, pts, dirs, lens, prm, q, jac=False)[0])
        r[beam.fixed] = 0.0
        return r

    def jacobian(q, lam=1.0):
        ab = beam.jacobian(q, lam)
        _, abK, _, _, _ = _contact(beam, cp, pts, dirs, lens, prm, q)
        abK[:, beam.fixed] = 0.0
        for j in np.flatnonzero(beam.fixed):  # rows of held coordinates
            for i in range(max(0, j - AC.BAND), min(beam.n, j + AC.BAND + 1)):
                abK[AC.BAND + j - i, i] = 0.0
        return ab + abK

    q0 = beam.q_ref.copy()
    q0[2::7] -= gap  # start on the low side
    # converged to 1e-8 of the initial residual (~1e-5 N: the round-off floor of EA ~ 5e8 N over 20 m)
    q, ok, it, hist = newton(residual, jacobian, beam.solve_band, q0, rtol=1e-8, max_iter=40)
    assert ok, hist
    assert it <= 8  # the exact Jacobian: quadratic convergence
    _, _, _, fn, delta = _contact(beam, cp, pts, dirs, lens, prm, q, jac=False)
    # the free ends bend the pipe (beam on an elastic foundation, decay length (4 EI / k)^(1/4) = 0.64 m):
    # the nodes 10 m and more from them see the uniform support
    inner = slice(10, -10)
    assert fn[inner] == pytest.approx(w_lat * 1.0, rel=1e-6)
    assert delta[inner] == pytest.approx(fn[inner] / k, rel=1e-6)
    assert fn.sum() == pytest.approx(w_lat * 30.0, rel=1e-7)  # the whole lateral weight goes to the wall


def test_assembled_contact_jacobian_matches_finite_differences():
    """Band Jacobians dQ/dq and dQ/dv of the assembled contact (pipe-body Gauss points and nodes), on a
    bent, moving, spinning configuration, against central differences."""
    beam, cp0, pts, dirs, lens, prm, _, gap = _straight_pipe_in_inclined_hole(n_el=3)
    gs = np.array([-0.5773502691896258, 0.5773502691896258])
    rows = [[e, s] for e in range(3) for s in gs] + [[e, -1.0] for e in range(3)] + [[2, 1.0]]
    cp = np.zeros((len(rows), AC.CP_COLS))
    cp[:, :2] = rows
    cp[:, AC.CP_RC], cp[:, AC.CP_RH], cp[:, AC.CP_MUK], cp[:, AC.CP_MUS] = 0.0635, 0.108, 0.25, 0.35
    prm = _law(e1=1.0)
    rng = np.random.default_rng(4)
    q = beam.q_ref.copy()
    q[2::7] -= gap + 1e-3 + 5e-4 * rng.standard_normal(4)
    q[1::7] += 3e-3 * rng.standard_normal(4)
    q[4::7] += 1e-3 * rng.standard_normal(4)
    v = 0.05 * rng.standard_normal(q.size)
    v[3::7] = 5.0 + rng.standard_normal(4)
    Q, abK, abC, fn, _ = _contact(beam, cp, pts, dirs, lens, prm, q, v)
    assert np.all(fn > 0)
    from drill_twin.physics.ancf_assembly import band_to_dense

    Kfd = -_fd(lambda z: _contact(beam, cp, pts, dirs, lens, prm, z, v, jac=False)[0], q, np.full(q.size, 1e-8))
    Cfd = -_fd(lambda z: _contact(beam, cp, pts, dirs, lens, prm, q, z, jac=False)[0], v, np.full(q.size, 1e-7))
    K, Cm = band_to_dense(abK), band_to_dense(abC)
    assert np.abs(K - Kfd).max() <= 1e-5 * np.abs(Kfd).max()
    assert np.abs(Cm - Cfd).max() <= 1e-5 * np.abs(Cfd).max()


def test_scene_contact_section_and_check_points_from_the_string():
    """The `contact:` section reads units and defaults; check points carry tool-joint, body, collar and bit
    radii and the hole radius of their section."""
    import copy

    from drill_twin.physics.ancf_element import gauss_points
    from drill_twin.scene.loader import read_scene_yaml, scene_from_dict
    from drill_twin.string import discretise

    raw = copy.deepcopy(read_scene_yaml(Path(__file__).resolve().parents[1] / "config/scenes/erd_build_hold.yaml"))
    raw["contact"] = {"stiffness": "5 kN/mm", "onset": "0.02 mm", "pipe_body_points": 3}
    scene = scene_from_dict(raw)
    sec = scene.section("contact")
    assert sec.stiffness_n_m == pytest.approx(5.0e6)
    assert sec.onset_m == pytest.approx(2.0e-5)
    assert sec.stiffness_exponent == 1.0 and sec.damping_indentation_exponent == 1.0  # defaults
    prm = C.contact_parameters_from_section(sec, 2e-3, 0.05)
    assert prm[C.C_K] == pytest.approx(5.0e6) and prm[C.C_EPS] == pytest.approx(2.0e-5)

    segs = discretise(scene, 30.0, 5.0)
    cp = AC.check_point_table(segs.length_m, segs.od_m, segs.contact_radius_m, segs.hole_diameter_m,
                              segs.friction, segs.static_friction, sec.pipe_body_points)
    n = len(segs)
    assert cp.shape == (4 * n + 1, AC.CP_COLS)
    nodes = cp[cp[:, AC.CP_S] == -1.0]
    body = cp[np.abs(cp[:, AC.CP_S]) < 1.0]
    assert np.array_equal(nodes[:, AC.CP_ELEM], np.arange(n))
    assert np.allclose(nodes[:, AC.CP_RC], segs.contact_radius_m)  # tool joints (pipe), OD (BHA)
    assert np.allclose(body[:, AC.CP_RC], np.repeat(segs.od_m / 2, 3))
    assert np.allclose(np.unique(body[:, AC.CP_S]), np.sort(gauss_points(3)[0]))
    assert np.allclose(nodes[:, AC.CP_RH], segs.hole_diameter_m / 2)
    assert cp[-1, AC.CP_S] == 1.0 and cp[-1, AC.CP_RC] == pytest.approx(segs.contact_radius_m[-1])
    assert np.allclose(nodes[:, AC.CP_MUK], segs.friction)
    # different radii really occur (tool joints bigger than the body; more than one hole section)
    assert np.any(segs.contact_radius_m > segs.od_m / 2) and len(np.unique(segs.hole_diameter_m)) > 1


def test_rotor_rolling_in_a_stator_whirls_backward_at_r_over_c_omega():
    """A rotor of radius r spun at Omega inside a stator of clearance c = R - r, pressed on the wall by its
    own whirl, rolls without slip (friction high): backward whirl at (r / c) Omega (Jansen 1991; Vlajic et
    al. 2014). No gravity (vertical rotor); a push along the wall against the spin starts it (a forward push
    decays: friction then brakes the whirl until the wall lets go)."""
    from scipy.integrate import solve_ivp

    t_ax, a = np.array([0.0, 0.0, 1.0]), np.zeros(3)
    R, r, m, omega, mu = 0.108, 0.0635, 30.0, 6.0, 0.6
    c = R - r
    prm = C.contact_parameters(5.0e6, damping=1.0e3, onset_m=1e-6, friction_regularisation_m_s=1e-3)

    def rhs(_, z):
        x, v = np.array([z[0], z[1], 0.0]), np.array([z[2], z[3], 0.0])
        res = C.point_contact_py(x, v, omega, a, t_ax, R, r, mu, mu, prm, want_jac=False)
        f = res["F"][:2] - 5.0 * v[:2]  # light fluid damping
        return np.concatenate([z[2:], f / m])

    sol = solve_ivp(rhs, (0.0, 6.0), [c, 0.0, 0.0, -0.2], method="LSODA", rtol=1e-8, atol=1e-10, dense_output=True)
    t = np.linspace(2.0, 6.0, 4001)
    x, y = sol.sol(t)[:2]
    phase = np.unwrap(np.arctan2(y, x))
    whirl = np.polyfit(t, phase, 1)[0]
    assert np.hypot(x, y).min() > c  # on the wall all along
    assert whirl < 0  # backward: against the spin (Omega > 0 about +z)
    assert -whirl == pytest.approx(r / c * omega, rel=2e-3)  # the issue asks 2 %; measured 0.05 %


@pytest.mark.parametrize("axis", [(0, 0, 1.0), (1.0, 0, 0), (0.6, 0.0, 0.8), (0.0, 0.0, -1.0)])
def test_contact_law_has_no_frame_singularity(axis):
    """Vertical, horizontal, inclined and upward hole axes: the law is built on the hole axis alone, so
    rotating the whole configuration rotates the force and keeps the torque, normal force and penetration."""
    from scipy.spatial.transform import Rotation

    prm = _law()
    t0 = np.array([0.0, 0.0, 1.0])
    x0 = np.array([0.0245, 0.0003, 1.3])  # 0.5 mm into the wall of R - r_c = 0.024
    v0 = np.array([0.05, -0.2, 0.3])
    ref = C.point_contact_py(x0, v0, 4.0, np.zeros(3), t0, 0.108, 0.084, 0.25, 0.35, prm)
    t = np.asarray(axis, float) / np.linalg.norm(axis)
    rot = Rotation.align_vectors([t], [t0])[0] * Rotation.from_rotvec(t0 * 0.7)
    Rm = rot.as_matrix()
    res = C.point_contact_py(Rm @ x0, Rm @ v0, 4.0, np.zeros(3), t, 0.108, 0.084, 0.25, 0.35, prm)
    assert res["fn"] == pytest.approx(ref["fn"], rel=1e-12) and res["fn"] > 0
    assert res["T"] == pytest.approx(ref["T"], rel=1e-10)
    assert np.allclose(res["F"], Rm @ ref["F"], rtol=1e-10, atol=1e-9 * abs(ref["fn"]))
    assert np.allclose(res["dF_dx"], Rm @ ref["dF_dx"] @ Rm.T, rtol=1e-9, atol=1e-9 * np.abs(ref["dF_dx"]).max())
