"""Consistency of the certified sets and their queries (issue #8).

Every motion kind (x, y, z, x-y, slices of x-y-z sets at several depths and
x-y-z boxes), every bound method, the shipped problems and a few random
variations of them, and random small task regions near and away from the
boundary.  The reference is brute force, written here and independent of the
sets' conditions: a set-point is certified by a method exactly when, in a
closed orthant of motion holding it, it satisfies the method's extra rows and
every state vertex of every phase of the method's bounds gives six cable
tensions ≥ 0 by the 6x6 statics solve (batched here, checked against
:func:`certify.robot.tensions_numeric`), with the force
m (e_x, e_y, −G) and no moment.  The oracle asks the method for the bounds of
the *problem* (for a slice, of the x-y-z problem at the point (x, y, depth)),
never the set's pieces.

Exact agreement is claimed only for tasks whose containment violation is
clearly negative or clearly positive (|violation| > :data:`CLEAR`); points
that lie on the set's boundary (projections, box corners, disc rims) are
tested with a small tension tolerance.

Regressions: defect 1 (a slice answering from other conditions than its own
points), defect 2 (an x-y-z set with every slice empty) and projections within
~1 mm of the set.  Regressions too: the slice at exactly the start depth (the
x-y motion's set, once the downward octant's only); the largest x-y-z box of a
set certified only in a thin band of depths, and a margin answer without a
number claimed certified.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import shapely
from brute_force import Oracle
from shapely.geometry import Polygon as ShapelyPolygon

import certify.queries.box as box_module
from certify.problem import Disturbance, Problem, Switching, load_problem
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
from certify.robot import tensions_numeric
from certify.sets import CertifiedSet, IntervalSet, PlanarSet, VolumeSet
from certify.shapes import Box, Polygon, Prism, TaskRegion
from certify.vocabulary import Status
from certify.workspace import certified_set

ROOT = Path(__file__).resolve().parents[2]
METHODS = ("paper", "tight", "phase")
#: Agreement is claimed exactly only for tasks with |violation| above this (m).
CLEAR = 1e-7
#: Tension slack (N) for set-points on the boundary of the set (projections, box
#: corners): the set's own tolerance is 1e-9 m.
BOUNDARY_SLACK = 1e-6
#: Depths of the slices tested, per x-y-z problem (the shipped one starts at z0 = 1,
#: the random one at z0 ≈ 1.09; 2.1 is outside the depth range [0.5, 2]).
SLICE_DEPTHS = {"xyz-F0": (0.6, 1.3, 2.1), "random-xyz": (0.85, 1.9)}
TASKS_PER_CASE = 6


# --------------------------------------------------------------------------- problems


def shipped(name: str) -> Problem:
    return load_problem(ROOT / "problems" / f"acc2004-table1-{name}.toml")


def perturbed(base: Problem, seed: int) -> Problem:
    """``base`` with mass, λ, η, force and start drawn within sensible ranges."""
    rng = np.random.default_rng(seed)
    lam, eta = rng.uniform(0.05, 0.3), rng.uniform(0.05, 0.5)
    start = (rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(0.8, 1.3))
    force = tuple(float(f) for f in rng.uniform(0.0, 4.0, 3))
    return replace(base, name=f"{base.name} (perturbed, seed {seed})",
                   robot=replace(base.robot, mass=rng.uniform(8.0, 16.0)),
                   controller=replace(base.controller, surface_slope=(lam,) * 6,
                                      reaching_rate=(eta,) * 6),
                   disturbance=Disturbance(force),  # type: ignore[arg-type]
                   motion=replace(base.motion, start=start))


@cache
def problem_named(name: str) -> Problem:
    """``"xy-F3"``: a shipped problem; ``"random-xy"``: a perturbed one;
    ``"layer-xy"``: a perturbed x-y problem under a boundary layer."""
    if name.startswith("random-"):
        kind = name.removeprefix("random-")
        seed = {"x": 11, "y": 12, "z": 13, "xy": 14, "xyz": 15}[kind]
        return perturbed(shipped(f"{kind}-F0"), seed)
    if name == "layer-xy":
        return perturbed(shipped("xy-F3"), 16).with_switching(
            Switching("boundary_layer", layer_width=0.05))
    return shipped(name)


@dataclass(frozen=True)
class Case:
    """One certified set: a problem, a method, and for x-y-z a slice depth or the
    whole set (``depth`` None)."""

    problem: str
    method: str
    depth: float | None = None

    @property
    def id(self) -> str:
        where = "" if self.depth is None else f"/z={self.depth:g}"
        if self.depth is None and problem_named(self.problem).motion.dimension == 3:
            where = "/volume"
        return f"{self.problem}/{self.method}{where}"

    @property
    def xyz(self) -> bool:
        return problem_named(self.problem).motion.dimension == 3


def all_cases() -> list[Case]:
    """Every shipped problem with every method; the random one-axis problems with one
    method each, the random x-y and x-y-z ones with several."""
    cases = []
    for name in [f"{k}-F{f}" for k in ("x", "y", "z", "xy") for f in (0, 3)]:
        cases += [Case(name, m) for m in METHODS]
    cases += [Case("random-x", "phase"), Case("random-y", "tight"), Case("random-z", "paper")]
    cases += [Case("random-xy", m) for m in METHODS]
    cases += [Case("layer-xy", m) for m in ("tight", "phase")]
    for name, methods in (("xyz-F0", METHODS), ("random-xyz", ("paper", "phase"))):
        for m in methods:
            cases += [Case(name, m, z) for z in SLICE_DEPTHS[name]]
            cases.append(Case(name, m))
    return cases


CASES = all_cases()


@cache
def whole_set(problem: str, method: str) -> CertifiedSet:
    return certified_set(problem_named(problem), method)


def region_of(case: Case) -> CertifiedSet:
    region = whole_set(case.problem, case.method)
    if case.depth is not None:
        assert isinstance(region, VolumeSet)
        return region.slice(case.depth)
    return region


def lift(case: Case, points: np.ndarray) -> np.ndarray:
    """Points of the case's set as set-points of its problem (a slice's get the depth)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if case.depth is None:
        return pts
    return np.column_stack([pts, np.full(len(pts), case.depth)])


