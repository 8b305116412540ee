"""Drawing x-y-z certified sets by their slices, in the spirit of the seed paper's Fig. 5.

- :func:`region_plot`: certified slices at the listed depths stacked in 3-D,
  with their envelope (a translucent surface joining the slices of the depth
  grid, drawn along rays from the start's vertical), the requirement region
  and the largest box;
- :func:`slices_plot`: the same slices seen from above;
- :func:`methods_plot`: certified x-y area against depth, every bound method;
- :func:`levels_plot`: the same for one method at several disturbance bounds;
- :func:`validation_plot`: at the depths of the simulated-safe boundaries, the
  certified slices, the boundary and the simulated set-points.

matplotlib 3-D axes (``projection="3d"``) on a plain figure, Agg only.  Each
takes ``ax=None`` (``fig=None`` for the panels of :func:`validation_plot`) and
returns what it drew on.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.report.plots.planar import (
    plane_axes,
    plot_outline,
    plot_region,
    plot_start,
    region_pieces,
    set_limits,
    task_outline,
)
from certify.report.plots.style import (
    BOX_COLOR,
    SAMPLE_COLOR,
    TASK_COLOR,
    colormap,
    depth_color,
    level_color,
    method_style,
    new_figure,
)
from certify.sets import PlanarSet

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from certify.queries import BoxAnswer
    from certify.report.facts import DisturbanceLevel, SliceSeries
    from certify.report.validation import Validation
    from certify.sets import VolumeSet

#: Rays of the envelope surface.
ENVELOPE_RAYS = 72
DEPTH_LABEL = "set-point depth $z_d$ (m, positive down)"


def task_depths(task: Any) -> tuple[float, float] | None:
    """The depths a requirement region (a box or a prism) spans, or None."""
    if task is None:
        return None
    if hasattr(task, "depth"):
        return float(task.depth[0]), float(task.depth[1])
    return float(task.lower[2]), float(task.upper[2])


def radial_extent(sl: PlanarSet, start: np.ndarray, angles: np.ndarray,
                  reach: float) -> np.ndarray:
    """Along each ray from ``start``, the distance to the farthest certified point of
    the slice (0 when the ray misses it)."""
    import shapely

    shape = sl.shape
    out = np.zeros(len(angles))
    if shape.is_empty:
        return out
    for k, theta in enumerate(angles):
        end = start + reach * np.array([np.cos(theta), np.sin(theta)])
        hit = shape.intersection(shapely.LineString([start, end]))
        if hit.is_empty:
            continue
        pts = shapely.get_coordinates(hit)
        out[k] = float(np.max(np.linalg.norm(pts - start, axis=1)))
    return out


def _outlines(sl: PlanarSet) -> list[np.ndarray]:
    """The outer boundary of each polygon of a slice's union (pieces merged)."""
    if sl.status.value != "certified" or not sl.area:
        return []
    shape = sl.shape
    return [np.asarray(g.exterior.coords)[:-1] for g in getattr(shape, "geoms", [shape])
            if g.area > 0]


def _wireframe(ax: Any, outline: np.ndarray, z0: float, z1: float, **style: Any) -> None:
    """A prism's edges: the outline at both depths and the verticals at its corners."""
    label = style.pop("label", None)
    for i, z in enumerate((z0, z1)):
        ax.plot(outline[:, 0], outline[:, 1], np.full(len(outline), z),
                label=label if i == 0 else None, **style)
    for x, y in outline[:-1]:
        ax.plot([x, x], [y, y], [z0, z1], **style)


def shown_slices(series: SliceSeries,
                 depths: Sequence[float]) -> list[tuple[float, PlanarSet, Any]]:
    """The slices at ``depths`` (of the series), each with its colour (shallow to deep)."""
    lo, hi = depths[0], depths[-1]
    return [(z, series.at(z), depth_color(z, lo, hi)) for z in depths]


