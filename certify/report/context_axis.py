"""The motion-dependent sections of a one-axis report (kinds ``"x"``, ``"y"``, ``"z"``).

The certified set is one or two intervals per method (the paper's Figs. 3 and 4
for x and y, Section IV.A and Eq. 33 for z).  An unbounded interval is written
with ∞ and its length as "unbounded": no number is ever given for it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from certify.baseline import result_word
from certify.metrics import METRIC_NAMES
from certify.report.axis import interval_text, intervals_text
from certify.report.facts import MethodFacts, ReportFacts
from certify.report.markup import number
from certify.report.render import (
    _answer_rows,
    _metric_text,
    _validation_bounds,
    figure,
    finish_method_rows,
    table,
)
from certify.vocabulary import Status

#: Relative slack when comparing a simulated tension with a certified lower bound.
BOUND_SLACK = 1e-6


def axis_name(facts: ReportFacts) -> str:
    return "xyz"[facts.problem.motion.axes[0]]


def length_cell(region: Any) -> Any:
    """The certified length (m), ``unbounded`` for an unbounded set, never a number then."""
    if region.status is Status.UNBOUNDED:
        return "unbounded"
    return region.length


def direction_label(axis: str, sign: int) -> str:
    if axis == "z":
        return ("+1: down, z_d ≥ z_0" if sign > 0 else "−1: up (toward the base), z_d ≤ z_0")
    return f"+1: {axis}_d ≥ {axis}_0" if sign > 0 else f"−1: {axis}_d ≤ {axis}_0"


def _segment_rows(facts: ReportFacts) -> list[tuple[Any, ...]]:
    axis = axis_name(facts)
    rows = []
    for seg in facts.region.pieces:
        label = direction_label(axis, seg.quadrant[0])
        if seg.is_empty:
            rows.append((label, "empty", "-", "-"))
            continue
        lo, hi = seg.interval
        if not seg.is_bounded:
            rows.append((label, "unbounded", interval_text(lo, hi), "unbounded"))
        else:
            rows.append((label, "certified", interval_text(lo, hi), seg.length))
    return rows


def _sentence(facts: ReportFacts) -> str:
    region, axis = facts.region, axis_name(facts)
    name = facts.main.name
    if region.status is Status.EMPTY:
        return f"The {name} method certifies no set-point: the certified set is empty."
    spans = region.intervals
    text = f"The {name} method certifies {axis}_d in {intervals_text(spans)} m"
    if region.status is Status.UNBOUNDED:
        where = []
        if any(not np.isfinite(hi) for _, hi in spans):
            where.append("downward (every deeper set-point is certified)" if axis == "z"
                         else f"toward +{axis}")
        if any(not np.isfinite(lo) for lo, _ in spans):
            where.append(f"toward −{axis}")
        return (text + f": the set is unbounded {' and '.join(where)}, so no length is "
                "given.")
    count = "one interval" if len(spans) == 1 else f"{len(spans)} disjoint intervals"
    return text + f": {count} of total length {number(region.length)} m."


def _notes(facts: ReportFacts) -> list[str]:
    problem, axis, window = facts.problem, axis_name(facts), facts.window
    notes = []
    if axis == "z":
        zmin, zmax = problem.motion.depth_range
        ends = [v for lo, hi in facts.region.intervals for v in (lo, hi) if np.isfinite(v)]
        for limit, word in ((zmin, "shallowest"), (zmax, "deepest")):
            if np.isfinite(limit) and any(abs(v - limit) <= 1e-9 * max(1.0, limit)
                                          for v in ends):
                notes.append(f"The end z_d = {number(limit)} m is the {word} depth asked "
                             f"about ([motion] depth_range), not a limit of the tension "
                             f"conditions.")
        robot, f = problem.robot, problem.disturbance.force
        eta = problem.controller.reaching_rate[2]
        bound = robot.gravity - 3.0 * f[2] / robot.mass
        holds = "holds" if eta <= bound else "does not hold"
        lateral = ("F_x = F_y = 0" if f[0] == 0 and f[1] == 0
                   else "but F_x, F_y > 0 here, which the paper's condition does not cover")
        notes.append(f"Paper, Eq. 33: with F_x = F_y = 0, downward motion is feasible for "
                     f"every depth when η_z ≤ g − 3F_z/m = {number(bound)} m/s²; here "
                     f"η_z = {number(eta)} m/s² and {lateral}: the condition {holds}.")
    if window is not None and (window.open_lower or window.open_upper):
        sides = []
        if window.open_upper:
            sides.append(f"{axis}_d = {number(window.upper, 4)} m")
        if window.open_lower:
            sides.append(f"{axis}_d = {number(window.lower, 4)} m")
        notes.append("Figures, the tension bound along the axis and the simulated set-points "
                     f"stop at {' and '.join(sides)}; the unbounded set continues beyond.")
    return notes


def _profile_rows(facts: ReportFacts) -> list[tuple[Any, ...]]:
    rows = []
    for m in facts.methods:
        prof = m.profile
        if prof is None or not len(prof.bound) or prof.minimum is None:
            rows.append((m.name, "-", 0, "-", "-", "-", "-"))
            continue
        finite = np.where(np.isfinite(prof.bound), prof.bound, np.inf)
        k = int(np.argmin(finite))
        top = float(np.nanmax(prof.bound))
        spans = intervals_text(_covered(prof))
        rows.append((m.name, spans, len(prof.bound), prof.minimum,
                     interval_text(prof.lower[k], prof.upper[k]),
                     "-" if prof.cable[k] is None else prof.cable[k], top))
    return rows


def _covered(prof: Any) -> list[tuple[float, float]]:
    """The cells of a profile merged into intervals."""
    spans: list[tuple[float, float]] = []
    for lo, hi in zip(prof.lower, prof.upper, strict=True):
        if spans and abs(lo - spans[-1][1]) <= 1e-12 * max(1.0, abs(lo)):
            spans[-1] = (spans[-1][0], float(hi))
        else:
            spans.append((float(lo), float(hi)))
    return spans


def _method_rows(facts: ReportFacts) -> tuple[list[str], list[tuple[Any, ...]]]:
    header = ["method", "certified set (m)", "length (m)", "length / report method's",
              "max disturbance scale", "max reaching rate (m/s²)", "tension margin (N)",
              "requirements"]
    base = facts.main.region
    rows = []
    for m in facts.methods:
        metrics = {x.name: x for x in m.metrics}
        bounded = m.region.status is not Status.UNBOUNDED and base.status is not Status.UNBOUNDED
        ratio = (m.region.length / base.length if bounded and base.length else None)
        rows.append((m.name + (" (report)" if m is facts.main else ""),
                     intervals_text(m.region.intervals), length_cell(m.region), ratio,
                     *(_metric_text(metrics[n]) for n in METRIC_NAMES[1:]),
                     result_word(m.check.status).upper()))
    return finish_method_rows(header, rows, facts)


def _level_header(facts: ReportFacts) -> tuple[str, list[int]]:
    axes = [j for j in range(3) if any(lv.force[j] for lv in facts.levels)]
    axes = axes or list(facts.problem.motion.axes)
    return "disturbance bound " + ", ".join(f"|d_{'xyz'[j]}|" for j in axes) + " (N)", axes


def _levels(facts: ReportFacts) -> tuple[list[str], list[tuple[Any, ...]]]:
    title, axes = _level_header(facts)
    rows = [(", ".join(number(lv.force[j]) for j in axes), intervals_text(lv.region.intervals),
             length_cell(lv.region), lv.region.status.value, "yes" if lv.is_file_level else "")
            for lv in facts.levels]
    return [title, "certified set (m)", "length (m)", "status", "file's bound"], rows


def below_bound(facts: ReportFacts, index: int, m: MethodFacts) -> int:
    """Simulated set-points of method ``index`` whose simulated minimum tension is below
    the certified lower bound of their cell (should be none)."""
    pts, tens = facts.validation.samples_of(index)
    if m.profile is None or not len(pts):
        return 0
    bound = m.profile.at(pts[:, 0])
    ok = np.isnan(bound) | (tens >= bound - BOUND_SLACK * np.maximum(1.0, np.abs(bound)))
    return int(np.count_nonzero(~ok))


def _side(name: str, end: float, never: bool, cap: float, fail: float, axis: str) -> str:
    if never:
        return (f"{name}: no failure found up to the search cap {axis}_d = {number(cap)} m "
                "(a floor of the simulated-safe set, not a boundary)")
    return f"{name}: safe at {axis}_d = {number(end)} m, fails at {number(fail)} m"


def _validation(facts: ReportFacts) -> dict[str, Any]:
    v = facts.validation
    if not v.available:
        return {"available": False, "reason": v.reason}
    axis, window, interval = axis_name(facts), facts.window, v.interval
    simulated_length = None if interval is None else interval.length
    rows = []
    below_total = 0
    for i, mv in enumerate(v.per_method):
        method = next(m for m in facts.methods if m.name == mv.method)
        below = below_bound(facts, i, method)
        below_total += below
        ratio = (mv.certified_area / simulated_length
                 if mv.certified_area is not None and simulated_length else None)
        rows.append((mv.method, mv.n_points, mv.n_failed, mv.lowest_tension,
                     "-" if mv.lowest_at is None else number(mv.lowest_at[0], 4), below,
                     length_cell(method.region), ratio))
    outcome = ("none failed" if v.n_failed == 0
               else f"{v.n_failed} FAILED: the certificate is contradicted there")
    clip = ""
    if window is not None and (window.open_lower or window.open_upper):
        clip = (f", an unbounded set only within {axis}_d in "
                f"[{number(window.lower, 4)}, {number(window.upper, 4)}] m")
    bound_outcome = (
        "at every one the simulated minimum tension is at or above the certified lower bound "
        "of its cell (the tension figure), as it must be" if below_total == 0 else
        f"at {below_total} the simulated minimum tension is BELOW the certified lower bound "
        "of its cell: the tension bound is contradicted there")
    sentence = (f"{v.n_points} set-points certified by the bound methods (points spread over "
                f"each certified interval, ends just inside{clip}) were simulated in closed "
                f"loop ({facts.problem.switching.describe()}; horizon "
                f"{number(v.horizon or 0.0, 4)} s) under {len(v.policies)} adversarial "
                f"disturbance policies, a set-point failing when a cable's tension goes "
                f"{_validation_bounds(facts)}: {outcome}; {bound_outcome}. A simulation can "
                f"only find failures; its safe set is an estimate, not a certificate.")
    paragraphs: list[tuple[Any, ...]] = []
    if interval is not None:
        if interval.start_fails:
            found = "the start itself fails"
        else:
            lower_word, upper_word = ("up", "down") if axis == "z" else ("lower", "upper")
            found = "; ".join([
                f"{axis}_d from {number(interval.lower)} to {number(interval.upper)} m",
                _side(f"{lower_word} side", interval.lower, interval.lower_never_fails,
                      interval.lower_cap, interval.lower_fail, axis),
                _side(f"{upper_word} side", interval.upper, interval.upper_never_fails,
                      interval.upper_cap, interval.upper_fail, axis)])
            if simulated_length is None:
                found += "; its length is not estimated"
            else:
                found += f"; length {number(simulated_length)} m"
        assumption = interval.assumption[:1].upper() + interval.assumption[1:]
        paragraphs.append(("Simulated-safe interval: ", found, ". How: ", interval.method,
                           ". ", assumption, "."))
    paragraphs.append(("Policies: ", ", ".join(v.policies)))
    return {"available": True, "sentence": sentence, "rows": rows, "tables": [],
            "header": ["method", "certified set-points simulated", "failed",
                       "lowest tension (N)", f"at {axis}_d (m)",
                       "below the certified tension bound", "certified length (m)",
                       "certified / simulated-safe length"],
            "paragraphs": paragraphs}


def _answers(facts: ReportFacts) -> list[tuple[Any, ...]]:
    """The query answers; the region's intervals written with ∞ rather than inf."""
    rows = _answer_rows(facts)
    region = facts.region
    if region.status is not Status.EMPTY:
        text = (f"certified {axis_name(facts)}_d ({facts.main.name} method): "
                f"{intervals_text(region.intervals)} m")
        if region.status is Status.UNBOUNDED:
            text += " (unbounded)"
        rows = [(r[0], r[1], text, r[3]) if r[0] == "region" else r for r in rows]
    return rows