# --------------------------------------------------------------------------- the oracle


@cache
def oracle_for(problem: str, method: str) -> Oracle:
    return Oracle(problem_named(problem), method)


def oracle_certifies(case: Case, points: np.ndarray, slack: float = 0.0) -> np.ndarray:
    return oracle_for(case.problem, case.method).certified(lift(case, points), slack)


def test_the_oracle_solves_the_statics_of_tensions_numeric() -> None:
    oracle = oracle_for("xyz-F0", "phase")
    point = np.array([[0.05, -0.1, 1.3]])
    ours = oracle.tensions((1, -1, 1), point)[0]
    states = np.vstack([ph.vertices_at(point)[0] for ph in oracle.bounds((1, -1, 1)).phases])
    assert len(states) == len(ours)
    m = oracle.problem.robot.mass
    for state, t in zip(states[::5], ours[::5], strict=True):
        force = m * np.array([state[3], state[4], -state[5]])
        assert np.allclose(tensions_numeric(oracle.problem.robot, state[:3], force), t,
                           rtol=1e-10, atol=1e-9)


# --------------------------------------------------------------------------- task regions


def _star(rng: np.random.Generator, centre: np.ndarray, size: float) -> Polygon:
    """A random simple polygon about ``centre``: sorted angles, random radii
    (star-shaped, often non-convex)."""
    n = int(rng.integers(3, 7))
    angles = np.sort(rng.uniform(0.0, 2 * np.pi, n))
    radii = size * rng.uniform(0.3, 1.0, n)
    pts = centre + np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])
    shape = ShapelyPolygon(pts)
    if not shape.is_valid or shape.area < 1e-3 * size**2:
        pts = centre + size * np.array([[-1.0, -1.0], [1.0, -0.5], [0.2, 1.0]])
    return Polygon(tuple((float(x), float(y)) for x, y in pts))


