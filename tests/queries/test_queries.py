"""Tests of the certified region and the queries, ``certify.region`` and ``certify.queries``.

Nothing here compares the package with itself.  The reference values come from

- the seed paper's printed inequalities, Eqs. 36-41 (misprint 3 corrected in the
  derivation; the final inequalities are used as printed), for the first quadrant;
- an oracle written here from the reference page: N_i = z n_i.e + g (n_i.(x, y) + a)
  minimised over each bound method's state box coordinate by coordinate, and the
  pieces it defines built with shapely by clipping a large box with half-planes;
- scipy.optimize.linprog / SLSQP, brute-force grids and random sampling, shapely
  distances and coverage, and ``certify.robot.tensions_closed_form`` (itself tested
  against a 6x6 statics solve in ``test_robot.py``).
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import shapely
import shapely.ops
from factories import BASE_HALF_EDGE, ETA, GRAVITY, MASS, START_DEPTH, shipped, slow_after
from paper_equations import printed_rows
from scipy.optimize import linprog, minimize
from shapely.geometry import Polygon as ShapelyPolygon

from certify.problem import Problem, load_problem, problem_from_dict
from certify.queries import (
    chebyshev,
    contains,
    largest_box,
    margin,
    max_disturbance,
    max_eta,
    project,
    region_summary,
)
from certify.queries.tension import interval_margins
from certify.robot import tensions_closed_form
from certify.shapes import Box, Polygon
from certify.vocabulary import Status
from certify.workspace import certified_set as certified_region

S3 = np.sqrt(3.0)
ROOT = Path(__file__).resolve().parents[2]
QUADS = ((1, 1), (-1, 1), (-1, -1), (1, -1))
METHODS = ("paper", "tight")
#: n_i of the reference page: N_i = z n_i.e + (n_i.(x, y) + a) G.
NORMALS = np.array([[S3, -1], [0, -2], [0, 2], [S3, 1], [-S3, -1], [-S3, 1]])


# --------------------------------------------------------------------------- problems


def perturbed(mass, a, b, lam, eta, force, start) -> dict:
    return {"name": "perturbed", "source": "test_queries",
            "robot": {"mass": mass, "inertia": [0.58, 0.58, 1.16], "base_half_edge": a,
                      "platform_half_edge": b},
            "controller": {"lambda": [*lam, 0.1, 0.1, 0.1, 0.1],
                           "eta": [*eta, 0.1, 0.1, 0.1, 0.1]},
            "disturbance": {"force": [*force, 0.0]},
            "motion": {"kind": "xy", "start": list(start)}}


#: Off-centre starts and unequal axes: unions that are neither symmetric nor convex.
DOCS = {
    "P1": perturbed(17.43, 0.542, 0.198, (0.56, 0.29), (0.10, 0.33), (2.7, 2.0),
                    (-0.047, 0.009, 1.18)),
    "P2": perturbed(12.54, 0.447, 0.090, (0.35, 0.51), (0.13, 0.33), (3.5, 0.5),
                    (0.063, -0.011, 0.78)),
    "P3": perturbed(10.84, 0.514, 0.189, (0.57, 0.24), (0.37, 0.13), (0.1, 0.8),
                    (0.032, -0.026, 0.62)),
    # One lambda and eta on both axes, as Eqs. 36-41 assume; Fx = Fy.
    "S1": perturbed(6.87, 0.559, 0.187, (0.12, 0.12), (0.21, 0.21), (3.0, 3.0),
                    (-0.076, 0.049, 0.83)),
    "S2": perturbed(9.04, 0.460, 0.111, (0.17, 0.17), (0.15, 0.15), (2.0, 2.0),
                    (0.077, 0.071, 1.01)),
}
TABLE1 = ("F0", "F3")
SCALAR = ("F0", "F3", "S1", "S2")          # one lambda, one eta: Eqs. 36-41 apply
ALL = (*TABLE1, *DOCS)
NONCONVEX = tuple(DOCS)


@cache
def problem(key: str) -> Problem:
    if key in TABLE1:
        return load_problem(ROOT / "problems" / f"acc2004-table1-xy-{key}.toml")
    return problem_from_dict(DOCS[key], where=f"<{key}>")


@cache
def region(key: str, method: str):
    return certified_region(problem(key), method)


def params(pr: Problem) -> dict:
    return {"m": pr.robot.mass, "a": pr.robot.base_half_edge, "g": pr.robot.gravity,
            "z": pr.motion.start[2], "p0": np.array(pr.motion.start[:2]),
            "lam": np.array(pr.controller.surface_slope[:2]),
            "eta": np.array(pr.controller.reaching_rate[:2]),
            "F": np.array(pr.disturbance.force[:2])}


# --------------------------------------------------------------------------- the oracle


def state_box(P: dict, method: str, pd: np.ndarray,
              quadrant=None) -> tuple[np.ndarray, np.ndarray]:
    """Per set-point (n, 2): the (x, y) and (e_x, e_y) intervals, shape (n, 2, 2) each
    ([..., axis, lo/hi]).  paper: x in [x0, xd], xdd in [lam^2 (x0 - xd), 2F/m + eta],
    d in [-F, F], e = xdd - d/m; tight: sigma e in [-lam^2 |D| - F/m, F/m + eta].
    sigma is the quadrant of motion, by default the set-point's own (+1 on an axis)."""
    pd = np.atleast_2d(pd)
    p0, f = P["p0"], P["F"] / P["m"]
    D = np.abs(pd - p0)
    sigma = (np.where(pd >= p0, 1.0, -1.0) if quadrant is None
             else np.broadcast_to(np.array(quadrant, float), pd.shape))
    lo = -P["lam"] ** 2 * D - f
    hi = (3 * f if method == "paper" else f) + P["eta"]
    e_lo = np.where(sigma > 0, lo, -hi)
    e_hi = np.where(sigma > 0, hi, -lo)
    pos = np.stack([np.minimum(pd, p0), np.maximum(pd, p0)], axis=-1)
    return pos, np.stack([e_lo, e_hi], axis=-1)


def n_min(P: dict, method: str, pd: np.ndarray, quadrant=None) -> np.ndarray:
    """min over the method's state box of N_i (G = g), per set-point: (n, 6)."""
    pos, e = state_box(P, method, pd, quadrant)
    out = np.full((len(pos), 6), P["a"] * P["g"])
    for j in range(2):
        for coef, rng in ((P["g"] * NORMALS[:, j], pos[:, j]), (P["z"] * NORMALS[:, j], e[:, j])):
            out += np.minimum(coef[None] * rng[:, :1], coef[None] * rng[:, 1:])
    return out


