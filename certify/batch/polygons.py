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

    Sutherland–Hodgman, one row of every design per step; a row that cuts no
    design is skipped.  The edge a cut makes lies on the cutting row.
    """
    V, count, normal, offset = poly.vertices, poly.count, poly.normal, poly.offset
    borderline = poly.borderline.copy()
    scale = 1.0 + np.abs(V).max(axis=(1, 2), initial=0.0)
    A, b = _cutting_rows(poly, A, b, scale)
    for r in range(A.shape[1]):
        a, c = A[:, r, :], b[:, r]
        K = V.shape[1]
        k = np.arange(K)[None, :]
        valid = k < count[:, None]
        excess = V[..., 0] * a[:, None, 0] + V[..., 1] * a[:, None, 1] - c[:, None]
        outside = valid & (excess > CUT_TOL * scale[:, None])
        cut = outside.any(axis=1)
        if not cut.any():
            continue
        # A row every vertex breaks empties the piece; by how much says whether clearly.
        emptied = cut & ~np.any(valid & ~outside, axis=1)
        if emptied.any():
            nearest = np.where(valid, excess, np.inf).min(axis=1)
            borderline |= emptied & (nearest <= EMPTY_TOL * scale)
        nxt = np.where(k + 1 < count[:, None], k + 1, 0)
        inside = valid & ~outside
        inside_next = np.take_along_axis(inside, nxt, axis=1)
        crossing = valid & (inside != inside_next)
        e_next = np.take_along_axis(excess, nxt, axis=1)
        V_next = np.take_along_axis(V, nxt[..., None], axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(crossing, excess / (excess - e_next), 0.0)
        point = V + t[..., None] * (V_next - V)
        # Slot 0: a kept vertex; slot 1: where its edge crosses the row.  The edge
        # leaving a crossing point runs along the row when the vertex was kept
        # (leaving the half-plane), along the old edge otherwise (entering it).
        keep = np.stack([inside, crossing], axis=2).reshape(len(V), 2 * K)
        new_V = np.stack([V, point], axis=2).reshape(len(V), 2 * K, 2)
        row_normal = np.broadcast_to(a[:, None, :], normal.shape)
        row_offset = np.broadcast_to(c[:, None], offset.shape)
        new_normal = np.stack([normal, np.where(inside[..., None], row_normal, normal)],
                              axis=2).reshape(len(V), 2 * K, 2)
        new_offset = np.stack([offset, np.where(inside, row_offset, offset)],
                              axis=2).reshape(len(V), 2 * K)
        order = np.argsort(~keep, axis=1, kind="stable")
        new_count = np.where(cut, keep.sum(axis=1), count)
        width = int(new_count.max(initial=0))
        order = order[:, :width]
        # designs this row does not cut keep their polygon as it was
        same = ~cut
        V = np.where(same[:, None, None], padded(V, width),
                     np.take_along_axis(new_V, order[..., None], axis=1))
        normal = np.where(same[:, None, None], padded(normal, width),
                          np.take_along_axis(new_normal, order[..., None], axis=1))
        offset = np.where(same[:, None], padded(offset, width),
                          np.take_along_axis(new_offset, order, axis=1))
        count = new_count
    return PolygonStack(V, count, normal, offset, borderline)


def _cutting_rows(poly: PolygonStack, A: np.ndarray, b: np.ndarray,
                  scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each design's rows that cut its polygon, deepest cut first, padded with rows
    that cut nothing (0 · p ≤ 1).  A row no vertex breaks cannot cut what is left
    of the polygon after other cuts either (it only shrinks), so dropping it
    changes nothing; the deepest cuts first leave the later ones less to do."""
    V, valid = poly.vertices, poly.valid
    excess = (V[:, None, :, 0] * A[:, :, None, 0] + V[:, None, :, 1] * A[:, :, None, 1]
              - b[:, :, None])                                                 # (n, R, K)
    depth = np.where(valid[:, None, :], excess, -np.inf).max(axis=2)
    cutting = depth > CUT_TOL * scale[:, None]
    # a row repeated (methods list repeated corners) cuts once: after the first, the
    # others cut nothing, so only the first of equal rows is kept
    order = np.argsort(np.where(cutting, -depth, np.inf), axis=1, kind="stable")
    A_sorted = np.take_along_axis(A, order[..., None], axis=1)
    b_sorted = np.take_along_axis(b, order, axis=1)
    repeat = np.zeros_like(cutting)
    repeat[:, 1:] = (np.all(A_sorted[:, 1:] == A_sorted[:, :-1], axis=2)
                     & (b_sorted[:, 1:] == b_sorted[:, :-1]))
    np.put_along_axis(cutting, order, np.take_along_axis(cutting, order, axis=1) & ~repeat,
                      axis=1)
    width = int(cutting.sum(axis=1).max(initial=0))
    order = np.argsort(np.where(cutting, -depth, np.inf), axis=1, kind="stable")[:, :width]
    keep = np.take_along_axis(cutting, order, axis=1)
    A_cut = np.where(keep[..., None], np.take_along_axis(A, order[..., None], axis=1), 0.0)
    b_cut = np.where(keep, np.take_along_axis(b, order, axis=1), 1.0)
    return A_cut, b_cut


