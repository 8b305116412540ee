"""Validation by simulation: try to break the certificate.

Set-points are sampled inside each method's certified region (a grid, and
points on every edge of every piece, pulled 1e-6 of the way toward the piece's
centre so they are strictly inside) and simulated in closed loop under
adversarial disturbance policies (:func:`certify.simulate.simulate`, under the
problem's own switching semantics, the ones its bounds cover).  A certified
set-point at which some cable's tension leaves the problem's tension limits
(below ``certify.min_tension``, default 0 N, or above ``certify.max_tension``)
is a counterexample; there should be none.  The simulated-safe boundary
(:func:`certify.simulate.simulated_safe_boundary`) shows how much of what
simulation finds safe the certificate covers.

Simulation can only find failures; its "safe" is not a proof.  When
:mod:`certify.simulate` is missing, or does not offer the interface used here,
the validation is reported as not available rather than guessed.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from certify.problem import Problem
from certify.region import CertifiedRegion

#: Grid points per axis over each region's bounding box.
GRID = 13
#: Points per edge of each piece.
EDGE_POINTS = 6
#: Fraction of the way toward the piece centre that edge points are pulled.
PULL_IN = 1e-6
#: Rays of the simulated-safe boundary.
N_RAYS = 48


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
    lowest_at : tuple of 2 floats or None
        The set-point where it was seen.
    certified_area : float
        The method's certified area (m²).
    """

    method: str
    n_points: int
    n_failed: int
    lowest_tension: float | None
    lowest_at: tuple[float, float] | None
    certified_area: float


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

    @property
    def n_failed(self) -> int:
        return sum(m.n_failed for m in self.per_method)

    @property
    def n_points(self) -> int:
        return sum(m.n_points for m in self.per_method)


def unavailable(reason: str) -> Validation:
    """A validation that could not be run, and why."""
    return Validation(available=False, reason=reason)


def sample_points(region: CertifiedRegion, grid: int = GRID,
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


def validate(problem: Problem, regions: Sequence[CertifiedRegion],
             n_rays: int = N_RAYS) -> Validation:
    """Simulate set-points certified by each of ``regions`` (one per method) and the
    simulated-safe boundary of ``problem``.

    Returns a :class:`Validation` that is not ``available`` when
    :mod:`certify.simulate` cannot be imported or its interface differs.
    """
    try:
        sim = importlib.import_module("certify.simulate")
    except ImportError as exc:
        return unavailable(f"certify.simulate cannot be imported ({exc})")
    try:
        return _run(sim, problem, regions, n_rays)
    except (AttributeError, TypeError, ValueError, KeyError, IndexError) as exc:
        return unavailable("certify.simulate does not offer the interface this report uses "
                           f"({type(exc).__name__}: {exc})")


def semantics_of(problem: Problem) -> dict[str, object]:
    """The simulator's keywords for the problem's switching semantics and tension minimum."""
    sw = problem.switching
    kw: dict[str, object] = {"semantics": sw.kind, "threshold": problem.tension_limits.minimum}
    if sw.kind == "boundary_layer":
        kw["layer_width"] = sw.layer_width
    if sw.kind == "sampled":
        kw["sample_time"] = sw.sample_time
    return kw


def _run(sim: object, problem: Problem, regions: Sequence[CertifiedRegion],
         n_rays: int) -> Validation:
    kw = semantics_of(problem)
    maximum = problem.tension_limits.maximum
    samples = [sample_points(r) for r in regions]
    allpts = np.vstack([*samples, np.zeros((0, 2))])
    result = sim.simulate(problem, allpts, **kw) if len(allpts) else None  # type: ignore[attr-defined]
    per_method, failed = [], []
    offset = 0
    for region, pts in zip(regions, samples, strict=True):
        n = len(pts)
        if n == 0 or result is None:
            per_method.append(MethodValidation(region.method.name, 0, 0, None, None,
                                               float(region.area or 0.0)))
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
            (float(pts[worst, 0]), float(pts[worst, 1])), float(region.area or 0.0)))
    boundary = sim.simulated_safe_boundary(problem, n_rays=n_rays, **kw)  # type: ignore[attr-defined]
    vertices = np.asarray(boundary.vertices, dtype=float).reshape(-1, 2)
    fail_side = boundary.fail_side
    beyond = np.asarray(fail_side.set_points, dtype=float)[~np.asarray(fail_side.safe, bool)]
    policies = tuple(result.policies) if result is not None else tuple(boundary.safe_side.policies)
    horizon = float(result.horizon) if result is not None else float(boundary.safe_side.horizon)
    return Validation(
        available=True, semantics=problem.switching.kind, policies=policies,
        horizon=horizon,
        per_method=tuple(per_method), samples=allpts,
        failed=np.vstack([*failed, np.zeros((0, 2))]), boundary=vertices,
        boundary_failures=beyond.reshape(-1, 2), simulated_area=float(boundary.area),
        boundary_method=str(boundary.method) + (
            "" if maximum is None else "; the search stops at the minimum tension only, "
            "the maximum is not part of it"),
        boundary_assumption=str(getattr(boundary, "star_shaped_assumption", "")))
