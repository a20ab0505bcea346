"""Velocity-dependent rotary inertia of the ANCF beam (eq. 6 with its q dependence, eq. 21): derivatives
against finite differences of the kinetic energy, the spin rate against the material frame differentiated in
time, the forward/backward whirl split of a simply supported spinning shaft against the closed form, and
conservation of the angular momentum about the spin axis in a free spinning beam."""
import math

import numpy as np
import pytest

from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.models.linearise import natural_frequencies, whirl_frequencies
from drill_twin.physics.ancf_assembly import band_to_dense
from drill_twin.solve.midpoint import VariableMassMidpoint, for_beam
from drill_twin.verify.ancf_cases import spinning_shaft, whirl_reference


def _random_state(seed=0):
    rng = np.random.default_rng(seed)
    b = AncfBeam.straight(np.full(3, 0.7), 1e3, 1.0, 1.0, 1.0, 0.05, direction=(0.2, 0.1, -1.0),
                          t0=(0.0, 0.0, -1.0), rho_i=0.01, velocity_terms=True)
    b.add_point_mass(3, 2.0, 0.3)
    return b, b.q_ref + 0.1 * rng.standard_normal(b.n), rng.standard_normal(b.n)


def test_rotary_terms_are_the_derivatives_of_the_kinetic_energy():
    """dT/dq, h = M_dot v - dT/dq (eq. 21 with Q_v = -h) and dh/dv against central differences of
    T = 1/2 v^T M(q) v; M(q) symmetric; with velocity_terms off Q_v is zero."""
    b, q, v = _random_state()
    abM, tq, hv, abC = b.rotary_terms(q, v)
    M = band_to_dense(abM)
    T = lambda qq: 0.5 * v @ band_to_dense(b.rotary_terms(qq, v)[0]) @ v
    h = 1e-6
    I = np.eye(b.n)
    fd = np.array([(T(q + h * e) - T(q - h * e)) / (2 * h) for e in I])
    assert np.abs(fd - tq).max() <= 1e-8 * np.abs(tq).max()
    Mdot = (band_to_dense(b.rotary_terms(q + h * v, v)[0]) - band_to_dense(b.rotary_terms(q - h * v, v)[0])) / (2 * h)
    assert np.abs(Mdot @ v - tq - hv).max() <= 1e-8 * np.abs(hv).max()
    Cfd = np.array([(b.rotary_terms(q, v + h * e)[2] - b.rotary_terms(q, v - h * e)[2]) / (2 * h) for e in I]).T
    assert np.abs(Cfd - band_to_dense(abC)).max() <= 1e-8 * np.abs(Cfd).max()
    assert np.abs(M - M.T).max() <= 1e-14 * np.abs(M).max()
    assert np.allclose(b.quadratic_velocity_force(q, v), -hv)
    b.velocity_terms = False
    assert not b.quadratic_velocity_force(q, v).any()


def _material_director(t0, m0, a, theta):
    """m of the frame carried from (t0, m0) onto t = a/|a| by the smallest rotation, turned by theta about t
    (the frame of ancf_codegen, written out independently here)."""
    t = a / np.linalg.norm(a)
    mr = m0 - (m0 @ t) / (1.0 + t0 @ t) * (t0 + t)
    return math.cos(theta) * mr + math.sin(theta) * np.cross(t, mr), t


def test_spin_rate_is_the_material_frames_angular_velocity():
    """w = theta_dot + g(r').r'_dot equals t.(m x m_dot) of the material frame differentiated in time."""
    b, q, v = _random_state(1)
    for s in (-0.6, 0.3):
        w = b.spin_rate(q, v, s)
        for e in range(b.ne):
            o = 7 * e
            h = 1e-6
            m = []
            for sign in (1, -1):
                qq = q + sign * h * v
                a = b._slope(qq, o, s, e)
                th = 0.5 * (1 - s) * qq[o + 3] + 0.5 * (1 + s) * qq[o + 10]
                m.append(_material_director(b.t0, b.m0, a, th))
            mdot = (m[0][0] - m[1][0]) / (2 * h)
            mm, t = _material_director(b.t0, b.m0, b._slope(q, o, s, e),
                                       0.5 * (1 - s) * q[o + 3] + 0.5 * (1 + s) * q[o + 10])
            assert w[e] == pytest.approx(t @ np.cross(mm, mdot), rel=1e-7)


def test_exact_mass_equals_constant_mass_on_a_straight_string_along_t0():
    b = spinning_shaft(4)
    assert np.abs(b.mass_band(q=b.q_ref) - b.mass_band()).max() <= 1e-15 * np.abs(b.mass_band()).max()


