"""Questions about the certified region's shape: its pieces and area, its
Chebyshev centre, its largest axis-aligned box, the certified set-point
nearest to a requested one.  Modelled with cvxpy, solved with Clarabel.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any, ClassVar

import cvxpy as cp
import numpy as np
import shapely

from certify.errors import CertifyError
from certify.line import LineRegion
from certify.polytope import FEASIBILITY_TOL, Polytope
from certify.problem import Problem
from certify.queries._answer import SOLVER, Answer, as_list, solve, status_of
from certify.region import CertifiedRegion, Piece
from certify.shapes import Box
from certify.status import Status
from certify.volume import VolumeRegion

SOLVED_WITH = f"{SOLVER} (cvxpy)"


def _as_region(region: Any) -> Any:
    """A region of any motion kind; a Problem is certified with its own method."""
    if isinstance(region, Problem):
        from certify.workspace import certified_set

        return certified_set(region)
    return region


def _not_in_3d(kind: str) -> CertifyError:
    return CertifyError(f"query {kind} is not defined for an x-y-z motion: ask for the "
                        "region's slices, or for box, contains, margin, max-eta, "
                        "max-disturbance")


# --------------------------------------------------------------------------- region

@dataclass(frozen=True, kw_only=True, eq=False)
class RegionAnswer(Answer):
    """The certified region: each piece's H-representation and vertices, the area."""

    kind: ClassVar[str] = "region"

    @property
    def area(self) -> float | None:
        return self.region.area

    def payload(self) -> dict[str, Any]:
        pieces = []
        for piece in self.region.pieces:
            bounded = piece.is_bounded
            pieces.append({
                "quadrant": list(piece.quadrant),
                "A": as_list(piece.polytope.A), "b": as_list(piece.polytope.b),
                "vertices": as_list(piece.vertices) if bounded else None,
                "area": piece.area if bounded else None,
                "empty": piece.is_empty, "bounded": bounded,
            })
        return {"area": self.area, "bounded": self.region.status is not Status.UNBOUNDED,
                "empty": self.region.status is Status.EMPTY, "convex": self.region.is_convex,
                "pieces": pieces}

    def check(self) -> bool:
        # The area from shapely's union must match the sum over pieces.
        if self.area is None or self.area == 0:
            return True
        return abs(self.region.shape.area - self.area) <= 1e-9 * max(self.area, 1.0)

    def summary(self) -> str:
        if self.region.status is not Status.CERTIFIED:
            return f"certified region: {self.region.status.value}"
        n = len(self.region.nonempty_pieces)
        shape = "convex" if self.region.is_convex else "non-convex"
        return (f"certified region ({self.method} method): area {self.area:.6g} m^2, "
                f"{n} non-empty piece(s), union {shape}")


def region_summary(region: CertifiedRegion | Problem) -> RegionAnswer:
    """The certified region, piece by piece (intervals, polygons or depth slices)."""
    region = _as_region(region)
    if isinstance(region, LineRegion):
        from certify.queries.line import line_region_summary

        return line_region_summary(region)  # type: ignore[return-value]
    if isinstance(region, VolumeRegion):
        from certify.queries.volume import volume_region_summary

        return volume_region_summary(region)  # type: ignore[return-value]
    return RegionAnswer(status=region.status, region=region,
                        how="tension conditions per quadrant, redundant rows pruned; "
                            "vertices by intersecting boundary lines")


# --------------------------------------------------------------------------- chebyshev

@dataclass(frozen=True, kw_only=True, eq=False)
class ChebyshevAnswer(Answer):
    """Centre and radius of the largest disc inside the certified region."""

    kind: ClassVar[str] = "chebyshev"
    center: np.ndarray | None
    radius: float | None

    def payload(self) -> dict[str, Any]:
        return {"center": as_list(self.center), "radius": self.radius}

    def check(self) -> bool:
        if self.center is None or self.radius is None:
            return True
        if len(self.center) == 1:
            ends = np.array([self.center[0] - self.radius, self.center[0] + self.radius])
            return bool(np.all(self.region.contains_points(ends)))
        shape = self.region.shape
        point = shapely.Point(*self.center)
        return bool(shape.covers(point)
                    and shape.exterior_distance(point) >= self.radius - 1e-8) \
            if hasattr(shape, "exterior_distance") else bool(
                shape.covers(point) and shape.boundary.distance(point) >= self.radius - 1e-8)

    def summary(self) -> str:
        if self.center is None:
            return f"chebyshev: {self.status.value}"
        c = ", ".join(f"{v:.6g}" for v in self.center)
        return f"Chebyshev centre ({c}), radius {self.radius:.6g} m"


