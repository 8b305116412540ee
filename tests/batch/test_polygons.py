"""Tests of the stacked convex polygons, ``certify.batch.polygons``, against
independent oracles.

Clipping is compared with shapely (the box intersected with one large polygon per
half-plane) and with the same clip done in rationals (exact: where rows nearly
coincide shapely's own rounding is the larger), areas with shapely, hulls with
``scipy.spatial.ConvexHull`` and an exact (rational) monotone chain, Chebyshev radii
with ``scipy.optimize.linprog`` (HiGHS) and closed forms, segments with an exact
(rational) brute force over the candidate ends.  The
inputs try to break the vectorised code: rows through vertices, along edges,
repeated, nearly parallel, padding rows, rows that empty a piece clearly or by
a rounding-size margin, many rows per design with different counts of real cuts
in one batch, slivers, huge and tiny coordinates, designs of different vertex
counts in one stack.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
import shapely
from factories import lp_chebyshev_radius
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull
from shapely.geometry import Polygon as ShapelyPolygon
from shapely.geometry import box as shapely_box

from certify.batch.polygons import (
    CUT_TOL,
    EMPTY_TOL,
    ENDS_TOL,
    MAX_TRIPLE_EDGES,
    PolygonStack,
    chebyshev_radius,
    clip,
    cut_segments,
    hull_polygons,
    joined,
    rectangles,
    shoelace,
)

EPS = float(np.finfo(float).eps)
SQUARE_LO, SQUARE_HI = np.array([[0.0, 0.0]]), np.array([[1.0, 1.0]])


# --------------------------------------------------------------------------- helpers


def unit(angle) -> np.ndarray:
    """Unit normals at ``angle`` (any shape) along a new last axis."""
    angle = np.asarray(angle, dtype=float)
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def scale_of(points: np.ndarray) -> float:
    """The module's coordinate scale: 1 + the largest absolute coordinate."""
    return 1.0 + float(np.abs(points).max(initial=0.0))


def box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])


def halfplane(a: np.ndarray, c: float, centre: np.ndarray, size: float) -> ShapelyPolygon:
    """{p : a · p <= c} as a shapely quadrilateral covering everything within ``size``
    of ``centre`` (a unit)."""
    a = np.asarray(a, dtype=float)
    along = np.array([-a[1], a[0]])
    foot = centre - (float(a @ centre) - c) * a
    reach = 4.0 * (size + abs(float(a @ centre) - c))
    return ShapelyPolygon([foot + reach * along, foot - reach * along,
                           foot - reach * (along + a), foot + reach * (along - a)])


def shapely_clip(lo: np.ndarray, hi: np.ndarray, A: np.ndarray, b: np.ndarray):
    """The oracle: the box lo <= p <= hi cut by every nonzero row a · p <= b."""
    centre, size = 0.5 * (lo + hi), float(np.hypot(*(hi - lo)))
    region = shapely_box(lo[0], lo[1], hi[0], hi[1])
    for a, c in zip(A, b, strict=True):
        if not np.any(a):
            assert c >= 0        # a padding row 0 · p <= c holds everywhere
            continue
        region = region.intersection(halfplane(a, float(c), centre, size))
        if region.is_empty:
            break
    return region


def exact_clip(lo: np.ndarray, hi: np.ndarray, A: np.ndarray, b: np.ndarray,
               ) -> list[tuple[Fraction, Fraction]]:
    """The second oracle: the box cut by every nonzero row in rationals (no rounding
    anywhere; the float inputs are exact), degenerate edges kept."""
    P = [(Fraction(x), Fraction(y)) for x, y in box_corners(lo, hi).tolist()]
    for a, c in zip(A.tolist(), b.tolist(), strict=True):
        if a == [0.0, 0.0]:
            continue
        ax, ay, c = Fraction(a[0]), Fraction(a[1]), Fraction(c)
        kept = []
        for k in range(len(P)):
            p, q = P[k], P[(k + 1) % len(P)]
            ep, eq = ax * p[0] + ay * p[1] - c, ax * q[0] + ay * q[1] - c
            if ep <= 0:
                kept.append(p)
            if (ep <= 0) != (eq <= 0):
                t = ep / (ep - eq)
                kept.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        P = kept
        if not P:
            break
    return P


def exact_corners(P: list[tuple[Fraction, Fraction]]) -> int:
    """The corners of an exact convex polygon: repeats and collinear vertices dropped."""
    pts = list(P)
    changed = True
    while changed and len(pts) > 2:
        changed = False
        for k in range(len(pts)):
            p, q, r = pts[k - 1], pts[k], pts[(k + 1) % len(pts)]
            if q == p or (q[0] - p[0]) * (r[1] - p[1]) == (q[1] - p[1]) * (r[0] - p[0]):
                del pts[k]
                changed = True
                break
    return len(pts) if len(pts) >= 3 else 0


def exact_polygon_area(P) -> float:
    m = len(P)
    if m < 3:
        return 0.0
    return float(abs(sum(P[k][0] * P[(k + 1) % m][1] - P[(k + 1) % m][0] * P[k][1]
                         for k in range(m))) / 2)


def corners(V: np.ndarray, tol: float) -> int:
    """How many corners the closed polyline ``V`` has: consecutive vertices within
    ``tol`` merged, vertices within ``tol`` of the line through their neighbours
    dropped."""
    pts = [np.asarray(p, dtype=float) for p in V]
    changed = True
    while changed and len(pts) > 2:
        changed = False
        for k in range(len(pts)):
            p, q, r = pts[k - 1], pts[k], pts[(k + 1) % len(pts)]
            far = np.hypot(*(r - p))
            off = abs((q - p)[0] * (r - p)[1] - (q - p)[1] * (r - p)[0]) / max(far, 1e-300)
            if np.hypot(*(q - p)) <= tol or off <= tol:
                del pts[k]
                changed = True
                break
    return len(pts)


def oracle_corners(region, tol: float) -> int:
    if region.is_empty or region.geom_type != "Polygon":
        return 0
    return corners(np.asarray(region.exterior.coords)[:-1], tol)


def signed_area(V: np.ndarray) -> float:
    rel = V - V[0]
    nxt = np.roll(rel, -1, axis=0)
    return 0.5 * float(np.sum(rel[:, 0] * nxt[:, 1] - rel[:, 1] * nxt[:, 0]))


def assert_convex_ccw(V: np.ndarray, tol: float) -> None:
    """Every vertex on the left of (or within ``tol`` of) every edge's line: convex and
    counter-clockwise (a polygon of positive area).  For well-conditioned vertices
    only: the direction of an edge much shorter than its ends' errors means nothing."""
    m = len(V)
    for k in range(m):
        e = V[(k + 1) % m] - V[k]
        length = float(np.hypot(*e))
        if length <= tol:
            continue
        w = V - V[k]
        side = (e[0] * w[:, 1] - e[1] * w[:, 0]) / length
        assert side.min() >= -tol, (k, V)


def assert_convex_within(V: np.ndarray, tol: float, area_tol: float) -> None:
    """Convex and counter-clockwise up to vertices misplaced by ``tol`` (where rows
    nearly parallel leave their crossing ill-determined): the signed area that of the
    hull, every vertex on the hull's boundary."""
    hull = ShapelyPolygon(V).convex_hull
    assert signed_area(V) == pytest.approx(hull.area, rel=0, abs=area_tol)
    if hull.geom_type == "Polygon":
        ring = hull.exterior
        assert max(ring.distance(shapely.Point(*v)) for v in V) <= tol, V


