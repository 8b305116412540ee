"""Tests of the 2-D H-polytopes, ``certify.polytope``.

Expected vertices and areas come from the polygons themselves (known shapes)
and from shapely; membership from shapely and from the rows evaluated here.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon as ShapelyPolygon

from certify.polytope import FEASIBILITY_TOL, Polytope, normalise_rows, shoelace


def poly(A, b) -> Polytope:
    return Polytope.from_rows(np.array(A, dtype=float), np.array(b, dtype=float))


def rows_of(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Half-planes a.p <= b of the convex polygon with counter-clockwise ``vertices``,
    with deliberately non-unit normals."""
    V = np.asarray(vertices, float)
    E = np.roll(V, -1, axis=0) - V
    A = np.column_stack([E[:, 1], -E[:, 0]]) * np.linspace(0.5, 3.0, len(V))[:, None]
    return A, np.einsum("ij,ij->i", A, V)


def same_cycle(got: np.ndarray, expected: np.ndarray, atol: float = 1e-9) -> bool:
    """Same vertices in the same cyclic counter-clockwise order."""
    got, expected = np.asarray(got, float), np.asarray(expected, float)
    if got.shape != expected.shape:
        return False
    for k in range(len(expected)):
        if np.allclose(np.roll(got, -k, axis=0), expected, atol=atol):
            return True
    return False


def signed_area(V: np.ndarray) -> float:
    x, y = V[:, 0], V[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def random_points(n: int, lo: float, hi: float, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(lo, hi, (n, 2))


def brute_contains(A, b, pts, tol=0.0) -> np.ndarray:
    A, b = np.asarray(A, float), np.asarray(b, float)
    return np.all(pts @ A.T <= b + tol, axis=1)


SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)

# --------------------------------------------------------------------------- known polygons


def test_unit_square_from_four_rows():
    P = poly([[1, 0], [-1, 0], [0, 1], [0, -1]], [1, 0, 1, 0])
    assert P.is_bounded and not P.is_empty
    assert same_cycle(P.vertices, SQUARE)
    assert P.area == pytest.approx(1.0, abs=1e-14)
    assert signed_area(P.vertices) > 0  # counter-clockwise


def test_unit_square_with_redundant_and_scaled_rows():
    A = [[2, 0], [-1, 0], [0, 3], [0, -0.5], [1, 1], [1, 0], [1, -1], [5, 5], [-1, -1]]
    b = [2, 0, 3, 0, 5, 1, 1, 10, 0]
    P = poly(A, b)
    assert same_cycle(P.vertices, SQUARE)
    assert P.area == pytest.approx(1.0, abs=1e-14)
    Q = P.pruned()
    assert len(Q.b) == 4
    assert same_cycle(Q.vertices, SQUARE)
    pts = random_points(4000, -0.5, 1.5)
    np.testing.assert_array_equal(Q.contains(pts), brute_contains(A, b, pts))


def test_rows_are_normalised_to_unit_length():
    P = poly([[3, 4], [-1, 0], [0, -2]], [10, 0, 0])
    np.testing.assert_allclose(np.linalg.norm(P.A, axis=1), 1.0, rtol=1e-15)
    # the slack is then a distance: the point (0, 0) is 10/5 = 2 from 3x + 4y = 10
    assert P.slack(np.array([0.0, 0.0]))[0, 0] == pytest.approx(2.0)


def test_triangle():
    P = poly([[-1, 0], [0, -1], [1, 1]], [0, 0, 1])
    assert same_cycle(P.vertices, np.array([[0, 0], [1, 0], [0, 1]], float))
    assert P.area == pytest.approx(0.5, abs=1e-14)
    assert len(P.pruned().b) == 3


def test_triangle_with_a_row_touching_one_vertex_is_pruned():
    A = [[-1, 0], [0, -1], [1, 1], [1, 0]]  # x <= 1 touches only the vertex (1, 0)
    b = [0, 0, 1, 1]
    Q = poly(A, b).pruned()
    assert len(Q.b) == 3
    pts = random_points(3000, -0.5, 1.5, seed=1)
    np.testing.assert_array_equal(Q.contains(pts), brute_contains(A, b, pts))


def test_offset_and_large_polygons():
    P = poly([[1, 0], [-1, 0], [0, 1], [0, -1]], [101, -100, 51, -50])
    assert same_cycle(P.vertices, SQUARE + np.array([100.0, 50.0]))
    assert P.area == pytest.approx(1.0, rel=1e-10)
    big = poly([[1, 0], [-1, 0], [0, 1], [0, -1]], [1e6] * 4)
    assert big.area == pytest.approx(4e12, rel=1e-12)


@settings(derandomize=True, max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(-10, 10, allow_nan=False),
                          st.floats(-10, 10, allow_nan=False)), min_size=3, max_size=25),
       st.integers(0, 8), st.integers(0, 10_000))
