"""``certify check --summary``: Markdown for a CI job summary page
(e.g. ``$GITHUB_STEP_SUMMARY``): the verdict, one table row per requirement
per problem, and the baseline comparison when there is one."""

from __future__ import annotations

from collections.abc import Sequence

from certify.baseline import result_word
from certify.check import DesignCheck, overall_status
from certify.report.markup import md_escape, text

_MARK = {"pass": "✅ pass", "fail": "❌ FAIL", "inconclusive": "⚠️ inconclusive"}


def _row(cells: Sequence[object]) -> str:
    return "| " + " | ".join(md_escape(text(c)) for c in cells) + " |"


def summary_markdown(results: Sequence[DesignCheck], *, baseline: str | None = None,
                     tolerance: float | None = None) -> str:
    """The job summary of a design check."""
    word = result_word(overall_status(r.status for r in results))
    reqs = [r for d in results for r in d.check.results]
    failed = sum(result_word(r.status) == "fail" for r in reqs)
    unsure = sum(result_word(r.status) == "inconclusive" for r in reqs)
    lines = [f"## certify check: {_MARK[word]}", "",
             f"{len(results)} problem file(s), {len(reqs)} requirement(s): "
             f"{len(reqs) - failed - unsure} pass, {failed} fail, {unsure} inconclusive.", "",
             "| problem | method | requirement | required | certified | margin | result |",
             "|---|---|---|---:|---:|---:|---|"]
    for d in results:
        path = d.problem.path
        if not d.check.results:
            lines.append(_row([path, d.check.method, "(none)", "-", "-", "-", "pass"]))
        for r in d.check.results:
            margin = "-" if r.margin is None else f"{text(r.margin)} {r.unit}".strip()
            lines.append(_row([path, d.check.method, r.name, r.required, r.certified, margin,
                               _MARK[result_word(r.status)]]))
    if baseline is not None:
        tol = text(tolerance or 0.0)
        lines += ["", f"### Baseline {md_escape(baseline)} (tolerance {tol}, relative)", "",
                  "| problem | metric | baseline | current | change | result |",
                  "|---|---|---:|---:|---:|---|"]
        for d in results:
            if d.comparisons is None:
                lines.append(_row([d.problem.path, "-", "-", "-", "-", d.baseline_note]))
                continue
            for c in d.comparisons:
                base = c.baseline.value if c.baseline.value is not None \
                    else c.baseline.status.replace("_", " ")
                now = c.current.value if c.current.value is not None \
                    else c.current.status.replace("_", " ")
                change = "-" if c.relative_change is None \
                    else f"{100 * c.relative_change:+.4g}%"
                lines.append(_row([d.problem.path, c.current.label, base, now, change,
                                   _MARK[result_word(c.status)]]))
        notes = [c.message for d in results for c in d.comparisons or () if c.regressed]
        if notes:
            lines += ["", "Regressions:", ""] + [f"- {md_escape(n)}" for n in notes]
    return "\n".join(lines) + "\n"
