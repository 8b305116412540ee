"""The motion-dependent sections of an x-y-z report (the seed paper's Fig. 5).

The certified set is given by its slices at fixed set-point depth z_d, each a
union of up to four polygons; no volume is reported.  The Chebyshev disc and
the nearest-point projection are not defined for x-y-z motion, and the report
says so rather than giving a number.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from certify.baseline import result_word
from certify.metrics import METRIC_NAMES
from certify.report.facts import NOT_IN_3D, MethodFacts, ReportFacts
from certify.report.markup import number
from certify.report.render import (
    _answer_rows,
    _metric_text,
    _point,
    _validation_bounds,
    figure,
    finish_method_rows,
    table,
)
from certify.report.validation import VOLUME_EDGE_POINTS, VOLUME_GRID
from certify.sets import PlanarSet
from certify.vocabulary import Status


def _z0(facts: ReportFacts) -> float:
    return float(facts.problem.motion.start[2])


def _area(sl: PlanarSet) -> Any:
    return "unbounded" if sl.status is Status.UNBOUNDED else sl.area


def _depth_range(facts: ReportFacts) -> str:
    lo, hi = facts.problem.motion.depth_range
    return f"[{number(lo)}, {number(hi)}]" if np.isfinite(hi) else f"[{number(lo)}, ∞)"


def _sentence(facts: ReportFacts) -> str:
    depths = facts.depths
    text = (f"The {facts.main.name} method certifies set-points (x_d, y_d, z_d) slice by "
            f"slice: at each set-point depth z_d the certified (x_d, y_d) are a union of up "
            f"to four polygons, one per quadrant of x-y motion about the start; no volume is "
            f"reported. Depths asked about ([motion] depth_range): {_depth_range(facts)} m; "
            f"listed: {len(depths)} depths from {number(depths[0])} to {number(depths[-1])} m")
    if not np.isfinite(facts.problem.motion.depth_range[1]):
        text += " (the range is unbounded: the listed depths span 0.5 to 2 times the start's)"
    return text + "."


def _trend(facts: ReportFacts) -> str:
    series = facts.main.series
    if series is None or not len(series.depths):
        return ""
    z0 = _z0(facts)
    areas = series.areas
    parts = [f"{number(areas[0], 4)} m² at z_d = {number(series.depths[0])} m"]
    if series.depths[0] < z0 < series.depths[-1]:
        parts.append(f"{number(series.at(z0).area or 0.0, 4)} m² at the start depth "
                     f"{number(z0)} m")
    parts.append(f"{number(areas[-1], 4)} m² at z_d = {number(series.depths[-1])} m")
    text = (f"The certified x-y area ({facts.main.name} method, over the "
            f"{len(series.depths)} depths of the area figure) is " + ", ".join(parts))
    below = areas[series.depths >= z0]
    if len(below) > 1 and not np.isnan(below).any():
        steps = np.diff(below)
        if np.all(steps <= 1e-12):
            text += ("; below the start it decreases with increasing depth (the paper's "
                     "Fig. 5: \"the feasible area in the x-y plane decreases with increasing "
                     "z\")")
        elif np.all(steps >= -1e-12):
            text += "; below the start it does not decrease with depth"
        else:
            text += "; below the start it is not monotone in depth"
    return text + "."


def _slice_rows(facts: ReportFacts) -> tuple[list[str], list[tuple[Any, ...]]]:
    z0 = _z0(facts)
    header = ["depth z_d (m)", *(f"{m.name} area (m²)" for m in facts.methods),
              f"{facts.main.name}: non-empty pieces", f"{facts.main.name}: union", "note"]
    rows = []
    for z in facts.depths:
        main = facts.main.series.at(z)  # type: ignore[union-attr]
        shape = "-"
        if main.status is Status.CERTIFIED and main.area:
            shape = "convex" if main.is_convex else "not convex"
        rows.append((z, *(_area(m.series.at(z)) for m in facts.methods),  # type: ignore[union-attr]
                     len(main.nonempty_pieces), shape,
                     "start depth" if abs(z - z0) <= 1e-12 else ""))
    return header, rows


def _piece_rows(facts: ReportFacts) -> list[tuple[Any, ...]]:
    rows = []
    for z in facts.depths:
        for piece in facts.main.series.at(z).pieces:  # type: ignore[union-attr]
            q = f"({piece.quadrant[0]:+d}, {piece.quadrant[1]:+d})"
            if piece.is_empty:
                rows.append((z, q, "empty", "-", "-"))
            elif not piece.is_bounded:
                rows.append((z, q, "unbounded", "-", "-"))
            else:
                rows.append((z, q, "certified", piece.area,
                             "; ".join(_point(v) for v in piece.vertices)))
    return rows


def _answers(facts: ReportFacts) -> list[tuple[Any, ...]]:
    rows = _answer_rows(facts)
    extra = [("chebyshev", "-", NOT_IN_3D, "-"), ("project", "-", NOT_IN_3D, "-")]
    return rows[:1] + extra + rows[1:]


def _series_cells(m: Any) -> tuple[Any, Any, Any]:
    series = m.series
    if series is None:
        return None, None, None
    at_start = series.at(float(m.region.problem.motion.start[2]))
    return _area(at_start), series.smallest, series.largest


def _box_volume(m: MethodFacts) -> float | None:
    return m.box.area   # the product of the box's sides: its volume in 3-D


def _method_rows(facts: ReportFacts) -> tuple[list[str], list[tuple[Any, ...]]]:
    header = ["method", "area at the start depth (m²)", "area / report method's",
              "smallest slice area (m²)", "largest slice area (m²)",
              "largest box volume (m³)", "max disturbance scale", "max reaching rate (m/s²)",
              "tension margin (N)", "requirements"]
    base = _series_cells(facts.main)[0]
    rows = []
    for m in facts.methods:
        metrics = {x.name: x for x in m.metrics}
        start, small, large = _series_cells(m)
        ratio = start / base if isinstance(start, float) and isinstance(base, float) and base \
            else None
        rows.append((m.name + (" (report)" if m is facts.main else ""), start, ratio, small,
                     large, _box_volume(m),
                     *(_metric_text(metrics[n]) for n in METRIC_NAMES[1:]),
                     result_word(m.check.status).upper()))
    return finish_method_rows(header, rows, facts)


def _levels(facts: ReportFacts) -> tuple[list[str], list[tuple[Any, ...]]]:
    axes = [j for j in range(3) if any(lv.force[j] for lv in facts.levels)] or [0, 1, 2]
    title = "disturbance bound " + ", ".join(f"|d_{'xyz'[j]}|" for j in axes) + " (N)"
    rows = []
    z0 = _z0(facts)
    for lv in facts.levels:
        series = lv.series
        at_start = series.at(z0) if series is not None else None
        rows.append((", ".join(number(lv.force[j]) for j in axes),
                     "-" if at_start is None else _area(at_start),
                     None if series is None else series.smallest,
                     "-" if at_start is None else at_start.status.value,
                     "yes" if lv.is_file_level else ""))
    return [title, "area at the start depth (m²)", "smallest slice area (m²)",
            "status at the start depth", "file's bound"], rows


def _validation(facts: ReportFacts) -> dict[str, Any]:
    v = facts.validation
    if not v.available:
        return {"available": False, "reason": v.reason}
    rows = [(m.method, m.n_points, m.n_failed, m.lowest_tension,
             "-" if m.lowest_at is None else _point3(m.lowest_at)) for m in v.per_method]
    outcome = ("none failed" if v.n_failed == 0
               else f"{v.n_failed} FAILED: the certificate is contradicted there")
    sentence = (f"{v.n_points} set-points certified by the bound methods (in the slice at "
                f"each of the {len(facts.depths)} listed depths, a {VOLUME_GRID} × "
                f"{VOLUME_GRID} grid over it and {VOLUME_EDGE_POINTS} points just inside "
                f"every edge of every piece) were simulated in closed loop "
                f"({facts.problem.switching.describe()}; horizon "
                f"{number(v.horizon or 0.0, 4)} s) under {len(v.policies)} adversarial "
                f"disturbance policies, a set-point failing when a cable's tension goes "
                f"{_validation_bounds(facts)}: {outcome}. A simulation can only find "
                f"failures; its safe set is an estimate, not a certificate.")
    header = ["depth z_d (m)", "simulated-safe area (m²)", "rays never failing",
              *(f"{m.name}: certified / simulated-safe area" for m in facts.methods)]
    boundary_rows = []
    for b in v.slices:
        ratios = []
        for m in facts.methods:
            area = m.region.slice(b.depth).area
            ratios.append(area / b.area if area is not None and b.area else None)
        boundary_rows.append((b.depth, b.area, b.never_fails, *ratios))
    paragraphs: list[tuple[Any, ...]] = []
    if v.slices:
        assumption = v.boundary_assumption[:1].upper() + v.boundary_assumption[1:]
        paragraphs.append(("Simulated-safe boundaries (one per depth above): ",
                           v.boundary_method, " (likewise at each depth). ", assumption,
                           ". The ray polygon cuts the corners between rays, so a certified "
                           "area may exceed it slightly (a ratio above 1) without any "
                           "simulated failure."))
    paragraphs.append(("Policies: ", ", ".join(v.policies)))
    return {"available": True, "sentence": sentence, "rows": rows,
            "header": ["method", "certified set-points simulated", "failed",
                       "lowest tension (N)", "at (x, y, z) (m)"],
            "tables": [{"header": header, "rows": boundary_rows}], "paragraphs": paragraphs}


def _point3(p: Any) -> str:
    return "(" + ", ".join(number(float(v), 4) for v in p) + ")"


def volume_context(facts: ReportFacts) -> dict[str, Any]:
    """The motion-dependent sections of an x-y-z report."""
    slices_header, slices = _slice_rows(facts)
    methods_header, methods = _method_rows(facts)
    levels_header, levels = _levels(facts)
    grid = facts.main.series.depths if facts.main.series is not None else np.zeros(0)
    task = facts.problem.requirements.region
    box = facts.main.box
    parts = [f"Certified slices of the {facts.main.name} method at the listed depths "
             "(filled) and their envelope (a translucent surface joining neighbouring "
             "slices of the area figure, drawn by rays from the start's vertical: a visual "
             "aid, the certificate is the slices)", "the start (dot)"]
    if task is not None:
        parts.append("the requirement region (dotted)")
    if box.lower is not None and box.area is not None:
        parts.append(f"the largest box (dashed, volume {number(box.area, 4)} m³)")
    caption = ", ".join(parts) + "; depth z_d points down."
    notes = [n for n in (_trend(facts),) if n]
    span = (f"over the {len(grid)} depths from {number(grid[0])} to {number(grid[-1])} m"
            if len(grid) else "")
    return {
        "region_sentence": _sentence(facts), "region_notes": notes,
        "region_tables": [
            table(slices_header, slices, title="Slices"),
            table(["depth z_d (m)", "quadrant", "status", "area (m²)", "vertices (x, y) (m)"],
                  _piece_rows(facts), title=f"Slice pieces ({facts.main.name} method)"),
        ],
        "answers": _answers(facts),
        "methods_header": methods_header, "methods": methods,
        "methods_notes": [f"Smallest and largest slice areas {span} (the area figure). "
                          f"Chebyshev radius: {NOT_IN_3D}."],
        "levels_header": levels_header, "levels": levels,
        "validation": _validation(facts),
        "figures": {
            "region": [figure("region", caption),
                       figure("slices", f"The {facts.main.name} method's slices at the "
                                        "listed depths seen from above, coloured by depth"
                              + (", and the requirement region's x-y outline (dotted)."
                                 if task is not None else "."))],
            "methods": [figure("methods", f"Certified x-y area against set-point depth, "
                                          f"every bound method ({span}).")],
            "disturbance": [figure("disturbance", "Certified x-y area against set-point "
                                   f"depth ({facts.main.name} method) at several "
                                   "disturbance bounds.")],
            "validation": [figure("validation", "Certified slices, simulated-safe boundary "
                                  "and simulated set-points at the depths of the "
                                  "simulated-safe boundaries.")],
        },
    }
