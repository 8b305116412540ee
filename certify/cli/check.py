"""``certify check PROBLEM...``: enforce every file's requirements, optionally
against a baseline, and write the verdict for CI systems.

Exit status: 0 every requirement holds (and no metric regressed), 1 a
requirement fails or a metric dropped by more than ``--tolerance``, 2 bad
input (nothing is written), 3 inconclusive.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from certify.check import DesignCheck, ProblemCheck, design_check, overall_status
from certify.cli.common import ExitCode, exit_for
from certify.errors import CertifyError
from certify.problem import load_problem
from certify.vocabulary import Status


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value + 0.0:.6g}"                 # + 0.0: no "-0" for a zero margin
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


def format_baseline_lines(results: Sequence[DesignCheck], baseline: str,
                          tolerance: float) -> str:
    """The baseline comparison ``certify check --baseline`` prints after the table."""
    lines = [f"baseline {baseline} (tolerance {tolerance:.6g} relative):"]
    for d in results:
        if d.comparisons is None:
            lines.append(f"  {d.problem.path}: {d.baseline_note}")
            continue
        for c in d.comparisons:
            word = {Status.CERTIFIED: "ok", Status.NOT_CERTIFIED: "FAIL"}.get(
                c.status, c.status.value.upper())
            lines.append(f"  {d.problem.path}: {word}: {c.message}")
    return "\n".join(lines)


def _tolerance(args: argparse.Namespace) -> float:
    if args.tolerance is None:
        return 0.0
    if args.baseline is None:
        raise CertifyError("--tolerance needs --baseline FILE")
    try:
        value = float(args.tolerance)
    except ValueError:
        raise CertifyError(f"--tolerance must be a number >= 0 (relative, e.g. 0.01 for 1%), "
                           f"got {args.tolerance!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise CertifyError(f"--tolerance must be a finite number >= 0, got {args.tolerance!r}")
    return value


def _outputs(args: argparse.Namespace) -> dict[str, Path]:
    from certify.report.files import check_file_target

    outputs = {opt: Path(value) for opt, value in
               (("--json", args.json), ("--junit", args.junit), ("--summary", args.summary))
               if value is not None}
    seen: dict[str, str] = {}
    for option, path in outputs.items():
        check_file_target(option, path)
        key = str(path.resolve())
        if key in seen:
            raise CertifyError(f"{seen[key]} and {option} name the same file {path}")
        seen[key] = option
    return outputs


def run(args: argparse.Namespace) -> ExitCode:
    # Read every input and validate every option first: bad input means exit 2
    # and no output file touched.
    problems = [load_problem(p) for p in args.problems]
    if args.method:
        problems = [p.with_method(args.method) for p in problems]
    tolerance = _tolerance(args)
    outputs = _outputs(args)
    baseline = None
    if args.baseline is not None:
        from certify.baseline import load_baseline

        baseline = load_baseline(args.baseline)
    # the headline metrics go only into --json and the baseline comparison
    with_metrics = "--json" in outputs or baseline is not None
    results = [design_check(p, baseline, tolerance, with_metrics) for p in problems]
    code = exit_for(overall_status(r.status for r in results))
    rendered = _render(results, outputs, code, baseline.path if baseline else None,
                       tolerance if baseline else None)
    from certify.report.files import atomic_write

    # Outputs first: a write that fails is one error line (exit 2), no table.
    for option, path in outputs.items():
        atomic_write(path, rendered[option])
    print(format_check_table([r.check for r in results]))
    if baseline is not None:
        print(format_baseline_lines(results, baseline.path, tolerance))
    return code


def _render(results: Sequence[DesignCheck], outputs: dict[str, Path], code: ExitCode,
            baseline: str | None, tolerance: float | None) -> dict[str, bytes]:
    from certify import __version__

    out: dict[str, bytes] = {}
    if "--json" in outputs:
        from certify.report.certificate import dumps
        from certify.report.check_json import check_document

        out["--json"] = dumps(check_document(results, exit_code=int(code),
                                             generator=f"certify {__version__}",
                                             baseline=baseline, tolerance=tolerance))
    if "--junit" in outputs:
        from certify.report.junit import junit_xml

        out["--junit"] = junit_xml(results)
    if "--summary" in outputs:
        from certify.report.summary import summary_markdown

        out["--summary"] = summary_markdown(results, baseline=baseline,
                                            tolerance=tolerance).encode()
    return out
