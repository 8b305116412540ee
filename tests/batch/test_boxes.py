"""The largest box of many x-y designs at once (``certify.batch.boxes``) against the
single path's nine Clarabel solves, design by design, and against the set itself:
every box it reports is certified point by point, and grown a hair it is not."""

from __future__ import annotations

import numpy as np
import pytest
from factories import assert_metric_equals_single_path, shipped

from certify.batch.boxes import QuadrantPiece, largest_boxes
from certify.batch.fast import method_pieces
from certify.batch.stacked import Designs
from certify.overrides import with_overrides
from certify.problem import load_problem
from certify.queries import largest_box
from certify.shapes import Box
from certify.workspace import certified_set

XY = ["acc2004-table1-xy-F3", "illustrative-rectangular-frame-xy-F3",
      "illustrative-robocrane-3-3-xy-F3"]


def xy_designs(seed: int, n: int, force: float = 4.0) -> dict[str, list[float]]:
    """Mass, λ, η and both horizontal force bounds drawn uniformly: sets from empty to
    large, boxes across, beside and away from the start."""
    rng = np.random.default_rng(seed)
    return {"robot.mass": list(rng.uniform(2.0, 12.0, n)),
            "controller.lambda": list(rng.uniform(0.3, 4.0, n)),
            "controller.eta": list(rng.uniform(0.05, 3.0, n)),
            "disturbance.force[0]": list(rng.uniform(0.0, force, n)),
            "disturbance.force[1]": list(rng.uniform(0.0, force, n))}


@pytest.mark.parametrize("method", ["paper", "tight", "phase"])
@pytest.mark.parametrize("stem", XY)
def test_box_area_of_many_xy_designs_equals_the_single_problem_path(stem, method):
    decided = assert_metric_equals_single_path("box_area", load_problem(shipped(stem)),
                                               xy_designs(3, 24), method)
    assert decided.mean() >= 0.9


@pytest.mark.parametrize("switching", [
    {"certify.switching": "boundary_layer", "certify.layer_width": 0.02},
    {"certify.switching": "sampled", "certify.sample_time": 0.0002}])
def test_box_area_under_other_switching_equals_the_single_problem_path(switching):
    n = 20
    overrides = xy_designs(5, n) | {k: [v] * n for k, v in switching.items()}
    decided = assert_metric_equals_single_path(
        "box_area", load_problem(shipped("illustrative-robocrane-3-3-xy-F3")), overrides,
        "tight")
    assert decided.mean() >= 0.9


def stacked_boxes(problems):
    designs = Designs.of(problems)
    pieces = method_pieces(designs, problems[0].motion.axes, str(problems[0].method))
    nonempty = np.any([p.shape.count >= 3 for p in pieces], axis=0)
    return largest_boxes(pieces[0].bounds.start, [
        QuadrantPiece.of(p.bounds.quadrant, p.shape, p.rows) for p in pieces], nonempty)


@pytest.mark.parametrize("stem", XY)
def test_every_stacked_box_is_certified_and_grown_a_hair_is_not(stem):
    # the box is verified against the pieces' conditions: each of its points on a grid
    # is certified by the single path's set; the largest box touches the boundary, so
    # pushed out by 1e-6 of its size on every side the set's exact test fails it
    base = load_problem(shipped(stem))
    overrides = xy_designs(9, 30, force=2.0)
    problems = [with_overrides(base, {p: v[i] for p, v in overrides.items()}).with_method("tight")
                for i in range(30)]
    boxes = stacked_boxes(problems)
    checked = 0
    for i in np.flatnonzero(boxes.decided):
        region = certified_set(problems[i])
        lo, hi = boxes.lower[i], boxes.upper[i]
        grid = np.stack(np.meshgrid(*[np.linspace(a, b, 9) for a, b in zip(lo, hi, strict=True)]),
                        axis=-1).reshape(-1, 2)
        assert region.contains_points(grid).all(), i
        pad = 1e-6 * (hi - lo)
        grown = Box(tuple(zip((lo - pad).tolist(), (hi + pad).tolist(), strict=True)))
        assert region.violation(grown) > 0, i
        checked += 1
    assert checked >= 10


def test_designs_whose_boxes_cannot_sit_across_the_start_are_decided_and_equal():
    # where a piece does not reach the start, a box across it meets a row left without
    # a box term that it breaks: the single path's Clarabel says infeasible, and here
    # that row says so; such designs are decided here and answered as the single path
    from certify.queries.box import largest_planar_box

    base = load_problem(shipped("illustrative-robocrane-3-3-xy-F3"))
    overrides = xy_designs(13, 30)
    decided = assert_metric_equals_single_path("box_area", base, overrides, "tight")
    across_infeasible = []
    for i in range(30):
        region = certified_set(with_overrides(base, {p: v[i] for p, v in overrides.items()})
                               .with_method("tight"))
        if region.status.value != "certified":
            continue
        raws, _ = largest_planar_box({q.orthant: q.polytope for q in region.pieces},
                                     region.start)
        if raws[-1] == "infeasible":        # ("across", "across"), the last pattern
            across_infeasible.append(i)
    assert len(across_infeasible) >= 5
    assert decided[across_infeasible].mean() >= 0.8


