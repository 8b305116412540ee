"""Closed-loop simulation of the sliding-mode set-point controller, with cable tensions.

This module checks set-points by simulation rather than by bounds: it runs the
closed loop of the paper's control law (Eq. 15) from rest at the start
p0 = ``problem.motion.start`` to a set-point of the problem's motion (x, y, z,
(x, y) at the start depth, or (x, y, z); ``problem.motion.axes``) under
adversarial disturbance policies, and records the smallest and the largest
cable tension seen.  A set-point *fails* if some cable's tension goes below a
threshold (default 0 N) at some time of the horizon under some policy.  A
simulation can only find failures: a set-point reported safe is safe for the
policies and the horizon tried, not certified.

Closed loop (zero orientation, start at rest)
---------------------------------------------
Because the law cancels the dynamics, each translational axis j ∈ {x, y, z}
obeys, independently of the others,

.. math::

    \\ddot x_j = a_{cmd,j} + d_j/m, \\qquad
    a_{cmd,j} = -\\lambda_j \\dot x_j - k_j\\,\\mathrm{sgn}(s_j),
    \\qquad s_j = \\dot x_j + \\lambda_j (x_j - x_{d,j}),

with λ_j = ``surface_slope[j]``, η_j = ``reaching_rate[j]``, F_j = ``force[j]``,
k_j = F_j/m + η_j (Eqs. 16 and 20) and |d_j| ≤ F_j.  An axis that does not move
has x_{d,j} = x_{0,j}: it starts on its surface (s = 0) and the same law holds
it (in ideal sliding by the equivalent control a_cmd = −λẋ − d/m with ẋ = 0).
A held axis with F_j = 0 stays exactly at rest under every semantics and is
not integrated.  The orientation stays at rest.  The cables deliver exactly the
commanded force per unit mass, e = (a_cmd,x, a_cmd,y) horizontally and
G = g − a_cmd,z upward (so G = g − z̈ + d_z/m, ``shared/reference/robot-model.md``),
and the tensions are ``tensions_closed_form(robot, (x, y, z), e, G)``; with z
moving they depend on z through the numerators and the factor m q_i/(6 a z).

In the coordinates u = x − x_d and s every semantics has u̇ = −λu + s, and

* ``"ideal"`` (the paper's ideal sliding): while s ≠ 0, ṡ = −k sgn(s) + d/m is
  piecewise constant, so the reaching instant is exact; from then on the
  equivalent control a_cmd = −λẋ − d/m holds s = 0 and u = u_s e^{−λ(t−t_s)}.
* ``"boundary_layer"`` (width φ): sgn(s) is replaced by sat(s/φ).  Outside the
  layer ṡ is piecewise constant (exact entry instant); inside it
  ṡ = −(k/φ)s + d/m, a linear equation solved in closed form.  The layer is
  invariant because |d|/m ≤ F/m < k.
* ``"sampled"`` (sample time T): a_cmd is computed from the state at the sample
  instants and held over the sample (zero-order hold), so ẍ is constant over a
  sample and the motion is an exact parabola.  It chatters about s = 0.

Every disturbance is piecewise constant on the simulation grid, so each step is
integrated *exactly* (closed forms; no step-size error).  The grid is
``n_steps`` equal steps (default 120, 0.5 s for Table I) plus every flip and
decision instant of the policies; for ``"sampled"`` it is the sample instants.

Tension extremes are searched on the exact solution, not on a fixed tiny step:

1. every step is evaluated at its start, middle and end, and at its events, with
   both one-sided limits wherever a_cmd jumps (reaching instants and
   disturbance changes in ideal sliding, every sample instant when sampled);
   after a disturbance change in the boundary layer, at 0.5 to 8 layer time
   constants φ/k, where the transient ends;
2. then, for each (set-point, policy) pair, the step holding its minimum (and,
   separately, its maximum) and the step after it are re-evaluated at
   ``refine`` uniform offsets plus geometric ones near the step start, and a
   golden-section search refines the best bracket.

The extremes reported are values actually attained by the exact solution; they
can only miss a sharper extremum lying between evaluation points of a step that
is not the one refined.

Disturbance policies
--------------------
Named by strings, listed in :data:`POLICY_FORMS`; :func:`default_policies`
gives the standard set for a problem.  A corner names one sign per axis
(x, y, z), e.g. ``corner(+,-,+)``; the two-sign names of x-y motion,
``corner(+,-)``, are kept and mean d_z = 0 (the planar disturbance they always
meant).  Each policy is evaluated for every set-point, vectorised over arrays
of shape (n_points, n_policies, n_axes).

Safe sets
---------
:func:`simulated_safe_boundary` bisects along rays in the x-y plane (``"xy"``,
and ``"xyz"`` at a slice z_d = ``depth``); :func:`simulated_safe_interval`
bisects along the moving axis of a one-axis motion (``"x"``, ``"y"``, ``"z"``).
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from certify.problem import MIN_DEPTH, MOTIONS, Problem
from certify.robot import NORMALS, cable_offsets

#: Semantics of the switching term, see the module docstring.
SEMANTICS: tuple[str, ...] = ("ideal", "boundary_layer", "sampled")

#: Accepted policy names (regular-expression forms), for messages and docs.
POLICY_FORMS: tuple[str, ...] = (
    "corner(±,±,±)        constant d = (±F_x, ±F_y, ±F_z); for x-y motion also "
    "corner(±,±): d = (±F_x, ±F_y, 0)",
    "late_flip(±,±,±;t=f) that corner, flipped to the opposite corner at the first step start "
    "at or after f × horizon (0 <= f <= 1); late_flip(±,±;t=f) for x-y motion",
    "late_flip(±,±,±;r=ρ) that corner, flipped to the opposite corner at the first step start "
    "where |p − p_d| <= ρ |p0 − p_d| (0 <= ρ <= 1); late_flip(±,±;r=ρ) for x-y motion",
    "random(i)            bang-bang: each axis's sign redrawn uniformly at every decision "
    "instant; realization i: (x, y) signs from numpy.random.default_rng([seed, i]), z signs "
    "from default_rng([seed, i, 2]), the same signal for every set-point",
    "greedy               at every step start, the corner whose exact one-step look-ahead "
    "gives the smallest tension over that step",
)

#: Modelling assumptions every result carries.
ASSUMPTIONS: tuple[str, ...] = (
    "orientation held at zero (psi = theta = phi = 0) throughout",
    "start at rest at problem.motion.start; axes that do not move have x_d = x_0 (they start "
    "on their sliding surface) and are held by the same law",
    "the control law cancels the dynamics exactly (known m, g; M = diag(m, m, m, I))",
    "cables deliver exactly the commanded wrench: e = (a_cmd_x, a_cmd_y) horizontally, "
    "G = g - a_cmd_z vertically, zero moment",
    "disturbance: force on x, y and z, |d_j| <= F_j, piecewise constant on the simulation "
    "grid (the two-sign x-y policy names corner(±,±) and late_flip(±,±;...) set d_z = 0)",
    "k_j = F_j/m + eta_j (paper Eqs. 16, 20)",
    "tensions are judged over [0, horizon] only (default horizon 6/min(lambda) over the "
    "moving axes)",
    "a simulation can only exhibit failures: 'safe' means no failure found for the "
    "policies and horizon tried",
)

#: The four corners of the x-y names, in their historical order.
_CORNERS: tuple[tuple[float, float], ...] = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
_DEFAULT_STEPS = 120
_DEFAULT_DECISIONS = 120
_DEFAULT_REFINE = 33
#: Fractions of each estimated radius at which the star-shaped assumption is spot-checked.
_STAR_CHECK = (0.2, 0.4, 0.6, 0.8, 0.95)
#: Default cap of the downward search of a vertical motion (m).
_DEPTH_CAP = 10.0
_AXIS_NAMES = ("x", "y", "z")


def _sign_text(v: float) -> str:
    return "+" if v > 0 else "-"


def corner_name(signs: Sequence[float]) -> str:
    """The policy name of the constant corner with these signs (two or three of them),
    e.g. ``"corner(+,-)"`` or ``"corner(+,-,+)"``."""
    return f"corner({','.join(_sign_text(v) for v in signs)})"


def _default_corners(problem: Problem | None) -> list[tuple[float, ...]]:
    """The two-sign corners for x-y motion without F_z (and without a problem), else the
    three-sign corners over the axes with F_j > 0 ('+' on the others)."""
    if problem is None or (problem.motion.kind == "xy" and problem.disturbance.force[2] == 0):
        return list(_CORNERS)
    choices = [(1.0, -1.0) if f > 0 else (1.0,) for f in problem.disturbance.force]
    return list(itertools.product(*choices))


def default_policies(n_random: int = 2, flip_times: Sequence[float] = (0.5, 0.9, 0.99),
                     flip_distances: Sequence[float] = (), *,
                     problem: Problem | None = None) -> tuple[str, ...]:
    """The standard adversarial policy set.

    Parameters
    ----------
    n_random : int
        Number of seeded random bang-bang realizations.
    flip_times : sequence of float
        Fractions f of the horizon at which each corner is flipped to its opposite.
    flip_distances : sequence of float
        Fractions ρ of the initial distance at which each corner is flipped.
    problem : Problem, optional
        The problem the set is for.  Without one, or for x-y motion with F_z = 0, the
        corners are the four two-sign x-y names ``corner(±,±)``; otherwise the
        three-sign corners ``corner(±,±,±)`` of the axes with F_j > 0 (the sign of an
        undisturbed axis is '+': it would not matter), up to eight.

    Returns
    -------
    tuple of str
        The corners, the late flips, the random realizations and ``"greedy"``.
    """
    corners = _default_corners(problem)
    names = [corner_name(c) for c in corners]
    for key, values in (("t", flip_times), ("r", flip_distances)):
        names += [f"late_flip({','.join(_sign_text(v) for v in c)};{key}={f:g})"
                  for f in values for c in corners]
    names += [f"random({i})" for i in range(n_random)]
    names.append("greedy")
    return tuple(names)
# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class SimulationResult:
    """Worst tensions seen in closed-loop simulations of a batch of set-points.

    Attributes
    ----------
    set_points : ndarray (n, d)
        The set-points, one coordinate per moving axis (``axes``) (m).
    min_tension : ndarray (n,)
        Smallest tension over cables, time and policies (N).
    cable : ndarray (n,) of int
        1-based number of the cable attaining ``min_tension``.
    time : ndarray (n,)
        Time at which it is attained (s).
    policy : tuple of n str
        Name of the policy attaining it.
    max_tension : ndarray (n,)
        Largest tension over cables, time and policies (N).
    max_cable, max_time : ndarray (n,)
        Cable (1-based) and time of ``max_tension``.
    max_policy : tuple of n str
        Policy attaining ``max_tension``.
    safe : ndarray (n,) of bool
        ``min_tension >= threshold``: no failure found.
    policy_min_tension, policy_max_tension : ndarray (n, n_policies)
        The extremes per policy (N).
    semantics : str
        ``"ideal"``, ``"boundary_layer"`` or ``"sampled"`` (with its parameter in
        :attr:`semantics_description`).
    layer_width : float or None
        φ of the boundary layer (in the units of s, m/s); None unless
        ``semantics == "boundary_layer"``.
    sample_time : float or None
        T of the sampled semantics (s); None unless ``semantics == "sampled"``.
    horizon : float
        Simulated duration (s).
    policies : tuple of str
        Names of the policies tried, the columns of the per-policy arrays.
    seed : int
        Seed of the random policies.
    threshold : float
        A tension below this is a failure (N).
    n_steps : int
        Number of exact integration steps of the horizon.
    decision_interval : float
        Interval between decision instants of the random policies (s).
    refine : int
        Uniform offsets per step in the refinement of each extreme.
    assumptions : tuple of str
        Modelling assumptions of the simulation.
    kind : str
        The motion kind (``problem.motion.kind``): the columns of ``set_points``
        are the axes :attr:`axes`.
    """

    set_points: np.ndarray
    min_tension: np.ndarray
    cable: np.ndarray
    time: np.ndarray
    policy: tuple[str, ...]
    max_tension: np.ndarray
    max_cable: np.ndarray
    max_time: np.ndarray
    max_policy: tuple[str, ...]
    safe: np.ndarray
    policy_min_tension: np.ndarray
    policy_max_tension: np.ndarray
    semantics: str
    layer_width: float | None
    sample_time: float | None
    horizon: float
    policies: tuple[str, ...]
    seed: int
    threshold: float
    n_steps: int
    decision_interval: float
    refine: int
    assumptions: tuple[str, ...] = ASSUMPTIONS
    kind: str = "xy"

    @property
    def axes(self) -> tuple[int, ...]:
        """The moving axes (0, 1, 2 = x, y, z), the columns of ``set_points``."""
        return MOTIONS[self.kind]

    @property
    def semantics_description(self) -> str:
        """The semantics with its parameter, e.g. ``"sampled (T = 0.01 s)"``."""
        if self.semantics == "boundary_layer":
            return f"boundary_layer (phi = {self.layer_width:g} m/s)"
        if self.semantics == "sampled":
            return f"sampled (T = {self.sample_time:g} s)"
        return "ideal sliding (equivalent control on s = 0)"


@dataclass(frozen=True)
class Trajectory:
    """One closed-loop run sampled at given times (for inspection, plots and tests).

    The ``*_xyz`` arrays hold all three axes (x, y, z); the properties without the
    suffix (``position``, ``velocity``, ``command``, ``disturbance``, ``surface``,
    ``reaching_time``) select the moving axes, in set-point order (for x-y motion
    the (x, y) columns).

    Attributes
    ----------
    times : ndarray (T,)
        Sample times (s); at a discontinuity of a_cmd the value after it is given.
    position_xyz : ndarray (T, 3)
        (x, y, z) (m).
    velocity_xyz : ndarray (T, 3)
        (ẋ, ẏ, ż) (m/s).
    command_xyz : ndarray (T, 3)
        a_cmd per axis (m/s^2): the cables supply e = (a_cmd,x, a_cmd,y) and
        G = g − a_cmd,z per unit mass.
    disturbance_xyz : ndarray (T, 3)
        (d_x, d_y, d_z) (N).
    surface_xyz : ndarray (T, 3)
        s per axis (m/s).
    tension : ndarray (T, 6)
        Cable tensions (N).
    reaching_time_xyz : ndarray (3,)
        Per axis: ideal, the instant s reaches 0; boundary layer, the instant
        |s| reaches φ; sampled, the first sample instant at which sgn(s) differs
        from its initial sign.  NaN if it does not happen within the horizon (or
        s starts at 0, then 0: every held axis).
    policy, semantics : str
    layer_width, sample_time : float or None
    horizon : float
    kind : str
        The motion kind; :attr:`axes` are its moving axes.
    """

    times: np.ndarray
    position_xyz: np.ndarray
    velocity_xyz: np.ndarray
    command_xyz: np.ndarray
    disturbance_xyz: np.ndarray
    surface_xyz: np.ndarray
    tension: np.ndarray
    reaching_time_xyz: np.ndarray
    policy: str
    semantics: str
    layer_width: float | None
    sample_time: float | None
    horizon: float
    kind: str = "xy"

    @property
    def axes(self) -> tuple[int, ...]:
        """The moving axes (0, 1, 2 = x, y, z)."""
        return MOTIONS[self.kind]

    @property
    def position(self) -> np.ndarray:
        """(T, d): the moving axes' positions (m)."""
        return self.position_xyz[:, list(self.axes)]

    @property
    def velocity(self) -> np.ndarray:
        """(T, d): the moving axes' velocities (m/s)."""
        return self.velocity_xyz[:, list(self.axes)]

    @property
    def command(self) -> np.ndarray:
        """(T, d): the moving axes' a_cmd (m/s^2)."""
        return self.command_xyz[:, list(self.axes)]

    @property
    def disturbance(self) -> np.ndarray:
        """(T, d): the moving axes' disturbances (N)."""
        return self.disturbance_xyz[:, list(self.axes)]

    @property
    def surface(self) -> np.ndarray:
        """(T, d): the moving axes' s (m/s)."""
        return self.surface_xyz[:, list(self.axes)]

    @property
    def reaching_time(self) -> np.ndarray:
        """(d,): the moving axes' reaching times (s)."""
        return self.reaching_time_xyz[list(self.axes)]


