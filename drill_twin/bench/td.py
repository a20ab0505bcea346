"""`drill-twin bench td`: our soft-string T&D against the PyPI `torque-drag` (+ `well-profile`), same well.

Both codes run in one process on the same 5000 m build-and-hold well at 1 m stations (kick-off 500 m,
3 deg/30 m to 78.3 deg, hold; 5 in x 4.276 in pipe, 1.2 sg mud, 8.5 in hole, friction 0.25): trip out,
trip in and rotating off bottom with torque. Writes td.json, td.md and td.png to --out.
"""
from __future__ import annotations

import gc
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from drill_twin.bench.report import output_folder, write_report
from drill_twin.errors import InputError

NAME = "td"
HELP = "soft-string torque & drag vs the PyPI torque-drag package (goal: >= 20x faster, within 0.5 %)"
GOAL_SPEEDUP = 20.0
GOAL_AGREEMENT_PCT = 0.5

KICKOFF_M = 500.0
BUILD_DEG_PER_30M = 3.0
MAX_INC_DEG = 78.3
OD_IN, ID_IN, HOLE_IN = 5.0, 4.276, 8.5
MUD_SG, STEEL_SG = 1.2, 7.85
FRICTION = 0.25
PEER_G = 9.81  # torque_drag's gravity (ours is 9.80665)


def add_arguments(parser) -> None:
    parser.add_argument("--md", type=float, default=5000.0, metavar="M", help="total MD of the well, m (default 5000)")
    parser.add_argument("--repeats", type=int, default=15, metavar="N", help="timed repetitions of each side (default 15)")


def _eob_md(kickoff_m=KICKOFF_M) -> float:
    return kickoff_m + MAX_INC_DEG / BUILD_DEG_PER_30M * 30.0


def our_scene(total_md_m: float):
    """The peer's case as a drill_twin scene: one plain pipe (no tool joints), block weight 0.

    torque_drag weighs pipe as rho_steel * 9.81 * area, so the linear weight is given that way; the
    buoyancy factor (1 - rho_mud / rho_steel) is the same in both codes.
    """
    from drill_twin.scene import scene_from_dict

    inch = 0.0254
    area = np.pi / 4 * ((OD_IN * inch) ** 2 - (ID_IN * inch) ** 2)
    return scene_from_dict({
        "name": "bench_td",
        "well": {"profile": "build_and_hold", "kickoff_md": KICKOFF_M, "build_rate": f"{BUILD_DEG_PER_30M} deg/30m",
                 "max_inclination": f"{MAX_INC_DEG} deg", "total_md": total_md_m, "station_interval": 1.0},
        "hole": [{"type": "open", "bottom": total_md_m, "diameter": f"{HOLE_IN} in", "friction": FRICTION}],
        "string": [{"type": "drill_pipe", "length": "fill", "od": f"{OD_IN} in", "id": f"{ID_IN} in",
                    "linear_weight": STEEL_SG * 1000 * PEER_G * area, "density": STEEL_SG * 1000}],
        "fluid": {"density": f"{MUD_SG} sg"},
        "operation": {"rpm": 60, "block_weight": 0},
    })


def ours(scene, path=None):
    """Path (unless given) + segments + trip out, trip in, rotating: surface values and profiles."""
    from drill_twin.models.soft_string import SoftStringModel
    from drill_twin.well import WellPath

    path = path if path is not None else WellPath.from_spec(scene.well)
    model = SoftStringModel(scene, 1.0, path)
    return {op: model.run(op) for op in ("trip_out", "trip_in", "rotating")}


def peer_well(total_md_m: float):
    import well_profile

    return well_profile.get(total_md_m, profile="J", kop=KICKOFF_M, eob=_eob_md(), build_angle=MAX_INC_DEG)


def peer_td(trajectory):
    import torque_drag

    # friction as a LIST: given a scalar, torque_drag silently uses 0.24
    return torque_drag.calc(trajectory, {"pipe": {"od": OD_IN, "id": ID_IN, "shoe": trajectory[-1]["md"]},
                                         "odAnn": HOLE_IN},
                            {"rhof": MUD_SG, "rhod": STEEL_SG}, case="all",
                            fric=[FRICTION] * len(trajectory), torque_calc=True)


def _interleaved_times(fns: dict, repeats: int) -> dict[str, list[float]]:
    """Time each callable `repeats` times, taking turns, so machine load falls on all of them alike."""
    out = {name: [] for name in fns}
    gc_was_on = gc.isenabled()
    gc.disable()  # as timeit does: a collection triggered by one side must not land in the other's time
    try:
        _turns(fns, repeats, out)
    finally:
        if gc_was_on:
            gc.enable()
    return out


