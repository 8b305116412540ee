"""Every answer's ``check()`` recomputes something independent (defect 6).

For each kind of answer and each kind of certified set where the query exists
(intervals, polygons, a slice of an x-y-z set, an x-y-z set), ``check()`` is
True on the real answer and False on a tampered one: a copy made with
:func:`dataclasses.replace` whose number, point, verdict or witness is wrong.
"""

from __future__ import annotations

from dataclasses import replace
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import certify.queries.box as box_module
from certify.errors import CertifyError
from certify.problem import load_problem
from certify.queries import (
    Answer,
    chebyshev,
    contains,
    largest_box,
    margin,
    max_disturbance,
    max_eta,
    project,
    region_summary,
)
from certify.sets import CertifiedSet, IntervalSet, PlanarSet, VolumeSet
from certify.shapes import Box, Polygon, TaskRegion
from certify.vocabulary import Status
from certify.workspace import certified_set

ROOT = Path(__file__).resolve().parents[2]

#: kind -> (problem, method, slice depth or None).  Methods vary across kinds.
SETS = {
    "interval": ("x-F3", "paper", None),
    "interval-z": ("z-F3", "tight", None),
    "planar": ("xy-F3", "paper", None),
    "planar-phase": ("xy-F0", "phase", None),
    "slice": ("xyz-F0", "tight", 1.3),
    "slice-above": ("xyz-F0", "paper", 0.5),
    "volume": ("xyz-F0", "paper", None),
}
KINDS = tuple(SETS)
BOUNDED_2D = ("planar", "planar-phase", "slice", "slice-above")

#: kind -> (a task well inside the set, a task far outside it).
TASKS: dict[str, tuple[TaskRegion, TaskRegion]] = {
    "interval": (Box(((-0.05, 0.05),)), Box(((-0.5, 0.5),))),
    "interval-z": (Box(((1.0, 3.0),)), Box(((-0.5, 0.5),))),
    "planar": (Box(((0.0, 0.05), (0.0, 0.05))), Box(((-0.4, 0.4), (-0.4, 0.4)))),
    "planar-phase": (Polygon(((-0.05, -0.05), (0.06, -0.02), (0.0, 0.07))),
                     Polygon(((-0.4, -0.4), (0.4, -0.3), (0.1, 0.5)))),
    "slice": (Box(((0.0, 0.05), (0.0, 0.05))), Box(((-0.4, 0.4), (-0.4, 0.4)))),
    "slice-above": (Box(((0.0, 0.05), (0.0, 0.05))), Box(((-0.4, 0.4), (-0.4, 0.4)))),
    "volume": (Box(((0.0, 0.05), (0.0, 0.05), (1.0, 1.5))),
               Box(((-0.4, 0.4), (-0.4, 0.4), (0.8, 1.6)))),
}


@cache
def region(kind: str) -> CertifiedSet:
    name, method, depth = SETS[kind]
    whole = certified_set(load_problem(ROOT / "problems" / f"acc2004-table1-{name}.toml"),
                          method)
    if depth is None:
        return whole
    assert isinstance(whole, VolumeSet)
    return whole.slice(depth)


def inside(kind: str) -> TaskRegion:
    return TASKS[kind][0]


def outside(kind: str) -> TaskRegion:
    return TASKS[kind][1]


def centre_of(task: TaskRegion) -> np.ndarray:
    if isinstance(task, Box):
        return 0.5 * (task.lower + task.upper)
    assert isinstance(task, Polygon)
    return np.asarray(task.vertices, dtype=float).mean(axis=0)


def assert_checks(real: Answer, *tampered: Answer) -> None:
    assert real.check(), real
    for fake in tampered:
        assert not fake.check(), fake


@pytest.fixture
def few_box_depths(monkeypatch: pytest.MonkeyPatch) -> None:
    """One depth pair for the x-y-z largest box (the answer is certified for any grid)."""
    monkeypatch.setattr(box_module, "BOX_DEPTHS", 2)


def test_the_sets_are_of_the_kinds_named() -> None:
    assert isinstance(region("interval"), IntervalSet)
    assert region("interval-z").status is Status.UNBOUNDED
    assert all(isinstance(region(k), PlanarSet) for k in BOUNDED_2D)
    assert region("slice").depth == 1.3 and region("planar").depth is None
    assert isinstance(region("volume"), VolumeSet)
    for kind in KINDS:
        assert contains(region(kind), inside(kind)).certified, kind
        assert not contains(region(kind), outside(kind)).certified, kind


# --------------------------------------------------------------------------- region


@pytest.mark.parametrize("kind", ["interval", *BOUNDED_2D])
def test_region_answer_area(kind: str) -> None:
    answer = region_summary(region(kind))
    assert answer.status is Status.CERTIFIED and answer.area
    assert_checks(answer, replace(answer, area=answer.area * 1.1),
                  replace(answer, area=answer.area * 0.9))


