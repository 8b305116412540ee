"""The report's figures, as PNG and SVG bytes (matplotlib, Agg, no display).

This module draws the figures of an x-y report; one-axis and x-y-z reports
have theirs in :mod:`~certify.report.plots_axis` and
:mod:`~certify.report.plots_volume` (:func:`figure_makers` chooses).  For x-y:

- ``region``: the certified region with the start, the requirement region, the
  Chebyshev disc and the largest box;
- ``disturbance``: the region at several disturbance bounds overlaid (as in
  the seed paper's Fig. 2, left F = 0 and right F = 3 N);
- ``methods``: the regions of every bound method overlaid;
- ``validation``: the certified regions, the simulated-safe boundary, the
  simulated set-points and any that failed (only when simulation ran).

Output is byte-for-byte reproducible: no dates or versions in the files, a
fixed SVG hash salt, text drawn as paths.  matplotlib is imported only when a
figure is drawn, and pyplot never (no global state, no GUI backend).
"""

from __future__ import annotations

import io
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.report.facts import ReportFacts
from certify.sets import PlanarSet

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Figure size (inches) and PNG resolution.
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
METHOD_STYLES: dict[str, dict[str, Any]] = {
    "paper": {"color": "#1f77b4", "linestyle": "-"},
    "tight": {"color": "#ff7f0e", "linestyle": "--"},
    "phase": {"color": "#2ca02c", "linestyle": "-."},
}
#: Every figure name of an x-y report, in report order (``validation`` only when
#: simulation ran); one-axis and x-y-z reports: :func:`figure_makers`.
FIGURES = ("region", "methods", "disturbance", "validation")


def _new_figure() -> tuple[Figure, Axes]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    ax = fig.add_subplot()
    ax.set_xlabel("set-point $x_d$ (m)")
    ax.set_ylabel("set-point $y_d$ (m)")
    ax.set_aspect("equal", adjustable="box")
    return fig, ax


def _pieces(region: PlanarSet) -> list[np.ndarray]:
    return [p.vertices for p in region.nonempty_pieces
            if p.is_bounded and len(p.vertices) >= 3]


def _draw_region(ax: Axes, region: PlanarSet, label: str, *, fill: bool,
                 color: str, linestyle: str = "-", linewidth: float = 1.5,
                 alpha: float = 0.25) -> None:
    from matplotlib.patches import Polygon

    for i, v in enumerate(_pieces(region)):
        first = label if i == 0 else None
        if fill:
            ax.add_patch(Polygon(v, closed=True, facecolor=color, alpha=alpha,
                                 edgecolor="none", label=first))
        ax.add_patch(Polygon(v, closed=True, fill=False, edgecolor=color, linestyle=linestyle,
                             linewidth=linewidth, label=None if fill else first))


def _draw_start(ax: Axes, region: PlanarSet) -> None:
    x0, y0 = region.problem.motion.start_set_point
    ax.plot([x0], [y0], marker="o", color="black", linestyle="none", markersize=6,
            label=f"start ({x0:g}, {y0:g})")


def _draw_task(ax: Axes, region: PlanarSet) -> None:
    task = region.problem.requirements.region
    if task is None:
        return
    xy = np.asarray(task.to_shapely().exterior.coords)
    ax.plot(xy[:, 0], xy[:, 1], color="#d62728", linewidth=1.8, linestyle=":",
            label=f"requirement region: {task.describe()}")


def _limits(ax: Axes, point_sets: Iterable[np.ndarray]) -> None:
    pts = [np.asarray(p, dtype=float).reshape(-1, 2) for p in point_sets]
    pts = [p for p in pts if len(p)]
    if not pts:
        ax.set_xlim(-0.1, 0.1)
        ax.set_ylim(-0.1, 0.1)
        return
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.08 * max(float(np.max(hi - lo)), 1e-3)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + 1.9 * pad + 0.35 * float(hi[1] - lo[1]))


def _empty_note(ax: Axes, region: PlanarSet) -> None:
    if not _pieces(region):
        ax.text(0.5, 0.5, f"certified region: {region.status.value}", transform=ax.transAxes,
                ha="center", va="center")


def region_figure(facts: ReportFacts) -> Figure:
    """The certified region with start, requirement region, Chebyshev disc and largest box."""
    from matplotlib.patches import Circle, Rectangle

    region = facts.region
    fig, ax = _new_figure()
    style = METHOD_STYLES.get(region.method.name, {"color": "#1f77b4"})
    _draw_region(ax, region, f"certified region ({region.method.name}), "
                 f"area {region.area or 0:.4g} m²", fill=True, color=style["color"])
    cheb, box = facts.main.chebyshev, facts.main.box
    extra: list[np.ndarray] = []
    if cheb.center is not None and cheb.radius is not None:
        ax.add_patch(Circle(tuple(cheb.center), cheb.radius, fill=False, edgecolor="#9467bd",
                            linewidth=1.5, label=f"Chebyshev disc, radius {cheb.radius:.4g} m"))
        extra.append(np.asarray(cheb.center) + cheb.radius * np.array([[1, 1], [-1, -1]]))
    if box.lower is not None and box.upper is not None:
        w, h = box.upper - box.lower
        ax.add_patch(Rectangle(tuple(box.lower), w, h, fill=False, edgecolor="#8c564b",
                               linewidth=1.5, linestyle="--",
                               label=f"largest box, area {box.area:.4g} m²"))
        extra.append(np.vstack([box.lower, box.upper]))
    _draw_task(ax, region)
    _draw_start(ax, region)
    _empty_note(ax, region)
    task = region.problem.requirements.region
    _limits(ax, [*_pieces(region), *extra, region.problem.motion.start_set_point,
                 *([] if task is None else [np.asarray(task.to_shapely().exterior.coords)])])
    ax.set_title(f"Certified set-points ({region.method.name} method)")
    ax.legend(loc="upper left")
    return fig


