"""The bound methods for many designs at once, for every motion kind, under
every switching semantics.

:func:`certify.bounds.paper_bounds`, :func:`~certify.bounds.tight_bounds` (and its
velocity-capped alternatives) and :func:`~certify.bounds.phase_bounds` with a
leading design axis: the same states, term for term, as
:class:`~certify.batch.stacked.StackedBounds`, widened by each axis's
:class:`~certify.bounds.Band` (:func:`bands`).  ``axes`` are the moving axes
(0 for x, 1 for y, 2 for z), one set-point coordinate and one sign of the orthant
σ each; the other axes are held.  A moving z enters as its depth and as
G = g − e_z, both affine in the set-point (``phase`` bounds it as ``tight`` does:
:func:`certify.bounds.phase_bounds`).  Which designs a method's other
alternatives could change is said by :func:`cap_binds` and :func:`windows_apply`:
the velocity caps are computed here too, and so are the reaching windows
(:mod:`certify.batch.windows`).  In x-y-z motion ``phase``'s reaching time and late
window are the horizontal axes', and z keeps ``tight``'s interval in both windows.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from certify.batch.stacked import Affine, Box, Designs, StackedBounds, StackedPhase
from certify.bounds import Orthant
from certify.bounds.band import LAYER_DECAY
from certify.bounds.methods import WINDOWS_FROM

Axes = tuple[int, ...]
Interval = tuple[Affine, Affine]


@dataclass(frozen=True)
class Bands:
    """:class:`certify.bounds.Band` of every design and axis: each field (n, 3), for
    x, y, z (:func:`certify.bounds.axis_band`), and ``sound`` (n, 3): where the
    single path clearly can bound the axis (sampled switching needs λT < 1/√2 and η
    above the sampling error; it refuses beyond, and at the limits it decides)."""

    overshoot: np.ndarray
    undershoot: np.ndarray
    speed: np.ndarray
    e_low: np.ndarray
    e_high: np.ndarray
    beta_low: np.ndarray
    beta_high: np.ndarray
    eps_low: np.ndarray
    eps_high: np.ndarray
    rate: np.ndarray
    settle: np.ndarray
    sound: np.ndarray


def bands(designs: Designs, reach: np.ndarray | None = None,
          t_bar: np.ndarray | None = None) -> Bands:
    """Every axis's band, with the reach D̄ (n, 3) of each axis (0 for a held one,
    the default) and the late window's start T̄ (n,) where the semantics need them:
    ideal sliding's (β ∈ [−f, f], rate η, no widening); a boundary layer φ's (with
    s̄ = φf/k: overshoot = undershoot = s̄/λ, speed 2s̄, e_low = 2λs̄,
    e_high = λ(φ + s̄), β ∈ [−λs̄ − f, λs̄ + f + swing], ε ∈ [−s̄/λ, s̄/λ + φ²/k],
    settle (φ/k) ln(1/E_τ)); sampled switching's (the chattering s_T, the speed cap
    V, the sampling error λT(λV + k + f) and the drift of
    :func:`certify.bounds.band.sampled_drift`)."""
    f = designs.force / designs.mass[:, None]
    lam, eta = designs.surface_slope[:, :3], designs.reaching_rate[:, :3]
    k = f + eta
    zero = np.zeros_like(f)
    reach = zero if reach is None else reach
    tb = (np.zeros(len(designs)) if t_bar is None else t_bar)[:, None]
    phi = designs.layer_width[:, None]
    T = designs.sample_time[:, None]
    layer = np.broadcast_to(~np.isnan(phi), f.shape)
    sampled = np.broadcast_to(~np.isnan(T), f.shape)
    ideal = dict(overshoot=zero, undershoot=zero, speed=zero, e_low=zero, e_high=zero,
                 beta_low=-f, beta_high=f, eps_low=zero, eps_high=zero, rate=eta, settle=zero)
    chosen = ideal
    sound = ~sampled
    # each semantics' formulas only where some design has it (most batches have one)
    with np.errstate(all="ignore"):
        if sampled.any():
            base = (k + f) * T * (1 + lam * T)
            s_T = np.maximum((base + lam**3 * T**2 * reach) / (1 - lam**2 * T**2),
                             base / (1 - 2 * (lam * T) ** 2))
            V = np.maximum(lam * reach + s_T, 2 * s_T)
            eps_rate = lam * T * (lam * V + k + f)
            beta = lam * s_T + k + lam**2 * V * T
            bound, settled = _drift(s_T, T, eta - eps_rate, f + eps_rate, lam)
            drift = np.minimum(s_T / lam, bound)
            chatter = dict(overshoot=drift, undershoot=drift, speed=2 * s_T,
                           e_low=2 * lam * s_T + eta, e_high=2 * lam * s_T, beta_low=-beta,
                           beta_high=beta, eps_low=-s_T / lam - 2 * s_T * tb,
                           eps_high=2 * s_T / lam, rate=eta - eps_rate, settle=zero)
            chosen = _where(sampled, chatter, chosen)
            # the single path's limits, with a margin: its rounding may differ by an
            # ulp, and a design at a limit is its to refuse or not
            clear = 1 - 1e-12
            sound = ~sampled | ((lam * T < clear) & (2 * (lam * T) ** 2 < clear)
                                & (eta * clear > eps_rate) & settled)
        if layer.any():
            s_bar = phi * f / k
            swing = (lam + k / phi) * (phi - s_bar) * LAYER_DECAY
            wide = dict(overshoot=s_bar / lam, undershoot=s_bar / lam, speed=2 * s_bar,
                        e_low=2 * lam * s_bar, e_high=lam * (phi + s_bar),
                        beta_low=-lam * s_bar - f, beta_high=lam * s_bar + f + swing,
                        eps_low=-s_bar / lam, eps_high=s_bar / lam + phi**2 / k, rate=eta,
                        settle=(phi / k) * np.log(1.0 / LAYER_DECAY) + zero)
            chosen = _where(layer, wide, chosen)
    # (fresh arrays: no field is another's, or the designs')
    return Bands(**{name: np.array(chosen[name], copy=True) for name in ideal}, sound=sound)


def _where(mask: np.ndarray, these: dict[str, np.ndarray],
           others: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Per field, ``these`` where ``mask`` holds, ``others`` elsewhere."""
    if mask.all():
        return these
    return {name: np.where(mask, these[name], others[name]) for name in others}


