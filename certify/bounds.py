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
from dataclasses import dataclass, field

import numpy as np

from certify.errors import ProblemError
from certify.problem import Problem

Quadrant = tuple[int, int]
QUADRANTS: tuple[Quadrant, ...] = ((1, 1), (-1, 1), (-1, -1), (1, -1))

#: Every method assumes these; each adds its own.
COMMON_ASSUMPTIONS: tuple[str, ...] = (
    "orientation held at zero (ψ = θ = φ = 0) from start to set-point",
    "start at rest at the problem's start point",
    "x-y motion holding the start depth z_c (the z axis on its sliding surface)",
    "sliding-mode law of Eq. 15 with k_i = f_i/M_ii + η_i",
    "|d_j| ≤ f_j for all time",
    "set-points within the hexagon {n_i·p + a ≥ 0} reach of the start (cuts nothing "
    "certifiable)",
)
IDEAL_SLIDING = "ideal sliding: equivalent control on s = 0 (no chattering)"

#: The state components every phase describes, in order.
STATE = ("x", "y", "z", "e_x", "e_y", "G")


@dataclass(frozen=True, eq=False)
class Phase:
    """Candidate states of one part of the motion, affine in the set-point.

    Attributes
    ----------
    name : str
        E.g. ``"whole motion"``.
    M : ndarray, shape (V, 6, d)
    c : ndarray, shape (V, 6)
        The phase's states lie in conv{M_j p + c_j}, in the order of
        :data:`STATE`: position (x, y, z), horizontal force per unit mass
        (e_x, e_y) and vertical G = g − z̈ + d_z/m; d is the set-point's dimension.
    """

    name: str
    M: np.ndarray
    c: np.ndarray

    def vertices_at(self, set_points: np.ndarray) -> np.ndarray:
        """States v_j(p) for set-points (n, d): shape (n, V, 6)."""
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
    overshoot: np.ndarray = field(default_factory=lambda: np.zeros(2))
    undershoot: np.ndarray = field(default_factory=lambda: np.zeros(2))

    depth_range: tuple[float, float] | None = None

    def position_box(self, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The box [lo, hi] in (x, y, z) holding every position visited on the way to
        any set-point these rows allow (with the switching semantics' overshoot).

        ``start`` is the 3-D start; the depth stays at z_0 unless ``depth_range``
        says otherwise.
        """
        sigma = np.asarray(self.quadrant, dtype=float)
        near = start[:2] - sigma * self.undershoot
        far = start[:2] + sigma * (self.reach + self.overshoot)
        z_lo, z_hi = self.depth_range or (start[2], start[2])
        return (np.append(np.minimum(near, far), z_lo),
                np.append(np.maximum(near, far), z_hi))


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
    """(x_0, λ, η, F/m, k) of one translational axis (0, 1, 2 = x, y, z)."""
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
    """The phase whose states fill the box lower ≤ v ≤ upper (each bound affine in p).

    Components whose two bounds coincide are not branched on, so a box with n
    proper intervals has 2^n vertices.
    """
    n = len(lower)
    choices = [[lower[k]] if _same(lower[k], upper[k]) else [lower[k], upper[k]]
               for k in range(n)]
    corners = list(itertools.product(*choices))
    M = np.array([[bound.row for bound in corner] for corner in corners])
    c = np.array([[bound.const for bound in corner] for corner in corners])
    return Phase(name, M, c)


def _same(a: Affine, b: Affine) -> bool:
    return a.const == b.const and bool(np.array_equal(a.row, b.row))


def xy_state_box(problem: Problem, name: str, position: list[tuple[Affine, Affine]],
                 force: list[tuple[Affine, Affine]]) -> Phase:
    """A box phase of x-y motion: (x, y) and (e_x, e_y) in intervals; the depth
    z_c and G = g here, spread by :func:`with_vertical` when the z axis moves."""
    depth = Affine(np.zeros(2), problem.motion.depth)
    g = Affine(np.zeros(2), problem.robot.gravity)
    lower = [position[0][0], position[1][0], depth, force[0][0], force[1][0], g]
    upper = [position[0][1], position[1][1], depth, force[0][1], force[1][1], g]
    return box_phase(name, lower, upper)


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
    if problem.switching.kind != "ideal":
        raise ProblemError(
            f"{problem.path}: certify.method 'paper' assumes ideal sliding (the seed's "
            f"Section III.B); use 'tight' or 'phase' with switching = "
            f"{problem.switching.kind!r}")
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
    phase = xy_state_box(problem, "whole motion", list(zip(lower, upper, strict=True)),
                         list(zip(e_lower, e_upper, strict=True)))
    return QuadrantBounds(quadrant, (with_vertical(problem, phase),),
                          *reach_rows(problem, quadrant))


@dataclass(frozen=True)
class Band:
    """How far one axis strays from ideal sliding under the switching semantics.

    With D = σ(x_d − x_0), r = σ(x_d − x) the distance left and σ the direction of
    motion, every method's ideal-sliding facts widen to

    - positions: σ(x − x_0) ∈ [−undershoot, D + overshoot];
    - speed: σẋ ≤ λ D + speed;
    - force per unit mass: σe ∈ [−λ²D − F/m − e_low, k + e_high];
    - once every axis is near its surface (the late window): σe = −λ² r + β with
      β ∈ [beta_low, beta_high], and r = ρ D e^{−λt} + ε with ε ∈ [eps_low, eps_high];
    - the surface (or the layer) is reached at a rate of at least ``rate``.

    Derivations, per semantics (f = F/m, k = f + η):

    *ideal*: all zero, β ∈ [−f, f], rate η.

    *boundary layer* φ: outside the layer (s < −φ) σṡ = k + σd/m ≥ η; inside,
    ṡ = −(k/φ)s + d/m keeps s ∈ [−φ, s̄], s̄ = φ f/k.  Then ṙ = −λ r − s gives
    −s̄/λ ≤ r ≤ D, and e = −λ² r − (λ + k/φ)s, so σe ∈ [−λ²D − λs̄ − f,
    k + λ(φ + s̄)], β ∈ [−λs̄ − f, λφ + k], ε ∈ [−s̄/λ, s̄/λ + φ²/k] (the
    transient in the layer decays at rate k/φ).

    *sampled* T: over one sample, λ|ẋ(t) − ẋ(t_k)| ≤ ε_T = λT(λV + k + f) with
    V ≥ |ẋ|, so σṡ ≥ η − ε_T before the first crossing of s = 0 and afterwards
    |s| ≤ s_T = (k + f + ε_T) T.  Solving with V = λD̄ + s_T,
    s_T = [(k + f)T(1 + λT) + λ³T²D̄] / (1 − λ²T²).  Then |r| overshoots by at most
    s_T/λ either way, e = −λẋ(t_k) − k sgn s(t_k) gives
    σe ∈ [−λ²D − 2λs_T − k, k + 2λs_T], β ∈ ±(λs_T + k + λ²VT) and
    ε ∈ [−s_T/λ − 2 s_T T̄, 2 s_T/λ].
    """

    overshoot: float = 0.0
    undershoot: float = 0.0
    speed: float = 0.0
    e_low: float = 0.0
    e_high: float = 0.0
    beta_low: float = 0.0
    beta_high: float = 0.0
    eps_low: float = 0.0
    eps_high: float = 0.0
    rate: float = 0.0


def axis_band(problem: Problem, axis: int, reach: float, t_bar: float | None = None) -> Band:
    """The :class:`Band` of one horizontal axis for the problem's switching semantics.

    ``reach`` bounds D on this axis; ``t_bar`` (the late window's start) is only
    needed for the sampled semantics' ε.
    """
    _, lam, eta, f, k = _axis_terms(problem, axis)
    sw = problem.switching
    if sw.kind == "ideal":
        return Band(beta_low=-f, beta_high=f, rate=eta)
    if sw.kind == "boundary_layer":
        phi = float(sw.layer_width)  # type: ignore[arg-type]
        s_bar = phi * f / k
        return Band(overshoot=s_bar / lam, speed=s_bar, e_low=lam * s_bar,
                    e_high=lam * (phi + s_bar), beta_low=-lam * s_bar - f,
                    beta_high=lam * phi + k, eps_low=-s_bar / lam,
                    eps_high=s_bar / lam + phi**2 / k, rate=eta)
    T = float(sw.sample_time)  # type: ignore[arg-type]
    if not lam * T < 1:
        raise ProblemError(f"{problem.path}: certify.sample_time must be < 1/lambda = "
                           f"{1 / lam:g} s for a sound bound, got {T:g}")
    s_T = ((k + f) * T * (1 + lam * T) + lam**3 * T**2 * reach) / (1 - lam**2 * T**2)
    V = lam * reach + s_T
    eps_rate = lam * T * (lam * V + k + f)
    if not eta > eps_rate:
        raise ProblemError(
            f"{problem.path}: certify.sample_time must be short enough that eta exceeds the "
            f"sampling error {eps_rate:.3g} on axis {'xy'[axis]} (got T = {T:g} s)")
    tb = 0.0 if t_bar is None else t_bar
    beta = lam * s_T + k + lam**2 * V * T
    return Band(overshoot=s_T / lam, undershoot=s_T / lam, speed=2 * s_T,
                e_low=2 * lam * s_T + eta, e_high=2 * lam * s_T, beta_low=-beta,
                beta_high=beta, eps_low=-s_T / lam - 2 * s_T * tb, eps_high=2 * s_T / lam,
                rate=eta - eps_rate)


def _bands(problem: Problem, quadrant: Quadrant) -> tuple[np.ndarray, list[Band], float]:
    """(reach, per-axis bands, T̄): T̄ = max_j λ_j D̄_j / rate_j bounds every axis's
    time to reach its surface (or layer)."""
    reach = hexagon_reach(problem, quadrant)
    first = [axis_band(problem, j, float(reach[j])) for j in range(2)]
    lam = np.array([problem.controller.surface_slope[j] for j in range(2)])
    t_bar = float(np.max(lam * reach / np.array([b.rate for b in first])))
    bands = [axis_band(problem, j, float(reach[j]), t_bar) for j in range(2)]
    return reach, bands, t_bar


def _oriented(sigma: float, lo: Affine, hi: Affine) -> tuple[Affine, Affine]:
    """Map an interval of σ·v back to an interval of v."""
    a = Affine(sigma * lo.row, sigma * lo.const)
    b = Affine(sigma * hi.row, sigma * hi.const)
    return (a, b) if sigma > 0 else (b, a)


def _distance(problem: Problem, quadrant: Quadrant, axis: int) -> Affine:
    """D_j = σ_j (x_{d,j} − x_{0,j}) as an affine function of the set-point."""
    sigma = quadrant[axis]
    return Affine(_unit(axis, sigma), -sigma * problem.motion.start[axis])


def vertical_at_rest(problem: Problem) -> tuple[tuple[float, float], tuple[float, float]]:
    """((z_lo, z_hi), (G_lo, G_hi)) while an x-y motion holds the depth.

    The z axis starts on its surface (s_z(0) = 0).  In ideal sliding it stays
    there, z = z_c and z̈ = 0, so the cables carry G = g + d_z/m ∈ g ± F_z/m (the
    paper takes d_z = 0, i.e. G = g).  Under other semantics the z axis
    chatters about z_c within its :class:`Band`, and σ e_z may reach either end
    of the band's force interval, so G ∈ g ± (k_z + e_high).
    """
    z_c, g = problem.motion.depth, problem.robot.gravity
    _, _, _, f, k = _axis_terms(problem, 2)
    if problem.switching.kind == "ideal":
        return (z_c, z_c), (g - f, g + f)
    band = axis_band(problem, 2, 0.0)
    wobble = max(band.overshoot, band.undershoot)
    spread = max(k + band.e_high, f + band.e_low)
    return (z_c - wobble, z_c + wobble), (g - spread, g + spread)


def with_vertical(problem: Problem, phase: Phase) -> Phase:
    """``phase`` with its (z, G) replaced by every corner of :func:`vertical_at_rest`.

    N is bilinear in ((z, G), (x, y, e)), so the product of the two sets is
    covered by the products of their vertices.
    """
    (z_lo, z_hi), (G_lo, G_hi) = vertical_at_rest(problem)
    corners = sorted({(z, G) for z in (z_lo, z_hi) for G in (G_lo, G_hi)})
    if len(corners) == 1:
        c = phase.c.copy()
        c[:, 2], c[:, 5] = corners[0]
        return Phase(phase.name, phase.M, c)
    M = np.concatenate([phase.M] * len(corners))
    c = np.concatenate([phase.c] * len(corners)).copy()
    V = len(phase.c)
    for n, (z, G) in enumerate(corners):
        c[n * V:(n + 1) * V, 2] = z
        c[n * V:(n + 1) * V, 5] = G
    return Phase(phase.name, M, c)


def _bounded(problem: Problem, quadrant: Quadrant, phases: tuple[Phase, ...],
             reach: np.ndarray, bands: list[Band]) -> QuadrantBounds:
    A, b, _ = reach_rows(problem, quadrant)
    depth = vertical_at_rest(problem)[0]
    return QuadrantBounds(quadrant, tuple(with_vertical(problem, ph) for ph in phases), A, b,
                          reach, overshoot=np.array([bd.overshoot for bd in bands]),
                          undershoot=np.array([bd.undershoot for bd in bands]),
                          depth_range=depth)


def tight_bounds(problem: Problem, quadrant: Quadrant) -> QuadrantBounds:
    """Bounds on what the cables carry, e = −λẋ − k sgn(s) (reaching) or
    −λẋ − d/m (ideal sliding): σe ∈ [−λ²D − F/m, k], widened by the switching
    semantics' :class:`Band`; positions σ(x − x_0) ∈ [−undershoot, D + overshoot]."""
    reach, bands, _ = _bands(problem, quadrant)
    lower, upper = [], []
    e_lower, e_upper = [], []
    for j, sigma in enumerate(quadrant):
        _, lam, _, f, k = _axis_terms(problem, j)
        band = bands[j]
        D = _distance(problem, quadrant, j)
        x0 = problem.motion.start[j]
        u_lo = Affine(np.zeros(2), -band.undershoot)
        u_hi = Affine(D.row, D.const + band.overshoot)
        lo, hi = _oriented(sigma, u_lo, u_hi)
        lower.append(Affine(lo.row, lo.const + x0))
        upper.append(Affine(hi.row, hi.const + x0))
        se_lo = Affine(-lam**2 * D.row, -lam**2 * D.const - f - band.e_low)
        se_hi = Affine(np.zeros(2), k + band.e_high)
        lo, hi = _oriented(sigma, se_lo, se_hi)
        e_lower.append(lo)
        e_upper.append(hi)
    phase = xy_state_box(problem, "whole motion", list(zip(lower, upper, strict=True)),
                         list(zip(e_lower, e_upper, strict=True)))
    return _bounded(problem, quadrant, (phase,), reach, bands)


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


def _points_phase(name: str, M: list[np.ndarray], c: list[np.ndarray]) -> Phase:
    return Phase(name, np.array(M), np.array(c))


def phase_bounds(problem: Problem, quadrant: Quadrant) -> QuadrantBounds:
    """Reaching and sliding bounded apart, each soundly.

    Per axis j, let D_j = σ_j (x_{d,j} − x_{0,j}) ≤ D̄_j (the hexagon reach,
    added as a row), u_j = σ_j (x_j − x_{0,j}) the progress and r_j = D_j − u_j
    the distance left.  While reaching σṡ ≥ rate (η in ideal sliding) from
    s_0 = −λ D_j, so every axis is on its surface (or in its layer) by
    T̄ = max_j λ_j D̄_j / rate_j, and throughout σẋ ≤ λ_j D_j (+ the band's speed).

    *Early* (t ≤ T̄): u_j ∈ [−undershoot, (λ_j D_j + speed) T̄] and σ e_j in
    the interval of :func:`tight_bounds`.

    *Late* (t ≥ T̄, every axis near its surface): σ e_j = −λ_j² r_j + β_j and
    r_j(t) = ρ_j D_j e^{−λ_j t} + ε_j with ρ_j ∈ [1 − λ_j T̄, e^{λ_j T̄}] (the
    reaching phase moved the axis at most λ_j T̄ D_j, at a time ≤ T̄), β and ε
    from the :class:`Band` (ideal sliding: β = −σ d/m, ε = 0).  With one λ on
    both axes the fractions φ_j = ρ_j e^{−λt} share the factor e^{−λt} and lie
    in the wedge {φ ∈ [0, 1]² : φ_y ≤ κ φ_x, φ_x ≤ κ φ_y}, κ = ρ_hi/ρ_lo, with
    vertices (0, 0), (1, 1/κ), (1/κ, 1), (1, 1); with different λ's, in
    [0, 1]².  The late states are the vertices of that set times the corners
    of the β and ε boxes, all affine in the set-point: the position term is
    evaluated along the path from start to set-point, not at the corners of
    the box of positions.
    """
    sigma = np.asarray(quadrant, dtype=float)
    reach, bands, t_bar = _bands(problem, quadrant)
    terms = [_axis_terms(problem, j) for j in range(2)]
    lam = np.array([t[1] for t in terms])
    f = np.array([t[3] for t in terms])
    k = np.array([t[4] for t in terms])
    dist = [_distance(problem, quadrant, j) for j in range(2)]

    lower, upper = [], []
    e_lower, e_upper = [], []
    for j in range(2):
        band, D, x0 = bands[j], dist[j], problem.motion.start[j]
        u_lo = Affine(np.zeros(2), -band.undershoot)
        u_hi = Affine(lam[j] * t_bar * D.row,
                      lam[j] * t_bar * D.const + band.speed * t_bar)
        lo, hi = _oriented(sigma[j], u_lo, u_hi)
        lower.append(Affine(lo.row, lo.const + x0))
        upper.append(Affine(hi.row, hi.const + x0))
        se_lo = Affine(-lam[j] ** 2 * D.row, -lam[j] ** 2 * D.const - f[j] - band.e_low)
        se_hi = Affine(np.zeros(2), k[j] + band.e_high)
        lo, hi = _oriented(sigma[j], se_lo, se_hi)
        e_lower.append(lo)
        e_upper.append(hi)
    early = xy_state_box(problem, "early: t <= T", list(zip(lower, upper, strict=True)),
                         list(zip(e_lower, e_upper, strict=True)))

    rho_lo = 1.0 - lam * t_bar
    if np.isclose(lam[0], lam[1], rtol=1e-12) and np.all(rho_lo > 0):
        kappa = float(np.max(np.exp(lam * t_bar) / rho_lo))
        fractions = [(0.0, 0.0), (1.0, 1.0 / kappa), (1.0 / kappa, 1.0), (1.0, 1.0)]
    else:
        fractions = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
    offsets = [sorted({bd.eps_low, bd.eps_high}) for bd in bands]
    betas = [sorted({bd.beta_low, bd.beta_high}) for bd in bands]
    M, c = [], []
    for phi in fractions:
        for eps in itertools.product(*offsets):
            for beta in itertools.product(*betas):
                Mv = np.zeros((6, 2))
                cv = np.zeros(6)
                cv[2], cv[5] = problem.motion.depth, problem.robot.gravity
                for j in range(2):
                    D = dist[j]
                    # r_j = φ_j D_j + ε_j;  x_j = x_{d,j} − σ_j r_j;  e_j = σ_j(−λ² r_j + β_j)
                    r_row, r_const = phi[j] * D.row, phi[j] * D.const + eps[j]
                    Mv[j] = _unit(j) - sigma[j] * r_row
                    cv[j] = -sigma[j] * r_const
                    Mv[3 + j] = -sigma[j] * lam[j] ** 2 * r_row
                    cv[3 + j] = sigma[j] * (-lam[j] ** 2 * r_const + beta[j])
                M.append(Mv)
                c.append(cv)
    late = _points_phase("late: t >= T, every axis near its surface", M, c)
    return _bounded(problem, quadrant, (early, late), reach, bands)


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
        COMMON_ASSUMPTIONS,
        tight_bounds,
    ),
    "phase": BoundMethod(
        "phase",
        "bounds reaching (near the start) and sliding (acceleration tied to the distance "
        "left, axes progressing together) separately, the worse kept per cable",
        COMMON_ASSUMPTIONS,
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
