"""The building blocks the report template is written in, for Markdown and HTML.

The template (:mod:`certify.report.template`) says *what* the report holds —
headings, paragraphs, tables, figures — through a dialect object ``d``; the
dialect says how each block is written.  Every block returns already-formatted,
already-escaped text of the dialect's *safe* type, and escapes every plain
string it is given, so text from the problem file can never become markup:
HTML through markupsafe (as Jinja2's autoescape), Markdown by backslash-escaping.
"""

from __future__ import annotations

import base64
from collections.abc import Mapping, Sequence
from typing import Any

from markupsafe import Markup, escape

from certify.report.markup import md_escape, text

#: Styles of the HTML page: no external resources, readable printed or on screen.
CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 2rem auto;
       max-width: 62rem; padding: 0 1rem; color: #1b1b1b; line-height: 1.45; }
h1 { font-size: 1.6rem; border-bottom: 2px solid #ccc; padding-bottom: .3rem; }
h2 { font-size: 1.25rem; margin-top: 2rem; border-bottom: 1px solid #ddd; }
h3 { font-size: 1.05rem; }
table { border-collapse: collapse; margin: .8rem 0; font-size: .9rem; }
th, td { border: 1px solid #ccc; padding: .25rem .5rem; text-align: left;
         vertical-align: top; }
th { background: #f3f3f3; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
code { font-family: ui-monospace, SFMono-Regular, Menlo, Consolas, monospace;
       font-size: .88em; background: #f5f5f5; padding: 0 .2em; }
figure { margin: 1rem 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #e5e5e5; }
figcaption { font-size: .85rem; color: #555; }
.pass { color: #116b2b; font-weight: 600; }
.fail { color: #b00020; font-weight: 600; }
.inconclusive { color: #8a5a00; font-weight: 600; }
"""


class MdSafe(str):
    """Markdown text that is already escaped."""

    __slots__ = ()


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class Html:
    """The HTML dialect: a self-contained page, images embedded as data URIs.

    Parameters
    ----------
    images : mapping
        ``{name: SVG bytes}`` of the figures.
    """

    name = "html"

    def __init__(self, images: Mapping[str, bytes]) -> None:
        self.images = images

    @staticmethod
    def is_safe(value: Any) -> bool:
        return isinstance(value, Markup)

    def _inline(self, value: Any) -> Markup:
        return value if isinstance(value, Markup) else escape(text(value))

    def _join(self, parts: Sequence[Any]) -> Markup:
        return Markup("").join(self._inline(p) for p in parts)

    def begin(self, title: Any) -> Markup:
        return Markup(
            '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            '<link rel="icon" href="data:,">\n'
            "<title>{}</title>\n<style>{}</style>\n</head>\n<body>\n"
        ).format(self._inline(title), Markup(CSS))

    def end(self) -> Markup:
        return Markup("</body>\n</html>\n")

    def h(self, level: int, *parts: Any) -> Markup:
        anchor = "-".join(text(parts[0]).lower().split()) if parts else ""
        return Markup('<h{0} id="{1}">{2}</h{0}>\n').format(level, anchor, self._join(parts))

    def p(self, *parts: Any) -> Markup:
        return Markup("<p>{}</p>\n").format(self._join(parts))

    def strong(self, *parts: Any) -> Markup:
        return Markup("<strong>{}</strong>").format(self._join(parts))

    def code(self, value: Any) -> Markup:
        return Markup("<code>{}</code>").format(text(value))

    def verdict(self, word: str) -> Markup:
        cls = word if word in ("pass", "fail", "inconclusive") else ""
        return Markup('<span class="{}">{}</span>').format(cls, word.upper())

    def ul(self, items: Sequence[Any]) -> Markup:
        rows = Markup("").join(Markup("<li>{}</li>\n").format(self._inline(i)) for i in items)
        return Markup("<ul>\n{}</ul>\n").format(rows)

    def table(self, header: Sequence[Any], rows: Sequence[Sequence[Any]]) -> Markup:
        head = Markup("").join(Markup("<th>{}</th>").format(self._inline(h)) for h in header)
        body = []
        for row in rows:
            cells = Markup("").join(
                Markup('<td class="num">{}</td>' if _is_number(c) else "<td>{}</td>")
                .format(self._inline(c)) for c in row)
            body.append(Markup("<tr>{}</tr>\n").format(cells))
        return Markup("<table>\n<thead><tr>{}</tr></thead>\n<tbody>\n{}</tbody>\n</table>\n"
                      ).format(head, Markup("").join(body))

    def figure(self, name: str, *caption: Any) -> Markup:
        svg = base64.b64encode(self.images[name]).decode("ascii")
        return Markup(
            '<figure>\n<img src="data:image/svg+xml;base64,{}" alt="{}">\n'
            '<figcaption>{} (<a href="{}.svg">SVG</a>)</figcaption>\n'
            "</figure>\n").format(Markup(svg), text(caption[0]) if caption else name,
                                  self._join(caption), name)


class Markdown:
    """The Markdown dialect (GitHub-flavoured tables); figures link the SVGs beside it."""

    name = "md"

    def __init__(self, images: Mapping[str, bytes]) -> None:
        self.images = images

    @staticmethod
    def is_safe(value: Any) -> bool:
        return isinstance(value, MdSafe)

    def _inline(self, value: Any) -> str:
        return value if isinstance(value, MdSafe) else md_escape(text(value))

    def _join(self, parts: Sequence[Any]) -> MdSafe:
        return MdSafe("".join(self._inline(p) for p in parts))

    def begin(self, title: Any) -> MdSafe:
        return MdSafe("")

    def end(self) -> MdSafe:
        return MdSafe("")

    def h(self, level: int, *parts: Any) -> MdSafe:
        return MdSafe(f"{'#' * level} {self._join(parts)}\n\n")

    def p(self, *parts: Any) -> MdSafe:
        return MdSafe(f"{self._join(parts)}\n\n")

    def strong(self, *parts: Any) -> MdSafe:
        return MdSafe(f"**{self._join(parts)}**")

    def code(self, value: Any) -> MdSafe:
        raw = text(value).replace("`", "'")
        return MdSafe(f"`{raw}`")

    def verdict(self, word: str) -> MdSafe:
        return MdSafe(f"**{md_escape(word.upper())}**")

    def ul(self, items: Sequence[Any]) -> MdSafe:
        return MdSafe("".join(f"- {self._inline(i)}\n" for i in items) + "\n")

    def table(self, header: Sequence[Any], rows: Sequence[Sequence[Any]]) -> MdSafe:
        def line(cells: Sequence[Any]) -> str:
            return "| " + " | ".join(self._inline(c) for c in cells) + " |\n"

        sep = "|" + "|".join("---:" if rows and _is_number(rows[0][i]) else "---"
                             for i in range(len(header))) + "|\n"
        return MdSafe(line(header) + sep + "".join(line(r) for r in rows) + "\n")

    def figure(self, name: str, *caption: Any) -> MdSafe:
        alt = md_escape(text(caption[0])) if caption else name
        return MdSafe(f"![{alt}]({name}.svg)\n\n{self._join(caption)}\n\n")
