"""Bit friction laws by name: the table is dispatched, the paper's eq. 19 is unchanged, and the karnopp law
really sticks: a torsional pendulum (bit inertia on a shaft whose top turns slowly) holds while the wound-up
torque is below the static limit, breaks away at it, and slides at the kinetic torque, against the closed
form of the spring-mass stick-slip oscillator."""
import numpy as np
import pytest

from drill_twin.errors import ConfigError
from drill_twin.models.axial_torsional import AxialTorsionalModel, InitialCondition, default_prm
from drill_twin.physics import axial_torsional as K
from drill_twin.physics import friction_laws as FL
from drill_twin.physics.hoist import MODE_KINEMATIC as HOIST_KIN
from drill_twin.physics.top_drive import MODE_KINEMATIC as TD_KIN


def test_slots_agree_with_the_kernel_and_every_law_is_dispatched():
    assert (FL.P_R_BIT, FL.P_MU_D, FL.P_W_REF, FL.P_A1, FL.P_A2) == (K.P_R_BIT, K.P_MU_D, K.P_W_REF, K.P_A1, K.P_A2)
    assert K.P_COLS >= FL.N_SLOTS
    p = default_prm()
    p[K.P_MU_S], p[K.P_MU_K], p[K.P_W_STRIBECK], p[K.P_W_STICK], p[K.P_TAU_STICK] = 0.3, 0.1, 0.5, 0.01, 1e-3
    p[FL.P_DWELL_GAIN], p[FL.P_DWELL_TIME], p[FL.P_DWELL_SLIP] = 0.02, 0.01, 1e-3
    p[FL.P_BRISTLE_K], p[FL.P_BRISTLE_C], p[FL.P_VISCOUS] = 50.0, 0.1, 3.0
    p[FL.P_DAMPING_SPEED] = 0.5
    p[FL.P_RATE_A], p[FL.P_CREEP_V] = 0.01, 0.1
    for name, row in FL.BIT_FRICTION_LAWS.items():
        p[K.P_BIT_LAW] = FL.law_code(name)
        assert FL.law_state(p) == row.state
        assert FL.law_states(p) == tuple(s for s in (row.state, row.state2) if s)
        for w, t_app, z in ((0.0, 50.0, 0.0), (0.003, -20.0, 0.3), (2.0, 10.0, 1e-3), (-1.0, 0.0, 2.0)):
            z2 = 0.7 * z
            if row.state2:  # two states: (torque, dz/dt, dz2/dt)
                ref = row.law.py_func(1e4, w, t_app, 2.0, p, z, z2)
                assert FL.bit_friction_states_call(1e4, w, t_app, 2.0, p, z, z2) == ref
                assert FL.bit_friction_state_call(1e4, w, t_app, 2.0, p, z) == row.law.py_func(1e4, w, t_app, 2.0, p, z, 0.0)[:2]
                continue
            ref = row.law.py_func(1e4, w, t_app, 2.0, p, z)
            assert FL.bit_friction_state_call(1e4, w, t_app, 2.0, p, z) == ref
            assert FL.bit_friction_states_call(1e4, w, t_app, 2.0, p, z, z2) == ref + (0.0,)
            assert FL.bit_friction_call(1e4, w, t_app, 2.0, p, z) == ref[0]
            if not row.state:
                assert ref[1] == 0.0, name
    with pytest.raises(KeyError, match="known: eq19, karnopp"):
        FL.law_code("elastoplastic")


def test_eq19_is_the_paper_formula():
    p = default_prm()
    p[K.P_BIT_LAW] = FL.law_code("eq19")
    r, mu, a1, a2, wr = p[K.P_R_BIT], p[K.P_MU_D], p[K.P_A1], p[K.P_A2], p[K.P_W_REF]
    for w in (0.0, 0.3, 1.0, 6.0):
        x = w / wr
        assert FL.bit_friction_call(1e5, w, 123.0, 1.0, p) == pytest.approx(
            1e5 * r * mu * (np.tanh(x) + a1 * x / (1 + a2 * x * x)), rel=1e-14)


def test_unknown_law_is_a_config_error():
    import yaml

    from drill_twin.scene import scene_from_dict
    from drill_twin.twin import Twin
    from tests.test_twin_core import SCENES

    raw = yaml.safe_load((SCENES / "ritto_testrig.yaml").read_text())
    raw["bit_rock"]["friction_law"] = "elastoplastic"
    with pytest.raises(ConfigError, match="bit_rock.friction_law.*known: eq19, karnopp"):
        Twin.from_scene(scene_from_dict(raw))


# torsional pendulum: shaft stiffness k, bit inertia J, WOB W on radius r, top turning at OMEGA
K_T, J_BIT, WOB, R_B, MU_S, MU_K = 400.0, 2.0, 1.0e4, 0.1, 0.3, 0.1
OMEGA = 0.2  # rad/s at the top


