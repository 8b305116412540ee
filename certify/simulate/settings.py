"""One object holding everything a simulation is asked to do: :class:`SimulationSettings`.

``SimulationSettings.from_problem(problem, **overrides)`` takes the switching
semantics and its parameter from the problem's ``[certify] switching``
(``problem.switching``) and the failure threshold from its minimum tension
(``problem.tension_limits.minimum``); every other field has a default.  Settings
are validated when made (:class:`certify.errors.SimulationError`) and resolved
against a problem (:meth:`SimulationSettings.resolve`) when a simulation starts:
the horizon, the policy set, the decision interval and the time cap are then
filled in and the policy names checked against the motion kind.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, fields, replace
from typing import Any

from certify.errors import SimulationError
from certify.problem import MOTIONS, Problem
from certify.simulate.policies import default_policies, parse_policies
from certify.simulate.results import describe_semantics

#: Semantics of the switching term (:mod:`certify.simulate.kernels`).
SEMANTICS: tuple[str, ...] = ("ideal", "boundary_layer", "sampled")
#: How a run ends (:mod:`certify.simulate.integrate`).
TERMINATIONS: tuple[str, ...] = ("settled", "horizon")
#: Exact steps of the policy window (ideal, boundary layer).
DEFAULT_STEPS = 120
#: Decision instants of the random policies over the policy window.
DEFAULT_DECISIONS = 120
#: Uniform offsets per step in the refinement of each extreme.
DEFAULT_REFINE = 33
#: Default policy window, in time constants 1/min(λ) of the moving axes.
HORIZON_TIME_CONSTANTS = 6.0
#: Default time cap after the policy window, in time constants 1/min(λ) of the active axes.
CAP_TIME_CONSTANTS = 60.0
#: Default tolerance of the termination rule (N).
DEFAULT_TENSION_TOLERANCE = 1e-6


def _fail(name: str, expected: str, value: Any) -> SimulationError:
    return SimulationError(f"simulation setting {name} must be {expected}, got {value!r}")


def _positive(name: str, value: Any, allow_none: bool = True, *,
              why: str = "") -> float | None:
    if value is None and allow_none:
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise _fail(name, f"a finite number > 0{why}", value) from None
    if not (number > 0 and math.isfinite(number)):
        raise _fail(name, f"a finite number > 0{why}", value)
    return number


def _whole(name: str, value: Any, minimum: int) -> int:
    try:
        number = operator.index(value)
    except TypeError:
        raise _fail(name, f"a whole number >= {minimum}", value) from None
    if number < minimum:
        raise _fail(name, f"a whole number >= {minimum}", value)
    return int(number)


@dataclass(frozen=True)
class SimulationSettings:
    """What a simulation does: semantics, policies, windows, termination and resolution.

    Attributes
    ----------
    semantics : {"ideal", "boundary_layer", "sampled"}
        Meaning of the switching term (:mod:`certify.simulate.kernels`).
    layer_width : float or None
        φ > 0 (m/s) of ``"boundary_layer"``; ignored (stored as None) otherwise.
    sample_time : float or None
        T > 0 (s) of ``"sampled"``, also its integration step; ignored (None) otherwise.
    policies : tuple of str or None
        Disturbance policy names (:data:`certify.simulate.policies.POLICY_FORMS`); None:
        ``default_policies(problem=problem)``.
    seed : int
        Seed of the random bang-bang policies.
    threshold : float
        A tension below this (N) is a failure.
    horizon : float or None
        End of the window [0, horizon] in which the policies act (s); default
        6/min(λ) over the moving axes.  For ``"sampled"`` the window ends at the
        first sample instant at or after it.
    termination : {"settled", "horizon"}
        ``"settled"`` (default): after the window each policy holds its disturbance,
        the limit t → ∞ is included, and a run stops only when its remaining transient
        cannot move a tension extreme by more than ``tension_tolerance``
        (:mod:`certify.simulate.termination`).  ``"horizon"``: tensions are judged over
        [0, horizon] only (the behaviour before the termination rule, for comparisons
        with fixed-horizon references).
    tension_tolerance : float
        > 0 (N): how much the remaining transient may still move an extreme when a run
        stops.
    time_cap : float or None
        No run goes beyond this time (s); default horizon + 60/min(λ) over the
        simulated axes.  A run stopped by the cap is reported not ``settled``.
    n_steps : int or None
        Exact integration steps of the policy window for ``"ideal"`` and
        ``"boundary_layer"`` (default 120); ignored by ``"sampled"`` (steps of T).
    decision_interval : float or None
        Interval between redraws of the random policies (s); default horizon/120.
    refine : int
        Uniform evaluation points per step in the refinement of each extreme
        (0: no refinement).
    chunk_size : int
        Set-points simulated together (memory and cache only: results do not depend
        on it).

    Raises
    ------
    SimulationError
        On an unknown semantics or termination, a missing or non-positive semantics
        parameter, an unknown or malformed policy name, or a non-positive number.
    """

    semantics: str = "ideal"
    layer_width: float | None = None
    sample_time: float | None = None
    policies: tuple[str, ...] | None = None
    seed: int = 0
    threshold: float = 0.0
    horizon: float | None = None
    termination: str = "settled"
    tension_tolerance: float = DEFAULT_TENSION_TOLERANCE
    time_cap: float | None = None
    n_steps: int | None = None
    decision_interval: float | None = None
    refine: int = DEFAULT_REFINE
    chunk_size: int = 1024

    def __post_init__(self) -> None:
        put = object.__setattr__
        semantics = str(getattr(self.semantics, "value", self.semantics))
        if semantics not in SEMANTICS:
            raise SimulationError(f"simulation setting semantics must be one of {SEMANTICS}, "
                                  f"got {self.semantics!r}")
        put(self, "semantics", semantics)
        put(self, "layer_width", _positive(
            "layer_width", self.layer_width, False, why=" for semantics 'boundary_layer'")
            if semantics == "boundary_layer" else None)
        put(self, "sample_time", _positive(
            "sample_time", self.sample_time, False, why=" for semantics 'sampled'")
            if semantics == "sampled" else None)
        if self.policies is not None:
            names = (self.policies,) if isinstance(self.policies, str) else self.policies
            names = tuple(str(nm) for nm in names)
            parse_policies(names)
            put(self, "policies", names)
        put(self, "seed", _whole("seed", self.seed, -(2**63)))
        try:
            threshold = float(self.threshold)
        except (TypeError, ValueError):
            raise _fail("threshold", "a finite number (N)", self.threshold) from None
        if not math.isfinite(threshold):
            raise _fail("threshold", "a finite number (N)", self.threshold)
        put(self, "threshold", threshold)
        put(self, "horizon", _positive("horizon", self.horizon))
        if self.termination not in TERMINATIONS:
            raise _fail("termination", f"one of {TERMINATIONS}", self.termination)
        put(self, "tension_tolerance",
            _positive("tension_tolerance", self.tension_tolerance, False))
        put(self, "time_cap", _positive("time_cap", self.time_cap))
        put(self, "n_steps", None if self.n_steps is None else _whole("n_steps", self.n_steps, 1))
        put(self, "decision_interval", _positive("decision_interval", self.decision_interval))
        put(self, "refine", _whole("refine", self.refine, 0))
        put(self, "chunk_size", _whole("chunk_size", self.chunk_size, 1))

    @classmethod
    def from_problem(cls, problem: Problem, **overrides: Any) -> SimulationSettings:
        """Settings for ``problem``: its switching semantics (kind, layer_width,
        sample_time) and minimum tension (the threshold), then ``overrides``.

        A semantics override keeps the problem's parameter only when the kinds agree
        (so ``from_problem(p, semantics="ideal")`` works for any p).

        Raises
        ------
        SimulationError
            On an unknown setting name or an invalid value.
        """
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise SimulationError(f"unknown simulation setting {unknown[0]!r}; expected one of "
                                  f"{', '.join(sorted(known))}")
        sw = problem.switching
        values: dict[str, Any] = {"semantics": str(sw.kind), "layer_width": sw.layer_width,
                                  "sample_time": sw.sample_time,
                                  "threshold": problem.tension_limits.minimum}
        values.update(overrides)
        return cls(**values)

    def replace(self, **changes: Any) -> SimulationSettings:
        """A copy with some fields changed (validated again)."""
        known = {f.name for f in fields(self)}
        unknown = sorted(set(changes) - known)
        if unknown:
            raise SimulationError(f"unknown simulation setting {unknown[0]!r}; expected one of "
                                  f"{', '.join(sorted(known))}")
        return replace(self, **changes)

    def resolve(self, problem: Problem) -> SimulationSettings:
        """These settings with every default filled in for ``problem``.

        The horizon becomes 6/min(λ_j) over the moving axes, the policies
        ``default_policies(problem=problem)``, the decision interval horizon/120, the
        steps 120 and the time cap horizon + 60/min(λ_j) over the simulated axes (the
        moving ones and every held one with F_j > 0).

        Raises
        ------
        SimulationError
            If a policy's signs do not fit the motion kind, or the time cap is below
            the horizon.
        """
        kind = str(problem.motion.kind)
        if kind not in MOTIONS:
            raise SimulationError(f"unknown motion.kind {kind!r}; expected one of "
                                  f"{', '.join(MOTIONS)}")
        lam = problem.controller.surface_slope
        force = problem.disturbance.force
        moving = MOTIONS[kind]
        active = [j for j in range(3) if j in moving or force[j] > 0]
        horizon = (HORIZON_TIME_CONSTANTS / min(float(lam[j]) for j in moving)
                   if self.horizon is None else self.horizon)
        names = default_policies(problem=problem) if self.policies is None else self.policies
        parse_policies(names, kind)
        cap = (horizon + CAP_TIME_CONSTANTS / min(float(lam[j]) for j in active)
               if self.time_cap is None else self.time_cap)
        if cap < horizon:
            raise _fail("time_cap", f">= the horizon {horizon:g} s", self.time_cap)
        return replace(self, horizon=horizon, policies=names, time_cap=cap,
                       n_steps=DEFAULT_STEPS if self.n_steps is None else self.n_steps,
                       decision_interval=(horizon / DEFAULT_DECISIONS
                                          if self.decision_interval is None
                                          else self.decision_interval))

    def describe(self) -> str:
        """The semantics with its parameter, e.g. ``"sampled (T = 0.01 s)"``."""
        return describe_semantics(self.semantics, self.layer_width, self.sample_time)
