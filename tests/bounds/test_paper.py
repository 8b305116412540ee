"""Method ``paper`` reproduces the seed paper.

Reference values are the paper's printed equations (Eqs. 36-41, misprint 3
corrected: the ÿ term in the derivation of Eq. 40 uses F_y), typed in here
independently of the package, and the paper's Eq. 28 substituted by brute
force into the 6x6 statics for the quadrants the paper leaves to the reader.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
import shapely
from factories import (
    BASE_HALF_EDGE,
    ETA,
    GRAVITY,
    LAMBDA,
    MASS,
    PLATFORM_HALF_EDGE,
    START_DEPTH,
    slow_after,
    table1_problem,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from paper_equations import printed_rhs, printed_scale

from certify.bounds import paper_bounds
from certify.conditions import numerator_lower_bound
from certify.problem import Motion, Problem, load_problem
from certify.robot import tensions_numeric
from certify.workspace import certified_set as certified_region

S3 = np.sqrt(3.0)


def make_problem(a: float = BASE_HALF_EDGE, b: float = PLATFORM_HALF_EDGE, m: float = MASS,
                 g: float = GRAVITY, lam: float = LAMBDA, eta: float = ETA,
                 F: tuple[float, float] = (3.0, 3.0),
                 start: tuple[float, float, float] = (0.0, 0.0, START_DEPTH)) -> Problem:
    return table1_problem(a=a, b=b, m=m, g=g, lam=lam, eta=eta, force=(*F, 0.0), start=start,
                          name="test")


def first_quadrant_points(p: Problem, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x0, y0, _ = p.motion.start
    return np.column_stack([x0 + rng.uniform(0, 0.5, n), y0 + rng.uniform(0, 0.5, n)])


def assert_numerators_match_print(p: Problem) -> None:
    pts = first_quadrant_points(p, 200, seed=1)
    got = numerator_lower_bound(p, paper_bounds(p, (1, 1)), pts)
    want = np.column_stack(printed_rhs(p, pts[:, 0])) - pts[:, 1:2]
    want = want * printed_scale(p)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9)


@pytest.mark.parametrize("force", [0.0, 3.0])
def test_table1_numerators_are_the_printed_min_u_xy(force: float) -> None:
    problem = load_problem(f"problems/acc2004-table1-xy-F{force:.0f}.toml")
    assert_numerators_match_print(problem)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(a=st.floats(0.2, 1.5), b=st.floats(0.02, 0.3), m=st.floats(1.0, 50.0),
       g=st.floats(1.0, 20.0), lam=st.floats(0.02, 2.0), eta=st.floats(0.01, 2.0),
       fx=st.floats(0.0, 10.0), fy=st.floats(0.0, 10.0), x0=st.floats(-0.2, 0.2),
       y0=st.floats(-0.2, 0.2), zc=st.floats(0.3, 3.0))
def test_random_parameters_numerators_are_the_printed_min_u_xy(
        a: float, b: float, m: float, g: float, lam: float, eta: float, fx: float, fy: float,
        x0: float, y0: float, zc: float) -> None:
    assert_numerators_match_print(make_problem(a, b, m, g, lam, eta, (fx, fy), (x0, y0, zc)))


def printed_first_quadrant(p: Problem) -> shapely.Polygon:
    """Eqs. 36-41 intersected with x_d ≥ x_0, y_d ≥ y_0, by clipping half-planes."""
    x0, y0, _ = p.motion.start
    big = 10.0
    poly = shapely.box(x0, y0, x0 + big, y0 + big)
    xs = np.array([0.0, 1.0])
    for rhs in printed_rhs(p, xs):
        # The half-plane below the line y = rhs(x), as a huge rectangle on that side.
        along = np.array([1.0, rhs[1] - rhs[0]])
        along /= np.linalg.norm(along)
        up = np.array([-along[1], along[0]])
        # Centre the rectangle on the point of the line nearest the start.
        on_line = np.array([0.0, rhs[0]])
        start = np.array([x0, y0])
        origin = on_line + np.dot(start - on_line, along) * along
        R = 10.0 * (1.0 + abs(np.dot(start - on_line, up)))
        below = shapely.Polygon([origin - R * along, origin + R * along,
                                 origin + R * along - R * up, origin - R * along - R * up])
        poly = poly.intersection(below)
    return poly


@pytest.mark.parametrize("force", [0.0, 3.0])
def test_table1_first_quadrant_piece_is_the_printed_region(force: float) -> None:
    problem = load_problem(f"problems/acc2004-table1-xy-F{force:.0f}.toml")
    piece = certified_region(problem, "paper").pieces[0]
    assert piece.quadrant == (1, 1)
    want = printed_first_quadrant(problem)
    got = shapely.Polygon(piece.vertices)
    assert want.area > 0
    assert got.symmetric_difference(want).area < 1e-9 * want.area
    # Fig. 2 reading: with F = 3 N the region is smaller than without.


def test_disturbance_shrinks_the_region_as_in_fig2() -> None:
    a0 = certified_region(load_problem("problems/acc2004-table1-xy-F0.toml")).area
    a3 = certified_region(load_problem("problems/acc2004-table1-xy-F3.toml")).area
    assert a0 is not None and a3 is not None
    assert 0 < a3 < a0


@settings(derandomize=True, max_examples=40, deadline=None)
@given(a=st.floats(0.3, 1.0), lam=st.floats(0.05, 1.0), eta=st.floats(0.02, 1.0),
       fx=st.floats(0.0, 5.0), fy=st.floats(0.0, 5.0),
       # GEOS mishandles subnormal coordinates; the start is on a 1 µm grid.
       x0=st.integers(-100_000, 100_000).map(lambda i: i * 1e-6),
       y0=st.integers(-100_000, 100_000).map(lambda i: i * 1e-6), zc=st.floats(0.5, 2.0))
def test_random_first_quadrant_piece_is_the_printed_region(
        a: float, lam: float, eta: float, fx: float, fy: float, x0: float, y0: float,
        zc: float) -> None:
    problem = make_problem(a=a, lam=lam, eta=eta, F=(fx, fy), start=(x0, y0, zc))
    piece = certified_region(problem, "paper").pieces[0]
    want = printed_first_quadrant(problem)
    got = shapely.Polygon(piece.vertices) if len(piece.vertices) >= 3 else shapely.Polygon()
    assert got.symmetric_difference(want).area <= 1e-8 * max(want.area, 1e-12)


# --------------------------------------------------------------------------- other quadrants

def paper_state_corners(p: Problem, set_point: np.ndarray) -> list[tuple[np.ndarray, ...]]:
    """Every corner of the paper's Eq. 28 box, mirrored for σ = −1, as
    (position, acceleration, disturbance) triples."""
    m = p.robot.mass
    per_axis = []
    for j in range(2):
        x0, xd = p.motion.start[j], set_point[j]
        lam, eta = p.controller.surface_slope[j], p.controller.reaching_rate[j]
        F = p.disturbance.force[j]
        eta_max = 2 * F / m + eta
        toward = lam**2 * (x0 - xd)
        acc = (toward, eta_max) if xd >= x0 else (-eta_max, toward)
        per_axis.append([(x, acc_v, d) for x in (x0, xd) for acc_v in acc for d in (-F, F)])
    return [(np.array([cx[0], cy[0]]), np.array([cx[1], cy[1]]), np.array([cx[2], cy[2]]))
            for cx, cy in itertools.product(*per_axis)]


def brute_force_certified(p: Problem, set_point: np.ndarray) -> bool:
    """All 64 corners give non-negative tensions in the 6x6 statics."""
    m, g = p.robot.mass, p.robot.gravity
    zc = p.motion.depth
    for pos, acc, d in paper_state_corners(p, set_point):
        force = np.array([m * acc[0] - d[0], m * acc[1] - d[1], -m * g])
        if np.min(tensions_numeric(p.robot, np.array([pos[0], pos[1], zc]), force)) < -1e-9:
            return False
    return True


@pytest.mark.parametrize("start", slow_after(1, [(0.05, -0.03, 1.2), (0.0, 0.0, 1.0),
                                                 (-0.08, 0.04, 0.8)], one_argument=True))
def test_every_quadrant_matches_brute_force_substitution(start: tuple[float, float, float]) -> None:
    problem = make_problem(start=start)
    region = certified_region(problem, "paper")
    rng = np.random.default_rng(7)
    x0, y0, _ = start
    pts = np.column_stack([x0 + rng.uniform(-0.25, 0.25, 400), y0 + rng.uniform(-0.25, 0.25, 400)])
    # Points near the boundary are the ones that can disagree: add vertices, nudged.
    for piece in region.nonempty_pieces:
        c = piece.vertices.mean(axis=0)
        for v in piece.vertices:
            pts = np.vstack([pts, v + 1e-6 * (c - v), v - 1e-6 * (c - v)])
    got = region.contains_points(pts)
    want = np.array([brute_force_certified(problem, p) for p in pts])
    assert got.sum() > 50
    assert np.array_equal(got, want)


def test_mirrored_problem_gives_mirrored_piece() -> None:
    """Mirroring x (x_0 → −x_0) mirrors the robot's hexagon onto itself, so the
    second-quadrant piece must be the mirror of the mirrored problem's first."""
    problem = make_problem(F=(2.0, 1.0), start=(0.06, 0.02, 1.1))
    mirrored = replace(problem, motion=Motion("xy", (-0.06, 0.02, 1.1)))
    q2 = certified_region(problem).pieces[1]
    q1m = certified_region(mirrored).pieces[0]
    assert q2.quadrant == (-1, 1)
    a = shapely.Polygon(q2.vertices)
    b = shapely.Polygon(q1m.vertices * np.array([-1.0, 1.0]))
    assert a.area > 0
    assert a.symmetric_difference(b).area < 1e-9 * a.area
