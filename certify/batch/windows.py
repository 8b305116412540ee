"""``phase``'s reaching windows, every design at once.

:func:`certify.bounds.methods.reaching_windows_bounds` under ideal sliding, with a
leading design axis: for a moving z axis alone (x and y held,
:func:`window_bounds`) and for x, y and x-y motions
(:func:`horizontal_window_bounds`).  Per design the early motion is cut at
t = c/λ_min for each c of :data:`certify.bounds.methods.WINDOW_ENDS` below
T̄ = max_j λ_j D̄_j/η_j, then at T̄; a window [t_a, t_b] bounds each moving axis's
progress u = σ(x − x_0) ∈ [0, min(1, λt_b) D] (with the travel cap P(t_b) where
that is less at the farthest set-point, in the variant that uses it) and
σe ∈ [lo, max(k − η(1 − e^{−λt_a}), f)], lo the larger at the farthest set-point
of −λ²D − f and −λV(t_b) − f; after T̄ (when finite) the late window: for z,
σe_z ∈ [lo, f], lo with the speed (k + f)/λ; for x and y, ``phase``'s own late
window.  Designs have different numbers of windows: each has :data:`SLOTS`
phases, its last window repeated into the slots it does not need (a repeated
phase adds only repeated rows).  A choice between formulas within rounding of
its threshold leaves the design to the single path (``unsettled``).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

from certify.batch.methods import ROUNDING, Axes, bands, held_axis, late_boxes, reach_rows
from certify.batch.stacked import Affine, Box, Designs, StackedBounds, StackedPhase
from certify.bounds import Orthant
from certify.bounds.methods import WINDOW_ENDS

#: Phases per design: every window an unbounded reach can need, and the late one.
SLOTS = len(WINDOW_ENDS) + 2


def _near(x: np.ndarray, threshold: np.ndarray | float) -> np.ndarray:
    """(n,): ``x`` within rounding of ``threshold`` (both finite)."""
    with np.errstate(invalid="ignore"):
        return np.abs(x - threshold) <= ROUNDING * np.maximum(np.abs(threshold), 1e-300)


def _chosen(mask: np.ndarray, a: Affine, b: Affine) -> Affine:
    """``a`` where ``mask`` holds, ``b`` elsewhere (rows and constants)."""
    return np.where(mask[:, None], a[0], b[0]), np.where(mask, a[1], b[1])


def _window_ends(lam_min: np.ndarray, t_all: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each design's windows' ends (n, :data:`SLOTS`): c/λ_min for each c of
    :data:`~certify.bounds.methods.WINDOW_ENDS` below T̄ = ``t_all``, then T̄ (∞ for an
    unbounded reach); how many windows it has; and where an end is within rounding
    of T̄ (the single path's to cut or not)."""
    n = len(t_all)
    finite = np.isfinite(t_all)
    cuts = np.stack([c / lam_min for c in WINDOW_ENDS], axis=1)          # (n, 9)
    below = cuts < t_all[:, None]
    near = np.any(_near(cuts, t_all[:, None]) & finite[:, None], axis=1)
    count = below.sum(axis=1) + 1                                        # windows
    ends = np.where(below, cuts, np.inf)
    ends = np.concatenate([np.sort(ends, axis=1), np.full((n, 1), np.inf)], axis=1)
    ends[np.arange(n), count - 1] = t_all
    return ends, count, near


