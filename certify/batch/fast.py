"""The cheap metrics of many designs at once: every motion kind, by ``paper``,
``tight`` or ``phase``, under any switching semantics.

For designs that share a motion, a start and a task region, :func:`evaluate_stacked`
computes ``area``, ``chebyshev_radius``, ``certified``, ``min_tension`` and
``pass`` with every design on a leading array axis: the methods' states
(:mod:`certify.batch.methods`) and their rows (:mod:`certify.batch.stacked`),
the pieces cut from each orthant's reach rectangle or segment
(:mod:`certify.batch.polygons`), an x-y-z motion's conditions at the task
region's depths (:mod:`certify.batch.volume`), the answers as
:mod:`certify.queries` and
:mod:`certify.requirements` define them.  A design whose answer is
not clearly decided here (a borderline emptiness, convexity, verdict or
optimum, a coefficient out of range) is returned as undecided, and the caller
answers it by the single-problem path: the rows of a table never depend on
which path computed them beyond rounding.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, is_dataclass, replace
from typing import Any

import numpy as np

from certify.batch.boxes import QuadrantPiece, largest_boxes
from certify.batch.methods import (
    Axes,
    cap_binds,
    paper_bounds,
    phase_bounds,
    tight_bounds,
    windows_apply,
)
from certify.batch.polygons import (
    PolygonStack,
    Segments,
    chebyshev_radius,
    clip,
    cut_segments,
    hull_polygons,
    joined,
    rectangles,
    widened,
)
from certify.batch.searches import LOWER_BOUND, Searched, largest_on_grid, largest_scales
from certify.batch.stacked import (
    Designs,
    StackedBounds,
    StackedPhase,
    StackedRows,
    condition_rows,
)
from certify.batch.task import MARGIN, excess, tension_bounds, verdicts
from certify.batch.volume import (
    XYZ,
    octant_bounds,
    slice_bounds,
    task_answers,
)
from certify.batch.windows import horizontal_window_bounds, window_bounds
from certify.bounds import CAP_WEIGHTS, orthants
from certify.problem import Problem
from certify.queries.box import BOX_DEPTHS, face_depths
from certify.sets.planar import CONVEXITY_TOL
from certify.sets.split import split_by_orthant
from certify.sets.volume import shown_depths, witness_depths
from certify.shapes import TaskRegion
from certify.tolerance import GEOMETRY_TOL
from certify.vocabulary import MethodName, MotionKind, Status, SwitchingKind

#: The metrics one pass over the designs' pieces computes.
CHEAP_METRICS = frozenset({"area", "chebyshev_radius", "certified", "min_tension", "pass"})
#: The metrics computed here: the cheap ones, the largest tolerated disturbance and
#: reaching rate by stacked searches (:mod:`certify.batch.searches`), and a one-axis
#: motion's largest box (every other motion's is the single path's conic solves).
STACKED_METRICS = CHEAP_METRICS | {"max_disturbance", "max_eta", "box_area"}
#: The bound methods computed here (``paper`` under ideal sliding only, as the single
#: path).
STACKED_METHODS = frozenset({MethodName.PAPER.value, MethodName.TIGHT.value,
                             MethodName.PHASE.value})
#: The switching semantics computed here.
STACKED_SWITCHING = frozenset(SwitchingKind)
#: The motions computed here: every one (x-y-z by its conditions at fixed depths).
STACKED_MOTIONS = frozenset({MotionKind.X, MotionKind.Y, MotionKind.Z, MotionKind.XY,
                             MotionKind.XYZ})


@dataclass(frozen=True)
class StackedValues:
    """Per metric, each design's value and status; ``decided`` False where the
    single-problem path must answer instead.

    Attributes
    ----------
    values : dict of str to ndarray (n,) of float
        NaN where there is no number; a flag (``certified``, ``pass``) as 1.0 or 0.0.
    statuses : dict of str to ndarray (n,) of object
        :class:`~certify.vocabulary.Status` values (or ``"not_applicable"``).
    decided : ndarray (n,) of bool
    """

    values: dict[str, np.ndarray]
    statuses: dict[str, np.ndarray]
    decided: np.ndarray


def stackable(problems: Sequence[Problem], method: str | None) -> bool:
    """Whether these designs can be evaluated together here: one of
    :data:`STACKED_MOTIONS` (the same for all), one of
    :data:`STACKED_METHODS` for all, one switching semantics, one start and one task
    region."""
    if not problems:
        return False
    first = problems[0]
    for p in problems:
        chosen = method if method is not None else str(p.method)
        if (p.motion.kind not in STACKED_MOTIONS or p.motion.kind is not first.motion.kind
                or chosen not in STACKED_METHODS
                or chosen != (method if method is not None else str(first.method))
                or p.switching.kind is not first.switching.kind
                or p.switching.kind not in STACKED_SWITCHING
                # the paper's bounds assume ideal sliding (a refusal otherwise)
                or (chosen == MethodName.PAPER.value
                    and p.switching.kind is not SwitchingKind.IDEAL)
                or p.motion.start != first.motion.start
                or p.requirements.region != first.requirements.region):
            return False
    return True


@dataclass(frozen=True)
class StackedPiece:
    """One orthant's piece of every design: the bounds it was built from, its rows,
    its shape (a polygon, or a segment for a one-axis motion), and whether it is
    decided here."""

    bounds: StackedBounds
    rows: StackedRows
    shape: PolygonStack | Segments
    decided: np.ndarray

    @property
    def area(self) -> np.ndarray:
        """(n,): the area, or the length of a segment."""
        return self.shape.area


def stacked_pieces(designs: Designs, bounds: Sequence[StackedBounds]) -> list[StackedPiece]:
    """The piece of each of these bounds: its quadrant's reach rectangle cut by its
    tension rows (:meth:`certify.sets.planar.PolygonPiece.polytope`), every one
    clipped in one call (the designs of all of them on one axis)."""
    n = len(designs)
    rows = [condition_rows(designs, b) for b in bounds]
    if rows[0].A.shape[2] == 1:
        return [_segment_piece(designs, q, r) for q, r in zip(bounds, rows, strict=True)]
    width = max(r.A.shape[1] for r in rows)
    # the tension rows, after the two reach rows the rectangle already is, padded with
    # rows that cut nothing
    A = np.concatenate([np.pad(r.A[:, 2:], ((0, 0), (0, width - r.A.shape[1]), (0, 0)))
                        for r in rows])
    b = np.concatenate([np.pad(r.b[:, 2:], ((0, 0), (0, width - r.b.shape[1])),
                               constant_values=1.0) for r in rows])
    cut = clip(joined([box_of(q) for q in bounds]), A, b)
    pieces = []
    for k, (q, r) in enumerate(zip(bounds, rows, strict=True)):
        part = slice(k * n, (k + 1) * n)
        polygon = PolygonStack(cut.vertices[part], np.where(r.vacuous, 0, cut.count[part]),
                               cut.normal[part], cut.offset[part], cut.borderline[part])
        pieces.append(StackedPiece(q, r, polygon, _settled(designs, q, r, polygon.borderline)))
    return pieces


def _settled(designs: Designs, bounds: StackedBounds, rows: StackedRows,
             borderline: np.ndarray) -> np.ndarray:
    """(n,): a piece decided here: finite rows, a reach with room, a shape not
    borderline, the depth positive (the binding corners need it), and nothing the
    bounds leave to the single path."""
    return (~rows.defective & np.all(bounds.reach > 0, axis=1) & ~borderline
            & (bounds.position_lo[:, 2] + designs.depth_offset > 0) & ~bounds.unsettled)


def _segment_piece(designs: Designs, bounds: StackedBounds, rows: StackedRows) -> StackedPiece:
    """The piece of a one-axis motion: the orthant's row σ(p − p_0) ≥ 0 and the rows."""
    s = float(bounds.quadrant[0])
    x0 = bounds.start[:, 0]
    n = len(designs)
    A = np.concatenate([np.full((n, 1, 1), -s), rows.A], axis=1)
    b = np.concatenate([(-s * x0)[:, None], rows.b], axis=1)
    segments = cut_segments(A, b)
    segments = replace(segments, lo=np.where(rows.vacuous, np.inf, segments.lo),
                       hi=np.where(rows.vacuous, -np.inf, segments.hi))
    return StackedPiece(bounds, rows, segments,
                        _settled(designs, bounds, rows, segments.borderline))


