"""Figures of a one-axis report (kinds ``"x"``, ``"y"``, ``"z"``), in the spirit of
the seed paper's Figs. 3 and 4: the certified set-points drawn along the axis.

Each figure has two panels sharing the axis: above, one bar per method (or
disturbance level) over its certified interval(s); below, the certified lower
bound on every cable's tension over small intervals along the axis
(:class:`certify.report.axis.TensionProfile`).  Only the report's finite window
of the axis is drawn: an unbounded interval ends in an arrow at the window's
edge, labelled "unbounded".
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.report.axis import AxisWindow, TensionProfile, intervals_text
from certify.report.facts import ReportFacts
from certify.report.plots import FIGSIZE, METHOD_STYLES

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

TASK_COLOR = "#d62728"


def axis_label(window: AxisWindow) -> str:
    if window.name == "z":
        return "set-point depth $z_d$ (m, positive down)"
    return f"set-point ${window.name}_d$ (m)"


def _new_figure(window: AxisWindow) -> tuple[Figure, Axes, Axes]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGSIZE, dpi=100, layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=[1.0, 1.25])
    bottom.set_xlabel(axis_label(window))
    bottom.set_ylabel("certified min. tension (N)")
    top.set_xlim(window.lower, window.upper)
    top.grid(True, axis="x")
    top.grid(False, axis="y")
    return fig, top, bottom


def _bar(ax: Axes, intervals: Sequence[tuple[float, float]], row: float, window: AxisWindow,
         color: Any, width: float, text: str | None, linestyle: str = "-") -> None:
    """One row of bars: each interval clipped to the window, an arrow at the window's
    edge where it is unbounded; ``text`` written above the row."""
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


def _rows(ax: Axes, labels: Sequence[str]) -> None:
    ax.set_yticks(range(len(labels)), labels)
    ax.set_ylim(len(labels) - 0.5, -0.85)


def bar_text(intervals: Sequence[tuple[float, float]]) -> str:
    """What a bar is, written above it: the intervals, and "unbounded" when one is."""
    text = intervals_text(intervals) + (" m" if intervals else "")
    if any(not (np.isfinite(lo) and np.isfinite(hi)) for lo, hi in intervals):
        text += ": unbounded, drawn to the edge of the axis"
    return text


def _task(ax: Axes, bottom: Axes, facts: ReportFacts, row: float) -> bool:
    task = facts.problem.requirements.region
    if task is None:
        return False
    lo, hi = float(task.lower[0]), float(task.upper[0])
    ax.plot([lo, hi], [row, row], color=TASK_COLOR, linewidth=2.2, linestyle=":")
    ax.text(lo, row - 0.22, task.describe(), ha="left", va="bottom", fontsize=7,
            color=TASK_COLOR)
    bottom.axvspan(lo, hi, color=TASK_COLOR, alpha=0.07, linewidth=0)
    return True


def _start(ax: Axes, bottom: Axes, facts: ReportFacts, rows: int) -> None:
    x0 = float(facts.problem.motion.start_set_point[0])
    name = facts.window.name if facts.window else "x"
    for axes in (ax, bottom):
        axes.axvline(x0, color="black", linewidth=0.7, linestyle=(0, (1, 2)))
    ax.plot([x0] * rows, range(rows), marker="o", color="black", linestyle="none",
            markersize=4, zorder=5)
    bottom.plot([], [], marker="o", color="black", linestyle="none", markersize=4,
                label=f"start {name}_0 = {x0:g} (dotted line)")


def _profile(ax: Axes, profile: TensionProfile | None, color: Any, label: str | None,
             linestyle: str = "-", linewidth: float = 1.6) -> None:
    """The cells' bounds as a step line, broken between cells that do not touch."""
    if profile is None or not len(profile.bound):
        return
    xs: list[float] = []
    ys: list[float] = []
    for k in range(len(profile.bound)):
        if k and profile.lower[k] > profile.upper[k - 1] + 1e-12:
            xs.append(np.nan)
            ys.append(np.nan)
        xs += [profile.lower[k], profile.upper[k]]
        ys += [profile.bound[k], profile.bound[k]]
    ax.plot(xs, ys, color=color, linestyle=linestyle, linewidth=linewidth, label=label)


def _limits(bottom: Axes, facts: ReportFacts) -> None:
    limits = facts.problem.tension_limits
    bottom.axhline(limits.minimum, color="#555555", linewidth=1.0, linestyle="--",
                   label=f"tension minimum {limits.minimum:g} N")
    if limits.maximum is not None:
        bottom.axhline(limits.maximum, color="#555555", linewidth=1.0, linestyle="-.",
                       label=f"tension maximum {limits.maximum:g} N")


