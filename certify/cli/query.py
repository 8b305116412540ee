"""``certify query KIND PROBLEM``: one question about the certified region."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from certify import jsonout
from certify.cli.common import ExitCode, exit_for
from certify.errors import CertifyError, NumericalError
from certify.problem import Problem, load_problem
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
from certify.sets import CertifiedSet, PlanarSet
from certify.shapes import TaskRegion, parse_point, parse_region
from certify.vocabulary import Status
from certify.workspace import certified_set

NEEDS_TASK = {"max-eta", "max-disturbance", "margin", "contains"}
#: Queries over one parameter of the problem file (``--parameter PATH``), judged
#: against the file's own requirements (:mod:`certify.parameter_search`, imported
#: only when one is asked).
PARAMETER_SEARCHES = {"max-parameter": "max_parameter", "min-parameter": "min_parameter"}
#: Queries for which an unbounded answer is a positive one: a certified set
#: that is unbounded, a tolerated gain or disturbance larger than any.
UNBOUNDED_IS_POSITIVE = {"region", "max-eta", "max-disturbance"}

def _task(args: argparse.Namespace, problem: Problem) -> TaskRegion:
    if args.region is not None:
        return parse_region(args.region, problem.motion.dimension)
    if problem.requirements.region is not None:
        return problem.requirements.region
    raise CertifyError(f"{problem.path}: query {args.kind} needs a region: give --region "
                       "or set requirements.region in the file")


def _parameter_answer(args: argparse.Namespace, problem: Problem) -> Answer:
    kind = args.kind
    if args.parameter is None:
        raise CertifyError(f"query {kind} needs --parameter PATH: a dotted problem-file field "
                           "naming one number, e.g. robot.mass or disturbance.force[0]")
    if args.region is not None:
        raise CertifyError(f"query {kind} keeps every requirement of the file certified; "
                           "--region does not apply (edit requirements.region instead)")
    from certify import parameter_search

    search = getattr(parameter_search, PARAMETER_SEARCHES[kind])
    return search(problem, args.parameter)  # type: ignore[no-any-return]


def _answer(args: argparse.Namespace, problem: Problem, region: CertifiedSet) -> Answer:
    kind = args.kind
    if kind in PARAMETER_SEARCHES:
        return _parameter_answer(args, problem)
    if args.parameter is not None:
        raise CertifyError(f"--parameter is for query max-parameter and min-parameter, not "
                           f"{kind}")
    if kind == "project":
        if args.point is None:
            raise CertifyError("query project needs --point x,y")
        return project(region, parse_point(args.point, problem.motion.dimension))
    if kind in NEEDS_TASK:
        task = _task(args, problem)
        fn: dict[str, Callable[[CertifiedSet, TaskRegion], Answer]] = {
            "max-eta": max_eta, "max-disturbance": max_disturbance,
            "margin": margin, "contains": contains}
        return fn[kind](region, task)
    simple: dict[str, Callable[[CertifiedSet], Answer]] = {
        "region": region_summary, "chebyshev": chebyshev, "box": largest_box}
    return simple[kind](region)


def run(args: argparse.Namespace) -> ExitCode:
    problem = load_problem(args.problem)
    if args.method:
        problem = problem.with_method(args.method)
    region = certified_set(problem)
    try:
        answer = _answer(args, problem, region)
    except NumericalError as exc:
        if not args.json:
            raise
        # A JSON answer still: nothing is claimed, and it says why.
        print(jsonout.dumps({"kind": args.kind, "status": Status.INCONCLUSIVE.value,
                             "method": region.method.name, "problem": problem.name,
                             "problem_file": problem.path, "reason": str(exc)}, indent=2))
        return ExitCode.INCONCLUSIVE
    if args.json:
        print(jsonout.dumps(answer.to_dict(), indent=2))
    else:
        print(answer.summary())
        if answer.status is not Status.CERTIFIED:
            print(f"status: {answer.status.value}")
        if args.kind == "region" and isinstance(region, PlanarSet) \
                and answer.status is Status.CERTIFIED:
            for piece in region.nonempty_pieces:
                verts = "; ".join(f"({x:.4g}, {y:.4g})" for x, y in piece.vertices + 0.0)
                print(f"  quadrant {list(piece.orthant)}: {verts}")
    if answer.status is Status.UNBOUNDED and args.kind in UNBOUNDED_IS_POSITIVE:
        return ExitCode.OK
    return exit_for(answer.status)
