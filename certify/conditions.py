"""Tension conditions: the linear inequalities in the set-point that keep every
cable in tension, derived from any bound method's state description.

For any layout the exact conditions cover (:mod:`certify.robot`), at zero
orientation, t_i ≥ 0 iff

.. math::  N_i(v) = d\\, (g_i \\cdot e) + (ν_i \\cdot (x, y) + a_i)\\, G ≥ 0,
           \\qquad d = z + δ,

the seed's N_i = z n_i·e + (n_i·(x, y) + a) G being the case g_i = ν_i = n_i,
a_i = a, δ = 0 (at fixed depth z_c and G = g: the paper's u_xy,i of Eq. 35).
N_i is bilinear: linear in (x, y, e) for fixed (z, G) and in (z, G) for fixed
(x, y, e), so over a product of a (z, G) box and an (x, y, e) polytope, and in
particular over a phase's vertex set conv{M_j p + c_j}, it is smallest at a
vertex:

.. math::  \\min_v N_i = \\min_j N_i(M_j p + c_j),

and N_i ≥ 0 throughout the motion iff N_ij(p) = α_ij · p + β_ij ≥ 0 for every
cable i, phase and vertex j (:func:`vertex_numerators` checks N is affine in
p at each vertex).

For the paper's box this is the substitution "each state at its minimum or
maximum value" that yields Eqs. 36–41.

Tension limits t_min ≤ t_i ≤ t_max (``[certify]``) tighten this.  With
t_i = m (L_i/d) N_i/s and L_i/d between its extremes ρ_i^- and ρ_i^+ over the
box of positions the motion can visit (:func:`length_over_depth`), sufficient
conditions linear in p are

.. math::

    N_i ≥ τ_i^- = \\frac{s\\, t_{min}}{m ρ_i^-}, \\qquad
    N_i ≤ τ_i^+ = \\frac{s\\, t_{max}}{m ρ_i^+}

at every vertex (s = 6a for the seed).
"""

from __future__ import annotations

import itertools

import numpy as np

from certify.bounds import Phase, QuadrantBounds
from certify.polytope import normalise_rows
from certify.problem import Problem, Robot
from certify.robot import cable_offsets, tension_model


def numerator_at(problem: Problem, states: np.ndarray) -> np.ndarray:
    """N_i = d (g_i·e) + (ν_i·(x, y) + a_i) G at states (..., 6) in :data:`STATE`
    order; returns (..., 6), one value per cable."""
    v = np.asarray(states, dtype=float)
    return tension_model(problem.robot).numerators(v[..., 0:3], v[..., 3:5], v[..., 5])


def vertex_numerators(problem: Problem, phase: Phase) -> tuple[np.ndarray, np.ndarray]:
    """N_i at each vertex as an affine function of the set-point: (alpha, beta) with
    N_ij(p) = alpha[i, j] · p + beta[i, j]; shapes (6, V, d) and (6, V).

    N is bilinear in the state, so N at a vertex v_j(p) = M_j p + c_j is affine
    in p only when, at that vertex, the depth or the force e is fixed and the
    position (x, y) or G is fixed.  Every method builds its vertices so; a
    vertex that breaks this is a bug and raises.
    """
    model = tension_model(problem.robot)
    M, c = phase.M, phase.c
    Mz, cz = M[:, 2, :], c[:, 2] + model.depth_offset      # d = z + δ
    Me, ce = M[:, 3:5, :], c[:, 3:5]
    Mxy, cxy = M[:, 0:2, :], c[:, 0:2]
    MG, cG = M[:, 5, :], c[:, 5]
    gMe = np.einsum("ik,vkd->ivd", model.force_gain, Me)     # g_i · (e's rows)
    gce = ce @ model.force_gain.T                            # (V, 6)
    nMxy = np.einsum("ik,vkd->ivd", model.position_gain, Mxy)
    ncxy = cxy @ model.position_gain.T + model.offset
    cross = (np.abs(Mz).sum(axis=1)[None, :] * np.abs(gMe).sum(axis=2)
             + np.abs(MG).sum(axis=1)[None, :] * np.abs(nMxy).sum(axis=2))
    if np.any(cross > 1e-12 * max(1.0, float(np.abs(model.force_gain).max()))):
        raise ValueError(f"phase {phase.name!r}: N is not affine in the set-point at a vertex")
    alpha = (cz[None, :, None] * gMe + gce.T[:, :, None] * Mz[None]
             + cG[None, :, None] * nMxy + ncxy.T[:, :, None] * MG[None])
    beta = cz[None, :] * gce.T + ncxy.T * cG[None, :]
    return alpha, beta


def numerator_lower_bound(problem: Problem, bounds: QuadrantBounds,
                          set_points: np.ndarray) -> np.ndarray:
    """min over the method's states of N_i, per set-point and cable: shape (n, 6)."""
    worst = None
    for phase in bounds.phases:
        values = numerator_at(problem, phase.vertices_at(set_points)).min(axis=1)
        worst = values if worst is None else np.minimum(worst, values)
    assert worst is not None
    return worst


