"""``certify tune PROBLEM --vary PATH=LO:HI ... (--maximize | --minimize) TARGET``.

Exit status: 0 a passing design is found (and verified), 1 none within the
bounds passes, 2 bad input, 3 inconclusive.
"""

from __future__ import annotations

import argparse
import json

from certify.cli.common import ExitCode, exit_for


def run(args: argparse.Namespace) -> ExitCode:
    from certify.problem import load_problem
    from certify.sweep.tune import parse_bound, tune

    bounds = tuple(parse_bound(text) for text in args.vary)
    problem = load_problem(args.problem)
    maximize = args.maximize is not None
    answer = tune(problem, bounds, args.maximize if maximize else args.minimize, maximize,
                  args.method, args.budget)
    if args.json:
        print(json.dumps({"problem": problem.path, "method": args.method or str(problem.method),
                          **answer.payload()}, indent=2))
    else:
        print(answer.summary())
        for name, value in answer.margins.items():
            print(f"  {name}: margin {'-' if value is None else f'{value + 0.0:.6g}'}")
    return exit_for(answer.status)
