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

from certify.queries import margin, max_disturbance, max_eta, region_summary
from certify.sets import CertifiedSet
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


def design_metrics(region: CertifiedSet) -> tuple[Metric, ...]:
    """The headline numbers of ``region``, in :data:`METRIC_NAMES` order."""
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
    dist = max_disturbance(region, task)
    eta = max_eta(region, task)
    tension = margin(region, task)
    return (
        area,
        Metric("disturbance_scale", dist.scale, dist.status.value),
        Metric("reaching_rate", eta.eta, eta.status.value),
        Metric("tension_margin", tension.min_tension, tension.status.value),
    )


def metrics_dict(metrics: tuple[Metric, ...]) -> dict[str, dict[str, Any]]:
    """``{name: metric.to_dict()}``, the form certificates store."""
    return {m.name: m.to_dict() for m in metrics}
