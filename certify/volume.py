"""The certified set of an x-y-z motion, as slices at fixed depths.

With the depth moving, N_i = z n_i·e + (n_i·(x, y) + a) G is bilinear in the
states, and the worst case over a method's vertices is multilinear in the
set-point (x_d, y_d, z_d) within one orthant: for a fixed z_d the certified
(x_d, y_d) are again a union of polytopes (a *slice*), and a box of set-points
in one orthant is certified exactly when its top and bottom faces are
(:func:`certify.queries.membership.violation`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from certify.bounds import QUADRANTS, BoundMethod, Orthant, assumptions_for, get_method, orthants
from certify.conditions import numerator_at, numerator_limits
from certify.polytope import FEASIBILITY_TOL
from certify.problem import Motion, Problem
from certify.region import CertifiedRegion, build_piece
from certify.shapes import TaskRegion
from certify.split import split_by_orthant
from certify.status import Status


def depth_orthant(problem: Problem, depth: float) -> int:
    """σ_z of set-points at ``depth``: +1 at or below the start, −1 above it."""
    return 1 if depth >= problem.motion.start[2] else -1


@dataclass(frozen=True, eq=False)
class VolumeRegion:
    """The set-points a bound method certifies for an x-y-z motion."""

    problem: Problem
    method: BoundMethod

    @property
    def assumptions(self) -> tuple[str, ...]:
        """The method's assumptions and the switching semantics its bounds cover."""
        return assumptions_for(self.method, self.problem.switching.describe())

    @property
    def depth_range(self) -> tuple[float, float]:
        return self.problem.motion.depth_range

    def slice(self, depth: float) -> CertifiedRegion:
        """The certified (x_d, y_d) at set-point depth z_d = ``depth``, a union of four
        polytopes (empty outside the motion's depth range)."""
        sigma_z = depth_orthant(self.problem, depth)
        full = self.method

        def bound(problem: Problem, quadrant: Orthant):  # type: ignore[no-untyped-def]
            return full(self.problem, (*quadrant, sigma_z)).at_depth(depth)

        sliced = BoundMethod(full.name, full.summary, full.assumptions, bound)
        x0, y0, _ = self.problem.motion.start
        plane = replace(self.problem, motion=Motion("xy", (x0, y0, float(depth))))
        pieces = tuple(build_piece(plane, sliced, q) for q in QUADRANTS)
        return CertifiedRegion(plane, sliced, pieces)

    def slices(self, depths: np.ndarray) -> list[tuple[float, CertifiedRegion]]:
        return [(float(z), self.slice(float(z))) for z in depths]

    def default_depths(self, count: int = 7) -> np.ndarray:
        """Depths to show: across the depth range, or about the start when unbounded."""
        z0 = self.problem.motion.start[2]
        lo, hi = self.depth_range
        lo = max(lo, 0.5 * z0)
        hi = min(hi, 2.0 * z0)
        return np.linspace(lo, hi, count)

    @cached_property
    def status(self) -> Status:
        """UNBOUNDED when the depth range is (the set is then reported by slices)."""
        if not np.isfinite(self.depth_range[1]):
            return Status.UNBOUNDED
        return Status.CERTIFIED

    @property
    def area(self) -> None:
        """Volumes are not reported; see :meth:`slice`."""
        return None

    def contains_points(self, points: np.ndarray) -> np.ndarray:
        """Whether each set-point (n, 3) is certified, by exact evaluation."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        inside = np.zeros(len(pts), dtype=bool)
        start = self.problem.motion.start_set_point
        z_lo, z_hi = self.depth_range
        for q in orthants(3):
            member = np.all(np.asarray(q) * (pts - start) >= -FEASIBILITY_TOL, axis=1)
            member &= (pts[:, 2] >= z_lo) & (pts[:, 2] <= z_hi)
            if not member.any():
                continue
            bounds = self.method(self.problem, q)
            sub = pts[member]
            ok = np.all(sub @ bounds.A_extra.T <= bounds.b_extra + FEASIBILITY_TOL, axis=1)
            tau_lo, tau_hi = numerator_limits(self.problem, bounds)
            for phase in bounds.phases:
                n = numerator_at(self.problem, phase.vertices_at(sub))
                ok &= np.all(n.min(axis=1) >= tau_lo - 1e-9, axis=1)
                ok &= np.all(n.max(axis=1) <= tau_hi + 1e-9, axis=1)
            inside[np.flatnonzero(member)[ok]] = True
        return inside

    def split(self, task: TaskRegion) -> list[tuple[Orthant, np.ndarray]]:
        return split_by_orthant(task, self.problem.motion.start_set_point)


def certified_volume(problem: Problem, method: str | None = None) -> VolumeRegion:
    """The certified set of an x-y-z motion."""
    return VolumeRegion(problem, get_method(method or problem.method))
