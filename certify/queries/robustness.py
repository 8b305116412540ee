"""How much reaching rate, or disturbance, a task region tolerates.

Both are one-parameter searches.  A larger disturbance bound widens every
state interval every method uses (k = F/m + η grows with it), so each bound's
piece only shrinks as the disturbance scale grows: doubling brackets the
largest certified value, bracketed secant steps on the excess of the
containment test refine it (:func:`_refine`).  In η it is monotone for
``paper`` and ``tight`` (η only enters k), but not for ``phase``, whose
reaching-time bound T̄ = λD̄/η grows as η shrinks: there the certified η form
an interval, so the search first scans a logarithmic grid of η for the largest
certified value, then refines between it and the next grid value.  The value
reported is the largest one *verified* certified
(:meth:`certify.sets.CertifiedSet.violation` of the same kind of set, rebuilt for
the varied problem — a slice stays a slice at its depth — ≤ the feasibility
tolerance, 1e-9 m), so it is at most the supremum of the values certified to
that tolerance, and within the search's resolution of it where certification
is monotone.

Where a set keeps, per orthant, the larger of two pieces (``tight``'s velocity
caps, ``phase``'s reaching windows and caps), it need not be: one piece may win
below a value and another above it, and the task be certified on both sides of
a gap.  One ``phase`` design (Table I x-y with F = (4.74, 3, 0) N, m = 6.95 kg,
λ = 1.94, η = 0.78) is certified below a scale of 6.13, not between 6.13 and
6.43, and again up to 6.69.  The search then reports a verified
certified value at the end of the gap its route brackets (6.69 here), not
necessarily the largest; :mod:`certify.batch.searches` leaves such designs to
this search for that reason.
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


def largest_certified(excess: Callable[[float], float], smallest: float) -> Search:
    """The largest x ≥ ``smallest`` with ``excess(x) ≤ 0``, assuming monotonicity:
    doubling brackets it, :func:`_refine` narrows the bracket."""
    f_lo = excess(smallest)
    if not f_lo <= 0:
        return Search(Status.NOT_CERTIFIED, None, 1)
    lo, hi, n = smallest, max(2 * smallest, 1.0), 1
    f_hi = excess(hi)
    while f_hi <= 0:
        lo, f_lo, hi, n = hi, f_hi, 2 * hi, n + 1
        if hi > CEILING:
            f_ceiling = excess(CEILING)
            if f_ceiling <= 0:
                return Search(Status.CERTIFIED, CEILING, n + 1, at_ceiling=True)
            return _refine(excess, lo, f_lo, CEILING, f_ceiling, n + 1)
        f_hi = excess(hi)
    return _refine(excess, lo, f_lo, hi, f_hi, n + 1)


def largest_on_grid(excess: Callable[[float], float], grid: np.ndarray,
                    inside: float | None = None) -> Search:
    """The largest x with ``excess(x) ≤ 0``, for a property certified on an interval
    of x: the largest certified grid value, then :func:`_refine` up to the next one.

    ``inside``, a value likely certified (the design's own): when it is, and lies
    within the grid, the interval holds it, so the grid values above it are
    certified up to the largest one and not beyond, and that one is found by
    bisection over the grid (six tests instead of the whole grid); the refinement
    then starts from there as after a full scan.
    """
    if inside is not None and grid[0] < inside < grid[-1]:
        f_inside = excess(inside)
        if f_inside <= 0:
            above = np.flatnonzero(grid > inside)
            values = {-1: f_inside}
            lo, hi = -1, len(above)      # above[lo] certified (or inside), above[hi] not
            n = 1
            while hi - lo > 1:
                mid = (lo + hi) // 2
                n += 1
                values[mid] = excess(float(grid[above[mid]]))
                if values[mid] <= 0:
                    lo = mid
                else:
                    hi = mid
            if hi == len(above):
                return Search(Status.CERTIFIED, float(grid[-1]), n, at_ceiling=True)
            start = inside if lo < 0 else float(grid[above[lo]])
            return _refine(excess, start, values[lo], float(grid[above[hi]]), values[hi], n)
    found = [excess(float(x)) for x in grid]
    n = len(grid)
    ok = [f <= 0 for f in found]
    if not any(ok):
        return Search(Status.NOT_CERTIFIED, None, n)
    last = max(i for i, good in enumerate(ok) if good)
    if last == len(grid) - 1:
        return Search(Status.CERTIFIED, float(grid[-1]), n, at_ceiling=True)
    return _refine(excess, float(grid[last]), found[last], float(grid[last + 1]),
                   found[last + 1], n)


def _refine(excess: Callable[[float], float], lo: float, f_lo: float, hi: float,
            f_hi: float, n: int) -> Search:
    """Shrink [lo, hi], lo certified (``f_lo`` = excess ≤ 0) and hi not (> 0), to the
    resolution; report lo.

    Each step tests the secant point of the excess, an affine function of the
    parameter over much of the bracket (the Illinois variant of regula falsi: the
    end that stays is given half its weight, so both ends close in), or the
    midpoint when the excess is not finite there or two steps have not halved the
    bracket; a step lands at least half the resolution inside either end.  Every
    step keeps a certified lower end and an uncertified upper end, as bisection
    does, whatever the excess does between them (a jump where the best piece of an
    orthant changes); only the number of tests changes: about ten for a smooth
    excess, against 33 bisections for a bracket of ratio 1.33.
    """
    side, widths = 0, []
    while hi - lo > RELATIVE_RESOLUTION * hi:
        x = 0.5 * (lo + hi)
        if (np.isfinite(f_lo) and np.isfinite(f_hi) and f_hi > f_lo
                and (len(widths) < 2 or hi - lo <= 0.5 * widths[-2])):
            with np.errstate(over="ignore", invalid="ignore"):
                secant = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
            # at least half the resolution from either end: a secant point that
            # has found the edge is followed by one just past it, which closes
            # the bracket
            step = 0.5 * RELATIVE_RESOLUTION * hi
            if lo + step < hi - step and np.isfinite(secant):
                x = min(max(secant, lo + step), hi - step)
        widths.append(hi - lo)
        n += 1
        f_x = excess(x)
        if f_x <= 0:
            lo, f_lo = x, f_x
            if side < 0:
                f_hi *= 0.5
            side = -1
        else:
            hi, f_hi = x, f_x
            if side > 0:
                f_lo *= 0.5
            side = 1
    return Search(Status.CERTIFIED, lo, n)


def excess(region: CertifiedSet, problem: Problem, task: TaskRegion) -> float:
    """How far (m) ``task`` pokes out of ``region``'s kind of set and method rebuilt
    for the varied ``problem``, less the feasibility tolerance: ≤ 0 exactly when
    it is certified; +inf for a parameter the method cannot bound soundly (a
    sample time too long for that η or disturbance)."""
    try:
        return float(region.rebuilt(problem).violation(task)) - CERTIFY_TOL
    except ProblemError:
        return float("inf")


def certifies(region: CertifiedSet, problem: Problem, task: TaskRegion) -> bool:
    """Whether ``task`` is certified by ``region``'s kind of set and method for the
    varied ``problem`` (:func:`excess` ≤ 0)."""
    return excess(region, problem, task) <= 0


#: How far past a reported largest value certification must fail, relative
#: (a few times the search's resolution).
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
        lambda eta: excess(region, problem.with_reaching_rate(eta), task), ETA_GRID,
        inside=float(own[0]) if len(set(own)) == 1 else None)
    return MaxEtaAnswer(
        status=search.status, region=region, task=task, eta=search.value,
        at_ceiling=search.at_ceiling,
        how=f"η on a logarithmic grid from {ETA_GRID[0]:g} to {ETA_GRID[-1]:g} (scanned, or "
            f"searched above the design's own η when that is certified), then bracketed "
            f"secant steps above the largest certified grid value, over exact containment tests "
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
        lambda s: excess(region, problem.with_force(tuple(s * fhat)), task), smallest=0.0)
    return MaxDisturbanceAnswer(
        status=search.status, region=region, task=task, scale=search.value, direction=direction,
        at_ceiling=search.at_ceiling,
        how=f"doubling then bracketed secant steps on the disturbance scale over exact "
            f"containment tests "
            f"({search.iterations} tests, relative resolution {RELATIVE_RESOLUTION:g})")
