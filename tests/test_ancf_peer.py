"""Exudyn side by side on the bench's static cases (drill_twin.bench.ancf): the hanging pipe with
ObjectANCFCable and the torsion case with ObjectBeamGeometricallyExact hit the analytic values, as ours do on
the same mesh, so the bench compares like with like."""
import os

import pytest

from drill_twin.verify import ancf_cases as vc


@pytest.fixture(autouse=True)
def _tmp_cwd(tmp_path):
    cwd = os.getcwd()
    os.chdir(tmp_path)  # Exudyn may write files into the working directory
    yield
    os.chdir(cwd)


@pytest.mark.parametrize("ne", [4, 16])
def test_exudyn_peers_match_analytic_and_ours(ne):
    from drill_twin.bench.ancf import exudyn_hanging_pipe, exudyn_torsion

    z, ref = exudyn_hanging_pipe(ne)
    ours = vc.hanging_pipe(ne=ne)
    assert ref == pytest.approx(ours["reference"], rel=1e-14)
    assert abs(z - ref) / ref < 1e-9 and ours["rel_error"] < 1e-9
    phi, ref = exudyn_torsion(ne)
    ours = vc.torsion(ne=ne)
    assert ref == pytest.approx(ours["reference"], rel=1e-14)
    assert abs(phi - ref) / ref < 1e-8 and ours["rel_error"] < 1e-9
