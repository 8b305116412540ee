"""A problem as the document it was read from, and variants of it by dotted path.

:func:`problem_document` is the inverse of :func:`certify.problem.problem_from_dict`
(same problem back, field for field), so a design varied by
``{"robot.mass": 15.0, "controller.eta": 0.2}`` is validated exactly as a
problem file is (:func:`with_overrides`): a bad value is refused with the field
it is in and what was expected, and nothing else about the problem changes.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from certify.errors import ProblemError
from certify.inputs import number, numbers_accepted, scalar_or_vector
from certify.problem import Problem, problem_from_dict, shallowest_depth


def _scalar_or_list(values: tuple[float, ...]) -> float | list[float]:
    return values[0] if len(set(values)) == 1 else list(values)


def problem_document(problem: Problem) -> dict[str, Any]:
    """The problem-file document (as :func:`tomllib.loads` returns it) of ``problem``."""
    r = problem.robot
    robot: dict[str, Any] = {"mass": r.mass, "inertia": list(r.inertia), "gravity": r.gravity}
    if r.base is not None and r.platform is not None:
        robot["base"] = [list(p) for p in r.base]
        robot["platform"] = [list(p) for p in r.platform]
    else:
        robot["base_half_edge"] = r.base_half_edge
        robot["platform_half_edge"] = r.platform_half_edge
    if any(r.center_of_mass):
        robot["center_of_mass"] = list(r.center_of_mass)
    motion: dict[str, Any] = {"kind": problem.motion.kind.value,
                              "start": list(problem.motion.start)}
    lo, hi = problem.motion.depth_range
    if 2 in problem.motion.axes and not (math.isinf(hi) and lo == shallowest_depth(problem.robot)):
        motion["depth_range"] = [lo, hi]
    limits, switching = problem.tension_limits, problem.switching
    cert: dict[str, Any] = {"method": str(problem.method), "min_tension": limits.minimum,
                            "switching": switching.kind.value}
    if limits.maximum is not None:
        cert["max_tension"] = limits.maximum
    if switching.layer_width is not None:
        cert["layer_width"] = switching.layer_width
    if switching.sample_time is not None:
        cert["sample_time"] = switching.sample_time
    rq = problem.requirements
    requirements: dict[str, Any] = {}
    if rq.region is not None:
        requirements["region"] = rq.region.as_dict()
    for key in ("min_tension", "disturbance_scale", "reaching_rate", "area"):
        if getattr(rq, key) is not None:
            requirements[key] = getattr(rq, key)
    return {
        "name": problem.name, "source": problem.source, "robot": robot,
        "controller": {"lambda": _scalar_or_list(problem.controller.surface_slope),
                       "eta": _scalar_or_list(problem.controller.reaching_rate)},
        "disturbance": {"force": list(problem.disturbance.force)},
        "motion": motion, "certify": cert, "requirements": requirements,
    }


def set_field(document: dict[str, Any], path: str, value: Any) -> None:
    """Set the dotted ``path`` ("robot.mass", "motion.start", ...) of a document,
    making the tables on the way (validation is :func:`problem_from_dict`'s).

    A path ending in ``[i]`` ("disturbance.force[0]", "controller.eta[2]") sets
    component i of a vector field, the others kept (a gain given once for every
    axis is first written out per axis)."""
    field, index = component(path)
    keys = field.split(".")
    if not field or any(not k for k in keys):
        raise ProblemError(f"override {path!r}: expected a dotted field path such as "
                           "'robot.mass' (or a component, 'disturbance.force[0]')")
    table = document
    for key in keys[:-1]:
        inner = table.setdefault(key, {})
        if not isinstance(inner, dict):
            raise ProblemError(f"override {path!r}: {key!r} is a value, not a table")
        table = inner
    if index is None:
        table[keys[-1]] = _plain(value)
        return
    current = table.get(keys[-1])
    if (field in _PER_AXIS and isinstance(current, int | float)
            and not isinstance(current, bool)):
        current = [current] * _PER_AXIS[field]     # one gain given for every axis
    if not isinstance(current, list):
        raise ProblemError(f"override {path!r}: {field} is not a vector, so it has no "
                           f"component {index}")
    if not index < len(current):
        raise ProblemError(f"override {path!r}: {field} has no component {index} "
                           f"(it has {len(current)}, from 0)")
    table[keys[-1]] = [*current[:index], _plain(value), *current[index + 1:]]


#: Fields a problem file may give as one number for every degree of freedom.
_PER_AXIS = {"controller.lambda": 6, "controller.eta": 6}
_COMPONENT = re.compile(r"^(?P<field>.*)\[(?P<index>\d+)\]$")


def component(path: str) -> tuple[str, int | None]:
    """("disturbance.force", 0) for "disturbance.force[0]"; (path, None) for a whole field."""
    match = _COMPONENT.match(path)
    if match is None:
        return path, None
    return match["field"], int(match["index"])


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as the floats and lists a TOML document holds."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def _own_tables(document: dict[str, Any], path: str) -> None:
    """Copy the tables on ``path``'s way into ``document`` (itself a copy), so that
    setting the field leaves the document it was copied from as it was.  The reader
    never writes to a document and :func:`set_field` replaces lists whole, so the
    rest is shared: a design costs a few dict copies, not a deep copy."""
    table = document
    for key in component(path)[0].split(".")[:-1]:
        inner = table.get(key)
        if not isinstance(inner, dict):
            return
        table[key] = dict(inner)
        table = table[key]


def with_overrides(problem: Problem, values: Mapping[str, Any], where: str | None = None,
                   document: dict[str, Any] | None = None) -> Problem:
    """``problem`` with the fields at the dotted paths of ``values`` replaced,
    validated as a problem file named ``where`` is (default: the problem's own).

    Parameters
    ----------
    document : dict, optional
        :func:`problem_document` of ``problem``, when the caller has it already.

    Raises
    ------
    ProblemError
        Naming ``where``, the field, what was expected and what was found.
    """
    where = where or problem.path
    quick = _replaced(problem, values, where)
    if quick is not None:
        return quick
    doc = dict(document if document is not None else problem_document(problem))
    for path, value in values.items():
        _own_tables(doc, path)
        set_field(doc, path, value)
    return problem_from_dict(doc, where, problem.sha256)


#: Fields the problem reader checks on their own: each value is checked by itself
#: (:func:`certify.inputs.number`, as the reader calls it) and enters no other
#: field's check, so a design varying only these is the problem with them replaced.
#: Field → (the problem's attribute, its field, whether positive, whether
#: nonnegative, the vector's length or None for a scalar).
_SELF_CONTAINED: dict[str, tuple[str, str, bool, bool, int | None]] = {
    "robot.mass": ("robot", "mass", True, False, None),
    "controller.lambda": ("controller", "surface_slope", True, False, 6),
    "controller.eta": ("controller", "reaching_rate", True, False, 6),
    "disturbance.force": ("disturbance", "force", False, True, 3),
}


class ScalarOverride(NamedTuple):
    """A path naming one number of a :data:`_SELF_CONTAINED` field: the field, the
    component (None: the whole field, a gain for every axis), the problem's part and
    attribute holding it, and the reader's check (positive, nonnegative, length)."""

    field: str
    index: int | None
    owner: str
    attribute: str
    positive: bool
    nonnegative: bool
    length: int | None

    @property
    def name(self) -> str:
        """The field as the reader names it in a message."""
        return self.field if self.index is None else f"{self.field}[{self.index}]"


def scalar_override(path: str) -> ScalarOverride | None:
    """The self-contained number ``path`` names, or None when it names anything else
    (another field, a whole vector, a component beyond the vector): those are the
    reader's to check."""
    field, index = component(path)
    spec = _SELF_CONTAINED.get(field)
    if spec is None:
        return None
    length = spec[4]
    if index is None and length is not None and field not in _PER_AXIS:
        return None
    if index is not None and (length is None or index >= length):
        return None
    return ScalarOverride(field, index, *spec)


def _replaced(problem: Problem, values: Mapping[str, Any], where: str) -> Problem | None:
    """``problem`` with ``values`` replaced, each checked as the reader checks it,
    when every path is a :func:`scalar_override` given as one number, no field is
    named twice, and every value is accepted; None otherwise: the document is
    re-read, so that the reader decides which of several refused values it names and
    in what words."""
    if not _apart(values):
        return None
    parts = {"robot": problem.robot, "controller": problem.controller,
             "disturbance": problem.disturbance}
    for path, raw in values.items():
        target = scalar_override(path)
        value = _plain(raw)
        if target is None or isinstance(value, list | dict):
            return None
        owner = parts[target.owner]
        try:
            if target.index is None:
                new: Any = (number(where, target.name, value, positive=target.positive)
                            if target.length is None else
                            scalar_or_vector(where, target.name, value, target.length,
                                             positive=target.positive))
            else:
                current = list(getattr(owner, target.attribute))
                current[target.index] = number(where, target.name, value,
                                               positive=target.positive,
                                               nonnegative=target.nonnegative)
                new = tuple(current)
        except ProblemError:
            return None
        parts[target.owner] = _with(owner, **{target.attribute: new})
    return _with(problem, path=where, **parts)


def _apart(paths: Mapping[str, Any]) -> bool:
    """Whether no field is named twice (a component and the whole vector, say),
    where the order in which they are written decides what the document says."""
    fields = [component(path)[0] for path in paths]
    return len(set(fields)) == len(fields)


def _with(value: Any, **changes: Any) -> Any:
    """A frozen dataclass with ``changes``: :func:`dataclasses.replace` without its
    ``__init__`` (the fields changed here are checked already and enter no
    ``__post_init__``), which a sweep's tens of thousands of designs notice."""
    out = copy.copy(value)
    for name, item in changes.items():
        object.__setattr__(out, name, item)
    return out


def checked_columns(overrides: Mapping[str, Sequence[Any]],
                    ) -> tuple[dict[str, np.ndarray], np.ndarray] | None:
    """The overrides as float columns, and which designs the reader accepts, when every
    path is a :func:`scalar_override` given one plain number
    per design: each value is checked as :func:`with_overrides` checks it, every
    design at once.  None otherwise (vectors, booleans, other fields: the designs
    are then read one by one).  A refused design's message is
    :func:`with_overrides`'s for it."""
    columns: dict[str, np.ndarray] = {}
    accepted: np.ndarray | None = None
    if not _apart(overrides):
        return None
    for path, values in overrides.items():
        target = scalar_override(path)
        if target is None:
            return None
        array = np.asarray(values)
        # a list mixing booleans and numbers converts to numbers: the reader refuses them
        if array.ndim != 1 or array.dtype.kind not in "iuf" or (
                not isinstance(values, np.ndarray)
                and any(isinstance(v, bool | np.bool_) for v in values)):
            return None
        x = array.astype(float)
        ok = numbers_accepted(target.name, x, positive=target.positive,
                              nonnegative=target.nonnegative)
        columns[path] = x
        accepted = ok if accepted is None else accepted & ok
    if accepted is None:
        return None
    return columns, accepted