def pendulum(w_stribeck=1e-3, law="karnopp", omega=OMEGA, dwell=(0.0, 0.01, 1e-3), bristle=(100.0, 0.0, 0.0),
             w_stick=0.005, rate=(0.01, 0.1), mu=(MU_S, MU_K)):
    from drill_twin.twin import Twin
    from drill_twin.twin.twin import Setpoints

    nodes = np.zeros((2, K.N_COLS))
    nodes[:, K.N_M] = 10.0
    p = default_prm()
    nodes[0, K.N_J] = 1.0 + p[K.P_J_TD]
    nodes[1, K.N_J] = J_BIT
    nodes[:, K.N_R] = 0.05
    elems = np.zeros((1, K.E_COLS))
    elems[0, K.E_KA] = 1e8
    elems[0, K.E_KT] = K_T
    elems[0, K.E_L] = 1.0
    p[K.P_HOIST_MODE] = HOIST_KIN
    p[K.P_TD_MODE] = TD_KIN
    p[K.P_TAU_KIN] = 1e-3
    p[K.P_K_ROP] = 0.0
    p[K.P_R_BIT] = R_B
    p[K.P_BIT_LAW] = FL.law_code(law)
    p[K.P_MU_S], p[K.P_MU_K], p[K.P_W_STRIBECK] = mu[0], mu[1], w_stribeck
    p[FL.P_DWELL_GAIN], p[FL.P_DWELL_TIME], p[FL.P_DWELL_SLIP] = dwell
    p[FL.P_RATE_A], p[FL.P_CREEP_V] = rate
    p[FL.P_BRISTLE_K], p[FL.P_BRISTLE_C], p[FL.P_VISCOUS] = bristle
    p[K.P_W_STICK], p[K.P_TAU_STICK] = w_stick, 1e-3
    m = AxialTorsionalModel(nodes, elems, p, np.array([0.0, 1.0]), initial=InitialCondition(wob_n=WOB))
    return Twin(m, rtol=1e-7, atol=1e-9, frame_s=0.005,
                initial_setpoints=Setpoints(hook_velocity_m_s=0.0, surface_rpm=omega * 30 / np.pi))


@pytest.mark.slow
def test_pendulum_holds_below_static_limit_breaks_away_at_it_slides_at_kinetic():
    """Closed forms: stuck, the bit torque is the shaft's k Omega t (the top turned Omega t); breakaway at
    t_b = T_s / (k Omega); sliding at T_k the bit is a free oscillator about the kinetic twist, so its
    speed peaks at Omega + (T_s - T_k) / sqrt(k J) after a quarter period pi/2 sqrt(J/k) and it sticks
    again with the torque 2 T_k - T_s (undamped)."""
    twin = pendulum()
    t_s, t_k = WOB * R_B * MU_S, WOB * R_B * MU_K
    t_b = t_s / (K_T * OMEGA)  # 3.75 s
    rec = twin.run(t_b + 1.5)
    t, w, tq = rec["t_s"], rec["bit_rpm"] * np.pi / 30, rec["bit_torque_nm"]
    held = (t > 0.05) & (t < 0.97 * t_b)
    # at rest, not creeping (eq. 19 would creep at T / slope): exactly while the softplus corner of the
    # clip (0.2 % of T_s wide) is 30 widths away; closer, within the corner's deficit (the law's tolerance)
    assert np.max(np.abs(w[held & (t < 0.93 * t_b)])) < 1e-9
    assert np.max(np.abs(w[held])) < 1e-6
    # the kinematic top follows Omega with the 1 ms tracking lag: it has turned Omega (t - 1 ms)
    np.testing.assert_allclose(tq[held], K_T * OMEGA * (t[held] - 1e-3), rtol=2e-3, atol=1e-3)
    moving = np.flatnonzero(w > 0.05)
    assert t[moving[0]] == pytest.approx(t_b, rel=0.01)  # breaks away at the static limit
    wn = np.sqrt(K_T / J_BIT)
    w_peak = OMEGA + (t_s - t_k) / np.sqrt(K_T * J_BIT)
    slip = (t > t[moving[0]]) & (t < t[moving[0]] + np.pi / wn * 0.9)
    assert w[slip].max() == pytest.approx(w_peak, rel=0.02)
    fast = slip & (w > 0.1)
    np.testing.assert_allclose(tq[fast], t_k, rtol=0.01)  # slides at the kinetic torque
    again = (t > t[moving[0]] + 1.2 * np.pi / wn)
    assert np.max(np.abs(w[again])) < 1e-4  # stuck again
    assert np.median(tq[again][:20]) == pytest.approx(2 * t_k - t_s + K_T * OMEGA * 0.0, abs=0.05 * t_s)


# karnopp_dwell: the static limit ages with the time at rest, mu_s + A ln(1 + theta / t0) (Dieterich 1972)
DWELL = (0.05, 0.01, 1e-3)  # A, t0 (s), D_c (rad)


def _limit(theta):
    a, t0, _dc = DWELL
    return WOB * R_B * (MU_S + a * np.log1p(theta / t0))