def assert_lines(poly: PolygonStack, i: int, tol: float, lines: np.ndarray | None = None,
                 side_tol: float | None = None) -> None:
    """Design ``i``'s edge lines: unit, through both ends of their edge (within
    ``tol``), the polygon on their side (within ``side_tol``, default ``tol``); with
    ``lines`` (rows (a_x, a_y, c)), each exactly one of them."""
    side_tol = tol if side_tol is None else side_tol
    m = int(poly.count[i])
    V, N, c = poly.vertices[i, :m], poly.normal[i, :m], poly.offset[i, :m]
    for k in range(m):
        if np.hypot(*(V[(k + 1) % m] - V[k])) > tol:
            assert abs(np.hypot(*N[k]) - 1.0) <= 1e-12
        if not np.any(N[k]):
            continue
        assert abs(N[k] @ V[k] - c[k]) <= tol, (k, N[k] @ V[k] - c[k])
        assert abs(N[k] @ V[(k + 1) % m] - c[k]) <= tol, (k, N[k] @ V[(k + 1) % m] - c[k])
        assert (V @ N[k] - c[k]).max() <= side_tol
        if lines is not None:
            assert np.any(np.all(lines == np.array([*N[k], c[k]]), axis=1)), (N[k], c[k])


def lines_of(lo: np.ndarray, hi: np.ndarray, A: np.ndarray, b: np.ndarray) -> np.ndarray:
    box_lines = [[0.0, -1.0, -lo[1]], [1.0, 0.0, hi[0]], [0.0, 1.0, hi[1]], [-1.0, 0.0, -lo[0]]]
    return np.vstack([np.array(box_lines), np.column_stack([A, b])])


def least_crossing_sine(A: np.ndarray) -> float:
    """The smallest |sin| of the angle between two of the box's and the rows' lines
    that cross (identical or parallel normals do not): how ill-determined a vertex
    where two lines cross may be."""
    N = np.vstack([[[0.0, 1.0], [1.0, 0.0]], A[np.any(A != 0, axis=1)]])
    sines = np.abs(N[:, None, 0] * N[None, :, 1] - N[:, None, 1] * N[None, :, 0])
    sines = sines[sines > 0]
    return float(sines.min(initial=1.0))


def assert_clip_matches(out: PolygonStack, lo: np.ndarray, hi: np.ndarray, A: np.ndarray,
                        b: np.ndarray, *, exact_count: bool = False) -> None:
    """``clip`` of every design of a batch against the exact (rational) clip and
    shapely, and the shape of its answer.

    Tolerances: a vertex is within rounding, 32 eps of the coordinates (1 + the
    largest, ``s``), plus CUT_TOL · s by which a kept vertex may break a row (it then
    counts as on it), divided by the least sine between two lines that cross; the
    area within 1e-12 of the box's, plus CUT_TOL · s of the perimeter per real row.
    """
    for i in range(len(lo)):
        exact = exact_clip(lo[i], hi[i], A[i], b[i])
        exact_area = exact_polygon_area(exact)
        ref = shapely_clip(lo[i], hi[i], A[i], b[i])
        s = scale_of(np.concatenate([lo[i], hi[i]]))
        extent = float(np.abs(hi[i] - lo[i]).max())
        on_line = 32 * EPS * s
        sine = least_crossing_sine(A[i])
        tol = (CUT_TOL + 32 * EPS) * s / sine
        real = int(np.any(A[i] != 0, axis=1).sum())
        box_area = float(np.prod(hi[i] - lo[i]))
        perimeter = 2.0 * float(np.sum(hi[i] - lo[i]))
        area_tol = 1e-12 * box_area + (real * CUT_TOL + 32 * EPS) * s * perimeter
        m = int(out.count[i])
        assert out.area[i] == pytest.approx(exact_area, rel=0, abs=area_tol), (i, m, exact)
        # shapely rounds too: where rows nearly coincide, by more than the exact clip
        shapely_tol = area_tol + (1e-10 * box_area if sine < 1e-6 else 0.0)
        assert out.area[i] == pytest.approx(ref.area, rel=0, abs=shapely_tol), (i, m, ref)
        if exact_area > 1e-6 * box_area:          # clearly not empty
            assert m >= 3 and not out.borderline[i], i
        if m == 0:
            # emptied: clearly so (no point at all holds every row), or flagged
            if out.borderline[i]:
                assert exact_area <= EMPTY_TOL * s * perimeter + area_tol, i
            else:
                assert exact == [], (i, exact)
            continue
        V = out.vertices[i, :m]
        assert np.isfinite(V).all()
        rows = np.any(A[i] != 0, axis=1)
        assert ((V @ A[i][rows].T) - b[i][rows]).max(initial=0.0) <= tol, i
        assert (V >= lo[i] - tol).all() and (V <= hi[i] + tol).all(), i
        assert not out.borderline[i], i           # only an emptied piece is borderline
        assert_lines(out, i, on_line, lines_of(lo[i], hi[i], A[i], b[i]), side_tol=tol)
        if exact_area > 1e-6 * box_area:
            assert_convex_within(V, tol, area_tol)
        if exact_count:
            assert_convex_ccw(V, tol)
            tol_c = 1e-9 * extent
            assert corners(V, tol_c) == exact_corners(exact) == oracle_corners(ref, tol_c)
            assert m == len(ref.exterior.coords) - 1 == exact_corners(exact), (i, V, ref)