def oracle_rows(P: dict, method: str, q) -> tuple[np.ndarray, np.ndarray]:
    """Rows A p <= b of quadrant q's piece: the quadrant and N_i,min(p) >= 0, which is
    affine in p inside a quadrant (its coefficients read off at p0 and p0 + q_j e_j)."""
    p0 = P["p0"]
    base = n_min(P, method, p0, q)[0]
    J = np.zeros((6, 2))
    for j in range(2):
        step = np.zeros(2)
        step[j] = q[j]
        J[:, j] = (n_min(P, method, p0 + step, q)[0] - base) / q[j]
    Aq = -np.diag(np.array(q, float))
    return np.vstack([Aq, -J]), np.concatenate([Aq @ p0, base - J @ p0])


def clip(A: np.ndarray, b: np.ndarray, centre: np.ndarray, half: float = 5.0):
    """{p : A p <= b} inside the square of half-side ``half`` about ``centre`` (shapely)."""
    shape = shapely.box(*(centre - half), *(centre + half))
    far = 20 * half
    for a_, b_ in zip(A, b, strict=True):
        n = np.linalg.norm(a_)
        if n == 0:
            if b_ < 0:
                return ShapelyPolygon()
            continue
        u, off = a_ / n, b_ / n - (a_ / n) @ centre     # u.(p - centre) <= off
        if off >= 2 * half:
            continue
        if off <= -2 * half:
            return ShapelyPolygon()
        t = np.array([-u[1], u[0]])
        foot = centre + u * off
        shape = shape.intersection(ShapelyPolygon(
            [foot + t * far, foot + t * far - u * far, foot - t * far - u * far, foot - t * far]))
    return shape


@cache
def oracle(key: str, method: str):
    """(rows per quadrant, polygon per quadrant, union) of the oracle."""
    P = params(problem(key))
    rows = {q: oracle_rows(P, method, q) for q in QUADS}
    polys = {q: clip(*rows[q], P["p0"]) for q in QUADS}
    union = shapely.union_all([p for p in polys.values() if p.area > 0])
    return rows, polys, union


def clearance(key: str, method: str) -> float:
    """Distance from the start to the oracle union's boundary."""
    start = shapely.Point(*params(problem(key))["p0"])
    return float(oracle(key, method)[2].boundary.distance(start))


def oracle_box_inside(rows: dict, p0: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                      tol: float = 1e-9) -> np.ndarray:
    """Whether each box [lo, hi] (n, 2) lies in the oracle union: each closed-quadrant
    part with positive area must have its four corners in that quadrant's piece."""
    lo, hi = np.atleast_2d(lo), np.atleast_2d(hi)
    ok = np.all(hi > lo, axis=1)
    for q in QUADS:
        s = np.array(q)
        plo = np.where(s > 0, np.maximum(lo, p0), lo)
        phi = np.where(s > 0, hi, np.minimum(hi, p0))
        meets = np.all(phi > plo, axis=1)
        A, b = rows[q]
        A = A / np.linalg.norm(A, axis=1, keepdims=True)
        b = b / np.linalg.norm(rows[q][0], axis=1)
        corners = np.stack([plo, np.column_stack([plo[:, 0], phi[:, 1]]),
                            np.column_stack([phi[:, 0], plo[:, 1]]), phi], axis=1)
        inside = np.all(np.einsum("nck,rk->ncr", corners, A) <= b + tol, axis=(1, 2))
        ok &= ~meets | inside
    return ok


def oracle_task_certified(P: dict, method: str, task) -> bool:
    """Oracle containment: N_i,min >= 0 at every vertex of task cut by the quadrants."""
    shape = task.to_shapely()
    p0 = P["p0"]
    for q in QUADS:
        s = np.array(q, float)
        corner = p0 + 10 * s
        part = shape.intersection(shapely.box(*np.minimum(p0, corner), *np.maximum(p0, corner)))
        if part.area <= 0:
            continue
        A, b = oracle_rows(P, method, q)
        geoms = getattr(part, "geoms", [part])
        V = np.vstack([np.asarray(g.exterior.coords) for g in geoms
                       if isinstance(g, ShapelyPolygon) and g.area > 0])
        if np.any(V @ A.T - b > 1e-9 * np.linalg.norm(A, axis=1)):
            return False
    return True


# --------------------------------------------------------------------------- the paper's Eqs. 36-41


def printed_args(pr: Problem, method: str = "paper", eta: float | None = None,
                 force: tuple[float, float] | None = None) -> dict:
    """Arguments of :func:`printed_rows` for a problem with one lambda and one eta.

    The tight method bounds e above by F/m + eta where the paper has 3F/m + eta and
    keeps the paper's lower bound, so for Fx = Fy = F it is the paper's Eqs. 36-41 with
    eta replaced by eta - 2F/m.
    """
    c = pr.controller
    assert c.surface_slope[0] == c.surface_slope[1] and c.reaching_rate[0] == c.reaching_rate[1]
    Fx, Fy = force if force is not None else pr.disturbance.force[:2]
    e = c.reaching_rate[0] if eta is None else eta
    if method == "tight":
        assert Fx == Fy
        e = e - 2 * Fx / pr.robot.mass
    return {"m": pr.robot.mass, "a": pr.robot.base_half_edge, "g": pr.robot.gravity,
            "z": pr.motion.start[2], "lam": c.surface_slope[0], "eta": e, "Fx": Fx, "Fy": Fy,
            "x0": pr.motion.start[0], "y0": pr.motion.start[1]}


# --------------------------------------------------------------------------- helpers


def polygon_of(vertices) -> ShapelyPolygon:
    return ShapelyPolygon(np.asarray(vertices, float))


def assert_same_polygon(got, expected, tol: float = 1e-9) -> None:
    assert got.symmetric_difference(expected).area <= tol * max(expected.area, 1e-12) + 1e-15
    assert got.hausdorff_distance(expected) <= tol


