"""`drill-twin bench twin`: real-time factor and bit-RPM error of the twin in sustained stick-slip.

The stick-slip scene (config/scenes/stick_slip_vertical_5000m.yaml: vertical well, 60 rpm, 120 kN,
start from rest through stiction) is cut to each string length; for each length a converged reference
runs with fine segments (2 m pipe, 1 m BHA) at rtol 1e-7, then every (segment length, rtol) pair of the
sweep runs in 10 ms frames. Error = RMS of the bit-RPM difference to the reference over the last 2/3 of
the run, divided by the reference's mean bit RPM. Goal: 5000 m, 10 m segments, RTF >= 30 on one core
with error <= 1 %.

Friction laws: the goal case again for each bit friction law (--laws; the scene's own is karnopp, the
smooth stick/slip law; eq19 is the paper's regularised law; lugre and lugre_dwell the bristle laws and rate_state, run with
the contact, ageing and creep of LAW_SETTINGS), each against its own reference, to show what a bit that really
sticks costs in steps and RTF. --wall-law picks the wall friction law of every run
(physics.wall_friction_laws; the vertical goal case has little wall contact, so it changes little there).

Lobed bit: the goal case again with a roller-cone bottom-hole profile (eq. 18, 3 lobes, amplitudes
--lobes in mm), each against its own reference with the same lobes, to show what the lobes and the bit
bounce they cause cost in steps and RTF. Writes twin.json, twin.md and twin.png to --out.
"""
from __future__ import annotations

import platform
import time
from pathlib import Path

import numpy as np
import yaml

from drill_twin.bench.report import output_folder, write_report

