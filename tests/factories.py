"""Shared factories: the seed's Table I and problems built from it, in one place.

Every test that needs the paper's robot, controller or a problem document
takes it from here, so the values of Table I are written once.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from certify.problem import Controller, Disturbance, Motion, Problem, Robot

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"

#: Table I of the seed paper.
MASS, INERTIA, BASE_HALF_EDGE, PLATFORM_HALF_EDGE, GRAVITY = (
    11.68, (0.58, 0.58, 1.16), 0.4728, 0.1485, 9.81)
LAMBDA, ETA, START_DEPTH = 0.1, 0.1, 1.0

_DELETE = object()


def shipped(stem: str) -> Path:
    """A shipped problem file, e.g. ``shipped("acc2004-table1-xy-F3")``."""
    return PROBLEMS / f"{stem}.toml"


def table1_robot(a: float = BASE_HALF_EDGE, b: float = PLATFORM_HALF_EDGE,
                 m: float = MASS, g: float = GRAVITY) -> Robot:
    """The robot of Table I, optionally with other half-edges, mass or gravity."""
    return Robot(mass=m, inertia=INERTIA, base_half_edge=a, platform_half_edge=b, gravity=g)


def table1_problem(*, a: float = BASE_HALF_EDGE, b: float = PLATFORM_HALF_EDGE,
                   m: float = MASS, g: float = GRAVITY, lam: float = LAMBDA, eta: float = ETA,
                   force: tuple[float, float, float] = (0.0, 0.0, 0.0), kind: str = "xy",
                   start: tuple[float, float, float] = (0.0, 0.0, START_DEPTH),
                   name: str = "Table I") -> Problem:
    """A Table I problem with the given changes (the ``paper`` method)."""
    return Problem(name=name, source="tests/factories.py", robot=table1_robot(a, b, m, g),
                   controller=Controller((lam,) * 6, (eta,) * 6),
                   disturbance=Disturbance(tuple(float(f) for f in force)),  # type: ignore[arg-type]
                   motion=Motion(kind, tuple(float(v) for v in start)),  # type: ignore[arg-type]
                   method="paper")


def table1() -> dict[str, Any]:
    """A fresh, valid problem document with the values of Table I of the paper."""
    return {
        "name": "Table I",
        "source": "unit test",
        "robot": {
            "mass": MASS,
            "inertia": list(INERTIA),
            "base_half_edge": BASE_HALF_EDGE,
            "platform_half_edge": PLATFORM_HALF_EDGE,
            "gravity": GRAVITY,
        },
        "controller": {"lambda": LAMBDA, "eta": ETA},
        "disturbance": {"force": [0.0, 0.0, 0.0]},
        "motion": {"kind": "xy", "start": [0.0, 0.0, START_DEPTH]},
        "certify": {"method": "paper"},
        "requirements": {
            "region": {"box": [[0.0, 0.05], [0.0, 0.05]]},
            "min_tension": 0.0,
            "disturbance_scale": 1.0,
        },
    }


def edit(doc: dict[str, Any], dotted: str, value: Any = _DELETE) -> dict[str, Any]:
    """Set (or, without ``value``, delete) the field ``dotted`` of ``doc``; return ``doc``."""
    *parents, last = dotted.split(".")
    target = doc
    for key in parents:
        target = target[key]
    if value is _DELETE:
        del target[last]
    else:
        target[last] = value
    return doc


def documented_ranges() -> dict[str, tuple[str, str]]:
    """docs/numerics.md's table of supported ranges: field -> (smallest, largest), as
    the page writes them (``("0.001", "1e+06")``)."""
    text = (ROOT / "docs" / "numerics.md").read_text(encoding="utf-8")
    out = {}
    for field, lo, hi in re.findall(r"(?m)^\| `([a-z_.]+)` \| ([^|]+) \| ([^|]+) \|$", text):
        out[field] = (lo.strip(), hi.strip().split()[0])
    return out


def range_text(name: str) -> str:
    """How an `error:` line names the supported range of ``name`` (an index such as
    ``[1]`` ignored): ``within the supported range [0.001, 1e+06] (docs/numerics.md)``."""
    lo, hi = documented_ranges()[name.split("[", 1)[0]]
    return f"within the supported range [{lo}, {hi}] (docs/numerics.md)"


def out_of_range(name: str, shown: str) -> str:
    """The message refusing ``name = shown`` outside its supported range."""
    return f"{name} must be {range_text(name)}, got {shown}"


def slow_after(count: int, cases: list[Any], *, one_argument: bool = False) -> list[Any]:
    """``cases`` for ``pytest.mark.parametrize`` with all but the first ``count``
    marked slow: the default run keeps a representative, ``-m slow`` runs the rest.
    A tuple case holds one value per argument unless ``one_argument``."""
    import pytest

    def param(case: Any) -> Any:
        values = case if isinstance(case, tuple) and not one_argument else (case,)
        return pytest.param(*values, marks=pytest.mark.slow)

    return [*cases[:count], *(param(c) for c in cases[count:])]


def own_bound_set(problem: Problem, method: str | None = None) -> Any:
    """The certified set of ``problem`` by the method's own bound alone, without the
    alternatives it may keep per orthant (:attr:`certify.bounds.BoundMethod.alternatives`):
    what an oracle that re-derives that one bound's states is to agree with."""
    from dataclasses import replace

    from certify.bounds import get_method
    from certify.workspace import SET_KINDS

    bound = replace(get_method(method or problem.method), alternatives=())
    return SET_KINDS[problem.motion.dimension](problem, bound)