@dataclass(frozen=True)
class SafeBoundary:
    """Star-shaped estimate of the simulated-safe set of set-points about the start.

    For ``"xy"`` motion the set-points are (x, y) at the start depth; for ``"xyz"``
    the slice (x, y, ``depth``).  p0 below is the start's (x0, y0).

    Attributes
    ----------
    angles : ndarray (n_rays,)
        Ray directions θ (rad).
    radii : ndarray (n_rays,)
        Estimated distance r at which p0 + r(cos θ, sin θ) first fails (m);
        ``r_max`` for rays that never fail within it.
    vertices : ndarray (n_rays, 2)
        p0 + radii (cos θ, sin θ), the (x, y) of the boundary (m).
    area : float
        Shoelace area of the polygon of ``vertices`` (m^2).
    never_fails : ndarray (n_rays,) of bool
        The ray's set-point at ``r_max`` is still safe: its radius is a floor.
    start_fails : bool
        The centre (x0, y0) (at ``depth`` for ``"xyz"``) fails (then every radius is 0).
    r_max : float
        Cap of the radius search (m).
    tolerance : float
        Bracket width at which bisection stops (m).
    method : str
        How the boundary was estimated.
    star_shaped_assumption : str
        The assumption the bisection rests on.
    star_violations : ndarray (n_rays,) of bool
        A set-point at 0.2, 0.4, 0.6, 0.8 or 0.95 of the ray's radius fails: the
        assumption is violated there (the radius is then not meaningful).
    safe_side, fail_side : SimulationResult
        Simulations of the final bracket ends on every ray: the safe end (the
        vertices) and the failing end (for ``never_fails`` rays both are at r_max
        and safe).
    depth : float
        The depth z of the slice (m): the start depth for ``"xy"``.
    """

    angles: np.ndarray
    radii: np.ndarray
    vertices: np.ndarray
    area: float
    never_fails: np.ndarray
    start_fails: bool
    r_max: float
    tolerance: float
    method: str
    star_shaped_assumption: str
    star_violations: np.ndarray
    safe_side: SimulationResult
    fail_side: SimulationResult
    depth: float


@dataclass(frozen=True)
class SafeInterval:
    """Interval estimate of the simulated-safe set-points of a one-axis motion.

    The set-points x_d on the moving axis (``axis``) are bisected, separately in the
    + and the − direction from the start, to where they first fail.

    Attributes
    ----------
    axis : int
        The moving axis (0, 1, 2 = x, y, z); ``axis_name`` is "x", "y" or "z".
    start : float
        The start's coordinate on that axis (m).
    lower, upper : float
        The safe ends of the final brackets below and above the start (m); the caps
        for sides that never fail.
    length : float
        upper − lower (m).
    lower_never_fails, upper_never_fails : bool
        That side's set-point at its cap is still safe: its end is a floor.
    start_fails : bool
        The start itself fails (then lower = upper = start).
    lower_cap, upper_cap : float
        Where the search of each side is capped (set-point coordinates, m).
    lower_fail, upper_fail : float
        The failing ends of the final brackets (the caps for sides that never fail).
    tolerance : float
        Bracket width at which bisection stops (m).
    method : str
        How the interval was estimated.
    interval_assumption : str
        The assumption the bisection rests on.
    interval_violations : ndarray (2,) of bool
        (lower side, upper side): a set-point at 0.2, 0.4, 0.6, 0.8 or 0.95 of the
        side's distance fails, so the assumption is violated there.
    safe_side, fail_side : SimulationResult
        Simulations of (lower, upper) and of (lower_fail, upper_fail).
    """

    axis: int
    axis_name: str
    start: float
    lower: float
    upper: float
    length: float
    lower_never_fails: bool
    upper_never_fails: bool
    start_fails: bool
    lower_cap: float
    upper_cap: float
    lower_fail: float
    upper_fail: float
    tolerance: float
    method: str
    interval_assumption: str
    interval_violations: np.ndarray
    safe_side: SimulationResult
    fail_side: SimulationResult


# --------------------------------------------------------------------------- model


