"""Tightness and soundness of every bound method on Table I.

Prints, per method and disturbance level, the certified area over the
simulated-safe area, and how many certified set-points failed in simulation.
The simulated-safe area is estimated two ways, both by adversarial
closed-loop simulation (ideal sliding, every disturbance policy of
``certify.simulate.default_policies``):

- rays: bisection along rays from the start (star-shaped assumption); the
  polygon through the boundary points is inscribed, so it slightly
  underestimates the area (and overestimates the ratio);
- grid: the fraction of a uniform grid over the hexagon-reach box that
  survives, times the box's area (no shape assumption).

Run: ``python bench/bench_tightness.py [--rays 128] [--grid 120]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from certify.bounds import QUADRANTS, static_reach
from certify.problem import load_problem
from certify.simulate import simulate, simulated_safe_boundary
from certify.workspace import certified_set as certified_region

METHODS = ("paper", "tight", "phase")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rays", type=int, default=128)
    parser.add_argument("--grid", type=int, default=120)
    args = parser.parse_args()
    for force in (0, 3):
        problem = load_problem(f"problems/acc2004-table1-xy-F{force}.toml")
        t0 = time.perf_counter()
        rays = simulated_safe_boundary(problem, n_rays=args.rays)
        t_rays = time.perf_counter() - t0

        start = problem.motion.start_set_point
        lo, hi = start.copy(), start.copy()
        for q in QUADRANTS:
            far = start + np.asarray(q) * static_reach(problem, q)
            lo, hi = np.minimum(lo, far), np.maximum(hi, far)
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], args.grid),
                             np.linspace(lo[1], hi[1], args.grid))
        grid = np.column_stack([gx.ravel(), gy.ravel()])
        t0 = time.perf_counter()
        result = simulate(problem, grid)
        t_grid = time.perf_counter() - t0
        cell = np.prod((hi - lo) / (args.grid - 1))
        grid_area = float(result.safe.sum() * cell)

        print(f"\nTable I, Fx = Fy = {force} N")
        print(f"  simulated-safe area, rays: {rays.area:.5f} m^2 ({args.rays} rays, "
              f"{t_rays:.1f} s): {rays.method}")
        print(f"  simulated-safe area, grid: {grid_area:.5f} m^2 ({len(grid)} set-points, "
              f"{len(result.policies)} policies, {t_grid:.1f} s)")
        print(f"  {'method':<7} {'certified m^2':>13} {'/ rays':>8} {'/ grid':>8} "
              f"{'certified pts':>14} {'failed':>7}")
        for method in METHODS:
            region = certified_region(problem, method)
            certified = region.contains_points(grid)
            failed = int((certified & ~result.safe).sum())
            area = region.area or 0.0
            print(f"  {method:<7} {area:13.5f} {area / rays.area:8.4f} "
                  f"{area / grid_area:8.4f} {int(certified.sum()):14d} {failed:7d}")


if __name__ == "__main__":
    main()
