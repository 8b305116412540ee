"""Any six-cable robot with a planar base and platform (issue #10).

Every value is checked against an independent source: the seed's points typed
in from ``shared/reference/robot-model.md``, a direct ``numpy.linalg.solve`` of
the 6×6 statics written here, the brute-force oracle of ``tests/brute_force.py``
(the method's states, the statics solved at each), shapely, and the closed-loop
simulation (its tensions checked against the statics written here).

Random layouts perturb the seed's: each cable's base point is moved along the
cable's horizontal direction (6-6) or the seed triangles' vertices jittered
(3-3), then the whole stretched in x and y, the base put at a height z_A ≠ 0,
the platform points at a height h ≠ 0 and the centre of mass off the origin in
their plane.  Layouts ``tension_model`` refuses, or whose start is not a
strict static equilibrium (own statics), are redrawn.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
import tomllib

import numpy as np
import pytest
import shapely
from brute_force import Oracle, statics_tensions
from factories import PROBLEMS, own_bound_set, table1, table1_problem
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon as ShapelyPolygon

from certify.cli import main
from certify.errors import GeometryError, ProblemError
from certify.layout import seed_base_triangle, seed_cable_points, seed_platform_triangle
from certify.problem import Motion, Problem, Robot, TensionLimits, load_problem, problem_from_dict
from certify.queries import contains, margin
from certify.robot import tension_model, tensions_closed_form, tensions_numeric
from certify.sets import CertifiedSet, IntervalSet, PlanarSet
from certify.shapes import Box
from certify.simulate import simulate, trajectory
from certify.workspace import certified_set

METHODS = ("paper", "tight", "phase")
A_SEED, B_SEED = 0.4728, 0.1485
ILLUSTRATIVE = ("illustrative-rectangular-frame-xy-F3", "illustrative-robocrane-3-3-xy-F3")
#: Points within this of a set's boundary (m) are not claimed either way.
CLEAR = 1e-7
S3 = np.sqrt(3.0)


# --------------------------------------------------------------------------- the statics


def own_tensions(robot: Robot, position: np.ndarray, force: np.ndarray) -> np.ndarray:
    """t from K τ = (f, r_c × f), K = [c_i; B_i × c_i], c_i = A_i − (p + B_i), t_i = |c_i| τ_i:
    the points typed into the robot, nothing from certify.robot."""
    A = np.array(robot.base if robot.base is not None else robot.cable_points[0], float)
    B = np.array(robot.platform if robot.platform is not None else robot.cable_points[1],
                 float)
    c = A - (np.asarray(position, float) + B)
    K = np.vstack([c.T, np.cross(B, c).T])
    f = np.asarray(force, float)
    w = np.concatenate([f, np.cross(np.asarray(robot.center_of_mass, float), f)])
    return np.linalg.norm(c, axis=1) * np.linalg.solve(K, w)


# --------------------------------------------------------------------------- layouts


def layout_points(rng: np.random.Generator, kind: str) -> tuple[np.ndarray, np.ndarray,
                                                                 tuple[float, float, float]]:
    """Base points, platform points (6, 3) and a centre of mass of a random layout."""
    a, b = 0.8, 0.2
    if kind == "3-3":
        TA = np.array(seed_base_triangle(a)) + np.pad(rng.uniform(-0.08, 0.08, (3, 2)),
                                                     ((0, 0), (0, 1)))
        TB = np.array(seed_platform_triangle(b)) + np.pad(rng.uniform(-0.03, 0.03, (3, 2)),
                                                         ((0, 0), (0, 1)))
        pairs = ((0, 2), (0, 0), (1, 0), (1, 1), (2, 1), (2, 2))   # the seed's 3-3 pattern
        A = np.array([TA[i] for i, _ in pairs])
        B = np.array([TB[j] for _, j in pairs])
    else:
        A, B = (np.array(t, float) for t in seed_cable_points(a, b))
        split_a, split_b = rng.uniform(0.03, 0.2), rng.uniform(0.0, 0.04)
        for k in range(6):
            u = B[k, :2] - A[k, :2]
            u /= np.linalg.norm(u)
            A[k, :2] += split_a * u
            B[k, :2] -= split_b * u
        A[:, :2] += rng.uniform(-0.03, 0.03, (6, 2))
        B[:, :2] += rng.uniform(-0.01, 0.01, (6, 2))
    stretch = np.array([rng.uniform(0.8, 1.5), rng.uniform(0.8, 1.3)])
    A[:, :2] *= stretch
    B[:, :2] *= stretch
    A[:, 2] = rng.uniform(-0.5, 0.5)                     # z_A
    h = rng.uniform(-0.1, 0.1)
    B[:, 2] = h
    return A, B, (float(rng.uniform(-0.03, 0.03)), float(rng.uniform(-0.03, 0.03)), float(h))


def random_robot(seed: int, kind: str) -> Robot:
    """A random planar layout that ``tension_model`` accepts and that rests at (0, 0) with
    every cable in tension (own statics) one metre below the base."""
    rng = np.random.default_rng(seed)
    for _ in range(50):
        A, B, com = layout_points(rng, kind)
        robot = Robot(mass=float(rng.uniform(8.0, 20.0)), inertia=(0.5, 0.5, 1.0),
                      gravity=9.81, base=tuple(map(tuple, A.tolist())),
                      platform=tuple(map(tuple, B.tolist())), center_of_mass=com)
        try:
            tension_model(robot)
        except GeometryError:
            continue
        rest = own_tensions(robot, start_of(robot), np.array([0.0, 0.0, -robot.mass * 9.81]))
        if rest.min() > 0.05 * rest.max():
            return robot
    raise AssertionError("no acceptable random layout drawn")  # pragma: no cover


def start_of(robot: Robot, depth: float = 1.0) -> np.ndarray:
    """(0, 0, z0) with the platform's plane ``depth`` below the base's."""
    return np.array([0.0, 0.0, depth + robot.base[0][2] - robot.platform[0][2]])  # type: ignore[index]


def layout_problem(robot: Robot, kind: str = "xy", force: tuple[float, float, float] = (
        2.0, 3.0, 0.0), method: str = "phase") -> Problem:
    """The Table I controller driving ``robot`` from :func:`start_of`."""
    start = tuple(float(v) for v in start_of(robot))
    p = table1_problem(kind=kind, force=force, start=start, name="random layout")  # type: ignore[arg-type]
    return dataclasses.replace(p, robot=robot, method=method)


def seed_by_points(problem: Problem) -> Problem:
    """``problem`` with its seed robot written out point by point."""
    r = problem.robot
    base, platform = seed_cable_points(float(r.base_half_edge), float(r.platform_half_edge))  # type: ignore[arg-type]
    robot = Robot(mass=r.mass, inertia=r.inertia, gravity=r.gravity, base=base,
                  platform=platform)
    return dataclasses.replace(problem, robot=robot)


# --------------------------------------------------------------------------- the seed


def test_the_shortcut_is_the_reference_pages_layout() -> None:
    """A1–B3, A1–B1, A2–B1, A2–B2, A3–B2, A3–B3, typed in from the reference page."""
    a, b = A_SEED, B_SEED
    A1, A2, A3 = (a / S3, -a, 0.0), (a / S3, a, 0.0), (-2 * a / S3, 0.0, 0.0)
    B1, B2, B3 = (2 * b / S3, 0.0, 0.0), (-b / S3, b, 0.0), (-b / S3, -b, 0.0)
    base, platform = table1_problem().robot.cable_points
    assert np.allclose(base, [A1, A1, A2, A2, A3, A3], rtol=0, atol=1e-15)
    assert np.allclose(platform, [B3, B1, B1, B2, B2, B3], rtol=0, atol=1e-15)
    assert np.allclose(seed_cable_points(a, b), (base, platform), rtol=0, atol=0)


def vertex_distance(p: np.ndarray, q: np.ndarray) -> float:
    """Hausdorff distance between two vertex sets."""
    if len(p) == 0 or len(q) == 0:
        return 0.0 if len(p) == len(q) else np.inf
    d = np.linalg.norm(p[:, None, :] - q[None, :, :], axis=2)
    return float(max(d.min(axis=0).max(), d.min(axis=1).max()))


def assert_same_planar(one: PlanarSet, two: PlanarSet, rng: np.random.Generator) -> None:
    assert one.status is two.status
    assert len(one.pieces) == len(two.pieces)
    for p, q in zip(one.pieces, two.pieces, strict=True):
        assert p.quadrant == q.quadrant and p.is_empty == q.is_empty
        if not p.is_empty:
            assert vertex_distance(p.vertices, q.vertices) <= 1e-12
            assert abs(p.area - q.area) <= 1e-12
    pts = one.start + rng.uniform(-0.6, 0.6, (400, 2))
    assert np.array_equal(one.contains_points(pts), two.contains_points(pts))


@pytest.mark.parametrize("kind", ["x", "y", "z", "xy", "xyz"])
@pytest.mark.parametrize("method", METHODS)
def test_the_seed_point_by_point_certifies_what_the_shortcut_does(kind: str,
                                                                  method: str) -> None:
    rng = np.random.default_rng(7)
    problem = table1_problem(kind=kind, force=(3.0, 3.0, 2.0 if "z" in kind else 0.0))
    if kind == "xyz":
        problem = dataclasses.replace(problem, motion=Motion("xyz", problem.motion.start,
                                                             (0.5, 2.0)))
    problem = problem.with_method(method)
    shortcut = certified_set(problem)
    points = certified_set(seed_by_points(problem))
    assert points.problem.robot.base is not None and shortcut.problem.robot.base is None
    if isinstance(shortcut, PlanarSet):
        assert isinstance(points, PlanarSet)
        assert_same_planar(shortcut, points, rng)
        assert shortcut.area and abs(shortcut.area - points.area) <= 1e-12  # type: ignore[operator]
    elif isinstance(shortcut, IntervalSet):
        assert isinstance(points, IntervalSet)
        assert shortcut.intervals
        mine, theirs = np.array(shortcut.intervals), np.array(points.intervals)
        assert mine.shape == theirs.shape
        assert np.all((mine == theirs) | (np.abs(mine - theirs) <= 1e-12))
        pts = shortcut.start + rng.uniform(-1.0, 1.0, (300, 1))
        if kind == "z":
            pts = np.abs(pts) + 0.01
        assert np.array_equal(shortcut.contains_points(pts), points.contains_points(pts))
    else:
        for z in (0.6, 1.0, 1.4):
            assert_same_planar(shortcut.slice(z), points.slice(z), rng)  # type: ignore[attr-defined]
        pts = np.column_stack([rng.uniform(-0.4, 0.4, (300, 2)), rng.uniform(0.5, 2.0, 300)])
        assert np.array_equal(shortcut.contains_points(pts), points.contains_points(pts))


# --------------------------------------------------------------------------- tensions


@pytest.mark.parametrize("kind", ["6-6", "3-3"])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_closed_form_tensions_solve_the_statics(kind: str, seed: int) -> None:
    robot = random_robot(seed, kind)
    A = np.array(robot.base)
    B = np.array(robot.platform)
    assert np.ptp(A[:, 2]) == 0 and np.ptp(B[:, 2]) == 0 and robot.center_of_mass[2] == B[0, 2]
    if kind == "3-3":
        assert len({tuple(p) for p in A}) == 3 and len({tuple(p) for p in B}) == 3
    else:
        assert len({tuple(p) for p in A}) == 6 and len({tuple(p) for p in B}) == 6
    rng = np.random.default_rng(100 + seed)
    m, n = robot.mass, 40
    d = rng.uniform(0.3, 3.0, n)                        # platform plane below the base's
    pos = np.column_stack([rng.uniform(-0.4, 0.4, (n, 2)), d + A[0, 2] - B[0, 2]])
    e = rng.normal(0.0, 3.0, (n, 2))
    G = rng.uniform(-5.0, 20.0, n)
    got = tensions_closed_form(robot, pos, e, G)
    for k in range(n):
        f = m * np.array([e[k, 0], e[k, 1], -G[k]])
        want = own_tensions(robot, pos[k], f)
        scale = np.abs(want).max()
        np.testing.assert_allclose(got[k], want, rtol=1e-9, atol=1e-9 * scale)
        np.testing.assert_allclose(tensions_numeric(robot, pos[k], f), want, rtol=1e-9,
                                   atol=1e-9 * scale)


def test_the_oracle_solves_the_statics_with_a_centre_of_mass() -> None:
    robot = random_robot(4, "6-6")
    assert any(robot.center_of_mass[:2])
    rng = np.random.default_rng(4)
    states = np.column_stack([rng.uniform(-0.3, 0.3, (20, 2)), start_of(robot)[2]
                              + rng.uniform(-0.3, 0.3, 20), rng.normal(0, 2, (20, 2)),
                              rng.uniform(5, 15, 20)])
    got = statics_tensions(robot, states)
    for s, t in zip(states, got, strict=True):
        f = robot.mass * np.array([s[3], s[4], -s[5]])
        np.testing.assert_allclose(t, own_tensions(robot, s[:3], f), rtol=1e-10, atol=1e-9)


# --------------------------------------------------------------------------- membership


def boundary_points(region: CertifiedSet, rng: np.random.Generator,
                    n: int = 8) -> np.ndarray:
    """Points near every piece's edges (on both sides) and random ones about the set."""
    if isinstance(region, IntervalSet):
        ends = np.array([e for span in region.intervals for e in span if np.isfinite(e)])
        near = (ends[:, None] + np.array([-1e-3, -1e-5, 1e-5, 1e-3])[None]).reshape(-1, 1)
        lo, hi = (ends.min(), ends.max()) if len(ends) else (-0.5, 0.5)
        spread = rng.uniform(lo - 0.3, hi + 0.3, (60, 1))
        return np.vstack([near, spread])
    out = []
    vertices = np.vstack([p.vertices for p in region.nonempty_pieces])
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    for piece in region.nonempty_pieces:
        v = piece.vertices
        centre = v.mean(axis=0)
        for p, q in itertools.pairwise([*v, v[0]]):
            edge = q - p
            normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
            if normal @ (p - centre) < 0:
                normal = -normal
            t = rng.uniform(0.05, 0.95, n)
            offset = rng.choice([-1e-3, -1e-5, 1e-5, 1e-3], n)
            out.append(p + t[:, None] * edge + offset[:, None] * normal)
    pad = 0.2 * (hi - lo)
    out.append(rng.uniform(lo - pad, hi + pad, (100, 2)))
    return np.vstack(out)


