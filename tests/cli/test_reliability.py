"""Regression tests of issue #9: extreme numbers never certify, odd inputs end
in one ``error:`` line (exit 2) or ``inconclusive`` (exit 3), never a
traceback; one tolerance policy decides every query.

Each case is the hostile input the issue found, run through the command line
in-process, with the expectation stated independently (the supported ranges
of docs/numerics.md, the exit codes of the README).
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest
from factories import no_log_area_optimum

from certify.cli import main
from certify.errors import NumericalError
from certify.problem import load_problem
from certify.queries import contains, largest_box, margin
from certify.shapes import Box
from certify.vocabulary import Status
from certify.workspace import certified_set

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "problems"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_error_line(code: int, out: str, err: str, pattern: str) -> None:
    assert code == 2, err
    assert out == ""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert re.search(pattern, lines[0]), lines[0]


def mutated(tmp_path: Path, name: str, key: str, value: str) -> Path:
    """A shipped problem with ``key = value`` (its first occurrence) replaced."""
    text = (PROBLEMS / name).read_text()
    new, n = re.subn(rf"(?m)^{re.escape(key)} = .*$", f"{key} = {value}", text, count=1)
    assert n == 1, key
    path = tmp_path / f"mutated-{key}.toml"
    path.write_text(new)
    return path


# --------------------------------------------------------------------------- extreme numbers

EXTREMES = [
    ("acc2004-table1-x-F3.toml", "lambda", "1e77", r"controller\.lambda must be within the "
     r"supported range \[0\.0001, 10000\]"),
    ("acc2004-table1-x-F3.toml", "lambda", "1e155", r"controller\.lambda"),
    ("acc2004-table1-xy-F3.toml", "gravity", "1e300", r"robot\.gravity must be within"),
    ("acc2004-table1-x-F3.toml", "mass", "1e-308", r"robot\.mass must be within the "
     r"supported range \[0\.001, 1e\+06\]"),
    ("acc2004-table1-x-F3.toml", "mass", "5e-324", r"robot\.mass must be within"),
    ("acc2004-table1-xy-F3.toml", "mass", "1e-308", r"robot\.mass must be within"),
    ("acc2004-table1-x-F3.toml", "eta", "1.7976931348623157e308", r"controller\.eta"),
    ("acc2004-table1-z-F3.toml", "base_half_edge", "1e-308", r"robot\.base_half_edge"),
]


@pytest.mark.parametrize(("name", "key", "value", "message"), EXTREMES,
                         ids=[f"{k}={v}" for _, k, v, _ in EXTREMES])
@pytest.mark.parametrize("command", [["check"], ["query", "contains"], ["query", "region"]])
def test_extreme_values_are_refused_not_certified(capsys, tmp_path, name, key, value, message,
                                                  command):
    path = mutated(tmp_path, name, key, value)
    argv = [*command, str(path)]
    if command[-1] == "contains":
        argv += ["--region", "box:-0.18,0.18" if "-x-" in name or "-z-" in name
                 else "box:0.2,0.27,0.2,0.23"]
    if "-z-" in name and command[-1] == "contains":
        argv[-1] = "box:0.9,1.1"
    code, out, err = run(capsys, *argv)
    assert_one_error_line(code, out, err, message)


def test_a_tenfold_less_extreme_value_inside_the_range_is_answered(capsys, tmp_path):
    # λ = 1e3 is supported: it shrinks the certified interval, certifies nothing far out.
    path = mutated(tmp_path, "acc2004-table1-x-F3.toml", "lambda", "1e3")
    code, out, _ = run(capsys, "query", "contains", str(path), "--region", "box:-0.18,0.18")
    assert code == 1 and "NOT certified" in out


def test_non_finite_coefficients_through_the_api_never_certify():
    problem = load_problem(PROBLEMS / "acc2004-table1-x-F3.toml")
    for change in (dict(robot=dataclasses.replace(problem.robot, mass=1e-308)),
                   dict(controller=dataclasses.replace(problem.controller,
                                                       surface_slope=(1e77,) * 6))):
        varied = dataclasses.replace(problem, **change)
        with pytest.raises(NumericalError, match=r"not finite|overflow"):
            contains(certified_set(varied), Box(((-0.18, 0.18),)))


def test_zero_measure_box_is_refused_not_certified():
    region = certified_set(load_problem(PROBLEMS / "acc2004-table1-xy-F3.toml"))
    with pytest.raises(ValueError, match="has no interior"):
        region.violation(Box(((0.0, 0.0), (0.0, 0.1))))


# --------------------------------------------------------------------------- one tolerance


def test_contains_and_margin_agree_at_the_boundary(capsys, tmp_path):
    """x F = 0 with phase: a box ending on the certified end. The region check and
    the tension margin decide with the same (exact) policy."""
    text = (PROBLEMS / "acc2004-table1-x-F0.toml").read_text()
    text = text.replace('method = "paper"', 'method = "phase"').replace(
        "region = { box = [[-0.05, 0.05]] }",
        "region = { box = [[0.2729711707733803, 0.27297120731851066]] }")
    path = tmp_path / "edge.toml"
    path.write_text(text)
    problem = load_problem(path)
    region = certified_set(problem)
    task = problem.requirements.region
    assert task is not None
    inside = contains(region, task).certified
    m = margin(region, task)
    assert inside == (m.min_tension is not None and m.min_tension >= 0)
    _, out, _ = run(capsys, "check", str(path))
    verdicts = [line.split()[-1] for line in out.splitlines()[2:]]
    assert len(set(verdicts)) == 1, out


def test_a_box_past_the_end_by_a_rounding_error_is_not_certified():
    region = certified_set(load_problem(PROBLEMS / "acc2004-table1-x-F0.toml"))
    _, hi = region.intervals[0]
    assert contains(region, Box(((0.0, hi),))).certified
    assert not contains(region, Box(((0.0, float(np.nextafter(hi, np.inf))),))).certified
    assert not region.contains_points(np.array([np.nextafter(hi, np.inf)]))[0]


# --------------------------------------------------------------------------- odd files


def test_deeply_nested_problem_file_is_bad_input(capsys, tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text("a = " + "[" * 600 + "]" * 600 + "\n")
    assert_one_error_line(*run(capsys, "check", str(path)), r"nests arrays or tables too deeply")


def test_deeply_nested_baseline_is_bad_input(capsys, tmp_path):
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    code, out, err = run(capsys, "check", str(PROBLEMS / "acc2004-table1-x-F3.toml"),
                         "--baseline", str(path))
    assert_one_error_line(code, out, err, r"nests arrays or objects too deeply")


def test_byte_order_mark_is_accepted(capsys, tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + (PROBLEMS / "acc2004-table1-xy-F3.toml").read_bytes())
    plain = load_problem(PROBLEMS / "acc2004-table1-xy-F3.toml")
    assert load_problem(path).robot == plain.robot
    code, _, err = run(capsys, "query", "region", str(path))
    assert code == 0 and err == ""


@pytest.mark.parametrize("argv", [["query", "nope", "x.toml"], ["check"], ["frobnicate"],
                                  ["query", "region"], ["check", "--tolerance"]])
def test_usage_errors_are_one_line(capsys, argv):
    assert_one_error_line(*run(capsys, *argv), r"\(see certify.* --help\)")


# --------------------------------------------------------------------------- exit codes


@pytest.mark.parametrize("name", ["acc2004-table1-z-F0.toml", "acc2004-table1-z-F3.toml"])
def test_unbounded_certified_set_is_a_positive_answer(capsys, name):
    code, out, _ = run(capsys, "query", "region", str(PROBLEMS / name), "--json")
    doc = json.loads(out)
    assert doc["status"] == "unbounded" and code == 0
    assert None in doc["intervals"][-1]      # the infinite end is null, not Infinity


def test_any_solver_exception_is_inconclusive(capsys, monkeypatch):
    import cvxpy as cp

    def explode(self, *args, **kwargs):
        raise RuntimeError("the solver crashed")

    monkeypatch.setattr(cp.Problem, "solve", explode)
    import clarabel

    monkeypatch.setattr(clarabel, "DefaultSolver", explode)
    # and the largest box's fallback (which would answer, proved optimal) finds nothing
    no_log_area_optimum(monkeypatch)
    for kind in ("box",):
        code, out, _ = run(capsys, "query", kind, str(PROBLEMS / "acc2004-table1-xy-F3.toml"),
                           "--json")
        doc = json.loads(out)
        assert code == 3 and doc["status"] == "inconclusive", kind
    region = certified_set(load_problem(PROBLEMS / "acc2004-table1-xyz-F0.toml"))
    assert largest_box(region).status is Status.INCONCLUSIVE


# --------------------------------------------------------------------------- empty pieces


def test_empty_pieces_give_no_made_up_margin(capsys, tmp_path):
    """Start just inside the hexagon's right corner (0.27297, 0): the quadrants past it
    certify nothing, and the check reports no distance to a boundary that does not
    exist for a requirement region there."""
    path = mutated(tmp_path, "acc2004-table1-xy-F3.toml", "start", "[0.27, 0.0, 1.0]")
    text = path.read_text().replace("region = { box = [[0.0, 0.05], [0.0, 0.05]] }",
                                    "region = { box = [[0.27, 0.3], [0.0, 0.05]] }")
    path.write_text(text)
    problem = load_problem(path)
    task = problem.requirements.region
    assert task is not None and task.describe() == "box [0.27, 0.3] x [0, 0.05]"
    region = certified_set(problem)
    assert region.piece((1, 1)).is_empty
    answer = contains(region, task)
    assert not answer.certified and answer.violation is None
    code, out, _ = run(capsys, "check", str(path))
    region_row = next(line for line in out.splitlines() if " region " in line)
    assert code == 1 and " m " not in region_row and "FAIL" in region_row


def test_a_start_outside_the_static_workspace_is_refused(capsys, tmp_path):
    """Start [0.5, 0, 1], beyond the hexagon: the platform cannot rest there (cable 5
    would push, by the closed form N_5 = a − √3·0.5 < 0), the file is refused."""
    path = mutated(tmp_path, "acc2004-table1-xy-F3.toml", "start", "[0.5, 0.0, 1.0]")
    code, out, err = run(capsys, "check", str(path))
    assert code == 2 and out == ""
    assert err == (f"error: {path}: motion.start must be a pose where the platform can rest "
                   "with every cable in tension (inside the static workspace; cable 5 would "
                   "have to push), got [0.5, 0.0, 1.0]\n")


def test_depth_range_of_no_length_has_no_box(capsys, tmp_path):
    path = mutated(tmp_path, "acc2004-table1-xyz-F0.toml", "depth_range", "[1.0, 1.0]")
    code, out, _ = run(capsys, "query", "box", str(path), "--json")
    doc = json.loads(out)
    assert doc["status"] == "empty" and doc["area"] is None and code == 1