def method_pieces(designs: Designs, axes: Axes, method: str) -> list[StackedPiece]:
    """Each orthant's piece by ``method``: ``paper``'s own; for ``tight`` and ``phase``
    their own or, where one certifies more, an alternative
    (:meth:`certify.sets.CertifiedSet.method_bounds`): velocity caps, and for
    ``phase`` its reaching windows (:func:`_phase_pieces`)."""
    every = orthants(len(axes))
    if method == MethodName.PHASE.value and all(j == 2 for j in axes):
        # phase bounds a vertical motion as tight does (certify.bounds.phase_bounds);
        # under ideal sliding its alternatives are, in the single path's order, the
        # reaching windows without and with the travel cap, then the velocity caps
        # (phase's, which are tight's)
        ideal = designs.ideal
        if not ideal.any():
            return method_pieces(designs, axes, MethodName.TIGHT.value)
        window_sets = [window_bounds(designs, q, cap_until)
                       for q in every for cap_until in (0.0, np.inf)]
        # tight's box repeated into the windows' shape, so that either can be kept
        shapes = window_sets[::2]
        own = stacked_pieces(designs, [_shaped_like(tight_bounds(designs, axes, q), shape)
                                       for q, shape in zip(every, shapes, strict=True)])
        windows = stacked_pieces(designs, window_sets)
        chosen = [_larger(_larger(piece, windows[2 * i], ideal), windows[2 * i + 1], ideal)
                  for i, piece in enumerate(own)]
        return _with_velocity_caps(designs, axes, chosen, shapes)
    if method == MethodName.PAPER.value:
        return stacked_pieces(designs, [paper_bounds(designs, axes, q) for q in every])
    if method == MethodName.PHASE.value:
        return _phase_pieces(designs, axes)
    return _with_velocity_caps(designs, axes, stacked_pieces(
        designs, [tight_bounds(designs, axes, q) for q in every]))


def _phase_pieces(designs: Designs, axes: Axes) -> list[StackedPiece]:
    """``phase``'s pieces of a horizontal motion: its own or, where one certifies more,
    in the single path's order (:data:`certify.bounds.METHODS`' alternatives):
    ``tight``'s under a boundary layer or sampled switching; under ideal sliding
    the reaching windows without and with the travel cap where they are tried
    (:func:`certify.batch.methods.windows_apply`), then the velocity caps of
    ``phase`` and of ``tight``.  Every candidate of an orthant is repeated into one
    shape (the windows' where they are built, :func:`_windows_shaped`), so that
    any can be kept per design; a design within rounding of the windows'
    threshold is the single path's."""
    every = orthants(len(axes))
    layer = ~designs.ideal
    own = [phase_bounds(designs, axes, q) for q in every]
    tried, near = zip(*(windows_apply(designs, axes, q) for q in every), strict=True)
    windows = [(horizontal_window_bounds(designs, axes, q, 0.0),
                horizontal_window_bounds(designs, axes, q, np.inf)) if t.any() else None
               for q, t in zip(every, tried, strict=True)]
    shapes = [b if w is None else w[0] for b, w in zip(own, windows, strict=True)]
    candidates = [_windows_shaped(b, shape) for b, shape in zip(own, shapes, strict=True)]
    if layer.any():
        candidates += [_windows_shaped(tight_bounds(designs, axes, q), shape)
                       for q, shape in zip(every, shapes, strict=True)]
    pieces = stacked_pieces(designs, candidates + [b for w in windows if w for b in w])
    at = len(candidates)
    chosen = []
    for i in range(len(every)):
        best = pieces[i]
        if layer.any():
            best = _larger(best, pieces[len(every) + i], layer)
        if windows[i] is not None:
            for _ in range(2):
                best = _larger(best, pieces[at], tried[i])
                at += 1
        chosen.append(replace(best, decided=best.decided & ~near[i]))
    return _with_velocity_caps(designs, axes, chosen, shapes,
                               capped_bounds=(phase_bounds, tight_bounds))


def _with_velocity_caps(designs: Designs, axes: Axes, chosen: list[StackedPiece],
                        shapes: Sequence[StackedBounds] | None = None,
                        capped_bounds: Sequence[Callable[..., StackedBounds]] = (tight_bounds,),
                        ) -> list[StackedPiece]:
    """Each orthant's ``chosen`` piece or, where one certifies more, a velocity-capped
    alternative (:func:`certify.bounds.velocity_capped`) of each of
    ``capped_bounds`` in turn (default ``tight``'s), each weight in turn (repeated
    into ``shapes``, the chosen pieces' shape, when given); a cap within rounding
    of binding is the single path's."""
    every = orthants(len(axes))
    caps = [cap_binds(designs, axes, q) for q in every]
    # the velocity-capped alternatives only for the designs where a cap can bind
    rows = np.flatnonzero(np.any([binds for binds, _ in caps], axis=0))
    if len(rows):
        some = designs.subset(rows)
        per_orthant = len(capped_bounds) * len(CAP_WEIGHTS)
        capped = stacked_pieces(some, [
            bound(some, axes, q, w) if shapes is None
            else _windows_shaped(bound(some, axes, q, w), shapes[i])
            for i, q in enumerate(every) for bound in capped_bounds for w in CAP_WEIGHTS])
        for i, (binds, _) in enumerate(caps):
            for other in capped[i * per_orthant:(i + 1) * per_orthant]:
                chosen[i] = _larger(chosen[i], _scattered(chosen[i], other, rows), binds)
    return [replace(best, decided=best.decided & ~near)
            for best, (_, near) in zip(chosen, caps, strict=True)]


