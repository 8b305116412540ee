"""Estimates of the simulated-safe set of set-points, by bisection of the first failure.

:func:`simulated_safe_boundary` bisects along rays in the x-y plane (``"xy"``,
and ``"xyz"`` at a slice z_d = ``depth``); :func:`simulated_safe_interval`
bisects along the moving axis of a one-axis motion (``"x"``, ``"y"``, ``"z"``).
Both rest on a shape assumption (star-shaped about the start, or an interval),
spot-checked at fractions of each radius.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from certify.errors import SimulationError
from certify.polytope import shoelace
from certify.problem import MIN_DEPTH, Problem
from certify.simulate.api import simulate
from certify.simulate.results import SafeBoundary, SafeInterval, SimulationResult
from certify.simulate.settings import SimulationSettings

#: Fractions of each estimated radius at which the shape assumption is spot-checked.
STAR_CHECK = (0.2, 0.4, 0.6, 0.8, 0.95)
#: Default cap of the downward search of a vertical motion (m).
DEPTH_CAP = 10.0
AXIS_NAMES = ("x", "y", "z")


def bisect(run: Callable[[np.ndarray, np.ndarray | None], SimulationResult], caps: np.ndarray,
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


def simulation_sentence(res: SimulationResult) -> str:
    """How each set-point of ``res`` was simulated, in one clause."""
    names = res.policies
    if res.termination == "horizon":
        judged = f"tensions judged over [0, {res.horizon:g}] s"
    else:
        judged = (f"then held until the tension extremes settle within "
                  f"{res.tension_tolerance:g} N, the limit t → ∞ included, at most "
                  f"{res.time_cap:g} s")
    return (f"each set-point simulated exactly ({res.semantics_description}, policies over "
            f"{res.horizon:g} s in {res.n_steps} steps, {judged}, threshold "
            f"{res.threshold:g} N) under {len(names)} disturbance policies "
            f"({', '.join(names)}; seed {res.seed})")


def simulated_safe_boundary(problem: Problem, settings: SimulationSettings | None = None, *,
                            n_rays: int = 64, tolerance: float = 1e-4,
                            r_max: float | None = None,
                            depth: float | None = None) -> SafeBoundary:
    """Estimate the simulated-safe set of set-points by bisection along rays from the start.

    On ray θ the set-point p0 + r(cos θ, sin θ) (p0 = (x0, y0); for ``"xyz"``
    motion with z_d = ``depth``) is simulated (under every policy) and r is
    bisected, all rays at once, to the distance at which it first fails.

    Parameters
    ----------
    problem : Problem
        The motion must be ``"xy"`` or ``"xyz"`` (one-axis motions:
        :func:`simulated_safe_interval`).
    settings : SimulationSettings, optional
        As for :func:`certify.simulate.simulate` (default from the problem).
    n_rays : int
        Number of equally spaced ray directions, starting at θ = 0.
    tolerance : float
        Stop when every bracket is narrower than this (m).
    r_max : float, optional
        Cap of the radius search (m); default √3 × the base's size (2a for the seed).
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
        raise SimulationError(f"simulated_safe_boundary needs motion.kind 'xy' or 'xyz', got "
                              f"{kind!r}; use simulated_safe_interval for one-axis motions")
    if kind == "xy" and depth is not None:
        raise SimulationError("depth is for 'xyz' motion; x-y motion stays at the start depth")
    z = float(problem.motion.depth if depth is None else depth)
    if not (z > 0 and math.isfinite(z)):
        raise SimulationError(f"depth must be a finite number > 0, got {depth!r}")
    if n_rays < 3:
        raise SimulationError(f"n_rays must be >= 3, got {n_rays}")
    if not tolerance > 0:
        raise SimulationError(f"tolerance must be > 0, got {tolerance}")
    cap = default_reach(problem) if r_max is None else float(r_max)
    p0 = np.array(problem.motion.start[:2], dtype=float)
    theta = 2.0 * np.pi * np.arange(n_rays) / n_rays
    direction = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    settings = SimulationSettings.from_problem(problem) if settings is None else settings

    def points(xy: np.ndarray) -> np.ndarray:
        return xy if kind == "xy" else np.c_[xy, np.full(len(xy), z)]

    def run(r: np.ndarray, rays: np.ndarray | None = None) -> SimulationResult:
        d = direction if rays is None else direction[rays]
        return simulate(problem, points(p0 + r[:, None] * d), settings)

    start_fails = not bool(simulate(problem, points(p0[None, :]), settings).safe[0])
    radii, never, fail_r = bisect(run, np.full(n_rays, cap), tolerance, start_fails)
    vertices = p0 + radii[:, None] * direction
    safe_side = run(radii)
    fail_side = run(fail_r)
    # spot check of the star-shaped assumption inside the estimated radius
    inside = np.concatenate([f * radii for f in STAR_CHECK])
    checked = run(inside, np.tile(np.arange(n_rays), len(STAR_CHECK)))
    violations = (~checked.safe).reshape(len(STAR_CHECK), n_rays).any(axis=0)
    fractions = ", ".join(f"{f:g}" for f in STAR_CHECK)
    where = "" if kind == "xy" else f" in the slice z_d = {z:g} m of the x-y-z motion"
    method = (f"bisection of the failure distance on {n_rays} rays from the start{where}, all "
              f"rays at once, to a bracket width <= {tolerance:g} m, radius capped at {cap:g} "
              f"m; {simulation_sentence(safe_side)}; radius = safe end of "
              f"the bracket; area = shoelace area of the ray polygon; star shape spot-checked "
              f"at {fractions} of each radius ({int(violations.sum())} rays violate it)")
    return SafeBoundary(
        angles=theta, radii=radii, vertices=vertices, area=shoelace(vertices),
        never_fails=never, start_fails=start_fails, r_max=cap, tolerance=float(tolerance),
        method=method,
        star_shaped_assumption=("the simulated-safe set is assumed star-shaped about the "
                                "start: on each ray every set-point closer than the first "
                                "failure is safe (spot-checked only, see star_violations)"),
        star_violations=violations,
        safe_side=safe_side, fail_side=fail_side, depth=z)


