"""The solver and every tolerance a report's numbers depend on (stated in the
provenance section of the text reports and under ``solver`` in ``certificate.json``)."""

from __future__ import annotations

from typing import Any

from certify.polytope import FEASIBILITY_TOL
from certify.queries.robustness import CEILING, RELATIVE_RESOLUTION
from certify.queries.solver import DIRECT_TOLERANCE, SOLVER
from certify.sets.planar import CONVEXITY_TOL


def solver_settings() -> dict[str, Any]:
    """The solver and every tolerance the numbers depend on."""
    try:
        import clarabel

        s = clarabel.DefaultSettings()
        clarabel_tol = {"tol_gap_abs": DIRECT_TOLERANCE, "tol_gap_rel": DIRECT_TOLERANCE,
                        "tol_feas": DIRECT_TOLERANCE, "max_iter": s.max_iter,
                        "tolerance_if_not_clean": s.tol_gap_abs}
    except (ImportError, AttributeError):  # pragma: no cover - clarabel is a dependency
        clarabel_tol = {}
    return {
        "name": f"{SOLVER} (direct) for the largest box; exact planar geometry for the "
                "Chebyshev centre and the nearest point",
        "solver_defaults": clarabel_tol,
        "feasibility_tolerance_m": FEASIBILITY_TOL,
        "bisection_relative_resolution": RELATIVE_RESOLUTION,
        "bisection_ceiling": CEILING,
        "convexity_tolerance": CONVEXITY_TOL,
        "accepted_solver_status": "optimal (anything else is inconclusive)",
    }
