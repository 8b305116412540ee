"""``certify report``: build every file of each problem's report folder, then write
the folders atomically.

A folder ``<output>/<problem file stem>/`` holds ``index.md``, ``index.html``,
``certificate.json`` and each figure as ``<name>.png`` and ``<name>.svg``.
Every report is built in memory before anything is written, so a failure
(or bad input) leaves every previous report untouched.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from certify.errors import CertifyError
from certify.problem import Problem
from certify.report.certificate import certificate, dumps
from certify.report.facts import gather
from certify.report.files import atomic_folder, check_folder_target
from certify.report.plots import figures
from certify.report.progress import StatusLine
from certify.report.provenance import Provenance, provenance
from certify.report.render import render


def folder_name(problem: Problem) -> str:
    """The report folder of ``problem``: its file's stem."""
    return Path(problem.path).stem


def build_report(problem: Problem, prov: Provenance,
                 status: StatusLine | None = None, label: str = "") -> dict[str, bytes]:
    """Every file of ``problem``'s report: ``{file name: bytes}``."""
    line = status or StatusLine(quiet=True)

    def stage(name: str) -> None:
        line.update(f"certify report {label}{problem.path}: {name}")

    facts = gather(problem, progress=stage)
    stage("plots")
    images = figures(facts)
    stage("writing")
    files = {
        "index.md": render(facts, prov, images, "md").encode(),
        "index.html": render(facts, prov, images, "html").encode(),
        "certificate.json": dumps(certificate(facts, prov)),
    }
    for name, formats in images.items():
        for fmt, data in formats.items():
            files[f"{name}.{fmt}"] = data
    return files


def write_reports(problems: Sequence[Problem], output: Path, *,
                  status: StatusLine | None = None,
                  prov: Provenance | None = None) -> list[Path]:
    """Write one report folder per problem under ``output``; return the folders.

    Raises
    ------
    CertifyError
        Before anything is computed, when two problems would share a folder or
        ``output`` cannot be a folder.
    """
    output = Path(output)
    check_folder_target("-o", output)
    seen: dict[str, str] = {}
    for problem in problems:
        name = folder_name(problem)
        if name in seen:
            raise CertifyError(f"{seen[name]} and {problem.path} would both write "
                               f"{output / name}; rename one of them")
        seen[name] = problem.path
    run = prov or provenance()
    line = status or StatusLine(quiet=True)
    built = []
    try:
        for i, problem in enumerate(problems, 1):
            label = f"[{i}/{len(problems)}] " if len(problems) > 1 else ""
            built.append((output / folder_name(problem), build_report(problem, run, line, label)))
    finally:
        line.clear()
    for folder, files in built:
        atomic_folder(folder, files)
    return [folder for folder, _ in built]
