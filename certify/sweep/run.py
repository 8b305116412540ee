"""Running a sweep: chunks of designs to an engine, checkpoints, the table written once.

:func:`run_sweep` evaluates every design of a :class:`~certify.sweep.spec.Sweep`
with :func:`certify.batch.evaluate` (refused designs kept as rows with their
reason), chunk by chunk on an :class:`~certify.sweep.engine.Engine`, storing
each finished chunk (:mod:`certify.sweep.checkpoint`) so that ``resume``
after a kill computes only the rest; the final table, ordered by design, is the
same whatever the engine and however often the run was interrupted.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from certify.errors import ProblemError
from certify.problem import Problem, load_problem
from certify.sweep.checkpoint import Checkpoints, checkpoint_key
from certify.sweep.designs import check_parameters, design_overrides
from certify.sweep.engine import Chunk, Engine, SerialEngine
from certify.sweep.spec import Sweep

if TYPE_CHECKING:
    import pandas as pd

#: The table formats an output name may end in.
FORMATS = (".csv", ".parquet")


@dataclass(frozen=True)
class SweepResult:
    """A finished sweep: its table and how it was computed.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per design (index ``design``): the varied parameters, each
        metric and its status, and ``reason`` (why a design was refused; empty
        otherwise).
    reused : int
        Chunks taken from checkpoints.
    computed : int
        Chunks evaluated in this run.
    engine : str
        What evaluated them.
    notes : tuple of str
        E.g. checkpoints that could not be reused.
    """

    sweep: Sweep
    problem: Problem
    table: pd.DataFrame
    reused: int
    computed: int
    engine: str
    notes: tuple[str, ...] = ()


def check_output(output: Path) -> None:
    """Refuse, before computing, an output that is not a .csv or .parquet file that can
    be written."""
    from certify.report.files import OutputError, check_file_target
    from certify.sweep.checkpoint import check_parts_folder

    if output.suffix.lower() not in FORMATS:
        raise OutputError(f"-o {output}: expected a file name ending in .csv or .parquet, "
                          f"got {output.suffix or 'no suffix'!r}")
    check_file_target("-o", output)
    check_parts_folder(output)


def chunks_of(sweep: Sweep, overrides: dict[str, list[Any]]) -> list[Chunk]:
    """The sweep's designs cut into chunks of ``sweep.chunk`` designs (the last may be
    shorter), each with the designs it validates."""
    from certify.sweep.validate import chosen_designs

    size, step = sweep.size, sweep.chunk
    chosen = (None if sweep.validate is None
              else chosen_designs(size, sweep.validate))
    out = []
    for i, start in enumerate(range(0, size, step)):
        mine = (None if chosen is None or sweep.validate is None else
                (sweep.validate, frozenset(d for d in chosen if start <= d < start + step)))
        out.append(Chunk(i, start, {p: v[start:start + step] for p, v in overrides.items()},
                         mine))
    return out


def sweep_problem(sweep: Sweep) -> Problem:
    """The base problem of ``sweep`` (errors name the problem file)."""
    return load_problem(sweep.problem_path)


def run_sweep(sweep: Sweep, output: Path | None = None, engine: Engine | None = None,
              resume: bool = False,
              progress: Callable[[int, int], None] | None = None) -> SweepResult:
    """Evaluate every design of ``sweep``.

    Parameters
    ----------
    output : Path, optional
        Where the table goes (.csv or .parquet), written atomically; checkpoints
        are kept in ``OUT.parts/`` until then.  None: nothing is written and
        nothing checkpointed.
    engine : Engine, optional
        Default: this process.
    resume : bool
        Reuse the checkpoints of an interrupted run of the same sweep.
    progress : callable, optional
        Called with (designs done, designs in all) after each chunk.

    Raises
    ------
    ProblemError
        The base problem cannot be read, or a parameter is not a field of it.
    """
    import pandas as pd

    engine = engine or SerialEngine()
    problem = sweep_problem(sweep)
    overrides = design_overrides(sweep)
    check_parameters(sweep, problem, overrides)
    if output is not None:
        check_output(output)
    chunks = chunks_of(sweep, overrides)
    tables: dict[int, pd.DataFrame] = {}
    notes: list[str] = []
    store = None
    if output is not None:
        key = checkpoint_key(sweep.digest, sweep.chunk, sweep.size)
        store, note = Checkpoints.open(output, key, resume)
        if note:
            notes.append(note)
        for i in sorted(store.finished()):
            stored = store.load(i) if i < len(chunks) else None
            if stored is not None and _matches(stored, chunks[i]):
                tables[i] = stored
            elif i < len(chunks):
                notes.append(f"{store.path(i)}: unreadable or not this chunk's designs; "
                             "computed again")
    done = sum(len(t) for t in tables.values())
    if progress:
        progress(done, sweep.size)
    todo = [c for c in chunks if c.index not in tables]
    try:
        for index, table in engine.run(problem, todo, sweep.metrics, sweep.method):
            tables[index] = table
            if store is not None:
                store.save(index, table)
            done += len(table)
            if progress:
                progress(done, sweep.size)
    except BaseException:
        if store is not None and not store.finished():
            store.remove()            # nothing to resume from: leave nothing behind
        raise
    table = pd.concat([tables[i] for i in range(len(chunks))]) if chunks else pd.DataFrame()
    if output is not None:
        write_table(table, output)
        assert store is not None
        store.remove()
    return SweepResult(sweep, problem, table, reused=len(chunks) - len(todo),
                       computed=len(todo), engine=engine.describe(), notes=tuple(notes))


def _matches(table: pd.DataFrame, chunk: Chunk) -> bool:
    """A stored table is this chunk's: its designs' numbers and parameter values."""
    index = list(table.index)
    if index != list(range(chunk.start, chunk.start + len(index))):
        return False
    for path, values in chunk.overrides.items():
        if path not in table.columns or list(table[path]) != list(values):
            return False
    return len(index) == len(next(iter(chunk.overrides.values()), index))


def write_table(table: pd.DataFrame, output: Path) -> None:
    """The table as CSV or Parquet (by the suffix), written atomically."""
    from certify.report.files import atomic_write

    buffer = io.BytesIO()
    if output.suffix.lower() == ".parquet":
        try:
            table.to_parquet(buffer)
        except ImportError:
            raise ProblemError(f"-o {output}: Parquet needs pyarrow (pip install pyarrow), "
                               "or write .csv") from None
    else:
        table.to_csv(buffer)
    atomic_write(output, buffer.getvalue())
