"""The brute-force oracle the tests compare certify with.

- :class:`Oracle`: brute-force certification of set-points by a bound method:
  the 6×6 statics solved (batched) at every state vertex the method gives,
  every cable's tension required ≥ 0, and the method's extra rows.  It uses
  the method's *states* only, never certify's conditions, polytopes or sets.
- :func:`statics_matrices`: the structure matrix W of W t = w, batched.
"""

from __future__ import annotations

import itertools

import numpy as np

from certify.bounds import QuadrantBounds, get_method
from certify.problem import Problem, Robot
from certify.robot import CABLES, base_points, platform_points


def statics_matrices(robot: Robot, positions: np.ndarray) -> np.ndarray:
    """W of the 6x6 statics W t = w at zero orientation, one per position (n, 3):
    column i is (u_i, r_i × u_i), u_i the unit vector of cable i toward its base
    point.  Batched here; :func:`certify.robot.tensions_numeric` is the same solve
    (checked below)."""
    A = base_points(robot.base_half_edge)
    B = platform_points(robot.platform_half_edge)
    p = np.asarray(positions, dtype=float).reshape(-1, 3)
    W = np.empty((len(p), 6, 6))
    for k, (i, j) in enumerate(CABLES):
        v = A[i] - (p + B[j])
        u = v / np.linalg.norm(v, axis=1, keepdims=True)
        W[:, :3, k] = u
        W[:, 3:, k] = np.cross(B[j], u)
    return W


class Oracle:
    """Brute-force certification of set-points of ``problem`` by ``method``."""

    def __init__(self, problem: Problem, method: str) -> None:
        limits = problem.tension_limits
        assert limits.minimum == 0.0 and limits.maximum is None, "the oracle is exact for t ≥ 0"
        self.problem = problem
        self.method = get_method(method)
        self._bounds: dict[tuple[int, ...], QuadrantBounds] = {}

    def bounds(self, orthant: tuple[int, ...]) -> QuadrantBounds:
        if orthant not in self._bounds:
            self._bounds[orthant] = self.method(self.problem, orthant)
        return self._bounds[orthant]

    def tensions(self, orthant: tuple[int, ...], points: np.ndarray) -> np.ndarray:
        """Every cable's tension (N) at every state vertex of every phase, for set-points
        (n, d) of the orthant: (n, V, 6), in the phases' vertex order."""
        robot = self.problem.robot
        m = robot.mass
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        states = np.concatenate([ph.vertices_at(pts) for ph in self.bounds(orthant).phases],
                                axis=1)
        flat = states.reshape(-1, 6)
        wrench = np.column_stack([m * flat[:, 3], m * flat[:, 4], -m * flat[:, 5],
                                  np.zeros((len(flat), 3))])
        t = np.linalg.solve(statics_matrices(robot, flat[:, :3]), wrench[..., None])[..., 0]
        return t.reshape(states.shape)

    def certified_in(self, orthant: tuple[int, ...], points: np.ndarray,
                     slack: float = 0.0) -> np.ndarray:
        """Whether each set-point (n, d), taken to be in the closed ``orthant``, meets the
        method's extra rows and gives every cable t ≥ −slack at every state vertex."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        bounds = self.bounds(orthant)
        ok = np.all(pts @ bounds.A_extra.T <= bounds.b_extra + (1e-9 if slack else 0.0),
                    axis=1)
        if ok.any():
            ok[ok] = self.tensions(orthant, pts[ok]).min(axis=(1, 2)) >= -slack
        return ok

    def certified(self, points: np.ndarray, slack: float = 0.0) -> np.ndarray:
        """Whether each set-point (n, d) is certified in some closed orthant holding it
        (both signs on an axis through the start)."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        start = self.problem.motion.start_set_point
        out = np.zeros(len(pts), dtype=bool)
        for q in itertools.product((1, -1), repeat=len(start)):
            inside = np.all(np.asarray(q) * (pts - start) >= 0, axis=1) & ~out
            if inside.any():
                out[inside] = self.certified_in(q, pts[inside], slack)
        return out
