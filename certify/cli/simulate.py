"""``certify simulate PROBLEM``: adversarial closed-loop simulation, set against
the certified region."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

import numpy as np

from certify.bounds.core import static_axis_reach
from certify.cli.common import ExitCode
from certify.errors import CertifyError
from certify.problem import Problem, Switching, load_problem
from certify.simulate import (
    SimulationSettings,
    simulate,
    simulated_safe_boundary,
    simulated_safe_interval,
)
from certify.workspace import certified_set


def _search_box(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """The box around the start holding every set-point worth simulating: the
    static workspace's reach horizontally, the depth range (or z0/2 to 2 z0) vertically."""
    lo, hi = [], []
    for j in problem.motion.axes:
        start = problem.motion.start[j]
        if j < 2:
            lo.append(start - static_axis_reach(problem, j, -1))
            hi.append(start + static_axis_reach(problem, j, 1))
        else:
            z_min, z_max = problem.motion.depth_range
            lo.append(max(z_min, 0.5 * start))
            hi.append(min(z_max, 2.0 * start))
    return np.array(lo), np.array(hi)


def _set_points(args: argparse.Namespace, problem: Problem) -> np.ndarray:
    lo, hi = _search_box(problem)
    d = len(lo)
    if args.grid:
        try:
            counts = [int(v) for v in args.grid.split(",")]
        except ValueError:
            raise CertifyError(f"--grid: expected {d} whole numbers separated by commas, "
                               f"got {args.grid!r}") from None
        if len(counts) != d or min(counts) < 1:
            raise CertifyError(f"--grid: expected {d} positive counts (one per moving axis), "
                               f"got {args.grid!r}")
        axes = [np.linspace(a, b, n) for a, b, n in zip(lo, hi, counts, strict=True)]
        return np.stack(np.meshgrid(*axes), -1).reshape(-1, d)
    if args.points < 1:
        raise CertifyError(f"--points: expected a positive count, got {args.points}")
    rng = np.random.default_rng(args.seed)
    return lo + (hi - lo) * rng.random((args.points, d))


def _switching(args: argparse.Namespace, problem: Problem) -> Switching:
    if args.semantics is None:
        return problem.switching
    if args.semantics == "boundary_layer" and args.layer_width is None:
        raise CertifyError("--semantics boundary_layer needs --layer-width")
    if args.semantics == "sampled" and args.sample_time is None:
        raise CertifyError("--semantics sampled needs --sample-time")
    return Switching(args.semantics,
                     args.layer_width if args.semantics == "boundary_layer" else None,
                     args.sample_time if args.semantics == "sampled" else None)


def run(args: argparse.Namespace) -> ExitCode:
    problem = load_problem(args.problem)
    if args.method:
        problem = problem.with_method(args.method)
    switching = _switching(args, problem)
    problem = problem.with_switching(switching)
    points = _set_points(args, problem)
    region = certified_set(problem)
    # the problem's (possibly overridden) switching and its minimum tension
    settings = SimulationSettings.from_problem(problem, seed=args.seed)
    result = simulate(problem, points, settings)
    certified = region.contains_points(points)
    failed = ~result.safe
    if problem.tension_limits.maximum is not None:
        failed |= result.max_tension > problem.tension_limits.maximum
    unsound = certified & failed
    boundary = _safe_set(problem, args.rays, settings)
    out: dict[str, Any] = {
        "problem": problem.name, "method": region.method.name,
        "semantics": switching.kind, "layer_width": switching.layer_width,
        "sample_time": switching.sample_time, "seed": args.seed,
        "policies": list(result.policies), "horizon": result.horizon,
        "simulated": len(points), "safe": int((~failed).sum()), "failed": int(failed.sum()),
        "certified": int(certified.sum()), "certified_but_failed": int(unsound.sum()),
        "certified_area": region.area,
        "simulated_safe_area": None if boundary is None else _measure(boundary),
        "simulated_safe_method": None if boundary is None else boundary.method,
        "set_points": points.tolist(), "min_tension": result.min_tension.tolist(),
        "cable": result.cable.tolist(),
        # a minimum reached only in the limit t -> inf (at rest) has no finite time: null
        "time": [t if math.isfinite(t) else None for t in result.time.tolist()],
        "policy": list(result.policy), "is_certified": certified.tolist(),
        "is_safe": (~failed).tolist(),
    }
    if args.json:
        print(json.dumps(out, indent=2, allow_nan=False))
    else:
        print(f"{problem.name}: {len(points)} set-points simulated ({switching.describe()}, "
              f"{len(result.policies)} disturbance policies, {result.horizon:g} s)")
        print(f"  failed in simulation: {out['failed']}; certified by {region.method.name}: "
              f"{out['certified']}; certified but failed: {out['certified_but_failed']}")
        if boundary is not None and region.area is not None and _measure(boundary):
            measure = _measure(boundary)
            unit = "m" if problem.motion.dimension == 1 else "m^2"
            print(f"  simulated-safe {'length' if unit == 'm' else 'area'} {measure:.6g} {unit}; "
                  f"certified {region.area:.6g} {unit}; ratio {region.area / measure:.4f}")
    return ExitCode.FAILED if unsound.any() else ExitCode.OK


def _safe_set(problem: Problem, rays: int, settings: SimulationSettings) -> Any:
    """The simulated-safe set: an interval (one-axis motions), or a boundary along
    ``rays`` rays (x-y; the start depth's slice for x-y-z); None when rays = 0."""
    if not rays:
        return None
    if problem.motion.dimension == 1:
        return simulated_safe_interval(problem, settings)
    return simulated_safe_boundary(problem, settings, n_rays=rays)


def _measure(safe: Any) -> float | None:
    value = getattr(safe, "length", None) if hasattr(safe, "length") else safe.area
    return None if value is None or not np.isfinite(value) else float(value)
