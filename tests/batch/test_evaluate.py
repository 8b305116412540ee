"""Tests of ``certify.batch.evaluate`` and ``certify.overrides``: the rows equal the
single-problem path and the paper's printed equations; refusals name the design
and the field; missing numbers are NA with a status saying why."""

from __future__ import annotations

import glob
import math

import numpy as np
import pandas as pd
import pytest
from factories import PROBLEMS, shipped
from paper_equations import printed_area

from certify.batch import METRICS, evaluate
from certify.errors import ProblemError
from certify.overrides import problem_document, with_overrides
from certify.problem import load_problem, problem_from_dict
from certify.queries import chebyshev, contains, largest_box, margin, region_summary
from certify.workspace import certified_set

F3 = load_problem(shipped("acc2004-table1-xy-F3"))


@pytest.mark.parametrize("path", sorted(glob.glob(str(PROBLEMS / "*.toml"))))
def test_a_problem_document_reads_back_as_the_same_problem(path):
    problem = load_problem(path)
    assert problem_from_dict(problem_document(problem), problem.path, problem.sha256) == problem


def test_area_of_paper_designs_is_the_printed_equations():
    etas = [0.05, 0.1, 0.2, 0.3]
    masses = [9.0, 11.68, 14.0, 11.68]
    df = evaluate(F3, {"controller.eta": etas, "robot.mass": masses}, ["area"],
                  method="paper")
    for i, (eta, m) in enumerate(zip(etas, masses, strict=True)):
        assert df.loc[i, "area"] == pytest.approx(printed_area(eta, 3.0, m), rel=1e-9)
        assert df.loc[i, "area_status"] == "certified"
    assert list(df.columns[:2]) == ["controller.eta", "robot.mass"]


@pytest.mark.parametrize("stem", ["acc2004-table1-xy-F3", "illustrative-robocrane-3-3-xy-F3"])
def test_rows_equal_the_single_problem_path(stem):
    base = load_problem(shipped(stem))
    etas = [base.controller.reaching_rate[0] * s for s in (0.5, 1.0, 2.0)]
    metrics = ["area", "chebyshev_radius", "box_area", "certified", "min_tension", "pass"]
    df = evaluate(base, {"controller.eta": etas}, metrics)
    for i, eta in enumerate(etas):
        region = certified_set(base.with_reaching_rate(eta))
        task = base.requirements.region
        expected = {"area": region_summary(region).area, "chebyshev_radius":
                    chebyshev(region).radius, "box_area": largest_box(region).area,
                    "min_tension": margin(region, task).min_tension}
        for name, value in expected.items():
            assert df.loc[i, name] == pytest.approx(value, rel=1e-9, abs=1e-12), (name, i)
        assert bool(df.loc[i, "certified"]) == contains(region, task).certified


def test_a_vector_field_takes_one_vector_per_design():
    forces = [[0.0, 0.0, 0.0], [3.0, 3.0, 0.0], (6.0, 1.0, 0.0)]
    df = evaluate(F3, {"disturbance.force": forces}, ["area"], method="paper")
    assert df["area"].iloc[0] > df["area"].iloc[1] > 0
    assert df.loc[1, "area"] == pytest.approx(printed_area(0.1, 3.0), rel=1e-9)
    assert df["disturbance.force"].tolist() == forces


def test_no_overrides_is_the_base_design():
    df = evaluate(F3, {}, ["area", "pass"])
    assert len(df) == 1
    assert df.loc[0, "area"] == pytest.approx(certified_set(F3).area, rel=1e-12)
    assert bool(df.loc[0, "pass"])


def test_an_empty_set_has_no_numbers_only_statuses():
    # a disturbance far above what the controller rejects: nothing is certified
    df = evaluate(F3, {"disturbance.force": [[200.0, 200.0, 0.0]]}, list(METRICS))
    row = df.iloc[0]
    assert row["area_status"] == "empty" and row["area"] == 0.0
    for name in ("chebyshev_radius", "box_area"):
        assert pd.isna(row[name]) and row[f"{name}_status"] == "empty", name
    # the tension bound is about the task region, not the set: a negative number
    # says by how much a cable may go slack there
    assert row["min_tension_status"] == "not_certified" and row["min_tension"] < 0
    assert not bool(row["certified"]) and not bool(row["pass"])
    # the tolerated scale s of s f_hat depends on the force's direction only: the
    # base design's (3, 3, 0) N has this one's
    base = evaluate(F3, {}, ["max_disturbance"])
    assert row["max_disturbance"] == pytest.approx(base.loc[0, "max_disturbance"], rel=1e-9)


def test_an_x_y_z_design_reports_what_it_defines():
    xyz = load_problem(shipped("acc2004-table1-xyz-F0"))
    df = evaluate(xyz, {}, ["area", "chebyshev_radius", "certified"])
    assert pd.isna(df.loc[0, "area"]) and df.loc[0, "area_status"] == "not_applicable"
    assert df.loc[0, "chebyshev_radius_status"] == "not_applicable"
    assert bool(df.loc[0, "certified"])


def test_a_design_without_a_requirement_region_has_no_region_metrics():
    bare = load_problem(shipped("acc2004-table1-x-F3"))
    bare = with_overrides(bare, {}) if bare.requirements.region is None else bare
    doc = problem_document(bare)
    doc["requirements"] = {}
    bare = problem_from_dict(doc, "bare.toml")
    df = evaluate(bare, {}, ["certified", "max_eta"])
    assert df.loc[0, "certified_status"] == "not_applicable" and pd.isna(df.loc[0, "certified"])
    assert df.loc[0, "max_eta_status"] == "not_applicable"


