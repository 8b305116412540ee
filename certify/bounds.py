"""State bounds: where the closed loop can be, as functions of the set-point.

A *bound method* says, for each quadrant of motion relative to the start
(σ = (σ_x, σ_y) with σ_j = sign(x_{d,j} − x_{0,j})), which states the closed loop
may visit on its way to a set-point p = (x_d, y_d).  The states that matter for
the cables are v = (x, y, e_x, e_y): the position and the horizontal force per
unit mass the cables must supply, e = ẍ − d/m (reference page).  A method
returns one or more *phases*, each the convex hull of vertices that are affine
in the set-point,

.. math::  v_j(p) = M_j p + c_j, \\qquad j = 1, \\dots, V,

valid for every set-point of the quadrant (and of the extra rows the method
adds).  :mod:`certify.conditions` turns any such description into linear
tension conditions, so every method and quadrant share one mechanism.

Methods
-------
``paper``
    Section III.B: x ∈ [x_0, x_d], ẍ ∈ [λ²(x_0 − x_d), 2F/m + η] (Eq. 28) and
    d ∈ [−F, F], substituted independently at their worst.  Since N_i depends
    on ẍ and d only through e = ẍ − d/m, the worst case over the pair is the
    worst case of e over [ẍ_lo − F/m, ẍ_hi + F/m]; for the first quadrant this
    reproduces Eqs. 36–41.  Other quadrants mirror the derivation (σ_j = −1).
``tight``
    Bounds e itself: while reaching e = σk − λẋ, in ideal sliding
    e = −λẋ − d/m, with 0 ≤ σẋ ≤ λ|x_d − x_0|; hence
    σe ∈ [−λ²|x_d − x_0| − F/m, k] with k = F/m + η, instead of the paper's
    [−λ²|x_d − x_0| − F/m, 3F/m + η].
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from certify.problem import Problem

Quadrant = tuple[int, int]
QUADRANTS: tuple[Quadrant, ...] = ((1, 1), (-1, 1), (-1, -1), (1, -1))

#: Every method assumes these; each adds its own.
COMMON_ASSUMPTIONS: tuple[str, ...] = (
    "orientation held at zero (ψ = θ = φ = 0) from start to set-point",
    "start at rest at the problem's start point",
    "motion at the fixed start depth z_c (x-y motion, d_z = 0)",
    "sliding-mode law of Eq. 15 with k_i = f_i/M_ii + η_i",
    "|d_j| ≤ f_j for all time",
)
IDEAL_SLIDING = "ideal sliding: equivalent control on s = 0 (no chattering)"


@dataclass(frozen=True, eq=False)
class Phase:
    """Candidate states of one part of the motion, affine in the set-point.

    Attributes
    ----------
    name : str
        E.g. ``"whole motion"``.
    M : ndarray, shape (V, 4, 2)
    c : ndarray, shape (V, 4)
        The phase's states lie in conv{M_j p + c_j}; state order (x, y, e_x, e_y).
    """

    name: str
    M: np.ndarray
    c: np.ndarray

    def vertices_at(self, set_points: np.ndarray) -> np.ndarray:
        """States v_j(p) for set-points (n, 2): shape (n, V, 4)."""
        p = np.atleast_2d(set_points)
        return np.einsum("vkd,nd->nvk", self.M, p) + self.c[None]


@dataclass(frozen=True, eq=False)
class QuadrantBounds:
    """What a method says about one quadrant of motion.

    ``A_extra p ≤ b_extra`` are rows the method needs to hold for its bounds to
    be valid (beyond the quadrant itself); they join the certified piece.
    """

    quadrant: Quadrant
    phases: tuple[Phase, ...]
    A_extra: np.ndarray
    b_extra: np.ndarray


@dataclass(frozen=True)
class BoundMethod:
    """A named way of bounding the closed-loop states, with its assumptions."""

    name: str
    summary: str
    assumptions: tuple[str, ...]
    bound: Callable[[Problem, Quadrant], QuadrantBounds]

    def __call__(self, problem: Problem, quadrant: Quadrant) -> QuadrantBounds:
        return self.bound(problem, quadrant)


@dataclass(frozen=True)
class Affine:
    """An affine function of the set-point: row·p + const."""

    row: np.ndarray
    const: float


def _axis_terms(problem: Problem, axis: int) -> tuple[float, float, float, float, float]:
    """(x_0, λ, η, F/m, k) of one horizontal axis."""
    m = problem.robot.mass
    lam = problem.controller.surface_slope[axis]
    eta = problem.controller.reaching_rate[axis]
    f = problem.disturbance.force[axis] / m
    return problem.motion.start[axis], lam, eta, f, f + eta


def _unit(axis: int, scale: float = 1.0) -> np.ndarray:
    r = np.zeros(2)
    r[axis] = scale
    return r


def _position_interval(problem: Problem, axis: int, sigma: int) -> tuple[Affine, Affine]:
    """x ∈ [x_0, x_d] (σ = +1) or [x_d, x_0] (σ = −1): no overshoot (Eqs. 24, 26)."""
    x0 = problem.motion.start[axis]
    start, target = Affine(np.zeros(2), x0), Affine(_unit(axis), 0.0)
    return (start, target) if sigma > 0 else (target, start)


def box_phase(name: str, lower: list[Affine], upper: list[Affine]) -> Phase:
    """The phase whose states fill the box lower ≤ v ≤ upper (each bound affine in p)."""
    n = len(lower)
    corners = np.array(np.meshgrid(*[[0, 1]] * n, indexing="ij")).reshape(n, -1).T
    M = np.empty((len(corners), n, 2))
    c = np.empty((len(corners), n))
    for j, pick in enumerate(corners):
        for k, hi in enumerate(pick):
            bound = upper[k] if hi else lower[k]
            M[j, k], c[j, k] = bound.row, bound.const
    return Phase(name, M, c)


def _no_extra() -> tuple[np.ndarray, np.ndarray]:
    return np.zeros((0, 2)), np.zeros(0)


def paper_bounds(problem: Problem, quadrant: Quadrant) -> QuadrantBounds:
    """The paper's state ranges (Eq. 28) with the disturbance folded into e.

    Per axis, with D = x_d − x_0 and σ = sign D:
    ẍ ∈ [λ² (x_0 − x_d), 2F/m + η] for σ = +1, [−(2F/m + η), λ² (x_0 − x_d)] for
    σ = −1, and e = ẍ − d/m ∈ [ẍ_lo − F/m, ẍ_hi + F/m].
    """
    lower, upper = [], []
    e_lower, e_upper = [], []
    for axis, sigma in enumerate(quadrant):
        x0, lam, eta, f, _ = _axis_terms(problem, axis)
        lo, hi = _position_interval(problem, axis, sigma)
        lower.append(lo)
        upper.append(hi)
        eta_max = 2 * f + eta                                   # η_M of Eq. 21
        toward = Affine(_unit(axis, -lam**2), lam**2 * x0)      # λ²(x_0 − x_d)
        if sigma > 0:
            acc_lo, acc_hi = toward, Affine(np.zeros(2), eta_max)
        else:
            acc_lo, acc_hi = Affine(np.zeros(2), -eta_max), toward
        e_lower.append(Affine(acc_lo.row, acc_lo.const - f))
        e_upper.append(Affine(acc_hi.row, acc_hi.const + f))
    phase = box_phase("whole motion", lower + e_lower, upper + e_upper)
    return QuadrantBounds(quadrant, (phase,), *_no_extra())


def tight_bounds(problem: Problem, quadrant: Quadrant) -> QuadrantBounds:
    """Bounds on what the cables carry, e = −λẋ − k sgn(s) (reaching) or
    −λẋ − d/m (ideal sliding): σe ∈ [−λ²|D| − F/m, k]."""
    lower, upper = [], []
    e_lower, e_upper = [], []
    for axis, sigma in enumerate(quadrant):
        x0, lam, _, f, k = _axis_terms(problem, axis)
        lo, hi = _position_interval(problem, axis, sigma)
        lower.append(lo)
        upper.append(hi)
        toward = Affine(_unit(axis, -lam**2), lam**2 * x0)      # λ²(x_0 − x_d) = −σλ²|D|
        if sigma > 0:
            e_lower.append(Affine(toward.row, toward.const - f))
            e_upper.append(Affine(np.zeros(2), k))
        else:
            e_lower.append(Affine(np.zeros(2), -k))
            e_upper.append(Affine(toward.row, toward.const + f))
    phase = box_phase("whole motion", lower + e_lower, upper + e_upper)
    return QuadrantBounds(quadrant, (phase,), *_no_extra())


METHOD_REGISTRY: dict[str, BoundMethod] = {
    "paper": BoundMethod(
        "paper",
        "the seed paper's state ranges (Eq. 28), each substituted at its worst (Eqs. 36-41)",
        (*COMMON_ASSUMPTIONS, IDEAL_SLIDING),
        paper_bounds,
    ),
    "tight": BoundMethod(
        "tight",
        "bounds the force the cables carry, e = ẍ − d/m, not ẍ and d separately",
        (*COMMON_ASSUMPTIONS, IDEAL_SLIDING),
        tight_bounds,
    ),
}


def get_method(name: str) -> BoundMethod:
    """The bound method called ``name``."""
    try:
        return METHOD_REGISTRY[name]
    except KeyError:
        listed = ", ".join(repr(m) for m in METHOD_REGISTRY)
        raise ValueError(f"unknown bound method {name!r}; expected one of {listed}") from None
