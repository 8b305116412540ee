"""The one template both ``index.md`` and ``index.html`` are rendered from.

It is written in the blocks of a dialect ``d`` (:mod:`certify.report.dialects`),
so the two files hold the same sections, sentences and tables.  The context is
built by the report's view (:meth:`certify.report.view.ReportView.context`).
Literal text in the template must be plain (no Markdown or HTML specials):
every value goes through ``d``.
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
{% for note in region_notes %}
{{ d.p(note) }}
{% endfor %}
{% for t in region_tables %}
{% if t.title %}
{{ d.h(3, t.title) }}
{% endif %}
{% if t.note %}
{{ d.p(t.note) }}
{% endif %}
{{ d.table(t.header, t.rows) }}
{% endfor %}
{% for f in figures.region %}
{{ d.figure(f.name, f.caption) }}
{% endfor %}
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
{% for note in methods_notes %}
{{ d.p(note) }}
{% endfor %}
{{ d.table(methods_header, methods) }}
{% for f in figures.methods %}
{{ d.figure(f.name, f.caption) }}
{% endfor %}
{{ d.h(2, "Disturbance levels") }}
{{ d.p("The certified region (", d.code(method), " method) with the disturbance bound ",
         "scaled; the file's own bound is marked.") }}
{{ d.table(levels_header, levels) }}
{% for f in figures.disturbance %}
{{ d.figure(f.name, f.caption) }}
{% endfor %}
{{ d.h(2, "Validation by simulation") }}
{% if validation.available %}
{{ d.p(validation.sentence) }}
{{ d.table(validation.header, validation.rows) }}
{% for t in validation.tables %}
{{ d.table(t.header, t.rows) }}
{% endfor %}
{% for para in validation.paragraphs %}
{{ d.p(*para) }}
{% endfor %}
{% for f in figures.validation %}
{{ d.figure(f.name, f.caption) }}
{% endfor %}
{% else %}
{{ d.p("validation: not available (", validation.reason, ")") }}
{% endif %}
{{ d.end() }}"""
