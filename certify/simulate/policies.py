"""Disturbance policies: their names, the standard set, and the signs they apply.

A policy is named by a string (:data:`POLICY_FORMS`).  A corner names one sign
per axis (x, y, z), e.g. ``corner(+,-,+)``: the constant disturbance
d = (+F_x, −F_y, +F_z); the two-sign names of x-y motion, ``corner(+,-)``, are
kept and mean d_z = 0 (the planar disturbance they always meant).  Every policy
acts over the window [0, horizon]; after it, each holds the disturbance it applies
at the horizon (see :mod:`certify.simulate.integrate`).

:class:`PolicySigns` evaluates every policy for every set-point at once: the
signs σ ∈ {−1, 0, +1} of d_j = σ_j F_j, as an array (n_points, n_policies, n_axes).
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from certify.errors import SimulationError
from certify.problem import Problem
from certify.simulate.model import ClosedLoopModel

#: Accepted policy names (regular-expression forms), for messages and docs.
POLICY_FORMS: tuple[str, ...] = (
    "corner(±,±,±)        constant d = (±F_x, ±F_y, ±F_z); for x-y motion also "
    "corner(±,±): d = (±F_x, ±F_y, 0)",
    "late_flip(±,±,±;t=f) that corner, flipped to the opposite corner at the first step start "
    "at or after f × horizon (0 <= f <= 1); late_flip(±,±;t=f) for x-y motion",
    "late_flip(±,±,±;r=ρ) that corner, flipped to the opposite corner at the first step start "
    "where |p − p_d| <= ρ |p0 − p_d| (0 <= ρ <= 1); late_flip(±,±;r=ρ) for x-y motion",
    "random(i)            bang-bang: each axis's sign redrawn uniformly at every decision "
    "instant; realization i: (x, y) signs from numpy.random.default_rng([seed, i]), z signs "
    "from default_rng([seed, i, 2]), the same signal for every set-point",
    "greedy               at every step start, the corner whose exact one-step look-ahead "
    "gives the smallest tension over that step",
    "switch(±)            at every step start d_j = ±F_j sgn(s_j) on every axis: with the "
    "switch (+: the surface is regained at the slowest rate η, the widest chattering under "
    "sampled switching, s held at the layer's edge) or against it (-)",
    "drift(±,±,±)         sampled switching: pushes the mean of σ_j s_j up (σ_j the sign "
    "given), so that the axis settles as far as it can toward σ_j: with σ_j s_j <= 0 at a "
    "sample, d_j = σ_j F_j (the fastest rise); above θ_j, σ_j F_j (the slowest descent); "
    "in (0, θ_j], the d_j that lands σ_j s_j just below 0 at the next sample, so that the "
    "rise starts from the bottom; θ_j maximises the mean of that cycle; other semantics: "
    "the corner; drift(±,±) for x-y motion",
)

#: The four corners of the x-y names, in their historical order.
XY_CORNERS: tuple[tuple[float, float], ...] = (
    (1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))

_SIGNS = r"([+-](?:,[+-])*)"
_CORNER_RE = re.compile(rf"^corner\({_SIGNS}\)$")
_FLIP_RE = re.compile(rf"^late_flip\({_SIGNS};([tr])=([0-9.eE+-]+)\)$")
_RANDOM_RE = re.compile(r"^random\((\d+)\)$")
_SWITCH_RE = re.compile(r"^switch\(([+-])\)$")
_DRIFT_RE = re.compile(rf"^drift\({_SIGNS}\)$")


@dataclass(frozen=True)
class ParsedPolicy:
    """A policy name taken apart.

    Attributes
    ----------
    kind : str
        ``"corner"``, ``"flip_time"``, ``"flip_distance"``, ``"random"``, ``"greedy"``,
        ``"switch"`` or ``"drift"``.
    signs : tuple of float
        The signs written in the name (two or three; (x, y, z) once checked against a
        motion kind by :func:`parse_policies`); empty for random and greedy.
    value : float
        The flip fraction f or ρ, or the realization index i of ``random(i)``.
    """

    kind: str
    signs: tuple[float, ...]
    value: float


def _sign_text(v: float) -> str:
    return "+" if v > 0 else "-"


def corner_name(signs: Sequence[float]) -> str:
    """The policy name of the constant corner with these signs (two or three of them),
    e.g. ``"corner(+,-)"`` or ``"corner(+,-,+)"``."""
    return f"corner({','.join(_sign_text(v) for v in signs)})"


def default_corners(problem: Problem | None) -> list[tuple[float, ...]]:
    """The two-sign corners for x-y motion without F_z (and without a problem), else the
    three-sign corners over the axes with F_j > 0 ('+' on the others)."""
    if problem is None or (problem.motion.kind == "xy" and problem.disturbance.force[2] == 0):
        return list(XY_CORNERS)
    choices = [(1.0, -1.0) if f > 0 else (1.0,) for f in problem.disturbance.force]
    return list(itertools.product(*choices))


def default_policies(n_random: int = 2, flip_times: Sequence[float] = (0.5, 0.9, 0.99),
                     flip_distances: Sequence[float] = (), *,
                     problem: Problem | None = None) -> tuple[str, ...]:
    """The standard adversarial policy set.

    Parameters
    ----------
    n_random : int
        Number of seeded random bang-bang realizations.
    flip_times : sequence of float
        Fractions f of the horizon at which each corner is flipped to its opposite.
    flip_distances : sequence of float
        Fractions ρ of the initial distance at which each corner is flipped.
    problem : Problem, optional
        The problem the set is for.  Without one, or for x-y motion with F_z = 0, the
        corners are the four two-sign x-y names ``corner(±,±)``; otherwise the
        three-sign corners ``corner(±,±,±)`` of the axes with F_j > 0 (the sign of an
        undisturbed axis is '+': it would not matter), up to eight.

    Returns
    -------
    tuple of str
        The corners, the late flips, the random realizations, ``"switch(+)"`` and
        ``"switch(-)"`` when the problem's switching is not ideal, ``drift`` toward every
        corner when it is sampled, and ``"greedy"``.
    """
    corners = default_corners(problem)
    names = [corner_name(c) for c in corners]
    for key, values in (("t", flip_times), ("r", flip_distances)):
        names += [f"late_flip({','.join(_sign_text(v) for v in c)};{key}={f:g})"
                  for f in values for c in corners]
    names += [f"random({i})" for i in range(n_random)]
    if problem is not None and problem.switching.kind != "ideal":
        names += ["switch(+)", "switch(-)"]
    if problem is not None and problem.switching.kind == "sampled":
        names += [f"drift({','.join(_sign_text(v) for v in c)})" for c in corners]
    names.append("greedy")
    return tuple(names)


def _signs_of(name: str, text: str) -> tuple[float, ...]:
    signs = tuple(float(c + "1") for c in text.split(","))
    if len(signs) not in (2, 3):
        raise SimulationError(f"policy {name!r}: a corner has three signs (x, y, z), or two "
                              "(x, y) for x-y motion")
    return signs


def parse_policy(name: str) -> ParsedPolicy:
    """Take a policy name apart (syntax only; see :func:`parse_policies` for the signs).

    Raises
    ------
    SimulationError
        If the name is not one of :data:`POLICY_FORMS` or a flip fraction is outside
        [0, 1].
    """
    text = str(name).replace(" ", "")
    if text == "greedy":
        return ParsedPolicy("greedy", (), 0.0)
    if mt := _CORNER_RE.match(text):
        return ParsedPolicy("corner", _signs_of(name, mt[1]), 0.0)
    if mt := _FLIP_RE.match(text):
        try:
            value = float(mt[3])
        except ValueError:
            value = -1.0
        if not 0.0 <= value <= 1.0:
            raise SimulationError(f"policy {name!r}: the flip fraction must be in [0, 1]")
        kind = "flip_time" if mt[2] == "t" else "flip_distance"
        return ParsedPolicy(kind, _signs_of(name, mt[1]), value)
    if mt := _RANDOM_RE.match(text):
        return ParsedPolicy("random", (), float(int(mt[1])))
    if mt := _DRIFT_RE.match(text):
        return ParsedPolicy("drift", _signs_of(name, mt[1]), 0.0)
    if mt := _SWITCH_RE.match(text):
        return ParsedPolicy("switch", (), 1.0 if mt[1] == "+" else -1.0)
    forms = "; ".join(f.split()[0] for f in POLICY_FORMS)
    raise SimulationError(f"unknown disturbance policy {name!r}; expected one of: {forms}")


def _signs_xyz(name: str, signs: tuple[float, ...], kind: str) -> tuple[float, float, float]:
    """The (x, y, z) signs of a corner name: two-sign names (x-y motion only) have d_z = 0."""
    if len(signs) == 3:
        return signs  # type: ignore[return-value]
    if len(signs) == 2 and kind == "xy":
        return (signs[0], signs[1], 0.0)
    raise SimulationError(f"policy {name!r}: a {kind!r} motion needs three signs (x, y, z), "
                          f"e.g. {corner_name((1.0, -1.0, 1.0))}; two-sign names are for x-y "
                          "motion")


def parse_policies(names: Sequence[str], kind: str | None = None) -> list[ParsedPolicy]:
    """Parse and check a list of names; with a motion ``kind``, signs become (x, y, z).

    Raises
    ------
    SimulationError
        On an unknown name, an empty list, 'greedy' listed twice, or (with ``kind``) a
        corner whose sign count does not fit the motion.
    """
    if not names:
        raise SimulationError("at least one policy is needed")
    out = []
    for nm in names:
        parsed = parse_policy(nm)
        if kind is not None and parsed.kind in ("corner", "flip_time", "flip_distance",
                                                "drift"):
            parsed = ParsedPolicy(parsed.kind, _signs_xyz(nm, parsed.signs, kind), parsed.value)
        out.append(parsed)
    if sum(p.kind == "greedy" for p in out) > 1:
        raise SimulationError("'greedy' is listed more than once")
    return out


def _drift_threshold(k_plus_f: np.ndarray, eta: np.ndarray, T: float) -> np.ndarray:
    """θ = x s_T per axis (s_T = (k + f)T), x maximising the mean of s over the cycle
    rise to s_T, slow descent at η to x s_T, one drop to 0: with κ = (k + f)/η, the mean
    is s_T (1 + x)(κ(1 − x) + 1) / (2(κ(1 − x) + 2))."""
    x = np.linspace(0.0, 1.0, 1001)[:, None]
    kappa = k_plus_f / eta
    mean = (1 + x) * (kappa * (1 - x) + 1) / (2 * (kappa * (1 - x) + 2))
    return x[np.argmax(mean, axis=0), 0] * k_plus_f * T


class PolicySigns:
    """Signs of the disturbance of every (set-point, policy) column, per step.

    Parameters
    ----------
    names : tuple of str
        The policies, one column each.
    model : ClosedLoopModel
    u0 : ndarray (n, A)
        Initial errors x_0 − x_d of the active axes (the distance flips use |u0|).
    seed : int
        Seed of the random policies.
    n_decisions : int
        Number of decision instants of the random policies.
    grid : ndarray (K + 1,)
        Step boundaries of the policy window (the time flips pick a step start).
    sample_time : float, optional
        T of sampled switching (the ``drift`` policies' thresholds); None otherwise.
    """

    def __init__(self, names: tuple[str, ...], model: ClosedLoopModel, u0: np.ndarray,
                 seed: int, n_decisions: int, grid: np.ndarray,
                 sample_time: float | None = None) -> None:
        self.names = names
        parsed = parse_policies(names, model.kind)
        act = list(model.active)
        A = len(act)
        n = u0.shape[0]
        P = len(names)
        self.fm = model.F / model.m
        self.signs = np.array([p.signs if p.signs else (0.0, 0.0, 0.0) for p in parsed],
                              dtype=float).reshape(P, 3)[:, act]
        kinds = [p.kind for p in parsed]
        self.flip_cols = np.array([i for i, kd in enumerate(kinds) if kd.startswith("flip")], int)
        by_time = np.array([kinds[i] == "flip_time" for i in self.flip_cols], dtype=bool)
        value = np.array([parsed[i].value for i in self.flip_cols], dtype=float)
        # flip_time: the step index of the flip; flip_distance: the squared trigger radius
        self.flip_by_time = by_time
        self.flip_step = np.where(by_time, np.searchsorted(grid, (value - 1e-9) * grid[-1]),
                                  len(grid))
        radius = np.where(by_time, -1.0, value)[None, :] * np.linalg.norm(u0, axis=-1)[:, None]
        self.flip_radius2 = np.where(by_time[None, :], -1.0, radius**2)
        self.flipped = np.zeros((n, len(self.flip_cols)), dtype=bool)
        self.random_cols = np.array([i for i, p in enumerate(parsed) if p.kind == "random"], int)
        self.random_signs = np.empty((n_decisions, len(self.random_cols), A))
        for j, col in enumerate(self.random_cols):
            i = int(parsed[col].value)
            draws = np.empty((n_decisions, 3))
            # the (x, y) signal is the one of the x-y simulator; z comes from its own stream
            draws[:, :2] = np.random.default_rng([int(seed), i]).choice(
                [-1.0, 1.0], size=(n_decisions, 2))
            draws[:, 2] = np.random.default_rng([int(seed), i, 2]).choice(
                [-1.0, 1.0], size=n_decisions)
            self.random_signs[:, j, :] = draws[:, act]
        self.switch_cols = np.array([i for i, p in enumerate(parsed) if p.kind == "switch"], int)
        self.switch_sense = np.array([parsed[i].value for i in self.switch_cols], dtype=float)
        self.drift_cols = np.array([i for i, p in enumerate(parsed) if p.kind == "drift"], int)
        self.sample_time = sample_time
        self.drift_threshold = (np.zeros(A) if sample_time is None
                                else _drift_threshold(model.k + self.fm, model.eta, sample_time))
        self.k = model.k
        self.k_plus_f = model.k + self.fm
        self.fm_safe = np.where(self.fm > 0, self.fm, 1.0)
        greedy = [i for i, p in enumerate(parsed) if p.kind == "greedy"]
        self.greedy_col = greedy[0] if greedy else None
        self.current = np.broadcast_to(self.signs, (n, P, A)).copy()

    def signs_at(self, step: int, u: np.ndarray, decision: int,
                 greedy: Callable[[], np.ndarray] | None,
                 track: bool, surface: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Signs (n, P, A) at a step start from the errors u (n, P, A), and (if ``track``)
        the columns (indices into P) in which some set-point's signs changed.
        ``surface``: s (n, P, A) at the step start, for the ``switch`` policies."""
        cur = self.current
        old = cur.copy() if track else cur
        fc = self.flip_cols
        if fc.size and not self.flipped.all():
            self.flipped |= (step >= self.flip_step)[None, :]
            if not self.flip_by_time.all():
                uf = u[:, fc, :]
                self.flipped |= (uf * uf).sum(axis=-1) <= self.flip_radius2
            base = self.signs[fc]
            cur[:, fc, :] = np.where(self.flipped[..., None], -base, base)
        if self.random_cols.size and decision >= 0:
            cur[:, self.random_cols, :] = self.random_signs[decision]
        if self.switch_cols.size and surface is not None:
            cur[:, self.switch_cols, :] = (np.sign(surface[:, self.switch_cols, :])
                                           * self.switch_sense[None, :, None])
        if self.drift_cols.size and surface is not None:
            toward = self.signs[self.drift_cols][None]                 # σ_j
            cur[:, self.drift_cols, :] = toward
            if self.sample_time is not None:
                s = toward * surface[:, self.drift_cols, :]
                # s_{k+1} ≈ s_k + (−k + σd/m)T: land 0.1 % of the cycle's peak below 0
                T = self.sample_time
                peak = (self.k_plus_f * T)
                land = np.clip((self.k - (s + 1e-3 * peak) / T) / self.fm_safe, -1.0, 1.0)
                drop = (s > 0) & (s <= self.drift_threshold)
                cur[:, self.drift_cols, :] = np.where(drop, toward * land, toward)
        if self.greedy_col is not None and greedy is not None:
            cur[:, self.greedy_col, :] = greedy()
        changed = np.flatnonzero(np.any(cur != old, axis=(0, 2))) if track else np.zeros(0, int)
        return cur, changed
