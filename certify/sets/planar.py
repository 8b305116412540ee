"""The certified set of x-y set-points: the union of one polygon per quadrant.

For each quadrant σ of set-points relative to the start, the piece

.. math::  P_σ = \\{p : σ_j (p_j − p_{0,j}) ≥ 0,\\; A_σ p ≤ b_σ\\}

holds the set-points whose tension conditions (:mod:`certify.conditions`) the
bound method proves.  The set is ⋃_σ P_σ.  The same kind serves x-y motion at
the start depth and a *slice* of an x-y-z set at a set-point depth z_d: a
slice's pieces carry the x-y-z bounds with z_d substituted
(:meth:`certify.bounds.QuadrantBounds.at_depth`), so every question about a
slice is answered from the slice's own conditions.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import cached_property
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from certify.bounds import Orthant, QuadrantBounds
from certify.conditions import orthant_rows
from certify.polytope import Polytope, shoelace
from certify.problem import Motion, Problem
from certify.sets.base import CertifiedSet, LinearPiece
from certify.shapes import TaskRegion
from certify.tolerance import CERTIFY_TOL, GEOMETRY_TOL
from certify.vocabulary import MotionKind, Status

if TYPE_CHECKING:
    from shapely.geometry import MultiPolygon
    from shapely.geometry import Polygon as ShapelyPolygon

#: Relative area defect below which a union of pieces counts as convex.
CONVEXITY_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class PolygonPiece(LinearPiece):
    """The certified set-points of one quadrant: a convex polygon."""

    @cached_property
    def polytope(self) -> Polytope:
        """The piece as an H-polytope, redundant rows pruned."""
        # the orthant's rows and the conditions are unit rows already
        return Polytope.of_unit_rows(*self.rows).pruned()

    @property
    def is_empty(self) -> bool:
        return self.polytope.is_empty

    @property
    def is_bounded(self) -> bool:
        return self.polytope.is_bounded or self.polytope.is_empty

    @property
    def vertices(self) -> np.ndarray:
        return self.polytope.vertices

    @property
    def area(self) -> float:
        """Area (m²): 0 when empty, inf when unbounded."""
        if self.is_empty:
            return 0.0
        return self.polytope.area if self.polytope.is_bounded else float("inf")

    @property
    def measure(self) -> float:
        return self.area

    def contains(self, points: np.ndarray, tol: float = CERTIFY_TOL) -> np.ndarray:
        # The unpruned rows, as every other decision uses: a point on the boundary
        # gets the same answer here as from the x-y-z set this may be a slice of.
        A, b = self.rows
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if self.vacuous:
            return np.zeros(len(pts), dtype=bool)
        return np.all(pts @ A.T <= b + tol, axis=1)


@dataclass(frozen=True, eq=False)
class PlanarSet(CertifiedSet):
    """The x-y set-points a bound method certifies.

    Attributes
    ----------
    depth : float or None
        None for x-y motion; the set-point depth z_d for a slice of an x-y-z
        set, whose ``problem`` is then the x-y-z problem.
    octant_z : {0, 1, -1}
        For a slice: the vertical direction of the octants whose conditions it takes.
        0 (a slice proper): downward below the start depth, upward above it, and at
        exactly the start depth the x-y motion's own bounds (z_d = z_0 starts the z
        axis on its sliding surface, so it is held); ±1 (a *face*): that octant's
        conditions at ``depth``, what a 3-D box reaching to ``depth`` from that side
        must meet (:meth:`certify.sets.VolumeSet.face`).
    """

    dimension: ClassVar[int] = 2
    measure_name: ClassVar[str] = "area"
    measure_unit: ClassVar[str] = "m^2"

    depth: float | None = None
    octant_z: int = 0

    @property
    def compares_pieces(self) -> bool:
        # A slice follows the x-y-z set's own pieces, which have no area to compare.
        return self.depth is None

    def bounds_by(self, bound: Callable[[Problem, Orthant], QuadrantBounds | None],
                  orthant: Orthant) -> QuadrantBounds | None:
        if self.depth is None:
            return bound(self.problem, orthant)
        z0 = self.problem.motion.start[2]
        sigma_z = self.octant_z or (1 if self.depth > z0 else -1 if self.depth < z0 else 0)
        if sigma_z == 0:
            return bound(self.held_depth_problem, orthant)
        bounds = bound(self.problem, (*orthant, sigma_z))
        return None if bounds is None else bounds.at_depth(self.depth)

    @cached_property
    def held_depth_problem(self) -> Problem:
        """The x-y motion at the start depth of this slice's x-y-z problem."""
        motion = self.problem.motion
        return replace(self.problem, motion=Motion(MotionKind.XY, motion.start))

    def make_piece(self, orthant: Orthant, bounds: QuadrantBounds) -> PolygonPiece:
        return PolygonPiece(orthant, bounds, self.problem, self.start)

    @property
    def pieces(self) -> tuple[PolygonPiece, ...]:  # type: ignore[override]
        return tuple(self.piece(q) for q in self.orthants)  # type: ignore[misc]

    @property
    def nonempty_pieces(self) -> tuple[PolygonPiece, ...]:  # type: ignore[override]
        return tuple(p for p in self.pieces if not p.is_empty)

    @property
    def kind(self) -> str:
        return "xy"

    @cached_property
    def shape(self) -> ShapelyPolygon | MultiPolygon:
        """The union as a shapely geometry (bounded pieces only)."""
        import shapely
        from shapely.geometry import Polygon as ShapelyPolygon
        polys = [ShapelyPolygon(p.vertices) for p in self.nonempty_pieces
                 if p.is_bounded and shoelace(p.vertices) > 0]
        return shapely.union_all(polys) if polys else ShapelyPolygon()

    def distance_outside(self, task: TaskRegion) -> float:
        """Outside the set lie, in each quadrant σ, the set-points of Q_σ that break
        a condition a_r · p ≤ b_r of P_σ (all of Q_σ when P_σ is empty), so

        .. math::  d(T, ∁U) = \\min_σ \\min_r d\\big(T,\\; Q_σ ∩ \\{a_r · p ≥ b_r\\}\\big),

        a distance between convex polygons, over the edges of P_σ only.  Each is
        clipped to a square that holds every bounded piece with a margin, which
        changes no distance that could be the smallest.
        """
        from shapely.geometry import Polygon as ShapelyPolygon
        shape = task.to_shapely()  # type: ignore[union-attr]
        x0, y0, x1, y1 = shape.bounds
        for piece in self.nonempty_pieces:
            if piece.is_bounded:
                px0, py0 = piece.vertices.min(axis=0)
                px1, py1 = piece.vertices.max(axis=0)
                x0, y0, x1, y1 = min(x0, px0), min(y0, py0), max(x1, px1), max(y1, py1)
        pad = 1.0 + max(x1 - x0, y1 - y0)
        A_box = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
        b_box = np.array([x1 + pad, -(x0 - pad), y1 + pad, -(y0 - pad)])
        best = np.inf
        for piece in self.pieces:
            A_q, b_q = orthant_rows(self.start, piece.orthant)
            # Only an edge of P_σ bounds what Q_σ leaves out: a redundant row is
            # broken only where another row is.
            A_c, b_c = piece.polytope.A, piece.polytope.b
            outside = ([(A_q, b_q)] if piece.vacuous or piece.is_empty else
                       [(np.vstack([A_q, -a[None]]), np.append(b_q, -c))
                        for a, c in zip(A_c, b_c, strict=True)])
            for A, b in outside:
                part = Polytope.from_rows(np.vstack([A, A_box]), np.concatenate([b, b_box]))
                if part.is_empty or part.area <= GEOMETRY_TOL ** 2:
                    continue                # no open set of set-points is left out here
                best = min(best, shape.distance(ShapelyPolygon(part.vertices)))
        return float(best)

    @cached_property
    def hull(self) -> Polytope | None:
        """The union as one polytope when it is convex, else None.

        The union is convex exactly when its convex hull has no more area than
        the pieces together.
        """
        if self.status is not Status.CERTIFIED or not self.area:
            return None
        V = np.vstack([p.vertices for p in self.nonempty_pieces])
        hull = Polytope.hull_of(V)
        if hull.area - self.area > CONVEXITY_TOL * max(hull.area, 1e-300):
            return None
        return hull

    @property
    def is_convex(self) -> bool:
        return self.hull is not None
