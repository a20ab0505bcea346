"""Real logged data: the laboratory test rig of Real et al. 2018 (run 175, ../shared/data/ritto-testrig).

The CSV is imported into a bag; the twin (shaft and disc identified on the first 20 s, a friction law
calibrated on them by the commands in bags/README.md; the law and objective chosen on 0-20 s data only:
SELECTED, the lugre fit with the speed-faded bristle damping (session 7); the plain lugre fit is the runner-up)
predicts 20-30 s driven by the measured top speed and WOB, and
is held to the issue's goals against the measurements (bags/README.md): stick-slip period from cycles,
median cycle peak bit speed, time with the bit below 1 rpm, the bit torque held through the 28.1-29.5 s
stall, bit-speed NRMSE. The karnopp_dwell alternative (ritto_testrig_calibrated_dwell.yaml, fitted on 0-20 s,
not selected by the 0-20 s objective selection) is checked for its physics in the stall only."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import os
import numpy as np
import pytest

from drill_twin.bag import import_csv
from drill_twin.bag.replay import ReplayOptions, replay

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT.parent / "shared" / "data" / "ritto-testrig" / "run175_first30s.csv"
SCENE = ROOT / "config" / "scenes" / "ritto_testrig.yaml"
START = ROOT / "config" / "scenes" / "ritto_testrig_identified.yaml"  # k, c, J identified; the fit's start
CALIBRATED = ROOT / "config" / "scenes" / "ritto_testrig_calibrated.yaml"
# the karnopp_dwell alternative (static limit ageing with the time at rest): fitted on 0-20 s, NOT selected
# (its 0-14/14-20 s objective selection scored worse than the karnopp fits; bags/README.md)
DWELL_START = ROOT / "config" / "scenes" / "ritto_testrig_identified_dwell.yaml"
DWELL = ROOT / "config" / "scenes" / "ritto_testrig_calibrated_dwell.yaml"
# the karnopp_rising alternative (rising static friction, saturating): fitted on 0-20 s, NOT selected
RISING_START = ROOT / "config" / "scenes" / "ritto_testrig_identified_rising.yaml"
RISING = ROOT / "config" / "scenes" / "ritto_testrig_calibrated_rising.yaml"
# the lugre alternative (LuGre bristle law: the disc creeps off zero): fitted on 0-20 s
LUGRE_START = ROOT / "config" / "scenes" / "ritto_testrig_identified_lugre.yaml"
LUGRE = ROOT / "config" / "scenes" / "ritto_testrig_calibrated_lugre.yaml"
# the lugre_dwell alternative (session 6: LuGre whose static level rises with the time at rest), and the same
# with the bristle damping faded with the speed: fitted on 0-20 s, NOT selected
LUGRE_DWELL_START = ROOT / "config" / "scenes" / "ritto_testrig_identified_lugre_dwell.yaml"
LUGRE_DWELL = ROOT / "config" / "scenes" / "ritto_testrig_calibrated_lugre_dwell.yaml"
LUGRE_DAMPED_START = ROOT / "config" / "scenes" / "ritto_testrig_identified_lugre_dwell_damped.yaml"
LUGRE_DAMPED = ROOT / "config" / "scenes" / "ritto_testrig_calibrated_lugre_dwell_damped.yaml"
# and the same with the contact's memory slip D_c = 10 mrad (the pre-sliding creep does not reset the age)
LUGRE_SLIP_START = ROOT / "config" / "scenes" / "ritto_testrig_identified_lugre_dwell_slip.yaml"
LUGRE_SLIP = ROOT / "config" / "scenes" / "ritto_testrig_calibrated_lugre_dwell_slip.yaml"
# the rate_state alternative (session 7: rate-and-state friction, direct effect + ageing), two start scenes (a small
# ageing; the ageing from the 0-20 s holds): fitted on 0-20 s, NOT selected
RATE_STATE_START = ROOT / "config" / "scenes" / "ritto_testrig_identified_rate_state.yaml"
RATE_STATE = ROOT / "config" / "scenes" / "ritto_testrig_calibrated_rate_state.yaml"
RATE_AGED_START = ROOT / "config" / "scenes" / "ritto_testrig_identified_rate_state_aged.yaml"
RATE_AGED = ROOT / "config" / "scenes" / "ritto_testrig_calibrated_rate_state_aged.yaml"
# lugre with the bristle damping faded with the speed (session 7): lugre's start scene plus w_d = 1 rad/s, fitted on
# 0-20 s; SELECTED by the 0-20 s rule
LUGRE_FADED_START = ROOT / "config" / "scenes" / "ritto_testrig_identified_lugre_damped.yaml"
LUGRE_FADED = ROOT / "config" / "scenes" / "ritto_testrig_calibrated_lugre_damped.yaml"
DRIVE = dict(lowpass_hz=10.0)
# each law's 0-14 / 14-20 s objective selection (bags/select_objective.py) and its 0-20 s fit; the rule that
# picks the objective picks the law: the lowest validation score S of each law's chosen objective
SELECTIONS = {
    "karnopp": ("ritto_run175_selection.json", CALIBRATED),
    "karnopp_dwell": ("ritto_run175_dwell_selection.json", DWELL),
    "karnopp_rising": ("ritto_run175_rising_selection.json", RISING),
    "lugre": ("ritto_run175_lugre_selection.json", LUGRE),
    "lugre_dwell": ("ritto_run175_lugre_dwell_selection.json", LUGRE_DWELL),
    "lugre_dwell, faded damping": ("ritto_run175_lugre_dwell_damped_selection.json", LUGRE_DAMPED),
    "lugre_dwell, faded damping, D_c 10 mrad": ("ritto_run175_lugre_dwell_slip_selection.json", LUGRE_SLIP),
    "rate_state": ("ritto_run175_rate_state_selection.json", RATE_STATE),
    "rate_state, ageing from the holds": ("ritto_run175_rate_state_aged_selection.json", RATE_AGED),
    "lugre, faded damping": ("ritto_run175_lugre_damped_selection.json", LUGRE_FADED),
}
SELECTED = LUGRE_FADED  # the twin's prediction of 20-30 s (bags/README.md); the plain lugre fit is the runner-up

pytestmark = pytest.mark.skipif(not CSV.is_file() and not os.environ.get("CI"),
                                reason=f"test-rig data not found at {CSV}; under CI it must be there")


@pytest.fixture(scope="module")
def rig_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("rig") / "run175.mcap"
    res = import_csv(CSV, path)
    assert res.rows == 30000
    return path


def test_import_maps_the_rig_columns(rig_bag):
    from drill_twin.bag.reader import BagReader

    r = BagReader(rig_bag)
    assert {t: i.count for t, i in r.topics.items()} == {
        "/drill_twin/measured/top_drive_rpm": 30000, "/drill_twin/measured/bit_rpm": 30000,
        "/drill_twin/measured/bit_torque": 30000, "/drill_twin/measured/wob": 30000}


_spec = importlib.util.spec_from_file_location(   # the goal quantities, as bags/stall_diagnosis.py reports them
    "stall_diagnosis", ROOT / "bags" / "stall_diagnosis.py")
_diag = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_diag)
STALL = _diag.STALL  # the rig is stalled: bit stuck, torque held (bags/README.md)
goal_quantities = _diag.goal_quantities


def test_prediction_20_30_s_against_the_goals(rig_bag):
    res = replay(rig_bag, CALIBRATED, ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, **DRIVE))
    m = res.metrics["bit_rpm"]
    assert m["t0_s"] >= 20.0 - 1e-9 and m["t1_s"] == pytest.approx(30.0, abs=0.003)
    g = goal_quantities(res)
    # the measured side really is the data (independent of the model)
    assert m["measured"]["max"] == pytest.approx(190.3068, abs=0.5)
    assert g["period_s"]["measured"] == pytest.approx(1 / 2.7, rel=0.06)
    assert g["stall_torque_nm"]["measured"] == pytest.approx(3.8, abs=0.2)
    # the goals met (bags/README.md: period -1.3 %, median cycle peak +6.4 %)
    assert g["period_s"]["twin"] == pytest.approx(g["period_s"]["measured"], rel=0.05)
    assert g["peak_rpm_median"]["twin"] == pytest.approx(g["peak_rpm_median"]["measured"], rel=0.10)
    # missed (bags/README.md): time below 1 rpm 25.4 % vs 15.4 % (+10.0 points, goal 5), held stall torque
    # 2.36 vs 3.77 N m (-37 %, goal 10 %; the static limit WOB r mu_s fitted on 0-20 s is 2.8 N m), NRMSE
    # 0.366 (goal 0.35). Held here, with a margin for the solver's rounding only: what identifying the shaft
    # and disc brought (previous round: stall torque 1.77 N m, NRMSE 0.62), and the disc at rest through the
    # stall holding a torque, where eq. 19 crept and relaxed to 0.5 N m
    assert abs(g["below_1rpm_pct"]["twin"] - g["below_1rpm_pct"]["measured"]) < 11.0
    stall = (res.t_s >= STALL[0]) & (res.t_s <= STALL[1])
    assert np.mean(np.abs(res.outputs["bit_rpm"][stall]) < 1.0) > 0.9
    assert g["stall_torque_nm"]["twin"] > 2.2
    assert g["nrmse"] < 0.40


def test_calibration_improves_the_stick_slip_goals_on_the_start_scene(rig_bag):
    """The friction law's start values (from the 0-20 s stuck spells and torque-speed cloud, scene
    ritto_testrig_identified) slip too far on 20-30 s (median cycle peak +24 %, below 1 rpm +20.3 points,
    NRMSE 0.73); the features fit on 0-20 s brings them to +6.4 %, +10.0 points and 0.37 (bags/README.md;
    it lowers the stall torque, 2.68 -> 2.36 N m, with mu_s)."""
    opts = ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, **DRIVE)
    start = goal_quantities(replay(rig_bag, START, opts))
    cal = goal_quantities(replay(rig_bag, CALIBRATED, opts))

    def err(g, k):
        return abs(g[k]["twin"] - g[k]["measured"])

    assert err(cal, "peak_rpm_median") < 0.5 * err(start, "peak_rpm_median")
    assert err(cal, "below_1rpm_pct") < 0.6 * err(start, "below_1rpm_pct")
    assert cal["nrmse"] < 0.6 * start["nrmse"]



def test_dwell_alternative_holds_the_stall_above_the_unaged_static_limit(rig_bag):
    """karnopp_dwell (ritto_testrig_calibrated_dwell.yaml, not the committed scene): through the 28.1-29.5 s
    stall the disc stays at rest and holds a torque that lies above the un-aged static limit W r mu_s (which
    a constant-mu_s karnopp law could not hold without slipping) and below the limit aged by the stall's
    dwell, W r (mu_s + A ln(1 + 1.4 s / t0)) (what it holds is the shaft's wind-up when the disc is caught,
    not the limit; bags/README.md). One replay of 10 s."""
    import json

    import yaml

    from drill_twin.bag.replay import get_param

    raw = yaml.safe_load(DWELL.read_text())
    assert raw["bit_rock"]["friction_law"] == "karnopp_dwell"
    # the scene is the fit its report documents, started from the dwell start scene
    report = json.loads((ROOT / "bags" / "ritto_run175_dwell_calibration.json").read_text())
    assert Path(report["scene_source"]).name == DWELL_START.name
    assert yaml.safe_load(DWELL_START.read_text())["bit_rock"]["friction_law"] == "karnopp_dwell"
    for n, p in report["params"].items():
        assert get_param(raw, n) == pytest.approx(p["fitted"], rel=1e-9), n

    res = replay(rig_bag, DWELL, ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, **DRIVE))
    g = goal_quantities(res)
    stall = (res.t_s >= STALL[0]) & (res.t_s <= STALL[1])
    assert np.mean(np.abs(res.outputs["bit_rpm"][stall]) < 1.0) > 0.9
    wr = float(np.mean(res.outputs["wob_n"][stall])) * get_param(raw, "bit_rock.bit_radius")  # measured WOB
    mu_s = get_param(raw, "bit_rock.mu_s")
    mu_aged = mu_s + get_param(raw, "bit_rock.dwell_gain") * np.log1p(
        (STALL[1] - STALL[0]) / get_param(raw, "bit_rock.dwell_time"))
    held = g["stall_torque_nm"]["twin"]
    assert wr * mu_s < held < 0.85 * wr * mu_aged


def test_rising_alternative_is_the_fit_its_report_documents():
    """ritto_testrig_calibrated_rising.yaml (karnopp_rising, not the committed scene) holds the fitted values of
    bags/ritto_run175_rising_calibration.json, a 0-20 s fit from the rising start scene with the objective its
    0-14 / 14-20 s selection chose (bags/ritto_run175_rising_selection.json); no replay."""
    import json

    import yaml

    from drill_twin.bag.replay import get_param

    raw = yaml.safe_load(RISING.read_text())
    assert raw["bit_rock"]["friction_law"] == "karnopp_rising"
    assert yaml.safe_load(RISING_START.read_text())["bit_rock"]["friction_law"] == "karnopp_rising"
    report = json.loads((ROOT / "bags" / "ritto_run175_rising_calibration.json").read_text())
    selection = json.loads((ROOT / "bags" / "ritto_run175_rising_selection.json").read_text())
    assert Path(report["scene_source"]).name == RISING_START.name
    assert report["window_s"] == [0.0, 20.0] and report["objective"] == selection["chosen"]
    # not selected: its best 14-20 s score is worse than the karnopp fits' (bags/ritto_run175_selection.json)
    karnopp = json.loads((ROOT / "bags" / "ritto_run175_selection.json").read_text())
    assert min(r["score"] for r in selection["objectives"].values()) > min(
        r["score"] for r in karnopp["objectives"].values())
    for n, p in report["params"].items():
        assert get_param(raw, n) == pytest.approx(p["fitted"], rel=1e-9), n


def test_the_selected_fit_has_the_lowest_0_20_s_validation_score_of_all_laws():
    """The issue's rule (objective chosen on 0-20 s data only) applied across the friction laws too: each law's
    objective was chosen by its 14-20 s score S after a 0-14 s fit (bags/select_objective.py), and the law whose
    chosen S is lowest gives the prediction. No 20-30 s number enters the choice."""
    import json

    scores = {}
    for law, (name, scene) in SELECTIONS.items():
        sel = json.loads((ROOT / "bags" / name).read_text())
        assert sel["fit_window_s"][1] <= 14.0 + 1e-9 and sel["validation_window_s"][1] <= 20.0 + 1e-9
        scores[law] = sel["objectives"][sel["chosen"]]["score"]
    best = min(scores, key=scores.get)
    assert SELECTIONS[best][1] == SELECTED, scores


def test_lugre_fit_is_its_report_and_creeps_off_zero_like_the_rig(rig_bag):
    """ritto_testrig_calibrated_lugre.yaml holds the fitted values of bags/ritto_run175_lugre_calibration.json,
    a 0-20 s fit from the lugre start scene with the objective its 0-14 / 14-20 s selection chose. Replayed on
    20-30 s (one replay of 11 s), the behaviour the law was built for, measured against the data: outside the
    stall the disc touches zero and creeps off (spells below 1 rpm of a median < 20 ms, the rig's 10 ms; the
    karnopp fit is held for 54 ms), so the time below 1 rpm is within the goal's 5 points of the measured
    (bags/README.md: 16.4 vs 15.4 %); through the stall the disc stays at rest (89 % of 28.1-29.5 s below
    1 rpm: it creeps to a stop until ~28.13 s) holding a torque no larger than the static limit W r mu_s
    (static equilibrium of the bristle)."""
    import json

    import yaml

    from drill_twin.bag.replay import get_param

    raw = yaml.safe_load(LUGRE.read_text())
    assert raw["bit_rock"]["friction_law"] == "lugre"
    assert yaml.safe_load(LUGRE_START.read_text())["bit_rock"]["friction_law"] == "lugre"
    report = json.loads((ROOT / "bags" / "ritto_run175_lugre_calibration.json").read_text())
    selection = json.loads((ROOT / "bags" / "ritto_run175_lugre_selection.json").read_text())
    assert Path(report["scene_source"]).name == LUGRE_START.name
    assert report["window_s"] == [0.0, 20.0] and report["objective"] == selection["chosen"]
    for n, p in report["params"].items():
        assert get_param(raw, n) == pytest.approx(p["fitted"], rel=1e-9), n

    res = replay(rig_bag, LUGRE, ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, **DRIVE))
    g = goal_quantities(res)
    assert abs(g["below_1rpm_pct"]["twin"] - g["below_1rpm_pct"]["measured"]) < 5.0
    t = res.t_s
    sel = t >= 20.0 - 1e-9
    outside = _diag.spell_stats(t[sel], res.outputs["bit_rpm"][sel], span=_diag.STALL_SPAN)
    assert outside["count"] > 10 and outside["median_ms"] < 20.0
    stall = (t >= STALL[0]) & (t <= STALL[1])
    assert np.mean(np.abs(res.outputs["bit_rpm"][stall]) < 1.0) > 0.85
    wr = float(np.mean(res.outputs["wob_n"][stall])) * get_param(raw, "bit_rock.bit_radius")
    assert 0.5 * wr * get_param(raw, "bit_rock.mu_s") < g["stall_torque_nm"]["twin"] <= 1.001 * wr * get_param(
        raw, "bit_rock.mu_s")


def test_selected_faded_damping_fit_is_its_report_and_meets_the_period_and_peak_goals(rig_bag):
    """ritto_testrig_calibrated_lugre_damped.yaml (the selected fit, session 7) holds the fitted values of its 0-20 s
    report, fitted with the objective its own 0-14 / 14-20 s selection chose, from a start scene that is lugre's
    with one key added (bristle_damping_velocity 1 rad/s, fixed). Replayed on 20-30 s against the data: the
    period from cycles and the median cycle peak meet the issue's goals (5 %, 10 %; bags/README.md: -4.3 %,
    +6.3 %), which the plain lugre fit misses (its contact-mode rebounds count as cycles); through the stall the
    disc stays at rest holding no more than the bristle's static limit W r mu_s."""
    import json

    import yaml

    from drill_twin.bag.replay import get_param

    raw = yaml.safe_load(LUGRE_FADED.read_text())
    st = yaml.safe_load(LUGRE_FADED_START.read_text())
    lugre_start = yaml.safe_load(LUGRE_START.read_text())
    assert raw["bit_rock"]["friction_law"] == "lugre"
    assert {k: v for k, v in st["bit_rock"].items() if k != "bristle_damping_velocity"} == lugre_start["bit_rock"]
    assert get_param(st, "bit_rock.bristle_damping_velocity") == 1.0
    assert {k: v for k, v in st.items() if k != "bit_rock"} == {k: v for k, v in lugre_start.items() if k != "bit_rock"}
    report = json.loads((ROOT / "bags" / "ritto_run175_lugre_damped_calibration.json").read_text())
    selection = json.loads((ROOT / "bags" / "ritto_run175_lugre_damped_selection.json").read_text())
    assert Path(report["scene_source"]).name == LUGRE_FADED_START.name
    assert report["window_s"] == [0.0, 20.0] and report["objective"] == selection["chosen"]
    assert Path(selection["calibration"].split("--scene ")[1].split()[0]).name == LUGRE_FADED_START.name
    for n, p in report["params"].items():
        assert get_param(raw, n) == pytest.approx(p["fitted"], rel=1e-9), n
    assert get_param(raw, "bit_rock.bristle_damping_velocity") == 1.0

    res = replay(rig_bag, LUGRE_FADED, ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, **DRIVE))
    g = goal_quantities(res)
    assert g["period_s"]["twin"] == pytest.approx(g["period_s"]["measured"], rel=0.05)
    assert g["peak_rpm_median"]["twin"] == pytest.approx(g["peak_rpm_median"]["measured"], rel=0.10)
    stall = (res.t_s >= STALL[0]) & (res.t_s <= STALL[1])
    assert np.mean(np.abs(res.outputs["bit_rpm"][stall]) < 1.0) > 0.85
    wr = float(np.mean(res.outputs["wob_n"][stall])) * get_param(raw, "bit_rock.bit_radius")
    assert g["stall_torque_nm"]["twin"] <= 1.001 * wr * get_param(raw, "bit_rock.mu_s")


