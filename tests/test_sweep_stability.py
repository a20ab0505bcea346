"""The sweep's map on the default scene against linear theory: steady drilling started with a small
bit-speed kick grows into stick-slip below the RPM where the bit's velocity-weakening slope beats the
string's damping and dies out above it. The boundary and the growth rates come independently from the
eigenvalues of a hand-derived linear torsional model (drill_twin.verify.torsional_stability)."""
import math

import numpy as np
import pytest

from drill_twin.ensemble.design import full_grid
from drill_twin.ensemble.keys import parse_vary
from drill_twin.ensemble.point import PointOptions, run_point
from drill_twin.ensemble.runner import scene_values
from drill_twin.scene.loader import read_scene_yaml, scene_from_dict
from drill_twin.verify import torsional_stability as ts

SCENE = "config/scenes/stick_slip_vertical_5000m.yaml"


def test_linear_model_bit_slope_is_the_derivative_of_eq_19():
    raw = read_scene_yaml(SCENE)
    sc = scene_from_dict({**raw, "bit_rock": {**raw["bit_rock"], "friction_law": "eq19"}})
    br = sc.section("bit_rock")
    r_b = sc.string[0].od_m / 2
    f = lambda w: 120e3 * r_b * br.mu_d * (math.tanh(w) + br.a1 * w / (1 + br.a2 * w * w))  # noqa: E731
    w0, h = 2 * math.pi, 1e-6
    assert ts._bit_slope(sc, 120e3, w0) == pytest.approx((f(w0 + h) - f(w0 - h)) / (2 * h), rel=1e-6)
    assert ts._bit_slope(sc, 120e3, w0) < 0  # velocity weakening at 60 rpm
    assert ts.axial_coupling_ratio(sc, 60.0) < 0.05  # the left-out axial path is small here


def test_linear_model_bit_slope_is_the_derivative_of_the_karnopp_sliding_curve():
    sc = scene_from_dict(read_scene_yaml(SCENE))  # the default scene drills on the karnopp law
    br = sc.section("bit_rock")
    assert br.friction_law == "karnopp"
    r_b = br.bit_radius_m or sc.string[0].od_m / 2
    g = lambda w: 120e3 * r_b * (br.mu_k + (br.mu_s - br.mu_k) * math.exp(-w / br.stribeck_velocity_rad_s))  # noqa: E731
    w0, h = 2 * math.pi, 1e-6
    assert ts._bit_slope(sc, 120e3, w0) == pytest.approx((g(w0 + h) - g(w0 - h)) / (2 * h), rel=1e-6)
    assert ts._bit_slope(sc, 120e3, w0) < 0  # velocity weakening at 60 rpm
    assert ts.axial_coupling_ratio(sc, 60.0) < 0.05


@pytest.mark.parametrize("rpm", [20.0, 60.0, 150.0])
def test_sparse_eigen_solve_finds_the_largest_real_part_of_all_eigenvalues(rpm):
    sc = scene_from_dict({**read_scene_yaml("tests/ros_procs/short_scene.yaml"),
                          "bit_rock": {"mu_d": 0.1}, "model": {"segment_length": "20 m", "initial_state": "on_bottom"}})
    dense = ts.growth_rate(sc, rpm, 150e3, method="dense")
    assert ts.growth_rate(sc, rpm, 150e3) == pytest.approx(dense, rel=1e-8, abs=1e-10)


@pytest.mark.slow
def test_stick_slip_boundary_of_the_map_matches_the_linear_stability_boundary():
    raw = read_scene_yaml(SCENE)
    scene = scene_from_dict(raw)
    step = 10.0
    spec = parse_vary(f"operation.rpm=50:80:{step:g}")
    opts = PointOptions(duration_s=40.0, start="steady", kick_rpm=1.0)
    rows = [(p["operation.rpm"], run_point(raw, scene_values([spec], p), opts)) for p in full_grid([spec])]
    rpm = np.array([r for r, _ in rows])
    grow = np.array([m["growth_rate_1_s"] for _, m in rows])
    theory = np.array([ts.growth_rate(scene, r) for r in rpm])
    boundary = ts.stability_boundary_rpm(scene, lo=rpm[0], hi=rpm[-1], tol_rpm=0.5)
    # the map's boundary: the first grid RPM from which the kick dies out
    first_stable = rpm[np.argmax(grow < 0)]
    assert grow[0] > 0 and grow[-1] < 0
    assert abs(first_stable - boundary) <= step, (rpm, grow, boundary)
    assert np.all(np.sign(grow[np.abs(rpm - boundary) > 2]) == np.sign(theory[np.abs(rpm - boundary) > 2]))
    # and the growth rates themselves (linear theory vs the nonlinear twin), within 0.01 1/s
    assert np.max(np.abs(grow - theory)) < 0.01, (grow, theory)