def _planar_centre(rng: np.random.Generator, region: PlanarSet | None,
                   start: np.ndarray, where: str) -> np.ndarray:
    shape = None if region is None else region.shape
    if shape is None or shape.is_empty:
        return start + rng.uniform(-0.3, 0.3, 2)
    xmin, ymin, xmax, ymax = shape.bounds
    if where == "inside":
        for _ in range(200):
            p = rng.uniform((xmin, ymin), (xmax, ymax))
            if shape.contains(shapely.Point(*p)):
                return p
    if where == "near":
        b = shape.boundary.interpolate(rng.uniform(0.0, 1.0), normalized=True)
        return np.array([b.x, b.y])
    pad = 0.2 * max(xmax - xmin, ymax - ymin)
    return rng.uniform((xmin - pad, ymin - pad), (xmax + pad, ymax + pad))


def _draw_planar(rng: np.random.Generator, region: PlanarSet | None, start: np.ndarray,
                 polygons: bool) -> Polygon | Box:
    where = rng.choice(["inside", "near", "near", "away"])
    size = 10 ** rng.uniform(-3.5, -1.3)
    centre = _planar_centre(rng, region, start, str(where))
    if where == "near":
        centre = centre + rng.normal(0.0, size, 2)
    if polygons and rng.uniform() < 0.4:
        return _star(rng, centre, size)
    half = size * rng.uniform(0.3, 1.0, 2)
    return Box(tuple((float(c - h), float(c + h)) for c, h in zip(centre, half, strict=True)))


def _draw_interval(rng: np.random.Generator, region: IntervalSet) -> Box:
    size = 10 ** rng.uniform(-3.5, -1.0)
    spans = region.intervals
    where = rng.choice(["inside", "near", "near", "away"])
    start = float(region.start[0])
    if not spans:
        centre = start + rng.uniform(-0.5, 0.5)
    else:
        lo, hi = spans[int(rng.integers(len(spans)))]
        lo_f = lo if np.isfinite(lo) else start - 1.0
        hi_f = hi if np.isfinite(hi) else start + 3.0
        if where == "inside":
            centre = rng.uniform(lo_f, hi_f)
        elif where == "near":
            ends = [e for e in (lo, hi) if np.isfinite(e)] or [start]
            centre = float(rng.choice(ends)) + rng.normal(0.0, size)
        else:
            centre = rng.uniform(lo_f - 0.3, hi_f + 0.3)
    if region.problem.motion.axes == (2,):
        centre = max(centre, 0.05 + size)
    half = size * rng.uniform(0.3, 1.0)
    return Box(((float(centre - half), float(centre + half)),))


def _draw_volume(rng: np.random.Generator, region: VolumeSet) -> Box | Prism:
    lo, hi = region.depth_range
    z0 = region.problem.motion.start[2]
    zc = z0 + rng.normal(0.0, 0.02) if rng.uniform() < 0.25 else rng.uniform(lo, min(hi, 2.0))
    hz = 10 ** rng.uniform(-3.0, -0.8)
    depth = (float(zc - hz), float(zc + hz))
    xy = _draw_planar(rng, _slice_near(region, float(np.clip(zc, lo, hi))), region.start[:2],
                      polygons=True)
    if isinstance(xy, Polygon):
        return Prism(xy, depth)
    return Box((*xy.bounds, depth))


@cache
def _slice_at(region: VolumeSet, depth: float) -> PlanarSet:
    return region.slice(depth)


def _slice_near(region: VolumeSet, depth: float) -> PlanarSet:
    """A slice within 0.125 m of ``depth`` (built once): where to draw a task's x-y."""
    lo, hi = region.depth_range
    return _slice_at(region, float(np.clip(np.round(depth * 4) / 4, lo, hi)))


def draw_task(rng: np.random.Generator, region: CertifiedSet) -> TaskRegion:
    if isinstance(region, IntervalSet):
        return _draw_interval(rng, region)
    if isinstance(region, VolumeSet):
        return _draw_volume(rng, region)
    assert isinstance(region, PlanarSet)
    return _draw_planar(rng, region, region.start, polygons=True)


@cache
def clear_tasks(case: Case) -> tuple[tuple[TaskRegion, float], ...]:
    """Random tasks of the case with |violation| > CLEAR, and their violations."""
    region = region_of(case)
    rng = np.random.default_rng(_seed(case.id))
    out: list[tuple[TaskRegion, float]] = []
    for _ in range(20 * TASKS_PER_CASE):
        task = draw_task(rng, region)
        v = region.violation(task)
        if abs(v) > CLEAR:
            out.append((task, float(v)))
        if len(out) == TASKS_PER_CASE:
            break
    assert len(out) == TASKS_PER_CASE
    return tuple(out)


