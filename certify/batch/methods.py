"""The bound methods for many x-y designs at once, under ideal sliding.

:func:`certify.bounds.paper_bounds`, :func:`~certify.bounds.tight_bounds` (and its
velocity-capped alternatives) and :func:`~certify.bounds.phase_bounds` with a
leading design axis: the same states, term for term, as
:class:`~certify.batch.stacked.StackedBounds`.  Which designs a method's other
alternatives could change is said by :func:`cap_binds` and :func:`windows_apply`;
the caller leaves those to the single-problem path.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from certify.batch.stacked import Affine, Box, Designs, StackedBounds, StackedPhase
from certify.bounds import Orthant
from certify.bounds.methods import WINDOWS_FROM


def paper_bounds(designs: Designs, sigma: Orthant) -> StackedBounds:
    """The paper's states (Eq. 28) for x-y motion in quadrant σ, every design at once.

    Per axis j with D = σ_j (x_{d,j} − x_{0,j}), f = F_j/m: x between start and
    set-point, σe ∈ [−λ²D − f, 3f + η]; z held at its start with
    G ∈ [g − f_z, g + f_z] (:func:`certify.bounds.paper_bounds`).
    """
    f = designs.force[:, :2] / designs.mass[:, None]
    return _box_bounds(designs, sigma, 3 * f + designs.reaching_rate[:, :2], 1.0)


def tight_bounds(designs: Designs, sigma: Orthant, weight: float = 1.0) -> StackedBounds:
    """``tight``'s states under ideal sliding: σe ∈ [−λ²D − f, k], k = f + η, and with
    ``weight`` θ < 1 the lower end θ(−λ²D − f) + (1 − θ)(−(k + f) − f), the velocity
    cap's mixture (:func:`certify.bounds.tight_bounds`,
    :func:`certify.bounds.velocity_capped`)."""
    f = designs.force[:, :2] / designs.mass[:, None]
    return _box_bounds(designs, sigma, f + designs.reaching_rate[:, :2], weight)


def cap_binds(designs: Designs, sigma: Orthant) -> np.ndarray:
    """(n,): where the velocity cap can bind, λ²D̄ > k + f on some axis; elsewhere
    :func:`certify.bounds.velocity_capped` offers nothing different."""
    f = designs.force[:, :2] / designs.mass[:, None]
    k = f + designs.reaching_rate[:, :2]
    return np.any(designs.surface_slope[:, :2] ** 2 * designs.reach(sigma) > k + f, axis=1)


def _box_bounds(designs: Designs, sigma: Orthant, upper: np.ndarray, weight: float,
                progress: np.ndarray | None = None) -> StackedBounds:
    """The box of states of ``paper``, ``tight`` and ``phase``'s early window under
    ideal sliding: per moving axis x from the start to x_0 + s(x_d − x_0), s =
    ``progress`` (n, 2) (default 1: to the set-point), and σe ∈ [lo, ``upper``] with
    lo = θ(−λ²D − f) + (1 − θ)(−3f − η), θ = ``weight``; z held."""
    n = len(designs)
    s = np.asarray(sigma, dtype=float)
    x0 = designs.start[:, :2]
    f = designs.force / designs.mass[:, None]
    lam2 = designs.surface_slope[:, :2] ** 2
    capped = -3 * f[:, :2] - designs.reaching_rate[:, :2]      # −(k + f) − f
    zero_row = np.zeros((n, 2))
    positions: list[tuple[Affine, Affine]] = []
    forces: list[tuple[Affine, Affine]] = []
    for j in range(2):
        unit = np.zeros((n, 2))
        unit[:, j] = 1.0
        scale = np.ones(n) if progress is None else progress[:, j]
        at_start = (zero_row, x0[:, j])
        ahead = (scale[:, None] * unit, (1.0 - scale) * x0[:, j])
        positions.append((at_start, ahead) if s[j] > 0 else (ahead, at_start))
        # σe ≥ −λ²D − f, affine: row −λ²σ e_j, constant λ²σ x_0 − f
        low = (-(weight * lam2[:, j] * s[j])[:, None] * unit,
               weight * (lam2[:, j] * s[j] * x0[:, j] - f[:, j]) + (1 - weight) * capped[:, j])
        high = (zero_row, upper[:, j])
        if s[j] > 0:
            forces.append((low, high))
        else:
            forces.append(((-high[0], -high[1]), (-low[0], -low[1])))
    z = (zero_row, designs.start[:, 2])
    g = designs.gravity
    G = ((zero_row, g - f[:, 2]), (zero_row, g + f[:, 2]))
    intervals = [positions[0], positions[1], (z, z), forces[0], forces[1], G]
    reach = designs.reach(sigma)
    A_extra = np.broadcast_to(np.diag(s), (n, 2, 2)).copy()
    b_extra = reach + s * x0
    far = x0 + s * reach
    lo = np.column_stack([np.minimum(x0, far), designs.start[:, 2]])
    hi = np.column_stack([np.maximum(x0, far), designs.start[:, 2]])
    return StackedBounds(tuple(sigma), (StackedPhase((tuple(intervals),)),), A_extra, b_extra,
                         lo, hi, reach)


def windows_apply(designs: Designs, sigma: Orthant) -> np.ndarray:
    """(n,): where ``phase``'s reaching-window alternatives are tried, λT̄ ≥
    :data:`certify.bounds.methods.WINDOWS_FROM` on some axis
    (:func:`certify.bounds.methods.reaching_windows_bounds`)."""
    lam = designs.surface_slope[:, :2]
    return np.max(lam, axis=1) * reaching_time(designs, sigma) >= WINDOWS_FROM


def reaching_time(designs: Designs, sigma: Orthant) -> np.ndarray:
    """T̄ = max_j λ_j D̄_j / η_j (n,): every axis slides from then on (ideal sliding)."""
    lam, eta = designs.surface_slope[:, :2], designs.reaching_rate[:, :2]
    return np.max(lam * designs.reach(sigma) / eta, axis=1)


def phase_bounds(designs: Designs, sigma: Orthant) -> StackedBounds:
    """``phase``'s states under ideal sliding, x-y motion (:func:`certify.bounds.phase_bounds`).

    *Early* (t ≤ T̄): per axis u = σ(x − x_0) ∈ [0, u_hi] with u_hi = λT̄D where
    λT̄ ≤ 1 (else D), and σe ∈ [−λ²D − f, k]: a box.  *Late* (t ≥ T̄): x = x_d − σφD,
    σe = −λ²φD + β with β ∈ [−f, f] and the fractions φ at the wedge's vertices
    (0, 0), (1, 1/κ), (1/κ, 1), (1, 1), κ = max_j e^{λ_j T̄}/(1 − λ_j T̄), when the
    two λ agree and 1 − λ_j T̄ > 0, else at the corners of [0, 1]².  z is held in
    both, with G ∈ [g − f_z, g + f_z].
    """
    f = designs.force / designs.mass[:, None]
    lam = designs.surface_slope[:, :2]
    reach = designs.reach(sigma)
    t_bar = reaching_time(designs, sigma)
    # progress by T̄: λT̄D, or the whole move D, the smaller at the farthest set-point
    progress = np.where(lam * t_bar[:, None] * reach <= reach, lam * t_bar[:, None], 1.0)
    early = _box_bounds(designs, sigma, f[:, :2] + designs.reaching_rate[:, :2], 1.0, progress)
    box = early.phases[0].boxes[0]
    late = StackedPhase(_late_boxes(designs, lam, t_bar, f, box[2], box[5]))
    return replace(early, phases=(early.phases[0], late))


def _late_boxes(designs: Designs, lam: np.ndarray, t_bar: np.ndarray, f: np.ndarray,
                z: tuple[Affine, Affine], G: tuple[Affine, Affine]) -> tuple[Box, ...]:
    """The late window's states as four boxes, one per vertex φ of the fractions: x_j =
    (1 − φ_j) x_{d,j} + φ_j x_{0,j} and e_j = −λ_j² φ_j (x_{d,j} − x_{0,j}) + σβ_j with
    σβ_j ∈ [−f_j, f_j] (the corners of every box are the single path's vertices)."""
    n = len(designs)
    x0 = designs.start[:, :2]
    rho_lo = 1.0 - lam * t_bar[:, None]
    wedge = np.isclose(lam[:, 0], lam[:, 1], rtol=1e-12) & np.all(rho_lo > 0, axis=1)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        kappa = np.max(np.exp(lam * t_bar[:, None]) / rho_lo, axis=1)
    inv = np.where(wedge, 1.0 / np.where(wedge, kappa, 1.0), 0.0)
    zero, one = np.zeros(n), np.ones(n)
    # (0, 0), (1, 1/κ), (1/κ, 1), (1, 1) on the wedge; (0, 0), (1, 0), (0, 1), (1, 1) else
    fractions = [(zero, zero), (one, inv), (np.where(wedge, inv, 0.0), one), (one, one)]
    boxes = []
    for phi in fractions:
        positions, forces = [], []
        for j in range(2):
            unit = np.zeros((n, 2))
            unit[:, j] = 1.0
            x = ((1.0 - phi[j])[:, None] * unit, phi[j] * x0[:, j])
            e_row = -(lam[:, j] ** 2 * phi[j])[:, None] * unit
            e_const = lam[:, j] ** 2 * phi[j] * x0[:, j]
            positions.append((x, x))
            forces.append(((e_row, e_const - f[:, j]), (e_row, e_const + f[:, j])))
        boxes.append((positions[0], positions[1], z, forces[0], forces[1], G))
    return tuple(boxes)
