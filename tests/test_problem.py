"""Tests of the problem-file reader, ``certify.problem``."""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from factories import edit, out_of_range, range_text, table1
from hypothesis import given, settings
from hypothesis import strategies as st

import certify
from certify.errors import CertifyError, ProblemError, RegionSyntaxError
from certify.problem import (
    DEFAULT_METHOD,
    METHODS,
    Controller,
    Disturbance,
    Motion,
    Problem,
    Requirements,
    Robot,
    load_problem,
    problem_from_dict,
)
from certify.shapes import Box, Polygon

#: The method list as the messages spell it, e.g. "'paper', 'tight'".
LISTED_METHODS = ", ".join(repr(m) for m in METHODS)

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
SHIPPED = sorted(PROBLEMS.glob("*.toml"))


ALLOWED = {
    "": "name, source, description, robot, controller, disturbance, motion, certify, "
        "requirements",
    "robot": "mass, inertia, base_half_edge, platform_half_edge, gravity, base, platform, "
             "center_of_mass",
    "controller": "lambda, eta",
    "disturbance": "force",
    "motion": "kind, start, depth_range",
    "certify": "method, min_tension, max_tension, switching, layer_width, sample_time",
    "requirements": "region, min_tension, disturbance_scale, reaching_rate, area",
    "requirements.region": "box, polygon, depth",
}


def exactly(path: Path | str, message: str) -> str:
    """A ``match`` pattern for the whole message ``<path>: <message>``."""
    return "^" + re.escape(f"{path}: {message}") + "$"


def assert_rejected(write_toml, doc: dict[str, Any], message: str) -> None:
    path = write_toml(doc)
    with pytest.raises(ProblemError, match=exactly(path, message)):
        load_problem(path)


# --------------------------------------------------------------------------- shipped problems


def test_problems_are_shipped():
    names = {p.name for p in SHIPPED}
    assert {"acc2004-table1-xy-F0.toml", "acc2004-table1-xy-F3.toml"} <= names


@pytest.mark.parametrize("path", [p for p in SHIPPED if p.name.startswith("acc2004-")],
                         ids=lambda p: p.name)
def test_shipped_problem_has_table1_values(path):
    problem = load_problem(path)
    assert isinstance(problem, Problem)
    assert problem.name.startswith("ACC 2004 Table I")
    assert "Table I" in problem.source
    assert problem.robot == Robot(mass=11.68, inertia=(0.58, 0.58, 1.16),
                                  base_half_edge=0.4728, platform_half_edge=0.1485,
                                  gravity=9.81)
    assert problem.controller.surface_slope == (0.1, 0.1, 0.1, 0.1, 0.1, 0.1)
    assert problem.controller.reaching_rate == (0.1, 0.1, 0.1, 0.1, 0.1, 0.1)
    assert problem.motion.start == (0.0, 0.0, 1.0)
    assert problem.motion.depth == 1.0
    assert problem.method == "paper"
    assert problem.path == str(path)
    assert problem.sha256 == hashlib.sha256(path.read_bytes()).hexdigest()
    np.testing.assert_array_equal(problem.robot.mass_matrix_diagonal,
                                  [11.68, 11.68, 11.68, 0.58, 0.58, 1.16])


@pytest.mark.parametrize("name", ["acc2004-table1-xy-F0.toml", "acc2004-table1-xy-F3.toml"])
def test_shipped_xy_problems_fig2(name):
    problem = load_problem(PROBLEMS / name)
    assert problem.motion == Motion(kind="xy", start=(0.0, 0.0, 1.0))
    assert problem.motion.dimension == 2
    np.testing.assert_array_equal(problem.motion.start_set_point, [0.0, 0.0])
    assert problem.requirements == Requirements(
        region=Box(((0.0, 0.05), (0.0, 0.05))), min_tension=0.0, disturbance_scale=3.0)


@pytest.mark.parametrize(("name", "kind", "force"), [
    ("acc2004-table1-x-F0.toml", "x", (0.0, 0.0, 0.0)),
    ("acc2004-table1-x-F3.toml", "x", (3.0, 0.0, 0.0)),
    ("acc2004-table1-y-F0.toml", "y", (0.0, 0.0, 0.0)),
    ("acc2004-table1-y-F3.toml", "y", (0.0, 3.0, 0.0)),
    ("acc2004-table1-z-F0.toml", "z", (0.0, 0.0, 0.0)),
    ("acc2004-table1-z-F3.toml", "z", (0.0, 0.0, 3.0)),
    ("acc2004-table1-xyz-F0.toml", "xyz", (0.0, 0.0, 0.0)),
])
def test_shipped_problems_of_figs_3_to_5_and_eq33(name, kind, force):
    problem = load_problem(PROBLEMS / name)
    assert problem.motion.kind == kind
    assert problem.disturbance.force == force
    assert problem.requirements.region is not None
    assert problem.requirements.region.dimension == problem.motion.dimension


