"""How much reaching rate, or disturbance, a task region tolerates.

Both are one-parameter searches.  A larger disturbance bound widens every
state interval every method uses (k = F/m + η grows with it), so certification
is monotone in the disturbance scale: doubling brackets the largest certified
value, bisection refines it.  In η it is monotone for ``paper`` and ``tight``
(η only enters k), but not for ``phase``, whose reaching-time bound
T̄ = λD̄/η grows as η shrinks: there the certified η form an interval, so the
search first scans a logarithmic grid of η for the largest certified value,
then bisects between it and the next grid value.  The value reported is the
largest one *verified*
certified (:meth:`certify.sets.CertifiedSet.violation` of the same kind of set,
rebuilt for the varied problem — a slice stays a slice at its depth — ≤ the
feasibility tolerance, 1e-9 m), so it is at most the supremum of the values certified to
that tolerance, and within the bisection's resolution of it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from certify.errors import ProblemError
from certify.problem import Problem
from certify.queries.answer import Answer, as_set
from certify.sets import CertifiedSet
from certify.shapes import TaskRegion
from certify.tolerance import CERTIFY_TOL
from certify.vocabulary import Status

#: Bisection stops when the bracket is this small relative to its upper end.
RELATIVE_RESOLUTION = 1e-10
#: The disturbance scale searched up to (N): the largest supported force.  A
#: scale certified there is reported as that value, a lower bound (the search's
#: ceiling), never as unbounded: nothing beyond it was tested.
CEILING = 1e7


@dataclass(frozen=True)
class Search:
    """Outcome of :func:`largest_certified`."""

    status: Status
    value: float | None
    iterations: int
    #: The value is the ceiling of the search, certified: a lower bound only.
    at_ceiling: bool = False


#: The logarithmic grid of η scanned before bisecting (8 values a decade).
ETA_GRID = np.logspace(-4, 3, 57)


def largest_certified(holds: Callable[[float], bool], smallest: float) -> Search:
    """The largest x ≥ ``smallest`` with ``holds(x)``, assuming monotonicity."""
    if not holds(smallest):
        return Search(Status.NOT_CERTIFIED, None, 1)
    lo, hi, n = smallest, max(2 * smallest, 1.0), 1
    while holds(hi):
        lo, hi, n = hi, 2 * hi, n + 1
        if hi > CEILING:
            if holds(CEILING):
                return Search(Status.CERTIFIED, CEILING, n + 1, at_ceiling=True)
            return _bisect(holds, lo, CEILING, n + 1)
    return _bisect(holds, lo, hi, n)


def largest_on_grid(holds: Callable[[float], bool], grid: np.ndarray,
                    inside: float | None = None) -> Search:
    """The largest x certified, for a property certified on an interval of x:
    the largest certified grid value, then bisection up to the next one.

    ``inside``, a value likely certified (the design's own): when it is, and lies
    within the grid, the interval holds it, so the grid values above it are
    certified up to the largest one and not beyond, and that one is found by
    bisection over the grid (six tests instead of the whole grid); the bisection
    then refines from there as after a full scan.
    """
    if inside is not None and grid[0] < inside < grid[-1] and holds(inside):
        above = np.flatnonzero(grid > inside)
        lo, hi = -1, len(above)          # above[lo] certified (or inside), above[hi] not
        n = 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            n += 1
            if holds(float(grid[above[mid]])):
                lo = mid
            else:
                hi = mid
        if hi == len(above):
            return Search(Status.CERTIFIED, float(grid[-1]), n, at_ceiling=True)
        start = inside if lo < 0 else float(grid[above[lo]])
        return _bisect(holds, start, float(grid[above[hi]]), n)
    ok = [bool(holds(float(x))) for x in grid]
    n = len(grid)
    if not any(ok):
        return Search(Status.NOT_CERTIFIED, None, n)
    last = max(i for i, good in enumerate(ok) if good)
    if last == len(grid) - 1:
        return Search(Status.CERTIFIED, float(grid[-1]), n, at_ceiling=True)
    return _bisect(holds, float(grid[last]), float(grid[last + 1]), n)


def _bisect(holds: Callable[[float], bool], lo: float, hi: float, n: int) -> Search:
    """Shrink [lo, hi], lo certified and hi not, to the resolution; report lo."""
    while hi - lo > RELATIVE_RESOLUTION * hi:
        mid = 0.5 * (lo + hi)
        n += 1
        if holds(mid):
            lo = mid
        else:
            hi = mid
    return Search(Status.CERTIFIED, lo, n)


def certifies(region: CertifiedSet, problem: Problem, task: TaskRegion) -> bool:
    """Whether ``task`` is certified by ``region``'s kind of set and method for the
    varied ``problem``; a parameter the method cannot bound soundly (a sample
    time too long for that η or disturbance) counts as not certified."""
    try:
        return bool(region.rebuilt(problem).violation(task) <= CERTIFY_TOL)
    except ProblemError:
        return False


#: How far past a reported largest value certification must fail, relative
#: (a few times the bisection's resolution).
BEYOND = 10 * RELATIVE_RESOLUTION


@dataclass(frozen=True, kw_only=True, eq=False)
class MaxEtaAnswer(Answer):
    """The largest reaching rate η (every axis) keeping ``task`` certified."""

    kind: ClassVar[str] = "max-eta"
    task: TaskRegion
    eta: float | None
    at_ceiling: bool = False

    def payload(self) -> dict[str, Any]:
        return {"eta": self.eta, "at_search_ceiling": self.at_ceiling,
                "region_tested": self.task.as_dict()}

    def certifies_at(self, eta: float) -> bool:
        return certifies(self.region, self.region.problem.with_reaching_rate(eta), self.task)

    def check(self) -> bool:
        if self.eta is None:
            if self.status is Status.UNBOUNDED:
                return self.certifies_at(float(ETA_GRID[-1]))
            if self.status is Status.NOT_CERTIFIED:
                return not any(self.certifies_at(float(e)) for e in ETA_GRID[::8])
            return self.status is Status.INCONCLUSIVE
        if self.at_ceiling:
            return self.certifies_at(self.eta)
        return self.certifies_at(self.eta) and not self.certifies_at(self.eta * (1 + BEYOND))

    def summary(self) -> str:
        if self.eta is None:
            return f"max-eta: {self.status.value}"
        bound = "≥" if self.at_ceiling else "="
        return (f"largest reaching rate keeping {self.task.describe()} certified: "
                f"η {bound} {self.eta:.6g}" + (" (the search's ceiling)" if self.at_ceiling
                                                else ""))


@dataclass(frozen=True, kw_only=True, eq=False)
class MaxDisturbanceAnswer(Answer):
    """The largest scale s such that the force bound s·f̂ keeps ``task`` certified."""

    kind: ClassVar[str] = "max-disturbance"
    task: TaskRegion
    scale: float | None
    direction: tuple[float, float, float]
    at_ceiling: bool = False

    @property
    def force(self) -> list[float] | None:
        return None if self.scale is None else [self.scale * f for f in self.direction]

    def payload(self) -> dict[str, Any]:
        return {"scale": self.scale, "force": self.force, "direction": list(self.direction),
                "at_search_ceiling": self.at_ceiling, "region_tested": self.task.as_dict()}

    def certifies_at(self, scale: float) -> bool:
        force = tuple(scale * f for f in self.direction)
        return certifies(self.region, self.region.problem.with_force(force), self.task)

    def check(self) -> bool:
        if self.scale is None:
            if self.status is Status.UNBOUNDED:
                return self.certifies_at(CEILING / 2)
            if self.status is Status.NOT_CERTIFIED:
                return not self.certifies_at(0.0)
            return self.status is Status.INCONCLUSIVE
        if self.at_ceiling:
            return self.certifies_at(self.scale)
        beyond = max(self.scale * (1 + BEYOND), self.scale + 1e-300)
        return self.certifies_at(self.scale) and not self.certifies_at(beyond)

    def summary(self) -> str:
        if self.scale is None:
            return f"max-disturbance: {self.status.value}"
        f = ", ".join(f"{v:.6g}" for v in self.force or ())
        bound = "≥ " if self.at_ceiling else ""
        return (f"largest disturbance keeping {self.task.describe()} certified: scale "
                f"{bound}{self.scale:.6g} (force bound [{f}] N)")


def max_eta(region: CertifiedSet | Problem, task: TaskRegion) -> MaxEtaAnswer:
    """The largest η, one value on every axis, for which ``task`` stays certified."""
    region = as_set(region)
    problem = region.problem
    own = problem.controller.reaching_rate
    search = largest_on_grid(
        lambda eta: certifies(region, problem.with_reaching_rate(eta), task), ETA_GRID,
        inside=float(own[0]) if len(set(own)) == 1 else None)
    return MaxEtaAnswer(
        status=search.status, region=region, task=task, eta=search.value,
        at_ceiling=search.at_ceiling,
        how=f"η on a logarithmic grid from {ETA_GRID[0]:g} to {ETA_GRID[-1]:g} (scanned, or "
            f"searched above the design's own η when that is certified), then bisection "
            f"above the largest certified grid value, over exact containment tests "
            f"({search.iterations} tests, relative resolution {RELATIVE_RESOLUTION:g})")


def disturbance_direction(problem: Problem) -> tuple[float, float, float]:
    """f̂: the force bound over its largest entry, or ones on the moving axes if zero."""
    f = np.asarray(problem.disturbance.force)
    if f.max() > 0:
        return tuple(float(v) for v in f / f.max())  # type: ignore[return-value]
    return tuple(1.0 if j in problem.motion.axes else 0.0 for j in range(3))  # type: ignore[return-value]


def max_disturbance(region: CertifiedSet | Problem, task: TaskRegion) -> MaxDisturbanceAnswer:
    """The largest s ≥ 0 such that the bound s·f̂ keeps ``task`` certified."""
    region = as_set(region)
    problem = region.problem
    direction = disturbance_direction(problem)
    fhat = np.asarray(direction)
    search = largest_certified(
        lambda s: certifies(region, problem.with_force(tuple(s * fhat)), task), smallest=0.0)
    return MaxDisturbanceAnswer(
        status=search.status, region=region, task=task, scale=search.value, direction=direction,
        at_ceiling=search.at_ceiling,
        how=f"doubling then bisection on the disturbance scale over exact containment tests "
            f"({search.iterations} tests, relative resolution {RELATIVE_RESOLUTION:g})")
