"""The largest tolerated disturbance and reaching rate of many designs at once.

:func:`certify.queries.robustness.largest_certified` and
:func:`~certify.queries.robustness.largest_on_grid` with a leading design axis:
every design's search advances in step with the others', each step one stacked
containment test of the designs still searching (``probe``).  The steps are the
single path's (doubling, or the grid and its bisection, then the bracketed
secant steps of :func:`certify.queries.robustness._refine`), so that the two
paths take the same route wherever their tests agree.

Where they might not, the answer is checked instead: the value x* a search
reports is the single path's to within its resolution when the containment
excess is clearly negative (below −:data:`~certify.batch.task.MARGIN`) at
x*(1 − :data:`CHECKED`) and clearly positive at x*(1 + :data:`CHECKED`) beyond its
bracket's upper end: the single path's excess there is the same to rounding, so
its own search ends in that interval too (both assume what it assumes:
certification is monotone in the scale, an interval in η).  Every other test
on the route is asked to be clear of 0 as well, and a design whose excess is
too flat to be clear there, or whose test is left to the single path, is left
to it whole (``decided`` False).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from certify.batch.task import MARGIN
from certify.queries.robustness import CEILING, ETA_GRID, RELATIVE_RESOLUTION
from certify.vocabulary import Status

#: probe(rows, x) → (excess (m), known): the containment test of designs ``rows``
#: with their parameter at ``x`` (one value each), and where it is decided here
#: (whatever its distance from 0).
Probe = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]

#: The status of a largest tolerated value certified at its search's ceiling: the
#: number is that ceiling, a lower bound only (nothing beyond it was tested).
LOWER_BOUND = "lower_bound"
#: The relative offsets below and above a search's answer at which its excess must
#: be clear of 0 (a few times the resolution).
CHECKED = 4 * RELATIVE_RESOLUTION
#: A refinement still open after this many steps is left to the single path (its
#: bracket halves at least every other step: some 70 suffice from any bracket).
MAX_STEPS = 400
#: Fewer designs than this still refining are left to the single path: a stacked
#: test costs some milliseconds whatever its size, the single path's a fraction of
#: one per design, and the last brackets (an excess with kinks, where the secant
#: steps are slow) would otherwise cost a stacked test each.
FEW = 16


@dataclass(frozen=True)
class Searched:
    """Each design's largest certified value (NaN for none), its status, whether it is
    the search's ceiling (a lower bound only) and whether it is decided here; and
    the lower end of the bracket it was refined from (NaN where none was)."""

    value: np.ndarray
    status: np.ndarray
    at_ceiling: np.ndarray
    decided: np.ndarray
    refined_from: np.ndarray


class _Search:
    """The state of n searches: brackets [lo, hi] (lo certified, hi not) and their
    excess, and what is settled."""

    def __init__(self, probe: Probe, n: int) -> None:
        self.probe = probe
        self.lo = np.zeros(n)
        self.hi = np.zeros(n)
        self.f_lo = np.zeros(n)
        self.f_hi = np.zeros(n)
        self.decided = np.ones(n, dtype=bool)
        self.open = np.ones(n, dtype=bool)        # still to refine
        self.value = np.full(n, np.nan)
        self.found = np.zeros(n, dtype=bool)
        self.ceiling = np.zeros(n, dtype=bool)
        self.refined_from = np.full(n, np.nan)

    def test(self, rows: np.ndarray, x: np.ndarray, clear: bool = True) -> np.ndarray:
        """The excess of ``rows`` at ``x``; a test not decided here, or (``clear``) within
        :data:`MARGIN` of 0, leaves its design to the single path."""
        f = np.full(len(rows), np.inf)
        if len(rows):
            f, known = self.probe(rows, x)
            ok = known & (np.abs(f) > MARGIN) if clear else known
            self.decided[rows] &= ok
        return f

    def settle(self, rows: np.ndarray, value: np.ndarray, ceiling: bool = False) -> None:
        self.value[rows] = value
        self.found[rows] = True
        self.ceiling[rows] = ceiling
        self.open[rows] = False

    def refine(self) -> None:
        """:func:`certify.queries.robustness._refine` on every open bracket, then the
        check of each answer."""
        n = len(self.lo)
        lo, hi, f_lo, f_hi = self.lo, self.hi, self.f_lo, self.f_hi
        self.refined_from = np.where(self.open, lo, np.nan)
        side = np.zeros(n)
        last = np.full(n, np.nan)         # the widths of the last two steps
        before = np.full(n, np.nan)
        steps = np.zeros(n, dtype=int)
        for _ in range(MAX_STEPS):
            go = self.open & self.decided & (hi - lo > RELATIVE_RESOLUTION * hi)
            if not go.any():
                break
            if go.sum() < FEW:
                self.decided &= ~go
                break
            rows = np.flatnonzero(go)
            a, b, fa, fb = lo[rows], hi[rows], f_lo[rows], f_hi[rows]
            x = 0.5 * (a + b)
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                use = (np.isfinite(fa) & np.isfinite(fb) & (fb > fa)
                       & ((steps[rows] < 2) | (b - a <= 0.5 * before[rows])))
                secant = (a * fb - b * fa) / (fb - fa)
            step = 0.5 * RELATIVE_RESOLUTION * b
            use &= (a + step < b - step) & np.isfinite(secant)
            x = np.where(use, np.minimum(np.maximum(secant, a + step), b - step), x)
            before[rows], last[rows] = last[rows], b - a
            steps[rows] += 1
            f_x = self.test(rows, x, clear=False)
            inside = f_x <= 0
            up, down = rows[inside], rows[~inside]
            lo[up], f_lo[up] = x[inside], f_x[inside]
            f_hi[up] = np.where(side[up] < 0, 0.5 * f_hi[up], f_hi[up])
            side[up] = -1
            hi[down], f_hi[down] = x[~inside], f_x[~inside]
            f_lo[down] = np.where(side[down] > 0, 0.5 * f_lo[down], f_lo[down])
            side[down] = 1
        else:
            self.decided &= ~(self.open & (hi - lo > RELATIVE_RESOLUTION * hi))
        rows = np.flatnonzero(self.open & self.decided)
        below = self.test(rows, lo[rows] * (1 - CHECKED))
        above = self.test(rows, hi[rows] * (1 + CHECKED))
        self.decided[rows] &= (below < 0) & (above > 0)
        self.settle(rows, lo[rows])

    def result(self) -> Searched:
        status = np.where(self.found, Status.CERTIFIED.value,
                          Status.NOT_CERTIFIED.value).astype(object)
        return Searched(np.where(self.found, self.value, np.nan), status, self.ceiling,
                        self.decided, self.refined_from)


def largest_scales(probe: Probe, n: int) -> Searched:
    """The largest s ≥ 0 with excess ≤ 0 for each of n designs
    (:func:`certify.queries.robustness.largest_certified` from 0): doubling from 1
    brackets it, up to :data:`~certify.queries.robustness.CEILING`."""
    search = _Search(probe, n)
    every = np.arange(n)
    f0 = search.test(every, np.zeros(n))
    search.open &= f0 <= 0
    search.f_lo[:] = f0
    search.hi[:] = 1.0
    rows = np.flatnonzero(search.open)
    search.f_hi[rows] = search.test(rows, search.hi[rows])
    while True:
        grow = np.flatnonzero(search.open & search.decided & (search.f_hi <= 0))
        if not len(grow):
            break
        search.lo[grow], search.f_lo[grow] = search.hi[grow], search.f_hi[grow]
        search.hi[grow] *= 2
        over = grow[search.hi[grow] > CEILING]
        if len(over):
            f_ceiling = search.test(over, np.full(len(over), CEILING))
            search.settle(over[f_ceiling <= 0], np.full(int(np.sum(f_ceiling <= 0)), CEILING),
                          ceiling=True)
            capped = over[f_ceiling > 0]
            search.hi[capped], search.f_hi[capped] = CEILING, f_ceiling[f_ceiling > 0]
        rest = grow[search.hi[grow] <= CEILING]
        search.f_hi[rest] = search.test(rest, search.hi[rest])
    search.refine()
    return search.result()


def largest_on_grid(probe: Probe, n: int, inside: np.ndarray) -> Searched:
    """The largest x with excess ≤ 0 for each of n designs, for a property certified on
    an interval of x (:func:`certify.queries.robustness.largest_on_grid` over
    :data:`~certify.queries.robustness.ETA_GRID`): where the design's own value
    ``inside`` (NaN: none) lies within the grid and is certified, the grid values
    above it bisected; elsewhere the whole grid scanned; then the refinement up to
    the next grid value."""
    grid = ETA_GRID
    search = _Search(probe, n)
    every = np.arange(n)
    within = np.flatnonzero(np.isfinite(inside) & (grid[0] < inside) & (inside < grid[-1]))
    f_inside = search.test(within, inside[within])
    climbing = within[f_inside <= 0]
    # above[lo] certified (lo = −1: the own value), above[hi] not
    first = np.searchsorted(grid, inside[climbing], side="right")
    count = len(grid) - first
    lo, hi = np.full(len(climbing), -1), count.copy()
    f_lo, f_hi = f_inside[f_inside <= 0], np.full(len(climbing), np.inf)
    while True:
        step = np.flatnonzero((hi - lo > 1) & search.decided[climbing])
        if not len(step):
            break
        mid = (lo[step] + hi[step]) // 2
        f_mid = search.test(climbing[step], grid[first[step] + mid])
        up = f_mid <= 0
        lo[step[up]], f_lo[step[up]] = mid[up], f_mid[up]
        hi[step[~up]], f_hi[step[~up]] = mid[~up], f_mid[~up]
    top = hi == count
    search.settle(climbing[top], np.full(int(top.sum()), grid[-1]), ceiling=True)
    rest = ~top
    rows = climbing[rest]
    below = grid[first[rest] + np.maximum(lo[rest], 0)]
    search.lo[rows] = np.where(lo[rest] < 0, inside[rows], below)
    search.f_lo[rows] = f_lo[rest]
    search.hi[rows] = grid[np.minimum(first[rest] + hi[rest], len(grid) - 1)]
    search.f_hi[rows] = f_hi[rest]
    # the whole grid for the others
    scanned = np.setdiff1d(every, climbing)
    values = np.full((len(scanned), len(grid)), np.inf)
    for k, x in enumerate(grid):
        values[:, k] = search.test(scanned, np.full(len(scanned), x))
    ok = values <= 0
    none = ~ok.any(axis=1)
    search.open[scanned[none]] = False
    last = np.where(none, -1, len(grid) - 1 - np.argmax(ok[:, ::-1], axis=1))
    at_top = ~none & (last == len(grid) - 1)
    search.settle(scanned[at_top], np.full(int(at_top.sum()), grid[-1]), ceiling=True)
    inner = ~none & ~at_top
    rows, k = scanned[inner], last[inner]
    search.lo[rows], search.f_lo[rows] = grid[k], values[inner, k]
    search.hi[rows], search.f_hi[rows] = grid[k + 1], values[inner, k + 1]
    search.refine()
    return search.result()