def hull_rows(shape) -> tuple[np.ndarray, np.ndarray]:
    """Half-planes (outward normals) of the convex hull of a shapely geometry."""
    hull = shapely.geometry.polygon.orient(shape.convex_hull, sign=1.0)
    V = np.asarray(hull.exterior.coords)[:-1]
    E = np.roll(V, -1, axis=0) - V
    A = np.column_stack([E[:, 1], -E[:, 0]])
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    return A, np.einsum("ij,ij->i", A, V)


def chebyshev_lp(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float]:
    """max r s.t. a_i.c + |a_i| r <= b_i by scipy.optimize.linprog."""
    norms = np.linalg.norm(A, axis=1)
    res = linprog([0, 0, -1], A_ub=np.column_stack([A, norms]), b_ub=b,
                  bounds=[(None, None), (None, None), (0, None)], method="highs")
    assert res.status == 0
    return res.x[:2], float(res.x[2])


def disc_inside(shape, centre, radius) -> bool:
    disc = shapely.Point(*centre).buffer(radius * (1 - 1e-9), quad_segs=64)
    return bool(shape.buffer(1e-9).covers(disc)
                and shape.boundary.distance(shapely.Point(*centre)) >= radius - 1e-8)


CASES = [(k, m) for k in ALL for m in METHODS]
ids = [f"{k}-{m}" for k, m in CASES]

# --------------------------------------------------------------------------- region


@pytest.mark.parametrize("key", SCALAR)
@pytest.mark.parametrize("method", METHODS)
def test_first_quadrant_piece_is_eqs_36_to_41(key, method):
    pr = problem(key)
    A, b = printed_rows(**printed_args(pr, method))
    expected = clip(A, b, params(pr)["p0"])
    piece = region(key, method).pieces[0]
    assert piece.quadrant == (1, 1)
    assert expected.area > 0
    assert_same_polygon(polygon_of(piece.vertices), expected)
    assert piece.area == pytest.approx(expected.area, rel=1e-9)


def test_table1_first_quadrant_vertices_by_hand():
    """F3, paper: the piece is bounded by Eq. 37 (y), Eq. 40 (x + y/sqrt3) and the axes."""
    m, a, g, z, eta, F = MASS, BASE_HALF_EDGE, GRAVITY, START_DEPTH, ETA, 3.0
    y37 = -3 * z * F / (m * g) - z * eta / g + a / 2
    c40 = -(S3 + 1) / g * z * eta - 3 * z / (m * g) * (S3 * F + F) + a   # y <= -sqrt3 x + c40
    expected = np.array([[0, 0], [c40 / S3, 0], [(c40 - y37) / S3, y37], [0, y37]])
    piece = region("F3", "paper").pieces[0]
    assert_same_polygon(polygon_of(piece.vertices), polygon_of(expected), tol=1e-12)


@pytest.mark.parametrize(("key", "method"), CASES, ids=ids)
def test_pieces_match_the_oracle(key, method):
    reg = region(key, method)
    _, polys, union = oracle(key, method)
    for piece in reg.pieces:
        expected = polys[piece.quadrant]
        assert expected.area > 0
        assert not piece.is_empty
        assert_same_polygon(polygon_of(piece.vertices), expected)
    assert reg.status is Status.CERTIFIED
    assert reg.area == pytest.approx(union.area, rel=1e-9)
    assert reg.is_convex == (union.convex_hull.area - union.area <= 1e-9 * union.area)


def test_perturbed_unions_are_not_symmetric_nor_convex():
    """The perturbed problems do exercise the non-convex paths (oracle geometry)."""
    for key in NONCONVEX:
        for method in METHODS:
            _, polys, union = oracle(key, method)
            assert union.convex_hull.area - union.area > 1e-5
            areas = [polys[q].area for q in QUADS]
            assert max(areas) - min(areas) > 1e-4


@pytest.mark.parametrize(("key", "method"), CASES, ids=ids)
def test_reported_rows_rebuild_the_reported_pieces(key, method):
    """Each piece's A, b, clipped with shapely, is the polygon of its vertices and area."""
    d = region_summary(region(key, method)).to_dict()
    p0 = params(problem(key))["p0"]
    assert d["status"] == "certified"
    total = 0.0
    for piece, q in zip(d["pieces"], QUADS, strict=True):
        assert piece["quadrant"] == list(q)
        A, b = np.array(piece["A"]), np.array(piece["b"])
        rebuilt = clip(A, b, p0)
        assert_same_polygon(polygon_of(piece["vertices"]), rebuilt)
        assert piece["area"] == pytest.approx(rebuilt.area, rel=1e-9)
        V = np.array(piece["vertices"])
        assert np.all(np.array(q) * (V - p0) >= -1e-12)   # inside its quadrant
        total += rebuilt.area
    assert d["area"] == pytest.approx(total, rel=1e-9)
    assert d["area"] == pytest.approx(oracle(key, method)[2].area, rel=1e-9)


@pytest.mark.parametrize(("key", "method"), CASES, ids=ids)
def test_contains_points_matches_the_oracle(key, method):
    P = params(problem(key))
    _, _, union = oracle(key, method)
    xmin, ymin, xmax, ymax = union.bounds
    pts = np.random.default_rng(3).uniform([xmin - 0.05, ymin - 0.05],
                                           [xmax + 0.05, ymax + 0.05], (3000, 2))
    truth = np.all(n_min(P, method, pts) >= 0, axis=1)
    far = shapely.distance(union.boundary, shapely.points(pts)) > 1e-7
    got = region(key, method).contains_points(pts)
    np.testing.assert_array_equal(got[far], truth[far])
    assert truth.sum() > 300 and (~truth).sum() > 300


def test_tight_certifies_more_than_paper_under_disturbance():
    for key in ("F3", *DOCS):
        paper, tight = oracle(key, "paper")[2], oracle(key, "tight")[2]
        assert tight.buffer(1e-9).covers(paper)
        assert region(key, "tight").area > region(key, "paper").area
        assert region(key, "tight").area == pytest.approx(tight.area, rel=1e-9)


