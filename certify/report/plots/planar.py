"""Drawing x-y certified sets: x-y motion, and the slices of an x-y-z set.

Primitives (:func:`plot_region`, :func:`plot_start`, :func:`plot_outline`) draw on
an x-y axes; the figures of an x-y report are

- :func:`region_plot`: the certified region with the start, the requirement
  region, the Chebyshev disc and the largest box;
- :func:`methods_plot`: the regions of every bound method overlaid;
- :func:`levels_plot`: the region at several disturbance bounds overlaid (as in
  the seed paper's Fig. 2, left F = 0 and right F = 3 N);
- :func:`validation_plot`: the certified regions, the simulated-safe boundary,
  the simulated set-points and any that failed.

Each takes ``ax=None`` (a new figure then) and returns the axes it drew on.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.report.plots.style import (
    BOX_COLOR,
    DISC_COLOR,
    METHOD_STYLES,
    SAMPLE_COLOR,
    TASK_COLOR,
    level_color,
    method_style,
    new_figure,
)
from certify.sets import PlanarSet

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from certify.queries import BoxAnswer, ChebyshevAnswer
    from certify.report.facts import DisturbanceLevel
    from certify.report.validation import Validation


def plane_axes(ax: Axes | None = None) -> Axes:
    """``ax``, or a new figure's x-y axes (set-point labels, equal aspect)."""
    if ax is not None:
        return ax
    ax = new_figure().add_subplot()
    ax.set_xlabel("set-point $x_d$ (m)")
    ax.set_ylabel("set-point $y_d$ (m)")
    ax.set_aspect("equal", adjustable="box")
    return ax


def region_pieces(region: PlanarSet) -> list[np.ndarray]:
    """The vertices of each bounded, non-empty piece of ``region`` (what is drawn)."""
    return [p.vertices for p in region.nonempty_pieces
            if p.is_bounded and len(p.vertices) >= 3]


def task_outline(task: Any) -> np.ndarray | None:
    """The x-y outline (closed) of a requirement region (a prism's base), or None."""
    if task is None:
        return None
    shape = task.base.to_shapely() if hasattr(task, "base") else task.to_shapely()
    return np.asarray(shape.exterior.coords)


def plot_region(region: PlanarSet, ax: Axes | None = None, *, label: str | None, fill: bool,
                color: Any, linestyle: str = "-", linewidth: float = 1.5,
                alpha: float = 0.25) -> Axes:
    """Each piece of ``region``, outlined (and filled when ``fill``); one legend entry."""
    from matplotlib.patches import Polygon

    ax = plane_axes(ax)
    for i, v in enumerate(region_pieces(region)):
        first = label if i == 0 else None
        if fill:
            ax.add_patch(Polygon(v, closed=True, facecolor=color, alpha=alpha,
                                 edgecolor="none", label=first))
        ax.add_patch(Polygon(v, closed=True, fill=False, edgecolor=color, linestyle=linestyle,
                             linewidth=linewidth, label=None if fill else first))
    return ax


def plot_start(start: Sequence[float], ax: Axes | None = None) -> Axes:
    """The start (x_0, y_0), a black dot."""
    ax = plane_axes(ax)
    x0, y0 = start
    ax.plot([x0], [y0], marker="o", color="black", linestyle="none", markersize=6,
            label=f"start ({x0:g}, {y0:g})")
    return ax


def plot_outline(outline: np.ndarray, label: str, ax: Axes | None = None) -> Axes:
    """A requirement region's x-y outline, dotted."""
    ax = plane_axes(ax)
    ax.plot(outline[:, 0], outline[:, 1], color=TASK_COLOR, linewidth=1.8, linestyle=":",
            label=label)
    return ax


def set_limits(ax: Axes, point_sets: Iterable[np.ndarray]) -> Axes:
    """Limits holding every point of ``point_sets``, with room above for the legend."""
    pts = [np.asarray(p, dtype=float).reshape(-1, 2) for p in point_sets]
    pts = [p for p in pts if len(p)]
    if not pts:
        ax.set_xlim(-0.1, 0.1)
        ax.set_ylim(-0.1, 0.1)
        return ax
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.08 * max(float(np.max(hi - lo)), 1e-3)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + 1.9 * pad + 0.35 * float(hi[1] - lo[1]))
    return ax


def _task(ax: Axes, task: Any) -> list[np.ndarray]:
    """Draw the requirement region's outline; the outline, as points for the limits."""
    outline = task_outline(task)
    if outline is None:
        return []
    plot_outline(outline, f"requirement region: {task.describe()}", ax)
    return [outline]


