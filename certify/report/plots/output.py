"""Figures to SVG bytes, reproducibly (no dates or versions).

One vector format: it scales in a browser and in print, and each format costs
a full draw of the figure (PNG and SVG both took half of a report's time).
"""

from __future__ import annotations

import io
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

from certify.report.plots.style import DPI, RC

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


def figure_of(drawn: Any) -> Figure:
    """The figure a plotting function drew on, from what it returned (a figure, an
    axes, or a sequence of axes)."""
    from matplotlib.figure import Figure

    if isinstance(drawn, Figure):
        return drawn
    if isinstance(drawn, tuple | list):
        drawn = drawn[0]
    return drawn.figure


def figure_bytes(fig: Figure) -> bytes:
    """The SVG of ``fig``, reproducibly."""
    from matplotlib.backends.backend_svg import FigureCanvasSVG

    FigureCanvasSVG(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": "certify"}, dpi=DPI)
    return buf.getvalue()


def draw_figures(makers: Mapping[str, Callable[[], Any]]) -> dict[str, bytes]:
    """Draw each figure under the report's rcParams: ``{name: SVG bytes}``, in the
    order of ``makers`` (each a callable drawing one figure and returning what it
    drew on)."""
    import matplotlib

    with matplotlib.rc_context(RC):
        return {name: figure_bytes(figure_of(draw())) for name, draw in makers.items()}