def _chebyshev_lp(poly: Polytope) -> tuple[str, np.ndarray | None, float | None]:
    """max r s.t. a_i·c + r ≤ b_i (unit rows): the classic LP."""
    c = cp.Variable(2)
    r = cp.Variable()
    prob = cp.Problem(cp.Maximize(r), [poly.A @ c + r <= poly.b, r >= 0])
    raw = solve(prob)
    if raw != "optimal" or c.value is None:
        return raw, None, None
    centre = np.asarray(c.value, dtype=float)
    # Report the radius the centre actually has, not the solver's r: sound.
    return raw, centre, float(np.min(poly.slack(centre)))


def chebyshev(region: CertifiedRegion | Problem) -> ChebyshevAnswer:
    """The largest disc inside the certified region.

    Where the union of pieces is convex it is one polytope and the answer is
    exact.  Where it is not, the largest disc inside any single piece is
    returned: a certified disc, and a lower bound on the union's.
    """
    region = _as_region(region)
    if isinstance(region, LineRegion):
        from certify.queries.line import line_chebyshev

        return line_chebyshev(region)
    if isinstance(region, VolumeRegion):
        raise _not_in_3d("chebyshev")
    if region.status is not Status.CERTIFIED or not region.area:
        return ChebyshevAnswer(status=region.status if region.status is not Status.CERTIFIED
                               else Status.EMPTY, region=region, center=None, radius=None,
                               how="no interior: no disc")
    if region.hull is not None:
        candidates = [region.hull]
        how = "Chebyshev LP on the union, which is convex: exact"
    else:
        candidates = [p.polytope for p in region.nonempty_pieces]
        how = ("the union is not convex: Chebyshev LP per piece, best kept "
               "(a certified disc; the union may hold a larger one)")
    raws, best = [], (None, -np.inf)
    for poly in candidates:
        raw, centre, radius = _chebyshev_lp(poly)
        raws.append(raw)
        if centre is not None and radius is not None and radius > best[1]:
            best = (centre, radius)
    raw_text = ", ".join(raws)
    if any(r != "optimal" for r in raws) or best[0] is None or best[1] < 0:
        return ChebyshevAnswer(status=Status.INCONCLUSIVE, region=region, center=None,
                               radius=None, how=how, solver=SOLVED_WITH, solver_status=raw_text)
    return ChebyshevAnswer(status=Status.CERTIFIED, region=region, center=best[0],
                           radius=float(best[1]), how=how, solver=SOLVED_WITH,
                           solver_status=raw_text)


# --------------------------------------------------------------------------- box

@dataclass(frozen=True, kw_only=True, eq=False)
class BoxAnswer(Answer):
    """The largest-area axis-aligned box inside the certified region."""

    kind: ClassVar[str] = "box"
    lower: np.ndarray | None
    upper: np.ndarray | None

    @property
    def area(self) -> float | None:
        if self.lower is None or self.upper is None:
            return None
        return float(np.prod(self.upper - self.lower))

    def payload(self) -> dict[str, Any]:
        return {"lower": as_list(self.lower), "upper": as_list(self.upper), "area": self.area}

    def check(self) -> bool:
        if self.lower is None or self.upper is None:
            return True
        from certify.queries.membership import contains

        box = Box(tuple(zip(self.lower.tolist(), self.upper.tolist(), strict=True)))
        return contains(self.region, box).certified

    def summary(self) -> str:
        if self.lower is None or self.upper is None:
            return f"box: {self.status.value}"
        sides = " x ".join(f"[{lo:.6g}, {hi:.6g}]"
                           for lo, hi in zip(self.lower, self.upper, strict=True))
        word, measure, unit = {1: ("interval", "length", "m"), 2: ("box", "area", "m^2"),
                               3: ("box", "volume", "m^3")}[len(self.lower)]
        return f"largest {word} {sides}, {measure} {self.area:.6g} {unit}"


