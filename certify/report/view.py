"""A report's view of its facts: what the template says and which figures it shows.

:class:`ReportView` holds what every motion kind shares — the verdict,
provenance, parameters, query answers, requirements, the methods and
disturbance-level tables' frame, the validation section's frame — and asks its
subclass, one per kind of certified set, for the rest:

- :class:`certify.report.view_xy.PlaneView`: x-y motion (polygons);
- :class:`certify.report.view_axis.AxisView`: one-axis motion (intervals);
- :class:`certify.report.view_volume.VolumeView`: x-y-z motion (depth slices).

:meth:`ReportView.context` is everything the template
(:mod:`certify.report.template`) refers to, as plain values and rows;
:meth:`ReportView.figures` the figures, each with its caption and a callable
drawing it from the facts (:mod:`certify.report.plots`).  Nothing here computes
a certified number: that is :mod:`certify.report.facts`.  The writer chooses
the view by the kind of the report's certified set
(:data:`certify.report.writer.VIEWS`), in that one place.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any, ClassVar

from certify.baseline import result_word
from certify.metrics import METRIC_NAMES, Metric
from certify.problem import METHODS, Problem, Robot, TensionLimits
from certify.report.facts import DisturbanceLevel, MethodFacts, ReportFacts
from certify.report.markup import number, text
from certify.report.plots import layout
from certify.report.provenance import Provenance
from certify.report.settings import solver_settings
from certify.report.validation import Validation

#: A table row: one value per column (numbers are formatted by the dialect).
Row = tuple[Any, ...]

VERDICT_SENTENCE = {
    "pass": "every requirement of the problem file is certified.",
    "fail": "at least one requirement of the problem file is not certified.",
    "inconclusive": "a solver could not settle at least one requirement; nothing is claimed "
                    "for it.",
}
#: The sections of the report that show figures, in report order.
FIGURE_SECTIONS = ("region", "methods", "disturbance", "validation")
#: The columns every methods table ends with: the task metrics, then the verdict.
METRIC_COLUMNS = ("max disturbance scale", "max reaching rate (m/s²)", "tension margin (N)",
                  "requirements")


@dataclass(frozen=True)
class FigureSpec:
    """One figure of a report.

    Attributes
    ----------
    name : str
        The file stem (``<name>.svg``).
    section : str
        The section it is shown in (one of :data:`FIGURE_SECTIONS`).
    caption : str
    draw : callable
        Draws the figure (no arguments); returns what it drew on.
    shared : hashable, optional
        What the drawing depends on, when that is all it depends on: the reports
        one process writes draw a figure once per key
        (:func:`certify.report.plots.output.draw_figures`).
    """

    name: str
    section: str
    caption: str
    draw: Callable[[], Any]
    shared: Hashable | None = None


def table(header: Sequence[str], rows: Sequence[Row], title: str = "",
          note: str = "") -> dict[str, Any]:
    """A table of the template's ``region_tables``."""
    return {"title": title, "note": note, "header": list(header), "rows": rows}


def vector_text(values: Sequence[float], unit: str = "") -> str:
    """A per-axis parameter; one value when every axis has the same."""
    vals = [float(v) for v in values]
    shown = number(vals[0]) if len(set(vals)) == 1 and len(vals) > 1 else \
        "[" + ", ".join(number(v) for v in vals) + "]"
    if len(set(vals)) == 1 and len(vals) > 1:
        shown += f" (every axis, {len(vals)} values)"
    return shown + (f" {unit}" if unit else "")


def point_text(point: Sequence[float]) -> str:
    """A point's coordinates, ``[x, y, z]``."""
    return "[" + ", ".join(number(float(v)) for v in point) + "]"


def metric_text(m: Metric) -> Any:
    """A metric's value, or its status in words when it has none."""
    return m.value if m.value is not None else m.status.replace("_", " ")


def limits_text(limits: TensionLimits) -> str:
    """When a simulated set-point fails: its tension limits, as words."""
    return f"below {number(limits.minimum)} N" + (
        "" if limits.maximum is None else f" or above {number(limits.maximum)} N")


def sentence_case(words: str) -> str:
    """``words`` with its first letter capitalised."""
    return words[:1].upper() + words[1:]


def layout_rows(robot: Robot) -> list[Row]:
    """Where the cables attach, in the form the problem file gave it."""
    rows: list[Row]
    if robot.base is None:
        rows = [("robot.base_half_edge (a)", robot.base_half_edge, "m"),
                ("robot.platform_half_edge (b)", robot.platform_half_edge, "m")]
    else:
        rows = [(f"robot.{name}[{i}]", point_text(point), "m")
                for name, points in (("base", robot.base), ("platform", robot.platform))
                for i, point in enumerate(points or ())]
    if any(robot.center_of_mass):
        rows.append(("robot.center_of_mass", point_text(robot.center_of_mass), "m"))
    return rows


