"""State bounds: where the closed loop can be, as functions of the set-point.

A *bound method* says, for each orthant of motion relative to the start
(σ_j = sign(x_{d,j} − x_{0,j}) per moving axis), which states the closed loop
may visit on its way to a set-point p.  The states that matter for the cables
are v = (x, y, z, e_x, e_y, G): the position, the horizontal force per unit
mass the cables must supply, e = ẍ − d/m, and the vertical one,
G = g − z̈ + d_z/m (reference page).  A method returns one or more *phases*,
each the convex hull of vertices that are affine in the set-point,

.. math::  v_j(p) = M_j p + c_j, \\qquad j = 1, \\dots, V,

valid for every set-point of the orthant (and of the extra rows the method
adds).  :mod:`certify.conditions` turns any such description into tension
conditions, so every method, orthant and motion share one mechanism.

- :mod:`certify.bounds.core`: phases, frames, reach caps;
- :mod:`certify.bounds.band`: the switching semantics' widening per axis;
- :mod:`certify.bounds.methods`: ``paper``, ``tight``, ``phase``.
"""

from __future__ import annotations

from certify.bounds.band import Band, axis_band
from certify.bounds.core import (
    QUADRANTS,
    STATE,
    Affine,
    BoundMethod,
    Orthant,
    Phase,
    QuadrantBounds,
    box_phase,
    orthants,
    reach_rows,
    static_reach,
)
from certify.bounds.methods import (
    CAP_WEIGHTS,
    paper_bounds,
    phase_bounds,
    reaching_windows_bounds,
    tight_bounds,
    travel_capped_windows,
    unless_ideal,
    velocity_capped,
)
from certify.vocabulary import MethodName

Quadrant = Orthant

#: Every method assumes these; each adds its own.
COMMON_ASSUMPTIONS: tuple[str, ...] = (
    "orientation held at zero (ψ = θ = φ = 0) from start to set-point",
    "start at rest at the problem's start point",
    "axes that do not move start and stay on their sliding surfaces",
    "sliding-mode law of Eq. 15 with k_i = f_i/M_ii + η_i",
    "|d_j| ≤ f_j for all time",
    "set-points within the static workspace's reach {ν_i·p + a_i ≥ 0} of the start (cuts nothing "
    "certifiable) and the motion's depth range",
)
IDEAL_SLIDING = "ideal sliding: equivalent control on s = 0 (no chattering)"

METHOD_REGISTRY: dict[MethodName, BoundMethod] = {
    MethodName.PAPER: BoundMethod(
        MethodName.PAPER,
        "the seed paper's state ranges (Eq. 28), each substituted at its worst (Eqs. 36-41)",
        (*COMMON_ASSUMPTIONS, IDEAL_SLIDING),
        paper_bounds,
    ),
    MethodName.TIGHT: BoundMethod(
        MethodName.TIGHT,
        "bounds the force the cables carry, e = ẍ − d/m, not ẍ and d separately",
        COMMON_ASSUMPTIONS,
        tight_bounds,
        alternatives=tuple(velocity_capped(tight_bounds, w) for w in CAP_WEIGHTS),
    ),
    MethodName.PHASE: BoundMethod(
        MethodName.PHASE,
        "bounds reaching (near the start) and sliding (acceleration tied to the distance "
        "left, axes progressing together) separately, the worse kept per cable; per "
        "orthant never less than tight",
        COMMON_ASSUMPTIONS,
        phase_bounds,
        alternatives=(unless_ideal(tight_bounds), reaching_windows_bounds, travel_capped_windows,
                      *(velocity_capped(b, w) for b in (phase_bounds, tight_bounds)
                        for w in CAP_WEIGHTS)),
    ),
}


def assumptions_for(method: BoundMethod, switching_text: str) -> tuple[str, ...]:
    """A method's assumptions and the switching semantics its bounds cover."""
    if switching_text in method.assumptions:
        return method.assumptions
    return (*method.assumptions, switching_text)


def get_method(name: str) -> BoundMethod:
    """The bound method called ``name``."""
    try:
        return METHOD_REGISTRY[MethodName(name)]
    except ValueError:
        listed = ", ".join(repr(m.value) for m in METHOD_REGISTRY)
        raise ValueError(f"unknown bound method {name!r}; expected one of {listed}") from None


__all__ = [
    "COMMON_ASSUMPTIONS",
    "IDEAL_SLIDING",
    "METHOD_REGISTRY",
    "QUADRANTS",
    "STATE",
    "Affine",
    "Band",
    "BoundMethod",
    "Orthant",
    "Phase",
    "Quadrant",
    "QuadrantBounds",
    "assumptions_for",
    "axis_band",
    "box_phase",
    "get_method",
    "orthants",
    "paper_bounds",
    "phase_bounds",
    "reach_rows",
    "static_reach",
    "tight_bounds",
]