def _seed(text: str) -> int:
    return int.from_bytes(text.encode(), "little") % (2**32 - 1)


def samples(task: TaskRegion, rng: np.random.Generator) -> np.ndarray:
    """A grid of the task (its corners and vertices included) and random points in it."""
    if isinstance(task, Box):
        grid = task.sample_points({1: 9, 2: 5, 3: 3}[task.dimension])
        rand = rng.uniform(task.lower, task.upper, (10, task.dimension))
        return np.vstack([grid, rand])
    if isinstance(task, Prism):
        return task.sample_points(4)
    return task.sample_points(6)


def candidate_points(case: Case, task: TaskRegion) -> np.ndarray:
    """Where a task's worst set-point can be: the vertices of its parts in each closed
    orthant about the start, each nudged a hair into its part (so that it lies
    strictly inside one orthant).  Computed here, independently of the sets' split."""
    start = region_of(case).start
    out = []
    if isinstance(task, Box):
        choices = [[lo, hi] + ([s] if lo < s < hi else [])
                   for (lo, hi), s in zip(task.bounds, start, strict=True)]
        for q in itertools.product((1, -1), repeat=len(start)):
            lo = np.where(np.array(q) > 0, np.maximum(task.lower, start), task.lower)
            hi = np.where(np.array(q) > 0, task.upper, np.minimum(task.upper, start))
            if not np.all(hi > lo):
                continue
            centre = 0.5 * (lo + hi)
            for corner in itertools.product(*choices):
                c = np.array(corner)
                if np.all((c >= lo) & (c <= hi)):
                    out.append(c + 1e-8 * (centre - c))
        return np.array(out)
    base = task.base if isinstance(task, Prism) else task
    shape = base.to_shapely()
    x0, y0 = start[:2]
    big = 10.0
    parts = []
    for qx, qy in itertools.product((1, -1), repeat=2):
        rect = (x0 if qx > 0 else x0 - big, y0 if qy > 0 else y0 - big,
                x0 + big if qx > 0 else x0, y0 + big if qy > 0 else y0)
        part = shape.intersection(shapely.box(*rect))
        for g in getattr(part, "geoms", [part]):
            if isinstance(g, ShapelyPolygon) and g.area > 0:
                centre = np.array(g.representative_point().coords[0])
                parts += [(v + 1e-8 * (centre - v)) for v in np.asarray(g.exterior.coords)]
    xy = np.array(parts)
    if not isinstance(task, Prism):
        return xy
    z_lo, z_hi = task.depth
    z0 = start[2]
    z_parts = [(a, b) for a, b in ((z_lo, min(z_hi, z0)), (max(z_lo, z0), z_hi)) if b > a]
    for a, b in z_parts:
        for z in (a, b):
            zn = z + 1e-8 * (0.5 * (a + b) - z)
            out.append(np.column_stack([xy, np.full(len(xy), zn)]))
    return np.vstack(out)


# --------------------------------------------------------------------------- contains / margin