def _drift(s_T: np.ndarray, T: np.ndarray, rate: np.ndarray, swing: np.ndarray,
           lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`certify.bounds.band.sampled_drift`, every design and axis at once, and
    where its conditions (rate > 0, s_T > 0, swing·T ≤ m̄) are not within rounding of
    their thresholds."""
    with np.errstate(all="ignore"):
        K = s_T / T
        mbar = s_T / (1.0 + np.sqrt(rate / K))
        delta = mbar**2 / K
        w_high = np.maximum(np.maximum((s_T - mbar) ** 2 / (2 * rate),
                                       (mbar + s_T) ** 2 / (2 * K)), delta)
        w_low = np.minimum(np.minimum(0.0, delta - (mbar + s_T) ** 2 / (2 * K)),
                           delta - (s_T - mbar) ** 2 / (2 * rate))
        drift = mbar / lam + (w_high - w_low)
        settled = ((np.abs(rate) > ROUNDING * np.abs(swing)) & (s_T > 0)
                   & ~(np.abs(swing * T - mbar) <= ROUNDING * np.abs(mbar)))
    return np.where((rate > 0) & (s_T > 0) & ~(swing * T > mbar), drift, np.inf), settled


def paper_bounds(designs: Designs, axes: Axes, sigma: Orthant) -> StackedBounds:
    """The paper's states (Eq. 28) in orthant σ, every design at once (ideal sliding).

    Per moving axis j with D = σ_j (x_{d,j} − x_{0,j}), f = F_j/m: x between start
    and set-point, σe ∈ [−λ²D − f, 3f + η]; a held axis at its start with
    e ∈ [−f, f]; z held with G ∈ [g − f_z, g + f_z] (:func:`certify.bounds.paper_bounds`).
    """
    f = designs.force / designs.mass[:, None]
    return _box_bounds(designs, axes, sigma, bands(designs), upper=3 * f + designs.reaching_rate[
        :, :3], widened=False)


def tight_bounds(designs: Designs, axes: Axes, sigma: Orthant,
                 weight: float = 1.0) -> StackedBounds:
    """``tight``'s states: σ(x − x_0) ∈ [−undershoot, D + overshoot],
    σe ∈ [−λ²D − f − e_low, k + e_high], k = f + η, and with ``weight`` θ < 1
    (ideal sliding) the lower end θ(−λ²D − f) + (1 − θ)(−(k + f) − f), the velocity
    cap's mixture (:func:`certify.bounds.tight_bounds`,
    :func:`certify.bounds.velocity_capped`)."""
    band = bands(designs, _reach(designs, axes, sigma))
    f = designs.force / designs.mass[:, None]
    return _box_bounds(designs, axes, sigma, band,
                       upper=f + designs.reaching_rate[:, :3] + band.e_high, weight=weight)


def _reach(designs: Designs, axes: Axes, sigma: Orthant) -> np.ndarray:
    """(n, 3): each axis's reach D̄ toward σ, 0 for a held axis (what its band takes)."""
    out = np.zeros((len(designs), 3))
    out[:, axes] = designs.reach(sigma, axes)
    return out


