"""Convex polygons of many designs at once: clipping, area, hull, Chebyshev disc.

The single-problem path (:mod:`certify.polytope`, :mod:`certify.polygon_queries`)
answers for one polygon at a time; here every array has a leading design axis, so
that a sweep's thousands of pieces cost a few dozen numpy calls.  A polygon is a
:class:`PolygonStack`: counter-clockwise vertices padded to a common length, the
count of each, and the line (unit normal, offset) of the edge leaving each vertex.

Nothing here decides a borderline case: each function also says, per design,
where its answer is not clearly the exact one (a piece emptied by a cut of
rounding size, a Chebyshev optimum whose certificate does not close), and the
caller answers those designs by the single-problem path.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np

#: A vertex whose excess over a row is at most this (relative to the coordinates)
#: counts as on it: a row through a vertex then cuts nothing off.
CUT_TOL = 1e-14
#: A piece emptied by a row that leaves its nearest vertex closer than this
#: (relative) is borderline: the single-problem path's tolerances decide it.
EMPTY_TOL = 1e-9
#: A segment whose ends are closer than this (relative) is borderline: empty or not
#: is the single path's exact comparison to make.
ENDS_TOL = 1e-12


@dataclass(frozen=True)
class PolygonStack:
    """One convex polygon per design.

    Attributes
    ----------
    vertices : ndarray (n, K, 2)
        Counter-clockwise; entries at or beyond ``count`` are padding.
    count : ndarray (n,) of int
        Vertices of each polygon (0: empty).
    normal, offset : ndarray (n, K, 2), (n, K)
        The edge from vertex k to vertex k + 1 lies on normal · p = offset, the
        polygon on the side normal · p ≤ offset.
    borderline : ndarray (n,) of bool
        Emptied by a cut of rounding size: not decided here.
    """

    vertices: np.ndarray
    count: np.ndarray
    normal: np.ndarray
    offset: np.ndarray
    borderline: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """(n, K): which entries are vertices."""
        return np.arange(self.vertices.shape[1])[None, :] < self.count[:, None]

    def next_index(self) -> np.ndarray:
        """(n, K): the index of each vertex's successor (cyclic within the count)."""
        k = np.arange(self.vertices.shape[1])[None, :]
        return np.where(k + 1 < self.count[:, None], k + 1, 0)

    @property
    def area(self) -> np.ndarray:
        """(n,): the shoelace area, about each polygon's first vertex; 0 when empty."""
        return shoelace(self.vertices, self.count)

    def subset(self, rows: np.ndarray) -> PolygonStack:
        """The polygons of the designs ``rows``, padded to their own widest."""
        count = self.count[rows]
        width = int(count.max(initial=0))
        return PolygonStack(self.vertices[rows, :width], count, self.normal[rows, :width],
                            self.offset[rows, :width], self.borderline[rows])


def joined(stacks: Sequence[PolygonStack]) -> PolygonStack:
    """The designs of every stack, one after another (padded to the widest)."""
    width = max(s.vertices.shape[1] for s in stacks)

    def join(name: str) -> np.ndarray:
        arrays = [getattr(s, name) for s in stacks]
        return np.concatenate([padded(a, width) if a.ndim > 1 else a for a in arrays])

    return PolygonStack(*(join(f.name) for f in fields(PolygonStack)))


