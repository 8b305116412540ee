"""Render a report's facts through the one template, as Markdown and as HTML.

Jinja2 runs with autoescape for HTML (and a Markdown-escaping ``finalize`` for
Markdown), ``StrictUndefined`` so a missing context key is an error, and the
dialect's blocks (:mod:`certify.report.dialects`) do the formatting.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from certify.baseline import result_word
from certify.metrics import METRIC_NAMES
from certify.problem import METHODS
from certify.report.dialects import Html, Markdown, MdSafe
from certify.report.facts import ReportFacts
from certify.report.markup import md_escape, number, text
from certify.report.provenance import Provenance
from certify.report.template import REPORT_TEMPLATE

_VERDICT_SENTENCE = {
    "pass": "every requirement of the problem file is certified.",
    "fail": "at least one requirement of the problem file is not certified.",
    "inconclusive": "a solver could not settle at least one requirement; nothing is claimed "
                    "for it.",
}


def _point(p: Any) -> str:
    return f"({number(float(p[0]), 4)}, {number(float(p[1]), 4)})"


def _vector(values: Any, unit: str = "") -> str:
    vals = [float(v) for v in values]
    shown = number(vals[0]) if len(set(vals)) == 1 and len(vals) > 1 else \
        "[" + ", ".join(number(v) for v in vals) + "]"
    if len(set(vals)) == 1 and len(vals) > 1:
        shown += f" (every axis, {len(vals)} values)"
    return shown + (f" {unit}" if unit else "")


def _parameters(facts: ReportFacts) -> list[tuple[Any, ...]]:
    p = facts.problem
    r, c, req = p.robot, p.controller, p.requirements
    rows: list[tuple[Any, ...]] = [
        ("name", p.name, ""), ("source", p.source or "-", ""),
        ("robot.mass", r.mass, "kg"), ("robot.inertia", _vector(r.inertia), "kg m²"),
        ("robot.base_half_edge (a)", r.base_half_edge, "m"),
        ("robot.platform_half_edge (b)", r.platform_half_edge, "m"),
        ("robot.gravity", r.gravity, "m/s²"),
        ("controller.lambda", _vector(c.surface_slope), "1/s"),
        ("controller.eta", _vector(c.reaching_rate), "m/s²"),
        ("disturbance.force", _vector(p.disturbance.force), "N"),
        ("motion.kind", p.motion.kind, ""), ("motion.start", _vector(p.motion.start), "m"),
        ("certify.method", p.method, ""),
        ("certify.min_tension", p.tension_limits.minimum, "N"),
        ("certify.max_tension", "-" if p.tension_limits.maximum is None
         else p.tension_limits.maximum, "N"),
        ("certify.switching", p.switching.describe(), ""),
        ("requirements.region", req.region.describe() if req.region else "-", "m"),
    ]
    for key, unit in (("min_tension", "N"), ("disturbance_scale", ""),
                      ("reaching_rate", "m/s²"), ("area", "m²")):
        value = getattr(req, key)
        rows.append((f"requirements.{key}", "-" if value is None else value, unit))
    return rows


def _answer_rows(facts: ReportFacts) -> list[tuple[Any, ...]]:
    return [(a.kind, a.status.value, a.summary(), a.how) for a in facts.answers]


def _requirement_rows(facts: ReportFacts) -> list[tuple[Any, ...]]:
    return [(r.name, r.required, r.certified, r.margin, r.unit, result_word(r.status).upper(),
             r.detail) for r in facts.main.check.results]


def _metric_text(m: Any) -> Any:
    return m.value if m.value is not None else m.status.replace("_", " ")


def finish_method_rows(header: list[str], rows: list[tuple[Any, ...]],
                       facts: ReportFacts) -> tuple[list[str], list[tuple[Any, ...]]]:
    """Add the methods that do not apply, and order the rows as METHODS."""
    for name, reason in facts.inapplicable:
        rows.append((name, f"not applicable: {reason}", *("-" * (len(header) - 2))))
    order = {name: i for i, name in enumerate(METHODS)}
    rows.sort(key=lambda row: order.get(str(row[0]).split()[0], len(order)))
    return header, rows


def _method_rows(facts: ReportFacts) -> tuple[list[str], list[tuple[Any, ...]]]:
    header = ["method", "area (m²)", "area / report method's", "Chebyshev radius (m)",
              "largest box area (m²)", "max disturbance scale", "max reaching rate (m/s²)",
              "tension margin (N)", "requirements"]
    base = facts.main.summary.area
    rows = []
    for m in facts.methods:
        metrics = {x.name: x for x in m.metrics}
        area = m.summary.area
        ratio = area / base if area is not None and base else None
        rows.append((m.name + (" (report)" if m is facts.main else ""), area, ratio,
                     m.chebyshev.radius, m.box.area,
                     *(_metric_text(metrics[n]) for n in METRIC_NAMES[1:]),
                     result_word(m.check.status).upper()))
    return finish_method_rows(header, rows, facts)


def _piece_rows(facts: ReportFacts) -> list[tuple[Any, ...]]:
    rows = []
    for piece in facts.region.pieces:
        q = f"({piece.quadrant[0]:+d}, {piece.quadrant[1]:+d})"
        if piece.is_empty:
            rows.append((q, "empty", "-", "-"))
        elif not piece.is_bounded:
            rows.append((q, "unbounded", "-", "-"))
        else:
            rows.append((q, "certified", piece.area,
                         "; ".join(_point(v) for v in piece.vertices)))
    return rows


def _region_sentence(facts: ReportFacts) -> str:
    region = facts.region
    if region.area is None or not region.nonempty_pieces:
        return f"The certified region is {region.status.value}."
    shape = "convex" if region.is_convex else "not convex"
    return (f"The {region.method.name} method certifies {len(region.nonempty_pieces)} "
            f"non-empty piece(s), one per quadrant of motion about the start, of total area "
            f"{number(region.area)} m²; their union is {shape}.")


def _validation_bounds(facts: ReportFacts) -> str:
    """When a simulated set-point fails: its tension limits, as words."""
    limits = facts.problem.tension_limits
    return f"below {number(limits.minimum)} N" + (
        "" if limits.maximum is None else f" or above {number(limits.maximum)} N")


def _validation(facts: ReportFacts) -> dict[str, Any]:
    v = facts.validation
    if not v.available:
        return {"available": False, "reason": v.reason}
    rows = []
    for m in v.per_method:
        ratio = m.certified_area / v.simulated_area if v.simulated_area else None
        rows.append((m.method, m.n_points, m.n_failed, m.lowest_tension,
                     "-" if m.lowest_at is None else _point(m.lowest_at), m.certified_area,
                     ratio))
    outcome = ("none failed" if v.n_failed == 0
               else f"{v.n_failed} FAILED: the certificate is contradicted there")
    bounds = _validation_bounds(facts)
    sentence = (f"{v.n_points} set-points certified by the bound methods (a grid over each "
                f"region and points just inside every edge) were simulated in closed loop "
                f"({facts.problem.switching.describe()}; horizon "
                f"{number(v.horizon or 0.0, 4)} s) under "
                f"{len(v.policies)} adversarial disturbance policies, a set-point failing when "
                f"a cable's tension goes {bounds}: {outcome}. A simulation can only find "
                f"failures; its safe set is an estimate, not a certificate.")
    assumption = v.boundary_assumption[:1].upper() + v.boundary_assumption[1:]
    boundary = f"area {number(v.simulated_area or 0.0)} m²; {v.boundary_method}. {assumption}"
    return {"available": True, "sentence": sentence, "rows": rows, "boundary": boundary,
            "policies": ", ".join(v.policies)}


def _levels(facts: ReportFacts) -> list[tuple[Any, ...]]:
    return [(", ".join(number(f) for f in lv.force[:2]), lv.region.area,
             lv.region.status.value, "yes" if lv.is_file_level else "")
            for lv in facts.levels]


def table(header: list[str], rows: list[tuple[Any, ...]], title: str = "",
          note: str = "") -> dict[str, Any]:
    """A table of the template's ``region_tables`` / ``validation.tables``."""
    return {"title": title, "note": note, "header": header, "rows": rows}


