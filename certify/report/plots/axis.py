"""Drawing one-axis certified sets (kinds ``"x"``, ``"y"``, ``"z"``), in the spirit of
the seed paper's Figs. 3 and 4: the certified set-points drawn along the axis.

Each figure has two panels sharing the axis: above, one bar per method (or
disturbance level) over its certified interval(s); below, the certified lower
bound on every cable's tension over small intervals along the axis
(:class:`certify.report.axis.TensionProfile`).  Only the report's finite window
of the axis is drawn: an unbounded interval ends in an arrow at the window's
edge, labelled "unbounded".

The figures (:func:`region_plot`, :func:`levels_plot`, :func:`validation_plot`)
take ``axes=None`` (a new figure then: the two panels, see :func:`axis_axes`)
and return the two axes they drew on.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.report.axis import AxisWindow, TensionProfile
from certify.report.markup import intervals_text
from certify.report.plots.style import (
    LIMIT_COLOR,
    TASK_COLOR,
    level_color,
    method_style,
    new_figure,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from certify.problem import TensionLimits
    from certify.report.facts import DisturbanceLevel
    from certify.report.validation import Validation
    from certify.sets import IntervalSet

#: The two panels of a figure: the bars above, the tension bound below.
Panels = tuple["Axes", "Axes"]


def axis_label(window: AxisWindow) -> str:
    if window.name == "z":
        return "set-point depth $z_d$ (m, positive down)"
    return f"set-point ${window.name}_d$ (m)"


def axis_axes(window: AxisWindow, axes: Panels | None = None) -> Panels:
    """``axes``, or a new figure's two panels over ``window``: bars above, the tension
    bound below, sharing the axis."""
    if axes is not None:
        return axes
    fig = new_figure()
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=[1.0, 1.25])
    bottom.set_xlabel(axis_label(window))
    bottom.set_ylabel("certified min. tension (N)")
    top.set_xlim(window.lower, window.upper)
    top.grid(True, axis="x")
    top.grid(False, axis="y")
    return top, bottom


def plot_bars(intervals: Sequence[tuple[float, float]], row: float, window: AxisWindow,
              ax: Axes | None = None, *, color: Any, width: float, text: str | None,
              linestyle: str = "-") -> Axes:
    """One row of bars: each interval clipped to the window, an arrow at the window's
    edge where it is unbounded; ``text`` written above the row."""
    ax = axis_axes(window)[0] if ax is None else ax
    span = window.upper - window.lower
    head = 0.045 * span
    for lo, hi in intervals:
        a, b = window.clip(lo, hi)
        if not b >= a:
            continue
        a_bar = a + head if not np.isfinite(lo) else a
        b_bar = b - head if not np.isfinite(hi) else b
        ax.plot([a_bar, b_bar], [row, row], color=color, linewidth=width,
                solid_capstyle="butt", linestyle=linestyle)
        for end, edge, sign in ((hi, window.upper, 1.0), (lo, window.lower, -1.0)):
            if np.isfinite(end):
                continue
            ax.annotate("", xy=(edge, row), xytext=(edge - sign * 1.2 * head, row),
                        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 0,
                                    "mutation_scale": 2.2 * width + 6, "shrinkA": 0,
                                    "shrinkB": 0})
    if text is not None:
        ax.text(window.lower + 0.01 * span, row - 0.22, text, ha="left", va="bottom",
                fontsize=7, color="#222222")
    return ax


def set_rows(ax: Axes, labels: Sequence[str]) -> Axes:
    """Name the rows of bars, first at the top."""
    ax.set_yticks(range(len(labels)), labels)
    ax.set_ylim(len(labels) - 0.5, -0.85)
    return ax


def bar_text(intervals: Sequence[tuple[float, float]]) -> str:
    """What a bar is, written above it: the intervals, and "unbounded" when one is."""
    text = intervals_text(intervals) + (" m" if intervals else "")
    if any(not (np.isfinite(lo) and np.isfinite(hi)) for lo, hi in intervals):
        text += ": unbounded, drawn to the edge of the axis"
    return text


def plot_task(task: Any, row: float, window: AxisWindow, axes: Panels | None = None) -> bool:
    """The requirement interval as a dotted bar in row ``row`` and shaded below; False
    (nothing drawn) when there is none."""
    if task is None:
        return False
    top, bottom = axis_axes(window, axes)
    lo, hi = float(task.lower[0]), float(task.upper[0])
    top.plot([lo, hi], [row, row], color=TASK_COLOR, linewidth=2.2, linestyle=":")
    top.text(lo, row - 0.22, task.describe(), ha="left", va="bottom", fontsize=7,
             color=TASK_COLOR)
    bottom.axvspan(lo, hi, color=TASK_COLOR, alpha=0.07, linewidth=0)
    return True


def plot_start(start: float, window: AxisWindow, rows: int,
               axes: Panels | None = None) -> Panels:
    """The start: a dotted line across both panels and a dot on each of ``rows`` bars."""
    axes = axis_axes(window, axes)
    top, bottom = axes
    for ax in (top, bottom):
        ax.axvline(start, color="black", linewidth=0.7, linestyle=(0, (1, 2)))
    top.plot([start] * rows, range(rows), marker="o", color="black", linestyle="none",
             markersize=4, zorder=5)
    bottom.plot([], [], marker="o", color="black", linestyle="none", markersize=4,
                label=f"start {window.name}_0 = {start:g} (dotted line)")
    return axes


def plot_profile(profile: TensionProfile | None, ax: Axes | None = None, *, color: Any,
                 label: str | None, linestyle: str = "-", linewidth: float = 1.6) -> Axes:
    """The cells' bounds as a step line, broken between cells that do not touch."""
    ax = new_figure().add_subplot() if ax is None else ax
    if profile is None or not len(profile.bound):
        return ax
    xs: list[float] = []
    ys: list[float] = []
    for k in range(len(profile.bound)):
        if k and profile.lower[k] > profile.upper[k - 1] + 1e-12:
            xs.append(np.nan)
            ys.append(np.nan)
        xs += [profile.lower[k], profile.upper[k]]
        ys += [profile.bound[k], profile.bound[k]]
    ax.plot(xs, ys, color=color, linestyle=linestyle, linewidth=linewidth, label=label)
    return ax


