"""The stacked searches (``certify.batch.searches``) against the single path's own
(``certify.queries.robustness``): the same answers on known excess functions, every
design at once; and ``max_disturbance`` of many designs against
``certify.queries.max_disturbance`` design by design, with designs whose set keeps
the larger of two pieces left to the single path."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from factories import assert_metric_equals_single_path, shipped

from certify.batch import evaluate, searches
from certify.batch.searches import LOWER_BOUND, largest_on_grid, largest_scales
from certify.batch.stacked import Designs
from certify.problem import load_problem
from certify.queries.robustness import CEILING, ETA_GRID, largest_certified
from certify.queries.robustness import largest_on_grid as single_largest_on_grid
from certify.shapes import Box

F3 = load_problem(shipped("acc2004-table1-xy-F3"))


@pytest.fixture(autouse=True)
def every_bracket_stacked(monkeypatch):
    """Refine every bracket here, however few are left (the default leaves the last
    few to the single path, a cost choice), so that the stacked route is what is
    tested."""
    monkeypatch.setattr(searches, "FEW", 1)


def excess_functions():
    """Monotone excesses with known thresholds: linear, steep, flat-ish, a kink, a
    jump to infinity, certified nowhere, certified up to the ceiling."""
    return [
        lambda s: 0.01 * (s - 4.31065),
        lambda s: 50.0 * (s - 0.0123),
        lambda s: 1e-6 * (s - 733.0),
        lambda s: np.where(s < 2.5, 0.02 * (s - 3.0), 0.1 * (s - 2.7)),
        lambda s: np.where(s < 6.0, 0.01 * (s - 7.0), np.inf),
        lambda s: 0.05 + 0.0 * s,
        lambda s: -1.0 + 0.0 * s,
    ]


def test_the_stacked_search_answers_as_the_single_paths_search():
    functions = excess_functions()
    n = len(functions)

    def probe(rows, x):
        return np.array([float(functions[r](v)) for r, v in zip(rows, x, strict=True)]), \
            np.ones(len(rows), dtype=bool)

    found = largest_scales(probe, n)
    for i, f in enumerate(functions):
        want = largest_certified(lambda s, f=f: float(f(s)), smallest=0.0)
        if want.value is None:
            assert np.isnan(found.value[i]) and found.status[i] == "not_certified"
            assert found.decided[i]
        elif want.at_ceiling:
            assert found.at_ceiling[i] and found.value[i] == CEILING and found.decided[i]
        else:
            assert found.value[i] == pytest.approx(want.value, rel=1e-9), i
    # the kink and the jump are refined too; only the flat function is not clear of 0
    # at its answer's neighbours (its excess there is ±4e-10 · 733 · 1e-6 m, under 1e-11)
    assert found.decided.tolist() == [True, True, False, True, True, True, True]


def test_a_test_left_to_the_single_path_leaves_its_design_to_it():
    def probe(rows, x):
        return 0.01 * (x - 3.0), rows != 1

    found = largest_scales(probe, 3)
    assert found.decided.tolist() == [True, False, True]


def interval_functions():
    """Excesses certified on an interval of η (known ends), as ``phase``'s are: below
    zero between a and b (off the grid: a grid value at an end would be a test too
    close to 0 to be clear, left to the single path); and certified nowhere, and up
    to the grid's top."""
    def interval(a, b, slope=1.0):
        return lambda x: slope * np.maximum(a - x, x - b)
    return [interval(0.02, 0.731), interval(1.1e-3, 0.0517), interval(0.3, 45.1),
            interval(5e-4, 2.2e-4), lambda x: -1.0 + 0.0 * x, interval(0.105, 0.11)]


@pytest.mark.parametrize("own", [None, 0.05, 0.2, 1e-5])
def test_the_stacked_grid_search_answers_as_the_single_paths_search(own):
    # with the design's own η as the single path takes it: none, inside the interval
    # (the grid above it bisected), outside it (the whole grid), off the grid
    functions = interval_functions()
    n = len(functions)

    def probe(rows, x):
        return np.array([float(functions[r](v)) for r, v in zip(rows, x, strict=True)]), \
            np.ones(len(rows), dtype=bool)

    inside = np.full(n, np.nan if own is None else own)
    found = largest_on_grid(probe, n, inside)
    for i, f in enumerate(functions):
        want = single_largest_on_grid(lambda x, f=f: float(f(x)), ETA_GRID, inside=own)
        if want.value is None:
            assert np.isnan(found.value[i]) and found.status[i] == "not_certified", i
        elif want.at_ceiling:
            assert found.at_ceiling[i] and found.value[i] == ETA_GRID[-1], i
        else:
            assert found.value[i] == pytest.approx(want.value, rel=1e-9), i
        assert found.decided[i], i


