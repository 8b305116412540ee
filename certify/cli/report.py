"""``certify report PROBLEM... [-o DIR] [--method M] [--workers N] [--validate] [--quiet]``:
certification reports, built in ``--workers`` processes at once (default: the
core count); ``--validate`` adds validation by closed-loop simulation."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from certify.check import overall_status
from certify.cli.common import ExitCode, exit_for
from certify.problem import load_problem


def run(args: argparse.Namespace) -> ExitCode:
    from certify.report.progress import StatusLine
    from certify.report.provenance import provenance
    from certify.report.writer import write_reports

    # Read every file (and the date) first: bad input means exit 2 and nothing written.
    problems = [load_problem(p) for p in args.problems]
    if args.method:
        problems = [p.with_method(args.method) for p in problems]
    prov = provenance()
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    written = write_reports(problems, Path(args.output), status=StatusLine(quiet=args.quiet),
                            prov=prov, workers=workers, simulate=args.validate)
    for path, _ in written:
        print(path / "index.html")
    # The verdict, as certify check gives it: a report of a failing design fails.
    return exit_for(overall_status(verdict for _, verdict in written))
