"""Tests of ``certify.polygon_queries``: the Chebyshev disc and the nearest point of a
convex polygon, exact planar geometry, against scipy's HiGHS, the cvxpy
statements the queries keep as their reference, and shapely."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from factories import lp_chebyshev_radius
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon as ShapelyPolygon

from certify.polygon_queries import chebyshev_disc, nearest_point
from certify.polytope import Polytope
from certify.queries.chebyshev import chebyshev_lp
from certify.queries.project import projection_socp


def random_polygon(seed: int, n_rows: int) -> Polytope:
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, 2 * np.pi, n_rows)
    A = np.column_stack([np.cos(angle), np.sin(angle)])
    centre = rng.normal(size=2)
    return Polytope.from_rows(A, A @ centre + rng.uniform(0.05, 2.0, n_rows))


def highs_chebyshev_radius(poly: Polytope) -> float:
    return lp_chebyshev_radius(poly.A, poly.b)


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(0, 100_000), st.integers(3, 40))
def test_chebyshev_disc_is_the_lp_optimum(seed, n_rows):
    poly = random_polygon(seed, n_rows)
    if not poly.is_bounded:
        assert chebyshev_disc(poly)[0] == "unbounded"
        return
    raw, centre, radius = chebyshev_disc(poly)
    assert raw == "optimal"
    assert radius == pytest.approx(highs_chebyshev_radius(poly), abs=1e-9)
    # the radius reported is the centre's own smallest slack: the disc is inside
    assert np.min(poly.slack(centre)) == pytest.approx(radius, abs=1e-15)


@pytest.mark.parametrize("seed", range(8))
def test_chebyshev_disc_matches_the_cvxpy_reference(seed):
    poly = random_polygon(seed, 12)
    if not poly.is_bounded:
        pytest.skip("unbounded draw")
    raw, _, radius = chebyshev_disc(poly)
    ref_raw, _, ref_radius = chebyshev_lp(poly)
    assert raw == ref_raw == "optimal"
    # Clarabel's interior point stops at a gap of 1e-8; the vertex solution is exact.
    assert radius == pytest.approx(ref_radius, abs=1e-8)


def test_chebyshev_disc_of_known_shapes():
    square = Polytope.from_rows(np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]]),
                                np.array([2.0, 0.0, 1.0, 0.0]))         # [0, 2] x [0, 1]
    raw, centre, radius = chebyshev_disc(square)
    assert raw == "optimal" and radius == pytest.approx(0.5, abs=1e-15)
    assert 0.5 <= centre[0] <= 1.5 and centre[1] == pytest.approx(0.5)
    # 3-4-5 right triangle: inradius (3 + 4 - 5) / 2 = 1 at (1, 1)
    tri = Polytope.from_rows(np.array([[-1.0, 0], [0, -1], [4, 3]]), np.array([0, 0, 12.0]))
    raw, centre, radius = chebyshev_disc(tri)
    assert radius == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(centre, [1.0, 1.0], atol=1e-14)
    empty = Polytope.from_rows(np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]]),
                               np.array([-1.0, 0.0, 1.0, 0.0]))
    assert chebyshev_disc(empty) == ("infeasible", None, None)


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(0, 100_000), st.integers(3, 30),
       st.tuples(st.floats(-5, 5), st.floats(-5, 5)))
def test_nearest_point_is_shapelys_distance(seed, n_rows, point):
    poly = random_polygon(seed, n_rows)
    if not poly.is_bounded or poly.is_empty:
        return
    p = np.array(point)
    nearest = nearest_point(poly, p)
    shape = ShapelyPolygon(poly.vertices)
    assert np.linalg.norm(nearest - p) == pytest.approx(
        shape.distance(shapely.Point(*p)), abs=1e-12)
    assert shape.buffer(1e-9).covers(shapely.Point(*nearest))


@pytest.mark.parametrize("seed", range(6))
def test_nearest_point_matches_the_cvxpy_reference(seed):
    poly = random_polygon(seed, 10)
    if not poly.is_bounded:
        pytest.skip("unbounded draw")
    p = np.array([4.0, -3.0])
    raw, ref = projection_socp(poly, p)
    assert raw == "optimal"
    np.testing.assert_allclose(nearest_point(poly, p), ref, atol=1e-7)
    assert np.linalg.norm(nearest_point(poly, p) - p) == pytest.approx(
        np.linalg.norm(ref - p), abs=1e-8)


def test_a_sliver_thinner_than_the_tolerance_still_has_its_disc():
    """A sliver about 8e-9 m wide (found in review): the centre is chosen by the radius
    it really has, so the disc is inside, of the width HiGHS finds."""
    A = np.array([[0.0, 1.0], [0.0, -1.0], [1.0, 0.0], [-1.0, 0.0]])
    b = np.array([380.0 + 8.3e-9, -380.0, 10.0, 10.0])
    poly = Polytope.from_rows(A, b)
    raw, _, radius = chebyshev_disc(poly)
    assert raw == "optimal" and radius > 0
    assert radius == pytest.approx(highs_chebyshev_radius(poly), rel=1e-3)


def test_many_rows_go_to_the_simplex():
    poly = random_polygon(3, 120)
    assert poly.is_bounded
    raw, centre, radius = chebyshev_disc(poly)
    assert raw == "optimal"
    assert radius == pytest.approx(highs_chebyshev_radius(poly), abs=1e-9)
    assert np.min(poly.slack(centre)) == pytest.approx(radius, abs=1e-15)