def test_shipped_disturbances_are_0_and_3_newton():
    f0 = load_problem(PROBLEMS / "acc2004-table1-xy-F0.toml")
    f3 = load_problem(PROBLEMS / "acc2004-table1-xy-F3.toml")
    assert f0.disturbance.force == (0.0, 0.0, 0.0)
    assert f3.disturbance.force == (3.0, 3.0, 0.0)
    np.testing.assert_array_equal(f3.disturbance.bound, [3.0, 3.0, 0.0, 0.0, 0.0, 0.0])
    # The two files differ only in the disturbance (and the name and source).
    assert dataclasses.replace(f3, disturbance=f0.disturbance, name=f0.name, source=f0.source,
                               path=f0.path, sha256=f0.sha256) == f0


def test_load_problem_accepts_a_string_path():
    path = PROBLEMS / "acc2004-table1-xy-F0.toml"
    assert load_problem(str(path)) == load_problem(path)


# --------------------------------------------------------------------------- valid documents


def test_table1_document_loads(write_toml):
    path = write_toml(table1())
    problem = load_problem(path)
    assert problem.name == "Table I"
    assert problem.robot.mass == 11.68
    assert problem.path == str(path)


def test_optional_sections_and_keys_take_defaults(write_toml):
    doc = table1()
    for dotted in ("source", "robot.gravity", "disturbance", "certify", "requirements"):
        edit(doc, dotted)
    problem = load_problem(write_toml(doc))
    assert problem.source == ""
    assert problem.robot.gravity == 9.81
    assert problem.disturbance == Disturbance((0.0, 0.0, 0.0))
    assert problem.method == DEFAULT_METHOD == "phase"
    assert problem.requirements == Requirements()
    assert not problem.requirements.needs_region


def test_empty_certify_table_takes_default_method(write_toml):
    problem = load_problem(write_toml(edit(table1(), "certify", {})))
    assert problem.method == "phase"


def test_description_is_allowed(write_toml):
    problem = load_problem(write_toml(edit(table1(), "description", "a longer text")))
    assert problem.name == "Table I"


def test_integers_are_accepted_as_numbers_and_stored_as_floats(write_toml):
    doc = edit(table1(), "robot.mass", 12)
    edit(doc, "robot.inertia", [1, 1, 2])
    edit(doc, "controller.eta", 1)
    problem = load_problem(write_toml(doc))
    assert problem.robot.mass == 12.0 and type(problem.robot.mass) is float
    assert problem.robot.inertia == (1.0, 1.0, 2.0)
    assert all(type(v) is float for v in problem.robot.inertia)
    assert problem.controller.reaching_rate == (1.0,) * 6


def test_per_axis_gains_are_kept_in_order(write_toml):
    lam = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    eta = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    doc = edit(edit(table1(), "controller.lambda", lam), "controller.eta", eta)
    controller = load_problem(write_toml(doc)).controller
    assert controller == Controller(surface_slope=tuple(lam), reaching_rate=tuple(eta))


@pytest.mark.parametrize("method", METHODS)
def test_every_method_is_accepted(write_toml, method):
    assert load_problem(write_toml(edit(table1(), "certify.method", method))).method == method


def test_requirement_values_are_read(write_toml):
    doc = edit(table1(), "requirements", {
        "region": {"polygon": [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05]]},
        "min_tension": 2.5, "disturbance_scale": 0.5, "reaching_rate": 0.2, "area": 1e-3,
    })
    rq = load_problem(write_toml(doc)).requirements
    assert rq == Requirements(region=Polygon(((0.0, 0.0), (0.05, 0.0), (0.0, 0.05))),
                              min_tension=2.5, disturbance_scale=0.5, reaching_rate=0.2,
                              area=1e-3)
    assert rq.needs_region


def test_area_requirement_needs_no_region(write_toml):
    doc = edit(table1(), "requirements", {"area": 0.01})
    rq = load_problem(write_toml(doc)).requirements
    assert rq == Requirements(area=0.01)
    assert not rq.needs_region


def test_zero_disturbance_and_zero_requirements_are_allowed(write_toml):
    doc = edit(table1(), "requirements.area", 0.0)
    problem = load_problem(write_toml(doc))
    assert problem.disturbance.force == (0.0, 0.0, 0.0)
    assert problem.requirements.min_tension == 0.0
    assert problem.requirements.area == 0.0


def test_start_may_be_off_centre(write_toml):
    motion = load_problem(write_toml(edit(table1(), "motion.start", [0.1, -0.2, 0.5]))).motion
    assert motion.depth == 0.5
    np.testing.assert_array_equal(motion.start_set_point, [0.1, -0.2])


def test_sha256_is_the_digest_of_the_file_bytes(write_toml):
    path = write_toml(table1())
    assert load_problem(path).sha256 == hashlib.sha256(path.read_bytes()).hexdigest()
    assert problem_from_dict(table1()).sha256 == ""
    assert problem_from_dict(table1()).path == "<memory>"


def test_comments_change_only_the_digest(write_toml):
    a = load_problem(write_toml(table1(), "a.toml"))
    b = load_problem(write_toml("# a comment\n" + Path(a.path).read_text(), "b.toml"))
    assert a.sha256 != b.sha256
    assert dataclasses.replace(b, path=a.path, sha256=a.sha256) == a


# --------------------------------------------------------------------------- bad values

