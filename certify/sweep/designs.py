"""The designs of a sweep: one value per design for every varied parameter.

A ``[grid]`` gives every combination, the first parameter varying slowest (as
nested loops in the file's order); a ``[sample]`` draws ``n`` points of the unit
cube (Latin hypercube by :class:`scipy.stats.qmc.LatinHypercube`, or uniform by
numpy's default generator), from ``seed``, mapped onto each range (linearly, or
log-uniformly for ``spacing = "log"``).  The same file gives the same designs.
"""

from __future__ import annotations

import copy
import itertools
from typing import Any

import numpy as np

from certify.errors import ProblemError
from certify.overrides import problem_document, set_field
from certify.problem import Problem, problem_from_dict
from certify.sweep.spec import Sample, Sweep


def unit_sample(sample: Sample) -> np.ndarray:
    """The sample's points in the unit cube, shape (n, parameters)."""
    d = len(sample.ranges)
    if sample.method == "latin_hypercube":
        from scipy.stats import qmc

        return np.asarray(qmc.LatinHypercube(d=d, rng=sample.seed).random(sample.n))
    return np.random.default_rng(sample.seed).random((sample.n, d))


def design_overrides(sweep: Sweep) -> dict[str, list[Any]]:
    """Every design's value of every varied parameter, by dotted path."""
    if sweep.grid is not None:
        combos = list(itertools.product(*(axis.values for axis in sweep.grid)))
        return {axis.path: [c[i] for c in combos] for i, axis in enumerate(sweep.grid)}
    assert sweep.sample is not None
    unit = unit_sample(sweep.sample)
    out: dict[str, list[Any]] = {}
    for j, r in enumerate(sweep.sample.ranges):
        u = unit[:, j]
        if r.spacing == "log":
            values = np.exp(np.log(r.low) + u * (np.log(r.high) - np.log(r.low)))
        else:
            values = r.low + u * (r.high - r.low)
        out[r.path] = [float(v) for v in np.clip(values, r.low, r.high)]
    return out


def check_parameters(sweep: Sweep, problem: Problem, overrides: dict[str, list[Any]]) -> None:
    """Refuse, before anything is computed, a parameter path the problem file has no
    field for (a typo would otherwise refuse every design).

    Each path is set, with its first value, on the base problem's document; an
    error that is about the path (not the value, which a design may combine with
    others) is the sweep file's.
    """
    document = problem_document(problem)
    for path, values in overrides.items():
        doc = copy.deepcopy(document)
        try:
            set_field(doc, path, values[0])
            problem_from_dict(doc, sweep.path)
        except ProblemError as exc:
            text = str(exc)
            if path.split("[")[0] in text and ("unknown key" in text or "override" in text):
                raise ProblemError(f"{sweep.path}: parameter {path!r}: {_reason(text)}") \
                    from None
            if "unknown key" in text:
                raise ProblemError(f"{sweep.path}: parameter {path!r} is not a field of "
                                   f"{problem.path}: {_reason(text)}") from None


def _reason(text: str) -> str:
    return text.split(": ", 1)[1] if ": " in text else text