def random_boxes(rng: np.random.Generator, n: int, family: str,
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Boxes of ``family``: unit size near the origin, unit size far from it, huge
    (1e6 to 1e8), tiny (1e-7 to 1e-6) or slivers (1e-9 to 1e-6 by about 1)."""
    if family == "unit":
        centre, size = rng.uniform(-2, 2, (n, 2)), rng.uniform(0.1, 3, (n, 2))
    elif family == "offset":
        centre = rng.choice([-1, 1], (n, 2)) * 10 ** rng.uniform(6, 8, (n, 2))
        size = rng.uniform(0.1, 3, (n, 2))
    elif family == "huge":
        centre, size = rng.uniform(-1e8, 1e8, (n, 2)), 10 ** rng.uniform(6, 8, (n, 2))
    elif family == "tiny":
        centre, size = rng.uniform(-1e-6, 1e-6, (n, 2)), 10 ** rng.uniform(-7, -6, (n, 2))
    elif family == "sliver":
        centre = rng.uniform(-2, 2, (n, 2))
        size = np.column_stack([10 ** rng.uniform(-9, -6, n), rng.uniform(0.5, 2, n)])
        swap = rng.uniform(size=n) < 0.5
        size[swap] = size[swap][:, ::-1]
    else:
        raise ValueError(family)
    return centre - size / 2, centre + size / 2


def random_rows(rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray, R: int,
                *, degenerate: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """R unit rows per design: a random number of cuts through random points of the
    box, the rest rows that cut nothing (clear of the box or, with ``degenerate``,
    through a vertex of it) or padding 0 · p <= 1; with ``degenerate``, also repeated
    rows, nearly parallel ones and ones through a corner of the box among the cuts;
    shuffled."""
    n = len(lo)
    A, b = np.zeros((n, R, 2)), np.ones((n, R))
    for i in range(n):
        cuts = int(rng.integers(0, R + 1))
        V = box_corners(lo[i], hi[i])
        extent = float(np.abs(hi[i] - lo[i]).max())
        for r in range(R):
            a = unit(rng.uniform(0, 2 * np.pi))
            if r < cuts:
                kind = (rng.choice(["cut", "repeat", "parallel", "vertex"]) if degenerate and r
                        else "cut")
                if kind == "vertex":
                    # through a corner of the box, cutting (its other corners not all inside)
                    A[i, r], b[i, r] = a, a @ V[rng.integers(4)]
                elif kind == "cut":
                    # through a point of the inner half of the box: a real cut, mostly
                    # keeping the centre (so that many cuts leave something)
                    p = lo[i] + (hi[i] - lo[i]) * rng.uniform(0.25, 0.75, 2)
                    if rng.uniform() < 0.85 and a @ (0.5 * (lo[i] + hi[i]) - p) > 0:
                        a = -a
                    A[i, r], b[i, r] = a, a @ p
                elif kind == "repeat":
                    A[i, r], b[i, r] = A[i, r - 1], b[i, r - 1]
                else:
                    # turned by a hair about a point of the previous row's line
                    turn = rng.choice([-1, 1]) * 10 ** rng.uniform(-12, -7)
                    a_prev = A[i, r - 1]
                    p = a_prev * b[i, r - 1]
                    A[i, r] = unit(np.arctan2(a_prev[1], a_prev[0]) + turn)
                    b[i, r] = A[i, r] @ p
            else:
                kind = rng.choice(["touch", "clear", "pad"] if degenerate else ["clear", "pad"])
                if kind == "pad":
                    continue
                margin = 0.0 if kind == "touch" else float(rng.uniform(0.01, 1)) * extent
                A[i, r], b[i, r] = a, float((V @ a).max()) + margin
        order = rng.permutation(R)
        A[i], b[i] = A[i, order], b[i, order]
    return A, b


def stack_of(polygons: list[np.ndarray]) -> PolygonStack:
    """Counter-clockwise convex polygons as a stack, padded, edge lines from their
    vertices (computed here)."""
    width = max(len(p) for p in polygons)
    n = len(polygons)
    V, N, c = np.zeros((n, width, 2)), np.zeros((n, width, 2)), np.zeros((n, width))
    for i, p in enumerate(polygons):
        m = len(p)
        e = np.roll(p, -1, axis=0) - p
        normal = np.column_stack([e[:, 1], -e[:, 0]]) / np.hypot(e[:, 0], e[:, 1])[:, None]
        V[i, :m], N[i, :m], c[i, :m] = p, normal, np.einsum("kd,kd->k", normal, p)
        V[i, m:] = p[0]
    count = np.array([len(p) for p in polygons])
    return PolygonStack(V, count, N, c, np.zeros(n, dtype=bool))


def random_convex(rng: np.random.Generator, m: int, centre=(0.0, 0.0), size=1.0,
                  ) -> np.ndarray:
    """A convex polygon with m vertices on an ellipse, counter-clockwise."""
    t = (np.arange(m) + rng.uniform(0.1, 0.9, m)) * (2 * np.pi / m)
    axes = size * rng.uniform(0.3, 1.0, 2)
    return np.asarray(centre) + np.column_stack([axes[0] * np.cos(t), axes[1] * np.sin(t)])


# --------------------------------------------------------------------------- rectangles, area


def test_rectangles_are_the_boxes():
    rng = np.random.default_rng(1)
    lo = rng.uniform(-5, 5, (20, 2))
    hi = lo + rng.uniform(0.01, 4, (20, 2))
    P = rectangles(lo, hi)
    assert P.count.tolist() == [4] * 20 and not P.borderline.any()
    for i in range(20):
        V = P.vertices[i]
        assert ShapelyPolygon(V).equals(shapely_box(*lo[i], *hi[i]))
        assert ShapelyPolygon(V).exterior.is_ccw
        assert_lines(P, i, 0.0, lines_of(lo[i], hi[i], np.zeros((0, 2)), np.zeros(0)))
    np.testing.assert_allclose(P.area, np.prod(hi - lo, axis=1), rtol=1e-14)


def test_shoelace_of_padded_polygons_matches_shapely():
    rng = np.random.default_rng(2)
    polys = [random_convex(rng, m, rng.uniform(-3, 3, 2), rng.uniform(0.1, 5))
             for m in [3, 4, 5, 9, 17, 3, 12]]
    polys.append(random_convex(rng, 6, (3e7, -5e7), 2.0))      # far from the origin
    polys.append(random_convex(rng, 7, (1e-6, 0.0), 1e-6))     # tiny
    S = stack_of(polys)
    for i, p in enumerate(polys):
        ref = ShapelyPolygon(p - p[0]).area                    # exact translation, shapely area
        assert S.area[i] == pytest.approx(ref, rel=1e-12)
        assert shoelace(S.vertices, S.count)[i] == pytest.approx(ref, rel=1e-12)
    # fewer than three vertices has no area, whatever the padding holds
    V = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], [[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]]])
    assert shoelace(V, np.array([2, 0])).tolist() == [0.0, 0.0]
    assert shoelace(np.zeros((3, 0, 2)), np.zeros(3, dtype=int)).tolist() == [0.0] * 3


def test_subset_and_joined_keep_each_design():
    rng = np.random.default_rng(3)
    a = stack_of([random_convex(rng, m) for m in (3, 7, 5)])
    b = stack_of([random_convex(rng, m) for m in (4, 11)])
    both = joined([a, b])
    assert both.count.tolist() == [3, 7, 5, 4, 11]
    for i, (s, j) in enumerate([(a, 0), (a, 1), (a, 2), (b, 0), (b, 1)]):
        m = s.count[j]
        np.testing.assert_array_equal(both.vertices[i, :m], s.vertices[j, :m])
        np.testing.assert_array_equal(both.offset[i, :m], s.offset[j, :m])
        assert both.area[i] == pytest.approx(ShapelyPolygon(s.vertices[j, :m]).area, rel=1e-12)
    sub = both.subset(np.array([0, 3]))
    assert sub.vertices.shape[1] == 4 and sub.count.tolist() == [3, 4]
    empty = both.subset(np.array([], dtype=int))
    assert empty.count.shape == (0,) and empty.area.shape == (0,)


def test_joined_with_a_stack_of_width_zero():
    P = rectangles(np.zeros((2, 2)), np.ones((2, 2)))
    emptied = clip(P, np.array([[[1.0, 0.0]], [[1.0, 0.0]]]), np.array([[-1.0], [-1.0]]))
    assert emptied.vertices.shape[1] == 0
    both = joined([emptied, P])
    assert both.count.tolist() == [0, 0, 4, 4]
    assert both.area.tolist() == [0.0, 0.0, 1.0, 1.0]
    assert joined([P.subset(np.array([], dtype=int)), P]).count.tolist() == [4, 4]


# --------------------------------------------------------------------------- clip: random batches


@pytest.mark.parametrize(("family", "seed", "R"), [
    ("unit", 10, 12), ("unit", 11, 30), ("offset", 12, 12), ("huge", 13, 12),
    ("tiny", 14, 12), ("sliver", 15, 10)])
def test_clip_random_batches_match_exact_clip_and_shapely(family, seed, R):
    rng = np.random.default_rng(seed)
    n = 70
    lo, hi = random_boxes(rng, n, family)
    A, b = random_rows(rng, lo, hi, R)
    out = clip(rectangles(lo, hi), A, b)
    assert out.vertices.shape[1] == max(int(out.count.max()), 0)
    assert_clip_matches(out, lo, hi, A, b)
    # the batch holds designs with many cuts and with none, and some emptied
    if family == "unit":
        assert (out.count == 0).any() and (out.count == 4).any() and out.count.max() >= 6


@pytest.mark.parametrize("seed", [20, 21])
def test_clip_generic_rows_give_shapelys_vertices_exactly(seed):
    """Rows in general position: no repeats, none parallel, none through a vertex;
    every vertex shapely finds, and no other."""
    rng = np.random.default_rng(seed)
    n, R = 60, 8
    lo, hi = random_boxes(rng, n, "unit")
    A, b = random_rows(rng, lo, hi, R, degenerate=False)
    out = clip(rectangles(lo, hi), A, b)
    assert_clip_matches(out, lo, hi, A, b, exact_count=True)
    for i in range(n):
        ref = shapely_clip(lo[i], hi[i], A[i], b[i])
        if ref.area > 1e-6:
            got = ShapelyPolygon(out.vertices[i, :out.count[i]])
            # same vertex set: the symmetric difference has no area to speak of
            assert got.symmetric_difference(ref).area <= 1e-12 * ref.area + 1e-14


def test_clip_a_clipped_stack_again():
    """The input need not be rectangles: padded pieces of different counts, empty
    ones and borderline flags carry through a second clip."""
    rng = np.random.default_rng(30)
    n = 50
    lo, hi = random_boxes(rng, n, "unit")
    A1, b1 = random_rows(rng, lo, hi, 6)
    A2, b2 = random_rows(rng, lo, hi, 9)
    first = clip(rectangles(lo, hi), A1, b1)
    assert len(set(first.count.tolist())) >= 3
    flagged = first.borderline.copy()
    second = clip(first, A2, b2)
    assert_clip_matches(second, lo, hi, np.concatenate([A1, A2], axis=1),
                        np.concatenate([b1, b2], axis=1))
    assert (second.borderline >= flagged).all()
    assert (second.count[first.count == 0] == 0).all()


def test_clip_with_no_rows_and_only_padding_rows():
    lo, hi = random_boxes(np.random.default_rng(31), 5, "unit")
    P = rectangles(lo, hi)
    for A, b in [(np.zeros((5, 0, 2)), np.zeros((5, 0))), (np.zeros((5, 7, 2)), np.ones((5, 7)))]:
        out = clip(P, A, b)
        assert out.count.tolist() == [4] * 5 and not out.borderline.any()
        np.testing.assert_array_equal(out.vertices, P.vertices)
        np.testing.assert_allclose(out.area, np.prod(hi - lo, axis=1), rtol=1e-14)


# --------------------------------------------------------------------------- clip: crafted rows

S = math.sqrt(0.5)


def clip_one(rows: list[tuple[float, float, float]], lo=(0.0, 0.0), hi=(1.0, 1.0)):
    lo, hi = np.array([lo], float), np.array([hi], float)
    A = np.array([[r[:2] for r in rows]], float).reshape(1, len(rows), 2)
    b = np.array([[r[2] for r in rows]], float).reshape(1, len(rows))
    return clip(rectangles(lo, hi), A, b), lo, hi, A, b


@pytest.mark.parametrize(("rows", "area", "n_corners"), [
    ([(S, S, S)], 0.5, 3),                              # through two opposite vertices
    ([(S, -S, 0.0)], 0.5, 3),                           # the other diagonal
    ([(S, S, S)] * 5, 0.5, 3),                          # repeated
    ([(S, S, S), (-S, -S, -S)], 0.0, 0),                # both sides of one line: a segment
    ([(1.0, 0.0, 1.0)], 1.0, 4),                        # along an edge, from outside
    ([(1.0, 0.0, 0.0)], 0.0, 0),                        # along the opposite edge: a segment
    ([(0.0, 1.0, 0.5)] * 3 + [(0.0, -1.0, -0.25)], 0.25, 4),  # parallel to edges
    ([(1.0, 0.0, 0.5), (0.0, 1.0, 0.5), (S, S, 0.5 * S)], 0.125, 3),  # through the new corner
    ([(S, S, 1.5 * S), (-S, S, 0.5 * S), (-S, -S, -0.5 * S), (S, -S, 0.5 * S)], 0.5, 4),
    ([(1.0, 0.0, 2.0), (0.0, 1.0, 1.0), (0.0, 0.0, 1.0), (S, S, 2 * S)], 1.0, 4),  # no cuts
    ([(1.0, 0.0, 1e-12)], 1e-12, 4),                    # a sliver
])
def test_clip_degenerate_rows(rows, area, n_corners):
    out, lo, hi, A, b = clip_one(rows)
    assert out.area[0] == pytest.approx(area, rel=1e-12, abs=1e-15)
    assert not out.borderline[0]
    assert_clip_matches(out, lo, hi, A, b)
    m = int(out.count[0])
    V = out.vertices[0, :m]
    if n_corners:
        assert corners(V, 1e-14) == n_corners
        assert_convex_ccw(V, 1e-15)
        assert_lines(out, 0, 4 * EPS, lines_of(lo[0], hi[0], A[0], b[0]))


def test_clip_octagon_grows_the_width_of_one_design_only():
    """Four corner cuts turn one box into an octagon (wider than the input), the
    other designs in the batch keep 4 or fewer."""
    # x + y <= 1.75, y - x <= 0.75, x + y >= 0.25, x - y <= 0.75: corners of 1/4 cut off
    cut_corners = [(S, S, 1.75 * S), (-S, S, 0.75 * S), (-S, -S, -0.25 * S), (S, -S, 0.75 * S)]
    lo = np.array([[0.0, 0.0], [0.0, 0.0], [-1.0, -1.0]])
    hi = np.array([[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]])
    A = np.zeros((3, 4, 2))
    b = np.ones((3, 4))
    A[0], b[0] = np.array([r[:2] for r in cut_corners]), [r[2] for r in cut_corners]
    A[1, 0], b[1, 0] = (S, S), S                       # a triangle
    A[2, 2], b[2, 2] = (1.0, 0.0), -2.0                  # emptied
    out = clip(rectangles(lo, hi), A, b)
    assert out.count[0] == 8 and out.vertices.shape[1] == 8
    assert out.area[0] == pytest.approx(1.0 - 4 * 0.5 * 0.25 ** 2, rel=1e-14)
    assert out.area[1] == pytest.approx(0.5, rel=1e-14) and out.count[2] == 0
    assert out.borderline.tolist() == [False, False, False]
    assert_clip_matches(out, lo, hi, A, b)


def test_clip_many_rows_with_different_real_cuts_per_design():
    """30 rows a design, k of them real cuts (k = 0 ... 29), the rest padding or
    clear, in one batch: the regular 2k-gon-like pieces of a disc."""
    R, n = 30, 30
    lo, hi = np.full((n, 2), -1.0), np.full((n, 2), 1.0)
    A, b = np.zeros((n, R, 2)), np.ones((n, R))
    rng = np.random.default_rng(40)
    for i in range(n):
        k = i                                      # real cuts
        ang = np.linspace(0, 2 * np.pi, k, endpoint=False) + 0.1
        A[i, :k], b[i, :k] = unit(ang), 0.9
        A[i, k:], b[i, k:] = unit(rng.uniform(0, 6.3, R - k)), 1.5   # cut nothing
        A[i, k::2], b[i, k::2] = 0.0, 1.0
        order = rng.permutation(R)
        A[i], b[i] = A[i, order], b[i, order]
    out = clip(rectangles(lo, hi), A, b)
    assert_clip_matches(out, lo, hi, A, b)
    # with k >= 7 cuts at 0.9 about the origin the regular k-gon of inradius 0.9 fits
    # in the box (its circumradius 0.9 / cos(pi / k) < 1): it is the piece
    for k in range(7, n):
        assert out.count[k] == k
        assert out.area[k] == pytest.approx(k * 0.9 ** 2 * math.tan(math.pi / k), rel=1e-13)


@pytest.mark.parametrize("far", [1e6, 1e8])
def test_clip_far_from_the_origin(far):
    """A unit box at (far, far) cut by a diagonal and by nearly parallel rows: the
    answer accurate to the rounding of its coordinates."""
    x0 = far
    turn = 1e-9
    a1, a2 = unit(math.pi / 4 + turn), unit(math.pi / 4 - turn)
    p = np.array([x0 + 0.5, x0 + 0.5])
    rows = [(*unit(math.pi / 4), float(unit(math.pi / 4) @ p)),
            (*a1, float(a1 @ p)), (*a2, float(a2 @ p))]
    out, lo, hi, A, b = clip_one(rows, (x0, x0), (x0 + 1, x0 + 1))
    assert_clip_matches(out, lo, hi, A, b)
    assert out.area[0] == pytest.approx(0.5, abs=64 * EPS * far)


def test_clip_tiny_box():
    c = 1e-6
    rows = [(S, S, S * 1.5e-6), (-1.0, 0.0, -0.6e-6)]       # x + y <= 1.5e-6, x >= 0.6e-6
    out, lo, hi, A, b = clip_one(rows, (c * 0.5, c * 0.5), (c * 1.5, c * 1.5))
    assert out.area[0] == pytest.approx(0.5 * 0.4e-6 ** 2, rel=1e-9)
    assert out.count[0] == 3
    assert_clip_matches(out, lo, hi, A, b)


def test_clip_thin_sliver_between_nearly_parallel_rows():
    """Two rows 1e-13 apart in angle: the wedge between them is a long thin sliver
    whose area is the triangle's, (1/2) · 1 · tan(1e-13)."""
    t = 1e-13
    rows = [(0.0, -1.0, 0.0), (-math.sin(t), math.cos(t), 0.0)]   # y >= 0, y <= x tan t
    out, lo, hi, A, b = clip_one(rows, (0.0, -1.0), (1.0, 1.0))
    assert out.area[0] == pytest.approx(0.5 * math.tan(t), rel=1e-6)
    assert not out.borderline[0]
    assert_clip_matches(out, lo, hi, A, b)


# --------------------------------------------------------------------------- clip: emptied


@pytest.mark.parametrize(("rows", "borderline"), [
    ([(1.0, 0.0, -0.5)], False),                          # clear of the box
    ([(1.0, 0.0, -1e-3)], False),
    ([(1.0, 0.0, -1e-11)], True),                         # beyond it by rounding size
    ([(S, S, -1e-10)], True),                             # only a vertex near, diagonally
    ([(1.0, 0.0, 0.5), (-1.0, 0.0, -(0.5 + 1e-12))], True),   # a sliver, then emptied
    ([(-1.0, 0.0, -(0.5 + 1e-12)), (1.0, 0.0, 0.5)], True),   # either order
    ([(1.0, 0.0, 0.5), (-1.0, 0.0, -0.6)], False),
    ([(0.0, 0.0, 1.0), (S, S, 0.2), (-S, -S, -0.3)], False),  # padding, then two cuts
    ([(S, S, 0.5 * S), (-S, S, -0.5 * S), (0.0, 1.0, -2e-10)], True),  # the last one
])
def test_clip_emptied_pieces_and_borderline(rows, borderline):
    out, lo, hi, A, b = clip_one(rows)
    assert out.count[0] == 0 and out.area[0] == 0.0
    assert bool(out.borderline[0]) is borderline
    assert shapely_clip(lo[0], hi[0], A[0], b[0]).area == 0.0


def test_clip_borderline_per_design_in_one_batch():
    """Each design flagged by its own margin, against EMPTY_TOL relative to its
    coordinates (1 + the largest): 1e6 coordinates allow a margin 1e6 times wider."""
    lo = np.array([[0.0, 0.0], [0.0, 0.0], [1e6, 1e6], [1e6, 1e6], [0.0, 0.0]])
    hi = lo + 1.0
    s = 1.0 + np.abs(hi).max(axis=1)
    margin = np.array([0.5, 0.1, 0.5, 0.001, 0.0]) * EMPTY_TOL * s
    margin[1] = 10 * EMPTY_TOL * s[1]
    margin[4] = 0.5 * EMPTY_TOL * s[4]
    A = np.zeros((5, 3, 2))
    b = np.ones((5, 3))
    A[:, 1] = (1.0, 0.0)
    b[:, 1] = lo[:, 0] - margin                            # x <= lo - margin: emptied
    A[4, 2], b[4, 2] = (0.0, 1.0), 0.5                     # a cut before it
    out = clip(rectangles(lo, hi), A, b)
    assert out.count.tolist() == [0] * 5
    assert out.borderline.tolist() == [True, False, True, True, True]


def test_clip_within_cut_tol_cuts_nothing():
    """A row beyond a vertex by less than CUT_TOL (relative) counts as through it:
    it keeps the vertex, cuts the rest, and flags nothing."""
    out, lo, hi, A, b = clip_one([(1.0, 0.0, -0.25 * CUT_TOL)])
    assert out.count[0] > 0 and not out.borderline[0]
    assert out.area[0] == pytest.approx(0.0, abs=1e-14)
    assert_clip_matches(out, lo, hi, A, b)


# --------------------------------------------------------------------------- hulls


def exact_hull(points: np.ndarray) -> list[tuple[Fraction, Fraction]]:
    """Andrew's monotone chain in rationals: the hull's corners, counter-clockwise."""
    P = sorted({(Fraction(x), Fraction(y)) for x, y in points.tolist()})
    if len(P) < 3:
        return P

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    upper: list = []
    for p in P:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(P):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    return hull if len(hull) >= 2 else P[:1]


def exact_area(hull) -> float:
    m = len(hull)
    if m < 3:
        return 0.0
    twice = sum(hull[k][0] * hull[(k + 1) % m][1] - hull[(k + 1) % m][0] * hull[k][1]
                for k in range(m))
    return float(abs(twice) / 2)


def assert_hull_of(H: PolygonStack, i: int, points: np.ndarray, tol: float) -> None:
    """Design ``i`` of ``H`` is a convex, counter-clockwise polygon of the given
    (valid) points whose edge lines hold every one of them."""
    m = int(H.count[i])
    V = H.vertices[i, :m]
    given_points = {tuple(p) for p in points.tolist()}
    assert all(tuple(v) in given_points for v in V.tolist())     # hull vertices are points
    assert len({tuple(v) for v in V.tolist()}) == m              # each once
    assert_lines(H, i, tol)
    for k in range(m):
        if np.any(H.normal[i, k]):
            assert (points @ H.normal[i, k] - H.offset[i, k]).max() <= tol
    if m >= 3:
        assert_convex_ccw(V, tol)


@pytest.mark.parametrize(("seed", "family"), [(50, "unit"), (51, "unit"), (52, "offset"),
                                              (53, "huge"), (54, "tiny")])
def test_hull_random_clouds_match_scipy(seed, family):
    """Designs with 3 to 40 valid points each in one batch, the invalid entries far
    outside (1e7 away, or not even finite): ignored."""
    rng = np.random.default_rng(seed)
    n, P = 40, 40
    size = {"unit": 1.0, "offset": 1.0, "huge": 1e7, "tiny": 1e-6}[family]
    centre = {"offset": 1e8, "huge": 5e7}.get(family, 0.0)
    points = centre + size * rng.normal(size=(n, P, 2))
    valid = np.arange(P)[None, :] < rng.integers(3, P + 1, n)[:, None]
    valid = valid[:, rng.permutation(P)]
    junk = ~valid
    points[junk] = 1e7 * (1 + size) + centre
    points[junk & (rng.uniform(size=(n, P)) < 0.3)] = np.nan
    points[junk & (rng.uniform(size=(n, P)) < 0.1)] = -np.inf
    with np.errstate(invalid="ignore"):
        H = hull_polygons(points, valid)
    for i in range(n):
        pts = points[i][valid[i]]
        ref = ConvexHull(pts - pts[0])                # moved: qhull's area is then accurate
        s = scale_of(pts)
        tol = 64 * EPS * s
        assert H.area[i] == pytest.approx(ref.volume, rel=1e-11, abs=tol * 8 * size)
        assert H.count[i] == len(ref.vertices)
        assert_hull_of(H, i, pts, tol)


def test_hull_degenerate_point_sets():
    cases = [
        ([[0, 0], [1, 1], [2, 2], [3, 3], [1.5, 1.5]], 2, 0.0),          # collinear
        ([[0, 0], [0, 2], [0, 1]], 2, 0.0),                              # vertical
        ([[1, 1]] * 5, 1, 0.0),                                          # all equal
        ([[1, 1], [2, 3]], 2, 0.0),                                      # two points
        ([[2, 3], [1, 1], [2, 3], [1, 1]], 2, 0.0),                      # two, repeated
        ([[0.5, 0.5]], 1, 0.0),                                          # one point
        ([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0], [1, 0.5], [0, 0.5], [0, 0], [1, 1],
          [0.5, 0.5], [0, 1]], 4, 1.0),                  # square, points on edges, repeats
        ([[0, 0], [2, 0], [1, 0], [0, 1], [0, 2], [1, 1]], 3, 2.0),       # triangle, midpoints
        ([[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]], 4, 2.0),       # two columns
    ]
    width = max(len(c[0]) for c in cases) + 2
    n = len(cases)
    points = np.full((n, width, 2), 1e9)          # invalid entries far away
    valid = np.zeros((n, width), dtype=bool)
    for i, (pts, _, _) in enumerate(cases):
        points[i, 1:len(pts) + 1] = pts           # an invalid entry first
        valid[i, 1:len(pts) + 1] = True
    H = hull_polygons(points, valid)
    for i, (pts, count, area) in enumerate(cases):
        pts = np.asarray(pts, float)
        assert H.count[i] == count, (i, H.vertices[i, :H.count[i]])
        assert H.area[i] == pytest.approx(area, abs=1e-15)
        assert H.count[i] == max(len(exact_hull(pts)), 1)
        assert_hull_of(H, i, pts, 1e-14)
        if count == 2:         # both directions of the segment, every point on its line
            assert (np.abs(pts @ H.normal[i, 0] - H.offset[i, 0]) <= 1e-14).all()
            np.testing.assert_allclose(H.normal[i, 1], -H.normal[i, 0], atol=1e-15)


