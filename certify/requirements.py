"""Requirement verdicts: whether each requirement of a problem holds, as
``certify check`` judges it, computed as cheaply as is exact.

:func:`requirement_statuses` gives, requirement by requirement in ``certify
check``'s order, the verdict :func:`certify.check.check_problem` reaches, without
the margins it also reports: ``region`` by containment at the task's vertices,
``min_tension`` from the certified tension bound, ``area`` from the certified
measure, and ``disturbance_scale`` / ``reaching_rate`` settled directly at the
threshold where that is exact (:func:`scale_reaches`, :func:`eta_reaches`), by
the search ``certify check`` runs otherwise.  :func:`reaches` is the one rule
"value ≥ required" both use.  The parameter searches and the batch's ``pass``
metric judge designs with it; ``certify check`` reports margins with its own
searches, and the tests hold the two verdicts equal.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from certify.bounds import get_method
from certify.problem import Problem
from certify.queries.region import region_summary
from certify.queries.robustness import (
    CEILING,
    ETA_GRID,
    disturbance_direction,
    excess,
    max_disturbance,
    max_eta,
)
from certify.queries.tension import margin
from certify.sets import CertifiedSet
from certify.shapes import TaskRegion
from certify.tolerance import CERTIFY_TOL
from certify.vocabulary import Status
from certify.workspace import SET_KINDS

#: A threshold requirement on a largest certified value is settled directly when
#: the quantity is certified this far (relative) above the threshold: the search
#: ``certify check`` runs would end within its 1e-10 resolution of the supremum,
#: so at or above the threshold.
SHORTCUT_MARGIN = 1e-9

def scale_reaches(region: CertifiedSet, task: TaskRegion, required: float, contained: bool,
                   shortcuts: bool) -> Status:
    """``requirements.disturbance_scale``: the largest certified scale s of the force
    bound s·f̂ over ``task`` (:func:`~certify.queries.robustness.max_disturbance`)
    reaches ``required``.  ``contained``: whether ``region`` itself contains ``task``.

    Certification is monotone in s (robustness.py; the search ``certify check``
    runs relies on it), so the certified scales are [0, s*]: certified at
    required·(1 + 1e-9) (or at the search's ceiling) means the search, which ends
    within 1e-10 of s*, ends at or above ``required``; not certified at
    ``required`` means s* < required.  Only between the two is the search run.
    """
    if shortcuts:
        problem = region.problem
        fhat = np.asarray(disturbance_direction(problem))

        def certified_at(s: float) -> bool:
            force = tuple(float(f) for f in s * fhat)
            if force == problem.disturbance.force:
                return contained             # the problem's own set, already judged
            return excess(region, problem.with_force(force), task) <= 0

        if certified_at(min(required * (1 + SHORTCUT_MARGIN), CEILING)):
            return Status.CERTIFIED
        if not certified_at(required):
            return Status.NOT_CERTIFIED
    found = max_disturbance(region, task)
    return reaches(found.status, found.scale, required)


def eta_reaches(region: CertifiedSet, task: TaskRegion, required: float, contained: bool,
                 shortcuts: bool) -> Status:
    """``requirements.reaching_rate``: the largest certified η over ``task``
    (:func:`~certify.queries.robustness.max_eta`) reaches ``required``.
    ``contained``: whether ``region`` itself contains ``task``.

    ``max_eta``, from the design's own η when that is certified and inside its
    grid, only climbs: an own η ≥ ``required`` settles it.  Below ``required``, the
    certified η form an interval holding the own η (robustness.py's model, which
    its search relies on): required·(1 + 1e-9) certified settles it passing when
    the search climbs from the own η or scans a grid value of [own, required]
    (the search then ends within 1e-10 of the interval's end), ``required`` not
    certified settles it failing (every certified η lies below it).  The same
    holds about the largest grid value below ``required`` when it is certified
    (per-axis gains).  Any other case runs the search itself.
    """
    if shortcuts:
        problem = region.problem
        rates = problem.controller.reaching_rate
        own = float(rates[0])

        def certified_at(eta: float) -> bool:
            if (eta,) * 6 == rates:
                return contained             # the problem's own set, already judged
            return excess(region, problem.with_reaching_rate(eta), task) <= 0

        upper = required * (1 + SHORTCUT_MARGIN)
        if len(set(rates)) == 1 and certified_at(own):
            if ETA_GRID[0] < own < ETA_GRID[-1] and own >= required:
                return Status.CERTIFIED      # the search starts at the own η and only climbs
            if own < required:
                # [own, upper] certified, and the search scans a grid value in it or
                # climbs from own: it ends within 1e-10 of the interval's end
                if (upper < ETA_GRID[-1] and (own > ETA_GRID[0] or upper >= ETA_GRID[0])
                        and certified_at(upper)):
                    return Status.CERTIFIED
                if not certified_at(required):
                    return Status.NOT_CERTIFIED
        # A grid value g ≤ required certified (per-axis gains, or an own η that did
        # not settle it): the search's scan finds g's interval; [g, upper] certified
        # settles it passing, ``required`` not certified failing.
        below = ETA_GRID[ETA_GRID <= required]
        if len(below) and upper < ETA_GRID[-1] and certified_at(float(below[-1])):
            if certified_at(upper):
                return Status.CERTIFIED
            if not certified_at(required):
                return Status.NOT_CERTIFIED
    found = max_eta(region, task)
    return reaches(found.status, found.eta, required)


def reaches(status: Status, value: float | None, required: float) -> Status:
    """The verdict on "value ≥ required" (``certify check``'s, for every threshold
    requirement): inconclusive stays inconclusive; no number passes only when the
    value is unbounded (an empty answer fails)."""
    if status is Status.INCONCLUSIVE:
        return Status.INCONCLUSIVE
    if value is None:
        return Status.CERTIFIED if status is Status.UNBOUNDED else Status.NOT_CERTIFIED
    return Status.CERTIFIED if value - required >= 0 else Status.NOT_CERTIFIED


def requirement_statuses(problem: Problem, *, region: CertifiedSet | None = None,
                         shortcuts: bool = True) -> Iterator[tuple[str, Status]]:
    """Each requirement of ``problem`` and its verdict, in ``certify check``'s order,
    computed as it computes them (lazily: a caller may stop at the first failure).

    ``region``: containment of the task at its vertices; ``min_tension``: the
    certified tension bound (:func:`~certify.queries.margin`); ``area``: the
    certified measure; ``disturbance_scale`` and ``reaching_rate``: the largest
    certified value, settled directly at the threshold where that is exact
    (``shortcuts``; see :func:`scale_reaches`, :func:`eta_reaches`), otherwise by
    the search ``certify check`` runs.  ``region``: the problem's certified set by
    some method, when the caller has it (default: the problem's own method's).

    Raises
    ------
    NumericalError
        When a coefficient is not finite.
    ProblemError
        When the method cannot bound this problem (a sample time too long): once
        every requirement has held, as ``certify check`` would have refused it.
    """
    # certify check's certified_set(), not yet validated: a requirement that fails
    # builds only the pieces it looks at (validation comes last, below)
    if region is None:
        region = SET_KINDS[problem.motion.dimension](problem, get_method(problem.method))
    req = problem.requirements
    task = req.region
    verdicts: list[Status] = []

    def verdict(status: Status) -> Status:
        verdicts.append(status)
        return status

    if task is not None:
        # contains()'s verdict, without the clearance and witness it also computes
        ok = bool(region.violation(task) <= CERTIFY_TOL)
        yield "region", verdict(Status.CERTIFIED if ok else Status.NOT_CERTIFIED)
        if req.min_tension is not None:
            m = margin(region, task)
            status = Status.CERTIFIED if m.min_tension is not None else m.status
            yield "min_tension", verdict(reaches(status, m.min_tension, req.min_tension))
        if req.disturbance_scale is not None:
            yield "disturbance_scale", verdict(scale_reaches(
                region, task, req.disturbance_scale, ok, shortcuts))
        if req.reaching_rate is not None:
            yield "reaching_rate", verdict(eta_reaches(region, task, req.reaching_rate, ok,
                                                        shortcuts))
    if req.area is not None:
        summary = region_summary(region)
        area = summary.area if summary.status is Status.CERTIFIED else None
        yield "area", verdict(reaches(summary.status, area, req.area))
    if Status.NOT_CERTIFIED not in verdicts:
        # Nothing failed: certify check would also have had the method bound every
        # orthant (certified_set validates), refusing the problem when it cannot.
        region.validated()


def requirements_status(problem: Problem, *, region: CertifiedSet | None = None,
                        shortcuts: bool = True) -> Status:
    """``certify check``'s verdict over every requirement of ``problem``
    (:func:`certify.check.overall_status` of :func:`certify.check.check_problem`):
    NOT_CERTIFIED as soon as one fails, else INCONCLUSIVE if one is, else CERTIFIED."""
    seen = []
    for _, status in requirement_statuses(problem, region=region, shortcuts=shortcuts):
        if status is Status.NOT_CERTIFIED:
            return status
        seen.append(status)
    return Status.INCONCLUSIVE if any(s is not Status.CERTIFIED for s in seen) \
        else Status.CERTIFIED


def has_requirements(problem: Problem) -> bool:
    """Whether ``problem`` sets any requirement at all (else there is nothing to keep
    certified)."""
    req = problem.requirements
    return any(v is not None for v in (req.region, req.min_tension, req.disturbance_scale,
                                       req.reaching_rate, req.area))
