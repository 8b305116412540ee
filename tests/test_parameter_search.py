"""Tests of ``max_parameter`` / ``min_parameter`` (certify/parameter_search.py), of the
requirement verdicts they judge by (certify/requirements.py), and of
``certify query max-parameter | min-parameter``.

The values are compared with independent sources: the seed paper's printed
equations (Eqs. 36-41 for the x-y region of Table I, solved for the mass or the
x disturbance by root finding; Eq. 33, η ≤ g − 3F_z/m, for vertical motion), a
scan of ``certify check``'s own verdict (:func:`certify.check.check_problem`)
over the parameter, and the special cases the issue names (``max_eta``,
``max_disturbance``, each with its own search).
"""

from __future__ import annotations

import json
import re
from dataclasses import replace

import numpy as np
import pytest
from factories import (
    BASE_HALF_EDGE,
    ETA,
    GRAVITY,
    LAMBDA,
    MASS,
    START_DEPTH,
    shipped,
    table1,
)
from paper_equations import printed_rows
from scipy.optimize import brentq

from certify import parameter_search as parameter_module
from certify.check import check_problem
from certify.cli import main
from certify.errors import NumericalError, ProblemError
from certify.overrides import with_overrides
from certify.parameter_search import (
    ParameterAnswer,
    max_parameter,
    min_parameter,
    parameter_grid,
    resolve_parameter,
)
from certify.problem import Problem, Requirements, load_problem
from certify.queries import max_disturbance, max_eta
from certify.requirements import requirements_status
from certify.vocabulary import Status

F3 = shipped("acc2004-table1-xy-F3")
Z3 = shipped("acc2004-table1-z-F3")
#: The requirement region of the x-y files, [0, 0.05]^2, by its corners.
CORNERS = np.array([[0.0, 0.0], [0.0, 0.05], [0.05, 0.0], [0.05, 0.05]])


# --------------------------------------------------------------------------- independent values


def check_passes(problem: Problem, path: str, value: float) -> bool:
    """``certify check``'s verdict on ``problem`` with ``path`` = ``value`` (a value the
    file reader refuses passes nothing)."""
    try:
        return check_problem(with_overrides(problem, {path: value})).status is Status.CERTIFIED
    except ProblemError:
        return False


def printed_excess(m: float = MASS, Fx: float = 3.0, Fy: float = 3.0) -> float:
    """The largest excess of Eqs. 36-41 at the corners of [0, 0.05]^2 (Table I, start
    at the origin): ≤ 0 exactly when the paper certifies the region.  With F = 3 N
    on both axes the F3 file's three requirements are this one condition (tension
    ≥ 0 over the region, and the region at the disturbance scale 3 = F)."""
    A, b = printed_rows(m, BASE_HALF_EDGE, GRAVITY, START_DEPTH, LAMBDA, ETA, Fx, Fy, 0.0, 0.0)
    # the six printed equations (the last two rows are the quadrant's own sides)
    return float(np.max(CORNERS @ A[:6].T - b[:6]))


def eq33_eta(force: float = 3.0, m: float = MASS) -> float:
    """Eq. 33: vertical motion is certified at every depth when η ≤ g − 3F_z/m."""
    return GRAVITY - 3 * force / m


def only_region(problem: Problem) -> Problem:
    """The problem with its region as its only requirement."""
    return replace(problem, requirements=Requirements(region=problem.requirements.region))


# --------------------------------------------------------------------------- values


def test_min_mass_of_table1_f3_is_where_eqs_36_to_41_start_to_hold():
    problem = load_problem(F3)
    answer = min_parameter(problem, "robot.mass")
    expected = brentq(lambda m: printed_excess(m=m), 2.0, MASS, xtol=1e-14)
    assert isinstance(answer, ParameterAnswer)
    assert answer.status is Status.CERTIFIED and answer.kind == "min-parameter"
    assert answer.value == pytest.approx(expected, rel=1e-8)
    assert not answer.at_range_end and answer.monotone is True
    assert set(answer.limited_by) == {"region", "min_tension", "disturbance_scale"}
    # certified at the value and above, not just below it (certify check's verdict)
    assert check_passes(problem, "robot.mass", answer.value)
    assert check_passes(problem, "robot.mass", answer.value * 1.001)
    assert not check_passes(problem, "robot.mass", answer.value * 0.999)
    assert not check_passes(problem, "robot.mass", answer.value * (1 - 1e-9))
    assert answer.check()


