"""The rate_state bit friction law (regularised rate-and-state friction, Rice, Lapusta & Ranjith 2001, with a
Stribeck base and Dieterich's ageing) against closed forms: steady sliding, the direct effect of a velocity
step and the ageing law's relaxation, ageing at rest, and a torsional pendulum that creeps at the closed-form
rate for its torque, slips, and slides at the law's kinetic torque."""
import numpy as np
import pytest

from drill_twin.errors import ConfigError
from drill_twin.models.axial_torsional import default_prm
from drill_twin.physics import axial_torsional as K
from drill_twin.physics import friction_laws as FL
from tests.test_friction_laws import J_BIT, K_T, MU_K, MU_S, R_B, WOB, pendulum

A, V_C = 0.02, 0.1  # direct effect a, creep velocity v_c (rad/s)
AGE = (0.01, 0.01, 1e-3)  # b, theta_c (s), D_c (rad)


def _prm(a=A, v_c=V_C, w_s=0.5, w_r=0.0, age=AGE, mu=(MU_S, MU_K)):
    p = default_prm()
    p[K.P_BIT_LAW] = FL.law_code("rate_state")
    p[K.P_R_BIT], p[K.P_MU_S], p[K.P_MU_K], p[K.P_W_STRIBECK], p[K.P_W_STICK] = R_B, mu[0], mu[1], w_s, w_r
    p[FL.P_DWELL_GAIN], p[FL.P_DWELL_TIME], p[FL.P_DWELL_SLIP] = age
    p[FL.P_RATE_A], p[FL.P_CREEP_V] = a, v_c
    return p


def _psi(w, theta, w_s=0.5, age=AGE, mu=(MU_S, MU_K)):
    b, theta_c, _dc = age
    return mu[1] + (mu[0] - mu[1]) * np.exp(-abs(w) / w_s) + b * np.log(1.0 + theta / theta_c)


def test_steady_sliding_is_the_asinh_of_the_steady_state_psi():
    """Steady sliding at w (dtheta/dt = 0: theta = D_c / |w|): mu = a asinh(w / (2 v_c) exp(Psi / a)) with Psi =
    g(w) + b ln(1 + D_c / (|w| theta_c)) (numpy's arcsinh, independent of the law's log-domain form), TOB =
    W r mu + sigma2 w; at Psi / a ~ 30 (the rig's) and at Psi / a = 1500 (exp would overflow) the law stays
    finite and equals its large-argument form sign(w) (Psi + a ln(|w| / v_c))."""
    p = _prm()
    p[FL.P_VISCOUS] = 7.0
    law = FL.bit_friction_state_call
    dc = AGE[2]
    for w in (1e-3, 0.05, -0.3, 1.0, 6.0, -20.0):
        theta = dc / abs(w)
        tq, dth = law(WOB, w, 123.0, J_BIT, p, theta)
        assert abs(dth) < 1e-9
        mu = A * np.arcsinh(w / (2 * V_C) * np.exp(_psi(w, theta) / A))
        assert tq == pytest.approx(WOB * R_B * mu + 7.0 * w, rel=1e-12)
    for a in (0.01, 2e-4):  # Psi / a = 30 and 1500
        q = _prm(a=a)
        for w in (0.02, -3.0):
            theta = dc / abs(w)
            ref = np.sign(w) * (_psi(w, theta) + a * np.log(abs(w) / V_C))
            tq = FL.bit_friction_call(WOB, w, 0.0, J_BIT, q, theta)
            assert np.isfinite(tq) and tq == pytest.approx(WOB * R_B * ref, rel=1e-12)


def test_velocity_step_jumps_by_a_ln_v2_v1_then_the_age_relaxes_as_the_ageing_law():
    """Direct effect: at a fixed age a step v1 -> v2 raises mu by a ln(v2 / v1) (flat Stribeck base, to the log
    approximation's accuracy exp(-2 Psi / a)); then at v2 the age follows the ageing law's closed form theta(t) =
    D_c / v2 + (theta0 - D_c / v2) exp(-v2 t / D_c) (the law's dtheta/dt integrated by scipy), and mu falls by b
    ln((1 + theta0 / theta_c) / (1 + D_c / (v2 theta_c))) to its new steady level (evolution effect)."""
    from scipy.integrate import solve_ivp

    b, theta_c, dc = AGE
    p = _prm(w_s=1e9, w_r=1e-9)  # flat base: Psi = mu_s + b ln(1 + theta / theta_c)
    v1, v2 = 0.05, 0.5
    theta0 = dc / v1
    mu1 = FL.bit_friction_call(WOB, v1, 0.0, J_BIT, p, theta0) / (WOB * R_B)
    mu2 = FL.bit_friction_call(WOB, v2, 0.0, J_BIT, p, theta0) / (WOB * R_B)
    assert mu2 - mu1 == pytest.approx(A * np.log(v2 / v1), rel=1e-7)

    def rhs(t, y):
        return [FL.bit_friction_state_call(WOB, v2, 0.0, J_BIT, p, y[0])[1]]

    t = np.linspace(0.0, 5 * dc / v2, 50)
    sol = solve_ivp(rhs, (0.0, t[-1]), [theta0], t_eval=t, rtol=1e-10, atol=1e-14, method="LSODA")
    closed = dc / v2 + (theta0 - dc / v2) * np.exp(-v2 * t / dc)
    np.testing.assert_allclose(sol.y[0], closed, rtol=1e-6)
    mu_end = FL.bit_friction_call(WOB, v2, 0.0, J_BIT, p, sol.y[0][-1]) / (WOB * R_B)
    drop = b * np.log((1 + theta0 / theta_c) / (1 + sol.y[0][-1] / theta_c))
    assert mu2 - mu_end == pytest.approx(drop, rel=1e-9)


