"""Tuning: the best design within bounds that still passes every requirement.

:func:`tune` maximises or minimises a target, a metric of
:func:`certify.batch.evaluate` or one of the varied parameters, over a box of
parameter values, subject to every requirement of the problem holding (the
``pass`` metric, as ``certify check`` judges).  It is derivative-free and
evaluates designs exactly, in batches:

1. a coarse grid over the box (about ``budget / 3`` designs, the same number
   of values per parameter), which finds the region of the best passing design
   whatever the shape of the objective;
2. compass search from the best passing grid design: the 2k neighbours at ± the
   step along each parameter (clipped to the box) in one batch; move to the best
   passing one that improves, else halve the step; until the step is below
   :data:`RESOLUTION` of each range or the budget is spent.

The answer is then verified by the single-problem path: the design is built
from the problem file again, its requirements checked
(:func:`certify.check.check_problem`) and the target recomputed.  The search is
global only to the grid's resolution: a better passing design narrower than a
grid cell can be missed, and the answer says so.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from certify.batch import FLAGS, METRICS, evaluate
from certify.errors import ProblemError
from certify.inputs import supported_range
from certify.problem import Problem
from certify.vocabulary import Status

#: Compass search stops when every step is below this fraction of its range.
RESOLUTION = 1e-6
#: Designs evaluated by default (grid and refinement together), and at most.
BUDGET = 200
MAX_BUDGET = 1_000_000


@dataclass(frozen=True)
class Bound:
    """A varied parameter's interval."""

    path: str
    low: float
    high: float


@dataclass(frozen=True)
class TuneAnswer:
    """The best passing design found, or why there is none.

    Attributes
    ----------
    status : Status
        CERTIFIED: ``best`` passes every requirement (verified by the
        single-problem path); NOT_CERTIFIED: no design evaluated passes;
        INCONCLUSIVE: the verification disagreed or a value had no number.
    best : dict of path to float, or None
    objective : float or None
        The target at ``best``.
    margins : dict of requirement name to margin (None when a requirement has no
        number), at ``best``.
    """

    status: Status
    target: str
    sense: str
    bounds: tuple[Bound, ...]
    best: dict[str, float] | None
    objective: float | None
    margins: dict[str, float | None] = field(default_factory=dict)
    evaluations: int = 0
    how: str = ""

    def payload(self) -> dict[str, Any]:
        """The JSON ``certify tune --json`` prints."""
        return {"status": self.status.value, "target": self.target, "sense": self.sense,
                "best": self.best, "objective": self.objective, "margins": self.margins,
                "bounds": {b.path: [b.low, b.high] for b in self.bounds},
                "evaluations": self.evaluations, "how": self.how}

    def summary(self) -> str:
        if self.best is None:
            return f"tune: {self.how}; {self.status}"
        where = ", ".join(f"{p} = {v:.6g}" for p, v in self.best.items())
        value = "no verified value" if self.objective is None else f"{self.objective:.6g}"
        return (f"best {self.target} ({self.sense}): {value} at {where}; "
                f"{self.status} ({self.evaluations} designs evaluated)")


def parse_bound(text: str) -> Bound:
    """``PATH=LO:HI`` (``--vary``) as a :class:`Bound`."""
    path, sep, span = text.partition("=")
    low_text, colon, high_text = span.partition(":")
    try:
        low, high = float(low_text), float(high_text)
    except ValueError:
        low = high = math.nan
    if not (sep and colon and path) or not (math.isfinite(low) and math.isfinite(high)):
        raise ProblemError(f"--vary: expected PATH=LO:HI such as controller.eta=0.05:0.5, got "
                           f"{text!r}")
    if not low < high:
        raise ProblemError(f"--vary {path}: expected LO < HI, got {low:g}:{high:g}")
    return Bound(path, low, high)


