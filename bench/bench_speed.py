"""What each command, query and batch costs on this machine.

Prints, in one run:

1. the wall time of each command as a user runs it (a fresh process each,
   median of ``--repeat``);
2. the per-call cost of each query in-process, beside the cvxpy statement of the
   same optimisation that the query replaced (the tests' reference), and the ratio;
3. batch throughput (``certify.batch.evaluate``: area, chebyshev_radius, certified,
   min_tension), every design at once (``paper``, ``tight``, ``phase``; a boundary
   layer; a vertical and an x-y-z motion by each method; ``phase`` where its
   reaching windows apply to a horizontal motion; the stacked searches; the
   largest inscribed box by the stacked log-area solves), with as many threads
   as cores and with one, beside a loop building one cvxpy problem per design and
   the single path's box solves design by design;
4. how cost grows with the number of designs, of simulated set-points and of
   reports written, with the log-log slope (1 = linear); the wall time of
   ``certify report`` on the nine seed problems, and of one validated report.

Run: ``python bench/bench_speed.py [--repeat 5] [--designs 100 1000 10000 100000]
[--set-points 100 1000 10000] [--reports 1 3 9] [--quick]``.  Byte-code is
compiled first (an installed package has it; ``PYTHONDONTWRITEBYTECODE`` would charge every start
for compiling).  Timings, not assertions: nothing here fails on a slow machine.
"""

from __future__ import annotations

import argparse
import compileall
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
XY = ROOT / "problems" / "acc2004-table1-xy-F3.toml"
LAYOUT = ROOT / "problems" / "illustrative-robocrane-3-3-xy-F3.toml"


def wall(argv: list[str], repeat: int) -> float:
    """Median wall time (s) of running ``certify argv`` in a fresh process."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "certify", *argv], cwd=ROOT, env=env,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def per_call(fn: Callable[[], object], repeat: int) -> float:
    """Median seconds per call of ``fn`` (after one warm-up call)."""
    fn()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def slope(sizes: list[int], seconds: list[float]) -> float:
    return float(np.polyfit(np.log(sizes), np.log(seconds), 1)[0])


def commands(repeat: int) -> None:
    print("## Commands (fresh process, median wall time)")
    rows = [
        (["--help"], "certify --help"),
        (["query", "region", str(XY)], "certify query region (Table I x-y)"),
        (["query", "chebyshev", str(XY)], "certify query chebyshev"),
        (["query", "box", str(XY)], "certify query box"),
        (["query", "project", str(XY), "--point", "0.3,0.3"], "certify query project"),
        (["query", "max-eta", str(XY)], "certify query max-eta"),
        (["check", *sorted(str(p) for p in (ROOT / "problems").glob("acc2004-*.toml"))],
         "certify check problems/acc2004-*.toml (9)"),
        (["check", *sorted(str(p) for p in (ROOT / "problems").glob("*.toml"))],
         "certify check problems/*.toml (11)"),
    ]
    for argv, label in rows:
        print(f"  {label:48s} {wall(argv, repeat):8.3f} s")


def queries(repeat: int) -> None:
    print("## Queries (in-process, median per call)")
    for path in (XY, LAYOUT):
        query_costs(path, repeat)


def query_costs(path: Path, repeat: int) -> None:
    """Each query's cost on one problem, beside its cvxpy formulation where it had one."""
    from certify.problem import load_problem
    from certify.queries import chebyshev, contains, largest_box, margin, max_eta, project
    from certify.queries.box import SIDES, box_pattern
    from certify.queries.chebyshev import chebyshev_lp
    from certify.queries.project import projection_socp
    from certify.workspace import certified_set

    problem = load_problem(path)
    region = certified_set(problem)
    task = problem.requirements.region
    polys = {p.orthant: p.polytope for p in region.pieces}
    point = np.array([0.6, 0.6])
    hull = region.hull if region.hull is not None else region.nonempty_pieces[0].polytope

    def cvxpy_box() -> None:
        for a in SIDES:
            for b in SIDES:
                box_pattern(polys, region.start, (a, b))

    def cvxpy_project() -> None:
        for piece in region.nonempty_pieces:
            projection_socp(piece.polytope, point)

    rows: list[tuple[str, Callable[[], object], Callable[[], object] | None]] = [
        (f"certified set ({problem.method})", lambda: certified_set(problem), None),
        ("Chebyshev centre", lambda: chebyshev(region), lambda: chebyshev_lp(hull)),
        ("largest box", lambda: largest_box(region), cvxpy_box),
        ("nearest certified point", lambda: project(region, point), cvxpy_project),
        ("contains (requirement region)", lambda: contains(region, task), None),
        ("margin (min tension)", lambda: margin(region, task), None),
        ("max-eta", lambda: max_eta(region, task), None),
    ]
    print(f"  {path.name}")
    for label, fn, reference in rows:
        n = max(1, repeat if label != "max-eta" else 1)
        cost = per_call(fn, n)
        line = f"    {label:34s} {cost * 1e3:9.3f} ms"
        if reference is not None:
            ref = per_call(reference, n)
            line += f"   cvxpy formulation {ref * 1e3:9.3f} ms   ratio {ref / cost:6.1f}x"
        print(line)


