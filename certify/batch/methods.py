"""The bound methods for many designs at once, under ideal sliding, for motions of
the horizontal axes (x, y or x-y).

:func:`certify.bounds.paper_bounds`, :func:`~certify.bounds.tight_bounds` (and its
velocity-capped alternatives) and :func:`~certify.bounds.phase_bounds` with a
leading design axis: the same states, term for term, as
:class:`~certify.batch.stacked.StackedBounds`.  ``axes`` are the moving axes
(0 for x, 1 for y), one set-point coordinate and one sign of the orthant σ each;
the other horizontal axis and z are held.  Which designs a method's other
alternatives could change is said by :func:`cap_binds` and :func:`windows_apply`;
the caller leaves those to the single-problem path.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from certify.batch.stacked import Affine, Box, Designs, StackedBounds, StackedPhase
from certify.bounds import Orthant
from certify.bounds.methods import WINDOWS_FROM

Axes = tuple[int, ...]


def paper_bounds(designs: Designs, axes: Axes, sigma: Orthant) -> StackedBounds:
    """The paper's states (Eq. 28) in orthant σ, every design at once.

    Per moving axis j with D = σ_j (x_{d,j} − x_{0,j}), f = F_j/m: x between start
    and set-point, σe ∈ [−λ²D − f, 3f + η]; a held axis at its start with
    e ∈ [−f, f]; z held with G ∈ [g − f_z, g + f_z] (:func:`certify.bounds.paper_bounds`).
    """
    f = designs.force / designs.mass[:, None]
    return _box_bounds(designs, axes, sigma, 3 * f + designs.reaching_rate[:, :3], 1.0)


def tight_bounds(designs: Designs, axes: Axes, sigma: Orthant,
                 weight: float = 1.0) -> StackedBounds:
    """``tight``'s states under ideal sliding: σe ∈ [−λ²D − f, k], k = f + η, and with
    ``weight`` θ < 1 the lower end θ(−λ²D − f) + (1 − θ)(−(k + f) − f), the velocity
    cap's mixture (:func:`certify.bounds.tight_bounds`,
    :func:`certify.bounds.velocity_capped`)."""
    f = designs.force / designs.mass[:, None]
    return _box_bounds(designs, axes, sigma, f + designs.reaching_rate[:, :3], weight)


def cap_binds(designs: Designs, axes: Axes, sigma: Orthant) -> np.ndarray:
    """(n,): where the velocity cap can bind, λ²D̄ > k + f on some moving axis;
    elsewhere :func:`certify.bounds.velocity_capped` offers nothing different."""
    f = designs.force[:, axes] / designs.mass[:, None]
    k = f + designs.reaching_rate[:, axes]
    return np.any(designs.surface_slope[:, axes] ** 2 * designs.reach(sigma, axes) > k + f,
                  axis=1)


def _box_bounds(designs: Designs, axes: Axes, sigma: Orthant, upper: np.ndarray,
                weight: float, progress: np.ndarray | None = None) -> StackedBounds:
    """The box of states of ``paper``, ``tight`` and ``phase``'s early window under
    ideal sliding: per moving axis x from the start to x_0 + s(x_d − x_0), s =
    ``progress`` (n, len(axes)) (default 1: to the set-point), and σe ∈ [lo,
    ``upper``] with lo = θ(−λ²D − f) + (1 − θ)(−3f − η), θ = ``weight``; the held
    axes at their start with e ∈ [−f, f]."""
    n, d = len(designs), len(axes)
    s = np.asarray(sigma, dtype=float)
    start = designs.start
    f = designs.force / designs.mass[:, None]
    lam2 = designs.surface_slope[:, :3] ** 2
    capped = -3 * f - designs.reaching_rate[:, :3]             # −(k + f) − f
    zero_row = np.zeros((n, d))
    positions: list[tuple[Affine, Affine]] = []
    forces: list[tuple[Affine, Affine]] = []
    for j in range(2):
        x0 = start[:, j]
        if j not in axes:
            held = (zero_row, x0)
            positions.append((held, held))
            forces.append(((zero_row, -f[:, j]), (zero_row, f[:, j])))
            continue
        col = axes.index(j)
        unit = np.zeros((n, d))
        unit[:, col] = 1.0
        sj = s[col]
        scale = np.ones(n) if progress is None else progress[:, col]
        at_start = (zero_row, x0)
        ahead = (scale[:, None] * unit, (1.0 - scale) * x0)
        positions.append((at_start, ahead) if sj > 0 else (ahead, at_start))
        # σe ≥ −λ²D − f, affine: row −λ²σ e_j, constant λ²σ x_0 − f
        low = (-(weight * lam2[:, j] * sj)[:, None] * unit,
               weight * (lam2[:, j] * sj * x0 - f[:, j]) + (1 - weight) * capped[:, j])
        high = (zero_row, upper[:, j])
        forces.append((low, high) if sj > 0 else ((-high[0], -high[1]), (-low[0], -low[1])))
    z = (zero_row, start[:, 2])
    g = designs.gravity
    G = ((zero_row, g - f[:, 2]), (zero_row, g + f[:, 2]))
    intervals = (positions[0], positions[1], (z, z), forces[0], forces[1], G)
    reach = designs.reach(sigma, axes)
    A_extra = np.broadcast_to(np.diag(s), (n, d, d)).copy()
    x0 = start[:, axes]
    b_extra = reach + s * x0
    far = x0 + s * reach
    lo, hi = start.copy(), start.copy()
    lo[:, axes], hi[:, axes] = np.minimum(x0, far), np.maximum(x0, far)
    return StackedBounds(tuple(sigma), x0, (StackedPhase((intervals,)),), A_extra, b_extra, lo,
                         hi, reach)


def windows_apply(designs: Designs, axes: Axes, sigma: Orthant) -> np.ndarray:
    """(n,): where ``phase``'s reaching-window alternatives are tried, λT̄ ≥
    :data:`certify.bounds.methods.WINDOWS_FROM` on some moving axis
    (:func:`certify.bounds.methods.reaching_windows_bounds`)."""
    lam = designs.surface_slope[:, axes]
    return np.max(lam, axis=1) * reaching_time(designs, axes, sigma) >= WINDOWS_FROM


def reaching_time(designs: Designs, axes: Axes, sigma: Orthant) -> np.ndarray:
    """T̄ = max_j λ_j D̄_j / η_j over the moving axes (n,): every axis slides from then
    on (ideal sliding)."""
    lam, eta = designs.surface_slope[:, axes], designs.reaching_rate[:, axes]
    return np.max(lam * designs.reach(sigma, axes) / eta, axis=1)


def phase_bounds(designs: Designs, axes: Axes, sigma: Orthant) -> StackedBounds:
    """``phase``'s states under ideal sliding (:func:`certify.bounds.phase_bounds`).

    *Early* (t ≤ T̄): per moving axis u = σ(x − x_0) ∈ [0, u_hi] with u_hi = λT̄D
    where λT̄ ≤ 1 (else D), and σe ∈ [−λ²D − f, k]: a box.  *Late* (t ≥ T̄):
    x = x_d − σφD, σe = −λ²φD + β with β ∈ [−f, f] and the fractions φ at the
    wedge's vertices (0, 0), (1, 1/κ), (1/κ, 1), (1, 1), κ = max_j e^{λ_j T̄}/(1 − λ_j T̄),
    when two axes move with one λ and 1 − λ_j T̄ > 0, else at the corners of
    [0, 1] per axis.  Held axes keep their box in both windows.
    """
    f = designs.force / designs.mass[:, None]
    lam = designs.surface_slope[:, axes]
    reach = designs.reach(sigma, axes)
    t_bar = reaching_time(designs, axes, sigma)
    # progress by T̄: λT̄D, or the whole move D, the smaller at the farthest set-point
    progress = np.where(lam * t_bar[:, None] * reach <= reach, lam * t_bar[:, None], 1.0)
    early = _box_bounds(designs, axes, sigma, f + designs.reaching_rate[:, :3], 1.0,
                        progress)
    box = early.phases[0].boxes[0]
    late = StackedPhase(_late_boxes(designs, axes, t_bar, f, box))
    return replace(early, phases=(early.phases[0], late))


def _late_boxes(designs: Designs, axes: Axes, t_bar: np.ndarray, f: np.ndarray,
                early: Box) -> tuple[Box, ...]:
    """The late window's states as one box per vertex φ of the fractions: x_j =
    (1 − φ_j) x_{d,j} + φ_j x_{0,j} and e_j = −λ_j² φ_j (x_{d,j} − x_{0,j}) + σβ_j with
    σβ_j ∈ [−f_j, f_j] on a moving axis, the early box's components elsewhere (the
    corners of every box are the single path's vertices)."""
    n, d = len(designs), len(axes)
    lam = designs.surface_slope[:, axes]
    zero, one = np.zeros(n), np.ones(n)
    if d == 2:
        rho_lo = 1.0 - lam * t_bar[:, None]
        wedge = np.isclose(lam[:, 0], lam[:, 1], rtol=1e-12) & np.all(rho_lo > 0, axis=1)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            kappa = np.max(np.exp(lam * t_bar[:, None]) / rho_lo, axis=1)
        inv = np.where(wedge, 1.0 / np.where(wedge, kappa, 1.0), 0.0)
        # (0, 0), (1, 1/κ), (1/κ, 1), (1, 1) on the wedge; (0, 0), (1, 0), (0, 1), (1, 1) else
        fractions = [(zero, zero), (one, inv), (np.where(wedge, inv, 0.0), one), (one, one)]
    else:
        fractions = [(zero,), (one,)]
    boxes = []
    for phi in fractions:
        parts = list(early)
        for col, j in enumerate(axes):
            unit = np.zeros((n, d))
            unit[:, col] = 1.0
            x0 = designs.start[:, j]
            x = ((1.0 - phi[col])[:, None] * unit, phi[col] * x0)
            e_row = -(lam[:, col] ** 2 * phi[col])[:, None] * unit
            e_const = lam[:, col] ** 2 * phi[col] * x0
            parts[j] = (x, x)
            parts[3 + j] = ((e_row, e_const - f[:, j]), (e_row, e_const + f[:, j]))
        boxes.append(tuple(parts))
    return tuple(boxes)
