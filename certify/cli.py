"""The ``certify`` command line.

Exit status (:class:`ExitCode`): 0 all certified / all requirements hold,
1 a requirement fails or the answer is negative, 2 bad input (nothing is
written), 3 an answer is inconclusive.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from enum import IntEnum
from pathlib import Path
from typing import Any

from certify.check import ProblemCheck, check_problem
from certify.errors import CertifyError
from certify.problem import METHODS, Problem, load_problem
from certify.queries import (
    Answer,
    chebyshev,
    contains,
    largest_box,
    margin,
    max_disturbance,
    max_eta,
    project,
    region_summary,
)
from certify.region import CertifiedRegion, certified_region
from certify.shapes import TaskRegion, parse_point, parse_region
from certify.status import Status


class ExitCode(IntEnum):
    """Process exit status, after pytest's ``ExitCode``."""

    OK = 0
    FAILED = 1
    USAGE_ERROR = 2
    INCONCLUSIVE = 3


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as a one-line message and exit 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        raise CertifyError(f"{self.prog}: {message}")


QUERY_KINDS = ("region", "chebyshev", "box", "max-eta", "max-disturbance", "margin",
               "project", "contains")
NEEDS_TASK = {"max-eta", "max-disturbance", "margin", "contains"}


def _task(args: argparse.Namespace, problem: Problem) -> TaskRegion:
    if args.region is not None:
        return parse_region(args.region, problem.motion.dimension)
    if problem.requirements.region is not None:
        return problem.requirements.region
    raise CertifyError(f"{problem.path}: query {args.kind} needs a region: give --region "
                       "or set requirements.region in the file")


def _answer(args: argparse.Namespace, problem: Problem, region: CertifiedRegion) -> Answer:
    kind = args.kind
    if kind == "project":
        if args.point is None:
            raise CertifyError("query project needs --point x,y")
        return project(region, parse_point(args.point, problem.motion.dimension))
    if kind in NEEDS_TASK:
        task = _task(args, problem)
        fn: dict[str, Callable[[CertifiedRegion, TaskRegion], Answer]] = {
            "max-eta": max_eta, "max-disturbance": max_disturbance,
            "margin": margin, "contains": contains}
        return fn[kind](region, task)
    simple: dict[str, Callable[[CertifiedRegion], Answer]] = {
        "region": region_summary, "chebyshev": chebyshev, "box": largest_box}
    return simple[kind](region)


def _exit_for(status: Status) -> ExitCode:
    if status is Status.CERTIFIED:
        return ExitCode.OK
    if status is Status.INCONCLUSIVE:
        return ExitCode.INCONCLUSIVE
    return ExitCode.FAILED


def cmd_query(args: argparse.Namespace) -> ExitCode:
    problem = load_problem(args.problem)
    if args.method:
        problem = problem.with_method(args.method)
    region = certified_region(problem)
    answer = _answer(args, problem, region)
    if args.json:
        print(json.dumps(answer.to_dict(), indent=2, allow_nan=False))
    else:
        print(answer.summary())
        if answer.status is not Status.CERTIFIED:
            print(f"status: {answer.status.value}")
        if args.kind == "region" and answer.status is Status.CERTIFIED:
            for piece in region.nonempty_pieces:
                verts = "; ".join(f"({x:.4g}, {y:.4g})" for x, y in piece.vertices + 0.0)
                print(f"  quadrant {list(piece.quadrant)}: {verts}")
    return _exit_for(answer.status)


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


def cmd_report(args: argparse.Namespace) -> ExitCode:
    from certify.report import write_reports

    problems = [load_problem(p) for p in args.problems]
    written = write_reports(problems, Path(args.output))
    for path in written:
        print(path)
    return ExitCode.OK


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="certify", description=(
        "Certify the set-points a sliding-mode controlled cable-suspended robot reaches with "
        "every cable in tension."))
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    q = sub.add_parser("query", help="answer one question about the certified region")
    q.add_argument("kind", choices=QUERY_KINDS)
    q.add_argument("problem", help="a TOML problem file")
    q.add_argument("--region", help="box:xmin,xmax,ymin,ymax or polygon:x1,y1;x2,y2;...")
    q.add_argument("--point", help="x,y (for project)")
    q.add_argument("--method", choices=METHODS, help="bound method (default: the file's)")
    q.add_argument("--json", action="store_true", help="one JSON object on stdout")
    q.set_defaults(run=cmd_query)

    c = sub.add_parser("check", help="enforce every file's [requirements]")
    c.add_argument("problems", nargs="+", metavar="PROBLEM")
    c.add_argument("--method", choices=METHODS, help="override every file's bound method")
    c.set_defaults(run=cmd_check)

    r = sub.add_parser("report", help="write a certification report per problem")
    r.add_argument("problems", nargs="+", metavar="PROBLEM")
    r.add_argument("-o", "--output", default="reports", help="output folder (default: reports)")
    r.set_defaults(run=cmd_report)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``certify`` console script."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return int(args.run(args))
    except CertifyError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return int(ExitCode.USAGE_ERROR)
    except BrokenPipeError:
        return int(ExitCode.OK)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