def test_dwell_law_at_rest_holds_up_to_the_aged_limit_and_ages_at_unit_rate():
    p = default_prm()
    p[K.P_BIT_LAW] = FL.law_code("karnopp_dwell")
    p[K.P_R_BIT], p[K.P_MU_S], p[K.P_MU_K], p[K.P_W_STRIBECK], p[K.P_W_STICK], p[K.P_TAU_STICK] = (
        R_B, MU_S, MU_K, 1e-3, 0.005, 1e-3)
    p[FL.P_DWELL_GAIN], p[FL.P_DWELL_TIME], p[FL.P_DWELL_SLIP] = DWELL
    law = FL.bit_friction_state_call
    for theta in (0.0, 0.05, 1.0, 30.0):
        below = 0.9 * _limit(theta)
        tq, dz = law(WOB, 0.0, below, J_BIT, p, theta)
        assert tq == pytest.approx(below, rel=1e-12) and dz == 1.0  # held; the age grows as the dwell time
        assert law(WOB, 0.0, 10 * _limit(theta), J_BIT, p, theta)[0] == pytest.approx(_limit(theta), rel=1e-12)
        assert law(WOB, 0.0, -10 * _limit(theta), J_BIT, p, theta)[0] == pytest.approx(-_limit(theta), rel=1e-12)
    # sliding: kinetic torque, the age relaxes to D_c / |w| (the steady state of dtheta/dt = 1 - |w| theta / D_c)
    w = 3.0
    tq, dz = law(WOB, w, 0.0, J_BIT, p, DWELL[2] / w)
    assert tq == pytest.approx(WOB * R_B * MU_K, rel=1e-9) and abs(dz) < 1e-9
    assert law(WOB, w, 0.0, J_BIT, p, 1.0)[1] == pytest.approx(1.0 - w * 1.0 / DWELL[2], rel=1e-9)
    # no ageing (A = 0): the karnopp law itself
    p[FL.P_DWELL_GAIN] = 0.0
    for w, t_app, z in ((0.0, 400.0, 5.0), (0.004, -250.0, 0.1), (0.5, 0.0, 2e-3)):
        q = p.copy()
        q[K.P_BIT_LAW] = FL.law_code("karnopp")
        assert law(WOB, w, t_app, J_BIT, p, z)[0] == FL.bit_friction_call(WOB, w, t_app, J_BIT, q)


# karnopp_rising: the static limit rises with the time at rest and saturates, mu_s + dmu theta / (theta + gamma)
# (Armstrong-Helouvry, Dupont & Canudas de Wit 1994, rising static friction)
RISE = (0.2, 0.5, 1e-3)  # dmu, gamma (s), D_c (rad)


def _rising_limit(theta):
    dmu, gamma, _dc = RISE
    return WOB * R_B * (MU_S + dmu * theta / (theta + gamma))


def test_rising_law_holds_up_to_the_risen_limit_and_slides_from_it():
    """At rest: held up to W r (mu_s + dmu theta / (theta + gamma)), saturating at mu_s + dmu; sliding on the
    Stribeck curve whose top is that risen level (closed form), the age relaxing to D_c / |w|; dmu = 0 is
    karnopp."""
    dmu, gamma, dc = RISE
    w_s = 0.5
    p = default_prm()
    p[K.P_BIT_LAW] = FL.law_code("karnopp_rising")
    p[K.P_R_BIT], p[K.P_MU_S], p[K.P_MU_K], p[K.P_W_STRIBECK], p[K.P_W_STICK], p[K.P_TAU_STICK] = (
        R_B, MU_S, MU_K, w_s, 0.005, 1e-3)
    p[FL.P_DWELL_GAIN], p[FL.P_DWELL_TIME], p[FL.P_DWELL_SLIP] = RISE
    law = FL.bit_friction_state_call
    for theta in (0.0, 0.05, 0.5, 30.0):
        below = 0.9 * _rising_limit(theta)
        tq, dz = law(WOB, 0.0, below, J_BIT, p, theta)
        assert tq == pytest.approx(below, rel=1e-12) and dz == 1.0  # held; the age grows as the dwell time
        assert law(WOB, 0.0, 10 * _rising_limit(theta), J_BIT, p, theta)[0] == pytest.approx(_rising_limit(theta), rel=1e-12)
        assert law(WOB, 0.0, -10 * _rising_limit(theta), J_BIT, p, theta)[0] == pytest.approx(-_rising_limit(theta), rel=1e-12)
    # half the rise at theta = gamma; saturated, never above mu_s + dmu
    assert law(WOB, 0.0, 1e4, J_BIT, p, gamma)[0] == pytest.approx(WOB * R_B * (MU_S + 0.5 * dmu), rel=1e-12)
    assert law(WOB, 0.0, 1e4, J_BIT, p, 1e9)[0] == pytest.approx(WOB * R_B * (MU_S + dmu), rel=1e-8)
    # sliding (outside the stick band): W r (mu_k + (mu_static(theta) - mu_k) exp(-|w| / w_s))
    for w, theta in ((0.3, 2.0), (-0.3, 0.01), (3.0, dc / 3.0)):
        mu_top = MU_S + dmu * theta / (theta + gamma)
        g = WOB * R_B * (MU_K + (mu_top - MU_K) * np.exp(-abs(w) / w_s)) * w / np.sqrt(w * w + (0.01 * 0.005) ** 2)
        tq, dz = law(WOB, w, 0.0, J_BIT, p, theta)
        assert tq == pytest.approx(g, rel=1e-9)
        assert dz == pytest.approx(1.0 - abs(w) * theta / dc, rel=1e-6, abs=1e-9)
    # no rise (dmu = 0): the karnopp law itself
    p[FL.P_DWELL_GAIN] = 0.0
    for w, t_app, z in ((0.0, 400.0, 5.0), (0.004, -250.0, 0.1), (0.5, 0.0, 2e-3)):
        q = p.copy()
        q[K.P_BIT_LAW] = FL.law_code("karnopp")
        assert law(WOB, w, t_app, J_BIT, p, z)[0] == FL.bit_friction_call(WOB, w, t_app, J_BIT, q)


