"""Figures of an x-y-z report, in the spirit of the seed paper's Fig. 5.

- ``region``: the report method's certified slices at the listed depths
  stacked in 3-D, with their envelope (a translucent surface joining the
  slices of the depth grid, drawn along rays from the start's vertical), the
  requirement region and the largest box;
- ``slices``: the same slices seen from above;
- ``methods``: certified x-y area against depth, every bound method;
- ``disturbance``: the same for the report method at several disturbance bounds;
- ``validation``: at the depths of the simulated-safe boundaries, the certified
  slices, the boundary and the simulated set-points.

matplotlib 3-D axes (``projection="3d"``) on a plain :class:`Figure`, Agg only.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.report.facts import ReportFacts, SliceSeries
from certify.report.plots import (
    DPI,
    FIGSIZE,
    METHOD_STYLES,
    _draw_region,
    _limits,
    _new_figure,
    _pieces,
)
from certify.sets import PlanarSet

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

TASK_COLOR = "#d62728"
BOX_COLOR = "#8c564b"
#: Rays of the envelope surface.
ENVELOPE_RAYS = 72
DEPTH_LABEL = "set-point depth $z_d$ (m, positive down)"


def _style(name: str) -> dict[str, Any]:
    return METHOD_STYLES.get(name, {"color": "gray", "linestyle": "-"})


def _footprint(task: Any) -> np.ndarray | None:
    """The requirement region's x-y outline (closed), or None."""
    if task is None:
        return None
    shape = task.base.to_shapely() if hasattr(task, "base") else task.to_shapely()
    return np.asarray(shape.exterior.coords)


def _depths_of(task: Any) -> tuple[float, float] | None:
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


def _shown_slices(facts: ReportFacts,
                  series: SliceSeries) -> list[tuple[float, PlanarSet, Any]]:
    """The report's depths, each with its slice and its colour (shallow to deep)."""
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    shown = facts.depths
    lo, hi = shown[0], shown[-1]
    return [(z, series.at(z), cmap(0.85 * (z - lo) / max(hi - lo, 1e-12))) for z in shown]


