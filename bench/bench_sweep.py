"""Sweep wall time against workers and design count, on this machine.

Prints, for a Latin-hypercube sample of the Table I x-y problem (F = 3 N, its own
method ``paper``) over η, mass and F_x, with the four cheap metrics (``area``,
``chebyshev_radius``, ``certified``, ``min_tension``): the wall time and designs
per second of :func:`certify.sweep.run_sweep` in one process, on a local pool of
1 and 2 workers and on a Dask LocalCluster of 2, for each design count, the
log-log slope, and what 10⁵ designs would take at the best rate measured.

Run: ``python bench/bench_sweep.py [--designs 100 300 1000] [--method phase]``.
Timings, not assertions.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
XY = ROOT / "problems" / "acc2004-table1-xy-F3.toml"


def sweep_text(n: int, method: str | None) -> str:
    head = f'problem = "{XY}"\n' + (f'method = "{method}"\n' if method else "")
    return head + f"""metrics = ["area", "chebyshev_radius", "certified", "min_tension"]
[sample]
n = {n}
seed = 1
[sample.ranges]
"controller.eta" = [0.05, 0.5]
"robot.mass" = [8.0, 15.0]
"disturbance.force[0]" = [0.5, 6.0]
"""


def main() -> None:
    from certify.sweep import load_sweep, run_sweep
    from certify.sweep.engine import DaskEngine, ProcessEngine, SerialEngine

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, nargs="+", default=[100, 300, 1000])
    parser.add_argument("--method", choices=["paper", "tight", "phase"])
    parser.add_argument("--no-dask", action="store_true")
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; method {args.method or 'paper (the file)'}")
    engines = [("1 process", SerialEngine()), ("pool of 1", ProcessEngine(1)),
               ("pool of 2", ProcessEngine(2))]
    if not args.no_dask:
        engines.append(("Dask LocalCluster of 2", DaskEngine(2)))
    print(f"{'engine':<24}" + "".join(f"{n:>10} designs" for n in args.designs)
          + "   slope   designs/s (largest)")
    best_rate = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for name, engine in engines:
            times = []
            for n in args.designs:
                path = Path(tmp) / f"s{n}.toml"
                path.write_text(sweep_text(n, args.method))
                sweep = load_sweep(path)
                t = time.perf_counter()
                run_sweep(sweep, Path(tmp) / f"out{n}.parquet", engine)
                times.append(time.perf_counter() - t)
            slope = (np.polyfit(np.log(args.designs), np.log(times), 1)[0]
                     if len(times) > 1 else float("nan"))
            rate = args.designs[-1] / times[-1]
            best_rate = max(best_rate, rate)
            print(f"{name:<24}" + "".join(f"{t:>15.2f} s" for t in times)
                  + f"   {slope:5.2f}   {rate:8.1f}")
    print(f"10^5 designs at {best_rate:.0f} designs/s: about {1e5 / best_rate / 60:.1f} min "
          "(issue 13's target: 1 min, goal 10 s)")


if __name__ == "__main__":
    main()