@pytest.mark.parametrize("lam", [0.01, 1e-3, 1e-4])
def test_small_lambda_region_matches_the_oracle(lam):
    """Regression: with a small lambda nearly parallel tension rows meet far away; the
    vertex enumeration once kept infeasible intersections (area 3 m^2 for 0.05)."""
    doc = json.loads(json.dumps(DOCS["S2"]))
    doc["controller"]["lambda"] = lam
    pr = problem_from_dict(doc)
    P = params(pr)
    for method in METHODS:
        reg = certified_region(pr, method)
        polys = {q: clip(*oracle_rows(P, method, q), P["p0"]) for q in QUADS}
        union = shapely.union_all(list(polys.values()))
        assert union.area > 0
        assert reg.area == pytest.approx(union.area, rel=1e-6)
        for piece in reg.pieces:
            assert_same_polygon(polygon_of(piece.vertices), polys[piece.quadrant], tol=1e-7)


def test_an_empty_piece_has_zero_area():
    # Start near the hexagon's edge with a strong x disturbance: one quadrant is empty.
    doc = perturbed(10.71, 0.657, 0.1, (0.632, 0.632), (0.472, 0.472), (3.967, 2.895),
                    (0.0618, -0.0694, 1.569))
    pr = problem_from_dict(doc)
    P = params(pr)
    reg = certified_region(pr, "paper")
    assert clip(*oracle_rows(P, "paper", (1, 1)), P["p0"]).area == 0
    assert reg.pieces[0].is_empty and reg.status is Status.CERTIFIED
    assert reg.pieces[0].area == 0.0


# --------------------------------------------------------------------------- chebyshev


@pytest.mark.parametrize("key", TABLE1)
@pytest.mark.parametrize("method", METHODS)
def test_chebyshev_of_a_convex_union_is_the_lp_on_its_hull(key, method):
    _, _, union = oracle(key, method)
    assert union.convex_hull.area - union.area <= 1e-9 * union.area
    centre, radius = chebyshev_lp(*hull_rows(union))
    ans = chebyshev(region(key, method))
    assert ans.status is Status.CERTIFIED
    assert ans.radius == pytest.approx(radius, abs=1e-7)
    assert disc_inside(union, ans.center, ans.radius)
    assert disc_inside(union, centre, radius)
    assert ans.check()


@pytest.mark.parametrize("key", NONCONVEX)
@pytest.mark.parametrize("method", METHODS)
def test_chebyshev_of_a_nonconvex_union_is_a_certified_disc(key, method):
    rows, _, union = oracle(key, method)
    best = max(chebyshev_lp(*rows[q])[1] for q in QUADS)
    ans = chebyshev(region(key, method))
    assert ans.status is Status.CERTIFIED
    assert disc_inside(union, ans.center, ans.radius)
    # At least the best single piece's disc (what the package promises) ...
    assert ans.radius >= best - 1e-7
    # ... and no more than the union's own largest disc (grid upper bound).
    xmin, ymin, xmax, ymax = union.bounds
    h = 2e-3
    g = np.stack(np.meshgrid(np.arange(xmin, xmax, h), np.arange(ymin, ymax, h)), -1)
    g = g.reshape(-1, 2)
    g = g[shapely.contains_xy(union, g[:, 0], g[:, 1])]
    upper = shapely.distance(union.boundary, shapely.points(g)).max() + h
    assert ans.radius <= upper
    assert ans.check()


# --------------------------------------------------------------------------- box


def brute_force_box(rows: dict, p0: np.ndarray, bounds, n: int = 24):
    """Largest box over a grid of corners, then a pattern search: a feasible box, so a
    lower bound on the optimum."""
    xmin, ymin, xmax, ymax = bounds
    xs, ys = np.linspace(xmin, xmax, n), np.linspace(ymin, ymax, n)
    i, j = np.triu_indices(n, 1)
    ix, iy = (a.ravel() for a in np.meshgrid(np.arange(len(i)), np.arange(len(i)),
                                             indexing="ij"))
    lo = np.column_stack([xs[i][ix], ys[i][iy]])
    hi = np.column_stack([xs[j][ix], ys[j][iy]])
    area = np.prod(hi - lo, axis=1) * oracle_box_inside(rows, p0, lo, hi)
    k = int(np.argmax(area))
    v, best = np.concatenate([lo[k], hi[k]]), float(area[k])
    step = (xmax - xmin) / n
    moves = [np.eye(4)[d] * s for d in range(4) for s in (1, -1)]
    moves += [np.array([1, 0, 1, 0]) * s for s in (1, -1)] + [np.array([0, 1, 0, 1]) * s
                                                             for s in (1, -1)]
    moves = np.array(moves)
    while step > 1e-10:
        C = v + step * moves
        ar = np.prod(C[:, 2:] - C[:, :2], axis=1) * oracle_box_inside(rows, p0, C[:, :2],
                                                                      C[:, 2:])
        k = int(np.argmax(ar))
        if ar[k] > best * (1 + 1e-14):
            v, best = C[k], float(ar[k])
        else:
            step /= 2
    return best, v[:2], v[2:]


def slsqp_box(A: np.ndarray, b: np.ndarray, start: np.ndarray) -> float:
    """Largest box in the convex polygon A p <= b: maximise log-area, corners inside."""
    def corners(v):
        return np.array([[v[0], v[1]], [v[0], v[3]], [v[2], v[1]], [v[2], v[3]]])

    res = minimize(lambda v: -np.log(v[2] - v[0]) - np.log(v[3] - v[1]), start, method="SLSQP",
                   constraints=[{"type": "ineq", "fun": lambda v: (b - corners(v) @ A.T).ravel()}],
                   options={"ftol": 1e-14, "maxiter": 500})
    v = res.x
    assert np.all(b - corners(v) @ A.T >= -1e-9)
    return float((v[2] - v[0]) * (v[3] - v[1]))


@pytest.mark.parametrize(("key", "method"), CASES, ids=ids)
def test_largest_box_beats_brute_force_and_is_inside(key, method):
    rows, _, union = oracle(key, method)
    p0 = params(problem(key))["p0"]
    ans = largest_box(region(key, method))
    assert ans.status is Status.CERTIFIED
    lo, hi = ans.lower, ans.upper
    assert ans.area == pytest.approx(np.prod(hi - lo), rel=1e-12)
    assert union.buffer(1e-9).covers(shapely.box(*lo, *hi))
    assert oracle_box_inside(rows, p0, lo, hi)[0]
    brute, blo, bhi = brute_force_box(rows, p0, union.bounds)
    assert ans.area >= brute * (1 - 1e-6)
    if key in TABLE1:   # convex union: the optimum is a smooth convex program
        A, b = hull_rows(union)
        exact = slsqp_box(A, b, np.concatenate([blo, bhi]))
        assert ans.area == pytest.approx(exact, rel=1e-6)
    assert ans.check()


