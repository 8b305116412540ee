"""The queries' hot paths call Clarabel directly (no modelling layer): they must
give the cvxpy statements' answers, and keep the status discipline."""

from __future__ import annotations

import itertools
from types import SimpleNamespace

import numpy as np
import pytest
from factories import shipped

import certify.queries.solver as solver
from certify.polytope import Polytope
from certify.problem import load_problem
from certify.queries.box import (
    SIDES,
    SKIPPED,
    box_pattern,
    box_pattern_direct,
    largest_planar_box,
    pattern_bound,
)
from certify.queries.solver import DIRECT_TOLERANCE, smallest_step
from certify.workspace import certified_set

PLANAR = ["acc2004-table1-xy-F0", "acc2004-table1-xy-F3",
          "illustrative-rectangular-frame-xy-F3", "illustrative-robocrane-3-3-xy-F3"]


@pytest.fixture
def tight_cvxpy(monkeypatch: pytest.MonkeyPatch) -> None:
    """cvxpy's Clarabel at the direct path's tolerances, so both optima are as exact."""
    def solve(prob):  # type: ignore[no-untyped-def]
        prob.solve(solver="CLARABEL", tol_gap_abs=DIRECT_TOLERANCE,
                   tol_gap_rel=DIRECT_TOLERANCE, tol_feas=DIRECT_TOLERANCE)
        return str(prob.status)

    monkeypatch.setattr(solver, "solve", solve)


@pytest.mark.parametrize("stem", PLANAR)
@pytest.mark.parametrize("method", ["paper", "phase"])
def test_direct_box_patterns_match_cvxpy(tight_cvxpy, stem, method):
    region = certified_set(load_problem(shipped(stem)), method)
    polytopes = {p.orthant: p.polytope for p in region.pieces}
    for sides in itertools.product(SIDES, repeat=2):
        raw, lo, hi = box_pattern_direct(polytopes, region.start, sides)
        ref_raw, ref_lo, ref_hi = box_pattern(polytopes, region.start, sides)
        assert raw == ref_raw, sides
        if lo is None:
            assert ref_lo is None
            continue
        area, ref_area = np.prod(hi - lo), np.prod(ref_hi - ref_lo)
        assert area == pytest.approx(ref_area, rel=1e-9), sides
        # a log-area optimum is flat: its corners agree to the square root of the gap
        np.testing.assert_allclose(lo, ref_lo, atol=1e-4)


@pytest.mark.parametrize("stem", PLANAR)
@pytest.mark.parametrize("eta", [0.02, 0.1, 0.5])
def test_patterns_left_unsolved_could_not_hold_a_larger_box(tight_cvxpy, stem, eta):
    # largest_planar_box skips a pattern whose quadrants hold less area than the best
    # box found: its answer is the largest of all nine cvxpy optima all the same
    problem = load_problem(shipped(stem))
    region = certified_set(problem.with_reaching_rate(eta * problem.controller.reaching_rate[0]
                                                       / 0.1))
    polytopes = {p.orthant: p.polytope for p in region.pieces}
    raws, best = largest_planar_box(polytopes, region.start)
    areas = []
    for sides in itertools.product(SIDES, repeat=2):
        _, lo, hi = box_pattern(polytopes, region.start, sides)
        if lo is not None:
            areas.append(float(np.prod(hi - lo)))
    if not areas:
        assert best is None
        return
    assert best is not None and best[0] == pytest.approx(max(areas), rel=1e-9)
    assert SKIPPED in raws or len(areas) < 2


def test_a_pattern_whose_quadrant_holds_the_largest_box_is_solved(tight_cvxpy):
    # one large quadrant, three small: the box across the start is small, the box in
    # the large quadrant four square metres; the small quadrants' patterns are skipped
    def square(x0: float, y0: float, x1: float, y1: float) -> Polytope:
        A = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
        return Polytope.from_rows(A, np.array([x1, -x0, y1, -y0]))

    polytopes = {(1, 1): square(0, 0, 2, 2), (1, -1): square(0, -0.1, 0.1, 0),
                 (-1, 1): square(-0.1, 0, 0, 0.1), (-1, -1): square(-0.1, -0.1, 0, 0)}
    start = np.zeros(2)
    raws, best = largest_planar_box(polytopes, start)
    areas = [float(np.prod(hi - lo)) for _, lo, hi in
             (box_pattern(polytopes, start, sides) for sides in itertools.product(SIDES, repeat=2))
             if lo is not None]
    assert best is not None and best[0] == pytest.approx(max(areas), rel=1e-9)
    assert best[0] == pytest.approx(4.0, rel=1e-8)
    assert raws.count(SKIPPED) >= 1


def test_an_unbounded_quadrant_bounds_no_pattern():
    # found by CI: a slice of an x-y-z set can leave a quadrant's polytope unbounded
    A = np.array([[1.0, 0.0], [0.0, 1.0]])
    open_quadrant = Polytope.from_rows(A, np.array([1.0, 1.0]))
    small = Polytope.from_rows(np.vstack([A, -A]), np.array([0.1, 0.1, 0.0, 0.0]))
    polytopes = {(1, 1): small, (1, -1): small, (-1, 1): small, (-1, -1): open_quadrant}
    assert pattern_bound(polytopes, ("below", "below")) == np.inf
    assert pattern_bound(polytopes, ("above", "above")) == pytest.approx(0.01)


def test_direct_box_pattern_of_a_square_is_the_square():
    from certify.polytope import Polytope

    square = Polytope.from_rows(np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]]),
                                np.array([1.0, 1.0, 2.0, 2.0]))
    start = np.zeros(2)
    raw, lo, hi = box_pattern_direct({q: square for q in itertools.product((1, -1), repeat=2)},
                                     start, ("across", "across"))
    assert raw == "optimal"
    np.testing.assert_allclose(lo, [-1, -2], atol=1e-7)
    np.testing.assert_allclose(hi, [1, 2], atol=1e-7)


@pytest.mark.parametrize("status, expected", [
    ("Solved", "optimal"), ("AlmostSolved", "optimal_inaccurate"),
    ("PrimalInfeasible", "infeasible"), ("MaxIterations", "MaxIterations")])
def test_clarabel_statuses_in_cvxpys_words(monkeypatch, status, expected):
    import clarabel

    class Fake:
        def __init__(self, *args, **kwargs):
            pass

        def solve(self):
            return SimpleNamespace(x=[0.0], status=getattr(clarabel.SolverStatus, status))

    monkeypatch.setattr(clarabel, "DefaultSolver", Fake)
    raw, x = solver.solve_conic(np.ones(1), np.ones((1, 1)), np.ones(1))
    assert raw == expected
    assert (x is not None) == (expected == "optimal")
    assert solver.status_of(raw) in (None, *solver.Status)


@pytest.mark.parametrize("threshold", [0.0, 1e-300, 2.0 ** -50, 3e-9, 1e-3, 0.3, 0.5, 0.7, 2.0])
def test_smallest_step_is_the_first_step_inside(threshold):
    calls = []

    def inside(t: float) -> bool:
        calls.append(t)
        return t >= threshold and (t < 1 or threshold > 0.5)

    expected = next((t for t in solver.STEPS if inside(t)), None)
    calls.clear()
    assert smallest_step(inside) == expected
    assert len(calls) <= 9
