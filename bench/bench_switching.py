"""How much each switching semantics costs, certified and simulated.

For Table I (F = 0 and 3 N) and each semantics (ideal sliding, a boundary
layer of width φ, sampled switching of period T), prints the area each method
certifies, the simulated-safe area under that same semantics (bisection along
rays from the start, adversarial policies of ``certify.simulate``), their
ratio, and how many probed certified set-points (edges and vertices nudged
1e-7 m inward) failed in simulation.

Run: ``python bench/bench_switching.py [--rays 32] [--phi 0.001 0.01] [--period 0.01]
[--forces 0 3]``.  The policies are the default set of each semantics (corners, late
flips, random bang-bang, greedy, and for a boundary layer or sampled switching
``switch(±)``, which hold s at the layer's edge or chatter in phase with the samples).
Sampled switching at T = 0.01 s simulates 6000 steps per set-point over the
policy window, and as many again or more until its drift has died out: minutes;
T = 0.001 s ten times that.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from certify.problem import Switching, load_problem
from certify.simulate import SimulationSettings, simulate, simulated_safe_boundary
from certify.workspace import certified_set as certified_region


def probes(region) -> np.ndarray:  # type: ignore[no-untyped-def]
    pts = []
    for piece in region.nonempty_pieces:
        V = piece.vertices
        centre = V.mean(axis=0)
        for i in range(len(V)):
            for t in np.linspace(0.0, 1.0, 4, endpoint=False):
                q = (1 - t) * V[i] + t * V[(i + 1) % len(V)]
                pts.append(q + 1e-7 * (centre - q) / np.linalg.norm(centre - q))
    return np.array(pts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rays", type=int, default=32)
    parser.add_argument("--phi", type=float, nargs="*", default=[0.001, 0.01])
    parser.add_argument("--period", type=float, nargs="*", default=[0.01])
    parser.add_argument("--forces", type=int, nargs="+", default=[0, 3])
    args = parser.parse_args()
    semantics = (Switching(), *(Switching("boundary_layer", layer_width=phi) for phi in args.phi),
                 *(Switching("sampled", sample_time=T) for T in args.period))
    for force in args.forces:
        base = load_problem(f"problems/acc2004-table1-xy-F{force}.toml")
        print(f"\nTable I, Fx = Fy = {force} N")
        for sw in semantics:
            problem = base.with_switching(sw)
            settings = SimulationSettings.from_problem(problem)  # its switching
            t0 = time.perf_counter()
            safe = simulated_safe_boundary(problem, settings, n_rays=args.rays)
            took = time.perf_counter() - t0
            print(f"  {sw.describe()}: simulated-safe area {safe.area:.5f} m^2 "
                  f"({took:.0f} s; {safe.method})")
            for method in ("paper", "tight", "phase"):
                if method == "paper" and sw.kind != "ideal":
                    continue
                region = certified_region(problem, method)
                pts = probes(region)
                failed = int((~simulate(problem, pts, settings).safe).sum())
                area = region.area or 0.0
                print(f"    {method:<6} certified {area:.5f} m^2, ratio {area / safe.area:.3f}, "
                      f"{failed} of {len(pts)} boundary probes failed")


if __name__ == "__main__":
    main()