def test_a_bad_value_names_the_design_and_the_field():
    with pytest.raises(ProblemError, match=r"\(design 2\): robot\.mass must be within"):
        evaluate(F3, {"robot.mass": [10.0, 11.0, -1.0]}, ["area"])
    with pytest.raises(ProblemError, match=r"\(design 1\): .*disturbance\.force"):
        evaluate(F3, {"disturbance.force": [[1.0, 1.0, 0.0], [1.0, 1.0]]}, ["area"])


def test_an_unknown_field_is_refused_with_the_fields_allowed():
    with pytest.raises(ProblemError, match=r"unknown key 'robot\.colour'; expected one of: mass"):
        evaluate(F3, {"robot.colour": [1.0]}, ["area"])
    with pytest.raises(ProblemError, match=r"expected a dotted field path"):
        evaluate(F3, {"robot..mass": [1.0]}, ["area"])


def test_a_bare_value_is_not_a_list_of_designs():
    with pytest.raises(ProblemError, match=r"overrides: robot\.mass: expected a sequence with "
                                           r"one value per design, got 15\.0"):
        evaluate(F3, {"robot.mass": 15.0}, ["area"])          # type: ignore[dict-item]
    with pytest.raises(ProblemError, match=r"certify\.method: expected a sequence"):
        evaluate(F3, {"certify.method": "tight"}, ["area"])    # type: ignore[dict-item]


def test_sequences_of_different_lengths_are_refused():
    with pytest.raises(ProblemError, match=r"one value per design, got robot\.mass: 2, "
                                           r"controller\.eta: 3"):
        evaluate(F3, {"robot.mass": [10.0, 11.0], "controller.eta": [0.1, 0.2, 0.3]})


def test_unknown_metrics_and_methods_are_refused():
    with pytest.raises(ProblemError, match=r"metrics: unknown 'volume'; expected any of area"):
        evaluate(F3, {}, ["volume"])
    with pytest.raises(ProblemError, match=r"method: expected one of paper, tight, phase, "
                                           r"got 'best'"):
        evaluate(F3, {}, ["area"], method="best")


def test_every_value_is_finite_or_missing():
    df = evaluate(F3, {"controller.eta": np.linspace(0.02, 1.0, 6)}, list(METRICS))
    for name in METRICS:
        for v in df[name]:
            assert pd.isna(v) or isinstance(v, (bool, np.bool_)) or math.isfinite(v)


def test_a_component_of_a_vector_field_can_vary():
    df = evaluate(F3, {"disturbance.force[0]": [3.0, 1.0]}, ["area"], method="paper")
    whole = evaluate(F3, {"disturbance.force": [[3.0, 3.0, 0.0], [1.0, 3.0, 0.0]]}, ["area"],
                     method="paper")
    assert list(df["area"]) == list(whole["area"])
    assert df.loc[0, "area"] == pytest.approx(printed_area(0.1, 3.0), rel=1e-9)
    # a gain written once for every axis: only the component named changes
    one_axis = with_overrides(F3, {"controller.eta[1]": 0.3})
    assert one_axis.controller.reaching_rate == (0.1, 0.3, 0.1, 0.1, 0.1, 0.1)


def test_a_component_of_a_scalar_or_beyond_the_vector_is_refused():
    with pytest.raises(ProblemError, match=r"'robot\.mass\[0\]': robot\.mass is not a vector"):
        evaluate(F3, {"robot.mass[0]": [1.0]}, ["area"])
    with pytest.raises(ProblemError, match=r"disturbance\.force has no component 3 "
                                           r"\(it has 3, from 0\)"):
        evaluate(F3, {"disturbance.force[3]": [1.0]}, ["area"])


def test_refused_designs_can_be_rows_numbered_from_the_first_design():
    df = evaluate(F3, {"robot.mass": [11.0, -1.0]}, ["area", "pass"], refused="row",
                  first_design=40)
    assert list(df.index) == [40, 41]
    assert df.loc[40, "reason"] == "" and df.loc[40, "area_status"] == "certified"
    assert df.loc[41, "area_status"] == df.loc[41, "pass_status"] == "refused"
    assert pd.isna(df.loc[41, "area"]) and pd.isna(df.loc[41, "pass"])
    assert "(design 41): robot.mass must be within" in df.loc[41, "reason"]
    with pytest.raises(ProblemError, match=r"refused: expected 'raise' or 'row', got 'skip'"):
        evaluate(F3, {}, ["area"], refused="skip")


def test_a_method_that_cannot_bound_a_design_refuses_it():
    doc = problem_document(F3)
    doc["certify"]["switching"] = "boundary_layer"
    doc["certify"]["layer_width"] = 0.01
    layer = problem_from_dict(doc, "layer.toml")
    with pytest.raises(ProblemError, match=r"'paper' assumes ideal sliding"):
        evaluate(layer, {}, ["area"], method="paper")
    df = evaluate(layer, {}, ["area"], method="paper", refused="row")
    assert df.loc[0, "area_status"] == "refused" and "ideal sliding" in df.loc[0, "reason"]
