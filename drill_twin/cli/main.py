"""`drill-twin` console entry point: one parser, one subcommand module per job."""
from __future__ import annotations

import argparse
import importlib
import sys

from drill_twin.errors import DrillTwinError

# Each module has `register(subparsers)` that adds its subcommand and sets `func`.
SUBCOMMAND_MODULES = [
    "drill_twin.cli.scene",
    "drill_twin.cli.td",
    "drill_twin.cli.bag_import",
    "drill_twin.cli.bench",
    "drill_twin.cli.simulate",
    "drill_twin.cli.verify",
    "drill_twin.cli.replay",
    "drill_twin.cli.calibrate",
    "drill_twin.cli.node",
    "drill_twin.cli.ros_msgs",
    "drill_twin.cli.bag",
    "drill_twin.cli.dashboard",
    "drill_twin.cli.sweep",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drill-twin",
        description=(
            "Real-time digital twin of a rotary drilling rig's drillstring. "
            "Run `drill-twin COMMAND --help` for each command."
        ),
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in SUBCOMMAND_MODULES:
        importlib.import_module(name).register(sub)
    for name, p in sub.choices.items():
        if name in STRICT_COMMANDS:
            p.add_argument("--strict", action="store_true",
                           help="treat the scene's plausibility warnings (implausible values) as errors")
    return parser


# Commands that load a scene take --strict (plausibility warnings become errors, scene/plausibility.py).
STRICT_COMMANDS = ("scene", "td", "simulate", "replay", "calibrate")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)  # option `type=` checks raise InputError: one line, not a usage dump
    except DrillTwinError as exc:
        print(f"drill-twin: error: {exc}", file=sys.stderr)
        return 2
    from drill_twin.scene.plausibility import STRICT

    STRICT.set(bool(getattr(args, "strict", False)))
    try:
        rc = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, inside the handler, not at interpreter exit
        return rc
    except DrillTwinError as exc:
        print(f"drill-twin {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"drill-twin {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `drill-twin td --json | head`: the reader left; say nothing more on stdout
        _silence_stdout()
        return 141


def _silence_stdout() -> None:
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
