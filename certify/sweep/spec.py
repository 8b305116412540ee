"""Sweep files: a base problem, what varies, what to compute.

A sweep file (TOML) names a base problem file, the metrics of
:func:`certify.batch.evaluate` to compute, and either a ``[grid]`` (every
combination of the values given per dotted problem path) or a ``[sample]``
(``n`` random designs within ranges, uniform or Latin hypercube).  The format is
documented in ``docs/sweeps.md``.  Every failure is a
:class:`~certify.errors.ProblemError` naming the file, the field, what was
expected and what was found.
"""

from __future__ import annotations

import hashlib
import math
import os
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from certify.errors import ProblemError
from certify.inputs import describe, fail
from certify.vocabulary import METHODS

#: How a ``[sample]`` draws its designs.
SAMPLE_METHODS = ("latin_hypercube", "uniform")
#: How a ``{ from, to, num }`` axis of a grid (or a sample range) is spaced.
SPACINGS = ("linear", "log")
#: The most designs a chunk (what one worker evaluates, what one checkpoint holds)
#: has by default; a small sweep is cut into about :data:`CHUNKS` chunks instead.
MAX_CHUNK = 1000
CHUNKS = 32
#: The fewest rays a simulated-safe area is estimated with.
MIN_RAYS = 8
#: The most designs a sweep may have (grid or sample).
MAX_DESIGNS = 10_000_000
_TOP_KEYS = ("problem", "method", "metrics", "grid", "sample", "chunk_size", "validate")


@dataclass(frozen=True)
class Axis:
    """The values one parameter of a grid takes (scalars, or vectors for a vector field)."""

    path: str
    values: tuple[Any, ...]


@dataclass(frozen=True)
class Range:
    """A sampled parameter's interval."""

    path: str
    low: float
    high: float
    spacing: str = "linear"


@dataclass(frozen=True)
class Sample:
    """``n`` random designs, drawn by ``method`` from ``seed``, within ``ranges``."""

    n: int
    seed: int
    method: str
    ranges: tuple[Range, ...]


