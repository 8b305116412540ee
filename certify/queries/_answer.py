"""The result type every query returns, and the cvxpy/Clarabel solve wrapper."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import cvxpy as cp
import numpy as np

from certify.region import CertifiedRegion
from certify.status import CVXPY_INFEASIBLE, CVXPY_OPTIMAL, CVXPY_UNBOUNDED, Status

SOLVER = "CLARABEL"


@dataclass(frozen=True, kw_only=True, eq=False)
class Answer:
    """What a query answers, and how.

    Attributes
    ----------
    status : Status
        The closed vocabulary of :mod:`certify.status`.
    region : CertifiedRegion
        The certified region the answer is about (method and problem included).
    how : str
        What was computed and by which formulation.
    solver : str
        ``"CLARABEL (cvxpy)"`` or ``"none: exact evaluation"``.
    solver_status : str or None
        The raw solver statuses, when a solver was used.
    """

    kind: ClassVar[str] = "answer"
    status: Status
    region: CertifiedRegion = field(repr=False)
    how: str
    solver: str = "none: exact evaluation"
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
        """Re-verify the answer independently of how it was computed."""
        return True

    def summary(self) -> str:
        """A short human-readable answer."""
        return f"{self.kind}: {self.status.value}"


def solve(problem: cp.Problem) -> str:
    """Solve with Clarabel; return cvxpy's status string (``"error"`` if it raised)."""
    try:
        problem.solve(solver=SOLVER)
    except cp.error.SolverError:
        return "error"
    return str(problem.status)


def status_of(raw: str) -> Status | None:
    """Map a cvxpy status to the vocabulary: None for an optimum (caller decides)."""
    if raw in CVXPY_OPTIMAL:
        return None
    if raw in CVXPY_INFEASIBLE:
        return Status.EMPTY
    if raw in CVXPY_UNBOUNDED:
        return Status.UNBOUNDED
    return Status.INCONCLUSIVE


def as_list(a: np.ndarray | None) -> list[Any] | None:
    """A numpy array as nested lists of floats, negative zeros cleaned."""
    return None if a is None else (np.asarray(a, dtype=float) + 0.0).tolist()
