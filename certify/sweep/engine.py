"""Engines: where a sweep's chunks of designs are evaluated.

Every engine maps :func:`evaluate_chunk` over chunks and yields each finished
chunk's table as it arrives, in any order; the sweep orders them by chunk index,
so the final table is the same whatever the engine.

- :class:`SerialEngine`: in this process (one worker).
- :class:`ProcessEngine`: a local process pool (:mod:`concurrent.futures`).  A
  worker that dies takes its chunks with it; they are submitted again to a fresh
  pool, up to :data:`RETRIES` times.
- :class:`DaskEngine`: a Dask distributed cluster: a ``LocalCluster`` of N
  worker processes, or a running scheduler at ``tcp://HOST:PORT``.  Dask
  re-runs the tasks of a lost worker on the others itself.  Dask is the
  optional extra ``certify[distributed]``, imported only here.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from certify.errors import CertifyError
from certify.problem import Problem
from certify.sweep.spec import Validation

if TYPE_CHECKING:
    import pandas as pd

#: How many times a chunk whose worker died is submitted again.
RETRIES = 3


def worker_context() -> Any:
    """The multiprocessing context of local worker processes: ``forkserver``, whose
    workers start from a clean single-threaded process (a fork of a process with
    threads, a Dask client's or a test runner's, can inherit a held lock and hang)."""
    import multiprocessing

    return multiprocessing.get_context("forkserver")


@dataclass(frozen=True)
class Chunk:
    """Designs ``start`` … ``start + len − 1`` of a sweep and their parameter values.

    ``validate``: the numbers of the designs of this chunk to simulate, and how
    (:mod:`certify.sweep.validate`).
    """

    index: int
    start: int
    overrides: dict[str, list[Any]]
    validate: tuple[Validation, frozenset[int]] | None = None


def evaluate_chunk(problem: Problem, chunk: Chunk, metrics: Sequence[str],
                   method: str | None) -> tuple[int, pd.DataFrame]:
    """One chunk's table (:func:`certify.batch.evaluate`, refused designs kept as
    rows), indexed by the designs' numbers in the sweep, with the validation
    columns when the sweep validates."""
    from certify.batch import evaluate

    # one thread: the engine's workers are the sweep's parallelism
    table = evaluate(problem, chunk.overrides, metrics, method, refused="row",
                     first_design=chunk.start, workers=1)
    if chunk.validate is not None:
        table = _with_validation(problem, chunk, method, table)
    return chunk.index, table


def _with_validation(problem: Problem, chunk: Chunk, method: str | None,
                     table: pd.DataFrame) -> pd.DataFrame:
    import pandas as pd

    from certify.overrides import with_overrides
    from certify.sweep.validate import validate_design

    assert chunk.validate is not None
    validation, chosen = chunk.validate
    points: list[int | None] = []
    failures: list[int | None] = []
    ratios: list[float | None] = []
    for i, design in enumerate(table.index):
        found = None
        if design in chosen and table.loc[design, "reason"] == "":
            values = {p: v[i] for p, v in chunk.overrides.items()}
            found = validate_design(with_overrides(problem, values), method, validation)
        points.append(None if found is None else found.points)
        failures.append(None if found is None else found.failures)
        ratios.append(None if found is None else found.safe_ratio)
    table = table.copy()
    table["sim_points"] = pd.array(points, dtype="Int64")
    table["sim_failures"] = pd.array(failures, dtype="Int64")
    table["sim_safe_ratio"] = pd.array(ratios, dtype="Float64")
    return table


class Engine(Protocol):
    """Evaluates chunks of designs somewhere."""

    #: How many chunks run at once.
    workers: int

    def run(self, problem: Problem, chunks: Sequence[Chunk], metrics: Sequence[str],
            method: str | None) -> Iterator[tuple[int, pd.DataFrame]]:
        """Yield (chunk index, table) for every chunk, as each finishes."""
        ...

    def describe(self) -> str:
        """What the summary says the sweep ran on."""
        ...


@dataclass
class SerialEngine:
    """Every chunk in this process, in order."""

    workers: int = 1

    def run(self, problem: Problem, chunks: Sequence[Chunk], metrics: Sequence[str],
            method: str | None) -> Iterator[tuple[int, pd.DataFrame]]:
        for chunk in chunks:
            yield evaluate_chunk(problem, chunk, metrics, method)

    def describe(self) -> str:
        return "this process"


@dataclass
class ProcessEngine:
    """A local pool of ``workers`` processes, about two chunks per worker in flight (so
    an interruption loses little, and a dead worker is blamed only for its own)."""

    workers: int

    def run(self, problem: Problem, chunks: Sequence[Chunk], metrics: Sequence[str],
            method: str | None) -> Iterator[tuple[int, pd.DataFrame]]:
        from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
        from concurrent.futures.process import BrokenProcessPool

        queue = list(chunks)
        attempts = {c.index: 0 for c in chunks}
        while queue:
            pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=worker_context())
            running: dict[Future[tuple[int, pd.DataFrame]], Chunk] = {}
            broken: list[Chunk] = []
            try:
                while (queue or running) and not broken:
                    while queue and len(running) < 2 * self.workers:
                        chunk = queue.pop(0)
                        running[pool.submit(evaluate_chunk, problem, chunk, metrics,
                                            method)] = chunk
                    done, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in done:
                        chunk = running.pop(future)
                        try:
                            result = future.result()
                        except BrokenProcessPool:
                            broken.append(chunk)
                            continue
                        yield result
                if broken:
                    # every chunk in flight went down with the pool: each is charged
                    broken += running.values()
                    for chunk in broken:
                        attempts[chunk.index] += 1
                        if attempts[chunk.index] > RETRIES:
                            raise CertifyError(
                                f"chunk {chunk.index} (designs from {chunk.start}): its worker "
                                f"died {attempts[chunk.index]} times; giving up (see the "
                                "workers' memory and logs)")
                    queue = sorted(broken, key=lambda c: c.index) + queue
            finally:
                # an interruption or an error: nothing waits for chunks no one will read
                pool.shutdown(wait=not broken and not running, cancel_futures=True)

    def describe(self) -> str:
        return f"a local process pool of {self.workers} workers"


@dataclass
class DaskEngine:
    """A Dask distributed cluster: a new ``LocalCluster`` of ``workers`` processes, or
    the running scheduler at ``address``."""

    workers: int
    address: str | None = None

    def run(self, problem: Problem, chunks: Sequence[Chunk], metrics: Sequence[str],
            method: str | None) -> Iterator[tuple[int, pd.DataFrame]]:
        try:
            from dask.distributed import Client, LocalCluster, as_completed
        except ImportError:
            raise CertifyError("--scheduler needs Dask: pip install 'certify[distributed]'"
                               ) from None
        cluster = None
        if self.address is None:
            cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                   processes=True, dashboard_address=":0")
            client = Client(cluster)
        else:
            try:
                client = Client(self.address, timeout="10s")
            except OSError as exc:
                raise CertifyError(f"--scheduler {self.address}: cannot connect ({exc})"
                                   ) from None
        try:
            # a key of this run only: another sweep on the same scheduler never shares it
            run = uuid.uuid4().hex
            futures = [client.submit(evaluate_chunk, problem, c, metrics, method, pure=False,
                                     retries=RETRIES, key=f"certify-chunk-{run}-{c.index}")
                       for c in chunks]
            for future in as_completed(futures):
                yield future.result()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()

    def describe(self) -> str:
        if self.address is None:
            return f"a Dask LocalCluster of {self.workers} workers"
        return f"the Dask scheduler at {self.address}"


def make_engine(workers: int | None = None, scheduler: str | None = None) -> Engine:
    """The engine ``--workers`` / ``--scheduler`` ask for.

    ``scheduler``: ``local:N`` (a Dask LocalCluster of N workers) or
    ``tcp://HOST:PORT``; otherwise a process pool of ``workers`` (default: the
    core count), or this process for one worker.

    Raises
    ------
    CertifyError
        A malformed ``scheduler`` or a worker count below 1.
    """
    if scheduler is not None:
        if scheduler.startswith("local:"):
            count = scheduler.removeprefix("local:")
            if not count.isdigit() or int(count) < 1:
                raise CertifyError(f"--scheduler: expected local:N with N ≥ 1, got "
                                   f"{scheduler!r}")
            return DaskEngine(int(count))
        if scheduler.startswith("tcp://") and len(scheduler) > len("tcp://"):
            return DaskEngine(workers or 1, scheduler)
        raise CertifyError(f"--scheduler: expected local:N or tcp://HOST:PORT, got "
                           f"{scheduler!r}")
    count = workers if workers is not None else (os.cpu_count() or 1)
    if count < 1:
        raise CertifyError(f"--workers: expected at least 1, got {count}")
    return SerialEngine() if count == 1 else ProcessEngine(count)
