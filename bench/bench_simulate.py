"""Timings of certify.simulate on Table I for every motion kind, and simulated-safe sets.

Run:  python bench/bench_simulate.py [--sizes 1000 4000] [--kind-sizes 1000]
                                     [--sample-time 0.05] [--layer-width 0.001]
                                     [--rays 64] [--kinds xy x y z xyz]

Prints, for each semantics and batch size, the wall and CPU time of one
``simulate`` call over random set-points (seeded) with the default policies:
first the x-y motion of Table I (F = 3 N, F_z = 0; set-points in [-0.3, 0.3]^2),
then each motion kind of ``--kinds`` with F = (3, 3, 3) N (x, y in [-0.3, 0.3],
z in [0.5, 3] m).  Then the simulated-safe area of the F = 0 and F = 3 x-y
problems, the x-y-z slice at z = 1.5 m, and the safe intervals of the x, y and z
motions (ideal sliding), each with the sentence describing how it was estimated.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from certify.problem import Disturbance, Motion, Problem, load_problem
from certify.simulate import (
    SimulationSettings,
    default_policies,
    simulate,
    simulated_safe_boundary,
    simulated_safe_interval,
)

ROOT = Path(__file__).resolve().parents[1]


def with_motion(problem: Problem, kind: str, force: tuple[float, float, float]) -> Problem:
    return replace(problem, motion=Motion(kind, problem.motion.start),
                   disturbance=Disturbance(force))


def set_points(problem: Problem, n: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    cols = [rng.uniform(0.5, 3.0, n) if j == 2 else rng.uniform(-0.3, 0.3, n)
            for j in problem.motion.axes]
    return np.stack(cols, axis=1)


def timings(label: str, problem: Problem, sizes: list[int], runs: list) -> None:
    names = default_policies(problem=problem)
    print(f"\n{label}: {len(names)} policies")
    for semantics, kw in runs:
        for n in sizes:
            pts = set_points(problem, n)
            wall, cpu = time.perf_counter(), time.process_time()
            res = simulate(problem, pts,
                           SimulationSettings.from_problem(problem, semantics=semantics, **kw))
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            print(f"  {res.semantics_description:45s} n={n:5d}  steps={res.n_steps:5d}  "
                  f"stop <= {res.stop_time.max():6.1f} s  wall {wall:6.2f} s  "
                  f"cpu {cpu:6.2f} s  safe {res.safe.mean():.3f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 4000],
                    help="batch sizes of the Table I x-y timings")
    ap.add_argument("--kind-sizes", type=int, nargs="+", default=[1000],
                    help="batch sizes of the other kinds' timings")
    ap.add_argument("--kinds", nargs="*", default=["xy", "x", "y", "z", "xyz"],
                    help="kinds timed with F = (3, 3, 3) N (none: skip)")
    ap.add_argument("--sample-time", type=float, default=0.05)
    ap.add_argument("--layer-width", type=float, default=0.001)
    ap.add_argument("--rays", type=int, default=64, help="0: skip the safe-set estimates")
    args = ap.parse_args()

    f3 = load_problem(ROOT / "problems" / "acc2004-table1-xy-F3.toml")
    f0 = load_problem(ROOT / "problems" / "acc2004-table1-xy-F0.toml")
    runs = [("ideal", {}), ("boundary_layer", {"layer_width": args.layer_width}),
            ("sampled", {"sample_time": args.sample_time})]
    print(f"Table I x-y policies: {', '.join(default_policies(problem=f3))}")
    timings("Table I, x-y motion, F = (3, 3, 0) N", f3, args.sizes, runs)
    for kind in args.kinds:
        timings(f"{kind} motion, F = (3, 3, 3) N", with_motion(f3, kind, (3.0, 3.0, 3.0)),
                args.kind_sizes, runs)
    if not args.rays:
        return
    boundaries = [("x-y, Table I F = 0", f0, {}), ("x-y, Table I F = 3", f3, {}),
                  ("x-y-z slice z = 1.5 m, F = (3, 3, 3)",
                   with_motion(f3, "xyz", (3.0, 3.0, 3.0)), {"depth": 1.5})]
    for label, problem, kw in boundaries:
        wall = time.perf_counter()
        b = simulated_safe_boundary(problem, n_rays=args.rays, **kw)
        wall = time.perf_counter() - wall
        print(f"\nsimulated-safe area, {label}: {b.area:.6f} m^2 "
              f"(radii {b.radii.min():.4f}..{b.radii.max():.4f} m, "
              f"{int(b.never_fails.sum())} rays never fail, {wall:.1f} s)")
        print(f"  method: {b.method}")
        print(f"  assumption: {b.star_shaped_assumption}")
    intervals = [("x, F = (3, 3, 3)", with_motion(f3, "x", (3.0, 3.0, 3.0))),
                 ("y, F = (3, 3, 3)", with_motion(f3, "y", (3.0, 3.0, 3.0))),
                 ("z, F = (3, 3, 3)", with_motion(f3, "z", (3.0, 3.0, 3.0))),
                 ("z, F = (0, 0, 3) (paper Eq. 33)", with_motion(f3, "z", (0.0, 0.0, 3.0)))]
    for label, problem in intervals:
        wall = time.perf_counter()
        iv = simulated_safe_interval(problem)
        wall = time.perf_counter() - wall
        flags = ", ".join(f"{side} never fails" for side, never in
                          (("lower", iv.lower_never_fails), ("upper", iv.upper_never_fails))
                          if never) or "both sides fail"
        print(f"\nsimulated-safe interval, {label}: {iv.axis_name}_d in "
              f"[{iv.lower:.4f}, {iv.upper:.4f}] m, length {iv.length:.4f} m ({flags}; "
              f"{wall:.1f} s)")
        print(f"  method: {iv.method}")


if __name__ == "__main__":
    main()