class _Evaluator:
    """Designs evaluated in batches, counted, each point's objective remembered."""

    def __init__(self, problem: Problem, bounds: tuple[Bound, ...], target: str,
                 method: str | None) -> None:
        self.problem, self.bounds, self.target, self.method = problem, bounds, target, method
        self.count = 0
        self.tables: list[Any] = []
        self.metrics = ["pass"] if target not in METRICS else [target, "pass"]

    def why_none(self) -> tuple[Status, str]:
        """Why no design evaluated has a passing number: every design refused (the
        first reason), the target unbounded where designs pass, or none passing.

        Raises
        ------
        ProblemError
            Designs pass but the target is a question their motion does not ask.
        """
        import pandas as pd

        from certify.batch import NOT_APPLICABLE

        table = pd.concat(self.tables)
        if (table["reason"] != "").all():
            return (Status.NOT_CERTIFIED, "every design within the bounds is refused: "
                                          f"{table['reason'].iloc[0]}")
        passing = table["pass"].fillna(False).astype(bool)
        if self.target in METRICS and passing.any():
            statuses = set(table.loc[passing, f"{self.target}_status"])
            if statuses == {NOT_APPLICABLE}:
                raise ProblemError(f"tune: {self.target} has no number for "
                                   f"{self.problem.path}'s motion ({self.problem.motion.kind})")
            if Status.UNBOUNDED.value in statuses:
                return Status.UNBOUNDED, f"{self.target} is unbounded for passing designs"
            return (Status.INCONCLUSIVE, f"designs pass, but {self.target} has no number "
                                         f"for them ({', '.join(sorted(statuses))})")
        return Status.NOT_CERTIFIED, "no design within the bounds passes every requirement"

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """The objective (to maximise) at each point, −inf where the design fails."""
        overrides = {b.path: [float(v) for v in points[:, j]]
                     for j, b in enumerate(self.bounds)}
        table = evaluate(self.problem, overrides, self.metrics, self.method, refused="row")
        self.count += len(points)
        self.tables.append(table)
        ok = table["pass"].fillna(False).astype(bool).to_numpy()
        if self.target in METRICS:
            value = table[self.target].astype("Float64").to_numpy(dtype=float, na_value=np.nan)
        else:
            value = points[:, [b.path for b in self.bounds].index(self.target)]
        return np.where(ok & np.isfinite(value), value, -np.inf)


def tune(problem: Problem, bounds: tuple[Bound, ...], target: str, maximize: bool = True,
         method: str | None = None, budget: int = BUDGET) -> TuneAnswer:
    """The best design within ``bounds`` passing every requirement of ``problem``.

    Parameters
    ----------
    bounds : tuple of Bound
        The parameters varied (dotted paths, as for :func:`certify.batch.evaluate`).
    target : str
        A numeric metric (``area``, ``chebyshev_radius``, ``box_area``,
        ``min_tension``, ``max_disturbance``, ``max_eta``) or a varied path.
    maximize : bool
        False to minimise.
    budget : int
        Designs evaluated at most (at least 2 per parameter).

    Raises
    ------
    ProblemError
        No bounds, a path varied twice, a target that is neither, no requirement
        to keep, or a budget too small.
    """
    paths = [b.path for b in bounds]
    if not bounds:
        raise ProblemError("tune: expected at least one --vary PATH=LO:HI")
    if len(set(paths)) != len(paths):
        raise ProblemError(f"tune: a parameter is varied twice: {', '.join(paths)}")
    numeric = [m for m in METRICS if m not in FLAGS]
    if target not in numeric and target not in paths:
        raise ProblemError(f"tune: the target must be one of {', '.join(numeric)} or a varied "
                           f"parameter ({', '.join(paths)}), got {target!r}")
    rq = problem.requirements
    if rq.region is None and all(getattr(rq, k) is None for k in
                                 ("min_tension", "disturbance_scale", "reaching_rate", "area")):
        raise ProblemError(f"{problem.path}: tune keeps every requirement, but [requirements] "
                           "sets none")
    k = len(bounds)
    if not max(4 * k, 2**k) <= budget <= MAX_BUDGET:
        raise ProblemError(f"tune: --budget must be in [{max(4 * k, 2**k)}, {MAX_BUDGET}] for "
                           f"{k} parameters, got {budget}")
    _check_bounds(problem, bounds)
    sign = 1.0 if maximize else -1.0
    run = _Evaluator(problem, bounds, target, method)
    low = np.array([b.low for b in bounds])
    high = np.array([b.high for b in bounds])

    def objective(points: np.ndarray) -> np.ndarray:
        value = run(points)
        return np.where(np.isfinite(value), sign * value, -np.inf)

    per_axis = max(2, int((budget / 3) ** (1.0 / k)))
    axes = [np.linspace(lo, hi, per_axis) for lo, hi in zip(low, high, strict=True)]
    grid = np.array(list(itertools.product(*axes)))
    scores = objective(grid)
    best_i = int(np.argmax(scores))
    best, best_score = grid[best_i], float(scores[best_i])
    sense = "maximize" if maximize else "minimize"
    if not np.isfinite(best_score):
        status, why = run.why_none()
        return TuneAnswer(status, target, sense, bounds, None, None, evaluations=run.count,
                          how=f"{why} (a {per_axis}^{k} grid over the bounds)")
    step = (high - low) / (per_axis - 1) / 2
    while run.count + 2 * k <= budget and np.any(step > RESOLUTION * (high - low)):
        moves = np.vstack([np.eye(k) * step, -np.eye(k) * step])
        candidates = np.clip(best + moves, low, high)
        cand_scores = objective(candidates)
        j = int(np.argmax(cand_scores))
        if cand_scores[j] > best_score:
            best, best_score = candidates[j], float(cand_scores[j])
        else:
            step = step / 2
    reached = float(np.max(step / (high - low)))
    return _verified(problem, bounds, target, sense, method, best, sign * best_score,
                     run.count, f"a {per_axis}^{k} grid over the bounds, then compass search "
                                f"to {reached:.2g} of each range")


