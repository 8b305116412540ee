"""``certificate.json``: a report's facts, machine-readable.

The document has ``schema_version`` :data:`certify.baseline.SCHEMA_VERSION`
and ``kind: "certify-certificate"``; its ``problem``, ``method`` and
``metrics`` keys are those of a baseline entry, so a certificate serves as a
baseline for ``certify check --baseline``.  Field by field in ``docs/reports.md``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from certify import jsonout
from certify.baseline import KIND_CERTIFICATE, SCHEMA_VERSION, problem_identity, result_word
from certify.check import ProblemCheck, RequirementResult
from certify.metrics import metrics_dict
from certify.problem import METHODS, Problem
from certify.queries import Answer
from certify.report.axis import TensionProfile
from certify.report.facts import NOT_IN_3D, DisturbanceLevel, MethodFacts, ReportFacts, SliceSeries
from certify.report.provenance import Provenance
from certify.report.settings import solver_settings
from certify.report.validation import Validation

#: Keys of an answer's dict that the certificate states once, not per answer.
_SHARED = ("problem", "problem_file", "assumptions", "method")


def _motion(problem: Problem) -> dict[str, Any]:
    """The motion's parameters; motions with z add their depth range (null: unbounded)."""
    motion = problem.motion
    out: dict[str, Any] = {"kind": motion.kind, "start": list(motion.start)}
    if 2 in motion.axes:
        out["depth_range"] = [_finite(v) for v in motion.depth_range]
    return out


