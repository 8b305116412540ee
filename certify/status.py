"""The closed status vocabulary every result speaks.

Modelled on cvxpy's ``settings.py`` status strings, narrowed to what a
certificate can honestly say.  A solve that fails or returns an inaccurate
answer maps to :attr:`Status.INCONCLUSIVE`, never to :attr:`Status.CERTIFIED`.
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


#: cvxpy's solve statuses that count as a trustworthy optimum.  Everything
#: else, ``optimal_inaccurate`` included, is inconclusive.
CVXPY_OPTIMAL = frozenset({"optimal"})
CVXPY_INFEASIBLE = frozenset({"infeasible"})
CVXPY_UNBOUNDED = frozenset({"unbounded"})