def region_plot(series: SliceSeries, depths: Sequence[float], *, method: str,
                start: Sequence[float], reach: float, task: Any = None,
                box: BoxAnswer | None = None, ax: Any = None) -> Any:
    """The slices of ``series`` at ``depths`` stacked in 3-D and their envelope over every
    slice of the series (rays from the start's vertical, ``reach`` m long), the
    requirement region ``task`` and the largest ``box``; depth points down."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if ax is None:
        fig = new_figure(constrained=False)
        ax = fig.add_subplot(projection="3d")
        fig.subplots_adjust(left=0.0, right=0.95, bottom=0.04, top=0.93)
    lo, hi = depths[0], depths[-1]
    extent: list[np.ndarray] = []
    for z, sl, color in shown_slices(series, depths):
        for v in _outlines(sl):
            ax.add_collection3d(Poly3DCollection(
                [np.column_stack([v, np.full(len(v), z)])], facecolors=[color], alpha=0.45,
                edgecolors=[color], linewidths=0.8))
            extent.append(v)
    start = np.asarray(start, dtype=float)
    angles = np.linspace(0.0, 2.0 * np.pi, ENVELOPE_RAYS + 1)
    radii = np.array([radial_extent(sl, start[:2], angles, reach) for sl in series.slices])
    X = start[0] + radii * np.cos(angles)[None, :]
    Y = start[1] + radii * np.sin(angles)[None, :]
    Z = np.repeat(series.depths[:, None], len(angles), axis=1)
    color = method_style(method)["color"]
    ax.plot_surface(X, Y, Z, color=color, alpha=0.12, linewidth=0, shade=False)
    for k in range(0, ENVELOPE_RAYS, ENVELOPE_RAYS // 8):
        ax.plot(X[:, k], Y[:, k], Z[:, k], color=color, linewidth=0.6, alpha=0.6)
    handles: list[Any] = [Patch(facecolor=colormap()(0.4), alpha=0.45,
                                label=f"certified slices ({method}), {len(depths)} depths"),
                          Patch(facecolor=color, alpha=0.2, label="envelope (visual aid)")]
    outline, spans = task_outline(task), task_depths(task)
    if outline is not None and spans is not None:
        _wireframe(ax, outline, *spans, color=TASK_COLOR, linewidth=1.4, linestyle=":")
        handles.append(Line2D([], [], color=TASK_COLOR, linestyle=":",
                              label=f"requirement: {task.describe()}"))
        extent.append(outline[:, :2])
    if box is not None and box.lower is not None and box.upper is not None:
        (x0, y0, z0), (x1, y1, z1) = box.lower, box.upper
        square = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]])
        _wireframe(ax, square, z0, z1, color=BOX_COLOR, linewidth=1.2, linestyle="--")
        handles.append(Line2D([], [], color=BOX_COLOR, linestyle="--",
                              label=f"largest box, volume {box.area:.4g} m³"))
    ax.plot([start[0]], [start[1]], [start[2]], marker="o", color="black", markersize=5,
            linestyle="none")
    handles.append(Line2D([], [], marker="o", color="black", linestyle="none",
                          label=f"start ({start[0]:g}, {start[1]:g}, {start[2]:g})"))
    if extent:
        pts = np.vstack(extent)
        pad = 0.08 * float(np.ptp(pts, axis=0).max() or 0.1)
        ax.set_xlim(pts[:, 0].min() - pad, pts[:, 0].max() + pad)
        ax.set_ylim(pts[:, 1].min() - pad, pts[:, 1].max() + pad)
    z_lo = min(lo, *(spans or (lo,)))
    z_hi = max(hi, *(spans or (hi,)))
    ax.set_zlim(z_hi, z_lo)             # depth points down
    ax.set_xlabel("$x_d$ (m)")
    ax.set_ylabel("$y_d$ (m)")
    ax.set_zlabel("$z_d$ (m, down)")
    ax.view_init(elev=18, azim=-58)
    ax.set_title(f"Certified slices and their envelope ({method} method)")
    ax.legend(handles=handles, loc="upper left", fontsize=7)
    return ax


def slices_plot(series: SliceSeries, depths: Sequence[float], *, method: str,
                start: Sequence[float], task: Any = None, ax: Axes | None = None) -> Axes:
    """The slices of ``series`` at ``depths`` seen from above, coloured by depth, and the
    requirement region's x-y outline."""
    ax = plane_axes(ax)
    extent: list[np.ndarray] = []
    for z, sl, color in shown_slices(series, depths):
        area = "unbounded" if sl.area is None else f"area {sl.area:.4g} m²"
        plot_region(sl, ax, label=f"$z_d$ = {z:g} m: {area}", fill=False, color=color,
                    linewidth=1.5)
        extent += region_pieces(sl)
    outline = task_outline(task)
    if outline is not None:
        plot_outline(outline, "requirement region (x-y outline)", ax)
        extent.append(outline)
    x0, y0 = start[:2]
    plot_start((x0, y0), ax)
    set_limits(ax, [*extent, np.array([x0, y0])])
    ax.set_title(f"Certified slices seen from above ({method} method)")
    ax.legend(loc="upper left")
    return ax


def area_axes(ax: Axes | None = None) -> Axes:
    """``ax``, or a new figure's axes for certified x-y area against set-point depth."""
    if ax is not None:
        return ax
    ax = new_figure().add_subplot()
    ax.set_xlabel(DEPTH_LABEL)
    ax.set_ylabel("certified x-y area (m²)")
    return ax


def plot_areas(series: SliceSeries, marked: Sequence[float], ax: Axes | None = None,
               **style: Any) -> Axes:
    """The area of each slice of ``series`` against its depth, dots at the ``marked``
    depths (the listed ones)."""
    ax = area_axes(ax)
    ax.plot(series.depths, series.areas, **style)
    marks = [series.at(z).area for z in marked]
    ax.plot(marked, [np.nan if a is None else a for a in marks], linestyle="none",
            marker="o", markersize=3.5, color=style.get("color"))
    return ax