def test_random_convex_polygons_match_shapely(points, n_redundant, seed):
    hull = ShapelyPolygon(points).convex_hull
    if not isinstance(hull, ShapelyPolygon) or hull.area < 1e-2:
        return
    hull = shapely.geometry.polygon.orient(hull.simplify(1e-6), sign=1.0)
    V = np.asarray(hull.exterior.coords)[:-1]
    A, b = rows_of(V)
    rng = np.random.default_rng(seed)
    # Redundant rows: random directions, offset beyond the polygon's support.
    for _ in range(n_redundant):
        d = rng.normal(size=2)
        A = np.vstack([A, d])
        b = np.append(b, np.max(V @ d) + rng.uniform(0.0, 2.0))
    P = Polytope.from_rows(A, b)
    assert P.is_bounded and not P.is_empty
    assert P.area == pytest.approx(hull.area, rel=1e-9)
    assert ShapelyPolygon(P.vertices).symmetric_difference(hull).area <= 1e-9 * hull.area
    assert signed_area(P.vertices) > 0
    Q = P.pruned()
    assert len(Q.b) <= len(V)
    assert Q.area == pytest.approx(hull.area, rel=1e-9)
    xmin, ymin, xmax, ymax = hull.bounds
    pts = rng.uniform([xmin - 1, ymin - 1], [xmax + 1, ymax + 1], (500, 2))
    # Ignore points within 1e-7 of the boundary (float ties).
    far = shapely.distance(hull.boundary, shapely.points(pts)) > 1e-7
    inside = shapely.contains_xy(hull, pts[:, 0], pts[:, 1])
    np.testing.assert_array_equal(Q.contains(pts)[far], inside[far])
    np.testing.assert_array_equal(P.contains(pts)[far], inside[far])


def test_shoelace():
    assert shoelace(SQUARE) == pytest.approx(1.0)
    assert shoelace(SQUARE[::-1]) == pytest.approx(1.0)
    assert shoelace(SQUARE[:2]) == 0.0


# --------------------------------------------------------------------------- unbounded


@pytest.mark.parametrize(("name", "A", "b", "inside", "outside"), [
    ("half-plane", [[1, 0]], [1], [[-100, 3], [1, 0]], [[1.1, 0]]),
    ("strip", [[1, 0], [-1, 0]], [1, 0], [[0.5, 1e6], [0.5, -1e6]], [[-0.1, 0], [1.1, 0]]),
    ("wedge", [[-1, 0], [0, -1]], [0, 0], [[1e6, 1e6], [0, 0]], [[-0.1, 1], [1, -0.1]]),
    ("wedge of three", [[-1, 0], [0, -1], [-1, -1]], [0, 0, 0], [[5, 7]], [[-1, 5]]),
    ("three rows in a half-circle", [[1, 0], [0, 1], [-1, 0]], [1, 1, 1],
     [[0, -1e6]], [[0, 1.1]]),
])
def test_unbounded_sets(name, A, b, inside, outside):
    P = poly(A, b)
    assert not P.is_bounded, name
    assert not P.is_empty, name
    with pytest.raises(ValueError):
        _ = P.area
    assert np.all(P.contains(np.array(inside, float)))
    assert not np.any(P.contains(np.array(outside, float)))
    Q = P.pruned()
    pts = random_points(2000, -3, 3)
    np.testing.assert_array_equal(Q.contains(pts), brute_contains(A, b, pts))


def test_whole_plane():
    P = poly([[0, 0]], [1])
    assert not P.is_bounded and not P.is_empty
    assert np.all(P.contains(random_points(10, -1e3, 1e3)))


