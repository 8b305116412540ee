"""How much reaching rate, or disturbance, a task region tolerates.

Both are one-parameter searches over a property that is monotone for every
bound method: a larger η or a larger disturbance bound widens every state
interval the method uses (k = F/m + η grows with both), so the certified
region can only shrink.  The search brackets the largest certified value by
doubling, then bisects; the value reported is the largest one *verified*
certified (:func:`certify.queries.membership.violation` ≤ the feasibility
tolerance, 1e-9 m), so it is at most the supremum of the values certified to
that tolerance, and within the bisection's resolution of it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from certify.polytope import FEASIBILITY_TOL
from certify.problem import Problem
from certify.queries._answer import Answer
from certify.queries.membership import violation
from certify.region import CertifiedRegion, certified_region
from certify.shapes import TaskRegion
from certify.status import Status

#: Bisection stops when the bracket is this small relative to its upper end.
RELATIVE_RESOLUTION = 1e-10
#: A parameter certified beyond this is reported unbounded.
CEILING = 1e6


@dataclass(frozen=True)
class Search:
    """Outcome of :func:`largest_certified`."""

    status: Status
    value: float | None
    iterations: int


def largest_certified(certifies: Callable[[float], bool], smallest: float) -> Search:
    """The largest x ≥ ``smallest`` with ``certifies(x)``, assuming monotonicity."""
    if not certifies(smallest):
        return Search(Status.NOT_CERTIFIED, None, 1)
    lo, hi, n = smallest, max(2 * smallest, 1.0), 1
    while certifies(hi):
        lo, hi, n = hi, 2 * hi, n + 1
        if hi > CEILING:
            return Search(Status.UNBOUNDED, None, n)
    while hi - lo > RELATIVE_RESOLUTION * hi:
        mid = 0.5 * (lo + hi)
        n += 1
        if certifies(mid):
            lo = mid
        else:
            hi = mid
    return Search(Status.CERTIFIED, lo, n)


@dataclass(frozen=True, kw_only=True, eq=False)
class MaxEtaAnswer(Answer):
    """The largest reaching rate η (every axis) keeping ``task`` certified."""

    kind: ClassVar[str] = "max-eta"
    task: TaskRegion
    eta: float | None

    def payload(self) -> dict[str, Any]:
        return {"eta": self.eta, "region_tested": self.task.as_dict()}

    def check(self) -> bool:
        if self.eta is None:
            return True
        return violation(self.region.problem.with_reaching_rate(self.eta), self.task,
                         self.method) <= FEASIBILITY_TOL

    def summary(self) -> str:
        if self.eta is None:
            return f"max-eta: {self.status.value}"
        return f"largest reaching rate keeping {self.task.describe()} certified: η = {self.eta:.6g}"


@dataclass(frozen=True, kw_only=True, eq=False)
class MaxDisturbanceAnswer(Answer):
    """The largest scale s such that the force bound s·f̂ keeps ``task`` certified."""

    kind: ClassVar[str] = "max-disturbance"
    task: TaskRegion
    scale: float | None
    direction: tuple[float, float, float]

    @property
    def force(self) -> list[float] | None:
        return None if self.scale is None else [self.scale * f for f in self.direction]

    def payload(self) -> dict[str, Any]:
        return {"scale": self.scale, "force": self.force, "direction": list(self.direction),
                "region_tested": self.task.as_dict()}

    def check(self) -> bool:
        if self.scale is None:
            return True
        problem = self.region.problem.with_force(tuple(self.force or ()))
        return violation(problem, self.task, self.method) <= FEASIBILITY_TOL

    def summary(self) -> str:
        if self.scale is None:
            return f"max-disturbance: {self.status.value}"
        f = ", ".join(f"{v:.6g}" for v in self.force or ())
        return (f"largest disturbance keeping {self.task.describe()} certified: scale "
                f"{self.scale:.6g} (force bound [{f}] N)")


def _as_region(region: CertifiedRegion | Problem) -> CertifiedRegion:
    return certified_region(region) if isinstance(region, Problem) else region


def max_eta(region: CertifiedRegion | Problem, task: TaskRegion) -> MaxEtaAnswer:
    """The largest η, one value on every axis, for which ``task`` stays certified."""
    region = _as_region(region)
    problem, method = region.problem, region.method.name
    search = largest_certified(
        lambda eta: violation(problem.with_reaching_rate(eta), task, method) <= FEASIBILITY_TOL,
        smallest=1e-9)
    return MaxEtaAnswer(
        status=search.status, region=region, task=task, eta=search.value,
        how=f"doubling then bisection on η over exact containment tests "
            f"({search.iterations} tests, relative resolution {RELATIVE_RESOLUTION:g})")


def disturbance_direction(problem: Problem) -> tuple[float, float, float]:
    """f̂: the force bound over its largest entry, or ones on the motion's axes if zero."""
    f = np.asarray(problem.disturbance.force)
    if f.max() > 0:
        return tuple(float(v) for v in f / f.max())  # type: ignore[return-value]
    return (1.0, 1.0, 0.0)


def max_disturbance(region: CertifiedRegion | Problem, task: TaskRegion) -> MaxDisturbanceAnswer:
    """The largest s ≥ 0 such that the bound s·f̂ keeps ``task`` certified."""
    region = _as_region(region)
    problem, method = region.problem, region.method.name
    direction = disturbance_direction(problem)
    fhat = np.asarray(direction)
    search = largest_certified(
        lambda s: violation(problem.with_force(tuple(s * fhat)), task, method) <= FEASIBILITY_TOL,
        smallest=0.0)
    return MaxDisturbanceAnswer(
        status=search.status, region=region, task=task, scale=search.value, direction=direction,
        how=f"doubling then bisection on the disturbance scale over exact containment tests "
            f"({search.iterations} tests, relative resolution {RELATIVE_RESOLUTION:g})")
