"""The bound methods, each a function (problem, orthant) → QuadrantBounds.

Per axis j with D = σ(x_{d,j} − x_{0,j}), f = F_j/m and k = f + η_j:

``paper``
    Section III.B: x ∈ [x_0, x_d], ẍ ∈ [λ²(x_0 − x_d), 2f + η] (Eq. 28) and
    d ∈ [−F, F], substituted independently at their worst.  Since N_i depends
    on ẍ and d only through e = ẍ − d/m, the worst case over the pair is the
    worst case of e over [ẍ_lo − f, ẍ_hi + f]; for the first quadrant of x-y
    motion this reproduces Eqs. 36–41, and for downward z motion Eq. 33.
    Other orthants mirror the derivation (σ_j = −1).
``tight``
    Bounds e itself: while reaching e = σk − λẋ, in ideal sliding
    e = −λẋ − d/m, with 0 ≤ σẋ ≤ λD; hence σe ∈ [−λ²D − f, k] instead of the
    paper's [−λ²D − f, 3f + η], widened by the switching semantics' band.
``phase``
    Splits the motion at T̄, a bound on every horizontal axis's reaching time.
    Before T̄ the end-effector has barely left the start; after it every
    horizontal axis slides, so its acceleration is tied to the distance left
    and the axes progress together.

Axes that do not move start on their sliding surface (s = 0): in ideal
sliding they stay at rest and the cables carry e = −d/m there.  A vertical
axis enters the numerators as G = g − e_z.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from certify.bounds.band import Band, axis_band
from certify.bounds.core import (
    Affine,
    AxisFrame,
    Interval,
    Orthant,
    Phase,
    QuadrantBounds,
    axis_reach,
    axis_terms,
    box_factor,
    frames,
    product_phase,
    reach_rows,
    state_box,
)
from certify.errors import ProblemError
from certify.problem import Problem

#: State component indices (see STATE).
_POS, _E, _Z, _G = (0, 1), (3, 4), 2, 5


def _held(problem: Problem, frame: AxisFrame) -> tuple[Interval, Interval, Band]:
    """A held axis: at its start with e = −d/m (ideal), or wobbling within its band."""
    _, eta, f, k = axis_terms(problem, frame.axis)
    x0 = frame.constant(frame.start)
    # Undisturbed, a held axis stays exactly at rest under every semantics:
    # s = 0 and ẋ = 0 give sgn(0) = sat(0) = 0 and a zero command.
    if problem.switching.kind == "ideal" or f == 0:
        return (x0, x0), (frame.constant(-f), frame.constant(f)), Band(rate=eta)
    band = axis_band(problem, frame.axis, 0.0)
    wobble = max(band.overshoot, band.undershoot)
    spread = max(k + band.e_high, f + band.e_low)
    return ((x0.shifted(-wobble), x0.shifted(wobble)),
            (frame.constant(-spread), frame.constant(spread)), band)


def _components(problem: Problem, frame: AxisFrame, position: Interval,
                force: Interval) -> list[tuple[int, Interval]]:
    """An axis's position and force-per-unit-mass intervals as state components: (x, e_x)
    or (y, e_y), and for z (z, G) with G = g − e_z."""
    if frame.axis < 2:
        return [(_POS[frame.axis], position), (_E[frame.axis], force)]
    g = problem.robot.gravity
    return [(_Z, position), (_G, ((-force[1]).shifted(g), (-force[0]).shifted(g)))]


def _sliding_lower_end(frame: AxisFrame, lam: float, f: float, far: float,
                       speed: float) -> Affine:
    """A lower end of σe valid while σẋ ≤ min(λD, speed): the one larger at the
    farthest set-point (D = ``far``) of −λ²D − f and −λ·speed − f (the hull needs one
    affine end; both hold)."""
    by_distance = frame.distance.scaled(-(lam**2)).shifted(-f)
    by_speed = -lam * speed - f
    return by_distance if -(lam**2) * far - f >= by_speed else frame.constant(by_speed)


def _moving_position(frame: AxisFrame, u_lo: Affine, u_hi: Affine) -> Interval:
    """x = x_0 + σu for u ∈ [u_lo, u_hi]."""
    lo, hi = frame.oriented(u_lo, u_hi)
    return lo.shifted(frame.start), hi.shifted(frame.start)


def _tight_axis(problem: Problem, frame: AxisFrame, band: Band,
                weight: float = 1.0) -> tuple[Interval, Interval]:
    """σ(x − x_0) ∈ [−undershoot, D + overshoot], σe ∈ [lo, k + e_high] with
    lo = −λ²D − f − e_low; with ``weight`` θ < 1 (ideal sliding only),
    lo = θ(−λ²D − f) + (1 − θ)(−(k + f) − f) (:func:`velocity_capped`)."""
    lam, _, f, k = axis_terms(problem, frame.axis)
    D = frame.distance
    position = _moving_position(frame, frame.constant(-band.undershoot),
                                D.shifted(band.overshoot))
    lo = D.scaled(-lam**2).shifted(-f - band.e_low)
    if weight < 1.0:
        lo = lo.scaled(weight).shifted((1.0 - weight) * (-(k + f) - f))
    force = frame.oriented(lo, frame.constant(k + band.e_high))
    return position, force


def _box_limits(frame: AxisFrame, band: Band, reach: float) -> tuple[float, float]:
    """The positions an axis can visit for any allowed set-point."""
    if not frame.moving:
        wobble = max(band.overshoot, band.undershoot)
        return frame.start - wobble, frame.start + wobble
    near = frame.start - frame.sigma * band.undershoot
    far = frame.start + frame.sigma * (reach + band.overshoot)
    return min(near, far), max(near, far)


def _assemble(problem: Problem, quadrant: Orthant, phases: tuple[Phase, ...],
              limits: list[tuple[float, float]]) -> QuadrantBounds:
    A, b = reach_rows(problem, quadrant)
    return QuadrantBounds(quadrant, phases, A, b, np.array([lo for lo, _ in limits]),
                          np.array([hi for _, hi in limits]))


def paper_bounds(problem: Problem, quadrant: Orthant) -> QuadrantBounds:
    """The paper's state ranges (Eq. 28) with the disturbance folded into e:
    σe ∈ [−λ²D − f, (2f + η) + f], positions between start and set-point."""
    if problem.switching.kind != "ideal":
        raise ProblemError(
            f"{problem.path}: certify.method 'paper' assumes ideal sliding (the seed's "
            f"Section III.B); use 'tight' or 'phase' with switching = "
            f"{problem.switching.kind.value!r}")
    position, force, limits = [], [], []
    for frame in frames(problem, quadrant):
        if not frame.moving:
            pos, frc, band = _held(problem, frame)
        else:
            lam, eta, f, _ = axis_terms(problem, frame.axis)
            D = frame.distance
            pos = _moving_position(frame, frame.constant(0.0), D)
            eta_max = 2 * f + eta                                  # η_M of Eq. 21
            frc = frame.oriented(D.scaled(-lam**2).shifted(-f), frame.constant(eta_max + f))
            band = Band(rate=eta)
        position.append(pos)
        force.append(frc)
        limits.append(_box_limits(frame, band, axis_reach(problem, frame)
                                  if frame.moving else 0.0))
    phase = state_box(problem, "whole motion", position, force)
    return _assemble(problem, quadrant, (phase,), limits)


def tight_bounds(problem: Problem, quadrant: Orthant, weight: float = 1.0) -> QuadrantBounds:
    """Bounds on what the cables carry, e = −λẋ − k sgn(s) (reaching) or
    −λẋ − d/m (ideal sliding): σe ∈ [−λ²D − f, k], widened by the switching
    semantics' :class:`Band`; positions σ(x − x_0) ∈ [−undershoot, D + overshoot].
    ``weight`` < 1: the lower end of σe mixed with the velocity cap
    (:func:`velocity_capped`)."""
    position, force, limits = [], [], []
    for frame in frames(problem, quadrant):
        if frame.moving:
            reach = axis_reach(problem, frame)
            band = axis_band(problem, frame.axis, reach)
            pos, frc = _tight_axis(problem, frame, band, weight)
        else:
            pos, frc, band = _held(problem, frame)
            reach = 0.0
        position.append(pos)
        force.append(frc)
        limits.append(_box_limits(frame, band, reach))
    phase = state_box(problem, "whole motion", position, force)
    return _assemble(problem, quadrant, (phase,), limits)


def phase_bounds(problem: Problem, quadrant: Orthant, weight: float = 1.0) -> QuadrantBounds:
    """Reaching and sliding bounded apart, each soundly.

    Per moving horizontal axis j, D_j ≤ D̄_j (the static workspace's reach, a row),
    u_j = σ_j (x_j − x_{0,j}) is the progress and r_j = D_j − u_j the distance
    left.  While reaching σṡ ≥ rate (η in ideal sliding) from s_0 = −λ D_j, so
    every such axis is on its surface (or in its layer) by
    T̄ = max_j λ_j D̄_j / rate_j, and throughout σẋ ≤ λ_j D_j (+ the band's speed).

    *Early* (t ≤ T_late = T̄ + max_j settle_j, the band's settling time after the
    surface is reached; T_late = T̄ in ideal sliding):
    u_j ∈ [−undershoot, (λ_j D_j + speed) T_late] and σ e_j in the interval of
    :func:`tight_bounds`.

    *Late* (t ≥ T_late, every horizontal axis near its surface): σ e_j = −λ_j² r_j + β_j
    and r_j(t) = ρ_j D_j e^{−λ_j t} + ε_j with ρ_j ∈ [1 − λ_j T̄, e^{λ_j T̄}] (the
    reaching phase moved the axis at most λ_j T̄ D_j, at a time ≤ T̄), β and ε
    from the :class:`Band` (ideal sliding: β = −σ d/m, ε = 0).  With two
    moving horizontal axes and one λ the fractions φ_j = ρ_j e^{−λt} share the
    factor e^{−λt} and lie in the wedge {φ ∈ [0, 1]² : φ_y ≤ κ φ_x, φ_x ≤ κ φ_y},
    κ = ρ_hi/ρ_lo, with vertices (0, 0), (1, 1/κ), (1/κ, 1), (1, 1); otherwise
    in [0, 1] per axis.  The late states are the vertices of that set times the
    corners of the β and ε boxes: the position term is evaluated along the path
    from start to set-point, not at the corners of the box of positions.

    A moving vertical axis and the held axes keep :func:`tight_bounds`'s
    intervals in both windows (valid at all times).  ``weight`` < 1: the early
    window's and a moving z axis's lower end of σe mixed with the velocity cap
    (:func:`velocity_capped`).
    """
    fr = frames(problem, quadrant)
    horizontal = [f for f in fr if f.moving and f.axis < 2]
    if not horizontal:
        return tight_bounds(problem, quadrant, weight)
    reach = {f.axis: axis_reach(problem, f) for f in fr if f.moving}
    first = {f.axis: axis_band(problem, f.axis, reach[f.axis]) for f in horizontal}
    lam = {f.axis: axis_terms(problem, f.axis)[0] for f in horizontal}
    t_bar = max(lam[j] * reach[j] / first[j].rate for j in lam)
    bands = {f.axis: axis_band(problem, f.axis, reach[f.axis], t_bar) for f in horizontal}
    # The late window's β holds once every axis's switching term has settled.
    t_late = t_bar + max(b.settle for b in bands.values())

    # Components that keep whole-motion intervals: held axes, a moving z axis.
    steady: list[tuple[int, Interval]] = []
    limits: list[tuple[float, float]] = []
    for frame in fr:
        if frame.moving and frame.axis < 2:
            limits.append(_box_limits(frame, bands[frame.axis], reach[frame.axis]))
            continue
        if frame.moving:
            band = axis_band(problem, frame.axis, reach[frame.axis])
            pos, frc = _tight_axis(problem, frame, band, weight)
            limits.append(_box_limits(frame, band, reach[frame.axis]))
        else:
            pos, frc, band = _held(problem, frame)
            limits.append(_box_limits(frame, band, 0.0))
        steady += _components(problem, frame, pos, frc)
    steady_factor = box_factor(steady)
    d = problem.motion.dimension

    early_parts: list[tuple[int, Interval]] = []
    for frame in horizontal:
        j, band = frame.axis, bands[frame.axis]
        D = frame.distance
        # Two valid bounds on the progress by the late window: (λD + speed)t, or the
        # whole move D + overshoot; keep the smaller at the farthest allowed set-point.
        by_time = D.scaled(lam[j] * t_late).shifted(band.speed * t_late)
        whole = D.shifted(band.overshoot)
        far = reach[j]
        u_hi = (by_time if lam[j] * t_late * far + band.speed * t_late <= far + band.overshoot
                else whole)
        pos = _moving_position(frame, frame.constant(-band.undershoot), u_hi)
        _, frc = _tight_axis(problem, frame, band, weight)
        early_parts += [(_POS[j], pos), (_E[j], frc)]
    early = product_phase("early: t <= T", [box_factor(early_parts), steady_factor], d)

    late = product_phase("late: t >= T, horizontal axes near their surfaces",
                         [_late_factor(problem, horizontal, bands, lam, t_bar), steady_factor],
                         d)
    return _assemble(problem, quadrant, (early, late), limits)


def _late_factor(problem: Problem, horizontal: list[AxisFrame], bands: dict[int, Band],
                 lam: dict[int, float], t_bar: float) -> list[dict[int, Affine]]:
    """Vertices of (x_j, e_j) for the moving horizontal axes in the late window."""
    axes = [f.axis for f in horizontal]
    rho_lo = {j: 1.0 - lam[j] * t_bar for j in axes}
    if (len(axes) == 2 and np.isclose(lam[axes[0]], lam[axes[1]], rtol=1e-12)
            and all(r > 0 for r in rho_lo.values())):
        kappa = max(np.exp(lam[j] * t_bar) / rho_lo[j] for j in axes)
        fractions = [(0.0, 0.0), (1.0, 1.0 / kappa), (1.0 / kappa, 1.0), (1.0, 1.0)]
    else:
        fractions = list(itertools.product((0.0, 1.0), repeat=len(axes)))
    offsets = [sorted({bands[j].eps_low, bands[j].eps_high}) for j in axes]
    betas = [sorted({bands[j].beta_low, bands[j].beta_high}) for j in axes]
    # each axis's distance, target and force gain once: the loops below only combine them
    axis_terms_ = [(frame.axis, frame.sigma, frame.distance, frame.target,
                    -frame.sigma * lam[frame.axis] ** 2) for frame in horizontal]
    factor = []
    for phi in fractions:
        for eps in itertools.product(*offsets):
            for beta in itertools.product(*betas):
                part: dict[int, Affine] = {}
                for n, (j, sigma, D, target, gain) in enumerate(axis_terms_):
                    # r = φ D + ε;  x = x_d − σ r;  e = σ(−λ² r + β)
                    r_row, r_const = phi[n] * D.row, phi[n] * D.const + eps[n]
                    part[_POS[j]] = Affine(target.row - sigma * r_row,
                                           target.const - sigma * r_const)
                    part[_E[j]] = Affine(gain * r_row, gain * r_const + sigma * beta[n])
                factor.append(part)
    return factor


# --------------------------------------------------------------------------- alternatives

Bound = Callable[..., QuadrantBounds]
Alternative = Callable[[Problem, Orthant], "QuadrantBounds | None"]


def velocity_capped(bound: Bound, weight: float) -> Alternative:
    """``bound`` with the lower end of σe mixed with the velocity cap, where that can help.

    Under ideal sliding σẋ < (k + f)/λ on a moving axis: while reaching
    σẍ = −λσẋ + k + σd/m ≤ −λσẋ + k + f, and once sliding σẋ = λr only decreases.
    With e = −λẋ − d/m (sliding) or σk − λẋ (reaching), σe ≥ −min(λ²D, k + f) − f
    as well as ≥ −λ²D − f.  The minimum is not affine in the set-point, but every
    θ-mixture lies below the larger of the two lower ends,
    θ(−λ²D − f) + (1 − θ)(−(k + f) − f) ≤ −min(λ²D, k + f) − f, so each
    θ ∈ [0, 1] is a sound affine bound (θ = 1 the unmixed one).  The certified set
    keeps, per orthant, the best piece (:mod:`certify.sets.base`).

    Returns None (nothing different) under non-ideal switching or when the cap
    cannot bind: λ²D̄ ≤ k + f on every moving axis, D̄ its largest reach.
    """
    def alternative(problem: Problem, quadrant: Orthant) -> QuadrantBounds | None:
        if problem.switching.kind != "ideal":
            return None
        binds = False
        for frame in frames(problem, quadrant):
            if frame.moving:
                lam, _, f, k = axis_terms(problem, frame.axis)
                binds |= lam**2 * axis_reach(problem, frame) > k + f
        return bound(problem, quadrant, weight=weight) if binds else None
    alternative.__name__ = f"{bound.__name__}(velocity cap, weight {weight:g})"
    return alternative


def unless_ideal(bound: Bound) -> Alternative:
    """``bound`` as an alternative under non-ideal switching only.

    Under ideal sliding ``phase``'s states lie within ``tight``'s (its early window
    is ``tight``'s box; the late one has σe ∈ [−λ²r − f, −λ²r + f] ⊆ [−λ²D − f, f]
    and positions between start and set-point), so ``tight`` never certifies more
    there; under a boundary layer or sampled switching the bands' offsets can make
    it do so.
    """
    def alternative(problem: Problem, quadrant: Orthant) -> QuadrantBounds | None:
        return None if problem.switching.kind == "ideal" else bound(problem, quadrant)
    alternative.__name__ = f"{bound.__name__} (non-ideal switching)"
    return alternative


#: The mixtures θ of the velocity-capped alternatives.
CAP_WEIGHTS = (0.0, 0.5)

#: Below this λT̄ (no moving z axis), phase's early window moves the axes at most
#: λT̄D: the reaching windows have too little to gain to be tried.
WINDOWS_FROM = 0.2
#: Ends of the reaching windows of :func:`reaching_windows_bounds`, in time constants
#: 1/λ_min of the moving axes (the windows stop at T̄).
WINDOW_ENDS = (0.05, 0.15, 0.3, 0.5, 0.8, 1.2, 1.8, 2.7, 4.0)


def travel_capped_windows(problem: Problem, quadrant: Orthant) -> QuadrantBounds | None:
    """:func:`reaching_windows_bounds` with the travel cap u ≤ P(t_b) in every finite
    window."""
    return reaching_windows_bounds(problem, quadrant, cap_until=np.inf)


def _window_factor(problem: Problem, frame: AxisFrame, far: float, t_a: float,
                   t_b: float, cap_until: float) -> list[dict[int, Affine]]:
    """The corners of one moving axis's box of states in the window [t_a, t_b]
    (:func:`reaching_windows_bounds`)."""
    lam, eta, f, k = axis_terms(problem, frame.axis)
    D = frame.distance
    speed = (k + f) / lam * (-np.expm1(-lam * t_b)) if np.isfinite(t_b) else (k + f) / lam
    u_hi = D.scaled(lam * t_b) if lam * t_b < 1.0 else D
    if np.isfinite(t_b) and lam * t_b <= cap_until:
        # the constant cap also lets a near set-point's positions run past it: where
        # that costs more than it gains is what the alternatives' comparison decides
        travel = (k + f) / lam * (t_b + np.expm1(-lam * t_b) / lam)
        if travel < min(1.0, lam * t_b) * far:
            u_hi = frame.constant(travel)
    e_lo = _sliding_lower_end(frame, lam, f, far, speed)
    e_hi = frame.constant(max(k + eta * np.expm1(-lam * t_a), f))
    pos = _moving_position(frame, frame.constant(0.0), u_hi)
    return box_factor(_components(problem, frame, pos, frame.oriented(e_lo, e_hi)))


def reaching_windows_bounds(problem: Problem, quadrant: Orthant,
                            cap_until: float = 0.0) -> QuadrantBounds | None:
    """``phase`` with its early window cut into windows [t_a, t_b] (ideal sliding only;
    None otherwise), every moving axis z included.

    Per moving axis, for all t, reaching or sliding (σ the direction, D = σ(x_d − x_0)):
    σẋ ≥ 0 and σẋ ≤ V(t) = ((k + f)/λ)(1 − e^{−λt}) (while reaching
    σẍ = −λσẋ + k + σd/m ≤ −λσẋ + k + f from rest; once sliding σẋ = λr only
    decreases), and σẋ ≤ λD, so the progress u = σ(x − x_0) ≤ min(D, λDt), and
    u ≤ P(t) = ∫V = ((k + f)/λ)(t − (1 − e^{−λt})/λ); the constant P puts the near
    set-points' positions beyond them, so it is used only up to ``cap_until`` (the
    variants are separate alternatives: the certified set keeps the better piece).
    The windows end at :data:`WINDOW_ENDS`/λ_min.  While reaching
    σẍ ≥ −λσẋ + η, so σẋ ≥ (η/λ)(1 − e^{−λt}) and σe = k − λσẋ ≤
    k − η(1 − e^{−λt}); sliding σe = −λσẋ − σd/m ≤ f.  And σe ≥ −λσẋ − f ≥
    −min(λ²D, λV(t)) − f.  In a window [t_a, t_b]:

    - u ∈ [0, min(1, λt_b) D] (in the windows with λt_b ≤ ``cap_until``, [0, P(t_b)]
      where that is less at the farthest set-point);
    - σe ∈ [lo, max(k − η(1 − e^{−λt_a}), f)], lo the larger there of −λ²D − f and
      −λV(t_b) − f (both hold; the hull needs one affine end).

    So the force the reaching phase asks for at its start (σe = k at t = 0, at the
    start) is no longer paired with positions near the set-point.  The windows end at
    T̄ = max_j λ_j D̄_j/η_j (every axis slides from then on); after it the late window:
    :func:`phase_bounds`'s wedge for the horizontal axes, and for a moving z axis
    σe_z ∈ [−λ²D − f, f] (sliding), positions between start and set-point.  With an
    unbounded reach (T̄ = ∞) the last window is [t_a, ∞).  None (not tried) when
    no z axis moves and λT̄ < :data:`WINDOWS_FROM` on every axis.
    """
    if problem.switching.kind != "ideal":
        return None
    fr = frames(problem, quadrant)
    moving = [f for f in fr if f.moving]
    if not moving:
        return None
    reach = {f.axis: axis_reach(problem, f) for f in moving}
    terms = {f.axis: axis_terms(problem, f.axis) for f in moving}
    t_all = max(terms[j][0] * reach[j] / terms[j][1] for j in terms)
    if 2 not in terms and max(terms[j][0] for j in terms) * t_all < WINDOWS_FROM:
        return None
    lam_min = min(t[0] for t in terms.values())
    ends = [c / lam_min for c in WINDOW_ENDS if c / lam_min < t_all] + [t_all]

    steady: list[tuple[int, Interval]] = []
    limits: list[tuple[float, float]] = []
    for frame in fr:
        if frame.moving:
            limits.append(_box_limits(frame, Band(rate=terms[frame.axis][1]), reach[frame.axis]))
            continue
        pos, frc, band = _held(problem, frame)
        limits.append(_box_limits(frame, band, 0.0))
        steady += _components(problem, frame, pos, frc)
    steady_factor = box_factor(steady)
    d = problem.motion.dimension

    phases = []
    t_a = 0.0
    for t_b in ends:
        per_axis = [_window_factor(problem, frame, reach[frame.axis], t_a, t_b, cap_until)
                    for frame in moving]
        phases.append(product_phase(f"reaching window {t_a:.3g} <= t <= {t_b:.3g} s",
                                    [*per_axis, steady_factor], d))
        t_a = t_b
    if np.isfinite(t_all):
        horizontal = [f for f in moving if f.axis < 2]
        factors = [steady_factor]
        if horizontal:
            lam = {f.axis: terms[f.axis][0] for f in horizontal}
            bands = {f.axis: Band(beta_low=-terms[f.axis][2], beta_high=terms[f.axis][2],
                                  rate=terms[f.axis][1]) for f in horizontal}
            t_bar = max(lam[j] * reach[j] / terms[j][1] for j in lam)
            factors.append(_late_factor(problem, horizontal, bands, lam, t_bar))
        for frame in moving:
            if frame.axis == 2:  # sliding: σẋ = λr ≤ λD and < (k + f)/λ
                lam, _, f, k = terms[2]
                pos = _moving_position(frame, frame.constant(0.0), frame.distance)
                lo = _sliding_lower_end(frame, lam, f, reach[2], (k + f) / lam)
                factors.append(box_factor(_components(
                    problem, frame, pos, frame.oriented(lo, frame.constant(f)))))
        phases.append(product_phase("late: every moving axis sliding", factors, d))
    return _assemble(problem, quadrant, tuple(phases), limits)