def batch(designs: list[int]) -> None:
    from certify.batch import available_cores, evaluate
    from certify.batch.fast import THREAD_FROM
    from certify.overrides import with_overrides
    from certify.problem import Switching, load_problem
    from certify.queries import contains, largest_box, margin
    from certify.queries.chebyshev import chebyshev_lp
    from certify.workspace import certified_set

    problem = load_problem(XY)
    metrics = ["area", "chebyshev_radius", "certified", "min_tension"]
    rng = np.random.default_rng(1)

    def sample(n: int) -> dict[str, np.ndarray]:
        return {"controller.eta": rng.uniform(0.05, 0.5, n), "robot.mass": rng.uniform(8, 15, n),
                "disturbance.force[0]": rng.uniform(0.5, 6.0, n)}

    print("## Batch: certify.batch.evaluate(area, chebyshev_radius, certified, min_tension),")
    print("   designs varying eta, mass and F_x (uniform), Table I x-y")
    evaluate(problem, sample(2), metrics)               # imports pandas, fills caches
    rates = {}
    at_once = "every design at once"
    cases = [(m, problem, designs, at_once) for m in ("paper", "tight", "phase")]
    layered = problem.with_switching(Switching("boundary_layer", layer_width=0.01))
    cases.append(("phase, boundary layer", layered, designs[:-1], at_once))
    for stem, motion in (("z-F3", "z"), ("xyz-F0", "x-y-z")):
        other = load_problem(ROOT / "problems" / f"acc2004-table1-{stem}.toml")
        cases += [(f"{m}, {motion} motion", other, designs[:-1], at_once)
                  for m in ("paper", "tight", "phase")]
    # λ = 1: phase's reaching windows and velocity caps apply to a horizontal motion
    # (λT̄ ≥ 0.2, λ²D̄ > k + f) and are compared, stacked too
    steep = with_overrides(problem, {"controller.lambda": 1.0})
    cases.append(("phase, lambda = 1 (reaching windows)", steep, designs[:-1], at_once))
    # the largest tolerated disturbance: a stacked search
    cases.append(("paper, max_disturbance only", problem, designs[:-1], "a stacked search"))
    cases.append(("phase, max_eta only", problem, designs[:-1], "a stacked search"))
    # the largest inscribed box: the stacked log-area solves
    cases += [(f"{m}, box_area only", problem, designs[:-1], "stacked log-area solves")
              for m in ("paper", "phase")]
    xyz = load_problem(ROOT / "problems" / "acc2004-table1-xyz-F0.toml")
    cases.append(("tight, box_area only, x-y-z motion", xyz, designs[:-1],
                  "stacked log-area solves, 21 depth pairs"))
    cores = available_cores()
    print(f"  (default: {cores} threads on this machine's {cores} cores, in parts of at least "
          f"{THREAD_FROM} designs; 'one thread' is workers=1)")
    for method, base, sizes, how in cases:
        print(f"  method {method} ({how})")
        asked = ([m for m in ("box_area", "max_disturbance", "max_eta") if m in method]
                 or metrics)
        seconds = []
        for n in sizes:
            overrides = sample(n)
            t = time.perf_counter()
            evaluate(base, overrides, asked, method=method.split(",")[0], workers=1)
            alone = time.perf_counter() - t
            t = time.perf_counter()
            evaluate(base, overrides, asked, method=method.split(",")[0])
            seconds.append(time.perf_counter() - t)
            print(f"  {n:7d} designs  {seconds[-1]:9.3f} s   {n / seconds[-1]:9.1f} designs/s"
                  f"   (one thread {alone:.3f} s)")
        if len(sizes) > 1:
            print(f"  log-log slope {slope(sizes, seconds):.2f}")
        rates[method] = sizes[-1] / seconds[-1]
    n = 100
    task = problem.requirements.region
    t = time.perf_counter()
    for eta in np.linspace(0.05, 0.5, n):
        # the same four metrics, the Chebyshev LP built as one cvxpy problem per design
        region = certified_set(problem.with_reaching_rate(float(eta)))
        _ = region.area
        if region.hull is not None:
            chebyshev_lp(region.hull)
        contains(region, task)
        margin(region, task)
    loop = n / (time.perf_counter() - t)
    print(f"  loop building one cvxpy problem per design ({n}): {loop:9.1f} designs/s; "
          + "; ".join(f"batch ({m}) / loop = {r / loop:.1f}" for m, r in rates.items()
                      if "box_area" not in m))
    for label, base, count, motion in (("x-y", problem, n, "x-y"), ("x-y-z", xyz, 10, "x-y-z")):
        t = time.perf_counter()
        for eta in np.linspace(0.05, 0.5, count):
            largest_box(certified_set(base.with_reaching_rate(float(eta))))
        boxes = count / (time.perf_counter() - t)
        print(f"  {label} box_area by the single path (direct Clarabel solves, {count}): "
              f"{boxes:9.1f} designs/s; "
              + "; ".join(f"batch ({m}) / single path = {r / boxes:.1f}"
                          for m, r in rates.items()
                          if "box_area" in m and ("x-y-z" in m) == (motion == "x-y-z")))


