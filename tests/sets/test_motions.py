"""One-axis (x, y, z) and x-y-z motions.

Reference values: the paper's Eq. 33 (vertical motion), single-axis forms of
its substitution derived by hand below, and brute force over the corners of
the paper's state box in the 6x6 statics for x-y-z set-points.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from certify.problem import Disturbance, load_problem
from certify.queries import contains, largest_box, margin, max_eta, region_summary
from certify.robot import tensions_numeric
from certify.shapes import Box
from certify.vocabulary import Status
from certify.workspace import certified_set

S3 = np.sqrt(3.0)
M, G_, A_, LAM, ETA, Z0 = 11.68, 9.81, 0.4728, 0.1, 0.1, 1.0


def paper_axis_limit(offset: float, force: float) -> float:
    """The paper's substitution for motion along one axis, by hand: the binding
    cable has n·u = −c along the motion (c = 2 for y, √3 for x), giving
    c·z(η_M + f) ≤ (a − c·d) g with η_M = 2f + η, i.e.
    d ≤ a/c − z(3f + η)/g."""
    f = force / M
    return A_ / offset - Z0 * (3 * f + ETA) / G_


@pytest.mark.parametrize(("axis", "offset"), [("x", S3), ("y", 2.0)])
@pytest.mark.parametrize("force", [0, 3])
def test_single_axis_intervals_are_the_hand_derived_paper_limits(axis: str, offset: float,
                                                                 force: int) -> None:
    region = certified_set(load_problem(f"problems/acc2004-table1-{axis}-F{force}.toml"))
    limit = paper_axis_limit(offset, force)
    assert region.status is Status.CERTIFIED
    assert len(region.intervals) == 1
    lo, hi = region.intervals[0]
    assert hi == pytest.approx(limit, rel=1e-9)
    assert lo == pytest.approx(-limit, rel=1e-9)


def test_y_motion_upper_bound_equals_xy_upper_bound_without_disturbance() -> None:
    """The paper's remark on Fig. 3: without disturbance the y-motion bound is the
    x-y motion's (Eq. 37 at F = 0)."""
    y = certified_set(load_problem("problems/acc2004-table1-y-F0.toml")).intervals[0][1]
    xy = certified_set(load_problem("problems/acc2004-table1-xy-F0.toml"))
    top = max(v[1] for p in xy.nonempty_pieces for v in p.vertices)
    assert y == pytest.approx(top, rel=1e-9)


@pytest.mark.parametrize("force", [0.0, 3.0])
def test_eq33_any_depth_when_eta_below_g_minus_3f_over_m(force: float) -> None:
    problem = load_problem("problems/acc2004-table1-z-F3.toml")
    problem = replace(problem, disturbance=Disturbance((0.0, 0.0, force)))
    limit = G_ - 3 * force / M
    deep = Box(((1.0, 50.0),))
    below = certified_set(problem.with_reaching_rate(0.999 * limit))
    assert below.pieces[0].interval == (pytest.approx(1.0), np.inf)
    assert contains(below, deep).certified
    above = certified_set(problem.with_reaching_rate(1.001 * limit))
    assert above.pieces[0].is_empty
    answer = max_eta(certified_set(problem), Box(((1.0, 3.0),)))
    assert answer.eta == pytest.approx(limit, rel=1e-8)


def test_downward_z_region_is_unbounded_and_reported_so() -> None:
    answer = region_summary(load_problem("problems/acc2004-table1-z-F0.toml"))
    assert answer.status is Status.UNBOUNDED
    assert answer.to_dict()["area"] is None
    assert largest_box(answer.region).status is Status.UNBOUNDED


def test_z_margin_is_the_closed_form_tension() -> None:
    """Pure z motion from the origin: all N_i = a G, t_i = m q_i G/(6 z); the bound
    over a depth interval pairs G's minimum (paper: g − 3f − η) with q/z's minimum."""
    problem = load_problem("problems/acc2004-table1-z-F3.toml")
    answer = margin(problem, Box(((1.0, 2.0),)))
    f = 3.0 / M
    G_min = G_ - 3 * f - ETA
    # q/z is smallest at the deepest point: q² = h² + z², h the anchor offset.
    from certify.robot import cable_offsets

    h = np.linalg.norm(cable_offsets(problem.robot)[:, :2], axis=1)
    ratio = np.sqrt(1 + (h / 2.0) ** 2)
    assert answer.min_tension == pytest.approx(float(np.min(M * ratio * G_min / 6)), rel=1e-9)


# --------------------------------------------------------------------------- x-y-z

