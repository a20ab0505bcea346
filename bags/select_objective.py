"""Choose the calibration objective of the test-rig scene on 0-20 s only (no look at 20-30 s).

`drill-twin calibrate ... --window 0:14 --objective OBJ --out DIR/cal14_OBJ.yaml` for each objective (see
bags/README.md), then `python bags/select_objective.py run175.mcap DIR` replays each calibrated scene over
the held-out 14-20 s and scores the bit speed against the issue's goals that 14-20 s can test (the stall
torque goal needs the 28-29.5 s stall, inside the prediction window only):

    S = max(|period error| / 5 %, |median cycle peak error| / 10 %, |stick time error| / 5 points,
            bit-speed NRMSE / 0.35)

(period and peaks from stick-slip cycles, twin.stick_slip_cycles; stick time = share below 1 rpm)

lowest S wins; when several meet every goal (S <= 1) the lowest bit-speed RMSE among them wins. The rule
was fixed before any validation number was seen. Writes bags/ritto_run175_selection.json and .png.

The fitted parameters are the start scene's friction law's (LAW_PARAMS): the karnopp round (the committed
calibration) starts from config/scenes/ritto_testrig_identified.yaml, the karnopp_dwell round (not selected)
from ritto_testrig_identified_dwell.yaml:

    python bags/select_objective.py run175.mcap sel
    python bags/select_objective.py run175.mcap sel_dwell --start-scene \
        config/scenes/ritto_testrig_identified_dwell.yaml --out bags/ritto_run175_dwell_selection"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from drill_twin.bag.replay import ReplayOptions, replay
from drill_twin.errors import DrillTwinError

HERE = Path(__file__).resolve().parent
OBJECTIVES = ("features", "trajectory", "both")
GOALS = {"period_error_rel": 0.05, "peak_median_error_rel": 0.10, "below_1rpm_error_pp": 5.0, "nrmse": 0.35}
# the friction law only: shaft stiffness, damping and disc inertia are identified on 0-20 s beforehand
# (bag.torsional_id; config/scenes/ritto_testrig_identified.yaml)
LAW_PARAMS = {"karnopp": "bit_rock.mu_s bit_rock.mu_k bit_rock.stribeck_velocity",
              "karnopp_dwell": "bit_rock.mu_s bit_rock.mu_k bit_rock.stribeck_velocity bit_rock.dwell_gain",
              # rising static friction: the rise and its dwell time; stribeck_velocity fixed (it and mu_k
              # correlate -0.997 in the karnopp fit: only their combination is determined)
              "karnopp_rising": "bit_rock.mu_s bit_rock.mu_k bit_rock.dwell_gain bit_rock.dwell_time",
              # LuGre bristle law: the Stribeck levels and the bristle's stiffness and damping; stribeck_velocity
              # fixed (as for karnopp_rising), viscous_friction fixed at 0
              "lugre": "bit_rock.mu_s bit_rock.mu_k bit_rock.bristle_stiffness bit_rock.bristle_damping",
              # LuGre with an ageing static level (session 6): lugre's four and the rise and its time constant;
              # dwell_slip fixed at its default
              "lugre_dwell": "bit_rock.mu_s bit_rock.mu_k bit_rock.bristle_stiffness bit_rock.bristle_damping "
                             "bit_rock.dwell_gain bit_rock.dwell_time",
              # rate-and-state (session 7): the Stribeck levels, the direct effect a and the ageing b;
              # stribeck_velocity, creep_velocity, dwell_time, dwell_slip, stick_velocity fixed
              "rate_state": "bit_rock.mu_s bit_rock.mu_k bit_rock.rate_coefficient bit_rock.dwell_gain"}
START_SCENE = "config/scenes/ritto_testrig_identified.yaml"


def fail(msg: str) -> None:
    """A user error: one line on stderr, exit 2."""
    import sys

    print(f"error: {msg}", file=sys.stderr)
    raise SystemExit(2)


def law_params(start_scene: str) -> str:
    """The calibrated parameters (``--params`` of drill-twin calibrate) for the start scene's friction law."""
    import yaml

    try:
        law = yaml.safe_load(Path(start_scene).read_text())["bit_rock"]["friction_law"]
    except (OSError, KeyError, TypeError, yaml.YAMLError) as e:
        fail(f"cannot read bit_rock.friction_law from {start_scene}: {e}")
    if law not in LAW_PARAMS:
        fail(f"no parameter list for friction_law {law!r} of {start_scene} "
                         f"(known: {', '.join(LAW_PARAMS)})")
    return LAW_PARAMS[law]


def goal_metrics(res) -> dict:
    """The goal quantities of a replay's bit speed (twin vs measured, inside its window)."""
    m = res.metrics["bit_rpm"]
    ss = m["stick_slip"]
    sel = res.t_s >= res.info["window_s"][0] - 1e-9
    below = [100.0 * float(np.mean(np.abs(x[sel]) < 1.0)) for x in (res.outputs["bit_rpm"], res.measured["bit_rpm"])]
    return {"period_error_rel": ss["period_error_rel"], "peak_median_error_rel": ss["peak_median_error_rel"],
            "below_1rpm_error_pp": below[0] - below[1], "nrmse": m["nrmse"],
            "below_1rpm_pct": {"twin": below[0], "measured": below[1]},
            "period_s": {"twin": ss["predicted"]["period_s"], "measured": ss["measured"]["period_s"]},
            "peak_rpm_median": {"twin": ss["predicted"]["peak_rpm_median"],
                                "measured": ss["measured"]["peak_rpm_median"]}}