#: Per axis, where the box sits relative to the start: below, above, or across it.
_SIDES = ("below", "above", "across")


def _box_pattern(pieces: dict[tuple[int, int], Piece], start: np.ndarray,
                 sides: tuple[str, str]) -> tuple[str, np.ndarray | None, np.ndarray | None]:
    """Largest box with the given side pattern: max Σ log(u − l) s.t. every part of
    the box in quadrant σ lies in P_σ, written as A⁺ hi − A⁻ lo ≤ b per part."""
    lower, upper = cp.Variable(2), cp.Variable(2)
    cons: list[cp.Constraint] = []
    signs = []
    for j, side in enumerate(sides):
        if side == "below":
            cons.append(upper[j] <= start[j])
            signs.append((-1,))
        elif side == "above":
            cons.append(lower[j] >= start[j])
            signs.append((1,))
        else:
            cons += [lower[j] <= start[j], upper[j] >= start[j]]
            signs.append((-1, 1))
    for quadrant in itertools.product(*signs):
        piece = pieces[quadrant]
        if piece.is_empty:
            return "infeasible", None, None
        lo = [start[j] if sides[j] == "across" and quadrant[j] > 0 else lower[j]
              for j in range(2)]
        hi = [start[j] if sides[j] == "across" and quadrant[j] < 0 else upper[j]
              for j in range(2)]
        A, b = piece.polytope.A, piece.polytope.b
        Ap, Am = np.maximum(A, 0), np.maximum(-A, 0)
        cons.append(Ap @ cp.hstack(hi) - Am @ cp.hstack(lo) <= b)
    prob = cp.Problem(cp.Maximize(cp.sum(cp.log(upper - lower))), cons)
    raw = solve(prob)
    if raw != "optimal" or lower.value is None:
        return raw, None, None
    return raw, np.asarray(lower.value, float), np.asarray(upper.value, float)


def largest_box(region: CertifiedRegion | Problem) -> BoxAnswer:
    """The largest-area axis-aligned box inside the certified region (exact).

    A box B lies in the union iff B ∩ Q_σ ⊆ P_σ for each quadrant it meets.
    Fixing, per axis, whether B lies below, above or across the start makes
    every such condition linear in the box's corners, and the log-area concave:
    nine convex problems whose best optimum is the exact answer.
    """
    region = _as_region(region)
    if isinstance(region, LineRegion):
        from certify.queries.line import line_box

        return line_box(region)
    if isinstance(region, VolumeRegion):
        from certify.queries.volume import volume_box

        return volume_box(region)
    how = "nine log-area maximisations, one per placement of the box about the start: exact"
    if region.status is not Status.CERTIFIED or not region.area:
        status = region.status if region.status is not Status.CERTIFIED else Status.EMPTY
        return BoxAnswer(status=status, region=region, lower=None, upper=None,
                         how="no interior: no box")
    pieces = {p.quadrant: p for p in region.pieces}
    start = region.problem.motion.start_set_point
    best, raws = None, []
    for sides in itertools.product(_SIDES, repeat=2):
        raw, lo, hi = _box_pattern(pieces, start, sides)
        raws.append(raw)
        if lo is not None and hi is not None:
            area = float(np.prod(hi - lo))
            if best is None or area > best[0]:
                best = (area, lo, hi)
    raw_text = ", ".join(raws)
    failed = [r for r in raws if r not in ("optimal", "infeasible")]
    if failed or best is None:
        return BoxAnswer(status=Status.INCONCLUSIVE, region=region, lower=None, upper=None,
                         how=how, solver=SOLVED_WITH, solver_status=raw_text)
    _, lo, hi = best
    lo, hi = _shrink_until_inside(region, lo, hi)
    if lo is None:
        return BoxAnswer(status=Status.INCONCLUSIVE, region=region, lower=None, upper=None,
                         how=how + "; the solver's box failed verification",
                         solver=SOLVED_WITH, solver_status=raw_text)
    return BoxAnswer(status=Status.CERTIFIED, region=region, lower=lo, upper=hi, how=how,
                     solver=SOLVED_WITH, solver_status=raw_text)