def region_figure(facts: ReportFacts) -> Figure:
    """The stacked certified slices and their envelope, in 3-D."""
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    main = facts.main
    series = main.series
    assert series is not None
    fig = Figure(figsize=FIGSIZE, dpi=DPI)
    ax = fig.add_subplot(projection="3d")
    fig.subplots_adjust(left=0.0, right=0.95, bottom=0.04, top=0.93)
    cmap = colormaps["viridis"]
    shown = facts.depths
    lo, hi = shown[0], shown[-1]
    extent: list[np.ndarray] = []
    for z, sl, color in _shown_slices(facts, series):
        for v in _outlines(sl):
            ax.add_collection3d(Poly3DCollection(
                [np.column_stack([v, np.full(len(v), z)])], facecolors=[color], alpha=0.45,
                edgecolors=[color], linewidths=0.8))
            extent.append(v)
    start = np.asarray(facts.problem.motion.start, dtype=float)
    angles = np.linspace(0.0, 2.0 * np.pi, ENVELOPE_RAYS + 1)
    reach = 4.0 * facts.problem.robot.base_half_edge + float(np.abs(start[:2]).max())
    radii = np.array([radial_extent(sl, start[:2], angles, reach) for sl in series.slices])
    X = start[0] + radii * np.cos(angles)[None, :]
    Y = start[1] + radii * np.sin(angles)[None, :]
    Z = np.repeat(series.depths[:, None], len(angles), axis=1)
    color = _style(main.name)["color"]
    ax.plot_surface(X, Y, Z, color=color, alpha=0.12, linewidth=0, shade=False)
    for k in range(0, ENVELOPE_RAYS, ENVELOPE_RAYS // 8):
        ax.plot(X[:, k], Y[:, k], Z[:, k], color=color, linewidth=0.6, alpha=0.6)
    handles: list[Any] = [Patch(facecolor=cmap(0.4), alpha=0.45,
                                label=f"certified slices ({main.name}), {len(shown)} depths"),
                          Patch(facecolor=color, alpha=0.2, label="envelope (visual aid)")]
    task = facts.problem.requirements.region
    outline, depths = _footprint(task), _depths_of(task)
    if outline is not None and depths is not None:
        _wireframe(ax, outline, *depths, color=TASK_COLOR, linewidth=1.4, linestyle=":")
        handles.append(Line2D([], [], color=TASK_COLOR, linestyle=":",
                              label=f"requirement: {task.describe()}"))  # type: ignore[union-attr]
        extent.append(outline[:, :2])
    box = main.box
    if box.lower is not None and box.upper is not None:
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
    z_lo = min(lo, *(depths or (lo,)))
    z_hi = max(hi, *(depths or (hi,)))
    ax.set_zlim(z_hi, z_lo)             # depth points down
    ax.set_xlabel("$x_d$ (m)")
    ax.set_ylabel("$y_d$ (m)")
    ax.set_zlabel("$z_d$ (m, down)")
    ax.view_init(elev=18, azim=-58)
    ax.set_title(f"Certified slices and their envelope ({main.name} method)")
    ax.legend(handles=handles, loc="upper left", fontsize=7)
    return fig


def slices_figure(facts: ReportFacts) -> Figure:
    """The report method's slices at the listed depths, seen from above."""

    series = facts.main.series
    assert series is not None
    fig, ax = _new_figure()
    extent: list[np.ndarray] = []
    for z, sl, color in _shown_slices(facts, series):
        area = "unbounded" if sl.area is None else f"area {sl.area:.4g} m²"
        _draw_region(ax, sl, f"$z_d$ = {z:g} m: {area}", fill=False, color=color,
                     linewidth=1.5)
        extent += _pieces(sl)
    outline = _footprint(facts.problem.requirements.region)
    if outline is not None:
        ax.plot(outline[:, 0], outline[:, 1], color=TASK_COLOR, linewidth=1.8, linestyle=":",
                label="requirement region (x-y outline)")
        extent.append(outline)
    x0, y0 = facts.problem.motion.start[:2]
    ax.plot([x0], [y0], marker="o", color="black", linestyle="none", markersize=6,
            label=f"start ({x0:g}, {y0:g})")
    _limits(ax, [*extent, np.array([x0, y0])])
    ax.set_title(f"Certified slices seen from above ({facts.main.name} method)")
    ax.legend(loc="upper left")
    return fig


def _area_axes() -> tuple[Figure, Axes]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    ax = fig.add_subplot()
    ax.set_xlabel(DEPTH_LABEL)
    ax.set_ylabel("certified x-y area (m²)")
    return fig, ax


def _area_marks(ax: Axes, facts: ReportFacts, tops: Sequence[float]) -> None:
    z0 = float(facts.problem.motion.start[2])
    ax.axvline(z0, color="black", linewidth=0.8, linestyle=(0, (1, 2)),
               label=f"start depth {z0:g} m")
    depths = _depths_of(facts.problem.requirements.region)
    if depths is not None:
        ax.axvspan(*depths, color=TASK_COLOR, alpha=0.08, linewidth=0,
                   label=f"requirement depths [{depths[0]:g}, {depths[1]:g}] m")
    finite = [t for t in tops if np.isfinite(t)]
    ax.set_ylim(0.0, 1.25 * max(finite) if finite and max(finite) > 0 else 1.0)
    ax.legend(loc="lower left", fontsize=8)


def _curve(ax: Axes, series: SliceSeries, shown: Sequence[float], **style: Any) -> float:
    ax.plot(series.depths, series.areas, **style)
    marks = [series.at(z).area for z in shown]
    ax.plot(shown, [np.nan if a is None else a for a in marks], linestyle="none",
            marker="o", markersize=3.5, color=style.get("color"))
    return float(np.nanmax(series.areas)) if len(series.areas) else 0.0


def methods_figure(facts: ReportFacts) -> Figure:
    """Certified x-y area against depth, every bound method."""
    fig, ax = _area_axes()
    tops = []
    for m in facts.methods:
        if m.series is not None:
            tops.append(_curve(ax, m.series, facts.depths, linewidth=1.8,
                               label=f"{m.name}" + (" (report)" if m is facts.main else ""),
                               **_style(m.name)))
    ax.set_title("Certified x-y area by set-point depth, per bound method")
    _area_marks(ax, facts, tops)
    return fig


def disturbance_figure(facts: ReportFacts) -> Figure:
    """Certified x-y area against depth at several disturbance bounds."""
    from matplotlib import colormaps

    fig, ax = _area_axes()
    cmap = colormaps["viridis"]
    n = len(facts.levels)
    tops = []
    for i, lv in enumerate(facts.levels):
        if lv.series is None:
            continue
        f = ", ".join(f"{v:g}" for v in lv.force)
        own = " (the file's bound)" if lv.is_file_level else ""
        tops.append(_curve(ax, lv.series, facts.depths, color=cmap(0.85 * i / max(n - 1, 1)),
                           linewidth=2.6 if lv.is_file_level else 1.4,
                           label=f"|d| ≤ ({f}) N{own}"))
    ax.set_title(f"Certified x-y area vs disturbance bound ({facts.main.name} method)")
    _area_marks(ax, facts, tops)
    return fig


def validation_figure(facts: ReportFacts) -> Figure:
    """At each depth of a simulated-safe boundary: certified slices, the boundary and the
    simulated set-points at that depth."""
    from matplotlib.figure import Figure

    v = facts.validation
    fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    panels = fig.subplots(2, 2).ravel()
    handles: dict[str, Any] = {}
    for ax, b in zip(panels, v.slices, strict=False):
        ax.set_aspect("equal", adjustable="datalim")
        for m in facts.methods:
            sl = m.region.slice(b.depth)
            _draw_region(ax, sl, f"certified ({m.name})", fill=False, linewidth=1.2,
                         **_style(m.name))
        at = v.samples[np.abs(v.samples[:, 2] - b.depth) <= 1e-12] if v.samples.size \
            else np.zeros((0, 3))
        if len(at):
            ax.plot(at[:, 0], at[:, 1], linestyle="none", marker=".", markersize=2,
                    color="#7f7f7f", label="simulated certified set-points")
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
    kind = facts.problem.switching.kind.replace("_", " ")
    fig.suptitle(f"Validation by adversarial simulation ({kind} switching)", fontsize=11)
    return fig


MAKERS = {"region": region_figure, "slices": slices_figure, "methods": methods_figure,
          "disturbance": disturbance_figure}
