"""Questions about the certified set of a one-axis motion (intervals).

The shape queries of :mod:`certify.queries.geometry` reduce to interval
arithmetic: the "disc" is the longest interval's midpoint and half-length,
the "box" the longest interval itself, the projection a clamp.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from certify.line import LineRegion
from certify.queries._answer import Answer, as_list
from certify.queries.geometry import BoxAnswer, ChebyshevAnswer, ProjectAnswer
from certify.status import Status


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _span(lo: float, hi: float) -> str:
    """[lo, hi], written with ∞ (and an open end) where unbounded."""
    left = f"[{lo:.6g}" if np.isfinite(lo) else "(-∞"
    right = f"{hi:.6g}]" if np.isfinite(hi) else "∞)"
    return f"{left}, {right}"


@dataclass(frozen=True, kw_only=True, eq=False)
class LineRegionAnswer(Answer):
    """The certified intervals of a one-axis motion."""

    kind: ClassVar[str] = "region"

    @property
    def area(self) -> float | None:
        """The total length (m), the measure of a one-axis set."""
        return self.region.length if self.region.status is Status.CERTIFIED else None

    def payload(self) -> dict[str, Any]:
        pieces = []
        for piece in self.region.pieces:
            lo, hi = piece.interval
            pieces.append({
                "quadrant": list(piece.quadrant), "A": as_list(piece.A), "b": as_list(piece.b),
                "vertices": None if piece.is_empty else [[_finite(lo)], [_finite(hi)]],
                "interval": None if piece.is_empty else [_finite(lo), _finite(hi)],
                "area": piece.length if piece.is_bounded else None,
                "empty": piece.is_empty, "bounded": piece.is_bounded})
        return {"area": self.area, "length": self.area,
                "intervals": [[_finite(lo), _finite(hi)] for lo, hi in self.region.intervals],
                "bounded": self.region.status is not Status.UNBOUNDED,
                "empty": self.region.status is Status.EMPTY, "convex":
                len(self.region.intervals) == 1, "pieces": pieces}

    def summary(self) -> str:
        if self.region.status is Status.EMPTY:
            return "certified set: empty"
        axis = "xyz"[self.region.problem.motion.axes[0]]
        spans = " ∪ ".join(_span(lo, hi) for lo, hi in self.region.intervals)
        text = f"certified {axis}_d ({self.method} method): {spans} m"
        if self.region.status is Status.UNBOUNDED:
            text += " (unbounded)"
        return text


def line_region_summary(region: LineRegion) -> LineRegionAnswer:
    return LineRegionAnswer(status=region.status, region=region,
                            how="tension conditions per direction of motion, as intervals")


def _longest(region: LineRegion) -> tuple[float, float] | None:
    spans = [s for s in region.intervals if s[1] > s[0]]
    return max(spans, key=lambda s: s[1] - s[0]) if spans else None


def line_chebyshev(region: LineRegion) -> ChebyshevAnswer:
    """The midpoint and half-length of the longest certified interval."""
    how = "longest certified interval: midpoint and half-length (exact)"
    span = _longest(region)
    if region.status is not Status.CERTIFIED or span is None:
        status = region.status if region.status is not Status.CERTIFIED else Status.EMPTY
        return ChebyshevAnswer(status=status, region=region, center=None, radius=None, how=how)
    lo, hi = span
    return ChebyshevAnswer(status=Status.CERTIFIED, region=region,
                           center=np.array([0.5 * (lo + hi)]), radius=0.5 * (hi - lo), how=how)


def line_box(region: LineRegion) -> BoxAnswer:
    """The longest certified interval."""
    how = "longest certified interval (exact)"
    span = _longest(region)
    if region.status is not Status.CERTIFIED or span is None:
        status = region.status if region.status is not Status.CERTIFIED else Status.EMPTY
        return BoxAnswer(status=status, region=region, lower=None, upper=None, how=how)
    return BoxAnswer(status=Status.CERTIFIED, region=region, lower=np.array([span[0]]),
                     upper=np.array([span[1]]), how=how)


def line_project(region: LineRegion, point: np.ndarray) -> ProjectAnswer:
    """The nearest certified set-point: a clamp into the nearest interval."""
    requested = np.asarray(point, dtype=float).reshape(1)
    how = "clamp into each certified interval, nearest kept (exact)"
    if region.status is Status.EMPTY:
        return ProjectAnswer(status=Status.EMPTY, region=region, requested=requested,
                             point=None, distance=None, how=how)
    x = float(requested[0])
    best = min((min(max(x, lo), hi) for lo, hi in region.intervals), key=lambda c: abs(c - x))
    return ProjectAnswer(status=Status.CERTIFIED, region=region, requested=requested,
                         point=np.array([best]), distance=abs(best - x), how=how)