def test_hull_no_valid_points():
    points = np.random.default_rng(60).normal(size=(3, 5, 2))
    valid = np.zeros((3, 5), dtype=bool)
    valid[1, 2] = True
    H = hull_polygons(points, valid)
    assert H.count.tolist() == [0, 1, 0]
    np.testing.assert_array_equal(H.vertices[1, 0], points[1, 2])
    assert H.area.tolist() == [0.0, 0.0, 0.0]


def test_hull_integer_grids_with_many_collinear_points():
    """Lattice points in a convex region: long runs of collinear points on every edge,
    which the hull passes over (scipy reports corners only)."""
    rng = np.random.default_rng(61)
    clouds = []
    for _ in range(12):
        g = np.array([(x, y) for x in range(-6, 7) for y in range(-6, 7)], float)
        a = rng.integers(1, 4, 2)
        keep = np.abs(g[:, 0] * a[0] + g[:, 1]) <= rng.integers(3, 12)
        keep &= np.abs(g[:, 0] - g[:, 1] * a[1]) <= rng.integers(3, 12)
        clouds.append(g[keep][rng.permutation(keep.sum())])
    width = max(len(c) for c in clouds)
    points = np.zeros((len(clouds), width, 2))
    valid = np.zeros((len(clouds), width), dtype=bool)
    for i, c in enumerate(clouds):
        points[i, :len(c)], valid[i, :len(c)] = c, True
    H = hull_polygons(points, valid)
    for i, c in enumerate(clouds):
        ref = ConvexHull(c)
        assert H.count[i] == len(ref.vertices) == len(exact_hull(c))
        assert H.area[i] == pytest.approx(exact_area(exact_hull(c)), rel=1e-15)
        assert_hull_of(H, i, c, 1e-13)