# --------------------------------------------------------------------------- project


def probe_points(union, seed: int):
    """Points outside, on the boundary of, and inside the union."""
    rng = np.random.default_rng(seed)
    xmin, ymin, xmax, ymax = union.bounds
    w, h = xmax - xmin, ymax - ymin
    pts = rng.uniform([xmin - w, ymin - h], [xmax + w, ymax + h], (200, 2))
    outside = pts[~shapely.covers(union.buffer(1e-6), shapely.points(pts))][:6]
    V = np.asarray(union.exterior.coords)[:-1]
    boundary = np.vstack([V[rng.choice(len(V), 3, replace=False)],
                          0.5 * (V[:3] + V[1:4])])
    core = union.buffer(-1e-3)
    inside = pts[shapely.contains_xy(core, pts[:, 0], pts[:, 1])][:3]
    inside = np.vstack([inside, np.asarray(core.representative_point().coords)])
    return outside, boundary, inside


@pytest.mark.parametrize(("key", "method"), CASES, ids=ids)
def test_project_matches_shapely(key, method):
    _, _, union = oracle(key, method)
    reg = region(key, method)
    outside, boundary, inside = probe_points(union, seed=len(key))
    assert len(outside) >= 3
    for pt in np.vstack([outside, boundary, inside]):
        ans = project(reg, pt)
        assert ans.status is Status.CERTIFIED
        expected = union.distance(shapely.Point(*pt))
        assert ans.distance == pytest.approx(expected, abs=1e-7)
        assert np.linalg.norm(ans.point - pt) == pytest.approx(ans.distance, abs=1e-12)
        assert union.buffer(1e-8).covers(shapely.Point(*ans.point))
        assert ans.check()
    for pt in inside:
        ans = project(reg, pt)
        assert ans.distance == 0.0
        np.testing.assert_array_equal(ans.point, pt)


# --------------------------------------------------------------------------- contains


def task_from_shape(shape) -> Polygon:
    assert isinstance(shape, ShapelyPolygon) and not shape.interiors
    return Polygon(tuple(map(tuple, np.asarray(shape.exterior.coords)[:-1])))


@pytest.mark.parametrize(("key", "method"), CASES, ids=ids)
def test_contains_the_union_shrunk_but_not_grown(key, method):
    _, _, union = oracle(key, method)
    reg = region(key, method)
    inner = task_from_shape(union.buffer(-1e-5, join_style="mitre"))
    outer = task_from_shape(union.buffer(1e-5, join_style="mitre"))
    assert contains(reg, inner).certified
    assert contains(reg, inner).status is Status.CERTIFIED
    ans = contains(reg, outer)
    assert not ans.certified and ans.status is Status.NOT_CERTIFIED
    assert ans.violation > 1e-9


@pytest.mark.parametrize(("key", "method"), slow_after(5, CASES), ids=ids)
def test_contains_random_boxes_and_polygons(key, method):
    """Small boxes and (possibly non-convex) quadrilaterals anywhere, many straddling the
    start, judged by shapely coverage of the oracle union with a 1e-7 margin."""
    _, _, union = oracle(key, method)
    P = params(problem(key))
    reg = region(key, method)
    rng = np.random.default_rng(17)
    xmin, ymin, xmax, ymax = union.bounds
    n_in = n_out = 0
    for k in range(120):
        if k % 3 == 0:   # straddle the start
            c = P["p0"] + rng.uniform(-0.01, 0.01, 2)
            half = rng.uniform(0.012, 0.06, 2)
        else:
            c = rng.uniform([xmin, ymin], [xmax, ymax])
            half = rng.uniform(0.002, 0.04, 2)
        if k % 2:
            task = Box(((c[0] - half[0], c[0] + half[0]), (c[1] - half[1], c[1] + half[1])))
        else:   # an arrowhead: non-convex
            tip = c + np.array([0, half[1]])
            task = Polygon((tuple(c - half), tuple(tip),
                            tuple(c + np.array([half[0], -half[1]])),
                            tuple(c + np.array([0.0, -0.5 * half[1]]))))
        shape = task.to_shapely()
        if union.buffer(-1e-7).covers(shape):
            expected = True
        elif not union.buffer(1e-7).covers(shape):
            expected = False
        else:   # pragma: no cover - within 1e-7 of the boundary
            continue
        assert oracle_task_certified(P, method, task) == expected
        assert contains(reg, task).certified == expected, task
        n_in += expected
        n_out += not expected
    assert n_in >= 15 and n_out >= 15


def test_contains_a_box_straddling_the_start():
    for key, method in CASES:
        _, _, union = oracle(key, method)
        p0 = params(problem(key))["p0"]
        d = clearance(key, method)
        task = Box(((p0[0] - 0.3 * d, p0[0] + 0.5 * d), (p0[1] - 0.4 * d, p0[1] + 0.3 * d)))
        assert union.buffer(-1e-7).covers(task.to_shapely())
        assert contains(region(key, method), task).certified
        wide = Box(((p0[0] - 0.3 * d, p0[0] + 0.5 * d), (p0[1] - 0.4 * d, p0[1] + 3.0)))
        assert not union.covers(wide.to_shapely())
        assert not contains(region(key, method), wide).certified


def reflex_vertices(shape) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(previous, vertex, next) at each clearly reflex corner of a polygon's exterior."""
    ring = np.asarray(shapely.geometry.polygon.orient(shape, sign=1.0).exterior.coords)[:-1]
    out = []
    for k in range(len(ring)):
        a, v, c = ring[k - 1], ring[k], ring[(k + 1) % len(ring)]
        u, w = v - a, c - v
        cross = u[0] * w[1] - u[1] * w[0]
        if cross < -1e-3 * np.linalg.norm(u) * np.linalg.norm(w):
            out.append((a, v, c))
    return out