def simulation(set_points: list[int]) -> None:
    from certify.problem import load_problem
    from certify.simulate import SimulationSettings, simulate

    problem = load_problem(XY)
    settings = SimulationSettings.from_problem(problem)
    rng = np.random.default_rng(0)
    print("## Simulation: certify.simulate (default policies, ideal sliding)")
    seconds = []
    for n in set_points:
        pts = rng.uniform(-0.15, 0.15, (n, 2))
        t = time.perf_counter()
        simulate(problem, pts, settings)
        seconds.append(time.perf_counter() - t)
        print(f"  {n:7d} set-points  {seconds[-1]:9.3f} s   "
              f"{seconds[-1] / n * 1e3:8.3f} ms per set-point")
    if len(set_points) > 1:
        print(f"  log-log slope {slope(set_points, seconds):.2f}")


SEED = sorted(str(p) for p in (ROOT / "problems").glob("acc2004-*.toml"))


def reports(counts: list[int], repeat: int) -> None:
    """``certify report`` of the first ``n`` seed problems (default workers: the
    core count), and one x-y report with ``--validate``."""
    print("## Reports: certify report (fresh process, median wall time)")
    seconds = []
    with tempfile.TemporaryDirectory() as out:
        for n in counts:
            seconds.append(wall(["report", *SEED[:n], "-o", out, "-q"], repeat))
            print(f"  {n:2d} seed problems {seconds[-1]:9.3f} s")
        if len(counts) > 1:
            print(f"  log-log slope {slope(counts, seconds):.2f}")
        validated = wall(["report", str(XY), "-o", out, "--validate", "-q"], 1)
        print(f"  {XY.name} with --validate {validated:9.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--designs", type=int, nargs="+", default=[100, 1000, 10000, 100000],
                        help="batch sizes of the stacked path (paper, tight, phase)")
    parser.add_argument("--set-points", type=int, nargs="+", default=[100, 1000, 10000])
    parser.add_argument("--reports", type=int, nargs="+", default=[1, 3, 9],
                        help="numbers of seed problems reported at once")
    parser.add_argument("--quick", action="store_true",
                        help="fewer repeats, designs and set-points (a smoke run)")
    args = parser.parse_args()
    if args.quick:
        args.repeat, args.designs, args.set_points = 2, [100, 1000], [100, 300]
        args.reports = [1, 3]
    compileall.compile_dir(ROOT / "certify", quiet=1)
    print(f"# certify speed: {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}")
    commands(args.repeat)
    queries(args.repeat)
    batch(args.designs)
    simulation(args.set_points)
    reports(args.reports, args.repeat)


if __name__ == "__main__":
    main()