NON_POSITIVE = [
    ("robot.mass", -3, out_of_range("robot.mass", "-3")),
    ("robot.mass", 0, out_of_range("robot.mass", "0")),
    ("robot.mass", 0.0, out_of_range("robot.mass", "0.0")),
    ("robot.mass", -0.0, out_of_range("robot.mass", "-0.0")),
    ("robot.inertia", [0.58, -0.58, 1.16], out_of_range("robot.inertia[1]", "-0.58")),
    ("robot.inertia", [0.58, 0.58, 0.0], out_of_range("robot.inertia[2]", "0.0")),
    ("robot.base_half_edge", 0.0, out_of_range("robot.base_half_edge", "0.0")),
    ("robot.base_half_edge", -0.4728, out_of_range("robot.base_half_edge", "-0.4728")),
    ("robot.platform_half_edge", 0, out_of_range("robot.platform_half_edge", "0")),
    ("robot.platform_half_edge", -0.1485,
     out_of_range("robot.platform_half_edge", "-0.1485")),
    ("robot.gravity", 0.0, out_of_range("robot.gravity", "0.0")),
    ("robot.gravity", -9.81, out_of_range("robot.gravity", "-9.81")),
    ("controller.lambda", 0.0, out_of_range("controller.lambda", "0.0")),
    ("controller.lambda", -0.1, out_of_range("controller.lambda", "-0.1")),
    ("controller.lambda", [0.1, 0.1, 0.1, 0.1, 0.1, -0.1],
     out_of_range("controller.lambda[5]", "-0.1")),
    ("controller.eta", 0, out_of_range("controller.eta", "0")),
    ("controller.eta", -0.1, out_of_range("controller.eta", "-0.1")),
    ("controller.eta", [0.1, 0.1, 0.0, 0.1, 0.1, 0.1], out_of_range("controller.eta[2]", "0.0")),
    ("disturbance.force", [-3.0, 3.0, 0.0], out_of_range("disturbance.force[0]", "-3.0")),
    ("disturbance.force", [3.0, 3.0, -0.5], out_of_range("disturbance.force[2]", "-0.5")),
    ("motion.start", [0.0, 0.0, 0.0],
     "motion.start[2] must be >= 0.001 (the start depth z0, below the base; z points down), "
     "got 0.0"),
    ("motion.start", [0.0, 0.0, -1.0],
     "motion.start[2] must be >= 0.001 (the start depth z0, below the base; z points down), "
     "got -1.0"),
    ("requirements.min_tension", -1.0, out_of_range("requirements.min_tension", "-1.0")),
    ("requirements.disturbance_scale", -0.5,
     out_of_range("requirements.disturbance_scale", "-0.5")),
    ("requirements.reaching_rate", 0.0, out_of_range("requirements.reaching_rate", "0.0")),
    ("requirements.reaching_rate", -0.1, out_of_range("requirements.reaching_rate", "-0.1")),
    ("requirements.area", -1, out_of_range("requirements.area", "-1")),
]


@pytest.mark.parametrize(("field", "value", "message"), NON_POSITIVE,
                         ids=[f"{f}={v}" for f, v, _ in NON_POSITIVE])
def test_out_of_range_values_are_rejected(write_toml, field, value, message):
    assert_rejected(write_toml, edit(table1(), field, value), message)


# A field, how to put a value ``v`` in it, and the name the message uses.
FINITE_FIELDS = [
    ("robot.mass", lambda v: v, "robot.mass"),
    ("robot.inertia", lambda v: [0.58, v, 1.16], "robot.inertia[1]"),
    ("robot.base_half_edge", lambda v: v, "robot.base_half_edge"),
    ("robot.platform_half_edge", lambda v: v, "robot.platform_half_edge"),
    ("robot.gravity", lambda v: v, "robot.gravity"),
    ("controller.lambda", lambda v: v, "controller.lambda"),
    ("controller.eta", lambda v: [0.1] * 5 + [v], "controller.eta[5]"),
    ("disturbance.force", lambda v: [v, 0.0, 0.0], "disturbance.force[0]"),
    ("motion.start", lambda v: [v, 0.0, 1.0], "motion.start[0]"),
    ("motion.start", lambda v: [0.0, 0.0, v], "motion.start[2]"),
    ("requirements.min_tension", lambda v: v, "requirements.min_tension"),
    ("requirements.disturbance_scale", lambda v: v, "requirements.disturbance_scale"),
    ("requirements.area", lambda v: v, "requirements.area"),
]