@pytest.mark.slow
@pytest.mark.parametrize("law, omega", [("karnopp_dwell", 2.0), ("karnopp_dwell", 0.5), ("karnopp_rising", 2.0)])
def test_dwell_pendulum_breaks_away_at_the_aged_limit_and_slides_at_kinetic(law, omega):
    """Top turning at omega from rest: stuck, the bit holds k omega (t - 1 ms) while its age theta = t grows;
    it breaks away at t_b where k omega (t_b - 1 ms) = the aged limit: W r (mu_s + A ln(1 + t_b / t0))
    (karnopp_dwell; the slower top reaches it after a longer dwell, at a higher torque: 584 against 512 N m,
    karnopp's 300) or W r (mu_s + dmu t_b / (t_b + gamma)) (karnopp_rising: 399 N m after 0.50 s)."""
    from scipy.optimize import brentq

    limit = _limit if law == "karnopp_dwell" else _rising_limit
    twin = pendulum(law=law, omega=omega, dwell=DWELL if law == "karnopp_dwell" else RISE)
    model = twin.model
    assert model.lband == model.uband == K.LBAND + 1 and "bit_contact_age" in model.OFFSETS
    t_b = brentq(lambda t: K_T * omega * (t - 1e-3) - limit(t), 1e-3, 100.0)
    rec = twin.run(t_b + 0.4)
    t, w, tq = rec["t_s"], rec["bit_rpm"] * np.pi / 30, rec["bit_torque_nm"]
    held = (t > 0.05) & (t < 0.93 * t_b)
    assert np.max(np.abs(w[held])) < 1e-8  # at rest, not creeping
    np.testing.assert_allclose(tq[held], K_T * omega * (t[held] - 1e-3), rtol=2e-3, atol=1e-3)
    moving = np.flatnonzero(w > 0.05)
    assert t[moving[0]] == pytest.approx(t_b, rel=0.01)
    assert tq.max() == pytest.approx(limit(t_b), rel=0.01)  # break-away torque after the dwell t_b
    wn = np.sqrt(K_T / J_BIT)
    slip = (t > t[moving[0]]) & (t < t[moving[0]] + np.pi / wn * 0.9)
    fast = slip & (w > 0.1)
    assert fast.sum() > 10
    np.testing.assert_allclose(tq[fast], WOB * R_B * MU_K, rtol=0.01)  # slides at the kinetic torque
    # the slip made the contact forget its age (theta ~ D_c / |w| while sliding): now it is younger than the
    # time since the break-away, not t_b + 0.4 s old
    age = twin.y[model.OFFSETS["bit_contact_age"]]
    assert 0.0 < age < t[-1] - t[moving[0]]


def test_a_rung_without_the_law_state_refuses_the_dwell_law():
    """The ANCF rung does not carry a bit friction law's own state: karnopp_dwell is a ConfigError there,
    not a silent karnopp with a fresh contact."""
    from drill_twin.models.ancf_rung import AncfRung
    from drill_twin.scene import scene_from_dict
    from drill_twin.scene.input_gate import load_yaml_file

    raw = load_yaml_file("config/scenes/stick_slip_vertical_5000m.yaml")
    raw["well"]["total_md"] = "600 m"
    raw["hole"] = [{"type": "open", "top": "0 m", "bottom": "600 m", "diameter": "8.5 in", "friction": 0.25}]
    raw["bit_rock"]["friction_law"] = "karnopp_dwell"
    raw["model"].update({"segment_length": "100 m", "bha_segment_length": "60 m"})
    with pytest.raises(ConfigError, match="bit_rock.friction_law.*axial_torsional rung only"):
        AncfRung.from_scene(scene_from_dict(raw, source="test"))


# lugre: the LuGre bristle law (Canudas de Wit, Olsson, Astrom & Lischinsky 1995), normalised by the load
LUGRE = (1.0e3, 2.83, 0.0)  # sigma0 (1/rad), sigma1 (s/rad: critical damping 2 sqrt(sigma0 J / (W r))), sigma2
W_S_LUGRE, W_STICK_LUGRE = 0.01, 1e-6  # Stribeck speed; |w| smoothed over 0.01 x the stick band = 1e-8 rad/s


def _lugre_prm(sigma=LUGRE, w_s=0.5, w_stick=W_STICK_LUGRE):
    p = default_prm()
    p[K.P_BIT_LAW] = FL.law_code("lugre")
    p[K.P_R_BIT], p[K.P_MU_S], p[K.P_MU_K], p[K.P_W_STRIBECK], p[K.P_W_STICK] = R_B, MU_S, MU_K, w_s, w_stick
    p[FL.P_BRISTLE_K], p[FL.P_BRISTLE_C], p[FL.P_VISCOUS] = sigma
    return p