def cap_binds(designs: Designs, axes: Axes, sigma: Orthant) -> tuple[np.ndarray, np.ndarray]:
    """(n,) each: where the velocity cap can bind, λ²D̄ > k + f on some moving axis
    (elsewhere :func:`certify.bounds.velocity_capped` offers nothing different), and
    where that test is within rounding of its threshold (the single path's to make)."""
    f = designs.force[:, axes] / designs.mass[:, None]
    k = f + designs.reaching_rate[:, axes]
    cap = designs.surface_slope[:, axes] ** 2 * designs.reach(sigma, axes)
    # the cap is ideal sliding's only
    binds = designs.ideal & np.any(cap > k + f, axis=1)
    near = designs.ideal & np.any(np.abs(cap - (k + f)) <= ROUNDING * (k + f), axis=1)
    return binds, near


#: A choice between formulas this close (relative) to its threshold is left to the
#: single path, whose rounding may differ by an ulp.
ROUNDING = 1e-12


def held_axis(designs: Designs, band: Bands, j: int,
          d: int) -> tuple[Interval, Interval, np.ndarray]:
    """A held axis j: at its start with e ∈ [−f, f] (ideal sliding, or undisturbed), or
    wobbling within its band (:func:`certify.bounds.methods._held`); and the wobble."""
    n = len(designs)
    f = designs.force[:, j] / designs.mass
    k = f + designs.reaching_rate[:, j]
    rest = designs.ideal | (f == 0)
    wobble = np.where(rest, 0.0, np.maximum(band.overshoot[:, j], band.undershoot[:, j]))
    spread = np.where(rest, f, np.maximum(k + band.e_high[:, j], f + band.e_low[:, j]))
    zero_row = np.zeros((n, d))
    x0 = designs.start[:, j]
    return (((zero_row, x0 - wobble), (zero_row, x0 + wobble)),
            ((zero_row, -spread), (zero_row, spread)), wobble)


def _unsettled(designs: Designs, axes: Axes, band: Bands) -> np.ndarray:
    """(n,): a band the single path cannot make sound (or not clearly), on a moving
    axis or on a held one it bounds by its band (disturbed, not ideal)."""
    f = designs.force / designs.mass[:, None]
    held = [j for j in range(3) if j not in axes]
    banded = ~designs.ideal[:, None] & (f[:, held] != 0)
    return (np.any(~band.sound[:, axes], axis=1)
            | np.any(banded & ~band.sound[:, held], axis=1))


