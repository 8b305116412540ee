"""``certify check --json``: the design check, machine-readable.

``schema_version`` :data:`certify.baseline.SCHEMA_VERSION`, ``kind:
"certify-check"``; one entry per problem under ``problems``, each with the
keys of a baseline entry (``problem``, ``method``, ``metrics``), so this file
also serves as a baseline.  Field by field in ``docs/reports.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from certify.baseline import KIND_CHECK, SCHEMA_VERSION, entry_dict, result_word
from certify.check import DesignCheck, overall_status
from certify.report.certificate import requirement_dict


def problem_entry(result: DesignCheck) -> dict[str, Any]:
    """One problem's requirements, metrics and baseline comparison."""
    check = result.check
    entry = entry_dict(result.problem, check.method, result.metrics)
    baseline: dict[str, Any] | None = None
    if result.comparisons is not None or result.baseline_note:
        baseline = {"compared": result.comparisons is not None, "note": result.baseline_note,
                    "comparisons": [c.to_dict() for c in result.comparisons or ()]}
    return {**entry, "result": result_word(result.status),
            "requirements": [{**requirement_dict(r), "message": r.message}
                             for r in check.results],
            "baseline": baseline}


def check_document(results: Sequence[DesignCheck], *, exit_code: int, generator: str,
                   baseline: str | None = None,
                   tolerance: float | None = None) -> dict[str, Any]:
    """The whole ``--json`` document."""
    status = overall_status(r.status for r in results)
    requirements = [r for d in results for r in d.check.results]
    comparisons = [c for d in results for c in d.comparisons or ()]
    return {
        "schema_version": SCHEMA_VERSION, "kind": KIND_CHECK, "generator": generator,
        "result": result_word(status), "exit_code": exit_code,
        "baseline_file": baseline, "tolerance": tolerance,
        "counts": {
            "problems": len(results),
            "requirements": len(requirements),
            "requirements_failed": sum(result_word(r.status) == "fail" for r in requirements),
            "requirements_inconclusive": sum(result_word(r.status) == "inconclusive"
                                             for r in requirements),
            "regressions": sum(c.regressed for c in comparisons),
        },
        "problems": [problem_entry(r) for r in results],
    }
