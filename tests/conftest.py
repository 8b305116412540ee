"""Shared fixtures.  Problem-file helpers only; keep this small and generic."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

# One BLAS thread per test process: the run spreads over every core with pytest-xdist,
# and the matrices are small (set before numpy is first imported by a test module).
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")


def toml_value(value: Any) -> str:
    """Render ``value`` as a TOML literal (inline tables for dicts, ``nan``/``inf`` kept)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        items = ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items())
        return "{ " + items + " }"
    raise TypeError(f"cannot render {value!r} as TOML")


def toml_document(doc: dict[str, Any]) -> str:
    """Render a document: top-level dicts become ``[sections]``, everything else a key."""
    lines = [f"{json.dumps(k)} = {toml_value(v)}" for k, v in doc.items()
             if not isinstance(v, dict)]
    for key, section in doc.items():
        if isinstance(section, dict):
            lines.append(f"\n[{json.dumps(key)}]")
            lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in section.items()]
    return "\n".join(lines) + "\n"


@pytest.fixture
def write_toml(tmp_path: Path) -> Callable[..., Path]:
    """Write a problem file under ``tmp_path`` and return its path.

    ``content`` is TOML text (``str``), raw ``bytes``, or a ``dict`` rendered with
    :func:`toml_document`.
    """

    def write(content: str | bytes | dict[str, Any], name: str = "problem.toml") -> Path:
        path = tmp_path / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            text = content if isinstance(content, str) else toml_document(content)
            path.write_text(text, encoding="utf-8")
        return path

    return write


@pytest.fixture
def inaccurate_solver(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every solve, through cvxpy or directly, reports "optimal_inaccurate" (after
    really solving), and the largest box's fallback solver finds no optimum."""
    from factories import no_log_area_optimum

    import certify.queries.solver as solver

    real, real_conic = solver.solve, solver.solve_conic

    def fake(prob: Any) -> str:
        real(prob)
        return "optimal_inaccurate"

    def fake_conic(*args: Any, **kwargs: Any) -> tuple[str, None]:
        real_conic(*args, **kwargs)
        return "optimal_inaccurate", None

    monkeypatch.setattr(solver, "solve", fake)
    monkeypatch.setattr(solver, "solve_conic", fake_conic)
    no_log_area_optimum(monkeypatch)

