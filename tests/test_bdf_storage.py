"""Band Jacobian storage of the integrator (issue 12): the compact band -> CSC mapping against scipy,
each storage integrating a banded linear ODE to its closed form expm(A t) y0, and the twin's compact
band kernel against a central-difference Jacobian of its right-hand side."""
import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp

from drill_twin.solve.bdf import BDFIntegrator, band_pattern


def _band_matrix(n, lband, uband, seed=1):
    rng = np.random.default_rng(seed)
    A = np.zeros((n, n))
    for k in range(-min(lband, n - 1), min(uband, n - 1) + 1):
        A += np.diag(rng.normal(size=n - abs(k)), k)
    A -= np.diag(np.abs(A).sum(axis=1) + 1.0)  # diagonally dominant, stable
    return A


def _compact(A, lband, uband):
    n = A.shape[0]
    ab = np.zeros((lband + uband + 1, n), order="F")
    for j in range(n):
        for i in range(max(0, j - uband), min(n, j + lband + 1)):
            ab[uband + i - j, j] = A[i, j]
    return ab


@pytest.mark.parametrize("n, lband, uband", [(1, 0, 0), (7, 2, 3), (40, 4, 4), (5, 6, 6)])
def test_band_pattern_scatters_the_compact_band_into_csc(n, lband, uband):
    A = _band_matrix(n, lband, uband)
    pattern, take = band_pattern(n, lband, uband)
    band = np.array([[1.0 if -uband <= i - j <= lband else 0.0 for j in range(n)] for i in range(n)])
    np.testing.assert_array_equal(pattern.toarray() != 0, band != 0)
    assert pattern.shape == (n, n)
    ab = _compact(A, lband, uband)
    data = ab.reshape(-1, order="F")[take]
    M = sp.csc_matrix((data, pattern.indices, pattern.indptr), shape=(n, n))
    np.testing.assert_array_equal(M.toarray(), A)


@pytest.mark.parametrize("storage", ["dense", "sparse", "band_dq", "auto", "plain_jac"])
def test_each_storage_integrates_a_banded_linear_ode_to_its_closed_form(storage):
    n, lband, uband = 60, 2, 1
    A = _band_matrix(n, lband, uband, seed=3)
    y0 = np.linspace(1.0, -1.0, n)
    ab_exact = _compact(A, lband, uband)

    def rhs(t, y, yd):
        yd[:] = A @ y

    def band_jac(t, y, f, ab):
        ab[:] = ab_exact

    def dense_jac(t, y, f, J):
        J[:] = A
    if storage == "plain_jac":
        s = BDFIntegrator(rhs, y0, lband=lband, uband=uband, jac=dense_jac, rtol=1e-9, atol=1e-12)
    else:
        s = BDFIntegrator(rhs, y0, lband=lband, uband=uband, band_jac=band_jac, jac_storage=storage,
                          rtol=1e-9, atol=1e-12)
    y = s.advance(0.5)
    np.testing.assert_allclose(y, scipy.linalg.expm(0.5 * A) @ y0, rtol=1e-6, atol=1e-9)
    expected = {"dense": "dense", "sparse": "compact", "band_dq": "sundials", "auto": "dense",
                "plain_jac": "dense"}[storage]
    assert s.jacobian_storage.startswith(expected)


def test_auto_storage_drops_the_dense_array_for_large_systems():
    n = 4000  # 8 N^2 = 128 MB > 64 MiB
    s = BDFIntegrator(lambda t, y, yd: yd.__setitem__(slice(None), -y), np.ones(n), lband=1, uband=1,
                      band_jac=lambda t, y, f, ab: ab.__setitem__(slice(None), 0.0))
    assert s.jacobian_storage.startswith("sundials")


def test_twin_compact_band_kernel_matches_central_differences():
    from pathlib import Path

    from drill_twin.scene import load_scene
    from drill_twin.twin import Twin

    scene = load_scene(Path(__file__).resolve().parents[1] / "config" / "scenes" / "vertical.yaml")
    twin = Twin.from_scene(scene, segment_m=200.0, bha_segment_m=50.0)
    m = twin.model
    y = twin.y.copy()
    f = np.empty(m.neq)
    m.rhs(0.0, y, f)
    ab = np.zeros((m.lband + m.uband + 1, m.neq), order="F")
    m.jac_band(0.0, y, f, ab)
    J = np.zeros((m.neq, m.neq))
    fp, fm = np.empty(m.neq), np.empty(m.neq)
    for j in range(m.neq):
        h = 1e-6 * max(abs(y[j]), m.ytyp[j] * 10, 1e-6)
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        m.rhs(0.0, yp, fp)
        m.rhs(0.0, ym, fm)
        J[:, j] = (fp - fm) / (2 * h)
    band = _compact(J, m.lband, m.uband)
    i, j = np.indices(J.shape)
    outside = J[(i - j > m.lband) | (j - i > m.uband)]  # every dependency lies in the band
    assert np.all(np.abs(outside) <= 1e-6 * (1 + np.abs(J).max()))
    # forward differences (the kernel) against central ones: agree to the forward scheme's O(h) error
    np.testing.assert_allclose(ab, band, rtol=0.02, atol=1e-6 * np.abs(J).max())
