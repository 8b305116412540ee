"""What a simulation returns: worst tensions of a batch, one trajectory, safe-set estimates.

Every class here is a frozen record of arrays; none computes anything beyond
selecting columns.  :class:`SimulationResult` is returned by
:func:`certify.simulate.simulate`, :class:`Trajectory` by
:func:`certify.simulate.trajectory`, :class:`SafeBoundary` and
:class:`SafeInterval` by the safe-set searches of :mod:`certify.simulate.safe_set`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from certify.problem import MOTIONS

#: Modelling assumptions every result carries (termination ``"settled"``).
ASSUMPTIONS: tuple[str, ...] = (
    "orientation held at zero (psi = theta = phi = 0) throughout",
    "start at rest at problem.motion.start; axes that do not move have x_d = x_0 (they start "
    "on their sliding surface) and are held by the same law",
    "the control law cancels the dynamics exactly (known m, g; M = diag(m, m, m, I))",
    "cables deliver exactly the commanded wrench: e = (a_cmd_x, a_cmd_y) horizontally, "
    "G = g - a_cmd_z vertically, zero moment",
    "disturbance: force on x, y and z, |d_j| <= F_j, piecewise constant on the simulation "
    "grid (the two-sign x-y policy names corner(±,±) and late_flip(±,±;...) set d_z = 0)",
    "k_j = F_j/m + eta_j (paper Eqs. 16, 20)",
    "the policies act over [0, horizon] (default 6/min(lambda) over the moving axes); after "
    "it each holds the disturbance it applies at the horizon, and the run goes on until the "
    "remaining transient cannot move a tension extreme by more than the tolerance (ideal, "
    "boundary layer: proved on the exponential envelope, the limit t → ∞ included; "
    "sampled: the envelope of the decaying drift, the chattering is sampled, not proved)",
    "a simulation can only exhibit failures: 'safe' means no failure found for the "
    "policies tried",
)

#: The assumptions of termination ``"horizon"``: tensions judged over [0, horizon] only.
HORIZON_ASSUMPTIONS: tuple[str, ...] = (
    *ASSUMPTIONS[:6],
    "tensions are judged over [0, horizon] only (default horizon 6/min(lambda) over the "
    "moving axes); the motion after it is not looked at",
    ASSUMPTIONS[-1],
)


@dataclass(frozen=True)
class SimulationResult:
    """Worst tensions seen in closed-loop simulations of a batch of set-points.

    Attributes
    ----------
    set_points : ndarray (n, d)
        The set-points, one coordinate per moving axis (``axes``) (m).
    min_tension : ndarray (n,)
        Smallest tension over cables, time (the limit t → ∞ included) and policies (N).
    cable : ndarray (n,) of int
        1-based number of the cable attaining ``min_tension``.
    time : ndarray (n,)
        Time at which it is attained (s); ``inf`` when it is the limit t → ∞ (the
        static tension at the final rest or steady offset).
    policy : tuple of n str
        Name of the policy attaining it.
    max_tension, max_cable, max_time, max_policy
        The same for the largest tension (N, 1-based cable, s, name).
    safe : ndarray (n,) of bool
        No failure found: ``min_tension >= threshold`` up to the rounding of the
        evaluation, 1e-12 × max(1 N, the largest tension) (``certify.simulate.api.ROUNDING``;
        at rest exactly on the edge of the statically feasible set a tension is exactly
        0 and evaluates to about ±1e-14 N).
    policy_min_tension, policy_max_tension : ndarray (n, n_policies)
        The extremes per policy (N).
    terminal_min_tension : ndarray (n, n_policies)
        Smallest cable tension of the limit t → ∞ per policy, from the statics at the
        final state under the disturbance the policy holds after the horizon (N); NaN
        where there is no closed form (``"sampled"``, or termination ``"horizon"``).
    stop_time : ndarray (n, n_policies)
        When each run stopped (s): where the termination rule held, ``max_time``, or
        the horizon for termination ``"horizon"``.
    settled : ndarray (n, n_policies) of bool
        The termination rule held (False: stopped at ``max_time``, or at the horizon).
    semantics : str
        ``"ideal"``, ``"boundary_layer"`` or ``"sampled"`` (with its parameter in
        :attr:`semantics_description`).
    layer_width, sample_time : float or None
        φ (m/s) of ``"boundary_layer"``, T (s) of ``"sampled"``; None otherwise.
    horizon : float
        End of the window in which the policies act (s).
    termination : str
        ``"settled"`` or ``"horizon"`` (:class:`~certify.simulate.SimulationSettings`).
    tension_tolerance : float
        How much the remaining transient may still move an extreme when a run stops (N).
    max_time : float
        Cap of every run (s).
    policies : tuple of str
        Names of the policies tried, the columns of the per-policy arrays.
    seed : int
        Seed of the random policies.
    threshold : float
        A tension below this is a failure (N).
    n_steps : int
        Number of exact integration steps of the policy window.
    decision_interval : float
        Interval between decision instants of the random policies (s).
    refine : int
        Uniform offsets per step in the refinement of each extreme.
    assumptions : tuple of str
        Modelling assumptions of the simulation.
    kind : str
        The motion kind (``problem.motion.kind``): the columns of ``set_points``
        are the axes :attr:`axes`.
    """

    set_points: np.ndarray
    min_tension: np.ndarray
    cable: np.ndarray
    time: np.ndarray
    policy: tuple[str, ...]
    max_tension: np.ndarray
    max_cable: np.ndarray
    max_time: np.ndarray
    max_policy: tuple[str, ...]
    safe: np.ndarray
    policy_min_tension: np.ndarray
    policy_max_tension: np.ndarray
    terminal_min_tension: np.ndarray
    stop_time: np.ndarray
    settled: np.ndarray
    semantics: str
    layer_width: float | None
    sample_time: float | None
    horizon: float
    termination: str
    tension_tolerance: float
    time_cap: float
    policies: tuple[str, ...]
    seed: int
    threshold: float
    n_steps: int
    decision_interval: float
    refine: int
    assumptions: tuple[str, ...] = ASSUMPTIONS
    kind: str = "xy"

    @property
    def axes(self) -> tuple[int, ...]:
        """The moving axes (0, 1, 2 = x, y, z), the columns of ``set_points``."""
        return MOTIONS[self.kind]

    @property
    def semantics_description(self) -> str:
        """The semantics with its parameter, e.g. ``"sampled (T = 0.01 s)"``."""
        return describe_semantics(self.semantics, self.layer_width, self.sample_time)


def describe_semantics(semantics: str, layer_width: float | None,
                       sample_time: float | None) -> str:
    """``"ideal sliding (...)"``, ``"boundary_layer (phi = φ m/s)"`` or ``"sampled (T = T s)"``."""
    if semantics == "boundary_layer":
        return f"boundary_layer (phi = {layer_width:g} m/s)"
    if semantics == "sampled":
        return f"sampled (T = {sample_time:g} s)"
    return "ideal sliding (equivalent control on s = 0)"


@dataclass(frozen=True)
class Trajectory:
    """One closed-loop run sampled at given times (for inspection, plots and tests).

    The ``*_xyz`` arrays hold all three axes (x, y, z); the properties without the
    suffix (``position``, ``velocity``, ``command``, ``disturbance``, ``surface``,
    ``reaching_time``) select the moving axes, in set-point order (for x-y motion
    the (x, y) columns).

    Attributes
    ----------
    times : ndarray (T,)
        Sample times (s); at a discontinuity of a_cmd the value after it is given.
    position_xyz, velocity_xyz : ndarray (T, 3)
        (x, y, z) (m) and (ẋ, ẏ, ż) (m/s).
    command_xyz : ndarray (T, 3)
        a_cmd per axis (m/s^2): the cables supply e = (a_cmd,x, a_cmd,y) and
        G = g − a_cmd,z per unit mass.
    disturbance_xyz : ndarray (T, 3)
        (d_x, d_y, d_z) (N).
    surface_xyz : ndarray (T, 3)
        s per axis (m/s).
    tension : ndarray (T, 6)
        Cable tensions (N).
    reaching_time_xyz : ndarray (3,)
        Per axis: ideal, the instant s reaches 0; boundary layer, the instant
        |s| reaches φ; sampled, the first sample instant at which sgn(s) differs
        from its initial sign.  NaN if it does not happen within the run (or
        s starts at 0, then 0: every held axis).
    terminal_position_xyz, terminal_command_xyz : ndarray (3,)
        The limit t → ∞ under the disturbance held after the horizon: the set-point
        (ideal) or its steady offset (boundary layer), and a_cmd = −d/m; NaN without
        a closed form (sampled, termination ``"horizon"``).
    terminal_tension : ndarray (6,)
        The cable tensions of that limit, from the statics (N); NaN likewise.
    stop_time : float
        When the run stopped by its termination rule (s), or the last of ``times`` if
        that came first; the run is integrated as far as ``times`` reach.
    settled : bool
        The termination rule held by then (False: stopped at the time cap, the horizon,
        or the last time asked for).
    policy, semantics : str
    layer_width, sample_time : float or None
    horizon : float
        End of the window in which the policy acts (s).
    kind : str
        The motion kind; :attr:`axes` are its moving axes.
    """

    times: np.ndarray
    position_xyz: np.ndarray
    velocity_xyz: np.ndarray
    command_xyz: np.ndarray
    disturbance_xyz: np.ndarray
    surface_xyz: np.ndarray
    tension: np.ndarray
    reaching_time_xyz: np.ndarray
    terminal_position_xyz: np.ndarray
    terminal_command_xyz: np.ndarray
    terminal_tension: np.ndarray
    stop_time: float
    settled: bool
    policy: str
    semantics: str
    layer_width: float | None
    sample_time: float | None
    horizon: float
    kind: str = "xy"

    @property
    def axes(self) -> tuple[int, ...]:
        """The moving axes (0, 1, 2 = x, y, z)."""
        return MOTIONS[self.kind]

    def _moving(self, values: np.ndarray) -> np.ndarray:
        return values[..., list(self.axes)]

    @property
    def position(self) -> np.ndarray:
        """(T, d): the moving axes' positions (m)."""
        return self._moving(self.position_xyz)

    @property
    def velocity(self) -> np.ndarray:
        """(T, d): the moving axes' velocities (m/s)."""
        return self._moving(self.velocity_xyz)

    @property
    def command(self) -> np.ndarray:
        """(T, d): the moving axes' a_cmd (m/s^2)."""
        return self._moving(self.command_xyz)

    @property
    def disturbance(self) -> np.ndarray:
        """(T, d): the moving axes' disturbances (N)."""
        return self._moving(self.disturbance_xyz)

    @property
    def surface(self) -> np.ndarray:
        """(T, d): the moving axes' s (m/s)."""
        return self._moving(self.surface_xyz)

    @property
    def reaching_time(self) -> np.ndarray:
        """(d,): the moving axes' reaching times (s)."""
        return self._moving(self.reaching_time_xyz)


