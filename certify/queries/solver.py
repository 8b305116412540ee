"""Solving an optimisation: cvxpy with Clarabel, statuses mapped to the vocabulary.

cvxpy is imported here, and only when a query solves something: start-up of
the commands that do not is not charged for it.
"""

from __future__ import annotations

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
    import cvxpy as cp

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
