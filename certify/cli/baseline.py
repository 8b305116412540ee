"""``certify baseline PROBLEM... -o FILE``: store the headline metrics for
``certify check --baseline``."""

from __future__ import annotations

import argparse
from pathlib import Path

from certify.cli.common import ExitCode
from certify.problem import load_problem
from certify.vocabulary import Status


def run(args: argparse.Namespace) -> ExitCode:
    from certify import __version__
    from certify.baseline import baseline_document, entry_dict
    from certify.metrics import design_metrics
    from certify.report.certificate import dumps
    from certify.report.files import atomic_write, check_file_target
    from certify.workspace import certified_set

    problems = [load_problem(p) for p in args.problems]
    if args.method:
        problems = [p.with_method(args.method) for p in problems]
    output = Path(args.output)
    check_file_target("-o", output)
    entries, inconclusive = [], False
    for problem in problems:
        region = certified_set(problem)
        metrics = design_metrics(region)
        inconclusive |= any(m.status == Status.INCONCLUSIVE for m in metrics)
        entries.append(entry_dict(problem, region.method.name, metrics))
        shown = ", ".join(f"{m.name} {m.value:.6g}" if m.value is not None
                          else f"{m.name} {m.status}" for m in metrics)
        print(f"{problem.path}: {shown}")
    atomic_write(output, dumps(baseline_document(entries, f"certify {__version__}")))
    print(f"wrote {output}")
    return ExitCode.INCONCLUSIVE if inconclusive else ExitCode.OK
