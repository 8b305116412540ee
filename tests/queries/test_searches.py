"""The parameter searches: a grid search started from a certified value finds what
the full scan finds, in fewer containment tests."""

from __future__ import annotations

import numpy as np
import pytest

from certify.queries.robustness import ETA_GRID, largest_on_grid
from certify.vocabulary import Status


@pytest.mark.parametrize("lo, hi", [(1e-4, 0.437), (0.01, 1.44), (0.2, 9.81), (3e-3, 5e3)])
@pytest.mark.parametrize("inside", [None, "own", "low", "outside"])
def test_the_search_from_inside_finds_the_full_scans_answer(lo, hi, inside):
    tests: list[float] = []

    def holds(x: float) -> bool:
        tests.append(x)
        return lo <= x <= hi

    hint = {None: None, "own": np.sqrt(lo * hi), "low": lo * 1.0001, "outside": hi * 3}[inside]
    full = largest_on_grid(lambda x: lo <= x <= hi, ETA_GRID)
    found = largest_on_grid(holds, ETA_GRID, inside=hint)
    assert found.status == full.status == Status.CERTIFIED
    assert found.at_ceiling == full.at_ceiling == (hi >= ETA_GRID[-1])
    if not full.at_ceiling:
        assert found.value == pytest.approx(hi, rel=1e-9)
        assert full.value == pytest.approx(hi, rel=1e-9)
    if inside in ("own", "low"):
        # a bisection over the grid, not a scan of it
        assert len(tests) < len(ETA_GRID)


def test_a_certified_design_between_grid_values_is_found_from_inside():
    """Certified only on [0.05, 0.051], between two grid values: the scan finds no
    certified grid value, the search from the design's own η does."""
    def holds(x: float) -> bool:
        return 0.05 <= x <= 0.051

    assert largest_on_grid(holds, ETA_GRID).status is Status.NOT_CERTIFIED
    found = largest_on_grid(holds, ETA_GRID, inside=0.0505)
    assert found.status is Status.CERTIFIED and found.value == pytest.approx(0.051, rel=1e-9)