@pytest.mark.parametrize(("value", "shown"), [(math.nan, "nan"), (math.inf, "inf"),
                                              (-math.inf, "-inf")], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize(("field", "put", "name"), FINITE_FIELDS,
                         ids=[n for _, _, n in FINITE_FIELDS])
def test_nan_and_inf_are_rejected(write_toml, field, put, name, value, shown):
    assert_rejected(write_toml, edit(table1(), field, put(value)),
                    f"{name} must be a finite number {range_text(name)}, got {shown}")


def test_toml_nan_literal_is_rejected(write_toml):
    text = (PROBLEMS / "acc2004-table1-xy-F0.toml").read_text(encoding="utf-8")
    assert "mass = 11.68" in text
    path = write_toml(text.replace("mass = 11.68", "mass = -nan"))
    with pytest.raises(ProblemError, match=exactly(path, "robot.mass must be a finite number "
                                                         f"{range_text('robot.mass')}, got nan")):
        load_problem(path)


WRONG_TYPES = [
    ("robot.mass", "11.68", "robot.mass must be a number, got '11.68'"),
    ("robot.mass", True, "robot.mass must be a number, got true (a boolean)"),
    ("robot.mass", False, "robot.mass must be a number, got false (a boolean)"),
    ("robot.mass", [11.68], "robot.mass must be a number, got [11.68]"),
    ("robot.mass", {"value": 11.68},
     "robot.mass must be a number, got a table with keys ['value']"),
    ("robot.gravity", True, "robot.gravity must be a number, got true (a boolean)"),
    ("robot.base_half_edge", "0.4728",
     "robot.base_half_edge must be a number, got '0.4728'"),
    ("robot.inertia", {"x": 0.58},
     "robot.inertia must be a list of 3 numbers, got a table with keys ['x']"),
    ("robot.inertia", "0.58", "robot.inertia must be a list of 3 numbers, got '0.58'"),
    ("robot.inertia", 0.58, "robot.inertia must be a list of 3 numbers, got 0.58"),
    ("robot.inertia", [0.58, True, 1.16],
     "robot.inertia[1] must be a number, got true (a boolean)"),
    ("robot.inertia", [0.58, "0.58", 1.16], "robot.inertia[1] must be a number, got '0.58'"),
    ("controller.lambda", "0.1",
     "controller.lambda must be a number or a list of 6 numbers, got '0.1'"),
    ("controller.lambda", True,
     "controller.lambda must be a number or a list of 6 numbers, got true (a boolean)"),
    ("controller.eta", {"x": 0.1},
     "controller.eta must be a number or a list of 6 numbers, got a table with keys ['x']"),
    ("controller.eta", [0.1] * 5 + [True],
     "controller.eta[5] must be a number, got true (a boolean)"),
    ("disturbance.force", {"x": 3.0},
     "disturbance.force must be a list of 3 numbers, got a table with keys ['x']"),
    ("disturbance.force", 3.0, "disturbance.force must be a list of 3 numbers, got 3.0"),
    ("disturbance.force", [3.0, False, 0.0],
     "disturbance.force[1] must be a number, got false (a boolean)"),
    ("motion.start", [0.0, 0.0, "1"], "motion.start[2] must be a number, got '1'"),
    ("motion.start", {"z": 1.0},
     "motion.start must be a list of 3 numbers, got a table with keys ['z']"),
    ("motion.kind", 2, "motion.kind must be a string, got 2"),
    ("motion.kind", ["xy"], "motion.kind must be a string, got ['xy']"),
    ("name", 3, "name must be a string, got 3"),
    ("name", True, "name must be a string, got true (a boolean)"),
    ("source", ["a"], "source must be a string, got ['a']"),
    ("certify.method", True, "certify.method must be a string, got true (a boolean)"),
    ("requirements.min_tension", "0", "requirements.min_tension must be a number, got '0'"),
    ("requirements.area", False, "requirements.area must be a number, got false (a boolean)"),
    ("requirements.reaching_rate", [0.1],
     "requirements.reaching_rate must be a number, got [0.1]"),
    ("robot", 3, "robot must be a table, got 3"),
    ("controller", [0.1, 0.1], "controller must be a table, got [0.1, 0.1]"),
    ("disturbance", "none", "disturbance must be a table, got 'none'"),
    ("motion", "xy", "motion must be a table, got 'xy'"),
    ("certify", "paper", "certify must be a table, got 'paper'"),
    ("requirements", True, "requirements must be a table, got true (a boolean)"),
    ("requirements.region", [[0.0, 1.0], [0.0, 1.0]],
     "requirements.region must be a table, got [[0.0, 1.0], [0.0, 1.0]]"),
]


@pytest.mark.parametrize(("field", "value", "message"), WRONG_TYPES,
                         ids=[f"{f}={v!r}" for f, v, _ in WRONG_TYPES])
def test_wrong_types_are_rejected(write_toml, field, value, message):
    assert_rejected(write_toml, edit(table1(), field, value), message)


WRONG_LENGTHS = [
    ("robot.inertia", [0.58, 0.58], "robot.inertia must be a list of 3 numbers, got [0.58, 0.58]"),
    ("robot.inertia", [0.58] * 4,
     "robot.inertia must be a list of 3 numbers, got [0.58, 0.58, 0.58, 0.58]"),
    ("robot.inertia", [], "robot.inertia must be a list of 3 numbers, got []"),
    ("controller.lambda", [0.1] * 5,
     "controller.lambda must be a list of 6 numbers, got [0.1, 0.1, 0.1, 0.1, 0.1]"),
    ("controller.lambda", [0.1],
     "controller.lambda must be a list of 6 numbers, got [0.1]"),
    ("controller.eta", [0.1] * 7,
     "controller.eta must be a list of 6 numbers, got [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]"),
    ("disturbance.force", [3.0, 3.0],
     "disturbance.force must be a list of 3 numbers, got [3.0, 3.0]"),
    ("motion.start", [0.0, 1.0], "motion.start must be a list of 3 numbers, got [0.0, 1.0]"),
    ("motion.start", [0.0, 0.0, 1.0, 0.0],
     "motion.start must be a list of 3 numbers, got [0.0, 0.0, 1.0, 0.0]"),
]


@pytest.mark.parametrize(("field", "value", "message"), WRONG_LENGTHS,
                         ids=[f"{f}-len{len(v)}" for f, v, _ in WRONG_LENGTHS])
def test_wrong_vector_lengths_are_rejected(write_toml, field, value, message):
    assert_rejected(write_toml, edit(table1(), field, value), message)


def test_long_lists_are_shortened_in_messages(write_toml):
    path = write_toml(edit(table1(), "controller.lambda", [0.123456789] * 20))
    with pytest.raises(ProblemError) as info:
        load_problem(path)
    message = str(info.value)
    assert message.startswith(f"{path}: controller.lambda must be a list of 6 numbers, got [")
    assert message.endswith("...]")
    assert len(message) < len(str(path)) + 120


@pytest.mark.parametrize("value", ["XY", "yz", "", "planar"])
def test_motion_kind_must_be_known(write_toml, value):
    assert_rejected(write_toml, edit(table1(), "motion.kind", value),
                    "motion.kind must be one of 'x', 'y', 'z', 'xy', 'xyz', "
                    f"got {value!r}")


@pytest.mark.parametrize("value", ["fast", "Paper", "exact", ""])
def test_unknown_method_is_rejected(write_toml, value):
    assert_rejected(write_toml, edit(table1(), "certify.method", value),
                    f"certify.method must be one of {LISTED_METHODS}, got {value!r}")


# --------------------------------------------------------------------------- keys

UNKNOWN_KEYS = [
    ("", "nmae"),
    ("", "colour"),
    ("robot", "masss"),
    ("robot", "Mass"),
    ("controller", "lamda"),
    ("disturbance", "forces"),
    ("motion", "kinds"),
    ("certify", "metod"),
    ("requirements", "min_tensoin"),
    ("requirements.region", "boxx"),
]


@pytest.mark.parametrize(("section", "key"), UNKNOWN_KEYS,
                         ids=[f"{s or 'top'}.{k}" for s, k in UNKNOWN_KEYS])
def test_unknown_keys_are_rejected_at_every_level(write_toml, section, key):
    dotted = f"{section}.{key}" if section else key
    doc = edit(table1(), dotted, 1.0)
    assert_rejected(write_toml, doc,
                    f"unknown key {dotted!r}; expected one of: {ALLOWED[section]}")


def test_unknown_top_level_table_is_rejected(write_toml):
    doc = table1()
    doc["robott"] = {"mass": 1.0}
    assert_rejected(write_toml, doc, f"unknown key 'robott'; expected one of: {ALLOWED['']}")


MISSING_KEYS = ["name", "robot", "controller", "motion",
                "robot.mass", "robot.inertia", "robot.base_half_edge",
                "robot.platform_half_edge", "controller.lambda", "controller.eta",
                "disturbance.force", "motion.kind", "motion.start"]


@pytest.mark.parametrize("dotted", MISSING_KEYS)
def test_missing_required_keys_are_rejected(write_toml, dotted):
    assert_rejected(write_toml, edit(table1(), dotted), f"missing required key {dotted!r}")


def test_empty_file_is_missing_name(write_toml):
    path = write_toml("")
    with pytest.raises(ProblemError, match=exactly(path, "missing required key 'name'")):
        load_problem(path)


@pytest.mark.parametrize("key", ["min_tension", "disturbance_scale", "reaching_rate"])
def test_requirement_without_region_is_rejected(write_toml, key):
    doc = edit(table1(), "requirements", {key: 0.5})
    assert_rejected(write_toml, doc,
                    "requirements.region is missing; min_tension, disturbance_scale and "
                    "reaching_rate are judged over a region")


# --------------------------------------------------------------------------- regions in the file

REGION_ERRORS = [
    ({"box": [[0.05, 0.0], [0.0, 0.05]]},
     "requirements.region.box[0] must be an interval with lower < upper, got [0.05, 0.0]"),
    ({"box": [[0.0, 0.05], [0.02, 0.02]]},
     "requirements.region.box[1] must be an interval with lower < upper, got [0.02, 0.02]"),
    ({"box": [[0.0, 0.05]]},
     "requirements.region.box must be a list of 2 [lower, upper] pairs, got [[0.0, 0.05]]"),
    ({"box": [[0.0, 0.05], [0.0, 0.05], [0.0, 0.05]]},
     "requirements.region.box must be a list of 2 [lower, upper] pairs, "
     "got [[0.0, 0.05], [0.0, 0.05], [0.0, 0.05]]"),
    ({"box": [0.0, 0.05, 0.0, 0.05]},
     "requirements.region.box must be a list of 2 [lower, upper] pairs, "
     "got [0.0, 0.05, 0.0, 0.05]"),
    ({"box": [0.0, [0.0, 0.05]]},
     "requirements.region.box[0] must be a [lower, upper] pair, got 0.0"),
    ({"box": [[0.0, 0.05], [0.0]]},
     "requirements.region.box[1] must be a [lower, upper] pair, got [0.0]"),
    ({"box": [[math.nan, 0.05], [0.0, 0.05]]},
     "requirements.region.box[0][0] must be a finite number, got nan"),
    ({"box": [[0.0, 0.05], [0.0, True]]},
     "requirements.region.box[1][1] must be a number, got true (a boolean)"),
    ({"box": "0,1,0,1"},
     "requirements.region.box must be a list of 2 [lower, upper] pairs, got '0,1,0,1'"),
    ({"polygon": [[0.0, 0.0], [1.0, 0.0]]},
     "requirements.region.polygon must be a list of at least 3 [x, y] vertices, "
     "got [[0.0, 0.0], [1.0, 0.0]]"),
    ({"polygon": []},
     "requirements.region.polygon must be a list of at least 3 [x, y] vertices, got []"),
    ({"polygon": [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]},
     "requirements.region.polygon must be a polygon with positive area, "
     "got [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]"),
    ({"polygon": [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]},
     "requirements.region.polygon must be a polygon with positive area, "
     "got [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]"),
    ({"polygon": [[0.0, 0.0], [1.0, 0.0, 2.0], [0.0, 1.0]]},
     "requirements.region.polygon[1] must be an [x, y] pair, got [1.0, 0.0, 2.0]"),
    ({"polygon": [[0.0, 0.0], [1.0, "0"], [0.0, 1.0]]},
     "requirements.region.polygon[1][1] must be a number, got '0'"),
    ({"polygon": [[0.0, 0.0], [1.0, 0.0], [0.0, math.inf]]},
     "requirements.region.polygon[2][1] must be a finite number, got inf"),
    ({"box": [[0.0, 0.05], [0.0, 0.05]], "polygon": [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]},
     "requirements.region must be a table with exactly one of 'box' or 'polygon', "
     "got a table with keys ['box', 'polygon']"),
    ({}, "requirements.region must be a table with exactly one of 'box' or 'polygon', "
         "got a table with keys []"),
]


@pytest.mark.parametrize(("region", "message"), REGION_ERRORS,
                         ids=[str(i) for i in range(len(REGION_ERRORS))])
def test_bad_regions_in_the_file_are_rejected(write_toml, region, message):
    assert_rejected(write_toml, edit(table1(), "requirements.region", region), message)


def test_self_intersecting_polygon_in_the_file_is_rejected(write_toml):
    bowtie = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 1.0]]
    path = write_toml(edit(table1(), "requirements.region", {"polygon": bowtie}))
    prefix = re.escape(f"{path}: requirements.region.polygon must be a simple "
                       "(not self-intersecting) polygon (Self-intersection")
    with pytest.raises(ProblemError, match="^" + prefix + r".*\), got \[\[0\.0, 0\.0\], "):
        load_problem(path)