def test_at_rest_the_age_grows_as_the_dwell_and_without_ageing_the_torque_ignores_it():
    """w = 0: dtheta/dt = 1 exactly (the age is the dwell time), TOB = 0 (the law has no torque at w = 0: it holds
    by creeping exponentially slowly, see the pendulum); b = 0: the torque does not depend on theta."""
    p = _prm(w_r=1e-6)
    for theta in (0.0, 0.01, 1.0, 1e4):
        tq, dth = FL.bit_friction_state_call(WOB, 0.0, 55.0, J_BIT, p, theta)
        assert dth == 1.0 and tq == 0.0
    # with ageing the age matters; without it, not
    assert FL.bit_friction_call(WOB, 0.3, 0.0, J_BIT, p, 1.0) > FL.bit_friction_call(WOB, 0.3, 0.0, J_BIT, p, 1e-3)
    q = _prm(w_r=1e-6, age=(0.0, 0.01, 1e-3))
    for w in (1e-4, 0.02, -0.7, 8.0):
        ref = FL.bit_friction_call(WOB, w, 0.0, J_BIT, q, 0.0)
        for theta in (1e-5, 0.3, 1e3):
            assert FL.bit_friction_call(WOB, w, 0.0, J_BIT, q, theta) == ref


def test_rate_state_scene_keys_and_their_errors():
    import yaml

    from drill_twin.scene import scene_from_dict
    from drill_twin.twin import Twin
    from tests.test_twin_core import SCENES

    raw = yaml.safe_load((SCENES / "ritto_testrig.yaml").read_text())
    raw["bit_rock"].update({"friction_law": "rate_state", "mu_s": 0.1, "mu_k": 0.02, "rate_coefficient": 0.004,
                            "creep_velocity": "2 rpm", "dwell_gain": 0.003, "dwell_time": "20 ms",
                            "dwell_slip": "2 mrad", "stick_velocity": "1e-3 rad/s"})
    twin = Twin.from_scene(scene_from_dict(raw))
    p, m = twin.model.prm, twin.model
    assert (p[FL.P_RATE_A], p[FL.P_CREEP_V], p[FL.P_DWELL_GAIN], p[FL.P_DWELL_TIME], p[FL.P_DWELL_SLIP],
            p[K.P_W_STICK]) == pytest.approx((0.004, 2 * np.pi / 30, 0.003, 0.02, 2e-3, 1e-3))
    assert m.OFFSETS["bit_contact_age"] == m.neq - 1 and p[FL.P_BIT_STATE] == m.neq - 1 and m.lband == K.LBAND + 1
    for key, val, match in (("rate_coefficient", 0.0, "bit_rock.rate_coefficient"),
                            ("rate_coefficient", -0.01, "bit_rock.rate_coefficient"),
                            ("creep_velocity", "0 rad/s", "bit_rock.creep_velocity"),
                            ("creep_velocity", "-1 rpm", "bit_rock.creep_velocity"),
                            ("mu_s", 0.01, "bit_rock.mu_s.*below")):
        bad = yaml.safe_load(yaml.safe_dump(raw))
        bad["bit_rock"][key] = val
        with pytest.raises(ConfigError, match=match):
            Twin.from_scene(scene_from_dict(bad))


W_S_P, W_R_P = 0.5, 1e-6  # pendulum: Stribeck speed, regularisation speed w_r (rad/s)


