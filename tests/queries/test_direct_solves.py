"""The queries' hot paths call Clarabel directly (no modelling layer): they must
give the cvxpy statements' answers, and keep the status discipline."""

from __future__ import annotations

import itertools
from types import SimpleNamespace

import numpy as np
import pytest
from factories import no_log_area_optimum, shipped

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
        # the direct optimum is polished to rounding; cvxpy's is Clarabel's, whose box
        # may sit 1e-10 m outside the rows (a few 1e-9 of a small box's area)
        assert area == pytest.approx(ref_area, rel=1e-8), sides
        assert_karush_kuhn_tucker(polytopes, region.start, sides, lo, hi)
        # a log-area optimum is flat: its corners agree to the square root of the gap
        np.testing.assert_allclose(lo, ref_lo, atol=1e-4)


def assert_karush_kuhn_tucker(polytopes, start, sides, lo, hi):
    """The box [lo, hi] is the pattern's optimum, certified by scipy: it meets every
    row of its parts to rounding, and the log-area's gradient is a nonnegative
    combination of the rows it binds (nnls), the pattern's side rows included."""
    from scipy.optimize import nnls

    from certify.queries.box import quadrants_met

    rows = []
    for j, side in enumerate(sides):
        if side in ("below", "across"):   # hi_j ≥ start_j, lo_j ≤ start_j as needed
            rows.append((np.eye(4)[2 + j] if side == "below" else np.eye(4)[j], start[j]))
        if side in ("above", "across"):
            rows.append((-(np.eye(4)[j] if side == "above" else np.eye(4)[2 + j]), -start[j]))
    for q in quadrants_met(sides):
        poly = polytopes[q]
        part_lo = [start[j] if sides[j] == "across" and q[j] > 0 else None for j in range(2)]
        part_hi = [start[j] if sides[j] == "across" and q[j] < 0 else None for j in range(2)]
        for a, b in zip(poly.A, poly.b, strict=True):
            g, c = np.zeros(4), float(b)
            for j in range(2):
                plus, minus = max(a[j], 0.0), max(-a[j], 0.0)
                if part_hi[j] is None:
                    g[2 + j] += plus
                else:
                    c -= plus * part_hi[j]
                if part_lo[j] is None:
                    g[j] -= minus
                else:
                    c += minus * part_lo[j]
            rows.append((g, c))
    G = np.array([g for g, _ in rows])
    h = np.array([c for _, c in rows])
    x = np.concatenate([lo, hi])
    w = hi - lo
    slack = h - G @ x
    assert slack.min() >= -1e-12 * (1 + np.abs(h).max()), sides
    gradient = np.concatenate([-1.0 / w, 1.0 / w])
    binding = (slack <= 1e-9 * w.max()) & np.any(G != 0, axis=1)
    _, residual = nnls(G[binding].T, gradient)
    assert residual <= 1e-7 * np.abs(gradient).max(), sides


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


def right_triangle(a: float, b: float, c: float) -> Polytope:
    """{x ≥ 0, y ≥ 0, a x + b y ≤ c}: its largest box is [0, c/2a] × [0, c/2b]."""
    return Polytope.from_rows(np.array([[-1.0, 0.0], [0.0, -1.0], [a, b]]),
                              np.array([0.0, 0.0, c]))


@pytest.mark.parametrize(("a", "b", "c"), [(1.0, 1.0, 1.0), (3.0, 0.2, 0.05),
                                           (0.7, 5.0, 2e-3), (1.0, 2.0, 40.0)])
def test_a_polished_box_is_exact_to_rounding(a, b, c):
    # Clarabel's optimum alone sits up to about 1e-10 m off; polished on its binding
    # rows it is the closed form to rounding
    corner = {q: right_triangle(a, b, c) for q in itertools.product((1, -1), repeat=2)}
    raw, lo, hi = box_pattern_direct(corner, np.zeros(2), ("above", "above"))
    assert raw == "optimal"
    assert np.prod(hi - lo) == pytest.approx(c * c / (4 * a * b), rel=1e-14)
    np.testing.assert_allclose(hi, [c / (2 * a), c / (2 * b)], rtol=1e-14)


