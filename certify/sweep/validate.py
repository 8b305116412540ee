"""Validation of a sweep's designs by simulation (``[validate]``): try to break them.

For each chosen design, ``set_points`` certified set-points are drawn uniformly
from its certified set (rejection from the pieces' bounding box, exact
membership) and simulated in closed loop under the adversarial disturbance
policies (:func:`certify.simulate.simulate`, the design's own switching
semantics and tension floor).  A certified set-point at which a cable's tension
drops below the floor is a failure; there should be none.  For an x-y design
with ``rays`` > 0 the simulated-safe set is also estimated
(:func:`certify.simulate.simulated_safe_boundary`) and the ratio of the certified
area to it recorded: how much of what simulation finds safe the certificate
covers.  Simulation can only find failures; its "safe" is not a proof.

The designs validated are spread evenly over the sweep (design numbers
round(linspace(0, n − 1, designs))); each chunk validates its own, on the
engine that evaluates it, which is where a cluster pays off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from certify.problem import Problem
from certify.sweep.spec import Validation

#: The columns validation adds to a sweep's table.
COLUMNS = ("sim_points", "sim_failures", "sim_safe_ratio")


@dataclass(frozen=True)
class DesignValidation:
    """What simulating one design found."""

    points: int
    failures: int
    #: certified area / simulated-safe area (x-y designs with rays > 0), else None.
    safe_ratio: float | None


def chosen_designs(size: int, validation: Validation) -> frozenset[int]:
    """The design numbers validated: ``validation.designs`` of them, evenly spread."""
    count = min(validation.designs, size)
    if count == 0:
        return frozenset()
    return frozenset(int(i) for i in np.round(np.linspace(0, size - 1, count)))


def certified_points(region: object, count: int, seed: int) -> np.ndarray:
    """``count`` set-points drawn uniformly from a one-axis or x-y certified set (fewer
    when it has no area or length to draw from)."""
    from certify.sets import IntervalSet, PlanarSet

    rng = np.random.default_rng(seed)
    if isinstance(region, IntervalSet):
        # an interval reaching to infinity (a depth range open below) is sampled where it
        # is finite only; none finite: nothing to draw
        spans = [(lo, hi) for lo, hi in region.intervals if np.isfinite(lo) and np.isfinite(hi)
                 and hi > lo]
        if not spans:
            return np.zeros((0, 1))
        lengths = np.array([hi - lo for lo, hi in spans])
        which = rng.choice(len(spans), size=count, p=lengths / lengths.sum())
        lo = np.array([spans[i][0] for i in which])
        return (lo + rng.random(count) * lengths[which]).reshape(-1, 1)
    assert isinstance(region, PlanarSet)
    pieces = [p for p in region.nonempty_pieces if p.is_bounded and len(p.vertices)]
    if not pieces:
        return np.zeros((0, 2))
    corners = np.vstack([p.vertices for p in pieces])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    found: list[np.ndarray] = []
    for _ in range(50):
        batch = lo + rng.random((max(4 * count, 64), 2)) * (hi - lo)
        found.extend(batch[region.contains_points(batch)])
        if len(found) >= count:
            break
    return np.array(found[:count]).reshape(-1, 2)


def validate_design(problem: Problem, method: str | None,
                    validation: Validation) -> DesignValidation | None:
    """Simulate certified set-points of one design; None (not simulated) for an x-y-z
    design, whose certified set has slices, not one area to sample, and for an
    unbounded set, which has no uniform draw."""
    from certify.simulate import SimulationSettings, simulate, simulated_safe_boundary
    from certify.workspace import certified_set

    if problem.motion.kind == "xyz":
        return None
    region = certified_set(problem, method)
    if region.measure is None or not np.isfinite(region.measure):
        return None                   # unbounded: no uniform draw over it
    settings = SimulationSettings.from_problem(
        problem, seed=validation.seed,
        **({"policies": validation.policies} if validation.policies else {}))
    points = certified_points(region, validation.set_points, validation.seed)
    failures = 0
    if len(points):
        result = simulate(problem, points, settings)
        failures = int(np.count_nonzero(~result.safe))
    ratio = None
    if problem.motion.kind == "xy" and validation.rays > 0 and region.area:
        safe = simulated_safe_boundary(problem, settings, n_rays=validation.rays,
                                       tolerance=1e-3)
        ratio = float(region.area / safe.area) if safe.area > 0 else None
    return DesignValidation(len(points), failures, ratio)
