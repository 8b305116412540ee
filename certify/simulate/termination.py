r"""When a run may stop: the limit t → ∞ and the envelope of the remaining transient.

After the policy window [0, horizon] every policy holds its disturbance, so each
(set-point, policy) column ends under a constant δ = d/m per axis.  A fixed
horizon is not enough: set-points just outside the safe set fail only when
nearly at rest (Table I, F = 3 N: y_d = 0.2105 m under corner(+,-) loses tension
at t = 66 s, beyond 6/λ = 60 s).  So, for termination ``"settled"``:

1. **The limit is included.**  For ideal sliding the state tends to rest at the
   set-point, for a boundary layer to the steady offset u∞ = δφ/(kλ), both with
   a_cmd → −δ; the tensions there are the statics t_i(p_d + u∞, e = −δ_xy,
   G = g + δ_z), folded into the running extremes (time ``inf``).

2. **A column stops only when its transient provably cannot move an extreme.**
   Once every axis slides (ideal) or is inside its layer (boundary layer), the
   whole future lies in the box of :meth:`Kernel.envelope` (u between 0 and its
   current value, shrinking like e^{−λt}; the commands correspondingly), and
   :meth:`ClosedLoopModel.tension_bounds` bounds every cable's tension over that
   box.  The column stops at the first step end where

   .. math::

       \min_i \underline t_i \ge t_{\min} - \epsilon
       \quad\text{and}\quad
       \max_i \overline t_i \le t_{\max} + \epsilon,

   t_min, t_max the running extremes (the limit included) and ε the
   ``tension_tolerance``: no later tension can be more than ε below the reported
   minimum or above the reported maximum.  As the box shrinks to the limit point
   the bounds converge to the limit tensions, so the rule is met in finite time.

3. **Sampled switching** never comes to rest: it chatters on an orbit about an
   offset ≈ δT/λ with no closed form, so no limit is folded in.  The decaying
   part of the motion is estimated instead.  With c the mean and w the half-width
   of u on the steady orbit of each axis (:func:`certify.simulate.kernels.sampled_orbit`,
   independent of the set-point) and ū the mean of u over the W sample instants of
   the window's last half time constant 0.5/min(λ) (the slow part of the motion
   decays monotonically, so its mean over the past is at least its value at the
   window's end t_H, and the chattering averages out to within 2w/W), the drift is
   U(t) = (|ū − c| + 2w/W) e^{−λ(t − t_H)}, and the column stops once the tensions
   over the box p_d + c ± U(t), a_cmd = −δ ± λ²U(t) spread by at most ε.  This
   bounds what is left of the approach, not the chattering itself, whose extremes
   are those the run has sampled: for the sampled semantics the rule is an
   estimate, not a proof.

Columns that reach the time cap without stopping are reported not ``settled``.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from certify.simulate.kernels import Kernel, State
from certify.simulate.model import ClosedLoopModel
from certify.simulate.settings import SimulationSettings

#: Growth factor of the tail's steps (ideal, boundary layer).
TAIL_GROWTH = 1.25
#: Cap of the tail's steps, in time constants 1/min(λ).
TAIL_STEP = 0.5


def drift_window(kernel: Kernel, settings: SimulationSettings, steps: int) -> int:
    """W: how many sample instants at the end of the policy window (of ``steps``) the
    sampled drift rule averages u over, those of its last half time constant
    0.5/min(λ); 0 when no drift rule applies (termination ``"horizon"``, or a semantics
    with an exact limit)."""
    if settings.termination == "horizon" or kernel.exact_limit:
        return 0
    T = float(settings.sample_time)  # type: ignore[arg-type]
    return max(1, min(steps, round(0.5 / (float(np.min(kernel.lam)) * T))))


def tail_steps(kernel: Kernel, model: ClosedLoopModel, first: float,
               sample_time: float | None) -> Iterator[float]:
    """Step lengths after the policy window: the samples T for ``"sampled"``; else
    growing by :data:`TAIL_GROWTH` from ``first`` up to :data:`TAIL_STEP`/min(λ)
    (the motion is then a sum of decaying exponentials, resolved by the evaluation
    points and the refinement)."""
    if not kernel.exact_limit:
        while True:
            yield float(sample_time)  # type: ignore[arg-type]
    cap = max(first, TAIL_STEP / float(np.min(model.lam)))
    h = first
    while True:
        h = min(h * TAIL_GROWTH, cap)
        yield h


class Termination:
    """The termination rule of every column of a run after its policy window.

    Parameters
    ----------
    model : ClosedLoopModel
    kernel : Kernel
    targets : ndarray (n, 1, A)
        Targets of the active axes.
    delta : ndarray (n, P, A)
        The disturbance per unit mass each column holds from now on.
    state : State
        The kernel state at the end of the policy window.
    start : float
        The end of the policy window (s).
    tolerance : float
        ε (N).
    window_mean : ndarray (n, P, A), optional
        Sampled: the mean of u over the window's last ``window`` sample instants.
    window : int
        Their number.
    """

    def __init__(self, model: ClosedLoopModel, kernel: Kernel, targets: np.ndarray,
                 delta: np.ndarray, state: State, start: float, tolerance: float,
                 window_mean: np.ndarray | None = None, window: int = 1) -> None:
        self.model = model
        self.kernel = kernel
        self.targets = targets
        self.delta = delta
        self.start = start
        self.tolerance = tolerance
        self.u_limit, self.e_limit = kernel.limit(delta)
        if kernel.exact_limit:
            self.limit_tensions: np.ndarray | None = model.tensions(targets + self.u_limit,
                                                                    self.e_limit)
        else:
            self.limit_tensions = None
            centre, width = kernel.chatter(delta)
            self.centre = centre
            mean = state[0] if window_mean is None else window_mean
            self.drift = np.abs(mean - centre) + 2.0 * width / window
            self.deadline = start + self._drift_time()

    def _spread(self, tau: np.ndarray) -> np.ndarray:
        """(n, P): the spread of the tensions over the drift box U(t_H + tau)."""
        lam = self.kernel.lam
        U = self.drift * np.exp(-lam * tau[..., None])
        centre = self.targets + self.centre
        t_lo, t_hi = self.model.tension_bounds(centre - U, centre + U,
                                               -self.delta - lam * lam * U,
                                               -self.delta + lam * lam * U)
        return (t_hi - t_lo).max(axis=0)

    def _drift_time(self) -> np.ndarray:
        """(n, P): how long after t_H the drift rule takes to hold.

        The spread is about proportional to the box and the box shrinks at least like
        e^{−λ_min τ}, so τ += ln(spread/ε)/λ_min is iterated (a few times at most)
        until the spread is ≤ ε."""
        lam_min = float(np.min(self.kernel.lam))
        tau = np.zeros(self.drift.shape[:-1])
        spread = self._spread(tau)
        for _ in range(12):
            need = spread > self.tolerance
            if not need.any():
                break
            # only the columns that still need time take the log (a zero spread has none)
            step = np.log(np.where(need, spread, self.tolerance) / self.tolerance) / lam_min
            tau = np.where(need, tau + step, tau)
            spread = np.where(need, self._spread(tau), spread)
        return tau

    def settled(self, state: State, t: float, low: np.ndarray,
                high: np.ndarray) -> np.ndarray:
        """(n, P) bool: the columns whose remaining motion from ``state`` at ``t`` cannot
        take a tension below ``low`` − ε or above ``high`` + ε (running extremes)."""
        model, tol = self.model, self.tolerance
        if self.kernel.exact_limit:
            env = self.kernel.envelope(state, self.delta)
            t_lo, t_hi = model.tension_bounds(self.targets + env.u_lo, self.targets + env.u_hi,
                                              env.e_lo, env.e_hi)
            return env.valid & (t_lo.min(axis=0) >= low - tol) & (t_hi.max(axis=0) <= high + tol)
        return np.broadcast_to(t >= self.deadline - 1e-9 * max(t, 1.0), low.shape).copy()