def length_over_depth(robot: Robot, lo: np.ndarray,
                      hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest L_i/d of each cable over the box [lo, hi] in (x, y, z).

    The base points share one height and the platform points another, so
    L_i = sqrt(h_i² + d²) with d = z + δ the depth of the platform's plane below
    the base's and h_i the horizontal distance from A_i − B_i to (x, y); L_i/d =
    sqrt(1 + (h_i/d)²) grows with h_i and falls with d: its extremes pair the
    nearest (farthest) point of the x-y box with the deepest (shallowest) z.
    An unbounded depth gives a smallest ratio of 1.  ``lo`` and ``hi`` may be
    stacks of boxes (..., 3); the ratios are then (..., 6).
    """
    delta = tension_model(robot).depth_offset
    offsets = cable_offsets(robot)[:, :2]
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    near = np.clip(offsets, lo[..., None, :2], hi[..., None, :2])
    h_min = np.linalg.norm(offsets - near, axis=-1)
    # the four corners of each x-y box, (..., 4, 2)
    corners = np.stack([np.stack([lo[..., 0] if i == 0 else hi[..., 0],
                                  lo[..., 1] if j == 0 else hi[..., 1]], axis=-1)
                        for i, j in itertools.product((0, 1), (0, 1))], axis=-2)
    h_max = np.max(np.linalg.norm(offsets[:, None, :] - corners[..., None, :, :], axis=-1),
                   axis=-1)
    with np.errstate(divide="ignore"):
        low = np.sqrt(1.0 + (h_min / (hi[..., 2:3] + delta)) ** 2)
        high = np.sqrt(1.0 + (h_max / (lo[..., 2:3] + delta)) ** 2)
    return low, high


def numerator_limits(problem: Problem, bounds: QuadrantBounds) -> tuple[np.ndarray, np.ndarray]:
    """(τ^-, τ^+) per cable: the bounds N_i must respect for the tension limits.

    t_i = m (L_i/d) N_i/s, so N_i ≥ s t_min/(m min L_i/d) and
    N_i ≤ s t_max/(m max L_i/d) suffice over the box of visited positions.
    """
    limits = problem.tension_limits
    robot = problem.robot
    ratio_lo, ratio_hi = length_over_depth(robot, *bounds.position_box())
    per_newton = tension_model(robot).scale / robot.mass
    lower = per_newton * limits.minimum / ratio_lo
    upper = (np.full(6, np.inf) if limits.maximum is None
             else per_newton * limits.maximum / ratio_hi)
    return lower, upper


def tension_rows(problem: Problem, bounds: QuadrantBounds) -> tuple[np.ndarray, np.ndarray]:
    """All rows A p ≤ b of the tension conditions of one quadrant (unpruned).

    Row order: phase, then cable, then vertex; the rows of a maximum tension,
    when one is set, follow in the same order.
    """
    tau_lo, tau_hi = numerator_limits(problem, bounds)
    pairs = [vertex_numerators(problem, phase) for phase in bounds.phases]
    d = pairs[0][0].shape[2]
    A_parts = [-alpha.reshape(-1, d) for alpha, _ in pairs]
    b_parts = [(beta - tau_lo[:, None]).reshape(-1) for _, beta in pairs]
    if problem.tension_limits.maximum is not None:
        A_parts += [alpha.reshape(-1, d) for alpha, _ in pairs]
        b_parts += [(tau_hi[:, None] - beta).reshape(-1) for _, beta in pairs]
    return np.vstack(A_parts), np.concatenate(b_parts)


def raw_condition_rows(problem: Problem,
                       bounds: QuadrantBounds) -> tuple[np.ndarray, np.ndarray]:
    """The method's own rows and the tension rows, as computed (not normalised).

    Extreme inputs may overflow to ±inf or nan here; no warning is raised,
    because :func:`~certify.polytope.normalise_rows` refuses every non-finite
    row (the answer is then inconclusive).
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        A_t, b_t = tension_rows(problem, bounds)
    return np.vstack([bounds.A_extra, A_t]), np.concatenate([bounds.b_extra, b_t])


def condition_rows(problem: Problem, bounds: QuadrantBounds) -> tuple[np.ndarray, np.ndarray]:
    """The rows a set-point of the orthant must satisfy, beyond the orthant itself:
    the method's own rows and the tension rows, each scaled to unit norm so that
    a row's excess is a distance (m), unpruned."""
    return normalise_rows(*raw_condition_rows(problem, bounds))


def orthant_rows(start: np.ndarray, orthant: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """σ_j (x_{d,j} − x_{0,j}) ≥ 0 as rows A p ≤ b (unit norm)."""
    A = -np.diag(np.asarray(orthant, dtype=float))
    return A, A @ np.asarray(start, dtype=float)
