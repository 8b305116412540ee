"""``certify check PROBLEM...``: enforce every file's requirements."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from certify.check import ProblemCheck, check_problem
from certify.cli._common import ExitCode
from certify.problem import METHODS, load_problem
from certify.status import Status


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def format_check_table(checks: Sequence[ProblemCheck]) -> str:
    """The table ``certify check`` prints: one row per requirement per problem."""
    header = ("problem", "method", "requirement", "required", "certified", "margin", "result")
    rows = [header]
    for chk in checks:
        if not chk.results:
            rows.append((chk.problem.path, chk.method, "(none)", "-", "-", "-", "pass"))
        for r in chk.results:
            result = {Status.CERTIFIED: "pass", Status.NOT_CERTIFIED: "FAIL"}.get(
                r.status, r.status.value.upper())
            unit = f" {r.unit}" if r.unit and r.margin is not None else ""
            rows.append((chk.problem.path, chk.method, r.name, _fmt(r.required),
                         _fmt(r.certified), _fmt(r.margin) + unit, result))
    widths = [max(len(row[i]) for row in rows) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip()
             for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def check_exit_code(checks: Sequence[ProblemCheck]) -> ExitCode:
    statuses = [r.status for c in checks for r in c.results]
    if any(s is Status.NOT_CERTIFIED for s in statuses):
        return ExitCode.FAILED
    if any(s is not Status.CERTIFIED for s in statuses):
        return ExitCode.INCONCLUSIVE
    return ExitCode.OK


def cmd_check(args: argparse.Namespace) -> ExitCode:
    # Read every file first: bad input means exit 2 and no partial output.
    problems = [load_problem(p) for p in args.problems]
    if args.method:
        problems = [p.with_method(args.method) for p in problems]
    checks = [check_problem(p) for p in problems]
    print(format_check_table(checks))
    return check_exit_code(checks)


def add_parser(sub: Any) -> None:
    c = sub.add_parser("check", help="enforce every file's [requirements]")
    c.add_argument("problems", nargs="+", metavar="PROBLEM")
    c.add_argument("--method", choices=METHODS, help="override every file's bound method")
    c.set_defaults(run=cmd_check)
