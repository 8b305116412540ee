"""What every bound method shares: affine functions of the set-point, phases
(vertex sets of states), the per-axis frame of a motion, and the reach caps."""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from certify.polytope import Polytope
from certify.problem import Problem, Robot, shallowest_depth
from certify.robot import tension_model

Orthant = tuple[int, ...]
#: The quadrants of x-y motion, in the order pieces are listed.
QUADRANTS: tuple[Orthant, ...] = ((1, 1), (-1, 1), (-1, -1), (1, -1))
#: The state components every phase describes, in order.
STATE = ("x", "y", "z", "e_x", "e_y", "G")
AXIS_NAMES = "xyz"


def orthants(dimension: int) -> tuple[Orthant, ...]:
    """Every orthant of motion relative to the start: QUADRANTS in 2-D."""
    if dimension == 2:
        return QUADRANTS
    return tuple(tuple(int(s) for s in signs)
                 for signs in itertools.product((1, -1), repeat=dimension))


@dataclass(frozen=True)
class Affine:
    """An affine function of the set-point: row·p + const."""

    row: np.ndarray
    const: float

    def __neg__(self) -> Affine:
        return Affine(-self.row, -self.const)

    def shifted(self, value: float) -> Affine:
        return Affine(self.row, self.const + value)

    def scaled(self, factor: float) -> Affine:
        return Affine(factor * self.row, factor * self.const)


Interval = tuple[Affine, Affine]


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
        p = np.asarray(set_points, dtype=float).reshape(-1, self.M.shape[2])
        return np.einsum("vkd,nd->nvk", self.M, p) + self.c[None]

    def at_depth(self, depth: float) -> Phase:
        """The phase of an x-y-z motion with z_d fixed: set-points (x_d, y_d)."""
        return Phase(self.name, self.M[:, :, :2], self.c + self.M[:, :, 2] * depth)


@dataclass(frozen=True, eq=False)
class QuadrantBounds:
    """What a method says about one orthant of motion.

    ``A_extra p ≤ b_extra`` are rows the method needs to hold for its bounds to
    be valid (beyond the orthant itself); they join the certified piece.  Every
    method includes the reach rows (:func:`reach_rows`), which exclude nothing
    certifiable and bound the positions the motion can visit, held in
    ``position_lo`` ≤ (x, y, z) ≤ ``position_hi`` so that cable lengths can be
    bounded.
    """

    quadrant: Orthant
    phases: tuple[Phase, ...]
    A_extra: np.ndarray
    b_extra: np.ndarray
    position_lo: np.ndarray
    position_hi: np.ndarray

    def position_box(self) -> tuple[np.ndarray, np.ndarray]:
        """The box [lo, hi] in (x, y, z) of every position visited."""
        return self.position_lo, self.position_hi

    def at_depth(self, depth: float) -> QuadrantBounds:
        """The bounds of an x-y-z orthant with z_d fixed, over (x_d, y_d)."""
        return QuadrantBounds(self.quadrant[:2], tuple(p.at_depth(depth) for p in self.phases),
                              self.A_extra[:, :2], self.b_extra - self.A_extra[:, 2] * depth,
                              self.position_lo, self.position_hi)


@dataclass(frozen=True)
class BoundMethod:
    """A named way of bounding the closed-loop states, with its assumptions.

    Attributes
    ----------
    alternatives : tuple of callables
        Other bounds, sound under the same assumptions, that may certify more than the
        method's own on some orthant; each returns None where it has nothing different
        to offer.  A certified set keeps, per orthant, whichever piece certifies more
        (:mod:`certify.sets.base`).
    """

    name: str
    summary: str
    assumptions: tuple[str, ...]
    bound: Callable[[Problem, Orthant], QuadrantBounds]
    alternatives: tuple[Callable[[Problem, Orthant], QuadrantBounds | None], ...] = ()

    def __call__(self, problem: Problem, quadrant: Orthant) -> QuadrantBounds:
        return self.bound(problem, quadrant)


