"""Outputs made for people and for CI systems.

- reports (``certify report``): :mod:`~certify.report.writer` builds, per
  problem, ``index.md`` and ``index.html`` from one template
  (:mod:`~certify.report.template`, :mod:`~certify.report.dialects`,
  :mod:`~certify.report.render`), ``certificate.json``
  (:mod:`~certify.report.certificate`) and plots (:mod:`~certify.report.plots`),
  from facts computed once (:mod:`~certify.report.facts`, with
  :mod:`~certify.report.validation` by simulation);
- design-check outputs (``certify check``): JSON (:mod:`~certify.report.check_json`),
  JUnit XML (:mod:`~certify.report.junit`) and a Markdown job summary
  (:mod:`~certify.report.summary`).

Nothing here is imported eagerly: matplotlib and Jinja2 load only when used.
"""
