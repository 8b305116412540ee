"""The stacked evaluation of x-y-z designs (``certify.batch.volume``) against the
single-problem path, design by design: the same numbers to 1e-9 and the same
statuses by every method and switching semantics, over task regions in one octant
and across all eight, bounded and unbounded depth ranges and a maximum tension;
task regions a hair inside and outside the certified set's boundary; sets empty at
the start depth, whose status the slices at the single path's witness depths
decide."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from factories import assert_rows_equal_single_path, shipped, single_path

from certify.batch.fast import CHEAP_METRICS, evaluate_stacked
from certify.batch.methods import phase_bounds
from certify.batch.stacked import Designs
from certify.bounds import get_method
from certify.overrides import with_overrides
from certify.problem import load_problem
from certify.shapes import Box

XYZ_F0 = load_problem(shipped("acc2004-table1-xyz-F0"))
CHEAP = sorted(CHEAP_METRICS)


def xyz_designs(seed, n, *, per_axis_lambda=False):
    """η, mass, every force bound and λ (one for all axes, or one per axis) drawn
    uniformly: some task regions certified, some not."""
    rng = np.random.default_rng(seed)
    designs = {"controller.eta": list(rng.uniform(0.02, 1.0, n)),
               "robot.mass": list(rng.uniform(6.0, 20.0, n)),
               "disturbance.force[0]": list(rng.uniform(0.0, 1.5, n)),
               "disturbance.force[1]": list(rng.uniform(0.0, 1.5, n)),
               "disturbance.force[2]": list(rng.uniform(0.0, 5.0, n))}
    if per_axis_lambda:
        designs |= {f"controller.lambda[{j}]": list(rng.uniform(0.05, 3.0, n)) for j in range(3)}
    else:
        designs["controller.lambda"] = list(rng.uniform(0.05, 3.0, n))
    return designs


def with_task(problem, bounds, depth_range=None, maximum=None):
    problem = replace(problem, requirements=replace(problem.requirements, region=Box(bounds)))
    if depth_range is not None:
        problem = replace(problem, motion=replace(problem.motion, depth_range=depth_range))
    if maximum is not None:
        problem = replace(problem, tension_limits=replace(problem.tension_limits,
                                                          maximum=maximum))
    return problem


@pytest.mark.parametrize(("method", "switching"), [
    ("paper", "ideal"), ("tight", "ideal"), ("phase", "ideal"),
    ("tight", "boundary_layer"), ("phase", "boundary_layer")])
def test_x_y_z_designs_equal_the_single_problem_path(method, switching):
    n = 16
    designs = xyz_designs(61, n)
    if switching == "boundary_layer":
        rng = np.random.default_rng(62)
        designs |= {"certify.switching": ["boundary_layer"] * n,
                    "certify.layer_width": list(10 ** rng.uniform(-4, -1, n))}
    decided = assert_rows_equal_single_path(XYZ_F0, designs, method=method)
    assert decided.all()


def test_x_y_z_designs_with_a_gain_per_axis_equal_the_single_problem_path():
    # unequal λ: phase's late fractions are the corners of [0, 1]², not the wedge
    assert_rows_equal_single_path(XYZ_F0, xyz_designs(63, 16, per_axis_lambda=True),
                                  method="phase")


@pytest.mark.parametrize(("method", "depth_range", "maximum"), [
    ("phase", None, None), ("tight", (0.5, np.inf), None), ("paper", None, 60.0)])
def test_a_task_across_every_octant_equals_the_single_problem_path(method, depth_range,
                                                                   maximum):
    # the start inside the task: eight parts, each certified by its top and bottom face
    task = with_task(XYZ_F0, ((-0.04, 0.05), (-0.03, 0.04), (0.8, 1.3)), depth_range, maximum)
    assert_rows_equal_single_path(task, xyz_designs(67, 12), method=method)


@pytest.mark.parametrize(("method", "bounds"), [
    ("paper", ((0.0, 0.05), (0.0, 0.05), (1.0, 2.0))),
    ("phase", ((-0.03, 0.04), (-0.02, 0.05), (0.5, 2.0)))])
def test_a_task_reaching_the_depth_ranges_ends_is_stacked(method, bounds):
    # a face at a range's end: the z reach row reads 0 ≤ b_z with b_z 0 up to
    # rounding, the single path's to the bit, so the two read it alike
    decided = assert_rows_equal_single_path(with_task(XYZ_F0, bounds), xyz_designs(69, 12),
                                            method=method)
    assert decided.all()


def test_sampled_x_y_z_designs_equal_the_single_problem_path():
    rng = np.random.default_rng(71)
    n = 12
    designs = xyz_designs(71, n) | {"controller.lambda": list(rng.uniform(0.05, 0.4, n)),
                                    "certify.switching": ["sampled"] * n,
                                    "certify.sample_time": list(10 ** rng.uniform(-4, -2.5, n))}
    assert_rows_equal_single_path(XYZ_F0, designs, method="tight")


@pytest.mark.parametrize("method", ["paper", "phase"])
def test_a_task_a_hair_inside_the_boundary_is_certified_and_a_hair_beyond_is_not(method):
    # the task's x extent w* where the single path's verdict flips, by bisection; the
    # stacked path certifies w*(1 − 1e-6) and refuses w*(1 + 1e-6), as the single path
    design = with_overrides(XYZ_F0, {"disturbance.force[0]": 1.0, "controller.eta": 0.3})
    design = design.with_method(method)

    def task(width):
        return with_task(design, ((0.0, width), (0.0, 0.05), (1.0, 1.5)))

    def certified(width):
        return single_path(task(width), ["certified"])["certified"].value

    lo, hi = 1e-3, 0.5
    assert certified(lo) and not certified(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if certified(mid) else (lo, mid)
    for width, expected in ((lo * (1 - 1e-6), True), (hi * (1 + 1e-6), False)):
        assert certified(width) is expected
        answer = evaluate_stacked([task(width)], ["certified"])
        assert bool(answer.decided[0])
        assert bool(answer.values["certified"][0]) is expected


@pytest.mark.parametrize(("method", "depth_range"), [("paper", None), ("tight", (0.5, np.inf)),
                                                   ("phase", (0.3, 1.2))])
def test_a_set_empty_at_the_start_depth_is_searched_at_the_single_paths_depths(method,
                                                                              depth_range):
    # strong disturbances: nothing certified at the start depth; the status comes from
    # the slices at the witness depths, the range's ends included, every design at once
    rng = np.random.default_rng(73)
    n = 16
    strong = {"disturbance.force[0]": list(rng.uniform(0.0, 8.0, n)),
              "disturbance.force[2]": list(rng.uniform(0.0, 20.0, n)),
              "controller.eta": list(rng.uniform(0.02, 3.0, n))}
    base = XYZ_F0 if depth_range is None else with_task(
        XYZ_F0, ((0.0, 0.05), (0.0, 0.05), (1.0, 1.1)), depth_range)
    designs = [with_overrides(base, {p: v[i] for p, v in strong.items()}).with_method(method)
               for i in range(n)]
    answer = evaluate_stacked(designs, ["area"])
    assert answer.decided.all()
    expected = [single_path(design, ["area"])["area"].status for design in designs]
    assert list(answer.statuses["area"]) == expected
    assert "empty" in expected


def test_phase_bounds_a_moving_z_as_tight_does_in_both_windows():
    # certify.bounds.phase_bounds: the reaching time and the late window are the
    # horizontal axes'; z keeps tight's whole-motion interval (checked against the
    # single path's own vertices)
    design = with_overrides(XYZ_F0, {"disturbance.force[2]": 3.0, "controller.lambda": 2.0})
    stacked = phase_bounds(Designs.of([design]), (0, 1, 2), (1, 1, 1))
    single = get_method("phase")(design, (1, 1, 1))
    set_point = np.array([0.03, 0.02, 1.3])
    for phase, box_phase in zip(single.phases, stacked.phases, strict=True):
        states = phase.vertices_at(set_point[None])[0]          # (V, 6)
        for box in box_phase.boxes:
            for component in (2, 5):                             # z and G
                (row_lo, c_lo), (row_hi, c_hi) = box[component]
                ends = sorted([float(row_lo[0] @ set_point + c_lo[0]),
                               float(row_hi[0] @ set_point + c_hi[0])])
                assert ends == pytest.approx([states[:, component].min(),
                                              states[:, component].max()], rel=1e-12)