def _slot_times(ends: np.ndarray, count: np.ndarray) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Each window slot's [t_a, t_b] per design: a slot past the design's windows
    repeats its last window."""
    n = len(count)
    t_a = np.zeros(n)
    for slot in range(SLOTS - 1):
        real = slot < count
        last = np.minimum(slot, count - 1)
        t_b = np.where(real, ends[:, slot], ends[np.arange(n), last])
        t_a = np.where(real, t_a, np.where(last > 0, ends[np.arange(n), np.maximum(last - 1, 0)],
                                           0.0))
        yield t_a, t_b
        t_a = t_b


def _lower_end(lam: np.ndarray, f: np.ndarray, far: np.ndarray, distance: Affine,
               speed: np.ndarray) -> tuple[Affine, np.ndarray]:
    """σe's lower end while σẋ ≤ min(λD, speed): −λ²D − f where it is the larger at
    the farthest set-point (D = ``far``), else −λ·speed − f
    (:func:`certify.bounds.methods._sliding_lower_end`); and where that choice is
    within rounding of its threshold."""
    by_speed = -lam * speed - f
    with np.errstate(invalid="ignore", over="ignore"):
        at_far = -(lam**2) * far - f
    use_distance = at_far >= by_speed
    row, const = distance
    end = (np.where(use_distance[:, None], -(lam**2)[:, None] * row, 0.0),
           np.where(use_distance, -(lam**2) * const - f, by_speed))
    return end, np.isfinite(at_far) & _near(at_far, by_speed)


def _axis_window(lam: np.ndarray, eta: np.ndarray, f: np.ndarray, reach: np.ndarray,
                 distance: Affine, t_a: np.ndarray, t_b: np.ndarray, cap_until: float
                 ) -> tuple[Affine, Affine, Affine, np.ndarray]:
    """One moving axis's box in the window [t_a, t_b] (:func:`certify.bounds.methods.
    _window_factor`): the progress's upper end min(1, λt_b) D, or the travel cap
    P(t_b) where that is less at the farthest set-point (in the windows with
    λt_b ≤ ``cap_until``), and σe's ends; and where a choice between formulas is
    within rounding of its threshold.  ``distance`` is D = σ(x_d − x_0)."""
    k = f + eta
    row, const = distance
    bounded_t = np.isfinite(t_b)
    with np.errstate(invalid="ignore", over="ignore"):
        lt = lam * t_b
        speed = np.where(bounded_t, (k + f) / lam * (-np.expm1(-lt)), (k + f) / lam)
        u_scale = np.where(lt < 1.0, lt, 1.0)
        unsettled = bounded_t & _near(lt, 1.0)
        travel = (k + f) / lam * (t_b + np.expm1(-lt) / lam)
        cap_limit = np.minimum(1.0, lt) * reach
        capped = bounded_t & (lt <= cap_until) & (travel < cap_limit)
        unsettled |= bounded_t & (lt <= cap_until) & np.isfinite(cap_limit) & _near(
            travel, cap_limit)
    u_hi = (np.where(capped[:, None], 0.0, u_scale[:, None] * row),
            np.where(capped, travel, u_scale * const))
    e_lo, near = _lower_end(lam, f, reach, distance, speed)
    e_hi = (np.zeros_like(row), np.maximum(k + eta * np.expm1(-lam * t_a), f))
    return u_hi, e_lo, e_hi, unsettled | near


def window_bounds(designs: Designs, sigma: Orthant, cap_until: float) -> StackedBounds:
    """The reaching windows of a vertical motion toward ``sigma`` (one sign), with the
    travel cap in the windows with λt_b ≤ ``cap_until`` (0: none, ∞: every finite
    one; no other value is asked for, so λt_b has no threshold there): as
    :func:`certify.bounds.methods.reaching_windows_bounds` for ``cap_until`` = 0 and
    :func:`~certify.bounds.methods.travel_capped_windows` for ∞.  Under ideal sliding
    only: the caller offers it to ideal designs alone."""
    n = len(designs)
    s = float(sigma[0])
    z0 = designs.start[:, 2]
    lam, eta = designs.surface_slope[:, 2], designs.reaching_rate[:, 2]
    f = designs.force[:, 2] / designs.mass
    k = f + eta
    g = designs.gravity
    reach = designs.reach(sigma, (2,))[:, 0]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t_all = lam * reach / eta
    finite = np.isfinite(t_all)
    ends, count, unsettled = _window_ends(lam, t_all)
    # D = σ(z_d − z_0): row σ, constant −σ z_0
    D = (np.full((n, 1), s), -s * z0)

    def phase(u_hi: Affine, e_lo: Affine, e_hi: Affine) -> StackedPhase:
        # z = z_0 + σu, u ∈ [0, u_hi]; σe ∈ [e_lo, e_hi]; G = g − e_z
        z_ends = ((np.zeros((n, 1)), z0), (s * u_hi[0], s * u_hi[1] + z0))
        e_ends = ((s * e_lo[0], s * e_lo[1]), (s * e_hi[0], s * e_hi[1]))
        z_interval = z_ends if s > 0 else z_ends[::-1]
        e_lo_z, e_hi_z = e_ends if s > 0 else e_ends[::-1]
        G = ((-e_hi_z[0], g - e_hi_z[1]), (-e_lo_z[0], g - e_lo_z[1]))
        return StackedPhase(((held[0], held[1], z_interval, held_e[0], held_e[1], G),))

    # x and y held at the start, e ∈ [−f, f] (ideal sliding)
    ideal_band = bands(designs)
    held, held_e = zip(*(held_axis(designs, ideal_band, j, 1)[:2] for j in (0, 1)),
                       strict=True)

    phases = []
    for t_a, t_b in _slot_times(ends, count):
        u_hi, e_lo, e_hi, near = _axis_window(lam, eta, f, reach, D, t_a, t_b, cap_until)
        unsettled |= near
        phases.append(phase(u_hi, e_lo, e_hi))
    # after T̄: sliding, σe ∈ [lo, f] with the speed (k + f)/λ; none for T̄ = ∞ (the
    # last window repeated)
    e_lo, near = _lower_end(lam, f, reach, D, (k + f) / lam)
    unsettled |= near & finite
    late = phase(D, e_lo, (np.zeros((n, 1)), f)).boxes[0]
    last_window = phases[-1].boxes[0]
    box = tuple((_chosen(finite, late_lo, window_lo), _chosen(finite, late_hi, window_hi))
                for (late_lo, late_hi), (window_lo, window_hi) in zip(late, last_window,
                                                                      strict=True))
    phases.append(StackedPhase((box,)))  # type: ignore[arg-type]

    A_extra, b_extra = reach_rows(designs, (2,), sigma, reach[:, None])
    limits_lo, limits_hi = designs.start.copy(), designs.start.copy()
    far = z0 + s * reach
    limits_lo[:, 2], limits_hi[:, 2] = np.minimum(z0, far), np.maximum(z0, far)
    return StackedBounds(tuple(sigma), z0[:, None], tuple(phases), A_extra, b_extra,
                         limits_lo, limits_hi, reach[:, None], unsettled)


def horizontal_window_bounds(designs: Designs, axes: Axes, sigma: Orthant,
                             cap_until: float) -> StackedBounds:
    """The reaching windows of an x, y or x-y motion toward ``sigma``, the travel cap
    as in :func:`window_bounds`: per design the early motion cut at c/λ_min below
    T̄ = max_j λ_j D̄_j/η_j, then at T̄ (finite: the reach is); each window a box, per
    moving axis j, of u_j = σ_j(x_j − x_{0,j}) ∈ [0, min(1, λ_j t_b) D_j] (or the
    travel cap) and σ_j e_j ∈ [lo, max(k_j − η_j(1 − e^{−λ_j t_a}), f_j)]; the held
    axes at their start (ideal sliding); after T̄ ``phase``'s late window with
    ideal sliding's band (:func:`certify.batch.methods.late_boxes`).  Designs are
    padded to :data:`SLOTS` phases as there.  Under ideal sliding only: the caller
    offers it to ideal designs where the windows are tried
    (:func:`certify.batch.methods.windows_apply`)."""
    n, d = len(designs), len(axes)
    s = np.asarray(sigma, dtype=float)
    lam = designs.surface_slope[:, axes]
    eta = designs.reaching_rate[:, axes]
    f = designs.force[:, axes] / designs.mass[:, None]
    reach = designs.reach(sigma, axes)
    t_all = np.max(lam * reach / eta, axis=1)
    ends, count, unsettled = _window_ends(np.min(lam, axis=1), t_all)

    ideal_band = bands(designs)
    held = {j: held_axis(designs, ideal_band, j, d)[:2] for j in range(3) if j not in axes}
    g = designs.gravity
    (row_lo, e_z_lo), (row_hi, e_z_hi) = held[2][1]
    G = ((-row_hi, g - e_z_hi), (-row_lo, g - e_z_lo))
    zero_row = np.zeros((n, d))

    def box(u_hi: list[Affine], e_lo: list[Affine], e_hi: list[Affine]) -> Box:
        parts: list[Any] = [None] * 6
        for j, (position, force) in held.items():
            parts[j], parts[3 + j] = position, force
        parts[5] = G
        for col, j in enumerate(axes):
            x0, sj = designs.start[:, j], s[col]
            start = (zero_row, x0)
            end = (sj * u_hi[col][0], sj * u_hi[col][1] + x0)
            parts[j] = (start, end) if sj > 0 else (end, start)
            low = (sj * e_lo[col][0], sj * e_lo[col][1])
            high = (sj * e_hi[col][0], sj * e_hi[col][1])
            parts[3 + j] = (low, high) if sj > 0 else (high, low)
        return tuple(parts)

    # D_j = σ_j(x_{d,j} − x_{0,j}): row σ_j e_j, constant −σ_j x_{0,j}
    distance = []
    for col, j in enumerate(axes):
        unit = np.zeros((n, d))
        unit[:, col] = s[col]
        distance.append((unit, -s[col] * designs.start[:, j]))

    phases = []
    for t_a, t_b in _slot_times(ends, count):
        u_hi, e_lo, e_hi = [], [], []
        for col in range(d):
            u, lo, hi, near = _axis_window(lam[:, col], eta[:, col], f[:, col], reach[:, col],
                                           distance[col], t_a, t_b, cap_until)
            unsettled |= near
            u_hi.append(u)
            e_lo.append(lo)
            e_hi.append(hi)
        phases.append(StackedPhase((box(u_hi, e_lo, e_hi),)))
    late = StackedPhase(late_boxes(designs, axes, sigma, t_all, ideal_band,
                                   phases[0].boxes[0]))

    A_extra, b_extra = reach_rows(designs, axes, sigma, reach)
    limits_lo, limits_hi = designs.start.copy(), designs.start.copy()
    x0 = designs.start[:, axes]
    far = x0 + s * reach
    limits_lo[:, axes], limits_hi[:, axes] = np.minimum(x0, far), np.maximum(x0, far)
    return StackedBounds(tuple(sigma), x0, (*phases, late), A_extra, b_extra,
                         limits_lo, limits_hi, reach, unsettled)
