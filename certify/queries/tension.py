"""Certified bounds on every cable's tension over a task region.

With t_i = m q_i/(6 a z) N_i (reference page) and the states of each phase
in conv{v_j(p)}, for set-points p ∈ R ∩ Q_σ

.. math::

    N_i ≥ \\underline N_i =
    \\min_{σ, j, v ∈ \\operatorname{vert}(R ∩ Q_σ)} N_i(v_j(v)),

exact because N_i ∘ v_j is affine in p (multilinear for x-y-z motion, whose
extremes over a box are at its corners).  The ratio q_i/z varies with the
pose; over the box B holding every state's position, it lies between its
extremes on B (:func:`certify.conditions.length_over_depth`).  Hence

.. math::

    t_i ≥ \\frac{m}{6 a} \\begin{cases}
    \\min_B (q_i/z)\\, \\underline N_i & \\underline N_i ≥ 0 \\\\
    \\max_B (q_i/z)\\, \\underline N_i & \\underline N_i < 0,
    \\end{cases}

and the upper bound likewise.  The states are the pieces' own bounds (a
slice's at its depth).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from certify.bounds import Phase, QuadrantBounds
from certify.conditions import length_over_depth, numerator_at
from certify.problem import Problem
from certify.queries.answer import Answer, as_set
from certify.robot import tension_model, tensions_closed_form
from certify.sets import CertifiedSet
from certify.shapes import TaskRegion
from certify.tolerance import CERTIFY_TOL
from certify.vocabulary import Status

#: Relative slack when re-measuring tensions against the certified bounds.
TENSION_RTOL = 1e-9


@dataclass(frozen=True, kw_only=True, eq=False)
class MarginAnswer(Answer):
    """Certified bounds on every cable's tension over ``task``, and the cables attaining
    them.  ``max_tension`` is given when the problem sets a maximum."""

    kind: ClassVar[str] = "margin"
    task: TaskRegion
    min_tension: float | None
    cable: int | None
    per_cable: tuple[float, ...] | None
    max_tension: float | None = None
    max_cable: int | None = None
    limits: tuple[float, float | None] = (0.0, None)

    @property
    def lower_margin(self) -> float | None:
        """Certified minimum minus the required minimum (N)."""
        return None if self.min_tension is None else self.min_tension - self.limits[0]

    @property
    def upper_margin(self) -> float | None:
        """Required maximum minus the certified maximum (N), when a maximum is set."""
        if self.max_tension is None or self.limits[1] is None:
            return None
        return self.limits[1] - self.max_tension

    def payload(self) -> dict[str, Any]:
        return {"min_tension": self.min_tension, "cable": self.cable,
                "per_cable": None if self.per_cable is None else list(self.per_cable),
                "max_tension": self.max_tension, "max_cable": self.max_cable,
                "tension_limits": {"min": self.limits[0], "max": self.limits[1]},
                "lower_margin": self.lower_margin, "upper_margin": self.upper_margin,
                "region_tested": self.task.as_dict()}

    def check(self) -> bool:
        region = self.region
        if self.min_tension is None:
            # No number: a negative answer, the task leaving the rows the method's
            # bounds need.
            leaves = any(bool(np.any(v @ region.piece(q).bounds.A_extra.T
                                     > region.piece(q).bounds.b_extra + CERTIFY_TOL))
                         for q, v in region.split(self.task))
            return self.status is Status.NOT_CERTIFIED and leaves
        # Tensions in closed form at every state vertex of sample set-points of
        # the task must respect the certified bounds.
        points = self.task.sample_points(5)
        robot = region.problem.robot
        for q, _ in region.split(self.task):
            bounds = region.piece(q).bounds
            here = points[np.all(np.asarray(q) * (points - region.start) >= 0, axis=1)]
            if not len(here):
                continue
            for phase in bounds.phases:
                v = phase.vertices_at(here).reshape(-1, 6)
                t = tensions_closed_form(robot, v[:, :3], v[:, 3:5], v[:, 5])
                slack = TENSION_RTOL * max(1.0, float(np.abs(t).max()))
                if t.min() < self.min_tension - slack:
                    return False
                if self.max_tension is not None and t.max() > self.max_tension + slack:
                    return False
        ok = self.min_tension >= self.limits[0] and (
            self.limits[1] is None or (self.max_tension or 0.0) <= self.limits[1])
        return ok == (self.status is Status.CERTIFIED)

    def summary(self) -> str:
        if self.min_tension is None:
            return f"margin: {self.status.value}"
        text = (f"every cable's tension ≥ {self.min_tension:.6g} N over {self.task.describe()} "
                f"(cable {self.cable} is the tightest)")
        if self.max_tension is not None:
            text += f"; ≤ {self.max_tension:.6g} N (cable {self.max_cable})"
        return f"{text}; {self.status.value}"


def _beyond_reach(bounds: QuadrantBounds, vertices: np.ndarray) -> np.ndarray:
    """Whether the set-points ``vertices`` (..., T, d) leave the reach rows the
    method's bounds need, per stack of T (...)."""
    return np.any(vertices @ bounds.A_extra.T > bounds.b_extra + CERTIFY_TOL, axis=(-2, -1))