def _box_bounds(designs: Designs, axes: Axes, sigma: Orthant, band: Bands, *,
                upper: np.ndarray, weight: float = 1.0, widened: bool = True,
                progress: tuple[np.ndarray, np.ndarray] | None = None) -> StackedBounds:
    """A box of states: per moving axis σ(x − x_0) ∈ [−undershoot, s D + a] with
    (s, a) = ``progress`` (default (1, overshoot): to the set-point and past it by the
    band) and σe ∈ [lo, ``upper``], lo = θ(−λ²D − f − e_low) + (1 − θ)(−3f − η),
    θ = ``weight``; the held axes and z within their bands.  ``widened`` False: the
    paper's box, which ignores the band."""
    n, d = len(designs), len(axes)
    s = np.asarray(sigma, dtype=float)
    start = designs.start
    f = designs.force / designs.mass[:, None]
    lam2 = designs.surface_slope[:, :3] ** 2
    capped = -3 * f - designs.reaching_rate[:, :3]             # −(k + f) − f
    over = band.overshoot if widened else np.zeros_like(f)
    under = band.undershoot if widened else np.zeros_like(f)
    e_low = band.e_low if widened else np.zeros_like(f)
    zero_row = np.zeros((n, d))
    positions: list[Interval] = []
    forces: list[Interval] = []
    limits_lo, limits_hi = start.copy(), start.copy()
    for j in range(3):
        if j not in axes:
            position, force, wobble = held_axis(designs, band, j, d)
            positions.append(position)
            forces.append(force)
            limits_lo[:, j], limits_hi[:, j] = start[:, j] - wobble, start[:, j] + wobble
            continue
        col = axes.index(j)
        unit = np.zeros((n, d))
        unit[:, col] = 1.0
        sj = s[col]
        x0 = start[:, j]
        scale, add = (np.ones(n), over[:, j]) if progress is None else (progress[0][:, col],
                                                                        progress[1][:, col])
        behind = (zero_row, x0 - sj * under[:, j])
        ahead = (scale[:, None] * unit, (1.0 - scale) * x0 + sj * add)
        positions.append((behind, ahead) if sj > 0 else (ahead, behind))
        # σe ≥ −λ²D − f − e_low, affine: row −λ²σ e_j, constant λ²σ x_0 − f − e_low
        low = (-(weight * lam2[:, j] * sj)[:, None] * unit,
               weight * (lam2[:, j] * sj * x0 - f[:, j] - e_low[:, j])
               + (1 - weight) * capped[:, j])
        high = (zero_row, upper[:, j])
        forces.append((low, high) if sj > 0 else ((-high[0], -high[1]), (-low[0], -low[1])))
    g = designs.gravity
    # G = g − e_z (:func:`certify.bounds.core.state_box`), affine in a moving z
    (row_low, e_z_low), (row_high, e_z_high) = forces[2]
    G = ((zero_row - row_high, g - e_z_high), (zero_row - row_low, g - e_z_low))
    intervals = (positions[0], positions[1], positions[2], forces[0], forces[1], G)
    reach = designs.reach(sigma, axes)
    A_extra, b_extra = reach_rows(designs, axes, sigma, reach)
    x0 = start[:, axes]
    near = x0 - s * under[:, axes]
    far = x0 + s * (reach + over[:, axes])
    limits_lo[:, axes], limits_hi[:, axes] = np.minimum(near, far), np.maximum(near, far)
    return StackedBounds(tuple(sigma), x0, (StackedPhase((intervals,)),), A_extra, b_extra,
                         limits_lo, limits_hi, reach, _unsettled(designs, axes, band))


