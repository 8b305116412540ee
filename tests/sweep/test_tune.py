"""Tests of ``certify tune``: the answer against the paper's printed equations and an
independent bisection of ``check`` over the parameter; no passing design is said so;
refusals name what is wrong."""

from __future__ import annotations

import json

import pytest
from factories import shipped
from paper_equations import printed_area

from certify.check import check_problem, overall_status
from certify.cli import main
from certify.errors import ProblemError
from certify.overrides import problem_document, with_overrides
from certify.problem import load_problem, problem_from_dict
from certify.sweep.tune import Bound, parse_bound, tune
from certify.vocabulary import Status

F3 = load_problem(shipped("acc2004-table1-xy-F3"))


def passes(problem, **values) -> bool:
    design = with_overrides(problem, values)
    return overall_status(r.status for r in check_problem(design).results) is Status.CERTIFIED


def test_the_largest_area_over_the_mass_is_the_printed_one_at_the_heaviest():
    # the seed's area grows with the payload (Eqs. 36-41): the best is the upper bound
    answer = tune(F3, (Bound("robot.mass", 5.0, 20.0),), "area", budget=40)
    assert answer.status is Status.CERTIFIED and answer.best == {"robot.mass": 20.0}
    assert answer.objective == pytest.approx(printed_area(0.1, 3.0, 20.0), rel=1e-9)
    assert set(answer.margins) == {"region", "min_tension", "disturbance_scale"}
    assert all(m is not None and m >= 0 for m in answer.margins.values())


def test_the_largest_disturbance_matches_a_bisection_of_check():
    answer = tune(F3, (Bound("disturbance.force[0]", 0.5, 8.0),), "disturbance.force[0]",
                  budget=80)
    assert answer.status is Status.CERTIFIED
    found = answer.best["disturbance.force[0]"]
    lo, hi = 0.5, 8.0                       # check passes at lo, fails at hi
    assert passes(F3, **{"disturbance.force[0]": lo}) and not passes(
        F3, **{"disturbance.force[0]": hi})
    while hi - lo > 1e-6:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if passes(F3, **{"disturbance.force[0]": mid}) else (lo, mid)
    assert found == pytest.approx(lo, abs=2e-5)
    assert found <= hi


def test_minimizing_finds_the_lightest_passing_payload():
    answer = tune(F3, (Bound("robot.mass", 2.0, 20.0),), "robot.mass", maximize=False,
                  budget=60)
    light = answer.best["robot.mass"]
    assert answer.status is Status.CERTIFIED and 2.0 < light < 20.0
    assert passes(F3, **{"robot.mass": light})
    assert not passes(F3, **{"robot.mass": light * (1 - 1e-3)})


def test_no_passing_design_is_said_so(capsys):
    answer = tune(F3, (Bound("disturbance.force[0]", 50.0, 60.0),), "area", budget=20)
    assert answer.status is Status.NOT_CERTIFIED and answer.best is None
    assert answer.objective is None
    assert main(["tune", str(F3.path), "--vary", "disturbance.force[0]=50:60",
                 "--maximize", "area", "--budget", "20"]) == 1
    assert "no design within the bounds passes every requirement" in capsys.readouterr().out


def test_the_json_answer(capsys):
    assert main(["tune", str(F3.path), "--vary", "robot.mass=5:20", "--maximize", "area",
                 "--budget", "20", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "certified" and doc["best"] == {"robot.mass": 20.0}
    assert {"objective", "margins", "bounds", "evaluations", "how", "target",
            "sense"} <= set(doc)


@pytest.mark.parametrize(("argv", "message"), [
    (["--vary", "robot.mass", "--maximize", "area"], r"expected PATH=LO:HI"),
    (["--vary", "robot.mass=3:x", "--maximize", "area"], r"expected PATH=LO:HI"),
    (["--vary", "robot.mass=5:2", "--maximize", "area"], r"expected LO < HI, got 5:2"),
    (["--vary", "robot.mass=5:20", "--maximize", "volume"],
     r"the target must be one of area, .*got 'volume'"),
    (["--vary", "robot.mass=5:20", "--vary", "robot.mass=6:7", "--maximize", "area"],
     r"a parameter is varied twice"),
    (["--vary", "robot.mass=5:20", "--maximize", "area", "--budget", "3"],
     r"--budget must be in \[4, 1000000\] for 1 parameters, got 3"),
    (["--vary", "robot.colour=1:2", "--maximize", "area"],
     r"--vary robot\.colour: .* has no such field"),
    (["--vary", "controller.eta[9]=0.1:0.2", "--maximize", "area"],
     r"controller\.eta has no component 9"),
    (["--vary", "robot.mass=-5:-1", "--maximize", "area"],
     r"expected bounds within its supported range \[0\.001, 1e\+06\]"),
])
def test_bad_tuning_requests_are_refused(capsys, argv, message):
    assert main(["tune", str(F3.path), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "Traceback" not in err
    with pytest.raises(ProblemError, match=message):
        values = [argv[i + 1] for i, a in enumerate(argv) if a == "--vary"]
        target = argv[argv.index("--maximize") + 1]
        budget = int(argv[argv.index("--budget") + 1]) if "--budget" in argv else 200
        tune(F3, tuple(parse_bound(v) for v in values), target, budget=budget)


def test_a_problem_without_requirements_has_nothing_to_keep():
    doc = problem_document(F3)
    doc["requirements"] = {}
    bare = problem_from_dict(doc, "bare.toml")
    with pytest.raises(ProblemError, match=r"tune keeps every requirement, but "
                                           r"\[requirements\] sets none"):
        tune(bare, (Bound("robot.mass", 5.0, 20.0),), "area")


def test_a_target_the_motion_does_not_define_is_refused():
    xyz = load_problem(shipped("acc2004-table1-xyz-F0"))
    with pytest.raises(ProblemError, match=r"chebyshev_radius has no number for .*xyz-F0"):
        tune(xyz, (Bound("robot.mass", 10.0, 12.0),), "chebyshev_radius", budget=8)


def test_an_unbounded_target_is_said_so_without_a_number():
    z = load_problem(shipped("acc2004-table1-z-F3"))
    answer = tune(z, (Bound("robot.mass", 10.0, 12.0),), "area", budget=8)
    assert answer.status is Status.UNBOUNDED and answer.objective is None
    assert "area is unbounded for passing designs" in answer.summary()


def test_a_design_the_check_does_not_confirm_is_inconclusive(monkeypatch):
    import certify.check as check_module

    real = check_module.check_problem

    def doubtful(problem, region=None):
        result = real(problem, region)
        first = result.results[0]
        from dataclasses import replace

        return replace(result, results=(replace(first, status=Status.INCONCLUSIVE),
                                        *result.results[1:]))

    monkeypatch.setattr(check_module, "check_problem", doubtful)
    answer = tune(F3, (Bound("robot.mass", 5.0, 20.0),), "area", budget=8)
    assert answer.status is Status.INCONCLUSIVE and answer.objective is None
    assert "no verified value" in answer.summary()
    assert main(["tune", str(F3.path), "--vary", "robot.mass=5:20", "--maximize", "area",
                 "--budget", "8"]) == 3
