"""Everything a report states about one problem, computed once.

The Markdown, the HTML, ``certificate.json`` and the plots are all views of
one :class:`ReportFacts`, so they cannot disagree.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from certify.check import ProblemCheck, check_problem
from certify.errors import ProblemError
from certify.metrics import Metric, design_metrics
from certify.problem import METHODS, Problem
from certify.queries import Answer, chebyshev, largest_box, margin, max_disturbance, max_eta
from certify.queries.geometry import BoxAnswer, ChebyshevAnswer, RegionAnswer, region_summary
from certify.queries.robustness import disturbance_direction
from certify.region import CertifiedRegion, certified_region
from certify.report.validation import Validation, validate

#: Multiples of the file's disturbance scale overlaid in the disturbance plot.
LEVEL_FACTORS: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5)
#: Scales overlaid when the file's disturbance bound is zero (force s·(1, 1, 0) N).
ZERO_FORCE_LEVELS: tuple[float, ...] = (0.0, 1.0, 2.0, 3.0)


@dataclass(frozen=True, eq=False)
class MethodFacts:
    """One bound method on this problem: its region, headline numbers and verdict."""

    region: CertifiedRegion
    summary: RegionAnswer
    chebyshev: ChebyshevAnswer
    box: BoxAnswer
    metrics: tuple[Metric, ...]
    check: ProblemCheck

    @property
    def name(self) -> str:
        return self.region.method.name


@dataclass(frozen=True, eq=False)
class DisturbanceLevel:
    """The certified region with the disturbance bound scale·f̂."""

    scale: float
    force: tuple[float, float, float]
    region: CertifiedRegion
    is_file_level: bool


@dataclass(frozen=True, eq=False)
class ReportFacts:
    """Everything a report says about one problem.

    Attributes
    ----------
    problem : Problem
    main : MethodFacts
        The problem's own method.
    answers : tuple of Answer
        Every query answer for the main method, in report order.
    methods : tuple of MethodFacts
        Every bound method that applies to the problem, in
        :data:`certify.problem.METHODS` order.
    inapplicable : tuple of (method, reason)
        The methods that do not (e.g. ``paper`` under non-ideal switching).
    levels : tuple of DisturbanceLevel
    validation : Validation
    """

    problem: Problem
    main: MethodFacts
    answers: tuple[Answer, ...]
    methods: tuple[MethodFacts, ...]
    levels: tuple[DisturbanceLevel, ...]
    validation: Validation
    inapplicable: tuple[tuple[str, str], ...] = ()

    @property
    def region(self) -> CertifiedRegion:
        return self.main.region


def method_facts(problem: Problem, method: str) -> MethodFacts:
    """Region, Chebyshev disc, largest box, metrics and requirement verdicts of ``method``."""
    region = certified_region(problem, method)
    return MethodFacts(region, region_summary(region), chebyshev(region), largest_box(region),
                       design_metrics(region), check_problem(problem.with_method(method), region))


def disturbance_levels(problem: Problem) -> tuple[DisturbanceLevel, ...]:
    """The main method's region at several disturbance bounds, the file's included."""
    direction = np.asarray(disturbance_direction(problem))
    own = float(max(problem.disturbance.force))
    scales = tuple(f * own for f in LEVEL_FACTORS) if own > 0 else ZERO_FORCE_LEVELS
    levels = []
    for s in scales:
        force = tuple(float(v) for v in s * direction)
        varied = problem.with_force(force)  # type: ignore[arg-type]
        levels.append(DisturbanceLevel(float(s), force, certified_region(varied),  # type: ignore[arg-type]
                                       bool(np.isclose(s, own))))
    return tuple(levels)


def report_answers(region: CertifiedRegion) -> tuple[Answer, ...]:
    """Every query answer (task queries over the requirement region, when there is one)."""
    out: list[Answer] = [region_summary(region), chebyshev(region), largest_box(region)]
    task = region.problem.requirements.region
    if task is not None:
        out += [max_eta(region, task), max_disturbance(region, task), margin(region, task)]
    return tuple(out)


def gather(problem: Problem, progress: Callable[[str], None] | None = None) -> ReportFacts:
    """Compute every fact of ``problem``'s report.

    Parameters
    ----------
    problem : Problem
    progress : callable, optional
        Called with the name of each stage as it starts.
    """
    step = progress or (lambda _stage: None)
    step("bound methods")
    main = method_facts(problem, problem.method)   # its errors are the problem's errors
    methods, inapplicable = [], []
    for name in METHODS:
        if name == problem.method:
            methods.append(main)
            continue
        try:
            methods.append(method_facts(problem, name))
        except ProblemError as exc:
            reason = str(exc).removeprefix(f"{problem.path}: ")
            inapplicable.append((name, reason))
    step("queries")
    answers = report_answers(main.region)
    step("disturbance levels")
    levels = disturbance_levels(problem)
    step("simulation")
    validation = validate(problem, [m.region for m in methods])
    return ReportFacts(problem, main, answers, tuple(methods), levels, validation,
                       tuple(inapplicable))
