"""`drill-twin scene`: check a scene file, or print the scene format reference."""
from __future__ import annotations

import argparse

import numpy as np


def register(sub) -> None:
    p = sub.add_parser(
        "scene", help="check a scene file, or print the scene format reference",
        description="Validate SCENE.yaml (one line per mistake, exit 2) and summarise it in SI; with "
                    "--format, print the reference of every scene key (unit, default, allowed values) as "
                    "Markdown, generated from the loader's own field tables.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  drill-twin scene config/scenes/erd_build_hold.yaml\n  drill-twin scene --format",
    )
    p.add_argument("scene", nargs="?", help="scene YAML file")
    p.add_argument("--json", action="store_true", help="print the verdict and the plausibility warnings as JSON")
    p.add_argument("--format", action="store_true", help="print the scene format reference (Markdown)")
    p.set_defaults(func=run)


def run(args) -> int:
    from drill_twin.errors import InputError
    from drill_twin.scene import load_scene

    if args.format:
        from drill_twin.scene.reference import scene_reference_markdown

        print(scene_reference_markdown())
        return 0
    if not args.scene:
        raise InputError("give a scene file, or --format for the reference")
    s = load_scene(args.scene)
    op = s.operation
    if args.json:
        import json

        print(json.dumps({"scene": s.name, "valid": True, "warnings": [w.as_dict() for w in s.warnings]}, indent=2))
        return 0
    print(f"{s.name}: valid scene ({args.scene})")
    well = "survey" if s.well.survey is not None else s.well.profile.profile
    print(f"  well: {well}, total MD {s.well.total_md_m:.1f} m; hole sections: {len(s.hole)}")
    print(f"  string: {len(s.string)} components, {s.string_length_m:.1f} m, bit at {op.bit_depth_m:.1f} m MD")
    for w in s.warnings:
        print(f"  warning: {w.text()}")
    for c in s.string:
        print(f"    {c.kind:<11} {c.length_m:9.1f} m  OD {c.od_m * 1000:6.1f} mm  ID {c.id_m * 1000:6.1f} mm  "
              f"{c.linear_mass_kg_m:7.2f} kg/m")
    print(f"  mud {s.fluid.density_kg_m3:.0f} kg/m^3; operation: {op.rotary_speed_rad_s * 30 / np.pi:.0f} rpm, "
          f"WOB {op.wob_n / 1e3:.1f} kN, block {op.block_weight_n / 1e3:.0f} kN")
    return 0
