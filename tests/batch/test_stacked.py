"""The stacked evaluation of many x-y designs (``certify.batch.fast``) against the
single-problem path, design by design: the same numbers to 1e-9 and the same
statuses, over random designs, layouts, tension limits and disturbances that
change the sign of G; the pieces it clips contain only certified set-points;
borderline designs are left to the single-problem path; and the validation
shortcut of ``certify.overrides`` says exactly what the file reader says."""

from __future__ import annotations

import math
import re
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from factories import (
    assert_metric_equals_single_path,
    assert_rows_equal_single_path,
    shipped,
    single_path,
)

from certify.batch import METRICS, evaluate, fast
from certify.batch.fast import CHEAP_METRICS, box_of, evaluate_stacked, stackable
from certify.batch.methods import cap_binds, paper_bounds, phase_bounds, windows_apply
from certify.batch.polygons import clip
from certify.batch.stacked import Designs, condition_rows
from certify.batch.windows import horizontal_window_bounds
from certify.bounds import QUADRANTS
from certify.bounds.methods import WINDOW_ENDS, WINDOWS_FROM, reaching_windows_bounds
from certify.check import check_problem
from certify.errors import NumericalError, ProblemError
from certify.overrides import with_overrides
from certify.problem import Switching, load_problem, shallowest_depth
from certify.sets.planar import PolygonPiece
from certify.workspace import certified_set

CHEAP = sorted(CHEAP_METRICS)
F3 = load_problem(shipped("acc2004-table1-xy-F3"))


def uniform(rng, lo, hi, n):
    return list(rng.uniform(lo, hi, n))


def random_designs(seed, n):
    """η, mass, both horizontal force bounds and λ drawn uniformly (λ small enough
    that phase's alternatives rarely apply)."""
    rng = np.random.default_rng(seed)
    return {"controller.eta": uniform(rng, 0.02, 0.6, n),
            "robot.mass": uniform(rng, 6.0, 20.0, n),
            "disturbance.force[0]": uniform(rng, 0.0, 8.0, n),
            "disturbance.force[1]": uniform(rng, 0.0, 8.0, n),
            "controller.lambda": uniform(rng, 0.05, 0.3, n)}


@pytest.mark.parametrize("method", ["paper", "tight", "phase"])
def test_random_table1_designs_equal_the_single_problem_path(method):
    assert_rows_equal_single_path(F3, random_designs(7, 60), method=method)


@pytest.mark.parametrize("method", ["paper", "tight", "phase"])
@pytest.mark.parametrize("stem", ["acc2004-table1-x-F3", "acc2004-table1-y-F0"])
def test_one_axis_designs_equal_the_single_problem_path(stem, method):
    assert_rows_equal_single_path(load_problem(shipped(stem)), random_designs(37, 40),
                                  method=method, least_decided=0.5)


@pytest.mark.parametrize(("stem", "method", "stacked"), [
    ("acc2004-table1-x-F3", "paper", True), ("acc2004-table1-y-F0", "phase", True),
    ("acc2004-table1-z-F3", "tight", True), ("acc2004-table1-xy-F3", "paper", True)])
def test_box_area_of_many_designs_equals_the_single_problem_path(stem, method, stacked):
    # a one-axis motion's largest box is its longest certified interval, stacked; an
    # x-y motion's by the stacked log-area solves (tests/batch/test_boxes.py)
    overrides = random_designs(39, 16) | {"disturbance.force[2]": uniform(
        np.random.default_rng(40), 0.0, 20.0, 16)}
    decided = assert_metric_equals_single_path("box_area", load_problem(shipped(stem)),
                                               overrides, method)
    assert decided.all() if stacked else not decided.any()


@pytest.mark.parametrize("method", ["tight", "phase"])
@pytest.mark.parametrize("stem", ["acc2004-table1-xy-F3", "acc2004-table1-x-F3",
                                  "illustrative-robocrane-3-3-xy-F3"])
def test_boundary_layer_designs_equal_the_single_problem_path(stem, method):
    # layers from 1e-4 to 0.1 m/s: every axis's band widens the states, the held
    # axes wobble, and phase keeps tight's piece where that is larger
    rng = np.random.default_rng(41)
    n = 30
    assert_rows_equal_single_path(load_problem(shipped(stem)), {
        "certify.switching": ["boundary_layer"] * n,
        "certify.layer_width": list(10 ** rng.uniform(-4, -1, n)),
        "controller.eta": uniform(rng, 0.05, 0.5, n),
        "disturbance.force[0]": uniform(rng, 0.0, 6.0, n)}, method=method, least_decided=0.8)


def vertical(stem, depth_range=None):
    """A shipped vertical motion without its reaching-rate requirement (whose search,
    where its threshold does not settle it, is the single path's); ``depth_range``
    to bound it below."""
    problem = load_problem(shipped(stem))
    problem = replace(problem, requirements=replace(problem.requirements, reaching_rate=None))
    if depth_range is not None:
        problem = replace(problem, motion=replace(problem.motion, depth_range=depth_range))
    return problem


