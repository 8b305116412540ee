"""Outputs made for people and for CI systems.

Reports (``certify report``), in dependency order — each module imports only
those before it, data flows one way:

1. facts (computation): :mod:`~certify.report.facts` (everything a report
   states, computed once), :mod:`~certify.report.axis` (the one-axis window and
   tension profile), :mod:`~certify.report.validation` (by simulation);
2. view (what is said and shown): :mod:`~certify.report.view` (the base shared
   by every motion kind) and one module per kind of certified set,
   :mod:`~certify.report.view_xy`, :mod:`~certify.report.view_axis`,
   :mod:`~certify.report.view_volume`: the template's context and the figures;
3. presentation: :mod:`~certify.report.render` (Jinja2, the one template
   :mod:`~certify.report.template` in the blocks of
   :mod:`~certify.report.dialects`), :mod:`~certify.report.plots` (styles and
   drawing), :mod:`~certify.report.certificate` (``certificate.json``);
4. :mod:`~certify.report.writer`: chooses the view by the kind of certified set,
   builds every file and writes the folders atomically (:mod:`~certify.report.files`).

Design-check outputs (``certify check``): JSON (:mod:`~certify.report.check_json`),
JUnit XML (:mod:`~certify.report.junit`) and a Markdown job summary
(:mod:`~certify.report.summary`).

Nothing here is imported eagerly: matplotlib and Jinja2 load only when used.
"""
