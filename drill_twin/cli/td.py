"""`drill-twin td SCENE.yaml`: soft-string torque and drag (Johancsik) for every rig operation of a scene.

Prints a table of surface values (hookload, surface torque, buckled MD ranges); `--json` gives the same
plus profiles along MD as one JSON object; `--plot` and `--broomstick` write PNG charts.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from drill_twin.errors import InputError, SolverError

DESCRIPTION = """\
Soft-string torque and drag (Johancsik et al. 1984) of the scene's string in its well, for every rig
operation: trip_out, trip_in, rotating (off bottom), drilling (rotating on bottom with the scene's WOB
and bit torque), sliding (on bottom, no rotation), back_reaming and reaming (axial motion while
rotating, friction split by slip direction). Hookload includes the scene's block weight. Compressed
parts are checked against sinusoidal (Dawson-Paslay) and helical (Chen) buckling limits, with the
vertical-hole limits of Wu & Juvkam-Wold as the floor.

Output units: hookload kN and surface torque kN m in the table; SI (N, N m, m) in --json."""

EPILOG = """\
examples:
  drill-twin td config/scenes/erd_build_hold.yaml
  drill-twin td config/scenes/horizontal.yaml --plot loads.png --broomstick broom.png
  drill-twin td config/scenes/erd_build_hold.yaml --json | python -m json.tool | head