def test_lugre_slides_on_its_steady_state_curve_and_is_at_equilibrium_at_rest():
    """Steady sliding (dz/dt = 0, z = sign(w) g(w) / sigma0): TOB = W r g(w) sign(w) + sigma2 w, g = mu_k +
    (mu_s - mu_k) exp(-|w| / w_s) (the steady state of Canudas de Wit et al. 1995); at rest dz/dt = 0 for any z and
    TOB = W r sigma0 z (a static equilibrium that holds a wound-up string); the bristle deflection is pushed
    back towards g / sigma0 from either side."""
    sigma0, sigma1, sigma2 = 400.0, 0.5, 30.0
    w_s = 0.5
    p = _lugre_prm((sigma0, sigma1, sigma2), w_s=w_s)
    law = FL.bit_friction_state_call
    for w in (0.05, -0.3, 1.0, 6.0, -20.0):
        g = MU_K + (MU_S - MU_K) * np.exp(-abs(w) / w_s)
        z = np.sign(w) * g / sigma0
        tq, dz = law(WOB, w, 123.0, J_BIT, p, z)
        assert abs(dz) < 1e-9 * abs(w)
        assert tq == pytest.approx(WOB * R_B * g * np.sign(w) + sigma2 * w, rel=1e-9)
        assert law(WOB, w, 0.0, J_BIT, p, 1.5 * z)[1] * w < 0 < law(WOB, w, 0.0, J_BIT, p, 0.5 * z)[1] * w
    for z in (0.0, 1e-4, -2e-4, 0.9 * MU_S / sigma0):
        tq, dz = law(WOB, 0.0, 55.0, J_BIT, p, z)
        assert dz == 0.0 and tq == pytest.approx(WOB * R_B * sigma0 * z, rel=1e-14, abs=1e-12)
    # pre-sliding (|w| << w_s, g = mu_s): dz/dt = w (1 - sigma0 z / mu_s), TOB = W r (sigma0 z + sigma1 dz/dt)
    w, z = 1e-3, 0.5 * MU_S / sigma0
    g = MU_K + (MU_S - MU_K) * np.exp(-w / w_s)
    tq, dz = law(WOB, w, 0.0, J_BIT, p, z)
    assert dz == pytest.approx(w * (1 - sigma0 * z / g), rel=1e-9)  # |w| smoothed over 1e-8 rad/s
    assert tq == pytest.approx(WOB * R_B * (sigma0 * z + sigma1 * dz) + sigma2 * w, rel=1e-12)


def test_lugre_scene_keys_and_their_errors():
    import yaml

    from drill_twin.scene import scene_from_dict
    from drill_twin.twin import Twin
    from tests.test_twin_core import SCENES

    raw = yaml.safe_load((SCENES / "ritto_testrig.yaml").read_text())
    raw["bit_rock"].update({"friction_law": "lugre", "mu_s": 0.1, "mu_k": 0.02, "bristle_stiffness": "20 1/rad",
                            "bristle_damping": "0.05 s/rad", "viscous_friction": "0.001 N*m*s/rad"})
    twin = Twin.from_scene(scene_from_dict(raw))
    p, m = twin.model.prm, twin.model
    assert (p[FL.P_BRISTLE_K], p[FL.P_BRISTLE_C], p[FL.P_VISCOUS]) == pytest.approx((20.0, 0.05, 0.001))
    assert "bit_bristle_deflection" in m.OFFSETS and m.lband == K.LBAND + 1
    for key, val, match in (("mu_k", 0.0, "bit_rock.mu_k.*mu_k > 0"), ("mu_s", 0.01, "bit_rock.mu_s.*below"),
                            ("bristle_stiffness", "-1 1/rad", "bit_rock.bristle_stiffness"),
                            ("bristle_damping", "-1 s/rad", "bit_rock.bristle_damping")):
        bad = yaml.safe_load(yaml.safe_dump(raw))
        bad["bit_rock"][key] = val
        with pytest.raises(ConfigError, match=match):
            Twin.from_scene(scene_from_dict(bad))


def _lugre_creep_curve(sigma0):
    """Quasi-static creep of the pendulum below break-away (J dw/dt and sigma1 neglected): the torque is the
    bristle's, T = W r sigma0 z, dz/dt = w (1 - sigma0 z / g(w)) and dT/dt = k (Omega - w), so
        T(w) = W r g(w) (1 - k (Omega / w - 1) / (sigma0 W r)),   g(w) = mu_k + (mu_s - mu_k) exp(-w / w_s):
    the bit creeping at w holds T(w); T(w) has a maximum (the fold) where the creep runs away: the
    break-away torque T_b. Returns (T(w), w at the fold, T_b)."""
    from scipy.optimize import minimize_scalar

    wr = WOB * R_B

    def torque(w):
        return wr * (MU_K + (MU_S - MU_K) * np.exp(-w / W_S_LUGRE)) * (1 - K_T * (OMEGA / w - 1) / (sigma0 * wr))

    res = minimize_scalar(lambda x: -torque(np.exp(x)), bounds=(np.log(1e-9), np.log(W_S_LUGRE)), method="bounded",
                          options={"xatol": 1e-10})
    return torque, float(np.exp(res.x)), float(-res.fun)


