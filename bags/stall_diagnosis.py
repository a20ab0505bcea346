"""Why the test-rig twin holds too little torque in the 28.1-29.5 s stall and sits too long below 1 rpm
(issue 10): measured against twin over the stuck spells of 0-20 s and 20-30 s, for one or more scenes.

    python bags/stall_diagnosis.py run175.mcap config/scenes/ritto_testrig_calibrated.yaml \
        config/scenes/ritto_testrig_calibrated_dwell.yaml --out bags/ritto_run175_stall_diagnosis

For each scene it replays 0-20 s and 20-30 s (warm-up 1 s, drive low-passed at 10 Hz, as the calibration)
and prints / writes (JSON, PNG):
- the issue's five goal quantities on 20-30 s (period and median cycle peak from cycles, time below 1 rpm,
  mean bit torque over the 28.1-29.5 s stall, bit-speed NRMSE);
- the time below 1 rpm inside the stall (28.05-29.5 s) and outside it, and the spells below 1 rpm outside
  it (count, median length): the rig's regular cycles touch zero and go, the twin's stick;
- the stall: when the disc is caught (first below 1 rpm from 27.95 s on), the shaft torque then
  (twin: its surface torque, the shaft's; rig: the held torque at 28.6 s minus k times the twist the top
  adds after, k = 3.45 N m/rad identified on 0-20 s), the wind-up the top adds after the catch (k times the
  imposed top angle to 28.3 s), the held torque and the twin's static limits W r mu_s (un-aged) and after
  the stall's 1.4 s dwell.
Nothing here is fitted or chosen; it reads 20-30 s only to diagnose.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from drill_twin.bag.replay import ReplayOptions, get_param, load_raw_scene, replay

STALL = (28.1, 29.5)  # the rig is stalled: disc at rest, torque held (bags/README.md)
STALL_SPAN = (28.05, 29.5)  # from the rig's catch to its break-away
K_SHAFT = 3.45  # N m/rad, identified on 0-20 s (bag.torsional_id; ritto_testrig_identified.yaml)
RPM = np.pi / 30.0


def spells(t: np.ndarray, rpm: np.ndarray, threshold: float = 1.0, merge_s: float = 0.005) -> list[tuple[float, float]]:
    """Spells (start, end) in which |rpm| < threshold; spells closer than merge_s are merged."""
    below = np.abs(np.asarray(rpm, float)) < threshold
    edges = np.diff(np.concatenate([[0], below.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    out: list[list[float]] = []
    for a, b in zip(starts, ends):
        if out and t[a] - out[-1][1] <= merge_s:
            out[-1][1] = float(t[b])
        else:
            out.append([float(t[a]), float(t[b])])
    return [(a, b) for a, b in out]


def static_limits(raw: dict, wr: float) -> dict:
    """The scene's static limit (N m) at W r = wr: un-aged and after the stall's dwell."""
    law = raw["bit_rock"].get("friction_law", "eq19")
    mu_s = get_param(raw, "bit_rock.mu_s")
    dwell = STALL[1] - STALL[0]
    aged = mu_s
    if law == "karnopp_dwell":
        aged = mu_s + get_param(raw, "bit_rock.dwell_gain") * np.log1p(dwell / get_param(raw, "bit_rock.dwell_time"))
    elif law == "karnopp_rising":
        g = get_param(raw, "bit_rock.dwell_time")
        aged = mu_s + get_param(raw, "bit_rock.dwell_gain") * dwell / (dwell + g)
    elif law == "lugre_dwell":
        aged = mu_s + get_param(raw, "bit_rock.dwell_gain") * -np.expm1(-dwell / get_param(raw, "bit_rock.dwell_time"))
    elif law == "rate_state":  # no static limit: Psi (the friction at the creep velocity v_c) fresh and aged
        aged = mu_s + get_param(raw, "bit_rock.dwell_gain") * np.log1p(dwell / get_param(raw, "bit_rock.dwell_time"))
    elif law == "eq19":
        return {"law": law, "unaged_nm": 0.0, "after_stall_dwell_nm": 0.0}
    return {"law": law, "unaged_nm": wr * mu_s, "after_stall_dwell_nm": wr * aged}


def goal_quantities(res) -> dict:
    """The issue's goal quantities of a 20-30 s replay, {"twin": ..., "measured": ...} each (NRMSE: one
    number); tests/test_replay_testrig.py holds them to the goals."""
    t = res.t_s
    sel = t >= res.info["window_s"][0] - 1e-9
    m = res.metrics["bit_rpm"]
    ss = m["stick_slip"]
    stall = (t >= STALL[0]) & (t <= STALL[1])
    below = {k: 100.0 * float(np.mean(np.abs(x[sel]) < 1.0))
             for k, x in (("twin", res.outputs["bit_rpm"]), ("measured", res.measured["bit_rpm"]))}
    held = {"twin": float(np.mean(res.outputs["bit_torque_nm"][stall])),
            "measured": float(np.mean(res.measured["bit_torque_nm"][stall]))}
    return {"period_s": {"twin": ss["predicted"]["period_s"], "measured": ss["measured"]["period_s"]},
            "peak_rpm_median": {"twin": ss["predicted"]["peak_rpm_median"],
                                "measured": ss["measured"]["peak_rpm_median"]},
            "below_1rpm_pct": below, "stall_torque_nm": held, "nrmse": m["nrmse"]}


def spell_stats(t, rpm, span=None) -> dict:
    sp = spells(t, rpm)
    if span is not None:
        sp = [s for s in sp if s[1] < span[0] or s[0] > span[1]]
    d = np.array([b - a + (t[1] - t[0]) for a, b in sp])
    return {"count": int(d.size), "total_s": float(d.sum()), "median_ms": 1e3 * float(np.median(d)) if d.size else None}


def stall_catch(res, raw) -> dict:
    t = res.t_s
    top = res.outputs["top_drive_rpm"] * RPM  # imposed top speed, rad/s
    out = {}
    for who, w, tq in (("twin", res.outputs["bit_rpm"], res.outputs["surface_torque_nm"]),
                       ("measured", res.measured["bit_rpm"], None)):
        # caught: first sample below 1 rpm from 27.95 s on; released: first above 5 rpm after 28.5 s (the
        # rig's sensor noise, +-1.5 rpm, splits its stall into spells below 1 rpm)
        i_c = int(np.searchsorted(t, 27.95)) + int(np.argmax(np.abs(w[t >= 27.95]) < 1.0))
        i_r = int(np.searchsorted(t, 28.5)) + int(np.argmax(np.abs(w[t >= 28.5]) > 5.0))
        t_c = float(t[i_c])
        i_3 = int(np.searchsorted(t, 28.3))
        dt = t[1] - t[0]
        windup = K_SHAFT * float(np.sum(top[i_c:i_3]) * dt)
        if tq is not None:
            shaft = float(tq[i_c])
        else:  # the rig: held torque at 28.6 s minus k times the twist added from the catch on (kinematics)
            i_6 = int(np.searchsorted(t, 28.6))
            meas_bit = res.measured["bit_rpm"] * RPM
            held = float(np.mean(res.measured["bit_torque_nm"][(t > 28.5) & (t < 28.7)]))
            shaft = held - K_SHAFT * float(np.sum(top[i_c:i_6] - meas_bit[i_c:i_6]) * dt)
        out[who] = {"caught_s": t_c, "released_s": float(t[i_r]), "shaft_torque_at_catch_nm": shaft,
                    "windup_after_catch_to_28.3_s_nm": windup}
    stall = (t >= STALL[0]) & (t <= STALL[1])
    wr = float(np.mean(res.outputs["wob_n"][stall])) * get_param(raw, "bit_rock.bit_radius")
    out["static_limit"] = static_limits(raw, wr)
    out["wob_r_nm"] = wr
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bag")
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--out", default=None, help="JSON/PNG path without suffix (default: print only)")
    a = ap.parse_args()
    opts = dict(warmup_s=1.0, lowpass_hz=10.0)
    report, runs = {}, {}
    for scene in a.scenes:
        raw, _ = load_raw_scene(scene)
        late = replay(a.bag, scene, ReplayOptions(window=(20.0, 30.0), **opts))
        early = replay(a.bag, scene, ReplayOptions(window=(0.0, 20.0), **opts))
        runs[scene] = (late, early)
        t = late.t_s
        inside = (t >= STALL_SPAN[0]) & (t <= STALL_SPAN[1])
        sel = t >= 20.0 - 1e-9
        below = {}
        for who, x in (("twin", late.outputs["bit_rpm"]), ("measured", late.measured["bit_rpm"])):
            b = np.abs(x) < 1.0
            below[who] = {"in_stall_s": float(np.sum(b & inside & sel) * (t[1] - t[0])),
                          "outside_stall_s": float(np.sum(b & ~inside & sel) * (t[1] - t[0]))}
        te = early.t_s
        report[scene] = {
            "goals_20_30": goal_quantities(late),
            "below_1rpm_20_30": below,
            "spells_outside_stall_20_30": {"twin": spell_stats(t[sel], late.outputs["bit_rpm"][sel], STALL_SPAN),
                                           "measured": spell_stats(t[sel], late.measured["bit_rpm"][sel], STALL_SPAN)},
            "spells_0_20": {"twin": spell_stats(te, early.outputs["bit_rpm"]),
                            "measured": spell_stats(te, early.measured["bit_rpm"])},
            "goals_0_20": {k: v for k, v in goal_quantities(early).items() if k != "stall_torque_nm"},
            "stall": stall_catch(late, raw),
        }
    for scene, r in report.items():
        g = r["goals_20_30"]
        print(f"{scene}:")
        print(f"  20-30 s goals (twin / measured): period {g['period_s']['twin']:.4f}/{g['period_s']['measured']:.4f} s "
              f"({100 * (g['period_s']['twin'] / g['period_s']['measured'] - 1):+.1f} %), median cycle peak "
              f"{g['peak_rpm_median']['twin']:.1f}/{g['peak_rpm_median']['measured']:.1f} rpm "
              f"({100 * (g['peak_rpm_median']['twin'] / g['peak_rpm_median']['measured'] - 1):+.1f} %), below 1 rpm "
              f"{g['below_1rpm_pct']['twin']:.1f}/{g['below_1rpm_pct']['measured']:.1f} % "
              f"({g['below_1rpm_pct']['twin'] - g['below_1rpm_pct']['measured']:+.1f} points), stall torque "
              f"{g['stall_torque_nm']['twin']:.2f}/{g['stall_torque_nm']['measured']:.2f} N m "
              f"({100 * (g['stall_torque_nm']['twin'] / g['stall_torque_nm']['measured'] - 1):+.1f} %), NRMSE {g['nrmse']:.3f}")
        print(f"  below 1 rpm 20-30 s: {json.dumps(r['below_1rpm_20_30'])}")
        print(f"  spells below 1 rpm outside the stall, 20-30 s: {json.dumps(r['spells_outside_stall_20_30'])}")
        print(f"  spells below 1 rpm, 0-20 s: {json.dumps(r['spells_0_20'])}")
        print(f"  stall: {json.dumps(r['stall'])}")
    if a.out is None:
        return
    Path(a.out + ".json").write_text(json.dumps(report, indent=2, default=float) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(13, 6.5), sharex="col")
    first_late, first_early = runs[a.scenes[0]]
    # 0-20 s: the longest measured spell below 1 rpm
    sp = spells(first_early.t_s, first_early.measured["bit_rpm"])
    a0, b0 = max(sp, key=lambda s: s[1] - s[0])
    for col, (res_of, span) in enumerate(((lambda r: r[0], (27.8, 29.8)), (lambda r: r[1], (a0 - 0.35, b0 + 0.35)))):
        r0 = res_of(runs[a.scenes[0]])
        m = (r0.t_s >= span[0]) & (r0.t_s <= span[1])
        ax[0, col].plot(r0.t_s[m], r0.outputs["top_drive_rpm"][m], color="0.6", lw=0.8, label="top (imposed, measured)")
        ax[0, col].plot(r0.t_s[m], r0.measured["bit_rpm"][m], color="k", lw=1.0, label="bit, measured")
        ax[1, col].plot(r0.t_s[m], r0.measured["bit_torque_nm"][m], color="k", lw=1.0, label="bit torque, measured")
        for scene in a.scenes:
            r = res_of(runs[scene])
            name = Path(scene).stem.replace("ritto_testrig_", "")
            line, = ax[0, col].plot(r.t_s[m], r.outputs["bit_rpm"][m], lw=0.9, label=f"bit, twin ({name})")
            ax[1, col].plot(r.t_s[m], r.outputs["bit_torque_nm"][m], lw=0.9, color=line.get_color(),
                            label=f"bit torque, twin ({name})")
            ax[1, col].plot(r.t_s[m], r.outputs["surface_torque_nm"][m], lw=0.7, ls=":", color=line.get_color(),
                            label=f"shaft torque, twin ({name})")
            if col == 0:
                lim = report[scene]["stall"]["static_limit"]
                ax[1, col].axhline(lim["after_stall_dwell_nm"], color=line.get_color(), lw=0.6, ls="--")
        ax[0, col].set_ylabel("speed (rpm)")
        ax[1, col].set_ylabel("torque (N m)")
        ax[1, col].set_xlabel("bag time (s)")
        for x in ax[:, col]:
            x.grid(alpha=0.3)
    ax[0, 0].set_title("the 28.1-29.5 s stall (dashed: each twin's static limit after a 1.4 s dwell)", fontsize=9)
    ax[0, 1].set_title(f"0-20 s: the rig's longest spell below 1 rpm ({1e3 * (b0 - a0):.0f} ms)", fontsize=9)
    ax[0, 0].legend(fontsize=7, loc="upper right")
    ax[1, 0].legend(fontsize=6, loc="lower right")
    fig.tight_layout()
    fig.savefig(a.out + ".png", dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