def default_reach(problem: Problem) -> float:
    """How far a horizontal search reaches by default (m): √3 × the base's size
    (:attr:`~certify.problem.Robot.size`), 2a for the seed's layout."""
    return math.sqrt(3.0) * problem.robot.size


def interval_caps(problem: Problem, max_distance: Any) -> tuple[float, float]:
    """Distances (below, above the start) at which the interval search stops."""
    motion = problem.motion
    axis = motion.axes[0]
    if max_distance is None:
        if axis == 2:
            below, above = motion.depth, DEPTH_CAP
        else:
            below = above = default_reach(problem)
    elif np.ndim(max_distance) == 0:
        below = above = float(max_distance)
    else:
        below, above = (float(v) for v in max_distance)
    if not (below >= 0 and above >= 0 and math.isfinite(below) and math.isfinite(above)):
        raise SimulationError(f"max_distance must be finite and >= 0, got {max_distance!r}")
    if axis == 2:  # stay below the base (z_d >= MIN_DEPTH) and within the depth range
        zmin, zmax = motion.depth_range
        below = min(below, motion.depth - max(MIN_DEPTH, zmin))
        above = min(above, zmax - motion.depth)
    return max(below, 0.0), max(above, 0.0)


def _eq33_note(problem: Problem) -> str:
    """What paper Eq. 33 says about the pure-z motion of ``problem``."""
    m = problem.robot.mass
    g = problem.robot.gravity
    fz = problem.disturbance.force[2]
    eta = problem.controller.reaching_rate[2]
    bound = g - 3.0 * fz / m
    holds = "holds" if eta <= bound else "does not hold"
    lateral = ("F_x = F_y = 0" if problem.disturbance.force[0] == 0
               and problem.disturbance.force[1] == 0 else
               "here F_x, F_y > 0, which the paper's pure-z bound does not cover")
    return (f"; paper Eq. 33: for pure z motion with F_x = F_y = 0 every depth is safe "
            f"when eta_z <= g - 3F_z/m = {bound:g} m/s^2 (eta_z = {eta:g}: it {holds}; "
            f"{lateral}), so the search is capped and a side that never failed shows "
            f"only that no failure was found up to its cap")


def simulated_safe_interval(problem: Problem, settings: SimulationSettings | None = None, *,
                            tolerance: float = 1e-4,
                            max_distance: float | tuple[float, float] | None = None
                            ) -> SafeInterval:
    """Estimate the simulated-safe set-points of a one-axis motion by bisection.

    The set-points x_0 − r and x_0 + r on the moving axis are simulated (under every
    policy) and r is bisected on both sides at once to where each first fails.

    Parameters
    ----------
    problem : Problem
        The motion must be ``"x"``, ``"y"`` or ``"z"``.
    settings : SimulationSettings, optional
        As for :func:`certify.simulate.simulate` (default from the problem).
    tolerance : float
        Stop when both brackets are narrower than this (m).
    max_distance : float or (float, float), optional
        Cap of the search below and above the start (m); default √3 × the base's
        size (2a for the seed) for x and y.  For z the default is 10 m down and up to the depth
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
        raise SimulationError(f"simulated_safe_interval needs a one-axis motion ('x', 'y' or "
                              f"'z'), got {kind!r}; use simulated_safe_boundary")
    if not tolerance > 0:
        raise SimulationError(f"tolerance must be > 0, got {tolerance}")
    axis = problem.motion.axes[0]
    x0 = float(problem.motion.start[axis])
    below, above = interval_caps(problem, max_distance)
    caps = np.array([below, above])
    sign = np.array([-1.0, 1.0])
    settings = SimulationSettings.from_problem(problem) if settings is None else settings

    def run(r: np.ndarray, sides: np.ndarray | None = None) -> SimulationResult:
        s = sign if sides is None else sign[sides]
        return simulate(problem, x0 + s * r, settings)

    start_fails = not bool(simulate(problem, [x0], settings).safe[0])
    reach, never, fail_r = bisect(run, caps, tolerance, start_fails)
    safe_side = run(reach)
    fail_side = run(fail_r)
    inside = np.concatenate([f * reach for f in STAR_CHECK])
    checked = run(inside, np.tile(np.arange(2), len(STAR_CHECK)))
    violations = (~checked.safe).reshape(len(STAR_CHECK), 2).any(axis=0)
    lower, upper = x0 - reach[0], x0 + reach[1]
    name = AXIS_NAMES[axis]
    fractions = ", ".join(f"{f:g}" for f in STAR_CHECK)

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
              f"{simulation_sentence(safe_side)}; {side('lower side', 0)}; "
              f"{side('upper side', 1)}; interval assumption spot-checked at {fractions} of "
              f"each side's distance ({int(violations.sum())} sides violate it)")
    if axis == 2:
        method += _eq33_note(problem)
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