JSON keys: surface.<operation>.{hookload_n, torque_nm, sinusoidal_buckling_md_m, helical_buckling_md_m},
profiles.md_m, profiles.<operation>.{force_n, torque_nm, normal_n_m}, profiles.buckling.{sinusoidal_limit_n,
helical_limit_n}, and broomstick.* when --broomstick is given. Scene errors exit with code 2."""

DEFAULT_FRICTIONS = "0.1,0.2,0.3,0.4"
BROOMSTICK_OPERATIONS = ("trip_out", "trip_in", "rotating")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "td", help="soft-string torque and drag: hookload and torque for every operation",
        description=DESCRIPTION, epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scene", metavar="SCENE.yaml", help="scene file (see config/scenes/)")
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units) instead of the table")
    p.add_argument("--plot", metavar="FILE.png", help="draw axial force, torque and buckling limits along MD")
    p.add_argument("--broomstick", metavar="FILE.png",
                   help="draw hookload against bit depth for a range of friction factors")
    p.add_argument("--segment", metavar="M", type=float, default=1.0,
                   help="longest segment of the soft-string model, m (default 1)")
    p.add_argument("--frictions", metavar="LIST", default=DEFAULT_FRICTIONS,
                   help=f"broomstick friction factors, comma separated (default {DEFAULT_FRICTIONS})")
    p.add_argument("--depth-step", metavar="M", type=float, default=100.0,
                   help="broomstick bit-depth step, m (default 100)")
    p.add_argument("--profile-step", metavar="M", type=float, default=10.0,
                   help="MD spacing of the --json profiles, m (default 10; 0 = every model node)")
    p.set_defaults(func=run)


# --------------------------------------------------------------------------------------------- compute

def _check_finite(name: str, md_m: np.ndarray, values: np.ndarray) -> None:
    bad = ~np.isfinite(values)
    if bad.any():
        k = int(np.argmax(bad))
        raise SolverError(f"soft-string {name} is not finite at MD {md_m[min(k, md_m.size - 1)]:g} m")


def analyse(scene, segment_m: float = 1.0):
    """Run every operation and its buckling check; returns (model, {op: (TDProfile, BucklingCheck)})."""
    from drill_twin.models.soft_string import SoftStringModel

    model = SoftStringModel(scene, segment_m)
    results = {}
    for name, prof in model.run_all().items():
        for field in ("force_n", "torque_nm"):
            _check_finite(f"{name} {field}", prof.md_m, getattr(prof, field))
        results[name] = (prof, model.buckling(prof))
    return model, results


def _ranges_json(ranges) -> list:
    return [[round(a, 3), round(b, 3)] for a, b in ranges]


def report(scene, model, results, profile_step_m: float = 10.0) -> dict:
    """The --json object: scene summary, surface values per operation and profiles along MD (SI units)."""
    nodes = model.nodes_md_m
    if profile_step_m > 0:
        grid = np.union1d(np.arange(nodes[0], nodes[-1], profile_step_m), [nodes[-1]])
    else:
        grid = nodes
    mids = model.segments.md_mid_m
    surface, profiles = {}, {"md_m": np.round(grid, 3).tolist()}
    any_buckling = None
    for name, (prof, buck) in results.items():
        surface[name] = {
            "hookload_n": prof.hookload_n,
            "torque_nm": prof.surface_torque_nm,
            "sinusoidal_buckling_md_m": _ranges_json(buck.sinusoidal_ranges_m),
            "helical_buckling_md_m": _ranges_json(buck.helical_ranges_m),
        }
        profiles[name] = {
            "force_n": np.round(np.interp(grid, nodes, prof.force_n), 3).tolist(),
            "torque_nm": np.round(np.interp(grid, nodes, prof.torque_nm), 3).tolist(),
            "normal_n_m": np.round(np.interp(grid, mids, prof.normal_n_m), 3).tolist(),
        }
        any_buckling = buck
    profiles["buckling"] = {
        "sinusoidal_limit_n": np.round(np.interp(grid, mids, any_buckling.sinusoidal_limit_n), 3).tolist(),
        "helical_limit_n": np.round(np.interp(grid, mids, any_buckling.helical_limit_n), 3).tolist(),
    }
    op = scene.operation
    return {
        "scene": scene.name,
        "source": scene.source,
        "bit_depth_m": op.bit_depth_m,
        "block_weight_n": op.block_weight_n,
        "wob_n": op.wob_n,
        "bit_torque_nm": op.bit_torque_nm,
        "rotary_speed_rpm": op.rotary_speed_rad_s * 60.0 / (2.0 * np.pi),
        "hook_speed_m_s": op.hook_speed_m_s,
        "segments": len(model.segments),
        "segment_m": float(model.segments.length_m.max()),
        "surface": surface,
        "profiles": profiles,
    }


def _fmt_ranges(ranges) -> str:
    return ", ".join(f"{a:.0f}-{b:.0f}" for a, b in ranges) if ranges else "-"


def table(scene, model, results) -> str:
    """Plain-text table of surface values, one row per operation."""
    op = scene.operation
    lines = [
        f"scene {scene.name}: bit at {op.bit_depth_m:.1f} m MD, {len(model.segments)} segments "
        f"(<= {model.segments.length_m.max():.2f} m), block weight {op.block_weight_n / 1e3:.1f} kN, "
        f"WOB {op.wob_n / 1e3:.1f} kN, bit torque {op.bit_torque_nm / 1e3:.2f} kN m, "
        f"{op.rotary_speed_rad_s * 60 / (2 * np.pi):.0f} rpm, hook speed {op.hook_speed_m_s * 60:.1f} m/min",
        f"{'operation':<13} {'hookload kN':>12} {'torque kN m':>12}  {'sinusoidal buckling MD m':<26} "
        f"{'helical buckling MD m'}",
    ]
    for name, (prof, buck) in results.items():
        lines.append(
            f"{name:<13} {prof.hookload_n / 1e3:>12.1f} {prof.surface_torque_nm / 1e3:>12.2f}  "
            f"{_fmt_ranges(buck.sinusoidal_ranges_m):<26} {_fmt_ranges(buck.helical_ranges_m)}"
        )
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------- plots

def _png_path(text: str, option: str) -> Path:
    path = Path(text)
    if path.suffix.lower() != ".png":
        raise InputError(f"{option} {text}: expected a file name ending in .png")
    if not path.parent.exists():
        raise InputError(f"{option} {text}: folder {path.parent} does not exist")
    return path


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_profiles(scene, model, results, path: Path) -> None:
    """Axial force (with the compressive buckling limits and flagged ranges) and torque along MD."""
    plt = _pyplot()
    fig, (ax_f, ax_t) = plt.subplots(1, 2, figsize=(11, 7), sharey=True)
    nodes = model.nodes_md_m
    mids = model.segments.md_mid_m
    colours = {"trip_out": "C0", "trip_in": "C1", "rotating": "C2", "drilling": "C3", "sliding": "C4",
               "back_reaming": "C5", "reaming": "C6"}
    buck = None
    for name, (prof, buck_k) in results.items():
        ax_f.plot(prof.force_n / 1e3, nodes, color=colours.get(name), label=name, lw=1.2)
        if np.any(prof.torque_nm != 0):
            ax_t.plot(prof.torque_nm / 1e3, nodes, color=colours.get(name), label=name, lw=1.2)
        for a, b in buck_k.sinusoidal_ranges_m:
            ax_f.axhspan(a, b, color=colours.get(name), alpha=0.08)
        for a, b in buck_k.helical_ranges_m:
            ax_f.axhspan(a, b, color=colours.get(name), alpha=0.18, hatch="//", fill=False)
        buck = buck_k
    ax_f.plot(-buck.sinusoidal_limit_n / 1e3, mids, "k--", lw=1, label="- sinusoidal limit")
    ax_f.plot(-buck.helical_limit_n / 1e3, mids, "k:", lw=1, label="- helical limit")
    ax_f.axvline(0.0, color="0.6", lw=0.8)
    # the limits grow without bound where the clearance vanishes (bit, stabilisers): frame the forces
    lo = min(min(p.force_n.min() for p, _ in results.values()), 0.0) / 1e3
    hi = max(max(p.force_n.max() for p, _ in results.values()), 0.0) / 1e3
    span = max(hi - lo, 1.0)
    ax_f.set_xlim(lo - 0.15 * span, hi + 0.05 * span)
    ax_f.set_xlabel("effective axial force, kN (tension +)")
    ax_f.set_ylabel("MD, m")
    ax_f.invert_yaxis()
    ax_f.legend(fontsize=8, loc="lower right")
    ax_f.set_title("axial force; shaded: buckled (sinusoidal light, helical hatched)", fontsize=9)
    ax_t.set_xlabel("torque, kN m")
    ax_t.set_title("torque", fontsize=9)
    if ax_t.lines:
        ax_t.legend(fontsize=8, loc="lower right")
    for ax in (ax_f, ax_t):
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{scene.name}: soft-string torque and drag (bit at {scene.operation.bit_depth_m:.0f} m MD)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def broomstick_depths(scene, step_m: float) -> np.ndarray:
    """Bit depths from just below the items under the top component down to the scene's bit depth."""
    below_top = sum(c.length_m for c in scene.string[:-1])
    bit = scene.operation.bit_depth_m
    start = np.ceil((below_top + 1.0) / step_m) * step_m
    if start >= bit:
        raise InputError(f"--depth-step {step_m:g}: no bit depth between the BHA ({below_top:g} m) and the bit ({bit:g} m)")
    return np.union1d(np.arange(start, bit, step_m), [bit])


