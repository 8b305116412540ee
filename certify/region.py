"""The certified region: the union of one polytope per quadrant of motion.

For each quadrant σ of set-points relative to the start, the piece

.. math::  P_σ = \\{p : σ_j (p_j − p_{0,j}) ≥ 0,\\; A_σ p ≤ b_σ\\}

holds the set-points whose tension conditions (:mod:`certify.conditions`) the
bound method proves.  The certified region is ⋃_σ P_σ.  Pieces meet only on the
axes through the start, so a task region R is certified exactly when
R ∩ Q_σ ⊆ P_σ for every closed quadrant Q_σ that R meets with positive area.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import MultiPolygon
from shapely.geometry import Polygon as ShapelyPolygon

from certify.bounds import (
    QUADRANTS,
    BoundMethod,
    Quadrant,
    QuadrantBounds,
    assumptions_for,
    get_method,
)
from certify.conditions import quadrant_rows, tension_rows
from certify.polytope import Polytope, shoelace
from certify.problem import Problem
from certify.shapes import TaskRegion
from certify.split import split_by_orthant
from certify.status import Status

#: Relative area defect below which a union of pieces counts as convex.
CONVEXITY_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class Piece:
    """The certified set-points of one quadrant of motion."""

    quadrant: Quadrant
    polytope: Polytope
    bounds: QuadrantBounds

    @property
    def is_empty(self) -> bool:
        return self.polytope.is_empty

    @property
    def is_bounded(self) -> bool:
        """An empty piece is bounded too."""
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


def build_piece(problem: Problem, method: BoundMethod, quadrant: Quadrant) -> Piece:
    """The piece of ``quadrant``: quadrant rows, the method's extra rows, tension rows."""
    bounds = method(problem, quadrant)
    A_t, b_t = tension_rows(problem, bounds)
    A_q, b_q = quadrant_rows(problem, quadrant)
    A = np.vstack([A_q, bounds.A_extra, A_t])
    b = np.concatenate([b_q, bounds.b_extra, b_t])
    return Piece(quadrant, Polytope.from_rows(A, b).pruned(), bounds)


@dataclass(frozen=True, eq=False)
class CertifiedRegion:
    """The set-points a bound method certifies for a problem.

    Attributes
    ----------
    problem : Problem
    method : BoundMethod
    pieces : tuple of Piece
        One per quadrant, in the order of :data:`certify.bounds.QUADRANTS`.
    """

    problem: Problem
    method: BoundMethod
    pieces: tuple[Piece, ...]

    @property
    def assumptions(self) -> tuple[str, ...]:
        """The method's assumptions and the switching semantics its bounds cover."""
        return assumptions_for(self.method, self.problem.switching.describe())

    @cached_property
    def status(self) -> Status:
        """EMPTY when no piece holds a point, UNBOUNDED when one is unbounded."""
        if any(not p.is_bounded and not p.is_empty for p in self.pieces):
            return Status.UNBOUNDED
        if all(p.is_empty for p in self.pieces):
            return Status.EMPTY
        return Status.CERTIFIED

    @property
    def nonempty_pieces(self) -> tuple[Piece, ...]:
        return tuple(p for p in self.pieces if not p.is_empty)

    @cached_property
    def area(self) -> float | None:
        """Total area (m²); pieces overlap only on the axes.  None unless bounded."""
        if self.status is not Status.CERTIFIED:
            return None if self.status is Status.UNBOUNDED else 0.0
        return float(sum(p.area for p in self.nonempty_pieces))

    @cached_property
    def shape(self) -> ShapelyPolygon | MultiPolygon:
        """The union as a shapely geometry (bounded regions only)."""
        polys = [ShapelyPolygon(p.vertices) for p in self.nonempty_pieces
                 if shoelace(p.vertices) > 0]
        return shapely.union_all(polys) if polys else ShapelyPolygon()

    @cached_property
    def hull(self) -> Polytope | None:
        """The union as one polytope when it is convex, else None.

        The union is convex exactly when its convex hull has no more area than
        the pieces together.
        """
        if self.status is not Status.CERTIFIED or not self.area:
            return None
        V = np.vstack([p.vertices for p in self.nonempty_pieces])
        hull = Polytope.from_rows(*_hull_rows(V))
        if hull.area - self.area > CONVEXITY_TOL * max(hull.area, 1e-300):
            return None
        return hull

    @property
    def is_convex(self) -> bool:
        return self.hull is not None

    def contains_points(self, points: np.ndarray) -> np.ndarray:
        """Whether each set-point (n, 2) is certified (within the feasibility tolerance)."""
        pts = np.atleast_2d(points)
        inside = np.zeros(len(pts), dtype=bool)
        for piece in self.nonempty_pieces:
            inside |= piece.polytope.contains(pts)
        return inside

    def split(self, task: TaskRegion) -> list[tuple[Quadrant, np.ndarray]]:
        """The parts of ``task`` in each closed quadrant it meets with positive area,
        as (quadrant, vertices of that part)."""
        return split_by_quadrant(task, self.problem.motion.start_set_point)


def split_by_quadrant(task: TaskRegion, start: np.ndarray) -> list[tuple[Quadrant, np.ndarray]]:
    """:func:`certify.split.split_by_orthant` (kept under its x-y name)."""
    return split_by_orthant(task, start)


def _hull_rows(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Half-planes of the convex hull of 2-D ``points``."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points)
    # qhull's equations are n·p + offset ≤ 0 with outward unit normals.
    return hull.equations[:, :2], -hull.equations[:, 2]


def certified_region(problem: Problem, method: str | None = None) -> CertifiedRegion:
    """The region of set-points the bound method certifies.

    Parameters
    ----------
    problem : Problem
    method : str, optional
        A bound method name; default the problem's own.
    """
    bound_method = get_method(method or problem.method)
    pieces = tuple(build_piece(problem, bound_method, q) for q in QUADRANTS)
    return CertifiedRegion(problem, bound_method, pieces)
