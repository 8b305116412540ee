"""The report of a one-axis motion (kinds ``"x"``, ``"y"``, ``"z"``): intervals.

The certified set is one or two intervals per method (the paper's Figs. 3 and 4
for x and y, Section IV.A and Eq. 33 for z).  An unbounded interval is written
with ∞ and its length as "unbounded": no number is ever given for it.  Figures:
``region``, ``disturbance``, ``validation`` (:mod:`certify.report.plots.axis`).
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np

from certify.report.axis import TensionProfile
from certify.report.facts import DisturbanceLevel, MethodFacts
from certify.report.markup import interval_text, intervals_text, number
from certify.report.plots import axis as axis_plots
from certify.report.validation import Validation
from certify.report.view import FigureSpec, ReportView, Row, sentence_case, table
from certify.sets import CertifiedSet
from certify.vocabulary import Status

#: Relative slack when comparing a simulated tension with a certified lower bound.
BOUND_SLACK = 1e-6


def length_cell(region: CertifiedSet) -> Any:
    """The certified length (m), ``unbounded`` for an unbounded set, never a number then."""
    if region.status is Status.UNBOUNDED:
        return "unbounded"
    return region.length  # type: ignore[attr-defined]


def direction_label(axis: str, sign: int) -> str:
    if axis == "z":
        return ("+1: down, z_d ≥ z_0" if sign > 0 else "−1: up (toward the base), z_d ≤ z_0")
    return f"+1: {axis}_d ≥ {axis}_0" if sign > 0 else f"−1: {axis}_d ≤ {axis}_0"


def covered(prof: TensionProfile) -> list[tuple[float, float]]:
    """The cells of a profile merged into intervals."""
    spans: list[tuple[float, float]] = []
    for lo, hi in zip(prof.lower, prof.upper, strict=True):
        if spans and abs(lo - spans[-1][1]) <= 1e-12 * max(1.0, abs(lo)):
            spans[-1] = (spans[-1][0], float(hi))
        else:
            spans.append((float(lo), float(hi)))
    return spans


def side_text(name: str, end: float, never: bool, cap: float, fail: float, axis: str) -> str:
    """One side of the simulated-safe interval, in words."""
    if never:
        return (f"{name}: no failure found up to the search cap {axis}_d = {number(cap)} m "
                "(a floor of the simulated-safe set, not a boundary)")
    return f"{name}: safe at {axis}_d = {number(end)} m, fails at {number(fail)} m"


class AxisView(ReportView):
    """The report of a one-axis motion."""

    method_columns = ("certified set (m)", "length (m)", "length / report method's")
    level_columns = ("certified set (m)", "length (m)", "status")

    @property
    def axis(self) -> str:
        """The moving axis' name: ``x``, ``y`` or ``z``."""
        return "xyz"[self.problem.motion.axes[0]]

    @property
    def clipped(self) -> bool:
        """Some certified set is unbounded: figures and samples stop at the window's edge."""
        window = self.facts.window
        return window is not None and (window.open_lower or window.open_upper)

    # ------------------------------------------------------------------ region

    def region_sentence(self) -> str:
        region, axis = self.facts.region, self.axis
        name = self.main.name
        if region.status is Status.EMPTY:
            return f"The {name} method certifies no set-point: the certified set is empty."
        spans = region.intervals  # type: ignore[attr-defined]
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
        return text + f": {count} of total length {number(region.length)} m."  # type: ignore[attr-defined]

    def region_notes(self) -> list[str]:
        problem, axis, window = self.problem, self.axis, self.facts.window
        notes = []
        if axis == "z":
            zmin, zmax = problem.motion.depth_range
            ends = [v for lo, hi in self.facts.region.intervals  # type: ignore[attr-defined]
                    for v in (lo, hi) if np.isfinite(v)]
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
        if window is not None and self.clipped:
            sides = []
            if window.open_upper:
                sides.append(f"{axis}_d = {number(window.upper, 4)} m")
            if window.open_lower:
                sides.append(f"{axis}_d = {number(window.lower, 4)} m")
            notes.append("Figures, the tension bound along the axis and the simulated "
                         f"set-points stop at {' and '.join(sides)}; the unbounded set "
                         "continues beyond.")
        return notes

    def segment_rows(self) -> list[Row]:
        rows: list[Row] = []
        for seg in self.facts.region.pieces:
            label = direction_label(self.axis, seg.quadrant[0])
            if seg.is_empty:
                rows.append((label, "empty", "-", "-"))
                continue
            lo, hi = seg.interval  # type: ignore[attr-defined]
            if not seg.is_bounded:
                rows.append((label, "unbounded", interval_text(lo, hi), "unbounded"))
            else:
                rows.append((label, "certified", interval_text(lo, hi),
                             seg.length))  # type: ignore[attr-defined]
        return rows

    def profile_rows(self) -> list[Row]:
        rows: list[Row] = []
        for m in self.facts.methods:
            prof = m.profile
            if prof is None or not len(prof.bound) or prof.minimum is None:
                rows.append((m.name, "-", 0, "-", "-", "-", "-"))
                continue
            finite = np.where(np.isfinite(prof.bound), prof.bound, np.inf)
            k = int(np.argmin(finite))
            top = float(np.nanmax(prof.bound))
            rows.append((m.name, intervals_text(covered(prof)), len(prof.bound), prof.minimum,
                         interval_text(prof.lower[k], prof.upper[k]),
                         "-" if prof.cable[k] is None else prof.cable[k], top))
        return rows

    def region_tables(self) -> list[dict[str, Any]]:
        return [
            table(["direction of motion", "status", "interval (m)", "length (m)"],
                  self.segment_rows()),
            table(["method", "set-points evaluated (m)", "cells", "lowest bound (N)",
                   "at cell (m)", "cable", "highest bound (N)"], self.profile_rows(),
                  title="Certified tension lower bound along the axis",
                  note="The certified minimum over every cable, admissible disturbance and "
                       "the whole motion (the margin query), over each of small intervals "
                       "(cells) tiling the certified set."),
        ]

    # ------------------------------------------------------------------ tables

    def answer_rows(self) -> list[Row]:
        """The query answers; the region's intervals written with ∞ rather than inf."""
        rows = super().answer_rows()
        region = self.facts.region
        if region.status is not Status.EMPTY:
            text = (f"certified {self.axis}_d ({self.main.name} method): "
                    f"{intervals_text(region.intervals)} m")  # type: ignore[attr-defined]
            if region.status is Status.UNBOUNDED:
                text += " (unbounded)"
            rows = [(r[0], r[1], text, r[3]) if r[0] == "region" else r for r in rows]
        return rows

    def methods_notes(self) -> list[str]:
        return ["The figure under Certified region draws every method. Along one axis the "
                "Chebyshev disc and the largest box are the longest certified interval (see "
                "Query answers)."]

    def method_cells(self, m: MethodFacts) -> Row:
        base = self.main.region
        bounded = m.region.status is not Status.UNBOUNDED and base.status is not Status.UNBOUNDED
        ratio = (m.region.length / base.length  # type: ignore[attr-defined]
                 if bounded and base.length else None)  # type: ignore[attr-defined]
        return (intervals_text(m.region.intervals),  # type: ignore[attr-defined]
                length_cell(m.region), ratio)

    def level_cells(self, lv: DisturbanceLevel) -> Row:
        return (intervals_text(lv.region.intervals),  # type: ignore[attr-defined]
                length_cell(lv.region), lv.region.status.value)

    # ------------------------------------------------------------------ validation

    def below_bound(self, index: int, m: MethodFacts) -> int:
        """Simulated set-points of method ``index`` whose simulated minimum tension is below
        the certified lower bound of their cell (should be none)."""
        pts, tens = self.facts.validation.samples_of(index)
        if m.profile is None or not len(pts):
            return 0
        bound = m.profile.at(pts[:, 0])
        ok = np.isnan(bound) | (tens >= bound - BOUND_SLACK * np.maximum(1.0, np.abs(bound)))
        return int(np.count_nonzero(~ok))

    def interval_paragraph(self, v: Validation) -> tuple[Any, ...] | None:
        """The simulated-safe interval, in words."""
        interval, axis = v.interval, self.axis
        if interval is None:
            return None
        if interval.start_fails:
            found = "the start itself fails"
        else:
            lower_word, upper_word = ("up", "down") if axis == "z" else ("lower", "upper")
            found = "; ".join([
                f"{axis}_d from {number(interval.lower)} to {number(interval.upper)} m",
                side_text(f"{lower_word} side", interval.lower, interval.lower_never_fails,
                          interval.lower_cap, interval.lower_fail, axis),
                side_text(f"{upper_word} side", interval.upper, interval.upper_never_fails,
                          interval.upper_cap, interval.upper_fail, axis)])
            if interval.length is None:
                found += "; its length is not estimated"
            else:
                found += f"; length {number(interval.length)} m"
        return ("Simulated-safe interval: ", found, ". How: ", interval.method, ". ",
                sentence_case(interval.assumption), ".")

    def validation_details(self, v: Validation) -> dict[str, Any]:
        axis, window = self.axis, self.facts.window
        simulated_length = None if v.interval is None else v.interval.length
        rows = []
        below_total = 0
        for i, mv in enumerate(v.per_method):
            method = next(m for m in self.facts.methods if m.name == mv.method)
            below = self.below_bound(i, method)
            below_total += below
            ratio = (mv.certified_area / simulated_length
                     if mv.certified_area is not None and simulated_length else None)
            rows.append((mv.method, mv.n_points, mv.n_failed, mv.lowest_tension,
                         "-" if mv.lowest_at is None else number(mv.lowest_at[0], 4), below,
                         length_cell(method.region), ratio))
        clip = ""
        if window is not None and self.clipped:
            clip = (f", an unbounded set only within {axis}_d in "
                    f"[{number(window.lower, 4)}, {number(window.upper, 4)}] m")
        bound_outcome = (
            "at every one the simulated minimum tension is at or above the certified lower "
            "bound of its cell (the tension figure), as it must be" if below_total == 0 else
            f"at {below_total} the simulated minimum tension is BELOW the certified lower "
            "bound of its cell: the tension bound is contradicted there")
        paragraph = self.interval_paragraph(v)
        return {
            "sentence": self.validation_sentence(
                f"points spread over each certified interval, ends just inside{clip}",
                bound_outcome),
            "header": ["method", "certified set-points simulated", "failed",
                       "lowest tension (N)", f"at {axis}_d (m)",
                       "below the certified tension bound", "certified length (m)",
                       "certified / simulated-safe length"],
            "rows": rows, "paragraphs": [] if paragraph is None else [paragraph],
        }

    # ------------------------------------------------------------------ figures

    def figures(self) -> list[FigureSpec]:
        facts, problem, axis = self.facts, self.problem, self.axis
        window = facts.window
        assert window is not None
        start = float(problem.motion.start_set_point[0])
        task, limits = problem.requirements.region, problem.tension_limits
        regions = [m.region for m in facts.methods]
        profiles = [m.profile for m in facts.methods]
        clip = "; arrows: unbounded, drawn only to the edge of the axis" if self.clipped else ""
        caption = (f"Certified set-points along {axis} of every bound method (bars, the "
                   f"report's method thick), the start (dot)"
                   + (", the requirement interval (dotted)" if task is not None else "")
                   + f"{clip}; below, the certified lower bound on every cable's tension over "
                     f"small intervals of set-points along {axis}.")
        specs = [
            FigureSpec("region", "region", caption,
                       partial(axis_plots.region_plot, regions, profiles, window,
                               report_method=self.main.name, start=start, task=task,
                               limits=limits)),
            FigureSpec("disturbance", "disturbance",
                       f"Certified set-points along {axis} ({self.main.name} method) at "
                       "several disturbance bounds, and the certified tension lower bound of "
                       "each.",
                       partial(axis_plots.levels_plot, facts.levels, window,
                               method=self.main.name, force_axes=self.level_axes(),
                               start=start, task=task, limits=limits)),
        ]
        if facts.validation.available:
            specs.append(FigureSpec(
                "validation", "validation", "Certified intervals, the simulated-safe "
                "interval, and the simulated minimum tension at the simulated set-points "
                "against the certified lower bound.",
                partial(axis_plots.validation_plot, regions, profiles, facts.validation,
                        window, start=start, limits=limits,
                        switching=problem.switching.kind)))
        return specs