@pytest.mark.slow
def test_committed_calibration_is_the_optimum_of_its_0_20_s_fit(rig_bag):
    """The committed scene is where the documented fit (bags/README.md) ends: started at the committed
    values on the same 0-20 s objective, one more trust-region step (a fresh finite-difference
    Jacobian and its Gauss-Newton step) moves no parameter by more than its committed 1-sigma. A scene
    that is not the fit's optimum has a descent direction and moves. 8 replays of 20 s (the full fit
    takes ~29 and is not rerun here: the uncertainty is read from bags/ritto_run175_calibration.json)."""
    import json

    import yaml

    from drill_twin.bag.calibrate import calibrate
    from drill_twin.bag.replay import get_param

    report = json.loads((ROOT / "bags" / "ritto_run175_calibration.json").read_text())
    names = list(report["params"])
    committed = yaml.safe_load(CALIBRATED.read_text())
    start = {n: get_param(committed, n) for n in names}
    for n in names:
        assert start[n] == pytest.approx(report["params"][n]["fitted"], rel=1e-9), n
    res = calibrate(rig_bag, START, (0.0, 20.0), names, opts=ReplayOptions(outputs=["bit_rpm", "bit_torque_nm"],
                    **DRIVE), start=start, objective=report["objective"], diff_step=0.1, max_nfev=2, restarts=0,
                    uncertainty=False)
    assert res.cost_initial == pytest.approx(report["cost"], rel=1e-6)  # the same objective as the committed fit
    for i, n in enumerate(names):
        assert abs(res.fitted[i] - start[n]) < report["params"][n]["std_corrected"], n


