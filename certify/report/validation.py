"""Validation by simulation: try to break the certificate.

Set-points are sampled inside each method's certified set and simulated in
closed loop under adversarial disturbance policies
(:func:`certify.simulate.simulate`, under the problem's own switching
semantics, the ones its bounds cover).  A certified set-point at which some
cable's tension leaves the problem's tension limits (below
``certify.min_tension``, default 0 N, or above ``certify.max_tension``) is a
counterexample; there should be none.  The simulated-safe set shows how much of
what simulation finds safe the certificate covers.  Per motion:

- x-y: a grid over each region and points on every edge of every piece, pulled
  1e-6 of the way toward the piece's centre so they are strictly inside; the
  simulated-safe boundary (:func:`certify.simulate.simulated_safe_boundary`);
- one axis (x, y or z): points spread over each certified interval within the
  report's window (an unbounded interval is sampled up to the window's edge
  only), ends pulled 1e-6 of the length inside; the simulated-safe interval
  (:func:`certify.simulate.simulated_safe_interval`);
- x-y-z: the x-y sampling of each slice at the listed depths; the
  simulated-safe boundary of the slices at the shallowest, the start and the
  deepest listed depth.

Simulation can only find failures; its "safe" is not a proof.  The simulator
is called directly (imported when a validation runs, so that importing the
report layer stays light): an error in it propagates, it is never turned into
"validation not available".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.problem import Problem
from certify.report.axis import AxisWindow, axis_window
from certify.sets import PlanarSet

if TYPE_CHECKING:
    from certify.simulate import SimulationResult, SimulationSettings

#: Grid points per axis over each region's bounding box.
GRID = 13
#: Points per edge of each piece.
EDGE_POINTS = 6
#: Fraction of the way toward the piece centre that edge points are pulled.
PULL_IN = 1e-6
#: Rays of the simulated-safe boundary.
N_RAYS = 48
#: One-axis motion: set-points per certified interval.
LINE_POINTS = 41
#: x-y-z motion: grid and edge points per slice, and rays per simulated-safe boundary.
VOLUME_GRID = 7
VOLUME_EDGE_POINTS = 3
VOLUME_RAYS = 32
#: x-y-z motion: bracket width (m) at which each ray's bisection stops.
VOLUME_TOLERANCE = 1e-3


@dataclass(frozen=True)
class MethodValidation:
    """The simulated set-points certified by one method.

    Attributes
    ----------
    method : str
    n_points : int
        Certified set-points simulated.
    n_failed : int
        Of those, how many some cable's tension left the tension limits at.
    lowest_tension : float or None
        The smallest tension seen over them (N).
    lowest_at : tuple of floats or None
        The set-point where it was seen (one coordinate per moving axis).
    certified_area : float or None
        The method's certified area (m²); for a one-axis motion its length (m),
        None when unbounded; None for x-y-z motion (slices have areas).
    """

    method: str
    n_points: int
    n_failed: int
    lowest_tension: float | None
    lowest_at: tuple[float, ...] | None
    certified_area: float | None


@dataclass(frozen=True)
class SimulatedInterval:
    """The simulated-safe interval of a one-axis motion
    (:class:`certify.simulate.SafeInterval`, the fields a report states).

    A side that ``never_fails`` was still safe at its search cap: its end is a
    floor of the simulated-safe set, not a boundary.
    """

    lower: float
    upper: float
    lower_never_fails: bool
    upper_never_fails: bool
    start_fails: bool
    lower_cap: float
    upper_cap: float
    lower_fail: float
    upper_fail: float
    method: str
    assumption: str
    violations: tuple[bool, bool]

    @property
    def length(self) -> float | None:
        """upper − lower (m); None when a side never failed (the length is only a floor)."""
        if self.lower_never_fails or self.upper_never_fails:
            return None
        return self.upper - self.lower


@dataclass(frozen=True, eq=False)
class SliceBoundary:
    """The simulated-safe boundary of one x-y-z slice (set-point depth ``depth``)."""

    depth: float
    vertices: np.ndarray
    area: float
    never_fails: int
    failures_beyond: np.ndarray
    method: str
    assumption: str


@dataclass(frozen=True, eq=False)
class Validation:
    """What simulation says about the certified regions of a problem.

    ``available`` is False (with ``reason``) when no simulation could be run.
    """

    available: bool
    reason: str = ""
    semantics: str = ""
    policies: tuple[str, ...] = ()
    horizon: float | None = None
    per_method: tuple[MethodValidation, ...] = ()
    samples: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    failed: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    boundary: np.ndarray | None = None
    boundary_failures: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    simulated_area: float | None = None
    boundary_method: str = ""
    boundary_assumption: str = ""
    dimension: int = 2
    tensions: np.ndarray = field(default_factory=lambda: np.zeros(0))
    interval: SimulatedInterval | None = None
    slices: tuple[SliceBoundary, ...] = ()

    def samples_of(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """The set-points simulated for ``per_method[index]`` and their minimum tensions."""
        first = sum(m.n_points for m in self.per_method[:index])
        n = self.per_method[index].n_points
        return self.samples[first:first + n], self.tensions[first:first + n]

    @property
    def n_failed(self) -> int:
        return sum(m.n_failed for m in self.per_method)

    @property
    def n_points(self) -> int:
        return sum(m.n_points for m in self.per_method)


def unavailable(reason: str) -> Validation:
    """A validation that could not be run, and why."""
    return Validation(available=False, reason=reason)


def sample_points(region: PlanarSet, grid: int = GRID,
                  edge_points: int = EDGE_POINTS) -> np.ndarray:
    """Set-points inside ``region``: a grid over its bounding box and points just
    inside every edge of every piece (deterministic)."""
    pieces = [p for p in region.nonempty_pieces if p.is_bounded and len(p.vertices) >= 3]
    if not pieces:
        return np.zeros((0, 2))
    V = np.vstack([p.vertices for p in pieces])
    lo, hi = V.min(axis=0), V.max(axis=0)
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], grid), np.linspace(lo[1], hi[1], grid))
    candidates = [np.column_stack([gx.ravel(), gy.ravel()])]
    t = np.arange(edge_points) / edge_points
    for piece in pieces:
        v = piece.vertices
        centre = v.mean(axis=0)
        nxt = np.roll(v, -1, axis=0)
        edge = (v[:, None, :] + t[None, :, None] * (nxt - v)[:, None, :]).reshape(-1, 2)
        candidates.append(centre + (edge - centre) * (1.0 - PULL_IN))
    pts = np.vstack(candidates)
    return pts[region.contains_points(pts)]


def line_sample_points(region: Any, window: AxisWindow,
                       points: int = LINE_POINTS) -> np.ndarray:
    """Set-points (n, 1) spread over each certified interval of a one-axis ``region``
    within ``window``, ends pulled :data:`PULL_IN` of the length inside (deterministic)."""
    t = PULL_IN + (1.0 - 2.0 * PULL_IN) * np.linspace(0.0, 1.0, points)
    out = []
    for lo, hi in region.intervals:
        a, b = window.clip(lo, hi)
        if b > a:
            out.append(a + (b - a) * t)
    pts = np.concatenate([*out, np.zeros(0)])
    return pts[region.contains_points(pts)].reshape(-1, 1)


def volume_sample_points(region: Any, depths: Sequence[float]) -> np.ndarray:
    """Set-points (n, 3): the x-y sampling of the slice of ``region`` at each depth."""
    out = [np.zeros((0, 3))]
    for z in depths:
        xy = sample_points(region.slice(float(z)), VOLUME_GRID, VOLUME_EDGE_POINTS)
        out.append(np.column_stack([xy, np.full(len(xy), float(z))]))
    return np.vstack(out)


def boundary_depths(problem: Problem, depths: Sequence[float]) -> tuple[float, ...]:
    """The slices whose simulated-safe boundary is searched: the shallowest and the
    deepest of ``depths`` and the start depth between them."""
    z0 = float(problem.motion.start[2])
    chosen = [float(depths[0])]
    if depths[0] < z0 < depths[-1]:
        chosen.append(z0)
    if depths[-1] > depths[0]:
        chosen.append(float(depths[-1]))
    return tuple(chosen)


def validate(problem: Problem, regions: Sequence[Any], n_rays: int = N_RAYS, *,
             window: AxisWindow | None = None,
             depths: Sequence[float] | None = None) -> Validation:
    """Simulate set-points certified by each of ``regions`` (one per method) and the
    simulated-safe set of ``problem``.

    ``window`` (one-axis motion) is where intervals are sampled (default
    :func:`certify.report.axis.axis_window` of ``regions``); ``depths`` (x-y-z
    motion) the slices sampled (default the first region's default depths).
    Every simulation runs under :func:`settings_of` the problem; errors of the
    simulator propagate.
    """
    settings = settings_of(problem)
    dimension = problem.motion.dimension
    if dimension == 1:
        return _run_line(problem, regions, window or axis_window(problem, regions), settings)
    if dimension == 3:
        chosen = regions[0].default_depths() if depths is None else depths
        return _run_volume(problem, regions, [float(z) for z in chosen], settings)
    return _run(problem, regions, n_rays, settings)


def settings_of(problem: Problem) -> SimulationSettings:
    """The simulation settings of a validation: the problem's own switching semantics
    and minimum tension (``SimulationSettings.from_problem``), everything else default."""
    from certify.simulate import SimulationSettings

    return SimulationSettings.from_problem(problem)


def _run(problem: Problem, regions: Sequence[PlanarSet], n_rays: int,
         settings: SimulationSettings) -> Validation:
    from certify.simulate import simulated_safe_boundary

    maximum = problem.tension_limits.maximum
    samples = [sample_points(r) for r in regions]
    result, per_method, failed_points = _simulate_samples(
        problem, regions, samples, [float(r.area or 0.0) for r in regions], settings)
    allpts = np.vstack([*samples, np.zeros((0, 2))])
    boundary = simulated_safe_boundary(problem, settings, n_rays=n_rays)
    vertices = np.asarray(boundary.vertices, dtype=float).reshape(-1, 2)
    fail_side = boundary.fail_side
    beyond = np.asarray(fail_side.set_points, dtype=float)[~np.asarray(fail_side.safe, bool)]
    policies = tuple(result.policies) if result is not None else tuple(boundary.safe_side.policies)
    horizon = float(result.horizon) if result is not None else float(boundary.safe_side.horizon)
    return Validation(
        available=True, semantics=problem.switching.kind, policies=policies,
        horizon=horizon, tensions=_tensions(result, len(allpts)),
        per_method=tuple(per_method), samples=allpts,
        failed=failed_points.reshape(-1, 2), boundary=vertices,
        boundary_failures=beyond.reshape(-1, 2), simulated_area=float(boundary.area),
        boundary_method=str(boundary.method) + (
            "" if maximum is None else "; the search stops at the minimum tension only, "
            "the maximum is not part of it"),
        boundary_assumption=str(getattr(boundary, "star_shaped_assumption", "")))


def _tensions(result: SimulationResult | None, n: int) -> np.ndarray:
    return np.zeros(0) if result is None else np.asarray(result.min_tension[:n], dtype=float)


def _simulate_samples(problem: Problem, regions: Sequence[Any], samples: list[np.ndarray],
                      measures: Sequence[float | None], settings: SimulationSettings
                      ) -> tuple[SimulationResult | None, list[MethodValidation], np.ndarray]:
    """Simulate every method's samples at once; per-method counts and the failures."""
    from certify.simulate import simulate

    d = problem.motion.dimension
    maximum = problem.tension_limits.maximum
    allpts = np.vstack([*samples, np.zeros((0, d))])
    result = simulate(problem, allpts, settings) if len(allpts) else None
    per_method, failed = [], [np.zeros((0, d))]
    offset = 0
    for region, pts, measure in zip(regions, samples, measures, strict=True):
        n = len(pts)
        if n == 0 or result is None:
            per_method.append(MethodValidation(region.method.name, 0, 0, None, None, measure))
            continue
        tension = np.asarray(result.min_tension[offset:offset + n], dtype=float)
        safe = np.asarray(result.safe[offset:offset + n], dtype=bool)
        if maximum is not None:
            safe &= np.asarray(result.max_tension[offset:offset + n], dtype=float) <= maximum
        offset += n
        worst = int(np.argmin(tension))
        failed.append(pts[~safe])
        per_method.append(MethodValidation(
            region.method.name, n, int(np.count_nonzero(~safe)), float(tension[worst]),
            tuple(float(v) for v in pts[worst]), measure))
    return result, per_method, np.vstack(failed)


def _maximum_note(problem: Problem) -> str:
    return ("" if problem.tension_limits.maximum is None else
            "; the search stops at the minimum tension only, the maximum is not part of it")


def _run_line(problem: Problem, regions: Sequence[Any], window: AxisWindow,
              settings: SimulationSettings) -> Validation:
    from certify.simulate import simulated_safe_interval

    samples = [line_sample_points(r, window) for r in regions]
    result, per_method, failed = _simulate_samples(
        problem, regions, samples, [r.length for r in regions], settings)
    found = simulated_safe_interval(problem, settings)
    beyond = np.asarray(found.fail_side.set_points, dtype=float).reshape(-1, 1)[
        ~np.asarray(found.fail_side.safe, dtype=bool)]
    interval = SimulatedInterval(
        lower=float(found.lower), upper=float(found.upper),
        lower_never_fails=bool(found.lower_never_fails),
        upper_never_fails=bool(found.upper_never_fails), start_fails=bool(found.start_fails),
        lower_cap=float(found.lower_cap), upper_cap=float(found.upper_cap),
        lower_fail=float(found.lower_fail), upper_fail=float(found.upper_fail),
        method=str(found.method) + _maximum_note(problem),
        assumption=str(found.interval_assumption),
        violations=tuple(bool(v) for v in found.interval_violations))  # type: ignore[arg-type]
    allpts = np.vstack([*samples, np.zeros((0, 1))])
    source = result if result is not None else found.safe_side
    return Validation(
        available=True, semantics=problem.switching.kind, policies=tuple(source.policies),
        horizon=float(source.horizon), per_method=tuple(per_method), samples=allpts,
        failed=failed, boundary=None, boundary_failures=beyond.reshape(-1, 1),
        simulated_area=interval.length, boundary_method=interval.method,
        boundary_assumption=interval.assumption, dimension=1,
        tensions=_tensions(result, len(allpts)), interval=interval)


def _run_volume(problem: Problem, regions: Sequence[Any], depths: Sequence[float],
                settings: SimulationSettings) -> Validation:
    from certify.simulate import simulated_safe_boundary

    samples = [volume_sample_points(r, depths) for r in regions]
    result, per_method, failed = _simulate_samples(
        problem, regions, samples, [None] * len(regions), settings)
    slices = []
    source: Any = result
    for z in boundary_depths(problem, depths):
        found = simulated_safe_boundary(problem, settings, n_rays=VOLUME_RAYS, depth=z,
                                        tolerance=VOLUME_TOLERANCE)
        source = source or found.safe_side
        fail_side = found.fail_side
        pts = np.asarray(fail_side.set_points, dtype=float)
        beyond = pts[~np.asarray(fail_side.safe, dtype=bool)].reshape(-1, pts.shape[-1])
        slices.append(SliceBoundary(
            depth=z, vertices=np.asarray(found.vertices, dtype=float).reshape(-1, 2),
            area=float(found.area), never_fails=int(np.count_nonzero(found.never_fails)),
            failures_beyond=beyond[:, :2], method=str(found.method) + _maximum_note(problem),
            assumption=str(getattr(found, "star_shaped_assumption", ""))))
    allpts = np.vstack([*samples, np.zeros((0, 3))])
    return Validation(
        available=True, semantics=problem.switching.kind, policies=tuple(source.policies),
        horizon=float(source.horizon), per_method=tuple(per_method), samples=allpts,
        failed=failed, boundary=None, simulated_area=None,
        boundary_method=slices[0].method if slices else "",
        boundary_assumption=slices[0].assumption if slices else "", dimension=3,
        tensions=_tensions(result, len(allpts)), slices=tuple(slices))