def _shrink_until_inside(region: CertifiedRegion, lo: np.ndarray,
                         hi: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Interior-point optima may sit a hair outside; pull the box in until exact
    containment holds, so the reported box is certified, not merely optimal."""
    from certify.queries.membership import violation

    centre = 0.5 * (lo + hi)
    for shrink in (0.0, 1e-9, 1e-7, 1e-5):
        l2, h2 = centre + (lo - centre) * (1 - shrink), centre + (hi - centre) * (1 - shrink)
        box = Box(tuple(zip(l2.tolist(), h2.tolist(), strict=True)))
        if violation(region.problem, box, region.method.name) <= FEASIBILITY_TOL:
            return l2, h2
    return None, None


# --------------------------------------------------------------------------- project

@dataclass(frozen=True, kw_only=True, eq=False)
class ProjectAnswer(Answer):
    """The certified set-point nearest to ``requested``."""

    kind: ClassVar[str] = "project"
    requested: np.ndarray
    point: np.ndarray | None
    distance: float | None

    def payload(self) -> dict[str, Any]:
        return {"requested": as_list(self.requested), "point": as_list(self.point),
                "distance": self.distance}

    def check(self) -> bool:
        if self.point is None or self.distance is None:
            return True
        if len(self.point) == 1:
            x = float(self.requested[0])
            nearest = min(abs(min(max(x, lo), hi) - x) for lo, hi in self.region.intervals)
            return bool(self.region.contains_points(self.point)[0]
                        and abs(nearest - self.distance) <= 1e-9)
        shape = self.region.shape
        ok_inside = bool(self.region.contains_points(self.point)[0])
        exact = shape.distance(shapely.Point(*self.requested))
        return ok_inside and abs(exact - self.distance) <= 1e-6

    def summary(self) -> str:
        if self.point is None:
            return f"project: {self.status.value}"
        p = ", ".join(f"{v:.6g}" for v in self.point)
        return f"nearest certified set-point ({p}), at distance {self.distance:.6g} m"


def project(region: CertifiedRegion | Problem, point: np.ndarray) -> ProjectAnswer:
    """The certified set-point nearest (Euclidean) to ``point``: one QP per piece."""
    region = _as_region(region)
    if isinstance(region, LineRegion):
        from certify.queries.line import line_project

        return line_project(region, point)
    if isinstance(region, VolumeRegion):
        raise _not_in_3d("project")
    requested = np.asarray(point, dtype=float)
    how = "least-squares projection onto each non-empty piece, nearest kept: exact"
    if region.status is not Status.CERTIFIED:
        return ProjectAnswer(status=region.status, region=region, requested=requested,
                             point=None, distance=None, how=how)
    if region.contains_points(requested)[0]:
        return ProjectAnswer(status=Status.CERTIFIED, region=region, requested=requested,
                             point=requested, distance=0.0,
                             how="the requested set-point is certified")
    raws, best = [], None
    for piece in region.nonempty_pieces:
        p = cp.Variable(2)
        prob = cp.Problem(cp.Minimize(cp.sum_squares(p - requested)),
                          [piece.polytope.A @ p <= piece.polytope.b])
        raw = solve(prob)
        raws.append(raw)
        if raw == "optimal" and p.value is not None:
            candidate = _into(piece.polytope, np.asarray(p.value, float))
            if candidate is not None:
                d = float(np.linalg.norm(candidate - requested))
                if best is None or d < best[0]:
                    best = (d, candidate)
    raw_text = ", ".join(raws)
    status = status_of(raw_text) if len(set(raws)) == 1 else None
    if any(r != "optimal" for r in raws) or best is None:
        return ProjectAnswer(status=status or Status.INCONCLUSIVE, region=region,
                             requested=requested, point=None, distance=None, how=how,
                             solver=SOLVED_WITH, solver_status=raw_text)
    return ProjectAnswer(status=Status.CERTIFIED, region=region, requested=requested,
                         point=best[1], distance=best[0], how=how, solver=SOLVED_WITH,
                         solver_status=raw_text)


def _into(poly: Polytope, point: np.ndarray) -> np.ndarray | None:
    """Nudge a solver's point onto the exact feasible side (toward the vertex mean)."""
    inner = poly.vertices.mean(axis=0)
    for t in (0.0, 1e-9, 1e-7, 1e-5):
        candidate = point + t * (inner - point)
        if poly.contains(candidate, tol=FEASIBILITY_TOL)[0]:
            return candidate
    return None