def axis_context(facts: ReportFacts) -> dict[str, Any]:
    """The motion-dependent sections of a one-axis report."""
    axis = axis_name(facts)
    window = facts.window
    methods_header, methods = _method_rows(facts)
    levels_header, levels = _levels(facts)
    clip = ""
    if window is not None and (window.open_lower or window.open_upper):
        clip = "; arrows: unbounded, drawn only to the edge of the axis"
    caption = (f"Certified set-points along {axis} of every bound method (bars, the report's "
               f"method thick), the start (dot)"
               + (", the requirement interval (dotted)" if facts.problem.requirements.region
                  is not None else "")
               + f"{clip}; below, the certified lower bound on every cable's tension over "
                 f"small intervals of set-points along {axis}.")
    validation = _validation(facts)
    return {
        "region_sentence": _sentence(facts), "region_notes": _notes(facts),
        "region_tables": [
            table(["direction of motion", "status", "interval (m)", "length (m)"],
                  _segment_rows(facts)),
            table(["method", "set-points evaluated (m)", "cells", "lowest bound (N)",
                   "at cell (m)", "cable", "highest bound (N)"], _profile_rows(facts),
                  title="Certified tension lower bound along the axis",
                  note="The certified minimum over every cable, admissible disturbance and "
                       "the whole motion (the margin query), over each of small intervals "
                       "(cells) tiling the certified set."),
        ],
        "answers": _answers(facts),
        "methods_header": methods_header, "methods": methods,
        "methods_notes": ["The figure under Certified region draws every method. Along one "
                          "axis the Chebyshev disc and the largest box are the longest "
                          "certified interval (see Query answers)."],
        "levels_header": levels_header, "levels": levels, "validation": validation,
        "figures": {
            "region": [figure("region", caption)],
            "methods": [],
            "disturbance": [figure("disturbance", f"Certified set-points along {axis} "
                                   f"({facts.main.name} method) at several disturbance "
                                   "bounds, and the certified tension lower bound of each.")],
            "validation": [figure("validation", "Certified intervals, the simulated-safe "
                                  "interval, and the simulated minimum tension at the "
                                  "simulated set-points against the certified lower bound.")],
        },
    }
