"""The result type every query returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from certify.problem import Problem
from certify.sets import CertifiedSet
from certify.vocabulary import Status
from certify.workspace import certified_set

#: What an answer found by exact evaluation says in its ``solver`` field.
EXACT = "none: exact evaluation"


@dataclass(frozen=True, kw_only=True, eq=False)
class Answer:
    """What a query answers, and how.

    Attributes
    ----------
    status : Status
        The closed vocabulary of :mod:`certify.vocabulary`.
    region : CertifiedSet
        The certified set the answer is about (method and problem included),
        of any kind: intervals, polygons, a slice, an x-y-z set.
    how : str
        What was computed and by which formulation.
    solver : str
        ``"CLARABEL (cvxpy)"`` or ``"none: exact evaluation"``.
    solver_status : str or None
        The raw solver statuses, when a solver was used.
    """

    kind: ClassVar[str] = "answer"
    status: Status
    region: CertifiedSet = field(repr=False)
    how: str
    solver: str = EXACT
    solver_status: str | None = None

    @property
    def method(self) -> str:
        return self.region.method.name

    @property
    def assumptions(self) -> tuple[str, ...]:
        return self.region.assumptions

    def payload(self) -> dict[str, Any]:
        """The kind-specific fields, JSON-ready."""
        return {}

    def to_dict(self) -> dict[str, Any]:
        """Everything the answer says, JSON-ready."""
        problem = self.region.problem
        return {
            "kind": self.kind,
            "status": self.status.value,
            "method": self.method,
            "problem": problem.name,
            "problem_file": problem.path,
            "assumptions": list(self.assumptions),
            "how": self.how,
            "solver": self.solver,
            "solver_status": self.solver_status,
            **self.payload(),
        }

    def check(self) -> bool:
        """Re-verify the answer by a computation independent of how it was found
        (a residual, a sample of points, a witness); False when it does not hold."""
        raise NotImplementedError

    def summary(self) -> str:
        """A short human-readable answer."""
        return f"{self.kind}: {self.status.value}"


def as_set(region: CertifiedSet | Problem) -> CertifiedSet:
    """A certified set; a problem is certified with its own method first."""
    return certified_set(region) if isinstance(region, Problem) else region


def no_interior(region: CertifiedSet) -> bool:
    """Whether the set has nothing a disc, box or point could be placed in: not
    certified, or of zero measure.  A set that reports no measure (x-y-z) and is
    certified holds a certified set-point, so it is not known to have none."""
    if region.status is not Status.CERTIFIED:
        return True
    measure = region.measure
    return measure is not None and not measure


def as_list(a: np.ndarray | None) -> list[Any] | None:
    """A numpy array as nested lists of floats, negative zeros cleaned."""
    return None if a is None else (np.asarray(a, dtype=float) + 0.0).tolist()


def finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None
