"""The certified set of a one-axis motion ("x", "y" or "z"): two intervals.

For each direction σ = ±1 of the set-point relative to the start, the piece
{p : σ(p − p_0) ≥ 0, A_σ p ≤ b_σ} is an interval (possibly unbounded, e.g.
downward z motion, which the paper's Eq. 33 certifies for every depth).  The
certified set is their union, an interval when both hold the start.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from certify.bounds import BoundMethod, Orthant, QuadrantBounds, assumptions_for, get_method
from certify.conditions import quadrant_rows, tension_rows
from certify.polytope import FEASIBILITY_TOL, normalise_rows
from certify.problem import Problem
from certify.shapes import TaskRegion
from certify.split import split_by_orthant
from certify.status import Status

DIRECTIONS: tuple[Orthant, ...] = ((1,), (-1,))


@dataclass(frozen=True, eq=False)
class Segment:
    """The certified set-points on one side of the start: [lower, upper]."""

    quadrant: Orthant
    A: np.ndarray
    b: np.ndarray
    bounds: QuadrantBounds

    @cached_property
    def interval(self) -> tuple[float, float]:
        a, b = self.A[:, 0], self.b
        lower = max([bi / ai for ai, bi in zip(a, b, strict=True) if ai < 0], default=-np.inf)
        upper = min([bi / ai for ai, bi in zip(a, b, strict=True) if ai > 0], default=np.inf)
        if np.any((a == 0) & (b < -FEASIBILITY_TOL)):
            return (np.inf, -np.inf)
        return (float(lower), float(upper))

    @property
    def is_empty(self) -> bool:
        lo, hi = self.interval
        return lo > hi + FEASIBILITY_TOL

    @property
    def is_bounded(self) -> bool:
        return self.is_empty or bool(np.all(np.isfinite(self.interval)))

    @property
    def length(self) -> float:
        lo, hi = self.interval
        return 0.0 if self.is_empty else max(hi - lo, 0.0)


@dataclass(frozen=True, eq=False)
class LineRegion:
    """The set-points a bound method certifies for a one-axis motion."""

    problem: Problem
    method: BoundMethod
    pieces: tuple[Segment, ...]

    @property
    def assumptions(self) -> tuple[str, ...]:
        """The method's assumptions and the switching semantics its bounds cover."""
        return assumptions_for(self.method, self.problem.switching.describe())

    @property
    def nonempty_pieces(self) -> tuple[Segment, ...]:
        return tuple(p for p in self.pieces if not p.is_empty)

    @cached_property
    def status(self) -> Status:
        if not self.nonempty_pieces:
            return Status.EMPTY
        if any(not p.is_bounded for p in self.nonempty_pieces):
            return Status.UNBOUNDED
        return Status.CERTIFIED

    @cached_property
    def intervals(self) -> list[tuple[float, float]]:
        """The union as disjoint closed intervals, in increasing order."""
        spans = sorted(p.interval for p in self.nonempty_pieces)
        merged: list[tuple[float, float]] = []
        for lo, hi in spans:
            if merged and lo <= merged[-1][1] + FEASIBILITY_TOL:
                merged[-1] = (merged[-1][0], max(merged[-1][1], hi))
            else:
                merged.append((lo, hi))
        return merged

    @property
    def length(self) -> float | None:
        """Total length (m); None when unbounded."""
        if self.status is Status.UNBOUNDED:
            return None
        return float(sum(hi - lo for lo, hi in self.intervals))

    @property
    def area(self) -> float | None:
        """The measure of the set (its length, for a one-axis motion)."""
        return self.length

    def contains_points(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1)
        inside = np.zeros(len(p), dtype=bool)
        for lo, hi in self.intervals:
            inside |= (p >= lo - FEASIBILITY_TOL) & (p <= hi + FEASIBILITY_TOL)
        return inside

    def split(self, task: TaskRegion) -> list[tuple[Orthant, np.ndarray]]:
        return split_by_orthant(task, self.problem.motion.start_set_point)


def build_segment(problem: Problem, method: BoundMethod, quadrant: Orthant) -> Segment:
    bounds = method(problem, quadrant)
    A_t, b_t = tension_rows(problem, bounds)
    A_q, b_q = quadrant_rows(problem, quadrant)
    A, b = normalise_rows(np.vstack([A_q, bounds.A_extra, A_t]),
                          np.concatenate([b_q, bounds.b_extra, b_t]))
    return Segment(quadrant, A, b, bounds)


def certified_line(problem: Problem, method: str | None = None) -> LineRegion:
    """The certified set of a one-axis motion."""
    bound_method = get_method(method or problem.method)
    return LineRegion(problem, bound_method,
                      tuple(build_segment(problem, bound_method, q) for q in DIRECTIONS))