def methods_figure(facts: ReportFacts) -> Figure:
    """Every bound method's certified region overlaid."""
    fig, ax = _new_figure()
    for m in facts.methods:
        style = METHOD_STYLES.get(m.name, {"color": "gray", "linestyle": "-"})
        _draw_region(ax, m.region, f"{m.name}: area {m.region.area or 0:.4g} m²", fill=False,
                     linewidth=1.8, **style)
    _draw_task(ax, facts.region)
    _draw_start(ax, facts.region)
    _limits(ax, [v for m in facts.methods for v in _pieces(m.region)]
            + [facts.region.problem.motion.start_set_point])
    ax.set_title("Certified regions of the bound methods")
    ax.legend(loc="upper left")
    return fig


def disturbance_figure(facts: ReportFacts) -> Figure:
    """The main method's region at several disturbance bounds overlaid."""
    from matplotlib import colormaps

    fig, ax = _new_figure()
    cmap = colormaps["viridis"]
    n = len(facts.levels)
    for i, lv in enumerate(facts.levels):
        f = ", ".join(f"{v:g}" for v in lv.force[:2])
        own = " (the file's bound)" if lv.is_file_level else ""
        _draw_region(ax, lv.region, f"|d| ≤ ({f}) N{own}: area {lv.region.area or 0:.4g} m²",
                     fill=False, color=cmap(0.85 * i / max(n - 1, 1)),
                     linewidth=2.6 if lv.is_file_level else 1.4)
    _draw_start(ax, facts.region)
    _limits(ax, [v for lv in facts.levels for v in _pieces(lv.region)]
            + [facts.region.problem.motion.start_set_point])
    ax.set_title(f"Certified region vs disturbance bound ({facts.region.method.name} method)")
    ax.legend(loc="upper left")
    return fig


def validation_figure(facts: ReportFacts) -> Figure:
    """Certified regions, simulated-safe boundary, simulated and failed set-points."""
    v = facts.validation
    fig, ax = _new_figure()
    for m in facts.methods:
        style = METHOD_STYLES.get(m.name, {"color": "gray", "linestyle": "-"})
        _draw_region(ax, m.region, f"certified ({m.name})", fill=False, linewidth=1.4,
                     **style)
    if v.samples.size:
        ax.plot(v.samples[:, 0], v.samples[:, 1], linestyle="none", marker=".",
                markersize=2.5, color="#7f7f7f",
                label=f"simulated certified set-points ({v.n_points})")
    if v.boundary is not None and len(v.boundary):
        b = np.vstack([v.boundary, v.boundary[:1]])
        ax.plot(b[:, 0], b[:, 1], color="black", linewidth=1.6,
                label=f"simulated-safe boundary, area {v.simulated_area or 0:.4g} m²")
    if v.boundary_failures.size:
        ax.plot(v.boundary_failures[:, 0], v.boundary_failures[:, 1], linestyle="none",
                marker="x", markersize=3.5, color="#d62728", alpha=0.6,
                label="failing set-points found just beyond it")
    ax.plot(v.failed[:, 0], v.failed[:, 1], linestyle="none", marker="X", markersize=9,
            color="#d62728", label=f"certified set-points that failed ({v.n_failed})")
    _draw_start(ax, facts.region)
    _limits(ax, [*(x for m in facts.methods for x in _pieces(m.region)),
                 *([] if v.boundary is None else [v.boundary]),
                 facts.region.problem.motion.start_set_point])
    kind = facts.problem.switching.kind.replace("_", " ")
    ax.set_title(f"Validation by adversarial simulation ({kind} switching)")
    ax.legend(loc="upper left")
    return fig


def render(fig: Figure) -> dict[str, bytes]:
    """``{"png": ..., "svg": ...}`` of ``fig``, reproducibly."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    out = {}
    for fmt, meta in (("png", {"Software": "certify"}),
                      ("svg", {"Date": None, "Creator": "certify"})):
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, metadata=meta, dpi=DPI)
        out[fmt] = buf.getvalue()
    return out


def figure_makers(facts: ReportFacts) -> dict[str, Any]:
    """The figure functions of ``facts``' motion, by name, in report order."""
    if facts.dimension == 1:
        from certify.report import plots_axis as kind
    elif facts.dimension == 3:
        from certify.report import plots_volume as kind  # type: ignore[no-redef]
    else:
        makers = {"region": region_figure, "methods": methods_figure,
                  "disturbance": disturbance_figure}
        if facts.validation.available:
            makers["validation"] = validation_figure
        return makers
    makers = dict(kind.MAKERS)
    if facts.validation.available:
        makers["validation"] = kind.validation_figure
    return makers


def figures(facts: ReportFacts) -> dict[str, dict[str, bytes]]:
    """Every figure of the report: ``{name: {"png": bytes, "svg": bytes}}``."""
    import matplotlib

    makers = figure_makers(facts)
    with matplotlib.rc_context(RC):
        return {name: render(make(facts)) for name, make in makers.items()}
