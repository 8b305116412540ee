"""Baselines: stored headline numbers, and the comparison that fails a check when
a design change loses more than a stated tolerance of any of them.

A baseline file is JSON with a ``schema_version``.  ``certify baseline`` writes
one (``kind: "certify-baseline"``, one entry per problem under
``certificates``); a report's ``certificate.json`` (``kind:
"certify-certificate"``) and the output of ``certify check --json``
(``kind: "certify-check"``, entries under ``problems``) are read the same way.
Each entry holds ``problem`` (``name``, ``file``, ``sha256``), ``method`` and
``metrics`` (:mod:`certify.metrics`).

A metric *regresses* when the current value falls below the baseline by more
than ``tolerance`` × |baseline| (plus a numerical-noise floor of
:data:`NOISE` relative); rises never fail.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path, PurePath
from typing import Any

from certify.errors import CertifyError
from certify.inputs import read_bytes
from certify.metrics import METRIC_NAMES, NOT_APPLICABLE, Metric, metrics_dict
from certify.problem import Problem
from certify.vocabulary import Status

#: The version of every JSON document certify writes (certificate, baseline, check).
SCHEMA_VERSION = 1
KIND_CERTIFICATE = "certify-certificate"
KIND_BASELINE = "certify-baseline"
KIND_CHECK = "certify-check"
#: Where each kind keeps its entries (None: the document is the one entry).
_ENTRIES = {KIND_CERTIFICATE: None, KIND_BASELINE: "certificates", KIND_CHECK: "problems"}
#: Relative differences below this are numerical noise, never a regression.
NOISE = 1e-9


class BaselineError(CertifyError, ValueError):
    """A baseline file is missing, unreadable or not a certify JSON document."""


@dataclass(frozen=True)
class BaselineEntry:
    """What a baseline stores about one problem."""

    file: str
    name: str
    sha256: str
    method: str
    metrics: tuple[Metric, ...]

    def metric(self, name: str) -> Metric:
        return next(m for m in self.metrics if m.name == name)


@dataclass(frozen=True)
class Baseline:
    """A loaded baseline file."""

    path: str
    entries: tuple[BaselineEntry, ...]

    def find(self, problem: Problem) -> BaselineEntry | None:
        """The entry for ``problem``: same file path, else the one entry with its name."""
        key = _path_key(problem.path)
        for entry in self.entries:
            if _path_key(entry.file) == key:
                return entry
        named = [e for e in self.entries if e.name == problem.name]
        return named[0] if len(named) == 1 else None


@dataclass(frozen=True)
class Comparison:
    """One metric of one problem, baseline against current.

    Attributes
    ----------
    status : Status
        CERTIFIED (no regression), NOT_CERTIFIED (dropped by more than the
        tolerance, or no longer available) or INCONCLUSIVE (the current value
        could not be computed).
    change : float or None
        current − baseline, when both are numbers.
    relative_change : float or None
        change / |baseline|, when both are numbers and the baseline is not 0.
    """

    metric: str
    baseline: Metric
    current: Metric
    tolerance: float
    status: Status
    change: float | None
    relative_change: float | None
    message: str

    @property
    def regressed(self) -> bool:
        return self.status is Status.NOT_CERTIFIED

    def to_dict(self) -> dict[str, Any]:
        return {
            "metric": self.metric, "unit": self.current.unit,
            "baseline": self.baseline.value, "baseline_status": self.baseline.status,
            "current": self.current.value, "current_status": self.current.status,
            "change": self.change, "relative_change": self.relative_change,
            "tolerance": self.tolerance, "status": self.status.value,
            "result": result_word(self.status), "message": self.message,
        }


def result_word(status: Status) -> str:
    """``pass``, ``fail`` or ``inconclusive``: the verdict words of every check output."""
    if status is Status.CERTIFIED:
        return "pass"
    if status is Status.INCONCLUSIVE:
        return "inconclusive"
    return "fail"


def _path_key(path: str) -> str:
    return PurePath(os.path.normpath(path)).as_posix()


def _value_text(metric: Metric) -> str:
    if metric.value is not None:
        unit = f" {metric.unit}" if metric.unit else ""
        return f"{metric.value:.6g}{unit}"
    return metric.status.replace("_", " ")


def compare_metric(base: Metric, current: Metric, tolerance: float) -> Comparison:
    """Judge one metric: fails when it drops by more than ``tolerance`` relative."""
    label = current.label
    tol_text = f"{tolerance:.6g} ({100 * tolerance:.4g}%)"

    def result(status: Status, message: str, change: float | None = None,
               rel: float | None = None) -> Comparison:
        return Comparison(current.name, base, current, tolerance, status, change, rel, message)

    if base.value is None and base.status != "unbounded":
        if current.status == Status.INCONCLUSIVE:
            return result(Status.INCONCLUSIVE, f"{label}: inconclusive now")
        return result(Status.CERTIFIED, f"{label}: no baseline value ({_value_text(base)}), "
                                        f"now {_value_text(current)}")
    if current.status == Status.INCONCLUSIVE:
        return result(Status.INCONCLUSIVE,
                      f"{label}: inconclusive now (baseline {_value_text(base)})")
    if base.status == "unbounded":
        if current.status == "unbounded":
            return result(Status.CERTIFIED, f"{label}: unbounded, as in the baseline")
        return result(Status.NOT_CERTIFIED,
                      f"{label} dropped from unbounded to {_value_text(current)}")
    assert base.value is not None
    if current.status == "unbounded":
        return result(Status.CERTIFIED, f"{label}: {_value_text(base)} -> unbounded")
    if current.value is None:
        return result(Status.NOT_CERTIFIED,
                      f"{label} is no longer available ({_value_text(current)}); "
                      f"baseline {_value_text(base)}")
    change = current.value - base.value
    rel = change / abs(base.value) if base.value != 0 else None
    drop = -change
    allowed = (tolerance + NOISE) * abs(base.value) + 1e-15
    unit = f" {current.unit}" if current.unit else ""
    moved = f"{_value_text(base)} -> {_value_text(current)}"
    pct = f" ({100 * rel:+.4g}%)" if rel is not None else ""
    if drop > allowed:
        by = f"{drop:.6g}{unit}" + (f" ({-100 * rel:.4g}%)" if rel is not None else "")
        return result(Status.NOT_CERTIFIED,
                      f"{label} dropped by {by}, more than the tolerance {tol_text}: {moved}",
                      change, rel)
    return result(Status.CERTIFIED, f"{label}: {moved}{pct}, within tolerance {tol_text}",
                  change, rel)


def compare(entry: BaselineEntry, current: Sequence[Metric],
            tolerance: float) -> tuple[Comparison, ...]:
    """Every metric of ``current`` against ``entry``, in :data:`METRIC_NAMES` order."""
    now = {m.name: m for m in current}
    return tuple(compare_metric(entry.metric(name), now[name], tolerance)
                 for name in METRIC_NAMES)


# --------------------------------------------------------------------------- documents

def problem_identity(problem: Problem) -> dict[str, str]:
    """``{"name", "file", "sha256"}``: how an entry names its problem."""
    return {"name": problem.name, "file": _path_key(problem.path), "sha256": problem.sha256}


def entry_dict(problem: Problem, method: str, metrics: Sequence[Metric]) -> dict[str, Any]:
    """One baseline entry, JSON-ready."""
    return {"problem": problem_identity(problem), "method": method,
            "metrics": metrics_dict(tuple(metrics))}


def baseline_document(entries: Sequence[dict[str, Any]], generator: str) -> dict[str, Any]:
    """A ``certify baseline`` file of the given :func:`entry_dict` entries.

    It holds no date, so that regenerating an unchanged baseline changes nothing.
    """
    return {"schema_version": SCHEMA_VERSION, "kind": KIND_BASELINE, "generator": generator,
            "certificates": list(entries)}


# --------------------------------------------------------------------------- loading

def _fail(where: str, field: str, expected: str, found: Any) -> BaselineError:
    shown = repr(found) if not isinstance(found, (dict, list)) else type(found).__name__
    return BaselineError(f"{where}: {field} must be {expected}, got {shown}")


def _field(where: str, data: Any, field: str, key: str) -> Any:
    if not isinstance(data, dict):
        raise _fail(where, field or "the document", "a JSON object", data)
    if key not in data:
        name = f"{field}.{key}" if field else key
        raise BaselineError(f"{where}: {name} is missing")
    return data[key]


def _string(where: str, data: Any, field: str, key: str) -> str:
    value = _field(where, data, field, key)
    if not isinstance(value, str):
        raise _fail(where, f"{field}.{key}", "a string", value)
    return value


def _metric(where: str, data: Any, field: str, name: str) -> Metric:
    raw = _field(where, data, field, name)
    here = f"{field}.{name}"
    value = _field(where, raw, here, "value")
    status = _field(where, raw, here, "status")
    if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                              or not math.isfinite(value)):
        raise _fail(where, f"{here}.value", "a finite number or null", value)
    allowed = {s.value for s in Status} | {NOT_APPLICABLE}
    if status not in allowed:
        raise _fail(where, f"{here}.status", "one of " + ", ".join(sorted(allowed)), status)
    return Metric(name, None if value is None else float(value), status)


def _entry(where: str, data: Any, field: str) -> BaselineEntry:
    prob = _field(where, data, field, "problem")
    here = f"{field}.problem" if field else "problem"
    method = _string(where, data, field, "method")
    metrics = _field(where, data, field, "metrics")
    mfield = f"{field}.metrics" if field else "metrics"
    return BaselineEntry(
        file=_string(where, prob, here, "file"), name=_string(where, prob, here, "name"),
        sha256=_string(where, prob, here, "sha256"), method=method,
        metrics=tuple(_metric(where, metrics, mfield, n) for n in METRIC_NAMES))


def parse_baseline(data: Any, where: str) -> Baseline:
    """Validate a parsed JSON document into a :class:`Baseline`."""
    if not isinstance(data, dict):
        raise _fail(where, "the document", "a JSON object", data)
    if "schema_version" not in data:
        raise BaselineError(f"{where}: schema_version is missing; expected a certify "
                            "certificate.json, baseline or check --json file")
    version = data["schema_version"]
    if version != SCHEMA_VERSION or isinstance(version, bool):
        raise _fail(where, "schema_version", str(SCHEMA_VERSION), version)
    kind = _field(where, data, "", "kind")
    if kind not in _ENTRIES:
        raise _fail(where, "kind", "one of " + ", ".join(_ENTRIES), kind)
    key = _ENTRIES[kind]
    if key is None:
        return Baseline(where, (_entry(where, data, ""),))
    items = _field(where, data, "", key)
    if not isinstance(items, list):
        raise _fail(where, key, "a list", items)
    return Baseline(where, tuple(_entry(where, item, f"{key}[{i}]")
                                 for i, item in enumerate(items)))


def load_baseline(path: str | Path) -> Baseline:
    """Read and validate the baseline file at ``path``.

    Raises
    ------
    BaselineError
        If the file is missing, unreadable, not JSON, or not a certify document.
    """
    where = str(path)
    raw = read_bytes(path, BaselineError, "a baseline JSON file")
    try:
        data = json.loads(raw.decode("utf-8-sig"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise BaselineError(f"{where}: is not valid JSON ({exc})") from None
    except RecursionError:
        raise BaselineError(f"{where}: nests arrays or objects too deeply to be a "
                            "baseline") from None
    return parse_baseline(data, where)