def _check_bounds(problem: Problem, bounds: tuple[Bound, ...]) -> None:
    """Refuse a path the problem file has no field (or component) for, before any
    design is evaluated: otherwise every design would be refused."""
    from certify.overrides import problem_document, set_field

    for bound in bounds:
        path = bound.path
        set_field(problem_document(problem), path, 0.0)     # a bad path raises here
        if path.split("[")[0] not in _fields(problem_document(problem)):
            raise ProblemError(f"tune: --vary {path}: {problem.path} has no such field")
        span = supported_range(path)
        if span is not None and not span[0] <= bound.low < bound.high <= span[1]:
            raise ProblemError(f"tune: --vary {path}={bound.low:g}:{bound.high:g}: expected "
                               f"bounds within its supported range [{span[0]:g}, "
                               f"{span[1]:g}] (docs/numerics.md)")


def _fields(document: dict[str, Any], prefix: str = "") -> set[str]:
    out = set()
    for key, value in document.items():
        name = f"{prefix}{key}"
        out.add(name)
        if isinstance(value, dict):
            out |= _fields(value, name + ".")
    return out


def _verified(problem: Problem, bounds: tuple[Bound, ...], target: str, sense: str,
              method: str | None, point: np.ndarray, value: float, count: int,
              search: str) -> TuneAnswer:
    """The answer at ``point``, rebuilt and checked by the single-problem path."""
    from certify.check import check_problem, overall_status
    from certify.overrides import with_overrides
    from certify.workspace import certified_set

    best = {b.path: float(v) for b, v in zip(bounds, point, strict=True)}
    design = with_overrides(problem, best)
    region = certified_set(design, method)
    results = check_problem(design, region).results
    status = overall_status(r.status for r in results)
    margins = {r.name: r.margin for r in results}
    recomputed = METRICS[target](region).value if target in METRICS else best[target]
    agrees = isinstance(recomputed, float) and math.isclose(recomputed, value, rel_tol=1e-9,
                                                            abs_tol=1e-12)
    how = (f"{search} (the last step; {RESOLUTION:g} when the budget allows); every design "
           "evaluated exactly; the answer rebuilt from the problem file and its requirements "
           "checked again (a better design narrower than a grid cell may be missed)")
    if status is not Status.CERTIFIED or not agrees:
        return TuneAnswer(Status.INCONCLUSIVE, target, sense, bounds, best, None, margins,
                          count, how + f"; the verification did not confirm it ({status})")
    return TuneAnswer(Status.CERTIFIED, target, sense, bounds, best, float(recomputed),
                      margins, count, how)