def padded(a: np.ndarray, width: int) -> np.ndarray:
    """``a`` along axis 1 cut or padded (with its first entry) to ``width``: padding
    repeats a vertex, which adds nothing to a polygon."""
    K = a.shape[1]
    if K >= width:
        return a[:, :width]
    filler = np.repeat(a[:, :1], width - K, axis=1)
    return np.concatenate([a, filler], axis=1)


def hull_polygons(points: np.ndarray, valid: np.ndarray) -> PolygonStack:
    """The convex hull of each design's valid points, as a :class:`PolygonStack`
    whose edge lines come from consecutive hull vertices.

    Jarvis's march, every design at once: from the leftmost point, the next hull
    point is the one the boundary turns least to reach (counter-clockwise), the
    farthest among ties; points within rounding of the current one are passed over.
    """
    n, P, _ = points.shape
    scale = 1.0 + np.abs(np.where(valid[..., None], points, 0.0)).max(axis=(1, 2), initial=0.0)
    big = np.where(valid, points[..., 0], np.inf)
    tie = np.where(valid & (big == big.min(axis=1, keepdims=True)), points[..., 1], np.inf)
    rows = np.arange(n)
    current = points[rows, np.argmin(tie, axis=1)]
    start = current.copy()
    direction = np.tile(np.array([0.0, -1.0]), (n, 1))
    done = ~valid.any(axis=1)
    out = np.zeros((n, P + 1, 2))
    count = np.zeros(n, dtype=int)
    for _ in range(P + 1):
        out[rows, np.minimum(count, P), :] = np.where(done[:, None], out[rows, np.minimum(
            count, P), :], current)
        count = count + ~done
        w = points - current[:, None, :]
        dist = np.hypot(w[..., 0], w[..., 1])
        usable = valid & (dist > 1e-12 * scale[:, None])
        turn = np.mod(np.arctan2(direction[:, None, 0] * w[..., 1] - direction[:, None, 1]
                                 * w[..., 0], np.einsum("nd,npd->np", direction, w)),
                      2 * np.pi)
        turn = np.where(usable, turn, np.inf)
        least = turn.min(axis=1, keepdims=True)
        near = usable & (turn <= least + 1e-12)
        pick = np.argmax(np.where(near, dist, -1.0), axis=1)
        nxt = points[rows, pick]
        stuck = ~usable.any(axis=1)
        step = ~done & ~stuck
        direction = np.where(step[:, None], nxt - current, direction)
        current = np.where(step[:, None], nxt, current)
        done |= stuck | (step & (np.abs(current - start).max(axis=1) <= 1e-12 * scale))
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
    return PolygonStack(V, count, normal, offset, np.zeros(n, dtype=bool))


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
    valid = poly.valid & (np.abs(poly.normal).sum(axis=2) > 0)
    if K < 3 or K > MAX_TRIPLE_EDGES:
        return np.full(n, np.nan), np.zeros(n, dtype=bool)
    a = np.where(valid[..., None], poly.normal, 0.0)
    b = np.where(valid, poly.offset, 0.0)
    triples = np.array(list(itertools.combinations(range(K), 3)))            # (T, 3)
    usable = valid[:, triples].all(axis=2)                                    # (n, T)
    M = np.concatenate([a[:, triples], np.ones((n, len(triples), 3, 1))], axis=3)
    T = len(triples)
    solution, det = _solve3(M.reshape(-1, 3, 3), b[:, triples].reshape(-1, 3))
    solution, det = solution.reshape(n, T, 3), det.reshape(n, T)
    usable &= np.abs(det) > 1e-12
    c = np.where(usable[..., None], solution[..., :2], 0.0)                   # (n, T, 2)
    slack = b[:, None, :] - (c[..., None, 0] * a[:, None, :, 0] + c[..., None, 1]
                             * a[:, None, :, 1])                                # (n, T, K)
    actual = np.where(valid[:, None, :], slack, np.inf).min(axis=2)
    actual = np.where(usable, actual, -np.inf)
    radius = actual.max(axis=1)
    decided = usable.any(axis=1) & np.isfinite(radius)
    return np.where(decided, radius, np.nan), decided


def _solve3(M: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x with M x = v for a stack of 3×3 systems (Cramer's rule), and det M; x is
    not finite where det M = 0."""
    c0 = np.cross(M[:, 1], M[:, 2])
    c1 = np.cross(M[:, 2], M[:, 0])
    c2 = np.cross(M[:, 0], M[:, 1])
    det = np.einsum("nj,nj->n", M[:, 0], c0)
    adj = np.stack([c0, c1, c2], axis=2)          # columns: the inverse times det
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (adj @ v[..., None])[..., 0] / det[:, None]
    return x, det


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