def test_interval_region_answer_ends() -> None:
    answer = region_summary(region("interval"))
    (lo, hi), = answer.intervals
    grown = ((lo, hi + 1e-3),)
    shrunk = ((lo + 1e-3, hi),)
    assert_checks(answer, replace(answer, intervals=grown, area=hi + 1e-3 - lo),
                  replace(answer, intervals=shrunk, area=hi - lo - 1e-3))


def test_unbounded_interval_region_answer() -> None:
    answer = region_summary(region("interval-z"))
    assert answer.status is Status.UNBOUNDED and answer.area is None
    assert_checks(answer, replace(answer, area=1.0))


def test_volume_region_answer_slice_areas() -> None:
    answer = region_summary(region("volume"))
    assert answer.status is Status.CERTIFIED
    areas = answer.slice_areas
    assert any(areas)
    grown = tuple(None if a is None else a * 1.1 for a in areas)
    one = (areas[0] * 1.1 if areas[0] else 0.01, *areas[1:])
    assert_checks(answer, replace(answer, slice_areas=grown), replace(answer, slice_areas=one),
                  replace(answer, status=Status.EMPTY))


def test_empty_volume_region_answer_claimed_certified() -> None:
    problem = region("volume").problem.with_force((60.0, 60.0, 60.0))
    empty = certified_set(problem, "paper")
    answer = region_summary(empty, depths=np.array([0.8, 1.2]))
    assert answer.status is Status.EMPTY
    assert_checks(answer, replace(answer, status=Status.CERTIFIED),
                  replace(answer, slice_areas=(0.01, 0.0)))


# --------------------------------------------------------------------------- chebyshev


@pytest.mark.parametrize("kind", ["interval", *BOUNDED_2D])
def test_chebyshev_answer(kind: str) -> None:
    answer = chebyshev(region(kind))
    assert answer.status is Status.CERTIFIED
    assert answer.center is not None and answer.radius
    far = answer.center + 10.0  # far outside the set on every axis
    assert not region(kind).contains_points(far)[0]
    assert_checks(answer, replace(answer, radius=2 * answer.radius),
                  replace(answer, center=far),
                  replace(answer, radius=-answer.radius),
                  replace(answer, center=None, radius=None))


def test_chebyshev_of_an_unbounded_interval_claims_no_number() -> None:
    answer = chebyshev(region("interval-z"))
    assert answer.status is Status.UNBOUNDED and answer.center is None
    assert_checks(answer, replace(answer, status=Status.CERTIFIED))


def test_chebyshev_and_project_are_not_defined_for_a_volume() -> None:
    with pytest.raises(CertifyError):
        chebyshev(region("volume"))
    with pytest.raises(CertifyError):
        project(region("volume"), np.zeros(3))


# --------------------------------------------------------------------------- box


def grown(lower: np.ndarray, upper: np.ndarray, factor: float) -> tuple[np.ndarray, np.ndarray]:
    centre, half = 0.5 * (lower + upper), 0.5 * (upper - lower)
    return centre - factor * half, centre + factor * half


@pytest.mark.parametrize("kind", ["interval", *BOUNDED_2D, "volume"])
def test_box_answer(kind: str, few_box_depths: None) -> None:
    answer = largest_box(region(kind))
    assert answer.status is Status.CERTIFIED
    assert answer.lower is not None and answer.upper is not None
    lo, hi = grown(answer.lower, answer.upper, 1.1)
    assert_checks(answer, replace(answer, lower=lo, upper=hi),
                  replace(answer, lower=answer.upper, upper=answer.lower),
                  replace(answer, lower=None, upper=None))


def test_box_of_an_empty_volume_claimed_certified(few_box_depths: None) -> None:
    problem = region("volume").problem.with_force((60.0, 60.0, 60.0))
    answer = largest_box(certified_set(problem, "paper"))
    assert answer.status is Status.EMPTY
    assert_checks(answer, replace(answer, status=Status.CERTIFIED))


# --------------------------------------------------------------------------- project


@pytest.mark.parametrize("kind", ["interval", *BOUNDED_2D])
def test_project_answer(kind: str) -> None:
    reg = region(kind)
    requested = reg.start + 0.6  # outside the set, more than 1 cm from it
    answer = project(reg, requested)
    assert answer.status is Status.CERTIFIED and answer.point is not None
    assert answer.distance and answer.distance > 1e-2
    other = chebyshev(reg).center  # a certified set-point, not the nearest
    assert other is not None
    assert_checks(answer,
                  replace(answer, point=requested, distance=0.0),
                  replace(answer, point=requested + 1.0,
                          distance=float(np.linalg.norm(np.ones(reg.dimension)))),
                  replace(answer, distance=answer.distance + 0.01),
                  replace(answer, distance=0.5 * answer.distance),
                  replace(answer, point=other,
                          distance=float(np.linalg.norm(other - requested))))