@pytest.mark.parametrize("key", NONCONVEX)
@pytest.mark.parametrize("method", METHODS)
def test_contains_rejects_a_polygon_through_a_notch(key, method):
    """A thin polygon whose vertices are all certified but which cuts across a reflex
    corner of the non-convex union, leaving it between two quadrants' pieces."""
    _, _, union = oracle(key, method)
    notches = reflex_vertices(union)
    assert notches
    for a, v, c in notches:
        t = 0.3 * min(np.linalg.norm(a - v), np.linalg.norm(c - v))
        ends = [v + t * (a - v) / np.linalg.norm(a - v), v + t * (c - v) / np.linalg.norm(c - v)]
        core = union.buffer(-1e-6)
        p, q = (np.asarray(shapely.ops.nearest_points(core, shapely.Point(*e))[0].coords[0])
                for e in ends)
        n = np.array([-(q - p)[1], (q - p)[0]])
        n *= 1e-7 / np.linalg.norm(n)
        task = Polygon((tuple(p), tuple(q), tuple(q + n), tuple(p + n)))
        assert not union.buffer(1e-5).covers(task.to_shapely())
        assert all(union.buffer(-5e-7).covers(shapely.Point(*x)) for x in task.vertices)
        assert not oracle_task_certified(params(problem(key)), method, task)
        assert not contains(region(key, method), task).certified
        # the union itself near that corner (non-convex, its hull covers the notch)
        near = union.buffer(-1e-5, join_style="mitre").intersection(
            shapely.Point(*v).buffer(t, quad_segs=4))
        around = task_from_shape(near)
        assert not union.covers(near.convex_hull)
        assert contains(region(key, method), around).certified


@pytest.mark.parametrize(("key", "method"), CASES, ids=ids)
def test_contains_an_l_shaped_polygon_inside_the_largest_box(key, method):
    rows, _, union = oracle(key, method)
    p0 = params(problem(key))["p0"]
    _, lo, hi = brute_force_box(rows, p0, union.bounds, n=12)
    c = 0.5 * (lo + hi)
    lo, hi = c + 0.999 * (lo - c), c + 0.999 * (hi - c)
    mid = 0.5 * (lo + hi)
    ell = Polygon(((lo[0], lo[1]), (hi[0], lo[1]), (hi[0], mid[1]), (mid[0], mid[1]),
                   (mid[0], hi[1]), (lo[0], hi[1])))
    assert contains(region(key, method), ell).certified
    grown = Polygon(((lo[0], lo[1]), (hi[0], lo[1]), (hi[0], mid[1]), (mid[0], mid[1]),
                     (mid[0], hi[1] + 0.5), (lo[0], hi[1] + 0.5)))
    assert not union.covers(grown.to_shapely())
    assert not contains(region(key, method), grown).certified


# --------------------------------------------------------------------------- margin


def sampled_tensions(pr: Problem, method: str, set_points: np.ndarray, n: int = 5) -> np.ndarray:
    """min over a dense sample of the method's state box (x in [x0, xd], xdd and d over
    their ranges, e = xdd - d/m, ends included) of each tension, closed form at G = g."""
    P = params(pr)
    out = np.full(6, np.inf)
    f = P["F"] / P["m"]
    for pd in set_points:
        pos, e_box = state_box(P, method, pd)
        pos, e_box = pos[0], e_box[0]
        axes = [np.linspace(*pos[0], n), np.linspace(*pos[1], n)]
        if method == "paper":
            # sample xdd and d separately, as the paper states them
            for j in range(2):
                sig = 1.0 if pd[j] >= P["p0"][j] else -1.0
                D = abs(pd[j] - P["p0"][j])
                acc = sig * np.linspace(-P["lam"][j] ** 2 * D, 2 * f[j] + P["eta"][j], n)
                dist = np.linspace(-P["F"][j], P["F"][j], 3)
                axes.append(np.unique((acc[:, None] - dist[None] / P["m"]).ravel()))
        else:
            axes += [np.linspace(*e_box[0], n), np.linspace(*e_box[1], n)]
        S = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 4)
        position = np.column_stack([S[:, :2], np.full(len(S), P["z"])])
        t = tensions_closed_form(pr.robot, position, S[:, 2:], P["g"])
        out = np.minimum(out, t.min(axis=0))
    return out


def set_point_sample(task, p0: np.ndarray, seed: int = 0) -> np.ndarray:
    """Vertices of the task cut by the quadrants about p0, plus random interior points."""
    shape = task.to_shapely()
    pts = [np.asarray(shape.exterior.coords)[:-1]]
    for q in QUADS:
        corner = p0 + 10 * np.array(q, float)
        part = shape.intersection(shapely.box(*np.minimum(p0, corner), *np.maximum(p0, corner)))
        for g in getattr(part, "geoms", [part]):
            if isinstance(g, ShapelyPolygon) and g.area > 0:
                pts.append(np.asarray(g.exterior.coords)[:-1])
    rng = np.random.default_rng(seed)
    xmin, ymin, xmax, ymax = shape.bounds
    r = rng.uniform([xmin, ymin], [xmax, ymax], (40, 2))
    pts.append(r[shapely.contains_xy(shape, r[:, 0], r[:, 1])][:10])
    return np.vstack(pts)


def margin_tasks(key: str, method: str):
    p0 = params(problem(key))["p0"]
    x0, y0 = p0
    return [
        Box(((x0, x0 + 0.05), (y0, y0 + 0.04))),
        Box(((x0 - 0.03, x0 + 0.02), (y0 - 0.02, y0 + 0.035))),
        Polygon(((x0 - 0.04, y0 - 0.03), (x0 + 0.05, y0 - 0.01), (x0 + 0.01, y0 + 0.05))),
        Box(((x0 - 0.12, x0 + 0.12), (y0 - 0.12, y0 + 0.12))),
        Box(((x0 - 0.4, x0 + 0.4), (y0 - 0.4, y0 + 0.4))),      # far too big
    ]


@pytest.mark.parametrize(("key", "method"), CASES, ids=ids)
def test_margin_is_a_sound_and_tight_lower_bound(key, method):
    pr = problem(key)
    reg = region(key, method)
    P = params(pr)
    _, _, union = oracle(key, method)
    for k, task in enumerate(margin_tasks(key, method)):
        ans = margin(reg, task)
        sampled = sampled_tensions(pr, method, set_point_sample(task, P["p0"], seed=k))
        certified = union.buffer(1e-9).covers(task.to_shapely())
        if ans.min_tension is None:   # allowed only for a task that is not certified
            assert ans.status is Status.NOT_CERTIFIED and not certified
            assert sampled.min() < 0
            continue
        bound = np.array(ans.per_cable)
        scale = 1 + np.abs(sampled).max()
        assert np.all(bound <= sampled + 1e-9 * scale), (task, bound, sampled)
        modest = np.where(sampled > 0, 0.8 * sampled, 1.25 * sampled)
        assert np.all(bound >= modest - 1e-9 * scale), (task, bound, sampled)
        assert ans.min_tension == bound.min()
        assert ans.cable == int(np.argmin(bound)) + 1
        assert (ans.min_tension >= 0) == certified == contains(reg, task).certified
        assert ans.status is (Status.CERTIFIED if certified else Status.NOT_CERTIFIED)
        if not certified:   # the negative bound is real: some sampled state slackens a cable
            assert sampled.min() < 0


