"""The largest axis-aligned box of certified set-points.

x-y: a box B lies in the union iff B ∩ Q_σ ⊆ P_σ for each quadrant it meets.
Fixing, per axis, whether B lies below, above or across the start makes every
such condition linear in the box's corners (A⁺ hi − A⁻ lo ≤ b per part) and
the log-area concave: nine convex problems

.. math::  \\max \\textstyle\\sum_j \\log(u_j − l_j)

whose best optimum is the exact answer; a pattern whose quadrants hold less area
than a box already found is not solved (:func:`pattern_bound`), the box across
the start, solved first, being most often the largest.  Each is stated for Clarabel directly
(:func:`box_pattern_direct`, exponential cones t_j ≤ log(u_j − l_j));
:func:`box_pattern` states it for cvxpy, the reference the tests compare with.

x-y-z: within one orthant the conditions are multilinear in the set-point, so
a box [x] × [y] × [z_a, z_b] on one side of the start depth is certified
exactly when its x-y face lies in the slices at z_a and at z_b; a box across
the start depth splits there.  The largest box is searched over a grid of
depth pairs, the inner problem solved exactly as above.

One-axis: the longest certified interval.

Every box reported is verified by the set's exact containment test
(:meth:`certify.sets.CertifiedSet.violation`), shrunk about its centre by the
smallest step that makes it so if the solver's optimum sat a hair outside
(:func:`certify.queries.solver.smallest_step`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import singledispatch
from typing import Any, ClassVar

import numpy as np

from certify.bounds import Orthant
from certify.polytope import Polytope
from certify.problem import Problem
from certify.queries import logarea, solver
from certify.queries.answer import Answer, as_list, as_set, no_interior
from certify.queries.chebyshev import longest_interval
from certify.queries.logarea import WIDTHS, starting_box
from certify.queries.solver import SOLVED_DIRECTLY
from certify.sets import CertifiedSet, IntervalSet, PlanarSet, VolumeSet
from certify.shapes import Box
from certify.tolerance import CERTIFY_TOL, CHECK_TOL
from certify.vocabulary import Status, SwitchingKind

#: Per axis, where the box sits relative to the start: below, above, or across it.
SIDES = ("below", "above", "across")
#: Depths on the grid searched for the largest x-y-z box.
BOX_DEPTHS = 7
#: Offsets, relative to the depth range, of the depths added about the set's
#: witness, so that a set certified only in a thin band of depths has a box.
WITNESS_OFFSETS = (-0.02, -0.005, 0.0, 0.005, 0.02)


@dataclass(frozen=True, kw_only=True, eq=False)
class BoxAnswer(Answer):
    """The largest axis-aligned box (interval) inside the certified set."""

    kind: ClassVar[str] = "box"
    lower: np.ndarray | None
    upper: np.ndarray | None

    @property
    def area(self) -> float | None:
        """Its length, area or volume."""
        if self.lower is None or self.upper is None:
            return None
        return float(np.prod(self.upper - self.lower))

    def as_task(self) -> Box | None:
        if self.lower is None or self.upper is None:
            return None
        return Box(tuple(zip(self.lower.tolist(), self.upper.tolist(), strict=True)))

    def payload(self) -> dict[str, Any]:
        return {"lower": as_list(self.lower), "upper": as_list(self.upper), "area": self.area}

    def check(self) -> bool:
        box = self.as_task()
        if box is None:
            return self.status is not Status.CERTIFIED and (
                self.status is Status.INCONCLUSIVE or no_interior(self.region))
        if np.any(self.upper < self.lower):  # type: ignore[operator]
            return False
        # Point membership on a grid of the box, independent of the face test.
        return bool(np.all(self.region.contains_points(box.sample_points(7), CHECK_TOL)))

    def summary(self) -> str:
        if self.lower is None or self.upper is None:
            return f"box: {self.status.value}"
        sides = " x ".join(f"[{lo:.6g}, {hi:.6g}]"
                           for lo, hi in zip(self.lower, self.upper, strict=True))
        word, measure, unit = {1: ("interval", "length", "m"), 2: ("box", "area", "m^2"),
                               3: ("box", "volume", "m^3")}[len(self.lower)]
        return f"largest {word} {sides}, {measure} {self.area:.6g} {unit}"


def quadrants_met(sides: tuple[str, ...]) -> list[Orthant]:
    """The quadrants a box with the side pattern ``sides`` can meet: per axis the
    lower side (below), the upper (above), or both (across)."""
    signs = [(-1,) if side == "below" else (1,) if side == "above" else (-1, 1)
             for side in sides]
    return list(itertools.product(*signs))


def box_pattern_direct(polytopes: dict[Orthant, Polytope], start: np.ndarray,
                       sides: tuple[str, str],
                       ) -> tuple[str, np.ndarray | None, np.ndarray | None]:
    """:func:`box_pattern`, stated for Clarabel without a modelling layer.

    x = (l₁, l₂, u₁, u₂, t₁, t₂); minimise −t₁ − t₂ subject to the side pattern's
    bounds on l and u, A⁺ hi − A⁻ lo ≤ b for each quadrant the box meets (hi_j,
    lo_j the start where the box is cut there, else u_j, l_j), and
    (t_j, 1, u_j − l_j) ∈ K_exp, i.e. t_j ≤ log(u_j − l_j).
    """
    L, U = (0, 1), (2, 3)
    rows: list[np.ndarray] = []
    rhs: list[float] = []

    def leq(coef: dict[int, float], bound: float) -> None:
        row = np.zeros(6)
        for k, v in coef.items():
            row[k] += v
        rows.append(row)
        rhs.append(bound)

    for j, side in enumerate(sides):
        if side == "below":
            leq({U[j]: 1.0}, start[j])
        elif side == "above":
            leq({L[j]: -1.0}, -start[j])
        else:
            leq({L[j]: 1.0}, start[j])
            leq({U[j]: -1.0}, -start[j])
    for quadrant in quadrants_met(sides):
        poly = polytopes[quadrant]
        if poly.is_empty:
            return "infeasible", None, None
        Ap, Am = np.maximum(poly.A, 0), np.maximum(-poly.A, 0)
        G = np.zeros((len(poly.b), 6))
        h = poly.b.copy()
        for j in range(2):
            cut_hi = sides[j] == "across" and quadrant[j] < 0
            cut_lo = sides[j] == "across" and quadrant[j] > 0
            if cut_hi:
                h -= Ap[:, j] * start[j]
            else:
                G[:, U[j]] += Ap[:, j]
            if cut_lo:
                h += Am[:, j] * start[j]
            else:
                G[:, L[j]] -= Am[:, j]
        rows.extend(G)
        rhs.extend(h)
    cone = np.zeros((6, 6))
    cone_rhs = np.zeros(6)
    for j in range(2):
        cone[3 * j, 4 + j] = -1.0                       # s = t_j
        cone_rhs[3 * j + 1] = 1.0                       # s = 1
        cone[3 * j + 2, U[j]], cone[3 * j + 2, L[j]] = -1.0, 1.0   # s = u_j − l_j
    # solved about the start (x = (start, start) + x'): a start far from the origin
    # would otherwise cost the solver's absolute tolerances their meaning
    G4 = np.array(rows)[:, :4]
    origin = np.concatenate([start, start])
    about = np.array(rhs) - G4 @ origin
    raw, x = solver.solve_conic(np.array([0, 0, 0, 0, -1.0, -1.0]),
                                np.vstack([np.array(rows), cone]),
                                np.concatenate([about, cone_rhs]), exp_cones=2,
                                inaccurate=True)
    exact = False
    if x is not None:
        x, exact = polished(G4, about, x[:4])
    if raw == "infeasible":
        return raw, None, None
    if raw != "optimal" and not exact:
        # Clarabel did not end clean and its point is not proved optimal: the
        # interior-point method of certify.queries.logarea, whose optimum counts
        # only where polishing proves it one too
        x, exact = _log_area_optimum(polytopes, start, sides, G4, about)
        if not exact:
            return raw, None, None
    raw = "optimal"
    assert x is not None
    x = origin + x
    return raw, x[0:2], x[2:4]


def _log_area_optimum(polytopes: dict[Orthant, Polytope], start: np.ndarray,
                      sides: tuple[str, str], G: np.ndarray,
                      h: np.ndarray) -> tuple[np.ndarray | None, bool]:
    """The pattern's optimum about the start by :func:`certify.queries.logarea.largest_log_area`,
    in coordinates scaled by how far the quadrants met reach from the start, and
    whether polishing proves it (x − (start, start), proved)."""
    reach = np.zeros(2)
    for quadrant in quadrants_met(sides):
        vertices = polytopes[quadrant].vertices
        if len(vertices):
            reach = np.maximum(reach, np.abs(vertices - start).max(axis=0))
    scale = np.where(reach > 0, reach, 1.0)
    lower, upper = starting_box(np.zeros(2), scale, sides)
    found = logarea.largest_log_area(G[None], h[None], np.zeros((1, 2)), scale[None],
                                     lower[None], upper[None])
    if not found.optimal[0]:
        return None, False
    return polished(G, h, np.concatenate([found.lower[0], found.upper[0]]))


#: Rows within this (relative to the box's size) of binding at the solver's optimum
#: are the binding rows :func:`polished` holds.
BINDING_TOL = 1e-6


def polished(G: np.ndarray, h: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, bool]:
    """The solver's optimum x = (l, u) of max Σ_j log(u_j − l_j) s.t. G x ≤ h, made
    exact to rounding where the rows binding there say where the optimum is.

    An interior-point optimum is as accurate as the solver's tolerance (the box's
    corners sit up to about 1e-10 m outside the rows, so that verifying it costs
    up to a few 1e-9 of a small box's area).  Holding the rows B that bind at x
    (within :data:`BINDING_TOL`) as equalities, Newton's method on

    .. math::  −Eᵀ (1/w) + G_Bᵀ z = 0,\\quad G_B x = h_B,\\qquad w = E x = u − l,

    (B the independent ones, tightest first: :func:`_independent`) finds the
    optimum those rows make.  A
    row whose multiplier comes out negative is released, a row the point breaks is
    added, and Newton's method run again, a few times.  The point is kept when it is
    a Karush–Kuhn–Tucker point of the whole problem: every row holds (to
    rounding), every multiplier is ≥ 0, which proves it the optimum (the problem
    is convex); returns (that point, True), else (``x`` as it came, False).
    """
    w = WIDTHS @ x
    if not np.all(w > 0) or not np.all(np.isfinite(x)):
        return x, False
    binding = h - G @ x <= BINDING_TOL * float(np.max(w))
    point = x
    for _ in range(POLISH_ROUNDS):
        held = _independent(G, h - G @ point, binding)
        y, z = _newton_on_rows(G[held], h[held], x)
        if y is None or z is None:
            return x, False
        # each row broken beyond the rounding of its own terms
        excess = (G @ y - h) / (1.0 + np.abs(h) + np.abs(G) @ np.abs(y))
        negative = z < -1e-9 * max(1.0, float(np.max(np.abs(z), initial=0.0)))
        if negative.any():
            binding[held[np.argmin(z)]] = False
        elif np.any(excess > 1e-13):
            binding[np.argmax(excess)] = True
            point = y
        else:
            return y, True
    return x, False


def _independent(G: np.ndarray, slack: np.ndarray, binding: np.ndarray) -> np.ndarray:
    """The indices of the ``binding`` rows to hold: the tightest first, each only when
    independent of those held before (at most four).  A row repeated, or repeated
    a hair looser, would make the equalities inconsistent."""
    held: list[int] = []
    for r in np.flatnonzero(binding)[np.argsort(slack[binding], kind="stable")]:
        if np.linalg.matrix_rank(G[[*held, int(r)]], tol=1e-9) > len(held):
            held.append(int(r))
        if len(held) == 4:
            break
    return np.array(held, dtype=int)


#: Times :func:`polished` may change the rows it holds before giving up.
POLISH_ROUNDS = 4


def _newton_on_rows(GB: np.ndarray, hB: np.ndarray, x: np.ndarray,
                    ) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The optimum of max Σ log w s.t. G_B x = h_B, and its multipliers, by Newton's
    method from x; (None, None) when it does not converge."""
    k = len(hB)
    w = WIDTHS @ x
    # in units of the box's widths, where the objective's curvature is about 1: a
    # small box's 1/w² would otherwise swamp the rows in the least-squares steps
    unit = np.concatenate([w, w])
    G_unit = GB * unit
    y = x.copy()
    z = np.linalg.lstsq(GB.T, WIDTHS.T @ (1.0 / w), rcond=None)[0] if k else np.zeros(0)
    for _ in range(12):
        w = WIDTHS @ y
        if not np.all(w > 0) or not np.all(np.isfinite(y)):
            return None, None
        stationarity = -WIDTHS.T @ (1.0 / w) + GB.T @ z
        feasibility = GB @ y - hB
        if (np.max(np.abs(stationarity * unit)) <= 1e-13
                and np.max(np.abs(feasibility), initial=0.0)
                <= 1e-15 * (1.0 + float(np.max(np.abs(hB), initial=0.0)))):
            return y, z
        kkt = np.zeros((4 + k, 4 + k))
        kkt[:4, :4] = WIDTHS.T @ np.diag((unit[:2] / w) ** 2) @ WIDTHS
        kkt[:4, 4:], kkt[4:, :4] = G_unit.T, G_unit
        step = np.linalg.lstsq(kkt, -np.concatenate([stationarity * unit, feasibility]),
                               rcond=None)[0]
        y, z = y + unit * step[:4], z + step[4:]
    return None, None


