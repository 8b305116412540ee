"""Certified sets: the set-points a bound method certifies, one kind per motion.

- :mod:`certify.sets.base`: :class:`CertifiedSet` and :class:`Piece`, what
  every kind shares (pieces per orthant, status, membership, containment);
- :mod:`certify.sets.interval`: one-axis motion, intervals;
- :mod:`certify.sets.planar`: x-y motion and slices of x-y-z sets, polygons;
- :mod:`certify.sets.volume`: x-y-z motion, multilinear pieces, by slices;
- :mod:`certify.sets.split`: task regions split by orthant about the start.

:func:`certify.workspace.certified_set` builds the right kind for a problem.
"""

from certify.sets.base import CertifiedSet, LinearPiece, Piece
from certify.sets.interval import IntervalSet, Segment
from certify.sets.planar import PlanarSet, PolygonPiece
from certify.sets.volume import VolumePiece, VolumeSet

__all__ = ["CertifiedSet", "IntervalSet", "LinearPiece", "Piece", "PlanarSet", "PolygonPiece",
           "Segment", "VolumePiece", "VolumeSet"]