@pytest.mark.parametrize("far", [1e6, 1e8])
def test_hull_near_collinear_points_far_from_the_origin(far):
    """Points on a line at (far, far), rounded off it by their coordinates: the hull
    of the points as they are (exactly, in rationals)."""
    t = np.linspace(0, 1, 25)
    line = np.column_stack([far + 3 * t, far + 7 * t])
    points = np.vstack([line, [[far + 5, far]], [[far + 1, far + 1]]])
    H = hull_polygons(points[None], np.ones((1, len(points)), dtype=bool))
    ref = exact_hull(points)
    tol = 64 * EPS * scale_of(points)
    assert H.area[0] == pytest.approx(exact_area(ref), rel=1e-12, abs=tol * 20)
    assert_hull_of(H, 0, points, tol)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(-4, 4), st.integers(-4, 4)), min_size=1, max_size=14),
       st.sampled_from([1.0, 2.0 ** -20, 2.0 ** 20]))
def test_hull_small_lattice_sets_match_exact_hull(pts, unit_size):
    """Small lattice sets (repeats, collinear runs, a point, a segment) scaled by a
    power of two (so still exactly collinear): the exact hull's corners and area."""
    points = np.asarray(pts, float) * unit_size
    H = hull_polygons(points[None], np.ones((1, len(points)), dtype=bool))
    ref = exact_hull(points)
    assert H.count[0] == len(ref)
    assert H.area[0] == pytest.approx(exact_area(ref), rel=1e-12)
    assert_hull_of(H, 0, points, 1e-13 * scale_of(points))