def test_symmetric_bowtie_in_the_file_is_reported_as_self_intersecting(write_toml):
    bowtie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]
    path = write_toml(edit(table1(), "requirements.region", {"polygon": bowtie}))
    with pytest.raises(ProblemError, match=re.escape(
            f"{path}: requirements.region.polygon must be a simple (not self-intersecting)")):
        load_problem(path)


def test_polygon_in_the_file_drops_the_repeated_closing_vertex(write_toml):
    square = [[0.0, 0.0], [0.05, 0.0], [0.05, 0.05], [0.0, 0.05], [0.0, 0.0]]
    region = load_problem(write_toml(edit(table1(), "requirements.region",
                                          {"polygon": square}))).requirements.region
    assert region == Polygon(((0.0, 0.0), (0.05, 0.0), (0.05, 0.05), (0.0, 0.05)))


# --------------------------------------------------------------------------- files


def test_file_that_is_not_toml(write_toml):
    path = write_toml("name = \n[robot\n")
    with pytest.raises(ProblemError, match="^" + re.escape(f"{path}: is not valid TOML (")):
        load_problem(path)


def test_duplicate_key_is_not_toml(write_toml):
    path = write_toml('name = "a"\nname = "b"\n')
    with pytest.raises(ProblemError, match="^" + re.escape(f"{path}: is not valid TOML (")):
        load_problem(path)


