"""ANCF element kernels: exact derivatives (against finite differences and the SymPy derivation), zero
strain under rigid motion, the regular frame, mass matrix properties, consistent line load."""
import math

import numpy as np
import pytest

from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.physics import ancf_element as ae
from drill_twin.physics import ancf_generated as gen
from drill_twin.physics.ancf_assembly import band_to_dense

GS, GW = ae.gauss_points(4)


def _element(seed, mode, t0=(0.0, 0.0, -1.0)):
    rng = np.random.default_rng(seed)
    L = 0.8
    qe = np.zeros(14)
    qe[6], qe[9], qe[13] = -1.0, -L, -1.0
    qe += 0.2 * rng.standard_normal(14)
    ref = 0.05 * rng.standard_normal((4, 4))
    t0 = np.asarray(t0, float) / np.linalg.norm(t0)
    m0 = np.array([1.0, 0.0, 0.0]) - t0[0] * t0
    m0 /= np.linalg.norm(m0)
    return qe, (L, 3.0, 2.0, 1.5, 1.1 if mode else 1.5, mode, t0, m0, ref, GS, GW)


@pytest.mark.parametrize("mode", [ae.MODE_ISO, ae.MODE_GEN])
@pytest.mark.parametrize("seed", [0, 1])
def test_force_is_energy_gradient_and_jacobian_is_force_derivative(mode, seed):
    qe, args = _element(seed, mode)
    f = np.zeros(14)
    K = np.zeros((14, 14))
    ae.element_force_jacobian(qe, *args, f, K)
    f2 = np.zeros(14)
    ae.element_force(qe, *args, f2)
    h = 1e-6
    fd = np.zeros(14)
    Kfd = np.zeros((14, 14))
    for i in range(14):
        e = np.zeros(14)
        e[i] = h
        fd[i] = (ae.element_energy(qe + e, *args) - ae.element_energy(qe - e, *args)) / (2 * h)
        fp, fm = np.zeros(14), np.zeros(14)
        ae.element_force(qe + e, *args, fp)
        ae.element_force(qe - e, *args, fm)
        Kfd[:, i] = (fp - fm) / (2 * h)
    assert np.abs(f - f2).max() <= 1e-12 * np.abs(f).max()
    assert np.abs(f - fd).max() <= 1e-8 * np.abs(f).max()
    assert np.abs(K - Kfd).max() <= 1e-7 * np.abs(K).max()
    assert np.abs(K - K.T).max() <= 1e-12 * np.abs(K).max()


def test_hand_written_iso_density_matches_sympy_derivation():
    rng = np.random.default_rng(3)
    t0 = np.array([0.3, 0.2, -1.0])
    t0 /= np.linalg.norm(t0)
    for _ in range(5):
        x = rng.standard_normal(8)
        x[:3] += [0, 0, -1.5]
        g1, H1, g2, H2 = np.zeros(8), np.zeros((8, 8)), np.zeros(8), np.zeros((8, 8))
        gen.hess_iso(*x, *t0, 3.0, 2.0, 1.5, 0.01, 0.02, g1, H1)
        H1 = np.triu(H1) + np.triu(H1, 1).T
        ae._iso_terms(x, *t0, 3.0, 2.0, 1.5, 0.01, 0.02, g2, H2, True, False, 0.0, np.zeros(6))
        assert np.abs(g1 - g2).max() <= 1e-12 * np.abs(g1).max()
        assert np.abs(H1 - H2).max() <= 1e-12 * np.abs(H1).max()


def test_geometric_twist_rate_is_the_transported_frame_rotation():
    """tau = m_r' . n_r of the frame carried from t0 by the smallest rotation, along an arbitrary curve."""
    t0 = np.array([0.0, 0.0, -1.0])
    m0 = np.array([1.0, 0.0, 0.0])

    def curve_d(l, k):
        r = lambda s: np.array([0.3 * np.sin(s), 0.2 * s**2, -s + 0.1 * s**3])  # noqa: E731
        h = 1e-4
        return (r(l + h) - r(l - h)) / (2 * h) if k == 1 else (r(l + h) - 2 * r(l) + r(l - h)) / h**2

    def frame(l):
        a = curve_d(l, 1)
        t = a / np.linalg.norm(a)
        m = m0 - (m0 @ t) / (1 + t0 @ t) * (t0 + t)
        return m, np.cross(t, m)

    l, h = 0.7, 1e-5
    m, n = frame(l)
    tau_fd = (frame(l + h)[0] - frame(l - h)[0]) / (2 * h) @ n
    s = np.zeros(4)
    a, b = curve_d(l, 1), curve_d(l, 2)
    gen.strains_gen(*a, *b, 0.0, 0.0, *t0, *m0, s)
    assert s[1] == pytest.approx(tau_fd, rel=1e-5)


