"""The closed vocabularies every module speaks: statuses, bound methods,
switching semantics and motion kinds.

Each is a :class:`enum.StrEnum`, so a member compares equal to (and is written
as) its string in problem files, JSON and the command line.  The status
vocabulary is modelled on cvxpy's ``settings.py`` status strings, narrowed to
what a certificate can honestly say: a solve that fails or returns an
inaccurate answer maps to :attr:`Status.INCONCLUSIVE`, never to
:attr:`Status.CERTIFIED`.
"""

from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    """Outcome of a certification query.

    Attributes
    ----------
    CERTIFIED
        The answer holds: the region, disc, box or value it reports is
        guaranteed by the bound method under its stated assumptions.
    NOT_CERTIFIED
        The question has a definite negative answer (a region is not inside
        the certified set, a requirement is not met).
    EMPTY
        The certified set (or the set the query needs) is empty, or has no
        interior where the query needs one; no number is reported.
    UNBOUNDED
        The set or value is unbounded; no number is reported.
    INCONCLUSIVE
        A solver failed or was inaccurate; nothing is claimed.
    """

    CERTIFIED = "certified"
    NOT_CERTIFIED = "not_certified"
    EMPTY = "empty"
    UNBOUNDED = "unbounded"
    INCONCLUSIVE = "inconclusive"


class MethodName(StrEnum):
    """The bound methods, loosest first (:mod:`certify.bounds` implements them)."""

    PAPER = "paper"
    TIGHT = "tight"
    PHASE = "phase"


class SwitchingKind(StrEnum):
    """How the switching term sgn(s) of Eq. 15 is realised."""

    IDEAL = "ideal"
    BOUNDARY_LAYER = "boundary_layer"
    SAMPLED = "sampled"


class MotionKind(StrEnum):
    """Which set-points a problem asks about: the axes that move."""

    X = "x"
    Y = "y"
    Z = "z"
    XY = "xy"
    XYZ = "xyz"

    @property
    def axes(self) -> tuple[int, ...]:
        """The moving axes (0, 1, 2 = x, y, z), in set-point order."""
        return tuple("xyz".index(name) for name in self.value)

    @property
    def dimension(self) -> int:
        return len(self.value)


#: Bound methods a problem may name, loosest first.
METHODS: tuple[str, ...] = tuple(m.value for m in MethodName)
#: The method used when a problem names none.
DEFAULT_METHOD = MethodName.PHASE
#: Switching semantics a problem may name.
SWITCHING: tuple[str, ...] = tuple(s.value for s in SwitchingKind)