def paper_corners_3d(problem, p: np.ndarray):
    """Every corner of the paper's Eq. 28 box per axis for an x-y-z set-point."""
    per_axis = []
    for j in range(3):
        x0, xd = problem.motion.start[j], p[j]
        f = problem.disturbance.force[j] / M
        eta_max = 2 * f + ETA
        toward = LAM**2 * (x0 - xd)
        acc = (toward, eta_max) if xd >= x0 else (-eta_max, toward)
        per_axis.append([(x, a, d) for x in (x0, xd) for a in acc for d in (-f, f)])
    return itertools.product(*per_axis)


def brute_force_3d(problem, p: np.ndarray) -> bool:
    for (x, ax, dx), (y, ay, dy), (z, az, dz) in paper_corners_3d(problem, p):
        force = M * np.array([ax - dx, ay - dy, az - dz - G_])
        if np.min(tensions_numeric(problem.robot, np.array([x, y, z]), force)) < -1e-9:
            return False
    return True


def test_xyz_membership_matches_brute_force_statics() -> None:
    problem = load_problem("problems/acc2004-table1-xyz-F0.toml")
    problem = replace(problem, disturbance=Disturbance((1.0, 2.0, 1.5)))
    region = certified_set(problem)
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(-0.25, 0.25, 60), rng.uniform(-0.25, 0.25, 60),
                           rng.uniform(0.6, 1.9, 60)])
    got = region.contains_points(pts)
    want = np.array([brute_force_3d(problem, p) for p in pts])
    assert 8 < got.sum() < len(pts)
    assert np.array_equal(got, want)


def test_xyz_slice_area_shrinks_with_depth_for_the_paper_method() -> None:
    """Fig. 5's reading: the feasible x-y area decreases with increasing z."""
    region = certified_set(load_problem("problems/acc2004-table1-xyz-F0.toml"))
    areas = [region.slice(z).area for z in (1.2, 1.5, 1.8)]
    assert areas[0] > areas[1] > areas[2] > 0


@pytest.mark.parametrize("method", ["paper", "phase"])
def test_xyz_box_certification_agrees_with_dense_sampling(method: str) -> None:
    region = certified_set(load_problem("problems/acc2004-table1-xyz-F0.toml"), method)
    inside = Box(((0.0, 0.08), (-0.05, 0.1), (0.9, 1.6)))
    assert contains(region, inside).certified
    axes = [np.linspace(lo, hi, 9) for lo, hi in inside.bounds]
    grid = np.stack(np.meshgrid(*axes), -1).reshape(-1, 3)
    assert region.contains_points(grid).all()
    outside = Box(((0.0, 0.3), (0.0, 0.2), (0.9, 1.6)))
    assert not contains(region, outside).certified
    axes = [np.linspace(lo, hi, 9) for lo, hi in outside.bounds]
    grid = np.stack(np.meshgrid(*axes), -1).reshape(-1, 3)
    assert not region.contains_points(grid).all()


@pytest.mark.slow
def test_largest_xyz_box_is_certified_and_beats_a_grid_search() -> None:
    region = certified_set(load_problem("problems/acc2004-table1-xyz-F0.toml"))
    answer = largest_box(region)
    assert answer.status is Status.CERTIFIED and answer.check()
    # A symmetric box about the start's x-y over the full depth range, grown by grid.
    best = 0.0
    for half_x in np.linspace(0.02, 0.2, 10):
        for half_y in np.linspace(0.02, 0.25, 10):
            box = Box(((-half_x, half_x), (-half_y, half_y), (0.5, 2.0)))
            if contains(region, box).certified:
                best = max(best, 4 * half_x * half_y * 1.5)
    assert answer.area >= best - 1e-9


@pytest.mark.parametrize("method", ["tight", "phase"])
def test_vertical_tight_limit_is_g_minus_f_and_exact_in_simulation(method: str) -> None:
    """tight/phase certify downward motion up to η = g − F_z/m (e = σk at the start);
    just above it the closed loop loses tension at once: the bound is exact."""
    from certify.simulate import simulate

    problem = load_problem("problems/acc2004-table1-z-F3.toml").with_method(method)
    limit = G_ - 3.0 / M
    answer = max_eta(certified_set(problem), Box(((1.0, 3.0),)))
    assert answer.eta == pytest.approx(limit, rel=1e-8)
    pts = np.array([[1.5], [2.5]])
    assert simulate(problem.with_reaching_rate(0.999 * limit), pts).safe.all()
    assert not simulate(problem.with_reaching_rate(1.01 * limit), pts).safe.any()