def figure(name: str, caption: str) -> dict[str, str]:
    return {"name": name, "caption": caption}


def plane_context(facts: ReportFacts) -> dict[str, Any]:
    """The sections that depend on the motion, for x-y motion."""
    problem = facts.problem
    methods_header, methods = _method_rows(facts)
    cheb, box = facts.main.chebyshev, facts.main.box
    caption = ["Certified region (filled), start (dot)"]
    if problem.requirements.region is not None:
        caption.append("requirement region (dotted)")
    if cheb is not None and cheb.radius is not None:
        caption.append(f"Chebyshev disc (radius {number(cheb.radius, 4)} m)")
    if box.area is not None:
        caption.append(f"largest box (area {number(box.area, 4)} m²)")
    validation = _validation(facts)
    if validation["available"]:
        validation.update(
            header=["method", "certified set-points simulated", "failed", "lowest tension (N)",
                    "at (x, y) (m)", "certified area (m²)", "certified / simulated-safe area"],
            tables=[], paragraphs=[("Simulated-safe boundary: ", validation["boundary"]),
                                   ("Policies: ", validation["policies"])])
    figures = {
        "region": [figure("region", ", ".join(caption) + ".")],
        "methods": [figure("methods", "Certified regions of every bound method.")],
        "disturbance": [figure("disturbance", "Certified region at several disturbance bounds.")],
        "validation": [figure("validation", "Certified regions, simulated-safe boundary and "
                                            "simulated set-points.")],
    }
    return {
        "region_sentence": _region_sentence(facts), "region_notes": [],
        "region_tables": [table(["quadrant", "status", "area (m²)", "vertices (x, y) (m)"],
                                _piece_rows(facts))],
        "methods_header": methods_header, "methods": methods, "methods_notes": [],
        "levels_header": ["disturbance bound |d_x|, |d_y| (N)", "certified area (m²)",
                          "status", "file's bound"],
        "levels": _levels(facts), "validation": validation, "figures": figures,
    }


