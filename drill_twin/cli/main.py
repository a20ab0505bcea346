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
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DrillTwinError as exc:
        print(f"drill-twin {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"drill-twin {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