def _rate_pendulum(omega=0.2, mu=(MU_S, MU_K)):
    """The torsional pendulum of tests/test_friction_laws.py with rate_state, integrated at rtol 1e-6 (at the
    harness's rtol 1e-7 / atol 1e-9 CVODE fails its error test in the creep at w ~ 4e-5 rad/s: the creep speed is
    exponentially sensitive to the torque, d ln w / dT = 1 / (W r a); rtol 1e-6, or atol 1e-12, runs)."""
    from drill_twin.twin import Twin
    from drill_twin.twin.twin import Setpoints

    model = pendulum(law="rate_state", omega=omega, w_stribeck=W_S_P, w_stick=W_R_P, rate=(A, V_C),
                     dwell=(0.0, 0.01, 1e-3), mu=mu).model
    return Twin(model, rtol=1e-6, atol=1e-9, frame_s=0.005,
                initial_setpoints=Setpoints(hook_velocity_m_s=0.0, surface_rpm=omega * 30 / np.pi))


def _creep_rate(tq, w_s=W_S_P):
    """Closed-form creep of the law at torque tq (b = 0, quasi-static, w >> w_r): w = 2 v_c exp(-Psi(w) / a)
    sinh(tq / (W r a)), Psi(w) = g(w) (implicit in w through the Stribeck decay; solved by brentq)."""
    from scipy.optimize import brentq

    def f(lw):
        w = np.exp(lw)
        psi = MU_K + (MU_S - MU_K) * np.exp(-w / w_s)
        return lw - np.log(2 * V_C * np.exp(-psi / A) * np.sinh(tq / (WOB * R_B * A)))

    return np.exp(brentq(f, np.log(1e-12), np.log(0.1 * w_s)))  # below the fold of the creep curve


def test_rate_state_pendulum_creeps_at_the_closed_form_rate_then_slides_at_the_kinetic_torque():
    """Torsional pendulum from rest (k 400 N m/rad, J 2 kg m^2, W r 1000 N m, top at 0.2 rad/s), rate_state with
    a = 0.02, v_c = 0.1 rad/s, no ageing, Stribeck mu_s 0.3 -> mu_k 0.1 over 0.5 rad/s. Before the slip the disc
    creeps at the closed-form rate for the torque it carries, w = 2 v_c exp(-Psi / a) sinh(T / (W r a)), within
    1 % (the quasi-static closed form neglects J dw/dt), and the creep grows exponentially with the torque: d ln
    w / dT = 1 / (W r a) within 2 % (the ln law; a karnopp bit would not move at all); it slips at the fold of
    that creep curve within 1 %. With a flat base (mu_s = mu_k
    = 0.1, velocity-strengthening) and the top at 2 rad/s the disc settles to steady sliding at the top speed
    with the law's kinetic torque W r a asinh(Omega / (2 v_c) exp(mu_k / a)) within 1e-4."""
    twin = _rate_pendulum()
    rec = twin.run(4.5)
    t, w, tq = rec["t_s"], rec["bit_rpm"] * np.pi / 30, rec["bit_torque_nm"]
    slip = np.flatnonzero(w > 0.1)
    assert slip.size and 2.5 < t[slip[0]] < 4.5
    creep = (t > 0.3) & (t < t[slip[0]]) & (w > 1e-4) & (w < 0.01)
    assert creep.sum() > 50
    ref = np.array([_creep_rate(q) for q in tq[creep]])
    np.testing.assert_allclose(w[creep], ref, rtol=0.01)
    lo = creep & (w < 1e-3)  # the Stribeck decay is < 0.2 % of its range here: d Psi / d ln w < 2 % of a
    slope = np.polyfit(tq[lo], np.log(w[lo]), 1)[0]
    assert slope == pytest.approx(1.0 / (WOB * R_B * A), rel=0.02)
    # it lets go at the fold of its quasi-static creep curve T(w) = W r a asinh(w / (2 v_c) exp(g(w) / a)) (where
    # the Stribeck weakening outgrows the direct effect), not at a fixed static limit: 267 N m, 0.89 W r mu_s
    ws = np.exp(np.linspace(np.log(1e-3), np.log(W_S_P), 4000))
    fold = np.max(WOB * R_B * A * np.arcsinh(ws / (2 * V_C) * np.exp((MU_K + (MU_S - MU_K) * np.exp(-ws / W_S_P)) / A)))
    assert tq.max() == pytest.approx(fold, rel=0.01) and fold < 0.95 * WOB * R_B * MU_S
    # steady sliding, velocity-strengthening law: the disc follows the top at the kinetic torque of the law
    omega = 2.0
    twin = _rate_pendulum(omega=omega, mu=(MU_K, MU_K))
    rec = twin.run(8.0)
    t, w, tq = rec["t_s"], rec["bit_rpm"] * np.pi / 30, rec["bit_torque_nm"]
    late = t > 7.0
    np.testing.assert_allclose(w[late], omega, rtol=1e-4)
    t_kin = WOB * R_B * A * np.arcsinh(omega / (2 * V_C) * np.exp(MU_K / A))
    np.testing.assert_allclose(tq[late], t_kin, rtol=1e-4)
    assert t_kin == pytest.approx(WOB * R_B * (MU_K + A * np.log(omega / V_C)), rel=1e-6)
