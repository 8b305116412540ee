"""How the report's figures look: size, resolution, rcParams, colours, and a new figure.

The rcParams make the output byte-for-byte reproducible (a fixed SVG hash
salt, text drawn as paths); :mod:`certify.report.plots.output` adds the rest
(no dates or versions in the files).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.colors import Colormap
    from matplotlib.figure import Figure

#: Figure size (inches) and resolution (of anything rasterised).
FIGSIZE = (6.4, 5.6)
DPI = 100
#: rcParams that make the output reproducible and readable.
RC: dict[str, Any] = {
    "svg.hashsalt": "certify-report",
    "svg.fonttype": "path",
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "legend.fontsize": 8,
    "legend.framealpha": 0.9,
}
#: Colour and line style of each bound method.
METHOD_STYLES: dict[str, dict[str, Any]] = {
    "paper": {"color": "#1f77b4", "linestyle": "-"},
    "tight": {"color": "#ff7f0e", "linestyle": "--"},
    "phase": {"color": "#2ca02c", "linestyle": "-."},
}
#: The style of a method without one.
OTHER_METHOD: dict[str, Any] = {"color": "gray", "linestyle": "-"}
#: The requirement region, and set-points that failed.
TASK_COLOR = "#d62728"
#: The largest box.
BOX_COLOR = "#8c564b"
#: The Chebyshev disc.
DISC_COLOR = "#9467bd"
#: Simulated set-points.
SAMPLE_COLOR = "#7f7f7f"
#: Tension limits.
LIMIT_COLOR = "#555555"


def method_style(name: str) -> dict[str, Any]:
    """``{"color", "linestyle"}`` of the bound method ``name`` (a fresh dict)."""
    return dict(METHOD_STYLES.get(name, OTHER_METHOD))


def colormap() -> Colormap:
    """The colour ramp of disturbance levels and depths (viridis)."""
    from matplotlib import colormaps

    return colormaps["viridis"]


def level_color(index: int, count: int) -> Any:
    """The colour of the ``index``-th of ``count`` overlaid levels (disturbance bounds)."""
    return colormap()(0.85 * index / max(count - 1, 1))


def depth_color(depth: float, shallowest: float, deepest: float) -> Any:
    """The colour of a slice at ``depth`` among depths from ``shallowest`` to ``deepest``."""
    return colormap()(0.85 * (depth - shallowest) / max(deepest - shallowest, 1e-12))


def new_figure(*, constrained: bool = True) -> Figure:
    """An empty figure of the report's size and resolution (constrained layout unless
    the caller places its axes itself)."""
    from matplotlib.figure import Figure

    if constrained:
        return Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    return Figure(figsize=FIGSIZE, dpi=DPI)
