"""Solving an optimisation: cvxpy with Clarabel, statuses mapped to the vocabulary.

cvxpy is imported here, and only when a query solves something: start-up of
the commands that do not is not charged for it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from certify.vocabulary import Status

SOLVER = "CLARABEL"
#: What an answer found by this module says in its ``solver`` field.
SOLVED_WITH = f"{SOLVER} (cvxpy)"

#: cvxpy's solve statuses that count as a trustworthy optimum.  Everything
#: else, ``optimal_inaccurate`` included, is inconclusive.
CVXPY_OPTIMAL = frozenset({"optimal"})
CVXPY_INFEASIBLE = frozenset({"infeasible"})
CVXPY_UNBOUNDED = frozenset({"unbounded"})


def solve(problem: Any) -> str:
    """Solve a ``cvxpy.Problem`` with Clarabel; return cvxpy's status string
    (``"error"`` if the solver raised)."""
    try:
        problem.solve(solver=SOLVER)
    except Exception:  # whatever a solver raises (cvxpy's SolverError or not), nothing is claimed
        return "error"
    return str(problem.status)


#: The steps toward the inside tried by :func:`smallest_step`: 0, then 2^-50 … 1.
STEPS = (0.0, *(2.0 ** -k for k in range(50, -1, -1)))


def smallest_step(inside: Callable[[float], bool]) -> float | None:
    """The first t of :data:`STEPS` with ``inside(t)``, or None.

    An interior-point optimum may sit a rounding error outside the set;
    certifying is exact (:mod:`certify.tolerance`), so a solver's point or box
    is moved toward the inside by the smallest such step that makes it
    certified (within a factor two of the least needed).
    """
    for t in STEPS:
        if inside(t):
            return t
    return None


def status_of(raw: str) -> Status | None:
    """Map a cvxpy status to the vocabulary: None for an optimum (caller decides)."""
    if raw in CVXPY_OPTIMAL:
        return None
    if raw in CVXPY_INFEASIBLE:
        return Status.EMPTY
    if raw in CVXPY_UNBOUNDED:
        return Status.UNBOUNDED
    return Status.INCONCLUSIVE