# ---------------------------------------------------------------- max-eta, max-disturbance


def corners_of(box: Box) -> np.ndarray:
    (x0, x1), (y0, y1) = box.bounds
    return np.array([[x0, y0], [x0, y1], [x1, y0], [x1, y1]])


def printed_max(pr: Problem, box: Box, which: str) -> float | None:
    """linprog on Eqs. 36-41 at the box's corners: the largest eta (or disturbance scale)."""
    fhat = np.asarray(pr.disturbance.force, float)
    fhat = fhat / fhat.max() if fhat.max() > 0 else np.array([1.0, 1.0, 0.0])

    def rows(v: float):
        if which == "eta":
            return printed_rows(**printed_args(pr, eta=v))
        return printed_rows(**printed_args(pr, force=(v * fhat[0], v * fhat[1])))

    A0, b0 = rows(0.0)
    _, b1 = rows(1.0)
    slope = b1 - b0            # every printed offset is affine in eta and in the forces
    V = corners_of(box)
    A_ub = np.concatenate([-slope] * len(V))[:, None]
    b_ub = np.concatenate([b0 - A0 @ v for v in V])
    res = linprog([-1.0], A_ub=A_ub, b_ub=b_ub, bounds=[(0, None)], method="highs")
    if res.status == 2:
        return None
    assert res.status == 0
    return float(res.x[0])


def first_quadrant_boxes(key: str) -> list[Box]:
    x0, y0 = params(problem(key))["p0"]
    d = clearance(key, "paper")
    return [Box(((x0, x0 + w), (y0, y0 + h)))
            for w, h in ((0.5 * d, 0.6 * d), (0.1, 0.02), (0.01, 0.12), (0.3, 0.3))]


@pytest.mark.parametrize("key", SCALAR)
def test_max_eta_of_paper_is_linprog_on_eqs_36_to_41(key):
    pr = problem(key).with_method("paper")
    for box in first_quadrant_boxes(key):
        expected = printed_max(pr, box, "eta")
        ans = max_eta(pr, box)
        if expected is None or expected < 1e-9:
            assert ans.status is Status.NOT_CERTIFIED and ans.eta is None
            continue
        assert ans.status is Status.CERTIFIED
        # within the containment tolerance (1e-9 m) of the exact supremum
        assert ans.eta == pytest.approx(expected, rel=1e-7)
        assert contains(pr.with_reaching_rate(expected * (1 - 1e-6)), box).certified
        assert not contains(pr.with_reaching_rate(expected * (1 + 1e-6)), box).certified
        assert ans.check()


@pytest.mark.parametrize("key", SCALAR)
def test_max_disturbance_of_paper_is_linprog_on_eqs_36_to_41(key):
    pr = problem(key).with_method("paper")
    fhat = np.asarray(pr.disturbance.force, float)
    fhat = fhat / fhat.max() if fhat.max() > 0 else np.array([1.0, 1.0, 0.0])
    for box in first_quadrant_boxes(key):
        expected = printed_max(pr, box, "scale")
        ans = max_disturbance(pr, box)
        if expected is None:
            assert ans.status is Status.NOT_CERTIFIED and ans.scale is None
            continue
        assert ans.status is Status.CERTIFIED
        assert ans.scale == pytest.approx(expected, rel=1e-7)
        np.testing.assert_allclose(ans.force, ans.scale * fhat, rtol=1e-12)
        assert contains(pr.with_force(tuple(expected * (1 - 1e-6) * fhat)), box).certified
        assert not contains(pr.with_force(tuple(expected * (1 + 1e-6) * fhat)), box).certified
        assert ans.check()


def oracle_box_certified(P: dict, method: str, box: Box) -> bool:
    rows = {q: oracle_rows(P, method, q) for q in QUADS}
    return bool(oracle_box_inside(rows, P["p0"], box.lower, box.upper)[0])


def bisect(ok, lo: float = 0.0, hi: float = 1.0) -> float | None:
    if not ok(lo):
        return None
    while ok(hi):
        lo, hi = hi, 2 * hi
        assert hi < 1e7
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


@pytest.mark.parametrize(("key", "method"), slow_after(4, CASES), ids=ids)
def test_max_eta_and_disturbance_match_oracle_bisection(key, method):
    pr = problem(key).with_method(method)
    P = params(pr)
    x0, y0 = P["p0"]
    fhat = np.asarray(pr.disturbance.force, float)
    fhat = fhat / fhat.max() if fhat.max() > 0 else np.array([1.0, 1.0, 0.0])
    d = clearance(key, method)
    for box in (Box(((x0, x0 + 0.6 * d), (y0, y0 + 0.5 * d))),
                Box(((x0 - 0.3 * d, x0 + 0.4 * d), (y0 - 0.5 * d, y0 + 0.2 * d)))):
        def eta_ok(v, box=box):
            return oracle_box_certified({**P, "eta": np.array([v, v])}, method, box)

        def scale_ok(s, box=box):
            return oracle_box_certified({**P, "F": s * fhat[:2]}, method, box)

        expected = bisect(eta_ok, lo=1e-9)
        ans = max_eta(pr, box)
        assert ans.status is Status.CERTIFIED
        assert ans.eta == pytest.approx(expected, rel=1e-7)
        expected = bisect(scale_ok)
        ans = max_disturbance(pr, box)
        assert ans.status is Status.CERTIFIED
        assert ans.scale == pytest.approx(expected, rel=1e-7)


def test_max_eta_not_certified_for_a_region_too_big_at_any_eta():
    pr = problem("F3")
    box = Box(((-0.5, 0.5), (-0.5, 0.5)))
    assert not oracle_task_certified({**params(pr), "eta": np.array([1e-9, 1e-9])}, "paper", box)
    ans = max_eta(pr, box)
    assert ans.status is Status.NOT_CERTIFIED and ans.eta is None
    ans = max_disturbance(pr, box)
    assert ans.status is Status.NOT_CERTIFIED and ans.scale is None
    assert ans.to_dict()["force"] is None


