"""`drill-twin import`: turn a logged rig time series (CSV; LAS and DLIS via cli/log_import.py) into an MCAP
bag that `replay` can drive."""
from __future__ import annotations

import argparse

from drill_twin.bag import topics as T
from drill_twin.cli import log_import
from drill_twin.errors import InputError

EPILOG = f"""\
Units come from the column names (`bit_torque_nm`, `top_speed_rpm`, `time_s`, `Hookload [klbf]`,
`WOB (kN)`), from a second header row of units, or from --unit. Each mapped column becomes a
std_msgs/msg/Float64 topic; TOPIC is a topic name (/...) or a quantity, which maps to
{T.MEASURED_PREFIX}<quantity> in its canonical unit:
""" + "\n".join(f"  {q.name:15s} {q.unit:5s} {q.description}" for q in T.QUANTITIES.values()) + """

Without --map, every column whose name is a known quantity (e.g. bit_speed, wob, hookload) is imported.
Example:
  drill-twin import run175.csv --map top_speed_rpm=top_drive_rpm --map bit_speed_rpm=bit_rpm \\
      --map bit_torque_nm=bit_torque --map wob_n=wob --out run175.mcap
"""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "import",
        help="convert a CSV time series of rig data into an MCAP bag (units converted to SI)",
        description="Convert logged rig data (CSV, units in column names or given) into a rosbag2-style "
                    "MCAP bag of std_msgs/msg/Float64 topics, ready for `drill-twin replay`.",
        epilog=EPILOG + "\n" + log_import.EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("csv", metavar="FILE", help="CSV file (one header row, then one row per time), or a "
                   "time-indexed well log FILE.las / FILE.dlis")
    p.add_argument("--map", action="append", metavar="COLUMN=TOPIC", dest="maps",
                   help="column to topic (/name) or quantity (e.g. bit_rpm); repeat for each column")
    p.add_argument("--out", required=True, metavar="BAG.mcap", help="bag file to write (overwritten)")
    p.add_argument("--time-column", metavar="NAME",
                   help="column holding time (seconds or ISO 8601); default: the column named time/t/timestamp")
    p.add_argument("--unit", action="append", metavar="COLUMN=UNIT", dest="units",
                   help="unit of a column whose name does not say it (pint syntax, e.g. klbf, kN*m, ft/h)")
    p.add_argument("--null", action="append", metavar="TEXT", dest="nulls",
                   help="cell text meaning 'no value' (e.g. -999.25); empty, nan, NA, null always are")
    p.add_argument("--time-offset", type=_number("--time-offset"), default=0.0, metavar="S",
                   help="seconds added to every time (e.g. to start a bag at an epoch time)")
    p.add_argument("--max-time", type=_number("--max-time"), metavar="S", help="import only rows with time <= S")
    p.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd", help="chunk compression")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar (default: on a terminal, for files over 1 MB)")
    log_import.add_arguments(p)
    p.set_defaults(func=run)


def _number(option: str):
    """argparse type: a finite number (a bad value is reported by the command as one line, exit 2)."""
    def parse(text):
        from drill_twin.scene.input_gate import finite_option

        return finite_option(text, option, unit="s")
    parse.__name__ = option
    return parse


def run(args) -> int:
    from drill_twin.bag.log_import import is_log_file

    if is_log_file(args.csv):
        return log_import.run(args)
    if args.frame is not None:
        raise InputError("--frame applies to DLIS files only")
    from drill_twin.bag.csv_import import DEFAULT_NULLS, import_csv, parse_assignments

    mapping = parse_assignments(args.maps, "--map") or None
    units = parse_assignments(args.units, "--unit")
    nulls = DEFAULT_NULLS + tuple(args.nulls or ())
    res = import_csv(args.csv, args.out, mapping, time_column=args.time_column, units=units, null_values=nulls,
                     time_offset_s=args.time_offset, max_time_s=args.max_time, progress=args.progress,
                     compression=args.compression)
    return log_import.print_import_result(res, "empty or non-finite cells")