def plot_tension_limits(limits: TensionLimits, ax: Axes | None = None) -> Axes:
    """The problem's tension minimum (and maximum) as horizontal lines."""
    ax = new_figure().add_subplot() if ax is None else ax
    ax.axhline(limits.minimum, color=LIMIT_COLOR, linewidth=1.0, linestyle="--",
               label=f"tension minimum {limits.minimum:g} N")
    if limits.maximum is not None:
        ax.axhline(limits.maximum, color=LIMIT_COLOR, linewidth=1.0, linestyle="-.",
                   label=f"tension maximum {limits.maximum:g} N")
    return ax


def _finish(axes: Panels, title: str) -> Panels:
    top, bottom = axes
    top.set_title(title)
    handles, labels = bottom.get_legend_handles_labels()
    more, more_labels = top.get_legend_handles_labels()
    handles, labels = handles + more, labels + more_labels
    bottom.legend(handles, labels, loc="best", fontsize=7, ncols=2 if len(handles) > 6 else 1)
    return axes


def region_plot(regions: Sequence[IntervalSet], profiles: Sequence[TensionProfile | None],
                window: AxisWindow, *, report_method: str, start: float, task: Any,
                limits: TensionLimits, axes: Panels | None = None) -> Panels:
    """Every method's certified interval(s) (``report_method``'s thick), and the certified
    tension bound along the axis (``profiles``, one per region)."""
    axes = axis_axes(window, axes)
    top, bottom = axes
    labels = []
    for row, (region, profile) in enumerate(zip(regions, profiles, strict=True)):
        name = region.method.name
        style = method_style(name)
        main = name == report_method
        plot_bars(region.intervals, row, window, top, color=style["color"],
                  width=9 if main else 5, text=bar_text(region.intervals))
        plot_profile(profile, bottom, color=style["color"], label=name,
                     linestyle=style["linestyle"], linewidth=2.2 if main else 1.5)
        labels.append(name + (" (report)" if main else ""))
    if plot_task(task, len(labels), window, axes):
        labels.append("requirement")
    plot_start(start, window, len(regions), axes)
    plot_tension_limits(limits, bottom)
    set_rows(top, labels)
    return _finish(axes, f"Certified set-points along {window.name} "
                         "and the certified tension bound")