def table1_designs(seed, n):
    rng = np.random.default_rng(seed)
    return {"controller.eta": list(rng.uniform(0.03, 0.6, n)),
            "robot.mass": list(rng.uniform(6.0, 20.0, n)),
            "disturbance.force[0]": list(rng.uniform(0.0, 6.0, n)),
            "controller.lambda": list(rng.uniform(0.05, 0.2, n))}


def assert_search_equals_single_path(metric, base, overrides, method, least_decided):
    """Every design's ``metric`` (a search) from ``evaluate`` equals the single path's
    to 1e-9 and in status, and at least ``least_decided`` were stacked."""
    decided = assert_metric_equals_single_path(metric, base, overrides, method)
    assert decided.mean() >= least_decided, "the stacked search was not used"
    return decided


@pytest.mark.parametrize("method", ["paper", "tight", "phase"])
def test_max_disturbance_of_many_designs_equals_the_single_problem_path(method):
    assert_search_equals_single_path("max_disturbance", F3, table1_designs(81, 40), method, 0.8)


@pytest.mark.parametrize(("stem", "method"), [("acc2004-table1-x-F3", "phase"),
                                              ("acc2004-table1-xyz-F0", "paper")])
def test_max_disturbance_of_other_motions_equals_the_single_problem_path(stem, method):
    overrides = table1_designs(83, 30)
    if "xyz" in stem:
        overrides["disturbance.force[2]"] = list(np.linspace(0.0, 8.0, 30))
    assert_search_equals_single_path("max_disturbance", load_problem(shipped(stem)),
                                     overrides, method, 0.6)


def test_designs_whose_set_keeps_the_larger_of_two_pieces_are_the_single_paths():
    # λ = 1: phase's reaching windows are tried, so a piece may win below a scale and
    # another above it; the single path's search route decides its answer there
    overrides = table1_designs(85, 8) | {"controller.lambda": [1.0] * 8}
    decided = assert_search_equals_single_path("max_disturbance", F3, overrides, "phase", 0.0)
    assert not decided.any()


def test_a_task_certified_at_no_disturbance_has_no_number():
    # far beyond the reach: not even the undisturbed design certifies it
    designs = {"controller.eta": [0.3] * 20, "robot.mass": list(np.linspace(8.0, 15.0, 20))}
    wide = replace(F3, requirements=replace(F3.requirements,
                                            region=Box(((0.0, 0.3), (0.0, 0.3)))))
    df = evaluate(wide, designs, ["max_disturbance"], method="paper")
    assert set(df["max_disturbance_status"]) == {"not_certified"}
    assert df["max_disturbance"].isna().all()
    assert LOWER_BOUND not in set(df["max_disturbance_status"])


@pytest.mark.parametrize(("stem", "method"), [
    ("acc2004-table1-xy-F3", "paper"), ("acc2004-table1-xy-F3", "tight"),
    ("acc2004-table1-xy-F3", "phase"), ("acc2004-table1-xyz-F0", "phase")])
def test_max_eta_of_many_designs_equals_the_single_problem_path(stem, method):
    assert_search_equals_single_path("max_eta", load_problem(shipped(stem)),
                                     table1_designs(87, 30), method, 0.7)


def test_an_eta_set_on_one_axis_alone_is_searched_as_the_single_path_searches_it():
    # the six η are then not one value, so the single path scans the whole grid; read
    # one by one the stacked designs know it and scan it too; read by column (the
    # three translational η alone) they do not, and leave it to the single path
    overrides = {"controller.eta[3]": list(np.linspace(0.05, 0.2, 4))}
    decided = assert_search_equals_single_path("max_eta", F3, overrides, "paper", 1.0)
    assert decided.all()
    by_column = Designs.of([F3]).with_columns({"controller.eta[3]": np.array([0.05, 0.1])})
    assert by_column.eta_uniform.tolist() == [-1, -1]
    assert Designs.of([F3]).eta_uniform.tolist() == [1]
