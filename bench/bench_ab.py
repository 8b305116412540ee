"""Interleaved A/B timing of two versions of certify on this machine.

The machine the project is developed on is shared and its speed drifts by ±50 %
from minute to minute, so a before/after figure is only meaningful when both
versions run alternately.  This script runs, for each package root given
(e.g. a ``git worktree add /tmp/old REV`` and the working tree ``.``), in a
fresh process each and alternately ``--rounds`` times:

- building the certified set of Table I x-y (F = 3 N) with ``paper`` and
  ``phase``, and of the RoboCrane-style layout with ``phase``, then its area,
  Chebyshev centre and margin over the requirement region (best of five runs of
  ten calls, ms);
- ``certify.batch.evaluate`` of 100 designs (η from 0.05 to 0.5) with the four
  cheap metrics, ``paper`` and ``phase`` (designs/s).

Run: ``git worktree add /tmp/old 85073f1 && python bench/bench_ab.py /tmp/old .``.
Timings, not assertions.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = """
import sys, time
sys.path.insert(0, sys.argv[1])
import numpy as np
from certify.batch import evaluate
from certify.problem import load_problem
from certify.queries import chebyshev, margin
from certify.workspace import certified_set
problems = sys.argv[2]
out = []
for stem, method in [("acc2004-table1-xy-F3", "paper"), ("acc2004-table1-xy-F3", "phase"),
                     ("illustrative-robocrane-3-3-xy-F3", "phase")]:
    p = load_problem(f"{problems}/{stem}.toml")
    certified_set(p, method).area
    best = 1e9
    for _ in range(5):
        t = time.perf_counter()
        for _ in range(10):
            r = certified_set(p, method); r.area; chebyshev(r); margin(r, p.requirements.region)
        best = min(best, (time.perf_counter() - t) / 10 * 1e3)
    out.append(f"{stem.split('-')[0][:12]} {method} {best:.1f} ms")
metrics = ["area", "chebyshev_radius", "certified", "min_tension"]
p = load_problem(f"{problems}/acc2004-table1-xy-F3.toml")
for method in ("paper", "phase"):
    evaluate(p, {"controller.eta": [0.3]}, metrics, method=method)
    t = time.perf_counter()
    evaluate(p, {"controller.eta": np.linspace(0.05, 0.5, 100)}, metrics, method=method)
    out.append(f"batch {method} {100 / (time.perf_counter() - t):.0f}/s")
print("; ".join(out))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("roots", nargs="+", help="package roots (folders holding certify/)")
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    for _ in range(args.rounds):
        for root in args.roots:
            result = subprocess.run([sys.executable, "-c", CHILD, str(Path(root).resolve()),
                                     str(ROOT / "problems")], capture_output=True, text=True,
                                    check=True)
            print(f"{root:>12}: {result.stdout.strip()}")


if __name__ == "__main__":
    main()