def _turns(fns: dict, repeats: int, out: dict) -> None:
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            out[name].append(time.perf_counter() - t0)


def _pct(a: float, b: float) -> float:
    return 100.0 * (a - b) / b


def measure(total_md_m: float = 5000.0, repeats: int = 15) -> dict:
    """Time both codes (first call and steady state) and compare their answers."""
    from drill_twin.well import WellPath

    scene = our_scene(total_md_m)
    t0 = time.perf_counter()
    first = ours(scene)  # numba kernels load from cache (or compile) here
    ours_first_s = time.perf_counter() - t0
    path = WellPath.from_spec(scene.well)

    well = peer_well(total_md_m)
    res = peer_td(well.trajectory)

    times = _interleaved_times({
        "ours_e2e": lambda: ours(scene),
        "ours_td": lambda: ours(scene, path),
        "peer_e2e": lambda: peer_td(peer_well(total_md_m).trajectory),
        "peer_td": lambda: peer_td(well.trajectory),
    }, repeats)
    t_ours_e2e, t_ours_td, t_peer_e2e, t_peer_td = (times[k] for k in ("ours_e2e", "ours_td", "peer_e2e", "peer_td"))

    # answers: surface values and the largest deviation along MD (peer stations are our nodes, 1 m apart)
    pairs = {"trip_out": "hoisting", "trip_in": "lowering", "rotating": "static"}
    md_peer = np.asarray(res.depth, float)
    agreement = {}
    for op, case in pairs.items():
        ours_f = first[op].force_n
        peer_f = np.asarray(res.force[case]) * 1e3
        on_peer = np.interp(md_peer, first[op].md_m, ours_f)
        agreement[f"{op}.hookload"] = {"ours_n": float(ours_f[0]), "peer_n": float(peer_f[0]),
                                       "diff_pct": _pct(float(ours_f[0]), float(peer_f[0])),
                                       "profile_max_diff_pct_of_peak": float(
                                           100 * np.max(np.abs(on_peer - peer_f)) / np.max(np.abs(peer_f)))}
    tq = first["rotating"].torque_nm
    peer_tq = np.asarray(res.torque["static"]) * 1e3
    agreement["rotating.torque"] = {"ours_nm": float(tq[0]), "peer_nm": float(peer_tq[0]),
                                    "diff_pct": _pct(float(tq[0]), float(peer_tq[0])),
                                    "profile_max_diff_pct_of_peak": float(
                                        100 * np.max(np.abs(np.interp(md_peer, first["rotating"].md_m, tq) - peer_tq))
                                        / np.max(np.abs(peer_tq)))}
    worst = max(abs(v["diff_pct"]) for v in agreement.values())

    med = statistics.median
    timing = {
        "ours_end_to_end_s": {"median": med(t_ours_e2e), "min": min(t_ours_e2e)},
        "ours_td_only_s": {"median": med(t_ours_td), "min": min(t_ours_td)},
        "ours_first_call_s": ours_first_s,
        "peer_end_to_end_s": {"median": med(t_peer_e2e), "min": min(t_peer_e2e)},
        "peer_td_only_s": {"median": med(t_peer_td), "min": min(t_peer_td)},
    }
    speedup_e2e = med(t_peer_e2e) / med(t_ours_e2e)
    speedup_td = med(t_peer_td) / med(t_ours_td)
    from importlib.metadata import version

    return {
        "bench": NAME,
        "well": {"total_md_m": total_md_m, "kickoff_md_m": KICKOFF_M, "build_deg_per_30m": BUILD_DEG_PER_30M,
                 "max_inclination_deg": MAX_INC_DEG, "stations": len(well.trajectory), "station_m": 1.0,
                 "pipe_od_in": OD_IN, "pipe_id_in": ID_IN, "hole_in": HOLE_IN, "mud_sg": MUD_SG,
                 "friction": FRICTION},
        "what_is_timed": {
            "end_to_end": "path from the profile parameters + T&D for trip out, trip in, rotating (with torque); "
                          "ours: WellPath + discretise + SoftStringModel.run x3; peer: well_profile.get + "
                          "torque_drag.calc(case='all', torque_calc=True)",
            "td_only": "the same with the path already built",
            "first_call": "ours, first end-to-end call in the process (numba cache load or compile)",
        },
        "repeats": repeats,
        "timing": timing,
        "speedup_end_to_end": speedup_e2e,
        "speedup_td_only": speedup_td,
        "agreement": agreement,
        "worst_surface_diff_pct": worst,
        "goals": {"speedup": GOAL_SPEEDUP, "agreement_pct": GOAL_AGREEMENT_PCT,
                  "speedup_met": bool(min(speedup_e2e, speedup_td) >= GOAL_SPEEDUP),
                  "agreement_met": bool(worst <= GOAL_AGREEMENT_PCT)},
        "versions": {"torque-drag": version("torque-drag"), "well-profile": version("well-profile"),
                     "numba": version("numba"), "numpy": version("numpy"), "python": platform.python_version()},
        "machine": {"processor": platform.processor() or platform.machine(), "system": platform.platform()},
    }