def _finish(fig: Figure, top: Axes, bottom: Axes, title: str) -> Figure:
    top.set_title(title)
    handles, labels = bottom.get_legend_handles_labels()
    more, more_labels = top.get_legend_handles_labels()
    handles, labels = handles + more, labels + more_labels
    bottom.legend(handles, labels, loc="best", fontsize=7, ncols=2 if len(handles) > 6 else 1)
    return fig


def region_figure(facts: ReportFacts) -> Figure:
    """Every method's certified interval(s), and the certified tension bound along the axis."""
    window = facts.window
    assert window is not None
    fig, top, bottom = _new_figure(window)
    labels = []
    for row, m in enumerate(facts.methods):
        style = METHOD_STYLES.get(m.name, {"color": "gray", "linestyle": "-"})
        main = m is facts.main
        _bar(top, m.region.intervals, row, window, style["color"], 9 if main else 5,
             bar_text(m.region.intervals))
        _profile(bottom, m.profile, style["color"], f"{m.name}", style["linestyle"],
                 2.2 if main else 1.5)
        labels.append(m.name + (" (report)" if main else ""))
    if _task(top, bottom, facts, len(labels)):
        labels.append("requirement")
    _start(top, bottom, facts, len(facts.methods))
    _limits(bottom, facts)
    _rows(top, labels)
    return _finish(fig, top, bottom, f"Certified set-points along {window.name} "
                                     "and the certified tension bound")


def disturbance_figure(facts: ReportFacts) -> Figure:
    """The main method's certified interval(s) and tension bound at several disturbance
    bounds."""
    from matplotlib import colormaps

    window = facts.window
    assert window is not None
    fig, top, bottom = _new_figure(window)
    cmap = colormaps["viridis"]
    n = len(facts.levels)
    labels = []
    axes = [j for j in range(3) if any(lv.force[j] for lv in facts.levels)] or [window.axis]
    for row, lv in enumerate(facts.levels):
        color = cmap(0.85 * row / max(n - 1, 1))
        f = ", ".join(f"{lv.force[j]:g}" for j in axes)
        own = " (file)" if lv.is_file_level else ""
        _bar(top, lv.region.intervals, row, window, color, 9 if lv.is_file_level else 5,
             bar_text(lv.region.intervals))
        _profile(bottom, lv.profile, color, f"|d| ≤ {f} N{own}",
                 linewidth=2.4 if lv.is_file_level else 1.4)
        labels.append(f"{f} N{own}")
    if _task(top, bottom, facts, len(labels)):
        labels.append("requirement")
    _start(top, bottom, facts, n)
    _limits(bottom, facts)
    _rows(top, labels)
    return _finish(fig, top, bottom, f"Certified set-points vs disturbance bound "
                                     f"({facts.main.name} method)")


def validation_figure(facts: ReportFacts) -> Figure:
    """Certified intervals, the simulated-safe interval, and simulated minimum tensions
    against the certified lower bound."""
    v, window = facts.validation, facts.window
    assert window is not None
    fig, top, bottom = _new_figure(window)
    labels = []
    for row, m in enumerate(facts.methods):
        style = METHOD_STYLES.get(m.name, {"color": "gray", "linestyle": "-"})
        _bar(top, m.region.intervals, row, window, style["color"], 5,
             bar_text(m.region.intervals))
        _profile(bottom, m.profile, style["color"], f"certified bound ({m.name})",
                 style["linestyle"], 1.3)
        index = next((i for i, mv in enumerate(v.per_method) if mv.method == m.name), None)
        if index is not None:
            pts, tens = v.samples_of(index)
            top.plot(pts[:, 0], np.full(len(pts), row), linestyle="none", marker="|",
                     markersize=7, color="#333333", alpha=0.6,
                     label="simulated set-points" if row == 0 else None)
            bottom.plot(pts[:, 0], tens, linestyle="none", marker=".", markersize=4,
                        color=style["color"], label=f"simulated min. tension ({m.name})")
        labels.append(m.name)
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
        _bar(top, [(lo, hi)], row, window, "black", 4, shown)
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
    _start(top, bottom, facts, len(facts.methods))
    _limits(bottom, facts)
    _rows(top, labels)
    kind = facts.problem.switching.kind.replace("_", " ")
    return _finish(fig, top, bottom, f"Validation by adversarial simulation ({kind} switching)")


MAKERS = {"region": region_figure, "disturbance": disturbance_figure}
