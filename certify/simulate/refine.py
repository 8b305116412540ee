"""Refinement of each column's tension extreme near where the run found it.

The run evaluates every step at a few offsets (:meth:`Kernel.points`).  Afterwards,
for each (set-point, policy) column, the step holding its minimum (and,
separately, its maximum) and the step after it are re-evaluated at ``refine``
uniform offsets plus geometric ones near the step start (where transients
begin), and a golden-section search refines the best bracket.  The extreme only
ever moves to a value the exact solution actually attains.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from certify.simulate.extremes import Extreme, StepStore
from certify.simulate.kernels import RIGHT, Kernel
from certify.simulate.model import ClosedLoopModel

#: The golden-section ratio (√5 − 1)/2.
GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def refine_extreme(ext: Extreme, kernel: Kernel, model: ClosedLoopModel,
                   targets: np.ndarray, refine: int, iterations: int = 12) -> None:
    """Refine ``ext`` in place on the steps it recorded.

    Parameters
    ----------
    ext : Extreme
        The running minimum or maximum of a run, with its ``found`` and ``after`` steps.
    kernel : Kernel
        The kernel of the run.
    model : ClosedLoopModel
    targets : ndarray (n, A)
        The targets of the active axes, one row per set-point.
    refine : int
        Uniform offsets per step (> 0).
    iterations : int
        Golden-section iterations on the best bracket.
    """
    n, P = ext.value.shape
    rows = n * P
    A = targets.shape[1]
    pick = 0 if ext.sense > 0 else 1
    fracs = np.unique(np.concatenate([np.geomspace(1e-4, 0.5 / (refine + 1), 6),
                                      np.linspace(0.0, 1.0, refine + 2)[1:-1]]))
    edges = np.concatenate([[0.0], fracs, [1.0]])

    def columns(store: StepStore, flat: np.ndarray) -> tuple[Any, ...]:
        state = tuple(x.reshape(rows, -1)[flat][:, None, :] for x in store.state)  # type: ignore[union-attr]
        delta = store.delta.reshape(rows, A)[flat][:, None, :]
        return state, delta, store.t0.reshape(-1)[flat][:, None], store.h.reshape(-1)[flat][:, None]

    def signed(ctx: dict[str, Any], tau: np.ndarray,
               target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        uu, _, _, (a,) = kernel.evaluate(ctx, tau[..., None], (RIGHT,))
        tens = model.extremes(target + uu, [a])[pick]
        return tens, (tens.min(axis=0) if ext.sense > 0 else -tens.max(axis=0))

    best_val = np.full(rows, np.inf)
    best_idx = np.zeros(rows, dtype=int)
    best_after = np.zeros(rows, dtype=bool)
    for store, is_after in ((ext.found, False), (ext.after, True)):
        if store.state is None or not store.valid.any():
            continue
        flat = np.flatnonzero(store.valid)
        state, delta, t0, h = columns(store, flat)
        target = targets[flat // P][:, None, :]
        ctx = kernel.prepare(kernel.restored(state), delta, h[..., None])
        for i, frac in enumerate(fracs):
            tau = frac * h
            tens, val = signed(ctx, tau, target)
            ext.update_flat(tens, t0 + tau, flat)
            better = val[:, 0] < best_val[flat]
            best_val[flat] = np.where(better, val[:, 0], best_val[flat])
            best_idx[flat] = np.where(better, i + 1, best_idx[flat])
            best_after[flat] = np.where(better, is_after, best_after[flat])
    if iterations <= 0:
        return
    # golden-section search on [edges[i - 1], edges[i + 1]] of the chosen step
    for store, is_after in ((ext.found, False), (ext.after, True)):
        if store.state is None:
            continue
        flat = np.flatnonzero(np.isfinite(best_val) & (best_after == is_after)
                              & store.valid.reshape(-1))
        if not flat.size:
            continue
        state, delta, t0, h = columns(store, flat)
        target = targets[flat // P][:, None, :]
        ctx = kernel.prepare(kernel.restored(state), delta, h[..., None])
        idx = best_idx[flat][:, None]
        a = edges[np.maximum(idx - 1, 0)]
        b = edges[np.minimum(idx + 1, len(edges) - 1)]

        def value(frac: np.ndarray, ctx: dict[str, Any] = ctx, h: np.ndarray = h,
                  t0: np.ndarray = t0, target: np.ndarray = target,
                  flat: np.ndarray = flat) -> np.ndarray:
            tens, val = signed(ctx, frac * h, target)
            ext.update_flat(tens, t0 + frac * h, flat)
            return val

        c = b - GOLDEN * (b - a)
        d = a + GOLDEN * (b - a)
        fc, fd = value(c), value(d)
        for _ in range(iterations):
            left = fc < fd  # keep [a, d]
            a = np.where(left, a, c)
            b = np.where(left, d, b)
            c_new = np.where(left, b - GOLDEN * (b - a), d)
            d_new = np.where(left, c, a + GOLDEN * (b - a))
            fp = value(np.where(left, c_new, d_new))
            fc, fd = np.where(left, fp, fd), np.where(left, fc, fp)
            c, d = c_new, d_new
