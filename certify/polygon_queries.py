"""Exact answers on one convex polygon {p : A p ≤ b}: the Chebyshev disc and the
nearest point, without an optimisation solver.

Both are questions a planar query asks once per piece (or once of a convex
union), on a polygon of a handful of edges, so enumerating the candidates the
optimum must be among costs microseconds where building a modelling problem
costs milliseconds.  :mod:`certify.queries.chebyshev` and
:mod:`certify.queries.project` keep the cvxpy formulations as the reference
the tests compare these with.
"""

from __future__ import annotations

import itertools

import numpy as np

from certify.polytope import Polytope

#: Triples of rows solved at once (bounds the memory of a polygon with many rows).
_CHUNK = 4096
#: Beyond this many rows the triples (O(n³)) cost more than a simplex solve.
MAX_ENUMERATED_ROWS = 40


def _chebyshev_highs(poly: Polytope) -> tuple[str, np.ndarray | None, float | None]:
    """The Chebyshev LP by scipy's HiGHS (dual simplex), for polygons of many rows."""
    from scipy.optimize import linprog

    n = len(poly.b)
    res = linprog([0.0, 0.0, -1.0], A_ub=np.column_stack([poly.A, np.ones(n)]), b_ub=poly.b,
                  bounds=[(None, None), (None, None), (0, None)], method="highs")
    if res.status == 2:
        return "infeasible", None, None
    if res.status == 3:
        return "unbounded", None, None
    if res.status != 0 or res.x is None or not np.all(np.isfinite(res.x)):
        return "error", None, None
    centre = np.asarray(res.x[:2], dtype=float)
    return "optimal", centre, float(np.min(poly.slack(centre)))


def chebyshev_disc(poly: Polytope) -> tuple[str, np.ndarray | None, float | None]:
    """The largest disc inside a bounded polygon, from the vertices of its LP.

    .. math::  \\max_{c, r} r \\quad \\text{s.t.}\\quad a_i · c + r ≤ b_i,\\; r ≥ 0

    (unit rows) is a linear program in three variables whose feasible set is
    bounded when the polygon is; an optimum lies at a vertex of it, where three
    rows hold with equality.  Every triple is solved (Cramer's rule, vectorised),
    the feasible solutions kept, the largest r taken.

    Returns
    -------
    (status, centre, radius)
        ``"optimal"`` with the centre and the radius it actually has (its
        smallest slack, not the solved r: sound); ``"infeasible"`` when no
        vertex is feasible (the polygon is empty); ``"unbounded"`` for an
        unbounded polygon, whose disc may grow without end.
    """
    if not poly.is_bounded:
        return "unbounded", None, None
    A, b = poly.A, poly.b
    n = len(b)
    if n > MAX_ENUMERATED_ROWS:
        return _chebyshev_highs(poly)
    best_r, best_c = -np.inf, None
    scale = 1.0 + float(np.abs(b).max(initial=0.0))
    triples = np.array(list(itertools.combinations(range(n), 3)), dtype=int).reshape(-1, 3)
    for start in range(0, len(triples), _CHUNK):
        t = triples[start:start + _CHUNK]
        M = np.concatenate([A[t], np.ones((len(t), 3, 1))], axis=2)      # (k, 3, 3)
        det = np.linalg.det(M)
        ok = np.abs(det) > 1e-12
        if not ok.any():
            continue
        sol = np.linalg.solve(M[ok], b[t[ok]][..., None])[..., 0]       # (k, 3): c, r
        c, r = sol[:, :2], sol[:, 2]
        feasible = (r >= -1e-12 * scale) & np.all(
            c @ A.T + r[:, None] <= b + 1e-9 * scale, axis=1)
        if feasible.any():
            # ranked by the radius each centre really has, not the solved r: on a
            # sliver thinner than the tolerance the two differ
            actual = np.where(feasible, np.min(b - c @ A.T, axis=1), -np.inf)
            k = int(np.argmax(actual))
            if actual[k] > best_r:
                best_r, best_c = float(actual[k]), c[k]
    if best_c is None:
        return "infeasible", None, None
    return "optimal", best_c, float(np.min(poly.slack(best_c)))


def nearest_point(poly: Polytope, point: np.ndarray) -> np.ndarray | None:
    """The point of a non-empty bounded polygon nearest to ``point`` (Euclidean).

    Inside, the point itself; outside, the nearest point of the boundary: of each
    edge [v_k, v_{k+1}] the clamped projection v_k + clip(t, 0, 1)(v_{k+1} − v_k),
    t = (p − v_k)·(v_{k+1} − v_k) / ‖v_{k+1} − v_k‖², the nearest of these kept.
    None for an empty polygon.
    """
    p = np.asarray(point, dtype=float).reshape(2)
    V = poly.vertices
    if len(V) == 0:
        return None
    if poly.contains(p[None])[0]:
        return p
    if len(V) == 1:
        return V[0].copy()
    edge = np.roll(V, -1, axis=0) - V
    length2 = np.einsum("ij,ij->i", edge, edge)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = np.clip(np.where(length2 > 0, ((p - V) * edge).sum(axis=1) / length2, 0.0), 0, 1)
    candidates = V + t[:, None] * edge
    # hypot, not a sum of squares: a request 1e155 m away is still a finite distance
    gap = candidates - p
    return candidates[int(np.argmin(np.hypot(gap[:, 0], gap[:, 1])))]
