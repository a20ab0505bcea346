"""`drill-twin bag recover IN OUT`: rewrite a cut-short (killed recorder) or partly corrupt MCAP bag as a
complete, indexed one that rosbags and mcap-ros2 read."""
from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "bag", help="bag tools: recover a truncated or corrupt MCAP bag",
        description="Bag tools. `recover IN OUT` reads every message IN still holds (up to a cut, around "
                    "corrupt chunks) and writes OUT as a complete, indexed rosbag2 MCAP.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="example:\n  drill-twin bag recover killed.mcap recovered.mcap")
    sub = p.add_subparsers(dest="bag_command", metavar="TOOL", required=True)
    r = sub.add_parser("recover", help="rewrite a truncated/corrupt bag as a complete, indexed MCAP",
                       description="Rewrite the readable part of IN as OUT (written to a temporary file "
                                   "and renamed: IN and an existing OUT are never lost on failure).")
    r.add_argument("src", metavar="IN", help="the damaged MCAP bag")
    r.add_argument("dst", metavar="OUT", help="the MCAP bag to write")
    r.set_defaults(func=run_recover)


def run_recover(args) -> int:
    from drill_twin.bag.recover import recover

    res = recover(args.src, args.dst)
    print(f"{res.out}: {res.messages} messages on {res.topics} topics recovered"
          + (f" ({res.problem})" if res.problem else " (the input was complete)"))
    return 0
