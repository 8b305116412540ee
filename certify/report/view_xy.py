"""The report of an x-y motion (kind ``"xy"``): a union of up to four polygons.

- Certified region: each quadrant's piece, status, area and vertices.
- Methods table: area (and relative to the report's method), Chebyshev radius,
  largest box area.
- Figures: ``region``, ``methods``, ``disturbance``, ``validation``
  (:mod:`certify.report.plots.planar`).
"""

from __future__ import annotations

from functools import partial
from typing import Any

from certify.report.facts import DisturbanceLevel, MethodFacts
from certify.report.markup import number, point
from certify.report.plots import planar
from certify.report.validation import Validation
from certify.report.view import FigureSpec, ReportView, Row, sentence_case, table
from certify.sets import PolygonPiece


def piece_row(piece: PolygonPiece) -> Row:
    """A quadrant's piece: its quadrant, status, area and vertices."""
    q = f"({piece.quadrant[0]:+d}, {piece.quadrant[1]:+d})"
    if piece.is_empty:
        return (q, "empty", "-", "-")
    if not piece.is_bounded:
        return (q, "unbounded", "-", "-")
    return (q, "certified", piece.area, "; ".join(point(v) for v in piece.vertices))


class PlaneView(ReportView):
    """The report of an x-y motion."""

    method_columns = ("area (m²)", "area / report method's", "Chebyshev radius (m)",
                      "largest box area (m²)")
    level_columns = ("certified area (m²)", "status")

    # ------------------------------------------------------------------ region

    def region_sentence(self) -> str:
        region = self.facts.region
        if region.area is None or not region.nonempty_pieces:
            return f"The certified region is {region.status.value}."
        shape = "convex" if region.is_convex else "not convex"
        return (f"The {region.method.name} method certifies {len(region.nonempty_pieces)} "
                f"non-empty piece(s), one per quadrant of motion about the start, of total "
                f"area {number(region.area)} m²; their union is {shape}.")

    def piece_rows(self) -> list[Row]:
        return [piece_row(piece) for piece in self.facts.region.pieces]

    def region_tables(self) -> list[dict[str, Any]]:
        return [table(["quadrant", "status", "area (m²)", "vertices (x, y) (m)"],
                      self.piece_rows())]

    # ------------------------------------------------------------------ tables

    def method_cells(self, m: MethodFacts) -> Row:
        base = self.main.summary.area
        area = m.summary.area
        ratio = area / base if area is not None and base else None
        return (area, ratio, m.chebyshev.radius, m.box.area)  # type: ignore[union-attr]

    def level_axes(self) -> list[int]:
        return [0, 1]

    def level_cells(self, lv: DisturbanceLevel) -> Row:
        return (lv.region.area, lv.region.status.value)

    def validation_details(self, v: Validation) -> dict[str, Any]:
        rows = []
        for m in v.per_method:
            ratio = m.certified_area / v.simulated_area if v.simulated_area else None
            rows.append((m.method, m.n_points, m.n_failed, m.lowest_tension,
                         "-" if m.lowest_at is None else point(m.lowest_at), m.certified_area,
                         ratio))
        boundary = (f"area {number(v.simulated_area or 0.0)} m²; {v.boundary_method}. "
                    f"{sentence_case(v.boundary_assumption)}")
        return {
            "sentence": self.validation_sentence("a grid over each region and points just "
                                                 "inside every edge"),
            "header": ["method", "certified set-points simulated", "failed",
                       "lowest tension (N)", "at (x, y) (m)", "certified area (m²)",
                       "certified / simulated-safe area"],
            "rows": rows, "paragraphs": [("Simulated-safe boundary: ", boundary)],
        }

    # ------------------------------------------------------------------ figures

    def region_caption(self) -> str:
        cheb, box = self.main.chebyshev, self.main.box
        caption = ["Certified region (filled), start (dot)"]
        if self.problem.requirements.region is not None:
            caption.append("requirement region (dotted)")
        if cheb is not None and cheb.radius is not None:
            caption.append(f"Chebyshev disc (radius {number(cheb.radius, 4)} m)")
        if box.area is not None:
            caption.append(f"largest box (area {number(box.area, 4)} m²)")
        return ", ".join(caption) + "."

    def figures(self) -> list[FigureSpec]:
        facts, problem = self.facts, self.problem
        start, task = problem.motion.start_set_point, problem.requirements.region
        regions = [m.region for m in facts.methods]
        specs = [
            FigureSpec("region", "region", self.region_caption(),
                       partial(planar.region_plot, facts.region, start=start, task=task,
                               chebyshev=self.main.chebyshev, box=self.main.box)),
            FigureSpec("methods", "methods", "Certified regions of every bound method.",
                       partial(planar.methods_plot, regions, start=start, task=task)),
            FigureSpec("disturbance", "disturbance",
                       "Certified region at several disturbance bounds.",
                       partial(planar.levels_plot, facts.levels, method=self.main.name,
                               start=start, force_axes=self.level_axes())),
        ]
        if facts.validation.available:
            specs.append(FigureSpec(
                "validation", "validation", "Certified regions, simulated-safe boundary and "
                                            "simulated set-points.",
                partial(planar.validation_plot, regions, facts.validation, start=start,
                        switching=problem.switching.kind)))
        return specs
