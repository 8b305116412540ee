"""The certified set of an x-y-z motion: pieces in R³, reported by slices.

With the depth moving, N_i = z n_i·e + (n_i·(x, y) + a) G is bilinear in the
states, and the worst case over a method's vertices is multilinear in the
set-point (x_d, y_d, z_d) within one orthant: for a fixed z_d the certified
(x_d, y_d) are again a union of polygons (a *slice*,
:class:`certify.sets.planar.PlanarSet` with a depth), and a box of set-points
in one orthant is certified exactly when its top and bottom faces are
(:meth:`VolumePiece.violation`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np

from certify.bounds import Orthant, QuadrantBounds
from certify.conditions import condition_rows
from certify.sets.base import CertifiedSet, Piece
from certify.sets.planar import PlanarSet
from certify.tolerance import CERTIFY_TOL
from certify.vocabulary import Status

#: Depths, across the depth range, searched for a certified set-point before an
#: x-y-z set is called empty.
WITNESS_DEPTHS = 33


def shown_depths(depth_range: tuple[float, float], start_depth: float,
                 count: int = 7) -> np.ndarray:
    """Depths to show: across the depth range, or about the start depth z_0 (from
    z_0/2 to 2 z_0) where the range is wider or unbounded."""
    lo, hi = depth_range
    return np.linspace(max(lo, 0.5 * start_depth), min(hi, 2.0 * start_depth), count)


def witness_depths(depth_range: tuple[float, float], start_depth: float) -> np.ndarray:
    """The depths searched for a certified set-point of an x-y-z set: the start
    depth first, then the shown depths, then :data:`WITNESS_DEPTHS` across the
    range (to 2 z_0 where it is unbounded)."""
    lo, hi = depth_range
    span_hi = hi if np.isfinite(hi) else max(2.0 * start_depth, lo)
    grid = np.linspace(lo, span_hi, WITNESS_DEPTHS)
    return np.concatenate([[start_depth], shown_depths(depth_range, start_depth), grid])


@dataclass(frozen=True, eq=False)
class VolumePiece(Piece):
    """The certified set-points of one octant of x-y-z motion."""

    @property
    def depth_range(self) -> tuple[float, float]:
        return self.problem.motion.depth_range

    @property
    def is_empty(self) -> bool:
        """Not decided per octant; see :attr:`VolumeSet.status`."""
        return False

    @property
    def is_bounded(self) -> bool:
        return bool(np.isfinite(self.depth_range[1]))

    @property
    def measure(self) -> None:
        return None

    def contains(self, points: np.ndarray, tol: float = CERTIFY_TOL) -> np.ndarray:
        """Each set-point (n, 3) tested against the linear conditions of this octant
        at its own depth, so that the tolerance is a distance (m), as in
        :meth:`violation`."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        z_lo, z_hi = self.depth_range
        ok = np.all(np.asarray(self.orthant) * (pts - self.start) >= -tol, axis=1)
        ok &= (pts[:, 2] >= z_lo) & (pts[:, 2] <= z_hi)
        for depth in np.unique(pts[ok, 2]):
            at = ok & (pts[:, 2] == depth)
            A, b = condition_rows(self.problem, self.bounds.at_depth(float(depth)))
            if len(b):
                ok[at] = np.all(pts[at, :2] @ A.T <= b + tol, axis=1)
        return ok

    def violation(self, vertices: np.ndarray) -> float:
        """Multilinear conditions: the box-like part is certified iff its faces at
        its smallest and largest depth are; each face is tested against the
        linear conditions of this octant at that depth."""
        verts = np.atleast_2d(vertices)
        worst = -np.inf
        for depth in np.unique(verts[:, 2]):
            face = verts[verts[:, 2] == depth, :2]
            A, b = condition_rows(self.problem, self.bounds.at_depth(float(depth)))
            if len(b):
                worst = max(worst, float(np.max(face @ A.T - b)))
        return worst