def levels_plot(levels: Sequence[DisturbanceLevel], window: AxisWindow, *, method: str,
                force_axes: Sequence[int], start: float, task: Any, limits: TensionLimits,
                axes: Panels | None = None) -> Panels:
    """The certified interval(s) and tension bound of ``method`` at several disturbance
    bounds (their components ``force_axes`` in the labels)."""
    axes = axis_axes(window, axes)
    top, bottom = axes
    n = len(levels)
    labels = []
    for row, lv in enumerate(levels):
        color = level_color(row, n)
        f = ", ".join(f"{lv.force[j]:g}" for j in force_axes)
        own = " (file)" if lv.is_file_level else ""
        plot_bars(lv.region.intervals, row, window, top, color=color,
                  width=9 if lv.is_file_level else 5, text=bar_text(lv.region.intervals))
        plot_profile(lv.profile, bottom, color=color, label=f"|d| ≤ {f} N{own}",
                     linewidth=2.4 if lv.is_file_level else 1.4)
        labels.append(f"{f} N{own}")
    if plot_task(task, len(labels), window, axes):
        labels.append("requirement")
    plot_start(start, window, n, axes)
    plot_tension_limits(limits, bottom)
    set_rows(top, labels)
    return _finish(axes, f"Certified set-points vs disturbance bound ({method} method)")


def validation_plot(regions: Sequence[IntervalSet], profiles: Sequence[TensionProfile | None],
                    validation: Validation, window: AxisWindow, *, start: float,
                    limits: TensionLimits, switching: str,
                    axes: Panels | None = None) -> Panels:
    """Certified intervals, the simulated-safe interval, and simulated minimum tensions
    against the certified lower bound (``switching``: the semantics, for the title)."""
    v = validation
    axes = axis_axes(window, axes)
    top, bottom = axes
    labels = []
    for row, (region, profile) in enumerate(zip(regions, profiles, strict=True)):
        name = region.method.name
        style = method_style(name)
        plot_bars(region.intervals, row, window, top, color=style["color"], width=5,
                  text=bar_text(region.intervals))
        plot_profile(profile, bottom, color=style["color"], label=f"certified bound ({name})",
                     linestyle=style["linestyle"], linewidth=1.3)
        index = next((i for i, mv in enumerate(v.per_method) if mv.method == name), None)
        if index is not None:
            pts, tens = v.samples_of(index)
            top.plot(pts[:, 0], np.full(len(pts), row), linestyle="none", marker="|",
                     markersize=7, color="#333333", alpha=0.6,
                     label="simulated set-points" if row == 0 else None)
            bottom.plot(pts[:, 0], tens, linestyle="none", marker=".", markersize=4,
                        color=style["color"], label=f"simulated min. tension ({name})")
        labels.append(name)
    interval = v.interval
    row = len(labels)
    if interval is not None and not interval.start_fails:
        lo = -np.inf if interval.lower_never_fails and interval.lower <= window.lower \
            else interval.lower
        hi = np.inf if interval.upper_never_fails and interval.upper >= window.upper \
            else interval.upper
        shown = f"simulated-safe: [{interval.lower:.4g}, {interval.upper:.4g}] m"
        if interval.lower_never_fails or interval.upper_never_fails:
            shown += " (a side never failed up to its search cap: a floor)"
        plot_bars([(lo, hi)], row, window, top, color="black", width=4, text=shown)
        labels.append("simulated-safe")
    if v.boundary_failures.size:
        pts = v.boundary_failures[:, 0]
        pts = pts[(pts >= window.lower) & (pts <= window.upper)]
        top.plot(pts, np.full(len(pts), row), linestyle="none", marker="x", color=TASK_COLOR,
                 markersize=6, label="failing set-points just beyond it")
    if v.failed.size:
        top.plot(v.failed[:, 0], np.full(len(v.failed), row), linestyle="none", marker="X",
                 markersize=9, color=TASK_COLOR,
                 label=f"certified set-points that failed ({v.n_failed})")
    plot_start(start, window, len(regions), axes)
    plot_tension_limits(limits, bottom)
    set_rows(top, labels)
    kind = switching.replace("_", " ")
    return _finish(axes, f"Validation by adversarial simulation ({kind} switching)")
