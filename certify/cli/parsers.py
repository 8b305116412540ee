"""What the ``certify`` command line accepts: every subcommand's arguments.

This module imports nothing heavier than :mod:`argparse` and the vocabularies,
so ``certify --help`` and a usage error answer before numpy, the bound methods
or a solver load.  Each subcommand's parser names, by ``command``, the module of
:mod:`certify.cli` that runs it; :func:`certify.cli.main` imports that module
only once the arguments parse.
"""

from __future__ import annotations

import argparse
from typing import Any

from certify.cli.common import Parser
from certify.vocabulary import METHODS, SWITCHING

#: The questions ``certify query`` answers.
QUERY_KINDS = ("region", "chebyshev", "box", "max-eta", "max-disturbance", "margin",
               "project", "contains", "max-parameter", "min-parameter")


def _workers(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of workers ≥ 1, got {text!r}")
    return int(text)


def _query(sub: Any) -> None:
    q = sub.add_parser("query", help="answer one question about the certified region")
    q.add_argument("kind", choices=QUERY_KINDS)
    q.add_argument("problem", help="a TOML problem file")
    q.add_argument("--region", help="box:xmin,xmax,ymin,ymax or polygon:x1,y1;x2,y2;...")
    q.add_argument("--point", help="x,y (for project)")
    q.add_argument("--parameter", metavar="PATH",
                   help="a dotted problem-file field naming one number, e.g. robot.mass or "
                        "disturbance.force[0] (for max-parameter and min-parameter)")
    q.add_argument("--method", choices=METHODS, help="bound method (default: the file's)")
    q.add_argument("--json", action="store_true", help="one JSON object on stdout")


def _check(sub: Any) -> None:
    c = sub.add_parser("check", help="enforce every file's [requirements]")
    c.add_argument("problems", nargs="+", metavar="PROBLEM")
    c.add_argument("--method", choices=METHODS, help="override every file's bound method")
    c.add_argument("--json", metavar="FILE", help="write the verdict as JSON")
    c.add_argument("--junit", metavar="FILE",
                   help="write JUnit XML: one test case per requirement per problem")
    c.add_argument("--summary", metavar="FILE",
                   help="write a Markdown summary for a CI job page (e.g. $GITHUB_STEP_SUMMARY)")
    c.add_argument("--baseline", metavar="FILE",
                   help="fail when a metric drops below this certificate.json / baseline")
    c.add_argument("--tolerance", metavar="REL",
                   help="relative drop allowed against --baseline (default 0: none beyond "
                        "numerical noise)")


def _report(sub: Any) -> None:
    r = sub.add_parser("report", help="write a certification report per problem")
    r.add_argument("problems", nargs="+", metavar="PROBLEM")
    r.add_argument("-o", "--output", default="reports",
                   help="output folder; one sub-folder per problem (default: reports)")
    r.add_argument("--method", choices=METHODS, help="override every file's bound method")
    r.add_argument("--workers", type=_workers,
                   help="reports built at once, one process each (default: the core count)")
    r.add_argument("--validate", action="store_true",
                   help="also try to break each certificate by closed-loop simulation "
                        "(slow: 5-30 s per report)")
    r.add_argument("-q", "--quiet", action="store_true", help="no status line on stderr")


def _baseline(sub: Any) -> None:
    b = sub.add_parser("baseline", help="store the metrics check --baseline compares against")
    b.add_argument("problems", nargs="+", metavar="PROBLEM")
    b.add_argument("-o", "--output", required=True, metavar="FILE",
                   help="the baseline JSON file to write")
    b.add_argument("--method", choices=METHODS, help="override every file's bound method")


def _simulate(sub: Any) -> None:
    s = sub.add_parser("simulate", help="adversarial closed-loop simulation vs the certificate")
    s.add_argument("problem", help="a TOML problem file")
    group = s.add_mutually_exclusive_group()
    group.add_argument("--points", type=int, default=200,
                       help="random set-points around the start (default 200)")
    group.add_argument("--grid", help="NX[,NY[,NZ]]: a grid of set-points around the start, "
                       "one count per moving axis")
    s.add_argument("--seed", type=int, default=0, help="seed of points and random policies")
    s.add_argument("--semantics", choices=SWITCHING,
                   help="switching semantics (default: the file's [certify] switching)")
    s.add_argument("--layer-width", type=float, help="phi for --semantics boundary_layer")
    s.add_argument("--sample-time", type=float, help="T for --semantics sampled")
    s.add_argument("--rays", type=int, default=0,
                   help="estimate the simulated-safe set (boundary along this many rays; "
                        "any positive value for an interval of a one-axis motion)")
    s.add_argument("--method", choices=METHODS, help="bound method (default: the file's)")
    s.add_argument("--json", action="store_true", help="one JSON object on stdout")


def _sweep(sub: Any) -> None:
    s = sub.add_parser("sweep", help="evaluate every design of a sweep file (docs/sweeps.md)")
    s.add_argument("sweep", metavar="SWEEP", help="a TOML sweep file")
    s.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="the table to write: OUT.csv or OUT.parquet (atomically)")
    s.add_argument("--workers", type=_workers,
                   help="local worker processes (default: the core count)")
    s.add_argument("--scheduler", metavar="local:N | tcp://HOST:PORT",
                   help="a Dask LocalCluster of N workers, or a running Dask scheduler")
    s.add_argument("--resume", action="store_true",
                   help="reuse the finished chunks of an interrupted run (OUT.parts/)")
    s.add_argument("--plot", metavar="DIR", help="write plots (PNG and SVG) to this folder")
    s.add_argument("-q", "--quiet", action="store_true",
                   help="no progress bar and no summary")


def _budget(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of designs ≥ 1, got {text!r}")
    return int(text)


def _tune(sub: Any) -> None:
    t = sub.add_parser("tune", help="the best design within bounds that passes every "
                                    "requirement")
    t.add_argument("problem", help="a TOML problem file")
    t.add_argument("--vary", action="append", required=True, metavar="PATH=LO:HI",
                   help="a parameter and its bounds, e.g. controller.eta=0.05:0.5 (repeat)")
    goal = t.add_mutually_exclusive_group(required=True)
    goal.add_argument("--maximize", metavar="TARGET",
                      help="a metric (area, chebyshev_radius, min_tension, ...) or a varied "
                           "parameter")
    goal.add_argument("--minimize", metavar="TARGET")
    t.add_argument("--method", choices=METHODS, help="bound method (default: the file's)")
    t.add_argument("--budget", type=_budget, default=200,
                   help="designs evaluated at most (default 200)")
    t.add_argument("--json", action="store_true", help="one JSON object on stdout")


#: Each subcommand's parser, in the order ``--help`` lists them.
SUBCOMMANDS = {"query": _query, "check": _check, "report": _report, "baseline": _baseline,
               "simulate": _simulate, "sweep": _sweep, "tune": _tune}


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``certify`` with every subcommand."""
    parser = Parser(prog="certify", description=(
        "Certify the set-points a sliding-mode controlled cable-suspended robot reaches with "
        "every cable in tension."))
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for add in SUBCOMMANDS.values():
        add(sub)
    return parser