@pytest.mark.parametrize("name, start, scene", [
    ("lugre_dwell", LUGRE_DWELL_START, LUGRE_DWELL),
    ("lugre_dwell_damped", LUGRE_DAMPED_START, LUGRE_DAMPED),
    ("lugre_dwell_slip", LUGRE_SLIP_START, LUGRE_SLIP)])
def test_lugre_dwell_fits_are_their_reports(name, start, scene):
    """The lugre_dwell round's scenes (session 6; bags/README.md) hold the fitted values of their 0-20 s reports,
    fitted from their start scenes with the objective their own 0-14 / 14-20 s selection chose; the start scenes
    differ from the lugre_dwell start only where bags/README.md says (the faded damping; D_c). No replay."""
    import json

    import yaml

    from drill_twin.bag.replay import get_param

    raw = yaml.safe_load(scene.read_text())
    assert raw["bit_rock"]["friction_law"] == "lugre_dwell"
    st = yaml.safe_load(start.read_text())
    assert st["bit_rock"]["friction_law"] == "lugre_dwell"
    report = json.loads((ROOT / "bags" / f"ritto_run175_{name}_calibration.json").read_text())
    selection = json.loads((ROOT / "bags" / f"ritto_run175_{name}_selection.json").read_text())
    assert Path(report["scene_source"]).name == start.name
    assert report["window_s"] == [0.0, 20.0] and report["objective"] == selection["chosen"]
    assert Path(selection["calibration"].split("--scene ")[1].split()[0]).name == start.name
    for n, p in report["params"].items():
        assert get_param(raw, n) == pytest.approx(p["fitted"], rel=1e-9), n
    for key in ("stribeck_velocity", "bristle_damping_velocity", "dwell_slip"):  # fixed: as the start scene
        assert get_param(raw, f"bit_rock.{key}") == pytest.approx(get_param(st, f"bit_rock.{key}"), rel=1e-12), key
    assert get_param(raw, "bit_rock.bristle_damping_velocity") == (1.0 if name != "lugre_dwell" else 0.0)
    assert get_param(raw, "bit_rock.dwell_slip") == (1e-2 if name == "lugre_dwell_slip" else 1e-3)