VALIDATION = (14.0, 20.0)


def score(m: dict) -> float:
    """Worst goal ratio of the bit-speed metrics (<= 1: every goal met)."""
    return max(abs(m[k]) / g for k, g in GOALS.items())


def choose(rows: dict) -> str:
    met = [o for o, r in rows.items() if r["score"] <= 1.0]
    if len(met) > 1:
        return min(met, key=lambda o: rows[o]["rmse_rpm"])
    return min(rows, key=lambda o: rows[o]["score"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bag")
    ap.add_argument("dir", help="folder with cal14_<objective>.yaml and .json (drill-twin calibrate --report)")
    ap.add_argument("--out", default=str(HERE / "ritto_run175_selection"), help="JSON/PNG path without suffix")
    ap.add_argument("--start-scene", default=START_SCENE,
                    help="the scene the 0-14 s fits started from; its bit_rock.friction_law gives the parameter "
                         f"list (default {START_SCENE}: karnopp)")
    a = ap.parse_args()
    params = law_params(a.start_scene)
    d = Path(a.dir)
    missing = [str(d / f"cal14_{o}.{e}") for o in OBJECTIVES for e in ("yaml", "json") if not (d / f"cal14_{o}.{e}").is_file()]
    if missing:
        fail(f"missing {', '.join(missing)} (drill-twin calibrate ... --out DIR/cal14_OBJ.yaml --report DIR/cal14_OBJ.json)")
    if not Path(a.bag).is_file():
        fail(f"bag {a.bag} does not exist")
    cals = {o: json.loads((d / f"cal14_{o}.json").read_text()) for o in OBJECTIVES}
    for obj, cal in cals.items():
        if list(cal["params"]) != params.split():
            fail(f"{d / f'cal14_{obj}.json'} fitted {' '.join(cal['params'])}, but the start scene "
                 f"{a.start_scene}'s law calibrates {params}: wrong --start-scene?")
    rows, results = {}, {}
    for obj in OBJECTIVES:
        try:
            res = replay(a.bag, d / f"cal14_{obj}.yaml", ReplayOptions(window=VALIDATION, warmup_s=1.0, lowpass_hz=10.0))
        except DrillTwinError as e:
            fail(str(e))
        m = res.metrics["bit_rpm"]
        g = goal_metrics(res)
        cal = cals[obj]
        rows[obj] = {
            "score": score(g), "rmse_rpm": m["rmse"], **g,
            "bit_torque_rmse_nm": res.metrics["bit_torque_nm"]["rmse"],
            "fit_cost": cal.get("cost"), "fit_nfev": cal.get("nfev"),
            "fitted": {n: p["fitted"] for n, p in cal["params"].items()},
        }
        results[obj] = res
    chosen = choose(rows)
    report = {"fit_window_s": [0.0, VALIDATION[0]], "validation_window_s": list(VALIDATION),
              "calibration": f"drill-twin calibrate BAG --scene {a.start_scene} --window 0:14 "
                             "--lowpass 10 --outputs bit_rpm bit_torque_nm --objective OBJ --diff-step 0.1 "
                             "--max-nfev 20 --restarts 1 --params " + params,
              "validation": "drill-twin replay BAG --scene cal14_OBJ.yaml --window 14:20 --warmup 1 --lowpass 10",
              "rule": "lowest S = max(|period err|/0.05, |median peak err|/0.10, |below-1-rpm err|/5 pp, "
                      "NRMSE/0.35) of bit speed on the validation window; if several have S <= 1, lowest "
                      "bit-speed RMSE among them",
              "objectives": rows, "chosen": chosen}
    Path(a.out + ".json").write_text(json.dumps(report, indent=2) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(11, 3.6))
    r0 = results[chosen]
    ax.plot(r0.t_s, r0.measured["bit_rpm"], color="k", lw=0.9, label="measured")
    for obj, res in results.items():
        r = rows[obj]
        ax.plot(res.t_s, res.outputs["bit_rpm"], lw=0.8 if obj != chosen else 1.2,
                label=f"{obj}: S {r['score']:.2f}, RMSE {r['rmse_rpm']:.1f} rpm" + (" (chosen)" if obj == chosen else ""))
    ax.set_xlim(*VALIDATION)
    ax.set_ylim(-10, 240)   # room for the legend above the oscillation
    ax.set_xlabel("bag time (s)")
    ax.set_ylabel("bit speed (rpm)")
    ax.set_title("objective selection: calibrated on 0-14 s, validated on 14-20 s", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(a.out + ".png", dpi=100)
    plt.close(fig)
    for obj, r in rows.items():
        print(f"{obj:10s} S {r['score']:.3f}  period {100 * r['period_error_rel']:+.2f} %  median peak "
              f"{100 * r['peak_median_error_rel']:+.2f} %  below 1 rpm {r['below_1rpm_error_pp']:+.1f} pp  "
              f"NRMSE {r['nrmse']:.3f}  RMSE {r['rmse_rpm']:.2f} rpm")
    print(f"chosen: {chosen}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
