"""The largest axis-aligned box of many x-y designs at once.

The single path (:func:`certify.queries.box.largest_planar_box`) places the box
below, above or across the start on each axis, which makes each placement a
log-area maximisation over linear rows (A⁺ hi − A⁻ lo ≤ b for each quadrant's
piece the box meets), and solves the nine with Clarabel, one at a time, in its
order: across both axes first, then a placement only where the area of the
pieces it can meet is not below the best box found (:func:`~certify.queries.box.pattern_bound`).
Here each placement's problem is built for every design at once from the
pieces' polygons, whose edges are the rows that bound them, and the problems of
one placement are solved together (:func:`certify.queries.logarea.largest_log_area`),
in the same order with the same skipping.  The best box is then verified
against every condition of the pieces it meets and shrunk about its centre by
the smallest step that makes it certified (:func:`certify.queries.box.verified`).

A design is left to the single path where a placement it solves ends neither
solved nor shown infeasible, where a row without a box term is within rounding
of 0, or where no step makes the box certified.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from certify.batch.polygons import PolygonStack
from certify.batch.stacked import StackedRows
from certify.bounds import Orthant, orthants
from certify.queries.box import SIDES, quadrants_met
from certify.queries.logarea import largest_log_area, starting_box
from certify.queries.solver import STEPS
from certify.tolerance import CERTIFY_TOL

#: The side patterns in the single path's order, and the one it solves first.
PATTERNS = list(itertools.product(SIDES, repeat=2))
FIRST = ("across", "across")
#: A row left without a box term once the box is cut at the start reads 0 ≤ h:
#: within this (relative to the start's size) of 0 below, it is the single path's.
CONSTANT_TOL = 1e-12
#: A pattern is not solved where the pieces it can meet hold less than the best box
#: by this relative margin (:func:`certify.queries.box.largest_planar_box`).
SKIP_MARGIN = 1e-9

#: How far inside its conditions a box is verified (:func:`_verified`), relative to
#: the size of the start's coordinates (m, at least 1): ten times the largest
#: difference between a stacked row and the single path's found so far (3e-13 m).
VERIFY_MARGIN = 1e-12
#: The largest shrinking step of a box decided here: its area then within 1e-9 of
#: the single path's box, verified as exactly (its own step is 0 or a hair).
LARGEST_STEP = 2.0 ** -31

L, U = (0, 1), (2, 3)


@dataclass(frozen=True)
class QuadrantPiece:
    """One quadrant's piece of every design: its polygon (whose edges bound it) and
    its conditions A p ≤ b (n, R, 2), (n, R), which a box must satisfy, nothing of
    the quadrant certified where ``vacuous``."""

    quadrant: Orthant
    polygon: PolygonStack
    A: np.ndarray
    b: np.ndarray
    vacuous: np.ndarray

    @classmethod
    def of(cls, quadrant: Orthant, polygon: PolygonStack, rows: StackedRows) -> QuadrantPiece:
        return cls(quadrant, polygon, rows.A, rows.b, rows.vacuous)

    @property
    def empty(self) -> np.ndarray:
        return (self.polygon.count < 3) | self.vacuous


@dataclass(frozen=True)
class Boxes:
    """Each design's largest certified box: its corners (n, 2) and area (n,), NaN where
    there is none (no placement holds one: decided, or not decided here); and,
    where the optimum was found but not verified here (it needed more than
    :data:`LARGEST_STEP`), its area before verifying (NaN elsewhere)."""

    lower: np.ndarray
    upper: np.ndarray
    decided: np.ndarray
    unverified: np.ndarray

    @property
    def area(self) -> np.ndarray:
        return np.prod(self.upper - self.lower, axis=1)


def largest_boxes(start: np.ndarray, pieces: Sequence[QuadrantPiece],
                  where: np.ndarray) -> Boxes:
    """The largest certified box of each design ``where`` (n,) holds, in the union of
    its ``pieces``, about its ``start`` (n, 2); the others undecided.  A design whose
    placements are all shown to hold no box is decided, without a box."""
    n = len(start)
    by_quadrant = {p.quadrant: p for p in pieces}
    best_area = np.zeros(n)
    best_lo, best_hi = np.full((n, 2), np.nan), np.full((n, 2), np.nan)
    decided = np.asarray(where, dtype=bool).copy()
    # best_area: the best so far in the single path's solving order, which its
    # skipping compares with
    for sides in [FIRST] + [p for p in PATTERNS if p != FIRST]:
        met = [by_quadrant[q] for q in quadrants_met(sides)]
        bound = np.sum([p.polygon.area for p in met], axis=0)
        possible = ~np.any([p.empty for p in met], axis=0)
        skipped = (best_area > 0) & (bound < best_area * (1 - SKIP_MARGIN))
        who = np.flatnonzero(possible & ~skipped & decided)
        if not len(who):
            continue
        lo, hi, solved, known = _solve_pattern(start[who], sides, met, who)
        decided[who[~known]] = False
        area = np.where(solved, np.prod(hi - lo, axis=1), 0.0)
        # the first of the largest in the patterns' order, as the single path keeps
        better = solved & (area > 0) & (area > best_area[who])
        rows = who[better]
        best_area[rows], best_lo[rows], best_hi[rows] = area[better], lo[better], hi[better]
    has_box = decided & (best_area > 0)
    lo, hi, verified = _verified(start, by_quadrant, best_lo, best_hi, has_box)
    decided &= verified | ~has_box
    unverified = np.where(has_box & ~verified, best_area, np.nan)
    lo[~(has_box & decided)] = hi[~(has_box & decided)] = np.nan
    return Boxes(lo, hi, decided, unverified)


def _solve_pattern(start: np.ndarray, sides: tuple[str, str], met: Sequence[QuadrantPiece],
                   who: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pattern's optimum for the designs ``who``: (lower, upper, solved, known),
    known False where it is neither solved nor shown infeasible (by a row without a
    box term)."""
    G, h, infeasible, near = _pattern_rows(start, sides, met, who)
    origin, scale, lower, upper = _starting_box(start, sides, met, who)
    solve = largest_log_area(G, h, origin, scale, lower, upper)
    solved = solve.optimal & ~infeasible & ~near
    known = (solved | infeasible) & ~near
    return solve.lower, solve.upper, solved, known


