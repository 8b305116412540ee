"""Soundness: no set-point a method certifies fails in adversarial simulation.

The simulator (:mod:`certify.simulate`) integrates the closed loop exactly
and tries corner, late-flip, random bang-bang and greedy disturbances; it is
an independent check of every bound method.  Set-points are drawn where a
bound can break: the certified vertices and edges (nudged 1e-7 m inward) and
random interior points, on Table I and on problems drawn at random, under the
switching semantics each method is asked to cover.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from certify.problem import (
    Controller,
    Disturbance,
    Motion,
    Problem,
    Robot,
    Switching,
    TensionLimits,
    load_problem,
)
from certify.sets import PlanarSet as CertifiedRegion
from certify.simulate import SimulationSettings, simulate
from certify.workspace import certified_set as certified_region

METHODS = ("paper", "tight", "phase")


def probe_points(region: CertifiedRegion, per_edge: int = 4, interior: int = 20,
                 seed: int = 0) -> np.ndarray:
    """Vertices and edge points of every piece nudged inward, plus random interior points."""
    rng = np.random.default_rng(seed)
    pts = []
    for piece in region.nonempty_pieces:
        V = piece.vertices
        centre = V.mean(axis=0)
        for i in range(len(V)):
            a, b = V[i], V[(i + 1) % len(V)]
            for t in np.linspace(0.0, 1.0, per_edge, endpoint=False):
                q = (1 - t) * a + t * b
                pts.append(q + 1e-7 * (centre - q) / max(np.linalg.norm(centre - q), 1e-12))
        w = rng.dirichlet(np.ones(len(V)), size=interior // max(len(region.pieces), 1) + 1)
        pts.extend(w @ V)
    pts = np.array(pts)
    assert region.contains_points(pts).all()
    return pts


def simulate_like(region: CertifiedRegion, pts: np.ndarray, **kw):
    """Simulate under the region's problem's own switching and minimum tension."""
    problem = region.problem
    return simulate(problem, pts, SimulationSettings.from_problem(problem, **kw))


def assert_sound(region: CertifiedRegion, pts: np.ndarray, **kw) -> None:
    result = simulate_like(region, pts, **kw)
    failed = ~result.safe
    limits = region.problem.tension_limits
    if limits.maximum is not None:
        failed |= result.max_tension > limits.maximum
    assert not failed.any(), (
        f"{region.method.name} certified {int(failed.sum())} set-points that fail: "
        f"{pts[failed][:3]} min tension {result.min_tension[failed][:3]}")


def random_problem(rng: np.random.Generator, *, lam: float | None = None) -> Problem:
    lam = float(rng.uniform(0.05, 1.0)) if lam is None else lam
    a = float(rng.uniform(0.3, 0.8))
    return Problem(
        name="random", source="drawn at random by the soundness tests",
        robot=Robot(float(rng.uniform(3.0, 30.0)), (0.5, 0.5, 1.0), a,
                    float(rng.uniform(0.05, 0.4)) * a, float(rng.uniform(9.0, 10.0))),
        controller=Controller((lam,) * 6, (float(rng.uniform(0.05, 0.6)),) * 6),
        disturbance=Disturbance((float(rng.uniform(0.0, 4.0)), float(rng.uniform(0.0, 4.0)),
                                 0.0)),
        motion=Motion("xy", (float(rng.uniform(-0.05, 0.05)), float(rng.uniform(-0.05, 0.05)),
                             float(rng.uniform(0.6, 1.6)))))


@pytest.mark.parametrize("force", [0, 3])
@pytest.mark.parametrize("method", METHODS)
def test_table1_certified_set_points_survive_adversarial_simulation(force: int,
                                                                     method: str) -> None:
    region = certified_region(load_problem(f"problems/acc2004-table1-xy-F{force}.toml"), method)
    assert_sound(region, probe_points(region))


@pytest.mark.parametrize("seed", range(6))
def test_random_problems_certified_set_points_survive(seed: int) -> None:
    problem = random_problem(np.random.default_rng(100 + seed))
    for method in METHODS:
        region = certified_region(problem, method)
        if region.area:
            assert_sound(region, probe_points(region, per_edge=3, interior=8, seed=seed))


def test_different_slopes_per_axis_stay_sound() -> None:
    """With λ_x ≠ λ_y the phase method drops its path coupling; still sound."""
    base = load_problem("problems/acc2004-table1-xy-F3.toml")
    problem = replace(base, controller=Controller((0.1, 0.25, 0.1, 0.1, 0.1, 0.1),
                                                  base.controller.reaching_rate))
    for method in METHODS:
        region = certified_region(problem, method)
        assert_sound(region, probe_points(region))


@pytest.mark.parametrize(("kind", "value"), [("boundary_layer", 0.05), ("sampled", 0.05)])
@pytest.mark.parametrize("method", ["tight", "phase"])
def test_chattering_semantics_are_covered(kind: str, value: float, method: str) -> None:
    """Under a boundary layer or sampled switching the methods widen their bounds;
    simulated under the same semantics, nothing certified fails."""
    rng = np.random.default_rng(7)
    problem = random_problem(rng, lam=0.5)
    switching = (Switching(kind, layer_width=value) if kind == "boundary_layer"
                 else Switching(kind, sample_time=value))
    region = certified_region(problem.with_switching(switching), method)
    assert region.area and region.area > 0
    assert_sound(region, probe_points(region, per_edge=3, interior=8))


@pytest.mark.parametrize("phi", [0.001, 0.01])
def test_table1_boundary_layer_phase_is_sound(phi: float) -> None:
    """The layer's late window (β within ±f once the entry swing has decayed) on
    Table I, F = 3 N: the certified boundary simulated under that layer, with the
    policies that hold s at the layer's edge (switch(±)), loses no tension."""
    problem = load_problem("problems/acc2004-table1-xy-F3.toml").with_switching(
        Switching("boundary_layer", layer_width=phi))
    region = certified_region(problem, "phase")
    settings = SimulationSettings.from_problem(problem)
    assert {"switch(+)", "switch(-)"} <= set(settings.resolve(problem).policies)
    assert_sound(region, probe_points(region, per_edge=3, interior=4))


