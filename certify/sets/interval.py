"""The certified set of a one-axis motion ("x", "y" or "z"): two intervals.

For each direction σ = ±1 of the set-point relative to the start, the piece
{p : σ(p − p_0) ≥ 0, A_σ p ≤ b_σ} is an interval (possibly unbounded, e.g.
downward z motion, which the paper's Eq. 33 certifies for every depth).  The
certified set is their union, an interval when both hold the start.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np

from certify.bounds import Orthant, QuadrantBounds
from certify.sets.base import CertifiedSet, LinearPiece
from certify.shapes import TaskRegion
from certify.tolerance import CERTIFY_TOL, GEOMETRY_TOL


@dataclass(frozen=True, eq=False)
class Segment(LinearPiece):
    """The certified set-points on one side of the start: [lower, upper]."""

    @property
    def A(self) -> np.ndarray:  # noqa: N802 (the H-representation A p ≤ b)
        return self.rows[0]

    @property
    def b(self) -> np.ndarray:
        return self.rows[1]

    @cached_property
    def interval(self) -> tuple[float, float]:
        """[lower, upper]; (inf, −inf) when empty."""
        a, b = self.A[:, 0], self.b
        if np.any((a == 0) & (b < 0)):
            return (np.inf, -np.inf)
        lower = max([bi / ai for ai, bi in zip(a, b, strict=True) if ai < 0], default=-np.inf)
        upper = min([bi / ai for ai, bi in zip(a, b, strict=True) if ai > 0], default=np.inf)
        return (float(lower), float(upper))

    @property
    def is_empty(self) -> bool:
        lo, hi = self.interval
        # Exact: an interval whose ends crossed by rounding holds no set-point.
        return lo > hi

    @property
    def is_bounded(self) -> bool:
        return self.is_empty or bool(np.all(np.isfinite(self.interval)))

    @property
    def length(self) -> float:
        """hi − lo: 0 when empty, inf when unbounded."""
        lo, hi = self.interval
        return 0.0 if self.is_empty else max(hi - lo, 0.0)

    @property
    def measure(self) -> float:
        return self.length

    def contains(self, points: np.ndarray, tol: float = CERTIFY_TOL) -> np.ndarray:
        if self.is_empty:
            return np.zeros(len(np.atleast_1d(points)), dtype=bool)
        p = np.asarray(points, dtype=float).reshape(-1)
        lo, hi = self.interval
        return (p >= lo - tol) & (p <= hi + tol)


@dataclass(frozen=True, eq=False)
class IntervalSet(CertifiedSet):
    """The set-points a bound method certifies for a one-axis motion."""

    dimension: ClassVar[int] = 1
    measure_name: ClassVar[str] = "length"
    measure_unit: ClassVar[str] = "m"

    def make_piece(self, orthant: Orthant, bounds: QuadrantBounds) -> Segment:
        return Segment(orthant, bounds, self.problem, self.start)

    @property
    def pieces(self) -> tuple[Segment, ...]:  # type: ignore[override]
        return tuple(self.piece(q) for q in self.orthants)  # type: ignore[misc]

    @property
    def nonempty_pieces(self) -> tuple[Segment, ...]:  # type: ignore[override]
        return tuple(p for p in self.pieces if not p.is_empty)

    @cached_property
    def intervals(self) -> list[tuple[float, float]]:
        """The union as disjoint closed intervals, in increasing order."""
        spans = sorted(p.interval for p in self.nonempty_pieces)
        merged: list[tuple[float, float]] = []
        for lo, hi in spans:
            if merged and lo <= merged[-1][1] + GEOMETRY_TOL * max(1.0, abs(lo)):
                merged[-1] = (merged[-1][0], max(merged[-1][1], hi))
            else:
                merged.append((lo, hi))
        return merged

    def distance_outside(self, task: TaskRegion) -> float:
        """min(a − lo, hi − b) for the task [a, b] inside the merged certified
        interval [lo, hi] (infinite when both ends are)."""
        a, b = float(task.lower[0]), float(task.upper[0])  # type: ignore[union-attr]
        for lo, hi in self.intervals:
            if lo <= a and b <= hi:
                return max(0.0, min(a - lo, hi - b))
        return 0.0                          # certified up to the merge tolerance

    @property
    def length(self) -> float | None:
        """Total length (m); None when unbounded."""
        return self.measure
