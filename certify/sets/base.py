"""What every certified set is: pieces, one per orthant of motion, and the
questions any set answers the same way (status, membership, containment).

For each orthant σ of set-points relative to the start
(σ_j = sign(p_j − p_{0,j}) per moving axis), a bound method gives the states
the closed loop may visit (:mod:`certify.bounds`), and :mod:`certify.conditions`
turns them into conditions on the set-point.  The certified set is

.. math::  S = ⋃_σ P_σ, \\qquad P_σ = \\{p ∈ Q_σ : \\text{every tension condition of σ}\\},

with Q_σ the closed orthant.  Pieces meet only on the axes through the start,
so a task region R is certified exactly when R ∩ Q_σ ⊆ P_σ for every closed
orthant R meets with positive measure (:meth:`CertifiedSet.violation`).

The kinds of set differ only in what a piece is: an interval (one-axis
motion, :mod:`certify.sets.interval`), a polygon (x-y motion or a slice of an
x-y-z set at one depth, :mod:`certify.sets.planar`), or a region of R³ whose
conditions are multilinear in the set-point (:mod:`certify.sets.volume`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import ClassVar, Self

import numpy as np

from certify.bounds import BoundMethod, Orthant, QuadrantBounds, assumptions_for, orthants
from certify.conditions import orthant_rows, raw_condition_rows
from certify.polytope import normalise_rows, trivially_infeasible
from certify.problem import Problem
from certify.sets.split import split_by_orthant
from certify.shapes import TaskRegion
from certify.tolerance import CERTIFY_TOL
from certify.vocabulary import Status


@dataclass(frozen=True, eq=False)
class Piece(ABC):
    """The certified set-points of one orthant of motion.

    Attributes
    ----------
    orthant : tuple of ±1
        σ, one sign per set-point coordinate.
    bounds : QuadrantBounds
        The bound method's states for this orthant, which the piece's
        conditions come from; queries that need the states (tension margins)
        use these, never the method looked up again.
    problem : Problem
        The problem whose robot and tension limits the conditions use.
    start : ndarray
        The start as a set-point of this set's coordinates.
    """

    orthant: Orthant
    bounds: QuadrantBounds
    problem: Problem = field(repr=False)
    start: np.ndarray = field(repr=False)

    @property
    def quadrant(self) -> Orthant:
        """The orthant (the x-y name)."""
        return self.orthant

    @property
    @abstractmethod
    def is_empty(self) -> bool:
        """No set-point of the orthant is certified."""

    @property
    @abstractmethod
    def is_bounded(self) -> bool:
        """The piece is bounded (an empty piece is)."""

    @property
    @abstractmethod
    def measure(self) -> float | None:
        """Length, area or volume: 0 when empty, inf when unbounded, None when
        the kind does not report one."""

    @abstractmethod
    def contains(self, points: np.ndarray, tol: float = CERTIFY_TOL) -> np.ndarray:
        """Whether each set-point (n, d) lies in this piece (orthant included), every
        condition's excess at most ``tol`` (m): exact by default."""

    @abstractmethod
    def violation(self, vertices: np.ndarray) -> float:
        """The largest excess (m) of a condition of the piece over the convex set
        of set-points with these ``vertices``, assumed to lie in the closed
        orthant: ≤ 0 means every one of them is certified."""


