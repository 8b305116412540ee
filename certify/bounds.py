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
``phase``
    Splits the motion at T̄, a bound on every axis's reaching time.  Before T̄
    the end-effector has barely left the start; after it both axes slide, so
    the acceleration is tied to the distance left and the axes progress
    together (:func:`phase_bounds`).
"""

from __future__ import annotations

import itertools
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
    "set-points within the hexagon {n_i·p + a ≥ 0} reach of the start (cuts nothing "
    "certifiable)",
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
    Every method includes the hexagon-reach rows σ_j (p_j − p_{0,j}) ≤ reach_j
    (:func:`hexagon_reach`), which exclude nothing certifiable and bound the
    positions the motion can visit, so that cable lengths can be bounded.
    """

    quadrant: Quadrant
    phases: tuple[Phase, ...]
    A_extra: np.ndarray
    b_extra: np.ndarray
    reach: np.ndarray

    def position_box(self, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The box [lo, hi] holding every position visited (no overshoot) on the way
        to any set-point these rows allow."""
        far = start + np.asarray(self.quadrant) * self.reach
        return np.minimum(start, far), np.maximum(start, far)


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


def reach_rows(problem: Problem, quadrant: Quadrant) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
    """(A, b, reach): the rows σ_j (p_j − p_{0,j}) ≤ reach_j of :func:`hexagon_reach`."""
    sigma = np.asarray(quadrant, dtype=float)
    reach = hexagon_reach(problem, quadrant)
    A = np.diag(sigma)
    return A, reach + A @ problem.motion.start_set_point, reach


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
    return QuadrantBounds(quadrant, (phase,), *reach_rows(problem, quadrant))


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
    return QuadrantBounds(quadrant, (phase,), *reach_rows(problem, quadrant))


def hexagon_reach(problem: Problem, quadrant: Quadrant) -> np.ndarray:
    """How far, per axis, set-points of ``quadrant`` can lie from the start and still
    be inside the hexagon {p : n_i·p + a ≥ 0}, outside which no method certifies.

    Every method's states include the rest at the set-point with e = ±F/m
    (or the set-point itself), where N_i ≥ 0 forces n_i·p + a ≥ 0, so this
    cap excludes nothing certifiable; it only makes reaching-time bounds finite.
    """
    a = problem.robot.base_half_edge
    r = a / np.sqrt(3.0)
    angles = np.deg2rad([0.0, 60.0, 120.0, 180.0, 240.0, 300.0])
    corners = r * np.column_stack([np.cos(angles), np.sin(angles)])
    sigma = np.asarray(quadrant, dtype=float)
    reach = np.max(sigma * (corners - problem.motion.start_set_point), axis=0)
    return np.maximum(reach, 0.0)


def _points_phase(name: str, M: list[np.ndarray], c: list[np.ndarray]) -> Phase:
    return Phase(name, np.array(M), np.array(c))


def phase_bounds(problem: Problem, quadrant: Quadrant) -> QuadrantBounds:
    """Reaching and sliding bounded apart, each soundly (ideal sliding).

    Per axis j, let D_j = σ_j (x_{d,j} − x_{0,j}) ≤ D̄_j (the hexagon reach,
    added as a row), u_j = σ_j (x_j − x_{0,j}) the progress and r_j = D_j − u_j
    the distance left.  While reaching σṡ ∈ [η, η + 2F/m], so reaching ends by
    t_s ≤ λ D_j/η_j ≤ T̄ = max_j λ_j D̄_j/η_j, and throughout σẋ ≤ λ_j D_j.

    *Early* (t ≤ T̄): u_j ∈ [0, λ_j T̄ D_j] and σ e_j ∈ [−λ² D_j − F/m, k_j]
    (reaching: σe = k − λσẋ; sliding: σe = −λ² r − σd/m).

    *Late* (t ≥ T̄, both axes in ideal sliding): σ e_j = −λ_j² r_j − σ d_j/m and
    r_j(t) = ρ_j D_j e^{−λ_j t} with ρ_j ∈ [1 − λ_j T̄, e^{λ_j T̄}] (reaching moved
    the axis at most λ T̄ D_j, at a time t_s ≤ T̄).  With one λ on both axes
    the fractions φ_j = r_j/D_j therefore share the factor e^{−λt} and lie in
    the wedge {φ ∈ [0, 1]² : φ_y ≤ κ φ_x, φ_x ≤ κ φ_y}, κ = ρ_hi/ρ_lo, whose
    vertices are (0, 0), (1, 1/κ), (1/κ, 1), (1, 1); with different λ's, in
    [0, 1]².  The late states are the vertices of that set times the corners
    of the disturbance box, all affine in the set-point.
    """
    sigma = np.asarray(quadrant, dtype=float)
    start = problem.motion.start_set_point
    reach = hexagon_reach(problem, quadrant)
    terms = [_axis_terms(problem, j) for j in range(2)]
    lam = np.array([t[1] for t in terms])
    eta = np.array([t[2] for t in terms])
    f = np.array([t[3] for t in terms])
    k = np.array([t[4] for t in terms])
    t_bar = float(np.max(lam * reach / eta))
    # D_j = σ_j p_j − σ_j x0_j as (row, const).
    D_row = [_unit(j, sigma[j]) for j in range(2)]
    D_const = -sigma * start

    # Early window: a box in (u, σe) per axis, mapped back to (x, e).
    lower, upper = [], []
    e_lower, e_upper = [], []
    for j in range(2):
        u_hi = Affine(lam[j] * t_bar * D_row[j], lam[j] * t_bar * D_const[j])
        se_lo = Affine(-lam[j] ** 2 * D_row[j], -lam[j] ** 2 * D_const[j] - f[j])
        se_hi = Affine(np.zeros(2), k[j])
        x_a = Affine(np.zeros(2), start[j])                                  # u = 0
        x_b = Affine(sigma[j] * u_hi.row, start[j] + sigma[j] * u_hi.const)  # u = u_hi
        e_a = Affine(sigma[j] * se_lo.row, sigma[j] * se_lo.const)
        e_b = Affine(sigma[j] * se_hi.row, sigma[j] * se_hi.const)
        lo_x, hi_x = (x_a, x_b) if sigma[j] > 0 else (x_b, x_a)
        lo_e, hi_e = (e_a, e_b) if sigma[j] > 0 else (e_b, e_a)
        lower.append(lo_x)
        upper.append(hi_x)
        e_lower.append(lo_e)
        e_upper.append(hi_e)
    early = box_phase("early: t <= T", lower + e_lower, upper + e_upper)

    # Late window: fractions φ left, disturbance corners w.
    rho_lo = 1.0 - lam * t_bar
    if np.isclose(lam[0], lam[1], rtol=1e-12) and np.all(rho_lo > 0):
        kappa = float(np.max(np.exp(lam * t_bar) / rho_lo))
        fractions = [(0.0, 0.0), (1.0, 1.0 / kappa), (1.0 / kappa, 1.0), (1.0, 1.0)]
    else:
        fractions = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
    M, c = [], []
    for phi in fractions:
        for w in itertools.product(*[(-fj, fj) for fj in f]):
            Mv = np.zeros((4, 2))
            cv = np.zeros(4)
            for j in range(2):
                # x_j = x_{d,j} − σ_j φ_j D_j ;  e_j = σ_j (−λ_j² φ_j D_j + w_j)
                Mv[j] = _unit(j) - sigma[j] * phi[j] * D_row[j]
                cv[j] = -sigma[j] * phi[j] * D_const[j]
                Mv[2 + j] = -sigma[j] * lam[j] ** 2 * phi[j] * D_row[j]
                cv[2 + j] = sigma[j] * (-lam[j] ** 2 * phi[j] * D_const[j] + w[j])
            M.append(Mv)
            c.append(cv)
    late = _points_phase("late: t >= T, both axes sliding", M, c)
    return QuadrantBounds(quadrant, (early, late), *reach_rows(problem, quadrant))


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
    "phase": BoundMethod(
        "phase",
        "bounds reaching (near the start) and sliding (acceleration tied to the distance "
        "left, axes progressing together) separately, the worse kept per cable",
        (*COMMON_ASSUMPTIONS, IDEAL_SLIDING),
        phase_bounds,
    ),
}


def get_method(name: str) -> BoundMethod:
    """The bound method called ``name``."""
    try:
        return METHOD_REGISTRY[name]
    except KeyError:
        listed = ", ".join(repr(m) for m in METHOD_REGISTRY)
        raise ValueError(f"unknown bound method {name!r}; expected one of {listed}") from None
