"""Law lateral_kick of drill_twin.physics.lateral_excitation (a raised-cosine lateral force pulse) against
independent references:
- the pulse s(t): zero outside [t0, t0 + T], C^1 at both ends, its integral T / 2 (quadrature);
- a short free collar (no holds, no gravity, no wall in reach, no damping) kicked at one node gains exactly the
  linear momentum F T / 2 in the kick's direction (internal forces sum to zero over a rigid translation: the
  momentum is e^T M v with e the rigid translation), and none along the others;
- the fixed direction is at the stated angle from the high side, positive in the spin's sense; the tangential
  direction is normal to the node's offset from the hole axis, in the stated sense;
- the band Jacobian of the tangential kick against central differences of the residual;
- the scene keys: units, defaults, one-line ConfigError on bad values.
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
from drill_twin.physics import lateral_excitation as LX
from drill_twin.solve.residual_bdf import ResidualBDF

sys.path.insert(0, str(Path(__file__).parent))
from residual_jacobian import band_and_central_differences  # noqa: E402

OD, ID, E, RHO = 0.1651, 0.0714, 2.07e11, 7850.0
A = np.pi / 4 * (OD**2 - ID**2)
I = np.pi / 64 * (OD**4 - ID**4)
LENGTH, N_EL = 9.0, 4
AXIS = np.array([1.0, 0.0, 0.0])
F_PEAK, T0, DUR = 2.0e3, 0.02, 0.05


def _free_collar(direction="angle", angle=0.0, offset=(0.0, 0.0)):
    """A free 9 m collar along x in a hole far out of reach (no contact), no gravity, no damping, kicked at its
    mid node; offset: the collar's (u, v) from the hole axis (its reference lies there)."""
    L = np.full(N_EL, LENGTH / N_EL)
    n1, n2 = cross_section_frame(AXIS)
    origin = offset[0] * n1 + offset[1] * n2
    beam = AncfBeam.straight(L, E * A, E * I, 8.0e10 * 2 * I, RHO * A, RHO * 2 * I, direction=AXIS, origin=origin)
    one = np.ones(N_EL)
    cp = AC.check_point_table(L, OD * one, OD / 2 * one, 2.0 * one, 0.0 * one, 0.0 * one, 2)
    axis = (np.array([[-5.0, 0, 0], [LENGTH + 5.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([LENGTH + 10.0]))
    prm = C.contact_parameters(1.0e7, damping=1.0e3, onset_m=1e-6, friction_regularisation_m_s=1e-2)
    model = AncfInHole(beam, cp, axis, prm)
    model.excitation = LateralExcitation.lateral_kick([N_EL // 2], F_PEAK, T0, DUR, direction, angle, n1, n2,
                                                      u0_m=offset[0], v0_m=offset[1], eps_m=1e-3)
    return model, n1, n2


def _momentum(model, y):
    """(P_x, P_y, P_z) = e_k^T M v: the band mass times v summed over each node's position rows."""
    v = y[1::2]
    M = model.M
    Mv = np.zeros(model.n)
    for j in range(model.n):  # band storage M[BAND + i - j, j]
        band = (M.shape[0] - 1) // 2
        lo, hi = max(0, j - band), min(model.n, j + band + 1)
        Mv[lo:hi] += M[band + np.arange(lo, hi) - j, j] * v[j]
    return np.array([Mv[k::7].sum() for k in range(3)])


def _load(model, t, y):
    """The excitation's load on each coordinate at (t, y): -(res with it - res without it) on the force rows."""
    yp = np.zeros(model.neq)
    r1, r0 = np.empty(model.neq), np.empty(model.neq)
    model.residual(t, y, yp, r1)
    ex, model.excitation = model.excitation, None
    model.residual(t, y, yp, r0)
    model.excitation = ex
    return -(r1 - r0)[1::2]


def test_pulse_is_zero_outside_c1_at_its_ends_and_integrates_to_half_its_length():
    t = np.linspace(T0 - 0.01, T0 + DUR + 0.01, 200001)
    s = np.array([LX.kick_pulse(x, T0, DUR) for x in t])
    assert np.all(s[(t <= T0) | (t >= T0 + DUR)] == 0.0)
    assert s.max() == pytest.approx(1.0, abs=1e-8)
    assert np.trapezoid(s, t) == pytest.approx(DUR / 2, rel=1e-8)
    assert LX.kick_impulse_ns(F_PEAK, DUR) == pytest.approx(F_PEAK * DUR / 2)
    h, peak_slope = 1e-7, np.pi / DUR  # one-sided slopes at both ends vanish (C^1): s ~ (pi h / T)^2 there
    for edge in (T0, T0 + DUR):
        for x in (edge + h, edge - h):
            assert LX.kick_pulse(x, T0, DUR) / h < 1e-4 * peak_slope


@pytest.mark.parametrize("angle", [0.0, 0.6, 2.0])
def test_fixed_direction_is_at_the_angle_from_the_high_side_in_the_spin_sense_and_zero_outside(angle):
    model, n1, n2 = _free_collar("angle", angle)
    y = np.zeros(model.neq)
    mid = N_EL // 2
    tm = T0 + DUR / 2  # pulse peak
    load = _load(model, tm, y)
    high = -n1
    expect = F_PEAK * (np.cos(angle) * high + np.sin(angle) * np.cross(AXIS, high))
    np.testing.assert_allclose(load[7 * mid:7 * mid + 3], expect, rtol=1e-12, atol=1e-9)
    assert np.abs(np.delete(load, np.arange(7 * mid, 7 * mid + 3))).max() == 0.0
    for t in (0.0, T0, T0 + DUR, 1.0):
        assert np.abs(_load(model, t, y)).max() == 0.0


@pytest.mark.parametrize("sense", ["forward", "backward"])
def test_tangential_direction_is_normal_to_the_offset_in_the_stated_sense(sense):
    u, v = 0.02, -0.007
    model, n1, n2 = _free_collar(sense, offset=(u, v))
    mid = N_EL // 2
    y = np.zeros(model.neq)
    y[0::2][7 * mid:7 * mid + 3] = 0.003 * n1 + 0.004 * n2 + 0.2 * AXIS  # moved off the reference and along t
    load = _load(model, T0 + DUR / 2, y)[7 * mid:7 * mid + 3]
    uu, vv = u + 0.003, v + 0.004
    rho = np.sqrt(uu**2 + vv**2 + 1e-6)
    sgn = 1.0 if sense == "forward" else -1.0
    np.testing.assert_allclose(load, sgn * F_PEAK * (-vv * n1 + uu * n2) / rho, rtol=1e-12, atol=1e-9)
    # with the spin (right-handed about t): the forward kick turns the offset toward t x offset
    off = uu * n1 + vv * n2
    assert sgn * np.cross(off, load) @ AXIS > 0


def test_tangential_kick_band_jacobian_matches_central_differences():
    model, n1, n2 = _free_collar("backward", offset=(0.01, 0.004))
    rng = np.random.default_rng(3)
    y = 1e-3 * rng.standard_normal(model.neq)
    yp = rng.standard_normal(model.neq)
    cj, t = 1.7e2, T0 + 0.3 * DUR

    def jac_pair(on):
        keep = model.excitation
        if not on:
            model.excitation = None
        J, fd = band_and_central_differences(model, t, y, yp, cj, h_rel=1e-7)
        model.excitation = keep
        return J, fd

    J1, fd1 = jac_pair(True)
    J0, fd0 = jac_pair(False)
    dj, dfd = J1 - J0, fd1 - fd0
    assert np.abs(dfd).max() > 1.0e3  # F / rho ~ 1e5 N/m: the tangent turns with the offset
    assert np.abs(dj - dfd).max() <= 1e-5 * np.abs(dfd).max()


def test_free_collar_gains_the_pulse_impulse_as_momentum_in_the_kick_direction():
    angle = 0.9
    model, n1, n2 = _free_collar("angle", angle)
    y0 = np.zeros(model.neq)
    assert np.abs(_momentum(model, y0)).max() == 0.0
    solver = ResidualBDF(model.residual, y0, model.consistent_yp(0.0, y0), lband=model.lband, uband=model.uband,
                         jacfn=model.jacobian, rtol=1e-8, atol=np.full(model.neq, 1e-12), max_order=2)
    P_before = None
    for t in np.arange(0.0, T0 + DUR + 0.05 + 1e-9, 0.005)[1:]:
        solver.advance_to(t)
        if t <= T0 and P_before is None:
            assert np.abs(_momentum(model, solver.y)).max() < 1e-9  # nothing before the pulse
        if abs(t - T0) < 1e-9:
            P_before = _momentum(model, solver.y)
    P = _momentum(model, solver.y)
    d = -np.cos(angle) * n1 - np.sin(angle) * n2
    J = F_PEAK * DUR / 2
    np.testing.assert_allclose(P, J * d, rtol=0, atol=1e-4 * J)
    total = RHO * A * LENGTH  # the collar's centre of mass moves at J / m
    assert P @ d / total == pytest.approx(J / total, rel=1e-4)


def test_scene_keys_give_kick_rows_and_reject_bad_values():
    from types import SimpleNamespace

    from drill_twin.errors import ConfigError
    from drill_twin.models.ancf_excitation import excitation_from_scene
    from drill_twin.scene import scene_from_dict
    from drill_twin.scene.input_gate import load_yaml_file

    raw = load_yaml_file("config/scenes/paper_case2_directional.yaml")
    raw["excitation"] = {"law": "lateral_kick", "md": ["915 m", "930 m"], "force": "5 kN", "start": "2 s",
                         "duration": "100 ms", "direction": "backward"}
    sec = scene_from_dict(raw, source="test").section("excitation")
    assert sec.force_n == pytest.approx((5e3,)) and sec.duration_s == pytest.approx((0.1,))
    assert sec.start_s == pytest.approx((2.0,)) and sec.direction == "backward"
    node_md = np.arange(0.0, 1001.0, 5.0)
    axis_md = np.array([0.0, 500.0, 1000.0])
    pts = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 500.0], [500 * np.sin(1.0), 0.0, 500 + 500 * np.cos(1.0)]])
    dirs = np.array([[0.0, 0.0, 1.0], [np.sin(1.0), 0.0, np.cos(1.0)]])
    sc = scene_from_dict(raw, source="test")
    xyz = pts[1] + (node_md[:, None] - 500.0) * dirs[1]  # the nodes on the axis below 500 m ...
    n1_expect = np.array([0.0, 0.0, 1.0]) - np.cos(1.0) * dirs[1]
    n1_expect /= np.linalg.norm(n1_expect)
    xyz = xyz + 0.02 * n1_expect  # ... shifted 20 mm to the low side
    ex = excitation_from_scene(sc, node_md, pts, dirs, axis_md, node_xyz=xyz)
    assert ex.law == "lateral_kick"
    np.testing.assert_allclose(ex.node_md_m, [915.0, 930.0])
    np.testing.assert_allclose(ex.impulse_ns(), [250.0, 250.0])
    np.testing.assert_allclose(ex.ex[:, LX.KX_U0], 0.02, atol=1e-9)
    np.testing.assert_allclose(ex.ex[:, LX.KX_V0], 0.0, atol=1e-9)
    assert np.all(ex.ex[:, LX.KX_DIR] == -1.0) and np.all(ex.ex[:, LX.KX_MODE] == LX.KICK_MODES["tangential"])

    def bad(**kw):
        s = SimpleNamespace(law="lateral_kick", md_m=(950.0,), force_n=(1e3,), start_s=(1.0,), duration_s=(0.1,),
                            direction="angle", angle_rad=(0.0,))
        for k, v in kw.items():
            setattr(s, k, v)
        with pytest.raises(ConfigError) as exc:
            excitation_from_scene(SimpleNamespace(section=lambda name: s), node_md, pts, dirs, axis_md)
        assert "\n" not in str(exc.value)
        return str(exc.value)

    assert "excitation.force" in bad(force_n=(0.0,))
    assert "excitation.duration" in bad(duration_s=(0.0,))
    assert "excitation.start" in bad(start_s=(-1.0,))
    assert "excitation.force" in bad(md_m=(920.0, 930.0, 940.0), force_n=(1.0, 2.0))
    assert "at least one kick" in bad(md_m=())
    for key, val in (("direction", "sideways"), ("duration", "-1 s")):
        r = dict(raw["excitation"], **{key: val})
        with pytest.raises(ConfigError):
            scene_from_dict(dict(raw, excitation=r), source="test")


def test_kick_on_the_whole_rung_pushes_tangentially_to_the_hole_frame_offset_and_its_jacobian_matches():
    """On an AncfRung from a scene (a 600 m string in a 30 deg hole): at the peak of the pulse the load on each
    kicked node is F (-v n1 + u n2) / rho backward, with (u, v) the node's offset from the hole axis computed
    independently by drill_twin.physics.hole_frame (the lateral outputs' frame), and the rung's band Jacobian
    (kick entries) matches central differences of its residual."""
    from drill_twin.models.ancf_rung import AncfRung
    from drill_twin.physics.hole_frame import lateral_coordinates
    from drill_twin.scene import scene_from_dict
    from drill_twin.scene.input_gate import load_yaml_file

    raw = load_yaml_file("config/scenes/stick_slip_vertical_5000m.yaml")
    raw["well"] = {"profile": "build_and_hold", "kickoff_md": "100 m", "build_rate": "6 deg/30m",
                   "max_inclination": "30 deg", "azimuth": "40 deg", "total_md": "600 m", "station_interval": "10 m"}
    raw["hole"] = [{"type": "open", "top": "0 m", "bottom": "600 m", "diameter": "8.5 in", "friction": 0.25}]
    raw["model"].update({"segment_length": "100 m", "bha_segment_length": "60 m", "initial_rotation": True})
    raw["excitation"] = {"law": "lateral_kick", "md": ["480 m", "540 m"], "force": "3 kN", "start": "0.05 s",
                         "duration": "0.1 s", "direction": "backward"}
    m = AncfRung.from_scene(scene_from_dict(raw, source="test"))
    assert m.excitation.law == "lateral_kick"
    nodes = m.excitation.ex[:, LX.KX_NODE].astype(int)
    rng = np.random.default_rng(5)
    y = m.initial_state()
    o = m.off
    y[o:o + 2 * m.nb:2] += 2e-3 * rng.standard_normal(m.nb)  # off the static state, a few mm
    yp = np.zeros(m.neq)
    t = 0.1  # the pulse's peak

    def res(tt, yy, pp, on=True):
        r = np.empty(m.neq)
        keep = m.excitation
        if not on:
            m.excitation = None
        m.residual(tt, yy, pp, r)
        m.excitation = keep
        return r

    load = -(res(t, y, yp) - res(t, y, yp, False))
    q = m.beam.q_ref + y[o:o + 2 * m.nb:2]
    x = np.ascontiguousarray(q.reshape(-1, 7)[nodes, :3])
    out = np.empty((nodes.size, 4))
    seg = np.zeros(nodes.size, dtype=np.int64)
    lateral_coordinates(x, m.hole.pts, m.hole.dirs, m.hole.lens, seg, 10 ** 6, np.array([0.0, 0.0, 1.0]),
                        np.array([1.0, 0.0, 0.0]), out)
    for p, i in enumerate(nodes):
        u, v = out[p, 0], out[p, 1]
        n1, n2 = m.excitation.ex[p, LX.KX_N1:LX.KX_N1 + 3], m.excitation.ex[p, LX.KX_N2:LX.KX_N2 + 3]
        expect = -3e3 * (-v * n1 + u * n2) / np.sqrt(u * u + v * v + 1e-6)
        got = load[o + 2 * 7 * i + 1:o + 2 * 7 * i + 6:2]
        np.testing.assert_allclose(got, expect, rtol=2e-3, atol=2e-3 * 3e3)  # hole polyline vs per-node frame
    mask = np.ones(m.neq, bool)
    mask[o + 1:o + 2 * m.nb:2] = False
    assert np.abs(load[mask]).max() == 0.0  # only force rows
    assert np.abs(res(0.02, y, yp) - res(0.02, y, yp, False)).max() == 0.0  # before the pulse
    # band Jacobian of the kick terms against central differences, over the kicked nodes' position columns
    cj = 250.0

    def band(on):
        keep = m.excitation
        if not on:
            m.excitation = None
        ab = np.zeros((m.lband + m.uband + 1, m.neq), order="F")
        m.residual_band_jacobian(t, y, yp, cj, ab)
        m.excitation = keep
        return ab

    d_ab = band(True) - band(False)
    U = m.uband
    worst, scale = 0.0, 0.0
    for i in nodes:
        for k in range(3):
            j = o + 2 * (7 * i + k)
            h = 1e-7
            yy1, yy2 = y.copy(), y.copy()
            yy1[j] += h
            yy2[j] -= h
            col = ((res(t, yy1, yp) - res(t, yy1, yp, False)) - (res(t, yy2, yp) - res(t, yy2, yp, False))) / (2 * h)
            lo, hi = max(0, j - U), min(m.neq, j + m.lband + 1)
            assert np.abs(np.delete(col, np.arange(lo, hi))).max(initial=0.0) == 0.0
            worst = max(worst, float(np.abs(d_ab[U + lo - j:U + hi - j, j] - col[lo:hi]).max()))
            scale = max(scale, float(np.abs(col).max()))
    assert scale > 1e4  # F / rho with rho a few mm: the tangent turns fast with the offset
    assert worst <= 1e-5 * scale