def test_cases_cover_every_kind_and_method() -> None:
    kinds = {(region_of(c).kind, type(region_of(c)).__name__, c.depth is not None)
             for c in CASES}
    assert {k for k, _, _ in kinds} == {"x", "y", "z", "xy", "xyz"}
    assert ("xy", "PlanarSet", True) in kinds and ("xyz", "VolumeSet", False) in kinds
    assert {c.method for c in CASES} == set(METHODS)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_contains_agrees_with_point_membership_and_the_oracle(case: Case) -> None:
    region = region_of(case)
    rng = np.random.default_rng(_seed(case.id) + 1)
    verdicts = []
    for task, violation in clear_tasks(case):
        answer = contains(region, task)
        assert answer.certified == (violation < 0)
        assert answer.check()
        verdicts.append(answer.certified)
        if answer.certified:
            pts = samples(task, rng)
            assert np.all(task.contains_points(pts))
            assert np.all(region.contains_points(pts)), task
            assert np.all(oracle_certifies(case, pts)), task
            continue
        # Not certified: some set-point of the task is not, by brute force.
        cands = candidate_points(case, task)
        assert np.all(task.contains_points(cands, tol=1e-9))
        assert not np.all(oracle_certifies(case, cands)), task
        if answer.witness is not None:
            w = np.atleast_2d(answer.witness)
            assert task.contains_points(w, tol=1e-12)[0]
            assert not region.contains_points(w)[0]
            assert not oracle_certifies(case, w)[0], (task, answer.witness)
    if region.status is Status.CERTIFIED and (region.measure is None or region.measure > 0):
        assert any(verdicts) and not all(verdicts), "draw tasks on both sides"


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_margin_is_nonnegative_exactly_when_contains_certifies(case: Case) -> None:
    region = region_of(case)
    for task, violation in clear_tasks(case):
        answer = margin(region, task)
        assert answer.check()
        if answer.min_tension is None:
            # Outside the rows the method's bounds need: never certified.
            assert violation > 0
            assert answer.status is Status.NOT_CERTIFIED
            continue
        assert (answer.min_tension >= 0) == (violation < 0), (task, answer.min_tension)
        assert (answer.status is Status.CERTIFIED) == (violation < 0)


# --------------------------------------------------------------------------- boxes, projections


@pytest.fixture
def few_box_depths(monkeypatch: pytest.MonkeyPatch) -> None:
    """The x-y-z largest box searches a grid of depth pairs; two depths (one pair, the
    whole depth range) keep it fast (the box is certified for any grid)."""
    monkeypatch.setattr(box_module, "BOX_DEPTHS", 2)


#: Largest boxes (9 convex problems per x-y set, and per depth pair of an x-y-z one):
#: every one-axis case and shipped x-y case, one per other x-y problem, three slices
#: and two x-y-z sets.
BOX_CASES = [c for c in CASES if c.depth is None and not c.xyz and (
    problem_named(c.problem).motion.dimension == 1 or not c.problem.startswith(("random",
                                                                                 "layer")))]
BOX_CASES += [Case("random-xy", "phase"), Case("layer-xy", "tight"),
              Case("xyz-F0", "paper", 0.6), Case("xyz-F0", "phase", 0.6),
              Case("xyz-F0", "tight", 2.1), Case("random-xyz", "paper", 1.9),
              Case("xyz-F0", "paper"), Case("random-xyz", "paper")]
#: The x-y-z geometry cases of the projection and disc tests.
GEOMETRY_CASES = [c for c in CASES if not c.xyz or c.depth in (0.6, 2.1, 1.9)]


@pytest.mark.parametrize("case", BOX_CASES, ids=lambda c: c.id)
def test_largest_box_is_certified(case: Case, few_box_depths: None) -> None:
    region = region_of(case)
    answer = largest_box(region)
    assert answer.check()
    if region.status is Status.EMPTY:
        assert answer.status is Status.EMPTY and answer.lower is None
        return
    if region.status is Status.UNBOUNDED and not isinstance(region, VolumeSet):
        assert answer.status is Status.UNBOUNDED
        return
    assert answer.status is Status.CERTIFIED
    box = answer.as_task()
    assert box is not None and np.all(answer.upper > answer.lower)
    assert contains(region, box).certified
    rng = np.random.default_rng(_seed(case.id) + 2)
    pts = np.vstack([samples(box, rng), box.sample_points(2)])
    assert np.all(region.contains_points(pts))
    assert np.all(oracle_certifies(case, pts, slack=BOUNDARY_SLACK))
    if isinstance(region, VolumeSet):
        # The region summary and the largest box agree on the set's status.
        assert region_summary(region).status is Status.CERTIFIED


