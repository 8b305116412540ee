"""The stacked log-area solver (``certify.queries.logarea``) against closed forms and
against optimality certificates computed with scipy, and its refusals: a
problem without a box, or one it cannot solve, is undecided and leaves the others
in its batch solved."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import nnls
from scipy.spatial import ConvexHull

from certify.queries.logarea import largest_log_area

WIDTHS = np.array([[-1.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 1.0]])


def in_polygon_rows(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rows over x = (l, u) that keep the box [l, u] in {p : A p ≤ b}: each row's
    farthest corner, A⁺ u − A⁻ l ≤ b."""
    Ap, Am = np.maximum(A, 0.0), np.maximum(-A, 0.0)
    return np.concatenate([-Am, Ap], axis=1), b


def solve(problems, origin=None, scale=None, start=None):
    """Every (G, h) of ``problems`` padded to one batch and solved."""
    width = max(len(h) for _, h in problems)
    G = np.zeros((len(problems), width, 4))
    h = np.ones((len(problems), width))
    for i, (g, c) in enumerate(problems):
        G[i, :len(c)], h[i, :len(c)] = g, c
    n = len(problems)
    origin = np.zeros((n, 2)) if origin is None else origin
    scale = np.ones((n, 2)) if scale is None else scale
    lower, upper = (origin - 0.25 * scale, origin + 0.25 * scale) if start is None else start
    return largest_log_area(G, h, origin, scale, lower, upper)


def test_the_largest_box_in_right_triangles_is_the_closed_form():
    # {x ≥ x0, y ≥ y0, a (x − x0) + b (y − y0) ≤ c}: the box [x0, x0 + c/2a] × [y0, y0 + c/2b]
    rng = np.random.default_rng(3)
    n = 200
    a, b = 10 ** rng.uniform(-1, 1, n), 10 ** rng.uniform(-1, 1, n)
    size = 10 ** rng.uniform(-3, 2, n)
    c = size * rng.uniform(0.5, 2.0, n)
    corner = rng.uniform(-2, 2, (n, 2))
    problems = []
    for i in range(n):
        A = np.array([[-1.0, 0.0], [0.0, -1.0], [a[i], b[i]]])
        rhs = np.array([-corner[i, 0], -corner[i, 1], c[i] + a[i] * corner[i, 0]
                        + b[i] * corner[i, 1]])
        problems.append(in_polygon_rows(A, rhs))
    scale = np.column_stack([c / a, c / b])
    found = solve(problems, origin=corner + 0.3 * scale, scale=scale)
    assert found.optimal.all()
    area = np.prod(found.upper - found.lower, axis=1)
    np.testing.assert_allclose(area, c ** 2 / (4 * a * b), rtol=1e-11)
    np.testing.assert_allclose(found.lower, corner, atol=1e-9 * size.max())


def random_polygon(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    points = rng.normal(size=(12, 2)) * rng.uniform(0.2, 3.0, 2) + rng.uniform(-1, 1, 2)
    hull = ConvexHull(points)
    A, b = hull.equations[:, :2], -hull.equations[:, 2]
    return A, b


def test_every_optimum_of_random_polygons_is_a_karush_kuhn_tucker_point():
    # certified by scipy: the box meets every row (to rounding) and the objective's
    # gradient is a nonnegative combination of the rows it binds (nnls)
    rng = np.random.default_rng(5)
    problems = [in_polygon_rows(*random_polygon(rng)) for _ in range(150)]
    centres = np.array([np.zeros(2) for _ in problems])
    found = solve(problems, origin=centres, scale=np.full((len(problems), 2), 0.5),
                  start=(centres - 1e-3, centres + 1e-3))
    # a box about the origin need not lie in the polygon: the start may be infeasible
    assert found.optimal.mean() > 0.95
    for i in np.flatnonzero(found.optimal):
        G, h = problems[i]
        x = np.concatenate([found.lower[i], found.upper[i]])
        slack = h - G @ x
        assert slack.min() >= -1e-11
        w = WIDTHS @ x
        gradient = WIDTHS.T @ (1.0 / w)
        binding = slack <= 1e-7 * w.max()
        _, residual = nnls(G[binding].T, gradient)
        assert residual <= 1e-8 * np.abs(gradient).max(), i


@pytest.mark.parametrize("rows", ["negative_width", "contradiction"])
def test_a_problem_without_a_box_is_never_solved(rows):
    # u₁ ≤ 0 and l₁ ≥ 1 admit only boxes of negative width; x ≤ 0 and x ≥ 1 for the
    # corners admit none: undecided (the single path's), never an optimum, and the
    # batch-mate is solved
    G = [[0.0, 0.0, 1.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0],
         [0.0, 0.0, 0.0, 1.0]]
    h = [0.0, -1.0, 0.0, 1.0]
    if rows == "contradiction":
        G += [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0]]
        h += [5.0, 5.0]
    triangle = in_polygon_rows(np.array([[-1.0, 0.0], [0.0, -1.0], [1.0, 1.0]]),
                               np.array([0.0, 0.0, 1.0]))
    found = solve([(np.array(G), np.array(h)), triangle])
    assert list(found.optimal) == [False, True]
    assert np.isnan(found.lower[0]).all()


@pytest.mark.parametrize("bad", ["unbounded", "not_finite"])
def test_a_problem_it_cannot_solve_is_undecided_and_leaves_the_others_solved(bad):
    triangle = in_polygon_rows(np.array([[-1.0, 0.0], [0.0, -1.0], [1.0, 1.0]]),
                               np.array([0.0, 0.0, 1.0]))
    if bad == "unbounded":
        # only l ≥ 0: the box grows without end
        other = (np.array([[-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]]), np.zeros(2))
    else:
        other = (np.where(triangle[0] != 0, triangle[0], np.inf), triangle[1])
    found = solve([other, triangle, triangle])
    assert not found.optimal[0]
    assert found.optimal[1:].all()
    np.testing.assert_allclose(np.prod(found.upper[1:] - found.lower[1:], axis=1), 0.25,
                               rtol=1e-12)