def box_pattern(polytopes: dict[Orthant, Polytope], start: np.ndarray,
                sides: tuple[str, str]) -> tuple[str, np.ndarray | None, np.ndarray | None]:
    """Largest box with the given side pattern: max Σ log(u − l) s.t. every part of
    the box in quadrant σ lies in the polytope of σ, written A⁺ hi − A⁻ lo ≤ b
    (stated for cvxpy: the reference :func:`box_pattern_direct` is tested against)."""
    import cvxpy as cp

    lower, upper = cp.Variable(2), cp.Variable(2)
    cons: list[Any] = []
    for j, side in enumerate(sides):
        if side == "below":
            cons.append(upper[j] <= start[j])
        elif side == "above":
            cons.append(lower[j] >= start[j])
        else:
            cons += [lower[j] <= start[j], upper[j] >= start[j]]
    for quadrant in quadrants_met(sides):
        poly = polytopes[quadrant]
        if poly.is_empty:
            return "infeasible", None, None
        lo = [start[j] if sides[j] == "across" and quadrant[j] > 0 else lower[j]
              for j in range(2)]
        hi = [start[j] if sides[j] == "across" and quadrant[j] < 0 else upper[j]
              for j in range(2)]
        Ap, Am = np.maximum(poly.A, 0), np.maximum(-poly.A, 0)
        cons.append(Ap @ cp.hstack(hi) - Am @ cp.hstack(lo) <= poly.b)
    prob = cp.Problem(cp.Maximize(cp.sum(cp.log(upper - lower))), cons)
    raw = solver.solve(prob)
    if raw != "optimal" or lower.value is None or upper.value is None \
            or not np.all(np.isfinite(np.concatenate([lower.value, upper.value]))):
        return ("optimal_non_finite" if raw == "optimal" else raw), None, None
    return raw, np.asarray(lower.value, float), np.asarray(upper.value, float)