def test_polishing_releases_a_row_that_only_nearly_binds():
    # a fourth row 1e-9 beyond the optimal box's corner is held at first (it is within
    # the binding tolerance), its multiplier comes out negative, and it is released
    from certify.queries.box import BINDING_TOL, polished

    G = np.array([[-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0],
                  [0.0, 0.0, 1.0, 0.0]])
    h = np.array([0.0, 0.0, 1.0, 0.5 + 1e-9])
    assert 1e-9 < BINDING_TOL
    near = np.array([1e-11, -1e-11, 0.5 + 3e-11, 0.5 - 2e-11])
    x, exact = polished(G, h, near)
    assert exact
    np.testing.assert_allclose(x, [0.0, 0.0, 0.5, 0.5], atol=1e-15)


@pytest.mark.parametrize("far", [10.0, 1e6])
def test_a_far_redundant_row_does_not_hide_a_broken_one(far):
    # found by a review: one tolerance for every row, scaled by the largest offset,
    # let a point breaking u₁ ≤ 1 − 1e-8 pass when a redundant row read l₁ ≤ 1e6;
    # each row is now judged by its own terms, so that row is added and held
    from certify.queries.box import polished

    G = np.array([[-1.0, 0, 0, 0], [0, -1.0, 0, 0], [0, 0, 1.0, 1.0], [0, 0, 1.0, 0],
                  [1.0, 0, 0, 0]])
    h = np.array([0.0, 0.0, 2.0, 1 - 1e-8, far])
    x, exact = polished(G, h, np.array([0.0, 0.0, 0.9, 1.1]))
    assert exact
    assert np.max(G @ x - h) <= 1e-15
    np.testing.assert_allclose(x, [0.0, 0.0, 1 - 1e-8, 1 + 1e-8], rtol=0, atol=1e-15)


def test_a_point_whose_binding_rows_do_not_bound_the_box_is_left_as_it_came():
    # nothing binds at an interior point: Newton's method on the widths alone diverges
    from certify.queries.box import polished

    G = np.array([[-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]])
    h = np.array([0.0, 0.0, 1.0])
    inside = np.array([0.1, 0.1, 0.2, 0.2])
    x, exact = polished(G, h, inside)
    assert not exact and np.array_equal(x, inside)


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


@pytest.mark.parametrize(("point", "fallback", "expected"), [
    ([1e-9, -1e-9, 0.5 + 1e-9, 0.5 - 2e-9, -1.386, -1.386], True, "optimal"),
    ([0.1, 0.1, 0.2, 0.2, -2.3, -2.3], True, "optimal"),
    ([0.1, 0.1, 0.2, 0.2, -2.3, -2.3], False, "optimal_inaccurate")])
def test_an_inaccurate_box_counts_only_where_polishing_proves_it_optimal(
        monkeypatch, point, fallback, expected):
    # Clarabel says AlmostSolved.  Near the optimum, polishing proves its binding
    # rows' optimum a KKT point.  Inside the triangle nothing binds: the log-area
    # interior-point method solves the pattern instead, and its optimum, polished,
    # is proved; where that finds none either, the pattern stays not clean (the
    # answer inconclusive)
    import clarabel

    class Fake:
        def __init__(self, *args, **kwargs):
            pass

        def solve(self):
            return SimpleNamespace(x=point, status=clarabel.SolverStatus.AlmostSolved)

    monkeypatch.setattr(clarabel, "DefaultSolver", Fake)
    if not fallback:
        no_log_area_optimum(monkeypatch)
    triangle = right_triangle(1.0, 1.0, 1.0)
    corner = {q: triangle for q in itertools.product((1, -1), repeat=2)}
    raw, lo, hi = box_pattern_direct(corner, np.zeros(2), ("above", "above"))
    assert raw == expected
    if expected == "optimal":
        np.testing.assert_allclose(np.concatenate([lo, hi]), [0, 0, 0.5, 0.5], atol=1e-14)
    else:
        assert lo is None and hi is None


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
