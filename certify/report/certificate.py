"""``certificate.json``: a report's facts, machine-readable.

The document has ``schema_version`` :data:`certify.baseline.SCHEMA_VERSION`
and ``kind: "certify-certificate"``; its ``problem``, ``method`` and
``metrics`` keys are those of a baseline entry, so a certificate serves as a
baseline for ``certify check --baseline``.  Field by field in ``docs/reports.md``.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from certify.baseline import KIND_CERTIFICATE, SCHEMA_VERSION, problem_identity, result_word
from certify.check import ProblemCheck, RequirementResult
from certify.metrics import metrics_dict
from certify.polytope import FEASIBILITY_TOL
from certify.problem import METHODS, Problem
from certify.queries import Answer
from certify.queries._answer import SOLVER
from certify.queries.robustness import CEILING, RELATIVE_RESOLUTION
from certify.region import CONVEXITY_TOL
from certify.report.facts import MethodFacts, ReportFacts
from certify.report.provenance import Provenance
from certify.report.validation import Validation

#: Keys of an answer's dict that the certificate states once, not per answer.
_SHARED = ("problem", "problem_file", "assumptions", "method")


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


def parameters(problem: Problem) -> dict[str, Any]:
    """The problem's parameters, as read from its file."""
    req = problem.requirements
    r, c = problem.robot, problem.controller
    return {
        "robot": {"mass": r.mass, "inertia": list(r.inertia),
                  "base_half_edge": r.base_half_edge,
                  "platform_half_edge": r.platform_half_edge, "gravity": r.gravity},
        "controller": {"lambda": list(c.surface_slope), "eta": list(c.reaching_rate)},
        "disturbance": {"force": list(problem.disturbance.force)},
        "motion": {"kind": problem.motion.kind, "start": list(problem.motion.start)},
        "certify": {"method": problem.method,
                    "min_tension": problem.tension_limits.minimum,
                    "max_tension": problem.tension_limits.maximum,
                    "switching": problem.switching.kind,
                    "layer_width": problem.switching.layer_width,
                    "sample_time": problem.switching.sample_time},
        "requirements": {
            "region": None if req.region is None else req.region.as_dict(),
            "min_tension": req.min_tension, "disturbance_scale": req.disturbance_scale,
            "reaching_rate": req.reaching_rate, "area": req.area,
        },
    }


def requirement_dict(r: RequirementResult) -> dict[str, Any]:
    """One requirement's verdict, JSON-ready."""
    return {"name": r.name, "required": r.required, "certified": r.certified,
            "margin": r.margin, "unit": r.unit, "detail": r.detail,
            "status": r.status.value, "result": result_word(r.status)}


def requirements_list(check: ProblemCheck) -> list[dict[str, Any]]:
    return [requirement_dict(r) for r in check.results]


def answer_dict(answer: Answer) -> dict[str, Any]:
    """An answer's dict without the fields the certificate states once."""
    return {k: v for k, v in answer.to_dict().items() if k not in _SHARED}


def _method_dict(m: MethodFacts) -> dict[str, Any]:
    return {
        "method": m.name, "applicable": True, "summary": m.region.method.summary,
        "assumptions": list(m.region.assumptions), "status": m.region.status.value,
        "area": m.summary.area, "chebyshev": answer_dict(m.chebyshev),
        "box": answer_dict(m.box), "metrics": metrics_dict(m.metrics),
        "requirements": requirements_list(m.check), "result": result_word(m.check.status),
    }


def _points(a: np.ndarray | None) -> list[list[float]] | None:
    return None if a is None else (np.asarray(a, dtype=float).reshape(-1, 2) + 0.0).tolist()


def validation_dict(v: Validation) -> dict[str, Any]:
    """The simulation validation, JSON-ready."""
    if not v.available:
        return {"available": False, "reason": v.reason}
    return {
        "available": True, "semantics": v.semantics, "policies": list(v.policies),
        "horizon_s": v.horizon, "simulated_points": v.n_points, "failed_points": v.n_failed,
        "per_method": [
            {"method": m.method, "simulated_points": m.n_points, "failed_points": m.n_failed,
             "lowest_tension_N": m.lowest_tension,
             "lowest_at": None if m.lowest_at is None else list(m.lowest_at),
             "certified_area": m.certified_area,
             "certified_over_simulated_area": (m.certified_area / v.simulated_area
                                               if v.simulated_area else None)}
            for m in v.per_method],
        "failed_set_points": _points(v.failed),
        "simulated_safe_boundary": {
            "area": v.simulated_area, "vertices": _points(v.boundary),
            "method": v.boundary_method, "assumption": v.boundary_assumption,
            "failing_set_points_beyond": _points(v.boundary_failures)},
    }


def certificate(facts: ReportFacts, prov: Provenance) -> dict[str, Any]:
    """The whole certificate of one report, JSON-ready."""
    problem, main = facts.problem, facts.main
    answers = {a.kind: answer_dict(a) for a in facts.answers}
    region = answers.pop("region")
    return {
        "schema_version": SCHEMA_VERSION,
        "kind": KIND_CERTIFICATE,
        "generator": prov.generator,
        "date": prov.date,
        "versions": dict(prov.versions),
        "problem": {**problem_identity(problem), "source": problem.source},
        "parameters": parameters(problem),
        "method": main.name,
        "method_summary": main.region.method.summary,
        "assumptions": list(main.region.assumptions),
        "solver": solver_settings(),
        "result": result_word(main.check.status),
        "metrics": metrics_dict(main.metrics),
        "region": region,
        "queries": answers,
        "requirements": requirements_list(main.check),
        "methods": sorted([*(_method_dict(m) for m in facts.methods),
                           *({"method": name, "applicable": False, "reason": reason}
                             for name, reason in facts.inapplicable)],
                          key=lambda d: METHODS.index(d["method"])),
        "disturbance_levels": [
            {"scale": lv.scale, "force": list(lv.force), "area": lv.region.area,
             "status": lv.region.status.value, "file_level": lv.is_file_level}
            for lv in facts.levels],
        "validation": validation_dict(facts.validation),
    }


def dumps(document: dict[str, Any]) -> bytes:
    """The JSON text certify writes: indented, key order kept, no NaN, newline-terminated."""
    return (json.dumps(document, indent=2, ensure_ascii=False, allow_nan=False) + "\n").encode()
