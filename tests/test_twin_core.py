"""The twin end to end: soft-string agreement off bottom, stick-slip where it belongs, incremental
stepping, snapshot/restore, bit bounce, a stall, and the indicators on signals with known answers."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from drill_twin.models.soft_string import SoftStringModel
from drill_twin.scene import scene_from_dict
from drill_twin.twin import Twin
from drill_twin.twin.indicators import StickSlipMonitor, dominant_period

SCENES = Path(__file__).resolve().parents[1] / "config" / "scenes"


def scene(name, **sections):
    raw = yaml.safe_load((SCENES / name).read_text())
    for sec, vals in sections.items():
        raw.setdefault(sec, {}).update(vals)
    return scene_from_dict(raw, source=name)


def test_rotating_off_bottom_reproduces_soft_string():
    """ERD well rotating at 50 rpm off bottom: the dynamic model holds the soft-string rotating hookload
    and surface torque (axial friction vanishes when only rotating) over 10 s of integration."""
    sc = scene("erd_build_hold.yaml", model={"torsional_damping": 0.0, "initial_rotation": True},
               operation={"bit_depth": "3990 m"}, setpoints={"rpm": 50})
    ref = SoftStringModel(sc, segment_m=1.0).run("rotating")
    twin = Twin.from_scene(sc)
    twin.run(10.0)
    out = twin.last_outputs
    assert out["bit_rpm"] == pytest.approx(50.0, abs=0.5)
    assert out["hookload_n"] == pytest.approx(ref.hookload_n, rel=2e-3)
    assert out["surface_torque_nm"] == pytest.approx(ref.surface_torque_nm, rel=1e-2)
    prof = twin.profiles()
    ref_torque = np.interp(prof["md_m"], ref.md_m, ref.torque_nm)
    assert np.max(np.abs(prof["torque_nm"] - ref_torque)) < 0.02 * ref.surface_torque_nm


def stick_slip_twin(rpm, **opts):
    sc = scene("stick_slip_vertical_5000m.yaml", setpoints={"rpm": rpm})
    return Twin.from_scene(sc, **opts)


def test_stick_slip_at_low_rpm_with_period_near_first_torsional_period():
    twin = stick_slip_twin(60)
    twin.run(45.0)
    ind = twin.indicators()
    assert ind.severity > 0.8
    assert ind.state in ("severe", "full_stick")
    # the limit cycle sits near (a little above) the string's first torsional period
    assert 0.9 * twin.period_estimate_s < ind.period_s < 1.4 * twin.period_estimate_s
    assert ind.period_from_torque_s == pytest.approx(ind.period_s, rel=0.05)


@pytest.mark.parametrize("rpm, regime", [(40, (0.8, 9.9)), (60, (0.8, 9.9)), (90, (0.2, 9.9)), (180, (0.0, 0.2))])
def test_surface_only_severity_matches_the_bit_rpm_severity(rpm, regime):
    """The severity a rig without downhole sensors gets (top-drive RPM and surface torque through the
    string as a torsional line, indicators.bit_speed_from_surface) against the true one from the model's
    bit RPM over the same window, which ends one top-to-bit wave time before now: severe stick-slip at
    40 and 60 rpm, a decaying one at 90 (after the torque-limited start), none at 180 rpm. The crude
    spring estimate w_top - (dT/dt)/k_t missed by 10-100 % here."""
    twin = stick_slip_twin(rpm)
    rec = twin.run(45.0)
    ind = twin.indicators()
    t, lag = rec["t_s"], ind.torque_estimate_lag_s
    assert lag == pytest.approx(twin.model.torsional_wave_time_s(), rel=0.02)
    win = (t >= t[-1] - lag - ind.window_s - 1e-9) & (t <= t[-1] - lag + 1e-9)
    bit = rec["bit_rpm"][win]
    true = (bit.max() - bit.min()) / (2 * bit.mean())
    assert regime[0] < true < regime[1]
    if true > 0.2:
        assert ind.severity_from_torque == pytest.approx(true, rel=0.02)
    else:
        assert ind.severity_from_torque == pytest.approx(true, abs=0.01)


@pytest.mark.parametrize("rpm, rel", [pytest.param(40, 0.08, marks=pytest.mark.slow), (100, 0.02)])
def test_surface_only_severity_in_a_deviated_well(rpm, rel):
    """The same estimate in the ERD build-and-hold well, where wall friction along the string (about 19 of
    the 20 kN m surface torque) dominates: the line's stages carry the soft-string contact of their nodes.
    Achieved: 5.5 % off at 40 rpm (friction evaluated at stage-end speed while parts of the string stick),
    0.1 % at 100 rpm."""
    sc = scene("erd_build_hold.yaml", rig={"top_drive_mode": "rpm"}, bit_rock={"mu_d": 0.06},
               model={"initial_state": "on_bottom"}, operation={"wob": "100 kN"},
               setpoints={"rpm": rpm, "hook_velocity": 0.003})
    twin = Twin.from_scene(sc)
    rec = twin.run(45.0)
    ind = twin.indicators()
    t, lag = rec["t_s"], ind.torque_estimate_lag_s
    bit = rec["bit_rpm"][(t >= t[-1] - lag - ind.window_s - 1e-9) & (t <= t[-1] - lag + 1e-9)]
    true = (bit.max() - bit.min()) / (2 * bit.mean())
    assert true > 0.8
    assert rec["surface_torque_nm"].mean() > 10 * rec["bit_torque_nm"].mean()
    assert ind.severity_from_torque == pytest.approx(true, rel=rel)


def test_no_stick_slip_at_high_rpm():
    twin = stick_slip_twin(180)
    twin.run(45.0)
    ind = twin.indicators()
    assert ind.severity < 0.1
    assert ind.state == "none"
    assert ind.severity_from_torque < 0.2


def test_ten_ms_frames_equal_one_long_integration():
    """Frames do not degrade the result: 10 ms frames and one 8 s call land equally close to a run at
    100x tighter tolerance (stick-slip amplifies the local error; both differ only at that level)."""
    a = stick_slip_twin(60, rtol=1e-6)
    b = stick_slip_twin(60, rtol=1e-6)
    c = stick_slip_twin(60, rtol=1e-8)
    a.run(8.0)  # 800 frames of 10 ms, through stiction into slip
    b.advance(8.0)
    c.advance(8.0)
    assert a.t == pytest.approx(b.t)
    scale = np.maximum(np.abs(c.y), 1e-3)
    err_frames = np.max(np.abs(a.y - c.y) / scale)
    err_long = np.max(np.abs(b.y - c.y) / scale)
    assert err_frames < 5 * err_long
    assert err_frames < 5e-3
    assert a.last_outputs["bit_rpm"] == pytest.approx(b.last_outputs["bit_rpm"], abs=0.05)
    assert a.last_outputs["bit_rpm"] == pytest.approx(b.last_outputs["bit_rpm"], abs=0.5)


def test_snapshot_restore_repeats_the_run():
    twin = stick_slip_twin(60)
    twin.run(3.0)
    snap = twin.snapshot()
    straight = twin.run(2.0)["bit_rpm"]
    twin.restore(snap)
    first = twin.run(2.0)["bit_rpm"]
    twin.restore(snap)
    again = twin.run(2.0)["bit_rpm"]
    np.testing.assert_array_equal(again, first)  # a restore is deterministic
    np.testing.assert_allclose(first, straight, atol=0.5)  # restart differs only at tolerance level


def test_bit_bounce_with_lobes_runs_through():
    twin = Twin.from_scene(scene("stick_slip_vertical_5000m.yaml", operation={"wob": "20 kN"},
                                 bit_rock={"lobe_amplitude": "2 mm"}, setpoints={"rpm": 120, "hook_velocity": 0.0},
                                 model={"initial_rotation": True}))
    rec = twin.run(6.0)
    ind = twin.indicators()
    assert ind.bit_bounce_fraction > 0.05
    assert rec["wob_n"].min() < 100.0 and rec["wob_n"].max() > 20e3


def cut_scene(length_m, **sections):
    """The stick-slip scene with the string (drill pipe fill) and hole cut to length_m."""
    raw = yaml.safe_load((SCENES / "stick_slip_vertical_5000m.yaml").read_text())
    raw["well"]["total_md"] = f"{length_m} m"
    raw["hole"][0]["bottom"] = raw["hole"][1]["top"] = f"{0.4 * length_m} m"
    raw["hole"][1]["bottom"] = f"{length_m} m"
    for sec, vals in sections.items():
        raw.setdefault(sec, {}).update(vals)
    return scene_from_dict(raw, source="cut")


def test_start_from_rest_at_the_torque_limit():
    """Off bottom, 0 -> 60 rpm step with a 10 kN m drive limit: the converter's current-limit loop takes over,
    so eq. 17 gives I = I_max (1 - exp(-t / tau_lim)) exactly, and the top drive (inertia J) accelerates into the
    pipe's torsional impedance Z = sqrt(GJ rho J) (a wave leaving the top, no reflection yet):
    J dw/dt = n K_m I - (Z + c_r) w. The integral of the PI is frozen meanwhile (anti-windup), so the
    drive settles at the setpoint with a small overshoot only."""
    from drill_twin.physics import axial_torsional as K

    twin = Twin.from_scene(scene("stick_slip_vertical_5000m.yaml", rig={"torque_limit": "10 kN*m"},
                                 model={"initial_state": "off_bottom"}, setpoints={"rpm": 60, "hook_velocity": 0.0}))
    m = twin.model
    rec = twin.run(6.0)
    p = m.prm
    t_lim = p[K.P_I_MAX] * p[K.P_K_M] * p[K.P_GEAR]
    assert t_lim == pytest.approx(10e3)
    assert np.max(np.abs(rec["motor_torque_nm"])) <= t_lim * (1 + 1e-6)
    j_top = m.nodes[0, K.N_J]
    z = np.sqrt(m.elems[0, K.E_KT] * m.elems[0, K.E_L] * m.segments.polar_inertia_kg_m[0])
    a = (z + p[K.P_C_ROTOR] + m.nodes[0, K.N_CT]) / j_top
    b = t_lim / j_top
    tau = p[K.P_TAU_LIM]
    t = rec["t_s"]
    w = b / a * (1 - np.exp(-a * t)) - b / (a - 1 / tau) * (np.exp(-t / tau) - np.exp(-a * t))
    sat = w * 30 / np.pi < 0.8 * 60  # well inside the limit, before the drive nears its setpoint
    assert sat.sum() > 80  # about 0.95 s of frames
    np.testing.assert_allclose(rec["top_drive_rpm"][sat], w[sat] * 30 / np.pi, rtol=0.01, atol=0.01)
    assert rec["top_drive_rpm"].max() < 63.0  # < 5 % overshoot (a wound-up integral: 97 rpm)
    assert rec["top_drive_rpm"][-100:] == pytest.approx(60.0, abs=1.0)
    assert abs(twin.y[1]) < 0.01  # the integral did not wind up during the 1.2 s at the limit


def test_thirty_second_stall_with_the_bit_stuck():
    """A real stall: 1000 m string, 20 kN m drive limit, a bit whose torque demand at stiction (eq. 19 peak,
    about 49 kN m) is far above it. The top drive winds the string up to its limit and stalls there for
    30 s: motor torque pinned at the limit, the bit at rest (it creeps at T / (WOB r_b mu_d (1 + a1) / w_ref),
    the slope of the regularised eq. 19 at zero speed), the top drive and string swinging about the limit
    torque as a torsional pendulum (period 2 pi sqrt(J_eff / k_t)), the PI integral not winding up."""
    from drill_twin.physics import axial_torsional as K

    sc = cut_scene(1000, rig={"torque_limit": "20 kN*m"}, bit_rock={"friction_law": "eq19", "mu_d": 1.0, "velocity_scale": "0.05 rad/s"},
                   setpoints={"rpm": 30, "hook_velocity": 0.0})
    twin = Twin.from_scene(sc)
    m, p = twin.model, twin.model.prm
    rec = twin.run(40.0)
    stall = rec["t_s"] > 9.5  # at the limit by then (20 kN m / k_t at 30 rpm: about 5.4 s)
    assert np.ptp(rec["t_s"][stall]) >= 29.9
    np.testing.assert_allclose(rec["motor_torque_nm"][stall], 20e3, rtol=1e-4)
    np.testing.assert_allclose(rec["motor_current_a"][stall], 20e3 / (p[K.P_K_M] * p[K.P_GEAR]), rtol=1e-4)
    creep = rec["bit_torque_nm"][stall].max() / (rec["wob_n"].mean() * p[K.P_R_BIT] * p[K.P_MU_D]
                                                 * (1 + p[K.P_A1]) / p[K.P_W_REF])
    assert np.max(np.abs(rec["bit_rpm"][stall])) < 1.1 * creep * 30 / np.pi
    assert np.max(np.abs(rec["bit_rpm"][stall])) < 0.2
    assert twin.indicators().state == "full_stick"
    # pendulum: top-drive inertia + the twisting string (Rayleigh, static twist shape) on the string's k_t
    k_t = m.torsional_stiffness_nm_rad()
    phi = 1.0 - np.concatenate([[0.0], np.cumsum(1.0 / m.elems[:, K.E_KT])]) * k_t
    j_eff = float(np.sum(m.nodes[:, K.N_J] * phi**2))
    period = 2 * np.pi * np.sqrt(j_eff / k_t)
    assert dominant_period(rec["t_s"][stall], rec["top_drive_rpm"][stall], 1.0) == pytest.approx(period, rel=0.03)
    # over whole periods the string torque averages to the limit (the top drive does not accelerate on mean)
    n_per = int(np.ptp(rec["t_s"][stall]) // period)
    whole = stall & (rec["t_s"] <= rec["t_s"][stall][0] + n_per * period)
    assert rec["surface_torque_nm"][whole].mean() == pytest.approx(20e3, rel=0.01)
    assert abs(twin.y[1]) < 0.1  # 30 s at 30 rpm error would wind a plain integral up to 94 rad


def test_voltage_mode_stall_below_the_current_limit():
    """2 V on the motor with 120 kN on the bit: the drive cannot turn the bit loose, the bit creeps below
    0.5 rpm (the regularised eq. 19 has no true zero-speed lock), far below the current limit."""
    from drill_twin.physics import axial_torsional as K

    sc = scene("stick_slip_vertical_5000m.yaml", rig={"top_drive_mode": "voltage"},
               setpoints={"motor_voltage": "2 V", "hook_velocity": 0.0})
    twin = Twin.from_scene(sc)
    rec = twin.run(10.0)
    assert np.max(np.abs(rec["bit_rpm"])) < 0.5
    assert twin.indicators().state == "full_stick"
    # quasi-steady motor (eq. 17 with dI/dt ~ 0): V = R I + K_m n w
    p = twin.model.prm
    i_a, w = rec["motor_current_a"][-1], rec["top_drive_rpm"][-1] * np.pi / 30
    assert p[K.P_R_M] * i_a + p[K.P_K_M] * p[K.P_GEAR] * w == pytest.approx(2.0, rel=1e-3)


def test_indicators_on_known_signals():
    t = np.arange(0, 20, 0.01)
    # 3 whole periods: the period comes from cycles (slip onset to slip onset), so the window must hold two
    # onsets (up-crossings of the mean here, as the bit never sticks)
    mon = StickSlipMonitor(window_s=12.0, torsional_stiffness_nm_rad=1e3)
    for ti in t:
        rpm = 60 + 30 * np.sin(2 * np.pi * ti / 4.0)
        mon.update(ti, rpm, 1000.0, 60.0, 5e4)
    ind = mon.indicators()
    assert ind.severity == pytest.approx(0.5, rel=1e-3)
    assert ind.period_s == pytest.approx(4.0, rel=1e-3)
    assert ind.stick_fraction == 0.0 and ind.state == "mild"
    assert dominant_period(t, np.ones_like(t), 0.1) != dominant_period(t, np.ones_like(t), 0.1)  # nan


def test_simulate_cli_json_and_errors(tmp_path):
    sp = tmp_path / "sp.csv"
    sp.write_text("time_s,rpm_setpoint,hook_velocity_m_s\n0,60,0.0048\n1,90,\n")
    cmd = [sys.executable, "-m", "drill_twin.cli.main", "simulate", str(SCENES / "stick_slip_vertical_5000m.yaml"),
           "--duration", "2", "--setpoints", str(sp), "--json", "--no-progress", "--out", str(tmp_path / "o.csv")]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["rtf"] > 0 and "severity" in summary["stick_slip"] and "period_s" in summary["stick_slip"]
    assert summary["outputs"]["bit_rpm"]["max"] >= summary["outputs"]["bit_rpm"]["min"]
    assert (tmp_path / "o.csv").read_text().startswith("t_s,")
    sp.write_text("time_s,rpm\n0,60\n")
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "unknown column" in res.stderr and "Traceback" not in res.stderr
