"""The design check: evaluate a problem's ``[requirements]`` against its
certified region, each requirement with its required and certified values and
the margin by which it passes or fails; optionally compare the headline
metrics with a stored baseline (:mod:`certify.baseline`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from certify.baseline import Baseline, Comparison, compare
from certify.metrics import Metric, TaskAnswers, design_metrics, task_answers
from certify.problem import Problem
from certify.queries import contains, margin, max_disturbance, max_eta, region_summary
from certify.requirements import reaches
from certify.sets import CertifiedSet
from certify.vocabulary import Status
from certify.workspace import certified_set


@dataclass(frozen=True)
class RequirementResult:
    """One requirement of one problem.

    Attributes
    ----------
    name : str
        ``region``, ``min_tension``, ``disturbance_scale``, ``reaching_rate`` or ``area``.
    required, certified : float or str or None
        What the file asks and what the method certifies (None when inconclusive).
    margin : float or None
        certified − required, in the requirement's unit (for ``region``: the
        distance, m, by which the region clears the certified boundary; negative
        when it pokes out).
    status : Status
        CERTIFIED (passes), NOT_CERTIFIED (fails) or INCONCLUSIVE.
    unit : str
    """

    name: str
    required: float | str
    certified: float | str | None
    margin: float | None
    status: Status
    unit: str
    detail: str = ""

    @property
    def passed(self) -> bool:
        return self.status is Status.CERTIFIED

    @property
    def message(self) -> str:
        """One line stating the required and the certified value, and the verdict."""
        unit = f" {self.unit}" if self.unit else ""
        if self.name == "region":
            if self.margin is None:
                found = ("inconclusive" if self.status is Status.INCONCLUSIVE else
                         f"{self.certified} (the certified set is empty where it lies: no "
                         "distance to its boundary)")
                return f"region {self.detail}: required to be certified, found {found}"
            how = ("clears the certified boundary by" if self.margin >= 0
                   else "pokes out of the certified region by")
            return (f"region {self.detail}: required to be certified, found {self.certified} "
                    f"(it {how} {abs(self.margin):.6g} m)")
        detail = f"; {self.detail}" if self.detail else ""
        required = f"required >= {_num(self.required)}{unit}"
        if self.status is Status.INCONCLUSIVE:
            return (f"{self.name}: {required}, certified: inconclusive (a solver failed or was "
                    f"inaccurate; nothing is claimed){detail}")
        if self.margin is None:
            return f"{self.name}: {required}, certified {self.certified}{detail}"
        return (f"{self.name}: {required}, certified {_num(self.certified)}{unit} "
                f"(margin {self.margin:+.6g}{unit}){detail}")


def _num(value: float | str | None) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class ProblemCheck:
    """Every requirement of one problem."""

    problem: Problem
    method: str
    results: tuple[RequirementResult, ...]

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.results)

    @property
    def status(self) -> Status:
        """The verdict over every requirement (:func:`overall_status`)."""
        return overall_status(r.status for r in self.results)


def overall_status(statuses: Iterable[Status]) -> Status:
    """NOT_CERTIFIED if anything fails, else INCONCLUSIVE if anything is not
    certified, else CERTIFIED (also for no statuses at all)."""
    seen = list(statuses)
    if any(s is Status.NOT_CERTIFIED for s in seen):
        return Status.NOT_CERTIFIED
    if any(s is not Status.CERTIFIED for s in seen):
        return Status.INCONCLUSIVE
    return Status.CERTIFIED


def _at_least(name: str, required: float, answer_status: Status, value: float | None,
              unit: str, detail: str) -> RequirementResult:
    status = reaches(answer_status, value, required)
    if answer_status is Status.INCONCLUSIVE:
        return RequirementResult(name, required, None, None, status, unit, detail)
    if value is None:
        # Unbounded values pass any finite requirement; an empty answer fails it.
        shown = "unbounded" if answer_status is Status.UNBOUNDED else answer_status.value
        return RequirementResult(name, required, shown, None, status, unit, detail)
    return RequirementResult(name, required, value, value - required, status, unit, detail)


def check_problem(problem: Problem, region: CertifiedSet | None = None,
                  known: TaskAnswers | None = None) -> ProblemCheck:
    """Evaluate every requirement of ``problem`` with its own bound method; ``known``
    holds the task answers of ``region`` when they were computed already."""
    region = region or certified_set(problem)
    req = problem.requirements
    results: list[RequirementResult] = []
    task = req.region
    if known is not None and task is not None:
        known.of(region, task)
    if task is not None:
        ans = contains(region, task)
        results.append(RequirementResult(
            "region", "certified", "certified" if ans.certified else "not certified",
            ans.margin, ans.status, "m",
            task.describe()))
    if req.min_tension is not None and task is not None:
        m = margin(region, task) if known is None else known.tension
        cable = f"cable {m.cable}" if m.cable else ""
        status = Status.CERTIFIED if m.min_tension is not None else m.status
        results.append(_at_least("min_tension", req.min_tension, status, m.min_tension, "N",
                                 cable))
    if req.disturbance_scale is not None and task is not None:
        d = max_disturbance(region, task) if known is None else known.disturbance
        results.append(_at_least("disturbance_scale", req.disturbance_scale, d.status, d.scale,
                                 "", "force bound scale s of s*f_hat"))
    if req.reaching_rate is not None and task is not None:
        e = max_eta(region, task) if known is None else known.reaching_rate
        results.append(_at_least("reaching_rate", req.reaching_rate, e.status, e.eta, "m/s^2",
                                 "largest eta on every axis"))
    if req.area is not None:
        r = region_summary(region)
        area = r.area if r.status is Status.CERTIFIED else None
        results.append(_at_least("area", req.area, r.status, area, region.measure_unit,
                                 f"certified {region.measure_name}"))
    return ProblemCheck(problem, region.method.name, tuple(results))


@dataclass(frozen=True)
class DesignCheck:
    """One problem's requirements, its headline metrics and, when a baseline was
    given, their comparison with it.

    Attributes
    ----------
    check : ProblemCheck
    metrics : tuple of Metric
    comparisons : tuple of Comparison, or None
        None when no baseline was given or the baseline has no entry for the problem.
    baseline_note : str
        Why there are no comparisons when a baseline was given, else "".
    """

    check: ProblemCheck
    metrics: tuple[Metric, ...]
    comparisons: tuple[Comparison, ...] | None = None
    baseline_note: str = ""

    @property
    def problem(self) -> Problem:
        return self.check.problem

    @property
    def status(self) -> Status:
        """Requirements and baseline comparisons together (:func:`overall_status`)."""
        statuses = [r.status for r in self.check.results]
        statuses += [c.status for c in self.comparisons or ()]
        return overall_status(statuses)


def design_check(problem: Problem, baseline: Baseline | None = None,
                 tolerance: float = 0.0, with_metrics: bool = True) -> DesignCheck:
    """Requirements, metrics and (with ``baseline``) the comparison, for ``problem``.

    Parameters
    ----------
    problem : Problem
    baseline : Baseline, optional
    tolerance : float
        Relative drop of a metric allowed before it fails (>= 0).
    with_metrics : bool
        Compute the headline metrics (their searches cost more than the
        requirements; a baseline needs them whatever this says).
    """
    region = certified_set(problem)
    task = problem.requirements.region
    measured = with_metrics or baseline is not None
    known = task_answers(region, task) if task is not None and measured else None
    result = check_problem(problem, region, known)
    metrics = design_metrics(region, known) if measured else ()
    if baseline is None:
        return DesignCheck(result, metrics)
    entry = baseline.find(problem)
    if entry is None:
        return DesignCheck(result, metrics, None,
                           f"no entry for this problem in {baseline.path}: not compared")
    return DesignCheck(result, metrics, compare(entry, metrics, tolerance))