@pytest.mark.parametrize("case", GEOMETRY_CASES, ids=lambda c: c.id)
def test_project_and_chebyshev_answers_are_certified(case: Case) -> None:
    region = region_of(case)
    rng = np.random.default_rng(_seed(case.id) + 3)
    d = region.dimension
    disc = chebyshev(region)
    assert disc.check()
    if region.status is Status.CERTIFIED and region.measure:
        assert disc.status is Status.CERTIFIED and disc.center is not None
        angles = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
        rim = (disc.center + (disc.radius or 0.0) * (1 - 1e-9)
               * (np.column_stack([np.cos(angles), np.sin(angles)]) if d == 2
                  else np.array([[-1.0], [1.0]])))
        assert np.all(region.contains_points(np.vstack([disc.center, rim])))
        assert np.all(oracle_certifies(case, rim, slack=BOUNDARY_SLACK))
    requests = requests_for(region, rng)
    for requested in requests:
        answer = project(region, requested)
        assert answer.check()
        if region.status is Status.EMPTY:
            assert answer.status is Status.EMPTY and answer.point is None
            continue
        assert answer.status is Status.CERTIFIED and answer.point is not None
        assert answer.distance == pytest.approx(np.linalg.norm(answer.point - requested),
                                                abs=1e-9)
        assert region.contains_points(answer.point)[0]
        assert oracle_certifies(case, answer.point, slack=BOUNDARY_SLACK)[0]
        # No certified set-point of a grid about the request is nearer.
        r = answer.distance
        if r > 1e-3:
            grid = (np.stack(np.meshgrid(*[np.linspace(-r, r, 21)] * d), -1).reshape(-1, d)
                    + requested)
            near = grid[np.linalg.norm(grid - requested, axis=1) < r * (1 - 1e-6)]
            assert not np.any(region.contains_points(near))
            assert not np.any(oracle_certifies(case, near[::9]))


def requests_for(region: CertifiedSet, rng: np.random.Generator) -> list[np.ndarray]:
    """Set-points to project: one inside, random ones, and for polygons one just
    outside (10 µm to 1 mm from the set)."""
    d, start = region.dimension, region.start
    if isinstance(region, IntervalSet):
        out = [start + rng.normal(0.0, 0.3, 1) for _ in range(3)]
        ends = [e for span in region.intervals for e in span if np.isfinite(e)]
        return out + [np.array([e + s]) for e in ends[:2] for s in (-1e-4, 1e-5)]
    assert isinstance(region, PlanarSet)
    if region.shape.is_empty:
        return [start + rng.normal(0.0, 0.3, d) for _ in range(2)]
    out = [_planar_centre(rng, region, start, "inside"), start + rng.normal(0.0, 0.3, d)]
    b = np.asarray(region.shape.boundary.interpolate(rng.uniform(), normalized=True).coords[0])
    centre = np.asarray(region.shape.centroid.coords[0])
    out.append(b + 10 ** rng.uniform(-5, -3) * (b - centre) / np.linalg.norm(b - centre))
    return out


@pytest.mark.parametrize(("case", "requested"), [
    (Case("xy-F0", "paper"), (-0.22514923, 0.05500197)),
    (Case("xy-F3", "tight"), (-0.08721453, -0.20003326)),
    (Case("xy-F3", "phase"), (-0.0930003, -0.21022692)),
], ids=lambda v: v.id if isinstance(v, Case) else "at({:.4f},{:.4f})".format(*v))
def test_project_near_the_boundary(case: Case, requested: tuple[float, float]) -> None:
    """Requests 9-11 µm from the set: minimising the squared distance, Clarabel's
    optimum was ~3.5x too far (3.8e-5 m for 1.08e-5 m) and its own check failed."""
    region = region_of(case)
    assert isinstance(region, PlanarSet)
    req = np.array(requested)
    answer = project(region, req)
    assert answer.status is Status.CERTIFIED and answer.point is not None
    assert oracle_certifies(case, answer.point, slack=BOUNDARY_SLACK)[0]
    true = region.shape.distance(shapely.Point(*req))
    assert answer.distance == pytest.approx(true, abs=1e-6)
    assert answer.check()


# --------------------------------------------------------------------------- robustness


def varied_region(case: Case, problem: Problem) -> CertifiedSet:
    region = certified_set(problem, case.method)
    if case.depth is not None:
        assert isinstance(region, VolumeSet)
        return region.slice(case.depth)
    return region


def direction_of(problem: Problem) -> np.ndarray:
    f = np.asarray(problem.disturbance.force, dtype=float)
    if f.max() > 0:
        return f / f.max()
    return np.array([1.0 if j in problem.motion.axes else 0.0 for j in range(3)])