#: The raw status of a side pattern not solved: the quadrants it may use hold less
#: area than a box already found.
SKIPPED = "skipped (bound)"


def pattern_bound(polytopes: dict[Orthant, Polytope], sides: tuple[str, ...]) -> float:
    """An upper bound on the area of a box with the side pattern ``sides``: the
    area of the quadrants' polytopes it can meet (it lies in their union); infinite
    when one of them is unbounded."""
    parts = [polytopes[q] for q in quadrants_met(sides)]
    # an unbounded part bounds nothing
    return float(sum(p.area if p.is_bounded else np.inf for p in parts))


def largest_planar_box(polytopes: dict[Orthant, Polytope], start: np.ndarray,
                       ) -> tuple[list[str], tuple[float, np.ndarray, np.ndarray] | None]:
    """The nine side patterns; (raw statuses, (area, lower, upper) of the best).

    The pattern across both axes is solved first; a pattern whose
    :func:`pattern_bound` is below the best area found (by a relative 1e-9, more
    than the solver's tolerance) cannot hold a larger box and is not solved
    (its status :data:`SKIPPED`).  Among the solved, the first of the largest in
    the patterns' order is kept, as when every pattern is solved.
    """
    patterns = list(itertools.product(SIDES, repeat=2))
    found: dict[tuple[str, ...], tuple[str, float | None, Any, Any]] = {}
    best_area = 0.0
    for sides in [("across", "across")] + [p for p in patterns if p != ("across", "across")]:
        if best_area > 0 and pattern_bound(polytopes, sides) < best_area * (1 - 1e-9):
            found[sides] = (SKIPPED, None, None, None)
            continue
        raw, lo, hi = box_pattern_direct(polytopes, start, sides)
        area = float(np.prod(hi - lo)) if lo is not None and hi is not None else None
        found[sides] = (raw, area, lo, hi)
        if area is not None and area > best_area:
            best_area = area
    best, raws = None, []
    for sides in patterns:
        raw, area, lo, hi = found[sides]
        raws.append(raw)
        if area is not None and area > 0 and (best is None or area > best[0]):
            best = (area, lo, hi)
    return raws, best


