"""The four headline numbers of a certificate, the ones a design must not lose.

A design change that shrinks the safe workspace shows up as a drop in one of

- ``area``: the certified area (m²);
- ``disturbance_scale``: the largest disturbance scale s (force bound s·f̂)
  keeping ``requirements.region`` certified;
- ``reaching_rate``: the largest reaching rate η (every axis) keeping it certified;
- ``tension_margin``: the certified lower bound on every cable's tension over it (N).

The last three are judged over the problem's ``requirements.region`` and are
not applicable without one.  :mod:`certify.baseline` compares them between a
stored certificate and the current one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from certify.queries import (
    MarginAnswer,
    MaxDisturbanceAnswer,
    MaxEtaAnswer,
    margin,
    max_disturbance,
    max_eta,
    region_summary,
)
from certify.sets import CertifiedSet
from certify.shapes import TaskRegion
from certify.vocabulary import Status

#: Metric names, in the order they are reported.
METRIC_NAMES: tuple[str, ...] = ("area", "disturbance_scale", "reaching_rate", "tension_margin")
#: Human-readable labels and units.
METRIC_LABELS: dict[str, str] = {
    "area": "certified area",
    "disturbance_scale": "max disturbance scale",
    "reaching_rate": "max reaching rate",
    "tension_margin": "tension margin",
}
METRIC_UNITS: dict[str, str] = {
    "area": "m^2", "disturbance_scale": "", "reaching_rate": "m/s^2", "tension_margin": "N"}
#: Status of a metric the problem does not define (no ``requirements.region``).
NOT_APPLICABLE = "not_applicable"


@dataclass(frozen=True)
class Metric:
    """One headline number.

    Attributes
    ----------
    name : str
        One of :data:`METRIC_NAMES`.
    value : float or None
        The number, when there is one.
    status : str
        A :class:`~certify.vocabulary.Status` value, or ``"not_applicable"``.
        ``unbounded`` means larger than any finite requirement (``value`` None).
    """

    name: str
    value: float | None
    status: str
    #: The set's own measure unit, for ``area`` ("m": a one-axis set's length).
    measure_unit: str | None = None

    @property
    def label(self) -> str:
        if self.name == "area" and self.measure_unit == "m":
            return "certified length"
        return METRIC_LABELS[self.name]

    @property
    def unit(self) -> str:
        return self.measure_unit or METRIC_UNITS[self.name]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``{"value", "status", "unit"}``."""
        return {"value": self.value, "status": self.status, "unit": self.unit}


@dataclass(frozen=True, eq=False)
class TaskAnswers:
    """The three answers over a requirement region that the metrics, the check and a
    report all state: each a search or an optimisation, computed once for them all
    (:func:`task_answers`)."""

    disturbance: MaxDisturbanceAnswer
    reaching_rate: MaxEtaAnswer
    tension: MarginAnswer

    def of(self, region: CertifiedSet, task: TaskRegion) -> TaskAnswers:
        """These answers, checked to be about ``region`` and ``task``.

        Raises
        ------
        ValueError
            When they answer another set or another region.
        """
        for answer in (self.disturbance, self.reaching_rate, self.tension):
            if answer.region is not region or answer.task != task:
                raise ValueError("these task answers are about another set or requirement "
                                 "region")
        return self


def task_answers(region: CertifiedSet, task: TaskRegion) -> TaskAnswers:
    """:func:`~certify.queries.max_disturbance`, :func:`~certify.queries.max_eta` and
    :func:`~certify.queries.margin` of ``region`` over ``task``."""
    return TaskAnswers(max_disturbance(region, task), max_eta(region, task),
                       margin(region, task))


def design_metrics(region: CertifiedSet, known: TaskAnswers | None = None
                   ) -> tuple[Metric, ...]:
    """The headline numbers of ``region``, in :data:`METRIC_NAMES` order; ``known``
    holds its task answers when they were computed already."""
    summary = region_summary(region)
    unit = region.measure_unit if region.dimension == 1 else None
    if summary.status is Status.UNBOUNDED:
        area = Metric("area", None, "unbounded", unit)
    elif summary.area is None:
        area = Metric("area", None, NOT_APPLICABLE)   # x-y-z: slices have areas, not the set
    else:
        area = Metric("area", summary.area, summary.status.value, unit)
    task = region.problem.requirements.region
    if task is None:
        rest = tuple(Metric(name, None, NOT_APPLICABLE) for name in METRIC_NAMES[1:])
        return (area, *rest)
    answers = task_answers(region, task) if known is None else known.of(region, task)
    dist, eta, tension = answers.disturbance, answers.reaching_rate, answers.tension
    return (
        area,
        Metric("disturbance_scale", dist.scale, dist.status.value),
        Metric("reaching_rate", eta.eta, eta.status.value),
        Metric("tension_margin", tension.min_tension, tension.status.value),
    )


def metrics_dict(metrics: tuple[Metric, ...]) -> dict[str, dict[str, Any]]:
    """``{name: metric.to_dict()}``, the form certificates store."""
    return {m.name: m.to_dict() for m in metrics}