@pytest.mark.parametrize("name, start, scene", [
    ("rate_state", RATE_STATE_START, RATE_STATE),
    ("rate_state_aged", RATE_AGED_START, RATE_AGED)])
def test_rate_state_fits_are_their_reports(name, start, scene):
    """The rate_state round's scenes (session 7; bags/README.md) hold the fitted values of their 0-20 s reports,
    fitted from their start scenes with the objective their own 0-14 / 14-20 s selection chose; the keys not
    fitted are the start scene's. No replay."""
    import json

    import yaml

    from drill_twin.bag.replay import get_param

    raw = yaml.safe_load(scene.read_text())
    st = yaml.safe_load(start.read_text())
    assert raw["bit_rock"]["friction_law"] == st["bit_rock"]["friction_law"] == "rate_state"
    report = json.loads((ROOT / "bags" / f"ritto_run175_{name}_calibration.json").read_text())
    selection = json.loads((ROOT / "bags" / f"ritto_run175_{name}_selection.json").read_text())
    assert Path(report["scene_source"]).name == start.name
    assert report["window_s"] == [0.0, 20.0] and report["objective"] == selection["chosen"]
    assert Path(selection["calibration"].split("--scene ")[1].split()[0]).name == start.name
    assert sorted(report["params"]) == sorted(f"bit_rock.{k}" for k in ("mu_s", "mu_k", "rate_coefficient", "dwell_gain"))
    for n, p in report["params"].items():
        assert get_param(raw, n) == pytest.approx(p["fitted"], rel=1e-9), n
    for key in ("stribeck_velocity", "creep_velocity", "dwell_time", "dwell_slip", "stick_velocity", "viscous_friction"):
        assert get_param(raw, f"bit_rock.{key}") == pytest.approx(get_param(st, f"bit_rock.{key}"), rel=1e-12), key


