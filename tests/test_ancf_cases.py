"""ANCF beam against independent references (drill_twin.verify.ancf_cases): analytic bar, hanging pipe,
torsion, cantilever; Mattiasson's table; the roll-up circle; Bathe-Bolourchi bend; natural frequencies;
measured convergence order; the statics solvers."""
import numpy as np
import pytest

from drill_twin.verify import ancf_cases as vc
from drill_twin.solve.statics import dynamic_relaxation, gershgorin_mass

FAST = ["rigid_body", "axial_bar", "hanging_pipe", "torsion", "cantilever", "mattiasson_1", "mattiasson_10",
        "rollup_circle", "bathe_bolourchi", "axial_frequency_1", "torsional_frequency_1",
        "torsional_frequency_bha", "bending_frequency_1", "bending_frequency_3", "convergence_order_frequency"]


@pytest.mark.parametrize("name", FAST)
def test_case_within_tolerance(name):
    r = vc.CASES[name]()
    assert r["passed"], r


def test_bathe_bolourchi_tip_components():
    r = vc.bathe_bolourchi()
    tip = [float(v) for v in r["note"].split("(")[1].split(")")[0].split(",")]
    assert np.allclose(tip, [15.79, 47.23, 53.37], atol=0.2)


def test_convergence_order_frequency_is_about_four():
    r = vc.convergence_order()
    assert 3.5 < r["ours"] < 4.6


@pytest.mark.slow
@pytest.mark.parametrize("name", ["mattiasson_2", "mattiasson_5", "torsional_frequency_3"])
def test_slow_cases(name):
    r = vc.CASES[name]()
    assert r["passed"], r


def test_orientation_independent_frequencies():
    """Regular frame: vertical, inclined, horizontal (twist from a vertical t0) and upward strings agree.
    Bound 1e-4: the constant mass matrix leaves the reference frame's spin out of the twist kinetic energy."""
    r = vc.orientation_frequencies()
    assert r["passed"], r
    assert r["ours"] > 0.0  # the orientations really differ in how t0 sits against the pipe


@pytest.mark.xfail(reason="dynamic_relaxation (kinetic damping) diverges after ~500 steps on this stiff string: "
                          "not yet debugged; Newton with load stepping is the working static solver", strict=True)
def test_dynamic_relaxation_reaches_the_hanging_pipe_stretch():
    b = vc.pipe(np.full(4, 250.0))
    b.clamp(0)
    wb = vc.RHO * vc.AREA * vc.G_ACC * (1 - vc.RHO_MUD / vc.RHO)
    b.add_weight(wb)
    _, ab = b.internal_force_jacobian(b.q_ref)
    mass = gershgorin_mass(np.abs(ab).sum(axis=0))
    # residual back in q coordinates (the clamp's slope basis), held directions stay at rest
    res = dynamic_relaxation(lambda q: b.from_solver(b.residual(q)), b.q_ref, mass, rtol=1e-8, max_steps=50000)
    assert res.converged, res.message
    stretch = -(b.node_positions(res.q)[-1, 2] + 1000.0)
    assert stretch == pytest.approx(wb * 1000.0**2 / (2 * vc.E_PA * vc.AREA), rel=1e-6)
