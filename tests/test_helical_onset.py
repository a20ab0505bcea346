"""Helical buckling of a pipe on the wall of a 60 deg hole (drill_twin.verify.helical_onset, the ANCF string in
the hole, frictionless) against closed forms: a helix laid on the wall at 2.2 F_DP and relaxed by energy descent
has the helix's wall force r_c F^2 / (4 E I) (Mitchell) and the pitch pi sqrt(8 E I / F) (Lubinski et al.; the
held ends fix a whole number of turns); unloaded in steps, the helix persists down to Chen's 2 sqrt(2)
sqrt(E I w / r) within 10 %: the unloading variant (Wu & Juvkam-Wold 1993), which Chen's load matches; loaded, the pipe
stays on sinusoids, but the helix is the lower-energy state above a crossover within 10 % of Chen; on the slow
loading ramp in time the pipe snaps from sinusoids into a helix at Wu & Juvkam-Wold's loading load 2 (2 sqrt(2) - 1)
sqrt(E I w / r) = 1.828 F_DP, well above Chen's: Chen's load is where the helix can last (unloading), not where it
forms on loading."""
import numpy as np
import pytest

from drill_twin.verify import helical_onset as HO


@pytest.mark.slow
def test_helix_unloads_at_chen_with_mitchell_contact_force_and_lubinski_pitch():
    out = HO.unloading_from_helix(start_ratio=2.2, unload_step=0.04, echo=lambda *_: None)
    assert out["start_helix"], out
    assert out["contact_n_m"] == pytest.approx(out["contact_ref_n_m"], rel=0.05)
    assert out["pitch_m"] == pytest.approx(out["pitch_ref_m"], rel=0.10)
    assert out["unloading_onset"] == pytest.approx(out["chen"], rel=0.10)
    assert out["unloading_onset"] < out["wjw"]  # well below the loading variant 1.83 F_DP


def test_potential_energy_gradient_is_the_net_force():
    """helical_onset's potential energy (elastic eq. 11, constant loads, the wall's penalty k delta^2 / 2) has the
    net force at rest as its gradient (central differences along a random direction, the pipe pressed into the
    wall): the energies energy_crossover compares are those energy descent minimises."""
    beam, m, _, _, _, f_dp, _ = HO._setup(20, 2.0, 5.0e7)
    k, F = 5.0e7, 1.6 * f_dp
    q = beam.q_ref.copy()
    q[2::7] -= HO.CLR + 2.0e-5  # 20 um into the low-side wall
    rng = np.random.default_rng(3)
    d = 1.0e-4 * rng.standard_normal(beam.n)
    d[beam.fixed] = 0.0
    HO._potential_energy(beam, m, q, F, k)
    assert (m.delta > 0).sum() >= 10
    grad = m.net_force.copy()
    h = 1e-2
    fd = (HO._potential_energy(beam, m, q + h * d, F, k) - HO._potential_energy(beam, m, q - h * d, F, k)) / (2 * h)
    assert fd == pytest.approx(float(grad @ d), rel=1e-4)


@pytest.mark.slow
def test_helix_becomes_the_lower_energy_state_within_10_percent_of_chen():
    """Loaded in steps by energy descent the pipe stays on stable sinusoids past Wu & Juvkam-Wold's 1.83 F_DP (no
    helix forms on its own), but the helix unloaded from 2.2 F_DP has the lower potential energy above a crossover
    load within 10 % of Chen's 2 sqrt(2) sqrt(E I w / r) (measured 1.505 against 1.414 F_DP)."""
    out = HO.energy_crossover(echo=lambda *_: None)
    assert all(row[3] == ["sinusoidal"] for row in out["rows"])  # the loaded branch: sinusoids only
    assert out["crossover"] is not None
    assert out["crossover"] == pytest.approx(out["chen"], rel=0.10)
    assert out["crossover"] < out["wjw"]


@pytest.mark.slow
def test_slow_loading_ramp_snaps_into_a_helix_at_the_wu_juvkam_wold_loading_load():
    """The ramp in time (IDA, 60 deg hole, 120 m, frictionless, 0.023 F_DP/s from the stable sinusoid at 1.1 F_DP):
    the first helical sample within 5 % of Wu & Juvkam-Wold's loading load 1.828 F_DP (measured 1.870 F_DP, the
    sample before 1.847 sinusoidal), and nothing helical within 20 % of Chen's 1.414 F_DP on the way up.
    About 3.5 min of CPU: the snap itself costs most of it."""
    out = HO.dynamic_ramp(stop_past=0.0, echo=lambda *_: None)
    assert out["onset"] is not None, out["rows"][-3:]
    assert out["onset"] == pytest.approx(out["wjw"], rel=0.05)
    assert out["last_straight"] > 1.2 * out["chen"]
    assert all(not hel for _, ratio, hel in out["rows"] if ratio < out["onset"] - 1e-9)
