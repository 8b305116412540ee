"""Bands: how far the switching semantics lets one axis stray from ideal sliding."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from certify.bounds.core import AXIS_NAMES, axis_terms
from certify.errors import ProblemError
from certify.problem import Problem


@dataclass(frozen=True)
class Band:
    """How far one axis strays from ideal sliding under the switching semantics.

    With D = σ(x_d − x_0), r = σ(x_d − x) the distance left and σ the direction of
    motion, every method's ideal-sliding facts widen to

    - positions: σ(x − x_0) ∈ [−undershoot, D + overshoot];
    - speed: σẋ ≤ λ D + speed;
    - force per unit mass: σe ∈ [−λ²D − F/m − e_low, k + e_high];
    - once every axis is near its surface (the late window): σe = −λ² r + β with
      β ∈ [beta_low, beta_high], and r = ρ D e^{−λt} + ε with ε ∈ [eps_low, eps_high];
    - the surface (or the layer) is reached at a rate of at least ``rate``;
    - the late window's β holds from ``settle`` seconds after every horizontal axis
      has reached its surface (or entered its layer).

    Derivations, per semantics (f = F/m, k = f + η):

    *ideal*: all zero, β ∈ [−f, f], rate η.

    *boundary layer* φ: outside the layer (s < −φ) σṡ = k + σd/m ≥ η; inside,
    ṡ = −(k/φ)s + d/m keeps s ∈ [−φ, s̄], s̄ = φ f/k, and s ≥ −max(λD, s̄)
    throughout (a disturbance against the motion can hold s at −s̄ even when
    the start was nearer the surface).  Then ṙ = −λ r − s gives
    −s̄/λ ≤ r ≤ max(D, s̄/λ) ≤ D + s̄/λ (the axis may settle behind its start
    when D < s̄/λ), σẋ = s + λr ≤ λD + 2s̄, and e = −λ² r − (λ + k/φ)s, so
    σe ∈ [−λ²D − 2λs̄ − f, k + λ(φ + s̄)] and
    ε ∈ [−s̄/λ, s̄/λ + φ²/k] (the transient in the layer decays at rate k/φ).
    The switching term −(k/φ)s swings from k at the layer's edge to within ±f
    once that transient has decayed: with t_e the entry time (σs(t_e) ∈ [−φ, 0])
    and E = e^{−(k/φ)(t − t_e)}, σs(t) = σs(t_e)E + σ∫e^{−(k/φ)(t−τ)}d/m dτ ∈
    [−s̄ − (φ − s̄)E, s̄].  So ``settle`` = τ = (φ/k) ln(1/E_τ) after the entry
    (E ≤ E_τ = :data:`LAYER_DECAY`),
    β = −(λ + k/φ)σs ∈ [−λs̄ − f, λs̄ + f + (λ + k/φ)(φ − s̄)E_τ]: the
    disturbance's own ±f plus a remainder E_τ of the entry swing, not k.

    *sampled* T: over one sample, λ|ẋ(t) − ẋ(t_k)| ≤ ε_T = λT(λV + k + f) with
    V = max(λD̄ + s_T, 2 s_T) ≥ |ẋ|, so σṡ ≥ η − ε_T before the first crossing
    of s = 0 and afterwards |s| ≤ s_T = (k + f + ε_T) T.  Solving for each form of
    V and keeping the larger, s_T = max([(k + f)T(1 + λT) + λ³T²D̄] / (1 − λ²T²),
    (k + f)T(1 + λT) / (1 − 2λ²T²)).  Then |r| overshoots by at most
    s_T/λ either way, and by less: u = x − x_d obeys u̇ = −λu + s, so it
    follows the *mean* of s, which the chattering keeps below s_T
    (:func:`sampled_drift`: overshoot = undershoot = m̄/λ + C); e = −λẋ(t_k) − k sgn s(t_k) gives
    σe ∈ [−λ²D − 2λs_T − k, k + 2λs_T], β ∈ ±(λs_T + k + λ²VT) and
    ε ∈ [−s_T/λ − 2 s_T T̄, 2 s_T/λ].
    """

    overshoot: float = 0.0
    undershoot: float = 0.0
    speed: float = 0.0
    e_low: float = 0.0
    e_high: float = 0.0
    beta_low: float = 0.0
    beta_high: float = 0.0
    eps_low: float = 0.0
    eps_high: float = 0.0
    rate: float = 0.0
    settle: float = 0.0


#: E_τ: the fraction of the layer-entry swing of the switching term left when the
#: boundary layer's late window starts (:class:`Band`); smaller costs a longer early
#: window, (φ/k) ln(1/E_τ) seconds more.
LAYER_DECAY = 1e-3


def axis_band(problem: Problem, axis: int, reach: float, t_bar: float | None = None) -> Band:
    """The :class:`Band` of one axis (0, 1, 2 = x, y, z) for the problem's switching
    semantics.

    ``reach`` bounds D on this axis (0 for a held axis); ``t_bar`` (the late
    window's start) is only needed for the sampled semantics' ε.
    """
    lam, eta, f, k = axis_terms(problem, axis)
    sw = problem.switching
    if sw.kind == "ideal":
        return Band(beta_low=-f, beta_high=f, rate=eta)
    if sw.kind == "boundary_layer":
        phi = float(sw.layer_width)  # type: ignore[arg-type]
        s_bar = phi * f / k
        swing_left = (lam + k / phi) * (phi - s_bar) * LAYER_DECAY
        return Band(overshoot=s_bar / lam, undershoot=s_bar / lam, speed=2 * s_bar,
                    e_low=2 * lam * s_bar,
                    e_high=lam * (phi + s_bar), beta_low=-lam * s_bar - f,
                    beta_high=lam * s_bar + f + swing_left, eps_low=-s_bar / lam,
                    eps_high=s_bar / lam + phi**2 / k, rate=eta,
                    settle=(phi / k) * np.log(1.0 / LAYER_DECAY))
    T = float(sw.sample_time)  # type: ignore[arg-type]
    if not np.isfinite(reach):
        raise ProblemError(f"{problem.path}: motion.depth_range must bound the depth from "
                           "below and above for sampled switching (the chattering bound "
                           "needs the largest travel)")
    if not lam * T < 1:
        raise ProblemError(f"{problem.path}: certify.sample_time must be < 1/lambda = "
                           f"{1 / lam:g} s for a sound bound, got {T:g}")
    if not 2 * (lam * T) ** 2 < 1:
        raise ProblemError(f"{problem.path}: certify.sample_time must be < 1/(√2 lambda) = "
                           f"{1 / (np.sqrt(2) * lam):g} s for a sound bound, got {T:g}")
    base = (k + f) * T * (1 + lam * T)
    # After the first crossing ẋ = s + λr can also reach −2 s_T (r ≥ −s_T/λ), so V is
    # the larger of λD̄ + s_T and 2 s_T; s_T solves s = (k + f)T + λT²(λV + k + f).
    s_T = max((base + lam**3 * T**2 * reach) / (1 - lam**2 * T**2),
              base / (1 - 2 * (lam * T) ** 2))
    V = max(lam * reach + s_T, 2 * s_T)
    eps_rate = lam * T * (lam * V + k + f)
    if not eta > eps_rate:
        raise ProblemError(
            f"{problem.path}: certify.sample_time must be short enough that eta exceeds the "
            f"sampling error {eps_rate:.3g} on axis {AXIS_NAMES[axis]} (got T = {T:g} s)")
    tb = 0.0 if t_bar is None else t_bar
    beta = lam * s_T + k + lam**2 * V * T
    drift = min(s_T / lam, sampled_drift(s_T, T, eta - eps_rate, f + eps_rate, lam))
    return Band(overshoot=drift, undershoot=drift, speed=2 * s_T,
                e_low=2 * lam * s_T + eta, e_high=2 * lam * s_T, beta_low=-beta,
                beta_high=beta, eps_low=-s_T / lam - 2 * s_T * tb, eps_high=2 * s_T / lam,
                rate=eta - eps_rate)


def sampled_drift(s_T: float, T: float, rate: float, swing: float, lam: float) -> float:
    r"""How far sampled switching can carry one axis past its set-point (or behind its
    start): m̄/λ + C, with m̄ the largest long-run mean of s and C the largest excess of
    ∫s over it on any interval.  ``inf`` when the argument does not apply.

    After the first crossing of s = 0 (u = x − x_d ≤ 0 there, oriented along the
    motion), per sample with s_k = s(t_k): s_k > 0 gives ṡ ∈ [−K', −η'],
    s_k < 0 gives ṡ ∈ [η', K'], s_k = 0 gives |ṡ| ≤ f' (f' = f + ε_T), where
    K' = s_T/T = k + f + ε_T and η' = η − ε_T (``rate``), and |s| ≤ s_T.  A storage
    function W(s, mode), mode = sgn s_k, with W' ṡ ≤ m̄ − s in every mode and no
    upward jump at the sample instants where the mode changes, gives
    ∫_a^b s ≤ m̄ (b − a) + C, C = sup W − inf W.  With W_d (s_k > 0) =
    (s − m̄)²/(2η') above m̄ and (m̄ − s)²/(2K') below, W_u (s_k ≤ 0) =
    Δ − (s − m̄)²/(2η') above m̄ and Δ − (m̄ − s)²/(2K') below, the conditions
    hold when Δ = m̄²/K' (down → up below 0, up → down just above 0) and
    (s_T − m̄)²/η' ≤ Δ (up → down at the peak s ≤ K'T = s_T), i.e.

    .. math::  \bar m = \frac{s_T}{1 + \sqrt{η'/K'}},

    and s_k = 0 needs f'T ≤ m̄ (s stays below m̄ in that sample).  Then
    u(t) ≤ ∫ e^{−λ(t−τ)} s dτ ≤ m̄/λ + C (Abel summation with the increasing
    weight), and the same bound holds for −s behind the start.  The mean is
    attained: the disturbance that descends slowly above m̄ and fast below it keeps
    s near its peak (policy ``drift`` of :mod:`certify.simulate.policies`).
    """
    if not (rate > 0 and s_T > 0):
        return float("inf")
    K = s_T / T
    mbar = s_T / (1.0 + np.sqrt(rate / K))
    if swing * T > mbar:
        return float("inf")
    delta = mbar**2 / K
    w_high = max((s_T - mbar) ** 2 / (2 * rate), (mbar + s_T) ** 2 / (2 * K), delta)
    w_low = min(0.0, delta - (mbar + s_T) ** 2 / (2 * K), delta - (s_T - mbar) ** 2 / (2 * rate))
    return float(mbar / lam + (w_high - w_low))