def _windows_shaped(bounds: StackedBounds, template: StackedBounds) -> StackedBounds:
    """``bounds`` repeated into ``template``'s phases: one box into every phase and box
    (:func:`_shaped_like`); ``phase``'s early window into every reaching window and
    its late window kept, when ``template`` has the windows' slots (the same
    states: repeats add only repeated rows)."""
    if len(bounds.phases) == 1:
        return _shaped_like(bounds, template)
    if len(bounds.phases) == len(template.phases):
        return bounds
    early, late = bounds.phases
    return replace(bounds, phases=(early,) * (len(template.phases) - 1) + (late,))


def _shaped_like(bounds: StackedBounds, template: StackedBounds) -> StackedBounds:
    """``bounds`` (one phase of one box) with its box repeated into as many phases and
    boxes as ``template`` has: the same states (repeats add only repeated rows)."""
    box = bounds.phases[0].boxes[0]
    return replace(bounds, phases=tuple(StackedPhase((box,) * len(phase.boxes))
                                        for phase in template.phases))


#: Two segments with the same ends tie (neither certifies more) when their length is
#: at least this fraction of |lo| + |hi|: 10⁻¹² of it is then some 45 ulps of the ends.
TIE_LENGTH = 1e-2


def _larger(best: StackedPiece, other: StackedPiece, offered: np.ndarray) -> StackedPiece:
    """``other`` where it is offered (an alternative with something to offer) and
    certifies more (a larger measure beyond rounding,
    :func:`certify.sets.base._certifies_more`), ``best`` elsewhere; a comparison
    within rounding of its threshold is left to the single path, but for two
    segments with the same ends and a length of at least :data:`TIE_LENGTH` of
    their ends' size: the single path's ends differ from these by a few ulps of
    that size, far less than its threshold 10⁻¹² of the length, so it finds
    neither longer and keeps ``best`` (``tight``'s velocity cap on a downward z
    motion binds without moving the ends)."""
    a, b = other.area, best.area
    threshold = b * (1 + 1e-12) + 1e-15
    more = offered & (a > threshold)
    with np.errstate(invalid="ignore"):     # two unbounded lengths: neither is more
        close = offered & (np.abs(a - threshold) <= MARGIN * np.maximum(b, 1e-300))
    if isinstance(best.shape, Segments) and isinstance(other.shape, Segments):
        lo, hi = best.shape.lo, best.shape.hi
        with np.errstate(invalid="ignore", over="ignore"):
            long = b >= TIE_LENGTH * (np.abs(lo) + np.abs(hi))
        close &= ~((other.shape.lo == lo) & (other.shape.hi == hi) & long)
    else:
        # two polygons of the same area to the last bit (phase's reaching windows and
        # its own piece cut by the same late window's rows): their areas differ by
        # rounding, some 10⁻¹⁵ of them, in the single path too, far below its
        # threshold 10⁻¹² of the area, so it keeps ``best``
        close &= ~((a == b) & (b > 0))
    # nothing certifies more than an unbounded piece: the single path keeps it
    close &= np.isfinite(b)
    chosen = _either(more, other, best)
    # what was left to the single path stays so, whichever piece wins: an earlier
    # candidate too close to call might, by the single path's rounding, beat this one
    return replace(chosen, decided=best.decided & ~close & (other.decided | ~offered))


