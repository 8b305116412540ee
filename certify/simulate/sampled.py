r"""The run loop of sampled switching: one exact step per sample, tensions by the block.

Between sample instants the sampled law holds a_cmd,k = −λẋ_k − k sgn(s_k), so
every axis moves on an exact parabola under the disturbance held over the sample,

.. math::

    u_{k+1} = u_k + T v_k + \tfrac12 T^2 (a_{cmd,k} + δ_k), \qquad
    v_{k+1} = v_k + T (a_{cmd,k} + δ_k),

u = x − x_d, v = ẋ, δ = d/m (:class:`certify.simulate.kernels.Sampled`).  The
cables carry e = a_cmd, which jumps at each sample instant, so the tensions are
evaluated at every instant under both one-sided commands (the held one and the
next; the held one only at the horizon of a fixed run), as the general loop
(:func:`certify.simulate.integrate.run`) does.  The difference is the cost: the
map is stepped for every (set-point, policy) column with a handful of array
operations per sample, the states of :data:`BLOCK` samples are kept, and the
tensions of the whole block are evaluated at once (one call of
:meth:`ClosedLoopModel.extremes` per block instead of several per sample).  The
general loop's refinement inside a sample is left out: within a sample the
command is held and the position moves by at most |v|T + ½|a_cmd + δ|T²
(``tests/simulate`` compare the two loops).

Disturbances change only at sample instants (a disturbance switching just after a
sample is one switching at it).  After the policy window each column holds its
disturbance and stops at the deadline of the drift rule of
:class:`certify.simulate.termination.Termination`.
"""

from __future__ import annotations

import numpy as np

from certify.simulate.extremes import Extreme
from certify.simulate.integrate import RunOutcome, Schedule
from certify.simulate.kernels import Sampled
from certify.simulate.model import ClosedLoopModel
from certify.simulate.policies import PolicySigns
from certify.simulate.settings import SimulationSettings
from certify.simulate.termination import Termination, drift_window

#: Samples whose tensions are evaluated together.
BLOCK = 64