@dataclass(frozen=True)
class AxisFrame:
    """One translational axis in one orthant: moving toward σ, or held at its start.

    Attributes
    ----------
    axis : int
        0, 1, 2 for x, y, z.
    column : int or None
        The set-point coordinate of a moving axis; None for a held one.
    sigma : int
        The direction of motion (±1); 0 for a held axis.
    dimension : int
        The set-point's dimension d.
    start : float
        x_{0,j}.
    """

    axis: int
    column: int | None
    sigma: int
    dimension: int
    start: float

    @property
    def moving(self) -> bool:
        return self.column is not None

    def constant(self, value: float) -> Affine:
        return Affine(np.zeros(self.dimension), value)

    @property
    def distance(self) -> Affine:
        """D_j = σ_j (x_{d,j} − x_{0,j}); zero for a held axis."""
        row = np.zeros(self.dimension)
        if self.column is None:
            return Affine(row, 0.0)
        row[self.column] = self.sigma
        return Affine(row, -self.sigma * self.start)

    @property
    def target(self) -> Affine:
        """x_{d,j} (the start for a held axis)."""
        row = np.zeros(self.dimension)
        if self.column is None:
            return Affine(row, self.start)
        row[self.column] = 1.0
        return Affine(row, 0.0)

    def oriented(self, lo: Affine, hi: Affine) -> Interval:
        """Map an interval of σ(v − offset) back to an interval of v (σ = 1 if held)."""
        sigma = self.sigma or 1
        a, b = lo.scaled(sigma), hi.scaled(sigma)
        return (a, b) if sigma > 0 else (b, a)


def frames(problem: Problem, quadrant: Orthant) -> list[AxisFrame]:
    """The x, y and z frames of ``quadrant`` (one sign per moving axis)."""
    axes = problem.motion.axes
    d = len(axes)
    out = []
    for j in range(3):
        start = problem.motion.start[j]
        if j in axes:
            col = axes.index(j)
            out.append(AxisFrame(j, col, int(quadrant[col]), d, start))
        else:
            out.append(AxisFrame(j, None, 0, d, start))
    return out


def axis_terms(problem: Problem, axis: int) -> tuple[float, float, float, float]:
    """(λ, η, F/m, k) of one translational axis (0, 1, 2 = x, y, z)."""
    lam = problem.controller.surface_slope[axis]
    eta = problem.controller.reaching_rate[axis]
    f = problem.disturbance.force[axis] / problem.robot.mass
    return lam, eta, f, f + eta


def box_phase(name: str, lower: Sequence[Affine], upper: Sequence[Affine]) -> Phase:
    """The phase whose states fill the box lower ≤ v ≤ upper (each bound affine in p).

    Components whose two bounds coincide are not branched on, so a box with n
    proper intervals has 2^n vertices.
    """
    choices = [[lo] if _same(lo, hi) else [lo, hi] for lo, hi in zip(lower, upper, strict=True)]
    corners = list(itertools.product(*choices))
    M = np.array([[bound.row for bound in corner] for corner in corners])
    c = np.array([[bound.const for bound in corner] for corner in corners])
    return Phase(name, M, c)


def _same(a: Affine, b: Affine) -> bool:
    return a.const == b.const and bool(np.array_equal(a.row, b.row))


def state_box(problem: Problem, name: str, position: Sequence[Interval],
              force: Sequence[Interval]) -> Phase:
    """A box phase from per-axis intervals of position and of e = ẍ − d/m.

    The vertical component enters the numerators as G = g − e_z.
    """
    g = problem.robot.gravity
    ez_lo, ez_hi = force[2]
    G = ((-ez_hi).shifted(g), (-ez_lo).shifted(g))
    intervals = [position[0], position[1], position[2], force[0], force[1], G]
    return box_phase(name, [lo for lo, _ in intervals], [hi for _, hi in intervals])


