"""A Markdown table of every query answer, per problem."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

from certify.problem import Problem
from certify.queries import (
    Answer,
    chebyshev,
    largest_box,
    margin,
    max_disturbance,
    max_eta,
    region_summary,
)
from certify.region import certified_region


def answers(problem: Problem) -> list[Answer]:
    """Every query answer for ``problem`` (task queries over its requirement region)."""
    region = certified_region(problem)
    out: list[Answer] = [region_summary(region), chebyshev(region), largest_box(region)]
    task = problem.requirements.region
    if task is not None:
        out += [max_eta(region, task), max_disturbance(region, task), margin(region, task)]
    return out


def render_markdown(problem: Problem) -> str:
    lines = [f"# {problem.name}", "", f"- problem file: `{problem.path}`",
             f"- source: {problem.source}", f"- method: `{problem.method}`", "",
             "| query | status | answer |", "|---|---|---|"]
    for a in answers(problem):
        lines.append(f"| {a.kind} | {a.status.value} | {a.summary().replace('|', '/')} |")
    return "\n".join(lines) + "\n"


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file and rename: never half-written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_reports(problems: Sequence[Problem], output: Path) -> list[Path]:
    """Write ``<output>/<file stem>/index.md`` per problem; return the paths."""
    written = []
    for problem in problems:
        path = output / Path(problem.path).stem / "index.md"
        atomic_write(path, render_markdown(problem).encode())
        written.append(path)
    return written