class _Extremes:
    """Running minimum and maximum over cables and time of every column, with the
    cable and the time where each was found."""

    def __init__(self, shape: tuple[int, int]) -> None:
        self.low = np.full(shape, np.inf)
        self.high = np.full(shape, -np.inf)
        self.low_at = np.zeros(shape, dtype=int)   # flat index cable * S + sample
        self.high_at = np.zeros(shape, dtype=int)
        self.low_cable = np.zeros(shape, dtype=int)
        self.high_cable = np.zeros(shape, dtype=int)
        self.low_time = np.zeros(shape)
        self.high_time = np.zeros(shape)

    def fold(self, t_low: np.ndarray, t_high: np.ndarray, times: np.ndarray,
             valid: np.ndarray | None) -> None:
        """Tensions (6, S, n, P) at the S ``times``; ``valid`` (S, n, P) masks samples
        past a column's stop."""
        if valid is not None:
            t_low = np.where(valid[None], t_low, np.inf)
            t_high = np.where(valid[None], t_high, -np.inf)
        C, S = t_low.shape[:2]
        flat_lo = t_low.reshape(C * S, *t_low.shape[2:])
        flat_hi = t_high.reshape(C * S, *t_high.shape[2:])
        lo, hi = flat_lo.min(axis=0), flat_hi.max(axis=0)
        better = lo < self.low
        if better.any():
            at = flat_lo.argmin(axis=0)
            self.low = np.where(better, lo, self.low)
            self.low_cable = np.where(better, at // S, self.low_cable)
            self.low_time = np.where(better, times[at % S], self.low_time)
        better = hi > self.high
        if better.any():
            at = flat_hi.argmax(axis=0)
            self.high = np.where(better, hi, self.high)
            self.high_cable = np.where(better, at // S, self.high_cable)
            self.high_time = np.where(better, times[at % S], self.high_time)

    def as_extremes(self, n_axes: int) -> tuple[Extreme, Extreme]:
        shape = self.low.shape
        low, high = Extreme(shape, +1, n_axes, False), Extreme(shape, -1, n_axes, False)
        low.value, low.cable, low.time = self.low, self.low_cable, self.low_time
        high.value, high.cable, high.time = -self.high, self.high_cable, self.high_time
        return low, high


class _Block:
    """States of up to :data:`BLOCK` sample instants waiting for their tensions."""

    def __init__(self, shape: tuple[int, ...]) -> None:
        self.u = np.empty((BLOCK, *shape))
        self.held = np.empty((BLOCK, *shape))
        self.next = np.empty((BLOCK, *shape))
        self.times = np.empty(BLOCK)
        self.count = 0


def run_sampled(model: ClosedLoopModel, kernel: Sampled, targets: np.ndarray,
                policies: PolicySigns, schedule: Schedule,
                settings: SimulationSettings) -> RunOutcome:
    """Step every (set-point, policy) column sample by sample; track its tension extremes.

    Parameters and result as :func:`certify.simulate.integrate.run` (no observer, no
    refinement); the extremes carry no refinement bookkeeping.
    """
    n, A = targets.shape
    P = len(policies.names)
    target = targets[:, None, :]
    lam = kernel.lam
    u = np.broadcast_to(model.start - targets, (P, n, A)).transpose(1, 0, 2).copy()
    v = np.zeros_like(u)
    a = kernel.command(u, v)
    found = _Extremes((n, P))
    first, _ = model.extremes(target + u, [a])
    found.fold(first[:, None], first[:, None], np.zeros(1), None)
    block = _Block(u.shape)
    stop_at = np.full((n, P), np.inf)

    def flush(last_held_only: bool = False) -> None:
        S = block.count
        if S == 0:
            return
        shape = block.u.shape[1:]
        # the model broadcasts over two leading axes: samples and set-points share one
        flat = (S * shape[0], *shape[1:])
        positions = (target[None] + block.u[:S]).reshape(flat)
        commands = [block.held[:S].reshape(flat)]
        if not last_held_only:
            commands.append(block.next[:S].reshape(flat))
        t_lo, t_hi = (x.reshape(6, S, *shape[:-1]) for x in model.extremes(positions, commands))
        times = block.times[:S].copy()
        valid = None
        if np.isfinite(stop_at).any():
            valid = times[:, None, None] <= stop_at[None] + 1e-12
        found.fold(t_lo, t_hi, times, valid)
        block.count = 0

    def advance(delta: np.ndarray, h: float, t: float) -> None:
        nonlocal u, v, a
        w = a + delta
        u = u + v * h + (0.5 * h * h) * w
        v = v + h * w
        nxt = kernel.command(u, v)
        i = block.count
        block.u[i], block.held[i], block.next[i], block.times[i] = u, a, nxt, t
        block.count += 1
        a = nxt
        if block.count == BLOCK:
            flush()

    corner_delta = model.corners * policies.fm
    g = policies.greedy_col

    def greedy(h: float) -> np.ndarray:
        # the corner whose held sample ends at the smallest tension, for the greedy column
        ug, vg, ag = u[:, g, None, :], v[:, g, None, :], a[:, g, None, :]
        w = ag + corner_delta[None]
        ue, ve = ug + vg * h + 0.5 * w * h * h, vg + w * h
        low, _ = model.extremes(target + ue, [np.broadcast_to(ag, ue.shape),
                                              kernel.command(ue, ve)])
        return model.corners[low.min(axis=0).argmin(axis=1)]

    fixed = settings.termination == "horizon"
    grid = schedule.grid
    K = len(grid) - 1
    window = drift_window(kernel, settings, K)
    total = np.zeros_like(u)
    signs = policies.current
    needs_state = g is not None or policies.switch_cols.size + policies.drift_cols.size > 0
    changes = set(int(s) for s in policies.flip_step) | {
        i for i in range(K) if schedule.decision[i] >= 0}
    for i in range(K):
        if i in changes or needs_state or not policies.flip_by_time.all():
            h = float(grid[i + 1] - grid[i])
            signs, _ = policies.signs_at(
                i, u, int(schedule.decision[i]),
                (lambda h=h: greedy(h)) if g is not None else None, False, v + lam * u)
        delta = signs * policies.fm
        if fixed and i == K - 1:
            flush()
            advance(delta, float(grid[i + 1] - grid[i]), float(grid[i + 1]))
            flush(last_held_only=True)
        else:
            advance(delta, float(grid[i + 1] - grid[i]), float(grid[i + 1]))
        if i >= K - window:
            total += u
    flush()

    t = float(grid[-1])
    stop = np.full((n, P), t)
    done = np.zeros((n, P), dtype=bool)
    if not fixed:
        delta = signs * policies.fm
        rule = Termination(model, kernel, target, delta, (u, v, a), t,
                           settings.tension_tolerance, total / window, window)
        cap = float(settings.time_cap)  # type: ignore[arg-type]
        T = float(settings.sample_time)  # type: ignore[arg-type]
        slack = 1e-9 * max(t, 1.0)
        # a column stops at the first sample instant at or after its deadline
        stop_at = np.where(rule.deadline - slack <= t, t,
                           t + np.ceil((rule.deadline - slack - t) / T) * T)
        stop_at = np.minimum(stop_at, t + np.ceil((cap - t) / T - 1e-9) * T)
        end = float(stop_at.max())
        while t < end - 0.5 * T:
            t += T
            advance(delta, T, t)
        flush()
        stop = np.maximum(stop_at, float(grid[-1]))
        done = rule.deadline - slack <= stop
    low, high = found.as_extremes(A)
    return RunOutcome(low=low, high=high, stop_time=stop, settled=done, limit_u=None,
                      limit_e=None, limit_tension=None)