@dataclass(frozen=True, eq=False)
class VolumeSet(CertifiedSet):
    """The set-points a bound method certifies for an x-y-z motion."""

    dimension: ClassVar[int] = 3
    measure_name: ClassVar[str] = "volume"
    measure_unit: ClassVar[str] = "m^3"

    @property
    def compares_pieces(self) -> bool:
        return False

    def make_piece(self, orthant: Orthant, bounds: QuadrantBounds) -> VolumePiece:
        return VolumePiece(orthant, bounds, self.problem, self.start)

    @property
    def depth_range(self) -> tuple[float, float]:
        return self.problem.motion.depth_range

    def slice(self, depth: float) -> PlanarSet:
        """The certified (x_d, y_d) at set-point depth z_d = ``depth``: a union of
        four polygons (empty outside the motion's depth range).  At exactly the start
        depth the z axis starts on its sliding surface and is held there: the slice is
        the x-y motion's set, which holds what either vertical octant certifies there
        under ideal sliding."""
        return self._plane(float(depth), 0)

    def face(self, depth: float, sigma_z: int) -> PlanarSet:
        """The (x_d, y_d) that the octants of vertical direction ``sigma_z`` (+1 down,
        −1 up) certify at z_d = ``depth``: what the face at ``depth`` of a 3-D box on
        that side must lie in (its conditions are multilinear within the octant)."""
        return self._plane(float(depth), int(sigma_z))

    def _plane(self, depth: float, octant_z: int) -> PlanarSet:
        # one set per depth and side: the summary, the largest box, the area curves
        # and the report ask for the same depths, and a set computes its pieces once
        key = (depth, octant_z)
        if key not in self._planes:
            self._planes[key] = PlanarSet(self.problem, self.method, depth=depth,
                                          octant_z=octant_z)
        return self._planes[key]

    @cached_property
    def _planes(self) -> dict[tuple[float, int], PlanarSet]:
        return {}

    def contains_points(self, points: np.ndarray, tol: float = CERTIFY_TOL) -> np.ndarray:
        """As for every set, except at exactly the start depth, where the answer is the
        slice's (:meth:`slice`)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        inside = super().contains_points(pts, tol)
        at_start = pts[:, 2] == self.problem.motion.start[2]
        if at_start.any():
            inside[at_start] = self.slice(float(self.problem.motion.start[2])).contains_points(
                pts[at_start, :2], tol)
        return inside

    def slices(self, depths: np.ndarray) -> list[tuple[float, PlanarSet]]:
        return [(float(z), self.slice(float(z))) for z in depths]

    def default_depths(self, count: int = 7) -> np.ndarray:
        """Depths to show: across the depth range, or about the start when unbounded."""
        return shown_depths(self.depth_range, self.problem.motion.start[2], count)

    def witness_depths(self) -> np.ndarray:
        """The depths searched for a certified set-point (:func:`witness_depths`)."""
        return witness_depths(self.depth_range, self.problem.motion.start[2])

    @cached_property
    def witness(self) -> np.ndarray | None:
        """A certified set-point, or None when no slice at :meth:`witness_depths` holds
        one (the set is then reported empty: nothing is certified there)."""
        lo, hi = self.depth_range
        for z in self.witness_depths():
            if not lo <= z <= hi:
                continue
            for piece in self.slice(float(z)).nonempty_pieces:
                if len(piece.vertices):
                    xy = piece.vertices.mean(axis=0)
                    witness = np.array([xy[0], xy[1], float(z)])
                    if self.contains_points(witness)[0]:
                        return witness
        return None

    @cached_property
    def status(self) -> Status:
        """EMPTY when no certified set-point is found (:attr:`witness`); UNBOUNDED when
        the depth range is (the set is then reported by slices); else CERTIFIED."""
        if self.witness is None:
            return Status.EMPTY
        if not np.isfinite(self.depth_range[1]):
            return Status.UNBOUNDED
        return Status.CERTIFIED

    @property
    def measure(self) -> None:
        """Volumes are not reported; see :meth:`slice`."""
        return None