#: One problem per motion kind and method, for the parameter searches (each runs
#: ~100 containment tests on varied problems).
ROBUST_CASES = [c for c in CASES if (c.problem, c.depth) in {
    ("random-xy", None), ("xyz-F0", 1.3), ("xyz-F0", None)}]
ROBUST_CASES += [Case("x-F3", "paper"), Case("random-y", "tight"), Case("z-F3", "phase"),
                 Case("xy-F3", "tight")]


@pytest.mark.parametrize("case", ROBUST_CASES, ids=lambda c: c.id)
def test_max_eta_and_max_disturbance_are_the_certified_edge(case: Case) -> None:
    region = region_of(case)
    problem = region.problem
    # The problem's own requirement region where it fits the set, else a random task
    # (certified if one was drawn).
    req = problem.requirements.region
    if req is not None and req.dimension == region.dimension and not case.problem.startswith(
            "random-"):
        tasks = [req]
    else:
        tasks = [t for t, v in clear_tasks(case) if v < 0][:1] or [clear_tasks(case)[0][0]]
    fhat = direction_of(problem)
    for task in tasks:
        eta = max_eta(region, task)
        assert eta.check()
        if eta.status is Status.CERTIFIED:
            assert eta.eta is not None
            below = varied_region(case, problem.with_reaching_rate(0.999 * eta.eta))
            above = varied_region(case, problem.with_reaching_rate(1.001 * eta.eta))
            assert contains(below, task).certified
            assert not contains(above, task).certified
        dist = max_disturbance(region, task)
        assert dist.check()
        assert np.allclose(dist.direction, fhat)
        if dist.status is Status.CERTIFIED:
            assert dist.scale is not None
            below = varied_region(case, problem.with_force(tuple(0.999 * dist.scale * fhat)))
            above = varied_region(case, problem.with_force(tuple(1.001 * dist.scale * fhat)))
            assert contains(below, task).certified
            assert not contains(above, task).certified
        if contains(region, task).certified:
            assert eta.status in (Status.CERTIFIED, Status.UNBOUNDED)
            assert dist.status in (Status.CERTIFIED, Status.UNBOUNDED)


# --------------------------------------------------------------------------- slice regressions


XYZ = "xyz-F0"


def bisect(holds: Callable[[float], bool], lo: float, hi: float) -> float:
    assert holds(lo) and not holds(hi)
    while hi - lo > 1e-7 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if holds(mid) else (lo, mid)
    return lo


def corners_certified(problem: Problem, method: str, corners: np.ndarray,
                      orthant: tuple[int, ...]) -> bool:
    """The brute-force oracle on a task's corners, all in one closed orthant (the
    piece of that orthant must hold them: a box is certified by its corners)."""
    oracle = Oracle(problem, method)
    return bool(np.all(oracle.certified_in(orthant, corners)))


@pytest.mark.parametrize("method", ["paper", "tight"])
def test_slice_contains_agrees_with_its_point_membership(method: str) -> None:
    """Defect 1: a slice's containment used other conditions than its points."""
    sl = whole_set(XYZ, method).slice(0.6)  # type: ignore[attr-defined]
    c, h = np.array([0.0304, -0.2277]), 1e-4
    box = Box(((c[0] - h, c[0] + h), (c[1] - h, c[1] + h)))
    corners = box.sample_points(2)
    inside = sl.contains_points(corners)
    brute = oracle_certifies(Case(XYZ, method, 0.6), corners)
    assert np.array_equal(inside, brute)
    answer = contains(sl, box)
    assert answer.certified == bool(np.all(inside))
    assert not answer.certified
    assert answer.check()


