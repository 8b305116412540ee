"""Timings of certify.simulate on Table I (F = 3 N), and simulated-safe areas.

Run:  python bench/bench_simulate.py [--sizes 1000 4000] [--sample-time 0.05]
                                     [--layer-width 0.001] [--rays 64]

Prints, for each semantics and batch size, the wall and CPU time of one
``simulate`` call over random set-points in [-0.3, 0.3]^2 (seeded) with the
default policies, then the simulated-safe area of the F = 0 and F = 3 problems
(ideal sliding) with the sentence describing how it was estimated.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from certify.problem import load_problem
from certify.simulate import default_policies, simulate, simulated_safe_boundary

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 4000])
    ap.add_argument("--sample-time", type=float, default=0.05)
    ap.add_argument("--layer-width", type=float, default=0.001)
    ap.add_argument("--rays", type=int, default=64, help="0: skip the safe-area estimates")
    args = ap.parse_args()

    f3 = load_problem(ROOT / "problems" / "acc2004-table1-xy-F3.toml")
    f0 = load_problem(ROOT / "problems" / "acc2004-table1-xy-F0.toml")
    print(f"policies ({len(default_policies())}): {', '.join(default_policies())}")
    runs = [("ideal", {}), ("boundary_layer", {"layer_width": args.layer_width}),
            ("sampled", {"sample_time": args.sample_time})]
    for semantics, kw in runs:
        for n in args.sizes:
            pts = np.random.default_rng(0).uniform(-0.3, 0.3, (n, 2))
            wall, cpu = time.perf_counter(), time.process_time()
            res = simulate(f3, pts, semantics=semantics, **kw)
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            print(f"{res.semantics_description:45s} n={n:5d}  steps={res.n_steps:5d}  "
                  f"wall {wall:6.2f} s  cpu {cpu:6.2f} s  safe {res.safe.mean():.3f}")
    for label, problem in (("F = 0", f0), ("F = 3", f3)) if args.rays else ():
        wall = time.perf_counter()
        b = simulated_safe_boundary(problem, n_rays=args.rays)
        wall = time.perf_counter() - wall
        print(f"\nsimulated-safe area, Table I {label}: {b.area:.6f} m^2 "
              f"(radii {b.radii.min():.4f}..{b.radii.max():.4f} m, "
              f"{int(b.never_fails.sum())} rays never fail, {wall:.1f} s)")
        print(f"  method: {b.method}")
        print(f"  assumption: {b.star_shaped_assumption}")


if __name__ == "__main__":
    main()
