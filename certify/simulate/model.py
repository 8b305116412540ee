r"""The closed loop of the sliding-mode law (Eq. 15) and the cable tensions along it.

Because the law cancels the dynamics, each translational axis j ∈ {x, y, z}
obeys, independently of the others,

.. math::

    \ddot x_j = a_{cmd,j} + d_j/m, \qquad
    a_{cmd,j} = -\lambda_j \dot x_j - k_j\,\mathrm{sgn}(s_j),
    \qquad s_j = \dot x_j + \lambda_j (x_j - x_{d,j}),

with λ_j = ``surface_slope[j]``, η_j = ``reaching_rate[j]``, F_j = ``force[j]``,
k_j = F_j/m + η_j (Eqs. 16 and 20) and |d_j| ≤ F_j.  The cables deliver exactly
the commanded force per unit mass, e = (a_cmd,x, a_cmd,y) horizontally and
G = g − a_cmd,z upward (so G = g − z̈ + d_z/m, ``shared/reference/robot-model.md``),
and at zero orientation the tensions are

.. math::

    t_i = \frac{m\,q_i(p)}{s\, d}\,N_i, \qquad
    N_i = d\,g_i\cdot e + (ν_i\cdot(x, y) + a_i)\,G, \qquad d = z + δ,

q_i the length of cable i and g_i, ν_i, a_i, δ, s the layout's constants
(:class:`certify.robot.TensionModel`; for the seed g_i = ν_i = n_i, a_i = a,
s = 6a, δ = 0; ``certify.robot.tensions_closed_form``).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np

from certify.errors import SimulationError
from certify.problem import MOTIONS, Problem
from certify.robot import cable_offsets, tension_model


def _interval_product(alo: np.ndarray, ahi: np.ndarray, blo: np.ndarray,
                      bhi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The range [min, max] of a·b over a ∈ [alo, ahi], b ∈ [blo, bhi]."""
    corners = np.stack([alo * blo, alo * bhi, ahi * blo, ahi * bhi])
    return corners.min(axis=0), corners.max(axis=0)