@pytest.mark.parametrize("switching", [Switching("boundary_layer", layer_width=0.01),
                                       Switching("sampled", sample_time=0.005)])
def test_phase_is_never_smaller_than_tight_on_a_quadrant(switching: Switching) -> None:
    """Both bounds are sound under non-ideal switching; phase keeps, per quadrant, the
    piece that certifies more, so no quadrant of phase is smaller than tight's (the
    areas recomputed from the vertices by the shoelace formula)."""
    for force in (0, 3):
        problem = load_problem(f"problems/acc2004-table1-xy-F{force}.toml").with_switching(
            switching)
        tight, phase = certified_region(problem, "tight"), certified_region(problem, "phase")
        for a, b in zip(tight.pieces, phase.pieces, strict=True):
            assert shoelace_area(b.vertices) >= shoelace_area(a.vertices) * (1 - 1e-9)


def shoelace_area(V: np.ndarray) -> float:
    if len(V) < 3:
        return 0.0
    x, y = V[:, 0], V[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


@pytest.mark.parametrize("method", ["tight", "phase"])
def test_ideal_bounds_do_not_claim_chattering(method: str) -> None:
    """The ideal-sliding region is larger than the sampled one: the widening is real."""
    problem = load_problem("problems/acc2004-table1-xy-F3.toml")
    ideal = certified_region(problem, method).area
    sampled = certified_region(problem.with_switching(Switching("sampled", sample_time=0.01)),
                               method).area
    assert ideal is not None and sampled is not None
    assert sampled < ideal


@pytest.mark.parametrize("method", METHODS)
def test_tension_limits_hold_in_simulation(method: str) -> None:
    problem = replace(load_problem("problems/acc2004-table1-xy-F3.toml"),
                      tension_limits=TensionLimits(5.0, 40.0))
    region = certified_region(problem, method)
    unlimited = certified_region(replace(problem, tension_limits=TensionLimits()), method)
    assert region.area is not None and unlimited.area is not None
    assert 0 < region.area < unlimited.area
    assert_sound(region, probe_points(region))


def test_phase_is_nearly_tight_at_table1_f3() -> None:
    """Just outside the phase region, adversarial simulation finds failures along
    most rays: the bound is close to the truth, not merely sound."""
    region = certified_region(load_problem("problems/acc2004-table1-xy-F3.toml"), "phase")
    angles = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    shape = region.shape
    import shapely

    boundary = []
    for d in directions:
        ray = shapely.LineString([(0, 0), tuple(d * 1.0)])
        hit = shape.boundary.intersection(ray)
        pts = np.array(getattr(hit, "geoms", [hit])[0].coords)[0]
        boundary.append(pts)
    outside = np.array(boundary) * 1.03
    assert not region.contains_points(outside).any()
    result = simulate(region.problem, outside)
    assert (~result.safe).mean() >= 0.75


# --------------------------------------------------------------------------- other motions

def line_probes(region, per_side: int = 6) -> np.ndarray:
    """Interval ends nudged inward, and interior points, of a one-axis region."""
    pts = []
    for lo, hi in region.intervals:
        hi_f = hi if np.isfinite(hi) else lo + 5.0
        lo_f = lo if np.isfinite(lo) else hi_f - 5.0
        pts += [lo_f + 1e-7, hi_f - 1e-7, *np.linspace(lo_f, hi_f, per_side)[1:-1]]
    assert pts, "nothing certified: the test would be vacuous"
    return np.array(pts)[:, None]


def simulate_kind(problem: Problem, pts: np.ndarray):
    return simulate(problem, pts, SimulationSettings.from_problem(problem))


@pytest.mark.parametrize("kind", ["x", "y", "z"])
@pytest.mark.parametrize("method", METHODS)
def test_one_axis_certified_set_points_survive(kind: str, method: str) -> None:
    base = load_problem(f"problems/acc2004-table1-{kind}-F3.toml")
    # Disturb every axis: held axes too.
    problem = replace(base, disturbance=Disturbance((2.0, 3.0, 2.5)))
    from certify.workspace import certified_set

    region = certified_set(problem, method)
    pts = line_probes(region)
    assert region.contains_points(pts).all()
    result = simulate_kind(problem, pts)
    assert result.safe.all(), pts[~result.safe]


@pytest.mark.parametrize(("kind", "value"), [("boundary_layer", 0.05), ("sampled", 0.05)])
@pytest.mark.parametrize("axis", ["y", "z"])
def test_one_axis_chattering_is_covered(kind: str, value: float, axis: str) -> None:
    base = load_problem(f"problems/acc2004-table1-{axis}-F3.toml")
    problem = replace(base, controller=Controller((0.5,) * 6, (0.3,) * 6),
                      disturbance=Disturbance((1.0, 2.0, 2.0)),
                      motion=replace(base.motion, depth_range=(0.3, 3.0)))
    switching = (Switching(kind, layer_width=value) if kind == "boundary_layer"
                 else Switching(kind, sample_time=value))
    from certify.workspace import certified_set

    problem = problem.with_switching(switching)
    for method in ("tight", "phase"):
        region = certified_set(problem, method)
        pts = line_probes(region)
        result = simulate_kind(problem, pts)
        assert result.safe.all(), (method, pts[~result.safe])


@pytest.mark.parametrize("method", METHODS)
def test_xyz_certified_set_points_survive(method: str) -> None:
    base = load_problem("problems/acc2004-table1-xyz-F0.toml")
    problem = replace(base, disturbance=Disturbance((2.0, 1.0, 2.0)))
    from certify.workspace import certified_set

    region = certified_set(problem, method)
    pts = []
    for depth in (0.6, 1.0, 1.4, 1.9):
        sl = region.slice(depth)
        for piece in sl.nonempty_pieces:
            V = piece.vertices
            centre = V.mean(axis=0)
            for v in V:
                q = v + 1e-7 * (centre - v) / np.linalg.norm(centre - v)
                pts.append([q[0], q[1], depth])
    pts = np.array(pts)
    assert region.contains_points(pts).all()
    result = simulate_kind(problem, pts)
    assert result.safe.all(), pts[~result.safe]


def test_z_tension_limits_hold_in_simulation() -> None:
    base = load_problem("problems/acc2004-table1-z-F3.toml")
    problem = replace(base, tension_limits=TensionLimits(12.0, 30.0),
                      motion=replace(base.motion, depth_range=(0.3, 4.0)))
    from certify.workspace import certified_set

    for method in METHODS:
        region = certified_set(problem, method)
        pts = line_probes(region)
        result = simulate_kind(problem, pts)
        assert result.safe.all() and (result.max_tension <= 30.0).all(), method


@pytest.mark.parametrize("period", [0.01, pytest.param(0.005, marks=pytest.mark.slow)])
def test_sampled_overshoot_holds_against_the_drift_adversary(period: float) -> None:
    """The sampled band's overshoot m̄/λ + C (the mean of s, not its peak s_T) holds
    against the policies that push the mean of s up (drift) and down, simulated; and the
    drift adversary reaches more than 80 % of it, against about 60 % for a constant
    disturbance: the bound is nearly attained."""
    from certify.bounds import axis_band, static_reach
    from certify.simulate import trajectory

    problem = load_problem("problems/acc2004-table1-xy-F3.toml").with_switching(
        Switching("sampled", sample_time=period))
    target = np.array([0.05, 0.04])
    reach = static_reach(problem, (1, 1))
    band = axis_band(problem, 0, float(reach[0]))
    assert band.overshoot < 0.75 * (band.speed / 2) / problem.controller.surface_slope[0]
    reached = {}
    for policy in ("drift(+,+)", "drift(-,-)", "corner(+,+)", "corner(-,-)"):
        settings = SimulationSettings.from_problem(problem, policies=(policy,))
        run = trajectory(problem, target, policy, settings)
        window = run.times <= settings.resolve(problem).horizon
        past = run.position_xyz[window, 0] - target[0]          # u = x − x_d (σ = +1)
        assert past.max() <= band.overshoot + 1e-9, policy
        behind = problem.motion.start[0] - run.position_xyz[window, 0]
        assert behind.max() <= band.undershoot + 1e-9, policy
        reached[policy] = past.max()
    assert reached["drift(+,+)"] > 0.8 * band.overshoot
    assert reached["corner(+,+)"] < 0.7 * band.overshoot


FAST_Z = Controller((0.1, 0.1, 2.0, 0.1, 0.1, 0.1), (0.1, 0.1, 6.0, 0.1, 0.1, 0.1))


@pytest.mark.parametrize("controller", [None, FAST_Z], ids=["table1", "fast-z"])
def test_vertical_reach_is_tight_and_sound(controller: Controller | None) -> None:
    """Vertical motion, F = (3, 3, 3) N: the reaching windows pair σe_z = k_z only with
    depths near the start, so phase certifies at least 0.98 of the simulated-safe
    downward reach (was 0.37 with λ_z = 2, η_z = 6), and its deepest certified
    set-point survives the adversarial simulation."""
    from certify.simulate import simulated_safe_interval
    from certify.workspace import certified_set

    base = load_problem("problems/acc2004-table1-z-F3.toml")
    problem = replace(base, disturbance=Disturbance((3.0, 3.0, 3.0)),
                      controller=controller or base.controller)
    region = certified_set(problem, "phase")
    (_, hi), = region.intervals
    start = problem.motion.start[2]
    safe = simulated_safe_interval(problem, max_distance=(0.999, 8.0))
    safe_reach = safe.upper - start
    assert hi - start >= 0.98 * safe_reach, (hi, safe.upper)
    result = simulate_kind(problem, np.array([[hi - 1e-7], [0.5 * (start + hi)]]))
    assert result.safe.all()


def test_large_gain_reaching_windows_are_sound() -> None:
    """λ = 3, η = 1, F = 2 N (λT̄ ≈ 2.5, where phase's wedge is off): the reaching windows
    certify more than tight (at least 3x), and nothing they certify fails."""
    base = load_problem("problems/acc2004-table1-xy-F3.toml")
    problem = replace(base, controller=Controller((3.0,) * 6, (1.0,) * 6),
                      disturbance=Disturbance((2.0, 2.0, 0.0)))
    phase, tight = certified_region(problem, "phase"), certified_region(problem, "tight")
    assert phase.area > 3 * tight.area
    assert_sound(phase, probe_points(phase, per_edge=3, interior=8))