def clear_of_boundary(region: CertifiedSet, points: np.ndarray) -> np.ndarray:
    """Whether each point is farther than :data:`CLEAR` from the set's boundary (shapely,
    from the pieces' vertices)."""
    if isinstance(region, IntervalSet):
        ends = np.array([e for span in region.intervals for e in span if np.isfinite(e)])
        if not len(ends):
            return np.ones(len(points), dtype=bool)
        return np.abs(points[:, :1] - ends[None]).min(axis=1) > CLEAR
    union = shapely.union_all([ShapelyPolygon(p.vertices) for p in region.nonempty_pieces])
    return shapely.distance(union.boundary, shapely.points(points)) > CLEAR


@settings(derandomize=True, deadline=None, max_examples=6)
@given(seed=st.integers(0, 10_000), layout=st.sampled_from(["6-6", "3-3"]),
       kind=st.sampled_from(["xy", "x", "z"]))
def test_membership_agrees_with_brute_force(seed: int, layout: str, kind: str) -> None:
    robot = random_robot(seed, layout)
    rng = np.random.default_rng(seed)
    problem = layout_problem(robot, kind)
    for method in METHODS:
        # the oracle re-derives the method's own states: compare the set of that bound
        region = own_bound_set(problem.with_method(method))
        assert region.status.value == "certified", (method, region.status)
        pts = boundary_points(region, rng)
        clear = clear_of_boundary(region, pts)
        assert clear.sum() > 0.9 * len(pts)
        want = Oracle(problem, method).certified(pts[clear])
        got = region.contains_points(pts[clear])
        assert np.array_equal(got, want), (method, pts[clear][got != want])
        assert want.any() and not want.all()


