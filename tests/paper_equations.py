"""The seed paper's printed equations, the oracle of the ``paper`` method.

Eqs. 36–41 of the seed (ACC 2004), in their final printed forms (misprint 3
corrected, see tests/test_paper.py): the first-quadrant region of set-points
the paper certifies, for a start (x0, y0) at depth z_c.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from certify.problem import Problem

S3 = np.sqrt(3.0)


def printed_rows(m, a, g, z, lam, eta, Fx, Fy, x0, y0) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. 36-41, final forms, as rows A (xd, yd) <= b, plus x_d >= x0, y_d >= y0."""
    L = lam**2
    slopes_offsets = [
        (-S3 * z * L / g, S3 * (z * L + g) / g * x0 - z * eta / g + a
         - z / (m * g) * (S3 * Fx + 3 * Fy)),                                           # (36)
        (0.0, -3 * z / (m * g) * Fy - z * eta / g + a / 2),                              # (37)
        (0.0, (z * L + g) / (z * L) * y0 + g * a / (2 * z * L) - Fy / (m * L)),           # (38)
        (-S3, S3 * (z * L + g) / (z * L) * x0 + (z * L + g) / (z * L) * y0 + a * g / (z * L)
         - (S3 * Fx + Fy) / (m * L)),                                                    # (39)
        (-S3, -(S3 + 1) / g * z * eta - 3 * z / (m * g) * (S3 * Fx + Fy) + a),           # (40)
        (-S3 * g / (z * L), (z * L + g) / (z * L) * y0 - S3 * eta / L
         - (3 * S3 * Fx + Fy) / (m * L) + a * g / (z * L)),                              # (41)
    ]
    A = [[-alpha, 1.0] for alpha, _ in slopes_offsets] + [[-1.0, 0.0], [0.0, -1.0]]
    b = [beta for _, beta in slopes_offsets] + [-x0, -y0]
    return np.array(A), np.array(b)


def printed_quadrant(m, a, g, z, lam, eta, Fx, Fy) -> Any:
    """The first-quadrant region of Eqs. 36-41 (start at the origin) as a shapely
    polygon: a square clipped by each printed half-plane."""
    import shapely
    from shapely.geometry import Polygon as ShapelyPolygon

    A, b = printed_rows(m, a, g, z, lam, eta, Fx, Fy, 0.0, 0.0)
    shape = shapely.box(-2, -2, 2, 2)
    for a_, b_ in zip(A, b, strict=True):
        u = a_ / np.linalg.norm(a_)
        off = b_ / np.linalg.norm(a_)
        if off > 4:
            continue                      # beyond the square: cuts nothing
        t = np.array([-u[1], u[0]])
        foot = u * off
        shape = shape.intersection(ShapelyPolygon(
            [foot + 50 * t, foot + 50 * t - 50 * u, foot - 50 * t - 50 * u, foot - 50 * t]))
    return shape


def printed_rhs(p: Problem, xd: np.ndarray) -> tuple[np.ndarray, ...]:
    """Right-hand sides of Eqs. 36-41, "y_d ≤ rhs(x_d)", as printed."""
    m, g, a = p.robot.mass, p.robot.gravity, p.robot.base_half_edge
    lam, eta = p.controller.surface_slope[0], p.controller.reaching_rate[0]
    x0, y0, zc = p.motion.start
    Fx, Fy, _ = p.disturbance.force
    L = zc * lam**2
    return (
        -S3 * zc * lam**2 / g * xd + S3 * (L + g) / g * x0 - zc * eta / g + a
        - zc / (m * g) * (S3 * Fx + 3 * Fy),                                         # (36)
        np.full_like(xd, -3 * zc / (m * g) * Fy - zc * eta / g + a / 2),           # (37)
        np.full_like(xd, (L + g) / L * y0 + g * a / (2 * L) - Fy / (m * lam**2)),  # (38)
        -S3 * xd + S3 * (L + g) / L * x0 + (L + g) / L * y0 + a * g / L
        - (S3 * Fx + Fy) / (m * lam**2),                                             # (39)
        -S3 * xd - (S3 + 1) / g * zc * eta - 3 * zc / (m * g) * (S3 * Fx + Fy) + a,  # (40)
        -S3 * g / L * xd + (L + g) / L * y0 - S3 * eta / lam**2
        - (3 * S3 * Fx + Fy) / (m * lam**2) + a * g / L,                             # (41)
    )


def printed_scale(p: Problem) -> np.ndarray:
    """The positive factor dividing min(u_xy,i) ≥ 0 into "y_d ≤ rhs" in each equation."""
    g = p.robot.gravity
    L = p.motion.depth * p.controller.surface_slope[0] ** 2
    return np.array([g, 2 * g, 2 * L, L, g, L])


def printed_area(eta: float, force: float, m: float | None = None) -> float:
    """Table I's certified area with η, F_x = F_y = ``force`` and mass m (default Table
    I's): four times the first quadrant of Eqs. 36-41 (the seed robot is symmetric)."""
    from factories import BASE_HALF_EDGE, GRAVITY, LAMBDA, MASS, START_DEPTH

    return 4 * printed_quadrant(MASS if m is None else m, BASE_HALF_EDGE, GRAVITY, START_DEPTH,
                                LAMBDA, eta, force, force).area
