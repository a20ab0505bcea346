"""Axial-torsional model against closed forms: natural frequencies of pipe + end inertia with measured
convergence order, static equilibrium, energy conservation, agreement with soft-string T&D."""
import numpy as np
import pytest
from scipy.optimize import brentq

from drill_twin.models.axial_torsional import AxialTorsionalModel, InitialCondition, default_prm
from drill_twin.physics import axial_torsional as K
from drill_twin.physics.hoist import MODE_KINEMATIC as HOIST_KIN
from drill_twin.physics.top_drive import MODE_KINEMATIC as TD_KIN
from drill_twin.physics.top_drive import MODE_VOLTAGE
from drill_twin.solve.bdf import BDFIntegrator

# 5 in drill pipe (steel), 1000 m, with a BHA lumped at the bit
E, G, RHO = 207e9, 79.3e9, 7850.0
OD, ID = 0.127, 0.1086
A = np.pi / 4 * (OD**2 - ID**2)
JP = np.pi / 32 * (OD**4 - ID**4)
L = 1000.0
J_B = 150.0  # kg m^2
M_B = 20000.0  # kg


def uniform_model(n, j_b=J_B, m_b=M_B, weight=False):
    h = L / n
    nodes = np.zeros((n + 1, K.N_COLS))
    nodes[:, K.N_M] = RHO * A * h
    nodes[:, K.N_J] = RHO * JP * h
    nodes[[0, -1], K.N_M] *= 0.5
    nodes[[0, -1], K.N_J] *= 0.5
    nodes[-1, K.N_M] += m_b
    nodes[-1, K.N_J] += j_b
    if weight:
        nodes[:, K.N_W] = nodes[:, K.N_M] * 9.81 * (1 - 1200 / RHO)
    nodes[:, K.N_R] = OD / 2
    nodes[:, K.N_MUK] = nodes[:, K.N_MUS] = 0.25
    elems = np.zeros((n, K.E_COLS))
    elems[:, K.E_KA] = E * A / h
    elems[:, K.E_KT] = G * JP / h
    elems[:, K.E_L] = h
    prm = default_prm()
    prm[K.P_HOIST_MODE] = HOIST_KIN
    prm[K.P_TD_MODE] = TD_KIN
    prm[K.P_BIT_ON] = 0.0
    return AxialTorsionalModel(nodes, elems, prm, np.linspace(0, L, n + 1))


def analytic_roots(c, ratio, k):
    """First k roots w of (w L / c) tan(w L / c) = ratio (pipe inertia / end inertia)."""
    out = []
    for j in range(k):
        lo, hi = j * np.pi + 1e-9, j * np.pi + np.pi / 2 - 1e-9
        x = brentq(lambda x: x * np.tan(x) - ratio, lo, hi)
        out.append(x * c / L)
    return np.array(out)


def model_frequencies(model, which, k):
    y = model.initial_state(InitialCondition())
    jac = model.jacobian_dense(0.0, y)
    n = model.n_el
    if which == "torsion":
        idx = np.concatenate([model.idx_w(np.arange(1, n + 1)), K.TOP + K.NODE * np.arange(n) + 3])
    else:
        idx = np.concatenate([model.idx_v(np.arange(1, n + 1)), K.TOP + K.NODE * np.arange(n) + 2])
    sub = jac[np.ix_(idx, idx)]
    w = np.sort(np.abs(np.linalg.eigvals(sub).imag))
    w = w[w > 1e-6][::2]  # conjugate pairs
    return w[:k]


@pytest.mark.parametrize("which", ["torsion", "axial"])
def test_natural_frequencies_converge_at_second_order(which):
    if which == "torsion":
        c, ratio = np.sqrt(G / RHO), RHO * JP * L / J_B
    else:
        c, ratio = np.sqrt(E / RHO), RHO * A * L / M_B
    exact = analytic_roots(c, ratio, 3)
    errs = []
    ns = (25, 50, 100, 200)
    for n in ns:
        w = model_frequencies(uniform_model(n), which, 3)
        errs.append(np.abs(w - exact) / exact)
    errs = np.array(errs)
    assert errs[-1].max() < 2e-4
    order = np.log(errs[:-1] / errs[1:]) / np.log(2.0)
    assert np.all((order > 1.8) & (order < 2.2)), order


def test_hanging_string_is_static_equilibrium():
    m = uniform_model(50, weight=True)
    m.prm[K.P_HOIST_MODE] = 0  # hangs on the drill line
    y = m.initial_state(InitialCondition())
    f = np.empty(m.neq)
    m.rhs(0.0, y, f)
    assert np.abs(f).max() < 1e-9
    w_b = RHO * A * 9.81 * (1 - 1200 / RHO)
    out = m.outputs(0.0, y)
    expect = w_b * L + M_B * 9.81 * (1 - 1200 / RHO)
    assert out["hookload_n"] == pytest.approx(expect, rel=1e-12)
    prof = m.profiles(y)
    # tension at element mid-points: buoyed weight below + BHA
    below = w_b * (L - prof["md_m"]) + M_B * 9.81 * (1 - 1200 / RHO)
    np.testing.assert_allclose(prof["axial_force_n"], below, rtol=1e-12)
    # stretch of a hanging bar: w_b L^2 / (2 E A) + P L / (E A) (PHYSICS.md section 3)
    stretch = np.sum(y[K.TOP + K.NODE * np.arange(50) + 2])
    exact = w_b * L**2 / (2 * E * A) + M_B * 9.81 * (1 - 1200 / RHO) * L / (E * A)
    assert stretch == pytest.approx(exact, rel=1e-3)


def test_energy_is_conserved_without_damping():
    m = uniform_model(40, weight=True)
    m.prm[K.P_HOIST_MODE] = 0
    m.prm[K.P_C_LINE] = 0.0
    m.prm[K.P_TD_MODE] = MODE_VOLTAGE
    m.prm[K.P_K_M] = 0.0  # free top-drive inertia, no motor coupling
    m.prm[K.P_C_ROTOR] = 0.0
    m.nodes[0, K.N_J] += 500.0
    y0 = m.initial_state(InitialCondition())
    y0[m.idx_w(np.arange(41))] = np.linspace(0, 3.0, 41)  # kick: twist and axial motion
    y0[m.idx_v(np.arange(41))] = np.linspace(0.2, 0, 41)
    m.ytyp = np.full(m.neq, 1e-3)
    e0 = m.energy(y0)
    s = BDFIntegrator(m.rhs, y0, lband=4, uband=4, jac=m.jac, rtol=1e-9, atol=1e-11)
    ke = 0.5 * np.sum(m.nodes[:, K.N_M] * y0[m.idx_v(np.arange(41))] ** 2
                      + m.nodes[:, K.N_J] * y0[m.idx_w(np.arange(41))] ** 2)
    drift = []
    for _ in range(20):
        s.advance(0.1)
        drift.append(m.energy(s.y) - e0)
    assert np.max(np.abs(drift)) < 1e-5 * ke
    # and with damping the energy falls
    m.elems[:, K.E_CT] = 1e-3 * m.elems[:, K.E_KT]
    s.reinit(0.0, y0)
    s.advance(2.0)
    assert m.energy(s.y) < e0 - 1e-3 * ke