class _Model:
    """Constants of the closed loop and a fast tension evaluation.

    The simulated (*active*) axes are the moving axes and every held axis with
    F_j > 0.  A held axis with F_j = 0 starts at rest on its surface with no
    disturbance and stays there exactly under every semantics (ideal: u = 0 and
    a_cmd = λ²u − d/m = 0; boundary layer: s stays at d/(mk/φ) = 0; sampled:
    sgn(0) = 0), so it is not integrated: its position is x_{0,j}, its a_cmd 0.
    Arrays over the active axes have them last, in x, y, z order.
    """

    def __init__(self, problem: Problem) -> None:
        motion = problem.motion
        if motion.kind not in MOTIONS:
            raise ValueError(f"unknown motion.kind {motion.kind!r}; expected one of "
                             f"{', '.join(MOTIONS)}")
        r = problem.robot
        c = problem.controller
        self.kind = motion.kind
        self.axes = tuple(MOTIONS[motion.kind])
        self.dimension = len(self.axes)
        self.m = float(r.mass)
        self.g = float(r.gravity)
        self.a = float(r.base_half_edge)
        force = np.array(problem.disturbance.force, dtype=float)
        self.force3 = force
        self.start3 = np.array(motion.start, dtype=float)
        self.active = tuple(j for j in range(3) if j in self.axes or force[j] > 0)
        act = list(self.active)
        self.lam = np.array(c.surface_slope[:3], dtype=float)[act]
        self.eta = np.array(c.reaching_rate[:3], dtype=float)[act]
        self.F = force[act]
        self.k = self.F / self.m + self.eta
        self.start = self.start3[act]
        #: columns (into the active axes) of the moving axes, in set-point order
        self.moving = [self.active.index(j) for j in self.axes]
        #: corners of the disturbance box over the active axes (the greedy choices),
        #: in the order of itertools.product((+1, −1), ...) over the disturbed axes
        choices = [(1.0, -1.0) if f > 0 else (1.0,) for f in self.F]
        self.corners = np.array(list(itertools.product(*choices)), dtype=float).reshape(
            -1, len(act))
        self.vertical = 2 in self.active
        off = cable_offsets(r)
        col = (6, 1, 1)  # cable axis first, broadcast over (n, P)
        normals = (NORMALS[:, 0].reshape(col), NORMALS[:, 1].reshape(col))
        #: per active horizontal axis: (column, offset (scaled if z is constant), normal)
        self.hor: list[tuple[int, np.ndarray, np.ndarray]] = []
        if not self.vertical:
            self.z = float(self.start3[2])
            self.scale = self.m / (6.0 * self.a * self.z)
            const2 = self.scale**2 * ((off[:, 2] - self.z) ** 2).reshape(col)
            constN: Any = self.a * self.g
            for j in (0, 1):
                o = off[:, j].reshape(col)
                if j in self.active:
                    self.hor.append((self.active.index(j), self.scale * o, normals[j]))
                else:
                    const2 = const2 + (self.scale * (o - self.start3[j])) ** 2
                    constN = constN + self.g * self.start3[j] * normals[j]
            self.const2 = const2
            self.constN = constN
        else:
            self.iz = self.active.index(2)
            self.ms = self.m / (6.0 * self.a)
            self.oz = off[:, 2].reshape(col)
            const2 = None
            constH: Any = self.a
            for j in (0, 1):
                o = off[:, j].reshape(col)
                if j in self.active:
                    self.hor.append((self.active.index(j), o, normals[j]))
                else:
                    sq = (o - self.start3[j]) ** 2
                    const2 = sq if const2 is None else const2 + sq
                    constH = constH + self.start3[j] * normals[j]
            self.const2 = const2
            self.constH = constH

    def targets(self, set_points: np.ndarray) -> np.ndarray:
        """The targets (n, A) of the active axes: the set-point on a moving axis, the start
        on a held one."""
        full = np.broadcast_to(self.start3, (set_points.shape[0], 3)).copy()
        full[:, list(self.axes)] = set_points
        return full[:, list(self.active)]

    def full(self, values: np.ndarray, rest: float | np.ndarray) -> np.ndarray:
        """Values (..., A) of the active axes spread to (..., 3); ``rest`` elsewhere."""
        out = np.broadcast_to(np.asarray(rest, dtype=float),
                              (*values.shape[:-1], 3)).copy()
        out[..., list(self.active)] = values
        return out

    def _factor(self, p: np.ndarray) -> np.ndarray:
        """m q_i/(6 a z) at the positions p (..., A) of the active axes, shape (6, ...)."""
        if not self.vertical:  # the scale is folded into the offsets
            q = None
            for i, so, _ in self.hor:
                d = so - (self.scale * p[..., i])[None]
                d *= d
                if q is None:
                    q = d
                else:
                    q += d
            q += self.const2  # type: ignore[operator]
            return np.sqrt(q, out=q)  # type: ignore[call-overload]
        z = p[..., self.iz][None]
        q = self.oz - z
        q *= q
        for i, o, _ in self.hor:
            d = o - p[..., i][None]
            d *= d
            q += d
        if self.const2 is not None:
            q += self.const2
        np.sqrt(q, out=q)
        q *= self.ms / z
        return q

    def _numerator(self, p: np.ndarray, e: np.ndarray) -> np.ndarray:
        """N_i = z n_i·(a_cmd,x, a_cmd,y) + (n_i·(x, y) + a) G, G = g − a_cmd,z, shape (6, ...)."""
        if not self.vertical:  # G = g, z = z_0
            N = None
            for i, _, n in self.hor:
                A = self.z * e[..., i] + self.g * p[..., i]
                term = A[None] * n
                if N is None:
                    N = term
                else:
                    N += term
            N += self.constN  # type: ignore[operator]
            return N  # type: ignore[return-value]
        # N_i = Σ_j n_ij (z e_j + G x_j) + a G over the active horizontal axes j, the
        # held ones (e_j = 0, x_j = x_0j) folded into constH = a + Σ n_ij x_0j
        G = self.g - e[..., self.iz]
        z = p[..., self.iz]
        N = None
        for i, _, n in self.hor:
            A = z * e[..., i]
            A += G * p[..., i]
            term = A[None] * n
            if N is None:
                N = term
            else:
                N += term
        rest = self.constH * G[None]
        if N is None:
            return rest
        N += rest
        return N

    def tensions(self, p: np.ndarray, e: np.ndarray) -> np.ndarray:
        """t_i = m q_i/(6 a z) N_i at positions p (..., A) with commands e (..., A).

        Returns shape (6, ...), cable first (reductions over cables are then fast).
        """
        t = self._factor(p)
        t *= self._numerator(p, e)
        return t

    def extremes(self, p: np.ndarray,
                 commands: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Per-cable min and max of the tensions over several commands at one position.

        Since m q_i/(6 a z) > 0, they are that factor times the min and max of N_i.
        Returns two arrays (6, ...); the same array twice for a single command.
        """
        q = self._factor(p)
        if len(commands) == 1:
            q *= self._numerator(p, commands[0])
            return q, q
        low = self._numerator(p, commands[0])
        high = low.copy()
        for e in commands[1:]:
            N = self._numerator(p, e)
            np.minimum(low, N, out=low)
            np.maximum(high, N, out=high)
        low *= q
        high *= q
        return low, high


# --------------------------------------------------------------------------- exact kernels


def _phi1(lam: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(1 − e^{−λt})/λ = ∫_0^t e^{−λσ} dσ."""
    return -np.expm1(-lam * t) / lam


def _phi2(lam: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(t − φ1(t))/λ = ∫_0^t e^{−λ(t−σ)} σ dσ = (λt + expm1(−λt))/λ².

    The absolute rounding error is about ε t/λ, negligible next to the positions.
    """
    x = lam * t
    return (x + np.expm1(-x)) / (lam * lam)


def _psi(lam: np.ndarray, beta: np.ndarray, t: np.ndarray) -> np.ndarray:
    """∫_0^t e^{−λ(t−σ)} e^{−βσ} dσ = e^{−λt} (e^{(λ−β)t} − 1)/(λ − β), stably."""
    d = lam - beta
    dt = d * t
    small = np.abs(dt) < 1e-8
    ratio = np.where(small, t * (1.0 + 0.5 * dt),
                     np.expm1(np.where(small, 1.0, dt)) / np.where(small, 1.0, d))
    return np.exp(-lam * t) * ratio


def _reach(lam: np.ndarray, u: np.ndarray, s: np.ndarray, c: np.ndarray,
           tau: Any) -> tuple[np.ndarray, np.ndarray]:
    """u and s at tau with ṡ = c constant and u̇ = −λu + s, from (u, s)."""
    return u * np.exp(-lam * tau) + s * _phi1(lam, tau) + c * _phi2(lam, tau), s + c * tau


#: Sides of an evaluation at a discontinuity of a_cmd.
LEFT, RIGHT = "left", "right"


class _Kernel:
    """Exact step propagation of one semantics.

    A state is a tuple of arrays of shape (n, P, A), A the simulated axes, whose
    first member is u = x − x_d.  ``prepare`` returns a step context for a disturbance per unit
    mass ``delta`` held over a step of length ``h``; ``evaluate`` gives
    (u, v, s, [a_cmd per side]) at offsets ``tau`` in [0, h] from the step start,
    ``sides`` choosing the limit from the left or the right at a discontinuity
    of a_cmd; ``points`` lists the (tau, sides, mask) at which the tensions of a
    step are evaluated.
    """

    def __init__(self, model: _Model) -> None:
        self.lam = model.lam
        self.k = model.k

    #: Whether the refinement also searches the step after the one holding an extreme.
    refine_after = True

    def stored(self, state: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
        """The part of a state kept for the refinement."""
        return state

    def restored(self, kept: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
        """The state back from :meth:`stored`."""
        return kept

    def transient_points(self, h: float) -> list[float]:
        """Offsets evaluated, in the columns whose disturbance changed at the step start,
        to resolve the transient that the change starts."""
        return []

    def initial(self, u: np.ndarray) -> tuple[np.ndarray, ...]:
        raise NotImplementedError

    def prepare(self, state: tuple[np.ndarray, ...], delta: np.ndarray,
                h: Any) -> dict[str, Any]:
        raise NotImplementedError

    def evaluate(self, ctx: dict[str, Any], tau: Any,
                 sides: Sequence[str] = (RIGHT,)) -> tuple[Any, ...]:
        raise NotImplementedError

    def end(self, ctx: dict[str, Any], h: float) -> tuple[np.ndarray, ...]:
        raise NotImplementedError

    def points(self, ctx: dict[str, Any], h: float, first: bool,
               last: bool = False) -> list[tuple[Any, tuple[str, ...], Any]]:
        raise NotImplementedError

    @staticmethod
    def _events(te: np.ndarray, h: float, sides: tuple[str, ...]) -> list:
        pts = []
        hit = te <= h
        for j in range(te.shape[-1]):
            mask = hit[..., j]
            if mask.any():
                pts.append((np.where(mask, te[..., j], h)[..., None], sides, mask))
        return pts


class _Ideal(_Kernel):
    """Ideal sliding: exact reaching instant, then equivalent control on s = 0."""

    def initial(self, u):
        s = self.lam * u  # at rest
        return u, s, s == 0.0

    def prepare(self, state, delta, h):
        u, s, slid = state
        if slid.all():  # every column on s = 0: only the sliding solution is needed
            return {"all": True, "u": u, "slid": slid, "delta": delta, "te": None}
        sg = np.sign(s)
        c = -self.k * sg + delta
        te = np.where(slid, np.inf, np.abs(s) / (self.k - sg * delta))
        ue, _ = _reach(self.lam, u, s, c, np.minimum(te, h))
        return {"all": False, "u": u, "s": s, "slid": slid, "delta": delta, "sg": sg, "c": c,
                "te": te, "tsl": np.where(slid, 0.0, te), "usl": np.where(slid, u, ue)}

    def evaluate(self, ctx, tau, sides=(RIGHT,)):
        lam = self.lam
        if ctx["all"]:
            us = ctx["u"] * np.exp(-lam * tau)
            a = lam * lam * us - ctx["delta"]
            return us, -lam * us, np.zeros_like(us), [a for _ in sides]
        te = ctx["te"]
        after = ctx["slid"] | (tau >= te)          # sliding (right limit at te)
        ur, sr = _reach(lam, ctx["u"], ctx["s"], ctx["c"], tau)
        vr = sr - lam * ur
        us = ctx["usl"] * np.exp(-lam * np.maximum(tau - ctx["tsl"], 0.0))
        u = np.where(after, us, ur)
        v = np.where(after, -lam * us, vr)
        s = np.where(after, 0.0, sr)
        a_reach = -lam * vr - self.k * ctx["sg"]
        a_slide = lam * lam * us - ctx["delta"]
        out = []
        for side in sides:
            sl = after if side == RIGHT else ctx["slid"] | (tau > te)
            out.append(np.where(sl, a_slide, a_reach))
        return u, v, s, out

    def end(self, ctx, h):
        u, _, s, _ = self.evaluate(ctx, h, ())
        if ctx["all"]:
            return u, s, ctx["slid"]
        return u, s, ctx["slid"] | (h >= ctx["te"])

    def points(self, ctx, h, first, last=False):
        pts: list = [(0.5 * h, (RIGHT,), None), (h, (LEFT,), None)]
        if first:
            pts.append((0.0, (RIGHT,), None))
        if ctx["te"] is None:
            return pts
        return pts + self._events(ctx["te"], h, (LEFT, RIGHT))

    def transient_points(self, h):
        # a_cmd = −λẋ − d/m jumps where the disturbance changes: its right limit
        return [0.0]


class _BoundaryLayer(_Kernel):
    """sgn(s) replaced by sat(s/φ): exact entry into the layer, linear dynamics inside."""

    def __init__(self, model: _Model, width: float) -> None:
        super().__init__(model)
        self.phi = float(width)
        self.beta = self.k / self.phi

    def initial(self, u):
        s = self.lam * u
        return u, s, np.abs(s) <= self.phi

    def prepare(self, state, delta, h):
        u, s, inside = state
        if inside.all():  # every column inside the layer
            return {"all": True, "u": u, "s": s, "inside": inside, "delta": delta, "te": None,
                    "sinf": delta / self.beta}
        sg = np.sign(s)
        c = -self.k * sg + delta
        te = np.where(inside, np.inf, (np.abs(s) - self.phi) / (self.k - sg * delta))
        ue, _ = _reach(self.lam, u, s, c, np.minimum(te, h))
        return {"all": False, "u": u, "s": s, "inside": inside, "delta": delta, "sg": sg,
                "c": c, "te": te, "tl": np.where(inside, 0.0, te), "ul": np.where(inside, u, ue),
                "sl": np.where(inside, s, sg * self.phi), "sinf": delta / self.beta}

    def _layer(self, u0: np.ndarray, s0: np.ndarray, sinf: np.ndarray,
               dt: Any) -> tuple[np.ndarray, np.ndarray]:
        lam = self.lam
        ds = s0 - sinf
        s = sinf + ds * np.exp(-self.beta * dt)
        u = u0 * np.exp(-lam * dt) + sinf * _phi1(lam, dt) + ds * _psi(lam, self.beta, dt)
        return u, s

    def evaluate(self, ctx, tau, sides=(RIGHT,)):
        lam = self.lam
        if ctx["all"]:
            u, s = self._layer(ctx["u"], ctx["s"], ctx["sinf"], tau)
            v = s - lam * u
            a = -lam * v - self.k * (s / self.phi)
            return u, v, s, [a for _ in sides]
        layer = ctx["inside"] | (tau >= ctx["te"])
        uo, so = _reach(lam, ctx["u"], ctx["s"], ctx["c"], tau)
        ui, si = self._layer(ctx["ul"], ctx["sl"], ctx["sinf"], np.maximum(tau - ctx["tl"], 0.0))
        u = np.where(layer, ui, uo)
        s = np.where(layer, si, so)
        v = s - lam * u
        a = -lam * v - self.k * np.where(layer, si / self.phi, ctx["sg"])
        return u, v, s, [a for _ in sides]        # a_cmd is continuous

    def end(self, ctx, h):
        u, _, s, _ = self.evaluate(ctx, h, ())
        if ctx["all"]:
            return u, s, ctx["inside"]
        return u, s, ctx["inside"] | (h >= ctx["te"])

    def points(self, ctx, h, first, last=False):
        pts: list = [(0.5 * h, (RIGHT,), None), (h, (LEFT,), None)]
        if first:
            pts.append((0.0, (RIGHT,), None))
        if ctx["te"] is None:
            return pts
        return pts + self._events(ctx["te"], h, (RIGHT,))

    def transient_points(self, h):
        # inside the layer s relaxes to its new level with the time constants φ/k_j
        taus = {float(c / b) for c in (0.5, 1.0, 2.0, 3.0, 5.0, 8.0) for b in self.beta}
        return sorted(t for t in taus if t < h)


class _Sampled(_Kernel):
    """Zero-order hold: a_cmd from the state at the sample instant, held; exact parabola.

    One step is one sample.  At the step end the left limit is the held command
    and the right limit the next command, which depends on the state only.
    """

    # Within a sample a_cmd is held and only the position moves (a parabola), and both
    # one-sided limits at every sample instant are evaluated: the refinement searches
    # the sample holding each extreme only.
    refine_after = False

    def initial(self, u):
        v = np.zeros_like(u)
        return u, v, self.command(u, v)

    def stored(self, state):
        return state[:2]

    def restored(self, kept):
        u, v = kept
        return u, v, self.command(u, v)

    def command(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return -self.lam * v - self.k * np.sign(v + self.lam * u)

    def prepare(self, state, delta, h):
        u, v, a = state
        return {"u": u, "v": v, "a": a, "w": a + delta, "h": h}

    def evaluate(self, ctx, tau, sides=(RIGHT,)):
        v = ctx["v"] + ctx["w"] * tau
        u = ctx["u"] + ctx["v"] * tau
        u += (0.5 * ctx["w"]) * (tau * tau)
        held = ctx["a"]
        out = []
        for side in sides:
            if side == LEFT or np.all(tau < ctx["h"]):
                out.append(held)
            elif np.ndim(tau) == 0 and np.ndim(ctx["h"]) == 0:  # the step end
                nxt = self.command(u, v)
                ctx["end"] = (u, v, nxt)
                out.append(nxt)
            else:
                out.append(np.where(tau >= ctx["h"], self.command(u, v), held))
        return u, v, v + self.lam * u, out

    def end(self, ctx, h):
        if "end" in ctx:
            return ctx["end"]
        u, v, _, _ = self.evaluate(ctx, h, ())
        return u, v, self.command(u, v)

    def points(self, ctx, h, first, last=False):
        # at the horizon only the held command counts: the next one acts after it
        pts: list = [(h, (LEFT,) if last else (LEFT, RIGHT), None)]
        if first:
            pts.append((0.0, (RIGHT,), None))
        return pts


# --------------------------------------------------------------------------- policies


_SIGNS = r"([+-](?:,[+-])*)"
_CORNER_RE = re.compile(rf"^corner\({_SIGNS}\)$")
_FLIP_RE = re.compile(rf"^late_flip\({_SIGNS};([tr])=([0-9.eE+-]+)\)$")
_RANDOM_RE = re.compile(r"^random\((\d+)\)$")


def _signs_of(name: str, text: str) -> tuple[float, ...]:
    signs = tuple(float(c + "1") for c in text.split(","))
    if len(signs) not in (2, 3):
        raise ValueError(f"policy {name!r}: a corner has three signs (x, y, z), or two (x, y) "
                         "for x-y motion")
    return signs


def _parse_policy(name: str) -> tuple[str, tuple[float, ...], float]:
    """(kind, signs, parameter); kind is corner, flip_time, flip_distance, random or greedy.

    ``signs`` are those written in the name (two or three); empty for random and greedy.
    """
    text = name.replace(" ", "")
    if text == "greedy":
        return "greedy", (), 0.0
    if mt := _CORNER_RE.match(text):
        return "corner", _signs_of(name, mt[1]), 0.0
    if mt := _FLIP_RE.match(text):
        try:
            value = float(mt[3])
        except ValueError:
            value = -1.0
        if not 0.0 <= value <= 1.0:
            raise ValueError(f"policy {name!r}: the flip fraction must be in [0, 1]")
        kind = "flip_time" if mt[2] == "t" else "flip_distance"
        return kind, _signs_of(name, mt[1]), value
    if mt := _RANDOM_RE.match(text):
        return "random", (), float(int(mt[1]))
    forms = "; ".join(f.split()[0] for f in POLICY_FORMS)
    raise ValueError(f"unknown disturbance policy {name!r}; expected one of: {forms}")


def _signs_xyz(name: str, signs: tuple[float, ...], kind: str) -> tuple[float, float, float]:
    """The (x, y, z) signs of a corner name: two-sign names (x-y motion only) have d_z = 0."""
    if len(signs) == 3:
        return signs  # type: ignore[return-value]
    if len(signs) == 2 and kind == "xy":
        return (signs[0], signs[1], 0.0)
    raise ValueError(f"policy {name!r}: a {kind!r} motion needs three signs (x, y, z), e.g. "
                     f"{corner_name((1.0, -1.0, 1.0))}; two-sign names are for x-y motion")


def _parse_all(names: tuple[str, ...], kind: str) -> list[tuple[str, tuple[float, ...], float]]:
    """Parse and check every name for a motion ``kind``; signs are returned as (x, y, z)."""
    out = []
    for nm in names:
        pk, signs, value = _parse_policy(nm)
        if pk in ("corner", "flip_time", "flip_distance"):
            signs = _signs_xyz(nm, signs, kind)
        out.append((pk, signs, value))
    if sum(p[0] == "greedy" for p in out) > 1:
        raise ValueError("'greedy' is listed more than once")
    return out


class _Policies:
    """Signs of the disturbance of every (set-point, policy) column, per step."""

    def __init__(self, names: tuple[str, ...], model: _Model, u0: np.ndarray, seed: int,
                 n_decisions: int, grid: np.ndarray) -> None:
        self.names = names
        parsed = _parse_all(names, model.kind)
        act = list(model.active)
        A = len(act)
        n = u0.shape[0]
        P = len(names)
        self.fm = model.F / model.m
        self.signs = np.array([p[1] if p[1] else (0.0, 0.0, 0.0) for p in parsed],
                              dtype=float).reshape(P, 3)[:, act]
        kinds = [p[0] for p in parsed]
        self.flip_cols = np.array([i for i, kd in enumerate(kinds) if kd.startswith("flip")], int)
        by_time = np.array([kinds[i] == "flip_time" for i in self.flip_cols], dtype=bool)
        value = np.array([parsed[i][2] for i in self.flip_cols], dtype=float)
        # flip_time: the step index of the flip; flip_distance: the squared trigger radius
        self.flip_by_time = by_time
        self.flip_step = np.where(by_time, np.searchsorted(grid, (value - 1e-9) * grid[-1]),
                                  len(grid))
        radius = np.where(by_time, -1.0, value)[None, :] * np.linalg.norm(u0, axis=-1)[:, None]
        self.flip_radius2 = np.where(by_time[None, :], -1.0, radius**2)
        self.flipped = np.zeros((n, len(self.flip_cols)), dtype=bool)
        self.random_cols = np.array([i for i, p in enumerate(parsed) if p[0] == "random"], int)
        self.random_signs = np.empty((n_decisions, len(self.random_cols), A))
        for j, col in enumerate(self.random_cols):
            i = int(parsed[col][2])
            draws = np.empty((n_decisions, 3))
            # the (x, y) signal is the one of the x-y simulator; z comes from its own stream
            draws[:, :2] = np.random.default_rng([int(seed), i]).choice(
                [-1.0, 1.0], size=(n_decisions, 2))
            draws[:, 2] = np.random.default_rng([int(seed), i, 2]).choice(
                [-1.0, 1.0], size=n_decisions)
            self.random_signs[:, j, :] = draws[:, act]
        greedy = [i for i, p in enumerate(parsed) if p[0] == "greedy"]
        self.greedy_col = greedy[0] if greedy else None
        self.current = np.broadcast_to(self.signs, (n, P, A)).copy()

    def signs_at(self, step: int, u: np.ndarray, decision: int,
                 greedy: Callable[[], np.ndarray] | None,
                 track: bool) -> tuple[np.ndarray, np.ndarray]:
        """Signs (n, P, A) at a step start from the errors u (n, P, A), and (if ``track``)
        the columns (indices into P) in which some set-point's signs changed."""
        cur = self.current
        old = cur.copy() if track else cur
        fc = self.flip_cols
        if fc.size and not self.flipped.all():
            self.flipped |= (step >= self.flip_step)[None, :]
            if not self.flip_by_time.all():
                uf = u[:, fc, :]
                self.flipped |= (uf * uf).sum(axis=-1) <= self.flip_radius2
            base = self.signs[fc]
            cur[:, fc, :] = np.where(self.flipped[..., None], -base, base)
        if self.random_cols.size and decision >= 0:
            cur[:, self.random_cols, :] = self.random_signs[decision]
        if self.greedy_col is not None and greedy is not None:
            cur[:, self.greedy_col, :] = greedy()
        changed = np.flatnonzero(np.any(cur != old, axis=(0, 2))) if track else np.zeros(0, int)
        return cur, changed


# --------------------------------------------------------------------------- the core loop


class _StepStore:
    """Step starts (state, disturbance, t0, h) kept per column, for the refinement."""

    def __init__(self, shape: tuple[int, int], n_axes: int) -> None:
        self.shape = shape
        self.state: tuple[np.ndarray, ...] | None = None
        self.delta = np.zeros((*shape, n_axes))
        self.t0 = np.zeros(shape)
        self.h = np.zeros(shape)
        self.valid = np.zeros(shape, dtype=bool)

    def put(self, flat: np.ndarray, step: tuple[Any, ...]) -> None:
        state, delta, t0, h = step
        rows = self.shape[0] * self.shape[1]
        if self.state is None:
            self.state = tuple(np.zeros(x.shape, dtype=x.dtype) for x in state)
        for store, new in zip((*self.state, self.delta), (*state, delta), strict=True):
            store.reshape(rows, -1)[flat] = new.reshape(rows, -1)[flat]
        self.t0.reshape(-1)[flat] = t0
        self.h.reshape(-1)[flat] = h
        self.valid.reshape(-1)[flat] = True


class _Extreme:
    """Running minimum (sense +1) or maximum (sense −1) over cables and time, per column.

    For the refinement it keeps, per column, the start of the step in which the
    extreme was last found (``found``) and of the step after it (``after``): an
    extreme found at a step end may lie just inside the next step.
    """

    def __init__(self, shape: tuple[int, int], sense: int, n_axes: int,
                 keep_after: bool = True) -> None:
        self.sense = sense
        self.keep_after = keep_after
        self.value = np.full(shape, np.inf)  # sense * tension
        self.cable = np.zeros(shape, dtype=int)
        self.time = np.zeros(shape)
        self.hit = np.zeros(shape, dtype=bool)
        self.found = _StepStore(shape, n_axes)
        self.after = _StepStore(shape, n_axes)
        self.prev: tuple[Any, ...] | None = None
        self.prev_hit = self.hit

    def update(self, tension: np.ndarray, t: Any, mask: Any,
               cols: np.ndarray | None = None) -> None:
        """Fold in tensions of shape (6, n, P) at times t (scalar or (n, P, 1)).

        With ``cols``, the tensions are those of these columns only, (6, n, len(cols)).
        """
        val = tension.min(axis=0) if self.sense > 0 else -tension.max(axis=0)
        current = self.value if cols is None else self.value[:, cols]
        better = val < current
        if mask is not None:
            better &= mask
        if not better.any():
            return
        tt = np.asarray(t, dtype=float)
        if tt.ndim:
            tt = tt[..., 0]
        if cols is None:
            flat = np.flatnonzero(better)
            sub = tension.reshape(tension.shape[0], -1)[:, flat]
            self.value.reshape(-1)[flat] = val.reshape(-1)[flat]
            self.cable.reshape(-1)[flat] = (sub.argmin(axis=0) if self.sense > 0
                                            else sub.argmax(axis=0))
            self.time.reshape(-1)[flat] = (np.broadcast_to(tt, better.shape).reshape(-1)[flat]
                                           if tt.ndim else tt)
            self.hit.reshape(-1)[flat] = True
        else:
            cab = tension.argmin(axis=0) if self.sense > 0 else tension.argmax(axis=0)
            self.value[:, cols] = np.where(better, val, current)
            self.cable[:, cols] = np.where(better, cab, self.cable[:, cols])
            self.time[:, cols] = np.where(better, tt, self.time[:, cols])
            self.hit[:, cols] |= better

    def update_flat(self, tension: np.ndarray, t: np.ndarray, flat: np.ndarray) -> None:
        """Fold in tensions (6, m, 1) at times t (m, 1) of the flat columns ``flat``."""
        tens = tension[:, :, 0]
        val = tens.min(axis=0) if self.sense > 0 else -tens.max(axis=0)
        value = self.value.reshape(-1)
        better = val < value[flat]
        if not better.any():
            return
        idx = flat[better]
        value[idx] = val[better]
        sub = tens[:, better]
        target = val[better] if self.sense > 0 else -val[better]
        cab = np.zeros(idx.size, dtype=int)
        for i in range(sub.shape[0] - 1, -1, -1):
            cab[sub[i] == target] = i
        self.cable.reshape(-1)[idx] = cab
        self.time.reshape(-1)[idx] = t[:, 0][better]

    def record(self, state: tuple[np.ndarray, ...], delta: np.ndarray, t0: float,
               h: float) -> None:
        """Note the start of this step for the columns whose extreme moved during it.

        The step start is kept by reference; it is copied, with the next step's start,
        only for the columns whose extreme then stops moving (few per step).
        """
        step = (state, delta, t0, h)
        if self.prev is not None:
            settle = self.prev_hit & ~self.hit
            if settle.any():
                flat = np.flatnonzero(settle)
                self.found.put(flat, self.prev)
                if self.keep_after:
                    self.after.put(flat, step)
        self.prev = step
        self.prev_hit = self.hit
        self.hit = np.zeros_like(self.hit)

    def finish(self) -> None:
        """Copy the last noted step start for the columns still pending (no step after)."""
        if self.prev is not None and self.prev_hit.any():
            flat = np.flatnonzero(self.prev_hit)
            self.found.put(flat, self.prev)
            self.after.valid.reshape(-1)[flat] = False
        self.prev = None

    @property
    def tension(self) -> np.ndarray:
        return self.value if self.sense > 0 else -self.value


Observer = Callable[[int, float, float, dict[str, Any], np.ndarray], None]


def _make_kernel(model: _Model, semantics: str, layer_width: float | None) -> _Kernel:
    if semantics == "ideal":
        return _Ideal(model)
    if semantics == "boundary_layer":
        return _BoundaryLayer(model, float(layer_width))  # type: ignore[arg-type]
    return _Sampled(model)


@dataclass(frozen=True)
class _Schedule:
    """The integration grid and the random policies' decision index at each step start."""

    grid: np.ndarray
    decision: np.ndarray  # (K,) int: decision index of step k, -1 if no new draw
    interval: float


def _schedule(semantics: str, horizon: float, sample_time: float | None, n_steps: int | None,
              decision_interval: float | None, names: tuple[str, ...]) -> _Schedule:
    """Grid of exact steps.  ``"sampled"``: the sample instants.  Otherwise ``n_steps``
    equal steps, with the time-triggered flips and the decision instants added as step
    boundaries so that no policy depends on the step size."""
    di = horizon / _DEFAULT_DECISIONS if decision_interval is None else float(decision_interval)
    if not (di > 0 and math.isfinite(di)):
        raise ValueError(f"decision_interval must be > 0, got {decision_interval!r}")
    parsed = [_parse_policy(nm) for nm in names]
    if semantics == "sampled":
        T = float(sample_time)  # type: ignore[arg-type]
        count = max(1, math.ceil(horizon / T - 1e-9))
        grid = np.minimum(np.arange(count + 1) * T, horizon)
        grid[-1] = horizon
    else:
        steps = _DEFAULT_STEPS if n_steps is None else int(n_steps)
        if steps < 1:
            raise ValueError(f"n_steps must be >= 1, got {n_steps}")
        extra = [p[2] * horizon for p in parsed if p[0] == "flip_time"]
        if any(p[0] == "random" for p in parsed):
            extra += list(np.arange(1, math.ceil(horizon / di)) * di)
        pts = np.sort(np.concatenate([np.linspace(0.0, horizon, steps + 1), extra]))
        keep = np.concatenate([[True], np.diff(pts) > 1e-9 * horizon])
        grid = pts[keep]
        grid[-1] = horizon
        if grid.size > 2 and grid[-1] - grid[-2] <= 1e-9 * horizon:
            grid = np.delete(grid, -2)
    index = np.floor(grid[:-1] / di + 1e-9).astype(int)
    new = np.concatenate([[True], index[1:] != index[:-1]])
    return _Schedule(grid=grid, decision=np.where(new, index, -1), interval=di)


def _run(model: _Model, kernel: _Kernel, set_points: np.ndarray, policies: _Policies,
         schedule: _Schedule, refine: int,
         observer: Observer | None = None) -> tuple[_Extreme, _Extreme]:
    """Integrate every (set-point, policy) column over the grid; track the tension extremes.

    ``set_points`` are the targets of the simulated axes, shape (n, A): the set-point
    on a moving axis, the start on a held one.
    """
    n, A = set_points.shape
    P = len(policies.names)
    target = set_points[:, None, :]
    u = np.broadcast_to(model.start - set_points, (P, n, A)).transpose(1, 0, 2).copy()
    state = kernel.initial(u)
    lo = _Extreme((n, P), +1, A, kernel.refine_after)
    hi = _Extreme((n, P), -1, A, kernel.refine_after)
    corners = model.corners
    C = corners.shape[0]
    corner_delta = np.broadcast_to(corners * policies.fm, (n, C, A))
    g = policies.greedy_col

    def extremes(ctx: dict[str, Any], tau: Any,
                 sides: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        uu, _, _, commands = kernel.evaluate(ctx, tau, sides)
        return model.extremes(target + uu, commands)

    grid = schedule.grid
    for step in range(len(grid) - 1):
        t0 = float(grid[step])
        h = float(grid[step + 1] - grid[step])
        transient = kernel.transient_points(h) if step > 0 else []

        def greedy_choice(state: tuple[np.ndarray, ...] = state, h: float = h) -> np.ndarray:
            # exact one-step look-ahead of the corners from the greedy column's state
            sub = tuple(np.broadcast_to(x[:, g:g + 1, :], (n, C, A)) for x in state)
            ctx = kernel.prepare(sub, corner_delta, h)
            worst = np.full((n, C), np.inf)
            look = kernel.points(ctx, h, False) + [(t, (RIGHT,), None)
                                                   for t in kernel.transient_points(h)]
            for tau, sides, mask in look:
                tmin = extremes(ctx, tau, sides)[0].min(axis=0)
                worst = np.minimum(worst, tmin if mask is None else np.where(mask, tmin, np.inf))
            return corners[worst.argmin(axis=1)]

        decision = int(schedule.decision[step])
        signs, changed = policies.signs_at(step, state[0], decision,
                                           greedy_choice if g is not None else None,
                                           bool(transient))
        delta = signs * policies.fm
        ctx = kernel.prepare(state, delta, h)
        if observer is not None:
            observer(step, t0, h, ctx, signs)
        for tau, sides, mask in kernel.points(ctx, h, step == 0, step == len(grid) - 2):
            tt = t0 + np.asarray(tau)
            tmin, tmax = extremes(ctx, tau, sides)
            lo.update(tmin, tt, mask)
            hi.update(tmax, tt, mask)
        if changed.size:
            # the disturbance changed at the step start in these columns
            sub = {key: (val[:, changed] if isinstance(val, np.ndarray) and val.ndim == 3
                         else val) for key, val in ctx.items()}
            for tau in transient:
                tmin, tmax = extremes(sub, tau, (RIGHT,))
                lo.update(tmin, t0 + tau, None, changed)
                hi.update(tmax, t0 + tau, None, changed)
        kept = kernel.stored(state)
        lo.record(kept, delta, t0, h)
        hi.record(kept, delta, t0, h)
        state = kernel.end(ctx, h)

    lo.finish()
    hi.finish()
    if refine > 0:
        for ext in (lo, hi):
            _refine(ext, kernel, model, set_points, refine)
    return lo, hi


_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def _refine(ext: _Extreme, kernel: _Kernel, model: _Model, set_points: np.ndarray,
            refine: int, iterations: int = 12) -> None:
    """Refine each column's extreme near where it was found.

    The step in which it was found and the step after it are evaluated at
    ``refine`` uniform offsets plus geometric ones near the step start (where
    transients begin); then a golden-section search runs on the bracket around the
    best offset.  The extreme only ever moves to a value actually attained.  The
    work is done on the flat list of the columns concerned.
    """
    n, P = ext.value.shape
    rows = n * P
    A = set_points.shape[1]
    pick = 0 if ext.sense > 0 else 1
    fracs = np.unique(np.concatenate([np.geomspace(1e-4, 0.5 / (refine + 1), 6),
                                      np.linspace(0.0, 1.0, refine + 2)[1:-1]]))
    edges = np.concatenate([[0.0], fracs, [1.0]])

    def columns(store: _StepStore, flat: np.ndarray) -> tuple[Any, ...]:
        state = tuple(x.reshape(rows, -1)[flat][:, None, :] for x in store.state)  # type: ignore[union-attr]
        delta = store.delta.reshape(rows, A)[flat][:, None, :]
        return state, delta, store.t0.reshape(-1)[flat][:, None], store.h.reshape(-1)[flat][:, None]

    def signed(ctx: dict[str, Any], tau: np.ndarray,
               target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        uu, _, _, (a,) = kernel.evaluate(ctx, tau[..., None], (RIGHT,))
        tens = model.extremes(target + uu, [a])[pick]
        return tens, (tens.min(axis=0) if ext.sense > 0 else -tens.max(axis=0))

    best_val = np.full(rows, np.inf)
    best_idx = np.zeros(rows, dtype=int)
    best_after = np.zeros(rows, dtype=bool)
    for store, is_after in ((ext.found, False), (ext.after, True)):
        if store.state is None or not store.valid.any():
            continue
        flat = np.flatnonzero(store.valid)
        state, delta, t0, h = columns(store, flat)
        target = set_points[flat // P][:, None, :]
        ctx = kernel.prepare(kernel.restored(state), delta, h[..., None])
        for i, frac in enumerate(fracs):
            tau = frac * h
            tens, val = signed(ctx, tau, target)
            ext.update_flat(tens, t0 + tau, flat)
            better = val[:, 0] < best_val[flat]
            best_val[flat] = np.where(better, val[:, 0], best_val[flat])
            best_idx[flat] = np.where(better, i + 1, best_idx[flat])
            best_after[flat] = np.where(better, is_after, best_after[flat])
    if iterations <= 0:
        return
    # golden-section search on [edges[i - 1], edges[i + 1]] of the chosen step
    for store, is_after in ((ext.found, False), (ext.after, True)):
        if store.state is None:
            continue
        flat = np.flatnonzero(np.isfinite(best_val) & (best_after == is_after)
                              & store.valid.reshape(-1))
        if not flat.size:
            continue
        state, delta, t0, h = columns(store, flat)
        target = set_points[flat // P][:, None, :]
        ctx = kernel.prepare(kernel.restored(state), delta, h[..., None])
        idx = best_idx[flat][:, None]
        a = edges[np.maximum(idx - 1, 0)]
        b = edges[np.minimum(idx + 1, len(edges) - 1)]

        def value(frac: np.ndarray, ctx: dict[str, Any] = ctx, h: np.ndarray = h,
                  t0: np.ndarray = t0, target: np.ndarray = target,
                  flat: np.ndarray = flat) -> np.ndarray:
            tens, val = signed(ctx, frac * h, target)
            ext.update_flat(tens, t0 + frac * h, flat)
            return val

        c = b - _GOLDEN * (b - a)
        d = a + _GOLDEN * (b - a)
        fc, fd = value(c), value(d)
        for _ in range(iterations):
            left = fc < fd  # keep [a, d]
            a = np.where(left, a, c)
            b = np.where(left, d, b)
            c_new = np.where(left, b - _GOLDEN * (b - a), d)
            d_new = np.where(left, c, a + _GOLDEN * (b - a))
            fp = value(np.where(left, c_new, d_new))
            fc, fd = np.where(left, fp, fd), np.where(left, fc, fp)
            c, d = c_new, d_new


# --------------------------------------------------------------------------- public API


def _validate(problem: Problem, semantics: str, layer_width: float | None,
              sample_time: float | None, horizon: float | None) -> tuple[_Model, float]:
    model = _Model(problem)
    if semantics not in SEMANTICS:
        raise ValueError(f"semantics must be one of {SEMANTICS}, got {semantics!r}")
    if semantics == "boundary_layer" and not (layer_width is not None and layer_width > 0):
        raise ValueError(f"semantics 'boundary_layer' needs layer_width > 0, got {layer_width!r}")
    if semantics == "sampled" and not (sample_time is not None and sample_time > 0):
        raise ValueError(f"semantics 'sampled' needs sample_time > 0, got {sample_time!r}")
    if np.any(model.F / model.m >= model.k):  # pragma: no cover - k = F/m + eta, eta > 0
        raise ValueError("the switching gain k must exceed F/m")
    hz = 6.0 / float(np.min(model.lam[model.moving])) if horizon is None else float(horizon)
    if not (hz > 0 and math.isfinite(hz)):
        raise ValueError(f"horizon must be a finite number > 0, got {horizon!r}")
    return model, hz


def _as_set_points(model: _Model, set_points: Any) -> np.ndarray:
    """Set-points as an (n, d) array; (n,) is accepted for one-axis motions."""
    d = model.dimension
    arr = np.asarray(set_points, dtype=float)
    if d == 1 and arr.ndim <= 1:
        arr = arr.reshape(-1, 1)
    elif arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != d:
        also = " or (n,)" if d == 1 else ""
        raise ValueError(f"set_points must have shape (n, {d}){also} for motion.kind "
                         f"{model.kind!r}, got {np.shape(set_points)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("set_points must be finite")
    if 2 in model.axes and np.any(arr[:, model.axes.index(2)] <= 0):
        raise ValueError("depth set-points z_d must be > 0 (z points down from the base plane)")
    return arr


def simulate(problem: Problem, set_points: Any, *, semantics: str = "ideal",
             layer_width: float | None = None, sample_time: float | None = None,
             policies: Sequence[str] | None = None, seed: int = 0,
             horizon: float | None = None, threshold: float = 0.0,
             n_steps: int | None = None, decision_interval: float | None = None,
             refine: int = _DEFAULT_REFINE, chunk_size: int = 1024) -> SimulationResult:
    """Simulate the closed loop to each set-point under every policy; report the worst tensions.

    Parameters
    ----------
    problem : Problem
        Robot, controller (λ, η per axis), force bounds and motion (any kind).
    set_points : array_like (n, d)
        Set-points of the motion, one coordinate per moving axis
        (``problem.motion.axes``; d = ``problem.motion.dimension``): (x_d, y_d) for
        ``"xy"`` (at the start depth), (x_d, y_d, z_d) for ``"xyz"``, x_d, y_d or z_d
        for the one-axis kinds, for which shape (n,) is accepted too (m).  Depths must
        be > 0.
    semantics : {"ideal", "boundary_layer", "sampled"}
        Meaning of the switching term (module docstring).
    layer_width : float, optional
        φ > 0 (m/s), required for ``"boundary_layer"``.
    sample_time : float, optional
        T > 0 (s), required for ``"sampled"``; it is also the integration step.
    policies : sequence of str, optional
        Disturbance policy names (:data:`POLICY_FORMS`); default
        ``default_policies(problem=problem)``.
    seed : int
        Seed of the random bang-bang policies.
    horizon : float, optional
        Simulated duration (s); default 6/min(λ) over the moving axes.
    threshold : float
        A tension below this (N) is a failure.
    n_steps : int, optional
        Exact integration steps of the horizon for ``"ideal"`` and ``"boundary_layer"``
        (default 120); ignored by ``"sampled"`` (steps of T).
    decision_interval : float, optional
        Interval between redraws of the random policies (s); default horizon/120,
        rounded to a whole number of steps.
    refine : int
        Uniform evaluation points per step in the refinement of each extreme
        (0: no refinement).
    chunk_size : int
        Set-points simulated together (memory and cache only: results do not depend
        on it).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        On set-points of the wrong shape or a depth <= 0, an unknown semantics or
        policy, or a missing or non-positive semantics parameter.
    """
    model, hz = _validate(problem, semantics, layer_width, sample_time, horizon)
    pts = _as_set_points(model, set_points)
    names = default_policies(problem=problem) if policies is None else tuple(policies)
    if not names:
        raise ValueError("at least one policy is needed")
    _parse_all(names, model.kind)
    sched = _schedule(semantics, hz, sample_time, n_steps, decision_interval, names)
    K = len(sched.grid) - 1
    kernel = _make_kernel(model, semantics, layer_width)
    chunk = max(1, int(chunk_size))
    targets = model.targets(pts)
    parts = []
    for first in range(0, pts.shape[0], chunk):
        # set-points are independent (the random signals are shared): chunks only keep
        # the working arrays small
        block = targets[first:first + chunk]
        pol = _Policies(names, model, model.start - block, seed,
                        int(sched.decision.max()) + 1, sched.grid)
        lo, hi = _run(model, kernel, block, pol, sched, int(refine))
        parts.append((lo.tension, lo.cable, lo.time, hi.tension, hi.cable, hi.time))
    pmin, cmin, tmin, pmax, cmax, tmax = (np.concatenate([p[i] for p in parts]) if parts
                                          else np.zeros((0, len(names)))
                                          for i in range(6))
    rows = np.arange(pts.shape[0])
    jmin = pmin.argmin(axis=1).astype(int)
    jmax = pmax.argmax(axis=1).astype(int)
    min_t = pmin[rows, jmin]
    return SimulationResult(
        set_points=pts, min_tension=min_t, cable=cmin[rows, jmin].astype(int) + 1,
        time=tmin[rows, jmin], policy=tuple(names[j] for j in jmin),
        max_tension=pmax[rows, jmax], max_cable=cmax[rows, jmax].astype(int) + 1,
        max_time=tmax[rows, jmax], max_policy=tuple(names[j] for j in jmax),
        safe=min_t >= threshold, policy_min_tension=pmin, policy_max_tension=pmax,
        semantics=semantics,
        layer_width=float(layer_width) if semantics == "boundary_layer" else None,
        sample_time=float(sample_time) if semantics == "sampled" else None,
        horizon=hz, policies=names, seed=int(seed), threshold=float(threshold), n_steps=K,
        decision_interval=sched.interval, refine=int(refine), kind=model.kind)


def trajectory(problem: Problem, set_point: Any, policy: str | None = None, *,
               semantics: str = "ideal", layer_width: float | None = None,
               sample_time: float | None = None, seed: int = 0,
               horizon: float | None = None, n_steps: int | None = None,
               decision_interval: float | None = None,
               times: Any = None) -> Trajectory:
    """One closed-loop run of :func:`simulate`'s integrator, sampled at ``times``.

    Parameters
    ----------
    problem, semantics, layer_width, sample_time, seed, horizon, n_steps, decision_interval
        As for :func:`simulate`.
    set_point : array_like (d,)
        One set-point of the motion (a number for the one-axis kinds) (m).
    policy : str, optional
        One disturbance policy name; default the first corner of
        ``default_policies(problem=problem)`` (``"corner(+,+)"`` for x-y motion
        without F_z).
    times : array_like, optional
        Times in [0, horizon] (s); default 2001 equally spaced times.

    Returns
    -------
    Trajectory
    """
    model, hz = _validate(problem, semantics, layer_width, sample_time, horizon)
    point = np.asarray(set_point, dtype=float)
    if point.size != model.dimension:
        raise ValueError(f"set_point must have {model.dimension} coordinate(s) for motion.kind "
                         f"{model.kind!r}, got {np.shape(set_point)}")
    pd = model.targets(_as_set_points(model, point.reshape(1, -1)))
    name = default_policies(problem=problem)[0] if policy is None else policy
    _parse_all((name,), model.kind)
    ts = np.linspace(0.0, hz, 2001) if times is None else np.sort(np.asarray(times, float))
    if ts.size and (ts[0] < 0 or ts[-1] > hz * (1 + 1e-12)):
        raise ValueError("times must lie in [0, horizon]")
    sched = _schedule(semantics, hz, sample_time, n_steps, decision_interval, (name,))
    grid = sched.grid
    kernel = _make_kernel(model, semantics, layer_width)
    pol = _Policies((name,), model, model.start - pd, seed, int(sched.decision.max()) + 1,
                    grid)
    T = ts.size
    A = len(model.active)
    out = {key: np.full((T, A), np.nan) for key in ("u", "v", "a", "d", "s")}
    reach = np.full(A, np.nan)
    s_init = kernel.lam * (model.start - pd[0])
    reach[s_init == 0.0] = 0.0
    last = len(grid) - 2

    def observe(step: int, t0: float, h: float, ctx: dict[str, Any], signs: np.ndarray) -> None:
        stop = t0 + h
        sel = (ts >= t0) & ((ts < stop) | (step == last))
        for i in np.flatnonzero(sel):
            uu, vv, ss, (aa,) = kernel.evaluate(ctx, np.array(ts[i] - t0), (RIGHT,))
            for key, val in zip("uvas", (uu, vv, aa, ss), strict=True):
                out[key][i] = val[0, 0]
            out["d"][i] = signs[0, 0] * model.F
        if isinstance(kernel, (_Ideal, _BoundaryLayer)):
            if ctx["te"] is None:
                return
            te = ctx["te"][0, 0]
            new = np.isnan(reach) & (te <= h)
            reach[new] = t0 + te[new]
        else:
            s_now = ctx["v"][0, 0] + kernel.lam * ctx["u"][0, 0]
            new = np.isnan(reach) & (np.sign(s_now) != np.sign(s_init))
            reach[new] = t0

    _run(model, kernel, pd, pol, sched, 0, observer=observe)
    pos = pd[0] + out["u"]
    tension = model.tensions(pos[:, None, :], out["a"][:, None, :])[:, :, 0].T
    return Trajectory(times=ts, position_xyz=model.full(pos, model.start3),
                      velocity_xyz=model.full(out["v"], 0.0),
                      command_xyz=model.full(out["a"], 0.0),
                      disturbance_xyz=model.full(out["d"], 0.0),
                      surface_xyz=model.full(out["s"], 0.0), tension=tension,
                      reaching_time_xyz=model.full(reach, 0.0), policy=name,
                      semantics=semantics,
                      layer_width=float(layer_width) if semantics == "boundary_layer" else None,
                      sample_time=float(sample_time) if semantics == "sampled" else None,
                      horizon=hz, kind=model.kind)


def _shoelace(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _bisect(run: Callable[[np.ndarray, np.ndarray | None], SimulationResult], caps: np.ndarray,
            tolerance: float, start_fails: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bisect, on every ray at once, the distance in [0, cap] at which it first fails.

    ``run(r, rays)`` simulates distance r[i] on ray rays[i] (all rays if None).
    Returns the safe ends, whether each ray never fails up to its cap, and the
    failing ends (the caps for rays that never fail).
    """
    n = caps.size
    lo = np.zeros(n)
    hi = np.zeros(n) if start_fails else caps.astype(float).copy()
    never = np.zeros(n, dtype=bool) if start_fails else run(hi, None).safe.copy()
    while True:
        open_ = np.flatnonzero(~never & (hi - lo > tolerance))
        if not open_.size:
            break
        mid = 0.5 * (lo[open_] + hi[open_])
        safe = run(mid, open_).safe
        lo[open_] = np.where(safe, mid, lo[open_])
        hi[open_] = np.where(safe, hi[open_], mid)
    return np.where(never, caps, lo), never, np.where(never, caps, hi)


def _simulation_sentence(res: SimulationResult, threshold: float, seed: int) -> str:
    names = res.policies
    return (f"each set-point simulated exactly ({res.semantics_description}, horizon "
            f"{res.horizon:g} s, {res.n_steps} steps, threshold {threshold:g} N) under "
            f"{len(names)} disturbance policies ({', '.join(names)}; seed {seed})")


def simulated_safe_boundary(problem: Problem, *, n_rays: int = 64, semantics: str = "ideal",
                            layer_width: float | None = None,
                            sample_time: float | None = None,
                            policies: Sequence[str] | None = None, seed: int = 0,
                            horizon: float | None = None, threshold: float = 0.0,
                            n_steps: int | None = None,
                            decision_interval: float | None = None,
                            refine: int = _DEFAULT_REFINE, tolerance: float = 1e-4,
                            r_max: float | None = None,
                            depth: float | None = None) -> SafeBoundary:
    """Estimate the simulated-safe set of set-points by bisection along rays from the start.

    On ray θ the set-point p0 + r(cos θ, sin θ) (p0 = (x0, y0); for ``"xyz"``
    motion with z_d = ``depth``) is simulated (under every policy) and r is
    bisected, all rays at once, to the distance at which it first fails.

    Parameters
    ----------
    problem, semantics, layer_width, sample_time, policies, seed, horizon, threshold,
    n_steps, decision_interval, refine
        As for :func:`simulate`.  The motion must be ``"xy"`` or ``"xyz"`` (one-axis
        motions: :func:`simulated_safe_interval`).
    n_rays : int
        Number of equally spaced ray directions, starting at θ = 0.
    tolerance : float
        Stop when every bracket is narrower than this (m).
    r_max : float, optional
        Cap of the radius search (m); default 2 × base_half_edge.
    depth : float, optional
        ``"xyz"`` only: the depth z_d > 0 of the slice (m); default the start depth.

    Returns
    -------
    SafeBoundary
        Radii are the safe ends of the final brackets (a conservative estimate
        within ``tolerance``, if the star-shaped assumption holds).
    """
    kind = problem.motion.kind
    if kind not in ("xy", "xyz"):
        raise ValueError(f"simulated_safe_boundary needs motion.kind 'xy' or 'xyz', got "
                         f"{kind!r}; use simulated_safe_interval for one-axis motions")
    if kind == "xy" and depth is not None:
        raise ValueError("depth is for 'xyz' motion; x-y motion stays at the start depth")
    z = float(problem.motion.depth if depth is None else depth)
    if not (z > 0 and math.isfinite(z)):
        raise ValueError(f"depth must be a finite number > 0, got {depth!r}")
    if n_rays < 3:
        raise ValueError(f"n_rays must be >= 3, got {n_rays}")
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance}")
    cap = 2.0 * problem.robot.base_half_edge if r_max is None else float(r_max)
    p0 = np.array(problem.motion.start[:2], dtype=float)
    theta = 2.0 * np.pi * np.arange(n_rays) / n_rays
    direction = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    kw: dict[str, Any] = {"semantics": semantics, "layer_width": layer_width,
                          "sample_time": sample_time, "policies": policies, "seed": seed,
                          "horizon": horizon, "threshold": threshold, "n_steps": n_steps,
                          "decision_interval": decision_interval, "refine": refine}

    def points(xy: np.ndarray) -> np.ndarray:
        return xy if kind == "xy" else np.c_[xy, np.full(len(xy), z)]

    def run(r: np.ndarray, rays: np.ndarray | None = None) -> SimulationResult:
        d = direction if rays is None else direction[rays]
        return simulate(problem, points(p0 + r[:, None] * d), **kw)

    start_fails = not bool(simulate(problem, points(p0[None, :]), **kw).safe[0])
    radii, never, fail_r = _bisect(run, np.full(n_rays, cap), tolerance, start_fails)
    vertices = p0 + radii[:, None] * direction
    safe_side = run(radii)
    fail_side = run(fail_r)
    # spot check of the star-shaped assumption inside the estimated radius
    inside = np.concatenate([f * radii for f in _STAR_CHECK])
    checked = run(inside, np.tile(np.arange(n_rays), len(_STAR_CHECK)))
    violations = (~checked.safe).reshape(len(_STAR_CHECK), n_rays).any(axis=0)
    fractions = ", ".join(f"{f:g}" for f in _STAR_CHECK)
    where = "" if kind == "xy" else f" in the slice z_d = {z:g} m of the x-y-z motion"
    method = (f"bisection of the failure distance on {n_rays} rays from the start{where}, all "
              f"rays at once, to a bracket width <= {tolerance:g} m, radius capped at {cap:g} "
              f"m; {_simulation_sentence(safe_side, threshold, seed)}; radius = safe end of "
              f"the bracket; area = shoelace area of the ray polygon; star shape spot-checked "
              f"at {fractions} of each radius ({int(violations.sum())} rays violate it)")
    return SafeBoundary(
        angles=theta, radii=radii, vertices=vertices, area=_shoelace(vertices),
        never_fails=never, start_fails=start_fails, r_max=cap, tolerance=float(tolerance),
        method=method,
        star_shaped_assumption=("the simulated-safe set is assumed star-shaped about the "
                                "start: on each ray every set-point closer than the first "
                                "failure is safe (spot-checked only, see star_violations)"),
        star_violations=violations,
        safe_side=safe_side, fail_side=fail_side, depth=z)


def _interval_caps(problem: Problem, max_distance: Any) -> tuple[float, float]:
    """Distances (below, above the start) at which the interval search stops."""
    motion = problem.motion
    axis = motion.axes[0]
    if max_distance is None:
        if axis == 2:
            below, above = motion.depth, _DEPTH_CAP
        else:
            below = above = 2.0 * problem.robot.base_half_edge
    elif np.ndim(max_distance) == 0:
        below = above = float(max_distance)
    else:
        below, above = (float(v) for v in max_distance)
    if not (below >= 0 and above >= 0 and math.isfinite(below) and math.isfinite(above)):
        raise ValueError(f"max_distance must be finite and >= 0, got {max_distance!r}")
    if axis == 2:  # stay below the base (z_d >= MIN_DEPTH) and within the depth range
        zmin, zmax = motion.depth_range
        below = min(below, motion.depth - max(MIN_DEPTH, zmin))
        above = min(above, zmax - motion.depth)
    return max(below, 0.0), max(above, 0.0)


def simulated_safe_interval(problem: Problem, *, semantics: str = "ideal",
                            layer_width: float | None = None,
                            sample_time: float | None = None,
                            policies: Sequence[str] | None = None, seed: int = 0,
                            horizon: float | None = None, threshold: float = 0.0,
                            n_steps: int | None = None,
                            decision_interval: float | None = None,
                            refine: int = _DEFAULT_REFINE, tolerance: float = 1e-4,
                            max_distance: float | tuple[float, float] | None = None
                            ) -> SafeInterval:
    """Estimate the simulated-safe set-points of a one-axis motion by bisection.

    The set-points x_0 − r and x_0 + r on the moving axis are simulated (under every
    policy) and r is bisected on both sides at once to where each first fails.

    Parameters
    ----------
    problem, semantics, layer_width, sample_time, policies, seed, horizon, threshold,
    n_steps, decision_interval, refine
        As for :func:`simulate`.  The motion must be ``"x"``, ``"y"`` or ``"z"``.
    tolerance : float
        Stop when both brackets are narrower than this (m).
    max_distance : float or (float, float), optional
        Cap of the search below and above the start (m); default 2 × base_half_edge
        for x and y.  For z the default is 10 m down and up to the depth
        max(1e-3, depth_range[0]) (z points down: "lower" is up, toward the base),
        and any cap is clipped to those depths and to ``depth_range``.  For pure z
        motion with F_x = F_y = 0 the paper (Eq. 33) finds every depth safe when
        η ≤ g − 3F_z/m, so a side may well never fail: that is reported, not hidden.

    Returns
    -------
    SafeInterval
    """
    kind = problem.motion.kind
    if kind not in ("x", "y", "z"):
        raise ValueError(f"simulated_safe_interval needs a one-axis motion ('x', 'y' or 'z'), "
                         f"got {kind!r}; use simulated_safe_boundary")
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance}")
    axis = problem.motion.axes[0]
    x0 = float(problem.motion.start[axis])
    below, above = _interval_caps(problem, max_distance)
    caps = np.array([below, above])
    sign = np.array([-1.0, 1.0])
    kw: dict[str, Any] = {"semantics": semantics, "layer_width": layer_width,
                          "sample_time": sample_time, "policies": policies, "seed": seed,
                          "horizon": horizon, "threshold": threshold, "n_steps": n_steps,
                          "decision_interval": decision_interval, "refine": refine}

    def run(r: np.ndarray, sides: np.ndarray | None = None) -> SimulationResult:
        s = sign if sides is None else sign[sides]
        return simulate(problem, x0 + s * r, **kw)

    start_fails = not bool(simulate(problem, [x0], **kw).safe[0])
    reach, never, fail_r = _bisect(run, caps, tolerance, start_fails)
    safe_side = run(reach)
    fail_side = run(fail_r)
    inside = np.concatenate([f * reach for f in _STAR_CHECK])
    checked = run(inside, np.tile(np.arange(2), len(_STAR_CHECK)))
    violations = (~checked.safe).reshape(len(_STAR_CHECK), 2).any(axis=0)
    lower, upper = x0 - reach[0], x0 + reach[1]
    name = _AXIS_NAMES[axis]
    fractions = ", ".join(f"{f:g}" for f in _STAR_CHECK)

    def side(label: str, i: int) -> str:
        if start_fails:
            return f"{label}: the start fails"
        if never[i]:
            return f"{label}: never failed up to its cap (a floor, not a boundary)"
        return (f"{label}: safe at {x0 + sign[i] * reach[i]:g} m, fails at "
                f"{x0 + sign[i] * fail_r[i]:g} m")

    words = ("up, toward the base", "down") if axis == 2 else ("-", "+")
    method = (f"bisection of the failure distance along {name} from the start {name}0 = "
              f"{x0:g} m in the {words[0]} and the {words[1]} direction at once, to a bracket "
              f"width <= {tolerance:g} m, capped at {below:g} m and {above:g} m "
              f"({name}_d in [{x0 - below:g}, {x0 + above:g}] m); "
              f"{_simulation_sentence(safe_side, threshold, seed)}; {side('lower side', 0)}; "
              f"{side('upper side', 1)}; interval assumption spot-checked at {fractions} of "
              f"each side's distance ({int(violations.sum())} sides violate it)")
    if axis == 2:
        m = problem.robot.mass
        g = problem.robot.gravity
        fz = problem.disturbance.force[2]
        eta = problem.controller.reaching_rate[2]
        bound = g - 3.0 * fz / m
        holds = "holds" if eta <= bound else "does not hold"
        lateral = ("F_x = F_y = 0" if problem.disturbance.force[0] == 0
                   and problem.disturbance.force[1] == 0 else
                   "here F_x, F_y > 0, which the paper's pure-z bound does not cover")
        method += (f"; paper Eq. 33: for pure z motion with F_x = F_y = 0 every depth is safe "
                   f"when eta_z <= g - 3F_z/m = {bound:g} m/s^2 (eta_z = {eta:g}: it {holds}; "
                   f"{lateral}), so the search is capped and a side that never failed shows "
                   f"only that no failure was found up to its cap")
    return SafeInterval(
        axis=axis, axis_name=name, start=x0, lower=float(lower), upper=float(upper),
        length=float(upper - lower), lower_never_fails=bool(never[0]),
        upper_never_fails=bool(never[1]), start_fails=start_fails,
        lower_cap=x0 - below, upper_cap=x0 + above, lower_fail=float(x0 - fail_r[0]),
        upper_fail=float(x0 + fail_r[1]), tolerance=float(tolerance), method=method,
        interval_assumption=(f"the simulated-safe set-points on {name} are assumed to form an "
                             f"interval about the start: every set-point between the start "
                             f"and a side's first failure is safe (spot-checked only, see "
                             f"interval_violations)"),
        interval_violations=violations, safe_side=safe_side, fail_side=fail_side)
