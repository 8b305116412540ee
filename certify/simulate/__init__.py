"""Closed-loop simulation of the sliding-mode set-point controller, with cable tensions.

The simulator checks set-points by simulation rather than by bounds: it runs the
closed loop of the paper's control law (Eq. 15) from rest at the start
p0 = ``problem.motion.start`` to a set-point of the problem's motion (x, y, z,
(x, y) at the start depth, or (x, y, z); ``problem.motion.axes``) under
adversarial disturbance policies, and records the smallest and the largest
cable tension seen, the limit t → ∞ included.  A set-point *fails* if some
cable's tension goes below the threshold (the problem's minimum tension) at some
time under some policy.  A simulation can only find failures: a set-point
reported safe is safe for the policies tried, not certified.

::

    from certify.simulate import SimulationSettings, simulate
    settings = SimulationSettings.from_problem(problem, policies=["corner(+,-)"])
    result = simulate(problem, [(0.0, 0.2105)], settings)
    result.safe, result.min_tension, result.time    # time inf: the limit t → ∞

The package, in the order data flows:

========================  ==========================================================
``results``               what is returned: SimulationResult, Trajectory, SafeBoundary,
                          SafeInterval
``model``                 the closed loop of one problem and its cable tensions
``policies``              disturbance policy names, the standard set, their signs
``settings``              SimulationSettings: one object for everything asked
``closed_forms``          solutions of the linear pieces (u̇ = −λu + s)
``kernels``               exact steps of ideal sliding / boundary layer / sampled
                          switching, and their limit t → ∞
``termination``           when a run may stop (the exponential envelope)
``extremes``, ``refine``  running tension extremes and their refinement
``integrate``             the grid and the run loop
``api``                   simulate, trajectory
``safe_set``              simulated_safe_boundary, simulated_safe_interval
========================  ==========================================================
"""

from __future__ import annotations

from certify.errors import SimulationError
from certify.simulate.api import simulate, trajectory
from certify.simulate.policies import POLICY_FORMS, corner_name, default_policies
from certify.simulate.results import (
    ASSUMPTIONS,
    HORIZON_ASSUMPTIONS,
    SafeBoundary,
    SafeInterval,
    SimulationResult,
    Trajectory,
)
from certify.simulate.safe_set import simulated_safe_boundary, simulated_safe_interval
from certify.simulate.settings import SEMANTICS, TERMINATIONS, SimulationSettings

__all__ = [
    "ASSUMPTIONS",
    "HORIZON_ASSUMPTIONS",
    "POLICY_FORMS",
    "SEMANTICS",
    "TERMINATIONS",
    "SafeBoundary",
    "SafeInterval",
    "SimulationError",
    "SimulationResult",
    "SimulationSettings",
    "Trajectory",
    "corner_name",
    "default_policies",
    "simulate",
    "simulated_safe_boundary",
    "simulated_safe_interval",
    "trajectory",
]