@pytest.mark.parametrize("direction", [(0, 0, -1.0), (1.0, 0, 0), (0.5, -0.4, -0.7)])
def test_rigid_motion_has_no_strain(direction):
    b = AncfBeam.straight(np.full(4, 2.0), 1e9, 1e6, 8e5, 30.0, 0.01, direction=direction, t0=(0, 0, -1.0))
    k = np.array([0.4, -1.1, 0.7])
    th = np.linalg.norm(k)
    k /= th
    S = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + math.sin(th) * S + (1 - math.cos(th)) * S @ S
    q = b.q_ref.reshape(b.nn, 7).copy()
    q[:, :3] = q[:, :3] @ R.T + [3.0, -7.0, 11.0]
    q[:, 4:] = q[:, 4:] @ R.T
    q[:, 3] = 0.9
    q = q.ravel()
    assert abs(b.energy(q)) < 1e-18 * 1e9
    assert np.abs(b.internal_force(q)).max() < 1e-6


def test_mass_matrix_rigid_translation_gives_total_mass_and_is_spd():
    b = AncfBeam.straight(np.full(5, 2.0), 1e9, 1e6, 8e5, 30.0, 0.05, direction=(1.0, 0, 0), rho_i=0.01,
                          added_a=5.0)
    M = b.mass_dense()
    assert np.allclose(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0
    ux = np.zeros(b.n)
    ux[0::7] = 1.0  # rigid translation along the pipe: no added mass
    uy = np.zeros(b.n)
    uy[1::7] = 1.0  # lateral: added mass
    spin = np.zeros(b.n)
    spin[3::7] = 1.0
    assert ux @ M @ ux == pytest.approx(30.0 * 10.0, rel=1e-12)
    assert uy @ M @ uy == pytest.approx(35.0 * 10.0, rel=1e-12)
    assert spin @ M @ spin == pytest.approx(0.05 * 10.0, rel=1e-12)


def test_line_load_is_consistent():
    b = AncfBeam.straight(np.full(3, 2.0), 1e9, 1e6, 8e5, 30.0, 0.05, direction=(1.0, 0, 0))
    b.add_line_load((0.0, 0.0, -10.0))
    assert b.Q_const[2::7].sum() == pytest.approx(-60.0)  # total force
    assert b.Q_const[6] == pytest.approx(-10.0 * 4.0 / 12.0)  # end slope moment w L^2 / 12


def test_global_jacobian_band_matches_finite_differences():
    b = AncfBeam.straight(np.full(4, 0.5), 1e4, 2.0, 1.5, 1.0, 0.01, direction=(0.2, 0.1, -1.0))
    q = b.q_ref + 0.01 * np.random.default_rng(5).standard_normal(b.n)
    _, ab = b.internal_force_jacobian(q)
    K = band_to_dense(ab)
    h = 1e-6
    Kfd = np.column_stack([(b.internal_force(q + h * e) - b.internal_force(q - h * e)) / (2 * h) for e in np.eye(b.n)])
    assert np.abs(K - Kfd).max() <= 1e-6 * np.abs(K).max()


def test_global_force_is_energy_gradient_on_both_kernel_paths():
    """The force-only and the force + Jacobian kernels (separate code paths) both give dU/dq of the chain."""
    b = AncfBeam.straight(np.full(3, 0.7), 1e4, 2.0, 1.5, 1.0, 0.01, direction=(0.3, -0.2, -1.0))
    assert np.all(b.mode == ae.MODE_ISO)
    q = b.q_ref + 0.05 * np.random.default_rng(7).standard_normal(b.n)
    f1 = b.internal_force(q)
    f2, _ = b.internal_force_jacobian(q)
    h = 1e-6
    fd = np.array([(b.energy(q + h * e) - b.energy(q - h * e)) / (2 * h) for e in np.eye(b.n)])
    assert np.abs(f1 - f2).max() <= 1e-12 * np.abs(f1).max()
    assert np.abs(f1 - fd).max() <= 1e-7 * np.abs(f1).max()
