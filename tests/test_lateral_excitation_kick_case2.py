"""The paper's case 2 with a lateral kick (config/scenes/paper_case2_kicked*.yaml, law lateral_kick): is backward
whirl of the collars an attractor? Held against closed forms of a collar rolling without slip on the wall of its
hole (docs/PAPER_CASES.md, case 2):
- rolling without slip: whirl rate W = -(R - rho) / rho Omega about the hole axis, rho the pipe centre's orbit
  radius (the radial clearance c = R - r plus the contact penetration), i.e. about -r / c = -3.25 here;
- friction can carry the rolling collar over the high side only if mu N >= w_lat sin(phi) all round the orbit,
  N = m_eff c W^2 + w_lat cos(phi): Omega >= Omega_min = (c / r) sqrt(w_lat sqrt(1 + mu^2) / (mu m_eff c))
  (w_lat the collar's buoyed lateral weight per metre, m_eff its mass per metre with the mud inside and the
  added mass), about 83 rpm in this 60 deg hole with mu = 0.3;
- so at 120 rpm the kicked collars whirl backward, rolling, and keep whirling; at the paper's 60 rpm (below
  Omega_min) they whirl backward for about a second and fall back to the low side.
"""
import numpy as np
import pytest

from drill_twin.physics.whirl import whirl_indicators

IN = 0.0254
R_HOLE, R_COLLAR, R_BORE = 8.5 * IN / 2, 6.5 * IN / 2, 2.8125 * IN / 2
C = R_HOLE - R_COLLAR
KICKED = "config/scenes/paper_case2_kicked.yaml"
KICKED_120 = "config/scenes/paper_case2_kicked_120rpm.yaml"


def omega_min_rad_s(scene):
    """Omega_min of the module docstring from the scene's mud, steel, friction and inclination."""
    rho_m = scene.fluid.density_kg_m3
    rho_s = 7850.0
    ca = scene.fluid.added_mass_coefficient
    mu = 0.3  # the open hole's friction (checked below)
    a_o, a_i = np.pi * R_COLLAR**2, np.pi * R_BORE**2
    a_s = a_o - a_i
    w_lat = (rho_s - rho_m) * a_s * 9.80665 * np.sin(np.radians(60.0))
    m_eff = rho_s * a_s + rho_m * a_i + ca * rho_m * a_o
    return C / R_COLLAR * np.sqrt(w_lat * np.sqrt(1 + mu**2) / (mu * m_eff * C))


def _run(path, t_end, t_from):
    from drill_twin.scene import load_scene
    from drill_twin.twin import Twin

    scene = load_scene(path)
    assert [h.friction for h in scene.hole if h.bottom_md_m > 900.0] == [0.3]
    tw = Twin.from_scene(scene)
    m = tw.model
    rec = []
    while tw.t < t_end - 1e-9:
        tw.advance()
        if tw.t >= t_from - 1e-9:
            u, v, spin = m.orbit(tw.y)
            rec.append((tw.t, *u, *v, *spin))
    a = np.array(rec)
    k = len(scene.section("outputs").orbit_md_m)
    return scene, a[:, 0], a[:, 1:1 + k], a[:, 1 + k:1 + 2 * k], a[:, 1 + 2 * k:]


@pytest.mark.slow
def test_kicked_collars_keep_rolling_in_backward_whirl_above_the_friction_threshold_and_fall_back_below():
    scene, t, U, V, S = _run(KICKED_120, 7.0, 5.0)  # kick at 2 s; 3-5 s after it
    w_min = omega_min_rad_s(scene)
    assert 60 * np.pi / 30 < w_min < 120 * np.pi / 30  # 83 rpm: between the two scenes' speeds
    for k in (1, 2):  # MD 919 and 930 m: on the collars
        spin = S[:, k].mean()
        assert spin > w_min
        wi = whirl_indicators(t, U[:, k], V[:, k], C, spin)
        rho = np.sqrt(np.mean(U[:, k] ** 2 + V[:, k] ** 2))
        assert wi.direction == "backward" and wi.coherence > 0.9
        assert wi.eccentricity == pytest.approx(1.0, abs=0.1)  # on the wall all round
        assert wi.whirl_ratio == pytest.approx(-R_COLLAR / C, rel=0.10)
        # rolling on the penetrated wall (rho about 1.04 c); the regularised friction needs some slip to act
        assert wi.whirl_ratio == pytest.approx(-(R_HOLE - rho) / rho, rel=0.05)

    scene, t, U, V, S = _run(KICKED, 5.0, 2.0)  # the paper's 60 rpm
    early, late = t <= 3.0, t >= 4.5
    for k in (1, 2):
        wi = whirl_indicators(t[early], U[early, k], V[early, k], C, S[early, k].mean())
        assert wi.direction == "backward" and wi.coherence > 0.9  # the kick sets them whirling ...
        wi = whirl_indicators(t[late], U[late, k], V[late, k], C, S[late, k].mean())
        assert wi.direction == "none"  # ... and they fall back to the low side,
        ang = np.degrees(np.arctan2(V[late, k], U[late, k]))
        assert np.all(np.abs(ang) < 45.0)  # rocking about the friction angle there (atan 0.3 = 17 deg)