def xyz_designs(seed: int, n: int) -> dict[str, list]:
    rng = np.random.default_rng(seed)
    return {"robot.mass": list(rng.uniform(6.0, 15.0, n)),
            "controller.eta": list(rng.uniform(0.05, 1.0, n)),
            "disturbance.force": [[*rng.uniform(0.0, 5.0, 2), rng.uniform(0.0, 20.0)]
                                  for _ in range(n)]}


@pytest.mark.parametrize(("method", "depth_range"), [
    ("paper", None), ("tight", None), ("phase", None), ("tight", [0.9, 1.25]),
    ("phase", [1.0, float("inf")])])
def test_box_volume_of_xyz_designs_equals_the_single_problem_path(method, depth_range):
    # over every pair of seven depths, the x-y box in the slices at the pair's faces
    # (and at the start depth between them): the volume and status as the single path
    base = load_problem(shipped("acc2004-table1-xyz-F0"))
    n = 8
    overrides = xyz_designs(21, n)
    if depth_range is not None:
        overrides["motion.depth_range"] = [depth_range] * n
    decided = assert_metric_equals_single_path("box_area", base, overrides, method)
    assert decided.mean() >= 0.75


def test_an_xyz_depth_range_without_length_holds_no_box():
    base = load_problem(shipped("acc2004-table1-xyz-F0"))
    overrides = xyz_designs(22, 3) | {"motion.depth_range": [[1.0, 1.0]] * 3}
    decided = assert_metric_equals_single_path("box_area", base, overrides, "tight")
    assert decided.all()


@pytest.mark.parametrize(("stem", "method", "overrides"), [
    ("illustrative-robocrane-3-3-xy-F3", "phase",
     {"robot.mass": 4.15455462347617, "controller.eta": 0.038736420382973674,
      "controller.lambda": 0.03401971621184168,
      "disturbance.force": [10.210510315921455, 3.7961753024343756, 0.0]}),
    ("illustrative-rectangular-frame-xy-F3", "tight",
     {"robot.mass": 0.725878865151131, "controller.lambda": 0.0282255199911687,
      "controller.eta": 0.016452653214121215, "controller.eta[1]": 0.16331412672292592,
      "disturbance.force": [0.00010321588289497702, 0.000900072256284959, 0.0],
      "certify.switching": "sampled", "certify.sample_time": 3.445273420132242e-05,
      "certify.max_tension": 2.610791060755201})])
def test_a_box_on_a_row_is_certified_by_the_single_paths_own_test(stem, method, overrides):
    # found by a review: boxes whose corner lay exactly on a row of the stacked
    # conditions sat 3e-13 m and 4e-17 m outside the same row as the single path
    # computes it; a stacked box is verified a margin inside, so the set's exact test
    # certifies it (or, too thin for that margin, it is the single path's)
    design = with_overrides(load_problem(shipped(stem)), overrides).with_method(method)
    boxes = stacked_boxes([design])
    region = certified_set(design)
    if method == "tight":
        assert not boxes.decided[0]
        return
    assert boxes.decided[0]
    box = Box(tuple(zip(boxes.lower[0].tolist(), boxes.upper[0].tolist(), strict=True)))
    assert region.violation(box) <= 0
    assert float(boxes.area[0]) == pytest.approx(largest_box(region).area, rel=1e-9)


def test_an_xyz_box_holding_the_start_depth_under_a_boundary_layer_is_certified_there():
    # found by a review: at exactly the start depth a set-point is certified by the
    # slice there (the x-y motion's set), which under a boundary layer holds less
    # than the octants' faces; a box from 0.5 m to the start depth had its top
    # corners outside it.  Both paths now ask the slice too: every corner of the box
    # is certified point by point, and the two volumes agree
    base = load_problem(shipped("acc2004-table1-xyz-F0"))
    overrides = {"robot.mass": 4.746364689762483, "controller.eta": 0.11467268039736084,
                 "controller.lambda": 0.06275815862794887,
                 "disturbance.force": [2.83220604646231, 0.3791648962886516, 1.3610753921862186],
                 "certify.switching": "boundary_layer",
                 "certify.layer_width": 0.009344438283101775}
    design = with_overrides(base, overrides).with_method("tight")
    answer = largest_box(certified_set(design))
    assert answer.upper is not None and answer.upper[2] == design.motion.start[2]
    assert answer.check()
    assert certified_set(design).contains_points(answer.as_task().sample_points(5)).all()
    assert_metric_equals_single_path("box_area", base, {k: [v] for k, v in overrides.items()},
                                     "tight")