def test_hull_all_points_on_a_circle():
    """200 points every one a hull vertex (shuffled), beside a design of three valid
    points among invalid ones: the march needs every one of its P + 1 steps."""
    rng = np.random.default_rng(62)
    P = 200
    t = rng.permutation(np.linspace(0, 2 * np.pi, P, endpoint=False) + 0.01)
    points = np.stack([np.column_stack([np.cos(t), np.sin(t)]) * 3.0,
                       rng.normal(size=(P, 2)) + 5e3])
    valid = np.ones((2, P), dtype=bool)
    valid[1, 3:] = False
    H = hull_polygons(points, valid)
    assert H.count.tolist() == [P, 3]
    assert H.area[0] == pytest.approx(ConvexHull(points[0]).volume, rel=1e-13)
    assert H.area[1] == pytest.approx(ConvexHull(points[1, :3] - points[1, 0]).volume,
                                      rel=1e-12)
    assert_hull_of(H, 0, points[0], 1e-14)
    assert_hull_of(H, 1, points[1, :3], 64 * EPS * 5e3)


def test_hull_of_a_stack_without_points():
    H = hull_polygons(np.zeros((3, 0, 2)), np.zeros((3, 0), dtype=bool))
    assert H.count.tolist() == [0, 0, 0] and H.area.tolist() == [0.0, 0.0, 0.0]


