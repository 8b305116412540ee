"""Sampled switching at the single path's refusal limit (η just at the sampling error).

The single path refuses a sample time once η ≤ ε_T (``certify/bounds/band.py``,
``axis_band``).  The stacked path's ε_T is computed with numpy's ``lam**3``
(x·x·x), which differs by an ulp from Python's ``lam**3`` for about one λ in
twenty, so at the limit the two can disagree: a design within rounding of a limit
is left to the single path, whose refusal is then the row (found by a review).
"""

from __future__ import annotations

import pytest
from factories import shipped

from certify.batch import evaluate
from certify.errors import ProblemError
from certify.overrides import with_overrides
from certify.problem import load_problem
from certify.workspace import certified_set

BASE = load_problem(shipped("acc2004-table1-x-F3"))
LAM = 2.787161063478394
ETA = 1.5106264592172298
FORCE = [1.208560837758319, 0.0, 0.0]
#: The first sample time (to the ulp) the single path refuses for this design.
T_REFUSED = 0.11187431007110162


def _overrides(n: int) -> dict:
    return {"controller.lambda": [LAM] * n, "controller.eta": [ETA] * n,
            "disturbance.force": [FORCE] * n, "certify.switching": ["sampled"] * n,
            "certify.sample_time": [T_REFUSED] * n}


def _single_refuses(method: str) -> None:
    design = with_overrides(BASE, {p: v[0] for p, v in _overrides(1).items()})
    with pytest.raises(ProblemError, match="sampling error"):
        certified_set(design, method)


@pytest.mark.parametrize("method", ["tight", "phase"])
def test_a_design_refused_by_the_single_path_is_a_refused_row(method):
    _single_refuses(method)
    df = evaluate(BASE, _overrides(2), ["area", "certified", "pass"], method=method,
                  refused="row")
    for i in range(2):
        assert df.loc[i, "area_status"] == "refused", df.loc[i].to_dict()
        assert df.loc[i, "pass_status"] == "refused", df.loc[i].to_dict()
        assert "sampling error" in df.loc[i, "reason"]


def test_a_design_refused_by_the_single_path_raises():
    _single_refuses("tight")
    with pytest.raises(ProblemError, match="sampling error"):
        evaluate(BASE, _overrides(2), ["area"], method="tight", refused="raise")
