"""The task region's questions for many designs at once: how far the conditions
exceed it, and the certified bounds on every cable's tension over it.

Both take the task's parts per orthant (:func:`certify.sets.split.split_by_orthant`)
and each part's rows (:class:`certify.batch.stacked.StackedRows`): one set of rows
per part for x, y, z and x-y motions, one per face of the part for x-y-z motion,
whose conditions are linear in (x_d, y_d) at a fixed depth
(:meth:`certify.batch.stacked.StackedBounds.at_depth`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from certify.batch.stacked import Designs, StackedBounds, StackedRows, length_over_depth
from certify.tolerance import CERTIFY_TOL
from certify.vocabulary import Status

#: A verdict or a convexity test this close (relative) to its threshold is left to
#: the single-problem path.
MARGIN = 1e-11

#: Rows and the set-points they are asked about: (rows, vertices (T, d)).
Face = tuple[StackedRows, np.ndarray]


def verdicts(yes: np.ndarray, otherwise: Status = Status.NOT_CERTIFIED) -> np.ndarray:
    """(n,) of object: ``certified`` where ``yes`` holds, ``otherwise`` elsewhere."""
    return np.where(yes, Status.CERTIFIED.value, otherwise.value).astype(object)


def excess(rows: StackedRows, vertices: np.ndarray) -> np.ndarray:
    """max_r max_v (a_r · v − b_r) over the unit rows and the set-points ``vertices``
    (T, d), per design (n,) (:meth:`certify.sets.base.LinearPiece.violation`): +inf
    where the rows are vacuous."""
    n = rows.A.shape[0]
    part = np.full(n, -np.inf)
    # vertex by vertex: (n, R) at a time, not (n, vertices, R)
    for vertex in np.atleast_2d(vertices):
        value = rows.A[..., 0] * vertex[0]
        for j in range(1, len(vertex)):
            value += rows.A[..., j] * vertex[j]
        value -= rows.b
        part = np.maximum(part, value.max(axis=1, initial=-np.inf))
    return np.where(rows.vacuous, np.inf, part)


def _at(numerators: tuple[np.ndarray, np.ndarray], vertices: np.ndarray) -> np.ndarray:
    """α · p + β (n, 6, W) at each of the set-points ``vertices`` (T, d): (n, 6, W, T)."""
    alpha, beta = numerators
    return alpha @ vertices.T + beta[..., None]


def tension_bounds(designs: Designs,
                   parts: Sequence[tuple[StackedBounds, Sequence[Face], np.ndarray]],
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`certify.queries.margin`'s lower bound on every cable's tension over the
    task's parts, and its verdict; plus where the verdict is too close to call here.

    Each part is (its orthant's bounds, its faces, its vertices): N_i's extremes over
    the states at the faces' set-points, from each face's rows' numerators (phase by
    phase, as the bounds'), and L_i/d over the box of positions the bounds' phases
    take at the part's vertices.  No number where a vertex leaves the reach rows
    (beyond :data:`~certify.tolerance.CERTIFY_TOL`).
    """
    n = len(designs)
    lower = np.full((n, 6), np.inf)
    upper = np.full((n, 6), -np.inf)
    leaves = np.zeros(n, dtype=bool)
    close = np.zeros(n, dtype=bool)
    per_newton = (designs.mass / designs.scale)[:, None]
    for bounds, faces, vertices in parts:
        # the reach rows are unit rows σ_j e_j: A v and b (D̄ + σ x_0) are the single
        # path's to the bit, so this test is its own
        beyond = bounds.A_extra @ vertices.T - bounds.b_extra[:, :, None]
        leaves |= np.any(beyond > CERTIFY_TOL, axis=(1, 2))
        # N_i's extremes over the box of states at each task vertex: at the corners
        # that bind (binding_numerators), the same as over every corner
        for p, phase in enumerate(bounds.phases):
            n_min = np.min([_at(rows.smallest[p], v).min(axis=(2, 3)) for rows, v in faces],
                           axis=0)
            # the largest tension matters only where a maximum is set
            n_max = (np.full_like(n_min, -np.inf) if faces[0][0].largest is None
                     else np.max([_at(rows.largest[p], v).max(axis=(2, 3))   # type: ignore[index]
                                  for rows, v in faces], axis=0))
            ratio_lo, ratio_hi = length_over_depth(designs, *phase.positions(vertices))
            low = np.where(n_min >= 0, ratio_lo, ratio_hi) * n_min
            high = np.where(n_max >= 0, ratio_hi, ratio_lo) * n_max
            lower = np.minimum(lower, per_newton * low)
            upper = np.maximum(upper, per_newton * high)
    value = lower.min(axis=1)
    tmin, tmax = designs.min_tension, designs.max_tension
    ok = value >= tmin
    close |= np.abs(value - tmin) <= MARGIN * (1.0 + np.abs(tmin))
    has_max = ~np.isnan(tmax)
    top = upper.max(axis=1)
    ok &= ~has_max | (top <= np.where(has_max, tmax, np.inf))
    close |= has_max & (np.abs(top - np.where(has_max, tmax, 0.0))
                        <= MARGIN * (1.0 + np.abs(np.where(has_max, tmax, 0.0))))
    close |= ~np.isfinite(value)
    return np.where(leaves, np.nan, value), verdicts(~leaves & ok), close
