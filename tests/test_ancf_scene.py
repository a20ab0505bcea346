"""AncfBeam.from_scene against the axial-torsional rung of the same scene: a vertical 3000 m string with
its BHA, hanging from a clamped top, must have the same first torsional and axial natural frequencies as
the lumped axial-torsional model (drill_twin.models.axial_torsional) with its top held."""
import numpy as np
import pytest
import scipy.linalg

from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.models.axial_torsional import AxialTorsionalModel
from drill_twin.models.linearise import mass_and_stiffness
from drill_twin.physics import axial_torsional as K
from drill_twin.scene.loader import load_scene
from drill_twin.solve.statics import newton_load_stepping

SCENE = "config/scenes/vertical.yaml"


def _chain_frequency(masses, stiffnesses):
    """Lowest frequency (Hz) of a lumped chain with node 0 held (top drive / hook held still)."""
    n = masses.shape[0]
    Kc = np.zeros((n, n))
    for e, k in enumerate(stiffnesses):
        Kc[e:e + 2, e:e + 2] += k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    w2 = scipy.linalg.eigh(Kc[1:, 1:], np.diag(masses[1:]), eigvals_only=True, subset_by_index=[0, 0])
    return float(np.sqrt(w2[0]) / (2 * np.pi))


@pytest.fixture(scope="module")
def both():
    import os
    scene = load_scene(os.path.join(os.path.dirname(__file__), "..", SCENE))
    beam, segs = AncfBeam.from_scene(scene, 30.0, 10.0)
    at = AxialTorsionalModel.from_scene(scene, 30.0, 10.0)
    return scene, beam, segs, at


def test_from_scene_builds_the_string_on_the_path(both):
    _, beam, segs, _ = both
    assert beam.ne == len(segs)
    assert np.allclose(beam.L, segs.length_m)
    assert np.allclose(beam.node_positions(beam.q_ref)[:, 2], segs.nodes_md_m)  # vertical: z = MD
    assert beam.EA[-3] > 3 * beam.EA[0]  # collars stiffer than drill pipe
    # hanging statics: the top reaction f_int - Q at the clamp carries the whole buoyed string weight
    res = newton_load_stepping(beam.residual, beam.jacobian, beam.solve_band, beam.q_ref, n_steps=1)
    assert res.converged
    f = beam.internal_force(res.q)
    assert f[2] - beam.Q_const[2] == pytest.approx(-float(np.sum(segs.buoyed_weight_n_m * segs.length_m)), rel=1e-9)


def test_first_torsional_and_axial_frequencies_agree_with_axial_torsional_model(both):
    """Consistent-mass ANCF beam (all 7 coordinates per node, bending included) vs the lumped chain of the
    axial-torsional rung on the same segments: within 0.1 % (lumped vs consistent mass on 30 m / 10 m
    elements, far below a wavelength of the first modes)."""
    _, beam, _, at = both
    f_tor = _chain_frequency(at.nodes[:, K.N_J], at.elems[:, K.E_KT])
    f_ax = _chain_frequency(at.nodes[:, K.N_M], at.elems[:, K.E_KA])
    q = newton_load_stepping(beam.residual, beam.jacobian, beam.solve_band, beam.q_ref, n_steps=1).q
    M, Kf, free = mass_and_stiffness(beam, q)
    w2, V = scipy.linalg.eigh(Kf, M, subset_by_index=[0, 59])
    f = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
    kind = free % 7
    E = V * (M @ V)  # modal kinetic-energy distribution over coordinates
    tor = [f[k] for k in range(f.size) if E[kind == 3, k].sum() > 0.9]
    ax = [f[k] for k in range(f.size) if E[(kind == 2) | (kind == 6), k].sum() > 0.9]
    assert tor and ax
    assert tor[0] == pytest.approx(f_tor, rel=1e-3)
    assert ax[0] == pytest.approx(f_ax, rel=1e-3)