@pytest.mark.parametrize("kind", ["interval", *BOUNDED_2D])
def test_project_of_a_certified_point(kind: str) -> None:
    reg = region(kind)
    requested = centre_of(inside(kind))
    answer = project(reg, requested)
    assert answer.distance == 0.0
    assert_checks(answer, replace(answer, distance=0.01),
                  replace(answer, point=requested + 0.01,
                          distance=float(np.linalg.norm(np.full(reg.dimension, 0.01)))))


# --------------------------------------------------------------------------- contains


@pytest.mark.parametrize("kind", KINDS)
def test_contains_answer(kind: str) -> None:
    reg = region(kind)
    yes = contains(reg, inside(kind))
    no = contains(reg, outside(kind))
    assert yes.certified and not no.certified and no.witness is not None
    certified_point = centre_of(inside(kind))
    assert reg.contains_points(certified_point)[0]
    assert_checks(yes, replace(yes, certified=False, status=Status.NOT_CERTIFIED,
                               witness=certified_point),
                  replace(yes, certified=False, status=Status.NOT_CERTIFIED, witness=None))
    assert_checks(no, replace(no, certified=True, status=Status.CERTIFIED, witness=None),
                  replace(no, witness=certified_point))


# --------------------------------------------------------------------------- margin


@pytest.mark.parametrize("kind", KINDS)
def test_margin_answer(kind: str) -> None:
    answer = margin(region(kind), inside(kind))
    assert answer.status is Status.CERTIFIED
    assert answer.min_tension is not None and answer.min_tension >= 0
    assert_checks(answer, replace(answer, min_tension=answer.min_tension + 1.0),
                  replace(answer, status=Status.NOT_CERTIFIED))


#: Tasks inside the reach (the hexagon, the depth range) but not certified.
WITHIN_REACH = {"planar": Box(((-0.2, 0.2), (-0.2, 0.2))),
                "volume": Box(((-0.2, 0.2), (-0.2, 0.2), (0.8, 1.6)))}


@pytest.mark.parametrize("kind", ["planar", "volume"])
def test_margin_answer_of_a_task_not_certified(kind: str) -> None:
    answer = margin(region(kind), WITHIN_REACH[kind])
    assert answer.status is Status.NOT_CERTIFIED
    assert answer.min_tension is not None and answer.min_tension < 0
    assert_checks(answer, replace(answer, min_tension=answer.min_tension + 1.0),
                  replace(answer, status=Status.CERTIFIED),
                  replace(answer, min_tension=0.0, status=Status.CERTIFIED))


@pytest.mark.parametrize("kind", ["planar", "volume"])
def test_margin_answer_beyond_the_reach(kind: str) -> None:
    answer = margin(region(kind), outside(kind))
    assert answer.status is Status.NOT_CERTIFIED and answer.min_tension is None
    inner = inside(kind)
    assert_checks(answer, replace(answer, task=inner))


@pytest.mark.parametrize("kind", ["planar", "volume"])
def test_margin_answer_beyond_the_reach_claimed_certified(kind: str) -> None:
    answer = margin(region(kind), outside(kind))
    assert answer.status is Status.NOT_CERTIFIED and answer.min_tension is None
    assert_checks(answer, replace(answer, status=Status.CERTIFIED))


# --------------------------------------------------------------------------- robustness


@pytest.mark.parametrize("kind", KINDS)
def test_max_eta_answer(kind: str) -> None:
    answer = max_eta(region(kind), inside(kind))
    assert answer.status is Status.CERTIFIED and answer.eta
    assert_checks(answer, replace(answer, eta=answer.eta * 1.01),
                  replace(answer, eta=answer.eta * 0.5))


@pytest.mark.parametrize("kind", KINDS)
def test_max_disturbance_answer(kind: str) -> None:
    answer = max_disturbance(region(kind), inside(kind))
    assert answer.status is Status.CERTIFIED and answer.scale
    assert_checks(answer, replace(answer, scale=answer.scale * 1.01),
                  replace(answer, scale=answer.scale * 0.5))


@pytest.mark.parametrize("kind", ["planar", "volume"])
def test_robustness_answers_of_a_task_never_certified(kind: str) -> None:
    task = outside(kind)
    eta = max_eta(region(kind), task)
    dist = max_disturbance(region(kind), task)
    assert eta.status is Status.NOT_CERTIFIED and eta.eta is None
    assert dist.status is Status.NOT_CERTIFIED and dist.scale is None
    assert_checks(eta, replace(eta, status=Status.UNBOUNDED))
    assert_checks(dist, replace(dist, status=Status.UNBOUNDED))