# --------------------------------------------------------------------------- empty


@pytest.mark.parametrize(("name", "A", "b"), [
    ("crossed box", [[1, 0], [-1, 0], [0, 1], [0, -1]], [-1, 0, 1, 0]),
    ("parallel rows", [[1, 0], [-1, 0]], [-1, 0]),
    ("parallel rows and a third", [[1, 0], [-1, 0], [0, 1]], [-1, -1, 0]),
    ("triangle inside out", [[1, 0], [0, 1], [-1, -1]], [0, 0, -1]),
    ("contradictory trivial row", [[0, 0], [1, 0]], [-1, 5]),
])
def test_empty_sets(name, A, b):
    P = poly(A, b)
    assert P.is_empty, name
    assert P.vertices.shape == (0, 2)
    pts = random_points(2000, -5, 5)
    assert not np.any(brute_contains(A, b, pts))  # the case really is empty
    assert not np.any(P.contains(pts))
    if P.is_bounded:
        assert P.area == 0.0


def test_a_barely_nonempty_set_is_not_empty():
    eps = 1e-6
    P = poly([[1, 0], [-1, 0], [0, 1], [0, -1]], [eps, 0, eps, 0])
    assert not P.is_empty
    assert P.area == pytest.approx(eps**2, rel=1e-6)


def test_trivial_feasible_rows_are_dropped():
    A, b = normalise_rows(np.array([[0.0, 0.0], [2.0, 0.0]]), np.array([3.0, 4.0]))
    np.testing.assert_array_equal(A, [[1.0, 0.0]])
    np.testing.assert_array_equal(b, [2.0])


# --------------------------------------------------------------------------- degenerate


def test_segment():
    P = poly([[1, 0], [-1, 0], [0, 1], [0, -1]], [0, 0, 1, 0])
    assert not P.is_empty and P.is_bounded
    assert P.area == 0.0
    assert same_cycle(P.vertices, np.array([[0, 0], [0, 1]], float)) or same_cycle(
        P.vertices, np.array([[0, 1], [0, 0]], float))
    assert P.contains(np.array([[0.0, 0.5]]))[0]
    assert not P.contains(np.array([[1e-6, 0.5]]))[0]
    Q = P.pruned()
    assert not Q.is_empty and Q.area == 0.0
    assert Q.contains(np.array([[0.0, 0.5]]))[0]
    assert not Q.contains(np.array([[1e-6, 0.5], [0.0, 1.1], [0.0, -0.1]])).any()


def test_tilted_segment():
    P = poly([[1, -1], [-1, 1], [1, 0], [-1, 0]], [0, 0, 1, 0])  # y = x, 0 <= x <= 1
    assert P.area == 0.0 and not P.is_empty
    assert len(P.vertices) == 2
    np.testing.assert_allclose(sorted(map(tuple, P.vertices)), [(0, 0), (1, 1)], atol=1e-12)


@pytest.mark.parametrize(("A", "b"), [
    ([[1, 0], [-1, 0], [0, 1], [0, -1]], [0, 0, 0, 0]),
    ([[1, 1], [-1, 0], [0, -1]], [0, 0, 0]),
    ([[1, 0], [-1, 0], [0, 1], [0, -1]], [2, -2, 3, -3]),
])
def test_point(A, b):
    P = poly(A, b)
    assert not P.is_empty and P.area == 0.0
    assert P.vertices.shape == (1, 2)
    Q = P.pruned()
    assert not Q.is_empty
    assert Q.contains(P.vertices)[0]
    assert not Q.contains(P.vertices + np.array([[1e-6, 0.0]]))[0]


# --------------------------------------------------------------------------- membership tolerance


def test_membership_is_exact_and_a_tolerance_is_in_metres():
    P = poly([[10, 0], [-1, 0], [0, 1], [0, -1]], [10, 0, 1, 0])  # x <= 1, scaled row
    assert FEASIBILITY_TOL == 0.0
    assert P.contains(np.array([[1.0, 0.5]]))[0]
    assert not P.contains(np.array([[1.0 + 1e-12, 0.5]]))[0]
    # A tolerance, as self-checks pass it, is a distance: 1e-9 m past x = 1.
    assert P.contains(np.array([[1.0 + 0.5e-9, 0.5]]), tol=1e-9)[0]
    assert not P.contains(np.array([[1.0 + 2e-9, 0.5]]), tol=1e-9)[0]