@pytest.mark.parametrize("layout", ["6-6", "3-3"])
def test_xyz_membership_of_a_layout_agrees_with_brute_force(layout: str) -> None:
    """x-y-z motion of a random layout: the multilinear depth conditions of every
    octant against the statics solved at every state vertex, random set-points
    around the start (both methods whose bounds differ most)."""
    robot = random_robot(7, layout)
    problem = layout_problem(robot, "xyz", force=(2.0, 3.0, 1.0))
    start = np.asarray(problem.motion.start, dtype=float)
    rng = np.random.default_rng(11)
    pts = start + np.column_stack([rng.uniform(-0.3, 0.3, 50), rng.uniform(-0.3, 0.3, 50),
                                   rng.uniform(-0.5, 0.8, 50)])
    for method in ("paper", "phase"):
        case = problem.with_method(method)
        got = certified_set(case).contains_points(pts)
        want = Oracle(case, method).certified(pts)
        assert np.array_equal(got, want), (method, pts[got != want])
        assert 0 < got.sum() < len(pts), method


# --------------------------------------------------------------------------- simulation


def near_boundary(region: CertifiedSet, count: int, inset: float = 1e-3) -> np.ndarray:
    """``count`` set-points just inside the boundary: piece vertices moved ``inset`` of the
    way toward their piece's centroid (pieces are convex)."""
    assert isinstance(region, PlanarSet)
    pts = np.vstack([v + inset * (v.mean(axis=0) - v) for v in
                     (p.vertices for p in region.nonempty_pieces)])
    pick = np.linspace(0, len(pts) - 1, count).round().astype(int)
    return pts[pick]


