"""`drill-twin verify ancf [--json]`: run the ANCF beam's verification cases against their independent
references and print reference, ours and relative error per case (JSON keyed by case name)."""
from __future__ import annotations

import json
import sys

from drill_twin.errors import InputError

SUITES = {"ancf": "drill_twin.verify.ancf_cases"}


def _run(args):
    import importlib

    if args.suite not in SUITES:
        raise InputError(f"unknown suite {args.suite!r}; choose from {', '.join(SUITES)}")
    mod = importlib.import_module(SUITES[args.suite])
    names = args.case or None
    if names:
        bad = [n for n in names if n not in mod.CASES]
        if bad:
            raise InputError(f"unknown case(s) {', '.join(bad)}; choose from {', '.join(mod.CASES)}")
    results = mod.run_all(names)
    if args.json:
        json.dump(results, sys.stdout, indent=2)
        print()
    else:
        print(f"{'case':30s} {'reference':>14s} {'ours':>14s} {'rel_error':>10s}  ok   note")
        for name, r in results.items():
            ref = "-" if r["reference"] is None else f"{r['reference']:.6g}"
            ours = "-" if r["ours"] is None else f"{r['ours']:.6g}"
            err = "-" if r["rel_error"] is None else f"{r['rel_error']:.2e}"
            print(f"{name:30s} {ref:>14s} {ours:>14s} {err:>10s}  {'yes' if r['passed'] else 'NO ':4s} {r['note']}")
        n_ok = sum(r["passed"] for r in results.values())
        print(f"{n_ok}/{len(results)} cases within tolerance")
    return 0 if all(r["passed"] for r in results.values()) else 1


def register(subparsers):
    p = subparsers.add_parser(
        "verify",
        help="run verification cases against independent references",
        description="Run a physics verification suite: each case prints its independent reference value, "
        "our result and the relative error (absolute where the reference is 0). Exit status 1 if any case "
        "is outside its tolerance.",
    )
    p.add_argument("suite", choices=sorted(SUITES), help="which suite: ancf = the ANCF drillstring beam")
    p.add_argument("--json", action="store_true", help="print JSON keyed by case name instead of a table")
    p.add_argument("--case", action="append", help="run only this case (repeatable)")
    p.set_defaults(func=_run)