def test_json_is_not_toml(write_toml):
    path = write_toml('{"name": "a"}\n', "problem.json")
    with pytest.raises(ProblemError, match="^" + re.escape(f"{path}: is not valid TOML (")):
        load_problem(path)


def test_missing_file(tmp_path):
    path = tmp_path / "absent.toml"
    with pytest.raises(ProblemError, match=exactly(path, "no such file")):
        load_problem(path)


def test_directory(tmp_path):
    with pytest.raises(ProblemError,
                       match=exactly(tmp_path, "is a directory, expected a TOML problem file")):
        load_problem(tmp_path)


def test_non_utf8_bytes(write_toml):
    path = write_toml(b'name = "caf\xe9"\n')
    with pytest.raises(ProblemError,
                       match=exactly(path, "is not UTF-8 text, expected a TOML problem file")):
        load_problem(path)


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0,
                    reason="root can read a file without read permission")
def test_unreadable_file(write_toml):
    path = write_toml(table1())
    path.chmod(0)
    try:
        with pytest.raises(ProblemError, match=exactly(path, "cannot be read (Permission denied)")):
            load_problem(path)
    finally:
        path.chmod(0o644)


def test_problem_from_dict_names_its_source():
    with pytest.raises(ProblemError, match=exactly("x.toml", out_of_range("robot.mass", "-3"))):
        problem_from_dict(edit(table1(), "robot.mass", -3), "x.toml")
    with pytest.raises(ProblemError, match=exactly("<memory>", out_of_range("robot.mass", "-3"))):
        problem_from_dict(edit(table1(), "robot.mass", -3))


