"""Validation helpers shared by the problem reader and the region parser.

Every failure raises :class:`~certify.errors.ProblemError` with the message
``<where>: <field> must be <expected>, got <found>`` so a user can fix the
file without reading a traceback.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from certify.errors import ProblemError


def describe(value: Any) -> str:
    """Render a found value for an error message: short, with its type when useful."""
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, dict):
        return f"a table with keys {sorted(value)}"
    if isinstance(value, list):
        text = repr(value)
        return text if len(text) <= 60 else text[:57] + "...]"
    return repr(value)


def fail(where: str, field: str, expected: str, found: Any) -> ProblemError:
    """Build the error for ``field`` of ``where`` (a file name or ``--region``)."""
    return ProblemError(f"{where}: {field} must be {expected}, got {describe(found)}")


#: The supported range of each numeric field of a problem file (``docs/numerics.md``).
#: Outside it double precision cannot carry the tension conditions (products of
#: gains, distances and forces overflow, or masses underflow to subnormals), so
#: a file is refused rather than answered; inside it every coefficient is finite.
SUPPORTED: dict[str, tuple[float, float]] = {
    "robot.mass": (1e-3, 1e6),
    "robot.inertia": (1e-9, 1e9),
    "robot.base_half_edge": (1e-3, 1e3),
    "robot.platform_half_edge": (1e-4, 1e3),
    "robot.gravity": (1e-2, 1e3),
    "robot.base": (-1e3, 1e3),
    "robot.platform": (-1e2, 1e2),
    "robot.center_of_mass": (-1e2, 1e2),
    "controller.lambda": (1e-4, 1e4),
    "controller.eta": (1e-6, 1e6),
    "disturbance.force": (0.0, 1e7),
    "motion.start": (-1e3, 1e3),
    "motion.depth_range": (1e-3, 1e3),
    "certify.min_tension": (0.0, 1e7),
    "certify.max_tension": (0.0, 1e7),
    "certify.layer_width": (1e-9, 1e6),
    "certify.sample_time": (1e-6, 1e3),
    "requirements.min_tension": (0.0, 1e7),
    "requirements.disturbance_scale": (0.0, 1e7),
    "requirements.reaching_rate": (1e-6, 1e6),
    "requirements.area": (0.0, 1e7),
}


@functools.lru_cache(maxsize=1024)
def supported_range(field: str) -> tuple[float, float] | None:
    """The supported range of ``field`` (an index such as ``[0]`` ignored)."""
    return SUPPORTED.get(field.split("[", 1)[0])


def number(where: str, field: str, value: Any, *, positive: bool = False,
           nonnegative: bool = False) -> float:
    """A finite real number, optionally > 0 or >= 0, within the field's supported
    range (:data:`SUPPORTED`) when it has one."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise fail(where, field, "a number", value)
    span = supported_range(field)
    # the common case, checked before any message is composed
    if isinstance(value, float) and span is not None and span[0] <= value <= span[1] and (
            not positive or value > 0) and (not nonnegative or value >= 0):
        return value
    # A field with a supported range names it for every refused value (zero, negative
    # and infinite ones included), so the message says what would be accepted.
    within = ("" if span is None else
              f"within the supported range [{span[0]:g}, {span[1]:g}] (docs/numerics.md)")
    finite = f"a finite number {within}".rstrip()
    try:
        x = float(value)
    except OverflowError:
        raise fail(where, field, finite, value) from None
    if not math.isfinite(x):
        raise fail(where, field, finite, value)
    if span is not None and not span[0] <= x <= span[1]:
        raise fail(where, field, within, value)
    if positive and not x > 0:
        raise fail(where, field, "> 0", value)
    if nonnegative and not x >= 0:
        raise fail(where, field, ">= 0", value)
    return x


def numbers_accepted(field: str, values: np.ndarray, *, positive: bool = False,
                     nonnegative: bool = False) -> np.ndarray:
    """Which of many real ``values`` (a float array) :func:`number` accepts for
    ``field``, all at once; the refused ones get their message from :func:`number`."""
    x = np.asarray(values, dtype=float)
    ok = np.isfinite(x)
    span = supported_range(field)
    if span is not None:
        ok &= (x >= span[0]) & (x <= span[1])
    if positive:
        ok &= x > 0
    if nonnegative:
        ok &= x >= 0
    return ok


def vector(where: str, field: str, value: Any, length: int, *, positive: bool = False,
           nonnegative: bool = False) -> tuple[float, ...]:
    """A list of exactly ``length`` finite numbers."""
    if not isinstance(value, list) or len(value) != length:
        raise fail(where, field, f"a list of {length} numbers", value)
    return tuple(number(where, f"{field}[{i}]", v, positive=positive, nonnegative=nonnegative)
                 for i, v in enumerate(value))


def scalar_or_vector(where: str, field: str, value: Any, length: int, *,
                     positive: bool = False) -> tuple[float, ...]:
    """One number broadcast to ``length`` entries, or a list of ``length`` numbers."""
    if isinstance(value, list):
        return vector(where, field, value, length, positive=positive)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise fail(where, field, f"a number or a list of {length} numbers", value)
    return (number(where, field, value, positive=positive),) * length


def text(where: str, field: str, value: Any, choices: Sequence[str] | None = None) -> str:
    """A string, optionally one of ``choices``."""
    if not isinstance(value, str):
        raise fail(where, field, "a string", value)
    if choices is not None and value not in choices:
        listed = ", ".join(repr(c) for c in choices)
        raise fail(where, field, f"one of {listed}", value)
    return value


def table(where: str, field: str, value: Any, allowed: Sequence[str],
          required: Sequence[str] = ()) -> dict[str, Any]:
    """A TOML table whose keys are all in ``allowed`` and include ``required``."""
    if not isinstance(value, dict):
        raise fail(where, field, "a table", value)
    for key in value:
        if key not in allowed:
            name = f"{field}.{key}" if field else key
            listed = ", ".join(allowed)
            raise ProblemError(f"{where}: unknown key {name!r}; expected one of: {listed}")
    for key in required:
        if key not in value:
            name = f"{field}.{key}" if field else key
            raise ProblemError(f"{where}: missing required key {name!r}")
    return value


def read_bytes(path: str | Path, error: type[Exception], expected: str) -> bytes:
    """The bytes of an input file, or ``error`` naming the file and what went wrong.

    ``expected`` names the kind of file for the directory case, e.g.
    "a TOML problem file".
    """
    where = str(path)
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise error(f"{where}: no such file") from None
    except IsADirectoryError:
        raise error(f"{where}: is a directory, expected {expected}") from None
    except OSError as exc:
        raise error(f"{where}: cannot be read ({exc.strerror})") from None