def problem_to_simulate(name: str) -> Problem:
    if name.startswith("random"):
        return layout_problem(random_robot(int(name.split("-")[1]), name.split("-")[2]))
    return load_problem(PROBLEMS / f"{name}.toml")


@pytest.mark.parametrize("name", ["random-5-6-6", "random-6-3-3", *ILLUSTRATIVE])
def test_certified_set_points_near_the_boundary_do_not_fail_in_simulation(name: str) -> None:
    problem = problem_to_simulate(name)
    region = certified_set(problem)
    pts = near_boundary(region, 6)
    assert np.all(region.contains_points(pts))
    result = simulate(problem, pts)
    assert np.all(result.safe), result.min_tension
    assert np.all(result.min_tension >= problem.tension_limits.minimum)
    # The simulator's tensions are the statics' along one of its runs.
    run = trajectory(problem, pts[1])
    e = run.command_xyz[:, :2]
    G = problem.robot.gravity - run.command_xyz[:, 2]
    force = problem.robot.mass * np.column_stack([e, -G])
    want = np.array([own_tensions(problem.robot, p, f)
                     for p, f in zip(run.position_xyz[::50], force[::50], strict=True)])
    np.testing.assert_allclose(run.tension[::50], want, rtol=1e-9,
                               atol=1e-9 * np.abs(want).max())
    assert want.min() >= -1e-9 * np.abs(want).max()