def test_huge_integer_is_a_problem_error(write_toml):
    text = (PROBLEMS / "acc2004-table1-xy-F0.toml").read_text(encoding="utf-8")
    assert "mass = 11.68" in text
    path = write_toml(text.replace("mass = 11.68", "mass = 1" + "0" * 400))
    with pytest.raises(ProblemError, match=re.escape(f"{path}: robot.mass must be")):
        load_problem(path)


def test_description_must_be_a_string(write_toml):
    assert_rejected(write_toml, edit(table1(), "description", 42),
                    "description must be a string, got 42")


# --------------------------------------------------------------------------- exceptions


def test_exceptions_subclass_the_builtin_they_refine():
    assert issubclass(ProblemError, ValueError)
    assert issubclass(ProblemError, CertifyError)
    assert issubclass(RegionSyntaxError, ValueError)
    assert issubclass(RegionSyntaxError, CertifyError)
    assert certify.ProblemError is ProblemError
    assert certify.RegionSyntaxError is RegionSyntaxError


def test_problem_error_is_caught_as_value_error(write_toml):
    with pytest.raises(ValueError):
        load_problem(write_toml(edit(table1(), "robot.mass", -3)))


# --------------------------------------------------------------------------- immutability


@pytest.fixture
def problem() -> Problem:
    return load_problem(PROBLEMS / "acc2004-table1-xy-F3.toml")


@pytest.mark.parametrize(("attr", "field", "value"), [
    (None, "name", "other"),
    (None, "method", "tight"),
    ("robot", "mass", 1.0),
    ("robot", "inertia", (1.0, 1.0, 1.0)),
    ("controller", "reaching_rate", (1.0,) * 6),
    ("disturbance", "force", (0.0, 0.0, 0.0)),
    ("motion", "start", (0.0, 0.0, 2.0)),
    ("requirements", "min_tension", 5.0),
], ids=lambda x: str(x))
def test_dataclasses_are_frozen(problem, attr, field, value):
    target = problem if attr is None else getattr(problem, attr)
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(target, field, value)


def test_vectors_are_tuples(problem):
    assert isinstance(problem.robot.inertia, tuple)
    assert isinstance(problem.controller.surface_slope, tuple)
    assert isinstance(problem.controller.reaching_rate, tuple)
    assert isinstance(problem.disturbance.force, tuple)
    assert isinstance(problem.motion.start, tuple)


# --------------------------------------------------------------------------- with_* methods


def test_with_reaching_rate(problem):
    changed = problem.with_reaching_rate(0.5)
    assert changed.controller.reaching_rate == (0.5,) * 6
    assert changed.controller.surface_slope == problem.controller.surface_slope
    assert problem.controller.reaching_rate == (0.1,) * 6
    assert dataclasses.replace(changed, controller=problem.controller) == problem


def test_with_force(problem):
    changed = problem.with_force((1, 2, 0))
    assert changed.disturbance.force == (1.0, 2.0, 0.0)
    assert all(type(f) is float for f in changed.disturbance.force)
    np.testing.assert_array_equal(changed.disturbance.bound, [1.0, 2.0, 0.0, 0.0, 0.0, 0.0])
    assert problem.disturbance.force == (3.0, 3.0, 0.0)
    assert dataclasses.replace(changed, disturbance=problem.disturbance) == problem


@pytest.mark.parametrize("method", METHODS)
def test_with_method(problem, method):
    changed = problem.with_method(method)
    assert changed.method == method
    assert problem.method == "paper"
    assert dataclasses.replace(changed, method="paper") == problem


@pytest.mark.parametrize("method", ["fast", "PAPER", ""])
def test_with_method_rejects_unknown_names(problem, method):
    with pytest.raises(ProblemError, match=exactly(
            problem.path, f"method must be one of {LISTED_METHODS}, got {method!r}")):
        problem.with_method(method)


@pytest.mark.parametrize("eta", [0.0, -0.1, math.nan, math.inf])
def test_with_reaching_rate_rejects_non_positive_or_non_finite(problem, eta):
    with pytest.raises(ProblemError, match=re.escape(f"{problem.path}: ")):
        problem.with_reaching_rate(eta)


@pytest.mark.parametrize("force", [(-1.0, 0.0, 0.0), (math.nan, 0.0, 0.0), (1.0, 2.0),
                                   (1.0, 2.0, 3.0, 4.0)], ids=str)
def test_with_force_rejects_invalid_bounds(problem, force):
    with pytest.raises(ProblemError, match=re.escape(f"{problem.path}: ")):
        problem.with_force(force)


# --------------------------------------------------------------------------- properties

_positive = (st.floats(min_value=0.0, exclude_min=True, allow_nan=False, allow_infinity=False)
             | st.integers(min_value=1, max_value=2**53))
_non_positive = (st.floats(max_value=0.0, allow_nan=False, allow_infinity=False)
                 | st.integers(min_value=-(2**53), max_value=0))


