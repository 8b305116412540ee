"""``certify sweep SWEEP.toml -o OUT``: evaluate every design of a sweep file.

Exit status: 0 the table is written, 2 bad input (nothing is written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from certify.cli.common import ExitCode


def run(args: argparse.Namespace) -> ExitCode:
    from certify.sweep import load_sweep, run_sweep
    from certify.sweep.engine import make_engine
    from certify.sweep.run import check_output
    from certify.sweep.summary import format_summary

    sweep = load_sweep(args.sweep)
    output = Path(args.output)
    check_output(output)
    if args.plot:
        from certify.report.files import check_folder_target

        check_folder_target("--plot", Path(args.plot))
    engine = make_engine(args.workers, args.scheduler)
    show = not args.quiet and sys.stdout.isatty()
    bar = None
    if show:
        from tqdm import tqdm

        bar = tqdm(total=sweep.size, unit="design", file=sys.stderr, leave=False)

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.n = done
            bar.refresh()

    try:
        result = run_sweep(sweep, output, engine, resume=args.resume, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    if args.plot:
        from certify.sweep.plots import write_plots

        write_plots(result, Path(args.plot))
    if not args.quiet:
        print(format_summary(result, str(output)))
    return ExitCode.OK
