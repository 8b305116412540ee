"""What a finished sweep says on stdout: how many designs, how many pass, the best ones."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from certify.batch import FLAGS, REFUSED
from certify.requirements import has_requirements
from certify.vocabulary import Status

if TYPE_CHECKING:
    import pandas as pd

    from certify.sweep.run import SweepResult


@dataclass(frozen=True)
class Best:
    """The design with the largest value of a numeric metric."""

    metric: str
    value: float
    design: int
    parameters: dict[str, Any]


def best_designs(table: pd.DataFrame, parameters: tuple[str, ...],
                 metrics: tuple[str, ...]) -> list[Best]:
    """Per numeric metric, the design where it is largest (ties: the first), among
    designs that have a number for it; none for a metric no design has."""
    out = []
    for m in metrics:
        if m in FLAGS:
            continue
        # a number that is the metric's value counts (not a search's ceiling, which is
        # a lower bound only)
        exact = table[f"{m}_status"].isin([Status.CERTIFIED.value, Status.NOT_CERTIFIED.value])
        values = table.loc[exact, m].dropna()
        if values.empty:
            continue
        design = int(values.idxmax())
        out.append(Best(m, float(values.loc[design]), design,
                        {p: _plain(table.loc[design, p]) for p in parameters}))
    return out


def _plain(value: Any) -> Any:
    return value.tolist() if hasattr(value, "tolist") else value


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value + 0.0:.6g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return str(value)


def format_summary(result: SweepResult, output: str | None = None) -> str:
    """The lines ``certify sweep`` prints."""
    sweep, table = result.sweep, result.table
    kind = ("grid " + " × ".join(str(len(a.values)) for a in sweep.grid) if sweep.grid
            else f"{sweep.sample.method.replace('_', ' ')} sample" if sweep.sample else "")
    refused = int((table[f"{sweep.metrics[0]}_status"] == REFUSED).sum()) if len(table) else 0
    lines = [f"sweep {sweep.path}: {len(table)} designs ({kind}) of {result.problem.path}, "
             f"method {sweep.method or result.problem.method}; {refused} refused"]
    chunks = result.reused + result.computed
    lines.append(f"computed {result.computed} of {chunks} chunks on {result.engine}"
                 + (f", {result.reused} reused from checkpoints" if result.reused else ""))
    if not has_requirements(result.problem) and "pass" in sweep.metrics:
        lines.append("pass: not applicable (the problem sets no requirement)")
    for flag in ("pass", "certified"):
        if flag == "pass" and not has_requirements(result.problem):
            continue
        if flag == "certified" and result.problem.requirements.region is None:
            continue
        if flag in sweep.metrics:
            count = int(table[flag].fillna(False).astype(bool).sum())
            lines.append(f"{flag}: {count} of {len(table)} designs")
    if "sim_points" in table.columns:
        simulated = table["sim_points"].notna()
        ratios = table["sim_safe_ratio"].dropna()
        text = (f"validation: {int(simulated.sum())} designs simulated at "
                f"{int(table['sim_points'].sum())} certified set-points, "
                f"{int(table['sim_failures'].sum())} failures")
        if len(ratios):
            text += (f"; certified / simulated-safe area {_fmt(float(ratios.min()))} to "
                     f"{_fmt(float(ratios.max()))}")
        lines.append(text)
    for best in best_designs(table, sweep.parameters, sweep.metrics):
        where = ", ".join(f"{p} = {_fmt(v)}" for p, v in best.parameters.items())
        lines.append(f"largest {best.metric}: {_fmt(best.value)} (design {best.design}: "
                     f"{where})")
    lines.extend(result.notes)
    if output:
        lines.append(f"wrote {output}")
    return "\n".join(lines)
