"""Geometry and statics of the six-cable suspended robot of the seed paper.

Frame (``shared/reference/robot-model.md``): origin at the centroid of the base
triangle, base plane z = 0, **z pointing down**, so gravity is +g along z and
the end-effector hangs at z > 0.

Base points (edge 2a): A1 = (a/√3, −a, 0), A2 = (a/√3, a, 0), A3 = (−2a/√3, 0, 0).
Platform points (edge 2b, body frame): B1 = (2b/√3, 0, 0), B2 = (−b/√3, b, 0),
B3 = (−b/√3, −b, 0).  Cables: 1: A1–B3, 2: A1–B1, 3: A2–B1, 4: A2–B2, 5: A3–B2,
6: A3–B3.  Cable i pulls the end-effector toward its base point with t_i ≥ 0.

Two ways to get the tensions are provided and tested against each other: the
direct 6×6 statics at any pose (:func:`tensions_numeric`) and the closed form
at zero orientation (:func:`tensions_closed_form`)

.. math::

    t_i = \\frac{m\\, q_i}{6 a z} N_i, \\qquad
    N_i = z\\, n_i \\cdot e + (n_i \\cdot (x, y) + a)\\, G,

with e = (ẍ − d_x/m, ÿ − d_y/m) and G = g − z̈ + d_z/m.  For x-y motion N_i is
the paper's u_xy,i (Eq. 35) and m q_i/(6 a z_c) its c_xy,i; for pure z motion
every N_i equals a G (Eq. 31).
"""

from __future__ import annotations

import numpy as np

from certify.problem import Robot

SQRT3 = float(np.sqrt(3.0))

#: (base point, platform point) of each cable, zero-based: cable 1 is A1–B3.
CABLES: tuple[tuple[int, int], ...] = ((0, 2), (0, 0), (1, 0), (1, 1), (2, 1), (2, 2))

#: n_i of the tension numerators N_i (reference page); the hexagon {v : n_i·v ≥ −a}.
NORMALS = np.array([[SQRT3, -1.0], [0.0, -2.0], [0.0, 2.0],
                    [SQRT3, 1.0], [-SQRT3, -1.0], [-SQRT3, 1.0]])


def base_points(a: float) -> np.ndarray:
    """A1, A2, A3 as rows (m)."""
    return np.array([[a / SQRT3, -a, 0.0], [a / SQRT3, a, 0.0], [-2 * a / SQRT3, 0.0, 0.0]])


def platform_points(b: float) -> np.ndarray:
    """B1, B2, B3 as rows, in the body frame (m)."""
    return np.array([[2 * b / SQRT3, 0.0, 0.0], [-b / SQRT3, b, 0.0], [-b / SQRT3, -b, 0.0]])


def rotation(psi: float, theta: float, phi: float) -> np.ndarray:
    """ᴺR_B of Eq. 1: the space-three sequence ψ about n1, θ about n2, φ about n3."""
    cp, sp = np.cos(psi), np.sin(psi)
    ct, st = np.cos(theta), np.sin(theta)
    cf, sf = np.cos(phi), np.sin(phi)
    return np.array([
        [ct * cf, sp * st * cf - sf * cp, cp * st * cf + sf * sp],
        [ct * sf, sp * st * sf + cf * cp, cp * st * sf - cf * sp],
        [-st, sp * ct, cp * ct],
    ])


def cable_offsets(robot: Robot) -> np.ndarray:
    """A_i − B_i at zero orientation, one row per cable: the cable vector is this minus p."""
    A = base_points(robot.base_half_edge)
    B = platform_points(robot.platform_half_edge)
    return np.array([A[i] - B[j] for i, j in CABLES])


def cable_lengths(robot: Robot, position: np.ndarray) -> np.ndarray:
    """q_i at zero orientation, for positions of shape (..., 3); returns (..., 6)."""
    p = np.asarray(position, dtype=float)[..., None, :]
    return np.linalg.norm(cable_offsets(robot) - p, axis=-1)


def structure_matrix(robot: Robot, position: np.ndarray,
                     orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """W(p, R): column i is (u_i, r_i × u_i), u_i the unit vector along cable i toward
    its base point, r_i the platform point relative to the end-effector centre."""
    R = rotation(*orientation)
    A = base_points(robot.base_half_edge)
    r = platform_points(robot.platform_half_edge) @ R.T
    p = np.asarray(position, dtype=float)
    W = np.empty((6, 6))
    for k, (i, j) in enumerate(CABLES):
        v = A[i] - (p + r[j])
        u = v / np.linalg.norm(v)
        W[:3, k] = u
        W[3:, k] = np.cross(r[j], u)
    return W


def tensions_numeric(robot: Robot, position: np.ndarray, force: np.ndarray,
                     moment: np.ndarray | None = None,
                     orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """Solve the statics W t = w for the six tensions (N).

    Parameters
    ----------
    force : array of 3
        The force the cables must exert on the end-effector, m(ẍ − d/m) − m g e_z.
    moment : array of 3, optional
        The moment about the end-effector centre they must exert (default zero).
    """
    w = np.concatenate([np.asarray(force, float),
                        np.zeros(3) if moment is None else np.asarray(moment, float)])
    return np.linalg.solve(structure_matrix(robot, position, orientation), w)


def tension_numerators(robot: Robot, position: np.ndarray, e: np.ndarray,
                       G: np.ndarray | float) -> np.ndarray:
    """N_i = z n_i·e + (n_i·(x, y) + a) G, vectorised over leading axes.

    Parameters
    ----------
    position : array (..., 3)
    e : array (..., 2)
        Horizontal force per unit mass the cables supply: ẍ − d/m.
    G : array (...) or float
        Vertical force per unit mass the cables supply upward: g − z̈ + d_z/m.
    """
    p = np.asarray(position, dtype=float)
    e = np.asarray(e, dtype=float)
    z = p[..., 2:3]
    return z * (e @ NORMALS.T) + (p[..., :2] @ NORMALS.T + robot.base_half_edge) * np.asarray(
        G, dtype=float)[..., None]


def tensions_closed_form(robot: Robot, position: np.ndarray, e: np.ndarray,
                         G: np.ndarray | float) -> np.ndarray:
    """t_i = m q_i/(6 a z) N_i at zero orientation, vectorised; returns (..., 6) (N)."""
    p = np.asarray(position, dtype=float)
    factor = robot.mass * cable_lengths(robot, p) / (6 * robot.base_half_edge * p[..., 2:3])
    return factor * tension_numerators(robot, p, e, G)