def test_min_mass_lies_in_the_bracket_of_a_scan_of_certify_check():
    """Brute force: certify check over masses 4-16 kg by 0.25 kg passes on one run
    up from some mass; the answer lies between it and the mass before."""
    problem = load_problem(F3)
    masses = np.arange(4.0, 16.0 + 1e-9, 0.25)
    passing = np.array([check_passes(problem, "robot.mass", m) for m in masses])
    first = int(np.argmax(passing))
    assert 0 < first and passing[first:].all() and not passing[:first].any()
    answer = min_parameter(problem, "robot.mass")
    assert masses[first - 1] < answer.value <= masses[first]


def test_max_x_disturbance_of_table1_f3_is_where_eqs_36_to_41_stop_holding():
    """F_y stays 3 N.  The requirement disturbance_scale = 3 then asks for the force
    bound 3·f̂ = (3, 9/F_x) N, inside (F_x, 3): the region binds."""
    problem = load_problem(F3)
    answer = max_parameter(problem, "disturbance.force[0]")
    expected = brentq(lambda fx: printed_excess(Fx=fx), 3.0, 20.0, xtol=1e-14)
    assert answer.status is Status.CERTIFIED and answer.kind == "max-parameter"
    assert answer.value == pytest.approx(expected, rel=1e-8)
    assert answer.parameter.own == 3.0 and answer.monotone is True
    assert check_passes(problem, "disturbance.force[0]", answer.value)
    assert check_passes(problem, "disturbance.force[0]", answer.value * 0.999)
    assert not check_passes(problem, "disturbance.force[0]", answer.value * 1.001)
    assert answer.runs[0][0] == 0.0          # zero is scanned, and passes
    assert answer.check()


@pytest.mark.parametrize("path", ["controller.eta", "controller.eta[2]"])
def test_max_eta_of_vertical_motion_is_eq_33(path):
    """The z file also requires reaching_rate ≥ 0.1 (a search of its own in certify
    check); only the z axis's η matters for vertical motion."""
    answer = max_parameter(load_problem(Z3), path)
    assert answer.value == pytest.approx(eq33_eta(), rel=1e-9)
    assert answer.value <= eq33_eta() * (1 + 1e-12)
    assert answer.check()


def test_min_mass_of_vertical_motion_is_eq_33():
    problem = load_problem(Z3)
    answer = min_parameter(problem, "robot.mass")
    expected = 3 * 3.0 / (GRAVITY - ETA)          # η = g − 3F/m solved for m
    assert answer.value == pytest.approx(expected, rel=1e-9)
    assert "reaching_rate" in answer.limited_by
    assert check_passes(problem, "robot.mass", answer.value)
    assert not check_passes(problem, "robot.mass", answer.value * 0.999)


@pytest.mark.parametrize("stem, method", [("acc2004-table1-xy-F3", None),
                                          ("acc2004-table1-x-F3", "phase")])
def test_max_parameter_eta_is_max_eta_when_the_region_is_the_only_requirement(stem, method):
    problem = only_region(load_problem(shipped(stem)))
    if method:
        problem = problem.with_method(method)
    answer = max_parameter(problem, "controller.eta")
    reference = max_eta(problem, problem.requirements.region)
    assert reference.status is Status.CERTIFIED and not reference.at_ceiling
    assert answer.value == pytest.approx(reference.eta, rel=2e-10)
    assert answer.method == problem.method


@pytest.mark.slow
def test_max_parameter_eta_is_max_eta_for_phase_in_the_plane():
    """phase, whose certified η form an interval (the reaching time grows as η shrinks)."""
    problem = only_region(load_problem(F3)).with_method("phase")
    answer = max_parameter(problem, "controller.eta")
    assert answer.value == pytest.approx(max_eta(problem, problem.requirements.region).eta,
                                         rel=2e-10)