def product_phase(name: str, factors: Sequence[Sequence[dict[int, Affine]]],
                  dimension: int) -> Phase:
    """The phase whose vertices combine one partial assignment of state components
    from each factor (each component assigned by exactly one factor)."""
    M, c = [], []
    for combo in itertools.product(*factors):
        Mv = np.zeros((6, dimension))
        cv = np.zeros(6)
        for part in combo:
            for k, value in part.items():
                Mv[k], cv[k] = value.row, value.const
        M.append(Mv)
        c.append(cv)
    return Phase(name, np.array(M), np.array(c))


def box_factor(components: Sequence[tuple[int, Interval]]) -> list[dict[int, Affine]]:
    """The corners of a box over the given (component, interval) pairs, as a factor."""
    choices = [[(k, lo)] if _same(lo, hi) else [(k, lo), (k, hi)]
               for k, (lo, hi) in components]
    return [dict(combo) for combo in itertools.product(*choices)]


# --------------------------------------------------------------------------- reach

def static_workspace_corners(problem: Problem) -> np.ndarray:
    """The corners (k, 2) of the static workspace {v : ν_i·v + a_i ≥ 0}: the
    horizontal positions where the platform can rest with every cable in tension
    (the seed's hexagon {v : n_i·v + a ≥ 0}).  Empty (0, 2) when there is none."""
    return _workspace_corners(problem.robot).copy()


@functools.lru_cache(maxsize=512)
def _workspace_corners(robot: Robot) -> np.ndarray:
    # Every orthant of every bound asks for it: one vertex enumeration per robot.
    workspace = Polytope.from_rows(*tension_model(robot).rest_rows())
    if workspace.is_empty:
        return np.zeros((0, 2))
    return workspace.vertices


def static_axis_reach(problem: Problem, axis: int, sigma: int) -> float:
    """How far from the start, along horizontal ``axis`` toward σ, a set-point can
    lie and stay in the static workspace (:func:`static_workspace_corners`),
    outside which no method certifies (every method's states include the rest at
    the set-point, where N_i ≥ 0 forces ν_i·p + a_i ≥ 0)."""
    return _axis_reach(problem.robot, axis, sigma, float(problem.motion.start[axis]))


@functools.lru_cache(maxsize=4096)
def _axis_reach(robot: Robot, axis: int, sigma: int, start: float) -> float:
    # every bound of every orthant asks, several times per set
    corners = _workspace_corners(robot)
    if len(corners) == 0:
        return 0.0
    return float(max(np.max(sigma * (corners[:, axis] - start)), 0.0))


def static_reach(problem: Problem, quadrant: Orthant) -> np.ndarray:
    """Per axis of an x-y quadrant, :func:`static_axis_reach`."""
    return np.array([static_axis_reach(problem, j, int(s)) for j, s in enumerate(quadrant)])


def axis_reach(problem: Problem, frame: AxisFrame) -> float:
    """The largest D a moving axis may have: the static workspace for x and y, the
    ``[motion] depth_range`` for z (possibly infinite downward), never above the
    shallowest depth the layout hangs at (:func:`certify.problem.shallowest_depth`)."""
    if frame.axis < 2:
        return static_axis_reach(problem, frame.axis, frame.sigma)
    z_min, z_max = problem.motion.depth_range
    # A problem made in Python may ask about depths where the platform's points rise
    # above the base (the problem file refuses them): nothing there is certified.
    z_min = max(z_min, shallowest_depth(problem.robot))
    return (z_max - frame.start) if frame.sigma > 0 else max(frame.start - z_min, 0.0)


def reach_rows(problem: Problem, quadrant: Orthant) -> tuple[np.ndarray, np.ndarray]:
    """Rows D_j ≤ reach_j for every moving axis with a finite reach."""
    rows, rhs = [], []
    for frame in frames(problem, quadrant):
        if frame.moving:
            reach = axis_reach(problem, frame)
            if np.isfinite(reach):
                D = frame.distance
                rows.append(D.row)
                rhs.append(reach - D.const)
    d = problem.motion.dimension
    return (np.array(rows).reshape(-1, d), np.array(rhs))