def markdown(r: dict) -> str:
    t = r["timing"]
    ms = lambda s: f"{1e3 * s:.2f}"  # noqa: E731
    lines = [
        f"# bench td: soft-string torque & drag vs torque-drag {r['versions']['torque-drag']}",
        "",
        f"Well: {r['well']['total_md_m']:.0f} m MD build-and-hold (kick-off {KICKOFF_M:.0f} m, "
        f"{BUILD_DEG_PER_30M:g} deg/30 m to {MAX_INC_DEG} deg), {r['well']['stations']} stations 1 m apart; "
        f"{OD_IN} in x {ID_IN} in pipe, {MUD_SG} sg mud, {HOLE_IN} in hole, friction {FRICTION}. "
        f"Median of {r['repeats']} runs each, taking turns in one process.",
        "",
        "| | ours, ms | torque-drag, ms | speed-up |",
        "|---|---:|---:|---:|",
        f"| end to end (path + 3 operations with torque) | {ms(t['ours_end_to_end_s']['median'])} | "
        f"{ms(t['peer_end_to_end_s']['median'])} | {r['speedup_end_to_end']:.1f}x |",
        f"| T&D only (path given) | {ms(t['ours_td_only_s']['median'])} | {ms(t['peer_td_only_s']['median'])} | "
        f"{r['speedup_td_only']:.1f}x |",
        f"| ours, first call in the process (numba cache load) | {ms(t['ours_first_call_s'])} | | |",
        "",
        "| quantity | ours | torque-drag | difference | max profile difference (% of peak) |",
        "|---|---:|---:|---:|---:|",
    ]
    for key, a in r["agreement"].items():
        unit, ours_v, peer_v = ("kN m", a["ours_nm"] / 1e3, a["peer_nm"] / 1e3) if "ours_nm" in a else \
            ("kN", a["ours_n"] / 1e3, a["peer_n"] / 1e3)
        lines.append(f"| {key} ({unit}) | {ours_v:.3f} | {peer_v:.3f} | {a['diff_pct']:+.3f} % | "
                     f"{a['profile_max_diff_pct_of_peak']:.3f} % |")
    g = r["goals"]
    lines += [
        "",
        f"Goals: >= {g['speedup']:g}x faster: {'met' if g['speedup_met'] else 'NOT met'}; "
        f"answers within {g['agreement_pct']:g} %: {'met' if g['agreement_met'] else 'NOT met'} "
        f"(worst surface difference {r['worst_surface_diff_pct']:.3f} %).",
        "",
        f"Machine: {r['machine']['system']}; Python {r['versions']['python']}, numba {r['versions']['numba']}, "
        f"numpy {r['versions']['numpy']}, well-profile {r['versions']['well-profile']}.",
        "Reproduce: `drill-twin bench td --out bench_out/td`",
        "",
    ]
    return "\n".join(lines)


def plot(r: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = r["timing"]
    groups = ["end to end", "T&D only"]
    ours_ms = [1e3 * t["ours_end_to_end_s"]["median"], 1e3 * t["ours_td_only_s"]["median"]]
    peer_ms = [1e3 * t["peer_end_to_end_s"]["median"], 1e3 * t["peer_td_only_s"]["median"]]
    x = np.arange(len(groups))
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.bar(x - 0.18, peer_ms, 0.36, label=f"torque-drag {r['versions']['torque-drag']} + well-profile")
    ax.bar(x + 0.18, ours_ms, 0.36, label="drill_twin (numba)")
    for i, (p, o) in enumerate(zip(peer_ms, ours_ms)):
        ax.text(i + 0.18, o, f"{p / o:.0f}x", ha="center", va="bottom", fontsize=9)
    ax.set_yscale("log")
    ax.set_xticks(x, groups)
    ax.set_ylabel("time per run, ms (median, log scale)")
    ax.set_title(f"soft-string T&D, {r['well']['total_md_m']:.0f} m well at 1 m stations")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(args) -> int:
    if args.repeats < 1:
        raise InputError(f"--repeats {args.repeats}: must be at least 1")
    if not args.md >= 2000.0:
        raise InputError(f"--md {args.md:g}: the well must reach past the end of build ({_eob_md():g} m); use >= 2000")
    out = output_folder(args.out)
    r = measure(args.md, args.repeats)
    write_report(out, "td", r, markdown, plot)
    return 0
