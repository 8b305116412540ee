"""The run loop: exact steps of every (set-point, policy) column, tension extremes, stop.

Every disturbance is piecewise constant on the simulation grid, so each step is
integrated *exactly* (:mod:`certify.simulate.kernels`; no step-size error).

* **Policy window** [0, horizon]: ``n_steps`` equal steps (default 120) plus every
  flip and decision instant of the policies; for ``"sampled"`` the sample
  instants (the window then ends at the first one at or after the horizon).
* **Tail** (termination ``"settled"``): every policy holds the disturbance it
  applies at the end of the window; the steps grow geometrically (ideal, boundary
  layer) or stay the samples, and each column stops by the rule of
  :mod:`certify.simulate.termination`, which also folds in the limit t → ∞.
  Stopped columns are no longer updated, so a column's result does not depend on
  the rest of the batch.

Tension extremes are searched on the exact solution, not on a fixed tiny step:
every step is evaluated at its start, middle and end, and at its events, with
both one-sided limits wherever a_cmd jumps (reaching instants and disturbance
changes in ideal sliding, every sample instant when sampled); after a
disturbance change in the boundary layer, at 0.5 to 8 layer time constants φ/k,
where the transient ends.  Then :mod:`certify.simulate.refine` refines each
column's extremes.  The extremes reported are values actually attained by the
exact solution (or its limit t → ∞); they can only miss a sharper extremum lying
between evaluation points of a step that is not the one refined.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from certify.simulate.extremes import Extreme
from certify.simulate.kernels import RIGHT, Kernel
from certify.simulate.model import ClosedLoopModel
from certify.simulate.policies import PolicySigns, parse_policies
from certify.simulate.refine import refine_extreme
from certify.simulate.settings import SimulationSettings
from certify.simulate.termination import Termination, drift_window, tail_steps

#: observer(step, t0, h, ctx, signs): called at every step start with its context.
Observer = Callable[[int, float, float, dict[str, Any], np.ndarray], None]


@dataclass(frozen=True)
class Schedule:
    """The grid of the policy window and the random policies' decision index per step.

    Attributes
    ----------
    grid : ndarray (K + 1,)
        Step boundaries (s), from 0 to the end of the window.
    decision : ndarray (K,) of int
        Decision index of the random policies at each step start, −1 if no new draw.
    interval : float
        Interval between decision instants (s).
    """

    grid: np.ndarray
    decision: np.ndarray
    interval: float


def make_schedule(settings: SimulationSettings) -> Schedule:
    """The grid of the policy window of resolved ``settings``
    (:meth:`SimulationSettings.resolve`).

    ``"sampled"``: the sample instants (clamped to the horizon for termination
    ``"horizon"``).  Otherwise ``n_steps`` equal steps, with the time-triggered flips
    and the decision instants added as step boundaries so that no policy depends on
    the step size.
    """
    horizon = float(settings.horizon)  # type: ignore[arg-type]
    di = float(settings.decision_interval)  # type: ignore[arg-type]
    parsed = parse_policies(settings.policies)  # type: ignore[arg-type]
    if settings.semantics == "sampled":
        T = float(settings.sample_time)  # type: ignore[arg-type]
        count = max(1, math.ceil(horizon / T - 1e-9))
        grid = np.arange(count + 1) * T
        if settings.termination == "horizon":
            grid = np.minimum(grid, horizon)
            grid[-1] = horizon
    else:
        steps = int(settings.n_steps)  # type: ignore[arg-type]
        extra = [p.value * horizon for p in parsed if p.kind == "flip_time"]
        if any(p.kind == "random" for p in parsed):
            extra += list(np.arange(1, math.ceil(horizon / di)) * di)
        pts = np.sort(np.concatenate([np.linspace(0.0, horizon, steps + 1), extra]))
        keep = np.concatenate([[True], np.diff(pts) > 1e-9 * horizon])
        grid = pts[keep]
        grid[-1] = horizon
        if grid.size > 2 and grid[-1] - grid[-2] <= 1e-9 * horizon:
            grid = np.delete(grid, -2)
    index = np.floor(grid[:-1] / di + 1e-9).astype(int)
    new = np.concatenate([[True], index[1:] != index[:-1]])
    return Schedule(grid=grid, decision=np.where(new, index, -1), interval=di)


@dataclass(frozen=True)
class RunOutcome:
    """What one run of a batch yields.

    Attributes
    ----------
    low, high : Extreme
        Running minimum and maximum of every (set-point, policy) column.
    stop_time : ndarray (n, P)
        When each column stopped (s).
    settled : ndarray (n, P) of bool
        The termination rule held.
    limit_u, limit_e : ndarray (n, P, A) or None
        The limit t → ∞ of u = x − x_d and of a_cmd (None without a closed form).
    limit_tension : ndarray (6, n, P) or None
        Its cable tensions (N).
    """

    low: Extreme
    high: Extreme
    stop_time: np.ndarray
    settled: np.ndarray
    limit_u: np.ndarray | None
    limit_e: np.ndarray | None
    limit_tension: np.ndarray | None


def run(model: ClosedLoopModel, kernel: Kernel, targets: np.ndarray, policies: PolicySigns,
        schedule: Schedule, settings: SimulationSettings, observer: Observer | None = None,
        until: float | None = None) -> RunOutcome:
    """Integrate every (set-point, policy) column; track the tension extremes; stop.

    Parameters
    ----------
    model, kernel : ClosedLoopModel, Kernel
    targets : ndarray (n, A)
        Targets of the active axes: the set-point on a moving axis, the start on a held one.
    policies : PolicySigns
        The policies' signs, one column each.
    schedule : Schedule
        The grid of the policy window.
    settings : SimulationSettings
        Resolved settings (termination, tolerance, time cap, refinement).
    observer : callable, optional
        Called at every step start (for :func:`certify.simulate.trajectory`).
    until : float, optional
        Integrate the tail (termination ``"settled"``) to this time (s) instead of until
        every column stops (for :func:`certify.simulate.trajectory`, which samples the run
        up to a given time).

    Returns
    -------
    RunOutcome
    """
    n, A = targets.shape
    P = len(policies.names)
    target = targets[:, None, :]
    u = np.broadcast_to(model.start - targets, (P, n, A)).transpose(1, 0, 2).copy()
    state = kernel.initial(u)
    lo = Extreme((n, P), +1, A, kernel.refine_after)
    hi = Extreme((n, P), -1, A, kernel.refine_after)
    corners = model.corners
    C = corners.shape[0]
    corner_delta = np.broadcast_to(corners * policies.fm, (n, C, A))
    g = policies.greedy_col
    fixed = settings.termination == "horizon"

    def extremes(ctx: dict[str, Any], tau: Any,
                 sides: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        uu, _, _, commands = kernel.evaluate(ctx, tau, sides)
        return model.extremes(target + uu, commands)

    grid = schedule.grid
    K = len(grid) - 1
    signs = policies.current
    # sampled drift rule: the mean of u over the window's last half time constant
    window = drift_window(kernel, settings, K)
    total = np.zeros_like(u)
    for step in range(K):
        t0 = float(grid[step])
        h = float(grid[step + 1] - grid[step])
        transient = kernel.transient_points(h) if step > 0 else []

        def greedy_choice(state: tuple[np.ndarray, ...] = state, h: float = h) -> np.ndarray:
            # exact one-step look-ahead of the corners from the greedy column's state
            sub = tuple(np.broadcast_to(x[:, g:g + 1, :], (n, C, A)) for x in state)
            ctx = kernel.prepare(sub, corner_delta, h)
            worst = np.full((n, C), np.inf)
            look = kernel.points(ctx, h, False) + [(t, (RIGHT,), None)
                                                   for t in kernel.transient_points(h)]
            for tau, sides, mask in look:
                tmin = extremes(ctx, tau, sides)[0].min(axis=0)
                worst = np.minimum(worst, tmin if mask is None else np.where(mask, tmin, np.inf))
            return corners[worst.argmin(axis=1)]

        decision = int(schedule.decision[step])
        signs, changed = policies.signs_at(step, state[0], decision,
                                           greedy_choice if g is not None else None,
                                           bool(transient), kernel.surface(state))
        delta = signs * policies.fm
        ctx = kernel.prepare(state, delta, h)
        if observer is not None:
            observer(step, t0, h, ctx, signs)
        for tau, sides, mask in kernel.points(ctx, h, step == 0, fixed and step == K - 1):
            tt = t0 + np.asarray(tau)
            tmin, tmax = extremes(ctx, tau, sides)
            lo.update(tmin, tt, mask)
            hi.update(tmax, tt, mask)
        if changed.size:
            # the disturbance changed at the step start in these columns
            sub = {key: (val[:, changed] if isinstance(val, np.ndarray) and val.ndim == 3
                         else val) for key, val in ctx.items()}
            for tau in transient:
                tmin, tmax = extremes(sub, tau, (RIGHT,))
                lo.update(tmin, t0 + tau, None, changed)
                hi.update(tmax, t0 + tau, None, changed)
        kept = kernel.stored(state)
        lo.record(kept, delta, t0, h)
        hi.record(kept, delta, t0, h)
        state = kernel.end(ctx, h)
        if step >= K - window:
            total += state[0]

    t = float(grid[-1])
    stop = np.full((n, P), t)
    done = np.zeros((n, P), dtype=bool)
    limit: tuple[Any, Any, Any] = (None, None, None)
    if not fixed:
        # the tail: every policy holds its last disturbance
        delta = signs * policies.fm
        rule = Termination(model, kernel, target, delta, state, t, settings.tension_tolerance,
                           total / max(window, 1), window)
        if rule.limit_tensions is not None:
            lo.fold_limit(rule.limit_tensions)
            hi.fold_limit(rule.limit_tensions)
            limit = (rule.u_limit, rule.e_limit, rule.limit_tensions)
        done = rule.settled(state, t, lo.tension, hi.tension)
        cap = float(settings.time_cap)  # type: ignore[arg-type]
        steps = tail_steps(kernel, model, float(grid[-1] - grid[-2]), settings.sample_time)
        step = len(grid) - 1
        while t < until if until is not None else (t < cap and not done.all()):
            h = next(steps)
            ctx = kernel.prepare(state, delta, h)
            if observer is not None:
                observer(step, t, h, ctx, signs)
            live = ~done
            for tau, sides, mask in kernel.points(ctx, h, False):
                tmin, tmax = extremes(ctx, tau, sides)
                where = live if mask is None else mask & live
                lo.update(tmin, t + np.asarray(tau), where)
                hi.update(tmax, t + np.asarray(tau), where)
            kept = kernel.stored(state)
            lo.record(kept, delta, t, h, live)
            hi.record(kept, delta, t, h, live)
            state = kernel.end(ctx, h)
            t += h
            step += 1
            if live.any():
                stop[live] = t
                done |= live & rule.settled(state, t, lo.tension, hi.tension)
    lo.finish()
    hi.finish()
    if settings.refine > 0:
        for ext in (lo, hi):
            refine_extreme(ext, kernel, model, targets, settings.refine)
    return RunOutcome(low=lo, high=hi, stop_time=stop, settled=done, limit_u=limit[0],
                      limit_e=limit[1], limit_tension=limit[2])