def region_plot(region: PlanarSet, *, start: Sequence[float], task: Any = None,
                chebyshev: ChebyshevAnswer | None = None, box: BoxAnswer | None = None,
                ax: Axes | None = None) -> Axes:
    """The certified region (filled) with the start, the requirement region ``task``,
    the Chebyshev disc and the largest box."""
    from matplotlib.patches import Circle, Rectangle

    ax = plane_axes(ax)
    name = region.method.name
    style = METHOD_STYLES.get(name, {"color": "#1f77b4"})
    plot_region(region, ax, label=f"certified region ({name}), area {region.area or 0:.4g} m²",
                fill=True, color=style["color"])
    extra: list[np.ndarray] = []
    if chebyshev is not None and chebyshev.center is not None and chebyshev.radius is not None:
        ax.add_patch(Circle(tuple(chebyshev.center), chebyshev.radius, fill=False,
                            edgecolor=DISC_COLOR, linewidth=1.5,
                            label=f"Chebyshev disc, radius {chebyshev.radius:.4g} m"))
        extra.append(np.asarray(chebyshev.center)
                     + chebyshev.radius * np.array([[1, 1], [-1, -1]]))
    if box is not None and box.lower is not None and box.upper is not None:
        w, h = box.upper - box.lower
        ax.add_patch(Rectangle(tuple(box.lower), w, h, fill=False, edgecolor=BOX_COLOR,
                               linewidth=1.5, linestyle="--",
                               label=f"largest box, area {box.area:.4g} m²"))
        extra.append(np.vstack([box.lower, box.upper]))
    outline = _task(ax, task)
    plot_start(start, ax)
    if not region_pieces(region):
        ax.text(0.5, 0.5, f"certified region: {region.status.value}", transform=ax.transAxes,
                ha="center", va="center")
    set_limits(ax, [*region_pieces(region), *extra, start, *outline])
    ax.set_title(f"Certified set-points ({name} method)")
    ax.legend(loc="upper left")
    return ax


def methods_plot(regions: Sequence[PlanarSet], *, start: Sequence[float], task: Any = None,
                 ax: Axes | None = None) -> Axes:
    """Every bound method's certified region overlaid."""
    ax = plane_axes(ax)
    for r in regions:
        name = r.method.name
        plot_region(r, ax, label=f"{name}: area {r.area or 0:.4g} m²", fill=False,
                    linewidth=1.8, **method_style(name))
    _task(ax, task)
    plot_start(start, ax)
    set_limits(ax, [v for r in regions for v in region_pieces(r)] + [start])
    ax.set_title("Certified regions of the bound methods")
    ax.legend(loc="upper left")
    return ax


def levels_plot(levels: Sequence[DisturbanceLevel], *, method: str, start: Sequence[float],
                force_axes: Sequence[int] = (0, 1), ax: Axes | None = None) -> Axes:
    """The certified region of ``method`` at several disturbance bounds overlaid (the
    bound's components ``force_axes`` in the legend)."""
    ax = plane_axes(ax)
    n = len(levels)
    for i, lv in enumerate(levels):
        f = ", ".join(f"{lv.force[j]:g}" for j in force_axes)
        own = " (the file's bound)" if lv.is_file_level else ""
        plot_region(lv.region, ax,
                    label=f"|d| ≤ ({f}) N{own}: area {lv.region.area or 0:.4g} m²",
                    fill=False, color=level_color(i, n),
                    linewidth=2.6 if lv.is_file_level else 1.4)
    plot_start(start, ax)
    set_limits(ax, [v for lv in levels for v in region_pieces(lv.region)] + [start])
    ax.set_title(f"Certified region vs disturbance bound ({method} method)")
    ax.legend(loc="upper left")
    return ax


def validation_plot(regions: Sequence[PlanarSet], validation: Validation, *,
                    start: Sequence[float], switching: str, ax: Axes | None = None) -> Axes:
    """Certified regions, the simulated-safe boundary, simulated and failed set-points
    (``switching``: the semantics simulated, for the title)."""
    v = validation
    ax = plane_axes(ax)
    for r in regions:
        name = r.method.name
        plot_region(r, ax, label=f"certified ({name})", fill=False, linewidth=1.4,
                    **method_style(name))
    if v.samples.size:
        ax.plot(v.samples[:, 0], v.samples[:, 1], linestyle="none", marker=".",
                markersize=2.5, color=SAMPLE_COLOR,
                label=f"simulated certified set-points ({v.n_points})")
    if v.boundary is not None and len(v.boundary):
        b = np.vstack([v.boundary, v.boundary[:1]])
        ax.plot(b[:, 0], b[:, 1], color="black", linewidth=1.6,
                label=f"simulated-safe boundary, area {v.simulated_area or 0:.4g} m²")
    if v.boundary_failures.size:
        ax.plot(v.boundary_failures[:, 0], v.boundary_failures[:, 1], linestyle="none",
                marker="x", markersize=3.5, color=TASK_COLOR, alpha=0.6,
                label="failing set-points found just beyond it")
    ax.plot(v.failed[:, 0], v.failed[:, 1], linestyle="none", marker="X", markersize=9,
            color=TASK_COLOR, label=f"certified set-points that failed ({v.n_failed})")
    plot_start(start, ax)
    set_limits(ax, [*(x for r in regions for x in region_pieces(r)),
                    *([] if v.boundary is None else [v.boundary]), start])
    kind = switching.replace("_", " ")
    ax.set_title(f"Validation by adversarial simulation ({kind} switching)")
    ax.legend(loc="upper left")
    return ax