def test_the_largest_required_disturbance_scale_is_max_disturbance():
    problem = load_problem(F3)
    problem = replace(problem, requirements=Requirements(region=problem.requirements.region,
                                                         disturbance_scale=1.0))
    answer = max_parameter(problem, "requirements.disturbance_scale")
    reference = max_disturbance(problem, problem.requirements.region).scale
    assert answer.value == pytest.approx(reference, rel=2e-10)
    assert answer.value <= reference          # check passes while the search's value ≥ it
    assert answer.limited_by == ("disturbance_scale",)


def test_method_argument_is_used():
    problem = only_region(load_problem(F3))
    paper = max_parameter(problem, "disturbance.force[0]")
    tight = max_parameter(problem, "disturbance.force[0]", method="tight")
    assert tight.method == "tight" and tight.value > paper.value
    assert check_passes(problem.with_method("tight"), "disturbance.force[0]", tight.value)


def test_at_the_end_of_the_supported_range_the_end_is_reported_as_a_bound():
    answer = max_parameter(load_problem(F3), "robot.mass")      # heavier only helps
    assert answer.status is Status.CERTIFIED
    assert answer.value == 1e6 and answer.at_range_end
    assert answer.bracket is None
    assert "a bound only" in answer.summary() and "supported range" in answer.how
    assert answer.to_dict()["at_range_end"] is True
    assert answer.check()


def test_nothing_passes_gives_no_value():
    problem = with_overrides(load_problem(F3),
                             {"requirements.region": {"box": [[0.0, 1.0], [0.0, 1.0]]}})
    answer = min_parameter(problem, "robot.inertia[0]")
    assert answer.status is Status.NOT_CERTIFIED and answer.value is None
    assert answer.to_dict()["value"] is None
    assert "no value" in answer.how
    assert answer.check()


# --------------------------------------------------------------------------- the predicate


def _near(problem: Problem, path: str, value: float) -> list[tuple[Problem, str, float]]:
    return [(problem, path, value * (1 + d)) for d in (-1e-3, -1e-9, -1e-10, 0.0, 1e-10,
                                                       1e-9, 1e-3)]


def agreement_case(name: str) -> list[tuple[Problem, str, float]]:
    f3, z3 = load_problem(F3), load_problem(Z3)
    if name == "mass":                 # three requirements stop holding at once
        return _near(f3, "robot.mass", brentq(lambda m: printed_excess(m=m), 2.0, MASS,
                                              xtol=1e-14))
    if name == "scale":                # the edge of certify check's scale search
        scale = max_disturbance(f3, f3.requirements.region).scale
        return _near(f3, "requirements.disturbance_scale", scale)
    if name == "reaching_rate":        # the edge of its η search
        return _near(z3, "requirements.reaching_rate", eq33_eta())
    if name == "eta_below_grid":       # a design η below max_eta's grid
        low = with_overrides(z3, {"controller.eta": 5e-5})
        return _near(low, "requirements.reaching_rate", eq33_eta())
    if name == "eta_per_axis":
        per_axis = with_overrides(z3, {"controller.eta": [0.2, 0.2, 0.1, 0.2, 0.2, 0.2]})
        return _near(per_axis, "requirements.reaching_rate", eq33_eta())
    if name == "eta":
        return _near(z3, "controller.eta", eq33_eta())
    assert name == "boundary_layer"
    boundary = with_overrides(f3, {"certify.method": "tight",
                                   "certify.switching": "boundary_layer",
                                   "certify.layer_width": 0.01})
    return [(boundary, "disturbance.force[1]", f) for f in (0.0, 3.0, 6.0, 7.0, 9.0)]


@pytest.mark.parametrize("case", ["mass", "scale", "reaching_rate", "eta_below_grid",
                                  "eta_per_axis", "eta", "boundary_layer"])
def test_the_predicate_is_certify_checks_verdict(case):
    """Shortcuts or not, the per-value verdict is check_problem's, at values on both
    sides of where a requirement stops holding, to within the searches' resolution."""
    for problem, path, value in agreement_case(case):
        varied = with_overrides(problem, {path: value})
        expected = check_problem(varied).status
        assert requirements_status(varied) is expected, (path, value)
        assert requirements_status(varied, shortcuts=False) is expected, (path, value)


# --------------------------------------------------------------------------- check()


