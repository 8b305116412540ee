"""The questions a designer asks of the certified region, grouped by kind.

- :mod:`~certify.queries.geometry`: ``region_summary``, ``chebyshev``,
  ``largest_box``, ``project``
- :mod:`~certify.queries.membership`: ``contains``
- :mod:`~certify.queries.tension`: ``margin``
- :mod:`~certify.queries.robustness`: ``max_eta``, ``max_disturbance``

Each returns an :class:`~certify.queries._answer.Answer` carrying its status,
method, assumptions and how it was computed, with ``check()`` to re-verify.
"""

from certify.queries._answer import Answer
from certify.queries.geometry import chebyshev, largest_box, project, region_summary
from certify.queries.membership import contains
from certify.queries.robustness import max_disturbance, max_eta
from certify.queries.tension import margin

__all__ = ["Answer", "chebyshev", "contains", "largest_box", "margin", "max_disturbance",
           "max_eta", "project", "region_summary"]
