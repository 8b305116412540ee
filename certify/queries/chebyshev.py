"""The Chebyshev centre: the largest disc (interval) inside the certified set.

For a polygon {p : A p ≤ b} with unit rows it is the linear program

.. math::  \\max_{c, r} r \\quad \\text{s.t.}\\quad A c + r \\mathbf 1 ≤ b,\\; r ≥ 0,

solved exactly from its vertices (:func:`certify.polygon_queries.chebyshev_disc`);
:func:`chebyshev_lp` states it for cvxpy, the reference the tests compare with.

Where the union of pieces is convex it is one polygon and the answer is
exact; where it is not, the best disc of any single piece is returned (a
certified disc, a lower bound on the union's).  For one-axis motion the
"disc" is the longest interval's midpoint and half-length.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import singledispatch
from typing import Any, ClassVar

import numpy as np

from certify.errors import CertifyError
from certify.polygon_queries import chebyshev_disc
from certify.polytope import Polytope
from certify.problem import Problem
from certify.queries import solver
from certify.queries.answer import EXACT, Answer, as_list, as_set, no_interior
from certify.sets import CertifiedSet, IntervalSet, PlanarSet, VolumeSet
from certify.tolerance import CHECK_TOL
from certify.vocabulary import Status


@dataclass(frozen=True, kw_only=True, eq=False)
class ChebyshevAnswer(Answer):
    """Centre and radius of the largest disc inside the certified set."""

    kind: ClassVar[str] = "chebyshev"
    center: np.ndarray | None
    radius: float | None

    def payload(self) -> dict[str, Any]:
        return {"center": as_list(self.center), "radius": self.radius}

    def check(self) -> bool:
        import shapely
        if self.center is None or self.radius is None:
            # No number: right only when the set has no interior or nothing is claimed.
            return self.status is not Status.CERTIFIED and (
                self.status is Status.INCONCLUSIVE or no_interior(self.region))
        if self.radius < 0:
            return False
        if len(self.center) == 1:
            ends = np.array([self.center[0] - self.radius, self.center[0] + self.radius])
            return bool(np.all(self.region.contains_points(ends, CHECK_TOL)))
        assert isinstance(self.region, PlanarSet)
        shape = self.region.shape
        point = shapely.Point(*self.center)
        return bool(shape.covers(point)
                    and shape.boundary.distance(point) >= self.radius - CHECK_TOL)

    def summary(self) -> str:
        if self.center is None:
            return f"chebyshev: {self.status.value}"
        c = ", ".join(f"{v + 0.0:.6g}" for v in self.center)      # + 0.0: no "-0"
        return f"Chebyshev centre ({c}), radius {self.radius:.6g} m"


def chebyshev_lp(poly: Polytope) -> tuple[str, np.ndarray | None, float | None]:
    """max r s.t. a_i·c + r ≤ b_i (unit rows): the classic LP, stated for cvxpy (the
    reference :func:`~certify.polygon_queries.chebyshev_disc` is tested against).
    Returns the raw status, the centre and the radius the centre actually has (its
    smallest slack, not the solver's r: sound)."""
    import cvxpy as cp

    c = cp.Variable(2)
    r = cp.Variable()
    prob = cp.Problem(cp.Maximize(r), [poly.A @ c + r <= poly.b, r >= 0])
    raw = solver.solve(prob)
    if raw != "optimal" or c.value is None or not np.all(np.isfinite(c.value)):
        return ("optimal_non_finite" if raw == "optimal" else raw), None, None
    centre = np.asarray(c.value, dtype=float)
    return raw, centre, float(np.min(poly.slack(centre)))


@singledispatch
def chebyshev(region: CertifiedSet) -> ChebyshevAnswer:
    """The largest disc (interval, for one-axis motion) inside the certified set."""
    raise CertifyError(f"query chebyshev is not defined for {type(region).__name__}")


@chebyshev.register
def _(region: Problem) -> Answer:
    return chebyshev(as_set(region))


@chebyshev.register
def _(region: VolumeSet) -> ChebyshevAnswer:
    raise CertifyError("query chebyshev is not defined for an x-y-z motion: ask for the "
                       "region's slices, or for box, contains, margin, max-eta, "
                       "max-disturbance")



@chebyshev.register
def _(region: PlanarSet) -> ChebyshevAnswer:
    if no_interior(region):
        status = region.status if region.status is not Status.CERTIFIED else Status.EMPTY
        return ChebyshevAnswer(status=status, region=region, center=None, radius=None,
                               how="no interior: no disc")
    if region.hull is not None:
        candidates = [region.hull]
        how = "Chebyshev LP on the union, which is convex, solved by its vertices: exact"
    else:
        candidates = [p.polytope for p in region.nonempty_pieces]
        how = ("the union is not convex: Chebyshev LP per piece, solved by its vertices, "
               "best kept (a certified disc; the union may hold a larger one)")
    raws: list[str] = []
    best: tuple[np.ndarray | None, float] = (None, -np.inf)
    for poly in candidates:
        raw, centre, radius = chebyshev_disc(poly)
        raws.append(raw)
        if centre is not None and radius is not None and radius > best[1]:
            best = (centre, radius)
    raw_text = ", ".join(raws)
    if any(r != "optimal" for r in raws) or best[0] is None or best[1] < 0:
        return ChebyshevAnswer(status=Status.INCONCLUSIVE, region=region, center=None,
                               radius=None, how=how, solver=EXACT, solver_status=raw_text)
    return ChebyshevAnswer(status=Status.CERTIFIED, region=region, center=best[0],
                           radius=float(best[1]), how=how, solver=EXACT,
                           solver_status=raw_text)


def longest_interval(region: IntervalSet) -> tuple[float, float] | None:
    """The longest certified interval of positive length, if any."""
    spans = [s for s in region.intervals if s[1] > s[0]]
    return max(spans, key=lambda s: s[1] - s[0]) if spans else None


@chebyshev.register
def _(region: IntervalSet) -> ChebyshevAnswer:
    how = "longest certified interval: midpoint and half-length (exact)"
    span = longest_interval(region)
    if region.status is not Status.CERTIFIED or span is None:
        status = region.status if region.status is not Status.CERTIFIED else Status.EMPTY
        return ChebyshevAnswer(status=status, region=region, center=None, radius=None, how=how)
    lo, hi = span
    return ChebyshevAnswer(status=Status.CERTIFIED, region=region,
                           center=np.array([0.5 * (lo + hi)]), radius=0.5 * (hi - lo), how=how)
