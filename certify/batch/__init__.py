"""Many designs at once: one problem, fields varied per design, a table of answers.

:func:`evaluate` takes a base problem and, per dotted problem-file path
(``"robot.mass"``, ``"controller.eta"``, ``"disturbance.force"``, ...), one value
per design, and returns one row per design: the varied fields, then each metric
asked for with its status.  Every design is validated as a problem file is,
before any is evaluated, and a refusal names the design's index and the field.
A metric that has no number (an empty or unbounded set, an inconclusive solve,
a question the motion kind does not ask) is missing (``NA``), never a number;
its status column says which.

The metrics are those of the single-problem path (:mod:`certify.queries`,
:mod:`certify.check`), so a row equals what ``certify query`` / ``certify check``
answer for that design.  The cheap ones (``area``, ``chebyshev_radius``,
``certified``, ``min_tension``, ``pass``) are computed for every design at once,
for every motion kind, by any method and switching (:mod:`certify.batch.fast`);
``max_disturbance`` and ``max_eta`` too, by stacked searches
(:mod:`certify.batch.searches`), where the route of a search cannot matter; the
rest (``box_area`` of x-y and x-y-z designs, conic solves per design; a one-axis
motion's is its longest interval, stacked), and any design whose answer is
borderline there, design by design.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.batch.fast import (
    STACKED_METRICS,
    StackedValues,
    evaluate_in_parts,
    stackable,
)
from certify.batch.searches import LOWER_BOUND
from certify.batch.stacked import Designs
from certify.errors import NumericalError, ProblemError
from certify.overrides import checked_columns, problem_document, with_overrides
from certify.problem import Problem
from certify.vocabulary import METHODS, Status

if TYPE_CHECKING:
    import pandas as pd

    from certify.sets import CertifiedSet

#: The status of a metric the design does not define (an x-y-z set's Chebyshev
#: disc, any requirement metric without ``requirements.region``).
NOT_APPLICABLE = "not_applicable"
#: The status of every metric of a design refused as input (``refused="row"``): its
#: ``reason`` column says why.
REFUSED = "refused"


@dataclass(frozen=True)
class Value:
    """One metric of one design: the number (or flag) when there is one, and its status."""

    value: float | bool | None
    status: str


def _task_or_none(region: CertifiedSet) -> Any:
    return region.problem.requirements.region


def _area(region: CertifiedSet) -> Value:
    from certify.queries import region_summary

    ans = region_summary(region)
    if ans.area is None:
        return Value(None, ans.status.value if ans.status is not Status.CERTIFIED
                     else NOT_APPLICABLE)
    return Value(float(ans.area), ans.status.value)


def _chebyshev_radius(region: CertifiedSet) -> Value:
    from certify.queries import chebyshev
    from certify.sets import VolumeSet

    if isinstance(region, VolumeSet):
        return Value(None, NOT_APPLICABLE)
    ans = chebyshev(region)
    return Value(ans.radius, ans.status.value)


def _box_area(region: CertifiedSet) -> Value:
    from certify.queries import largest_box

    ans = largest_box(region)
    return Value(ans.area, ans.status.value)


def _needs_task(query: Callable[[CertifiedSet, Any], Value]) -> Callable[[CertifiedSet], Value]:
    def metric(region: CertifiedSet) -> Value:
        task = _task_or_none(region)
        return Value(None, NOT_APPLICABLE) if task is None else query(region, task)
    metric.__doc__ = query.__doc__
    return metric


def _certified(region: CertifiedSet, task: Any) -> Value:
    """:func:`certify.queries.contains`'s verdict (the largest excess of a condition
    over the task region ≤ the feasibility tolerance), without the exact clearance
    and the witness the answer also carries."""
    from certify.tolerance import CERTIFY_TOL

    ok = bool(region.violation(task) <= CERTIFY_TOL)
    return Value(ok, (Status.CERTIFIED if ok else Status.NOT_CERTIFIED).value)


def _min_tension(region: CertifiedSet, task: Any) -> Value:
    from certify.queries import margin

    ans = margin(region, task)
    return Value(ans.min_tension, ans.status.value)


def _max_disturbance(region: CertifiedSet, task: Any) -> Value:
    from certify.queries import max_disturbance

    ans = max_disturbance(region, task)
    return Value(ans.scale, LOWER_BOUND if ans.at_ceiling else ans.status.value)


def _max_eta(region: CertifiedSet, task: Any) -> Value:
    from certify.queries import max_eta

    ans = max_eta(region, task)
    return Value(ans.eta, LOWER_BOUND if ans.at_ceiling else ans.status.value)


def _pass(region: CertifiedSet) -> Value:
    """``certify check``'s verdict over every requirement (without the margins it
    also reports: :func:`certify.requirements.requirements_status`)."""
    from certify.requirements import requirements_status

    status = requirements_status(region.problem, region=region)
    if status is Status.INCONCLUSIVE:
        return Value(None, status.value)
    return Value(status is Status.CERTIFIED, status.value)


#: The metrics :func:`evaluate` computes, each from a design's certified set:
#: ``area`` (its length, area; NA for x-y-z), ``chebyshev_radius`` (m),
#: ``box_area`` (the largest inscribed box's length, area or volume),
#: ``certified`` (``requirements.region`` lies in the set), ``min_tension`` (the
#: certified lower bound on every cable's tension over it, N),
#: ``max_disturbance`` (the largest disturbance scale keeping it certified),
#: ``max_eta`` (the largest reaching rate, m/s²), ``pass`` (every requirement).
METRICS: dict[str, Callable[[CertifiedSet], Value]] = {
    "area": _area,
    "chebyshev_radius": _chebyshev_radius,
    "box_area": _box_area,
    "certified": _needs_task(_certified),
    "min_tension": _needs_task(_min_tension),
    "max_disturbance": _needs_task(_max_disturbance),
    "max_eta": _needs_task(_max_eta),
    "pass": _pass,
}
#: Metrics whose value is a flag, not a number.
FLAGS = frozenset({"certified", "pass"})


def design_problems(problem: Problem, overrides: Mapping[str, Sequence[Any]],
                    refused: str = "raise", first_design: int = 0,
                    ) -> list[Problem | ProblemError]:
    """One validated problem per design: ``problem`` with row i of ``overrides``.

    With ``refused="row"`` a design whose values are refused is its
    :class:`~certify.errors.ProblemError` in the list instead.  Designs are
    numbered from ``first_design`` in the messages.

    Raises
    ------
    ProblemError
        When the sequences differ in length, or (``refused="raise"``) a design's
        value is refused (the message names the design's index and the field).
    """
    count = design_count(overrides)
    document = problem_document(problem)
    return [design(problem, overrides, i, refused, first_design, document)
            for i in range(count)]


def design_count(overrides: Mapping[str, Sequence[Any]]) -> int:
    """How many designs ``overrides`` gives (1 when empty).

    Raises
    ------
    ProblemError
        A value that is not a sequence, or sequences of different lengths.
    """
    for path, values in overrides.items():
        if isinstance(values, str | bytes) or not hasattr(values, "__len__"):
            raise ProblemError(f"overrides: {path}: expected a sequence with one value per "
                               f"design, got {values!r}")
    lengths = {path: len(values) for path, values in overrides.items()}
    if len(set(lengths.values())) > 1:
        shown = ", ".join(f"{p}: {n}" for p, n in lengths.items())
        raise ProblemError(f"overrides: every field needs one value per design, got {shown}")
    return next(iter(lengths.values()), 1)


def design(problem: Problem, overrides: Mapping[str, Sequence[Any]], i: int,
           refused: str = "raise", first_design: int = 0,
           document: dict[str, Any] | None = None) -> Problem | ProblemError:
    """Design ``i``: ``problem`` with row i of ``overrides``, validated (with
    ``refused="row"``, the refusal instead of raising it)."""
    try:
        return with_overrides(problem, {p: v[i] for p, v in overrides.items()},
                              where=f"{problem.path} (design {first_design + i})",
                              document=document)
    except ProblemError as exc:
        if refused != "row":
            raise
        return exc


@dataclass(frozen=True)
class _Table:
    """The metrics' columns as they are filled: per metric each design's value (NaN:
    none; a flag as 1.0 or 0.0), status, and whether it is known yet."""

    values: dict[str, np.ndarray]
    statuses: dict[str, np.ndarray]
    known: dict[str, np.ndarray]

    @classmethod
    def empty(cls, metrics: Sequence[str], count: int) -> _Table:
        return cls({m: np.full(count, np.nan) for m in metrics},
                   {m: np.full(count, "", dtype=object) for m in metrics},
                   {m: np.zeros(count, dtype=bool) for m in metrics})

    def take(self, members: np.ndarray, answer: StackedValues) -> None:
        """Record ``answer``'s decided designs, ``members`` (their indices here)."""
        at = members[answer.decided]
        for m in answer.values:
            self.values[m][at] = answer.values[m][answer.decided]
            self.statuses[m][at] = answer.statuses[m][answer.decided]
            self.known[m][at] = True

    def put(self, i: int, metric: str, value: Value) -> None:
        v = value.value
        self.values[metric][i] = np.nan if v is None else float(v)
        self.statuses[metric][i] = value.status
        self.known[metric][i] = True

    def columns(self) -> dict[str, Any]:
        """Per metric its value column (nullable) and its status column."""
        import pandas as pd

        out: dict[str, Any] = {}
        for m, v in self.values.items():
            missing = np.isnan(v)
            if m in FLAGS:
                out[m] = pd.arrays.BooleanArray(v == 1.0, missing)
            else:
                out[m] = pd.arrays.FloatingArray(np.where(missing, 0.0, v), missing)
            out[f"{m}_status"] = self.statuses[m].tolist()
        return out


def _stacked_values(designs: Sequence[Problem | ProblemError], metrics: Sequence[str],
                    method: str | None, table: _Table, workers: int) -> None:
    """Record in ``table`` the metrics :mod:`certify.batch.fast` computes for many
    designs at once, for the designs it decides.  Designs are taken together when
    they share a motion, a start and a task region; the rest are left to the
    single-problem path."""
    wanted = [m for m in metrics if m in STACKED_METRICS]
    if not wanted:
        return
    groups: dict[tuple[Any, ...], list[tuple[int, Problem]]] = {}
    for i, design in enumerate(designs):
        if not isinstance(design, ProblemError):
            key = (design.motion.kind, design.motion.start, design.requirements.region)
            groups.setdefault(key, []).append((i, design))
    for pairs in groups.values():
        members = np.array([i for i, _ in pairs])
        group = [p for _, p in pairs]
        if len(group) < STACK_FROM or not stackable(group, method):
            continue
        first = group[0]
        for rows, answer in evaluate_in_parts(
                Designs.of(group), first.motion.axes, first.requirements.region,
                method if method is not None else str(first.method), wanted, workers):
            table.take(members[rows], answer)


def _column_values(problem: Problem, overrides: Mapping[str, Sequence[Any]],
                   metrics: Sequence[str], method: str | None, refused: str,
                   first_design: int, table: _Table, workers: int) -> bool:
    """Record in ``table`` the stacked metrics of designs varying only self-contained
    fields given as plain numbers, validated column by column
    (:func:`certify.overrides.checked_columns`) and evaluated as arrays without a
    problem object each; False when the designs must be read one by one.  Designs
    the reader refuses are left out (they are read one by one, and with
    ``refused="raise"`` the first of them raises here)."""
    wanted = [m for m in metrics if m in STACKED_METRICS]
    if not wanted or len(wanted) < len(metrics) or not stackable([problem], method):
        return False
    checked = checked_columns(overrides)
    if checked is None:
        return False
    values, accepted = checked
    if refused != "row" and not accepted.all():
        design(problem, overrides, int(np.flatnonzero(~accepted)[0]), refused, first_design)
    members = np.flatnonzero(accepted)
    if len(members) < STACK_FROM:
        return False
    arrays = Designs.of([problem]).with_columns({p: v[members] for p, v in values.items()})
    for rows, answer in evaluate_in_parts(
            arrays, problem.motion.axes, problem.requirements.region,
            method if method is not None else str(problem.method), wanted, workers):
        table.take(members[rows], answer)
    return True


#: Fewer designs than this are evaluated one by one (the stacked arrays cost more to set
#: up than they save).
STACK_FROM = 2


def available_cores() -> int:
    """How many cores this process may run on (its affinity where the system says)."""
    import os

    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def evaluate(problem: Problem, overrides: Mapping[str, Sequence[Any]],
             metrics: Sequence[str] = ("area",), method: str | None = None,
             refused: str = "raise", first_design: int = 0,
             workers: int | None = None) -> pd.DataFrame:
    """Evaluate ``metrics`` for every design of ``problem`` varied by ``overrides``.

    Parameters
    ----------
    problem : Problem
        The base design; every field not overridden comes from it.
    overrides : mapping of dotted path to sequence
        One value per design for each field varied (a vector field, such as
        ``"disturbance.force"``, takes one vector per design).  Empty: the base
        design alone, one row.
    metrics : sequence of str
        Names from :data:`METRICS`.
    method : str, optional
        A bound method for every design; default the problem's own.
    refused : {"raise", "row"}
        What a design refused as input gives: an error (default), or a row whose
        every metric is missing with status :data:`REFUSED` and a ``reason``
        column holding the message (empty for the designs evaluated), which a
        sweep keeps so that no design is dropped.
    first_design : int
        The number of the first design (the table's index and the messages count
        from it): a chunk of a larger sweep keeps the sweep's numbering.
    workers : int, optional
        How many threads evaluate the designs computed together, in parts of at
        least :data:`~certify.batch.fast.THREAD_FROM` designs; default: one per
        core this process may use.  A sweep's process workers take one each.

    Returns
    -------
    pandas.DataFrame
        One row per design: a column per override path (its values), then per
        metric a value column (nullable: NA where there is no number) and a
        ``<metric>_status`` column (a :class:`~certify.vocabulary.Status`
        value or ``"not_applicable"``).

    Raises
    ------
    ProblemError
        An unknown metric or method, sequences of different lengths, or a
        design's value refused (naming the design and the field); nothing is
        evaluated then.
    """
    import pandas as pd

    from certify.workspace import certified_set

    unknown = [m for m in metrics if m not in METRICS]
    if unknown:
        raise ProblemError(f"metrics: unknown {', '.join(map(repr, unknown))}; expected any "
                           f"of {', '.join(METRICS)}")
    if method is not None and method not in METHODS:
        raise ProblemError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    if refused not in ("raise", "row"):
        raise ProblemError(f"refused: expected 'raise' or 'row', got {refused!r}")
    if workers is None:
        workers = available_cores()
    elif isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise ProblemError(f"workers: expected a whole number ≥ 1, got {workers!r}")
    count = design_count(overrides)
    table = _Table.empty(metrics, count)
    by_columns = _column_values(problem, overrides, metrics, method, refused, first_design,
                                table, int(workers))
    designs: list[Problem | ProblemError | None]
    if by_columns:
        designs = [None] * count
    else:
        designs = list(design_problems(problem, overrides, refused, first_design))
        _stacked_values(designs, metrics, method, table, int(workers))  # type: ignore[arg-type]
    columns: dict[str, Any] = {path: list(values) for path, values in overrides.items()}
    reasons = [""] * count
    document = problem_document(problem) if by_columns else None
    every = np.all([table.known[m] for m in metrics], axis=0) if metrics else np.ones(count, bool)
    for i in np.flatnonzero(~every).tolist():
        this = designs[i]
        if this is None:
            this = design(problem, overrides, i, refused, first_design, document)
        if not isinstance(this, ProblemError):
            try:
                region = certified_set(this, method)
            except ProblemError as exc:     # a method that cannot bound this design
                if refused != "row":
                    raise
                this = exc
        if isinstance(this, ProblemError):
            reasons[i] = str(this)
            for m in metrics:
                table.put(i, m, Value(None, REFUSED))
            continue
        for m in metrics:
            if table.known[m][i]:
                continue
            try:
                table.put(i, m, METRICS[m](region))
            except NumericalError:
                # beyond double precision: nothing is claimed for this metric
                table.put(i, m, Value(None, Status.INCONCLUSIVE.value))
    columns.update(table.columns())
    if refused == "row":
        columns["reason"] = reasons
    return pd.DataFrame(columns, index=pd.RangeIndex(first_design, first_design + count,
                                                      name="design"))