# --------------------------------------------------------------------------- validation


def layout_doc(base: list | None = None, platform: list | None = None,
               com: list | None = None) -> dict:
    """Table I's document with the seed written out as points (or the given ones)."""
    doc = table1()
    A, B = seed_cable_points(A_SEED, B_SEED)
    r = doc["robot"]
    del r["base_half_edge"], r["platform_half_edge"]
    r["base"] = [list(p) for p in A] if base is None else base
    r["platform"] = [list(p) for p in B] if platform is None else platform
    if com is not None:
        r["center_of_mass"] = com
    return doc


def _seed_points() -> tuple[list, list]:
    A, B = seed_cable_points(A_SEED, B_SEED)
    return [list(p) for p in A], [list(p) for p in B]


def _two_heights(points: list, dz: float) -> list:
    return [[x, y, z + dz * (i % 2)] for i, (x, y, z) in enumerate(points)]


def _on_lines(half: float, offset: float) -> list:
    """Six points on two parallel lines y = 0 and y = offset."""
    return [[x, offset * (i % 2), 0.0] for i, x in enumerate(np.linspace(-half, half, 6))]


BASE, PLATFORM = _seed_points()
INVALID = {
    "base at two heights": (layout_doc(base=_two_heights(BASE, 0.1)),
                            r"^p\.toml: robot\.base: the base points are not at one height"),
    "platform at two heights": (layout_doc(platform=_two_heights(PLATFORM, 0.01)),
                                r"^p\.toml: robot\.platform: the platform points are not at "
                                r"one height"),
    "centre of mass off the plane": (layout_doc(com=[0.0, 0.0, 0.05]),
                                     r"^p\.toml: robot\.center_of_mass: center_of_mass\[2\] "
                                     r"must be 0,"),
    "platform points coincide": (layout_doc(platform=[[0.0, 0.0, 0.0]] * 6),
                                 r"^p\.toml: robot: the statics have no unique tensions"),
    "points on two parallel lines": (layout_doc(base=_on_lines(1.0, 0.3),
                                                platform=_on_lines(0.1, 0.03)),
                                     r"^p\.toml: robot: the statics have no unique tensions"),
    "five base points": (layout_doc(base=BASE[:5]),
                         r"^p\.toml: robot\.base must be a list of 6 points"),
    "a point of two coordinates": (layout_doc(platform=[p[:2] for p in PLATFORM]),
                                   r"^p\.toml: robot\.platform\[0\] must be a list of 3"),
    "both forms": ({**table1(), "robot": {**table1()["robot"], "base": BASE,
                                          "platform": PLATFORM}},
                   r"^p\.toml: robot must be the layout in one form: .* not both"),
    "only base": ({**table1(), "robot": {k: v for k, v in layout_doc()["robot"].items()
                                         if k != "platform"}},
                  r"^p\.toml: missing required key 'robot\.platform'$"),
}


