r"""Exact step propagation of each switching semantics, and its limit t → ∞.

In the coordinates u = x − x_d and s every semantics has u̇ = −λu + s, and

* ``"ideal"`` (the paper's ideal sliding): while s ≠ 0, ṡ = −k sgn(s) + d/m is
  piecewise constant, so the reaching instant is exact; from then on the
  equivalent control a_cmd = −λẋ − d/m holds s = 0 and u = u_s e^{−λ(t−t_s)}.
* ``"boundary_layer"`` (width φ): sgn(s) is replaced by sat(s/φ).  Outside the
  layer ṡ is piecewise constant (exact entry instant); inside it
  ṡ = −(k/φ)s + d/m, a linear equation solved in closed form.  The layer is
  invariant because |d|/m ≤ F/m < k.
* ``"sampled"`` (sample time T): a_cmd is computed from the state at the sample
  instants and held over the sample (zero-order hold), so ẍ is constant over a
  sample and the motion is an exact parabola.  It chatters about s = 0.

Under a constant disturbance δ = d/m (per axis) the limit t → ∞ is, with
a_cmd → −δ (the cables carry the disturbance, e = −d/m):

* ideal: rest at the set-point, u∞ = 0;
* boundary layer: s∞ = δφ/k inside the layer, so the steady offset u∞ = δφ/(kλ);
* sampled: a chattering orbit about an offset ≈ δT/λ, with no closed form.

:meth:`Kernel.envelope` bounds the whole remaining motion of the ideal and
boundary-layer semantics under a constant δ by a box (the exponential envelope),
from which :mod:`certify.simulate.termination` decides when a run may stop.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from certify.simulate.closed_forms import phi1, psi, reach
from certify.simulate.model import ClosedLoopModel

#: Sides of an evaluation at a discontinuity of a_cmd.
LEFT, RIGHT = "left", "right"

State = tuple[np.ndarray, ...]
#: (offset tau, sides, mask or None): where a step's tensions are evaluated.
Point = tuple[Any, tuple[str, ...], Any]


@dataclass(frozen=True)
class Envelope:
    """A box holding every future state of each column under a constant disturbance.

    Attributes
    ----------
    valid : ndarray (n, P) of bool
        The column is in its final phase (sliding, or inside the layer): the box holds.
    u_lo, u_hi : ndarray (n, P, A)
        Bounds on u = x − x_d of the active axes for all later times (m).
    e_lo, e_hi : ndarray (n, P, A)
        Bounds on a_cmd for all later times (m/s²).
    """

    valid: np.ndarray
    u_lo: np.ndarray
    u_hi: np.ndarray
    e_lo: np.ndarray
    e_hi: np.ndarray


class Kernel:
    """Exact step propagation of one semantics.

    A state is a tuple of arrays of shape (n, P, A), A the simulated axes, whose
    first member is u = x − x_d.  ``prepare`` returns a step context for a
    disturbance per unit mass ``delta`` held over a step of length ``h``;
    ``evaluate`` gives (u, v, s, [a_cmd per side]) at offsets ``tau`` in [0, h] from
    the step start, ``sides`` choosing the limit from the left or the right at a
    discontinuity of a_cmd; ``points`` lists the (tau, sides, mask) at which the
    tensions of a step are evaluated.
    """

    #: Whether the refinement also searches the step after the one holding an extreme.
    refine_after = True
    #: Whether the limit t → ∞ has a closed form and the envelope is a proof.
    exact_limit = True

    def __init__(self, model: ClosedLoopModel) -> None:
        self.lam = model.lam
        self.k = model.k

    def stored(self, state: State) -> State:
        """The part of a state kept for the refinement."""
        return state

    def restored(self, kept: State) -> State:
        """The state back from :meth:`stored`."""
        return kept

    def transient_points(self, h: float) -> list[float]:
        """Offsets evaluated, in the columns whose disturbance changed at the step start,
        to resolve the transient that the change starts."""
        return []

    def initial(self, u: np.ndarray) -> State:
        raise NotImplementedError

    def surface(self, state: State) -> np.ndarray:
        """The switching function s (n, P, A) of a state."""
        return state[1]

    def prepare(self, state: State, delta: np.ndarray, h: Any) -> dict[str, Any]:
        raise NotImplementedError

    def evaluate(self, ctx: dict[str, Any], tau: Any,
                 sides: Sequence[str] = (RIGHT,)) -> tuple[Any, ...]:
        raise NotImplementedError

    def end(self, ctx: dict[str, Any], h: float) -> State:
        raise NotImplementedError

    def points(self, ctx: dict[str, Any], h: float, first: bool,
               last: bool = False) -> list[Point]:
        raise NotImplementedError

    def limit(self, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u∞, a∞) of every column under the constant ``delta`` (n, P, A)."""
        raise NotImplementedError

    def envelope(self, state: State, delta: np.ndarray) -> Envelope:
        """The box of every future (u, a_cmd) under the constant ``delta``
        (semantics with :attr:`exact_limit`)."""
        raise NotImplementedError

    def chatter(self, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mean and half-width of u on the steady chattering under the constant
        ``delta`` (semantics without :attr:`exact_limit`)."""
        raise NotImplementedError

    @staticmethod
    def events(te: np.ndarray, h: float, sides: tuple[str, ...]) -> list[Point]:
        """Evaluation points at the event offsets te (n, P, A) that fall in [0, h]."""
        pts = []
        hit = te <= h
        for j in range(te.shape[-1]):
            mask = hit[..., j]
            if mask.any():
                pts.append((np.where(mask, te[..., j], h)[..., None], sides, mask))
        return pts


class Ideal(Kernel):
    """Ideal sliding: exact reaching instant, then equivalent control on s = 0."""

    def initial(self, u: np.ndarray) -> State:
        s = self.lam * u  # at rest
        return u, s, s == 0.0

    def prepare(self, state: State, delta: np.ndarray, h: Any) -> dict[str, Any]:
        u, s, slid = state
        if slid.all():  # every column on s = 0: only the sliding solution is needed
            return {"all": True, "u": u, "slid": slid, "delta": delta, "te": None}
        sg = np.sign(s)
        c = -self.k * sg + delta
        te = np.where(slid, np.inf, np.abs(s) / (self.k - sg * delta))
        ue, _ = reach(self.lam, u, s, c, np.minimum(te, h))
        return {"all": False, "u": u, "s": s, "slid": slid, "delta": delta, "sg": sg, "c": c,
                "te": te, "tsl": np.where(slid, 0.0, te), "usl": np.where(slid, u, ue)}

    def evaluate(self, ctx: dict[str, Any], tau: Any,
                 sides: Sequence[str] = (RIGHT,)) -> tuple[Any, ...]:
        lam = self.lam
        if ctx["all"]:
            us = ctx["u"] * np.exp(-lam * tau)
            a = lam * lam * us - ctx["delta"]
            return us, -lam * us, np.zeros_like(us), [a for _ in sides]
        te = ctx["te"]
        after = ctx["slid"] | (tau >= te)          # sliding (right limit at te)
        ur, sr = reach(lam, ctx["u"], ctx["s"], ctx["c"], tau)
        vr = sr - lam * ur
        us = ctx["usl"] * np.exp(-lam * np.maximum(tau - ctx["tsl"], 0.0))
        u = np.where(after, us, ur)
        v = np.where(after, -lam * us, vr)
        s = np.where(after, 0.0, sr)
        a_reach = -lam * vr - self.k * ctx["sg"]
        a_slide = lam * lam * us - ctx["delta"]
        out = []
        for side in sides:
            sl = after if side == RIGHT else ctx["slid"] | (tau > te)
            out.append(np.where(sl, a_slide, a_reach))
        return u, v, s, out

    def end(self, ctx: dict[str, Any], h: float) -> State:
        u, _, s, _ = self.evaluate(ctx, h, ())
        if ctx["all"]:
            return u, s, ctx["slid"]
        return u, s, ctx["slid"] | (h >= ctx["te"])

    def points(self, ctx: dict[str, Any], h: float, first: bool,
               last: bool = False) -> list[Point]:
        pts: list = [(0.5 * h, (RIGHT,), None), (h, (LEFT,), None)]
        if first:
            pts.append((0.0, (RIGHT,), None))
        if ctx["te"] is None:
            return pts
        return pts + self.events(ctx["te"], h, (LEFT, RIGHT))

    def transient_points(self, h: float) -> list[float]:
        # a_cmd = −λẋ − d/m jumps where the disturbance changes: its right limit
        return [0.0]

    def limit(self, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros_like(delta), -delta

    def envelope(self, state: State, delta: np.ndarray) -> Envelope:
        r"""On s = 0, u(t + τ) = u e^{−λτ} stays between 0 and u, and
        a_cmd = λ²u − δ between −δ and λ²u − δ."""
        u, _, slid = state
        lo, hi = np.minimum(u, 0.0), np.maximum(u, 0.0)
        l2 = self.lam * self.lam
        return Envelope(slid.all(axis=-1), lo, hi, l2 * lo - delta, l2 * hi - delta)


class BoundaryLayer(Kernel):
    """sgn(s) replaced by sat(s/φ): exact entry into the layer, linear dynamics inside."""

    def __init__(self, model: ClosedLoopModel, width: float) -> None:
        super().__init__(model)
        self.phi = float(width)
        self.beta = self.k / self.phi

    def initial(self, u: np.ndarray) -> State:
        s = self.lam * u
        return u, s, np.abs(s) <= self.phi

    def prepare(self, state: State, delta: np.ndarray, h: Any) -> dict[str, Any]:
        u, s, inside = state
        if inside.all():  # every column inside the layer
            return {"all": True, "u": u, "s": s, "inside": inside, "delta": delta, "te": None,
                    "sinf": delta / self.beta}
        sg = np.sign(s)
        c = -self.k * sg + delta
        te = np.where(inside, np.inf, (np.abs(s) - self.phi) / (self.k - sg * delta))
        ue, _ = reach(self.lam, u, s, c, np.minimum(te, h))
        return {"all": False, "u": u, "s": s, "inside": inside, "delta": delta, "sg": sg,
                "c": c, "te": te, "tl": np.where(inside, 0.0, te), "ul": np.where(inside, u, ue),
                "sl": np.where(inside, s, sg * self.phi), "sinf": delta / self.beta}

    def _layer(self, u0: np.ndarray, s0: np.ndarray, sinf: np.ndarray,
               dt: Any) -> tuple[np.ndarray, np.ndarray]:
        lam = self.lam
        ds = s0 - sinf
        s = sinf + ds * np.exp(-self.beta * dt)
        u = u0 * np.exp(-lam * dt) + sinf * phi1(lam, dt) + ds * psi(lam, self.beta, dt)
        return u, s

    def evaluate(self, ctx: dict[str, Any], tau: Any,
                 sides: Sequence[str] = (RIGHT,)) -> tuple[Any, ...]:
        lam = self.lam
        if ctx["all"]:
            u, s = self._layer(ctx["u"], ctx["s"], ctx["sinf"], tau)
            v = s - lam * u
            a = -lam * v - self.k * (s / self.phi)
            return u, v, s, [a for _ in sides]
        layer = ctx["inside"] | (tau >= ctx["te"])
        uo, so = reach(lam, ctx["u"], ctx["s"], ctx["c"], tau)
        ui, si = self._layer(ctx["ul"], ctx["sl"], ctx["sinf"], np.maximum(tau - ctx["tl"], 0.0))
        u = np.where(layer, ui, uo)
        s = np.where(layer, si, so)
        v = s - lam * u
        a = -lam * v - self.k * np.where(layer, si / self.phi, ctx["sg"])
        return u, v, s, [a for _ in sides]        # a_cmd is continuous

    def end(self, ctx: dict[str, Any], h: float) -> State:
        u, _, s, _ = self.evaluate(ctx, h, ())
        if ctx["all"]:
            return u, s, ctx["inside"]
        return u, s, ctx["inside"] | (h >= ctx["te"])

    def points(self, ctx: dict[str, Any], h: float, first: bool,
               last: bool = False) -> list[Point]:
        pts: list = [(0.5 * h, (RIGHT,), None), (h, (LEFT,), None)]
        if first:
            pts.append((0.0, (RIGHT,), None))
        if ctx["te"] is None:
            return pts
        return pts + self.events(ctx["te"], h, (RIGHT,))

    def transient_points(self, h: float) -> list[float]:
        # inside the layer s relaxes to its new level with the time constants φ/k_j
        taus = {float(c / b) for c in (0.5, 1.0, 2.0, 3.0, 5.0, 8.0) for b in self.beta}
        return sorted(t for t in taus if t < h)

    def limit(self, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return delta / (self.beta * self.lam), -delta

    def envelope(self, state: State, delta: np.ndarray) -> Envelope:
        r"""Inside the layer, with s∞ = δ/β, u∞ = s∞/λ, s̃ = s − s∞ and ũ = u − u∞:
        s̃(τ) = s̃ e^{−βτ} stays between 0 and s̃;
        ũ(τ) = ũ e^{−λτ} + s̃ ψ(τ) with 0 ≤ ψ < 1/max(λ, β) stays in
        hull(0, ũ) + hull(0, s̃/max(λ, β)); and
        a_cmd + δ = −(λ + β) s̃(τ) + λ² ũ(τ) (since a_cmd = −λv − βs, v = s − λu)."""
        u, s, inside = state
        lam, beta = self.lam, self.beta
        s_inf = delta / beta
        u_inf = s_inf / lam
        ds, du = s - s_inf, u - u_inf
        su = ds / np.maximum(lam, beta)
        lo = np.minimum(du, 0.0) + np.minimum(su, 0.0)
        hi = np.maximum(du, 0.0) + np.maximum(su, 0.0)
        q = -(lam + beta) * ds
        l2 = lam * lam
        return Envelope(inside.all(axis=-1), u_inf + lo, u_inf + hi,
                        -delta + np.minimum(q, 0.0) + l2 * lo,
                        -delta + np.maximum(q, 0.0) + l2 * hi)


@functools.lru_cache(maxsize=512)
def sampled_orbit(lam: float, k: float, delta: float, T: float) -> tuple[float, float]:
    """Mean and half-width (largest distance from the mean) of u on the steady chattering
    of one sampled axis.

    Iterates the exact sample map of one axis under the constant disturbance
    ``delta`` (per unit mass), a_k = −λv_k − k sgn(v_k + λu_k),
    u_{k+1} = u_k + T v_k + (a_k + δ)T²/2, v_{k+1} = v_k + (a_k + δ)T, from the
    estimate u = δT/λ, v = 0 of its steady offset (the sample values of s spread over
    [−(k − δ)T, (k + δ)T), of mean δT, and u̇ = −λu + s), over 8 time constants and
    then at least two more, recording u.  The map does not depend on the set-point.
    Without disturbance the steady state is rest at u = 0: (0, 0).
    """
    if delta == 0.0:  # at rest on its surface, an undisturbed axis stays there
        return 0.0, 0.0
    u, v = delta * T / lam, 0.0
    settle = min(200_000, math.ceil(8.0 / (lam * T)))
    record = max(2_000, min(200_000, math.ceil(2.0 / (lam * T))))
    seen = []
    for i in range(settle + record):
        s = v + lam * u
        w = -lam * v - k * ((s > 0) - (s < 0)) + delta
        u, v = u + T * v + 0.5 * w * T * T, v + w * T
        if i >= settle:
            seen.append(u)
    values = np.array(seen)
    mean = float(values.mean())
    return mean, float(np.abs(values - mean).max())


class Sampled(Kernel):
    """Zero-order hold: a_cmd from the state at the sample instant, held; exact parabola.

    One step is one sample.  At the step end the left limit is the held command
    and the right limit the next command, which depends on the state only.
    """

    # Within a sample a_cmd is held and only the position moves (a parabola), and both
    # one-sided limits at every sample instant are evaluated: the refinement searches
    # the sample holding each extreme only.
    refine_after = False
    exact_limit = False

    def __init__(self, model: ClosedLoopModel, sample_time: float) -> None:
        super().__init__(model)
        self.T = float(sample_time)
        self.fm = model.F / model.m

    def initial(self, u: np.ndarray) -> State:
        v = np.zeros_like(u)
        return u, v, self.command(u, v)

    def stored(self, state: State) -> State:
        return state[:2]

    def surface(self, state: State) -> np.ndarray:
        return state[1] + self.lam * state[0]

    def restored(self, kept: State) -> State:
        u, v = kept
        return u, v, self.command(u, v)

    def command(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return -self.lam * v - self.k * np.sign(v + self.lam * u)

    def prepare(self, state: State, delta: np.ndarray, h: Any) -> dict[str, Any]:
        u, v, a = state
        return {"u": u, "v": v, "a": a, "w": a + delta, "h": h}

    def evaluate(self, ctx: dict[str, Any], tau: Any,
                 sides: Sequence[str] = (RIGHT,)) -> tuple[Any, ...]:
        v = ctx["v"] + ctx["w"] * tau
        u = ctx["u"] + ctx["v"] * tau
        u += (0.5 * ctx["w"]) * (tau * tau)
        held = ctx["a"]
        out = []
        for side in sides:
            if side == LEFT or np.all(tau < ctx["h"]):
                out.append(held)
            elif np.ndim(tau) == 0 and np.ndim(ctx["h"]) == 0:  # the step end
                nxt = self.command(u, v)
                ctx["end"] = (u, v, nxt)
                out.append(nxt)
            else:
                out.append(np.where(tau >= ctx["h"], self.command(u, v), held))
        return u, v, v + self.lam * u, out

    def end(self, ctx: dict[str, Any], h: float) -> State:
        if "end" in ctx:
            return ctx["end"]
        u, v, _, _ = self.evaluate(ctx, h, ())
        return u, v, self.command(u, v)

    def points(self, ctx: dict[str, Any], h: float, first: bool,
               last: bool = False) -> list[Point]:
        # at the horizon only the held command counts: the next one acts after it
        pts: list = [(h, (LEFT,) if last else (LEFT, RIGHT), None)]
        if first:
            pts.append((0.0, (RIGHT,), None))
        return pts

    def chatter(self, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mean and half-width of u on the steady chattering of every column
        (:func:`sampled_orbit` per active axis and disturbance sign), shape (n, P, A)."""
        centre = np.zeros_like(delta)
        width = np.zeros_like(delta)
        for j in range(delta.shape[-1]):
            for sign in (-1.0, 0.0, 1.0):
                c, w = sampled_orbit(float(self.lam[j]), float(self.k[j]),
                                     float(sign * self.fm[j]), self.T)
                where = np.sign(delta[..., j]) == sign
                centre[..., j] = np.where(where, c, centre[..., j])
                width[..., j] = np.where(where, w, width[..., j])
        return centre, width

    def limit(self, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.chatter(delta)[0], -delta


def make_kernel(model: ClosedLoopModel, semantics: str, layer_width: float | None,
                sample_time: float | None) -> Kernel:
    """The kernel of a semantics ("ideal", "boundary_layer" or "sampled")."""
    if semantics == "ideal":
        return Ideal(model)
    if semantics == "boundary_layer":
        return BoundaryLayer(model, float(layer_width))  # type: ignore[arg-type]
    return Sampled(model, float(sample_time))  # type: ignore[arg-type]