def test_slice_max_eta_and_disturbance_are_the_slices_own() -> None:
    """Defect 1: at z = 0.5 over [0, 0.05]², paper: η* ≈ 1.21 (not 2.41) and
    s* ≈ 4.14 (not 9.01), the values brute force gives at that depth."""
    problem = problem_named(XYZ)
    sl = whole_set(XYZ, "paper").slice(0.5)  # type: ignore[attr-defined]
    box = Box(((0.0, 0.05), (0.0, 0.05)))
    corners = np.column_stack([box.sample_points(2), np.full(4, 0.5)])
    octant = (1, 1, -1)  # the box is in the first quadrant, the depth above the start
    fhat = direction_of(problem)
    eta_ref = bisect(lambda e: corners_certified(problem.with_reaching_rate(e), "paper",
                                                 corners, octant), 1e-3, 100.0)
    scale_ref = bisect(lambda s: corners_certified(problem.with_force(tuple(s * fhat)),
                                                   "paper", corners, octant), 0.0, 100.0)
    assert eta_ref == pytest.approx(1.21, abs=0.01)
    assert scale_ref == pytest.approx(4.14, abs=0.01)
    eta = max_eta(sl, box)
    dist = max_disturbance(sl, box)
    assert eta.status is Status.CERTIFIED and dist.status is Status.CERTIFIED
    assert eta.eta == pytest.approx(eta_ref, rel=1e-3)
    assert dist.scale == pytest.approx(scale_ref, rel=1e-3)
    assert eta.check() and dist.check()


# --------------------------------------------------------------------------- empty x-y-z


@pytest.mark.parametrize("method", ["paper"])
def test_xyz_set_with_every_slice_empty_is_empty_everywhere(method: str,
                                                            few_box_depths: None) -> None:
    """Defect 2: a set with no certified slice is EMPTY, and the region summary and
    the largest box say so too."""
    problem = problem_named(XYZ).with_force((60.0, 60.0, 60.0))
    region = certified_set(problem, method)
    assert isinstance(region, VolumeSet)
    assert region.status is Status.EMPTY
    summary = region_summary(region)
    assert summary.status is Status.EMPTY and summary.check()
    assert all(not a for a in summary.slice_areas)
    box = largest_box(region)
    assert box.status is Status.EMPTY and box.lower is None and box.check()
    # Brute force agrees: nothing certified on a grid of set-points.
    grid = np.stack(np.meshgrid(np.linspace(-0.2, 0.2, 3), np.linspace(-0.2, 0.2, 3),
                                np.linspace(0.5, 2.0, 4)), -1).reshape(-1, 3)
    assert not np.any(Oracle(problem, method).certified(grid))
    assert not np.any(region.contains_points(grid))


def test_slice_at_the_start_depth_holds_the_sets_points_there() -> None:
    """At z_d = z0 the z axis starts on its surface: the slice is the x-y motion's set,
    which holds what the upward octant certifies there (it once took the downward
    octant only), and the set's own membership at z0 agrees with it."""
    region = whole_set(XYZ, "paper")
    assert isinstance(region, VolumeSet)
    z0 = region.problem.motion.start[2]
    point = np.array([-0.19153957, 0.11305067])
    lifted = np.array([[*point, z0]])
    assert region.contains_points(lifted)[0]
    assert oracle_for(XYZ, "paper").certified(lifted)[0]
    assert region.slice(z0).contains_points(point)[0]


def thin_xyz_problem() -> Problem:
    """xyz-F0 with a stiff, fast vertical axis (λ_z = 10, η_z = 12 > g): no downward
    set-point is certified, upward ones only within g/λ_z² ≈ 0.1 m of the start depth,
    so the certified depths are about [0.9, 1) — between the depths a coarse grid
    over [0.5, 2] visits."""
    problem = problem_named(XYZ)
    c = problem.controller
    return replace(problem, controller=replace(
        c, surface_slope=(0.1, 0.1, 10.0, *c.surface_slope[3:]),
        reaching_rate=(0.1, 0.1, 12.0, *c.reaching_rate[3:])))


def test_largest_box_of_a_thin_xyz_set_agrees_with_its_summary(few_box_depths: None) -> None:
    problem = thin_xyz_problem()
    region = certified_set(problem, "paper")
    box = Box(((0.0, 0.01), (0.0, 0.01), (0.93, 0.99)))
    assert contains(region, box).certified
    assert np.all(Oracle(problem, "paper").certified(box.sample_points(3)))
    assert region_summary(region).status is Status.CERTIFIED
    answer = largest_box(region)
    assert answer.status is Status.CERTIFIED, answer.status
    assert answer.check()
