"""Everything a report states about one problem, computed once.

The Markdown, the HTML, ``certificate.json`` and the plots are all views of
one :class:`ReportFacts`, so they cannot disagree.

What is computed depends on the motion (``problem.motion.dimension``):

- x-y motion (2): polygons per method, Chebyshev disc, largest box;
- one-axis motion (1, kinds ``"x"``, ``"y"``, ``"z"``): intervals per method and
  the certified tension lower bound along the axis (:class:`TensionProfile`),
  over a finite *window* of the axis (:class:`AxisWindow`) that clips
  unbounded intervals honestly;
- x-y-z motion (3): slices at fixed depths (:class:`SliceSeries`) and the
  largest 3-D box; Chebyshev disc and projection are not defined.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from certify.check import ProblemCheck, check_problem
from certify.errors import ProblemError
from certify.metrics import Metric, TaskAnswers, design_metrics, task_answers
from certify.problem import METHODS, Problem
from certify.queries import (
    Answer,
    BoxAnswer,
    ChebyshevAnswer,
    RegionAnswer,
    chebyshev,
    largest_box,
    region_summary,
)
from certify.queries.robustness import disturbance_direction
from certify.report.axis import AxisWindow, TensionProfile, axis_window, tension_profile
from certify.report.validation import Validation, unavailable, validate
from certify.sets import CertifiedSet, PlanarSet
from certify.workspace import certified_set

#: Multiples of the file's disturbance scale overlaid in the disturbance plot.
LEVEL_FACTORS: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5)
#: Scales overlaid when the file's disturbance bound is zero (force s·f̂ N, f̂ ones on the
#: moving axes).
ZERO_FORCE_LEVELS: tuple[float, ...] = (0.0, 1.0, 2.0, 3.0)
#: Slices listed for an x-y-z motion (:meth:`certify.sets.VolumeSet.default_depths`),
#: and the denser grid of depths the area curves and the envelope are drawn on.
SHOWN_DEPTHS = 7
DEPTH_GRID = 19
#: Why a report without ``--validate`` has no validation section.
NOT_SIMULATED = "not run: certify report --validate simulates the certified set-points"
#: "not defined" text of the queries an x-y-z motion has no answer for.
NOT_IN_3D = "not defined for x-y-z motion"


@dataclass(frozen=True, eq=False)
class SliceSeries:
    """Slices of an x-y-z certified set at increasing set-point depths."""

    depths: np.ndarray
    slices: tuple[PlanarSet, ...]

    @property
    def areas(self) -> np.ndarray:
        """Area (m²) of each slice; NaN when a slice is unbounded."""
        return np.array([np.nan if s.area is None else float(s.area) for s in self.slices])

    def at(self, depth: float) -> PlanarSet:
        """The slice at ``depth`` (one of :attr:`depths`)."""
        return self.slices[int(np.argmin(np.abs(self.depths - depth)))]

    @property
    def smallest(self) -> float | None:
        a = self.areas
        return None if np.isnan(a).any() or not len(a) else float(a.min())

    @property
    def largest(self) -> float | None:
        a = self.areas
        return None if np.isnan(a).any() or not len(a) else float(a.max())


@dataclass(frozen=True, eq=False)
class MethodFacts:
    """One bound method on this problem: its region, headline numbers and verdict.

    ``chebyshev`` is None for x-y-z motion (not defined there); ``profile`` is
    set for one-axis motion, ``series`` for x-y-z motion; ``task`` holds the
    answers over the requirement region, when there is one.
    """

    region: CertifiedSet
    summary: RegionAnswer
    chebyshev: ChebyshevAnswer | None
    box: BoxAnswer
    metrics: tuple[Metric, ...]
    check: ProblemCheck
    profile: TensionProfile | None = None
    series: SliceSeries | None = None
    task: TaskAnswers | None = None

    @property
    def name(self) -> str:
        return self.region.method.name


@dataclass(frozen=True, eq=False)
class DisturbanceLevel:
    """The certified region with the disturbance bound scale·f̂."""

    scale: float
    force: tuple[float, float, float]
    region: CertifiedSet
    is_file_level: bool
    profile: TensionProfile | None = None
    series: SliceSeries | None = None


@dataclass(frozen=True, eq=False)
class ReportFacts:
    """Everything a report says about one problem.

    Attributes
    ----------
    problem : Problem
    main : MethodFacts
        The problem's own method.
    answers : tuple of Answer
        Every query answer for the main method, in report order.
    methods : tuple of MethodFacts
        Every bound method that applies to the problem, in
        :data:`certify.problem.METHODS` order.
    inapplicable : tuple of (method, reason)
        The methods that do not (e.g. ``paper`` under non-ideal switching).
    levels : tuple of DisturbanceLevel
    validation : Validation
    window : AxisWindow or None
        One-axis motion only.
    depths : tuple of float
        x-y-z motion only: the depths of the slices listed (``main.summary.depths``).
    """

    problem: Problem
    main: MethodFacts
    answers: tuple[Answer, ...]
    methods: tuple[MethodFacts, ...]
    levels: tuple[DisturbanceLevel, ...]
    validation: Validation
    inapplicable: tuple[tuple[str, str], ...] = ()
    window: AxisWindow | None = None
    depths: tuple[float, ...] = ()

    @property
    def region(self) -> CertifiedSet:
        return self.main.region

    @property
    def dimension(self) -> int:
        return self.problem.motion.dimension


# --------------------------------------------------------------------------- x-y-z


def depth_grid(region: CertifiedSet) -> tuple[tuple[float, ...], np.ndarray]:
    """The listed depths (the region answer's) and the denser grid holding them and
    the start depth, for the area curves and the envelope."""
    shown = tuple(float(z) for z in region.default_depths(SHOWN_DEPTHS))
    z0 = float(region.problem.motion.start[2])
    dense = np.linspace(shown[0], shown[-1], DEPTH_GRID)
    extra = [z0] if shown[0] <= z0 <= shown[-1] else []
    merged = np.sort(np.concatenate([dense, shown, extra]))
    keep = np.concatenate([[True], np.diff(merged) > 1e-9 * max(1.0, abs(merged[-1]))])
    grid = merged[keep]
    # Snap grid values to the listed depths so a listed slice is the grid's slice.
    for z in (*shown, *extra):
        grid[np.argmin(np.abs(grid - z))] = z
    return shown, grid


def slice_series(region: CertifiedSet, depths: np.ndarray) -> SliceSeries:
    return SliceSeries(np.asarray(depths, dtype=float),
                       tuple(region.slice(float(z)) for z in depths))


# --------------------------------------------------------------------------- all kinds


def method_facts(problem: Problem, method: str) -> MethodFacts:
    """Region, Chebyshev disc, largest box, metrics and requirement verdicts of ``method``."""
    region = certified_set(problem, method)
    summary = region_summary(region)
    cheb = None if problem.motion.dimension == 3 else chebyshev(region)
    series = None
    if problem.motion.dimension == 3:
        series = slice_series(region, depth_grid(region)[1])
    task = problem.requirements.region
    known = None if task is None else task_answers(region, task)
    return MethodFacts(region, summary, cheb, largest_box(region), design_metrics(region, known),
                       check_problem(problem.with_method(method), region, known),
                       series=series, task=known)


def disturbance_levels(problem: Problem) -> tuple[DisturbanceLevel, ...]:
    """The main method's region at several disturbance bounds, the file's included."""
    direction = np.asarray(disturbance_direction(problem))
    own = float(max(problem.disturbance.force))
    scales = tuple(f * own for f in LEVEL_FACTORS) if own > 0 else ZERO_FORCE_LEVELS
    levels = []
    for s in scales:
        force = tuple(float(v) for v in s * direction)
        varied = problem.with_force(force)  # type: ignore[arg-type]
        levels.append(DisturbanceLevel(float(s), force, certified_set(varied),  # type: ignore[arg-type]
                                       bool(np.isclose(s, own))))
    return tuple(levels)


def report_answers(region: CertifiedSet, known: MethodFacts | None = None) -> tuple[Answer, ...]:
    """Every query answer (task queries over the requirement region, when there is one).

    x-y-z motion has no Chebyshev answer (the report says it is not defined).
    The region, Chebyshev, box and task answers of ``known`` (the same region's
    facts) are reused rather than recomputed."""
    reuse = known is not None and known.region is region
    out: list[Answer] = [known.summary if reuse else region_summary(region)]  # type: ignore[union-attr]
    if region.problem.motion.dimension != 3:
        out.append(known.chebyshev if reuse else chebyshev(region))  # type: ignore[union-attr,arg-type]
    out.append(known.box if reuse else largest_box(region))  # type: ignore[union-attr]
    task = region.problem.requirements.region
    if task is not None:
        answers = known.task if reuse and known.task is not None else task_answers(region, task)  # type: ignore[union-attr]
        out += [answers.reaching_rate, answers.disturbance, answers.tension]
    return tuple(out)


def _with(m: MethodFacts, **changes: object) -> MethodFacts:
    from dataclasses import replace

    return replace(m, **changes)  # type: ignore[arg-type]


def gather(problem: Problem, progress: Callable[[str], None] | None = None, *,
           simulate: bool = False) -> ReportFacts:
    """Compute every fact of ``problem``'s report.

    Parameters
    ----------
    problem : Problem
    progress : callable, optional
        Called with the name of each stage as it starts.
    simulate : bool
        Validate the certified sets by closed-loop simulation
        (:func:`certify.report.validation.validate`); most of a report's cost when
        run, so only on request.  Otherwise the validation is
        :data:`NOT_SIMULATED`.
    """
    step = progress or (lambda _stage: None)
    step("bound methods")
    main = method_facts(problem, problem.method)   # its errors are the problem's errors
    methods, inapplicable = [], []
    for name in METHODS:
        if name == problem.method:
            methods.append(main)
            continue
        try:
            methods.append(method_facts(problem, name))
        except ProblemError as exc:
            reason = str(exc).removeprefix(f"{problem.path}: ")
            inapplicable.append((name, reason))
    step("queries")
    answers = report_answers(main.region, main)
    step("disturbance levels")
    levels = disturbance_levels(problem)
    window, depths = None, ()
    dimension = problem.motion.dimension
    if dimension == 1:
        step("tension along the axis")
        window = axis_window(problem, [*(m.region for m in methods),
                                       *(lv.region for lv in levels)])
        methods = [_with(m, profile=tension_profile(m.region, window)) for m in methods]
        main = next(m for m in methods if m.name == problem.method)
        levels = tuple(
            DisturbanceLevel(lv.scale, lv.force, lv.region, lv.is_file_level,
                             profile=tension_profile(lv.region, window)) for lv in levels)
    elif dimension == 3:
        step("depth slices")
        _, grid = depth_grid(main.region)
        depths = tuple(float(z) for z in main.summary.depths)  # type: ignore[attr-defined]
        own = tuple(problem.disturbance.force)
        levels = tuple(
            DisturbanceLevel(lv.scale, lv.force, lv.region, lv.is_file_level,
                             series=main.series if tuple(lv.force) == own
                             else slice_series(lv.region, grid)) for lv in levels)
    regions = [m.region for m in methods]
    if not simulate:
        validation = unavailable(NOT_SIMULATED)
    else:
        step("simulation")
        validation = (validate(problem, regions, window=window) if dimension == 1
                      else validate(problem, regions, depths=depths) if dimension == 3
                      else validate(problem, regions))
    return ReportFacts(problem, main, answers, tuple(methods), levels, validation,
                       tuple(inapplicable), window, depths)