def _finish_areas(ax: Axes, tops: Sequence[float], title: str, start_depth: float,
                  task: Any) -> Axes:
    ax.set_title(title)
    ax.axvline(start_depth, color="black", linewidth=0.8, linestyle=(0, (1, 2)),
               label=f"start depth {start_depth:g} m")
    spans = task_depths(task)
    if spans is not None:
        ax.axvspan(*spans, color=TASK_COLOR, alpha=0.08, linewidth=0,
                   label=f"requirement depths [{spans[0]:g}, {spans[1]:g}] m")
    finite = [t for t in tops if np.isfinite(t)]
    ax.set_ylim(0.0, 1.25 * max(finite) if finite and max(finite) > 0 else 1.0)
    ax.legend(loc="lower left", fontsize=8)
    return ax


def _top(series: SliceSeries) -> float:
    return float(np.nanmax(series.areas)) if len(series.areas) else 0.0


def methods_plot(curves: Sequence[tuple[str, SliceSeries | None]], marked: Sequence[float], *,
                 report_method: str, start_depth: float, task: Any = None,
                 ax: Axes | None = None) -> Axes:
    """Certified x-y area against depth of every bound method (``(method, series)`` of
    ``curves``; a method without a series is left out), dots at the ``marked`` depths,
    the start depth and the requirement's depths marked."""
    ax = area_axes(ax)
    tops = []
    for name, series in curves:
        if series is not None:
            plot_areas(series, marked, ax, linewidth=1.8,
                       label=name + (" (report)" if name == report_method else ""),
                       **method_style(name))
            tops.append(_top(series))
    return _finish_areas(ax, tops, "Certified x-y area by set-point depth, per bound method",
                         start_depth, task)


def levels_plot(levels: Sequence[DisturbanceLevel], marked: Sequence[float], *, method: str,
                start_depth: float, task: Any = None, ax: Axes | None = None) -> Axes:
    """Certified x-y area against depth of ``method`` at several disturbance bounds (a
    level without a series is left out)."""
    ax = area_axes(ax)
    n = len(levels)
    tops = []
    for i, lv in enumerate(levels):
        if lv.series is None:
            continue
        f = ", ".join(f"{v:g}" for v in lv.force)
        own = " (the file's bound)" if lv.is_file_level else ""
        plot_areas(lv.series, marked, ax, color=level_color(i, n),
                   linewidth=2.6 if lv.is_file_level else 1.4, label=f"|d| ≤ ({f}) N{own}")
        tops.append(_top(lv.series))
    return _finish_areas(ax, tops, f"Certified x-y area vs disturbance bound ({method} method)",
                         start_depth, task)


def validation_plot(regions: Sequence[VolumeSet], validation: Validation, *, switching: str,
                    fig: Figure | None = None) -> Figure:
    """At each depth of a simulated-safe boundary, one panel: the certified slices of
    ``regions``, the boundary and the simulated set-points at that depth."""
    v = validation
    fig = new_figure() if fig is None else fig
    panels = fig.subplots(2, 2).ravel()
    handles: dict[str, Any] = {}
    for ax, b in zip(panels, v.slices, strict=False):
        ax.set_aspect("equal", adjustable="datalim")
        for region in regions:
            name = region.method.name
            plot_region(region.slice(b.depth), ax, label=f"certified ({name})", fill=False,
                        linewidth=1.2, **method_style(name))
        at = v.samples[np.abs(v.samples[:, 2] - b.depth) <= 1e-12] if v.samples.size \
            else np.zeros((0, 3))
        if len(at):
            ax.plot(at[:, 0], at[:, 1], linestyle="none", marker=".", markersize=2,
                    color=SAMPLE_COLOR, label="simulated certified set-points")
        ring = np.vstack([b.vertices, b.vertices[:1]])
        ax.plot(ring[:, 0], ring[:, 1], color="black", linewidth=1.4,
                label="simulated-safe boundary")
        if b.failures_beyond.size:
            ax.plot(b.failures_beyond[:, 0], b.failures_beyond[:, 1], linestyle="none",
                    marker="x", markersize=3, color=TASK_COLOR, alpha=0.6,
                    label="failing set-points just beyond it")
        failed = v.failed[np.abs(v.failed[:, 2] - b.depth) <= 1e-12] if v.failed.size \
            else np.zeros((0, 3))
        ax.plot(failed[:, 0], failed[:, 1], linestyle="none", marker="X", markersize=8,
                color=TASK_COLOR, label="certified set-points that failed")
        ax.set_title(f"$z_d$ = {b.depth:g} m: simulated-safe area {b.area:.4g} m²",
                     fontsize=9)
        ax.tick_params(labelsize=7)
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, handle)
    for ax in panels[len(v.slices):]:
        ax.axis("off")
    legend_axes = panels[-1] if len(v.slices) < len(panels) else panels[0]
    legend_axes.legend(list(handles.values()), list(handles), loc="center", fontsize=8,
                       title=f"{v.n_failed} of {v.n_points} simulated set-points failed")
    kind = switching.replace("_", " ")
    fig.suptitle(f"Validation by adversarial simulation ({kind} switching)", fontsize=11)
    return fig
