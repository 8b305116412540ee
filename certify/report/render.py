"""Render a report's context through the one template, as Markdown and as HTML.

Jinja2 runs with autoescape for HTML (and a Markdown-escaping ``finalize`` for
Markdown), ``StrictUndefined`` so a missing context key is an error, and the
dialect's blocks (:mod:`certify.report.dialects`) do the formatting.  The
context comes from the report's view (:meth:`certify.report.view.ReportView.context`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from certify.report.dialects import Html, Markdown, MdSafe
from certify.report.markup import md_escape, text
from certify.report.template import REPORT_TEMPLATE


def environment(fmt: str) -> Any:
    """The Jinja2 environment of ``fmt`` (``"md"`` or ``"html"``)."""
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


def tidy(out: str) -> str:
    """Blocks end with blank lines: collapse runs of them and trailing spaces."""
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


def render(context: Mapping[str, Any], images: Mapping[str, bytes],
           fmt: str) -> str:
    """The report as ``fmt`` (``"md"`` or ``"html"``) text, from the template's
    ``context`` and the figures' ``images`` (``{name: SVG bytes}``)."""
    dialect = Html(images) if fmt == "html" else Markdown(images)
    template = environment(fmt).from_string(REPORT_TEMPLATE)
    return tidy(template.render(d=dialect, **context))
