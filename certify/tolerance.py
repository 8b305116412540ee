"""The tolerance policy, in one place.

- **Certifying is exact.**  A set-point or a task region is certified only when
  every condition holds with no excess at all (:data:`CERTIFY_TOL` = 0 m):
  no tolerance is ever granted in the certifying direction, so nothing
  outside the set the bounds prove is certified.  ``contains``, ``margin``,
  the requirement checks, the parameter searches and point membership all
  decide with it, so they cannot disagree by a tolerance.
- **Geometry is relative.**  Vertex enumeration, pruning, emptiness and the
  merging of intervals work to :data:`GEOMETRY_TOL` relative to the size of
  the coordinates: they describe the set, they do not certify.
- **Self-checks re-measure within a slack.**  ``Answer.check()`` recomputes an
  answer independently and accepts rounding up to :data:`CHECK_TOL` (m).
- **Every coefficient is finite.**  A row or a value that overflowed, or is
  NaN, makes the answer inconclusive (:class:`~certify.errors.NumericalError`),
  never certified; problem files are refused outside the supported ranges of
  ``docs/numerics.md``.
"""

from __future__ import annotations

#: The excess (m) a certified condition may have: none.
CERTIFY_TOL = 0.0
#: Relative tolerance of the geometry (vertices, pruning, emptiness).
GEOMETRY_TOL = 1e-9
#: The slack (m) of a self-check's independent re-measurement.
CHECK_TOL = 1e-8