NAME = "twin"
HELP = "twin RTF and bit-RPM error vs a converged reference in stick-slip (goal: 5000 m, 10 m, RTF >= 30, <= 1 %%)"
GOAL_RTF = 30.0
GOAL_ERR_PCT = 1.0
SCENE = Path(__file__).resolve().parents[2] / "config" / "scenes" / "stick_slip_vertical_5000m.yaml"
# bit_rock values a law runs with on the goal case beyond the scene's own (mu_s, mu_k, stribeck_velocity): the
# bristle laws' contact (sigma0 100 /rad; sigma1 0.073 s/rad, critical for the 0.175 kg m^2 bit node) and
# lugre_dwell's ageing (a 0.03 rise with a 50 ms time constant), so each law runs with the physics it adds
LAW_SETTINGS = {
    "lugre": {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad"},
    "lugre_dwell": {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad", "dwell_gain": 0.03,
                    "dwell_time": "50 ms"},
    # rate_state: direct effect a 0.01 around 1 rpm, ageing b 0.005 (theta_c 10 ms, D_c 1 mrad), regularised
    # below w_r = stick_velocity 1e-3 rad/s (bags/rate_state_cost.py's second case)
    "rate_state": {"rate_coefficient": 0.01, "creep_velocity": "0.1 rad/s", "stick_velocity": "1e-3 rad/s",
                   "dwell_gain": 0.005, "dwell_time": "10 ms", "dwell_slip": "1 mrad"},
}


def add_arguments(p) -> None:
    p.add_argument("--lengths", default="1000,3000,5000,6000", help="string lengths in m, comma separated")
    p.add_argument("--segments", default="20,10,5", help="pipe segment lengths in m (BHA: half)")
    p.add_argument("--rtols", default="1e-3,1e-4,1e-5", help="relative tolerances")
    p.add_argument("--duration", type=float, default=30.0, help="simulated seconds per run")
    p.add_argument("--laws", default="karnopp,eq19,lugre,lugre_dwell,rate_state", help="bit friction laws of the friction-law "
                   "case (5000 m, 10 m segments, each rtol; the bristle laws with the contact and ageing of "
                   "LAW_SETTINGS); empty: skip")
    p.add_argument("--wall-law", default=None, help="wall friction law of every run (stribeck, karnopp; "
                   "default: the scene's, stribeck); the vertical 5000 m case has little wall contact")
    p.add_argument("--lobes", default="0,1,3", help="lobe amplitudes in mm of the lobed-bit case (3 lobes, "
                   "5000 m, 10 m segments, each rtol); empty: skip")


def goal_scene(length_m: float, lobe_amplitude_mm: float = 0.0, law: str | None = None, wall_law: str | None = None,
               bit_rock: dict | None = None):
    """The stick-slip scene cut to length_m, with a bit law (and its LAW_SETTINGS), a wall law, lobes, and any
    further bit_rock values (bit_rock: key -> scene value, after LAW_SETTINGS)."""
    from drill_twin.scene import scene_from_dict

    raw = yaml.safe_load(SCENE.read_text())
    if law:
        raw["bit_rock"]["friction_law"] = law
        raw["bit_rock"].update(LAW_SETTINGS.get(law, {}))
    raw["bit_rock"].update(bit_rock or {})
    if wall_law:
        raw.setdefault("model", {})["wall_friction_law"] = wall_law
    raw["bit_rock"]["lobes"] = 3
    raw["bit_rock"]["lobe_amplitude"] = f"{lobe_amplitude_mm} mm"
    raw["well"]["total_md"] = f"{length_m} m"
    raw["hole"][0]["bottom"] = f"{min(2000.0, 0.4 * length_m)} m"
    raw["hole"][1]["top"] = raw["hole"][0]["bottom"]
    raw["hole"][1]["bottom"] = f"{length_m} m"
    return scene_from_dict(raw, source=str(SCENE))


def _run(scene, duration, segment_m, rtol):
    from drill_twin.twin import Twin

    twin = Twin.from_scene(scene, segment_m=segment_m, bha_segment_m=segment_m / 2, rtol=rtol)
    twin.advance()  # warm-up frame (JIT specialisations)
    t0 = time.perf_counter()
    rec = twin.run(duration)
    wall = time.perf_counter() - t0
    return rec, wall, twin


def cpu_cost(scene, duration_s: float = 30.0, segment_m: float = 10.0, rtol: float = 1e-4) -> tuple:
    """CPU time (time.process_time, so the machine's other load does not enter) of one run of `scene` after a
    warm-up frame, with the twin's solver counters and its indicators: (cpu_s, stats, indicators)."""
    from drill_twin.twin import Twin

    twin = Twin.from_scene(scene, segment_m=segment_m, bha_segment_m=segment_m / 2, rtol=rtol)
    twin.advance()
    c0 = time.process_time()
    twin.run(duration_s)
    return time.process_time() - c0, twin.stats, twin.indicators()


def _sweep(length, lobe_mm, segments, rtols, duration, progress=None, law=None, wall_law=None) -> list[dict]:
    sc = goal_scene(length, lobe_mm, law, wall_law)
    law = sc.section("bit_rock").friction_law
    wall_law = sc.section("model").wall_friction_law
    ref, ref_wall, ref_twin = _run(sc, duration, 2.0, 1e-7)
    keep = ref["t_s"] > duration / 3
    ref_mean = float(np.mean(ref["bit_rpm"][keep]))
    rows = []

    def row(twin, rec, wall, seg, rtol, reference=False):
        err = float(np.sqrt(np.mean((rec["bit_rpm"][keep] - ref["bit_rpm"][keep]) ** 2)) / ref_mean)
        ind = twin.indicators()
        r = {"length_m": length, "lobe_mm": lobe_mm, "law": law, "wall_law": wall_law, "segment_m": seg, "rtol": rtol,
             "states": twin.model.neq, "stick_fraction": ind.stick_fraction,
             "rtf": duration / wall, "wall_s": wall, "bit_rpm_err_pct": 100 * err, "severity": ind.severity,
             "period_s": ind.period_s, "bounce": ind.bit_bounce_fraction, **twin.stats}
        if reference:
            r["reference"] = True
        return r

    for seg in segments:
        for rtol in rtols:
            rec, wall, twin = _run(sc, duration, seg, rtol)
            rows.append(row(twin, rec, wall, seg, rtol))
            if progress:
                progress(rows[-1])
    rows.append(row(ref_twin, ref, ref_wall, 2.0, 1e-7, reference=True))
    return rows


def measure(lengths, segments, rtols, duration, lobes=(), progress=None, laws=(), wall_law=None) -> dict:
    rows = []
    for length in lengths:
        rows += _sweep(length, 0.0, segments, rtols, duration, progress, wall_law=wall_law)
    by_law = []
    for law in laws:
        if law == goal_scene(5000.0).section("bit_rock").friction_law and 5000.0 in lengths and 10.0 in segments:
            by_law += [r for r in rows if r["length_m"] == 5000 and r["segment_m"] in (10.0, 2.0)]
        else:
            by_law += _sweep(5000.0, 0.0, [10.0], rtols, duration, progress, law=law, wall_law=wall_law)
    lobed = []
    for mm in lobes:
        lobed += _sweep(5000.0, mm, [10.0], rtols, duration, progress, wall_law=wall_law)
    goal = [r for r in rows if r["length_m"] == 5000 and r["segment_m"] == 10 and not r.get("reference")]
    met = any(r["rtf"] >= GOAL_RTF and r["bit_rpm_err_pct"] <= GOAL_ERR_PCT for r in goal)
    return {"bench": NAME, "duration_s": duration, "machine": platform.processor() or platform.machine(),
            "python": platform.python_version(), "goal": {"rtf": GOAL_RTF, "err_pct": GOAL_ERR_PCT, "met": met},
            "law": goal_scene(5000.0).section("bit_rock").friction_law,
            "wall_law": goal_scene(5000.0, wall_law=wall_law).section("model").wall_friction_law, "rows": rows, "lobed": lobed, "laws": by_law}


def markdown(r: dict) -> str:
    lines = [f"# bench twin ({r['duration_s']:g} s of stick-slip per run, 10 ms frames)", "",
             f"Goal: 5000 m, 10 m segments, RTF >= {GOAL_RTF:g} with bit-RPM error <= {GOAL_ERR_PCT:g} % "
             f"(bit friction law {r.get('law', '?')}, wall law {r.get('wall_law', 'stribeck')}): **{'met' if r['goal']['met'] else 'not met'}**", "",
             "| length m | segment m | rtol | states | RTF | bit-RPM err % | severity | period s | steps | rhs | jac |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for x in r["rows"]:
        tag = " (ref)" if x.get("reference") else ""
        lines.append(f"| {x['length_m']:g} | {x['segment_m']:g}{tag} | {x['rtol']:.0e} | {x['states']} | {x['rtf']:.1f} | "
                     f"{x['bit_rpm_err_pct']:.3f} | {x['severity']:.2f} | {x['period_s']:.2f} | {x['steps']} | "
                     f"{x['rhs_evals']} | {x['jac_evals']} |")
    if r.get("laws"):
        lines += ["", "## Bit friction laws: 5000 m, 10 m segments, each vs its own reference", "",
                  "| law | segment m | rtol | RTF | bit-RPM err % | stick fraction | severity | period s | steps | rhs | jac |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for x in r["laws"]:
            tag = " (ref)" if x.get("reference") else ""
            lines.append(f"| {x['law']} | {x['segment_m']:g}{tag} | {x['rtol']:.0e} | {x['rtf']:.1f} | "
                         f"{x['bit_rpm_err_pct']:.3f} | {x['stick_fraction']:.3f} | {x['severity']:.2f} | "
                         f"{x['period_s']:.2f} | {x['steps']} | {x['rhs_evals']} | {x['jac_evals']} |")
    if r.get("lobed"):
        lines += ["", "## Lobed bit (3 lobes, eq. 18): 5000 m, 10 m segments, each vs its own reference", "",
                  "| lobe mm | segment m | rtol | RTF | bit-RPM err % | bounce | severity | steps | rhs | jac |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for x in r["lobed"]:
            tag = " (ref)" if x.get("reference") else ""
            lines.append(f"| {x['lobe_mm']:g} | {x['segment_m']:g}{tag} | {x['rtol']:.0e} | {x['rtf']:.1f} | "
                         f"{x['bit_rpm_err_pct']:.3f} | {x['bounce']:.3f} | {x['severity']:.2f} | {x['steps']} | "
                         f"{x['rhs_evals']} | {x['jac_evals']} |")
    return "\n".join(lines) + "\n"


def plot(r: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    markers = "o^sv"
    lengths = sorted({x["length_m"] for x in r["rows"]})
    segs = sorted({x["segment_m"] for x in r["rows"] if not x.get("reference")}, reverse=True)
    for i, length in enumerate(lengths):  # colour: string length; marker: segment length
        for j, seg in enumerate(segs):
            pts = [x for x in r["rows"] if x["length_m"] == length and x["segment_m"] == seg and not x.get("reference")]
            ax.plot([max(p["bit_rpm_err_pct"], 1e-4) for p in pts], [p["rtf"] for p in pts],
                    marker=markers[j % len(markers)], ls="-", color=f"C{i}", label=f"{length:g} m, {seg:g} m segments")
    for k, mm in enumerate(sorted({x["lobe_mm"] for x in r.get("lobed", [])} - {0.0})):
        pts = [x for x in r["lobed"] if x["lobe_mm"] == mm and not x.get("reference")]
        ax.plot([max(p["bit_rpm_err_pct"], 1e-4) for p in pts], [p["rtf"] for p in pts], "D--",
                color=f"C{len(lengths) + k}", label=f"5000 m, 10 m, lobed bit {mm:g} mm")
    ax.axhline(GOAL_RTF, color="k", ls="--", lw=0.8)
    ax.axvline(GOAL_ERR_PCT, color="k", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("bit-RPM error, RMS / mean (%)")
    ax.set_ylabel("real-time factor")
    ax.legend(fontsize=8)
    ax.set_title("twin: RTF vs error in stick-slip (points: rtol 1e-3, 1e-4, 1e-5)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(args) -> int:
    from drill_twin.errors import InputError

    try:
        lengths = [float(v) for v in args.lengths.split(",")]
        segments = [float(v) for v in args.segments.split(",")]
        rtols = [float(v) for v in args.rtols.split(",")]
        lobes = [float(v) for v in args.lobes.split(",") if v.strip()]
        laws = [v.strip() for v in args.laws.split(",") if v.strip()]
    except ValueError as exc:
        raise InputError(f"bad list argument: {exc}") from None
    out = output_folder(args.out)
    import sys

    def progress(row):
        print(f"  {row['length_m']:g} m, {row['law']}, lobes {row['lobe_mm']:g} mm, {row['segment_m']:g} m, "
              f"rtol {row['rtol']:.0e}: "
              f"RTF {row['rtf']:.1f}, err {row['bit_rpm_err_pct']:.3f} %", file=sys.stderr, flush=True)

    from drill_twin.physics.friction_laws import BIT_FRICTION_LAWS

    from drill_twin.physics.wall_friction_laws import WALL_FRICTION_LAWS

    unknown = [v for v in laws if v not in BIT_FRICTION_LAWS]
    if unknown:
        raise InputError(f"--laws: unknown law(s) {', '.join(unknown)} (known: {', '.join(BIT_FRICTION_LAWS)})")
    if args.wall_law is not None and args.wall_law not in WALL_FRICTION_LAWS:
        raise InputError(f"--wall-law: unknown law {args.wall_law} (known: {', '.join(WALL_FRICTION_LAWS)})")
    r = measure(lengths, segments, rtols, args.duration, lobes, progress, laws, wall_law=args.wall_law)
    write_report(out, "twin", r, markdown, plot)
    return 0