def test_a_tampered_answer_fails_its_check():
    answer = min_parameter(load_problem(F3), "robot.mass")
    assert answer.check()
    assert not replace(answer, value=answer.value * 1.01).check()   # not the smallest
    assert not replace(answer, value=answer.value * 0.99).check()   # does not pass
    assert not replace(answer, at_range_end=True).check()            # not the range's end
    assert not replace(answer, status=Status.NOT_CERTIFIED, value=None).check()


# --------------------------------------------------------------------------- search logic


def test_the_grid_spans_the_supported_range_eight_values_a_decade():
    grid = parameter_grid((1e-3, 1e6), 11.68)
    assert grid[0] == 1e-3 and grid[-1] == 1e6 and 11.68 in grid
    assert np.all(np.diff(grid) > 0)
    assert np.max(grid[1:] / grid[:-1]) <= 10 ** (1 / 8) * (1 + 1e-12)
    assert len(grid) == 8 * 9 + 2
    force = parameter_grid((0.0, 1e7))
    assert force[0] == 0.0 and force[1] == pytest.approx(1e-3) and force[-1] == 1e7
    signed = parameter_grid((-1e3, 1e3), 0.25)
    assert signed[0] == -1e3 and signed[-1] == 1e3 and 0.0 in signed and 0.25 in signed
    assert np.allclose(np.sort(-signed[signed != 0.25]), signed[signed != 0.25])


def fake_verdict(passing: list[tuple[float, float]], raise_above: float | None = None):
    """A requirements_status passing exactly for masses in the given intervals."""
    def verdict(problem: Problem, *, shortcuts: bool = True) -> Status:
        m = problem.robot.mass
        if raise_above is not None and m > raise_above:
            raise NumericalError("a tension condition has a coefficient that is not finite")
        ok = any(lo <= m <= hi for lo, hi in passing)
        return Status.CERTIFIED if ok else Status.NOT_CERTIFIED
    return verdict


def test_a_passing_set_in_two_runs_is_reported_not_monotone(monkeypatch):
    monkeypatch.setattr(parameter_module, "requirements_status",
                        fake_verdict([(2.0, 3.0), (10.0, 20.0)]))
    problem = load_problem(F3)
    top = max_parameter(problem, "robot.mass")
    assert top.value == pytest.approx(20.0, rel=1e-9) and top.value <= 20.0
    bottom = min_parameter(problem, "robot.mass")
    assert bottom.value == pytest.approx(2.0, rel=1e-9) and bottom.value >= 2.0
    for answer in (top, bottom):
        assert answer.monotone is False and len(answer.runs) == 2
        assert "not monotone" in answer.how and "NOT monotone" in answer.summary()
        assert answer.to_dict()["monotone"] is False


def test_a_numerical_failure_makes_the_answer_inconclusive(monkeypatch):
    monkeypatch.setattr(parameter_module, "requirements_status",
                        fake_verdict([(5.0, 1e6)], raise_above=1e3))
    answer = max_parameter(load_problem(F3), "robot.mass")
    assert answer.status is Status.INCONCLUSIVE and answer.value is None
    assert "inconclusive" in answer.how and "not finite" in answer.how
    assert answer.check()


# --------------------------------------------------------------------------- refusals


@pytest.mark.parametrize("path, message", [
    ("disturbance.force", "parameter 'disturbance.force': disturbance.force is a vector of 3, "
                          "not one number; name a component, e.g. 'disturbance.force[0]'"),
    ("robot.massx", "parameter 'robot.massx': robot.massx is not a numeric field of a "
                    "problem file"),
    ("robot..mass", "parameter 'robot..mass': expected a dotted problem-file field"),
    ("certify.max_tension", "parameter 'certify.max_tension': the problem does not set "
                            "certify.max_tension"),
    ("disturbance.force[3]", "disturbance.force has no component 3 (it has 3, from 0)"),
    ("robot.mass[0]", "robot.mass is not a vector, so it has no component 0"),
    ("name", "parameter 'name': name is not a number, got 'ACC 2004"),
    ("motion", "parameter 'motion': motion is a table, not a number"),
    ("requirements.region", "requirements.region is a table, not a number"),
])
def test_a_path_that_names_no_single_number_is_refused(path, message):
    with pytest.raises(ProblemError, match=re.escape(message)):
        max_parameter(load_problem(F3), path)