@pytest.mark.slow
@pytest.mark.parametrize("sigma0, damping", [(1.0e3, 1.0), (1.0e5, 0.1)])
def test_lugre_pendulum_creeps_below_the_static_limit_breaks_away_near_it_slides_at_kinetic(sigma0, damping):
    """The torsional pendulum from rest with the lugre law (sigma1 = damping x the critical 2 sqrt(sigma0 J /
    (W r)); the stiff bristle gets 10 % of it: its sliding torque carries the solver's error on z times
    W r sigma1 sigma0 |w| / g, up to 1-2 % of T_k sample by sample here, 0 on average; less damping lets the
    solver ring the contact mode while creeping). Held
    below the static limit T_s = W r mu_s to the law's tolerance, the bristle creep: the bit creeps on the
    quasi-static curve T(w) of _lugre_creep_curve (w ~ k Omega / (sigma0 W r (1 - T / T_s)): 1.6e-4 rad/s at
    T_s / 2 with sigma0 = 1e3 /rad, 100 times less with 1e5) and breaks away at its fold T_b (with the
    Stribeck decay over 0.01 rad/s: 0.86 T_s for the soft bristle, which creeps at a speed the decay feels, and
    0.986 T_s for the stiff one: near the limit), at t_b = T_b / (k Omega); it then peaks at
    Omega + (T_b - T_k) / sqrt(k J) and slides at the kinetic torque T_k."""
    from scipy.integrate import cumulative_trapezoid
    from scipy.optimize import brentq

    sigma1 = damping * 2 * np.sqrt(sigma0 * J_BIT / (WOB * R_B))
    twin = pendulum(law="lugre", w_stribeck=W_S_LUGRE, bristle=(sigma0, sigma1, 0.0), w_stick=W_STICK_LUGRE)
    assert twin.model.lband == K.LBAND + 1 and "bit_bristle_deflection" in twin.model.OFFSETS
    t_s, t_k = WOB * R_B * MU_S, WOB * R_B * MU_K
    torque, w_fold, t_brk = _lugre_creep_curve(sigma0)
    assert 0.8 * t_s < t_brk < t_s
    t_b = t_brk / (K_T * OMEGA)
    rec = twin.run(t_b + 1.5)
    t, w, tq = rec["t_s"], rec["bit_rpm"] * np.pi / 30, rec["bit_torque_nm"]
    phi = cumulative_trapezoid(w, t, initial=0.0)
    moving = np.flatnonzero(w > 0.05)
    held = (t > 0.2) & (tq < 0.9 * t_brk) & (t < t[moving[0]])  # after the contact mode has rung down
    assert held.sum() > 500
    w_lo = 0.5 * K_T * OMEGA / (K_T + sigma0 * WOB * R_B)
    creep = np.array([brentq(lambda x: torque(x) - q, w_lo, w_fold) for q in tq[held]])
    np.testing.assert_allclose(w[held], creep, rtol=0.03)
    assert np.max(np.abs(w[held])) < 1e3 / sigma0 * 1e-3  # the bit is not rigidly held: it creeps, slowly
    # the shaft's torque: the top has turned Omega (t - 1 ms), the bit phi
    np.testing.assert_allclose(tq[held], K_T * (OMEGA * (t[held] - 1e-3) - phi[held]), rtol=2e-3, atol=0.05)
    # breaks away at the fold (reached w > 0.05 rad/s a few 10 ms after it: the run-away from the fold's w
    # ~1e-3 rad/s is not instantaneous), with the fold's torque
    assert t[moving[0]] == pytest.approx(t_b, rel=0.02) and t[moving[0]] > t_b
    assert tq.max() == pytest.approx(t_brk, rel=0.01)
    wn = np.sqrt(K_T / J_BIT)
    slip = (t > t[moving[0]]) & (t < t[moving[0]] + np.pi / wn * 0.9)
    assert w[slip].max() == pytest.approx(OMEGA + (t_brk - t_k) / np.sqrt(K_T * J_BIT), rel=0.02)
    fast = slip & (w > 1.0)
    assert fast.sum() > 10
    assert np.median(tq[fast]) == pytest.approx(t_k, rel=0.002)  # slides at the kinetic torque
    np.testing.assert_allclose(tq[fast], t_k, rtol=0.01 if sigma0 < 1e4 else 0.02)
    again = t > t[moving[0]] + 1.2 * np.pi / wn
    assert np.max(np.abs(w[again])) < 1e-3  # caught again: creeping, not sliding


# lugre_dwell: LuGre whose static level rises with the time at rest and saturates (Armstrong-Helouvry's rising
# static friction on the bristle law): mu_static(theta) = mu_s + dmu (1 - exp(-theta / tau))
RISE_LUGRE = (0.1, 0.5, 1e-3)  # dmu, tau (s), D_c (rad)


def _lugre_dwell_prm(sigma=LUGRE, w_s=0.5, w_stick=W_STICK_LUGRE, rise=RISE_LUGRE):
    p = _lugre_prm(sigma, w_s=w_s, w_stick=w_stick)
    p[K.P_BIT_LAW] = FL.law_code("lugre_dwell")
    p[FL.P_DWELL_GAIN], p[FL.P_DWELL_TIME], p[FL.P_DWELL_SLIP] = rise
    return p


def _aged_level(theta, rise=RISE_LUGRE):
    dmu, tau, _dc = rise
    return MU_S + dmu * (1.0 - np.exp(-theta / tau))


