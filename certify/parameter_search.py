"""The largest, or smallest, value of one scalar parameter of a problem that keeps
every requirement of the problem certified.

For a problem P, a dotted problem-file path π naming one number (``robot.mass``,
``controller.eta``, ``disturbance.force[0]``, ``certify.min_tension``, ...) and
P(v) the problem with π = v, validated as a file is
(:func:`certify.overrides.with_overrides`), the queries answer

.. math::

    v^{+} = \\max\\,\\{v ∈ [v_{lo}, v_{hi}] : \\text{every requirement of } P(v)
    \\text{ holds}\\},
    \\qquad v^{-} = \\min\\,\\{\\ldots\\},

over the field's supported range [v_lo, v_hi] (:data:`certify.inputs.SUPPORTED`);
a value validation refuses holds nothing.  "Holds" is ``certify check``'s verdict
(:func:`certify.check.check_problem`, :func:`certify.check.overall_status`),
as :func:`certify.requirements.requirements_status` reaches it.

The search scans a grid of the range (logarithmic, :data:`PER_DECADE` values a
decade, when the range is positive; when it reaches zero, zero and
:data:`DECADES` decades of each sign it spans; the problem's own value
included), then bisects between the extreme passing grid value and its
neighbour, which fails, down to :data:`RELATIVE_RESOLUTION`.  Nothing assumes
that certification is monotone in the parameter: when the passing grid values
are not one run of neighbours, the answer says so (``monotone`` false) and
refines the extreme run.  The value reported was itself judged passing; a value
passing at the end of the supported range is reported as that end, a bound only
(nothing beyond it can be tested); when nothing passes, no value is reported.
A coefficient that is not finite (:class:`~certify.errors.NumericalError`)
anywhere in the search, or a requirement check cannot settle, makes the whole
answer inconclusive.

``max-eta`` and ``max-disturbance`` (:mod:`certify.queries.robustness`) are the
special cases that keep one task region certified while η, or the scale of the
force bound, varies.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from certify.errors import NumericalError, ProblemError
from certify.inputs import describe, supported_range
from certify.overrides import problem_document, with_overrides
from certify.problem import Problem
from certify.queries.answer import Answer
from certify.requirements import has_requirements, requirement_statuses, requirements_status
from certify.vocabulary import Status
from certify.workspace import certified_set

#: Grid values a decade of a positive range.
PER_DECADE = 8
#: Decades below the range's largest magnitude a range reaching zero is scanned over
#: (a force up to 1e7 N: from 1e-3 N; zero itself is a grid value).
DECADES = 10
#: Bisection stops when the bracket is this small relative to its larger end (or
#: to the smallest nonzero grid magnitude, for a bracket at zero).
RELATIVE_RESOLUTION = 1e-10
#: How far past a reported tight value certification must fail, relative (a few
#: times the resolution), for :meth:`ParameterAnswer.check`.
BEYOND = 10 * RELATIVE_RESOLUTION
#: Fields a problem file may give as one number for every axis (docs/problem-file.md):
#: the whole field is then one scalar parameter, every axis taking the value.
EVERY_AXIS = ("controller.lambda", "controller.eta")

_PATH = re.compile(r"^(?P<field>[A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)(?:\[(?P<index>\d+)\])?$")


# --------------------------------------------------------------------------- the parameter


@dataclass(frozen=True)
class Parameter:
    """One scalar of a problem file, as a search variable.

    Attributes
    ----------
    path : str
        As given: ``robot.mass``, ``disturbance.force[0]``.
    field : str
        The field without its index (``disturbance.force``): what the supported
        range is looked up by.
    own : float or None
        The problem's own value (None: a per-axis gain varied as one value).
    span : (float, float)
        The supported range searched over.
    """

    path: str
    field: str
    own: float | None
    span: tuple[float, float]


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def resolve_parameter(problem: Problem, path: str) -> Parameter:
    """The scalar parameter at ``path`` of ``problem``'s document, its own value and
    supported range.

    Raises
    ------
    ProblemError
        Naming the path: not a path, not a field of a problem file, a field the
        problem does not set, or not one number (a table, a text, a vector
        without a component index, a point).
    """
    where = f"{problem.path}: parameter {path!r}"
    match = _PATH.match(path)
    if match is None:
        raise ProblemError(f"{where}: expected a dotted problem-file field such as "
                           "'robot.mass', or a component of a vector such as "
                           "'disturbance.force[0]'")
    name, index = match["field"], match["index"]
    node: Any = problem_document(problem)
    for key in name.split("."):
        if not isinstance(node, dict) or key not in node:
            if supported_range(name) is not None:
                raise ProblemError(f"{where}: the problem does not set {name}, so it has no "
                                   "value to vary from; set it in the file first")
            raise ProblemError(f"{where}: {name} is not a numeric field of a problem file "
                               "(docs/problem-file.md lists them)")
        node = node[key]
    own: float | None
    if isinstance(node, dict):
        raise ProblemError(f"{where}: {name} is a table, not a number")
    if index is None:
        if isinstance(node, list) and name in EVERY_AXIS:
            own = None          # per-axis values, varied as one value on every axis
        elif isinstance(node, list):
            raise ProblemError(f"{where}: {name} is a vector of {len(node)}, not one number; "
                               f"name a component, e.g. '{name}[0]'")
        elif _is_number(node):
            own = float(node)
        else:
            raise ProblemError(f"{where}: {name} is not a number, got {describe(node)}")
    else:
        i = int(index)
        if _is_number(node) and name in EVERY_AXIS:
            own = float(node)   # one value given for every axis: component i has it
        elif not isinstance(node, list):
            raise ProblemError(f"{where}: {name} is not a vector, so it has no component {i}")
        elif not i < len(node):
            raise ProblemError(f"{where}: {name} has no component {i} (it has {len(node)}, "
                               "from 0)")
        elif _is_number(node[i]):
            own = float(node[i])
        else:
            raise ProblemError(f"{where}: {name}[{i}] is not one number, got "
                               f"{describe(node[i])}")
    span = supported_range(name)
    if span is None:
        raise ProblemError(f"{where}: {name} has no supported range to search over")
    return Parameter(path, name, own, span)


def _log_run(a: float, b: float) -> np.ndarray:
    """a to b (0 < a < b), both included, about PER_DECADE values a decade."""
    n = max(2, int(np.ceil(PER_DECADE * np.log10(b / a) - 1e-9)) + 1)
    return np.geomspace(a, b, n)


def parameter_grid(span: tuple[float, float], own: float | None = None) -> np.ndarray:
    """The values scanned over ``span``, sorted, ``own`` among them when it lies in it.

    A positive range: logarithmic, :data:`PER_DECADE` values a decade, both ends
    included.  A range reaching zero: zero, and on each side of it that the range
    spans a logarithmic run from 10^-DECADES of the largest magnitude to the end.
    """
    lo, hi = (float(v) for v in span)
    if lo > 0:
        values = _log_run(lo, hi)
    elif hi < 0:
        values = -_log_run(-hi, -lo)[::-1]
    else:
        floor = max(-lo, hi) * 10.0 ** -DECADES
        parts = [np.zeros(1)]
        if hi > floor:
            parts.append(_log_run(floor, hi))
        if -lo > floor:
            parts.append(-_log_run(floor, -lo))
        values = np.concatenate(parts)
    if own is not None and np.isfinite(own) and lo <= own <= hi:
        values = np.append(values, own)
    return np.unique(values)



# --------------------------------------------------------------------------- one value


@dataclass(frozen=True)
class Outcome:
    """One value judged: passes, fails (``failing`` names the requirements), refused
    by validation (``refusal``), or inconclusive (``reason``)."""

    status: Status
    failing: tuple[str, ...] = ()
    refusal: str | None = None
    reason: str | None = None

    @property
    def passes(self) -> bool:
        return self.status is Status.CERTIFIED


def judge(problem: Problem, parameter: Parameter, value: float, *, shortcuts: bool = True,
          every: bool = False, document: dict[str, Any] | None = None) -> Outcome:
    """Whether ``problem`` with ``parameter`` = ``value`` passes every requirement.

    ``every``: judge every requirement, to name all that fail (else stop at the
    first).  A value validation refuses, or the method cannot bound, does not pass;
    a coefficient that is not finite, or a requirement not settled, is inconclusive.
    """
    try:
        varied = with_overrides(problem, {parameter.path: float(value)}, document=document)
        if not every:
            status = requirements_status(varied, shortcuts=shortcuts)
            return Outcome(status)
        verdicts = list(requirement_statuses(varied, shortcuts=shortcuts))
    except ProblemError as exc:
        return Outcome(Status.NOT_CERTIFIED, refusal=str(exc))
    except NumericalError as exc:
        return Outcome(Status.INCONCLUSIVE, reason=str(exc))
    failing = tuple(name for name, s in verdicts if s is Status.NOT_CERTIFIED)
    if failing:
        return Outcome(Status.NOT_CERTIFIED, failing)
    if any(s is not Status.CERTIFIED for _, s in verdicts):
        return Outcome(Status.INCONCLUSIVE, reason="a requirement could not be settled")
    return Outcome(Status.CERTIFIED)


# --------------------------------------------------------------------------- the answer


@dataclass(frozen=True, kw_only=True, eq=False)
class ParameterAnswer(Answer):
    """The largest (``largest``) or smallest value of ``parameter`` keeping every
    requirement of the problem certified.

    Attributes
    ----------
    parameter : Parameter
    largest : bool
        max-parameter (True) or min-parameter.
    value : float or None
        The extreme value judged passing; None when nothing passes or inconclusive.
    at_range_end : bool
        ``value`` is the end of the supported range: a bound only.
    monotone : bool or None
        Whether the passing grid values form one run of neighbours.
    runs : tuple of (float, float)
        The first and last value of each run of passing grid values.
    bracket : (float, float) or None
        The refined bracket (passing end, failing end) when ``value`` is tight.
    limited_by : tuple of str
        The requirements failing at the bracket's failing end.
    refusal : str or None
        Why validation refused the failing end, when it did.
    grid : tuple of float
        The values scanned.
    evaluations : int
        Values judged.
    """

    parameter: Parameter
    largest: bool
    value: float | None
    at_range_end: bool = False
    monotone: bool | None = None
    runs: tuple[tuple[float, float], ...] = ()
    bracket: tuple[float, float] | None = None
    limited_by: tuple[str, ...] = ()
    refusal: str | None = None
    grid: tuple[float, ...] = field(default=(), repr=False)
    evaluations: int = 0

    @property
    def kind(self) -> str:  # type: ignore[override]
        return "max-parameter" if self.largest else "min-parameter"

    @property
    def sense(self) -> str:
        return "largest" if self.largest else "smallest"

    def payload(self) -> dict[str, Any]:
        return {"parameter": self.parameter.path, "value": self.value, "sense": self.sense,
                "own_value": self.parameter.own, "supported_range": list(self.parameter.span),
                "at_range_end": self.at_range_end, "monotone": self.monotone,
                "passing_runs": [list(r) for r in self.runs],
                "bracket": None if self.bracket is None else list(self.bracket),
                "limited_by": list(self.limited_by), "refusal": self.refusal,
                "evaluations": self.evaluations}

    def passes_at(self, value: float) -> bool:
        """Every requirement holds at ``value``, judged by the full searches
        ``certify check`` runs (no shortcut): independent of how the answer was found."""
        return judge(self.region.problem, self.parameter, value, shortcuts=False).passes

    def beyond(self) -> float:
        """A value just past ``value``, away from the passing side."""
        assert self.value is not None
        scale = max(abs(self.value), _floor(np.asarray(self.grid)))
        step = BEYOND * scale
        return self.value + step if self.largest else self.value - step

    def check(self) -> bool:
        if self.value is None:
            if self.status is Status.NOT_CERTIFIED:
                # a spread of the grid (and the own value): none of them passes
                grid = np.asarray(self.grid)
                sample = list(grid[:: max(1, len(grid) // 6)])
                if self.parameter.own is not None:
                    sample.append(self.parameter.own)
                return not any(self.passes_at(float(v)) for v in sample)
            return self.status is Status.INCONCLUSIVE
        if self.status is not Status.CERTIFIED or not self.passes_at(self.value):
            return False
        if self.at_range_end:
            return self.value == self.parameter.span[1 if self.largest else 0]
        return not self.passes_at(self.beyond())

    def summary(self) -> str:
        path = self.parameter.path
        if self.value is None:
            return f"{self.kind} {path}: {self.status.value}"
        lo, hi = self.parameter.span
        text = (f"{self.sense} {path} keeping every requirement certified: "
                f"{self.value:.10g}")
        if self.parameter.own is not None:
            text += f" (the problem's own: {self.parameter.own:.6g})"
        if self.at_range_end:
            text += (f"; the {'upper' if self.largest else 'lower'} end of its supported range "
                     f"[{lo:g}, {hi:g}]: a bound only, nothing beyond it can be tested")
        elif self.refusal is not None:
            text += "; just beyond it the problem is refused"
        elif self.limited_by:
            text += f"; just beyond it fails: {', '.join(self.limited_by)}"
        if self.monotone is False:
            runs = "; ".join(f"[{a:.6g}, {b:.6g}]" for a, b in self.runs)
            text += (f"; NOT monotone in {path}: the passing grid values form "
                     f"{len(self.runs)} separate runs ({runs})")
        return text


def _floor(grid: np.ndarray) -> float:
    """The smallest nonzero magnitude of the grid: the scale of a bracket at zero."""
    nonzero = np.abs(grid[grid != 0])
    return float(nonzero.min()) if len(nonzero) else 1.0


def _runs(grid: np.ndarray, ok: list[bool]) -> tuple[tuple[float, float], ...]:
    runs: list[tuple[float, float]] = []
    start = None
    for i, good in enumerate([*ok, False]):
        if good and start is None:
            start = i
        elif not good and start is not None:
            runs.append((float(grid[start]), float(grid[i - 1])))
            start = None
    return tuple(runs)


class _InconclusiveError(Exception):
    def __init__(self, value: float, reason: str) -> None:
        super().__init__(reason)
        self.value = value


def _search(problem: Problem, path: str, method: str | None, largest: bool) -> ParameterAnswer:
    kind = "max-parameter" if largest else "min-parameter"
    if method is not None:
        problem = problem.with_method(method)
    if not has_requirements(problem):
        raise ProblemError(f"{problem.path}: {kind} keeps every requirement of the problem "
                           "certified, and it sets none: add a [requirements] table "
                           "(docs/problem-file.md)")
    parameter = resolve_parameter(problem, path)
    grid = parameter_grid(parameter.span, parameter.own)
    floor = _floor(grid)
    document = problem_document(problem)
    seen: dict[float, Outcome] = {}

    def passes(value: float) -> bool:
        if value not in seen:
            seen[value] = judge(problem, parameter, value, document=document)
            if seen[value].status is Status.INCONCLUSIVE:
                raise _InconclusiveError(value, seen[value].reason or "")
        return seen[value].passes

    region = certified_set(problem)
    scan = (f"{path} on a grid of {len(grid)} values over its supported range "
            f"[{parameter.span[0]:g}, {parameter.span[1]:g}] ({PER_DECADE} a decade, "
            "logarithmic" + (", with zero" if grid[0] <= 0 <= grid[-1] else "")
            + ", the problem's own value included), each judged as certify check judges "
            "every requirement (containment at the task's vertices; disturbance_scale and "
            "reaching_rate tested at the threshold and just above it, their search only "
            "when that does not settle it)")
    try:
        if parameter.own is not None and parameter.own in grid:
            passes(parameter.own)            # the problem's own value first
        ok = [passes(float(v)) for v in grid]
        runs = _runs(grid, ok)
        if not runs:
            return ParameterAnswer(
                status=Status.NOT_CERTIFIED, region=region, parameter=parameter,
                largest=largest, value=None, monotone=None, grid=tuple(grid),
                evaluations=len(seen),
                how=f"{scan}: no value keeps every requirement certified")
        passing = [i for i, good in enumerate(ok) if good]
        i = passing[-1] if largest else passing[0]
        monotone = len(runs) == 1
        shape = ("the passing grid values form one run" if monotone else
                 f"the passing grid values form {len(runs)} separate runs: certification is "
                 f"not monotone in {path}, the {'largest' if largest else 'smallest'} run's "
                 "end refined")
        if i == (len(grid) - 1 if largest else 0):
            return ParameterAnswer(
                status=Status.CERTIFIED, region=region, parameter=parameter, largest=largest,
                value=float(grid[i]), at_range_end=True, monotone=monotone, runs=runs,
                grid=tuple(grid), evaluations=len(seen),
                how=f"{scan}; {shape}; it passes at the end of the supported range, reported "
                    "as that end: a bound only, nothing beyond it can be tested")
        good, bad = float(grid[i]), float(grid[i + 1 if largest else i - 1])
        # Bisection keeps a passing end and a failing one whatever lies between
        # (no monotonicity assumed); the reported value is the passing end.
        while abs(bad - good) > RELATIVE_RESOLUTION * max(abs(good), abs(bad), floor):
            mid = 0.5 * (good + bad)
            if mid in (good, bad):
                break                        # adjacent doubles
            if passes(mid):
                good = mid
            else:
                bad = mid
    except _InconclusiveError as exc:
        return ParameterAnswer(
            status=Status.INCONCLUSIVE, region=region, parameter=parameter, largest=largest,
            value=None, grid=tuple(grid), evaluations=len(seen),
            how=f"{scan}: inconclusive at {path} = {exc.value:.10g} ({exc}); nothing is "
                "claimed")
    # Which requirements stop it, for the designer (every one judged at the failing end).
    limit = judge(problem, parameter, bad, every=True, document=document)
    return ParameterAnswer(
        status=Status.CERTIFIED, region=region, parameter=parameter, largest=largest,
        value=good, monotone=monotone, runs=runs, bracket=(good, bad),
        limited_by=limit.failing, refusal=limit.refusal, grid=tuple(grid),
        evaluations=len(seen),
        how=f"{scan}; {shape}; then bisection between the {'largest' if largest else 'smallest'}"
            f" passing grid value and its failing neighbour to relative resolution "
            f"{RELATIVE_RESOLUTION:g} ({len(seen)} values judged)")


def max_parameter(problem: Problem, path: str, method: str | None = None) -> ParameterAnswer:
    """The largest value of the scalar at ``path`` keeping every requirement of
    ``problem`` certified.

    Parameters
    ----------
    problem : Problem
        With at least one requirement.
    path : str
        A dotted problem-file path naming one number: ``robot.mass``,
        ``controller.eta`` (every axis), ``controller.eta[1]``,
        ``disturbance.force[0]``, ``certify.min_tension``, ...
    method : str, optional
        The bound method (default: the problem's).

    Returns
    -------
    ParameterAnswer
        CERTIFIED with the value; NOT_CERTIFIED (no value) when no value of the
        grid passes; INCONCLUSIVE when a coefficient is not finite somewhere.

    Raises
    ------
    ProblemError
        When the path names no single number of the problem, or the problem has
        no requirement.
    """
    return _search(problem, path, method, largest=True)


def min_parameter(problem: Problem, path: str, method: str | None = None) -> ParameterAnswer:
    """The smallest value of the scalar at ``path`` keeping every requirement of
    ``problem`` certified (:func:`max_parameter`, mirrored)."""
    return _search(problem, path, method, largest=False)

