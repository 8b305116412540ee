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

Tension limits t_min ≤ t_i ≤ t_max (``[certify]``) tighten this.  With
t_i = m q_i/(6 a z_c) N_i and q_i between its extremes q_i^- and q_i^+ over the
box of positions the motion can visit (:meth:`QuadrantBounds.position_box`;
q_i is convex in p, so its maximum is at a corner and its minimum at the
nearest point of the box), sufficient conditions linear in p are

.. math::

    N_i ≥ τ_i^- = \\frac{6 a z_c\\, t_{min}}{m q_i^-}, \\qquad
    N_i ≤ τ_i^+ = \\frac{6 a z_c\\, t_{max}}{m q_i^+}

at every vertex.
"""

from __future__ import annotations

import numpy as np

from certify.bounds import QuadrantBounds
from certify.problem import Problem, Robot
from certify.robot import NORMALS, cable_offsets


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


def cable_length_range(robot: Robot, depth: float, lo: np.ndarray,
                       hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest length of each cable over the x-y box [lo, hi] at ``depth``."""
    offsets = cable_offsets(robot)
    near = np.clip(offsets[:, :2], lo, hi)
    dz2 = (offsets[:, 2] - depth) ** 2
    q_min = np.sqrt(np.sum((offsets[:, :2] - near) ** 2, axis=1) + dz2)
    corners = np.array([[lo[0], lo[1]], [lo[0], hi[1]], [hi[0], lo[1]], [hi[0], hi[1]]])
    d2 = np.sum((offsets[:, None, :2] - corners[None]) ** 2, axis=2)
    q_max = np.sqrt(np.max(d2, axis=1) + dz2)
    return q_min, q_max


def numerator_limits(problem: Problem, bounds: QuadrantBounds) -> tuple[np.ndarray, np.ndarray]:
    """(τ^-, τ^+) per cable: the bounds N_i must respect for the tension limits."""
    limits = problem.tension_limits
    robot = problem.robot
    depth = problem.motion.depth
    q_min, q_max = cable_length_range(robot, depth,
                                      *bounds.position_box(problem.motion.start_set_point))
    per_newton = 6 * robot.base_half_edge * depth / robot.mass
    lower = per_newton * limits.minimum / q_min
    upper = (np.full(6, np.inf) if limits.maximum is None
             else per_newton * limits.maximum / q_max)
    return lower, upper


def tension_rows(problem: Problem, bounds: QuadrantBounds) -> tuple[np.ndarray, np.ndarray]:
    """All rows A p ≤ b of the tension conditions of one quadrant (unpruned).

    Row order: phase, then cable, then vertex; the rows of a maximum tension,
    when one is set, follow in the same order.
    """
    w, const = numerator_weights(problem)
    tau_lo, tau_hi = numerator_limits(problem, bounds)
    A_parts, b_parts = [], []
    for phase in bounds.phases:
        wM = np.einsum("ik,vkd->ivd", w, phase.M)
        wc = np.einsum("ik,vk->iv", w, phase.c) + const
        A_parts.append(-wM.reshape(-1, 2))
        b_parts.append((wc - tau_lo[:, None]).reshape(-1))
    if problem.tension_limits.maximum is not None:
        for phase in bounds.phases:
            wM = np.einsum("ik,vkd->ivd", w, phase.M)
            wc = np.einsum("ik,vk->iv", w, phase.c) + const
            A_parts.append(wM.reshape(-1, 2))
            b_parts.append((tau_hi[:, None] - wc).reshape(-1))
    return np.vstack(A_parts), np.concatenate(b_parts)


def quadrant_rows(problem: Problem, quadrant: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """σ_j (x_{d,j} − x_{0,j}) ≥ 0 as rows A p ≤ b."""
    p0 = problem.motion.start_set_point
    A = -np.diag(np.asarray(quadrant, dtype=float))
    return A, A @ p0
