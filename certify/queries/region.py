"""The certified set itself, piece by piece: intervals, polygons or depth slices.

One question, answered per kind of set (:func:`region_summary` dispatches on
it): each piece's H-representation, its vertices or interval, the measure.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import singledispatch
from typing import Any, ClassVar

import numpy as np

from certify.problem import Problem
from certify.queries.answer import Answer, as_list, as_set, finite_or_none
from certify.sets import CertifiedSet, IntervalSet, PlanarSet, VolumeSet
from certify.tolerance import CHECK_TOL
from certify.vocabulary import Status

#: Relative agreement asked of two independent computations of an area.
AREA_RTOL = 1e-9


@dataclass(frozen=True, kw_only=True, eq=False)
class RegionAnswer(Answer):
    """The certified set: its pieces and its measure (``area``: length, area, or
    None for an x-y-z set, whose slices have areas)."""

    kind: ClassVar[str] = "region"
    area: float | None


@dataclass(frozen=True, kw_only=True, eq=False)
class PlanarRegionAnswer(RegionAnswer):
    """The certified polygons of x-y set-points (or of one slice)."""

    region: PlanarSet

    def payload(self) -> dict[str, Any]:
        pieces = []
        for piece in self.region.pieces:
            bounded = piece.is_bounded
            pieces.append({
                "quadrant": list(piece.orthant),
                "A": as_list(piece.polytope.A), "b": as_list(piece.polytope.b),
                "vertices": as_list(piece.vertices) if bounded else None,
                "area": piece.area if bounded else None,
                "empty": piece.is_empty, "bounded": bounded,
            })
        return {"area": self.area, "bounded": self.region.status is not Status.UNBOUNDED,
                "empty": self.region.status is Status.EMPTY, "convex": self.region.is_convex,
                "pieces": pieces}

    def check(self) -> bool:
        # shapely's union of the pieces' vertex polygons against the reported
        # area, and every vertex certified by the pieces' own rows.
        if self.area is None:
            return self.region.status is not Status.CERTIFIED
        union = float(self.region.shape.area)
        if abs(union - self.area) > AREA_RTOL * max(self.area, 1.0):
            return False
        vertices = [p.vertices for p in self.region.nonempty_pieces if len(p.vertices)]
        if self.region.status is Status.EMPTY:
            return not vertices and self.area == 0.0
        return all(bool(np.all(self.region.contains_points(v, CHECK_TOL))) for v in vertices)

    def summary(self) -> str:
        if self.region.status is not Status.CERTIFIED or self.area is None:
            return f"certified region: {self.region.status.value}"
        n = len(self.region.nonempty_pieces)
        shape = "convex" if self.region.is_convex else "non-convex"
        where = "" if self.region.depth is None else f" at depth {self.region.depth:.6g} m"
        return (f"certified region{where} ({self.method} method): area {self.area:.6g} m^2, "
                f"{n} non-empty piece(s), union {shape}")


def _span(lo: float, hi: float) -> str:
    """[lo, hi], written with ∞ (and an open end) where unbounded."""
    left = f"[{lo:.6g}" if np.isfinite(lo) else "(-∞"
    right = f"{hi:.6g}]" if np.isfinite(hi) else "∞)"
    return f"{left}, {right}"


@dataclass(frozen=True, kw_only=True, eq=False)
class IntervalRegionAnswer(RegionAnswer):
    """The certified intervals of a one-axis motion (``area`` is their length)."""

    region: IntervalSet
    intervals: tuple[tuple[float, float], ...]

    def payload(self) -> dict[str, Any]:
        pieces = []
        for piece in self.region.pieces:
            lo, hi = piece.interval
            pieces.append({
                "quadrant": list(piece.orthant), "A": as_list(piece.A), "b": as_list(piece.b),
                "vertices": None if piece.is_empty else [[finite_or_none(lo)],
                                                         [finite_or_none(hi)]],
                "interval": None if piece.is_empty else [finite_or_none(lo),
                                                         finite_or_none(hi)],
                "area": piece.length if piece.is_bounded else None,
                "empty": piece.is_empty, "bounded": piece.is_bounded})
        return {"area": self.area, "length": self.area,
                "intervals": [[finite_or_none(lo), finite_or_none(hi)]
                              for lo, hi in self.intervals],
                "bounded": self.region.status is not Status.UNBOUNDED,
                "empty": self.region.status is Status.EMPTY,
                "convex": len(self.intervals) == 1, "pieces": pieces}

    def check(self) -> bool:
        # Each finite end is certified and a point just beyond it is not; the
        # length is the sum of the intervals.
        for lo, hi in self.intervals:
            for end, outward in ((lo, -1.0), (hi, 1.0)):
                if not np.isfinite(end):
                    continue
                beyond = end + outward * 1e-6 * max(1.0, abs(end))
                if not self.region.contains_points(np.array([end]), CHECK_TOL)[0] \
                        or self.region.contains_points(np.array([beyond]))[0]:
                    return False
        total = sum(hi - lo for lo, hi in self.intervals)
        if self.area is None:
            return not np.isfinite(total)
        return abs(total - self.area) <= AREA_RTOL * max(self.area, 1.0)

    def summary(self) -> str:
        if self.region.status is Status.EMPTY:
            return "certified set: empty"
        axis = "xyz"[self.region.problem.motion.axes[0]]
        spans = " ∪ ".join(_span(lo, hi) for lo, hi in self.intervals)
        text = f"certified {axis}_d ({self.method} method): {spans} m"
        if self.region.status is Status.UNBOUNDED:
            text += " (unbounded)"
        return text


@dataclass(frozen=True, kw_only=True, eq=False)
class VolumeRegionAnswer(RegionAnswer):
    """Slices of the certified set of an x-y-z motion at chosen depths."""

    region: VolumeSet
    depths: tuple[float, ...]
    slice_areas: tuple[float | None, ...]

    def payload(self) -> dict[str, Any]:
        slices = []
        for depth, sl in self.region.slices(np.array(self.depths)):
            slices.append({
                "depth": depth, "area": sl.area, "status": sl.status.value,
                "pieces": [{"quadrant": list(p.orthant), "A": as_list(p.polytope.A),
                            "b": as_list(p.polytope.b),
                            "vertices": as_list(p.vertices) if p.is_bounded else None}
                           for p in sl.pieces]})
        lo, hi = self.region.depth_range
        return {"area": None, "depth_range": [lo, finite_or_none(hi)],
                "bounded": bool(np.isfinite(hi)), "empty": self.region.status is Status.EMPTY,
                "witness": as_list(self.region.witness), "slices": slices,
                "pieces": [p for s in slices for p in s["pieces"]]}

    def check(self) -> bool:
        # Each slice's area by shapely's union; the witness certified by exact
        # evaluation of the x-y-z conditions; an empty set has empty slices.
        for (_, sl), area in zip(self.region.slices(np.array(self.depths)), self.slice_areas,
                                 strict=True):
            if area is not None and abs(float(sl.shape.area) - area) > AREA_RTOL * max(area, 1):
                return False
            if self.status is Status.EMPTY and area:
                return False
        witness = self.region.witness
        if witness is None:
            return self.status is Status.EMPTY
        return bool(self.region.contains_points(witness, CHECK_TOL)[0])

    def summary(self) -> str:
        if self.status is Status.EMPTY:
            return f"certified set: empty ({self.method} method; no certified set-point at " \
                   "any depth searched)"
        parts = [f"z = {z:.4g}: {a:.4g} m^2" if a is not None else f"z = {z:.4g}: unbounded"
                 for z, a in zip(self.depths, self.slice_areas, strict=True)]
        return f"certified x-y area by set-point depth ({self.method} method): " + "; ".join(parts)


@singledispatch
def region_summary(region: CertifiedSet, depths: np.ndarray | None = None) -> RegionAnswer:
    """The certified set, piece by piece (intervals, polygons or depth slices).

    Parameters
    ----------
    region : CertifiedSet
    depths : array, optional
        For an x-y-z set, the depths of the slices reported (default
        :meth:`~certify.sets.VolumeSet.default_depths`).
    """
    raise TypeError(f"no region summary for {type(region).__name__}")


@region_summary.register
def _(region: Problem, depths: np.ndarray | None = None) -> Answer:
    return region_summary(as_set(region), depths)


@region_summary.register
def _(region: PlanarSet, depths: np.ndarray | None = None) -> PlanarRegionAnswer:
    return PlanarRegionAnswer(status=region.status, region=region, area=region.area,
                              how="tension conditions per quadrant, redundant rows pruned; "
                                  "vertices by intersecting boundary lines")



@region_summary.register
def _(region: IntervalSet, depths: np.ndarray | None = None) -> IntervalRegionAnswer:
    return IntervalRegionAnswer(status=region.status, region=region, area=region.length,
                                intervals=tuple(region.intervals),
                                how="tension conditions per direction of motion, as intervals")


@region_summary.register
def _(region: VolumeSet, depths: np.ndarray | None = None) -> VolumeRegionAnswer:
    chosen = region.default_depths() if depths is None else np.asarray(depths, dtype=float)
    areas = tuple(sl.area for _, sl in region.slices(chosen))
    return VolumeRegionAnswer(status=region.status, region=region, area=None,
                              depths=tuple(float(z) for z in chosen), slice_areas=areas,
                              how="slices at fixed set-point depth: unions of polygons; "
                                  f"empty when no slice at {len(region.witness_depths())} "
                                  "depths across the range holds a certified set-point")
