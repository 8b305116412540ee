"""The report of an x-y-z motion (the seed paper's Fig. 5): slices at fixed depths.

The certified set is given by its slices at fixed set-point depth z_d, each a
union of up to four polygons; no volume is reported.  The Chebyshev disc and
the nearest-point projection are not defined for x-y-z motion, and the report
says so rather than giving a number.  Figures: ``region``, ``slices``,
``methods``, ``disturbance``, ``validation`` (:mod:`certify.report.plots.volume`).
"""

from __future__ import annotations

import math
from functools import partial
from typing import Any

import numpy as np

from certify.report.facts import NOT_IN_3D, DisturbanceLevel, MethodFacts, SliceSeries
from certify.report.markup import number, point
from certify.report.plots import volume as volume_plots
from certify.report.validation import VOLUME_EDGE_POINTS, VOLUME_GRID, Validation
from certify.report.view import FigureSpec, ReportView, Row, sentence_case, table
from certify.report.view_xy import piece_row
from certify.sets import PlanarSet
from certify.vocabulary import Status


def area_cell(sl: PlanarSet) -> Any:
    """A slice's area (m²), ``unbounded`` when it is."""
    return "unbounded" if sl.status is Status.UNBOUNDED else sl.area


class VolumeView(ReportView):
    """The report of an x-y-z motion."""

    method_columns = ("area at the start depth (m²)", "area / report method's",
                      "smallest slice area (m²)", "largest slice area (m²)",
                      "largest box volume (m³)")
    level_columns = ("area at the start depth (m²)", "smallest slice area (m²)",
                     "status at the start depth")

    @property
    def start_depth(self) -> float:
        return float(self.problem.motion.start[2])

    @property
    def series(self) -> SliceSeries:
        """The report method's slices on the depth grid."""
        assert self.main.series is not None
        return self.main.series

    @property
    def span(self) -> str:
        """The depth grid of the area figure, in words."""
        grid = self.series.depths
        return (f"over the {len(grid)} depths from {number(grid[0])} to {number(grid[-1])} m"
                if len(grid) else "")

    # ------------------------------------------------------------------ region

    def region_sentence(self) -> str:
        depths = self.facts.depths
        lo, hi = self.problem.motion.depth_range
        asked = f"[{number(lo)}, {number(hi)}]" if np.isfinite(hi) else f"[{number(lo)}, ∞)"
        text = (f"The {self.main.name} method certifies set-points (x_d, y_d, z_d) slice by "
                f"slice: at each set-point depth z_d the certified (x_d, y_d) are a union of "
                f"up to four polygons, one per quadrant of x-y motion about the start; no "
                f"volume is reported. Depths asked about ([motion] depth_range): {asked} m; "
                f"listed: {len(depths)} depths from {number(depths[0])} to "
                f"{number(depths[-1])} m")
        if not np.isfinite(hi):
            text += " (the range is unbounded: the listed depths span 0.5 to 2 times the start's)"
        return text + "."

    def trend(self) -> str:
        """How the report method's slice area changes with depth (the paper's Fig. 5)."""
        series = self.main.series
        if series is None or not len(series.depths):
            return ""
        z0 = self.start_depth
        areas = series.areas
        parts = [f"{number(areas[0], 4)} m² at z_d = {number(series.depths[0])} m"]
        if series.depths[0] < z0 < series.depths[-1]:
            parts.append(f"{number(series.at(z0).area or 0.0, 4)} m² at the start depth "
                         f"{number(z0)} m")
        parts.append(f"{number(areas[-1], 4)} m² at z_d = {number(series.depths[-1])} m")
        text = (f"The certified x-y area ({self.main.name} method, over the "
                f"{len(series.depths)} depths of the area figure) is " + ", ".join(parts))
        below = areas[series.depths >= z0]
        if len(below) > 1 and not np.isnan(below).any():
            steps = np.diff(below)
            if np.all(steps <= 1e-12):
                text += ("; below the start it decreases with increasing depth (the paper's "
                         "Fig. 5: \"the feasible area in the x-y plane decreases with "
                         "increasing z\")")
            elif np.all(steps >= -1e-12):
                text += "; below the start it does not decrease with depth"
            else:
                text += "; below the start it is not monotone in depth"
        return text + "."

    def region_notes(self) -> list[str]:
        return [n for n in (self.trend(),) if n]

    def slice_rows(self) -> tuple[list[str], list[Row]]:
        """Every method's slice area at each listed depth, and the report method's pieces."""
        z0, main_name = self.start_depth, self.main.name
        header = ["depth z_d (m)", *(f"{m.name} area (m²)" for m in self.facts.methods),
                  f"{main_name}: non-empty pieces", f"{main_name}: union", "note"]
        rows = []
        for z in self.facts.depths:
            main = self.series.at(z)
            shape = "-"
            if main.status is Status.CERTIFIED and main.area:
                shape = "convex" if main.is_convex else "not convex"
            rows.append((z, *(area_cell(m.series.at(z))  # type: ignore[union-attr]
                              for m in self.facts.methods),
                         len(main.nonempty_pieces), shape,
                         "start depth" if abs(z - z0) <= 1e-12 else ""))
        return header, rows

    def region_tables(self) -> list[dict[str, Any]]:
        slices_header, slices = self.slice_rows()
        pieces = [(z, *piece_row(piece)) for z in self.facts.depths
                  for piece in self.series.at(z).pieces]
        return [
            table(slices_header, slices, title="Slices"),
            table(["depth z_d (m)", "quadrant", "status", "area (m²)", "vertices (x, y) (m)"],
                  pieces, title=f"Slice pieces ({self.main.name} method)"),
        ]

    # ------------------------------------------------------------------ tables

    def answer_rows(self) -> list[Row]:
        """The query answers, with those not defined for x-y-z motion saying so."""
        rows = super().answer_rows()
        extra = [("chebyshev", "-", NOT_IN_3D, "-"), ("project", "-", NOT_IN_3D, "-")]
        return rows[:1] + extra + rows[1:]

    def methods_notes(self) -> list[str]:
        return [f"Smallest and largest slice areas {self.span} (the area figure). "
                f"Chebyshev radius: {NOT_IN_3D}."]

    def series_cells(self, m: MethodFacts) -> tuple[Any, Any, Any]:
        """Area at the start depth, smallest and largest slice area of method ``m``."""
        series = m.series
        if series is None:
            return None, None, None
        return area_cell(series.at(self.start_depth)), series.smallest, series.largest

    def method_cells(self, m: MethodFacts) -> Row:
        base = self.series_cells(self.main)[0]
        start, small, large = self.series_cells(m)
        ratio = start / base if isinstance(start, float) and isinstance(base, float) and base \
            else None
        return (start, ratio, small, large,
                m.box.area)   # the product of the box's sides: its volume in 3-D

    def level_cells(self, lv: DisturbanceLevel) -> Row:
        series = lv.series
        at_start = series.at(self.start_depth) if series is not None else None
        return ("-" if at_start is None else area_cell(at_start),
                None if series is None else series.smallest,
                "-" if at_start is None else at_start.status.value)

    # ------------------------------------------------------------------ validation

    def validation_details(self, v: Validation) -> dict[str, Any]:
        rows = [(m.method, m.n_points, m.n_failed, m.lowest_tension,
                 "-" if m.lowest_at is None else point(m.lowest_at)) for m in v.per_method]
        header = ["depth z_d (m)", "simulated-safe area (m²)", "rays never failing",
                  *(f"{m.name}: certified / simulated-safe area" for m in self.facts.methods)]
        boundary_rows = []
        for b in v.slices:
            ratios = []
            for m in self.facts.methods:
                area = m.region.slice(b.depth).area  # type: ignore[attr-defined]
                ratios.append(area / b.area if area is not None and b.area else None)
            boundary_rows.append((b.depth, b.area, b.never_fails, *ratios))
        paragraphs: list[tuple[Any, ...]] = []
        if v.slices:
            paragraphs.append(("Simulated-safe boundaries (one per depth above): ",
                               v.boundary_method, " (likewise at each depth). ",
                               sentence_case(v.boundary_assumption),
                               ". The ray polygon cuts the corners between rays, so a "
                               "certified area may exceed it slightly (a ratio above 1) "
                               "without any simulated failure."))
        sampled = (f"in the slice at each of the {len(self.facts.depths)} listed depths, a "
                   f"{VOLUME_GRID} × {VOLUME_GRID} grid over it and {VOLUME_EDGE_POINTS} "
                   "points just inside every edge of every piece")
        return {"sentence": self.validation_sentence(sampled), "rows": rows,
                "header": ["method", "certified set-points simulated", "failed",
                           "lowest tension (N)", "at (x, y, z) (m)"],
                "tables": [{"header": header, "rows": boundary_rows}],
                "paragraphs": paragraphs}

    # ------------------------------------------------------------------ figures

    def region_caption(self) -> str:
        box = self.main.box
        parts = [f"Certified slices of the {self.main.name} method at the listed depths "
                 "(filled) and their envelope (a translucent surface joining neighbouring "
                 "slices of the area figure, drawn by rays from the start's vertical: a "
                 "visual aid, the certificate is the slices)", "the start (dot)"]
        if self.problem.requirements.region is not None:
            parts.append("the requirement region (dotted)")
        if box.lower is not None and box.area is not None:
            parts.append(f"the largest box (dashed, volume {number(box.area, 4)} m³)")
        return ", ".join(parts) + "; depth z_d points down."

    def figures(self) -> list[FigureSpec]:
        facts, problem, name = self.facts, self.problem, self.main.name
        depths, task = facts.depths, problem.requirements.region
        start = np.asarray(problem.motion.start, dtype=float)
        # The envelope's rays reach past the base, so every slice ends on them.
        reach = 2.0 * math.sqrt(3.0) * problem.robot.size + float(np.abs(start[:2]).max())
        specs = [
            FigureSpec("region", "region", self.region_caption(),
                       partial(volume_plots.region_plot, self.series, depths, method=name,
                               start=start, reach=reach, task=task, box=self.main.box)),
            FigureSpec("slices", "region",
                       f"The {name} method's slices at the listed depths seen from above, "
                       "coloured by depth" + (", and the requirement region's x-y outline "
                                              "(dotted)." if task is not None else "."),
                       partial(volume_plots.slices_plot, self.series, depths, method=name,
                               start=problem.motion.start, task=task)),
            FigureSpec("methods", "methods", "Certified x-y area against set-point depth, "
                                             f"every bound method ({self.span}).",
                       partial(volume_plots.methods_plot,
                               [(m.name, m.series) for m in facts.methods], depths,
                               report_method=name, start_depth=self.start_depth, task=task)),
            FigureSpec("disturbance", "disturbance",
                       f"Certified x-y area against set-point depth ({name} method) at "
                       "several disturbance bounds.",
                       partial(volume_plots.levels_plot, facts.levels, depths, method=name,
                               start_depth=self.start_depth, task=task)),
        ]
        if facts.validation.available:
            specs.append(FigureSpec(
                "validation", "validation", "Certified slices, simulated-safe boundary and "
                "simulated set-points at the depths of the simulated-safe boundaries.",
                partial(volume_plots.validation_plot, [m.region for m in facts.methods],
                        facts.validation, switching=problem.switching.kind)))
        return specs