def parameter_rows(problem: Problem) -> list[Row]:
    """The problem's parameters; motions with z also list their depth range."""
    r, c, req = problem.robot, problem.controller, problem.requirements
    rows: list[Row] = [
        ("name", problem.name, ""), ("source", problem.source or "-", ""),
        ("robot.mass", r.mass, "kg"), ("robot.inertia", vector_text(r.inertia), "kg m²"),
        *layout_rows(r),
        ("robot.gravity", r.gravity, "m/s²"),
        ("controller.lambda", vector_text(c.surface_slope), "1/s"),
        ("controller.eta", vector_text(c.reaching_rate), "m/s²"),
        ("disturbance.force", vector_text(problem.disturbance.force), "N"),
        ("motion.kind", problem.motion.kind, ""),
        ("motion.start", vector_text(problem.motion.start), "m"),
    ]
    motion = problem.motion
    if 2 in motion.axes:
        lo, hi = motion.depth_range
        shown = f"[{number(lo)}, {number(hi)}]" if hi < float("inf") else f"[{number(lo)}, ∞)"
        rows.append(("motion.depth_range", shown, "m"))
    rows += [
        ("certify.method", problem.method, ""),
        ("certify.min_tension", problem.tension_limits.minimum, "N"),
        ("certify.max_tension", "-" if problem.tension_limits.maximum is None
         else problem.tension_limits.maximum, "N"),
        ("certify.switching", problem.switching.describe(), ""),
        ("requirements.region", req.region.describe() if req.region else "-", "m"),
    ]
    for key, unit in (("min_tension", "N"), ("disturbance_scale", ""),
                      ("reaching_rate", "m/s²"), ("area", "m²")):
        value = getattr(req, key)
        rows.append((f"requirements.{key}", "-" if value is None else value, unit))
    return rows


