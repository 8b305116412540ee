"""The brute-force oracle the tests compare certify with.

- :class:`Oracle`: brute-force certification of set-points by a bound method:
  the 6×6 statics solved (batched) at every state vertex the method gives,
  every cable's tension required ≥ 0, and the method's extra rows.  It uses
  the method's *states* only, never certify's conditions, polytopes or sets.
- :func:`statics_matrices`: the structure matrix W of W t = w, batched, for any
  layout (``Robot.cable_points``: the seed's half-edges or six base and six
  platform points), and :func:`required_wrenches`: w = (f, r_c × f).
"""

from __future__ import annotations

import itertools

import numpy as np

from certify.bounds import QuadrantBounds, get_method
from certify.problem import Problem, Robot


def statics_matrices(robot: Robot, positions: np.ndarray) -> np.ndarray:
    """W of the 6x6 statics W t = w at zero orientation, one per position (n, 3):
    column i is (u_i, r_i × u_i), u_i the unit vector of cable i from its platform
    point r_i = B_i (platform frame) toward its base point A_i (world frame), the
    points ``robot.cable_points`` lists in cable order.  Batched here;
    :func:`certify.robot.tensions_numeric` is the same solve (checked in
    tests/sets/test_consistency.py and tests/test_layouts.py)."""
    base, platform = robot.cable_points
    A = np.array(base, dtype=float)
    B = np.array(platform, dtype=float)
    p = np.asarray(positions, dtype=float).reshape(-1, 3)
    v = A[None, :, :] - (p[:, None, :] + B[None, :, :])           # (n, 6, 3)
    u = v / np.linalg.norm(v, axis=2, keepdims=True)
    W = np.empty((len(p), 6, 6))
    W[:, :3, :] = np.swapaxes(u, 1, 2)
    W[:, 3:, :] = np.swapaxes(np.cross(B[None, :, :], u), 1, 2)
    return W


def required_wrenches(robot: Robot, forces: np.ndarray) -> np.ndarray:
    """w = (f, r_c × f) for forces f (n, 3) the cables must exert on the platform: the
    load acts at the centre of mass r_c (platform frame), so the cables must also
    supply its moment about the platform frame's origin.  Shape (n, 6)."""
    f = np.asarray(forces, dtype=float).reshape(-1, 3)
    r_c = np.asarray(robot.center_of_mass, dtype=float)
    return np.concatenate([f, np.cross(np.broadcast_to(r_c, f.shape), f)], axis=1)


def statics_tensions(robot: Robot, states: np.ndarray) -> np.ndarray:
    """The six tensions (N) at states (..., 6) in the bounds' order (x, y, z, e_x,
    e_y, G): W t = (f, r_c × f) with f = m (e_x, e_y, −G).  Returns (..., 6)."""
    v = np.asarray(states, dtype=float)
    flat = v.reshape(-1, 6)
    m = robot.mass
    force = np.column_stack([m * flat[:, 3], m * flat[:, 4], -m * flat[:, 5]])
    W = statics_matrices(robot, flat[:, :3])
    t = np.linalg.solve(W, required_wrenches(robot, force)[..., None])[..., 0]
    return t.reshape(v.shape)


class Oracle:
    """Brute-force certification of set-points of ``problem`` by ``method``."""

    def __init__(self, problem: Problem, method: str) -> None:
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
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        states = np.concatenate([ph.vertices_at(pts) for ph in self.bounds(orthant).phases],
                                axis=1)
        return statics_tensions(self.problem.robot, states)

    def certified_in(self, orthant: tuple[int, ...], points: np.ndarray,
                     slack: float = 0.0) -> np.ndarray:
        """Whether each set-point (n, d), taken to be in the closed ``orthant``, meets the
        method's extra rows and gives every cable t ≥ −slack at every state vertex.

        Exact for the condition t ≥ 0 only: with tension limits certify's conditions
        bound the cable lengths over the motion and are merely sufficient."""
        limits = self.problem.tension_limits
        assert limits.minimum == 0.0 and limits.maximum is None, "the oracle is exact for t ≥ 0"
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