# --------------------------------------------------------------------------- statuses and answers


REQUIRED_KEYS = {
    "region": {"area", "pieces"},
    "chebyshev": {"center", "radius"},
    "box": {"lower", "upper", "area"},
    "max-eta": {"eta"},
    "max-disturbance": {"scale", "force"},
    "margin": {"min_tension", "cable"},
    "project": {"point", "distance"},
    "contains": {"certified"},
}


def all_answers(reg, task, point):
    return [region_summary(reg), chebyshev(reg), largest_box(reg), max_eta(reg, task),
            max_disturbance(reg, task), margin(reg, task), project(reg, point),
            contains(reg, task)]


@pytest.mark.parametrize(("key", "method"), CASES, ids=ids)
def test_every_answer_has_its_keys_and_checks(key, method):
    reg = region(key, method)
    pr = problem(key)
    x0, y0 = params(pr)["p0"]
    d = clearance(key, method)
    task = Box(((x0 - 0.2 * d, x0 + 0.5 * d), (y0, y0 + 0.5 * d)))
    for ans in all_answers(reg, task, np.array([x0 + 1.0, y0 + 1.0])):
        d = ans.to_dict()
        assert {"status", "method", "problem"} <= set(d)
        assert REQUIRED_KEYS[d["kind"]] <= set(d), d["kind"]
        assert d["method"] == method and d["problem"] == pr.name
        assert d["status"] == "certified", d["kind"]
        json.dumps(d, allow_nan=False)
        assert ans.check(), d["kind"]
    region_piece_keys = {"quadrant", "A", "b", "vertices"}
    for piece in region_summary(reg).to_dict()["pieces"]:
        assert region_piece_keys <= set(piece)
        assert all(abs(s) == 1 for s in piece["quadrant"])


@pytest.mark.parametrize("change", ["eta", "force"])
@pytest.mark.parametrize("method", METHODS)
def test_nothing_certified_gives_empty_and_no_numbers(change, method):
    base = problem("F3").with_method(method)
    pr = base.with_reaching_rate(1e3) if change == "eta" else base.with_force((1e4, 1e4, 0.0))
    P = params(pr)
    # Independent: the start itself fails (so every piece is empty).
    assert np.any(n_min(P, method, P["p0"]) < 0)
    reg = certified_region(pr)
    task = Box(((0.0, 0.01), (0.0, 0.01)))
    answers = {a.kind: a for a in all_answers(reg, task, np.array([0.1, 0.1]))}
    for kind in ("region", "chebyshev", "box", "project"):
        d = answers[kind].to_dict()
        assert d["status"] == "empty", kind
        for k in REQUIRED_KEYS[kind] - {"pieces", "area"}:
            assert d[k] is None, (kind, k)
        assert answers[kind].check()
    assert answers["region"].to_dict()["area"] in (None, 0.0)
    assert answers["box"].to_dict()["area"] is None
    assert all(p["empty"] for p in answers["region"].to_dict()["pieces"])
    assert answers["contains"].to_dict()["certified"] is False
    assert answers["contains"].status is Status.NOT_CERTIFIED
    m = answers["margin"]
    assert m.status is Status.NOT_CERTIFIED and m.min_tension < 0
    assert sampled_tensions(pr, method, corners_of(task)).min() < 0


def test_inaccurate_solves_are_inconclusive(inaccurate_solver):
    reg = certified_region(problem("F3"))
    d = largest_box(reg).to_dict()
    assert d["status"] == "inconclusive"
    for k in REQUIRED_KEYS["box"]:
        assert d[k] is None, k
    assert "not clean" in d["solver_status"] or "optimal_inaccurate" in d["solver_status"]
    # The Chebyshev disc and the nearest point need no solver: exact planar geometry.
    for ans in (chebyshev(reg), project(reg, np.array([1.0, 1.0]))):
        assert ans.status is Status.CERTIFIED and ans.solver.startswith("none"), ans.kind
        assert ans.check()


# --------------------------------------------------------------------------- vertical disturbance


def test_a_vertical_disturbance_above_the_weight_certifies_nothing():
    pr = problem("F3")
    fz = 2 * pr.robot.mass * pr.robot.gravity
    pr = pr.with_force((3.0, 3.0, fz))
    # Independent: at rest at the start with d_z = -fz, G = g - fz/m < 0 and every
    # tension of the closed form is negative.
    t = tensions_closed_form(pr.robot, np.array([0.0, 0.0, 1.0]), np.zeros(2),
                             pr.robot.gravity - fz / pr.robot.mass)
    assert np.all(t < 0)
    assert not contains(pr, Box(((0.0, 0.01), (0.0, 0.01)))).certified


@pytest.mark.parametrize("method", ["paper", "tight", "phase"])
@pytest.mark.parametrize("stem", ["acc2004-table1-x-F3", "acc2004-table1-y-F0",
                                  "acc2004-table1-z-F3"])
def test_interval_margins_are_margin_cell_by_cell(stem: str, method: str) -> None:
    """The report's tension profile asks for every cell at once: each answer is
    margin's over that cell, bitwise, for cells on either side of the start, across
    it, and beyond the reach (no number there)."""
    region = certified_region(load_problem(shipped(stem)).with_method(method))
    x0 = float(region.start[0])
    rng = np.random.default_rng(11)
    lower = np.concatenate([rng.uniform(x0 - 1.0, x0 + 1.0, 40), [x0 - 0.1, x0, x0 - 9.0]])
    upper = lower + np.concatenate([rng.uniform(1e-4, 0.5, 40), [0.2, 0.1, 0.01]])
    values, cables = interval_margins(region, lower, upper)
    answers = [margin(region, Box(((float(a), float(b)),))) for a, b in zip(lower, upper,
                                                                             strict=True)]
    assert [a.cable for a in answers] == list(cables)
    expected = [np.nan if a.min_tension is None else a.min_tension for a in answers]
    np.testing.assert_array_equal(values, expected)
    assert np.isnan(values[-1]) and cables[-1] is None     # 9 m from the start: beyond
    assert np.isfinite(values[-3])                         # across the start