def test_lugre_dwell_ages_at_rest_slides_on_the_aged_curve_and_is_lugre_without_rise():
    """At rest: dz/dt = 0 for any z (TOB = W r sigma0 z, the static equilibrium) and the contact age grows as
    the dwell time (dtheta/dt = 1); the largest deflection a bristle reaches from rest, mu_static(theta) /
    sigma0, rises with the age: 63 % of dmu after tau, saturated at mu_s + dmu. Steady sliding (z = sign(w)
    g / sigma0): TOB = W r g(w, theta) sign(w) + sigma2 w with g = mu_k + (mu_static(theta) - mu_k)
    exp(-|w| / w_s), and theta relaxes as 1 - |w| theta / D_c. dmu = 0: the lugre law bit for bit (torque
    and dz/dt, any age). The speed-faded damping: sigma1 exp(-(w / w_d)^2)."""
    sigma0, sigma1, sigma2 = 400.0, 0.5, 30.0
    w_s = 0.5
    dmu, tau, dc = RISE_LUGRE
    p = _lugre_dwell_prm((sigma0, sigma1, sigma2), w_s=w_s)
    law = FL.bit_friction_states_call
    for theta in (0.0, 0.1, tau, 3.0, 1e6):
        for z in (0.0, 1e-4, -2e-4, 0.9 * _aged_level(theta) / sigma0):
            tq, dz, dth = law(WOB, 0.0, 55.0, J_BIT, p, z, theta)
            assert dz == 0.0 and dth == 1.0
            assert tq == pytest.approx(WOB * R_B * sigma0 * z, rel=1e-14, abs=1e-12)
    assert FL.lugre_dwell_level(tau, p) == pytest.approx(MU_S + dmu * (1 - np.exp(-1.0)), rel=1e-14)
    assert FL.lugre_dwell_level(1e6, p) == pytest.approx(MU_S + dmu, rel=1e-14)
    assert FL.lugre_dwell_level(0.0, p) == MU_S
    for w, theta in ((0.05, 2.0), (-0.3, 0.01), (1.0, dc / 1.0), (-20.0, 0.3)):
        g = MU_K + (_aged_level(theta) - MU_K) * np.exp(-abs(w) / w_s)
        z = np.sign(w) * g / sigma0
        tq, dz, dth = law(WOB, w, 0.0, J_BIT, p, z, theta)
        assert abs(dz) < 1e-9 * abs(w)
        assert tq == pytest.approx(WOB * R_B * g * np.sign(w) + sigma2 * w, rel=1e-9)
        assert dth == pytest.approx(1.0 - abs(w) * theta / dc, rel=1e-9)
    # no rise: lugre exactly
    q = _lugre_prm((sigma0, sigma1, sigma2), w_s=w_s)
    p[FL.P_DWELL_GAIN] = 0.0
    for w, z, theta in ((0.0, 3e-4, 0.0), (1e-3, 2e-4, 5.0), (-0.4, -1e-4, 0.02), (7.0, 5e-4, 1e3)):
        assert law(WOB, w, 0.0, J_BIT, p, z, theta)[:2] == FL.bit_friction_state_call(WOB, w, 0.0, J_BIT, q, z)
    # the bristle damping faded with the speed (both laws): sigma1 exp(-(w / w_d)^2)
    for pp in (p, q):
        pp[FL.P_DAMPING_SPEED] = 0.2
        for w, z in ((0.1, 1e-4), (-0.3, 2e-4), (0.0, 1e-4)):
            g = MU_K + (MU_S - MU_K) * np.exp(-abs(w) / w_s)
            dz = w - sigma0 * abs(w) * z / g
            tq = FL.bit_friction_state_call(WOB, w, 0.0, J_BIT, pp, z)[0]
            assert tq == pytest.approx(WOB * R_B * (sigma0 * z + sigma1 * np.exp(-(w / 0.2) ** 2) * dz) + sigma2 * w,
                                       rel=1e-9)


def test_lugre_dwell_scene_keys_and_the_model_layout():
    import yaml

    from drill_twin.scene import scene_from_dict
    from drill_twin.twin import Twin
    from tests.test_twin_core import SCENES

    raw = yaml.safe_load((SCENES / "ritto_testrig.yaml").read_text())
    raw["bit_rock"].update({"friction_law": "lugre_dwell", "mu_s": 0.1, "mu_k": 0.02, "bristle_stiffness": "20 1/rad",
                            "bristle_damping": "0.05 s/rad", "dwell_gain": 0.03, "dwell_time": "50 ms",
                            "dwell_slip": "2 mrad", "bristle_damping_velocity": "0.3 rad/s"})
    twin = Twin.from_scene(scene_from_dict(raw))
    p, m = twin.model.prm, twin.model
    assert (p[FL.P_DWELL_GAIN], p[FL.P_DWELL_TIME], p[FL.P_DWELL_SLIP], p[FL.P_DAMPING_SPEED]) == pytest.approx(
        (0.03, 0.05, 2e-3, 0.3))
    # both states by name, after the bit's unknowns, their indices in the kernel's slots; the band grows by two
    z, th = m.OFFSETS["bit_bristle_deflection"], m.OFFSETS["bit_contact_age"]
    assert (z, th) == (m.neq - 2, m.neq - 1) and (p[FL.P_BIT_STATE], p[FL.P_BIT_STATE2]) == (z, th)
    assert m.lband == m.uband == K.LBAND + 2
    for key, val, match in (("mu_k", 0.0, "bit_rock.mu_k.*lugre_dwell.*mu_k > 0"), ("mu_s", 0.01, "bit_rock.mu_s.*below"),
                            ("dwell_gain", -0.01, "bit_rock.dwell_gain"), ("dwell_time", "0 s", "bit_rock.dwell_time"),
                            ("dwell_slip", "-1 mrad", "bit_rock.dwell_slip"),
                            ("bristle_damping_velocity", "-1 rad/s", "bit_rock.bristle_damping_velocity")):
        bad = yaml.safe_load(yaml.safe_dump(raw))
        bad["bit_rock"][key] = val
        with pytest.raises(ConfigError, match=match):
            Twin.from_scene(scene_from_dict(bad))


