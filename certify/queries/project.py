"""The certified set-point nearest to a requested one.

x-y: one projection per non-empty piece,

.. math::  \\min_p \\lVert p − p_{req} \\rVert \\quad \\text{s.t.}\\quad A_σ p ≤ b_σ,

nearest kept (exact: the union's nearest point is some piece's), each the
nearest point of a convex polygon's edges
(:func:`certify.polygon_queries.nearest_point`); :func:`projection_socp` states
it as a second-order cone program for cvxpy, the reference the tests compare with.  One-axis:
a clamp into each interval.  The point reported is verified certified.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import singledispatch
from typing import Any, ClassVar

import numpy as np

from certify.errors import CertifyError
from certify.polygon_queries import nearest_point
from certify.polytope import Polytope
from certify.problem import Problem
from certify.queries import solver
from certify.queries.answer import Answer, as_list, as_set
from certify.sets import CertifiedSet, IntervalSet, PlanarSet, PolygonPiece, VolumeSet
from certify.tolerance import CERTIFY_TOL, CHECK_TOL
from certify.vocabulary import Status


@dataclass(frozen=True, kw_only=True, eq=False)
class ProjectAnswer(Answer):
    """The certified set-point nearest to ``requested``."""

    kind: ClassVar[str] = "project"
    requested: np.ndarray
    point: np.ndarray | None
    distance: float | None

    def payload(self) -> dict[str, Any]:
        return {"requested": as_list(self.requested), "point": as_list(self.point),
                "distance": self.distance}

    def check(self) -> bool:
        import shapely
        if self.point is None or self.distance is None:
            return self.status is not Status.CERTIFIED
        if not self.region.contains_points(self.point, CHECK_TOL)[0]:
            return False
        if abs(float(np.linalg.norm(self.point - self.requested)) - self.distance) \
                > 1e3 * CHECK_TOL:
            return False
        if isinstance(self.region, IntervalSet):
            x = float(self.requested[0])
            nearest = min(abs(min(max(x, lo), hi) - x) for lo, hi in self.region.intervals)
        else:
            assert isinstance(self.region, PlanarSet)
            nearest = self.region.shape.distance(shapely.Point(*self.requested))
        return abs(nearest - self.distance) <= 1e3 * CHECK_TOL

    def summary(self) -> str:
        if self.point is None:
            return f"project: {self.status.value}"
        p = ", ".join(f"{v:.6g}" for v in self.point)
        return f"nearest certified set-point ({p}), at distance {self.distance:.6g} m"


@singledispatch
def project(region: CertifiedSet, point: np.ndarray) -> ProjectAnswer:
    """The certified set-point nearest (Euclidean) to ``point``."""
    raise CertifyError(f"query project is not defined for {type(region).__name__}")


@project.register
def _(region: Problem, point: np.ndarray) -> Answer:
    return project(as_set(region), point)


@project.register
def _(region: VolumeSet, point: np.ndarray) -> ProjectAnswer:
    raise CertifyError("query project is not defined for an x-y-z motion: ask for the "
                       "region's slices, or for box, contains, margin, max-eta, "
                       "max-disturbance")



@project.register
def _(region: IntervalSet, point: np.ndarray) -> ProjectAnswer:
    requested = np.asarray(point, dtype=float).reshape(1)
    how = "clamp into each certified interval, nearest kept (exact)"
    if region.status is Status.EMPTY:
        return ProjectAnswer(status=Status.EMPTY, region=region, requested=requested,
                             point=None, distance=None, how=how)
    x = float(requested[0])
    best = min((min(max(x, lo), hi) for lo, hi in region.intervals), key=lambda c: abs(c - x))
    return ProjectAnswer(status=Status.CERTIFIED, region=region, requested=requested,
                         point=np.array([best]), distance=abs(best - x), how=how)


def _into(piece: PolygonPiece, point: np.ndarray) -> np.ndarray | None:
    """Move a boundary point onto the exact feasible side of the piece's own
    conditions (every row, as membership decides), toward the vertex mean, by the
    smallest step that gets it there."""
    inner = piece.vertices.mean(axis=0)
    t = solver.smallest_step(
        lambda t: bool(piece.contains(point + t * (inner - point), tol=CERTIFY_TOL)[0]))
    return None if t is None else point + t * (inner - point)


def projection_socp(poly: Polytope, point: np.ndarray) -> tuple[str, np.ndarray | None]:
    """min ‖p − point‖ s.t. A p ≤ b, stated for cvxpy (the reference
    :func:`~certify.polygon_queries.nearest_point` is tested against)."""
    import cvxpy as cp

    p = cp.Variable(2)
    # The distance itself, not its square: its optimum is accurate in metres.
    prob = cp.Problem(cp.Minimize(cp.norm(p - point)), [poly.A @ p <= poly.b])
    raw = solver.solve(prob)
    if raw != "optimal" or p.value is None or not np.all(np.isfinite(p.value)):
        return raw, None
    return raw, np.asarray(p.value, float)


@project.register
def _(region: PlanarSet, point: np.ndarray) -> ProjectAnswer:
    requested = np.asarray(point, dtype=float).reshape(2)
    how = "nearest point of each non-empty piece's edges, nearest kept: exact"
    if region.status is not Status.CERTIFIED:
        return ProjectAnswer(status=region.status, region=region, requested=requested,
                             point=None, distance=None, how=how)
    if region.contains_points(requested)[0]:
        return ProjectAnswer(status=Status.CERTIFIED, region=region, requested=requested,
                             point=requested, distance=0.0,
                             how="the requested set-point is certified")
    best = None
    for piece in region.nonempty_pieces:
        nearest = nearest_point(piece.polytope, requested)
        candidate = None if nearest is None else _into(piece, nearest)
        if candidate is not None:
            d = math.hypot(*(candidate - requested))
            if best is None or d < best[0]:
                best = (d, candidate)
    if best is not None and not math.isfinite(best[0]):
        return ProjectAnswer(status=Status.INCONCLUSIVE, region=region, requested=requested,
                             point=None, distance=None,
                             how=how + "; the distance exceeds double precision")
    if best is None:
        return ProjectAnswer(status=Status.INCONCLUSIVE, region=region, requested=requested,
                             point=None, distance=None,
                             how=how + "; no nearest point could be moved inside exactly")
    return ProjectAnswer(status=Status.CERTIFIED, region=region, requested=requested,
                         point=best[1], distance=best[0], how=how)
