"""The parameter searches: bracketed secant steps on the containment excess, and a
grid search started from a certified value, find what bisection over the full
grid finds, in fewer containment tests; a jumping excess still ends right."""

from __future__ import annotations

import numpy as np
import pytest

from certify.queries.robustness import (
    ETA_GRID,
    RELATIVE_RESOLUTION,
    largest_certified,
    largest_on_grid,
)
from certify.vocabulary import Status


def interval_excess(lo: float, hi: float, calls: list[float] | None = None):  # type: ignore[no-untyped-def]
    """≤ 0 exactly on [lo, hi], growing linearly (then quadratically) outside it."""
    def excess(x: float) -> float:
        if calls is not None:
            calls.append(x)
        gap = max(lo - x, x - hi)
        return gap + gap * abs(gap) if gap > 0 else gap
    return excess


def bisection_answer(lo: float, hi: float) -> float:
    """The largest certified value by plain bisection from the grid bracket."""
    k = int(np.searchsorted(ETA_GRID, hi, side="right")) - 1
    a, b = float(ETA_GRID[k]), float(ETA_GRID[k + 1])
    while b - a > RELATIVE_RESOLUTION * b:
        m = 0.5 * (a + b)
        a, b = (m, b) if lo <= m <= hi else (a, m)
    return a


@pytest.mark.parametrize("lo, hi", [(1e-4, 0.437), (0.01, 1.44), (0.2, 9.81), (3e-3, 5e3)])
@pytest.mark.parametrize("inside", [None, "own", "low", "outside"])
def test_the_search_finds_the_bisections_answer(lo, hi, inside):
    calls: list[float] = []
    hint = {None: None, "own": np.sqrt(lo * hi), "low": lo * 1.0001, "outside": hi * 3}[inside]
    found = largest_on_grid(interval_excess(lo, hi, calls), ETA_GRID, inside=hint)
    assert found.status is Status.CERTIFIED
    assert found.at_ceiling == (hi >= ETA_GRID[-1])
    if not found.at_ceiling:
        assert found.value <= hi
        assert found.value == pytest.approx(bisection_answer(lo, hi), rel=2 * RELATIVE_RESOLUTION)
    if inside in ("own", "low"):
        # a bisection over the grid, then secant steps: far fewer tests than the grid
        assert len(calls) < 30


def test_a_jumping_excess_ends_as_bisection_does():
    """An excess that only says yes or no (a step) gives the secant nothing: the
    search falls back to midpoints and still brackets the edge to the resolution."""
    edge = 3.7

    def step(x: float) -> float:
        return -1.0 if x <= edge else 1.0

    found = largest_certified(step, smallest=0.0)
    assert found.status is Status.CERTIFIED
    assert edge * (1 - 2 * RELATIVE_RESOLUTION) <= found.value <= edge


def test_a_smooth_excess_takes_few_tests():
    calls: list[float] = []
    found = largest_certified(interval_excess(0.0, 4.310649279737845, calls), smallest=0.0)
    assert found.value == pytest.approx(4.310649279737845, rel=RELATIVE_RESOLUTION)
    assert found.value <= 4.310649279737845
    assert len(calls) < 33           # doubling to [4, 8], then bisection, takes 38


def test_a_certified_design_between_grid_values_is_found_from_inside():
    """Certified only on [0.05, 0.051], between two grid values: the scan finds no
    certified grid value, the search from the design's own η does."""
    excess = interval_excess(0.05, 0.051)
    assert largest_on_grid(excess, ETA_GRID).status is Status.NOT_CERTIFIED
    found = largest_on_grid(excess, ETA_GRID, inside=0.0505)
    assert found.status is Status.CERTIFIED and found.value == pytest.approx(0.051, rel=1e-9)


def test_not_certified_at_the_smallest_value():
    assert largest_certified(lambda x: 1.0, smallest=0.0).status is Status.NOT_CERTIFIED
    assert largest_certified(lambda x: float("inf"), smallest=0.0).value is None
