"""The ANCF string's residual-form Jacobian in compact band storage (drill_twin.physics.ancf_residual) against
central finite differences of the residual itself, and IDA's band storages (sparse SuperLU_MT, dense user
array, SUNDIALS' band difference quotients) giving the same trajectory."""
import sys
from pathlib import Path

import numpy as np
import pytest

from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.models.ancf_hole import AncfInHole
from drill_twin.physics import ancf_contact as AC
from drill_twin.physics import contact as C
from drill_twin.solve.residual_bdf import ResidualBDF

sys.path.insert(0, str(Path(__file__).parent))
from residual_jacobian import band_and_central_differences  # noqa: E402

OD, ID, E, RHO, R_HOLE = 0.127, 0.1086, 2.07e11, 7850.0, 0.108
A = np.pi / 4 * (OD**2 - ID**2)
I = np.pi / 64 * (OD**4 - ID**4)
WB = RHO * A * 9.81 * (1 - 1200 / 7850)


def _model(n_el=4, L=2.0, mu=0.3):
    beam = AncfBeam.straight(np.full(n_el, L), E * A, E * I, 8.0e10 * 2 * I, RHO * A, RHO * 2 * I,
                             direction=(1.0, 0.0, 0.0))
    beam.add_weight(WB, (0.0, 0.0, -1.0))
    beam.set_rayleigh_damping(alpha_per_s=2.0)
    beam.hold(0, ("x",))
    one = np.ones(n_el)
    cp = AC.check_point_table(np.full(n_el, L), OD * one, OD / 2 * one, 2 * R_HOLE * one, mu * one, mu * one, 2)
    axis = (np.array([[-5.0, 0, 0], [n_el * L + 5.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([n_el * L + 10.0]))
    model = AncfInHole(beam, cp, axis, C.contact_parameters(2.0e6, damping=2.0e3, onset_m=1e-4),
                       wellhead=(0, 1.0e6), drive=(0, 2.0e5, 2.0e4, 6.0))
    rng = np.random.default_rng(3)
    q = beam.q_ref.copy()
    q[2::7] -= R_HOLE - OD / 2 - 2e-4  # pressed into the low side
    q[1::7] += 1e-3 * rng.standard_normal(beam.nn)
    v = 0.01 * rng.standard_normal(beam.n)
    v[3::7] = 6.0
    v[model.fixed] = 0.0
    y = model.state(q, v)
    return model, y


def test_band_jacobian_matches_finite_differences_of_the_residual():
    model, y = _model()
    rng = np.random.default_rng(5)
    yp = rng.standard_normal(model.neq)
    cj = 3.7e2
    J, fd = band_and_central_differences(model, 0.3, y, yp, cj, h_rel=1e-7)
    U = model.uband
    scale = np.abs(fd).max()
    assert np.abs(J - fd).max() <= 1e-5 * scale
    assert np.abs(fd - np.triu(np.tril(fd, U), -model.lband)).max() == 0.0  # nothing outside the band


@pytest.mark.parametrize("storage", ["sparse", "dense", "lapack_band", "band_dq"])
def test_every_band_storage_gives_the_same_trajectory(storage):
    model, y0 = _model()
    yp0 = model.consistent_yp(0.0, y0)
    atol = np.full(model.neq, 1e-9)
    ref = ResidualBDF(model.residual, y0, yp0, lband=model.lband, uband=model.uband, rtol=1e-8, atol=atol,
                      jac_storage="band_dq")
    ref.advance_to(0.1)
    sol = ResidualBDF(model.residual, y0, yp0, lband=model.lband, uband=model.uband, rtol=1e-7, atol=atol,
                      band_jacfn=model.residual_band_jacobian, jac_storage=storage)
    assert sol.jacobian_storage.split()[0] == {"sparse": "compact", "dense": "dense", "lapack_band": "dense",
                                               "band_dq": "sundials"}[storage]
    assert ("LAPACK" in sol.jacobian_storage) == (storage == "lapack_band")
    sol.advance_to(0.1)
    q_ref, _ = model.split(ref.y)
    q, _ = model.split(sol.y)
    assert np.abs(q - q_ref).max() <= 1e-5 * (R_HOLE - OD / 2)


def test_added_mass_residual_equals_the_band_times_the_acceleration():
    """added_mass_residual (M_a(q) v' without the band) against added_mass_band's matrix times v' on a bent,
    stretched configuration, held coordinates left alone."""
    from drill_twin.physics.ancf_assembly import BAND, band_matvec
    from drill_twin.physics.ancf_element import gauss_points
    from drill_twin.physics.ancf_residual import added_mass_band, added_mass_residual

    n_el, L = 5, 3.0
    beam = AncfBeam.straight(np.full(n_el, L), E * A, E * I, 8.0e10 * 2 * I, RHO * A, RHO * 2 * I,
                             direction=(0.2, 0.3, 0.93))
    rng = np.random.default_rng(7)
    q = beam.q_ref + 0.02 * rng.standard_normal(beam.n)
    added = np.linspace(2.0, 9.0, n_el)
    gs, gw = gauss_points(4)
    off = 3
    yp = rng.standard_normal(off + 2 * beam.n + 3)
    fixed = np.zeros(beam.n, dtype=bool)
    fixed[[0, 1, 12, 20]] = True
    ab = np.zeros((2 * BAND + 1, beam.n))
    added_mass_band(q, beam.L, added, gs, gw, ab)
    want = np.empty(beam.n)
    band_matvec(ab, np.ascontiguousarray(yp[off + 1:off + 2 * beam.n:2]), want)
    res = np.full(off + 2 * beam.n + 3, 0.5)
    added_mass_residual(off, q, yp, beam.L, added, gs, gw, fixed, res)
    got = res[off + 1:off + 2 * beam.n:2] - 0.5
    np.testing.assert_allclose(got[~fixed], want[~fixed], rtol=1e-12, atol=1e-12 * np.abs(want).max())
    assert np.all(got[fixed] == 0.0)
    assert np.all(res[off:off + 2 * beam.n:2] == 0.5) and np.all(res[:off] == 0.5)