@dataclass(frozen=True, eq=False)
class LinearPiece(Piece):
    """A piece whose conditions are linear in the set-point: {p ∈ Q_σ : A p ≤ b}."""

    @cached_property
    def conditions(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, b): the method's rows and the tension rows, unit norm, unpruned."""
        return normalise_rows(*self.raw_conditions)

    @cached_property
    def raw_conditions(self) -> tuple[np.ndarray, np.ndarray]:
        return raw_condition_rows(self.problem, self.bounds)

    @cached_property
    def vacuous(self) -> bool:
        """A condition reads 0 ≤ b < 0: nothing of the orthant is certified, and no
        excess over the conditions is a distance."""
        return trivially_infeasible(*self.raw_conditions)

    @cached_property
    def rows(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, b): the orthant rows followed by :attr:`conditions`."""
        A_q, b_q = orthant_rows(self.start, self.orthant)
        A_c, b_c = self.conditions
        return np.vstack([A_q, A_c]), np.concatenate([b_q, b_c])

    def violation(self, vertices: np.ndarray) -> float:
        """max_r max_v (a_r · v − b_r) over the unit rows: exact for a convex set;
        +inf when the piece is :attr:`vacuous`."""
        if self.vacuous:
            return np.inf
        A, b = self.conditions
        if len(b) == 0:
            return -np.inf
        return float(np.max(np.atleast_2d(vertices) @ A.T - b))


def _certifies_more(piece: Piece, than: Piece) -> bool:
    """``piece`` certifies a larger length or area than ``than`` (beyond rounding)."""
    a, b = piece.measure, than.measure
    if a is None or b is None:
        return False
    return a > b * (1 + 1e-12) + 1e-15


@dataclass(frozen=True, eq=False)
class CertifiedSet(ABC):
    """The set-points a bound method certifies for a problem.

    Attributes
    ----------
    problem : Problem
    method : BoundMethod
    """

    #: The set-point's dimension (1, 2 or 3).
    dimension: ClassVar[int]
    #: What :attr:`measure` measures: ``"length"``, ``"area"`` or ``"volume"``.
    measure_name: ClassVar[str]
    #: The unit of :attr:`measure`.
    measure_unit: ClassVar[str]

    problem: Problem
    method: BoundMethod
    _pieces: dict[Orthant, Piece] = field(default_factory=dict, init=False, repr=False)
    _bounds: dict[Orthant, QuadrantBounds] = field(default_factory=dict, init=False,
                                                   repr=False)

    # ------------------------------------------------------------------ pieces

    @property
    def orthants(self) -> tuple[Orthant, ...]:
        """Every orthant of motion, in the order pieces are listed."""
        return orthants(self.dimension)

    @property
    def start(self) -> np.ndarray:
        """The start, as a set-point of this set's coordinates."""
        return self.problem.motion.start_set_point[:self.dimension]

    @property
    def compares_pieces(self) -> bool:
        """Whether a method's alternatives are compared piece by piece (by measure)."""
        return True

    def bounds_by(self, bound: Callable[[Problem, Orthant], QuadrantBounds | None],
                  orthant: Orthant) -> QuadrantBounds | None:
        """The states ``bound`` gives for ``orthant`` of this set, computed (None from
        an alternative with nothing different to offer)."""
        return bound(self.problem, orthant)

    def method_bounds(self, orthant: Orthant) -> QuadrantBounds:
        """The bound method's states for ``orthant``, computed.

        When the method has :attr:`~certify.bounds.BoundMethod.alternatives` with
        something to offer for this problem and the set's pieces have a measure, the
        bounds whose piece certifies more (larger length or area; the method's own on
        a tie) are kept: every candidate is sound under the method's assumptions, so
        the piece certified is the best sound answer among them.
        """
        own = self.bounds_by(self.method.bound, orthant)
        assert own is not None  # a method's own bound always answers
        if not self.method.alternatives or not self.compares_pieces:
            return own
        best = self.make_piece(orthant, own)
        # nothing certifies more than an unbounded piece
        if best.measure is not None and np.isfinite(best.measure):
            for alternative in self.method.alternatives:
                bounds = self.bounds_by(alternative, orthant)
                if bounds is not None:
                    other = self.make_piece(orthant, bounds)
                    if _certifies_more(other, best):
                        best = other
        self._pieces[orthant] = best
        return best.bounds

    def bounds_for(self, orthant: Orthant) -> QuadrantBounds:
        """The bound method's states for ``orthant`` (computed once)."""
        orthant = tuple(int(s) for s in orthant)
        if orthant not in self._bounds:
            self._bounds[orthant] = self.method_bounds(orthant)
        return self._bounds[orthant]

    def validated(self) -> Self:
        """This set with every orthant's bounds computed, so that a method that cannot
        bound the problem soundly says so (:class:`~certify.errors.ProblemError`) now."""
        for orthant in self.orthants:
            self.bounds_for(orthant)
        return self

    @abstractmethod
    def make_piece(self, orthant: Orthant, bounds: QuadrantBounds) -> Piece:
        """The piece of ``orthant`` built from its bounds."""

    def piece(self, orthant: Orthant) -> Piece:
        """The piece of ``orthant``, built on first use (a containment test
        builds only the pieces the task region meets)."""
        orthant = tuple(int(s) for s in orthant)
        if orthant not in self._pieces:
            bounds = self.bounds_for(orthant)  # may choose the piece itself
            if orthant not in self._pieces:
                self._pieces[orthant] = self.make_piece(orthant, bounds)
        return self._pieces[orthant]

    @property
    def pieces(self) -> tuple[Piece, ...]:
        """One per orthant, in the order of :attr:`orthants`."""
        return tuple(self.piece(q) for q in self.orthants)

    @property
    def nonempty_pieces(self) -> tuple[Piece, ...]:
        return tuple(p for p in self.pieces if not p.is_empty)

    def rebuilt(self, problem: Problem) -> Self:
        """The same kind of set, by the same method, for a varied ``problem``
        (another disturbance, reaching rate, ...): how parameter searches ask
        "would this still be certified?"."""
        return replace(self, problem=problem)

    # ------------------------------------------------------------------ answers

    @property
    def assumptions(self) -> tuple[str, ...]:
        """The method's assumptions and the switching semantics its bounds cover."""
        return assumptions_for(self.method, self.problem.switching.describe())

    @cached_property
    def status(self) -> Status:
        """EMPTY when no piece holds a point, UNBOUNDED when a piece is unbounded,
        else CERTIFIED."""
        nonempty = self.nonempty_pieces
        if not nonempty:
            return Status.EMPTY
        if any(not p.is_bounded for p in nonempty):
            return Status.UNBOUNDED
        return Status.CERTIFIED

    @property
    def measure(self) -> float | None:
        """Total length / area (pieces overlap only on the axes): 0 when empty,
        None when unbounded or not reported."""
        if self.status is Status.EMPTY:
            return 0.0
        if self.status is not Status.CERTIFIED:
            return None
        values = [p.measure for p in self.nonempty_pieces]
        if any(v is None for v in values):
            return None
        return float(sum(v for v in values if v is not None))

    @property
    def area(self) -> float | None:
        """The set's measure (its length for one-axis motion; None for x-y-z,
        whose slices have areas)."""
        return self.measure

    def contains_points(self, points: np.ndarray, tol: float = CERTIFY_TOL) -> np.ndarray:
        """Whether each set-point (n, d) is certified: exact by default; a self-check
        re-measuring boundary points passes ``tol`` (m)."""
        pts = np.asarray(points, dtype=float).reshape(-1, self.dimension)
        inside = np.zeros(len(pts), dtype=bool)
        for orthant in self.orthants:
            near = np.all(np.asarray(orthant) * (pts - self.start) >= -tol, axis=1)
            if near.any():
                idx = np.flatnonzero(near & ~inside)
                if len(idx):
                    inside[idx] = self.piece(orthant).contains(pts[idx], tol)
        return inside

    def split(self, task: TaskRegion) -> list[tuple[Orthant, np.ndarray]]:
        """The parts of ``task`` in each closed orthant it meets with positive
        measure, as (orthant, vertices of that part)."""
        return split_by_orthant(task, self.start)

    def violation(self, task: TaskRegion) -> float:
        """The largest excess (m) of a condition over ``task``: ≤ 0
        (:data:`~certify.tolerance.CERTIFY_TOL`) means ``task`` is certified.

        Raises
        ------
        ValueError
            When ``task`` has no part of positive measure (nothing to certify).
        NumericalError
            When a condition's coefficients are not finite.
        """
        parts = self.split(task)
        if not parts:
            raise ValueError(f"{task.describe()} has no interior: ask about a point with "
                             "contains_points")
        return max(self.piece(orthant).violation(vertices) for orthant, vertices in parts)

    def clearance(self, task: TaskRegion) -> float | None:
        """How far ``task`` clears the set's boundary (m), when it is certified.

        The exact distance from ``task`` to the set-points the set does not
        contain, where the kind computes it (:meth:`distance_outside`: one-axis
        and x-y sets, slices included); otherwise the smallest slack of the
        conditions of the orthants ``task`` meets (for x-y-z motion: the
        in-plane slack at the task's top and bottom depths).  None when ``task``
        is not certified.
        """
        gap = self.violation(task)
        if gap > CERTIFY_TOL:
            return None
        exact = self.distance_outside(task)
        return max(0.0, -gap) if exact is None else exact

    def distance_outside(self, task: TaskRegion) -> float | None:
        """The exact distance (m) from a certified ``task`` to the set-points the set
        does not contain; None for a kind that does not compute it."""
        return None

    @property
    def kind(self) -> str:
        """The motion kind this set is about (``"xy"`` for a slice)."""
        return self.problem.motion.kind.value
