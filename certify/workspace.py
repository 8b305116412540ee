"""One entry point for the certified set of any motion kind."""

from __future__ import annotations

from certify.line import LineRegion, certified_line
from certify.problem import Problem
from certify.region import CertifiedRegion, certified_region
from certify.volume import VolumeRegion, certified_volume

AnyRegion = LineRegion | CertifiedRegion | VolumeRegion


def certified_set(problem: Problem, method: str | None = None) -> AnyRegion:
    """The certified set of ``problem``: intervals (one-axis motions), a union of
    polygons (x-y) or depth slices (x-y-z)."""
    dimension = problem.motion.dimension
    if dimension == 1:
        return certified_line(problem, method)
    if dimension == 3:
        return certified_volume(problem, method)
    return certified_region(problem, method)
