"""Tension conditions: the linear inequalities in the set-point that keep every
cable in tension, derived from any bound method's state description.

At zero orientation and fixed depth z_c (x-y motion, G = g),

.. math::  t_i ≥ 0 \\iff N_i(v) = z_c\\, n_i \\cdot e + g\\,(n_i \\cdot (x, y) + a) ≥ 0,

linear in the state v = (x, y, e_x, e_y): N_i(v) = w_i · v + a g with
w_i = (g n_i, z_c n_i) (reference page; the paper's u_xy,i of Eq. 35).  A
linear function is smallest over a polytope at one of its vertices, so with a
phase's states in conv{M_j p + c_j}

.. math::  \\min_v N_i = \\min_j\\; w_i \\cdot (M_j p + c_j) + a g,

and N_i ≥ 0 throughout the motion iff, for every cable i, phase and vertex j,

.. math::  -(w_i M_j)\\, p ≤ w_i \\cdot c_j + a g.

For the paper's box this is the substitution "each state at its minimum or
maximum value" that yields Eqs. 36–41.
"""

from __future__ import annotations

import numpy as np

from certify.bounds import QuadrantBounds
from certify.problem import Problem
from certify.robot import NORMALS


def numerator_weights(problem: Problem) -> tuple[np.ndarray, float]:
    """(w, a g): N_i(v) = w_i · v + a g for v = (x, y, e_x, e_y); w has shape (6, 4)."""
    g = problem.robot.gravity
    z = problem.motion.depth
    w = np.hstack([g * NORMALS, z * NORMALS])
    return w, problem.robot.base_half_edge * g


def numerator_lower_bound(problem: Problem, bounds: QuadrantBounds,
                          set_points: np.ndarray) -> np.ndarray:
    """min over the method's states of N_i, per set-point and cable: shape (n, 6)."""
    w, const = numerator_weights(problem)
    worst = None
    for phase in bounds.phases:
        values = np.einsum("nvk,ik->niv", phase.vertices_at(set_points), w).min(axis=2)
        worst = values if worst is None else np.minimum(worst, values)
    assert worst is not None
    return worst + const


def tension_rows(problem: Problem, bounds: QuadrantBounds) -> tuple[np.ndarray, np.ndarray]:
    """All rows A p ≤ b of the tension conditions of one quadrant (unpruned).

    Row order: phase, then cable, then vertex.
    """
    w, const = numerator_weights(problem)
    A_parts, b_parts = [], []
    for phase in bounds.phases:
        A_parts.append(-np.einsum("ik,vkd->ivd", w, phase.M).reshape(-1, 2))
        b_parts.append((np.einsum("ik,vk->iv", w, phase.c) + const).reshape(-1))
    return np.vstack(A_parts), np.concatenate(b_parts)


def quadrant_rows(problem: Problem, quadrant: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """σ_j (x_{d,j} − x_{0,j}) ≥ 0 as rows A p ≤ b."""
    p0 = problem.motion.start_set_point
    A = -np.diag(np.asarray(quadrant, dtype=float))
    return A, A @ p0
