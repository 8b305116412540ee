"""Where the six cables attach: the seed's layout, generated from two half-edges.

Frame (``shared/reference/robot-model.md``): origin at the centroid of the base
triangle, base plane z = 0, **z pointing down**.  The seed's base triangle has
edge 2a, its platform triangle edge 2b (body frame, origin at its centroid):

    A1 = (a/√3, −a, 0),  A2 = (a/√3, a, 0),  A3 = (−2a/√3, 0, 0),
    B1 = (2b/√3, 0, 0),  B2 = (−b/√3, b, 0), B3 = (−b/√3, −b, 0),

and the cables (octahedral 3-3 arrangement) join 1: A1–B3, 2: A1–B1, 3: A2–B1,
4: A2–B2, 5: A3–B2, 6: A3–B3.  A problem file may instead give the six base
and six platform points directly (``[robot] base``, ``platform``); cable i then
joins ``base[i]`` to ``platform[i]``.
"""

from __future__ import annotations

import math

#: A point (m) as the problem file writes it.
Point = tuple[float, float, float]

SQRT3 = math.sqrt(3.0)

#: (base vertex, platform vertex) of each cable of the seed, zero-based: cable 1 is A1–B3.
SEED_CABLES: tuple[tuple[int, int], ...] = ((0, 2), (0, 0), (1, 0), (1, 1), (2, 1), (2, 2))


def seed_base_triangle(a: float) -> tuple[Point, Point, Point]:
    """A1, A2, A3 (m) of the seed's base triangle of edge 2a."""
    return ((a / SQRT3, -a, 0.0), (a / SQRT3, a, 0.0), (-2 * a / SQRT3, 0.0, 0.0))


def seed_platform_triangle(b: float) -> tuple[Point, Point, Point]:
    """B1, B2, B3 (m), body frame, of the seed's platform triangle of edge 2b."""
    return ((2 * b / SQRT3, 0.0, 0.0), (-b / SQRT3, b, 0.0), (-b / SQRT3, -b, 0.0))


def seed_cable_points(a: float, b: float) -> tuple[tuple[Point, ...], tuple[Point, ...]]:
    """(base point, platform point) of each of the six cables of the seed, in cable
    order: what ``[robot] base`` and ``platform`` would list for this robot."""
    A, B = seed_base_triangle(a), seed_platform_triangle(b)
    return tuple(A[i] for i, _ in SEED_CABLES), tuple(B[j] for _, j in SEED_CABLES)
