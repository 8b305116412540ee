"""Running tension extremes of every (set-point, policy) column, with their provenance.

An :class:`Extreme` keeps, per column, the smallest (or largest) tension seen so
far over cables and time, the cable and the time, and the start of the step in
which it was found and of the step after it (:class:`StepStore`), so that
:mod:`certify.simulate.refine` can search those steps more finely afterwards.
"""

from __future__ import annotations

from typing import Any

import numpy as np

State = tuple[np.ndarray, ...]
#: (state, delta, t0, h): the start of one exact step.
Step = tuple[State, np.ndarray, float, float]


class StepStore:
    """Step starts (state, disturbance, t0, h) kept per column, for the refinement."""

    def __init__(self, shape: tuple[int, int], n_axes: int) -> None:
        self.shape = shape
        self.state: State | None = None
        self.delta = np.zeros((*shape, n_axes))
        self.t0 = np.zeros(shape)
        self.h = np.zeros(shape)
        self.valid = np.zeros(shape, dtype=bool)

    def put(self, flat: np.ndarray, step: Step) -> None:
        """Store ``step`` for the flat column indices ``flat``."""
        state, delta, t0, h = step
        rows = self.shape[0] * self.shape[1]
        if self.state is None:
            self.state = tuple(np.zeros(x.shape, dtype=x.dtype) for x in state)
        for store, new in zip((*self.state, self.delta), (*state, delta), strict=True):
            store.reshape(rows, -1)[flat] = new.reshape(rows, -1)[flat]
        self.t0.reshape(-1)[flat] = t0
        self.h.reshape(-1)[flat] = h
        self.valid.reshape(-1)[flat] = True


class Extreme:
    """Running minimum (sense +1) or maximum (sense −1) over cables and time, per column.

    For the refinement it keeps, per column, the start of the step in which the
    extreme was last found (``found``) and of the step after it (``after``): an
    extreme found at a step end may lie just inside the next step.
    """

    def __init__(self, shape: tuple[int, int], sense: int, n_axes: int,
                 keep_after: bool = True) -> None:
        self.sense = sense
        self.keep_after = keep_after
        self.value = np.full(shape, np.inf)  # sense * tension
        self.cable = np.zeros(shape, dtype=int)
        self.time = np.zeros(shape)
        self.hit = np.zeros(shape, dtype=bool)
        self.found = StepStore(shape, n_axes)
        self.after = StepStore(shape, n_axes)
        self.prev: Step | None = None
        self.prev_hit = self.hit

    def update(self, tension: np.ndarray, t: Any, mask: Any,
               cols: np.ndarray | None = None) -> None:
        """Fold in tensions of shape (6, n, P) at times t (scalar or (n, P, 1)).

        With ``cols``, the tensions are those of these columns only, (6, n, len(cols)).
        ``mask`` (None or (n, P) / (n, len(cols)) bool) selects the columns updated.
        """
        val = tension.min(axis=0) if self.sense > 0 else -tension.max(axis=0)
        current = self.value if cols is None else self.value[:, cols]
        better = val < current
        if mask is not None:
            better &= mask
        if not better.any():
            return
        tt = np.asarray(t, dtype=float)
        if tt.ndim:
            tt = tt[..., 0]
        if cols is None:
            flat = np.flatnonzero(better)
            sub = tension.reshape(tension.shape[0], -1)[:, flat]
            self.value.reshape(-1)[flat] = val.reshape(-1)[flat]
            self.cable.reshape(-1)[flat] = (sub.argmin(axis=0) if self.sense > 0
                                            else sub.argmax(axis=0))
            self.time.reshape(-1)[flat] = (np.broadcast_to(tt, better.shape).reshape(-1)[flat]
                                           if tt.ndim else tt)
            self.hit.reshape(-1)[flat] = True
        else:
            cab = tension.argmin(axis=0) if self.sense > 0 else tension.argmax(axis=0)
            self.value[:, cols] = np.where(better, val, current)
            self.cable[:, cols] = np.where(better, cab, self.cable[:, cols])
            self.time[:, cols] = np.where(better, tt, self.time[:, cols])
            self.hit[:, cols] |= better

    def fold_limit(self, tension: np.ndarray) -> None:
        """Fold in the tensions (6, n, P) of the limit t → ∞ (time ``inf``).

        The limit is not in any step: the refinement's bookkeeping is left alone.
        """
        val = tension.min(axis=0) if self.sense > 0 else -tension.max(axis=0)
        better = val < self.value
        if not better.any():
            return
        cab = tension.argmin(axis=0) if self.sense > 0 else tension.argmax(axis=0)
        self.value = np.where(better, val, self.value)
        self.cable = np.where(better, cab, self.cable)
        self.time = np.where(better, np.inf, self.time)

    def update_flat(self, tension: np.ndarray, t: np.ndarray, flat: np.ndarray) -> None:
        """Fold in tensions (6, m, 1) at times t (m, 1) of the flat columns ``flat``."""
        tens = tension[:, :, 0]
        val = tens.min(axis=0) if self.sense > 0 else -tens.max(axis=0)
        value = self.value.reshape(-1)
        better = val < value[flat]
        if not better.any():
            return
        idx = flat[better]
        value[idx] = val[better]
        sub = tens[:, better]
        target = val[better] if self.sense > 0 else -val[better]
        cab = np.zeros(idx.size, dtype=int)
        for i in range(sub.shape[0] - 1, -1, -1):
            cab[sub[i] == target] = i
        self.cable.reshape(-1)[idx] = cab
        self.time.reshape(-1)[idx] = t[:, 0][better]

    def record(self, state: State, delta: np.ndarray, t0: float, h: float,
               live: np.ndarray | None = None) -> None:
        """Note the start of this step for the columns whose extreme moved during it.

        The step start is kept by reference; it is copied, with the next step's start,
        only for the columns whose extreme then stops moving (few per step).  ``live``
        (n, P) marks the columns still running in this step; for the others this step
        is not kept as the step after (so that a column's refinement does not depend
        on how long the rest of its batch runs).
        """
        step = (state, delta, t0, h)
        if self.prev is not None:
            settle = self.prev_hit & ~self.hit
            if settle.any():
                flat = np.flatnonzero(settle)
                self.found.put(flat, self.prev)
                if self.keep_after:
                    running = np.ones(flat.size, bool) if live is None else live.reshape(-1)[flat]
                    self.after.put(flat[running], step)
                    self.after.valid.reshape(-1)[flat[~running]] = False
        self.prev = step
        self.prev_hit = self.hit
        self.hit = np.zeros_like(self.hit)

    def finish(self) -> None:
        """Copy the last noted step start for the columns still pending (no step after)."""
        if self.prev is not None and self.prev_hit.any():
            flat = np.flatnonzero(self.prev_hit)
            self.found.put(flat, self.prev)
            self.after.valid.reshape(-1)[flat] = False
        self.prev = None

    @property
    def tension(self) -> np.ndarray:
        """The extreme tension of every column (N)."""
        return self.value if self.sense > 0 else -self.value
