"""The solver and every tolerance a report's numbers depend on (stated in the
provenance section of the text reports and under ``solver`` in ``certificate.json``)."""

from __future__ import annotations

from typing import Any

from certify.polytope import FEASIBILITY_TOL
from certify.queries.robustness import CEILING, RELATIVE_RESOLUTION
from certify.queries.solver import SOLVER
from certify.sets.planar import CONVEXITY_TOL


def solver_settings() -> dict[str, Any]:
    """The solver and every tolerance the numbers depend on."""
    try:
        import clarabel

        s = clarabel.DefaultSettings()
        clarabel_tol = {"tol_gap_abs": s.tol_gap_abs, "tol_gap_rel": s.tol_gap_rel,
                        "tol_feas": s.tol_feas, "max_iter": s.max_iter}
    except (ImportError, AttributeError):  # pragma: no cover - clarabel is a dependency
        clarabel_tol = {}
    return {
        "name": f"{SOLVER} (cvxpy)",
        "solver_defaults": clarabel_tol,
        "feasibility_tolerance_m": FEASIBILITY_TOL,
        "bisection_relative_resolution": RELATIVE_RESOLUTION,
        "bisection_ceiling": CEILING,
        "convexity_tolerance": CONVEXITY_TOL,
        "accepted_solver_status": "optimal (anything else is inconclusive)",
    }