def test_hull_start_within_tie_tolerance_of_its_neighbours_line():
    x0 = 0.3
    points = np.array([[x0, 1.0], [x0 - np.spacing(x0), 0.5], [x0, 0.0], [1.0, 0.5]])
    H = hull_polygons(points[None], np.ones((1, 4), dtype=bool))
    ref = exact_hull(points)
    assert H.area[0] == pytest.approx(exact_area(ref), rel=1e-12)
    # the march may pass over the barely-convex start (within its tie tolerance), but
    # every point stays within 1e-12 of the hull's edge lines
    assert H.count[0] in (len(ref), len(ref) - 1)
    for k in range(H.count[0]):
        assert (points @ H.normal[0, k] - H.offset[0, k]).max() <= 1e-12


# --------------------------------------------------------------------------- Chebyshev disc


def test_chebyshev_closed_forms():
    """Boxes (half the shorter side) and triangles (inradius 2 · area / perimeter)."""
    rng = np.random.default_rng(70)
    tris = [random_convex(rng, 3, rng.uniform(-2, 2, 2), rng.uniform(0.1, 3)) for _ in range(10)]
    lo = rng.uniform(-3, 3, (10, 2))
    hi = lo + rng.uniform(0.001, 2, (10, 2))
    boxes = [box_corners(lo[i], hi[i]) for i in range(10)]
    r, ok = chebyshev_radius(stack_of(tris + boxes))
    assert ok.all()
    for i, t in enumerate(tris):
        perimeter = np.hypot(*(np.roll(t, -1, axis=0) - t).T).sum()
        assert r[i] == pytest.approx(2 * ShapelyPolygon(t).area / perimeter, rel=1e-12)
    np.testing.assert_allclose(r[10:], 0.5 * (hi - lo).min(axis=1), rtol=1e-13)
    r, ok = chebyshev_radius(rectangles(lo, hi))
    assert ok.all()
    np.testing.assert_allclose(r, 0.5 * (hi - lo).min(axis=1), rtol=1e-13)


@pytest.mark.parametrize(("family", "seed"), [("unit", 80), ("unit", 81), ("offset", 82),
                                              ("huge", 83), ("tiny", 84), ("sliver", 85)])
def test_chebyshev_of_clipped_pieces_matches_linprog(family, seed):
    """Pieces of a clip (of 0 to 8 vertices in one batch, zero-length edges where a
    row went through a vertex) against HiGHS."""
    rng = np.random.default_rng(seed)
    n = 40
    lo, hi = random_boxes(rng, n, family)
    A, b = random_rows(rng, lo, hi, 5)
    out = clip(rectangles(lo, hi), A, b)
    assert out.vertices.shape[1] <= MAX_TRIPLE_EDGES
    r, ok = chebyshev_radius(out)
    for i in np.flatnonzero(out.count >= 3):
        m = out.count[i]
        size = float(np.abs(hi[i] - lo[i]).max())
        tol = 1e-9 * float(np.abs(hi[i] - lo[i]).min()) + 64 * EPS * float(
            np.abs(np.concatenate([lo[i], hi[i]])).max())
        ref = lp_chebyshev_radius(out.normal[i, :m], out.offset[i, :m], 0.5 * (lo[i] + hi[i]), size)
        assert ok[i], i
        assert r[i] == pytest.approx(ref, abs=tol), i
    assert np.isnan(r[out.count < 3]).all() and not ok[out.count < 3].any()


@pytest.mark.parametrize("seed", [90, 91])
def test_chebyshev_of_hulls_matches_linprog(seed):
    rng = np.random.default_rng(seed)
    n, P = 40, 20
    points = rng.uniform(-1, 1, (n, P, 2)) * rng.uniform(0.01, 10, (n, 1, 2))
    valid = np.arange(P)[None, :] < rng.integers(3, P + 1, n)[:, None]
    H = hull_polygons(points, valid)
    assert H.vertices.shape[1] <= MAX_TRIPLE_EDGES
    r, ok = chebyshev_radius(H)
    assert ok.all()
    for i in range(n):
        m = H.count[i]
        V = H.vertices[i, :m]
        size = float(np.abs(V - V.mean(axis=0)).max())
        ref = lp_chebyshev_radius(H.normal[i, :m], H.offset[i, :m], V.mean(axis=0), size)
        assert r[i] == pytest.approx(ref, abs=1e-9 * size)


def test_chebyshev_undecided_with_fewer_than_three_edges():
    # a stack only two wide: nothing decided
    H = hull_polygons(np.array([[[0.0, 0.0], [1.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]]]),
                      np.ones((2, 2), dtype=bool))
    assert H.vertices.shape[1] < 3
    r, ok = chebyshev_radius(H)
    assert not ok.any() and np.isnan(r).all()
    # in a wider stack, the designs of 0, 1 and 2 vertices alone undecided
    points = np.array([[[0, 0], [2, 0], [0, 2], [1, 1]],
                       [[0, 0], [1, 1], [2, 2], [3, 3]],
                       [[5, 5], [5, 5], [5, 5], [5, 5]],
                       [[0, 0], [4, 0], [4, 1], [0, 1]]], float)
    valid = np.ones((4, 4), dtype=bool)
    valid[2, 1:] = False
    r, ok = chebyshev_radius(hull_polygons(points, valid))
    assert ok.tolist() == [True, False, False, True]
    assert r[0] == pytest.approx(2 * 2.0 / (4 + 2 * math.sqrt(2)), rel=1e-13)
    assert r[3] == pytest.approx(0.5, rel=1e-13)
    assert np.isnan(r[1:3]).all()
    # an empty clip in a batch: undecided there only
    out = clip(rectangles(np.zeros((2, 2)), np.ones((2, 2))),
               np.array([[[1.0, 0.0]], [[0.0, 0.0]]]), np.array([[-1.0], [1.0]]))
    r, ok = chebyshev_radius(out)
    assert ok.tolist() == [False, True] and r[1] == pytest.approx(0.5, rel=1e-14)


def test_chebyshev_undecided_beyond_max_triple_edges():
    rng = np.random.default_rng(100)
    r, ok = chebyshev_radius(stack_of([random_convex(rng, MAX_TRIPLE_EDGES + 1)]))
    assert not ok.any() and np.isnan(r).all()
    polygon = random_convex(rng, MAX_TRIPLE_EDGES)
    r, ok = chebyshev_radius(stack_of([polygon]))
    N = stack_of([polygon])
    assert ok.all()
    assert r[0] == pytest.approx(lp_chebyshev_radius(N.normal[0], N.offset[0], np.zeros(2), 1.0),
                                 abs=1e-9)


def test_chebyshev_a_large_polygon_leaves_the_others_decided():
    rng = np.random.default_rng(101)
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    r, ok = chebyshev_radius(stack_of([random_convex(rng, MAX_TRIPLE_EDGES + 1), square]))
    assert not ok[0]
    assert ok[1] and r[1] == pytest.approx(0.5, rel=1e-14)


def test_chebyshev_of_an_almost_flat_triangle():
    """A triangle whose apex is 1e-14 above its base: its two short edges' normals
    nearly coincide, the one triple barely solvable; decided only with the right
    radius (HiGHS)."""
    for h in (1e-6, 1e-10, 1e-14):
        tri = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, h]])
        S_ = stack_of([tri])
        r, ok = chebyshev_radius(S_)
        if ok[0]:
            expected = lp_chebyshev_radius(S_.normal[0], S_.offset[0], np.array([0.5, 0.0]), 1.0)
            assert r[0] == pytest.approx(expected, abs=1e-9 * h)
        else:
            assert h < 1e-12 and np.isnan(r[0])