def test_lugre_dwell_with_a_longer_memory_holds_the_stall_above_the_unaged_limit(rig_bag):
    """ritto_testrig_calibrated_lugre_dwell_slip.yaml (lugre_dwell, D_c 10 mrad; not selected): through the
    28.1-29.5 s stall the disc stays at rest holding more than the un-aged static limit W r mu_s that caps lugre
    (the aged level lets it), and no more than the level aged by the stall's dwell, W r (mu_s + dmu (1 -
    exp(-1.4 s / tau))) (bags/README.md: 3.54 N m against 2.79 and 3.95). One replay of 11 s."""
    import yaml

    from drill_twin.bag.replay import get_param

    raw = yaml.safe_load(LUGRE_SLIP.read_text())
    res = replay(rig_bag, LUGRE_SLIP, ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, **DRIVE))
    g = goal_quantities(res)
    stall = (res.t_s >= STALL[0]) & (res.t_s <= STALL[1])
    assert np.mean(np.abs(res.outputs["bit_rpm"][stall]) < 1.0) > 0.9
    wr = float(np.mean(res.outputs["wob_n"][stall])) * get_param(raw, "bit_rock.bit_radius")
    mu_s = get_param(raw, "bit_rock.mu_s")
    mu_aged = mu_s + get_param(raw, "bit_rock.dwell_gain") * -np.expm1(
        -(STALL[1] - STALL[0]) / get_param(raw, "bit_rock.dwell_time"))
    assert 1.1 * wr * mu_s < g["stall_torque_nm"]["twin"] <= 1.001 * wr * mu_aged
