"""The certified lower bound on every cable's tension over a task region.

With t_i = m q_i/(6 a z_c) N_i (reference page) and the states of each phase
in conv{v_j(p)}, for set-points p ∈ R ∩ Q_σ

.. math::

    N_i ≥ \\underline N_i =
    \\min_{σ, j, v ∈ \\operatorname{vert}(R ∩ Q_σ)} w_i · v_j(v) + a g,

exact because N_i ∘ v_j is affine in p.  The cable length q_i varies with the
pose; over the box B holding every position any phase allows,
q_i ∈ [\\min_B q_i, \\max_B q_i] (q_i is convex in p: its maximum is at a corner
of B, its minimum at the nearest point of B).  Hence

.. math::

    t_i ≥ \\frac{m}{6 a z_c} \\begin{cases}
    \\min_B q_i\\, \\underline N_i & \\underline N_i ≥ 0 \\\\
    \\max_B q_i\\, \\underline N_i & \\underline N_i < 0.
    \\end{cases}
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from certify.conditions import numerator_weights
from certify.problem import Problem
from certify.queries._answer import Answer
from certify.region import CertifiedRegion, certified_region
from certify.robot import cable_offsets
from certify.shapes import TaskRegion
from certify.status import Status


@dataclass(frozen=True, kw_only=True, eq=False)
class MarginAnswer(Answer):
    """The smallest certified tension over ``task`` and the cable attaining it."""

    kind: ClassVar[str] = "margin"
    task: TaskRegion
    min_tension: float | None
    cable: int | None
    per_cable: tuple[float, ...] | None

    def payload(self) -> dict[str, Any]:
        return {"min_tension": self.min_tension, "cable": self.cable,
                "per_cable": None if self.per_cable is None else list(self.per_cable),
                "region_tested": self.task.as_dict()}

    def summary(self) -> str:
        if self.min_tension is None:
            return f"margin: {self.status.value}"
        return (f"every cable's tension ≥ {self.min_tension:.6g} N over {self.task.describe()} "
                f"(cable {self.cable} is the tightest; {self.status.value})")


def _length_range(offsets: np.ndarray, depth: float, lo: np.ndarray,
                  hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """min and max over the box [lo, hi] (x-y, at depth) of each cable's length."""
    near = np.clip(offsets[:, :2], lo, hi)
    dz2 = (offsets[:, 2] - depth) ** 2
    qmin = np.sqrt(np.sum((offsets[:, :2] - near) ** 2, axis=1) + dz2)
    corners = np.array([[lo[0], lo[1]], [lo[0], hi[1]], [hi[0], lo[1]], [hi[0], hi[1]]])
    d = offsets[:, None, :2] - corners[None]
    qmax = np.sqrt(np.max(np.sum(d**2, axis=2), axis=1) + dz2)
    return qmin, qmax


def margin(region: CertifiedRegion | Problem, task: TaskRegion) -> MarginAnswer:
    """Certified lower bound (N) on every cable's tension over set-points of ``task``,
    all admissible disturbances and the whole motion.

    Returns status CERTIFIED when the bound is ≥ 0 (every cable stays in
    tension), NOT_CERTIFIED when it is negative, or when a method's validity
    rows exclude part of the task (then no number is given).
    """
    if isinstance(region, Problem):
        region = certified_region(region)
    problem = region.problem
    robot = problem.robot
    w, const = numerator_weights(problem)
    offsets = cable_offsets(robot)
    depth = problem.motion.depth
    scale = robot.mass / (6 * robot.base_half_edge * depth)
    lower = np.full(6, np.inf)
    how = ("N_i minimised exactly over the task region's vertices per quadrant and the "
           "method's state vertices; cable lengths bounded over the box of reachable positions")
    for quadrant, vertices in region.split(task):
        bounds = region.method(problem, quadrant)
        if len(bounds.b_extra) and np.any(vertices @ bounds.A_extra.T > bounds.b_extra + 1e-12):
            return MarginAnswer(status=Status.NOT_CERTIFIED, region=region, how=how, task=task,
                                min_tension=None, cable=None, per_cable=None)
        for phase in bounds.phases:
            states = phase.vertices_at(vertices).reshape(-1, 4)
            n_min = (states @ w.T).min(axis=0) + const
            qmin, qmax = _length_range(offsets, depth, states[:, :2].min(axis=0),
                                       states[:, :2].max(axis=0))
            t_min = scale * np.where(n_min >= 0, qmin, qmax) * n_min
            lower = np.minimum(lower, t_min)
    cable = int(np.argmin(lower))
    value = float(lower[cable])
    return MarginAnswer(
        status=Status.CERTIFIED if value >= 0 else Status.NOT_CERTIFIED, region=region,
        how=how, task=task, min_tension=value, cable=cable + 1,
        per_cable=tuple(float(t) for t in lower))
