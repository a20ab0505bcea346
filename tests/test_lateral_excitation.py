"""Lateral excitation laws (drill_twin.physics.lateral_excitation, drill_twin.models.ancf_excitation) against
independent references:
- the law table and the scene's `excitation.law` choices list the same names;
- the residual terms' band Jacobian against central differences of the residual (as tests/test_ancf_residual.py);
- in steady spin the imbalance loads its node with exactly m e Omega^2, turning with the pipe's twist;
- a pinned-pinned collar spinning with an imbalance at mid-span in a straight hole without contact whirls on the
  circle the Euler-Bernoulli beam's modal sum gives for a rotating force (damped, 2 %), forward and synchronous
  by the whirl classifier of drill_twin.physics.whirl;
- with the wall inside that circle and wall friction, the classifier reads forward synchronous whirl on the
  wall (pure imbalance, no backward whirl).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.models.ancf_excitation import LateralExcitation, cross_section_frame
from drill_twin.models.ancf_hole import AncfInHole
from drill_twin.physics import ancf_contact as AC
from drill_twin.physics import contact as C
from drill_twin.physics.lateral_excitation import EXCITATION_LAWS
from drill_twin.physics.whirl import whirl_indicators
from drill_twin.solve.residual_bdf import ResidualBDF

sys.path.insert(0, str(Path(__file__).parent))
from residual_jacobian import band_and_central_differences  # noqa: E402

# a 6.5 in x 2.8125 in drill collar
OD, ID, E, RHO = 0.1651, 0.0714, 2.07e11, 7850.0
A = np.pi / 4 * (OD**2 - ID**2)
I = np.pi / 64 * (OD**4 - ID**4)
LENGTH, N_EL = 9.0, 8
OMEGA = 12.0  # rad/s (115 rpm), below the first bending frequency (~28 rad/s)
ALPHA = 8.0  # mass-proportional damping 1/s
IMB_MASS, IMB_E = 400.0, 5.0e-3  # kg, m: U = 2 kg m


def _collar(r_hole, mu=0.0, g=(0.0, 0.0, 0.0), k=1.0e7):
    """Pinned-pinned collar along x (ends held laterally, top also axially), spun by the drive on node 0's
    twist, an imbalance at the mid node, in a hole of radius r_hole (contact at the nodes and 2 Gauss points
    per element)."""
    L = np.full(N_EL, LENGTH / N_EL)
    beam = AncfBeam.straight(L, E * A, E * I, 8.0e10 * 2 * I, RHO * A, RHO * 2 * I, direction=(1.0, 0.0, 0.0))
    beam.set_rayleigh_damping(alpha_per_s=ALPHA)
    beam.hold(0, ("x", "y", "z"))
    beam.hold(N_EL, ("y", "z"))
    one = np.ones(N_EL)
    cp = AC.check_point_table(L, OD * one, OD / 2 * one, 2 * r_hole * one, mu * one, mu * one, 2)
    axis = (np.array([[-5.0, 0, 0], [LENGTH + 5.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([LENGTH + 10.0]))
    prm = C.contact_parameters(k, damping=1.0e3, onset_m=1e-6, friction_regularisation_m_s=1e-2)
    model = AncfInHole(beam, cp, axis, prm, drive=(0, 2.0e6, 2.0e4, OMEGA))
    n1, n2 = cross_section_frame((1.0, 0.0, 0.0))
    model.excitation = LateralExcitation.mass_imbalance([N_EL // 2], IMB_MASS, IMB_E, 0.0, n1, n2, g)
    return model


def _spinning_state(model):
    v = np.zeros(model.beam.n)
    v[3::7] = OMEGA
    v[model.fixed] = 0.0
    return model.state(model.beam.q_ref, v)


def test_law_table_and_scene_choices_agree():
    from drill_twin.scene.excitation_section import EXCITATION_LAW_NAMES

    assert tuple(EXCITATION_LAWS) == EXCITATION_LAW_NAMES


def test_imbalance_band_jacobian_matches_central_differences_of_the_residual():
    model = _collar(0.5, g=(0.0, 3.0, 9.81))
    rng = np.random.default_rng(7)
    y = _spinning_state(model) + 1e-3 * rng.standard_normal(model.neq)
    y[1::2][model.fixed] = 0.0
    yp = rng.standard_normal(model.neq)
    cj = 2.3e2

    def jac_of(ex_on):
        keep = model.excitation
        if not ex_on:
            model.excitation = None
        J, fd = band_and_central_differences(model, 0.1, y, yp, cj, h_rel=1e-6)
        model.excitation = keep
        return J, fd

    J1, fd1 = jac_of(True)
    J0, fd0 = jac_of(False)
    dj, dfd = J1 - J0, fd1 - fd0  # the excitation's own entries
    assert np.abs(dfd).max() > 1.0  # the law contributes (U Omega^2 and cj U are O(100))
    assert np.abs(dj - dfd).max() <= 1e-6 * np.abs(dfd).max()
    assert np.abs(J1 - fd1).max() <= 1e-5 * np.abs(fd1).max()


def test_steady_spin_loads_the_node_with_m_e_omega_squared_turning_with_the_twist():
    model = _collar(0.5)
    mid = N_EL // 2
    for theta in (0.0, 0.7, 2.5):
        y = _spinning_state(model)
        y[0::2][7 * mid + 3] = theta  # the mid node's spin angle
        yp = np.zeros(model.neq)  # steady spin: no angular acceleration
        r_on, r_off = np.empty(model.neq), np.empty(model.neq)
        model.residual(0.0, y, yp, r_on)
        ex, model.excitation = model.excitation, None
        model.residual(0.0, y, yp, r_off)
        model.excitation = ex
        load = -(r_on - r_off)[1::2][7 * mid:7 * mid + 3]  # residual = inertia + internal - load
        n1, n2 = cross_section_frame((1.0, 0.0, 0.0))
        expect = IMB_MASS * IMB_E * OMEGA**2 * (np.cos(theta) * n1 + np.sin(theta) * n2)
        assert load == pytest.approx(expect, rel=1e-12, abs=1e-12)
        others = np.delete((r_on - r_off)[1::2], np.arange(7 * mid, 7 * mid + 4))
        assert np.abs(others).max() == 0.0


def _modal_orbit_radius(n_modes=99):
    """|w(L/2)| of a damped pinned-pinned Euler-Bernoulli beam (mass-proportional damping ALPHA) under the
    rotating force U Omega^2 at mid-span: sum over modes sin(n pi / 2)^2 F / (rho A L / 2 (w_n^2 - W^2 + i a W))."""
    F = IMB_MASS * IMB_E * OMEGA**2
    n = np.arange(1, n_modes + 1)
    wn2 = (n * np.pi / LENGTH) ** 4 * E * I / (RHO * A)
    z = np.sum(np.sin(n * np.pi / 2) ** 2 * F / (RHO * A * LENGTH / 2 * (wn2 - OMEGA**2 + 1j * ALPHA * OMEGA)))
    return abs(z), F / (48 * E * I / LENGTH**3)


def _orbit(model, t_end, t_from):
    y0 = _spinning_state(model)
    solver = ResidualBDF(model.residual, y0, model.consistent_yp(0.0, y0), lband=model.lband,
                         uband=model.uband, jacfn=model.jacobian, rtol=1e-6, atol=np.full(model.neq, 1e-10),
                         max_order=2)
    mid = N_EL // 2
    rec = []
    for t in np.arange(0.0, t_end + 1e-9, 0.01)[1:]:
        solver.advance_to(t)
        if t >= t_from:
            u = solver.y[0::2]
            rec.append((t, u[7 * mid + 1], u[7 * mid + 2], solver.y[1::2][7 * mid + 3]))
    return np.array(rec)


@pytest.mark.slow
def test_imbalance_without_contact_whirls_forward_synchronously_on_the_modal_closed_form_circle():
    ref, static = _modal_orbit_radius()
    assert ref > 1.1 * static  # the closed form is dynamic: the rotating load is not quasi-static
    model = _collar(0.5)  # 0.42 m clearance: no contact
    a = _orbit(model, 4.0, 2.5)
    r = np.hypot(a[:, 1], a[:, 2])
    assert r.mean() == pytest.approx(ref, rel=0.02)
    assert r.std() <= 0.01 * r.mean()  # a circle
    ind = whirl_indicators(a[:, 0], a[:, 1], a[:, 2], 0.5 - OD / 2, float(a[:, 3].mean()), min_radius_fraction=1e-3)
    assert ind.direction == "forward"
    assert ind.whirl_ratio == pytest.approx(1.0, rel=0.01)


@pytest.mark.slow
def test_imbalance_against_the_wall_with_friction_is_forward_synchronous_whirl():
    ref, _ = _modal_orbit_radius()
    clearance = 0.6 * ref  # the free orbit would cross the wall
    model = _collar(OD / 2 + clearance, mu=0.2)
    a = _orbit(model, 4.0, 2.5)
    ind = whirl_indicators(a[:, 0], a[:, 1], a[:, 2], clearance, float(a[:, 3].mean()))
    assert ind.direction == "forward"
    assert ind.whirl_ratio == pytest.approx(1.0, rel=0.02)
    assert ind.eccentricity == pytest.approx(1.0, abs=0.05)  # on the wall


def test_scene_excitation_keys_lump_each_mass_at_its_nearest_node_and_reject_bad_input():
    from types import SimpleNamespace

    from drill_twin.errors import ConfigError
    from drill_twin.models.ancf_excitation import excitation_from_scene
    from drill_twin.scene import scene_from_dict
    from drill_twin.scene.input_gate import load_yaml_file

    raw = load_yaml_file("config/scenes/paper_case2_directional.yaml")
    raw["excitation"] = {"law": "mass_imbalance", "md": ["912 m", "931 m"], "mass": "1000 kg",
                         "eccentricity": "3 mm", "phase": ["0 deg", "90 deg"]}
    sc = scene_from_dict(raw, source="test")
    sec = sc.section("excitation")
    assert sec.eccentricity_m == pytest.approx((3e-3,)) and sec.phase_rad == pytest.approx((0.0, np.pi / 2))
    node_md = np.arange(0.0, 1001.0, 5.0)
    axis_md = np.array([0.0, 500.0, 1000.0])
    dirs = np.array([[0.0, 0.0, 1.0], [np.sin(1.0), 0.0, np.cos(1.0)]])
    ex = excitation_from_scene(sc, node_md, None, dirs, axis_md)
    np.testing.assert_allclose(ex.node_md_m, [910.0, 930.0])
    np.testing.assert_allclose(ex.centrifugal_force_n(2 * np.pi), 1000 * 3e-3 * (2 * np.pi) ** 2)
    n1 = ex.ex[0, 4:7]  # toward the low side of the inclined hole: down less its component along t
    low = np.array([0.0, 0.0, 1.0]) - np.cos(1.0) * dirs[1]
    np.testing.assert_allclose(n1, low / np.linalg.norm(low), atol=1e-12)

    def bad(**kw):
        s = SimpleNamespace(law="mass_imbalance", md_m=(950.0,), mass_kg=(1.0,), eccentricity_m=(1e-3,),
                            phase_rad=(0.0,))
        for k, v in kw.items():
            setattr(s, k, v)
        with pytest.raises(ConfigError) as exc:
            excitation_from_scene(SimpleNamespace(section=lambda name: s), node_md, None, dirs, axis_md)
        return str(exc.value)

    assert "excitation.mass" in bad(md_m=(920.0, 930.0, 940.0), mass_kg=(1.0, 2.0))
    assert "outside the string" in bad(md_m=(1200.0,))
    assert "at least one" in bad(md_m=())
    raw["excitation"] = {"law": "bent_sub"}
    with pytest.raises(ConfigError):
        scene_from_dict(raw, source="test")
    raw["excitation"] = {}
    assert excitation_from_scene(scene_from_dict(raw, source="test"), node_md, None, dirs, axis_md) is None
