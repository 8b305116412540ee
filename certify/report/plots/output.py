"""Figures to SVG bytes, reproducibly (no dates or versions).

One vector format: it scales in a browser and in print, and each format costs
a full draw of the figure (PNG and SVG both took half of a report's time).
"""

from __future__ import annotations

import io
from collections.abc import Callable, Hashable, Mapping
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


#: SVG of figures drawn from their key alone, kept for the next report this process
#: writes (at most :data:`SHARED_KEPT`, the oldest dropped first).
_shared_drawings: dict[Hashable, bytes] = {}
SHARED_KEPT = 8


def draw_figures(makers: Mapping[str, Callable[[], Any]],
                 shared: Mapping[str, Hashable] | None = None) -> dict[str, bytes]:
    """Draw each figure under the report's rcParams: ``{name: SVG bytes}``, in the
    order of ``makers`` (each a callable drawing one figure and returning what it
    drew on).

    ``shared`` names the figures whose drawing depends on a key alone (the
    robot's layout, the same in every seed report): one already drawn in this
    process for an equal key is not drawn again.
    """
    import matplotlib

    keys = shared or {}
    out = {}
    with matplotlib.rc_context(RC):
        for name, draw in makers.items():
            key = keys.get(name)
            if key is not None and key in _shared_drawings:
                out[name] = _shared_drawings[key]
                continue
            out[name] = figure_bytes(figure_of(draw()))
            if key is not None:
                _shared_drawings[key] = out[name]
                while len(_shared_drawings) > SHARED_KEPT:
                    del _shared_drawings[next(iter(_shared_drawings))]
    return out