@pytest.mark.parametrize("rho_i", [0.0, 0.01])
def test_whirl_split_of_simply_supported_spinning_shaft(rho_i):
    """Forward and backward whirl of modes 1 and 2 against (rho A + rho I k^2) w^2 -/+ rho J Omega k^2 w
    - EI k^4 = 0 (rho I = 0: w / w0 = sqrt(lambda^2 + 1) -/+ lambda, Gibert / code_aster v2.02.141), with the
    right orbit sense; at Omega = 0 the frequencies are the constant-mass ones of natural_frequencies."""
    b = spinning_shaft(16, rho_i)
    f0, _ = natural_frequencies(b, b.q_ref, 4)
    c = spinning_shaft(16, rho_i)
    c.velocity_terms = False
    fc, _ = natural_frequencies(c, c.q_ref, 4)
    w0, _ = whirl_frequencies(b, b.q_ref, 0.0, 4)
    assert np.allclose(w0, fc, rtol=1e-10) and np.allclose(f0, fc, rtol=1e-12)
    for spin in (10.0, 50.0, 200.0):
        f, sense = whirl_frequencies(b, b.q_ref, spin, 12)
        w = 2 * math.pi * f
        for n in (1, 2):
            for ref, want in zip(whirl_reference(n, spin, rho_i), (-1, 1)):
                i = int(np.argmin(np.abs(w - ref)))
                assert w[i] == pytest.approx(ref, rel=1e-4)
                assert sense[i] == want
    # split grows with spin, at O(h^4) mesh convergence
    errs = []
    for ne in (8, 16):
        f, _ = whirl_frequencies(spinning_shaft(ne, rho_i), spinning_shaft(ne, rho_i).q_ref, 50.0, 2)
        errs.append(np.abs(2 * math.pi * f - np.array(whirl_reference(1, 50.0, rho_i))).max())
    assert errs[0] / errs[1] > 12.0


def _free_spinning_beam(velocity_terms, ne=4):
    """Free beam along +z (t0 = +z), spinning at 30 rad/s, with a lateral velocity field (bending and
    tumbling) and a lumped mass and polar inertia at its end; no gravity."""
    b = AncfBeam.straight(np.full(ne, 1.0 / ne), 1e3, 1.0, 1.0, 1.0, 0.02, direction=(0, 0, 1.0), rho_i=0.01,
                          velocity_terms=velocity_terms)
    b.add_point_mass(ne, 0.5, 0.05)
    z = b.q_ref[2::7]
    v = np.zeros(b.n)
    v[3::7] = 30.0
    v[0::7] = 0.5 * np.cos(math.pi * z)
    v[4::7] = -0.5 * math.pi * np.sin(math.pi * z)
    v[1::7] = 0.2 * np.sin(math.pi * z)
    v[5::7] = 0.2 * math.pi * np.cos(math.pi * z)
    return b, v


def _history(b, v, integ, t1=1.0, h=0.005):
    H, E = [], []
    integ.run(0.0, b.q_ref.copy(), v, t1, h,
              lambda t, q, vv: (H.append(b.angular_momentum(q, vv)), E.append(b.energy(q) + b.kinetic_energy(vv, q))))
    return np.array(H), np.array(E)


def test_free_spinning_beam_conserves_angular_momentum_about_its_axis():
    """Velocity terms on, momentum-form implicit midpoint: H_z (about t0, the Noether momentum of the
    rotation symmetry about t0) constant to the Newton tolerance, energy error small and bounded. The
    same run with the constant mass matrix (no gyroscopic coupling) lets the physical H_z wander by tens of
    percent: the beam tumbles as if it were not spinning."""
    b, v = _free_spinning_beam(True)
    integ = for_beam(b)
    assert isinstance(integ, VariableMassMidpoint)
    H, E = _history(b, v, integ)
    H0 = b.angular_momentum(b.q_ref, v)
    assert H0[2] == pytest.approx(0.02 * 30.0 + 0.05 * 30.0)  # rho J L Omega + J_b Omega
    assert np.abs(H[:, 2] - H0[2]).max() <= 1e-8 * H0[2]
    assert np.abs(H - H0).max() <= 1e-4 * np.linalg.norm(H0)  # about x, y: O(h^2) (nonlinear in theta)
    assert np.abs(E - E[0]).max() <= 1e-5 * E[0]
    c, vc = _free_spinning_beam(False)
    Hc, _ = _history(c, vc, for_beam(c))
    assert np.abs(Hc[:, 2] - H0[2]).max() > 0.1 * H0[2]


def test_bdf2_with_velocity_terms_follows_the_midpoint_solution():
    """BDF2 with M(q) and Q_v against the momentum-form midpoint (both second order): the end states'
    difference is small and falls by more than 2.5x when the step is halved (a first-order error, such as a
    missing Q_v in a step, would give 2x)."""
    diffs = []
    for h in (0.005, 0.0025):
        out = []
        for method in ("midpoint", "bdf2"):
            b, v = _free_spinning_beam(True)
            q, vv = for_beam(b, method=method).run(0.0, b.q_ref.copy(), v, 0.5, h)
            out.append((b.node_positions(q)[-1], b.angular_momentum(q, vv)[2]))
        diffs.append(np.linalg.norm(out[0][0] - out[1][0]))
        assert abs(out[1][1] - out[0][1]) < 1e-4 * out[0][1]
    assert diffs[1] < 1e-4
    assert diffs[0] / diffs[1] > 2.5