def _phase_tensions(problem: Problem, phase: Phase,
                    vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper bounds (N) on every cable's tension over ``phase``'s states
    at each stack of set-points ``vertices`` (k, T, d): (k, 6) each.

    t = m (L/d) N/s: N_i bounded over the state vertices, L_i/d over the box of
    their positions (:func:`certify.conditions.length_over_depth`), the extremes
    pairing L/d with N's sign."""
    robot = problem.robot
    k, _, d = vertices.shape
    states = phase.vertices_at(vertices.reshape(-1, d)).reshape(k, -1, 6)
    n = numerator_at(problem, states)
    n_min, n_max = n.min(axis=1), n.max(axis=1)
    ratio_lo, ratio_hi = length_over_depth(robot, states[..., :3].min(axis=1),
                                           states[..., :3].max(axis=1))
    per_newton = robot.mass / tension_model(robot).scale
    return (per_newton * (np.where(n_min >= 0, ratio_lo, ratio_hi) * n_min),
            per_newton * (np.where(n_max >= 0, ratio_hi, ratio_lo) * n_max))


def margin(region: CertifiedSet | Problem, task: TaskRegion) -> MarginAnswer:
    """Certified bounds (N) on every cable's tension over set-points of ``task``, all
    admissible disturbances and the whole motion.

    Returns status CERTIFIED when the bounds respect the problem's tension
    limits (by default: every cable stays in tension), NOT_CERTIFIED
    otherwise, or when the task leaves the rows the method's bounds need (the
    reach caps; then no number is given).
    """
    region = as_set(region)
    problem = region.problem
    limits = problem.tension_limits
    lower = np.full(6, np.inf)
    upper = np.full(6, -np.inf)
    how = ("N_i bounded exactly over the task region's vertices per orthant and the "
           "method's state vertices; cable lengths and depth bounded over the box of "
           "visited positions")
    for orthant, vertices in region.split(task):
        bounds = region.piece(orthant).bounds
        if _beyond_reach(bounds, vertices):
            return MarginAnswer(status=Status.NOT_CERTIFIED, region=region, how=how, task=task,
                                min_tension=None, cable=None, per_cable=None,
                                limits=(limits.minimum, limits.maximum))
        for phase in bounds.phases:
            low, high = _phase_tensions(problem, phase, vertices[None])
            lower = np.minimum(lower, low[0])
            upper = np.maximum(upper, high[0])
    cable = int(np.argmin(lower))
    value = float(lower[cable])
    ok = value >= limits.minimum
    max_value = max_cable = None
    if limits.maximum is not None:
        max_cable = int(np.argmax(upper)) + 1
        max_value = float(upper[max_cable - 1])
        ok = ok and max_value <= limits.maximum
    return MarginAnswer(
        status=Status.CERTIFIED if ok else Status.NOT_CERTIFIED, region=region,
        how=how, task=task, min_tension=value, cable=cable + 1,
        per_cable=tuple(float(t) for t in lower), max_tension=max_value, max_cable=max_cable,
        limits=(limits.minimum, limits.maximum))


def interval_margins(region: CertifiedSet, lower: np.ndarray,
                     upper: np.ndarray) -> tuple[np.ndarray, tuple[int | None, ...]]:
    """:func:`margin` over each interval [lower_k, upper_k] of a one-axis motion, all
    at once: its certified minimum tension (N; NaN where :func:`margin` gives no
    number) and the tightest cable (None there).

    The same formulation, cell by cell: each interval's parts on either side of the
    start, the method's state vertices at their ends, N_i and L_i/d bounded over
    the states' positions; only the loop over intervals is vectorised.
    """
    c0 = np.asarray(lower, dtype=float).reshape(-1)
    c1 = np.asarray(upper, dtype=float).reshape(-1)
    m = len(c0)
    x0 = float(region.start[0])
    lowest = np.full((m, 6), np.inf)
    outside = np.zeros(m, dtype=bool)
    for orthant in region.orthants:
        # the part in the closed orthant, where it has length (split_by_orthant)
        lo = np.maximum(c0, x0) if orthant[0] > 0 else c0
        hi = c1 if orthant[0] > 0 else np.minimum(c1, x0)
        rows = np.flatnonzero(hi > lo)
        if not len(rows):
            continue
        bounds = region.piece(orthant).bounds
        ends = np.column_stack([lo[rows], hi[rows]])[..., None]            # (k, 2, 1)
        outside[rows] |= _beyond_reach(bounds, ends)
        for phase in bounds.phases:
            low, _ = _phase_tensions(region.problem, phase, ends)
            lowest[rows] = np.minimum(lowest[rows], low)
    cables = np.argmin(lowest, axis=1)
    value = np.where(outside, np.nan, lowest[np.arange(m), cables])
    return value, tuple(None if out else int(c) + 1 for out, c in zip(outside, cables,
                                                                      strict=True))
