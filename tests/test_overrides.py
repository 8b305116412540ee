"""The validation shortcut of ``certify.overrides`` (``_replaced``,
``checked_columns``) must accept and refuse exactly what the problem reader does,
with the reader's message, whatever the order of the overridden paths."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from factories import read_overridden, shipped

from certify.batch import evaluate
from certify.errors import ProblemError
from certify.overrides import problem_document, with_overrides
from certify.problem import load_problem

F3 = load_problem(shipped("acc2004-table1-xy-F3"))


def _quick(problem, values, where="W"):
    try:
        return with_overrides(problem, values, where=where), None
    except ProblemError as exc:
        return None, str(exc)


def test_a_component_later_overwritten_by_the_whole_field_is_accepted_as_the_reader_does():
    # the document gets eta[2] = -1 and then eta = 0.5 for every axis: a valid file
    values = {"controller.eta[2]": -1.0, "controller.eta": 0.5}
    read, read_error = read_overridden(F3, values)
    assert read_error is None
    quick, quick_error = _quick(F3, values)
    assert quick_error is None, quick_error
    assert quick == read


def test_evaluate_accepts_columns_the_reader_accepts():
    overrides = {"controller.eta[2]": [-1.0, -1.0], "controller.eta": [0.5, 0.4]}
    for i in range(2):
        assert read_overridden(F3, {p: v[i] for p, v in overrides.items()})[1] is None
    df = evaluate(F3, overrides, ["area"], refused="row")
    assert list(df["area_status"]) != ["refused", "refused"], list(df["reason"])


@pytest.mark.parametrize("values", [
    {"controller.eta": -1.0, "robot.mass": -1.0},                 # reader: robot first
    {"disturbance.force[2]": -1.0, "disturbance.force[0]": -2.0},  # reader: component 0 first
    {"controller.eta[3]": -1.0, "controller.eta[1]": -2.0},
    {"controller.eta": -2.0, "controller.eta[2]": -1.0},           # reader: controller.eta[0]
])
def test_several_refused_values_give_the_readers_message(values):
    assert _quick(F3, values)[1] == read_overridden(F3, values)[1]


VALUES = [1.0, 2, 0.0, -1.0, math.nan, math.inf, -math.inf, 1e300, 5e-324, 1e-3, 1e6, 1e7,
          1e7 + 1, True, "x", np.float64(3.5), np.int64(4), 1e-4, 1e4, 1e-6, [1.0, 2.0]]
PATHS = ["robot.mass", "controller.eta", "controller.lambda", "controller.eta[2]",
         "controller.lambda[5]", "disturbance.force[0]", "disturbance.force[2]",
         "disturbance.force[3]", "controller.eta[6]", "robot.gravity", "certify.min_tension"]


@pytest.mark.parametrize("path", PATHS)
def test_the_validation_shortcut_says_what_the_reader_says(path):
    for value in VALUES:
        try:
            quick, quick_error = with_overrides(F3, {path: value}, where="W"), None
        except ProblemError as exc:
            quick, quick_error = None, str(exc)
        read, read_error = read_overridden(F3, {path: value})
        assert quick_error == read_error, (path, value)
        assert quick == read, (path, value)


def test_overriding_a_design_leaves_the_base_document_as_it_was():
    document = problem_document(F3)
    before = copy.deepcopy(document)
    with_overrides(F3, {"motion.start": [0.1, 0.0, 1.0], "certify.max_tension": 90.0},
                   document=document)
    assert document == before
