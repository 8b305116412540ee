"""Drawing the robot itself: its cable layout seen from above.

:func:`layout_plot` draws the base points, the platform points with the
platform at the start, the six cables between them (numbered), the centre of
mass and the static workspace (where the platform can rest with every cable
in tension, :func:`certify.bounds.core.static_workspace_corners`).
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import TYPE_CHECKING

import numpy as np

from certify.bounds.core import static_workspace_corners
from certify.report.plots.style import SAMPLE_COLOR, TASK_COLOR, new_figure
from certify.robot import cable_points

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from certify.problem import Problem

BASE_COLOR = "#1f3b73"
PLATFORM_COLOR = "#2ca02c"


def layout_key(problem: Problem) -> Hashable:
    """Everything :func:`layout_plot` draws from: problems with equal keys have equal
    drawings (the static workspace is the robot's)."""
    return ("layout", problem.robot, tuple(problem.motion.start))


def layout_plot(problem: Problem, ax: Axes | None = None) -> Axes:
    """Top view (x right, y up) of ``problem``'s robot with the platform at the start."""
    from matplotlib.patches import Polygon

    if ax is None:
        ax = new_figure().add_subplot()
    base, platform = cable_points(problem.robot)
    start = np.asarray(problem.motion.start, dtype=float)
    held = platform[:, :2] + start[:2]
    workspace = static_workspace_corners(problem)
    if len(workspace) >= 3:
        ax.add_patch(Polygon(workspace, closed=True, facecolor="#dddddd", edgecolor="gray",
                             linewidth=0.8, label="static workspace"))
    for i in range(6):
        ax.plot([base[i, 0], held[i, 0]], [base[i, 1], held[i, 1]], color=SAMPLE_COLOR,
                linewidth=0.8, zorder=2)
        mid = 0.5 * (base[i, :2] + held[i])
        ax.annotate(str(i + 1), mid, fontsize=7, color="#333333", ha="center", va="center",
                    bbox={"boxstyle": "circle,pad=0.15", "fc": "white", "ec": "none"})
    ax.scatter(base[:, 0], base[:, 1], marker="s", s=36, color=BASE_COLOR, zorder=3,
               label="base points")
    ring = np.vstack([held, held[:1]])
    ax.plot(ring[:, 0], ring[:, 1], color=PLATFORM_COLOR, linewidth=0.6, alpha=0.6)
    ax.scatter(held[:, 0], held[:, 1], marker="o", s=24, color=PLATFORM_COLOR, zorder=3,
               label="platform points (platform at the start)")
    com = np.asarray(problem.robot.center_of_mass[:2]) + start[:2]
    ax.scatter([com[0]], [com[1]], marker="+", s=60, color=TASK_COLOR, zorder=4,
               label="centre of mass")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("The robot from above (z down)")
    ax.legend(loc="upper left")
    return ax
