"""Text formatting shared by every human-readable output: numbers, points,
intervals, and escaping for Markdown (HTML escaping is Jinja2's and markupsafe's)."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

#: Characters with a meaning in Markdown inline text or tables, backslash-escaped.
_MD_SPECIAL = re.compile(r"([\\`*_\[\]<>|&~#!])")


def number(value: float, digits: int = 6) -> str:
    """``value`` to ``digits`` significant digits; values below 1e-12 print as 0."""
    if not math.isfinite(value):
        return "unbounded" if value > 0 else str(value)
    v = round(float(value), 12) + 0.0
    return f"{v:.{digits}g}"


def text(value: Any, digits: int = 6) -> str:
    """Any cell value as text: numbers via :func:`number`, None as ``-``."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        return number(float(value), digits)
    return str(value)


def point(p: Sequence[float], digits: int = 4) -> str:
    """A set-point as ``(x, y)`` (or ``(x, y, z)``), each to ``digits`` significant digits."""
    return "(" + ", ".join(number(float(v), digits) for v in p) + ")"


def interval_text(lo: float, hi: float) -> str:
    """``[lo, hi]`` with an infinite end as ∞ (and an open bracket)."""
    left = "(−∞" if not math.isfinite(lo) else f"[{number(lo)}"
    right = "∞)" if not math.isfinite(hi) else f"{number(hi)}]"
    return f"{left}, {right}"


def intervals_text(intervals: Sequence[tuple[float, float]]) -> str:
    """The union of ``intervals`` as text, ``empty`` when there are none."""
    return " ∪ ".join(interval_text(lo, hi) for lo, hi in intervals) or "empty"


def md_escape(value: str) -> str:
    """``value`` as literal Markdown inline text (one line, specials escaped)."""
    one_line = re.sub(r"\s+", " ", str(value))
    return _MD_SPECIAL.sub(r"\\\1", one_line)