def _scaled(c: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The range of c·v over v ∈ [lo, hi] for a constant c (any sign)."""
    a, b = c * lo, c * hi
    return np.minimum(a, b), np.maximum(a, b)


class ClosedLoopModel:
    """Constants of the closed loop of one problem and fast tension evaluation.

    The simulated (*active*) axes are the moving axes and every held axis with
    F_j > 0.  A held axis with F_j = 0 starts at rest on its surface with no
    disturbance and stays there exactly under every semantics (ideal: u = 0 and
    a_cmd = λ²u − d/m = 0; boundary layer: s stays at d/(mk/φ) = 0; sampled:
    sgn(0) = 0), so it is not integrated: its position is x_{0,j}, its a_cmd 0.
    Arrays over the active axes have them last, in x, y, z order.

    Parameters
    ----------
    problem : Problem
        Robot, controller (λ_j, η_j), force bounds F_j and motion.

    Raises
    ------
    SimulationError
        If the motion kind is unknown.
    """

    def __init__(self, problem: Problem) -> None:
        motion = problem.motion
        if motion.kind not in MOTIONS:
            raise SimulationError(f"unknown motion.kind {motion.kind!r}; expected one of "
                                  f"{', '.join(MOTIONS)}")
        r = problem.robot
        c = problem.controller
        self.robot = r
        self.kind = str(motion.kind)
        self.axes = tuple(MOTIONS[self.kind])
        self.dimension = len(self.axes)
        self.m = float(r.mass)
        self.g = float(r.gravity)
        model = tension_model(r)
        #: the layout's constants: N_i = d g_i·e + (ν_i·(x, y) + a_i) G, d = z + δ
        self.model = model
        self.delta = float(model.depth_offset)
        self.s = float(model.scale)
        self.a = model.offset.reshape(6, 1, 1)
        force = np.array(problem.disturbance.force, dtype=float)
        self.force3 = force
        self.start3 = np.array(motion.start, dtype=float)
        self.active = tuple(j for j in range(3) if j in self.axes or force[j] > 0)
        act = list(self.active)
        self.lam = np.array(c.surface_slope[:3], dtype=float)[act]
        self.eta = np.array(c.reaching_rate[:3], dtype=float)[act]
        self.F = force[act]
        self.k = self.F / self.m + self.eta
        self.start = self.start3[act]
        #: columns (into the active axes) of the moving axes, in set-point order
        self.moving = [self.active.index(j) for j in self.axes]
        #: corners of the disturbance box over the active axes (the greedy choices),
        #: in the order of itertools.product((+1, −1), ...) over the disturbed axes
        choices = [(1.0, -1.0) if f > 0 else (1.0,) for f in self.F]
        self.corners = np.array(list(itertools.product(*choices)), dtype=float).reshape(
            -1, len(act))
        self.vertical = 2 in self.active
        self.offsets = cable_offsets(r)
        off = self.offsets
        col = (6, 1, 1)  # cable axis first, broadcast over (n, P)
        force_gain = (model.force_gain[:, 0].reshape(col), model.force_gain[:, 1].reshape(col))
        position_gain = (model.position_gain[:, 0].reshape(col),
                         model.position_gain[:, 1].reshape(col))
        #: per active horizontal axis: (column, offset (scaled if z is constant),
        #: force gain g_ij, position gain ν_ij)
        self.hor: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = []
        if not self.vertical:
            self.z = float(self.start3[2])
            self.d = self.z + self.delta
            self.scale = self.m / (self.s * self.d)
            const2 = self.scale**2 * ((off[:, 2] - self.z) ** 2).reshape(col)
            constN: Any = self.a * self.g
            for j in (0, 1):
                o = off[:, j].reshape(col)
                if j in self.active:
                    self.hor.append((self.active.index(j), self.scale * o, force_gain[j],
                                     position_gain[j]))
                else:
                    const2 = const2 + (self.scale * (o - self.start3[j])) ** 2
                    constN = constN + self.g * self.start3[j] * position_gain[j]
            self.const2 = const2
            self.constN = constN
        else:
            self.iz = self.active.index(2)
            self.ms = self.m / self.s
            self.oz = off[:, 2].reshape(col)
            const2 = None
            constH: Any = self.a
            for j in (0, 1):
                o = off[:, j].reshape(col)
                if j in self.active:
                    self.hor.append((self.active.index(j), o, force_gain[j], position_gain[j]))
                else:
                    sq = (o - self.start3[j]) ** 2
                    const2 = sq if const2 is None else const2 + sq
                    constH = constH + self.start3[j] * position_gain[j]
            self.const2 = const2
            self.constH = constH

    def targets(self, set_points: np.ndarray) -> np.ndarray:
        """The targets (n, A) of the active axes: the set-point on a moving axis, the start
        on a held one."""
        full = np.broadcast_to(self.start3, (set_points.shape[0], 3)).copy()
        full[:, list(self.axes)] = set_points
        return full[:, list(self.active)]

    def full(self, values: np.ndarray, rest: float | np.ndarray) -> np.ndarray:
        """Values (..., A) of the active axes spread to (..., 3); ``rest`` elsewhere."""
        out = np.broadcast_to(np.asarray(rest, dtype=float),
                              (*values.shape[:-1], 3)).copy()
        out[..., list(self.active)] = values
        return out

    def _factor(self, p: np.ndarray) -> np.ndarray:
        """m q_i/(s d) at the positions p (..., A) of the active axes, shape (6, ...)."""
        if not self.vertical:  # the scale is folded into the offsets
            q = None
            for i, so, _, _ in self.hor:
                d = so - (self.scale * p[..., i])[None]
                d *= d
                if q is None:
                    q = d
                else:
                    q += d
            q += self.const2  # type: ignore[operator]
            return np.sqrt(q, out=q)  # type: ignore[call-overload]
        z = p[..., self.iz][None]
        q = self.oz - z
        q *= q
        for i, o, _, _ in self.hor:
            d = o - p[..., i][None]
            d *= d
            q += d
        if self.const2 is not None:
            q += self.const2
        np.sqrt(q, out=q)
        q *= self.ms / (z + self.delta)
        return q

    def _numerator(self, p: np.ndarray, e: np.ndarray) -> np.ndarray:
        """N_i = d g_i·(a_cmd,x, a_cmd,y) + (ν_i·(x, y) + a_i) G, G = g − a_cmd,z,
        shape (6, ...)."""
        if not self.vertical:  # G = g, z = z_0
            N = None
            for i, _, gain, nu in self.hor:
                term = (self.d * e[..., i])[None] * gain
                term += (self.g * p[..., i])[None] * nu
                if N is None:
                    N = term
                else:
                    N += term
            N += self.constN  # type: ignore[operator]
            return N  # type: ignore[return-value]
        # N_i = Σ_j (d g_ij e_j + ν_ij G x_j) + a_i G over the active horizontal axes j,
        # the held ones (e_j = 0, x_j = x_0j) folded into constH = a_i + Σ ν_ij x_0j
        G = self.g - e[..., self.iz]
        d = p[..., self.iz] + self.delta
        N = None
        for i, _, gain, nu in self.hor:
            term = (d * e[..., i])[None] * gain
            term += (G * p[..., i])[None] * nu
            if N is None:
                N = term
            else:
                N += term
        rest = self.constH * G[None]
        if N is None:
            return rest
        N += rest
        return N

    def tensions(self, p: np.ndarray, e: np.ndarray) -> np.ndarray:
        """t_i = m q_i/(s d) N_i at positions p (..., A) with commands e (..., A).

        Returns shape (6, ...), cable first (reductions over cables are then fast).
        """
        t = self._factor(p)
        t *= self._numerator(p, e)
        return t

    def extremes(self, p: np.ndarray,
                 commands: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Per-cable min and max of the tensions over several commands at one position.

        Since m q_i/(s d) > 0, they are that factor times the min and max of N_i.
        Returns two arrays (6, ...); the same array twice for a single command.
        """
        q = self._factor(p)
        if len(commands) == 1:
            q *= self._numerator(p, commands[0])
            return q, q
        low = self._numerator(p, commands[0])
        high = low.copy()
        for e in commands[1:]:
            N = self._numerator(p, e)
            np.minimum(low, N, out=low)
            np.maximum(high, N, out=high)
        low *= q
        high *= q
        return low, high

    def tension_bounds(self, p_lo: np.ndarray, p_hi: np.ndarray, e_lo: np.ndarray,
                       e_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r"""Bounds on every cable's tension over a box of positions and commands.

        Parameters
        ----------
        p_lo, p_hi : ndarray (..., A)
            Position intervals of the active axes (m).
        e_lo, e_hi : ndarray (..., A)
            Command intervals a_cmd of the active axes (m/s²).

        Returns
        -------
        low, high : ndarray (6, ...)
            t_low ≤ t_i ≤ t_high for every position and command in the box (N).

        Notes
        -----
        Interval arithmetic on the closed form: with G ∈ [g − e_z^hi, g − e_z^lo]
        and d = z + δ, N_i = Σ_j (g_ij d e_j + ν_ij G x_j) + a_i G is bounded term by
        term (the products d e_j and G x_j over their interval corners), and the
        factor m q_i/(s d) > 0 by the nearest and farthest point of the position box
        from cable i's offset A_i − B_i (q_min, q_max) and the depth range:
        t_i ≥ N_low · m q_max/(s d_min) when N_low < 0, else N_low · m q_min/(s d_max),
        and symmetrically above.  The bounds are valid for any box and exact for a
        box of zero width.
        """
        lo3 = self.full(p_lo, self.start3)
        hi3 = self.full(p_hi, self.start3)
        elo3 = self.full(e_lo, 0.0)
        ehi3 = self.full(e_hi, 0.0)
        nd = lo3.ndim - 1
        shape = (6,) + (1,) * nd
        d_lo, d_hi = lo3[..., 2] + self.delta, hi3[..., 2] + self.delta
        G_lo, G_hi = self.g - ehi3[..., 2], self.g - elo3[..., 2]
        N_lo, N_hi = _scaled(self.model.offset.reshape(shape), G_lo[None], G_hi[None])
        N_lo, N_hi = N_lo.copy(), N_hi.copy()
        for j in (0, 1):
            gain = self.model.force_gain[:, j].reshape(shape)
            nu = self.model.position_gain[:, j].reshape(shape)
            for c, (plo, phi) in ((gain, _interval_product(d_lo, d_hi, elo3[..., j],
                                                           ehi3[..., j])),
                                  (nu, _interval_product(G_lo, G_hi, lo3[..., j],
                                                         hi3[..., j]))):
                tlo, thi = _scaled(c, plo[None], phi[None])
                N_lo += tlo
                N_hi += thi
        off = self.offsets.reshape(6, *(1,) * nd, 3)
        near = np.maximum(np.maximum(lo3[None] - off, off - hi3[None]), 0.0)
        far = np.maximum(np.abs(off - lo3[None]), np.abs(off - hi3[None]))
        scale = self.m / self.s
        c_lo = scale * np.linalg.norm(near, axis=-1) / d_hi[None]
        c_hi = scale * np.linalg.norm(far, axis=-1) / d_lo[None]
        low = np.where(N_lo >= 0, c_lo * N_lo, c_hi * N_lo)
        high = np.where(N_hi >= 0, c_hi * N_hi, c_lo * N_hi)
        return low, high