@dataclass(frozen=True)
class SafeBoundary:
    """Star-shaped estimate of the simulated-safe set of set-points about the start.

    For ``"xy"`` motion the set-points are (x, y) at the start depth; for ``"xyz"``
    the slice (x, y, ``depth``).  p0 below is the start's (x0, y0).

    Attributes
    ----------
    angles : ndarray (n_rays,)
        Ray directions θ (rad).
    radii : ndarray (n_rays,)
        Estimated distance r at which p0 + r(cos θ, sin θ) first fails (m);
        ``r_max`` for rays that never fail within it.
    vertices : ndarray (n_rays, 2)
        p0 + radii (cos θ, sin θ), the (x, y) of the boundary (m).
    area : float
        Shoelace area of the polygon of ``vertices`` (m^2).
    never_fails : ndarray (n_rays,) of bool
        The ray's set-point at ``r_max`` is still safe: its radius is a floor.
    start_fails : bool
        The centre (x0, y0) (at ``depth`` for ``"xyz"``) fails (then every radius is 0).
    r_max : float
        Cap of the radius search (m).
    tolerance : float
        Bracket width at which bisection stops (m).
    method : str
        How the boundary was estimated.
    star_shaped_assumption : str
        The assumption the bisection rests on.
    star_violations : ndarray (n_rays,) of bool
        A set-point at 0.2, 0.4, 0.6, 0.8 or 0.95 of the ray's radius fails: the
        assumption is violated there (the radius is then not meaningful).
    safe_side, fail_side : SimulationResult
        Simulations of the final bracket ends on every ray: the safe end (the
        vertices) and the failing end (for ``never_fails`` rays both are at r_max
        and safe).
    depth : float
        The depth z of the slice (m): the start depth for ``"xy"``.
    """

    angles: np.ndarray
    radii: np.ndarray
    vertices: np.ndarray
    area: float
    never_fails: np.ndarray
    start_fails: bool
    r_max: float
    tolerance: float
    method: str
    star_shaped_assumption: str
    star_violations: np.ndarray
    safe_side: SimulationResult
    fail_side: SimulationResult
    depth: float