@pytest.mark.parametrize("case", list(INVALID))
def test_layouts_the_exact_conditions_do_not_cover_are_refused(case: str) -> None:
    doc, message = INVALID[case]
    with pytest.raises(ProblemError, match=message):
        problem_from_dict(doc, "p.toml")


def test_the_seed_as_points_is_accepted() -> None:
    problem = problem_from_dict(layout_doc(com=[0.0, 0.0, 0.0]), "p.toml")
    assert problem.robot.base is not None and problem.robot.base_half_edge is None


def test_the_cli_exits_2_with_one_error_line(write_toml, capsys) -> None:
    doc, _ = INVALID["base at two heights"]
    path = write_toml(doc)
    code = main(["check", str(path)])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    lines = err.rstrip("\n").splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert "robot.base: the base points are not at one height" in lines[0]


# --------------------------------------------------------------------------- tension limits


def with_min_tension(problem: Problem, t_min: float) -> Problem:
    return dataclasses.replace(problem, tension_limits=TensionLimits(minimum=t_min))


def vertex_tensions(problem: Problem, method: str,
                    points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Brute force: per set-point, the smallest tension at the method's state vertices
    (own statics, through the oracle) in each closed orthant holding it; returns the
    lowest over those orthants and the highest (the orthant that serves it best)."""
    oracle = Oracle(problem, method)
    start = problem.motion.start_set_point
    lowest = np.full(len(points), np.inf)
    best = np.full(len(points), -np.inf)
    for q in itertools.product((1, -1), repeat=len(start)):
        inside = np.all(np.asarray(q) * (points - start) >= 0, axis=1)
        if inside.any():
            t = oracle.tensions(q, points[inside]).min(axis=(1, 2))
            lowest[inside] = np.minimum(lowest[inside], t)
            best[inside] = np.maximum(best[inside], t)
    return lowest, best


def start_threshold(problem: Problem, method: str) -> float:
    """The largest t_min for which the start is certified, by the documented sufficient
    condition, from own statics and own cable lengths: at the start set-point every state
    sits at the start p0, so with t_ij the statics' tensions there and ρ_i = L_i/d,
    cable i's condition N_ij ≥ s t_min/(m min_box ρ_i) reads
    t_min ≤ t_ij min_box ρ_i / ρ_i(p0), the minimum over the box of positions the
    orthant's motion can visit (the bounds' ``position_lo``, ``position_hi``)."""
    oracle = Oracle(problem, method)
    robot = problem.robot
    A, B = np.array(robot.base), np.array(robot.platform)
    offsets = A - B                                   # the cable vector is this minus p
    p0 = np.array(problem.motion.start)
    d0 = A[0, 2] - B[0, 2] - p0[2]
    rho0 = np.linalg.norm(offsets - p0, axis=1) / abs(d0)
    best = -np.inf
    for q in itertools.product((1, -1), repeat=problem.motion.dimension):
        bounds = oracle.bounds(q)
        lo, hi = bounds.position_lo, bounds.position_hi
        nearest = np.clip(offsets[:, :2], lo[:2], hi[:2])
        depth = hi[2] + B[0, 2] - A[0, 2]             # the deepest d = z + h − z_A
        rho_lo = np.hypot(1.0, np.linalg.norm(offsets[:, :2] - nearest, axis=1) / depth)
        t = oracle.tensions(q, problem.motion.start_set_point[None])[0]      # (V, 6)
        best = max(best, float(np.min(t * rho_lo / rho0)))
    return best


@pytest.mark.parametrize("method", ["paper", "phase"])
@pytest.mark.parametrize("layout", ["6-6", "3-3"])
def test_tension_limits_use_the_true_cable_lengths(layout: str, method: str) -> None:
    base = layout_problem(random_robot(8, layout), force=(3.0, 2.0, 0.0), method=method)
    start = base.motion.start_set_point
    lowest, best = (float(v[0]) for v in vertex_tensions(base, method, start[None]))
    threshold = start_threshold(base, method)
    assert 1.0 < threshold <= best                    # sufficient: never above the truth
    for factor, certified in ((0.99, True), (1.01, False)):
        region = certified_set(with_min_tension(base, factor * threshold))
        assert bool(region.contains_points(start[None])[0]) is certified, factor
    # The margin of a tiny box about the start is the brute-force minimum, from below
    # (there the positions visited are the start's, up to 1e-7 m).
    t_min = 0.5 * threshold
    problem = with_min_tension(base, t_min)
    region = certified_set(problem)
    tiny = Box(tuple((float(c) - 1e-7, float(c) + 1e-7) for c in start))
    low = margin(region, tiny).min_tension
    assert low is not None and lowest * (1 - 1e-4) <= low <= lowest * (1 + 1e-12)
    # A box certified with t_min: every brute-force and simulated tension reaches t_min,
    # and the certified margin is below both.
    half = 0.08
    while not contains(region, box := Box(tuple((float(c) - half, float(c) + half)
                                              for c in start))).certified:
        half /= 2
    assert half > 0.005
    answer = margin(region, box)
    assert answer.min_tension is not None and answer.min_tension >= t_min
    pts = box.sample_points(4)
    brute, _ = vertex_tensions(problem, method, pts)
    assert brute.min() >= t_min
    assert answer.min_tension <= brute.min() + 1e-9
    result = simulate(problem, pts[::3])
    assert np.all(result.safe)
    assert np.all(result.min_tension >= answer.min_tension - 1e-9)


# --------------------------------------------------------------------------- report


@pytest.mark.slow
def test_report_of_a_layout_problem_draws_and_lists_the_robot(tmp_path) -> None:
    name = "illustrative-robocrane-3-3-xy-F3"
    path = PROBLEMS / f"{name}.toml"
    robot = tomllib.loads(path.read_text(encoding="utf-8"))["robot"]
    assert main(["report", str(path), "-o", str(tmp_path), "-q"]) == 0
    folder = tmp_path / name
    assert b"<svg" in (folder / "robot.svg").read_bytes()
    text = (folder / "index.md").read_text(encoding="utf-8")

    def shown(point: list[float]) -> str:
        return r"\[" + ", ".join(f"{v:g}" for v in point) + r"\]"

    for key in ("base", "platform"):
        for i, point in enumerate(robot[key]):
            assert f"| robot.{key}\\[{i}\\] | {shown(point)} | m |" in text, (key, i)


# --------------------------------------------------------------------------- above the base


def test_a_start_with_the_platform_above_the_base_is_refused() -> None:
    """The base at z_A = 0.5 and the start at z0 = 0.3: d = z + h − z_A < 0, every
    cable would have to push (own statics), and the file is refused."""
    doc = layout_doc(base=[[x, y, 0.5] for x, y, _ in BASE])
    doc["motion"]["start"] = [0.0, 0.0, 0.3]
    robot = problem_from_dict(layout_doc(), "q.toml").robot
    raised = dataclasses.replace(robot, base=tuple((x, y, 0.5) for x, y, _ in robot.base))
    rest = own_tensions(raised, np.array([0.0, 0.0, 0.3]),
                        np.array([0.0, 0.0, -robot.mass * 9.81]))
    assert np.all(rest < 0)
    with pytest.raises(ProblemError, match=re.escape("p.toml: motion.start[2] must be >= 0.501")):
        problem_from_dict(doc, "p.toml")


def test_depths_with_the_platform_above_the_base_are_not_certified() -> None:
    """Platform points at h = −0.1 in the platform frame: a z set-point z_d = 0.05 puts
    them above the base (own statics: every cable pushes); the default depth range
    starts at 0.101 and nothing shallower is certified; asking for it is refused."""
    doc = layout_doc(platform=[[x, y, -0.1] for x, y, _ in PLATFORM], com=[0.0, 0.0, -0.1])
    doc["motion"] = {"kind": "z", "start": [0.0, 0.0, 1.0]}
    doc["requirements"]["region"] = {"box": [[0.9, 1.1]]}
    problem = problem_from_dict(doc, "p.toml")
    rest = own_tensions(problem.robot, np.array([0.0, 0.0, 0.05]),
                        np.array([0.0, 0.0, -problem.robot.mass * 9.81]))
    assert np.all(rest < 0)
    assert problem.motion.depth_range[0] == pytest.approx(0.101)
    region = certified_set(problem)
    assert not region.contains_points(np.array([[0.05], [0.1]])).any()
    doc["motion"]["depth_range"] = [0.05, 2.0]
    with pytest.raises(ProblemError, match=re.escape("motion.depth_range[0] must be >= 0.101")):
        problem_from_dict(doc, "p.toml")