def vertical_designs(seed, n):
    """η and F_z across Eq. 33's threshold η ≤ g − 3F_z/m (downward set unbounded below
    it) and F_z beyond the weight (G changes sign), mass and λ."""
    rng = np.random.default_rng(seed)
    return {"controller.eta": uniform(rng, 0.02, 12.0, n),
            "robot.mass": uniform(rng, 6.0, 20.0, n),
            "disturbance.force[2]": uniform(rng, 0.0, 30.0, n),
            "controller.lambda": uniform(rng, 0.05, 3.0, n)}


@pytest.mark.parametrize("method", ["paper", "tight", "phase"])
@pytest.mark.parametrize("stem", ["acc2004-table1-z-F3", "acc2004-table1-z-F0"])
def test_vertical_designs_equal_the_single_problem_path(stem, method):
    # a downward z is certified to every depth below the threshold (unbounded: no
    # number), bounded or empty above it
    assert_rows_equal_single_path(vertical(stem), vertical_designs(53, 40), method=method)


def steep_vertical_designs(seed, n):
    """λ and η over three decades each: upward, phase's reaching windows then often
    certify more than its own piece."""
    rng = np.random.default_rng(seed)
    return {"controller.eta": list(10 ** rng.uniform(-2.0, 1.5, n)),
            "robot.mass": uniform(rng, 3.0, 30.0, n),
            "disturbance.force[2]": uniform(rng, 0.0, 60.0, n),
            "controller.lambda": list(10 ** rng.uniform(-1.5, 1.5, n))}


def window_pieces(base, overrides):
    """How many designs' single-path set keeps a reaching-window piece."""
    count = 0
    for i in range(len(next(iter(overrides.values())))):
        region = certified_set(with_overrides(base, {p: v[i] for p, v in overrides.items()})
                               .with_method("phase"))
        count += any("reaching window" in phase.name for q in region.orthants
                     for phase in region.bounds_for(q).phases)
    return count


@pytest.mark.parametrize("depth_range", [None, (0.5, 1.5)])
def test_vertical_designs_whose_reaching_windows_win_equal_the_single_problem_path(
        depth_range):
    # phase's alternatives in the single path's order (windows without and with the
    # travel cap, then the velocity caps), each window per design as its own ends
    base = vertical("acc2004-table1-z-F3", depth_range)
    overrides = steep_vertical_designs(71, 40)
    assert window_pieces(base, overrides) >= 4
    assert_rows_equal_single_path(base, overrides, method="phase")


@pytest.mark.parametrize("end", WINDOW_ENDS)
def test_vertical_designs_at_a_window_end_equal_the_single_problem_path(end):
    # λ²D̄/η = c: the window ending at c/λ and T̄ = λD̄/η coincide, a choice within
    # rounding that the stacked path leaves to the single path or makes as it does
    base = vertical("acc2004-table1-z-F3", (0.2, 3.5))
    lam = np.array([0.5, 2.0, 7.0, 20.0])
    # upward from the start to the shallowest depth allowed
    reach = base.motion.start[2] - max(base.motion.depth_range[0],
                                       shallowest_depth(base.robot))
    overrides = {"controller.lambda": list(lam), "controller.eta": list(lam**2 * reach / end),
                 "robot.mass": [11.68] * 4, "disturbance.force[2]": [3.0] * 4}
    assert_rows_equal_single_path(base, overrides, method="phase", least_decided=0.0)


@pytest.mark.parametrize("method", ["paper", "tight"])
def test_vertical_designs_of_a_bounded_depth_range_equal_the_single_problem_path(method):
    # the downward reach is a row, 2.5 m down: the set is bounded
    decided = assert_rows_equal_single_path(vertical("acc2004-table1-z-F3", (0.2, 3.5)),
                                            vertical_designs(67, 30), method=method,
                                            least_decided=0.6)
    df = evaluate(vertical("acc2004-table1-z-F3", (0.2, 3.5)), {"controller.eta": [0.1]},
                  ["area"], method=method)
    assert df.loc[0, "area_status"] == "certified" and float(df.loc[0, "area"]) <= 3.3
    assert decided.any()


@pytest.mark.parametrize("method", ["tight", "phase"])
def test_vertical_designs_under_a_boundary_layer_equal_the_single_problem_path(method):
    # phase bounds a vertical motion as tight does (no horizontal axis to slide on)
    rng = np.random.default_rng(59)
    n = 30
    overrides = {**vertical_designs(61, n), "certify.switching": ["boundary_layer"] * n,
                 "certify.layer_width": list(10 ** rng.uniform(-4, -1, n))}
    assert_rows_equal_single_path(vertical("acc2004-table1-z-F3"), overrides, method=method,
                                  least_decided=0.25)


