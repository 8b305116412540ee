"""Plots of a sweep's table: each ``*_plot`` draws on an axes (a new figure when none is
given) and returns it; :func:`write_plots` picks the plots for the sweep's shape.

- one varied parameter: a line per metric against it (:func:`line_plot`);
- a grid of two: a heat map per metric with the pass/fail boundary drawn
  (:func:`heat_map`);
- anything else (a sample, a grid of three or more): a scatter matrix of the
  parameters coloured by pass (:func:`scatter_matrix`).

Designs without a number for the metric (empty, unbounded, inconclusive,
refused) are left out of a line and blank in a heat map, never drawn as zero.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.batch import FLAGS

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from certify.sweep.run import SweepResult

#: What marks a design as passing in the plots, in order of preference.
VERDICTS = ("pass", "certified")


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=(6.0, 4.0), layout="constrained").add_subplot()


def _numeric(table: pd.DataFrame, column: str) -> np.ndarray:
    """A column as floats (NA as nan); a vector parameter as the index of its value."""
    series = table[column]
    if series.map(lambda v: isinstance(v, list | tuple | np.ndarray)).any():
        keys = series.map(lambda v: tuple(np.ravel(v)))
        order = {k: i for i, k in enumerate(dict.fromkeys(keys))}
        return keys.map(order).to_numpy(dtype=float)
    if series.map(lambda v: isinstance(v, str)).any():
        # text values (a motion kind, a method): their order of first appearance
        order = {k: i for i, k in enumerate(dict.fromkeys(series))}
        return series.map(order).to_numpy(dtype=float)
    return series.astype("Float64").to_numpy(dtype=float, na_value=np.nan)


def verdict(table: pd.DataFrame) -> str | None:
    """The flag column that says pass / fail, if the sweep computed one."""
    return next((v for v in VERDICTS if v in table.columns), None)


def line_plot(table: pd.DataFrame, parameter: str, metric: str,
              ax: Axes | None = None) -> Axes:
    """``metric`` against ``parameter``; designs that pass marked when known."""
    ax = _axes(ax)
    x, y = _numeric(table, parameter), _numeric(table, metric)
    order = np.argsort(x, kind="stable")
    ax.plot(x[order], y[order], "-", color="0.3", lw=1.2)
    flag = verdict(table)
    if flag is not None:
        ok = table[flag].fillna(False).astype(bool).to_numpy()
        ax.plot(x[ok], y[ok], "o", color="tab:green", ms=4, label=f"{flag}")
        ax.plot(x[~ok], y[~ok], "x", color="tab:red", ms=5, label=f"not {flag}")
        ax.legend(loc="best", fontsize="small")
    ax.set_xlabel(parameter)
    ax.set_ylabel(metric)
    ax.grid(True, alpha=0.3)
    return ax


def heat_map(table: pd.DataFrame, x_parameter: str, y_parameter: str, metric: str,
             ax: Axes | None = None) -> Axes:
    """``metric`` over a grid of two parameters, the pass/fail boundary as a contour."""
    ax = _axes(ax)
    x, y, z = (_numeric(table, c) for c in (x_parameter, y_parameter, metric))
    xs, ys = np.unique(x), np.unique(y)
    grid = np.full((len(ys), len(xs)), np.nan)
    grid[np.searchsorted(ys, y), np.searchsorted(xs, x)] = z
    mesh = ax.pcolormesh(xs, ys, grid, shading="nearest", cmap="viridis")
    ax.figure.colorbar(mesh, ax=ax, label=metric)
    flag = verdict(table)
    if flag is not None and len(xs) > 1 and len(ys) > 1:
        ok = np.zeros((len(ys), len(xs)))
        ok[np.searchsorted(ys, y), np.searchsorted(xs, x)] = (
            table[flag].fillna(False).astype(bool).to_numpy())
        if 0 < ok.sum() < ok.size:
            ax.contour(xs, ys, ok, levels=[0.5], colors="white", linewidths=1.5)
            ax.set_title(f"white line: {flag} boundary", fontsize="small")
    ax.set_xlabel(x_parameter)
    ax.set_ylabel(y_parameter)
    return ax


def scatter_matrix(table: pd.DataFrame, parameters: tuple[str, ...],
                   fig: Figure | None = None) -> Figure:
    """Every pair of parameters, each design a dot coloured by pass (grey when unknown)."""
    from matplotlib.figure import Figure

    n = len(parameters)
    fig = fig or Figure(figsize=(2.2 * n + 1, 2.2 * n + 1), layout="constrained")
    axes = np.atleast_2d(fig.subplots(n, n, squeeze=False))
    flag = verdict(table)
    ok = (table[flag].fillna(False).astype(bool).to_numpy() if flag is not None
          else np.zeros(len(table), dtype=bool))
    colours = np.where(ok, "tab:green", "tab:red") if flag is not None else "0.4"
    values = {p: _numeric(table, p) for p in parameters}
    for i, py in enumerate(parameters):
        for j, px in enumerate(parameters):
            ax = axes[i, j]
            if i == j:
                ax.hist(values[px][~np.isnan(values[px])], bins=20, color="0.6")
            else:
                ax.scatter(values[px], values[py], s=4, c=colours, linewidths=0)
            if i == n - 1:
                ax.set_xlabel(px, fontsize="small")
            if j == 0:
                ax.set_ylabel(py, fontsize="small")
    if flag is not None:
        fig.suptitle(f"green: {flag}, red: not {flag}", fontsize="small")
    return fig


def _figure_bytes(fig: Figure, fmt: str) -> bytes:
    buffer = io.BytesIO()
    # a fixed date keeps the SVG the same from run to run
    metadata: dict[str, Any] = {"Date": None} if fmt == "svg" else {}
    fig.savefig(buffer, format=fmt, dpi=120, metadata=metadata)
    return buffer.getvalue()


def sweep_figures(result: SweepResult) -> dict[str, Figure]:
    """The figures :func:`write_plots` writes, by file stem."""
    sweep, table = result.sweep, result.table
    params = sweep.parameters
    numeric = [m for m in sweep.metrics if m not in FLAGS]
    figures: dict[str, Figure] = {}
    if len(params) == 1:
        for m in numeric:
            figures[m] = line_plot(table, params[0], m).figure  # type: ignore[assignment]
    elif len(params) == 2 and sweep.grid is not None:
        for m in numeric:
            figures[m] = heat_map(table, params[0], params[1], m).figure  # type: ignore[assignment]
    else:
        figures["parameters"] = scatter_matrix(table, params)
    return figures


def write_plots(result: SweepResult, folder: Path) -> list[Path]:
    """Write the sweep's figures to ``folder`` as PNG and SVG; the paths written."""
    from certify.report.files import atomic_write

    written = []
    for stem, fig in sweep_figures(result).items():
        for fmt in ("png", "svg"):
            path = folder / f"{stem}.{fmt}"
            atomic_write(path, _figure_bytes(fig, fmt))
            written.append(path)
    return written
