"""Designs that differ in ``motion.kind`` (their start and task region agreeing)
are not stacked together: each gets the answers of its own motion."""

from __future__ import annotations

import pandas as pd
import pytest
from factories import shipped

from certify.batch import METRICS, evaluate
from certify.overrides import with_overrides
from certify.problem import load_problem
from certify.workspace import certified_set

METRICS_ASKED = ["area", "chebyshev_radius", "min_tension"]


@pytest.mark.parametrize("method", ["paper", "tight"])
def test_x_and_y_designs_of_one_file_get_their_own_answers(method):
    base = load_problem(shipped("acc2004-table1-x-F3"))   # its 1-D region is valid for y too
    overrides = {"motion.kind": ["x", "y"]}
    df = evaluate(base, overrides, METRICS_ASKED, method=method)
    for i, kind in enumerate(overrides["motion.kind"]):
        region = certified_set(with_overrides(base, {"motion.kind": kind}), method)
        for m in METRICS_ASKED:
            want = METRICS[m](region)
            assert df.loc[i, f"{m}_status"] == want.status, (kind, m)
            got = df.loc[i, m]
            assert not pd.isna(got)
            assert float(got) == pytest.approx(want.value, rel=1e-9), (kind, m)