def read_overridden(problem: Problem, values: dict[str, Any],
                    where: str = "W") -> tuple[Problem | None, str | None]:
    """The problem reader's verdict on ``problem`` with ``values`` at their dotted
    paths, written into a deep copy of its document in order: (problem, None), or
    (None, the refusal's message).  The oracle for the validation shortcuts of
    :mod:`certify.overrides`."""
    import copy

    from certify.errors import ProblemError
    from certify.overrides import problem_document, set_field
    from certify.problem import problem_from_dict

    doc = copy.deepcopy(problem_document(problem))
    try:
        for path, value in values.items():
            set_field(doc, path, value.tolist() if hasattr(value, "tolist") else value)
        return problem_from_dict(doc, where, problem.sha256), None
    except ProblemError as exc:
        return None, str(exc)


def lp_chebyshev_radius(normals: np.ndarray, offsets: np.ndarray,
                        centre: np.ndarray | None = None, size: float = 1.0) -> float:
    """The oracle of a Chebyshev radius: max r s.t. a_k · c + r <= b_k by HiGHS (scipy's
    linprog), the polygon moved by ``centre`` to the origin and scaled to unit
    ``size`` first (the radius scales back)."""
    from scipy.optimize import linprog

    centre = np.zeros(normals.shape[1]) if centre is None else centre
    keep = np.abs(normals).sum(axis=1) > 0
    N, c = normals[keep], offsets[keep]
    c = (c - N @ centre) / size
    res = linprog([0.0, 0.0, -1.0], A_ub=np.column_stack([N, np.ones(len(c))]), b_ub=c,
                  bounds=[(None, None)] * 3, method="highs",
                  options={"primal_feasibility_tolerance": 1e-10,
                           "dual_feasibility_tolerance": 1e-10})
    assert res.status == 0, res.message
    return -float(res.fun) * size


def single_path(problem: Problem, metrics: Any) -> dict[str, Any]:
    """The batch's oracle: each metric from the design's own certified set, by the
    single-problem path."""
    from certify.batch import METRICS
    from certify.workspace import certified_set

    region = certified_set(problem)
    return {m: METRICS[m](region) for m in metrics}


def assert_rows_equal_single_path(base: Problem, overrides: dict[str, Any],
                                  method: str = "paper", least_decided: float = 0.9,
                                  workers: int | None = None) -> np.ndarray:
    """Every row of ``certify.batch.evaluate`` over ``overrides`` (the stacked metrics)
    equals the single path's for that design (values to 1e-9, statuses), and at least
    ``least_decided`` of the designs were decided by the stacked path; returns where
    they were."""
    from certify.batch import evaluate
    from certify.batch.fast import CHEAP_METRICS, evaluate_stacked, stackable
    from certify.overrides import with_overrides

    cheap = sorted(CHEAP_METRICS)
    df = evaluate(base, overrides, cheap, method=method, workers=workers)
    n = len(df)
    designs = [with_overrides(base, {p: v[i] for p, v in overrides.items()})
               .with_method(method) for i in range(n)]
    assert stackable(designs, None)
    decided = evaluate_stacked(designs, cheap).decided
    assert decided.mean() >= least_decided, "the stacked path was not used"
    for i, design in enumerate(designs):
        expected = single_path(design, cheap)
        for m in cheap:
            assert_cell_equals(df, i, m, expected[m])
    return decided


def assert_cell_equals(df: Any, i: int, metric: str, want: Any) -> None:
    """Row ``i``'s ``metric`` and its status in a batch table equal the single path's
    Value ``want``: the same status, no number where it has none, the same flag, or
    the number to 1e-9."""
    import pandas as pd
    import pytest

    got = df.loc[i, metric]
    assert df.loc[i, f"{metric}_status"] == want.status, (i, metric)
    if want.value is None:
        assert pd.isna(got), (i, metric)
    elif isinstance(want.value, bool):
        assert bool(got) == want.value, (i, metric)
    else:
        assert float(got) == pytest.approx(want.value, rel=1e-9, abs=1e-12), (i, metric)


def assert_metric_equals_single_path(metric: str, base: Problem, overrides: dict[str, Any],
                                     method: str) -> np.ndarray:
    """Every design's ``metric`` from ``certify.batch.evaluate`` equals the single
    path's (:func:`assert_cell_equals`); returns where the stacked path decided it."""
    from certify.batch import evaluate
    from certify.batch.fast import evaluate_stacked
    from certify.overrides import with_overrides

    df = evaluate(base, overrides, [metric], method=method)
    designs = [with_overrides(base, {p: v[i] for p, v in overrides.items()})
               .with_method(method) for i in range(len(df))]
    for i, design in enumerate(designs):
        assert_cell_equals(df, i, metric, single_path(design, [metric])[metric])
    return evaluate_stacked(designs, [metric]).decided


def no_log_area_optimum(monkeypatch: Any) -> None:
    """The log-area interior-point method (the largest box's fallback) finds no
    optimum either."""
    from dataclasses import replace

    import certify.queries.logarea as logarea

    real = logarea.largest_log_area

    def fake(*args: Any, **kwargs: Any) -> Any:
        found = real(*args, **kwargs)
        return replace(found, optimal=found.optimal & False)

    monkeypatch.setattr(logarea, "largest_log_area", fake)
