"""Is a task region certified?  Exact: no solver is involved.

A convex piece contains a set exactly when it contains the set's vertices
(and a multilinear x-y-z piece a box-like part when it contains its top and
bottom faces), and the union of pieces contains a task region R exactly when
each piece P_σ contains R ∩ Q_σ (:mod:`certify.sets.base`).  So R is certified
iff

.. math::

    \\max_{σ}\\; \\max_{v \\in \\operatorname{vert}(R ∩ Q_σ)}\\;
    \\max_r\\; (a_r · v − b_r) ≤ ε,

over the unit rows (a_r, b_r) of piece σ, ε the feasibility tolerance.  The
rows are the set's own (a slice's at its depth), never a method looked up
again.  A negative answer carries a witness: a set-point of R that the set
does not contain.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from certify.problem import Problem
from certify.queries.answer import Answer, as_list, as_set
from certify.sets import CertifiedSet
from certify.shapes import TaskRegion
from certify.tolerance import CERTIFY_TOL, CHECK_TOL
from certify.vocabulary import Status

#: Fractions of the way toward the part's other vertices tried for a witness.
WITNESS_STEPS = (0.0, 1e-9, 1e-7, 1e-5, 1e-3, 1e-2, 0.1, 0.5)


@dataclass(frozen=True, kw_only=True, eq=False)
class ContainsAnswer(Answer):
    """Whether ``task`` lies inside the certified set.

    ``violation`` is the largest excess (m) of a condition over the task (≤ 0
    when certified; None where the task meets an orthant of which nothing is
    certified, so that there is no boundary to measure to); ``clearance``, when
    certified, how far the task clears the set's boundary
    (:meth:`~certify.sets.CertifiedSet.clearance`); ``witness`` a set-point of
    the task outside the set, when the answer is negative and one was found.
    """

    kind: ClassVar[str] = "contains"
    task: TaskRegion
    certified: bool
    violation: float | None
    clearance: float | None = None
    witness: np.ndarray | None = None

    @property
    def margin(self) -> float | None:
        """The clearance when certified, else −violation (m): positive exactly
        when the task is certified."""
        if self.certified:
            return self.clearance
        return None if self.violation is None else -self.violation

    def payload(self) -> dict[str, Any]:
        return {"certified": self.certified, "region_tested": self.task.as_dict(),
                "violation": self.violation, "clearance": self.clearance,
                "witness": as_list(self.witness)}

    def check(self) -> bool:
        if self.certified:
            # Independent of the vertex test: point membership on a grid of the task,
            # and of the grid moved by the clearance (less a hair) along each
            # in-plane axis.
            points = self.task.sample_points()
            if not np.all(self.region.contains_points(points, CHECK_TOL)):
                return False
            if self.clearance is None:
                return False
            if not np.isfinite(self.clearance):
                return True                 # an unbounded set around the task
            for axis in range(min(points.shape[1], 2)):
                for sign in (-1.0, 1.0):
                    moved = points.copy()
                    moved[:, axis] += sign * self.clearance * (1 - 1e-6)
                    if not np.all(self.region.contains_points(moved, CHECK_TOL)):
                        return False
            return True
        if self.witness is None:
            return self.region.violation(self.task) > CERTIFY_TOL
        return bool(self.task.contains_points(self.witness)[0]
                    and not self.region.contains_points(self.witness)[0])

    def summary(self) -> str:
        verdict = "certified" if self.certified else "NOT certified"
        return f"{self.task.describe()}: {verdict} ({self.method} method)"


def find_witness(region: CertifiedSet, task: TaskRegion) -> np.ndarray | None:
    """A set-point of ``task`` that ``region`` does not contain, near the vertex
    that breaks a condition the most."""
    worst = None
    for orthant, vertices in region.split(task):
        piece = region.piece(orthant)
        for v in vertices:
            gap = piece.violation(v[None])
            if worst is None or gap > worst[0]:
                worst = (gap, v, vertices)
    if worst is None or worst[0] <= CERTIFY_TOL:
        return None
    _, vertex, vertices = worst
    targets = [vertices.mean(axis=0), *vertices]
    for t in WITNESS_STEPS:
        for target in targets:
            candidate = vertex + t * (target - vertex)
            if task.contains_points(candidate)[0] \
                    and not region.contains_points(candidate)[0]:
                return candidate
    return None


def contains(region: CertifiedSet | Problem, task: TaskRegion) -> ContainsAnswer:
    """Whether every set-point of ``task`` is certified.

    Parameters
    ----------
    region : CertifiedSet
        Of any kind; a slice is tested against its own conditions.
    task : Box, Polygon or Prism
    """
    region = as_set(region)
    gap = region.violation(task)
    ok = bool(gap <= CERTIFY_TOL)
    # A distance to the rows of a piece that holds nothing is no distance.
    empty_part = not ok and any(region.piece(q).is_empty for q, _ in region.split(task))
    measured = float(gap) if np.isfinite(gap) and not empty_part else None
    return ContainsAnswer(
        status=Status.CERTIFIED if ok else Status.NOT_CERTIFIED, region=region,
        how="vertices of the task region clipped to each orthant, tested against that "
            "orthant's tension conditions",
        task=task, certified=ok, violation=measured,
        clearance=region.clearance(task) if ok else None,
        witness=None if ok else find_witness(region, task))
