"""`drill-twin calibrate BAG --scene SCENE --window T0:T1 --params NAME... --out SCENE_CALIBRATED.yaml`:
fit scene parameters to a bag window with scipy's least_squares and write the calibrated scene."""
from __future__ import annotations

import argparse
import sys

from drill_twin.errors import InputError

EPILOG = """\
Parameters are scene paths with values in SI: section.key (bit_rock.mu_d, bit_rock.a1, bit_rock.a2,
bit_rock.velocity_scale, model.structural_damping, model.torsional_damping, rig.speed_kp, ...) or
list items string[i].key / hole[i].key (string[1].shear_modulus: stiffness of a test-rig shaft,
string[0].density: inertia of its disc, hole[0].friction). Positive parameters are fitted in log space,
within three decades of the start value unless --bounds says otherwise.

Example (test rig, first 20 s, then predict the rest with `drill-twin replay --window 20:30`):
  drill-twin calibrate run175.mcap --scene config/scenes/ritto_testrig.yaml --window 0:20 \\
      --despike 0.011 --lowpass 20 --outputs bit_rpm bit_torque_nm \\
      --params bit_rock.mu_d bit_rock.a1 bit_rock.a2 model.structural_damping string[1].shear_modulus \\
      --out ritto_calibrated.yaml
"""


def register(subparsers) -> None:
    from drill_twin.cli.replay import add_drive_options

    p = subparsers.add_parser(
        "calibrate", help="fit scene parameters to a bag window (least squares) and write a calibrated scene",
        description="Fit chosen scene parameters so the twin, driven by the bag's setpoints, matches the bag's "
                    "measurements over a window; report the fit and its uncertainty (Jacobian at the optimum) "
                    "and write a scene `drill-twin replay` can use on another window.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("bag", metavar="BAG", help="MCAP bag file")
    p.add_argument("--window", required=True, metavar="T0:T1", help="fit window, seconds from the bag start")
    p.add_argument("--params", nargs="+", required=True, metavar="NAME", help="scene parameters to fit")
    p.add_argument("--start", action="append", metavar="NAME=VALUE", help="start value (SI) instead of the scene's")
    p.add_argument("--bounds", action="append", metavar="NAME=LO:HI", help="bounds of a parameter (SI)")
    p.add_argument("--out", required=True, metavar="SCENE.yaml", help="calibrated scene to write")
    p.add_argument("--max-nfev", type=int, default=60, metavar="N", help="most twin runs for the fit (default 60)")
    p.add_argument("--diff-step", type=float, default=3e-2, metavar="H",
                   help="relative finite-difference step of the Jacobian (default 0.03: stick-slip "
                        "trajectories are not smooth at smaller scales)")
    p.add_argument("--restarts", type=int, default=3, metavar="N",
                   help="restart the optimiser from its optimum up to N times while it still improves (default 3)")
    p.add_argument("--objective", choices=("trajectory", "features", "both"), default="trajectory",
                   help="trajectory: every frame; features: mean, std, 1st/99th percentile per sub-window "
                        "(robust to phase drift in stick-slip); both (default trajectory)")
    p.add_argument("--feature-window", type=float, default=2.0, metavar="S",
                   help="sub-window of the features objective (default 2 s)")
    p.add_argument("--json", action="store_true", help="print the calibration report as JSON")
    p.add_argument("--report", metavar="FILE.json", help="write the calibration report as JSON")
    p.add_argument("--plot", metavar="FILE.png", help="overlay plot of the calibrated twin over the window")
    add_drive_options(p)
    p.set_defaults(func=run)


def _bounds(items) -> dict:
    out = {}
    for item in items or []:
        try:
            k, v = item.split("=", 1)
            lo, hi = v.split(":", 1)
            out[k.strip()] = (float(lo), float(hi))
        except ValueError:
            raise InputError(f"--bounds {item!r}: expected NAME=LO:HI in SI") from None
    return out


def run(args) -> int:
    from drill_twin.bag.calibrate import calibrate, write_scene
    from drill_twin.bag.replay import plot_replay, replay
    from drill_twin.cli.replay import options_from_args, parse_params, parse_window, print_metrics

    window = parse_window(args.window)
    if window[0] is None or window[1] is None:
        raise InputError("--window needs both ends, T0:T1")
    opts = options_from_args(args, window)
    if args.max_nfev < 1:
        raise InputError("--max-nfev must be at least 1")
    res = calibrate(args.bag, args.scene, window, args.params, opts=opts, outputs=args.outputs,
                    start=parse_params(args.start), bounds=_bounds(args.bounds), max_nfev=args.max_nfev,
                    diff_step=args.diff_step, restarts=args.restarts, objective=args.objective,
                    feature_window_s=args.feature_window)
    write_scene(res, args.out)
    if args.report:
        from pathlib import Path

        Path(args.report).write_text(res.to_json())
    if args.plot:
        from dataclasses import replace

        after = replay(args.bag, args.out, replace(opts, params={}))
        plot_replay(after, args.plot, title=f"calibrated on {window[0]:g}-{window[1]:g} s")
    if args.json:
        print(res.to_json())
    else:
        print(f"calibrated {len(res.names)} parameter(s) on {window[0]:g}-{window[1]:g} s against "
              f"{', '.join(res.outputs)}: cost {res.cost_initial:.4g} -> {res.cost:.4g} in {res.nfev} runs"
              f"{'' if res.success else ' (NOT converged: ' + res.message + ')'}")
        for i, n in enumerate(res.names):
            print(f"  {n:32s} {res.initial[i]:.6g} -> {res.fitted[i]:.6g} +- {res.std_corrected[i]:.2g}")
        print("  after calibration (twin / measured):")
        print_metrics(res.metrics)
        print(f"wrote {args.out}", file=sys.stderr)
    return 0