class ReportView(ABC):
    """The report of one problem's facts, for one kind of certified set.

    Subclasses give the kind's sections: the certified region
    (:meth:`region_sentence`, :meth:`region_notes`, :meth:`region_tables`), the
    methods table's own columns (:attr:`method_columns`, :meth:`method_cells`),
    the disturbance levels' (:attr:`level_columns`, :meth:`level_cells`), the
    validation details (:meth:`validation_details`) and the figures
    (:meth:`figures`).
    """

    #: The methods table's columns between ``method`` and :data:`METRIC_COLUMNS`.
    method_columns: ClassVar[tuple[str, ...]]
    #: The disturbance-level table's columns between the bound and ``file's bound``.
    level_columns: ClassVar[tuple[str, ...]]

    def __init__(self, facts: ReportFacts) -> None:
        self.facts = facts

    @property
    def problem(self) -> Problem:
        return self.facts.problem

    @property
    def main(self) -> MethodFacts:
        """The report method's facts."""
        return self.facts.main

    # ------------------------------------------------------------------ the whole

    def context(self, prov: Provenance) -> dict[str, Any]:
        """Everything the template refers to, as plain values and rows."""
        problem, main = self.problem, self.main
        verdict = result_word(main.check.status)
        methods_header, methods = self.method_rows()
        levels_header, levels = self.level_rows()
        return {
            "title": f"Certification report: {problem.name}",
            "verdict": verdict, "verdict_sentence": VERDICT_SENTENCE[verdict],
            "method": main.name, "provenance": self.provenance_rows(prov),
            "assumptions": list(main.region.assumptions), "solver": self.solver_rows(),
            "parameters": parameter_rows(problem),
            "region_sentence": self.region_sentence(), "region_notes": self.region_notes(),
            "region_tables": self.region_tables(),
            "answers": self.answer_rows(), "requirements": self.requirement_rows(),
            "methods_header": methods_header, "methods": methods,
            "methods_notes": self.methods_notes(),
            "levels_header": levels_header, "levels": levels,
            "validation": self.validation(), "figures": self.figure_captions(),
        }

    # ------------------------------------------------------------------ shared sections

    def provenance_rows(self, prov: Provenance) -> list[Row]:
        problem = self.problem
        return [
            ("problem file", problem.path), ("SHA-256", problem.sha256 or "-"),
            ("method", f"{self.main.name}: {self.main.region.method.summary}"),
            *((f"{name} version", version) for name, version in prov.versions),
            ("date", prov.date),
        ]

    def solver_rows(self) -> list[Row]:
        rows = []
        for key, value in solver_settings().items():
            if isinstance(value, Mapping):
                value = ", ".join(f"{k} = {text(v)}" for k, v in value.items())
            rows.append((key, value))
        return rows

    def answer_rows(self) -> list[Row]:
        """Every query answer: kind, status, the answer in words, how it was computed."""
        return [(a.kind, a.status.value, a.summary(), a.how) for a in self.facts.answers]

    def requirement_rows(self) -> list[Row]:
        return [(r.name, r.required, r.certified, r.margin, r.unit,
                 result_word(r.status).upper(), r.detail) for r in self.main.check.results]

    def method_rows(self) -> tuple[list[str], list[Row]]:
        """The methods table: each method's own cells, its task metrics and verdict; the
        methods that do not apply say why; rows in :data:`certify.problem.METHODS` order."""
        header = ["method", *self.method_columns, *METRIC_COLUMNS]
        rows: list[Row] = []
        for m in self.facts.methods:
            metrics = {x.name: x for x in m.metrics}
            rows.append((m.name + (" (report)" if m is self.main else ""),
                         *self.method_cells(m),
                         *(metric_text(metrics[n]) for n in METRIC_NAMES[1:]),
                         result_word(m.check.status).upper()))
        for name, reason in self.facts.inapplicable:
            rows.append((name, f"not applicable: {reason}", *("-" * (len(header) - 2))))
        order = {name: i for i, name in enumerate(METHODS)}
        rows.sort(key=lambda row: order.get(str(row[0]).split()[0], len(order)))
        return header, rows

    def level_axes(self) -> list[int]:
        """The axes whose disturbance bound the levels table shows: those some level
        disturbs, else the motion's."""
        axes = [j for j in range(3) if any(lv.force[j] for lv in self.facts.levels)]
        return axes or list(self.problem.motion.axes)

    def level_rows(self) -> tuple[list[str], list[Row]]:
        """The disturbance-level table: the bound, the kind's cells, the file's mark."""
        axes = self.level_axes()
        title = "disturbance bound " + ", ".join(f"|d_{'xyz'[j]}|" for j in axes) + " (N)"
        rows = [(", ".join(number(lv.force[j]) for j in axes), *self.level_cells(lv),
                 "yes" if lv.is_file_level else "") for lv in self.facts.levels]
        return [title, *self.level_columns, "file's bound"], rows

    def validation(self) -> dict[str, Any]:
        """The validation section: ``available`` and the reason when it is not, else the
        sentence, the per-method table, more tables and paragraphs."""
        v = self.facts.validation
        if not v.available:
            return {"available": False, "reason": v.reason}
        details = self.validation_details(v)
        details["paragraphs"] = [*details["paragraphs"], ("Policies: ", ", ".join(v.policies))]
        return {"available": True, "tables": [], **details}

    def validation_sentence(self, sampled: str, found: str = "") -> str:
        """What was simulated (``sampled``: how the set-points were chosen) and the
        outcome (``found``: what more was found, after a semicolon)."""
        v = self.facts.validation
        outcome = ("none failed" if v.n_failed == 0
                   else f"{v.n_failed} FAILED: the certificate is contradicted there")
        return (f"{v.n_points} set-points certified by the bound methods ({sampled}) were "
                f"simulated in closed loop ({self.problem.switching.describe()}; horizon "
                f"{number(v.horizon or 0.0, 4)} s) under {len(v.policies)} adversarial "
                f"disturbance policies, a set-point failing when a cable's tension goes "
                f"{limits_text(self.problem.tension_limits)}: {outcome}"
                + (f"; {found}" if found else "")
                + ". A simulation can only find failures; its safe set is an estimate, not "
                  "a certificate.")

    def all_figures(self) -> list[FigureSpec]:
        """:meth:`figures`, with the robot's layout drawn after the region."""
        specs = self.figures()
        robot = FigureSpec("robot", "region", "The robot seen from above: base points, "
                           "platform points with the platform at the start, the numbered "
                           "cables, the centre of mass and the static workspace (where the "
                           "platform can rest with every cable in tension).",
                           partial(layout.layout_plot, self.problem),
                           shared=layout.layout_key(self.problem))
        at = next((k + 1 for k, s in enumerate(specs) if s.name == "region"), 0)
        return [*specs[:at], robot, *specs[at:]]

    def figure_captions(self) -> dict[str, list[dict[str, str]]]:
        """The figures of each section, as the template shows them."""
        specs = self.all_figures()
        return {section: [{"name": s.name, "caption": s.caption} for s in specs
                          if s.section == section] for section in FIGURE_SECTIONS}

    # ------------------------------------------------------------------ per kind

    @abstractmethod
    def region_sentence(self) -> str:
        """The certified region in one sentence."""

    def region_notes(self) -> list[str]:
        """Paragraphs after the region sentence."""
        return []

    @abstractmethod
    def region_tables(self) -> list[dict[str, Any]]:
        """The certified region's tables (:func:`table`)."""

    def methods_notes(self) -> list[str]:
        """Paragraphs before the methods table."""
        return []

    @abstractmethod
    def method_cells(self, m: MethodFacts) -> Row:
        """The cells of :attr:`method_columns` for method ``m``."""

    @abstractmethod
    def level_cells(self, lv: DisturbanceLevel) -> Row:
        """The cells of :attr:`level_columns` for the disturbance level ``lv``."""

    @abstractmethod
    def validation_details(self, v: Validation) -> dict[str, Any]:
        """An available validation's ``sentence``, ``header``, ``rows``, ``paragraphs``
        (the policies are added after them) and, optionally, ``tables``."""

    @abstractmethod
    def figures(self) -> list[FigureSpec]:
        """Every figure of the report, in report order (``validation`` only when the
        simulation ran)."""