def test_a_point_of_a_layout_is_not_one_number():
    problem = load_problem(shipped("illustrative-robocrane-3-3-xy-F3"))
    with pytest.raises(ProblemError, match=re.escape("robot.base[0] is not one number")):
        min_parameter(problem, "robot.base[0]")


def test_a_problem_without_requirements_is_refused():
    problem = replace(load_problem(F3), requirements=Requirements())
    with pytest.raises(ProblemError, match=re.escape(
            "max-parameter keeps every requirement of the problem certified, and it sets "
            "none")):
        max_parameter(problem, "robot.mass")
    with pytest.raises(ProblemError, match="min-parameter keeps every requirement"):
        min_parameter(problem, "robot.mass")


def test_a_gain_given_per_axis_varies_as_one_value_on_every_axis():
    problem = with_overrides(load_problem(Z3),
                             {"controller.eta": [0.2, 0.2, 0.1, 0.2, 0.2, 0.2]})
    assert resolve_parameter(problem, "controller.eta").own is None
    assert resolve_parameter(problem, "controller.eta[3]").own == 0.2
    assert resolve_parameter(load_problem(Z3), "controller.eta[3]").own == 0.1


# --------------------------------------------------------------------------- command line


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_usage_error(code: int, out: str, err: str, message: str) -> None:
    assert code == 2 and out == "" and "Traceback" not in err
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert message in err


def test_cli_json(capsys):
    code, out, err = run(capsys, "query", "min-parameter", str(F3), "--parameter", "robot.mass",
                         "--json")
    assert code == 0 and err == ""
    d = json.loads(out)
    assert {"value", "status", "how", "parameter", "monotone", "at_range_end",
            "limited_by", "method", "problem"} <= set(d)
    assert d["kind"] == "min-parameter" and d["status"] == "certified"
    expected = brentq(lambda m: printed_excess(m=m), 2.0, MASS, xtol=1e-14)
    assert d["value"] == pytest.approx(expected, rel=1e-8)


def test_cli_text(capsys):
    code, out, err = run(capsys, "query", "max-parameter", str(Z3), "--parameter",
                         "controller.eta")
    assert code == 0 and err == ""
    assert out.startswith("largest controller.eta keeping every requirement certified: 9.039")


def test_cli_not_certified_exits_1(capsys, write_toml):
    doc = table1()
    doc["requirements"] = {"region": {"box": [[0.0, 1.0], [0.0, 1.0]]}}
    path = write_toml(doc)
    code, out, err = run(capsys, "query", "min-parameter", str(path), "--parameter",
                         "robot.inertia[0]", "--json")
    assert code == 1 and err == ""
    d = json.loads(out)
    assert d["status"] == "not_certified" and d["value"] is None


def test_cli_inconclusive_exits_3(capsys, monkeypatch):
    monkeypatch.setattr(parameter_module, "requirements_status",
                        fake_verdict([(5.0, 1e6)], raise_above=1e3))
    code, out, err = run(capsys, "query", "max-parameter", str(F3), "--parameter",
                         "robot.mass", "--json")
    assert code == 3 and err == ""
    d = json.loads(out)
    assert d["status"] == "inconclusive" and d["value"] is None


@pytest.mark.parametrize("argv, message", [
    (["max-parameter", str(F3)], "query max-parameter needs --parameter PATH"),
    (["min-parameter", str(F3)], "query min-parameter needs --parameter PATH"),
    (["region", str(F3), "--parameter", "robot.mass"],
     "--parameter is for query max-parameter and min-parameter, not region"),
    (["max-eta", str(F3), "--parameter", "robot.mass"],
     "--parameter is for query max-parameter and min-parameter, not max-eta"),
    (["max-parameter", str(F3), "--parameter", "robot.mass", "--region", "box:0,0.1,0,0.1"],
     "--region does not apply"),
    (["max-parameter", str(F3), "--parameter", "disturbance.force"],
     "disturbance.force is a vector of 3"),
    (["max-parameter", str(F3), "--parameter", "robot.massx", "--json"],
     "robot.massx is not a numeric field"),
])
def test_cli_usage_errors_exit_2(capsys, argv, message):
    assert_usage_error(*run(capsys, "query", *argv), message)
