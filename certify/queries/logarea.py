"""Many log-area maximisations at once: a primal-dual interior-point method on a
leading problem axis.

Each problem is the one :func:`certify.queries.box.box_pattern` states for a
side pattern of one design: over boxes x = (l₁, l₂, u₁, u₂),

.. math::  \\min_x\\; φ(x) = −\\textstyle\\sum_j \\log(u_j − l_j)
           \\quad\\text{s.t.}\\quad G x ≤ h,

with slacks s = h − G x ≥ 0 and multipliers z ≥ 0.  The iterates need not be
feasible (only u > l, s > 0, z > 0 are kept, by a fraction of the step to
their boundary); each step is Mehrotra's predictor and corrector for the
Karush–Kuhn–Tucker conditions

.. math::  ∇φ(x) + Gᵀz = 0,\\quad G x + s = h,\\quad s ∘ z = 0,

reduced to the 4 × 4 system (∇²φ + Gᵀ Z S⁻¹ G) Δx = r, one per problem, solved
together.  A problem ends *optimal* when its residuals and its gap sᵀz are
within :data:`TOLERANCE` (the log-area within about that much of its optimum, so
the area within that relative error), and otherwise *undecided* (the batch then
leaves its design to the single path, which solves it with Clarabel).  A problem
whose rows admit no box of positive width is never solved: its widths shrink
toward 0 until a step is not finite (it has no Farkas certificate in these
iterates: the objective's gradient, 1/w, outgrows every multiplier), and it is
undecided too.
Clarabel solves the same problem to 1e-10 (:data:`certify.queries.solver.DIRECT_TOLERANCE`);
here the gap is closed further, so the two optima agree to about that.

Each problem is solved in coordinates centred on ``origin`` and scaled by
``scale`` per axis, so that the same tolerances serve a set a millimetre or a
metre across.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The residuals (in the scaled coordinates) and the gap sᵀz below which a problem
#: is solved.
TOLERANCE = 1e-12
#: Iterations before a problem not solved is undecided.
MAX_ITERATIONS = 80
#: The share of the step to the boundary of u > l, s > 0, z > 0 taken.
STEP_SHARE = 0.99

#: The widths w = E x = u − l.
WIDTHS = np.array([[-1.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 1.0]])


@dataclass(frozen=True)
class LogAreaSolve:
    """The optimum of each problem, and how each ended.

    Attributes
    ----------
    lower, upper : ndarray (N, 2)
        The box's corners (NaN unless ``optimal``).
    optimal : ndarray (N,) of bool
        Solved; else undecided.
    """

    lower: np.ndarray
    upper: np.ndarray
    optimal: np.ndarray


#: Where a starting box sits on an axis, in units of the scale from the start, for
#: each side of it the box is placed on.
STARTING_SIDES = {"below": (-0.75, -0.25), "above": (0.25, 0.75), "across": (-0.25, 0.25)}


def starting_box(start: np.ndarray, scale: np.ndarray,
                 sides: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """A box inside a side pattern's bounds to start from: per axis j a quarter to
    three quarters of ``scale`` (..., 2) below, above or about ``start`` (..., 2)."""
    lower, upper = np.empty_like(start), np.empty_like(start)
    for j, where in enumerate(sides):
        a, b = STARTING_SIDES[where]
        lower[..., j] = start[..., j] + a * scale[..., j]
        upper[..., j] = start[..., j] + b * scale[..., j]
    return lower, upper


def largest_log_area(G: np.ndarray, h: np.ndarray, origin: np.ndarray, scale: np.ndarray,
                     lower: np.ndarray, upper: np.ndarray) -> LogAreaSolve:
    """Solve every problem max Σ_j log(u_j − l_j) s.t. G x ≤ h.

    Parameters
    ----------
    G, h : ndarray (N, m, 4), (N, m)
        Rows over x = (l₁, l₂, u₁, u₂); a row of zeros with h > 0 constrains nothing.
    origin, scale : ndarray (N, 2)
        Per problem, the centre and the size (> 0) of the coordinates it is solved in.
    lower, upper : ndarray (N, 2)
        The starting box (u > l), need not meet the rows.
    """
    N = len(h)
    # x = (origin, origin) + (scale, scale) ∘ y
    shift = np.concatenate([origin, origin], axis=1)
    size = np.concatenate([scale, scale], axis=1)
    with np.errstate(all="ignore"):
        Gy = G * size[:, None, :]
        hy = h - np.einsum("nmk,nk->nm", G, shift)
        y = (np.concatenate([lower, upper], axis=1) - shift) / size
    s = np.maximum(hy - np.einsum("nmk,nk->nm", Gy, y), 1.0)
    z = np.ones_like(s)
    optimal = np.zeros(N, dtype=bool)
    active = np.flatnonzero(np.all(np.isfinite(Gy), axis=(1, 2)) & np.all(np.isfinite(hy), axis=1)
                            & np.all(np.isfinite(y), axis=1))
    iterations = 0
    while len(active) and iterations < MAX_ITERATIONS:
        iterations += 1
        with np.errstate(all="ignore"):
            done, step = _step(Gy[active], hy[active], y[active], s[active], z[active])
        optimal[active[done]] = True
        going = ~done
        # the solved keep the iterate that met the tolerances
        rows = active[going]
        y[rows], s[rows], z[rows] = (part[going] for part in step)
        active = rows[np.all(np.isfinite(y[rows]), axis=1)]
    x = shift + size * y
    x[~optimal] = np.nan
    return LogAreaSolve(x[:, :2], x[:, 2:], optimal)


def _step(G: np.ndarray, h: np.ndarray, y: np.ndarray, s: np.ndarray, z: np.ndarray,
          ) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Which problems are solved, and one step of all."""
    m = h.shape[1]
    w = y @ WIDTHS.T
    gradient = -(1.0 / w) @ WIDTHS
    Gt = G.transpose(0, 2, 1)
    r_dual = gradient + _times(Gt, z)
    r_primal = _times(G, y) + s - h
    gap = np.einsum("nm,nm->n", s, z)
    done = ((np.abs(r_primal).max(axis=1) <= TOLERANCE)
            & (np.abs(r_dual).max(axis=1) <= TOLERANCE * (1.0 + np.abs(gradient).max(axis=1)))
            & (gap <= TOLERANCE))
    D = z / s
    hessian = np.matmul(Gt * D[:, None, :], G)
    curvature = 1.0 / w ** 2
    hessian += np.einsum("ja,nj,jb->nab", WIDTHS, curvature, WIDTHS)
    mu = gap / m

    def direction(correction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # correction = S⁻¹ r_c, r_c the complementarity residual aimed at
        rhs = -r_dual - _times(Gt, D * r_primal - correction)
        dy = _solve(hessian, rhs)
        Gdy = _times(G, dy)
        return dy, -r_primal - Gdy, D * (Gdy + r_primal) - correction

    dy, ds, dz = direction(z)
    alpha = np.minimum.reduce([_boundary(s, ds), _boundary(z, dz), np.ones(len(s))])
    mu_affine = np.einsum("nm,nm->n", s + alpha[:, None] * ds, z + alpha[:, None] * dz) / m
    # the complementarity aimed at is kept above a tenth of the gap sought: driven to
    # 0 faster than the dual residual, the slacks' ratios z/s outgrow the arithmetic
    dual_left = np.abs(r_dual).max(axis=1) / (1.0 + np.abs(gradient).max(axis=1))
    target = np.maximum.reduce([np.clip(mu_affine / mu, 0.0, 1.0) ** 3 * mu,
                                np.minimum(dual_left, 0.5) * mu,
                                np.full(len(mu), 0.1 * TOLERANCE / m)])
    dy, ds, dz = direction(z + (ds * dz - target[:, None]) / s)
    alpha = STEP_SHARE * np.minimum.reduce([_boundary(s, ds), _boundary(z, dz),
                                            _boundary(w, dy @ WIDTHS.T)])
    alpha = np.minimum(alpha, 1.0)[:, None]
    return done, (y + alpha * dy, s + alpha * ds, z + alpha * dz)


def _times(M: np.ndarray, v: np.ndarray) -> np.ndarray:
    """M v for each problem: (N, a, b) times (N, b) (a batched product, faster than
    the equivalent einsum)."""
    return np.matmul(M, v[..., None])[..., 0]


def _boundary(v: np.ndarray, dv: np.ndarray) -> np.ndarray:
    """(N,): the largest step t ≤ 1/:data:`STEP_SHARE` keeping v + t dv > 0."""
    ratio = np.where(dv < 0, -v / np.where(dv < 0, dv, -1.0), np.inf)
    return np.minimum(ratio.min(axis=1), 1.0 / STEP_SHARE)


def _solve(hessian: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.solve(hessian, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        # one singular system: solve each alone, NaN for those that fail
        out = np.full_like(rhs, np.nan)
        for i in range(len(rhs)):
            try:
                out[i] = np.linalg.solve(hessian[i], rhs[i])
            except np.linalg.LinAlgError:
                pass
        return out