# --------------------------------------------------------------------------- nearly parallel rows
# Regression: the vertex tolerance once scaled with the farthest pairwise line
# intersection, so nearly parallel rows meeting far away let infeasible
# intersections count as vertices (the tension rows of a small lambda do this).


def test_nearly_parallel_redundant_rows_do_not_add_vertices():
    # y <= 2 and 1e-11 x + y <= 2 + 0.1 meet at x = 1e10; both are redundant for the square.
    A = [[1, 0], [-1, 0], [0, 1], [0, -1], [0, 1], [1e-11, 1]]
    b = [1, 0, 1, 0, 2, 2.1]
    P = poly(A, b)
    pts = random_points(3000, -0.5, 2.5)
    assert not np.any(brute_contains(A, b, pts) & ~brute_contains(A[:4], b[:4], pts))
    assert same_cycle(P.vertices, SQUARE)
    assert P.area == pytest.approx(1.0)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(3, 9), st.floats(1e-9, 1e-3), st.integers(0, 10_000))
def test_polygon_with_nearly_parallel_copies_of_its_edges(n, tilt, seed):
    """Each edge repeated with a tiny tilt about a point far along it, pushed out:
    redundant rows whose pairwise intersections lie far away."""
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    if np.max(np.diff(np.concatenate([angles, angles[:1] + 2 * np.pi]))) >= np.pi * 0.95:
        angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    V = np.column_stack([np.cos(angles), np.sin(angles)]) * rng.uniform(0.05, 2.0)
    A, b = rows_of(V)
    extra_A, extra_b = [], []
    for a_ in A:
        u = a_ / np.linalg.norm(a_)
        t = np.array([-u[1], u[0]])
        tilted = u + tilt * t
        # through a point 1e-6 outside the edge's furthest vertex: redundant
        extra_A.append(tilted)
        extra_b.append(np.max(V @ tilted) + 1e-6)
    P = Polytope.from_rows(np.vstack([A, extra_A]), np.concatenate([b, extra_b]))
    hull = ShapelyPolygon(V)
    assert P.area == pytest.approx(hull.area, rel=1e-9)
    assert ShapelyPolygon(P.vertices).hausdorff_distance(hull) <= 1e-9
    assert len(P.pruned().b) == n


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(65, 1500), st.floats(0.0, 3.0), st.integers(0, 10_000))
def test_polytopes_of_hundreds_of_rows_match_qhull(n, spread, seed):
    """Pieces have hundreds of rows and a few edges: vertices are found on a subset
    of the rows first (certify.polytope._bounded_vertices); qhull's half-space
    intersection, seeded with scipy's Chebyshev centre, is the independent oracle."""
    from scipy.optimize import linprog
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, 2 * np.pi, n)
    A = np.column_stack([np.cos(angle), np.sin(angle)])
    b = rng.uniform(0.05, 1.0, n) + rng.uniform(0.0, spread, n)
    P = Polytope.from_rows(A, b)
    if not P.is_bounded:
        return
    lp = linprog([0, 0, -1], A_ub=np.column_stack([A, np.ones(n)]), b_ub=b,
                 bounds=[(None, None)] * 2 + [(0, None)], method="highs")
    assert lp.status == 0 and lp.x[2] > 1e-6          # every offset is positive
    qhull = HalfspaceIntersection(np.column_stack([A, -b]), lp.x[:2])
    hull = ConvexHull(qhull.intersections)
    assert P.area == pytest.approx(hull.volume, rel=1e-9)
    assert len(P.vertices) == len(hull.vertices)
    assert np.all(P.slack(P.vertices) >= -1e-9)


