"""The questions a designer asks of a certified set, one module per question.

Each query takes a :class:`~certify.sets.CertifiedSet` of any kind (intervals,
polygons, a slice, an x-y-z set) and dispatches on that kind where the
answer's form differs; every one uses the conditions and bounds the set's
pieces hold.

- :mod:`~certify.queries.region`: ``region_summary``
- :mod:`~certify.queries.chebyshev`: ``chebyshev``
- :mod:`~certify.queries.box`: ``largest_box``
- :mod:`~certify.queries.project`: ``project``
- :mod:`~certify.queries.membership`: ``contains``
- :mod:`~certify.queries.tension`: ``margin``
- :mod:`~certify.queries.robustness`: ``max_eta``, ``max_disturbance``

Each returns an :class:`~certify.queries.answer.Answer` carrying its status,
method, assumptions and how it was computed, with ``check()`` to re-verify it
independently.
"""

from certify.queries.answer import Answer
from certify.queries.box import BoxAnswer, largest_box
from certify.queries.chebyshev import ChebyshevAnswer, chebyshev
from certify.queries.membership import ContainsAnswer, contains
from certify.queries.project import ProjectAnswer, project
from certify.queries.region import RegionAnswer, region_summary
from certify.queries.robustness import MaxDisturbanceAnswer, MaxEtaAnswer, max_disturbance, max_eta
from certify.queries.tension import MarginAnswer, margin

__all__ = ["Answer", "BoxAnswer", "ChebyshevAnswer", "ContainsAnswer", "MarginAnswer",
           "MaxDisturbanceAnswer", "MaxEtaAnswer", "ProjectAnswer", "RegionAnswer", "chebyshev",
           "contains", "largest_box", "margin", "max_disturbance", "max_eta", "project",
           "region_summary"]