def shoelace(vertices: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Areas of padded counter-clockwise polygons (n, K, 2) with ``count`` vertices."""
    if vertices.shape[1] == 0:
        return np.zeros(len(count))
    k = np.arange(vertices.shape[1])[None, :]
    valid = k < count[:, None]
    nxt = np.where(k + 1 < count[:, None], k + 1, 0)
    rel = vertices - vertices[:, :1, :]
    following = np.take_along_axis(rel, nxt[..., None], axis=1)
    cross = rel[..., 0] * following[..., 1] - rel[..., 1] * following[..., 0]
    area = 0.5 * np.abs(np.where(valid, cross, 0.0).sum(axis=1))
    return np.where(count >= 3, area, 0.0)


def rectangles(lo: np.ndarray, hi: np.ndarray) -> PolygonStack:
    """The boxes lo ≤ p ≤ hi (n, 2) as polygons, with their four edge lines."""
    n = len(lo)
    V = np.stack([np.column_stack([lo[:, 0], lo[:, 1]]), np.column_stack([hi[:, 0], lo[:, 1]]),
                  np.column_stack([hi[:, 0], hi[:, 1]]), np.column_stack([lo[:, 0], hi[:, 1]])],
                 axis=1)
    normal = np.broadcast_to(np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]),
                             (n, 4, 2)).copy()
    offset = np.column_stack([-lo[:, 1], hi[:, 0], hi[:, 1], -lo[:, 0]])
    return PolygonStack(V, np.full(n, 4), normal, offset, np.zeros(n, dtype=bool))


def clip(poly: PolygonStack, A: np.ndarray, b: np.ndarray) -> PolygonStack:
    """Each polygon cut by its rows A p ≤ b: (n, R, 2) unit rows, (n, R).

    Sutherland–Hodgman, one row of every design per step, the designs that row
    cuts only; a row that cuts no design is skipped.  The edge a cut makes lies on
    the cutting row.
    """
    count, borderline = poly.count.copy(), poly.borderline.copy()
    scale = 1.0 + np.abs(poly.vertices).max(axis=(1, 2), initial=0.0)
    A, b = _cutting_rows(poly, A, b, scale)
    V, normal, offset = poly.vertices.copy(), poly.normal.copy(), poly.offset.copy()
    width = V.shape[1]
    k = np.arange(width)[None, :]
    # the designs with an r-th cutting row (the others are padded with rows that
    # cut nothing)
    real = (A[..., 0] != 0) | (A[..., 1] != 0)
    for r in range(A.shape[1]):
        who = np.flatnonzero(real[:, r])
        a, c, Vw, n_w = A[who, r, :], b[who, r], V[who], count[who]
        excess = Vw[..., 0] * a[:, None, 0] + Vw[..., 1] * a[:, None, 1] - c[:, None]
        outside = (k < n_w[:, None]) & (excess > CUT_TOL * scale[who, None])
        hit = np.flatnonzero(outside.any(axis=1))
        if not len(hit):
            continue
        rows = who[hit]
        cut = _cut(Vw[hit], n_w[hit], normal[rows], offset[rows], a[hit], c[hit],
                   excess[hit], outside[hit])
        if cut[0].shape[1] > width:        # the polygons grow by a vertex at most
            width = cut[0].shape[1]
            V, normal, offset = (padded(a, width) for a in (V, normal, offset))
            k = np.arange(width)[None, :]
        V[rows], count[rows], normal[rows], offset[rows] = cut[:4]
        borderline[rows] |= cut[4] & (cut[5] <= EMPTY_TOL * scale[rows])
    used = int(count.max(initial=0))
    return PolygonStack(V[:, :used], count, normal[:, :used], offset[:, :used], borderline)


def _cut(V: np.ndarray, count: np.ndarray, normal: np.ndarray, offset: np.ndarray,
         a: np.ndarray, c: np.ndarray, excess: np.ndarray,
         outside: np.ndarray) -> tuple[np.ndarray, ...]:
    """One Sutherland–Hodgman step for polygons the row a · p ≤ c cuts (``outside``:
    their vertices beyond it, by ``excess``): the new vertices, count, edge lines
    (padded to the same width), whether the row emptied each polygon, and by how
    much its nearest vertex was beyond (a row every vertex breaks empties the
    piece; by how much says whether clearly)."""
    n, K = count.shape[0], V.shape[1]
    k = np.arange(K)[None, :]
    valid = k < count[:, None]
    emptied = ~np.any(valid & ~outside, axis=1)
    nearest = np.where(valid, excess, np.inf).min(axis=1)
    nxt = np.where(k + 1 < count[:, None], k + 1, 0)
    inside = valid & ~outside
    inside_next = np.take_along_axis(inside, nxt, axis=1)
    crossing = valid & (inside != inside_next)
    e_next = np.take_along_axis(excess, nxt, axis=1)
    V_next = np.take_along_axis(V, nxt[..., None], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(crossing, excess / (excess - e_next), 0.0)
    point = V + t[..., None] * (V_next - V)
    # Each vertex k gives its kept self, then where its edge crosses the row, in
    # that order.  The edge leaving a crossing point runs along the row when the
    # vertex was kept (leaving the half-plane), along the old edge otherwise
    # (entering it).
    before = np.cumsum(inside, axis=1) + np.cumsum(crossing, axis=1)  # through vertex k
    new_count = before[:, -1] if K else np.zeros(n, dtype=int)
    width = max(K, int(new_count.max(initial=0)))
    base = (np.arange(n) * width)[:, None]
    at_kept = (base + before - crossing - 1)[inside]
    at_cross = (base + before - 1)[crossing]
    new_V = np.zeros((n * width, 2))
    new_normal = np.zeros((n * width, 2))
    new_offset = np.zeros(n * width)
    new_V[at_kept], new_V[at_cross] = V[inside], point[crossing]
    new_normal[at_kept] = normal[inside]
    new_normal[at_cross] = np.where(inside[..., None], a[:, None, :], normal)[crossing]
    new_offset[at_kept] = offset[inside]
    new_offset[at_cross] = np.where(inside, c[:, None], offset)[crossing]
    return (new_V.reshape(n, width, 2), new_count, new_normal.reshape(n, width, 2),
            new_offset.reshape(n, width), emptied, nearest)


def _cutting_rows(poly: PolygonStack, A: np.ndarray, b: np.ndarray,
                  scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each design's rows that cut its polygon, deepest cut first, padded with rows
    that cut nothing (0 · p ≤ 1).  A row no vertex breaks cannot cut what is left
    of the polygon after other cuts either (it only shrinks), so dropping it
    changes nothing; the deepest cuts first leave the later ones less to do."""
    V, valid = poly.vertices, poly.valid
    A_x, A_y = A[..., 0], A[..., 1]
    depth = np.full(b.shape, -np.inf)
    every = bool(valid.all())
    # vertex by vertex (a reduction over a short last axis is slow in numpy), in
    # buffers (n, R) reused for every vertex
    excess, term = np.empty(b.shape), np.empty(b.shape)
    for k in range(V.shape[1]):
        np.multiply(A_x, V[:, k, None, 0], out=excess)
        np.multiply(A_y, V[:, k, None, 1], out=term)
        excess += term
        excess -= b
        if not every:
            excess[~valid[:, k]] = -np.inf
        np.maximum(depth, excess, out=depth)
    cutting = depth > CUT_TOL * scale[:, None]
    count = cutting.sum(axis=1)
    width = int(count.max(initial=0))
    # (a row repeated cuts nothing after its first cut: clip skips it there)
    order = np.argsort(np.where(cutting, -depth, np.inf), axis=1, kind="stable")[:, :width]
    keep = np.arange(width)[None, :] < count[:, None]
    A_cut = np.where(keep[..., None], np.take_along_axis(A, order[..., None], axis=1), 0.0)
    b_cut = np.where(keep, np.take_along_axis(b, order, axis=1), 1.0)
    return A_cut, b_cut


def padded(a: np.ndarray, width: int) -> np.ndarray:
    """``a`` along axis 1 cut or padded (with its first entry) to ``width``: padding
    repeats a vertex, which adds nothing to a polygon."""
    if a.shape[1] >= width:
        return a[:, :width]
    return widened(a, (width, *a.shape[2:]))


def widened(a: np.ndarray, shape: Sequence[int] | np.ndarray) -> np.ndarray:
    """``a`` with every axis after the first at least as long as ``shape`` says,
    padded by repeating its first entry along that axis (a repeated vertex, row or
    corner adds nothing), or with zeros along an empty one (polygons without
    vertices: any padding is beyond their count)."""
    for axis, size in enumerate(shape, start=1):
        short = int(size) - a.shape[axis]
        if short > 0:
            if a.shape[axis]:
                filler = np.repeat(np.take(a, [0], axis=axis), short, axis=axis)
            else:
                filler = np.zeros((*a.shape[:axis], short, *a.shape[axis + 1:]), dtype=a.dtype)
            a = np.concatenate([a, filler], axis=axis)
    return a


def hull_polygons(points: np.ndarray, valid: np.ndarray) -> PolygonStack:
    """The convex hull of each design's valid points, as a :class:`PolygonStack`
    whose edge lines come from consecutive hull vertices.

    Jarvis's march, every design at once: from the leftmost point, the next hull
    point is the one the boundary turns least to reach (counter-clockwise), the
    farthest among ties (the start, when tied, which closes the hull); points
    within rounding of the current one are passed over.  ``borderline`` marks a
    march that did not close within P + 1 steps.
    """
    n, P, _ = points.shape
    if P == 0:
        return PolygonStack(np.zeros((n, 0, 2)), np.zeros(n, dtype=int), np.zeros((n, 0, 2)),
                            np.zeros((n, 0)), np.zeros(n, dtype=bool))
    scale = 1.0 + np.abs(np.where(valid[..., None], points, 0.0)).max(axis=(1, 2), initial=0.0)
    big = np.where(valid, points[..., 0], np.inf)
    tie = np.where(valid & (big == big.min(axis=1, keepdims=True)), points[..., 1], np.inf)
    rows = np.arange(n)
    first = np.argmin(tie, axis=1)
    # the march works with the point axis first, (P, n): numpy's inner loops then run
    # over the designs and its reductions over the points
    xs, ys, usable_at = points[..., 0].T.copy(), points[..., 1].T.copy(), valid.T.copy()
    cx, cy = xs[first, rows], ys[first, rows]
    sx, sy = cx.copy(), cy.copy()
    dx, dy = np.zeros(n), np.full(n, -1.0)
    done = ~valid.any(axis=1)
    out = np.zeros((n, P + 1, 2))
    count = np.zeros(n, dtype=int)
    # distances in units of the scale: their squares neither overflow nor underflow
    per_scale = 1.0 / scale
    apart = 1e-12 * scale
    at_start = (np.maximum(np.abs(xs - sx), np.abs(ys - sy)) <= apart) & usable_at
    for _ in range(P + 1):
        slot = np.minimum(count, P)
        out[rows, slot, 0] = np.where(done, out[rows, slot, 0], cx)
        out[rows, slot, 1] = np.where(done, out[rows, slot, 1], cy)
        count = count + ~done
        wx, wy = xs - cx, ys - cy
        dist = np.sqrt((wx * per_scale) ** 2 + (wy * per_scale) ** 2)
        usable = usable_at & (dist > 1e-12)
        turn = np.arctan2(dx * wy - dy * wx, dx * wx + dy * wy)
        turn += (turn < 0) * (2 * np.pi)           # as np.mod(turn, 2π), cheaper
        turn = np.where(usable, turn, np.inf)
        near = usable & (turn <= turn.min(axis=0) + 1e-12)
        # the start among the tied points closes the hull: the farthest rule must not
        # pass it when it is within a tie of the line of its neighbours
        home = near & at_start
        pick = np.where(home.any(axis=0), np.argmax(home, axis=0),
                        np.argmax(np.where(near, dist, -1.0), axis=0))
        nx, ny = xs[pick, rows], ys[pick, rows]
        stuck = ~usable.any(axis=0)
        step = ~done & ~stuck
        dx, dy = np.where(step, nx - cx, dx), np.where(step, ny - cy, dy)
        cx, cy = np.where(step, nx, cx), np.where(step, ny, cy)
        done |= stuck | (step & (np.maximum(np.abs(cx - sx), np.abs(cy - sy)) <= apart))
        if done.all():
            break
    width = int(count.max(initial=0))
    V = out[:, :width]
    k = np.arange(width)[None, :]
    nxt = np.where(k + 1 < count[:, None], k + 1, 0)
    edge = np.take_along_axis(V, nxt[..., None], axis=1) - V
    length = np.hypot(edge[..., 0], edge[..., 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        normal = np.stack([edge[..., 1], -edge[..., 0]], axis=2) / length[..., None]
    normal = np.where((k < count[:, None])[..., None] & (length[..., None] > 0), normal, 0.0)
    offset = np.einsum("nkd,nkd->nk", normal, V)
    # a march that never came back to its start is no hull to decide from
    return PolygonStack(V, count, normal, offset, ~done)


#: Polygons with more edges than this are left to the single-problem path (the
#: triples grow as K³).
MAX_TRIPLE_EDGES = 24


def chebyshev_radius(poly: PolygonStack) -> tuple[np.ndarray, np.ndarray]:
    """The radius of each polygon's largest inscribed disc, and where it is decided.

    .. math::  r^* = \\max_{c, r}\\; r \\quad\\text{s.t.}\\quad a_k · c + r ≤ b_k

    over the edge lines (unit normals) is a linear program in three variables
    whose optimum lies where three of its rows hold with equality, as
    :func:`certify.polygon_queries.chebyshev_disc` solves it: every triple of
    edge lines solved (Cramer's rule), each solution's centre c ranked by the
    radius it really has, min_k (b_k − a_k · c), the largest kept.

    Returns
    -------
    (radius, decided) : ndarray (n,), ndarray (n,) of bool
        Not decided: fewer than three edges, none of whose triples is
        solvable, or more than :data:`MAX_TRIPLE_EDGES` edges.
    """
    n, K = poly.offset.shape
    if K > MAX_TRIPLE_EDGES:
        # only the polygons with too many edges are left undecided
        radius, decided = np.full(n, np.nan), np.zeros(n, dtype=bool)
        few = np.flatnonzero(poly.count <= MAX_TRIPLE_EDGES)
        if len(few):
            radius[few], decided[few] = chebyshev_radius(poly.subset(few))
        return radius, decided
    valid = poly.valid & (np.abs(poly.normal).sum(axis=2) > 0)
    if K < 3:
        return np.full(n, np.nan), np.zeros(n, dtype=bool)
    # edges and triples first, (K, n) and (T, n): numpy's inner loops over the designs
    valid = valid.T.copy()
    ax = np.where(valid, poly.normal[..., 0].T, 0.0)
    ay = np.where(valid, poly.normal[..., 1].T, 0.0)
    b = np.where(valid, poly.offset.T, 0.0)
    i, j, k = np.array(list(itertools.combinations(range(K), 3))).T          # (T,) each
    usable = valid[i] & valid[j] & valid[k]                                   # (T, n)
    # rows (a_x, a_y, 1) · (c_x, c_y, r) = b of the three lines, by Cramer's rule
    x1, x2, x3, y1, y2, y3 = ax[i], ax[j], ax[k], ay[i], ay[j], ay[k]
    b1, b2, b3 = b[i], b[j], b[k]
    dy23, dx23, db23 = y2 - y3, x2 - x3, b2 - b3
    det = x1 * dy23 - y1 * dx23 + (x2 * y3 - x3 * y2)
    usable &= np.abs(det) > 1e-12
    safe = np.where(usable, det, 1.0)
    cx = np.where(usable, (b1 * dy23 - y1 * db23 + (b2 * y3 - b3 * y2)) / safe, 0.0)
    cy = np.where(usable, (x1 * db23 - b1 * dx23 + (x2 * b3 - x3 * b2)) / safe, 0.0)
    # the radius each centre really has, edge by edge
    actual = np.full(cx.shape, np.inf)                                        # (T, n)
    for e in range(K):
        slack = b[e] - (cx * ax[e] + cy * ay[e])
        actual = np.minimum(actual, np.where(valid[e], slack, np.inf))
    actual = np.where(usable, actual, -np.inf)
    radius = actual.max(axis=0)
    decided = usable.any(axis=0) & np.isfinite(radius)
    return np.where(decided, radius, np.nan), decided


@dataclass(frozen=True)
class Segments:
    """One interval [lo, hi] per design: the piece of a one-axis motion on one side
    of the start (:class:`certify.sets.interval.Segment`); empty where lo > hi.

    Attributes
    ----------
    lo, hi : ndarray (n,)
    borderline : ndarray (n,) of bool
        Ends within rounding of each other: not decided here.
    """

    lo: np.ndarray
    hi: np.ndarray
    borderline: np.ndarray

    @property
    def empty(self) -> np.ndarray:
        # exact, as the single path: ends crossed by rounding hold no set-point
        return self.lo > self.hi

    @property
    def area(self) -> np.ndarray:
        """(n,): the length, 0 when empty."""
        return np.where(self.empty, 0.0, np.maximum(self.hi - self.lo, 0.0))


def cut_segments(A: np.ndarray, b: np.ndarray) -> Segments:
    """{p : a_r p ≤ b_r} of unit rows (n, R, 1), (n, R) (zero rows cut nothing): the
    largest b/a of the rows with a < 0 to the smallest with a > 0."""
    a = A[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = b / np.where(a == 0, 1.0, a)
    lo = np.where(a < 0, ratio, -np.inf).max(axis=1)
    hi = np.where(a > 0, ratio, np.inf).min(axis=1)
    scale = 1.0 + np.maximum(np.abs(np.where(np.isfinite(lo), lo, 0.0)),
                             np.abs(np.where(np.isfinite(hi), hi, 0.0)))
    return Segments(lo, hi, np.abs(hi - lo) <= ENDS_TOL * scale)
