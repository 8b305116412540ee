"""``pass`` of the stacked path at a requirement's threshold.

A design whose certified area (or minimum tension) equals ``requirements.area``
(``requirements.min_tension``) passes by the single path (value − required = 0 ≥ 0).
The stacked value differs from it by rounding and may come out below: a failure
within rounding of its threshold must be left to the single path, not decided."""

from __future__ import annotations

import numpy as np
from factories import shipped

from certify.batch import METRICS, evaluate
from certify.overrides import problem_document, with_overrides
from certify.problem import load_problem, problem_from_dict
from certify.workspace import certified_set

F3 = load_problem(shipped("acc2004-table1-xy-F3"))
ETAS = [float(e) for e in np.random.default_rng(0).uniform(0.05, 0.3, 24)]


def _single(design, metric):
    return METRICS[metric](certified_set(design, "paper"))


def _only(requirements):
    doc = problem_document(F3)
    doc["requirements"] = requirements
    return problem_from_dict(doc, "review.toml")


def test_an_area_requirement_met_exactly_passes_as_by_the_single_path():
    base = _only({"area": 0.0})
    areas = [_single(with_overrides(base, {"controller.eta": e}), "area").value for e in ETAS]
    overrides = {"controller.eta": ETAS, "requirements.area": areas}
    df = evaluate(base, overrides, ["pass"], method="paper")
    wrong = []
    for i in range(len(ETAS)):
        want = _single(with_overrides(base, {p: v[i] for p, v in overrides.items()}), "pass")
        assert want.status == "certified"
        if df.loc[i, "pass_status"] != want.status:
            wrong.append((ETAS[i], areas[i], df.loc[i, "pass_status"]))
    assert not wrong, wrong


def test_a_tension_requirement_met_exactly_passes_as_by_the_single_path():
    region = F3.requirements.region.as_dict()
    base = _only({"region": region, "min_tension": 0.0})
    etas, values = [], []
    # 0.24531758687962793: a design whose stacked minimum tension rounds below the
    # single path's (2.3905456478916225 vs 2.390545647891625 N)
    for e in [0.24531758687962793, *ETAS]:
        value = _single(with_overrides(base, {"controller.eta": e}), "min_tension").value
        if value is not None and value > 0:
            etas.append(e)
            values.append(value)
    assert len(etas) >= 5
    overrides = {"controller.eta": etas, "requirements.min_tension": values}
    df = evaluate(base, overrides, ["pass"], method="paper")
    wrong = []
    for i in range(len(etas)):
        want = _single(with_overrides(base, {p: v[i] for p, v in overrides.items()}), "pass")
        if df.loc[i, "pass_status"] != want.status:
            wrong.append((etas[i], values[i], df.loc[i, "pass_status"], want.status))
    assert not wrong, wrong
