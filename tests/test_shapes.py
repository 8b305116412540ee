"""Tests of the task regions and their parsers, ``certify.shapes``."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from certify.errors import ProblemError, RegionSyntaxError
from certify.shapes import (
    Box,
    Polygon,
    make_box,
    make_polygon,
    parse_point,
    parse_region,
    region_from_table,
)


def exactly(message: str) -> str:
    """A ``match`` pattern for the whole of ``message``."""
    return "^" + re.escape(message) + "$"


# --------------------------------------------------------------------------- the shapes


def test_box_properties():
    box = Box(((0.0, 0.05), (-0.1, 0.2)))
    assert box.dimension == 2
    np.testing.assert_array_equal(box.lower, [0.0, -0.1])
    np.testing.assert_array_equal(box.upper, [0.05, 0.2])
    assert box.describe() == "box [0, 0.05] x [-0.1, 0.2]"
    assert box.as_dict() == {"box": [[0.0, 0.05], [-0.1, 0.2]]}
    shape = box.to_shapely()
    assert shape.area == pytest.approx(0.05 * 0.3)
    assert shape.bounds == (0.0, -0.1, 0.05, 0.2)


def test_polygon_properties():
    clockwise = Polygon(((0.0, 0.0), (0.0, 1.0), (1.0, 0.0)))
    assert clockwise.dimension == 2
    assert clockwise.describe() == "polygon with 3 vertices"
    assert clockwise.as_dict() == {"polygon": [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]}
    shape = clockwise.to_shapely()
    assert shape.area == pytest.approx(0.5)
    assert shape.exterior.is_ccw  # oriented whatever the order given


@pytest.mark.parametrize(("region", "field", "value"), [
    (Box(((0.0, 1.0), (0.0, 1.0))), "bounds", ((0.0, 2.0), (0.0, 1.0))),
    (Polygon(((0.0, 0.0), (1.0, 0.0), (0.0, 1.0))), "vertices", ()),
], ids=["box", "polygon"])
def test_regions_are_frozen(region, field, value):
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(region, field, value)


# --------------------------------------------------------------------------- from a file table


def test_region_from_table_box_and_polygon():
    assert region_from_table("w.toml", "r", {"box": [[0, 1], [2, 3]]}) == \
        Box(((0.0, 1.0), (2.0, 3.0)))
    assert region_from_table("w.toml", "r", {"polygon": [[0, 0], [1, 0], [0, 1]]}) == \
        Polygon(((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)))


def test_region_from_table_box_of_three_dimensions():
    box = region_from_table("w.toml", "r", {"box": [[0, 1], [2, 3], [4, 5]]}, dimension=3)
    assert box == Box(((0.0, 1.0), (2.0, 3.0), (4.0, 5.0)))
    assert box.dimension == 3


@pytest.mark.parametrize(("value", "dimension", "message"), [
    ([[0, 1], [0, 1]], 2, "w.toml: r must be a table, got [[0, 1], [0, 1]]"),
    ({"circle": [0, 0, 1]}, 2,
     "w.toml: unknown key 'r.circle'; expected one of: box, polygon, depth"),
    ({}, 2, "w.toml: r must be a table with exactly one of 'box' or 'polygon', "
            "got a table with keys []"),
    ({"box": [[0, 1], [0, 1]], "polygon": [[0, 0], [1, 0], [0, 1]]}, 2,
     "w.toml: r must be a table with exactly one of 'box' or 'polygon', "
     "got a table with keys ['box', 'polygon']"),
    ({"box": [[0, 1], [0, 1]]}, 3,
     "w.toml: r.box must be a list of 3 [lower, upper] pairs, got [[0, 1], [0, 1]]"),
    ({"polygon": [[0, 0], [1, 0], [0, 1]]}, 1,
     "w.toml: r.polygon must be absent for a 1-D motion (use box), "
     "got [[0, 0], [1, 0], [0, 1]]"),
    ({"polygon": [[0, 0], [1, 0], [0, 1]]}, 3,
     "w.toml: r.depth is missing; a polygon region of an x-y-z motion needs "
     "depth = [zmin, zmax]"),
    ({"polygon": [[0, 0], [1, 0], [0, 1]], "depth": [1, 2]}, 2,
     "w.toml: r.depth must be absent for a motion without z, got [1, 2]"),
    ({"polygon": [[0, 0], [1, 0], [0, 1]], "depth": [2, 1]}, 3,
     "w.toml: r.depth[0] must be an interval with lower < upper, got [2, 1]"),
], ids=["list", "unknown-key", "neither", "both", "box-dimension", "polygon-1d",
        "prism-no-depth", "depth-2d", "prism-bad-depth"])
def test_region_from_table_errors(value, dimension, message):
    with pytest.raises(ProblemError, match=exactly(message)):
        region_from_table("w.toml", "r", value, dimension)


@pytest.mark.parametrize(("intervals", "message"), [
    ([[1, 0], [0, 1]], "w: b[0] must be an interval with lower < upper, got [1, 0]"),
    ([[0, 1], [1, 1]], "w: b[1] must be an interval with lower < upper, got [1, 1]"),
    ([[0, 1]], "w: b must be a list of 2 [lower, upper] pairs, got [[0, 1]]"),
    ([[0, 1], [0, 1], [0, 1]],
     "w: b must be a list of 2 [lower, upper] pairs, got [[0, 1], [0, 1], [0, 1]]"),
    ({"x": [0, 1]}, "w: b must be a list of 2 [lower, upper] pairs, got a table with keys ['x']"),
    ([[0, 1], [0, 1, 2]], "w: b[1] must be a [lower, upper] pair, got [0, 1, 2]"),
    ([[0, "1"], [0, 1]], "w: b[0][1] must be a number, got '1'"),
    ([[False, 1], [0, 1]], "w: b[0][0] must be a number, got false (a boolean)"),
    ([[0, float("inf")], [0, 1]], "w: b[0][1] must be a finite number, got inf"),
], ids=str)
def test_make_box_errors(intervals, message):
    with pytest.raises(ProblemError, match=exactly(message)):
        make_box("w", "b", intervals, 2)


@pytest.mark.parametrize(("points", "message"), [
    ([[0, 0], [1, 0]], "w: p must be a list of at least 3 [x, y] vertices, got [[0, 0], [1, 0]]"),
    ("0,0;1,0;0,1", "w: p must be a list of at least 3 [x, y] vertices, got '0,0;1,0;0,1'"),
    ([[0, 0], [1, 1], [2, 2]], "w: p must be a polygon with positive area, "
                               "got [[0, 0], [1, 1], [2, 2]]"),
    ([[0, 0], [1, 0], [1, 0], [0, 0]], "w: p must be a polygon with positive area, "
                                       "got [[0, 0], [1, 0], [1, 0], [0, 0]]"),
    ([[0, 0], [1], [0, 1]], "w: p[1] must be an [x, y] pair, got [1]"),
    ([[0, 0], (1, 0), [0, 1]], "w: p[1] must be an [x, y] pair, got (1, 0)"),
    ([[0, 0], [1, 0], [0, float("nan")]], "w: p[2][1] must be a finite number, got nan"),
    ([[0, 0], [1, 0], [True, 1]], "w: p[2][0] must be a number, got true (a boolean)"),
], ids=str)
def test_make_polygon_errors(points, message):
    with pytest.raises(ProblemError, match=exactly(message)):
        make_polygon("w", "p", points)


@pytest.mark.parametrize("bowtie", [
    [[0, 0], [2, 2], [2, 0], [0, 1]],
    [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, -1]],
], ids=["bow-tie", "spike"])
def test_make_polygon_rejects_self_intersection(bowtie):
    pattern = "^" + re.escape("w: p must be a simple (not self-intersecting) polygon "
                              "(Self-intersection") + r".*\), got \["
    with pytest.raises(ProblemError, match=pattern):
        make_polygon("w", "p", bowtie)


def test_make_polygon_reports_symmetric_bowtie_as_self_intersecting():
    with pytest.raises(ProblemError, match=re.escape(
            "w: p must be a simple (not self-intersecting) polygon")):
        make_polygon("w", "p", [[0, 0], [1, 1], [1, 0], [0, 1]])


def test_make_polygon_drops_repeated_closing_vertex_and_keeps_order():
    square = [[0, 0], [0, 1], [1, 1], [1, 0], [0, 0]]
    assert make_polygon("w", "p", square) == \
        Polygon(((0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)))


# --------------------------------------------------------------------------- parse_region


@pytest.mark.parametrize(("text", "expected"), [
    ("box:0,1,2,3", Box(((0.0, 1.0), (2.0, 3.0)))),
    ("box: -0.05 , 0.05,-1e-2,1E-2", Box(((-0.05, 0.05), (-0.01, 0.01)))),
    ("polygon:0,0;1,0;0,1", Polygon(((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)))),
    ("polygon:0,0;1,0;0,1;", Polygon(((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)))),
    ("polygon:0,0;1,0;1,1;0,0", Polygon(((0.0, 0.0), (1.0, 0.0), (1.0, 1.0)))),
], ids=str)
def test_parse_region(text, expected):
    assert parse_region(text) == expected


def test_parse_region_box_of_three_dimensions():
    assert parse_region("box:0,1,2,3,4,5", dimension=3) == Box(((0.0, 1.0), (2.0, 3.0), (4.0, 5.0)))


MALFORMED_REGIONS = [
    ("0,1,0,1", "--region: expected 'box:...' or 'polygon:...', got '0,1,0,1'"),
    ("", "--region: expected 'box:...' or 'polygon:...', got ''"),
    ("box", "--region: expected 'box:...' or 'polygon:...', got 'box'"),
    ("circle:0,0,1", "--region: expected 'box:...' or 'polygon:...', got 'circle:0,0,1'"),
    ("Box:0,1,0,1", "--region: expected 'box:...' or 'polygon:...', got 'Box:0,1,0,1'"),
    (" box:0,1,0,1", "--region: expected 'box:...' or 'polygon:...', got ' box:0,1,0,1'"),
    ("box:a,1,0,1", "--region: expected comma-separated numbers, got 'a,1,0,1'"),
    ("box:", "--region: expected comma-separated numbers, got ''"),
    ("box:0,1,,1", "--region: expected comma-separated numbers, got '0,1,,1'"),
    ("box:0;1;0;1", "--region: expected comma-separated numbers, got '0;1;0;1'"),
    ("box:0,1,0", "--region: a box needs 4 numbers (lower,upper per axis), got 3 in 'box:0,1,0'"),
    ("box:0,1,0,1,2",
     "--region: a box needs 4 numbers (lower,upper per axis), got 5 in 'box:0,1,0,1,2'"),
    ("box:nan,1,0,1", "--region: expected finite numbers, got 'nan,1,0,1'"),
    ("box:0,inf,0,1", "--region: expected finite numbers, got '0,inf,0,1'"),
    ("box:0,1,-inf,1", "--region: expected finite numbers, got '0,1,-inf,1'"),
    ("box:0,1e400,0,1", "--region: expected finite numbers, got '0,1e400,0,1'"),
    ("box:1,0,0,1", "--region: box[0] must be an interval with lower < upper, got [1.0, 0.0]"),
    ("box:0,1,1,1", "--region: box[1] must be an interval with lower < upper, got [1.0, 1.0]"),
    ("polygon:", "--region: polygon must be a list of at least 3 [x, y] vertices, got []"),
    ("polygon:0,0;1,0",
     "--region: polygon must be a list of at least 3 [x, y] vertices, "
     "got [[0.0, 0.0], [1.0, 0.0]]"),
    ("polygon:0,0;1,1;2,2",
     "--region: polygon must be a polygon with positive area, "
     "got [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]"),
    ("polygon:0,0;1,0,5;0,1", "--region: polygon[1] must be an [x, y] pair, got [1.0, 0.0, 5.0]"),
    ("polygon:0,0;1;0,1", "--region: polygon[1] must be an [x, y] pair, got [1.0]"),
    ("polygon:0,0;1,x;0,1", "--region: expected comma-separated numbers, got '1,x'"),
    ("polygon:0,0;1,nan;0,1", "--region: expected finite numbers, got '1,nan'"),
]


@pytest.mark.parametrize(("text", "message"), MALFORMED_REGIONS,
                         ids=[repr(t) for t, _ in MALFORMED_REGIONS])
def test_malformed_regions_are_rejected(text, message):
    with pytest.raises(RegionSyntaxError, match=exactly(message)) as info:
        parse_region(text)
    assert type(info.value) is RegionSyntaxError
    assert isinstance(info.value, ValueError)


def test_parse_region_rejects_self_intersecting_polygon():
    pattern = "^" + re.escape("--region: polygon must be a simple (not self-intersecting) "
                              "polygon (Self-intersection") + r".*\), got \["
    with pytest.raises(RegionSyntaxError, match=pattern):
        parse_region("polygon:0,0;2,2;2,0;0,1")


def test_parse_region_polygon_needs_two_dimensions():
    with pytest.raises(RegionSyntaxError, match=exactly(
            "--region: polygons need a 2-D or 3-D motion, got 'polygon:0,0;1,0;0,1'")):
        parse_region("polygon:0,0;1,0;0,1", dimension=1)
    with pytest.raises(RegionSyntaxError, match=exactly(
            "--region: an x-y-z polygon needs its depths, 'polygon:x1,y1;...:zmin,zmax', "
            "got 'polygon:0,0;1,0;0,1'")):
        parse_region("polygon:0,0;1,0;0,1", dimension=3)


def test_parse_region_prism():
    from certify.shapes import Prism

    prism = parse_region("polygon:0,0;1,0;0,1:0.5,1.5", dimension=3)
    assert isinstance(prism, Prism)
    assert prism.depth == (0.5, 1.5)
    assert prism.base.vertices == ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0))


def test_parse_region_box_count_follows_dimension():
    with pytest.raises(RegionSyntaxError, match=exactly(
            "--region: a box needs 6 numbers (lower,upper per axis), got 4 in 'box:0,1,0,1'")):
        parse_region("box:0,1,0,1", dimension=3)


@pytest.mark.parametrize(("text", "message"), [
    ("ellipse:1", "--task: expected 'box:...' or 'polygon:...', got 'ellipse:1'"),
    ("box:x,1,0,1", "--task: expected comma-separated numbers, got 'x,1,0,1'"),
    ("box:1,0,0,1", "--task: box[0] must be an interval with lower < upper, got [1.0, 0.0]"),
], ids=str)
def test_parse_region_names_the_option(text, message):
    with pytest.raises(RegionSyntaxError, match=exactly(message)):
        parse_region(text, option="--task")


# --------------------------------------------------------------------------- parse_point


@pytest.mark.parametrize(("text", "dimension", "expected"), [
    ("0.1,-0.2", 2, [0.1, -0.2]),
    (" 0 , 1e-3 ", 2, [0.0, 0.001]),
    ("1,2,3", 3, [1.0, 2.0, 3.0]),
    ("5", 1, [5.0]),
], ids=str)
def test_parse_point(text, dimension, expected):
    point = parse_point(text, dimension)
    assert isinstance(point, np.ndarray)
    assert point.dtype == np.float64
    np.testing.assert_array_equal(point, expected)


MALFORMED_POINTS = [
    ("1", 2, "--point: expected 2 comma-separated numbers, got '1'"),
    ("1,2,3", 2, "--point: expected 2 comma-separated numbers, got '1,2,3'"),
    ("1,2", 3, "--point: expected 3 comma-separated numbers, got '1,2'"),
    ("a,b", 2, "--point: expected comma-separated numbers, got 'a,b'"),
    ("", 2, "--point: expected comma-separated numbers, got ''"),
    ("1;2", 2, "--point: expected comma-separated numbers, got '1;2'"),
    ("1,", 2, "--point: expected comma-separated numbers, got '1,'"),
    ("nan,0", 2, "--point: expected finite numbers, got 'nan,0'"),
    ("0,-inf", 2, "--point: expected finite numbers, got '0,-inf'"),
]


@pytest.mark.parametrize(("text", "dimension", "message"), MALFORMED_POINTS,
                         ids=[repr(t) for t, _, _ in MALFORMED_POINTS])
def test_malformed_points_are_rejected(text, dimension, message):
    with pytest.raises(RegionSyntaxError, match=exactly(message)):
        parse_point(text, dimension)


def test_parse_point_names_the_option():
    with pytest.raises(RegionSyntaxError, match=exactly(
            "--start: expected 2 comma-separated numbers, got '1'")):
        parse_point("1", option="--start")


# --------------------------------------------------------------------------- properties

_finite = st.floats(allow_nan=False, allow_infinity=False)
_modest = st.floats(min_value=-100.0, max_value=100.0, allow_nan=False)


@settings(derandomize=True, max_examples=50)
@given(x=st.lists(_finite, min_size=2, max_size=2, unique=True),
       y=st.lists(_finite, min_size=2, max_size=2, unique=True))
def test_any_finite_box_round_trips_through_the_cli_syntax(x, y):
    (x0, x1), (y0, y1) = sorted(x), sorted(y)
    assume(x0 < x1 and y0 < y1)  # excludes 0.0 and -0.0
    box = parse_region(f"box:{x0!r},{x1!r},{y0!r},{y1!r}")
    assert box == Box(((x0, x1), (y0, y1)))
    assert region_from_table("w", "r", box.as_dict()) == box


@settings(derandomize=True, max_examples=50)
@given(x=st.lists(_modest, min_size=2, max_size=2, unique=True),
       y=st.lists(_modest, min_size=2, max_size=2, unique=True),
       clockwise=st.booleans())
def test_rectangle_as_polygon_matches_the_box(x, y, clockwise):
    (x0, x1), (y0, y1) = sorted(x), sorted(y)
    assume(x1 - x0 > 1e-6 and y1 - y0 > 1e-6)
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    if clockwise:
        corners.reverse()
    polygon = parse_region("polygon:" + ";".join(f"{a!r},{b!r}" for a, b in corners))
    assert polygon == Polygon(tuple(corners))
    assert region_from_table("w", "r", polygon.as_dict()) == polygon
    box = Box(((x0, x1), (y0, y1)))
    assert polygon.to_shapely().equals(box.to_shapely())
    assert polygon.to_shapely().area == pytest.approx((x1 - x0) * (y1 - y0))


@settings(derandomize=True, max_examples=50)
@given(lo=_finite, hi=_finite)
def test_box_with_lower_not_below_upper_is_rejected(lo, hi):
    lo, hi = max(lo, hi), min(lo, hi)
    with pytest.raises(RegionSyntaxError, match=exactly(
            f"--region: box[0] must be an interval with lower < upper, got [{lo!r}, {hi!r}]")):
        parse_region(f"box:{lo!r},{hi!r},0,1")