@settings(derandomize=True, max_examples=50)
@given(mass=st.floats(min_value=1e-3, max_value=1e6) | st.integers(min_value=1, max_value=10**6))
def test_any_mass_in_the_supported_range_round_trips(mass):
    problem = problem_from_dict(edit(table1(), "robot.mass", mass), "p.toml")
    assert problem.robot.mass == mass
    assert type(problem.robot.mass) is float


@settings(derandomize=True, max_examples=50)
@given(mass=_positive.filter(lambda m: not 1e-3 <= m <= 1e6))
def test_a_positive_mass_outside_the_supported_range_is_refused(mass):
    message = f"robot.mass must be {range_text('robot.mass')}, got {mass!r}"
    with pytest.raises(ProblemError, match=exactly("p.toml", message)):
        problem_from_dict(edit(table1(), "robot.mass", mass), "p.toml")


@settings(derandomize=True, max_examples=50)
@given(mass=_non_positive)
def test_any_non_positive_mass_is_rejected(mass):
    message = out_of_range("robot.mass", repr(mass))
    with pytest.raises(ProblemError, match=exactly("p.toml", message)):
        problem_from_dict(edit(table1(), "robot.mass", mass), "p.toml")


@settings(derandomize=True, max_examples=50)
@given(eta=st.floats(min_value=1e-6, max_value=1e6))
def test_scalar_eta_is_broadcast_to_six_axes(eta):
    problem = problem_from_dict(edit(table1(), "controller.eta", eta))
    assert problem.controller.reaching_rate == (eta,) * 6
    assert problem.controller == problem_from_dict(
        edit(table1(), "controller.eta", [eta] * 6)).controller


# ------------------------------------------------------------------- [certify] limits and switching

def test_tension_limits_are_read(write_toml):
    doc = edit(table1(), "certify", {"min_tension": 2.0, "max_tension": 80.0})
    problem = load_problem(write_toml(doc))
    assert (problem.tension_limits.minimum, problem.tension_limits.maximum) == (2.0, 80.0)
    assert problem.tension_limits.active


@pytest.mark.parametrize(("values", "message"), [
    ({"min_tension": -1.0}, out_of_range("certify.min_tension", "-1.0")),
    ({"max_tension": 0.0}, "certify.max_tension must be > 0, got 0.0"),
    ({"min_tension": 5.0, "max_tension": 4.0},
     "certify.max_tension must be > certify.min_tension (5), got 4.0"),
    ({"switching": "chatter"},
     "certify.switching must be one of 'ideal', 'boundary_layer', 'sampled', got 'chatter'"),
    ({"switching": "sampled", "sample_time": -0.1},
     out_of_range("certify.sample_time", "-0.1")),
    ({"switching": "ideal", "layer_width": 0.1},
     "certify.layer_width must be absent unless switching = 'boundary_layer', got 0.1"),
])
def test_bad_limits_and_switching_are_rejected(write_toml, values, message):
    assert_rejected(write_toml, edit(table1(), "certify", values), message)


@pytest.mark.parametrize(("kind", "key"), [("boundary_layer", "layer_width"),
                                           ("sampled", "sample_time")])
def test_switching_needs_its_parameter(write_toml, kind, key):
    assert_rejected(write_toml, edit(table1(), "certify", {"switching": kind}),
                    f"certify.{key} is missing; switching = {kind!r} needs it")


def test_switching_is_read(write_toml):
    doc = edit(table1(), "certify", {"method": "tight", "switching": "sampled",
                                     "sample_time": 0.01})
    problem = load_problem(write_toml(doc))
    assert (problem.switching.kind, problem.switching.sample_time) == ("sampled", 0.01)
    assert problem.switching.layer_width is None


def test_paper_method_refuses_chattering_semantics(write_toml):
    from certify.workspace import certified_set as certified_region

    doc = edit(table1(), "certify", {"method": "paper", "switching": "boundary_layer",
                                     "layer_width": 0.01})
    path = write_toml(doc)
    problem = load_problem(path)
    with pytest.raises(ProblemError, match=re.escape(
            f"{path}: certify.method 'paper' assumes ideal sliding")):
        certified_region(problem)


def test_too_long_sample_time_is_refused(write_toml):
    from certify.workspace import certified_set as certified_region

    doc = edit(table1(), "certify", {"method": "tight", "switching": "sampled",
                                     "sample_time": 5.0})
    path = write_toml(doc)
    with pytest.raises(ProblemError, match=re.escape(
            f"{path}: certify.sample_time must be short enough that eta exceeds")):
        certified_region(load_problem(path))
    doc["certify"]["sample_time"] = 8.0
    path = write_toml(doc)
    with pytest.raises(ProblemError, match=re.escape(
            f"{path}: certify.sample_time must be < 1/(√2 lambda) = 7.07107 s for a sound "
            "bound, got 8")):
        certified_region(load_problem(path))
    doc["certify"]["sample_time"] = 12.0
    path = write_toml(doc)
    with pytest.raises(ProblemError, match=re.escape(
            f"{path}: certify.sample_time must be < 1/lambda = 10 s for a sound bound, got 12")):
        certified_region(load_problem(path))