def parse_frictions(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(f"--frictions {text!r}: expected comma-separated numbers such as {DEFAULT_FRICTIONS}") from None
    if not values or any(not 0 <= v <= 2 or v != v for v in values):
        raise InputError(f"--frictions {text!r}: expected friction factors between 0 and 2")
    return values


def plot_broomstick(scene, data: dict, path: Path) -> None:
    """Hookload against bit depth: trip out and trip in per friction factor, rotating (friction-free axially)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 7))
    depth = data["bit_depth_m"]
    for i, mu in enumerate(data["friction"]):
        c = f"C{i}"
        ax.plot(data["trip_out"][i] / 1e3, depth, color=c, lw=1.4, label=f"trip out, mu {mu:g}")
        ax.plot(data["trip_in"][i] / 1e3, depth, color=c, lw=1.4, ls="--", label=f"trip in, mu {mu:g}")
    ax.plot(data["rotating"][0] / 1e3, depth, color="k", lw=1.2, ls=":", label="rotating off bottom")
    ax.set_xlabel("hookload, kN (block weight included)")
    ax.set_ylabel("bit depth, m MD")
    ax.invert_yaxis()
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{scene.name}: broomstick chart")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------------------------- entry

def run(args) -> int:
    from drill_twin.scene import load_scene  # the model (numba) is imported only once the scene is valid

    if not (args.segment > 0 and np.isfinite(args.segment)):
        raise InputError(f"--segment {args.segment:g}: must be a positive length in m")
    if not args.depth_step > 0:
        raise InputError(f"--depth-step {args.depth_step:g}: must be a positive length in m")
    if not args.profile_step >= 0:
        raise InputError(f"--profile-step {args.profile_step:g}: must be 0 or a positive length in m")
    plot_path = _png_path(args.plot, "--plot") if args.plot else None
    broom_path = _png_path(args.broomstick, "--broomstick") if args.broomstick else None
    frictions = parse_frictions(args.frictions)

    scene = load_scene(args.scene)
    from drill_twin.scene.plausibility import print_warnings

    print_warnings(scene, "td")
    model, results = analyse(scene, args.segment)
    broom = None
    if broom_path is not None:
        from drill_twin.models.soft_string import broomstick

        broom = broomstick(scene, frictions, broomstick_depths(scene, args.depth_step), segment_m=args.segment)
        for op in BROOMSTICK_OPERATIONS:
            _check_finite(f"broomstick {op} hookload", broom["bit_depth_m"], broom[op].ravel())

    notes = sys.stderr if args.json else sys.stdout
    if args.json:
        out = report(scene, model, results, args.profile_step)
        out["warnings"] = [w.as_dict() for w in scene.warnings]
        if broom is not None:
            out["broomstick"] = {k: np.asarray(v).tolist() for k, v in broom.items()}
        json.dump(out, sys.stdout)
        sys.stdout.write("\n")
    else:
        print(table(scene, model, results))
    if plot_path is not None:
        plot_profiles(scene, model, results, plot_path)
        print(f"wrote {plot_path}", file=notes)
    if broom_path is not None:
        plot_broomstick(scene, broom, broom_path)
        print(f"wrote {broom_path}", file=notes)
    return 0
