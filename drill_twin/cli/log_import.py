"""The LAS / DLIS side of `drill-twin import` (cli/bag_import.py registers the subcommand): its extra
options and the run for a well-log file, printing what the CSV import prints."""
from __future__ import annotations

import sys

from drill_twin.errors import InputError

EPILOG = """\
Well logs (FILE.las, LAS 2.0; FILE.dlis, DLIS / RP66 v1): the log must be time-indexed (index curve in
s, ms, min, ...); a depth-indexed log is refused (give --time-column CURVE if it carries a time curve).
Without --map, curves with a rig-sensor mnemonic are imported (HKLA/HKLD hookload, TQA/STOR surface
torque, RPMA/SRPM surface RPM, RPMB bit RPM, SWOB/WOBA/DWOB WOB, TOB bit torque, BPOS block position,
SPPA standpipe pressure, ROPA, DBTM, DMEA, ...; the table is drill_twin/bag/log_mnemonics.py); --map
MNEMONIC=TOPIC imports exactly the curves given, --unit MNEMONIC=UNIT overrides a unit in the file.
  drill-twin import run175.las --out run175.mcap
  drill-twin import run175.dlis --frame 60B --map RPMB=bit_rpm --map TQA=surface_torque --out run175.mcap
"""


def add_arguments(parser) -> None:
    """Options that only the log import has."""
    parser.add_argument("--frame", metavar="NAME",
                        help="DLIS: the frame to import when the file has several (default: the time-indexed one)")


def run(args) -> int:
    from drill_twin.bag.csv_import import parse_assignments
    from drill_twin.bag.log_import import import_log

    mapping = parse_assignments(args.maps, "--map") or None
    units = parse_assignments(args.units, "--unit")
    nulls = []
    for text in args.nulls or ():
        try:
            nulls.append(float(text))
        except ValueError:
            raise InputError(f"--null {text!r}: a well log's null value is a number (e.g. -999.25)") from None
    res = import_log(args.csv, args.out, mapping, units=units, time_curve=args.time_column,
                     frame=getattr(args, "frame", None), null_values=tuple(nulls), time_offset_s=args.time_offset,
                     max_time_s=args.max_time, progress=args.progress, compression=args.compression)
    return print_import_result(res, "null or non-finite samples")


def print_import_result(res, skipped_what: str) -> int:
    """What `drill-twin import` prints for a CSV or well-log import (notes on stderr; rows, time span and one
    line per imported column with its conversion, message count and `skipped_what` skipped). Returns 0."""
    for note in res.notes:
        print(f"note: {note}", file=sys.stderr)
    print(f"{res.out}: {res.rows} rows, {res.t_first_s:g} s to {res.t_last_s:g} s")
    for p in res.columns:
        skipped = res.skipped[p.topic]
        extra = f", {skipped} {skipped_what} skipped" if skipped else ""
        print(f"  {p.column} [{p.source_unit}] -> {p.topic} [{p.target_unit}] "
              f"(x{p.factor:.6g}): {res.messages[p.topic]} messages{extra}")
    return 0