def assert_table_equals_single_path(base, overrides, metrics, method):
    """Every row of ``evaluate`` equals the single path's, design by design."""
    df = evaluate(base, overrides, metrics, method=method)
    for i in range(len(df)):
        design = with_overrides(base, {p: v[i] for p, v in overrides.items()}).with_method(
            method)
        expected = single_path(design, metrics)
        for m in metrics:
            want = expected[m]
            assert df.loc[i, f"{m}_status"] == want.status, (i, m)
            if want.value is None:
                assert pd.isna(df.loc[i, m]), (i, m)
            elif isinstance(want.value, bool):
                assert bool(df.loc[i, m]) == want.value, (i, m)
            else:
                assert float(df.loc[i, m]) == pytest.approx(want.value, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("method", ["paper", "tight"])
def test_vertical_designs_at_eq_33s_threshold_equal_the_single_problem_path(method):
    # η = g − 3F_z/m exactly: downward, a cable's row has no set-point term and its
    # constant is 0 up to the order the two paths sum it in; the piece is then empty
    # or unbounded by that rounding, which the single path decides (a review found
    # the stacked path certifying the requirement where the single path does not)
    g = 9.81
    masses = [5.0, 8.0, 11.68, 15.0, 20.0]
    forces = [0.3, 1.11, 2.4, 4.7, 7.9]
    overrides = {"robot.mass": [m for m in masses for _ in forces],
                 "disturbance.force[2]": [f for _ in masses for f in forces],
                 "controller.eta": [g - 3 * f / m for m in masses for f in forces],
                 "controller.lambda": [5.0] * 25}
    for base in (vertical("acc2004-table1-z-F3"),
                 replace(vertical("acc2004-table1-z-F3", (0.5, 3.5)),
                         tension_limits=replace(F3.tension_limits, maximum=60.0))):
        assert_table_equals_single_path(base, overrides, ["area", "certified",
                                                          "chebyshev_radius"], method)


@pytest.mark.parametrize("switching", ["boundary_layer", "sampled"])
@pytest.mark.parametrize("method", ["tight", "phase"])
def test_a_vertical_motion_with_disturbed_held_axes_is_answered(method, switching):
    # the held x and y wobble within their bands while z moves: N stays affine at
    # each corner (a review found evaluate raising here)
    n = 6
    overrides = {"certify.switching": [switching] * n,
                 "disturbance.force[0]": [0.0, 1.0, 3.0, 0.5, 2.0, 6.0],
                 "disturbance.force[1]": [1.0, 0.0, 3.0, 2.0, 0.5, 6.0]}
    overrides["certify.layer_width" if switching == "boundary_layer"
              else "certify.sample_time"] = [0.01 if switching == "boundary_layer"
                                             else 1e-4] * n
    assert_table_equals_single_path(vertical("acc2004-table1-z-F3", (0.2, 3.5)), overrides,
                                    CHEAP, method)


def test_an_unbounded_vertical_set_has_no_number_and_passes_an_area_requirement():
    base = replace(vertical("acc2004-table1-z-F3"),
                   requirements=replace(vertical("acc2004-table1-z-F3").requirements,
                                        area=2.0))
    df = evaluate(base, {"controller.eta": [0.1, 11.0]}, [*CHEAP, "pass"], method="paper")
    for i in range(2):
        expected = single_path(with_overrides(base, {"controller.eta": [0.1, 11.0][i]}),
                               ["area", "chebyshev_radius"])
        assert df.loc[i, "area_status"] == expected["area"].status
        assert df.loc[i, "chebyshev_radius_status"] == expected["chebyshev_radius"].status
    assert df.loc[0, "area_status"] == "unbounded" and pd.isna(df.loc[0, "area"])
    assert pd.isna(df.loc[0, "chebyshev_radius"])
    assert bool(df.loc[0, "pass"]) is True          # unbounded passes any finite area
    assert check_problem(with_overrides(base, {"controller.eta": 0.1})).status.value == \
        df.loc[0, "pass_status"]


@pytest.mark.parametrize("method", ["tight", "phase"])
@pytest.mark.parametrize("stem", ["acc2004-table1-xy-F3", "acc2004-table1-y-F3",
                                  "acc2004-table1-z-F3"])
def test_sampled_designs_equal_the_single_problem_path_refusals_included(stem, method):
    # sample times up to where λT and the sampling error make the single path refuse
    # (a vertical motion bounded below: with no bound every sampled design is refused)
    base = (vertical(stem, (0.2, 3.5)) if "-z-" in stem else load_problem(shipped(stem)))
    rng = np.random.default_rng(43)
    n = 30
    overrides = {"certify.switching": ["sampled"] * n,
                 "certify.sample_time": list(10 ** rng.uniform(-4, 0, n)),
                 "controller.lambda": uniform(rng, 0.05, 2.0, n),
                 "controller.eta": uniform(rng, 0.05, 0.5, n)}
    df = evaluate(base, overrides, CHEAP, method=method, refused="row")
    designs = [with_overrides(base, {p: v[i] for p, v in overrides.items()}).with_method(method)
               for i in range(n)]
    refusals = 0
    for i, design in enumerate(designs):
        try:
            expected = single_path(design, CHEAP)
        except ProblemError as exc:
            refusals += 1
            assert df.loc[i, "area_status"] == "refused"
            # the same refusal, the batch's naming the design
            assert df.loc[i, "reason"].endswith(str(exc).split(": ", 1)[1])
            assert f"(design {i})" in df.loc[i, "reason"]
            continue
        for m in CHEAP:
            assert df.loc[i, f"{m}_status"] == expected[m].status, (i, m)
            if expected[m].value is not None and not isinstance(expected[m].value, bool):
                assert float(df.loc[i, m]) == pytest.approx(expected[m].value, rel=1e-9,
                                                            abs=1e-12)
    assert 0 < refusals < n
    decided = evaluate_stacked(designs, CHEAP).decided
    assert decided.sum() >= 0.3 * (n - refusals)


def test_paper_under_a_boundary_layer_is_refused_as_the_single_path_refuses_it():
    overrides = {"certify.switching": ["boundary_layer"] * 3,
                 "certify.layer_width": [0.01, 0.02, 0.03]}
    df = evaluate(F3, overrides, CHEAP, method="paper", refused="row")
    assert list(df["area_status"]) == ["refused"] * 3
    assert df.loc[0, "reason"].endswith("with switching = 'boundary_layer'")


def test_tight_keeps_the_velocity_capped_piece_where_it_certifies_more():
    # a steep surface (λ²D̄ > k + f): the cap binds, and some quadrant's piece is an
    # alternative's; the rows still equal the single path
    rng = np.random.default_rng(19)
    n = 40
    decided = assert_rows_equal_single_path(F3, {
        "controller.lambda": uniform(rng, 2.0, 6.0, n),
        "controller.eta": uniform(rng, 0.05, 0.5, n)}, method="tight", least_decided=0.8)
    designs = [with_overrides(F3, {"controller.lambda": 4.0}).with_method("tight")]
    region = certified_set(designs[0])
    own = [region.make_piece(q, region.bounds_by(region.method.bound, q)).area
           for q in QUADRANTS]
    assert sum(own) < region.area, "no alternative was kept: the test exercises nothing"
    assert decided.any()


def test_tight_designs_where_a_cap_binds_among_designs_where_none_does():
    # the capped alternatives are built for the designs where a cap can bind only,
    # then scattered among the others: every row still equals the single path
    rng = np.random.default_rng(23)
    n = 40
    lam = np.where(rng.random(n) < 0.5, uniform(rng, 0.05, 0.3, n), uniform(rng, 2.0, 6.0, n))
    overrides = {"controller.lambda": lam, "controller.eta": uniform(rng, 0.05, 0.5, n)}
    designs = Designs.of([F3]).with_columns({p: np.asarray(v) for p, v in overrides.items()})
    binds = np.any([cap_binds(designs, (0, 1), q)[0] for q in QUADRANTS], axis=0)
    assert 0 < binds.sum() < n, "the batch must mix both kinds of design"
    decided = assert_rows_equal_single_path(F3, overrides, method="tight", least_decided=0.8)
    assert decided[binds].any() and decided[~binds].any()


@pytest.mark.parametrize("method", ["paper", "phase"])
@pytest.mark.parametrize("stem", ["illustrative-rectangular-frame-xy-F3",
                                  "illustrative-robocrane-3-3-xy-F3", "acc2004-table1-xy-F0"])
def test_other_layouts_equal_the_single_problem_path(stem, method):
    base = load_problem(shipped(stem))
    rng = np.random.default_rng(3)
    n = 40
    eta = base.controller.reaching_rate[0]
    assert_rows_equal_single_path(base, {
        "controller.eta": uniform(rng, 0.3 * eta, 3 * eta, n),
        "disturbance.force[1]": uniform(rng, 0.0, 5.0, n)}, method=method, least_decided=0.5)


def keeping_a_window(designs):
    """How many of ``designs`` keep, by the single path, a reaching-window piece in
    some quadrant (its phases say so by name)."""
    return sum(any(phase.name.startswith("reaching window")
                   for piece in certified_set(design).pieces for phase in piece.bounds.phases)
               for design in designs)


@pytest.mark.parametrize("stem", ["acc2004-table1-xy-F3", "acc2004-table1-x-F3",
                                  "illustrative-robocrane-3-3-xy-F3"])
def test_phase_designs_whose_alternatives_win_equal_the_single_problem_path(stem):
    # steep surfaces and slow reaching: λT̄ ≥ 0.2 (the reaching windows are tried) or
    # λ²D̄ > k + f (the velocity caps), over 1.5 decades of λ and two of η
    rng = np.random.default_rng(29)
    n = 24
    base = load_problem(shipped(stem))
    overrides = {"controller.lambda": list(10 ** rng.uniform(-1.5, 0.5, n)),
                 "controller.eta": list(10 ** rng.uniform(-2.0, 0.0, n)),
                 "disturbance.force[0]": uniform(rng, 0.0, 6.0, n)}
    decided = assert_rows_equal_single_path(base, overrides, method="phase")
    assert decided.mean() >= 0.9
    designs = [with_overrides(base, {p: v[i] for p, v in overrides.items()})
               .with_method("phase") for i in range(n)]
    # (phase's and tight's velocity caps are compared too, where they bind; over these
    # ranges none certifies more than the windows)
    assert keeping_a_window(designs) >= 3


def test_a_candidate_too_close_to_call_leaves_its_design_to_the_single_path():
    # λ_x t_b = 1 at a window end (its progress formula within rounding of switching)
    # in every quadrant: the windows are too close to call, so the design stays the
    # single path's even where a later candidate (a velocity cap) wins
    design = with_overrides(F3, {"controller.lambda[0]": 20.0, "controller.lambda[1]": 1.0,
                                 "controller.eta": 0.01}).with_method("phase")
    assert not evaluate_stacked([design, design], CHEAP).decided.any()
    assert_rows_equal_single_path(design, {"controller.eta": [0.01, 0.01]}, method="phase",
                                  least_decided=0.0)


def test_phase_designs_at_the_reaching_windows_threshold_are_the_single_paths():
    # λ T̄ = λ² D̄ / η exactly at WINDOWS_FROM: the windows may be tried or not
    design = with_overrides(F3, {"controller.lambda": 0.5}).with_method("phase")
    reach = Designs.of([design]).reach((1, 1))[0]
    eta = 0.5 * float(np.max(0.5 * reach)) / WINDOWS_FROM
    at = with_overrides(design, {"controller.eta": eta})
    away = with_overrides(design, {"controller.eta": 0.5 * eta})
    answer = evaluate_stacked([at, away], CHEAP)
    assert list(answer.decided) == [False, True]
    assert_rows_equal_single_path(design, {"controller.eta": [eta, 0.5 * eta]},
                                  method="phase", least_decided=0.5)


def test_a_vertical_disturbance_beyond_the_weight_changes_the_sign_of_g():
    # f_z > g m: G = g − e_z takes both signs, so every corner of x and y is a candidate
    rng = np.random.default_rng(5)
    n = 30
    mass = uniform(rng, 8.0, 12.0, n)
    force_z = [m * 9.81 * s for m, s in zip(mass, rng.uniform(0.2, 1.6, n), strict=True)]
    assert_rows_equal_single_path(F3, {"robot.mass": mass, "disturbance.force[2]": force_z},
                                  least_decided=0.5)


def test_tension_limits_equal_the_single_problem_path():
    rng = np.random.default_rng(11)
    n = 40
    assert_rows_equal_single_path(F3, {
        "certify.min_tension": uniform(rng, 0.0, 20.0, n),
        "certify.max_tension": uniform(rng, 60.0, 200.0, n),
        "controller.eta": uniform(rng, 0.05, 0.3, n)}, least_decided=0.8)


def test_a_start_off_the_centre_equals_the_single_problem_path():
    rng = np.random.default_rng(13)
    n = 30
    starts = [[0.08, -0.05, 1.0]] * n
    assert_rows_equal_single_path(F3, {"motion.start": starts,
                                       "controller.eta": uniform(rng, 0.05, 0.4, n)},
                                  least_decided=0.8)


def test_empty_designs_have_no_numbers():
    df = evaluate(F3, {"disturbance.force[0]": [200.0, 300.0, 1.0]}, CHEAP)
    assert list(df["area_status"]) == ["empty", "empty", "certified"]
    assert df["chebyshev_radius"].isna().tolist() == [True, True, False]
    assert df.loc[0, "area"] == 0.0


def assert_holds_exactly(piece, i, contains, start):
    """Design ``i``'s polygon of the stack ``piece`` against ``contains``: its vertices
    pulled 1e-7 m toward its centroid are in, its edges' midpoints pushed 1e-6 m out
    are not (but on the axes through ``start``, where the next quadrant begins)."""
    V = piece.vertices[i, :piece.count[i]]
    centre = V.mean(axis=0)
    inward = V + 1e-7 * (centre - V) / np.linalg.norm(centre - V, axis=1)[:, None]
    assert contains(inward).all()
    midpoints = 0.5 * (V + np.roll(V, -1, axis=0))
    outward = midpoints + 1e-6 * piece.normal[i, :piece.count[i]]
    on_axis = np.any(np.isclose(outward, start, atol=1e-5), axis=1)
    assert not contains(outward[~on_axis]).any()


@pytest.mark.parametrize("bound", [paper_bounds, phase_bounds])
def test_every_piece_holds_only_certified_set_points(bound):
    # vertices pulled 1e-7 m toward the piece's centroid are certified by the single
    # path; pushed 1e-6 m outward, beyond an edge, they are not (λ = 0.1: phase's
    # alternatives offer nothing here)
    rng = np.random.default_rng(17)
    n = 25
    method = bound.__name__.removesuffix("_bounds")
    designs = [with_overrides(F3, {"controller.eta": e, "disturbance.force[0]": f})
               .with_method(method)
               for e, f in zip(rng.uniform(0.05, 0.5, n), rng.uniform(0.5, 6.0, n), strict=True)]
    stacked = Designs.of(designs)
    for sigma in QUADRANTS:
        bounds = bound(stacked, (0, 1), sigma)
        rows = condition_rows(stacked, bounds)
        piece = clip(box_of(bounds), rows.A[:, 2:], rows.b[:, 2:])
        for i, design in enumerate(designs):
            k = piece.count[i]
            if k < 3:
                continue
            region = certified_set(design)
            assert_holds_exactly(piece, i, region.contains_points, region.start)


@pytest.mark.parametrize("cap_until", [0.0, np.inf])
def test_every_reaching_window_piece_is_the_single_paths_window_piece(cap_until):
    # a stacked window piece's vertices pulled 1e-7 m toward its centroid lie in the
    # single path's piece of the same windows (reaching_windows_bounds); pushed 1e-6 m
    # beyond an edge, they do not; a piece that certifies nothing (a window's row
    # without a set-point term fails) is empty in both
    rng = np.random.default_rng(19)
    n = 20
    designs = [with_overrides(F3, {"controller.eta": e, "controller.lambda": lam,
                                   "disturbance.force[0]": f}).with_method("phase")
               for e, lam, f in zip(10 ** rng.uniform(-2, -0.5, n), 10 ** rng.uniform(-0.5, 0.5, n),
                                    rng.uniform(0.5, 6.0, n), strict=True)]
    stacked = Designs.of(designs)
    kept = 0
    for sigma in QUADRANTS:
        bounds = horizontal_window_bounds(stacked, (0, 1), sigma, cap_until)
        stacked_piece = fast.stacked_pieces(stacked, [bounds])[0]
        piece = stacked_piece.shape
        tried, _ = windows_apply(stacked, (0, 1), sigma)
        for i, design in enumerate(designs):
            if not (stacked_piece.decided[i] and tried[i]):
                continue
            single = PolygonPiece(sigma, reaching_windows_bounds(design, sigma, cap_until),
                                  design, np.zeros(2))
            k = piece.count[i]
            # (a row the single path finds constant may be one the binding corners
            # imply over the quadrant: empty either way)
            assert not stacked_piece.rows.vacuous[i] or single.vacuous
            assert not single.vacuous or k < 3
            if k < 3:
                continue
            assert_holds_exactly(piece, i, single.contains, np.zeros(2))
            kept += 1
    assert kept >= 30


def test_a_verdict_at_its_threshold_is_left_to_the_single_problem_path():
    base = with_overrides(F3, {"controller.eta": 0.2})
    value = single_path(base, ["min_tension"])["min_tension"].value
    assert value > 0
    # the tension floor exactly at the design's certified minimum tension
    at_floor = with_overrides(base, {"certify.min_tension": value})
    other = with_overrides(base, {"certify.min_tension": 0.0})
    answer = evaluate_stacked([at_floor, other], CHEAP)
    assert list(answer.decided) == [False, True]
    df = evaluate(base, {"certify.min_tension": [value, 0.0]}, CHEAP)
    assert df.loc[0, "min_tension_status"] == single_path(at_floor, ["min_tension"])[
        "min_tension"].status


def test_designs_are_stacked_when_they_share_a_motion_method_switching_and_start():
    assert stackable([F3, F3], None)
    assert stackable([F3, F3], "tight")
    assert stackable([F3, F3], "phase")
    assert not stackable([F3, F3.with_method("tight")], None)
    layered = F3.with_switching(Switching("boundary_layer", layer_width=0.01))
    assert not stackable([F3, layered], "phase")
    assert not stackable([F3, F3.with_method("phase")], None)
    assert not stackable([F3, load_problem(shipped("acc2004-table1-x-F3"))], None)
    assert stackable([load_problem(shipped("acc2004-table1-y-F3"))] * 2, None)
    assert stackable([load_problem(shipped("acc2004-table1-z-F3"))] * 2, None)
    assert stackable([load_problem(shipped("acc2004-table1-xyz-F0"))] * 2, None)
    assert not stackable([load_problem(shipped("acc2004-table1-xyz-F0")),
                          load_problem(shipped("acc2004-table1-z-F3"))], None)
    assert not stackable([], None)


def _refusal(problem, values, index):
    with pytest.raises(ProblemError) as caught:
        with_overrides(problem, values, where=f"{problem.path} (design {index})")
    return str(caught.value)


@pytest.mark.parametrize(("path", "column", "bad"), [
    ("robot.mass", [10.0, -1.0, 12.0, math.nan], [1, 3]),
    ("controller.eta", np.array([0.1, 0.2, 2e6]), [2]),
    ("disturbance.force[1]", [1.0, True, 2.0], [1]),
    ("controller.lambda[0]", np.array([1, 0, 2]), [1]),
])
def test_designs_checked_by_column_are_refused_as_the_reader_refuses_them(path, column, bad):
    df = evaluate(F3, {path: column}, CHEAP, refused="row")
    for i in range(len(column)):
        if i in bad:
            assert df.loc[i, "area_status"] == "refused"
            assert df.loc[i, "reason"] == _refusal(F3, {path: column[i]}, i)
        else:
            assert df.loc[i, "reason"] == "" and df.loc[i, "area_status"] != "refused"
    with pytest.raises(ProblemError, match=rf"\(design {bad[0]}\): "):
        evaluate(F3, {path: column}, CHEAP)


def test_designs_checked_by_column_equal_designs_read_one_by_one():
    rng = np.random.default_rng(23)
    overrides = {"robot.mass": rng.uniform(8.0, 15.0, 20), "controller.eta": rng.uniform(
        0.05, 0.5, 20)}
    by_column = evaluate(F3, overrides, CHEAP)
    # a field outside the self-contained ones sends every design through the reader
    one_by_one = evaluate(F3, {**overrides, "certify.min_tension": [0.0] * 20}, CHEAP)
    for m in CHEAP:
        assert by_column[m].tolist() == one_by_one[m].tolist()
        assert by_column[f"{m}_status"].tolist() == one_by_one[f"{m}_status"].tolist()


@pytest.mark.parametrize(("method", "by_column"), [("paper", False), ("tight", True),
                                                   ("phase", True), ("phase", False)])
def test_designs_evaluated_in_threads_equal_the_single_problem_path(monkeypatch, method,
                                                                    by_column):
    # parts of 10 designs, three threads: every row is still the single path's, by
    # the column reader and by the designs read one by one (a vector override)
    monkeypatch.setattr(fast, "THREAD_FROM", 10)
    parts = []
    whole = fast.evaluate_designs

    def recorded(designs, *args):
        parts.append(len(designs))
        return whole(designs, *args)

    monkeypatch.setattr(fast, "evaluate_designs", recorded)
    overrides = random_designs(7, 30)
    if not by_column:
        overrides["disturbance.force"] = [
            [fx, fy, 0.0] for fx, fy in zip(overrides.pop("disturbance.force[0]"),
                                             overrides.pop("disturbance.force[1]"), strict=True)]
    assert_rows_equal_single_path(F3, overrides, method=method, workers=3)
    assert parts.count(10) >= 3 and 30 not in parts[:3]


@pytest.mark.parametrize("workers", [0, -2, 1.5, True, "2"])
def test_a_thread_count_that_is_not_a_whole_number_from_one_is_refused(workers):
    with pytest.raises(ProblemError, match=rf"workers: expected a whole number ≥ 1, got "
                                           rf"{re.escape(repr(workers))}"):
        evaluate(F3, {"controller.eta": [0.2, 0.3]}, CHEAP, workers=workers)


def test_pass_weighs_every_requirement_as_check_does():
    rng = np.random.default_rng(31)
    n = 30
    # an area floor around the designs' areas, a tension floor, a disturbance scale
    # near what they tolerate: verdicts either way, some settled by the search
    assert_rows_equal_single_path(F3, {
        "requirements.area": uniform(rng, 0.0, 0.06, n),
        "requirements.min_tension": uniform(rng, 0.0, 8.0, n),
        "requirements.disturbance_scale": uniform(rng, 0.5, 6.0, n),
        "controller.eta": uniform(rng, 0.05, 0.4, n)}, least_decided=0.5)
    # a reaching-rate requirement settled at its threshold as certify.requirements
    # settles it: both verdicts, most designs decided here
    overrides = {"requirements.reaching_rate": uniform(rng, 0.05, 0.6, n),
                 "controller.eta": uniform(rng, 0.05, 0.4, n)}
    decided = assert_rows_equal_single_path(F3, overrides, least_decided=0.8)
    passing = evaluate(F3, overrides, ["pass"])["pass"].to_numpy(dtype=bool)
    assert passing[decided].any() and not passing[decided].all()


@pytest.mark.parametrize("method", ["paper", "phase"])
def test_a_reaching_rate_requirement_at_the_grids_values_and_ends(method):
    # required at grid values, between them, below the grid and near its top; the
    # own η equal to required, a hair either side of it, at a grid value, on one axis
    # alone: every route of certify.requirements.eta_reaches, each verdict as the
    # single path's (which check's search agrees with: tests/test_requirements.py)
    from certify.queries.robustness import ETA_GRID

    required = [float(ETA_GRID[20]), float(ETA_GRID[20]) * (1 + 1e-12), 0.3, 0.3, 0.3,
                1e-5, float(ETA_GRID[-1]) * 0.999, float(ETA_GRID[0]), 0.05, 2.0]
    own = [float(ETA_GRID[20]), float(ETA_GRID[20]), 0.3, 0.3 * (1 - 1e-12), 0.3 * (1 + 1e-12),
           0.1, 0.2, float(ETA_GRID[0]), float(ETA_GRID[24]), 0.2]
    n = len(required)
    overrides = {"requirements.reaching_rate": required, "controller.eta": own}
    assert_rows_equal_single_path(F3, overrides, method=method, least_decided=0.6)
    per_axis = overrides | {"controller.eta[1]": [0.25] * n}
    assert_rows_equal_single_path(F3, per_axis, method=method, least_decided=0.0)


@pytest.mark.parametrize("stem", ["acc2004-table1-xy-F3", "acc2004-table1-x-F3",
                                  "acc2004-table1-z-F3", "acc2004-table1-xyz-F0"])
def test_extreme_but_valid_designs_are_answered_as_the_single_path_answers_them(stem):
    # the ends of the supported ranges (docs/numerics.md): huge gains and forces,
    # the smallest mass; nothing may be certified from a coefficient that overflowed
    values = {"robot.mass": [1e-3, 1e6, 1e-3, 11.68, 1e-3],
              "controller.lambda": [1e4, 1e-4, 1e-4, 1e4, 1.0],
              "controller.eta": [1e6, 1e-6, 1e6, 1e-6, 1e-6],
              "disturbance.force[0]": [1e7, 0.0, 5e-324, 1e7, 1e-300]}
    base = load_problem(shipped(stem))
    metrics = [*CHEAP, "box_area"]        # the box by the stacked log-area solves too
    for method in ("paper", "tight", "phase"):
        df = evaluate(base, values, metrics, method=method)
        for i in range(len(df)):
            design = with_overrides(base, {p: v[i] for p, v in values.items()}).with_method(
                method)
            region = certified_set(design)
            for m in metrics:
                try:
                    want = METRICS[m](region)
                except NumericalError:
                    want = None
                status = df.loc[i, f"{m}_status"]
                if want is None:
                    assert status == "inconclusive", (method, i, m)
                    continue
                assert status == want.status, (method, i, m)
                if want.value is not None and not isinstance(want.value, bool):
                    assert float(df.loc[i, m]) == pytest.approx(want.value, rel=1e-9, abs=1e-12)
            if df.loc[i, "area_status"] == "certified":
                assert math.isfinite(float(df.loc[i, "area"]))


def test_a_batch_of_designs_that_all_certify_nothing():
    # every piece of every design empty (found by a review: the hull of no points
    # raised); each row is the single path's answer
    overrides = {"disturbance.force[0]": [50.0, 50.0], "disturbance.force[1]": [50.0, 50.0]}
    df = evaluate(F3, overrides, ["area", "chebyshev_radius"])
    for i in range(2):
        expected = single_path(with_overrides(F3, {p: v[i] for p, v in overrides.items()}),
                               ["area", "chebyshev_radius"])
        assert df.loc[i, "area_status"] == expected["area"].status == "empty"
        assert df.loc[i, "chebyshev_radius_status"] == expected["chebyshev_radius"].status
        assert pd.isna(df.loc[i, "chebyshev_radius"])


@pytest.mark.parametrize("stem", ["acc2004-table1-xy-F3", "acc2004-table1-x-F3"])
def test_phase_under_a_boundary_layer_with_g_changing_sign_is_answered(stem):
    # found by a review: F_z = 150 N > m g (G takes both signs) on design 1, next to an
    # ordinary design 0: phase's own piece and tight's alternative have binding-corner
    # arrays of different widths, which merging them must widen (it raised)
    base = load_problem(shipped(stem))
    overrides = {"certify.switching": ["boundary_layer"] * 2,
                 "certify.layer_width": [0.001, 0.002],
                 "disturbance.force[2]": [0.0, 150.0]}
    metrics = ["area", "chebyshev_radius"]
    df = evaluate(base, overrides, metrics, method="phase")
    for i in range(2):
        design = with_overrides(base, {k: v[i] for k, v in overrides.items()})
        expected = single_path(design.with_method("phase"), metrics)
        for m in metrics:
            assert df.loc[i, f"{m}_status"] == expected[m].status, (i, m)
            if expected[m].value is None:
                assert pd.isna(df.loc[i, m]), (i, m)
            else:
                assert float(df.loc[i, m]) == pytest.approx(expected[m].value, rel=1e-9,
                                                            abs=1e-12)