def test_chebyshev_of_a_long_thin_sliver():
    """A 1e-9-wide strip across a unit box, cut at both ends by a slanted row:
    the disc's radius is half its width (HiGHS and the closed form agree)."""
    w = 1e-9
    rows = [(0.0, 1.0, 0.5 + w), (0.0, -1.0, -0.5), (S, S, S * 1.2)]
    out = clip_one(rows)[0]
    r, ok = chebyshev_radius(out)
    assert ok[0]
    m = out.count[0]
    ref = lp_chebyshev_radius(out.normal[0, :m], out.offset[0, :m], np.array([0.5, 0.5]), 1.0)
    assert r[0] == pytest.approx(w / 2, rel=1e-6)
    assert r[0] == pytest.approx(ref, abs=1e-15)


@pytest.mark.xfail(strict=True, reason=(
    "chebyshev_radius drops every triple of edge lines whose determinant is at most "
    "1e-12 in absolute value (det = twice the area of the triangle of the three unit "
    "normals), also when that triple is the LP optimum: a roof of two edges whose "
    "normals differ by 5e-13 rad loses the disc under its ridge, and the best "
    "remaining triple (at an end of the polygon) is worse by about (angle/2) x the "
    "polygon's half-length -- here 1.25e-7 on a radius of 0.5 -- while decided is True"))
def test_chebyshev_optimum_on_two_nearly_parallel_edges():
    """The box [-L, L] x [0, 2] under the roof y <= 1 -/+ eps x (two rows whose unit
    normals differ by 2 eps = 5e-13 rad): the largest disc sits under the ridge at
    x = 0, radius 1 / (1 + hypot(eps, 1)) (tangent to y = 0 and to both roof lines)."""
    L, eps = 1e6, 2.5e-13
    norm = math.hypot(eps, 1.0)
    rows = [(-eps / norm, 1 / norm, 1 / norm), (eps / norm, 1 / norm, 1 / norm)]
    out = clip_one(rows, (-L, 0.0), (L, 2.0))[0]
    assert out.count[0] == 5
    expected = 1.0 / (1.0 + norm)
    m = out.count[0]
    # HiGHS agrees with the closed form
    assert lp_chebyshev_radius(out.normal[0, :m], out.offset[0, :m]) == pytest.approx(
        expected, abs=1e-12)
    r, ok = chebyshev_radius(out)
    assert ok[0]
    assert r[0] == pytest.approx(expected, abs=1e-9)


# --------------------------------------------------------------------------- segments


def brute_segment(a: np.ndarray, b: np.ndarray) -> tuple[Fraction | None, Fraction | None, bool]:
    """{p : a_r p <= b_r} in rationals, by trying every candidate end b_r / a_r (zero
    rows cut nothing): its ends (None: unbounded; for an empty set the largest
    lower and the smallest upper bound) and whether it is empty."""
    rows = [(Fraction(float(x)), Fraction(float(y))) for x, y in zip(a, b, strict=True)
            if x != 0]
    lower = [y / x for x, y in rows if x < 0]
    upper = [y / x for x, y in rows if x > 0]
    feasible = [p for p in {y / x for x, y in rows} if all(x * p <= y for x, y in rows)]
    if lower and upper and not feasible:
        return max(lower), min(upper), True
    lo = min(feasible) if lower else None
    hi = max(feasible) if upper else None
    return lo, hi, False


def assert_segments(A: np.ndarray, b: np.ndarray) -> None:
    seg = cut_segments(A, b)
    for i in range(len(b)):
        lo, hi, empty = brute_segment(A[i, :, 0], b[i])
        # division is correctly rounded: the ends are the rationals rounded
        assert seg.lo[i] == (-math.inf if lo is None else float(lo))
        assert seg.hi[i] == (math.inf if hi is None else float(hi))
        if lo is None or hi is None:
            assert not seg.empty[i] and not seg.borderline[i] and seg.area[i] == math.inf
            continue
        gap = abs(hi - lo)
        s = 1 + max(abs(float(lo)), abs(float(hi)))
        if gap > 2 * ENDS_TOL * s:
            assert not seg.borderline[i]
        if gap < 0.5 * ENDS_TOL * s:
            assert seg.borderline[i]
        if not seg.borderline[i]:
            assert bool(seg.empty[i]) is empty
        expected_length = 0.0 if empty else float(hi - lo)
        assert seg.area[i] == pytest.approx(expected_length, rel=1e-15, abs=ENDS_TOL * s)


def test_cut_segments_random_rows():
    rng = np.random.default_rng(110)
    n, R = 300, 12
    A = rng.choice([-1.0, 0.0, 1.0], (n, R, 1), p=[0.4, 0.2, 0.4])
    A[: n // 3] *= rng.uniform(0.1, 10, (n // 3, R, 1))          # any nonzero size
    b = rng.normal(size=(n, R)) * 10 ** rng.uniform(-6, 8, (n, 1))
    b[rng.uniform(size=(n, R)) < 0.1] = 0.0
    assert_segments(A, b)


def test_cut_segments_crafted():
    inf = math.inf
    cases = [
        ([1, -1], [2.0, 1.0], (-1.0, 2.0)),                  # [-1, 2]
        ([1, -1], [1.0, -1.0], (1.0, 1.0)),                  # a point: borderline
        ([1, -1], [1.0, -1.0 - 1e-13], (1.0 + 1e-13, 1.0)),  # crossed by rounding size
        ([1, -1], [1.0, -3.0], (3.0, 1.0)),                  # clearly empty
        ([1, 1, 1], [5.0, 3.0, 4.0], (-inf, 3.0)),           # a ray
        ([-1, -1], [5.0, 3.0], (-3.0, inf)),
        ([0, 0], [1.0, -1.0], (-inf, inf)),                  # zero rows cut nothing
        ([0, 1, -1, 0], [-5.0, 1e8, 1e8, 1.0], (-1e8, 1e8)),
        ([1, -1], [1e8, -(1e8 - 1e-3)], (1e8 - 1e-3, 1e8)),  # narrow, far: not borderline
        ([1, -1], [1e8, -(1e8 - 1e-5)], (1e8 - 1e-5, 1e8)),  # narrower than 1e-12 relative
        ([1, -1, 1, -1], [1e-6, 0.0, 2e-6, -1e-7], (1e-7, 1e-6)),
    ]
    R = 4
    A, b = np.zeros((len(cases), R, 1)), np.ones((len(cases), R))
    for i, (a, c, _) in enumerate(cases):
        A[i, :len(a), 0], b[i, :len(c)] = a, c
    seg = cut_segments(A, b)
    for i, (_, _, (lo, hi)) in enumerate(cases):
        assert seg.lo[i] == pytest.approx(lo, rel=1e-15) and seg.hi[i] == pytest.approx(hi,
                                                                                    rel=1e-15)
    assert seg.borderline.tolist() == [False, True, True, False, False, False, False, False,
                                       False, True, False]
    assert seg.empty.tolist() == [False, False, True, True] + [False] * 7
    assert_segments(A, b)


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([-1.0, 0.0, 1.0, -2.5, 0.5]),
                          st.floats(-1e6, 1e6, allow_nan=False, allow_subnormal=False)),
                min_size=0, max_size=8))
def test_cut_segments_hypothesis(rows):
    R = max(len(rows), 1)
    A, b = np.zeros((1, R, 1)), np.ones((1, R))
    for r, (a, c) in enumerate(rows):
        A[0, r, 0], b[0, r] = a, c
    assert_segments(A, b)


def test_shapely_oracle_sanity():
    """The oracle itself on a known case: the unit square under x + y <= 1."""
    ref = shapely_clip(np.zeros(2), np.ones(2), np.array([[S, S]]), np.array([S]))
    assert ref.area == pytest.approx(0.5, rel=1e-15) and oracle_corners(ref, 1e-12) == 3
    assert shapely.is_valid(ref)