def _pattern_rows(start: np.ndarray, sides: tuple[str, str], met: Sequence[QuadrantPiece],
                  who: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """G x ≤ h over x = (l₁, l₂, u₁, u₂) (:func:`certify.queries.box.box_pattern_direct`):
    the pattern's side rows, then per quadrant met its polygon's edges on the box's
    part there (hi_j, lo_j the start where the box is cut at it).  Also which
    designs a row without a box term shows infeasible, and which it leaves within
    rounding of 0."""
    k = len(who)
    side_G, side_h = [], []

    def side(var: int, sign: float, bound: np.ndarray) -> None:
        row = np.zeros((k, 4))
        row[:, var] = sign
        side_G.append(row)
        side_h.append(sign * bound)

    for j, where in enumerate(sides):
        if where == "below":
            side(U[j], 1.0, start[:, j])
        elif where == "above":
            side(L[j], -1.0, start[:, j])
        else:
            side(L[j], 1.0, start[:, j])
            side(U[j], -1.0, start[:, j])
    blocks_G, blocks_h = [np.stack(side_G, axis=1)], [np.stack(side_h, axis=1)]
    infeasible = np.zeros(k, dtype=bool)
    near = np.zeros(k, dtype=bool)
    tol = CONSTANT_TOL * (1.0 + np.abs(start).max(axis=1))
    for piece in met:
        poly = piece.polygon
        normal, offset = poly.normal[who], poly.offset[who].copy()
        valid = poly.valid[who]
        Ap, Am = np.maximum(normal, 0.0), np.maximum(-normal, 0.0)
        G = np.zeros((*offset.shape, 4))
        for j in range(2):
            cut_hi = sides[j] == "across" and piece.quadrant[j] < 0
            cut_lo = sides[j] == "across" and piece.quadrant[j] > 0
            if cut_hi:
                offset -= Ap[..., j] * start[:, j, None]
            else:
                G[..., U[j]] += Ap[..., j]
            if cut_lo:
                offset += Am[..., j] * start[:, j, None]
            else:
                G[..., L[j]] -= Am[..., j]
        constant = valid & np.all(G == 0.0, axis=2)
        infeasible |= np.any(constant & (offset < -tol[:, None]), axis=1)
        near |= np.any(constant & (offset < 0.0) & (offset >= -tol[:, None]), axis=1)
        # padding and rows without a box term constrain nothing: 0 ≤ 1
        idle = ~valid | constant
        G[idle] = 0.0
        offset[idle] = 1.0
        blocks_G.append(G)
        blocks_h.append(offset)
    return (np.concatenate(blocks_G, axis=1), np.concatenate(blocks_h, axis=1),
            infeasible, near)


def _starting_box(start: np.ndarray, sides: tuple[str, str], met: Sequence[QuadrantPiece],
                  who: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The coordinates each problem is solved in (centred on the start, scaled by how
    far the pieces met reach from it per axis) and a box inside the pattern's sides
    to start from."""
    reach = np.zeros((len(who), 2))
    for piece in met:
        poly = piece.polygon
        away = np.abs(poly.vertices[who] - start[:, None, :])
        reach = np.maximum(reach, np.where(poly.valid[who][..., None], away, 0.0).max(axis=1))
    scale = np.where(reach > 0, reach, 1.0)
    lower, upper = starting_box(start, scale, sides)
    return start, scale, lower, upper


def _part_excess(start: np.ndarray, piece: QuadrantPiece, lo: np.ndarray, hi: np.ndarray,
                 who: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each row's largest excess (k, R) over the corners of the part of the box
    [lo, hi] (k, 2) in ``piece``'s quadrant, for the designs ``who``, and where that
    part has positive area (:func:`certify.sets.split.split_by_orthant`)."""
    s = start[who]
    sign = np.asarray(piece.quadrant)
    part_lo = np.where(sign > 0, np.maximum(lo, s), lo)
    part_hi = np.where(sign > 0, hi, np.minimum(hi, s))
    A, b = piece.A[who], piece.b[who]
    excess = np.full(b.shape, -np.inf)
    for corner in itertools.product((part_lo, part_hi), repeat=2):
        x, y = corner[0][:, 0], corner[1][:, 1]
        excess = np.maximum(excess, A[..., 0] * x[:, None] + A[..., 1] * y[:, None] - b)
    return excess, np.all(part_hi > part_lo, axis=1)


def _violation(start: np.ndarray, by_quadrant: dict[Orthant, QuadrantPiece],
               lo: np.ndarray, hi: np.ndarray, who: np.ndarray) -> np.ndarray:
    """The largest excess of a condition over the boxes [lo, hi] (k, 2) of the
    designs ``who``: each box split at the start into its parts of positive area,
    each part's corners against its quadrant's conditions
    (:meth:`certify.sets.base.LinearPiece.violation`)."""
    worst = np.full(len(who), -np.inf)
    for q in orthants(2):
        piece = by_quadrant[q]
        excess, there = _part_excess(start, piece, lo, hi, who)
        excess = np.where(piece.vacuous[who], np.inf, excess.max(axis=1, initial=-np.inf))
        worst = np.where(there, np.maximum(worst, excess), worst)
    return worst


#: A row more than this (m) inside a box stays so however the box is shrunk about
#: its centre (each row's largest value over a part's corners only falls).
NEAR_ROW = 1e-6


def _near_rows(start: np.ndarray, by_quadrant: dict[Orthant, QuadrantPiece],
               lo: np.ndarray, hi: np.ndarray, who: np.ndarray) -> dict[Orthant, QuadrantPiece]:
    """Each quadrant's conditions of the designs ``who`` (indexed as ``who``) with only
    the rows within :data:`NEAR_ROW` of the box [lo, hi]'s part there, the others
    replaced by rows that bind nothing."""
    out = {}
    for q in orthants(2):
        piece = by_quadrant[q]
        A, b = piece.A[who], piece.b[who]
        excess, _ = _part_excess(start, piece, lo[who], hi[who], who)
        keep = ~(excess <= -NEAR_ROW)           # NaN kept
        width = int(keep.sum(axis=1).max(initial=0))
        order = np.argsort(~keep, axis=1, kind="stable")[:, :width]
        kept = np.take_along_axis(keep, order, axis=1)
        out[q] = QuadrantPiece(
            q, piece.polygon,
            np.where(kept[..., None], np.take_along_axis(A, order[..., None], axis=1), 0.0),
            np.where(kept, np.take_along_axis(b, order, axis=1), 1.0), piece.vacuous[who])
    return out


def _verified(start: np.ndarray, by_quadrant: dict[Orthant, QuadrantPiece],
              lo: np.ndarray, hi: np.ndarray, where: np.ndarray,
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The boxes shrunk about their centres by the smallest of
    :data:`certify.queries.solver.STEPS` that leaves each at least
    :data:`VERIFY_MARGIN` inside its conditions, found by the bisection of
    :func:`certify.queries.solver.smallest_step`; and where one of at most
    :data:`LARGEST_STEP` does.

    The margin: these rows are the stacked ones (:mod:`certify.batch.stacked`), the
    binding corners' only, the single path's up to rounding, so a box exactly on
    one of them here may sit outside the single path's (by 4e-17 m and 3e-13 m in
    two designs a review found), whose exact test must certify it too.
    Shrunk by more than :data:`LARGEST_STEP`, its area could differ from the single
    path's by more than the 1e-9 the two are held to: such a design is the single
    path's."""
    centre = 0.5 * (lo + hi)
    who = np.flatnonzero(where)
    # only the rows near the box can stop a shrunk box being inside (indices into who)
    near = _near_rows(start, by_quadrant, lo, hi, who)
    s_w, c_w, lo_w, hi_w = start[who], centre[who], lo[who], hi[who]

    def inside(step: np.ndarray, rows: np.ndarray) -> np.ndarray:
        t = np.asarray(STEPS)[step][:, None]
        c = c_w[rows]
        a, b = c + (lo_w[rows] - c) * (1 - t), c + (hi_w[rows] - c) * (1 - t)
        margin = VERIFY_MARGIN * (1.0 + np.abs(s_w[rows]).max(axis=1))
        return np.all(b > a, axis=1) & (_violation(s_w, near, a, b, rows)
                                        <= CERTIFY_TOL - margin)

    last = len(STEPS) - 1
    step = np.full(len(who), -1)
    at_zero = inside(np.zeros(len(who), dtype=int), np.arange(len(who)))
    step[at_zero] = 0
    rest = np.flatnonzero(~at_zero)
    low = np.zeros(len(rest), dtype=int)
    high = np.full(len(rest), last - 1)     # STEPS[last − 1] = 1/2
    half = inside(high, rest)
    while True:
        going = half & (high - low > 1)
        if not going.any():
            break
        mid = (low + high) // 2
        ok = inside(mid[going], rest[going])
        g = np.flatnonzero(going)
        high[g[ok]] = mid[going][ok]
        low[g[~ok]] = mid[going][~ok]
    step[rest[half]] = high[half]
    good = (step >= 0) & (np.asarray(STEPS)[step] <= LARGEST_STEP)
    t = np.zeros(len(who))
    t[good] = np.asarray(STEPS)[step[good]]
    c = centre[who]
    out_lo, out_hi = lo.copy(), hi.copy()
    out_lo[who] = c + (lo[who] - c) * (1 - t[:, None])
    out_hi[who] = c + (hi[who] - c) * (1 - t[:, None])
    ok = np.zeros(len(lo), dtype=bool)
    ok[who] = good
    return out_lo, out_hi, ok
