"""Two-dimensional H-polytopes {p : A p ≤ b}: vertices, area, boundedness, pruning.

The certified region is a union of such polytopes.  Rows are normalised to unit
normals so that slacks are distances in metres; membership is exact
(:mod:`certify.tolerance`), the geometry relative to :data:`GEOMETRY_TOL`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from certify.errors import NumericalError
from certify.tolerance import CERTIFY_TOL, GEOMETRY_TOL

#: The excess (m) a certified condition may have (none): :mod:`certify.tolerance`.
FEASIBILITY_TOL = CERTIFY_TOL


def trivially_infeasible(A: np.ndarray, b: np.ndarray) -> bool:
    """Whether some row reads 0 ≤ b < 0 (its coefficients vanish): the set is empty
    whatever the point, and excesses over it are no distance."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    b = np.asarray(b, dtype=float).reshape(-1)
    with np.errstate(over="ignore", invalid="ignore"):
        norms = np.linalg.norm(A, axis=1)
    scale = max(float(np.nanmax(norms, initial=0.0)), float(np.nanmax(np.abs(b), initial=0.0)),
                1.0)
    return bool(np.any((norms <= 1e-14 * scale) & (b < 0)))


def normalise_rows(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scale each row a·p ≤ b to ‖a‖ = 1; rows with a = 0 are kept only if infeasible.

    Raises
    ------
    NumericalError
        When a coefficient is not finite (an overflow or a NaN upstream): such a
        row cannot be normalised, and dropping it would certify what it excludes.
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    b = np.asarray(b, dtype=float).reshape(-1)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
        raise NumericalError("a tension condition has a coefficient that is not finite "
                             "(overflow or NaN): nothing is certified from it")
    with np.errstate(over="ignore"):
        norms = np.linalg.norm(A, axis=1)
    if not np.all(np.isfinite(norms)):
        raise NumericalError("a tension condition's coefficients overflow when normalised: "
                             "nothing is certified from it")
    scale = max(float(norms.max(initial=0.0)), float(np.abs(b).max(initial=0.0)), 1.0)
    trivial = norms <= 1e-14 * scale
    if np.any(trivial & (b < 0)):
        # 0 ≤ b < 0: the whole polytope is empty; keep one contradictory pair.
        unit = np.eye(A.shape[1])[0]
        return np.array([unit, -unit]), np.array([-1.0, -1.0])
    keep = ~trivial
    return A[keep] / norms[keep, None], b[keep] / norms[keep]


@dataclass(frozen=True, eq=False)
class Polytope:
    """The polytope {p ∈ R² : A p ≤ b}, rows of unit norm.

    Build with :meth:`from_rows`, which normalises.
    """

    A: np.ndarray
    b: np.ndarray

    @classmethod
    def from_rows(cls, A: np.ndarray, b: np.ndarray) -> Polytope:
        return cls.of_unit_rows(*normalise_rows(A, b))

    @classmethod
    def hull_of(cls, points: np.ndarray) -> Polytope:
        """The convex hull of 2-D ``points`` (of positive area), its vertices the hull's
        corners (:func:`convex_hull`), its rows the edges' outward normals."""
        corners = convex_hull(np.asarray(points, dtype=float))
        edge = np.roll(corners, -1, axis=0) - corners
        normal = np.column_stack([edge[:, 1], -edge[:, 0]])     # outward: corners are CCW
        hull = cls.from_rows(normal, np.einsum("ij,ij->i", normal, corners))
        hull.__dict__["vertices"] = _frozen(_ccw(corners))
        return hull

    @classmethod
    def of_unit_rows(cls, A: np.ndarray, b: np.ndarray) -> Polytope:
        """From rows already scaled by :func:`normalise_rows` (finite, unit normals)."""
        A = np.array(A, dtype=float)
        b = np.array(b, dtype=float).reshape(-1)
        A.setflags(write=False)
        b.setflags(write=False)
        return cls(A, b)

    def slack(self, points: np.ndarray) -> np.ndarray:
        """b − A p for each point: (n, rows).  Negative entries are violations (m)."""
        return self.b - np.atleast_2d(points) @ self.A.T

    def contains(self, points: np.ndarray, tol: float = CERTIFY_TOL) -> np.ndarray:
        """Whether each point (n, 2) satisfies every row within ``tol``."""
        return np.all(self.slack(points) >= -tol, axis=1)

    @cached_property
    def is_bounded(self) -> bool:
        """Bounded iff the normals leave no angular gap of π or more.

        A direction d with A d ≤ 0 exists exactly when all normals fit in a closed
        half-circle, i.e. when some gap between consecutive normal angles is ≥ π.
        """
        if len(self.b) < 3:
            return False
        angles = np.sort(np.arctan2(self.A[:, 1], self.A[:, 0]))
        gaps = np.diff(np.concatenate([angles, angles[:1] + 2 * np.pi]))
        return bool(np.max(gaps) < np.pi - 1e-12)

    @cached_property
    def vertices(self) -> np.ndarray:
        """The vertices, counter-clockwise, as (v, 2); empty (0, 2) if the set is empty.

        A bounded set's vertices are the ends of its edges, each the exact
        intersection of two rows (:func:`_edge_vertices`: every row at once, no
        loop); an unbounded or degenerate one (a segment, a point) falls back to
        intersecting every pair of boundary lines and keeping the feasible points.
        """
        pts = _bounded_vertices(self.A, self.b) if self.is_bounded else None
        if pts is None:
            pts = _pairwise_vertices(self.A, self.b)
        if len(pts) == 0:
            return np.zeros((0, 2))
        out = _convex_ccw(_unique_points(pts))
        out.setflags(write=False)
        return out

    @cached_property
    def is_empty(self) -> bool:
        """No point satisfies every row (within the tolerance)."""
        if len(self.vertices):
            return False
        if self.is_bounded:
            return True
        # Unbounded sets can be non-empty without vertices (a strip, a half-plane).
        from scipy.optimize import linprog

        res = linprog(np.zeros(2), A_ub=self.A, b_ub=self.b + GEOMETRY_TOL,
                      bounds=[(None, None)] * 2, method="highs")
        return res.status == 2

    @cached_property
    def area(self) -> float:
        """Area (m²) of a bounded polytope; 0 for an empty or degenerate one."""
        if not self.is_bounded:
            raise ValueError("an unbounded polytope has no finite area")
        return shoelace(self.vertices)

    def pruned(self) -> Polytope:
        """The same set described by its edge-defining rows only.

        A row is kept when at least two distinct vertices lie on it; duplicate
        rows are kept once.  Empty or unbounded polytopes are returned unchanged.
        """
        if self.is_empty or not self.is_bounded:
            return self
        V = self.vertices
        tight = np.abs(self.slack(V)) <= 1e-9 * (1 + np.abs(V).max())
        counts = tight.sum(axis=0)
        keep = counts >= 2 if len(V) >= 3 else counts >= 1
        idx = np.flatnonzero(keep)
        # Drop repeated rows (same normal and offset).
        rows = np.column_stack([self.A[idx], self.b[idx]])
        idx = idx[_first_of_each(np.round(rows, 10))]
        pruned = Polytope.of_unit_rows(self.A[idx], self.b[idx])
        # The kept rows describe a superset; it is the same set exactly when the
        # superset's own vertices meet every row.  A row wrongly judged redundant
        # (vertices at an ill-conditioned corner) would otherwise enlarge the set.
        if not pruned.is_bounded:
            return self
        W = _consecutive_vertices(pruned.A, pruned.b)
        if W is None:
            W = pruned.vertices
        if len(W) == 0 or np.any(self.slack(W) < -1e-9 * (1 + np.abs(W).max())):
            return self
        # W lies in P ⊆ P(kept); the consecutive intersections of the kept rows all in
        # P(kept) are its vertices, so P(kept) = conv W ⊆ P: the same set, whose
        # vertices V are already known
        pruned.__dict__["vertices"] = V
        return pruned


def _consecutive_vertices(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """The intersections of consecutive rows in the angular order of their normals:
    the vertices of a bounded polygon every row of which is an edge (None when two
    consecutive normals are parallel or there are fewer than three rows)."""
    if len(b) < 3:
        return None
    order = np.argsort(np.arctan2(A[:, 1], A[:, 0]))
    i, j = order, np.roll(order, -1)
    det = A[i, 0] * A[j, 1] - A[i, 1] * A[j, 0]
    if np.any(np.abs(det) <= 1e-12):
        return None
    return np.column_stack([(b[i] * A[j, 1] - b[j] * A[i, 1]) / det,
                            (A[i, 0] * b[j] - A[j, 0] * b[i]) / det])


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _pairwise_vertices(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Feasible intersections of every pair of boundary lines."""
    i, j = np.triu_indices(len(b), k=1)
    det = A[i, 0] * A[j, 1] - A[i, 1] * A[j, 0]
    ok = np.abs(det) > 1e-12
    i, j, det = i[ok], j[ok], det[ok]
    x = (b[i] * A[j, 1] - b[j] * A[i, 1]) / det
    y = (A[i, 0] * b[j] - A[j, 0] * b[i]) / det
    pts = np.column_stack([x, y])
    keep = np.zeros(len(pts), dtype=bool)
    # The tolerance scales with each point's own size, not the largest point's.
    tol = 1e-9 * (1 + np.abs(pts).max(axis=1, initial=0.0))
    for start in range(0, len(pts), 4096):
        chunk = pts[start:start + 4096]
        keep[start:start + 4096] = np.all(chunk @ A.T - b <= tol[start:start + 4096, None],
                                          axis=1)
    return pts[keep]


#: Rows beyond which vertices are found on a subset first (:func:`_bounded_vertices`).
_SUBSET_FROM = 64


def _bounded_vertices(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """:func:`_edge_vertices` of a bounded polytope, most rows never looked at twice.

    The polytope P(S) of a subset S of the rows contains P; when every vertex of
    a bounded P(S) meets every row, P(S) ⊆ P, so the two are equal.  S starts as
    the tightest row in each of :data:`_SUBSET_FROM` directions of the normal and
    takes in the rows a vertex breaks until none does: two or three rounds of
    O(|S|²) instead of one of O(n²) (pieces have hundreds of rows, a few edges).
    """
    n = len(b)
    if n <= _SUBSET_FROM:
        return _edge_vertices(A, b)
    angle = np.arctan2(A[:, 1], A[:, 0])
    sector = np.floor((angle + np.pi) / (2 * np.pi) * _SUBSET_FROM).astype(int)
    order = np.lexsort((b, sector))
    first = np.ones(n, dtype=bool)
    first[1:] = sector[order][1:] != sector[order][:-1]
    chosen = np.zeros(n, dtype=bool)
    chosen[order[first]] = True
    while True:
        sub = Polytope(A[chosen], b[chosen])
        if not sub.is_bounded or chosen.all():
            return _edge_vertices(A, b)
        pts = _edge_vertices(sub.A, sub.b)
        if pts is None:
            return _edge_vertices(A, b)        # degenerate: decide on every row
        if len(pts) == 0:
            return pts                         # P ⊆ P(S) = ∅
        # Any excess at all, rounding included: a row left out may not cut even a
        # sliver off, or the pruned rows would miss it.
        broken = np.any(pts @ A.T - b > 0.0, axis=0) & ~chosen
        if not broken.any():
            return pts
        chosen |= broken


def _edge_vertices(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """The vertices of a bounded polytope as the ends of its edges (none when it is
    empty); None when it is degenerate (a segment or a point), where the pairwise
    intersection is kept.

    Row i's line is p = p_i + t u_i (p_i = b_i a_i, u_i = a_i rotated by 90°);
    every other row j bounds t by t (a_j · u_i) ≤ b_j − a_j · p_i, so the part of
    the line inside the polytope is the interval [t⁻_i, t⁺_i] of the tightest of
    these, all rows at once.  Row i is an edge when the interval has length; its
    ends are the intersections of line i with the two rows bounding it, solved
    exactly from that pair.  A point of some line's interval lies in the
    polytope, so when no line has one (beyond rounding) the polytope is empty.
    """
    n = len(b)
    U = np.column_stack([-A[:, 1], A[:, 0]])
    P = A * b[:, None]
    rate = U @ A.T                                   # [i, j] = a_j · u_i
    room = b[None, :] - P @ A.T                      # [i, j] = b_j − a_j · p_i
    scale = 1.0 + float(np.abs(b).max(initial=0.0))
    tol = 1e-12 * scale
    parallel = np.abs(rate) <= 1e-14
    np.fill_diagonal(parallel, True)
    np.fill_diagonal(room, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(parallel, np.nan, room / np.where(parallel, 1.0, rate))
    upper = np.where(~parallel & (rate > 0), t, np.inf)
    lower = np.where(~parallel & (rate < 0), t, -np.inf)
    hi_j, lo_j = np.argmin(upper, axis=1), np.argmax(lower, axis=1)
    rows = np.arange(n)
    t_hi, t_lo = upper[rows, hi_j], lower[rows, lo_j]
    # a parallel row that the whole line breaks leaves no edge on it
    blocked = np.any(parallel & (room < -tol), axis=1)
    length = np.where(blocked, -np.inf, t_hi - t_lo)
    if np.all(length < -tol):
        return np.zeros((0, 2))
    edge = (length > tol) & np.isfinite(t_hi) & np.isfinite(t_lo)
    if edge.sum() < 3:
        return None
    i = np.concatenate([rows[edge], rows[edge]])
    j = np.concatenate([hi_j[edge], lo_j[edge]])
    det = A[i, 0] * A[j, 1] - A[i, 1] * A[j, 0]
    pts = np.column_stack([(b[i] * A[j, 1] - b[j] * A[i, 1]) / det,
                           (A[i, 0] * b[j] - A[j, 0] * b[i]) / det])
    if shoelace(_ccw(pts)) <= 1e-18:
        return None
    # Two rows at a tiny angle through one vertex make t = room / rate ill-conditioned
    # (rounding in room over a rate near 1e-14): a wrong end then shows as a point
    # outside some row, and the pairwise intersection, which tests every candidate
    # against every row, decides instead.
    if np.any(pts @ A.T - b > 1e-9 * (1 + np.abs(pts).max(axis=1))[:, None]):
        return None
    return pts


def _convex_ccw(pts: np.ndarray) -> np.ndarray:
    """The points in counter-clockwise order; of a set with area, only those on its
    convex hull, so that candidates a rounding error apart (near-parallel rows, the
    pairwise fallback) cannot fold the polygon."""
    ordered = _ccw(pts)
    if len(pts) < 4 or shoelace(ordered) <= 1e-18:
        return ordered
    return _ccw(convex_hull(pts))


def convex_hull(points: np.ndarray) -> np.ndarray:
    """The vertices of the convex hull of 2-D ``points`` (of positive area),
    counter-clockwise, collinear points left out (Andrew's monotone chain)."""
    order = np.lexsort((points[:, 1], points[:, 0]))
    P = [tuple(p) for p in points[order]]

    def turn(o: tuple[float, ...], a: tuple[float, ...], c: tuple[float, ...]) -> float:
        return (a[0] - o[0]) * (c[1] - o[1]) - (a[1] - o[1]) * (c[0] - o[0])

    lower: list[tuple[float, ...]] = []
    for p in P:
        while len(lower) >= 2 and turn(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, ...]] = []
    for p in reversed(P):
        while len(upper) >= 2 and turn(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _ccw(pts: np.ndarray) -> np.ndarray:
    centre = pts.mean(axis=0)
    return pts[np.argsort(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))]


def _unique_points(pts: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    scale = tol * (1 + np.abs(pts).max())
    return pts[_first_of_each(np.round(pts / scale).astype(np.int64))]


def _first_of_each(keys: np.ndarray) -> np.ndarray:
    """The index of the first occurrence of each distinct row of ``keys`` (n, k), in
    order (``np.unique(axis=0, return_index=True)``'s, sorted, without its
    structured-array detour)."""
    if len(keys) == 0:
        return np.zeros(0, dtype=int)
    order = np.lexsort(keys.T[::-1])
    ordered = keys[order]
    new = np.ones(len(keys), dtype=bool)
    new[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    # the first of each run of equal keys in the stable sort is its first occurrence
    return np.sort(order[new])


def shoelace(vertices: np.ndarray) -> float:
    """Area of the polygon with ordered ``vertices`` (m²)."""
    if len(vertices) < 3:
        return 0.0
    # about the first vertex: coordinates of 1e5 m would otherwise cancel digits away
    x, y = vertices[:, 0] - vertices[0, 0], vertices[:, 1] - vertices[0, 1]
    # Σ x_i y_{i+1} − y_i x_{i+1}, cyclic; the term through the first vertex is zero
    return float(0.5 * abs(np.dot(x[:-1], y[1:]) - np.dot(y[:-1], x[1:])))