def reach_rows(designs: Designs, axes: Axes, sigma: Orthant,
               reach: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rows σ_j(p_j − x_{0,j}) ≤ D̄_j of the moving axes, (n, d, d) and (n, d), given
    the ``reach`` D̄ (n, d) (:func:`certify.bounds.core.reach_rows`); a zero row that
    cuts nothing where the reach is infinite (downward z)."""
    n, d = len(designs), len(axes)
    s = np.asarray(sigma, dtype=float)
    bounded = np.isfinite(reach)
    A = np.broadcast_to(np.diag(s), (n, d, d)) * bounded[:, :, None]
    b = np.where(bounded, reach + s * designs.start[:, axes], 1.0)
    return A, b


def windows_apply(designs: Designs, axes: Axes,
                  sigma: Orthant) -> tuple[np.ndarray, np.ndarray]:
    """(n,) each: where ``phase``'s reaching-window alternatives are tried (ideal
    sliding), λT̄ ≥ :data:`certify.bounds.methods.WINDOWS_FROM` on some moving axis,
    and always when z moves (:func:`certify.bounds.methods.reaching_windows_bounds`);
    and where that test is within rounding of its threshold (the single path may
    try them or not; counted as tried)."""
    if 2 in axes:
        return designs.ideal.copy(), np.zeros(len(designs), dtype=bool)
    lam = designs.surface_slope[:, axes]
    with np.errstate(invalid="ignore"):
        value = np.max(lam, axis=1) * reaching_time(designs, axes, sigma)
        near = designs.ideal & (np.abs(value - WINDOWS_FROM) <= ROUNDING * WINDOWS_FROM)
    return designs.ideal & (value >= WINDOWS_FROM * (1 - ROUNDING)), near


def reaching_time(designs: Designs, axes: Axes, sigma: Orthant) -> np.ndarray:
    """T̄ = max_j λ_j D̄_j / rate_j over the moving axes (n,): every axis is on its
    surface (or in its layer) from then on."""
    lam = designs.surface_slope[:, axes]
    rate = bands(designs, _reach(designs, axes, sigma)).rate[:, axes]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.max(lam * designs.reach(sigma, axes) / rate, axis=1)


def phase_bounds(designs: Designs, axes: Axes, sigma: Orthant,
                 weight: float = 1.0) -> StackedBounds:
    """``phase``'s states (:func:`certify.bounds.phase_bounds`); ``weight`` θ < 1 mixes
    the early window's lower end of σe with the velocity cap, as :func:`tight_bounds`.

    *Early* (t ≤ T_late = T̄ + the bands' settling): per moving axis
    u = σ(x − x_0) ∈ [−undershoot, u_hi] with u_hi = (λD + speed) T_late where that
    is less at the farthest set-point than D + overshoot (else the latter), and
    ``tight``'s σe: a box.  *Late*: r = φD + ε, x = x_d − σr, σe = −λ²r + β with β
    and ε over the band's ranges and the fractions φ at the wedge's vertices
    (0, 0), (1, 1/κ), (1/κ, 1), (1, 1), κ = max_j e^{λ_j T̄}/(1 − λ_j T̄), when two
    axes move with one λ and 1 − λ_j T̄ > 0, else at the corners of [0, 1] per
    axis.  Held axes keep their box in both windows.
    """
    f = designs.force / designs.mass[:, None]
    lam = designs.surface_slope[:, axes]
    reach = designs.reach(sigma, axes)
    # the reaching time and the late window are the horizontal axes' (x-y-z: a moving
    # z keeps tight's whole-motion interval in both windows)
    flat = np.array([j < 2 for j in axes])
    horizontal = tuple(j for j in axes if j < 2)
    t_bar = reaching_time(designs, horizontal, tuple(q for q, h in zip(sigma, flat,
                                                                       strict=True) if h))
    band = bands(designs, _reach(designs, axes, sigma), t_bar)
    t_late = t_bar + np.max(band.settle[:, horizontal], axis=1)
    speed, over = band.speed[:, axes], band.overshoot[:, axes]
    # progress by T_late: (λD + speed) T_late, or the whole move D + overshoot, the
    # smaller at the farthest set-point
    with np.errstate(invalid="ignore"):     # a downward z's reach may be infinite
        timed = lam * t_late[:, None] * reach + speed * t_late[:, None]
        by_time = (timed <= reach + over) & flat
        near = np.any(flat & (np.abs(timed - (reach + over)) <= ROUNDING * (reach + over)),
                      axis=1)
    progress = (np.where(by_time, lam * t_late[:, None], 1.0),
                np.where(by_time, speed * t_late[:, None], over))
    early = _box_bounds(designs, axes, sigma, band,
                        upper=f + designs.reaching_rate[:, :3] + band.e_high, weight=weight,
                        progress=progress)
    early = replace(early, unsettled=early.unsettled | near)
    late = StackedPhase(late_boxes(designs, axes, sigma, t_bar, band, early.phases[0].boxes[0]))
    return replace(early, phases=(early.phases[0], late))


def late_boxes(designs: Designs, axes: Axes, sigma: Orthant, t_bar: np.ndarray,
                band: Bands, early: Box) -> tuple[Box, ...]:
    """The late window's states as one box per vertex φ of the fractions and end of
    each moving axis's ε: x_j = x_{d,j} − σ_j(φ_j D_j + ε_j) and
    σe_j = −λ_j²(φ_j D_j + ε_j) + β_j with β_j over the band's range; the early box's
    components elsewhere (the corners of every box are the single path's vertices)."""
    n, d = len(designs), len(axes)
    s = np.asarray(sigma, dtype=float)
    # the moving horizontal axes (set-point column, axis): a moving z keeps its box
    moving = [(col, j) for col, j in enumerate(axes) if j < 2]
    lam = designs.surface_slope[:, [j for _, j in moving]]
    zero, one = np.zeros(n), np.ones(n)
    if len(moving) == 2:
        rho_lo = 1.0 - lam * t_bar[:, None]
        wedge = np.isclose(lam[:, 0], lam[:, 1], rtol=1e-12) & np.all(rho_lo > 0, axis=1)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            kappa = np.max(np.exp(lam * t_bar[:, None]) / rho_lo, axis=1)
        inv = np.where(wedge, 1.0 / np.where(wedge, kappa, 1.0), 0.0)
        # (0, 0), (1, 1/κ), (1/κ, 1), (1, 1) on the wedge; (0, 0), (1, 0), (0, 1), (1, 1) else
        fractions = [(zero, zero), (one, inv), (np.where(wedge, inv, 0.0), one), (one, one)]
    else:
        fractions = [(zero,), (one,)]
    layer = bool(np.any(~designs.ideal))
    offsets = [(band.eps_low[:, j], band.eps_high[:, j]) if layer else (zero,)
               for _, j in moving]
    boxes = []
    for phi in fractions:
        for eps in _product(offsets):
            parts = list(early)
            for k, (col, j) in enumerate(moving):
                unit = np.zeros((n, d))
                unit[:, col] = 1.0
                x0, sj = designs.start[:, j], s[col]
                lam2 = lam[:, k] ** 2
                # r = φD + ε: x = (1 − φ) x_d + φ x_0 − σε, e = −λ²φ(x_d − x_0) − σλ²ε + σβ
                x = ((1.0 - phi[k])[:, None] * unit, phi[k] * x0 - sj * eps[k])
                e_row = -(lam2 * phi[k])[:, None] * unit
                e_const = lam2 * phi[k] * x0 - sj * lam2 * eps[k]
                beta = ((band.beta_low[:, j], band.beta_high[:, j]) if sj > 0
                        else (-band.beta_high[:, j], -band.beta_low[:, j]))
                parts[j] = (x, x)
                parts[3 + j] = ((e_row, e_const + beta[0]), (e_row, e_const + beta[1]))
            boxes.append(tuple(parts))
    return tuple(boxes)


def _product(choices: list[tuple[np.ndarray, ...]]) -> list[tuple[np.ndarray, ...]]:
    """Every combination of one entry per list (itertools.product over arrays)."""
    out: list[tuple[np.ndarray, ...]] = [()]
    for options in choices:
        out = [(*combo, option) for combo in out for option in options]
    return out