@dataclass(frozen=True)
class Validation:
    """Simulation of certified set-points of some designs (``[validate]``).

    Attributes
    ----------
    designs : int
        How many designs are simulated (spread evenly over the sweep).
    set_points : int
        Certified set-points simulated per design.
    seed : int
        Of the set-points and the random policies.
    rays : int
        Rays of the simulated-safe boundary of an x-y design (0: not estimated).
    policies : tuple of str, or None
        Disturbance policies (the simulator's names); None: its standard set.
    """

    designs: int
    set_points: int
    seed: int
    rays: int = 16
    policies: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file.

    Attributes
    ----------
    path : str
        The sweep file, as given.
    problem_path : Path
        The base problem file (relative paths are taken from the sweep file's folder).
    method : str or None
        The bound method of every design; None for the problem's own.
    metrics : tuple of str
    grid : tuple of Axis, or None
    sample : Sample or None
        Exactly one of ``grid`` and ``sample`` is set.
    chunk_size : int or None
        Designs per chunk, when the file sets it (see :attr:`chunk`).
    validate : Validation or None
    digest : str
        SHA-256 of the sweep file's bytes and the base problem file's bytes:
        what checkpoints are keyed by.
    """

    path: str
    problem_path: Path
    method: str | None
    metrics: tuple[str, ...]
    grid: tuple[Axis, ...] | None
    sample: Sample | None
    chunk_size: int | None
    validate: Validation | None
    digest: str

    @property
    def parameters(self) -> tuple[str, ...]:
        """The dotted paths that vary, in the file's order."""
        if self.grid is not None:
            return tuple(axis.path for axis in self.grid)
        assert self.sample is not None
        return tuple(r.path for r in self.sample.ranges)

    @property
    def chunk(self) -> int:
        """Designs per chunk: the file's ``chunk_size``, or about a :data:`CHUNKS`-th of
        the sweep, at most :data:`MAX_CHUNK` (so every worker gets some work, and the
        chunking, which checkpoints are keyed by, depends on the file only)."""
        if self.chunk_size is not None:
            return self.chunk_size
        return max(1, min(MAX_CHUNK, -(-self.size // CHUNKS)))

    @property
    def size(self) -> int:
        """How many designs the sweep evaluates."""
        if self.grid is not None:
            return math.prod(len(axis.values) for axis in self.grid)
        assert self.sample is not None
        return self.sample.n


def load_sweep(path: str | Path) -> Sweep:
    """Read and validate a sweep file.

    Raises
    ------
    ProblemError
        The file cannot be read or parsed, or a field is missing or malformed
        (the message names the file and the field).
    """
    from certify.batch import METRICS

    where = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise ProblemError(f"{where}: cannot read the sweep file ({exc.strerror})") from None
    try:
        doc = tomllib.loads(raw.decode("utf-8-sig"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ProblemError(f"{where}: not a valid TOML sweep file ({exc})") from None
    unknown = sorted(set(doc) - set(_TOP_KEYS))
    if unknown:
        raise ProblemError(f"{where}: unknown key {unknown[0]!r}; expected one of: "
                           f"{', '.join(_TOP_KEYS)}")
    problem = doc.get("problem")
    if not isinstance(problem, str) or not problem:
        raise fail(where, "problem", "the path of a problem file (a string)", problem)
    problem_path = Path(problem)
    if not problem_path.is_absolute():
        problem_path = Path(os.path.normpath(Path(path).parent / problem_path))
    try:
        problem_bytes = problem_path.read_bytes()
    except OSError as exc:
        raise ProblemError(f"{where}: problem: cannot read {str(problem_path)!r} "
                           f"({exc.strerror})") from None
    method = doc.get("method")
    if method is not None and method not in METHODS:
        raise fail(where, "method", f"one of {', '.join(METHODS)}", method)
    metrics = doc.get("metrics", ["area"])
    if (not isinstance(metrics, list) or not metrics
            or not all(isinstance(m, str) for m in metrics)):
        raise fail(where, "metrics", "a non-empty list of metric names", metrics)
    bad = [m for m in metrics if m not in METRICS]
    if bad:
        raise fail(where, "metrics", f"names from {', '.join(METRICS)}", bad[0])
    if len(set(metrics)) != len(metrics):
        raise fail(where, "metrics", "each metric once", metrics)
    if ("grid" in doc) == ("sample" in doc):
        raise ProblemError(f"{where}: expected exactly one of [grid] and [sample], got "
                           f"{'both' if 'grid' in doc else 'neither'}")
    grid = _grid(where, doc["grid"]) if "grid" in doc else None
    sample = _sample(where, doc["sample"]) if "sample" in doc else None
    _overlapping(where, [a.path for a in grid] if grid else
                 [r.path for r in sample.ranges] if sample else [])
    if grid is not None and math.prod(len(a.values) for a in grid) > MAX_DESIGNS:
        raise ProblemError(f"{where}: grid: at most {MAX_DESIGNS:.0e} designs, got "
                           f"{' × '.join(str(len(a.values)) for a in grid)}")
    chunk = doc.get("chunk_size")
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, int)
                              or not 1 <= chunk <= 100_000):
        raise fail(where, "chunk_size", "an integer in [1, 100000]", chunk)
    validate = _validate(where, doc["validate"]) if "validate" in doc else None
    digest = hashlib.sha256(raw + b"\0" + problem_bytes).hexdigest()
    return Sweep(where, problem_path, method, tuple(metrics), grid, sample, chunk, validate,
                 digest)


def _path(where: str, table: str, key: Any) -> str:
    if not isinstance(key, str) or "." not in key or " " in key:
        raise fail(where, table, "dotted problem paths as keys, such as 'robot.mass'", key)
    return key


def _parameters(where: str, name: str, table: Any) -> Iterator[tuple[str, str, Any]]:
    """(path, field name for messages, spec) of each entry of a table of parameters."""
    if not isinstance(table, dict) or not table:
        raise fail(where, name, "a table of dotted problem paths", table)
    for key, spec in table.items():
        path = _path(where, name, key)
        yield path, f"{name}.{path!r}", spec


def _grid(where: str, table: Any) -> tuple[Axis, ...]:
    axes = []
    for path, field, spec in _parameters(where, "grid", table):
        if isinstance(spec, list):
            if not spec:
                raise fail(where, field, "a non-empty list of values", spec)
            axes.append(Axis(path, tuple(_values(where, field, spec))))
        elif isinstance(spec, dict):
            axes.append(Axis(path, tuple(_spaced(where, field, spec))))
        else:
            raise fail(where, field, "a list of values or { from, to, num [, spacing] }",
                       spec)
    return tuple(axes)


def _values(where: str, field: str, values: list[Any]) -> list[Any]:
    """A grid axis's explicit values: all finite numbers, all strings, or all vectors
    (lists of finite numbers) of one length; a design's field gets one of them."""
    def kind(v: Any) -> str | None:
        if isinstance(v, bool):
            return None
        if isinstance(v, int | float):
            return "number" if math.isfinite(v) else None
        if isinstance(v, str):
            return "string"
        if isinstance(v, list) and v and all(kind(x) == "number" for x in v):
            return f"vector of {len(v)}"
        return None

    kinds = [kind(v) for v in values]
    for v, k in zip(values, kinds, strict=True):
        if k is None:
            raise fail(where, field, "finite numbers, strings or lists of finite numbers",
                       v)
    if len(set(kinds)) > 1:
        raise fail(where, field, f"values of one kind (all {kinds[0]}s)", values)
    return [float(v) if k == "number" else v for v, k in zip(values, kinds, strict=True)]


def _overlapping(where: str, paths: list[str]) -> None:
    """Refuse two parameters that set the same field (a vector and its component, a
    table and a field in it): the table would misstate a design's value."""
    for i, a in enumerate(paths):
        for b in paths[i + 1:]:
            fa, fb = a.split("[")[0], b.split("[")[0]
            same = fa == fb and ("[" not in a or "[" not in b or a == b)
            nested = fb.startswith(fa + ".") or fa.startswith(fb + ".")
            if same or nested:
                raise ProblemError(f"{where}: parameters {a!r} and {b!r} both set "
                                   f"{min(fa, fb, key=len)}; vary each field once")


def _number(where: str, field: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(
            value):
        raise fail(where, field, "a finite number", value)
    return float(value)


def _spacing(where: str, field: str, spec: dict[str, Any], low: float, high: float) -> str:
    spacing = spec.get("spacing", "linear")
    if spacing not in SPACINGS:
        raise fail(where, f"{field}.spacing", f"one of {', '.join(SPACINGS)}", spacing)
    if spacing == "log" and not (low > 0 and high > 0):
        raise ProblemError(f"{where}: {field}: a log spacing needs positive ends, got "
                           f"{describe(low)} and {describe(high)}")
    return str(spacing)


def _spaced(where: str, field: str, spec: dict[str, Any]) -> list[float]:
    import numpy as np

    extra = sorted(set(spec) - {"from", "to", "num", "spacing"})
    if extra:
        raise ProblemError(f"{where}: {field}: unknown key {extra[0]!r}; expected from, to, "
                           "num, spacing")
    for key in ("from", "to", "num"):
        if key not in spec:
            raise ProblemError(f"{where}: {field}: missing {key!r} (expected from, to, num)")
    low = _number(where, f"{field}.from", spec["from"])
    high = _number(where, f"{field}.to", spec["to"])
    num = spec["num"]
    if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= 1_000_000:
        raise fail(where, f"{field}.num", "an integer in [1, 1000000]", num)
    spacing = _spacing(where, field, spec, low, high)
    values = (np.geomspace(low, high, num) if spacing == "log"
              else np.linspace(low, high, num))
    return [float(v) for v in values]


def _sample(where: str, table: Any) -> Sample:
    if not isinstance(table, dict):
        raise fail(where, "sample", "a table with n, seed, method and [sample.ranges]", table)
    extra = sorted(set(table) - {"n", "seed", "method", "ranges"})
    if extra:
        raise ProblemError(f"{where}: sample: unknown key {extra[0]!r}; expected n, seed, "
                           "method, ranges")
    n = table.get("n")
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_DESIGNS:
        raise fail(where, "sample.n", f"an integer in [1, {MAX_DESIGNS}]", n)
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise fail(where, "sample.seed", "a non-negative integer", seed)
    method = table.get("method", "latin_hypercube")
    if method not in SAMPLE_METHODS:
        raise fail(where, "sample.method", f"one of {', '.join(SAMPLE_METHODS)}", method)
    out = []
    for path, field, spec in _parameters(where, "sample.ranges", table.get("ranges")):
        if isinstance(spec, list) and len(spec) == 2:
            low, high = (_number(where, field, v) for v in spec)
            spacing = "linear"
        elif isinstance(spec, dict):
            extra = sorted(set(spec) - {"from", "to", "spacing"})
            if extra or "from" not in spec or "to" not in spec:
                raise fail(where, field, "{ from, to [, spacing] }", spec)
            low = _number(where, f"{field}.from", spec["from"])
            high = _number(where, f"{field}.to", spec["to"])
            spacing = _spacing(where, field, spec, low, high)
        else:
            raise fail(where, field, "[low, high] or { from, to [, spacing] }", spec)
        if not low < high:
            raise fail(where, field, "a range with low < high", spec)
        out.append(Range(path, low, high, spacing))
    return Sample(n, seed, str(method), tuple(out))


def _validate(where: str, table: Any) -> Validation:
    if not isinstance(table, dict):
        raise fail(where, "validate", "a table with designs and set_points", table)
    extra = sorted(set(table) - {"designs", "set_points", "seed", "rays", "policies"})
    if extra:
        raise ProblemError(f"{where}: validate: unknown key {extra[0]!r}; expected designs, "
                           "set_points, seed, rays, policies")
    values = {}
    for key, default, low, top in (("designs", 10, 0, 100_000), ("set_points", 20, 0, 10_000),
                                   ("seed", 0, 0, 2**31), ("rays", 16, 0, 1024)):
        v = table.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= top:
            raise fail(where, f"validate.{key}", f"an integer in [{low}, {top}]", v)
        values[key] = v
    if 0 < values["rays"] < MIN_RAYS:
        # fewer rays inscribe a polygon far inside the safe set: the ratio would overstate
        raise fail(where, "validate.rays", f"0 (no simulated-safe area) or at least {MIN_RAYS}",
                   values["rays"])
    policies = table.get("policies")
    if policies is not None:
        if (not isinstance(policies, list) or not policies
                or not all(isinstance(p, str) for p in policies)):
            raise fail(where, "validate.policies", "a non-empty list of policy names",
                       policies)
        from certify.errors import SimulationError
        from certify.simulate.policies import parse_policies

        try:
            parse_policies(policies)
        except SimulationError as exc:
            raise ProblemError(f"{where}: validate.policies: {exc}") from None
    return Validation(values["designs"], values["set_points"], values["seed"],
                      values["rays"], None if policies is None else tuple(policies))
