"""The one entry point: the certified set of a problem, of the kind its motion needs."""

from __future__ import annotations

from certify.bounds import get_method
from certify.problem import Problem
from certify.sets import CertifiedSet, IntervalSet, PlanarSet, VolumeSet

#: The kind of certified set each set-point dimension is.
SET_KINDS: dict[int, type[CertifiedSet]] = {1: IntervalSet, 2: PlanarSet, 3: VolumeSet}


def certified_set(problem: Problem, method: str | None = None) -> CertifiedSet:
    """The certified set of ``problem``: intervals (one-axis motions), a union of
    polygons (x-y) or pieces in R³ reported by depth slices (x-y-z).

    Parameters
    ----------
    problem : Problem
    method : str, optional
        A bound method name; default the problem's own.

    Raises
    ------
    ProblemError
        When the method cannot bound this problem soundly (e.g. ``paper``
        under non-ideal switching).
    """
    kind = SET_KINDS[problem.motion.dimension]
    return kind(problem, get_method(method or problem.method)).validated()