def verified(region: CertifiedSet, lower: np.ndarray,
             upper: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Interior-point optima may sit a hair outside; pull the box in until exact
    containment holds, so the reported box is certified, not merely optimal."""
    centre = 0.5 * (lower + upper)

    def shrunk(t: float) -> tuple[np.ndarray, np.ndarray]:
        return centre + (lower - centre) * (1 - t), centre + (upper - centre) * (1 - t)

    def inside(t: float) -> bool:
        lo, hi = shrunk(t)
        return bool(np.all(hi > lo)) and box_violation(region, lo, hi) <= CERTIFY_TOL

    t = solver.smallest_step(inside)
    return (None, None) if t is None or t >= 1 else shrunk(t)


def box_violation(region: CertifiedSet, lower: np.ndarray, upper: np.ndarray) -> float:
    """The set's exact containment test of the box [lower, upper]
    (:meth:`~certify.sets.CertifiedSet.violation`); for an x-y-z box that holds the
    start depth z₀ under non-ideal switching, also of its x-y face by the slice at
    z₀ (:meth:`~certify.sets.VolumeSet.slice`), which is what certifies a set-point
    at exactly that depth (:meth:`~certify.sets.VolumeSet.contains_points`) and,
    there, less than the octants' faces do."""
    worst = region.violation(Box(tuple(zip(lower.tolist(), upper.tolist(), strict=True))))
    if isinstance(region, VolumeSet) and _holds_start_depth(region, lower[2], upper[2]):
        face = Box(tuple(zip(lower[:2].tolist(), upper[:2].tolist(), strict=True)))
        worst = max(worst, region.slice(region.problem.motion.start[2]).violation(face))
    return worst


def _holds_start_depth(region: VolumeSet, za: float, zb: float) -> bool:
    """A box from depth ``za`` to ``zb`` holds the start depth, where the set is the
    slice's rather than the octants' (they differ only under non-ideal switching)."""
    z0 = region.problem.motion.start[2]
    return region.problem.switching.kind is not SwitchingKind.IDEAL and za <= z0 <= zb


def _answer(region: CertifiedSet, how: str, raws: list[str],
            best: tuple[float, np.ndarray, np.ndarray] | None) -> BoxAnswer:
    failed = [r for r in raws if r not in ("optimal", "infeasible", SKIPPED)]
    skipped = raws.count(SKIPPED)
    raw_text = (f"{len(raws) - skipped} solves, {len(failed)} not clean, {skipped} patterns "
                "not solved (bound)" if len(raws) > 9 else ", ".join(raws))
    if failed or best is None:
        return BoxAnswer(status=Status.INCONCLUSIVE if failed or not no_interior(region)
                         else Status.EMPTY, region=region, lower=None, upper=None, how=how,
                         solver=SOLVED_DIRECTLY, solver_status=raw_text)
    lo, hi = verified(region, best[1], best[2])
    if lo is None:
        return BoxAnswer(status=Status.INCONCLUSIVE, region=region, lower=None, upper=None,
                         how=how + "; the solver's box failed verification",
                         solver=SOLVED_DIRECTLY, solver_status=raw_text)
    return BoxAnswer(status=Status.CERTIFIED, region=region, lower=lo, upper=hi, how=how,
                     solver=SOLVED_DIRECTLY, solver_status=raw_text)


@singledispatch
def largest_box(region: CertifiedSet) -> BoxAnswer:
    """The largest axis-aligned box of certified set-points (length, area, volume)."""
    raise TypeError(f"no largest box for {type(region).__name__}")


@largest_box.register
def _(region: Problem) -> Answer:
    return largest_box(as_set(region))


@largest_box.register
def _(region: PlanarSet) -> BoxAnswer:
    if no_interior(region):
        status = region.status if region.status is not Status.CERTIFIED else Status.EMPTY
        return BoxAnswer(status=status, region=region, lower=None, upper=None,
                         how="no interior: no box")

    polytopes = {p.orthant: p.polytope for p in region.pieces}
    raws, best = largest_planar_box(polytopes, region.start)
    return _answer(region, "a log-area maximisation per placement of the box about the start "
                           "(nine; one whose quadrants hold less area than a box found is "
                           "not solved): exact", raws, best)


@largest_box.register
def _(region: IntervalSet) -> BoxAnswer:
    how = "longest certified interval (exact)"
    span = longest_interval(region)
    if region.status is not Status.CERTIFIED or span is None:
        status = region.status if region.status is not Status.CERTIFIED else Status.EMPTY
        return BoxAnswer(status=status, region=region, lower=None, upper=None, how=how)
    return BoxAnswer(status=Status.CERTIFIED, region=region, lower=np.array([span[0]]),
                     upper=np.array([span[1]]), how=how)


def face_depths(z0: float, za: float, zb: float) -> list[float]:
    """The depths of a box [za, zb]'s faces, and the start depth where it lies between."""
    return sorted({za, zb} | ({z0} if za < z0 < zb else set()))


def _best_over_depths(region: VolumeSet, depths: np.ndarray,
                      ) -> tuple[list[str], tuple[float, np.ndarray, np.ndarray] | None]:
    """The largest box over every pair of ``depths``: (raw statuses, (volume, lo, hi))."""
    start = region.start[:2]
    best, raws = None, []
    for za, zb in itertools.combinations(depths, 2):
        pattern_raws, found = largest_planar_box(slice_intersection(region, float(za),
                                                                    float(zb)), start)
        raws += pattern_raws
        if found is not None:
            volume = found[0] * float(zb - za)
            if volume > 0 and (best is None or volume > best[0]):
                best = (volume, np.append(found[1], za), np.append(found[2], zb))
    return raws, best


def slice_intersection(region: VolumeSet, za: float, zb: float) -> dict[Orthant, Polytope]:
    """Per x-y quadrant, the set-points certified at every face depth of [za, zb], each
    by the vertical octant of the part of the box it bounds, and, where the box
    holds the start depth under non-ideal switching, by the slice there
    (:func:`box_violation`)."""
    z0 = region.problem.motion.start[2]
    slices = []
    for top, bottom in itertools.pairwise(face_depths(z0, za, zb)):
        # Between consecutive faces the box lies in one vertical octant, where its
        # conditions are multilinear: both faces must lie in that octant's faces.
        sigma_z = 1 if top >= z0 else -1
        slices += [region.face(top, sigma_z), region.face(bottom, sigma_z)]
    if _holds_start_depth(region, za, zb):
        slices.append(region.slice(z0))
    out = {}
    for q in slices[0].orthants:
        A = np.vstack([s.piece(q).polytope.A for s in slices])
        b = np.concatenate([s.piece(q).polytope.b for s in slices])
        out[q] = Polytope.from_rows(A, b)
    return out


@largest_box.register
def _(region: VolumeSet) -> BoxAnswer:
    lo, hi = region.depth_range
    if not hi > lo:
        return BoxAnswer(status=Status.EMPTY, region=region, lower=None, upper=None,
                         how="the depth range has no length: no box of positive volume")
    if region.status is Status.EMPTY:
        return BoxAnswer(status=Status.EMPTY, region=region, lower=None, upper=None,
                         how="no certified set-point: no box")
    grid = (np.linspace(lo, hi, BOX_DEPTHS) if np.isfinite(hi)
            else region.default_depths(BOX_DEPTHS))
    how = (f"largest x-y box (nine convex problems) in the slices at the faces of each "
           f"pair of {len(grid)} depths from {grid[0]:.4g} to {grid[-1]:.4g} m, "
           "best volume kept: exact for those depths, a certified box in any case")
    raws, best = _best_over_depths(region, grid)
    if best is None and region.witness is not None:
        # Certified only in a band between grid depths: search about the witness.
        span = float(grid[-1] - grid[0])
        near = np.unique(np.clip([float(region.witness[2]) + d * span
                                  for d in WITNESS_OFFSETS], lo, hi))
        more, best = _best_over_depths(region, near)
        raws += more
        how += (f"; none there, so {len(near)} depths about the certified set-point "
                f"at depth {region.witness[2]:.4g} m")
    return _answer(region, how, raws, best)
