"""``certify report PROBLEM... [-o DIR] [--method M] [--quiet]``: certification reports."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from certify.check import overall_status
from certify.cli.common import ExitCode, exit_for
from certify.problem import METHODS, load_problem


def cmd_report(args: argparse.Namespace) -> ExitCode:
    from certify.report.progress import StatusLine
    from certify.report.provenance import provenance
    from certify.report.writer import write_reports

    # Read every file (and the date) first: bad input means exit 2 and nothing written.
    problems = [load_problem(p) for p in args.problems]
    if args.method:
        problems = [p.with_method(args.method) for p in problems]
    prov = provenance()
    written = write_reports(problems, Path(args.output), status=StatusLine(quiet=args.quiet),
                            prov=prov)
    for path, _ in written:
        print(path / "index.html")
    # The verdict, as certify check gives it: a report of a failing design fails.
    return exit_for(overall_status(verdict for _, verdict in written))


def add_parser(sub: Any) -> None:
    r = sub.add_parser("report", help="write a certification report per problem")
    r.add_argument("problems", nargs="+", metavar="PROBLEM")
    r.add_argument("-o", "--output", default="reports",
                   help="output folder; one sub-folder per problem (default: reports)")
    r.add_argument("--method", choices=METHODS, help="override every file's bound method")
    r.add_argument("-q", "--quiet", action="store_true", help="no status line on stderr")
    r.set_defaults(run=cmd_report)
