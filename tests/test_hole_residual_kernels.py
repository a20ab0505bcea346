"""The residual path's fast kernels against plain references: the band mat-vecs against dense numpy products,
the one-kernel net force of the string in the hole (drill_twin.physics.ancf_hole_force) against the step-by-step
path (AncfInHole.forces with the Jacobian), wellhead spring and spin drive included."""
import numpy as np
import pytest

from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.models.ancf_hole import AncfInHole
from drill_twin.physics import ancf_contact as AC
from drill_twin.physics import contact as C
from drill_twin.physics.ancf_assembly import BAND, band_matvec, band_to_dense
from drill_twin.physics.ancf_residual import block_residual


def _random_band(n, rng):
    ab = rng.standard_normal((2 * BAND + 1, n))
    for d in range(-BAND, BAND + 1):  # entries outside the matrix (LAPACK band corners) hold garbage: zero them
        row = BAND + d
        for j in range(n):
            if not 0 <= j + d < n:
                ab[row, j] = 0.0
    return ab


@pytest.mark.parametrize("n", [5, 30, 301])
def test_band_matvec_equals_the_dense_product_on_a_strided_vector(n):
    rng = np.random.default_rng(n)
    ab = _random_band(n, rng)
    z = rng.standard_normal(2 * n)
    x = z[1::2]  # a strided view, as the state's velocities are passed
    y = np.empty(n)
    band_matvec(ab, x, y)
    ref = band_to_dense(ab) @ x
    assert np.abs(y - ref).max() <= 1e-13 * np.abs(ref).max()


@pytest.mark.parametrize("n", [6, 40, 257])
def test_block_residual_equals_the_dense_formula(n):
    rng = np.random.default_rng(100 + n)
    off = 3
    M = _random_band(n, rng)
    y, yp = rng.standard_normal(2 * n + 7), rng.standard_normal(2 * n + 7)
    f = rng.standard_normal(n)
    fixed = rng.random(n) < 0.2
    res = np.full(2 * n + 7, np.nan)
    block_residual(off, n, y, yp, M, f, fixed, res)
    u_dot, v, v_dot = yp[off:off + 2 * n:2], y[off + 1:off + 2 * n:2], yp[off + 1:off + 2 * n:2]
    force = band_to_dense(M) @ v_dot + f
    np.testing.assert_allclose(res[off:off + 2 * n:2], u_dot - v, rtol=0, atol=1e-15)
    ref = np.where(fixed, v, force)
    assert np.abs(res[off + 1:off + 2 * n:2] - ref).max() <= 1e-13 * np.abs(ref).max()
    assert np.isnan(res[:off]).all() and np.isnan(res[off + 2 * n:]).all()  # nothing outside the block


def test_one_kernel_net_force_equals_the_step_by_step_path_with_contact_wellhead_and_drive():
    n_el, L = 24, 1.0
    od, idd, E, rho = 0.127, 0.1086, 2.07e11, 7850.0
    A, I = np.pi / 4 * (od**2 - idd**2), np.pi / 64 * (od**4 - idd**4)
    beam = AncfBeam.straight(np.full(n_el, L), E * A, E * I, 8.0e10 * 2 * I, rho * A, rho * 2 * I,
                             direction=(1.0, 0.0, 0.0))
    beam.add_weight(rho * A * 9.81, (0.5, 0.0, -np.sqrt(0.75)))
    beam.set_rayleigh_damping(0.0, 1e-3)
    beam.hold(0, ("x",))
    R, rc = 0.108, od / 2
    cp = AC.check_point_table(np.full(n_el, L), np.full(n_el, od), np.full(n_el, 0.084), np.full(n_el, 2 * R),
                              np.full(n_el, 0.25), np.full(n_el, 0.35), 2)
    axis = (np.array([[-5.0, 0, 0], [n_el * L + 5.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([n_el * L + 10.0]))
    hole = AncfInHole(beam, cp, axis, C.contact_parameters(5e7, damping=2e3, onset_m=1e-4),
                      wellhead=(0, 3e5), drive=(0, 2e4, 50.0, 6.0))
    rng = np.random.default_rng(7)
    q = beam.q_ref.copy()
    nodes = q.reshape(-1, 7)
    nodes[:, 1] += (R - rc) * 0.9 * rng.standard_normal(beam.nn)  # many points past the wall
    nodes[:, 2] += (R - rc) * 0.9 * rng.standard_normal(beam.nn)
    v = rng.standard_normal(beam.n)
    hole.forces(0.7, q, v, True)  # the step-by-step path
    ref, fn_ref = hole.net_force.copy(), hole.fn.copy()
    assert (fn_ref > 0).sum() >= 5
    hole.forces(0.7, q, v, False)  # one kernel
    assert np.abs(hole.net_force - ref).max() <= 1e-12 * np.abs(ref).max()
    np.testing.assert_array_equal(hole.fn, fn_ref)
    hole.drive = None
    hole.wellhead = None
    hole.forces(0.7, q, v, True)
    ref2 = hole.net_force.copy()
    hole.forces(0.7, q, v, False)
    assert np.abs(hole.net_force - ref2).max() <= 1e-12 * np.abs(ref2).max()
    assert np.abs(ref2 - ref).max() > 1.0  # the wellhead and drive terms were there