def _lugre_dwell_fold(sigma0, theta, w_s):
    """The pendulum's quasi-static creep curve (_lugre_creep_curve) at contact age theta: T(w) = W r g(w, theta)
    (1 - k (Omega / w - 1) / (sigma0 W r)); returns (T(w), its fold torque)."""
    from scipy.optimize import minimize_scalar

    wr = WOB * R_B
    mu_top = _aged_level(theta)

    def torque(w):
        return wr * (MU_K + (mu_top - MU_K) * np.exp(-w / w_s)) * (1 - K_T * (OMEGA_RISE / w - 1) / (sigma0 * wr))

    res = minimize_scalar(lambda x: -torque(np.exp(x)), bounds=(np.log(1e-9), np.log(w_s)), method="bounded",
                          options={"xatol": 1e-10})
    return torque, float(-res.fun)


OMEGA_RISE = 1.0  # rad/s: the wound-up torque k Omega t reaches the un-aged limit after 0.75 s, the aged one later


@pytest.mark.slow
def test_lugre_dwell_pendulum_holds_above_the_unaged_limit_breaks_away_at_the_aged_one():
    """Torsional pendulum from rest, top at Omega = 1 rad/s, lugre_dwell with a stiff bristle (sigma0 1e5 /rad,
    10 % of critical damping), dmu 0.1, tau 0.5 s: stuck, the contact ages as the dwell time, so the bit creeps
    (|w| ~ 1e-5 rad/s) on the quasi-static curve of the aged level while the shaft winds past lugre's limit
    W r mu_s = 300 N m; it breaks away at t_b where k Omega t_b = the aged curve's fold T_b(t_b) (closed form:
    T_b(theta) the maximum over w of W r g(w, theta) (1 - k (Omega / w - 1) / (sigma0 W r)), 0.97 W r
    mu_static(theta) = 384 N m here: the Stribeck decay over 0.01 rad/s), within 1 % in torque and 2 % in time
    (371 N m after 0.93 s; un-aged lugre lets go at 291 N m after 0.74 s); it then slides at the kinetic torque,
    and the slip resets the age."""
    from scipy.integrate import cumulative_trapezoid
    from scipy.optimize import brentq

    sigma0, w_s = 1.0e5, 0.01
    sigma1 = 0.1 * 2 * np.sqrt(sigma0 * J_BIT / (WOB * R_B))
    twin = pendulum(law="lugre_dwell", omega=OMEGA_RISE, w_stribeck=w_s, bristle=(sigma0, sigma1, 0.0),
                    dwell=RISE_LUGRE, w_stick=W_STICK_LUGRE)
    model = twin.model
    assert model.lband == K.LBAND + 2
    t_s, t_k = WOB * R_B * MU_S, WOB * R_B * MU_K
    t_b = brentq(lambda t: K_T * OMEGA_RISE * (t - 1e-3) - _lugre_dwell_fold(sigma0, t, w_s)[1], 0.1, 10.0)
    t_brk = K_T * OMEGA_RISE * (t_b - 1e-3)
    assert t_brk > 1.2 * t_s  # the ageing matters here
    rec = twin.run(t_b + 0.8)
    t, w, tq = rec["t_s"], rec["bit_rpm"] * np.pi / 30, rec["bit_torque_nm"]
    phi = cumulative_trapezoid(w, t, initial=0.0)
    moving = np.flatnonzero(w > 0.05)
    held = (t > 0.1) & (t < 0.95 * t_b)
    assert held.sum() > 100 and tq[held].max() > 1.1 * t_s  # held above lugre's un-aged limit
    assert np.max(np.abs(w[held])) < 1e-4
    for ti, qi, wi in zip(t[held][::10], tq[held][::10], w[held][::10]):  # creeping on the aged curve
        torque, fold = _lugre_dwell_fold(sigma0, ti, w_s)
        if qi < 0.9 * fold:
            w_lo = 0.5 * K_T * OMEGA_RISE / (K_T + sigma0 * WOB * R_B)
            wq = brentq(lambda x: torque(x) - qi, w_lo, 1e-3)
            assert wi == pytest.approx(wq, rel=0.05)
    np.testing.assert_allclose(tq[held], K_T * (OMEGA_RISE * (t[held] - 1e-3) - phi[held]), rtol=2e-3, atol=0.05)
    assert t[moving[0]] == pytest.approx(t_b, rel=0.02)
    assert tq.max() == pytest.approx(t_brk, rel=0.01)  # the aged break-away torque
    wn = np.sqrt(K_T / J_BIT)
    slip = (t > t[moving[0]]) & (t < t[moving[0]] + np.pi / wn * 0.9)
    fast = slip & (w > 1.0)
    assert fast.sum() > 10
    assert np.median(tq[fast]) == pytest.approx(t_k, rel=0.005)  # slides at the kinetic torque
    age = twin.y[model.OFFSETS["bit_contact_age"]]
    assert 0.0 < age < t[-1] - t[moving[0]]  # the slip made the contact forget its age
