"""Is a task region certified?  Exact: no solver is involved.

A convex piece contains a set exactly when it contains the set's vertices,
and the union of pieces contains a task region R exactly when each piece
P_σ contains R ∩ Q_σ (:mod:`certify.region`).  So R is certified iff

.. math::

    \\max_{σ}\\; \\max_{v \\in \\operatorname{vert}(R ∩ Q_σ)}\\;
    \\max_r\\; (a_r · v − b_r) ≤ 0,

over the rows (a_r, b_r) of piece σ, each of unit norm.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from certify.bounds import BoundMethod, QuadrantBounds, get_method
from certify.conditions import tension_rows
from certify.polytope import FEASIBILITY_TOL, normalise_rows
from certify.problem import Problem
from certify.queries._answer import Answer
from certify.region import CertifiedRegion, split_by_quadrant
from certify.shapes import Box, TaskRegion
from certify.status import Status


def violation(problem: Problem, task: TaskRegion,
              method: str | BoundMethod | None = None) -> float:
    """The largest distance (m) by which a vertex of R ∩ Q_σ breaks a row of P_σ.

    ≤ 0 means ``task`` is certified.  Uses the unpruned rows, so it needs no
    vertex enumeration and is cheap enough for bisection over parameters.  For
    an x-y-z motion the conditions are multilinear in the set-point within an
    orthant, so a part is certified iff its top and bottom faces lie in the
    slices at their depths; the distance is then measured within those slices.
    """
    bound_method = (method if isinstance(method, BoundMethod)
                    else get_method(method or problem.method))
    worst = -np.inf
    for quadrant, vertices in split_by_quadrant(task, problem.motion.start_set_point):
        bounds = bound_method(problem, quadrant)
        if problem.motion.dimension == 3:
            for depth in np.unique(vertices[:, 2]):
                face = vertices[vertices[:, 2] == depth, :2]
                worst = max(worst, _row_violation(problem, bounds.at_depth(float(depth)), face))
        else:
            worst = max(worst, _row_violation(problem, bounds, vertices))
    return worst


def _row_violation(problem: Problem, bounds: QuadrantBounds, vertices: np.ndarray) -> float:
    A_t, b_t = tension_rows(problem, bounds)
    A, b = normalise_rows(np.vstack([bounds.A_extra, A_t]),
                          np.concatenate([bounds.b_extra, b_t]))
    return float(np.max(vertices @ A.T - b))


@dataclass(frozen=True, kw_only=True, eq=False)
class ContainsAnswer(Answer):
    """Whether ``task`` lies inside the certified region."""

    kind: ClassVar[str] = "contains"
    task: TaskRegion
    certified: bool
    violation: float

    def payload(self) -> dict[str, Any]:
        return {"certified": self.certified, "region_tested": self.task.as_dict(),
                "violation": self.violation}

    def check(self) -> bool:
        # Independent of the vertex test: dense sample of the task region.
        if isinstance(self.task, Box) and self.task.dimension != 2:
            axes = [np.linspace(lo, hi, 11) for lo, hi in self.task.bounds]
            grid = np.stack(np.meshgrid(*axes), -1).reshape(-1, len(axes))
            return bool(np.all(self.region.contains_points(grid))) if self.certified else True
        if self.task.dimension != 2:
            return True
        shape = self.task.to_shapely()
        xmin, ymin, xmax, ymax = shape.bounds
        g = np.stack(np.meshgrid(np.linspace(xmin, xmax, 41), np.linspace(ymin, ymax, 41)),
                     -1).reshape(-1, 2)
        import shapely

        inside = shapely.contains_xy(shape.buffer(1e-12), g[:, 0], g[:, 1])
        sampled = bool(np.all(self.region.contains_points(g[inside])))
        return sampled if self.certified else True

    def summary(self) -> str:
        verdict = "certified" if self.certified else "NOT certified"
        return f"{self.task.describe()}: {verdict} ({self.method} method)"


def contains(region: CertifiedRegion | Problem, task: TaskRegion) -> ContainsAnswer:
    """Whether every set-point of ``task`` is certified.

    Parameters
    ----------
    region : CertifiedRegion or Problem
    task : Box or Polygon
    """
    if isinstance(region, Problem):
        from certify.workspace import certified_set

        region = certified_set(region)
    gap = violation(region.problem, task, region.method.name)
    ok = gap <= FEASIBILITY_TOL
    return ContainsAnswer(
        status=Status.CERTIFIED if ok else Status.NOT_CERTIFIED, region=region,
        how="vertices of the task region clipped to each quadrant, tested against that "
            "quadrant's tension conditions",
        task=task, certified=ok, violation=gap)
