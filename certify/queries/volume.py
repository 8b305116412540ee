"""Questions about the certified set of an x-y-z motion: slices and boxes.

Within one orthant the tension conditions are multilinear in the set-point,
so a box [x] × [y] × [z_a, z_b] on one side of the start depth is certified
exactly when its x-y face lies in the slices at z_a and at z_b; a box across
the start depth splits there.  The largest box is therefore the largest x-y
box in an intersection of slices, times the depth span — searched over a grid
of depth pairs, the inner problem solved exactly (nine convex problems).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from certify.polytope import Polytope
from certify.queries._answer import Answer, as_list
from certify.queries.geometry import _SIDES, SOLVED_WITH, BoxAnswer, _box_pattern
from certify.queries.membership import violation
from certify.region import Piece
from certify.shapes import Box
from certify.status import Status
from certify.volume import VolumeRegion

#: Depths on the grid searched for the largest box.
BOX_DEPTHS = 7


@dataclass(frozen=True, kw_only=True, eq=False)
class VolumeRegionAnswer(Answer):
    """Slices of the certified set of an x-y-z motion at chosen depths."""

    kind: ClassVar[str] = "region"
    depths: tuple[float, ...]

    @property
    def area(self) -> None:
        """No single area: each slice has its own."""
        return None

    def payload(self) -> dict[str, Any]:
        slices = []
        for depth, sl in self.region.slices(np.array(self.depths)):
            slices.append({
                "depth": depth, "area": sl.area, "status": sl.status.value,
                "pieces": [{"quadrant": list(p.quadrant), "A": as_list(p.polytope.A),
                            "b": as_list(p.polytope.b),
                            "vertices": as_list(p.vertices) if p.is_bounded else None}
                           for p in sl.pieces]})
        lo, hi = self.region.depth_range
        return {"area": None, "depth_range": [lo, hi if np.isfinite(hi) else None],
                "bounded": bool(np.isfinite(hi)), "slices": slices,
                "pieces": [p for s in slices for p in s["pieces"]]}

    def summary(self) -> str:
        parts = [f"z = {z:.4g}: {sl.area:.4g} m^2" if sl.area is not None
                 else f"z = {z:.4g}: {sl.status.value}"
                 for z, sl in self.region.slices(np.array(self.depths))]
        return f"certified x-y area by set-point depth ({self.method} method): " + "; ".join(parts)


def volume_region_summary(region: VolumeRegion,
                          depths: np.ndarray | None = None) -> VolumeRegionAnswer:
    chosen = region.default_depths() if depths is None else np.asarray(depths, dtype=float)
    return VolumeRegionAnswer(status=region.status, region=region,
                              depths=tuple(float(z) for z in chosen),
                              how="slices at fixed set-point depth: unions of polytopes")


def _faces(region: VolumeRegion, za: float, zb: float) -> list[float]:
    z0 = region.problem.motion.start[2]
    return sorted({za, zb} | ({z0} if za < z0 < zb else set()))


def _intersection(region: VolumeRegion, za: float, zb: float) -> dict[tuple[int, int], Piece]:
    """Per x-y quadrant, the set-points certified at every face depth of [za, zb]."""
    z0 = region.problem.motion.start[2]
    slices = []
    for z in _faces(region, za, zb):
        slices.append(region.slice(z))
        if z == z0 and za < z0:
            # The face at the start depth also bounds the part below it.
            slices.append(region.slice(np.nextafter(z0, -np.inf)))
    out = {}
    for n, q in enumerate(slices[0].pieces):
        A = np.vstack([s.pieces[n].polytope.A for s in slices])
        b = np.concatenate([s.pieces[n].polytope.b for s in slices])
        out[q.quadrant] = Piece(q.quadrant, Polytope.from_rows(A, b), q.bounds)
    return out


def volume_box(region: VolumeRegion) -> BoxAnswer:
    """The largest axis-aligned box of certified set-points (x, y, z)."""
    lo, hi = region.depth_range
    depths = np.linspace(lo, hi, BOX_DEPTHS) if np.isfinite(hi) else region.default_depths(
        BOX_DEPTHS)
    how = (f"largest x-y box (nine convex problems) in the slices at the faces of each "
           f"pair of {len(depths)} depths from {depths[0]:.4g} to {depths[-1]:.4g} m, "
           "best volume kept: exact for those depths, a certified box in any case")
    start = region.problem.motion.start_set_point[:2]
    best = None
    raws: list[str] = []
    for za, zb in itertools.combinations(depths, 2):
        pieces = _intersection(region, float(za), float(zb))
        for sides in itertools.product(_SIDES, repeat=2):
            raw, l2, h2 = _box_pattern(pieces, start, sides)
            raws.append(raw)
            if l2 is not None and h2 is not None:
                volume = float(np.prod(h2 - l2) * (zb - za))
                if best is None or volume > best[0]:
                    best = (volume, np.append(l2, za), np.append(h2, zb))
    failed = [r for r in raws if r not in ("optimal", "infeasible")]
    if best is None or failed:
        return BoxAnswer(status=Status.INCONCLUSIVE if failed else Status.EMPTY, region=region,
                         lower=None, upper=None, how=how, solver=SOLVED_WITH,
                         solver_status=f"{len(raws)} solves, {len(failed)} not clean")
    _, lower, upper = best
    centre = 0.5 * (lower + upper)
    for shrink in (0.0, 1e-9, 1e-7, 1e-5):
        l2, h2 = centre + (lower - centre) * (1 - shrink), centre + (upper - centre) * (1 - shrink)
        box = Box(tuple(zip(l2.tolist(), h2.tolist(), strict=True)))
        if violation(region.problem, box, region.method) <= 1e-9:
            return BoxAnswer(status=Status.CERTIFIED, region=region, lower=l2, upper=h2,
                             how=how, solver=SOLVED_WITH,
                             solver_status=f"{len(raws)} solves, all clean")
    return BoxAnswer(status=Status.INCONCLUSIVE, region=region, lower=None, upper=None,
                     how=how + "; the solver's box failed verification", solver=SOLVED_WITH)