def parameters(problem: Problem) -> dict[str, Any]:
    """The problem's parameters, as read from its file."""
    req = problem.requirements
    r, c = problem.robot, problem.controller
    return {
        "robot": {"mass": r.mass, "inertia": list(r.inertia),
                  "base_half_edge": r.base_half_edge,
                  "platform_half_edge": r.platform_half_edge, "gravity": r.gravity,
                  "base": [list(p) for p in r.cable_points[0]],
                  "platform": [list(p) for p in r.cable_points[1]],
                  "center_of_mass": list(r.center_of_mass)},
        "controller": {"lambda": list(c.surface_slope), "eta": list(c.reaching_rate)},
        "disturbance": {"force": list(problem.disturbance.force)},
        "motion": _motion(problem),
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


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _intervals(region: Any) -> list[list[float | None]]:
    """Certified intervals, an infinite end as null."""
    return [[_finite(lo), _finite(hi)] for lo, hi in region.intervals]


def profile_dict(profile: TensionProfile | None) -> dict[str, Any] | None:
    """The certified tension lower bound along the axis, JSON-ready."""
    if profile is None:
        return None
    return {"cells": [[float(lo), float(hi)] for lo, hi in
                      zip(profile.lower, profile.upper, strict=True)],
            "min_tension_N": [_finite(b) for b in profile.bound],
            "cable": list(profile.cable), "lowest_N": profile.minimum}


def series_dict(series: SliceSeries | None) -> list[dict[str, Any]] | None:
    """Slice areas at every depth of the area curves, JSON-ready."""
    if series is None:
        return None
    return [{"depth": float(z), "area": s.area, "status": s.status.value}
            for z, s in zip(series.depths, series.slices, strict=True)]


def _method_dict(m: MethodFacts) -> dict[str, Any]:
    out = {
        "method": m.name, "applicable": True, "summary": m.region.method.summary,
        "assumptions": list(m.region.assumptions), "status": m.region.status.value,
        "area": m.summary.area,
        "chebyshev": (answer_dict(m.chebyshev) if m.chebyshev is not None
                      else {"kind": "chebyshev", "defined": False, "reason": NOT_IN_3D}),
        "box": answer_dict(m.box), "metrics": metrics_dict(m.metrics),
        "requirements": requirements_list(m.check), "result": result_word(m.check.status),
    }
    dimension = m.region.problem.motion.dimension
    if dimension == 1:
        out.update(length=m.summary.area, intervals=_intervals(m.region),
                   tension_lower_bound_along_axis=profile_dict(m.profile))
    elif dimension == 3:
        out.update(slice_areas=series_dict(m.series))
    return out


def _points(a: np.ndarray | None, d: int = 2) -> list[list[float]] | None:
    return None if a is None else (np.asarray(a, dtype=float).reshape(-1, d) + 0.0).tolist()


def validation_dict(v: Validation) -> dict[str, Any]:
    """The simulation validation, JSON-ready."""
    if not v.available:
        return {"available": False, "reason": v.reason}
    if v.dimension != 2:
        return _other_validation_dict(v)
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


def _other_validation_dict(v: Validation) -> dict[str, Any]:
    """One-axis and x-y-z validation, JSON-ready."""
    d = v.dimension
    out: dict[str, Any] = {
        "available": True, "semantics": v.semantics, "policies": list(v.policies),
        "horizon_s": v.horizon, "simulated_points": v.n_points, "failed_points": v.n_failed}
    per_method = []
    for m in v.per_method:
        entry: dict[str, Any] = {
            "method": m.method, "simulated_points": m.n_points, "failed_points": m.n_failed,
            "lowest_tension_N": m.lowest_tension,
            "lowest_at": None if m.lowest_at is None else list(m.lowest_at)}
        if d == 1:
            length = v.interval.length if v.interval is not None else None
            entry.update(certified_length=m.certified_area,
                         certified_over_simulated_length=(
                             m.certified_area / length
                             if m.certified_area is not None and length else None))
        per_method.append(entry)
    out["per_method"] = per_method
    out["failed_set_points"] = _points(v.failed, d)
    if d == 1 and v.interval is not None:
        i = v.interval
        out["simulated_safe_interval"] = {
            "lower": i.lower, "upper": i.upper, "length": i.length,
            "lower_never_fails": i.lower_never_fails, "upper_never_fails": i.upper_never_fails,
            "start_fails": i.start_fails, "lower_cap": i.lower_cap, "upper_cap": i.upper_cap,
            "lower_fail": i.lower_fail, "upper_fail": i.upper_fail,
            "method": i.method, "assumption": i.assumption,
            "assumption_violated": list(i.violations),
            "failing_set_points_beyond": [float(x) for x in v.boundary_failures.reshape(-1)]}
    if d == 3:
        out["simulated_safe_boundaries"] = [
            {"depth": b.depth, "area": b.area, "vertices": _points(b.vertices),
             "rays_never_failing": b.never_fails, "method": b.method,
             "assumption": b.assumption,
             "failing_set_points_beyond": _points(b.failures_beyond)} for b in v.slices]
    return out


def _level_dict(lv: DisturbanceLevel) -> dict[str, Any]:
    out = {"scale": lv.scale, "force": list(lv.force), "area": lv.region.area,
           "status": lv.region.status.value, "file_level": lv.is_file_level}
    dimension = lv.region.problem.motion.dimension
    if dimension == 1:
        out.update(intervals=_intervals(lv.region), length=lv.region.length,
                   tension_lower_bound_along_axis=profile_dict(lv.profile))
    elif dimension == 3:
        out.update(slice_areas=series_dict(lv.series))
    return out


def certificate(facts: ReportFacts, prov: Provenance) -> dict[str, Any]:
    """The whole certificate of one report, JSON-ready."""
    problem, main = facts.problem, facts.main
    answers = {a.kind: answer_dict(a) for a in facts.answers}
    region = answers.pop("region")
    if facts.dimension == 3:
        answers = {"chebyshev": {"kind": "chebyshev", "defined": False, "reason": NOT_IN_3D},
                   "project": {"kind": "project", "defined": False, "reason": NOT_IN_3D},
                   **answers}
    doc = {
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
        "disturbance_levels": [_level_dict(lv) for lv in facts.levels],
        "validation": validation_dict(facts.validation),
    }
    if facts.window is not None:
        w = facts.window
        doc["axis_window"] = {"axis": w.name, "lower": w.lower, "upper": w.upper,
                              "unbounded_below": w.open_lower, "unbounded_above": w.open_upper}
    return doc


def dumps(document: dict[str, Any]) -> bytes:
    """The JSON text certify writes: indented, key order kept, newline-terminated, a
    non-finite number written as null (:mod:`certify.jsonout`)."""
    return (jsonout.dumps(document, indent=2, ensure_ascii=False) + "\n").encode()