def _scattered(full: Any, part: Any, rows: np.ndarray) -> Any:
    """``full`` with its designs ``rows`` replaced by ``part``'s (one per row), through
    dataclasses and tuples (:func:`_paired`)."""
    def scatter(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        if y.shape[0] != len(rows):
            return x
        x, y = _alike(x, y)
        out = x.copy()
        out[rows] = y
        return out

    return _paired(scatter, full, part)


def _either(mask: np.ndarray, a: Any, b: Any) -> Any:
    """``a``'s arrays where ``mask`` holds, ``b``'s elsewhere, along the leading design
    axis, through dataclasses and tuples (:func:`_paired`)."""
    # (one whole when the mask is: most alternatives win nowhere)
    if not mask.any():
        return b
    if mask.all():
        return a

    def choose(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        if x.shape[0] != len(mask):
            return x
        x, y = _alike(x, y)
        return np.where(mask.reshape(-1, *([1] * (x.ndim - 1))), x, y)

    return _paired(choose, a, b)


def _paired(leaf: Callable[[np.ndarray, np.ndarray], np.ndarray], a: Any, b: Any) -> Any:
    """``leaf`` applied to each pair of arrays (not scalars) of ``a`` and ``b``, two
    pieces or bounds of one structure, through dataclasses and tuples; anything
    else is ``a``'s."""
    if is_dataclass(a):
        return type(a)(**{item.name: _paired(leaf, getattr(a, item.name), getattr(b, item.name))
                          for item in fields(a)})
    if isinstance(a, tuple):
        return tuple(_paired(leaf, x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray) and a.ndim:
        return leaf(a, b)
    return a


def _alike(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both widened to one shape after the design axis (rows and corners may differ
    in number along any axis, :func:`certify.batch.polygons.widened`)."""
    if x.shape[1:] == y.shape[1:]:
        return x, y
    shape = np.maximum(x.shape[1:], y.shape[1:])
    return widened(x, shape), widened(y, shape)


def evaluate_stacked(problems: Sequence[Problem], metrics: Sequence[str],
                     method: str | None = None) -> StackedValues:
    """``metrics`` (of :data:`STACKED_METRICS`) for designs :func:`stackable` together,
    by ``method`` (default: the designs' own)."""
    return evaluate_designs(Designs.of(problems), problems[0].motion.axes,
                            problems[0].requirements.region,
                            method if method is not None else str(problems[0].method), metrics)


def evaluate_designs(designs: Designs, axes: Axes, task: TaskRegion | None, method: str,
                     metrics: Sequence[str]) -> StackedValues:
    """``metrics`` of designs given as arrays, moving ``axes`` (x, y, z, x-y or
    x-y-z), which share a start and the task region ``task``, by ``method`` (one of
    :data:`STACKED_METHODS`).  ``"excess"``, for the searches here, is the largest
    excess (m) of a condition over the task, decided however close to 0."""
    needed = set(metrics) | ({"certified", "min_tension"} if "pass" in metrics else set())
    answer = (_volume_values if tuple(axes) == XYZ else _values)(designs, axes, task, method,
                                                                 needed)
    values, statuses, decided, contained = answer
    for m in ("certified", "min_tension", "excess"):
        if m not in values:
            values[m] = np.full(len(designs), np.nan)
            statuses[m] = np.full(len(designs), "not_applicable", dtype=object)
    statuses.setdefault("excess", statuses["certified"])
    if "max_disturbance" in metrics:
        _max_disturbance(designs, axes, task, method, values, statuses, decided)
    if "max_eta" in metrics:
        _max_eta(designs, axes, task, method, values, statuses, decided)
    if "pass" in metrics:
        passed, known = _passes(designs, axes, task, method, values, statuses, contained)
        decided &= known
        values["pass"] = passed.astype(float)
        statuses["pass"] = verdicts(passed)
    return StackedValues({m: values[m] for m in metrics}, {m: statuses[m] for m in metrics},
                         decided)


#: Values, statuses, decided and the containment verdict, as the metric functions
#: below give them.
Answers = tuple[dict[str, np.ndarray], dict[str, np.ndarray], np.ndarray, np.ndarray]


def _values(designs: Designs, axes: Axes, task: TaskRegion | None, method: str,
            needed: set[str]) -> Answers:
    """The ``needed`` metrics of x, y, z and x-y designs, from their pieces."""
    n = len(designs)
    decided = np.ones(n, dtype=bool)
    chosen = method_pieces(designs, axes, method)
    for piece in chosen:
        decided &= piece.decided
    conditions = [piece.rows for piece in chosen]
    bounds_of = [piece.bounds for piece in chosen]
    # area is always computed: it decides emptiness
    union = Union.of(chosen)
    decided &= union.exact
    empty, unbounded = union.empty, union.unbounded
    values = {"area": union.area}
    statuses = {"area": union.status}
    shapes = [piece.shape for piece in chosen]
    if "chebyshev_radius" in needed or ("box_area" in needed and len(axes) == 1):
        radius, exact = (_longest_half(shapes) if len(axes) == 1  # type: ignore[arg-type]
                         else _chebyshev(shapes, union.nonempty,  # type: ignore[arg-type]
                                         union.total))
        decided &= exact | empty | unbounded
        values["chebyshev_radius"] = np.where(empty | unbounded, np.nan, radius)
        statuses["chebyshev_radius"] = union.status
        # a one-axis motion's largest box is its longest certified interval
        # (certify.queries.largest_box), the Chebyshev radius's twice
        if len(axes) == 1:
            values["box_area"] = 2.0 * values["chebyshev_radius"]
            statuses["box_area"] = union.status
    if "box_area" in needed and len(axes) == 2:
        interior = decided & union.nonempty.any(axis=1)
        boxes = largest_boxes(chosen[0].bounds.start, [
            QuadrantPiece.of(p.bounds.quadrant, p.shape, p.rows)  # type: ignore[arg-type]
            for p in chosen], interior)
        # a set with an interior and no box found is the single path's (inconclusive there)
        decided &= (boxes.decided & np.isfinite(boxes.area)) | ~interior
        values["box_area"] = np.where(interior, boxes.area, np.nan)
        statuses["box_area"] = union.status
    contained = np.zeros(n, dtype=bool)
    if task is not None and ({"certified", "min_tension", "excess"} & needed):
        parts = split_by_orthant(task, designs.start[0, list(axes)])
        if not parts:
            decided[:] = False
        index = {q: i for i, q in enumerate(orthants(len(axes)))}
        worst = np.full(n, -np.inf)
        for q, vertices in parts:
            worst = np.maximum(worst, excess(conditions[index[q]], vertices))
        if {"certified", "min_tension"} & needed:
            decided &= np.abs(worst) > MARGIN
        values["excess"] = worst
        contained = worst <= 0.0
        values["certified"] = contained.astype(float)
        statuses["certified"] = verdicts(contained)
        if "min_tension" in needed:
            value, status, close = tension_bounds(designs, [
                (bounds_of[index[q]], [(conditions[index[q]], v)], v) for q, v in parts])
            decided &= ~close
            values["min_tension"] = value
            statuses["min_tension"] = status
    return values, statuses, decided, contained


@dataclass(frozen=True)
class Union:
    """The union of each design's pieces, measured: its total length or area, which
    pieces are nonempty, and where its emptiness is decided here (slivers are the
    single path's, by its tolerances)."""

    total: np.ndarray
    nonempty: np.ndarray
    exact: np.ndarray

    @classmethod
    def of(cls, pieces: Sequence[StackedPiece]) -> Union:
        areas = np.stack([piece.area for piece in pieces], axis=1)       # (n, orthants)
        shapes = [piece.shape for piece in pieces]
        if isinstance(shapes[0], Segments):
            nonempty = np.stack([~s.empty for s in shapes], axis=1)       # type: ignore[union-attr]
            exact = np.ones(len(areas), dtype=bool)
        else:
            nonempty = np.stack([s.count >= 3 for s in shapes], axis=1)   # type: ignore[union-attr]
            exact = np.all(~nonempty | (areas > 1e-10), axis=1)
        return cls(areas.sum(axis=1), nonempty, exact)

    @property
    def empty(self) -> np.ndarray:
        return ~self.nonempty.any(axis=1)

    @property
    def unbounded(self) -> np.ndarray:
        """A downward z motion may be certified to every depth: no number then."""
        return ~self.empty & ~np.isfinite(self.total)

    @property
    def area(self) -> np.ndarray:
        return np.where(self.empty, 0.0, np.where(self.unbounded, np.nan, self.total))

    @property
    def status(self) -> np.ndarray:
        return np.where(self.unbounded, Status.UNBOUNDED.value,
                        verdicts(~self.empty, Status.EMPTY)).astype(object)


def _volume_values(designs: Designs, axes: Axes, task: TaskRegion | None, method: str,
                   needed: set[str]) -> Answers:
    """The ``needed`` metrics of x-y-z designs: ``certified`` and ``min_tension`` from
    the octants' rows at the task's depths (:func:`certify.batch.volume.task_answers`);
    ``area`` and ``chebyshev_radius`` have no number, and the set's status
    is :func:`_volume_status`'s."""
    n = len(designs)
    not_applicable = np.full(n, "not_applicable", dtype=object)
    values: dict[str, np.ndarray] = {"area": np.full(n, np.nan)}
    statuses: dict[str, np.ndarray] = {"area": not_applicable.copy()}
    decided = np.ones(n, dtype=bool)
    if {"area", "box_area"} & needed:
        found, known = _volume_status(designs, method)
        decided &= known
        statuses["area"] = np.where(~found, Status.EMPTY.value, np.where(
            np.isfinite(designs.depth_range[:, 1]), not_applicable,
            Status.UNBOUNDED.value)).astype(object)
        if "box_area" in needed:
            values["box_area"], statuses["box_area"], known = _volume_box_area(
                designs, method, found, known)
            decided &= known
    values["chebyshev_radius"] = np.full(n, np.nan)
    statuses["chebyshev_radius"] = not_applicable.copy()
    contained = np.zeros(n, dtype=bool)
    if task is not None and ({"certified", "min_tension", "excess"} & needed):
        answer = task_answers(designs, task, method, tension="min_tension" in needed,
                              margin=bool({"certified", "min_tension"} & needed))
        decided &= answer.decided
        contained = answer.contained
        values["excess"] = answer.excess
        values["certified"] = contained.astype(float)
        statuses["certified"] = verdicts(contained)
        if answer.min_tension is not None and answer.tension_status is not None:
            values["min_tension"] = answer.min_tension
            statuses["min_tension"] = answer.tension_status
    return values, statuses, decided, contained


def _volume_box_area(designs: Designs, method: str, found: np.ndarray, known: np.ndarray,
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`certify.queries.largest_box` of x-y-z designs whose set holds a certified
    set-point where ``found`` (decided where ``known``): the largest box over each
    pair of :data:`~certify.queries.box.BOX_DEPTHS` depths, each pair's x-y box in
    the slices at its faces (:func:`_box_volumes`); (volume, status, decided).  No
    box on that grid (the single path then searches about the set's witness) is
    the single path's."""
    n = len(designs)
    volume = np.full(n, np.nan)
    status = np.full(n, Status.INCONCLUSIVE.value, dtype=object)
    decided = np.zeros(n, dtype=bool)
    z0 = float(designs.start[0, 2])
    for depth_range in np.unique(designs.depth_range, axis=0):
        mine = np.flatnonzero(np.all(designs.depth_range == depth_range, axis=1))
        lo, hi = (float(v) for v in depth_range)
        # a range without length holds no box of positive volume, certified or not
        empty = (~found[mine] & known[mine]) if hi > lo else np.ones(len(mine), dtype=bool)
        status[mine[empty]] = Status.EMPTY.value
        decided[mine[empty]] = True
        rows = mine[found[mine] & known[mine] & (hi > lo)]
        if not len(rows):
            continue
        grid = (np.linspace(lo, hi, BOX_DEPTHS) if np.isfinite(hi)
                else shown_depths((lo, hi), z0, BOX_DEPTHS))
        best, ok = _box_volumes(designs.subset(rows), method, z0, grid)
        has = ok & (best > 0)
        volume[rows[has]] = best[has]
        status[rows[has]] = Status.CERTIFIED.value
        decided[rows] = has
    return volume, status, decided


def _box_volumes(designs: Designs, method: str, z0: float,
                 grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The largest box volume over every pair of ``grid`` depths
    (:func:`certify.queries.box.slice_intersection`): per x-y quadrant, the rows of
    the faces at the pair's depths and at the start depth between them, each face
    by the vertical octant of the part of the box it bounds, clipped together into
    one polygon; the pair's x-y box by :func:`certify.batch.boxes.largest_boxes`.
    (volume, decided)."""
    n = len(designs)
    every = octant_bounds(designs, method)
    faces: dict[tuple[float, int], list[tuple[StackedBounds, StackedRows, np.ndarray]]] = {}

    def face(depth: float, side: int) -> list[tuple[StackedBounds, StackedRows, np.ndarray]]:
        """:func:`certify.batch.volume.slice_bounds` with their rows, once each."""
        if (depth, side) not in faces:
            faces[depth, side] = [(at, condition_rows(designs, at), room) for at, room
                                  in slice_bounds(designs, method, depth, side, every)]
        return faces[depth, side]

    # a box holding the start depth holds set-points at exactly it, which the slice
    # there certifies (certify.queries.box.box_violation); it holds what the octants'
    # faces do under ideal sliding
    layered = not designs.ideal.all()

    best = np.zeros(n)
    pending = np.full(n, np.nan)
    decided = np.ones(n, dtype=bool)
    for za, zb in itertools.combinations(grid.tolist(), 2):
        sides = [(d, 1 if top >= z0 else -1)
                 for top, bottom in itertools.pairwise(face_depths(z0, za, zb))
                 for d in (top, bottom)]
        if layered and za <= z0 <= zb:
            sides.append((z0, 0))
        pieces, settled = [], decided.copy()
        for i, q in enumerate(orthants(2)):
            parts = [face(d, side)[i] for d, side in sides]
            A = np.concatenate([rows.A for _, rows, _ in parts], axis=1)
            b = np.concatenate([rows.b for _, rows, _ in parts], axis=1)
            vacuous = np.any([rows.vacuous | (room < 0) for _, rows, room in parts], axis=0)
            polygon = clip(box_of(parts[0][0]), A, b)
            for at, rows, _ in parts:
                settled &= _settled(designs, at, rows, polygon.borderline)
            pieces.append(QuadrantPiece(q, polygon, A, b, vacuous))
        boxes = largest_boxes(designs.start[:, :2], pieces, settled)
        # a pair whose optimum was found but not verified here matters only if it
        # could hold the largest box (checked at the end)
        pending = np.fmax(pending, boxes.unverified * (zb - za))
        decided &= boxes.decided | np.isfinite(boxes.unverified)
        found = boxes.area * (zb - za)
        best = np.where(np.isfinite(found) & (found > best), found, best)
    return best, decided & ~(pending >= best * (1 - 1e-9))


def _volume_status(designs: Designs, method: str) -> tuple[np.ndarray, np.ndarray]:
    """Where each x-y-z design's set holds a certified set-point, and where that is
    decided here (:attr:`certify.sets.VolumeSet.witness`): the slices at the
    witness depths in the single path's order (:func:`certify.sets.volume.witness_depths`)
    until one holds a polygon, every design at once.  The slice at the start depth
    is the x-y motion's by the method's own bounds; one above or below it is the
    upward or downward octants' bounds at its depth
    (:meth:`certify.sets.VolumeSet.slice`).  A polygon of area over 10⁻¹⁰ holds
    its vertices' mean, the single path's witness; a slice too close to call
    leaves the design to the single path."""
    n = len(designs)
    found = np.zeros(n, dtype=bool)
    known = np.zeros(n, dtype=bool)
    z0 = float(designs.start[0, 2])
    for depth_range in np.unique(designs.depth_range, axis=0):
        mine = np.all(designs.depth_range == depth_range, axis=1)
        lo, hi = depth_range
        open_ = mine.copy()
        # (a depth listed twice, the start's among the shown ones, is tested once)
        for depth in dict.fromkeys(witness_depths((lo, hi), z0).tolist()):
            rows = np.flatnonzero(open_)
            if not len(rows) or not lo <= depth <= hi:
                continue
            some = designs.subset(rows)
            # the room the z reach row leaves at this depth, 0 ≤ b_z (none at the start)
            side = 0 if depth == z0 else 1 if depth > z0 else -1
            bounds, rooms = zip(*slice_bounds(some, method, depth, side), strict=True)
            room = np.minimum.reduce(rooms)
            pieces = stacked_pieces(some, list(bounds))
            union = Union.of(pieces)
            clear = union.exact & np.all([piece.decided for piece in pieces], axis=0)
            # a depth beyond the reach: nothing certified there (the room is the single
            # path's to the bit, so a range's end reads alike in both)
            beyond = room < 0
            holds = clear & ~union.empty & ~beyond
            found[rows] = holds
            known[rows] = holds
            open_[rows] = beyond | (clear & union.empty)
        # no slice holds a polygon, each clearly: empty
        known |= open_
    return found, known


def _direction(designs: Designs, axes: Axes) -> np.ndarray:
    """f̂ (n, 3): each force bound over its largest entry, or ones on the moving axes
    where it is zero (:func:`certify.queries.robustness.disturbance_direction`)."""
    force = designs.force
    top = force.max(axis=1, keepdims=True)
    moving = np.array([1.0 if j in axes else 0.0 for j in range(3)])
    return np.where(top > 0, force / np.where(top > 0, top, 1.0), moving)


def _max_disturbance(designs: Designs, axes: Axes, task: TaskRegion | None, method: str,
                     values: dict[str, np.ndarray], statuses: dict[str, np.ndarray],
                     decided: np.ndarray) -> None:
    """:func:`certify.queries.max_disturbance` of every design: the largest scale s of
    the force bound s·f̂ keeping ``task`` certified (:func:`largest_scales`), written
    into ``values`` and ``statuses``; ``decided`` narrowed to where the search is."""
    n = len(designs)
    if task is None:
        _record_search("max_disturbance", n, np.arange(0), None, values, statuses)
        return
    # searched here only where its route cannot matter (a velocity cap binds less as
    # the disturbance grows: none binding undisturbed, none binds)
    calm = designs.with_force(np.zeros((n, 3)))
    searched = np.flatnonzero(_without_alternatives(calm, axes, method))
    some = designs.subset(searched)
    direction = _direction(some, axes)

    def probe(rows: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        varied = some.subset(rows).with_force(scale[:, None] * direction[rows])
        answer = evaluate_designs(varied, axes, task, method, ["excess"])
        return answer.values["excess"], answer.decided

    found = largest_scales(probe, len(searched))
    decided &= _record_search("max_disturbance", n, searched, found, values, statuses)


def _max_eta(designs: Designs, axes: Axes, task: TaskRegion | None, method: str,
             values: dict[str, np.ndarray], statuses: dict[str, np.ndarray],
             decided: np.ndarray) -> None:
    """:func:`certify.queries.max_eta` of every design: the largest η, one value on
    every axis, keeping ``task`` certified (:func:`largest_on_grid`, from the
    design's own η where it is one value), written into ``values`` and
    ``statuses``; ``decided`` narrowed to where the search is, and where no
    alternative piece is compared from the lower end of the bracket it refined up
    (:func:`_without_alternatives`; the grid's tests are clear of 0, so their
    verdicts are the single path's whatever it compares)."""
    n = len(designs)
    if task is None:
        _record_search("max_eta", n, np.arange(0), None, values, statuses)
        return
    searched = np.flatnonzero(designs.eta_uniform >= 0)
    some = designs.subset(searched)

    def probe(rows: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        answer = evaluate_designs(some.subset(rows).with_reaching_rate(eta), axes, task,
                                  method, ["excess"])
        return answer.values["excess"], answer.decided

    inside = np.where(some.eta_uniform == 1, some.reaching_rate[:, 0], np.nan)
    found = largest_on_grid(probe, len(searched), inside)
    refined = ~np.isnan(found.refined_from)
    lowest = np.where(refined, found.refined_from, some.reaching_rate[:, 0])
    quiet = _without_alternatives(some.with_reaching_rate(lowest), axes, method)
    found = replace(found, decided=found.decided & (quiet | ~refined))
    decided &= _record_search("max_eta", n, searched, found, values, statuses)


def _record_search(metric: str, n: int, searched: np.ndarray, found: Searched | None,
                   values: dict[str, np.ndarray], statuses: dict[str, np.ndarray]
                   ) -> np.ndarray:
    """Write a search's answers for the designs ``searched`` (of n) into ``values`` and
    ``statuses`` (the ceiling as :data:`~certify.batch.searches.LOWER_BOUND`; the
    designs not searched inconclusive here, for the single path; no task region,
    ``found`` None: not applicable), and return where it is decided."""
    values[metric] = np.full(n, np.nan)
    statuses[metric] = np.full(n, Status.INCONCLUSIVE.value if found is not None
                               else "not_applicable", dtype=object)
    known = np.zeros(n, dtype=bool)
    if found is not None:
        values[metric][searched] = found.value
        statuses[metric][searched] = np.where(found.at_ceiling, LOWER_BOUND, found.status)
        known[searched] = found.decided
    return known


def _without_alternatives(designs: Designs, axes: Axes, method: str) -> np.ndarray:
    """(n,): where the method compares no alternative piece for these designs.

    A search's route cannot matter there: certification is monotone in the
    disturbance scale (every state interval widens with it) and in η for ``paper``
    and ``tight``, an interval in η for ``phase``, so every bracketing route ends at
    the same threshold, the single path's included.  Where the set keeps, per
    orthant, the larger of two pieces, it need not be (one piece may win below a
    value and the other above it, and the task be certified on either side of a
    gap): there the single path's route decides which threshold it reports.  No
    alternative is compared for an x-y-z set, by ``paper``, or by ``tight`` where
    no velocity cap binds (λ²D̄ ≤ k + f on every moving axis); ``phase`` needs,
    besides, ideal sliding and its reaching windows not tried (a vertical motion
    always tries them).  Both tests pass for larger η, and the caps' for larger
    disturbances, so the callers ask them at the smallest of the search."""
    n = len(designs)
    if tuple(axes) == XYZ or method == MethodName.PAPER.value:
        return np.ones(n, dtype=bool)
    ok = np.ones(n, dtype=bool)
    for q in orthants(len(axes)):
        binds, near = cap_binds(designs, axes, q)
        ok &= ~binds & ~near
        if method == MethodName.PHASE.value:
            tried, near = windows_apply(designs, axes, q)
            ok &= designs.ideal & ~tried & ~near
    return ok


#: Fewer designs than this per thread are evaluated in the calling thread: a part's
#: fixed cost (a few milliseconds of Python) is then not repaid.
THREAD_FROM = 1000


def evaluate_in_parts(designs: Designs, axes: Axes, task: TaskRegion | None, method: str,
                      metrics: Sequence[str], workers: int = 1
                      ) -> list[tuple[np.ndarray, StackedValues]]:
    """:func:`evaluate_designs` over consecutive parts of ``designs``, up to ``workers``
    of them at once in threads (each of at least :data:`THREAD_FROM` designs):
    (the part's design indices, its answer) per part, in order.

    numpy releases the GIL in its loops over the design axis, so the parts run
    side by side on as many cores.  A design's arithmetic does not depend on the
    others it is stacked with beyond which rows are formed (a sign known over the
    whole part, say), and the rows describe the same set: the answers agree to
    rounding, as they do with the single path's.
    """
    n = len(designs)
    count = max(1, min(workers, n // THREAD_FROM))
    if count == 1:
        with np.errstate(all="ignore"):
            return [(np.arange(n), evaluate_designs(designs, axes, task, method, metrics))]
    from concurrent.futures import ThreadPoolExecutor

    def part(rows: np.ndarray) -> tuple[np.ndarray, StackedValues]:
        # numpy's error state is per thread (a context variable, not inherited)
        with np.errstate(all="ignore"):
            return rows, evaluate_designs(designs.subset(rows), axes, task, method, metrics)

    with ThreadPoolExecutor(max_workers=count) as pool:
        return list(pool.map(part, np.array_split(np.arange(n), count)))


def _passes(designs: Designs, axes: Axes, task: TaskRegion | None, method: str,
            values: dict[str, np.ndarray], statuses: dict[str, np.ndarray],
            contained: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``certify check``'s verdict over every requirement
    (:func:`certify.requirements.requirements_status`), and where it is decided here.

    ``region`` is the containment verdict, ``min_tension`` the certified bound
    against the requirement, ``area`` the certified area; ``disturbance_scale`` is
    settled at its threshold as :func:`certify.requirements.scale_reaches` settles it
    (certified at required·(1 + 1e-9): passes; not certified at required: fails),
    ``reaching_rate`` as :func:`certify.requirements.eta_reaches` does
    (:func:`_rate_verdicts`); otherwise (their searches) they are the single
    path's.  One failed requirement fails the design whatever the others are.
    """
    from certify.queries.robustness import CEILING
    from certify.requirements import SHORTCUT_MARGIN

    req = designs.required
    n = len(designs)
    # per requirement: where it fails, and where its verdict is not settled here (a
    # comparison within rounding of its threshold, a search); a clear failure fails
    # the design whatever the others are
    fails: list[np.ndarray] = []
    unsure: list[np.ndarray] = []
    if task is not None:
        fails.append(~contained)            # the containment verdict is margin-checked
        unsure.append(np.zeros(n, dtype=bool))
        need = ~np.isnan(req["min_tension"])
        value = values["min_tension"]
        short = value - req["min_tension"]
        fails.append(need & (np.isnan(value) | (short < 0)))
        unsure.append(need & ~np.isnan(value) & (np.abs(short) <= MARGIN * (1 + np.abs(value))))
        scale = req["disturbance_scale"]
        asked = ~np.isnan(scale)
        fail, open_ = np.zeros(n, dtype=bool), asked.copy()
        clear = ~_clear_failures(fails, unsure)
        rows = np.flatnonzero(asked & clear)
        if len(rows):
            upper = np.minimum(scale[rows] * (1 + SHORTCUT_MARGIN), CEILING)
            above = _certified_at(designs, axes, rows, upper, task, method)
            at = _certified_at(designs, axes, rows, scale[rows], task, method)
            passes = above.certified & above.decided
            fail[rows] = ~passes & ~at.certified & at.decided
            open_[rows] = ~passes & ~fail[rows]
        fails.append(fail)
        unsure.append(open_)
        rate = req["reaching_rate"]
        asked = ~np.isnan(rate)
        fail, open_ = np.zeros(n, dtype=bool), asked.copy()
        rows = np.flatnonzero(asked & ~_clear_failures(fails, unsure))
        if len(rows):
            fail[rows], open_[rows] = _rate_verdicts(designs, axes, rows, rate[rows],
                                                     contained[rows], task, method)
        fails.append(fail)
        unsure.append(open_)
    area = values["area"]
    # no number for an unbounded set: it passes any finite requirement
    empty = statuses["area"] == Status.EMPTY.value
    need = ~np.isnan(req["area"])
    fails.append(need & (empty | (area - req["area"] < 0)))
    unsure.append(need & ~empty & (np.abs(area - req["area"]) <= MARGIN * (1 + area)))
    failed = _clear_failures(fails, unsure)
    known = failed | ~np.any(unsure, axis=0)
    return ~np.any(fails, axis=0), known


def _rate_verdicts(designs: Designs, axes: Axes, rows: np.ndarray, required: np.ndarray,
                   contained: np.ndarray, task: TaskRegion, method: str,
                   ) -> tuple[np.ndarray, np.ndarray]:
    """``requirements.reaching_rate`` of designs ``rows`` settled at its threshold as
    :func:`certify.requirements.eta_reaches` settles it, step for step: (fails,
    open), open where it runs the search (the single path's then) or a test on the
    way is not decided here.  ``contained``: each design's own set contains the task.

    With one η on every axis, certified: an own η inside the grid and ≥ required
    passes; below required, required·(1 + 1e-9) certified passes (when the search
    scans or climbs to it), required not certified fails.  Otherwise, the largest
    grid value g ≤ required certified: required·(1 + 1e-9) certified passes,
    required not certified fails."""
    from certify.queries.robustness import ETA_GRID
    from certify.requirements import SHORTCUT_MARGIN

    k = len(rows)
    passes, fails, unsure = (np.zeros(k, dtype=bool) for _ in range(3))
    own = designs.reaching_rate[rows, 0]
    uniform = designs.eta_uniform[rows]
    upper = required * (1 + SHORTCUT_MARGIN)
    first, last = float(ETA_GRID[0]), float(ETA_GRID[-1])

    def certified(where: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Certified at ``eta`` on every axis, for the designs ``where``; a verdict
        not decided here leaves its design open."""
        out = np.zeros(k, dtype=bool)
        at = np.flatnonzero(where & ~unsure)
        if len(at):
            verdict = _certified(designs.subset(rows[at]).with_reaching_rate(eta[at]), axes,
                                 task, method)
            out[at] = verdict.certified
            unsure[at] |= ~verdict.decided
        return out & ~unsure

    def fail_unless_required(where: np.ndarray) -> None:
        """Not certified at required: fails (every certified η lies below it)."""
        fails[where & ~certified(where, required) & ~unsure] = True

    def settle(where: np.ndarray) -> None:
        """Above required·(1 + 1e-9) passes; else required not certified fails."""
        up = certified(where, upper)
        passes[where & up] = True
        fail_unless_required(where & ~up & ~unsure)

    # an η set on one axis alone (uniform −1) is not known here: the single path's
    unsure |= uniform < 0
    own_certified = (uniform == 1) & contained & ~unsure
    climbs = own_certified & (first < own) & (own < last) & (own >= required)
    passes |= climbs
    below = own_certified & (own < required)
    scans = below & (upper < last) & ((own > first) | (upper >= first))
    settle(scans)
    # the upper test not tried: required not certified fails
    fail_unless_required(below & ~scans & ~unsure)
    # else, about the largest grid value below required
    left = ~passes & ~fails & ~unsure
    index = np.searchsorted(ETA_GRID, required, side="right") - 1
    grid = ETA_GRID[np.maximum(index, 0)]
    near = left & (index >= 0) & (upper < last)
    settle(near & certified(near, grid))
    return fails, ~passes & ~fails


def _clear_failures(fails: list[np.ndarray], unsure: list[np.ndarray]) -> np.ndarray:
    """(n,): some requirement fails and its verdict is settled."""
    return np.any([f & ~u for f, u in zip(fails, unsure, strict=True)], axis=0)


@dataclass(frozen=True)
class _Verdict:
    certified: np.ndarray
    decided: np.ndarray


def _certified_at(designs: Designs, axes: Axes, rows: np.ndarray, scale: np.ndarray,
                  task: TaskRegion, method: str) -> _Verdict:
    """Whether ``task`` is certified for designs ``rows`` with the disturbance bound
    scale·f̂ (:func:`certify.queries.robustness.disturbance_direction`)."""
    direction = _direction(designs, axes)[rows]
    return _certified(designs.subset(rows).with_force(scale[:, None] * direction), axes,
                      task, method)


def _certified(varied: Designs, axes: Axes, task: TaskRegion, method: str) -> _Verdict:
    """Whether ``task`` is certified for the designs ``varied``, and where decided."""
    answer = evaluate_designs(varied, axes, task, method, ["certified"])
    return _Verdict(answer.values["certified"] == 1.0, answer.decided)


def box_of(bounds: StackedBounds) -> PolygonStack:
    """The quadrant's set-points within the reach rows: the rectangle from the start
    to the start + σ D̄, which the tension rows then cut."""
    start = bounds.start
    far = start + np.asarray(bounds.quadrant) * bounds.reach
    return rectangles(np.minimum(start, far), np.maximum(start, far))


def _chebyshev(pieces: list[PolygonStack], nonempty: np.ndarray,
               total: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The radius :func:`certify.queries.chebyshev` reports: of the union when it is
    convex (its hull has no more area, :data:`CONVEXITY_TOL`), else the largest of
    the pieces'; and where it is decided."""
    points = np.concatenate([p.vertices for p in pieces], axis=1)
    valid = np.concatenate([p.valid for p in pieces], axis=1)
    hull = hull_polygons(points, valid)
    hull_area = hull.area
    defect = hull_area - total
    threshold = CONVEXITY_TOL * np.maximum(hull_area, 1e-300)
    convex = defect <= threshold
    clear = ((np.abs(defect - threshold) > MARGIN * np.maximum(hull_area, 1e-300))
             & ~hull.borderline)
    radius = np.full(len(total), -np.inf)
    exact = clear.copy()
    # each disc only where it is the answer: the hull's for a convex union, else the pieces'
    hull_designs = np.flatnonzero(convex)
    r, ok = chebyshev_radius(hull.subset(hull_designs))
    radius[hull_designs] = r
    exact[hull_designs] &= ok
    # every piece of a non-convex union, all quadrants in one call
    rows = [np.flatnonzero(~convex & nonempty[:, j]) for j in range(len(pieces))]
    r, ok = chebyshev_radius(joined([piece.subset(r) for piece, r in zip(pieces, rows,
                                                                           strict=True)]))
    at = np.concatenate(rows)
    np.fmax.at(radius, at, np.where(ok, r, -np.inf))
    np.logical_and.at(exact, at, ok)
    return radius, exact & (radius >= 0)


def _longest_half(segments: Sequence[Segments]) -> tuple[np.ndarray, np.ndarray]:
    """Half the length of the longest certified interval of a one-axis motion
    (:func:`certify.queries.chebyshev.longest_interval`), the two segments merged
    where they meet (within :data:`certify.tolerance.GEOMETRY_TOL`), and where that
    is decided here: not where the merge is within rounding of its tolerance, nor
    where no interval has length."""
    minus, plus = (segments[1], segments[0]) if len(segments) == 2 else (segments[0], None)
    assert plus is not None
    length_minus = np.where(minus.empty, 0.0, minus.hi - minus.lo)
    length_plus = np.where(plus.empty, 0.0, plus.hi - plus.lo)
    reach = GEOMETRY_TOL * np.maximum(1.0, np.abs(plus.lo))
    with np.errstate(invalid="ignore"):     # an empty segment's ends are ±inf
        gap = plus.lo - (minus.hi + reach)
    both = ~minus.empty & ~plus.empty
    merged = both & (gap <= 0)
    longest = np.where(merged, np.maximum(plus.hi, minus.hi) - minus.lo,
                       np.maximum(length_minus, length_plus))
    decided = ~(both & (np.abs(gap) <= MARGIN * (1.0 + np.abs(plus.lo)))) & (longest > 1e-12)
    return 0.5 * longest, decided