@pytest.mark.parametrize("seed", range(20))
def test_empty_polytopes_of_many_rows_are_empty(seed):
    from scipy.optimize import linprog

    rng = np.random.default_rng(seed)
    n = 300
    angle = rng.uniform(0, 2 * np.pi, n)
    A = np.column_stack([np.cos(angle), np.sin(angle)])
    b = rng.uniform(-0.6, 0.4, n)
    P = Polytope.from_rows(A, b)
    lp = linprog([0, 0], A_ub=A, b_ub=b, bounds=[(None, None)] * 2, method="highs")
    assert P.is_empty == (lp.status == 2)


@pytest.mark.parametrize("angle", [5e-14, 1e-12, 1e-10, 1e-9])
def test_a_redundant_row_at_a_tiny_angle_through_a_corner(angle):
    """A row 1e-14 .. 1e-9 rad from an edge and through its corner makes the ends of
    that edge ill-conditioned: the vertices must stay the square's (found in review:
    an area of 1.0043 and a vertex 8.7e-3 m outside a row before the check)."""
    th = 0.1
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    A = np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [np.sin(angle), -np.cos(angle)]]) @ R.T
    b = np.array([1, 0, 1, 0, np.sin(angle)]) + A @ [0.0, 3.0]
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    P = Polytope.from_rows(A, b)
    inner = R @ np.array([0.5, 3.5])
    truth = ConvexHull(HalfspaceIntersection(np.column_stack([P.A, -P.b]), inner)
                       .intersections).volume
    assert P.area == pytest.approx(truth, rel=1e-9)
    # each vertex within the geometry tolerance, relative to its size
    assert np.all(P.slack(P.vertices) >= -1e-9 * (1 + np.abs(P.vertices).max()))
    Q = P.pruned()
    assert Q.is_bounded and Q.area == pytest.approx(truth, rel=1e-9)


def test_pruning_never_drops_a_row_that_bounds_the_set():
    """Near-duplicate rows at a corner (found in review): whatever the vertices, the
    pruned rows describe the same set, so the Chebyshev disc of the pruned polytope
    is the LP optimum over every row (HiGHS)."""
    from scipy.optimize import linprog

    from certify.polygon_queries import chebyshev_disc

    A = np.array([[0.6169132904862801, -0.7870311251922574],
                  [0.3237423639911435, 0.9461452751863352],
                  [0.32374236406759027, 0.9461452751601774],
                  [-0.3582361173674849, -0.9336310214498389],
                  [-0.9859134478098208, -0.1672563105767661],
                  [0.9849045961816294, -0.17309805435157707],
                  [0.9912876137135497, -0.1317150974569601],
                  [0.9849045961815939, -0.17309805435177902],
                  [0.6169132905120346, -0.7870311251720697],
                  [-0.9859134478097634, -0.1672563105771047]])
    b = np.array([490.1295551015613, 144.91649946670782, 144.9164994154836, 618.5461432751459,
                  487.8689587861104, 650.3040253474821, 650.1363394540307, 650.3040253474841,
                  490.12955511555083, 487.8689587859627])
    P = Polytope.from_rows(A, b)
    lp = linprog([0, 0, -1], A_ub=np.column_stack([P.A, np.ones(len(b))]), b_ub=P.b,
                 bounds=[(None, None)] * 2 + [(0, None)], method="highs")
    _, centre, radius = chebyshev_disc(P.pruned())
    assert radius == pytest.approx(lp.x[2], rel=1e-9)
    assert np.min(P.slack(centre)) == pytest.approx(radius, abs=1e-9)


def test_shoelace_keeps_its_digits_far_from_the_origin():
    angle = np.linspace(0, 2 * np.pi, 500, endpoint=False)
    circle = np.column_stack([np.cos(angle), np.sin(angle)])
    assert shoelace(circle + 1e6) == pytest.approx(shoelace(circle), rel=1e-9)


@pytest.mark.parametrize("seed", range(10))
def test_convex_hull_is_qhulls(seed):
    from scipy.spatial import ConvexHull

    from certify.polytope import convex_hull

    rng = np.random.default_rng(seed)
    points = rng.normal(size=(int(rng.integers(3, 40)), 2))
    points = np.vstack([points, points[:2].mean(axis=0)])   # a point on no corner
    hull = convex_hull(points)
    expected = points[ConvexHull(points).vertices]           # counter-clockwise
    assert same_cycle(hull, expected, atol=0.0)
    assert signed_area(hull) > 0
