"""``certify report PROBLEM... [-o DIR]``: certification reports."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from certify.cli._common import ExitCode
from certify.problem import load_problem


def cmd_report(args: argparse.Namespace) -> ExitCode:
    from certify.report import write_reports

    problems = [load_problem(p) for p in args.problems]
    written = write_reports(problems, Path(args.output))
    for path in written:
        print(path)
    return ExitCode.OK


def add_parser(sub: Any) -> None:
    r = sub.add_parser("report", help="write a certification report per problem")
    r.add_argument("problems", nargs="+", metavar="PROBLEM")
    r.add_argument("-o", "--output", default="reports", help="output folder (default: reports)")
    r.set_defaults(run=cmd_report)
