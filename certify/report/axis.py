"""One-axis motions (kinds ``"x"``, ``"y"``, ``"z"``): the finite window of the axis a
report draws and samples, and the certified tension lower bound along it.

A one-axis certified set may be unbounded (downward z motion, the paper's
Eq. 33).  Nothing infinite is drawn or evaluated: the :class:`AxisWindow` holds
every finite interval end, the start and the requirement region, and reaches
a little further on a side where some interval is unbounded; that side is
flagged ``open`` so figures draw an arrow and text says "unbounded".
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from certify.problem import Problem
from certify.queries.tension import interval_margins

#: Cells of the tension lower bound along the axis, over the whole window.
PROFILE_CELLS = 120
#: How far past the farthest finite point an unbounded side is drawn (a fraction of the
#: finite span).
UNBOUNDED_REACH = 0.5


@dataclass(frozen=True)
class AxisWindow:
    """The finite part of a one-axis motion's axis that a report draws and samples.

    ``lower``/``upper`` hold every finite interval end (of every method and
    disturbance level), the start and the requirement region; a side where some
    interval is unbounded extends further and is flagged ``open_lower`` /
    ``open_upper``: nothing beyond it is evaluated or drawn.
    """

    axis: int
    lower: float
    upper: float
    open_lower: bool
    open_upper: bool

    @property
    def name(self) -> str:
        return "xyz"[self.axis]

    def clip(self, lo: float, hi: float) -> tuple[float, float]:
        return max(lo, self.lower), min(hi, self.upper)


def axis_window(problem: Problem, regions: Sequence[Any]) -> AxisWindow:
    """The window of ``problem``'s axis for the intervals of ``regions``."""
    axis = problem.motion.axes[0]
    start = float(problem.motion.start_set_point[0])
    finite = [start]
    open_lo = open_hi = False
    for region in regions:
        for lo, hi in region.intervals:
            open_lo |= not np.isfinite(lo)
            open_hi |= not np.isfinite(hi)
            finite += [float(v) for v in (lo, hi) if np.isfinite(v)]
    task = problem.requirements.region
    if task is not None:
        finite += [float(task.lower[0]), float(task.upper[0])]
    lo, hi = min(finite), max(finite)
    span = max(hi - lo, 0.1)
    pad = 0.05 * span
    lower = lo - (UNBOUNDED_REACH * span if open_lo else pad)
    upper = hi + (UNBOUNDED_REACH * span if open_hi else pad)
    # Round outward to a tidy value (a twentieth of the span's decade), so the edge
    # where an unbounded set stops being drawn reads as a plain number.
    step = 10.0 ** np.floor(np.log10(span)) / 20.0
    lower = float(np.round(np.floor(lower / step) * step, 12))
    upper = float(np.round(np.ceil(upper / step) * step, 12))
    if axis == 2:
        lower = max(lower, 0.0)       # depths are positive: the base plane is z = 0
    return AxisWindow(axis, lower + 0.0, upper + 0.0, open_lo, open_hi)


@dataclass(frozen=True, eq=False)
class TensionProfile:
    """The certified lower bound on every cable's tension over small intervals of
    set-points along the axis (:func:`certify.queries.margin` per cell).

    Cell k is ``lower[k] ≤ x_d ≤ upper[k]``; ``bound[k]`` is its certified minimum
    tension (N), NaN when the query gives no number for it; ``cable[k]`` the
    tightest cable.  Cells tile the certified intervals within the window only.
    """

    lower: np.ndarray
    upper: np.ndarray
    bound: np.ndarray
    cable: tuple[int | None, ...]

    def at(self, points: np.ndarray) -> np.ndarray:
        """The bound of the first cell holding each point (NaN outside every cell)."""
        p = np.asarray(points, dtype=float).reshape(-1)
        out = np.full(len(p), np.nan)
        for k in range(len(self.lower)):
            inside = (p >= self.lower[k]) & (p <= self.upper[k]) & np.isnan(out)
            out[inside] = self.bound[k]
        return out

    @property
    def minimum(self) -> float | None:
        finite = self.bound[np.isfinite(self.bound)]
        return float(finite.min()) if finite.size else None


def tension_profile(region: Any, window: AxisWindow,
                    cells: int = PROFILE_CELLS) -> TensionProfile:
    """:func:`certify.queries.margin` over cells tiling each certified interval of
    ``region`` within ``window`` (about ``cells`` cells over the window's length),
    every cell at once (:func:`certify.queries.tension.interval_margins`)."""
    width = (window.upper - window.lower) / cells
    lower: list[float] = []
    upper: list[float] = []
    for lo, hi in region.intervals:
        a, b = window.clip(lo, hi)
        if not b > a:
            continue
        n = max(int(np.ceil((b - a) / width)), 4)
        edges = np.linspace(a, b, n + 1)
        for c0, c1 in itertools.pairwise(edges):
            lower.append(float(c0))
            upper.append(float(c1))
    bound, cable = interval_margins(region, np.array(lower), np.array(upper))
    return TensionProfile(np.array(lower), np.array(upper), bound, cable)

