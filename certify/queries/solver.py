"""Solving an optimisation: Clarabel, directly or through cvxpy, statuses mapped
to the vocabulary.

A query's hot path states its problem for Clarabel directly
(:func:`solve_conic`: prebuilt matrices, no modelling layer); the cvxpy
statement of the same problem is the reference the tests compare it with
(:func:`solve`).  Both are imported only when a query solves something: start-up
of the commands that do not is not charged for them.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from certify.vocabulary import Status

SOLVER = "CLARABEL"
#: What an answer found through cvxpy says in its ``solver`` field.
SOLVED_WITH = f"{SOLVER} (cvxpy)"
#: What an answer found by :func:`solve_conic` says in its ``solver`` field.
SOLVED_DIRECTLY = f"{SOLVER} (direct)"

#: Clarabel's gap and feasibility tolerances in :func:`solve_conic`.
DIRECT_TOLERANCE = 1e-10
#: Clarabel's statuses in cvxpy's words, so that one mapping (:func:`status_of`)
#: serves both; every status not listed (iteration or time limits, numerical
#: errors, insufficient progress) is passed on as is, and is inconclusive.
CLARABEL_AS_CVXPY = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate",
                     "PrimalInfeasible": "infeasible",
                     "AlmostPrimalInfeasible": "infeasible_inaccurate",
                     "DualInfeasible": "unbounded",
                     "AlmostDualInfeasible": "unbounded_inaccurate"}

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


def solve_conic(q: np.ndarray, G: np.ndarray, h: np.ndarray, exp_cones: int = 0,
                inaccurate: bool = False) -> tuple[str, np.ndarray | None]:
    """min qᵀx s.t. G x + s = h, s ∈ R₊^m × K_exp^k, with Clarabel's own API.

    The last 3k rows of (G, h) are the exponential cones, each
    K_exp = cl{(a, b, c) : b > 0, b e^{a/b} ≤ c}; the rows before them are
    inequalities G x ≤ h.  Returns cvxpy's status word for Clarabel's status
    (:data:`CLARABEL_AS_CVXPY`) and x, None unless the solve is ``"optimal"``
    (or, with ``inaccurate``, ``"optimal_inaccurate"``: for a caller that proves
    the point optimal itself) with a finite x.

    The solve asks for :data:`DIRECT_TOLERANCE` first (these problems are tiny,
    and a log-area optimum is flat, so its corners are only as accurate as the
    square root of the gap); when that does not end clean it is solved again at
    Clarabel's own tolerances (1e-8, cvxpy's too), and that status stands.
    """
    import clarabel
    from scipy import sparse

    m = len(h) - 3 * exp_cones
    cones = [clarabel.NonnegativeConeT(m), *(clarabel.ExponentialConeT()
                                             for _ in range(exp_cones))]
    n = len(q)
    P, A = sparse.csc_matrix((n, n)), sparse.csc_matrix(G)
    q, h = np.asarray(q, float), np.asarray(h, float)
    raw, x = "error", np.full(n, np.nan)
    for tolerance in (DIRECT_TOLERANCE, None):
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        if tolerance is not None:
            settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = tolerance
        try:
            sol = clarabel.DefaultSolver(P, q, A, h, cones, settings).solve()
        except Exception:  # whatever the solver raises, nothing is claimed
            return "error", None
        name = str(sol.status).rsplit(".", 1)[-1]
        raw = CLARABEL_AS_CVXPY.get(name, name)
        x = np.asarray(sol.x, dtype=float)
        if raw in ("optimal", "infeasible", "unbounded"):
            break
    usable = ("optimal", "optimal_inaccurate") if inaccurate else ("optimal",)
    if raw not in usable or not np.all(np.isfinite(x)):
        return ("optimal_non_finite" if raw == "optimal" else raw), None
    return raw, x


#: The steps toward the inside tried by :func:`smallest_step`: 0, then 2^-50 … 1.
STEPS = (0.0, *(2.0 ** -k for k in range(50, -1, -1)))


def smallest_step(inside: Callable[[float], bool]) -> float | None:
    """The first t of :data:`STEPS` with ``inside(t)``, or None.

    An interior-point optimum may sit a rounding error outside the set;
    certifying is exact (:mod:`certify.tolerance`), so a solver's point or box
    is moved toward the inside by the smallest such step that makes it
    certified (within a factor two of the least needed).  ``inside`` must be
    monotone (once inside, a longer step stays inside: a box shrunk about its
    centre, a point moved toward an interior point of a convex set) for steps
    below 1 (the full step may be degenerate: a box shrunk to its centre), so the
    first step is found by bisection, in about eight tests rather than up to 52.
    """
    if inside(STEPS[0]):
        return STEPS[0]
    lo, hi = 0, len(STEPS) - 2           # STEPS[lo] outside; STEPS[hi] = 1/2
    if not inside(STEPS[hi]):
        return STEPS[-1] if inside(STEPS[-1]) else None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if inside(STEPS[mid]):
            hi = mid
        else:
            lo = mid
    return STEPS[hi]


def status_of(raw: str) -> Status | None:
    """Map a cvxpy status to the vocabulary: None for an optimum (caller decides)."""
    if raw in CVXPY_OPTIMAL:
        return None
    if raw in CVXPY_INFEASIBLE:
        return Status.EMPTY
    if raw in CVXPY_UNBOUNDED:
        return Status.UNBOUNDED
    return Status.INCONCLUSIVE