@dataclass(frozen=True)
class SafeInterval:
    """Interval estimate of the simulated-safe set-points of a one-axis motion.

    The set-points x_d on the moving axis (``axis``) are bisected, separately in the
    + and the − direction from the start, to where they first fail.

    Attributes
    ----------
    axis : int
        The moving axis (0, 1, 2 = x, y, z); ``axis_name`` is "x", "y" or "z".
    start : float
        The start's coordinate on that axis (m).
    lower, upper : float
        The safe ends of the final brackets below and above the start (m); the caps
        for sides that never fail.
    length : float
        upper − lower (m).
    lower_never_fails, upper_never_fails : bool
        That side's set-point at its cap is still safe: its end is a floor.
    start_fails : bool
        The start itself fails (then lower = upper = start).
    lower_cap, upper_cap : float
        Where the search of each side is capped (set-point coordinates, m).
    lower_fail, upper_fail : float
        The failing ends of the final brackets (the caps for sides that never fail).
    tolerance : float
        Bracket width at which bisection stops (m).
    method : str
        How the interval was estimated.
    interval_assumption : str
        The assumption the bisection rests on.
    interval_violations : ndarray (2,) of bool
        (lower side, upper side): a set-point at 0.2, 0.4, 0.6, 0.8 or 0.95 of the
        side's distance fails, so the assumption is violated there.
    safe_side, fail_side : SimulationResult
        Simulations of (lower, upper) and of (lower_fail, upper_fail).
    """

    axis: int
    axis_name: str
    start: float
    lower: float
    upper: float
    length: float
    lower_never_fails: bool
    upper_never_fails: bool
    start_fails: bool
    lower_cap: float
    upper_cap: float
    lower_fail: float
    upper_fail: float
    tolerance: float
    method: str
    interval_assumption: str
    interval_violations: np.ndarray
    safe_side: SimulationResult
    fail_side: SimulationResult
