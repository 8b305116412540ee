"""The one template both ``index.md`` and ``index.html`` are rendered from.

It is written in the blocks of a dialect ``d`` (:mod:`certify.report.dialects`),
so the two files hold the same sections, sentences and tables.  The context is
built by :func:`certify.report.render.context`.  Literal text in the template
must be plain (no Markdown or HTML specials): every value goes through ``d``.
"""

REPORT_TEMPLATE = """\
{{ d.begin(title) }}
{{ d.h(1, title) }}
{{ d.p(d.strong("Verdict:"), " ", d.verdict(verdict), " — ", verdict_sentence) }}
{{ d.h(2, "Provenance") }}
{{ d.table(["item", "value"], provenance) }}
{{ d.h(3, "Assumptions (" ~ method ~ " method)") }}
{{ d.ul(assumptions) }}
{{ d.h(3, "Solver and tolerances") }}
{{ d.table(["setting", "value"], solver) }}
{{ d.h(2, "Problem parameters") }}
{{ d.table(["parameter", "value", "unit"], parameters) }}
{{ d.h(2, "Certified region") }}
{{ d.p(region_sentence) }}
{{ d.table(["quadrant", "status", "area (m²)", "vertices (x, y) (m)"], pieces) }}
{{ d.figure("region", region_caption) }}
{{ d.h(2, "Query answers") }}
{{ d.table(["query", "status", "answer", "how it was computed"], answers) }}
{{ d.h(2, "Requirements") }}
{% if requirements %}
{{ d.table(["requirement", "required", "certified", "margin", "unit", "result", "detail"],
           requirements) }}
{% else %}
{{ d.p("The problem file states no requirements.") }}
{% endif %}
{{ d.h(2, "Bound methods compared") }}
{{ d.p("Every bound method on this problem; the report's method is ", d.code(method),
         ". Task values are over the requirement region.") }}
{{ d.table(methods_header, methods) }}
{{ d.figure("methods", "Certified regions of every bound method.") }}
{{ d.h(2, "Disturbance levels") }}
{{ d.p("The certified region (", d.code(method), " method) with the disturbance bound ",
         "scaled; the file's own bound is marked.") }}
{{ d.table(["disturbance bound |d_x|, |d_y| (N)", "certified area (m²)", "status",
            "file's bound"], levels) }}
{{ d.figure("disturbance", "Certified region at several disturbance bounds.") }}
{{ d.h(2, "Validation by simulation") }}
{% if validation.available %}
{{ d.p(validation.sentence) }}
{{ d.table(["method", "certified set-points simulated", "failed", "lowest tension (N)",
            "at (x, y) (m)", "certified area (m²)", "certified / simulated-safe area"],
           validation.rows) }}
{{ d.p("Simulated-safe boundary: ", validation.boundary) }}
{{ d.p("Policies: ", validation.policies) }}
{{ d.figure("validation", "Certified regions, simulated-safe boundary and simulated set-points.") }}
{% else %}
{{ d.p("validation: not available (", validation.reason, ")") }}
{% endif %}
{{ d.end() }}"""
