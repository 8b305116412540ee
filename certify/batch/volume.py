"""x-y-z designs at once: each octant's own bounds, and its conditions at the task
region's depths.

An x-y-z set compares no alternatives (:attr:`certify.sets.VolumeSet.compares_pieces`):
each octant's piece is the method's own bounds.  Its tension conditions are
multilinear in the set-point and linear in (x_d, y_d) at a fixed depth, so a part
of the task region in one octant is certified exactly when its faces at its
smallest and largest depth are (:meth:`certify.sets.volume.VolumePiece.violation`):

.. math::  \\max_{z ∈ \\{z_{lo}, z_{hi}\\}} \\max_{v ∈ F_z} \\max_r (a_r(z) · v − b_r(z)) ≤ 0,

with the rows a_r(z) · (x_d, y_d) ≤ b_r(z) of the octant's bounds at depth z
(:meth:`certify.batch.stacked.StackedBounds.at_depth`) and F_z the face's
vertices: every design at once.  The tension bounds over the task are
:func:`certify.queries.margin`'s: N_i from the same rows' numerators at the faces'
vertices, L_i/d over the positions the three-axis states take at the part's
vertices.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from certify.batch.methods import Axes, paper_bounds, phase_bounds, tight_bounds
from certify.batch.stacked import Designs, StackedBounds, condition_rows
from certify.batch.task import MARGIN, Face, excess, tension_bounds, verdicts
from certify.bounds import Orthant, orthants
from certify.sets.split import split_by_orthant
from certify.shapes import TaskRegion
from certify.tolerance import CERTIFY_TOL

#: The axes of an x-y-z motion.
XYZ: Axes = (0, 1, 2)

#: Each method's own bounds (:attr:`certify.bounds.BoundMethod.bound`).
OWN_BOUNDS: dict[str, Callable[[Designs, Axes, Orthant], StackedBounds]] = {
    "paper": paper_bounds, "tight": tight_bounds, "phase": phase_bounds}


@dataclass(frozen=True)
class VolumeAnswers:
    """The task region's answers for n x-y-z designs.

    Attributes
    ----------
    excess : ndarray (n,)
        The largest excess (m) of a condition over the task: ≤ 0 certifies it.
    min_tension, tension_status : ndarray (n,) or None
        :func:`certify.queries.margin`'s bound (NaN for none) and status, when asked.
    decided : ndarray (n,) of bool
        False where the single-problem path must answer instead: a bound it refuses
        or decides within rounding in any octant, a coefficient out of range, a
        verdict within :data:`~certify.batch.task.MARGIN` of its threshold.
    """

    excess: np.ndarray
    min_tension: np.ndarray | None
    tension_status: np.ndarray | None
    decided: np.ndarray

    @property
    def contained(self) -> np.ndarray:
        """(n,): the task region certified."""
        return self.excess <= CERTIFY_TOL


def without_depth_row(at: StackedBounds) -> tuple[StackedBounds, np.ndarray]:
    """An octant's bounds at a depth without its z reach row, and that row's room b_z
    (n,): at a fixed depth the row reads 0 ≤ b_z, which holds everywhere (b_z ≥ 0)
    or nowhere (b_z < 0, the depth beyond the reach), as the single path reads it
    (:func:`certify.polytope.normalise_rows`: dropped, or a contradictory pair).  Its
    b_z is the single path's to the bit (the same operations on the same numbers:
    (D̄ + σz_0) − σz_d), so even at a range's end, where it is 0 up to rounding, the
    two read it alike; the generic test for a row without a set-point term
    (:data:`~certify.batch.stacked.TRIVIAL_MARGIN`) would leave such a face to the
    single path."""
    return (replace(at, A_extra=at.A_extra[:, :2], b_extra=at.b_extra[:, :2]),
            at.b_extra[:, 2])


def slice_bounds(designs: Designs, method: str, depth: float, side: int,
                 every: dict[Orthant, StackedBounds] | None = None,
                 ) -> list[tuple[StackedBounds, np.ndarray]]:
    """Per x-y quadrant, the bounds that certify (x_d, y_d) at ``depth``, and the room
    their z reach row leaves there (:func:`without_depth_row`): side ±1, the
    downward or upward octants' at that depth (``every``: those octants' bounds,
    when already computed); side 0, the x-y motion's own, the slice at the start
    depth (:meth:`certify.sets.VolumeSet.slice`), with no z row (room ∞)."""
    out = []
    for q in orthants(2):
        if side == 0:
            out.append((OWN_BOUNDS[method](designs, (0, 1), q), np.full(len(designs), np.inf)))
        else:
            octant = (every[(*q, side)] if every is not None
                      else OWN_BOUNDS[method](designs, XYZ, (*q, side)))
            out.append(without_depth_row(octant.at_depth(float(depth))))
    return out


def octant_bounds(designs: Designs, method: str) -> dict[Orthant, StackedBounds]:
    """The method's own bounds of every octant (``certify check`` validates each)."""
    return {q: OWN_BOUNDS[method](designs, XYZ, q) for q in orthants(3)}


def task_answers(designs: Designs, task: TaskRegion, method: str,
                 tension: bool = True, margin: bool = True) -> VolumeAnswers:
    """Whether ``task`` is certified for each x-y-z design by ``method`` (and, with
    ``tension``, the certified bound on every cable's tension over it), from the
    rows at the depths of each part's faces; ``margin`` False: an excess within
    :data:`~certify.batch.task.MARGIN` of 0 is decided too (a search checks its
    own)."""
    n = len(designs)
    every = octant_bounds(designs, method)
    decided = np.ones(n, dtype=bool)
    for bounds in every.values():
        decided &= ~bounds.unsettled
    parts = split_by_orthant(task, designs.start[0])
    if not parts:
        decided[:] = False
    worst = np.full(n, -np.inf)
    tension_parts: list[tuple[StackedBounds, list[Face], np.ndarray]] = []
    for q, vertices in parts:
        bounds = every[q]
        # the binding corners need a positive depth; a reach without room is the
        # single path's
        decided &= (np.all(bounds.reach > 0, axis=1)
                    & (bounds.position_lo[:, 2] + designs.depth_offset > 0))
        faces: list[Face] = []
        for depth in np.unique(vertices[:, 2]):
            at, room = without_depth_row(bounds.at_depth(float(depth)))
            rows = condition_rows(designs, at)
            face = vertices[vertices[:, 2] == depth, :2]
            decided &= ~rows.defective
            worst = np.maximum(worst, np.where(room < 0, np.inf, excess(rows, face)))
            faces.append((rows, face))
        tension_parts.append((bounds, faces, vertices))
    if margin:
        decided &= np.abs(worst - CERTIFY_TOL) > MARGIN
    value = status = None
    if tension and parts:
        value, status, close = tension_bounds(designs, tension_parts)
        decided &= ~close
    elif tension:
        value, status = np.full(n, np.nan), verdicts(np.zeros(n, dtype=bool))
    return VolumeAnswers(worst, value, status, decided)