def kind_context(facts: ReportFacts) -> dict[str, Any]:
    """The motion-dependent sections: x-y here, one-axis and x-y-z in their modules."""
    if facts.dimension == 1:
        from certify.report.context_axis import axis_context

        return axis_context(facts)
    if facts.dimension == 3:
        from certify.report.context_volume import volume_context

        return volume_context(facts)
    return plane_context(facts)


def parameters(facts: ReportFacts) -> list[tuple[Any, ...]]:
    """The problem's parameters; motions with z also list their depth range."""
    rows = _parameters(facts)
    motion = facts.problem.motion
    if 2 in motion.axes:
        lo, hi = motion.depth_range
        shown = f"[{number(lo)}, {number(hi)}]" if hi < float("inf") else f"[{number(lo)}, ∞)"
        at = next(i for i, row in enumerate(rows) if row[0] == "motion.start") + 1
        rows.insert(at, ("motion.depth_range", shown, "m"))
    return rows


def context(facts: ReportFacts, prov: Provenance) -> dict[str, Any]:
    """Everything the template refers to, as plain values and rows."""
    from certify.report.certificate import solver_settings

    problem = facts.problem
    verdict = result_word(facts.main.check.status)
    provenance = [
        ("problem file", problem.path), ("SHA-256", problem.sha256 or "-"),
        ("method", f"{facts.main.name}: {facts.main.region.method.summary}"),
        *((f"{name} version", version) for name, version in prov.versions),
        ("date", prov.date),
    ]
    solver_rows = []
    for key, value in solver_settings().items():
        if isinstance(value, Mapping):
            value = ", ".join(f"{k} = {text(v)}" for k, v in value.items())
        solver_rows.append((key, value))
    return {
        "title": f"Certification report: {problem.name}",
        "verdict": verdict, "verdict_sentence": _VERDICT_SENTENCE[verdict],
        "method": facts.main.name, "provenance": provenance,
        "assumptions": list(facts.main.region.assumptions), "solver": solver_rows,
        "parameters": parameters(facts),
        "answers": _answer_rows(facts), "requirements": _requirement_rows(facts),
        **kind_context(facts),
    }


def _environment(fmt: str) -> Any:
    import jinja2
    from markupsafe import Markup

    if fmt == "html":
        return jinja2.Environment(
            autoescape=True, undefined=jinja2.StrictUndefined, trim_blocks=True,
            lstrip_blocks=True, keep_trailing_newline=True,
            finalize=lambda v: v if isinstance(v, Markup) else text(v))
    return jinja2.Environment(
        autoescape=False, undefined=jinja2.StrictUndefined, trim_blocks=True,
        lstrip_blocks=True, keep_trailing_newline=True,
        finalize=lambda v: v if isinstance(v, MdSafe) else md_escape(text(v)))


def render(facts: ReportFacts, prov: Provenance, images: Mapping[str, Mapping[str, bytes]],
           fmt: str) -> str:
    """The report as ``fmt`` (``"md"`` or ``"html"``) text."""
    dialect = Html(images) if fmt == "html" else Markdown(images)
    template = _environment(fmt).from_string(REPORT_TEMPLATE)
    out = template.render(d=dialect, **context(facts, prov))
    # Blocks end with blank lines; collapse runs of them so the text is tidy.
    lines, blank = [], False
    for line in out.splitlines():
        if not line.strip():
            if not blank and lines:
                lines.append("")
            blank = True
        else:
            lines.append(line.rstrip())
            blank = False
    while lines and not lines[-1]:
        lines.pop()
    return "\n".join(lines) + "\n"

