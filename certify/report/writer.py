"""``certify report``: build every file of each problem's report folder, then write
the folders atomically.

A folder ``<output>/<problem file stem>/`` holds ``index.md``, ``index.html``,
``certificate.json`` and each figure as ``<name>.svg``.
Every report is built in memory before anything is written, so a failure
(or bad input) leaves every previous report untouched.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from certify.errors import CertifyError
from certify.problem import Problem
from certify.report.certificate import certificate, dumps
from certify.report.facts import ReportFacts, gather
from certify.report.files import (
    atomic_folder,
    check_folder_name,
    check_folder_target,
    check_replaceable,
    recover_folder,
)
from certify.report.plots.output import draw_figures
from certify.report.progress import StatusLine
from certify.report.provenance import Provenance, provenance
from certify.report.render import render
from certify.report.view import ReportView
from certify.report.view_axis import AxisView
from certify.report.view_volume import VolumeView
from certify.report.view_xy import PlaneView
from certify.sets import CertifiedSet, IntervalSet, PlanarSet, VolumeSet
from certify.vocabulary import Status

#: The report view of each kind of certified set.
VIEWS: dict[type[CertifiedSet], type[ReportView]] = {
    IntervalSet: AxisView, PlanarSet: PlaneView, VolumeSet: VolumeView}


def report_view(facts: ReportFacts) -> ReportView:
    """The view of ``facts`` for the kind of its certified set."""
    return VIEWS[type(facts.region)](facts)


def folder_name(problem: Problem) -> str:
    """The report folder of ``problem``: its file's stem."""
    return Path(problem.path).stem


def build_report(problem: Problem, prov: Provenance, status: StatusLine | None = None,
                 label: str = "", *, simulate: bool = False) -> tuple[dict[str, bytes], Status]:
    """Every file of ``problem``'s report, ``{file name: bytes}``, and its verdict
    (the status of its requirements, as ``certify check`` gives it); ``simulate``
    adds the validation by simulation."""
    line = status or StatusLine(quiet=True)

    def stage(name: str) -> None:
        line.update(f"certify report {label}{problem.path}: {name}")

    facts = gather(problem, progress=stage, simulate=simulate)
    view = report_view(facts)
    stage("plots")
    specs = view.all_figures()
    images = draw_figures({spec.name: spec.draw for spec in specs},
                          {spec.name: spec.shared for spec in specs if spec.shared is not None})
    stage("writing")
    context = view.context(prov)
    files = {
        "index.md": render(context, images, "md").encode(),
        "index.html": render(context, images, "html").encode(),
        "certificate.json": dumps(certificate(facts, prov)),
    }
    for name, data in images.items():
        files[f"{name}.svg"] = data
    return files, facts.main.check.status


def _build_quietly(problem: Problem, prov: Provenance, simulate: bool
                   ) -> tuple[dict[str, bytes], Status]:
    """:func:`build_report` in a worker process (no status line there)."""
    return build_report(problem, prov, simulate=simulate)


def write_reports(problems: Sequence[Problem], output: Path, *,
                  status: StatusLine | None = None,
                  prov: Provenance | None = None,
                  workers: int = 1, simulate: bool = False) -> list[tuple[Path, Status]]:
    """Write one report folder per problem under ``output``; return each folder
    with its problem's verdict.

    ``simulate`` adds each report's validation by closed-loop simulation.

    ``workers`` > 1 builds the reports in that many processes at once (each report
    is independent and deterministic, so the files are the same); the folders are
    written only once every report is built.

    Raises
    ------
    CertifyError
        Before anything is computed, when two problems would share a folder, a
        folder name is not a plain name, an existing folder is not a certify
        report, or ``output`` cannot be a folder.
    """
    output = Path(output)
    check_folder_target("-o", output)
    seen: dict[str, str] = {}
    for problem in problems:
        name = folder_name(problem)
        check_folder_name(name, problem.path)
        recover_folder(output / name)
        check_replaceable(output / name)
        if name in seen:
            raise CertifyError(f"{seen[name]} and {problem.path} would both write "
                               f"{output / name}; rename one of them")
        seen[name] = problem.path
    run = prov or provenance()
    line = status or StatusLine(quiet=True)
    built = []
    try:
        if workers > 1 and len(problems) > 1:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            # forkserver: workers start from a clean process, never a fork of one with
            # threads (which can inherit a held lock)
            with ProcessPoolExecutor(max_workers=min(workers, len(problems)),
                                     mp_context=multiprocessing.get_context("forkserver")
                                     ) as pool:
                results = pool.map(_build_quietly, problems, [run] * len(problems),
                                   [simulate] * len(problems))
                for i, (problem, result) in enumerate(zip(problems, results, strict=True), 1):
                    line.update(f"certify report [{i}/{len(problems)}] {problem.path}: built")
                    built.append((output / folder_name(problem), result))
        else:
            for i, problem in enumerate(problems, 1):
                label = f"[{i}/{len(problems)}] " if len(problems) > 1 else ""
                built.append((output / folder_name(problem),
                              build_report(problem, run, line, label, simulate=simulate)))
    finally:
        line.clear()
    for folder, (files, _) in built:
        atomic_folder(folder, files)
    return [(folder, verdict) for folder, (_, verdict) in built]
