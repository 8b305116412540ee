"""Tests of certify.simulate against independent references.

References used: scipy.integrate.solve_ivp of the same closed loop (with event
detection for ideal sliding), the paper's closed forms (Eqs. 24, 26 and 33), the
6x6 statics ``robot.tensions_numeric`` (independent of the closed-form tensions
the simulator uses) and shapely's polygon area.  The x-y tests come first; the
tests of the other motion kinds (x, y, z, x-y-z, vertical disturbance) follow.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from factories import slow_after
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from shapely.geometry import Polygon

from certify.errors import CertifyError, SimulationError
from certify.problem import Disturbance, Motion, Switching, TensionLimits, load_problem
from certify.robot import tensions_closed_form, tensions_numeric
from certify.simulate import (
    ASSUMPTIONS,
    SEMANTICS,
    SimulationSettings,
    default_policies,
    simulate,
    simulated_safe_boundary,
    simulated_safe_interval,
    trajectory,
)

ROOT = Path(__file__).resolve().parents[2]
F0 = load_problem(ROOT / "problems" / "acc2004-table1-xy-F0.toml")
F3 = load_problem(ROOT / "problems" / "acc2004-table1-xy-F3.toml")
#: λ_x ≠ λ_y bends the sliding path, so tension minima fall inside the horizon.
BENT = replace(F3, controller=replace(F3.controller,
                                      surface_slope=(0.1, 1.0, 0.1, 0.1, 0.1, 0.1),
                                      reaching_rate=(0.5,) * 6))

CORNERS = ("corner(+,+)", "corner(+,-)", "corner(-,+)", "corner(-,-)")
#: Settings from a problem's own switching and minimum tension, with overrides.
S = SimulationSettings.from_problem


# ----------------------------------------------------------------- independent reference


def _signs(policy: str) -> np.ndarray:
    inner = policy[policy.index("(") + 1:policy.index(")")].split(";")[0]
    return np.array([1.0 if c == "+" else -1.0 for c in inner.split(",")])


class Reference:
    """solve_ivp of the closed loop, axis by axis (the law decouples the axes).

    ``switches``: times at which the disturbance (d_x, d_y) changes; ``values``: the
    disturbance on each of the len(switches) + 1 intervals (N).
    """

    def __init__(self, problem, set_point, semantics, switches=(), values=None, *,
                 phi=None, T=None, horizon=None):
        self.p = problem
        r = problem.robot
        self.m, self.g, self.z = r.mass, r.gravity, problem.motion.depth
        self.lam = np.array(problem.controller.surface_slope[:2])
        F = np.array(problem.disturbance.force[:2])
        self.k = F / self.m + np.array(problem.controller.reaching_rate[:2])
        self.pd = np.asarray(set_point, float)
        self.x0 = np.array(problem.motion.start[:2])
        self.H = 6.0 / self.lam.min() if horizon is None else horizon
        self.switches = np.asarray(switches, float)
        self.values = np.asarray(values, float).reshape(-1, 2)
        self.sem, self.phi, self.T = semantics, phi, T
        self.pieces = [self._axis(j) for j in range(2)]

    def d(self, t, j):
        return self.values[np.searchsorted(self.switches, t, side="right"), j]

    def _axis(self, j):
        lam, k, m, xd = self.lam[j], self.k[j], self.m, self.pd[j]
        edges = np.concatenate([[0.0], self.switches, [self.H]])
        pieces = []  # (t0, t1, dense solution, kind, held command or sign)
        y = np.array([self.x0[j], 0.0])
        opts = {"rtol": 1e-12, "atol": 1e-14, "dense_output": True}
        if self.sem == "sampled":
            n = round(self.H / self.T)
            for i in range(n):
                t0, t1 = i * self.T, (i + 1) * self.T
                s = y[1] + lam * (y[0] - xd)
                a = -lam * y[1] - k * np.sign(s)
                d = self.d(t0, j)
                sol = solve_ivp(lambda t, w, a=a, d=d: [w[1], a + d / m], (t0, t1), y, **opts)
                pieces.append((t0, t1, sol.sol, "held", a))
                y = sol.y[:, -1]
            return pieces
        sliding = False
        for t0, t1 in itertools.pairwise(edges):
            d = self.d(0.5 * (t0 + t1), j)
            while t0 < t1:
                if self.sem == "boundary_layer":
                    def rhs(t, w, d=d):
                        s = w[1] + lam * (w[0] - xd)
                        return [w[1], -lam * w[1] - k * np.clip(s / self.phi, -1, 1) + d / m]
                    sol = solve_ivp(rhs, (t0, t1), y, method="DOP853", max_step=0.01, **opts)
                    pieces.append((t0, t1, sol.sol, "layer", 0.0))
                    y, t0 = sol.y[:, -1], t1
                elif sliding:  # equivalent control: a = -λẋ - d/m, so ẍ = -λẋ
                    sol = solve_ivp(lambda t, w: [w[1], -lam * w[1]], (t0, t1), y, **opts)
                    pieces.append((t0, t1, sol.sol, "slide", d))
                    y, t0 = sol.y[:, -1], t1
                else:
                    sg = np.sign(y[1] + lam * (y[0] - xd))
                    if sg == 0:
                        sliding = True
                        continue

                    def event(t, w):
                        return w[1] + lam * (w[0] - xd)
                    event.terminal = True
                    sol = solve_ivp(lambda t, w, sg=sg, d=d: [w[1], -lam * w[1] - k * sg + d / m],
                                    (t0, t1), y, events=event, **opts)
                    end = sol.t_events[0][0] if sol.t_events[0].size else t1
                    pieces.append((t0, end, sol.sol, "reach", sg))
                    y, t0 = sol.sol(end), end
                    if sol.t_events[0].size:
                        sliding = True
                        y[1] = -lam * (y[0] - xd)  # exactly on s = 0
        return pieces

    def reaching_time(self, j):
        for t0, _, _, kind, _ in self.pieces[j]:
            if kind == "slide":
                return t0
        return math.nan

    def state(self, t, j, side="right"):
        """x, ẋ, a_cmd of axis j at t (the limit from ``side`` at a discontinuity)."""
        pieces = self.pieces[j]
        i = 0
        for i, piece in enumerate(pieces):  # noqa: B007 - i is used after the loop
            if (t < piece[1]) if side == "right" else (t <= piece[1]):
                break
        t0, t1, sol, kind, par = pieces[i]
        x, v = sol(min(max(t, t0), t1))
        lam, k = self.lam[j], self.k[j]
        if kind == "held":
            a = par
        elif kind == "slide":
            a = -lam * v - self.d(t if side == "right" else t - 1e-12, j) / self.m
        elif kind == "reach":
            a = -lam * v - k * par
        else:
            s = v + lam * (x - self.pd[j])
            a = -lam * v - k * np.clip(s / self.phi, -1, 1)
        return x, v, a

    def tensions(self, t, side="right"):
        sx, sy = self.state(t, 0, side), self.state(t, 1, side)
        return tensions_numeric(self.p.robot, np.array([sx[0], sy[0], self.z]),
                                self.m * np.array([sx[2], sy[2], -self.g]))

    def min_tension(self, times):
        """Min over cables and ``times`` (both one-sided limits); (value, cable, time)."""
        best = (math.inf, 0, 0.0)
        for t in times:
            for side in ("left", "right"):
                tens = self.tensions(t, side)
                i = int(tens.argmin())
                if tens[i] < best[0]:
                    best = (float(tens[i]), i + 1, float(t))
        return best

    def breakpoints(self):
        pts = {0.0, self.H, *self.switches.tolist()}
        for j in range(2):
            pts.update(p[0] for p in self.pieces[j])
        return np.array(sorted(pts))


def _min_of_reference(ref, dt=0.02, zoom=0.05, fine=2e-4):
    """Reference minimum: every breakpoint, a grid, then a fine grid near the best."""
    times = np.union1d(np.arange(0.0, ref.H, dt), ref.breakpoints())
    coarse = ref.min_tension(times)
    t = coarse[2]
    near = np.arange(max(0.0, t - zoom), min(ref.H, t + zoom), fine)
    return min(coarse, ref.min_tension(np.union1d(near, [t])))


# ----------------------------------------------------------------- against solve_ivp


@pytest.mark.parametrize("point, policy", slow_after(1, [
    ((0.1, 0.05), "corner(+,+)"),
    ((0.2, -0.1), "corner(-,+)"),
    ((-0.15, 0.1), "corner(+,-)"),
    ((0.05, 0.0), "corner(-,-)"),  # y already at its set-point: slides from the start
]))
def test_ideal_matches_solve_ivp_table1(point, policy):
    ref = Reference(F3, point, "ideal", values=_signs(policy) * 3.0)
    # the reference stops at the horizon: so does this run
    res = simulate(F3, [point], S(F3, policies=[policy], termination="horizon"))
    val, cable, t = _min_of_reference(ref)
    assert res.min_tension[0] == pytest.approx(val, abs=1e-8)
    assert res.cable[0] == cable
    assert res.time[0] == pytest.approx(t, abs=1e-6)
    # the states along the way agree too
    times = np.array([0.0, 0.005, 0.5, 3.0, 17.0, 59.0])
    tr = trajectory(F3, point, policy, times=times)
    for j in range(2):
        want = np.array([ref.state(tt, j)[:2] for tt in times])
        np.testing.assert_allclose(tr.position[:, j], want[:, 0], atol=1e-10)
        np.testing.assert_allclose(tr.velocity[:, j], want[:, 1], atol=1e-10)


@pytest.mark.parametrize("point, policy", slow_after(1, [
    ((0.022, 0.218), "corner(+,-)"),
    ((0.115, -0.162), "corner(+,+)"),
    ((-0.082, -0.175), "corner(-,+)"),
]))
def test_ideal_interior_minimum_matches_solve_ivp(point, policy):
    """λ_x ≠ λ_y: the minimum is inside the horizon and must be found between grid points."""
    ref = Reference(BENT, point, "ideal", values=_signs(policy) * 3.0)
    res = simulate(BENT, [point], S(BENT, policies=[policy]))
    val, cable, t = _min_of_reference(ref)
    assert 0.5 < t < res.horizon - 0.5
    assert res.min_tension[0] == pytest.approx(val, abs=1e-7)
    assert res.min_tension[0] <= val + 1e-9
    assert res.cable[0] == cable
    assert res.time[0] == pytest.approx(t, abs=2e-2)


@pytest.mark.parametrize("phi, point, policy", slow_after(1, [
    (0.01, (-0.12, 0.15), "late_flip(+,-;t=0.9)"),
    (0.01, (0.1, 0.05), "corner(+,+)"),
    (0.002, (0.15, 0.1), "late_flip(-,-;t=0.99)"),
    (0.05, (0.022, 0.218), "late_flip(-,+;t=0.5)"),
]))
def test_boundary_layer_matches_solve_ivp(phi, point, policy):
    problem = BENT if point == (0.022, 0.218) else F3
    H = 6.0 / min(problem.controller.surface_slope[:2])
    signs = _signs(policy)
    if policy.startswith("late_flip"):
        f = float(policy.split("t=")[1].rstrip(")"))
        ref = Reference(problem, point, "boundary_layer", [f * H], [signs * 3, -signs * 3],
                        phi=phi)
    else:
        ref = Reference(problem, point, "boundary_layer", values=signs * 3.0, phi=phi)
    res = simulate(problem, [point], S(problem, semantics="boundary_layer", layer_width=phi,
                                       policies=[policy], termination="horizon"))
    val, cable, _ = _min_of_reference(ref, zoom=0.2, fine=5e-4)
    assert res.min_tension[0] == pytest.approx(val, abs=1e-6)
    assert res.cable[0] == cable
    assert res.semantics == "boundary_layer" and res.layer_width == phi
    times = np.array([0.0, 0.3, 2.0, 29.9, 30.4, 54.5, 59.5, 60.0])
    tr = trajectory(problem, point, policy, S(problem, semantics="boundary_layer",
                                              layer_width=phi), times=times)
    for j in range(2):
        want = np.array([ref.state(tt, j) for tt in times])
        np.testing.assert_allclose(tr.position[:, j], want[:, 0], atol=1e-9)
        np.testing.assert_allclose(tr.command[:, j], want[:, 2], atol=1e-7)


@pytest.mark.parametrize("T, point, policy", [
    (0.05, (0.1, 0.05), "corner(+,+)"),
    (0.05, (0.2, -0.1), "corner(-,+)"),
    (0.02, (-0.1, 0.12), "late_flip(+,+;t=0.5)"),
])
def test_sampled_matches_solve_ivp(T, point, policy):
    H = 8.0
    signs = _signs(policy)
    if policy.startswith("late_flip"):
        ref = Reference(F3, point, "sampled", [0.5 * H], [signs * 3, -signs * 3], T=T, horizon=H)
    else:
        ref = Reference(F3, point, "sampled", values=signs * 3.0, T=T, horizon=H)
    res = simulate(F3, [point], S(F3, semantics="sampled", sample_time=T, horizon=H,
                                  policies=[policy], termination="horizon"))
    n = round(H / T)
    instants = np.arange(n + 1) * T
    val, cable, _ = ref.min_tension(instants)
    # within a sample a_cmd is held and only the position moves: the sample
    # instants carry the minimum up to a tiny refinement
    assert res.min_tension[0] == pytest.approx(val, abs=1e-6)
    assert res.min_tension[0] <= val + 1e-9
    assert res.cable[0] == cable
    assert res.sample_time == T and res.semantics == "sampled"
    tr = trajectory(F3, point, policy, S(F3, semantics="sampled", sample_time=T, horizon=H),
                    times=instants[:-1] + 0.5 * T)
    for j in range(2):
        want = np.array([ref.state(tt, j) for tt in instants[:-1] + 0.5 * T])
        np.testing.assert_allclose(tr.position[:, j], want[:, 0], atol=1e-10)
        np.testing.assert_allclose(tr.command[:, j], want[:, 2], atol=1e-12)


@pytest.mark.slow
def test_random_policy_matches_solve_ivp_with_the_same_signal():
    """random(i) is the seeded signal default_rng([seed, i]) redrawn every decision interval."""
    point, seed, di = (0.12, -0.08), 7, 0.5
    res = simulate(F3, [point], S(F3, policies=["random(1)"], seed=seed, decision_interval=di))
    H = res.horizon
    n_dec = round(H / di)
    signs = np.random.default_rng([seed, 1]).choice([-1.0, 1.0], size=(n_dec + 1, 2))
    ref = Reference(F3, point, "ideal", np.arange(1, n_dec) * di, signs[:n_dec] * 3.0)
    val, cable, _ = _min_of_reference(ref)
    assert res.min_tension[0] == pytest.approx(val, abs=1e-8)
    assert res.cable[0] == cable
    tr = trajectory(F3, point, "random(1)", S(F3, seed=seed, decision_interval=di),
                    times=np.arange(n_dec) * di + 0.25)
    np.testing.assert_array_equal(tr.disturbance, signs[:n_dec] * 3.0)


# ----------------------------------------------------------------- the paper's closed forms


@pytest.mark.parametrize("policy", CORNERS)
def test_ideal_reaching_and_sliding_follow_eqs_24_and_26(policy):
    point = np.array([0.13, -0.07])
    tr = trajectory(F3, point, policy, times=np.linspace(0.0, 60.0, 601))
    m, lam = F3.robot.mass, 0.1
    k = 3.0 / m + 0.1
    for j in range(2):
        d = _signs(policy)[j] * 3.0
        s0 = lam * (0.0 - point[j])
        sg = np.sign(s0)
        eta = k - sg * d / m  # |ds/dt| while reaching (Eq. 16, 21): here ṡ = -sg * eta
        ts = -s0 / (-sg * eta)  # the reaching time t_s = -s0/ṡ
        assert tr.reaching_time[j] == pytest.approx(ts, rel=1e-12)
        # Eq. 24 with the signed rate -sg·eta; then Eq. 26 from x_s
        rate = -sg * eta
        xs = rate / lam * ts - rate / lam**2 * (1 - math.exp(-lam * ts))
        t = tr.times
        before = t < ts
        want = np.where(before, rate / lam * t - rate / lam**2 * (1 - np.exp(-lam * t)),
                        point[j] + (xs - point[j]) * np.exp(-lam * (t - ts)))
        np.testing.assert_allclose(tr.position[:, j], want, atol=1e-12)
        # no overshoot: x moves monotonically from x0 towards x_d and never passes it
        err = (tr.position[:, j] - point[j]) * np.sign(point[j])
        assert np.all(err <= 1e-15)
        assert np.all(np.diff(tr.position[:, j]) * np.sign(point[j]) >= -1e-15)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(x=st.floats(-0.3, 0.3), y=st.floats(-0.3, 0.3),
       policy=st.sampled_from([*CORNERS, "late_flip(+,-;t=0.5)", "random(0)", "greedy"]))
def test_ideal_never_overshoots(x, y, policy):
    tr = trajectory(F3, (x, y), policy, S(F3, n_steps=60), times=np.linspace(0.0, 60.0, 241))
    for j, xd in enumerate((x, y)):
        e = tr.position[:, j] - xd
        assert np.all(e * np.sign(0.0 - xd) >= -1e-13)  # same side as the start, or on x_d
        assert np.all(np.abs(e) <= abs(xd) + 1e-13)


# ----------------------------------------------------------------- tensions and verdicts


def test_tensions_match_the_6x6_statics():
    tr = trajectory(BENT, (0.1, 0.15), "late_flip(+,-;t=0.5)", times=np.linspace(0, 60, 31))
    for i in range(len(tr.times)):
        p = np.array([*tr.position[i], BENT.motion.depth])
        force = BENT.robot.mass * np.array([*tr.command[i], -BENT.robot.gravity])
        np.testing.assert_allclose(tr.tension[i], tensions_numeric(BENT.robot, p, force),
                                   rtol=1e-10, atol=1e-9)


def test_result_extreme_is_a_real_tension_of_the_trajectory():
    res = simulate(BENT, [(0.022, 0.218), (0.1, 0.05)], S(BENT, policies=["corner(+,-)"]))
    for i, point in enumerate(res.set_points):
        tr = trajectory(BENT, point, "corner(+,-)", times=[res.time[i]])
        p = np.array([*tr.position[0], BENT.motion.depth])
        force = BENT.robot.mass * np.array([*tr.command[0], -BENT.robot.gravity])
        t = tensions_numeric(BENT.robot, p, force)
        assert t[res.cable[i] - 1] == pytest.approx(res.min_tension[i], abs=1e-9)
        assert t.min() == pytest.approx(res.min_tension[i], abs=1e-9)


def test_f0_inside_is_safe_and_far_outside_fails():
    # compared with a reference over [0, horizon]: so is this run (the limit is tested below)
    res = simulate(F0, [(0.01, 0.01), (0.4, 0.4)], S(F0, termination="horizon"))
    assert res.safe.tolist() == [True, False]
    assert res.min_tension[0] > 0 > res.min_tension[1]
    # the failing verdict against an independent solve_ivp trajectory
    ref = Reference(F0, (0.4, 0.4), "ideal", values=[0.0, 0.0])
    val, cable, t = _min_of_reference(ref)
    assert res.cable[1] == cable
    assert res.time[1] == pytest.approx(t, abs=1e-6)
    assert res.min_tension[1] == pytest.approx(val, abs=1e-8)
    direct = ref.tensions(res.time[1], "left")
    assert direct[res.cable[1] - 1] == pytest.approx(res.min_tension[1], abs=1e-8)
    assert direct[res.cable[1] - 1] < 0
    # the first time the reference goes below 0 is inside the horizon
    grid = np.linspace(0.0, ref.H, 601)
    first = next(tt for tt in grid if ref.tensions(tt).min() < 0)
    assert 0 < first <= res.time[1]
    # inside, every cable stays in tension along the reference too
    inside = Reference(F0, (0.01, 0.01), "ideal", values=[0.0, 0.0])
    assert inside.min_tension(np.linspace(0.0, 60.0, 121))[0] > 0


def test_threshold_and_max_tension():
    # the maximum is compared with a reference over [0, horizon]
    res = simulate(F3, [(0.05, 0.05)], S(F3, policies=CORNERS, threshold=0.0,
                                         termination="horizon"))
    hi = simulate(F3, [(0.05, 0.05)], S(F3, policies=CORNERS, termination="horizon",
                                        threshold=res.min_tension[0] + 1e-6))
    assert res.safe[0] and not hi.safe[0]
    assert res.max_tension[0] > res.min_tension[0]
    ref = Reference(F3, (0.05, 0.05), "ideal",
                    values=_signs(res.max_policy[0]) * 3.0)
    times = np.union1d(np.linspace(0, 60, 601), ref.breakpoints())
    best = max(max(ref.tensions(t, s).max() for s in ("left", "right")) for t in times)
    assert res.max_tension[0] == pytest.approx(best, abs=1e-8)


def test_greedy_no_larger_than_every_constant_corner_in_ideal_sliding():
    rng = np.random.default_rng(3)
    points = rng.uniform(-0.25, 0.25, (40, 2))
    res = simulate(F3, points, S(F3, policies=[*CORNERS, "greedy"]))
    corners = res.policy_min_tension[:, :4]
    greedy = res.policy_min_tension[:, 4]
    # in ideal sliding d enters e = -λẋ - d/m directly, so the one-step look-ahead picks
    # the pointwise worst corner; only the short reaching phase can make it lag (< 1 µN)
    assert np.all(greedy <= corners.min(axis=1) + 1e-6)
    assert np.mean(greedy <= corners.min(axis=1) + 1e-12) > 0.5
    bent = simulate(BENT, points, S(BENT, policies=[*CORNERS, "greedy"]))
    assert np.all(bent.policy_min_tension[:, 4] <= bent.policy_min_tension[:, :4].min(1) + 1e-6)


# ----------------------------------------------------------------- sampled chattering


def test_sampled_chatters_about_the_sliding_surface():
    T = 0.01
    times = np.arange(1000, 1200) * T + 0.5 * T  # mid-sample, seconds 10-12
    tr = trajectory(F3, (0.1, 0.05), "corner(+,-)", S(F3, semantics="sampled", sample_time=T,
                                                      horizon=12.0), times=times)
    lam = 0.1
    for j in range(2):
        switching = tr.command[:, j] + lam * tr.velocity[:, j]  # -k sgn(s_k) ± O(T)
        signs = np.sign(switching)
        assert np.count_nonzero(np.diff(signs)) > 20
        assert np.all(np.abs(np.abs(switching) - (3 / F3.robot.mass + 0.1)) < 0.01)
        assert np.max(np.abs(tr.surface[:, j])) < 0.02  # it stays near s = 0


def test_sampled_converges_to_ideal_as_the_sample_time_shrinks():
    H = 10.0
    times = np.linspace(0.0, H, 201)
    ideal = trajectory(F3, (0.1, 0.05), "corner(+,+)", S(F3, horizon=H), times=times)
    steps = np.array([0.04, 0.01, 0.0025])
    errors = []
    for T in steps:
        tr = trajectory(F3, (0.1, 0.05), "corner(+,+)", S(F3, semantics="sampled", sample_time=T,
                                                          horizon=H), times=times)
        errors.append(np.abs(tr.position - ideal.position).max())
    # first order in T: the chattering band |s| ~ kT shifts x by about kT/(2λ)
    ratio = np.array(errors) / steps
    assert np.all((ratio > 1.0) & (ratio < 2.0))
    assert np.ptp(ratio) < 0.1 * ratio.mean()


def test_boundary_layer_converges_to_ideal_as_phi_shrinks():
    points = [(0.1, 0.05), (-0.1, 0.15)]
    ideal = simulate(F3, points, S(F3, policies=CORNERS))
    gaps = [np.abs(simulate(F3, points, S(F3, semantics="boundary_layer", layer_width=phi,
                                          policies=CORNERS)).min_tension
                   - ideal.min_tension).max()
            for phi in (1e-3, 1e-4, 1e-5)]
    # first order in φ: inside the layer s settles at φd/(mk), which offsets x by φd/(mkλ)
    assert gaps[1] < 0.15 * gaps[0] and gaps[2] < 0.15 * gaps[1]
    assert gaps[2] < 0.01


# ----------------------------------------------------------------- API and bookkeeping


def test_result_records_semantics_policies_and_assumptions():
    res = simulate(F3, np.zeros((3, 2)) + 0.05, S(F3, semantics="sampled", sample_time=0.1,
                                                  horizon=5.0, seed=4))
    names = default_policies()
    assert res.policies == names and len(res.policy) == 3
    assert set(res.policy) <= set(names) and set(res.max_policy) <= set(names)
    assert res.policy_min_tension.shape == (3, len(names))
    assert res.set_points.shape == (3, 2) and res.cable.dtype.kind == "i"
    assert res.semantics == "sampled" and res.sample_time == 0.1 and res.layer_width is None
    assert res.horizon == 5.0 and res.seed == 4
    assert res.assumptions == ASSUMPTIONS
    assert any("zero" in a and "orientation" in a for a in res.assumptions)
    assert any("rest" in a for a in res.assumptions)
    assert any("commanded" in a for a in res.assumptions)
    assert "T = 0.1" in res.semantics_description
    assert simulate(F3, [(0.1, 0.1)]).horizon == pytest.approx(60.0)
    with pytest.raises(AttributeError):
        res.semantics = "ideal"  # frozen


def test_exact_integration_does_not_depend_on_the_step_or_the_batch():
    """Exact steps: the grid only affects where tensions are looked at, not the motion."""
    pts = np.random.default_rng(8).uniform(-0.25, 0.25, (30, 2))
    pol = [*CORNERS, "late_flip(+,-;t=0.9)", "random(0)"]
    a = simulate(BENT, pts, S(BENT, policies=pol, n_steps=40))
    b = simulate(BENT, pts, S(BENT, policies=pol, n_steps=400, chunk_size=7))
    np.testing.assert_allclose(a.policy_min_tension, b.policy_min_tension, atol=1e-7)
    np.testing.assert_allclose(a.policy_max_tension, b.policy_max_tension, atol=1e-7)
    t = np.linspace(0.0, 60.0, 13)
    ta = trajectory(BENT, pts[0], "random(0)", S(BENT, n_steps=7), times=t)
    tb = trajectory(BENT, pts[0], "random(0)", S(BENT, n_steps=700), times=t)
    np.testing.assert_allclose(ta.position, tb.position, atol=1e-12)


def test_seed_reproducibility():
    pts = [(0.1, 0.1), (0.2, -0.05)]
    layer = {"semantics": "boundary_layer", "layer_width": 0.001,
             "policies": ["random(0)", "random(1)"]}
    a = simulate(F3, pts, S(F3, **layer, seed=11))
    b = simulate(F3, pts, S(F3, **layer, seed=11))
    c = simulate(F3, pts, S(F3, **layer, seed=12))
    np.testing.assert_array_equal(a.policy_min_tension, b.policy_min_tension)
    assert not np.array_equal(a.policy_min_tension, c.policy_min_tension)
    # a set-point's result does not depend on the rest of the batch
    alone = simulate(F3, pts[1:], S(F3, **layer, seed=11))
    np.testing.assert_allclose(alone.policy_min_tension[0], a.policy_min_tension[1], atol=1e-12)


@pytest.mark.parametrize("kwargs, match", [
    ({"semantics": "nope"}, "semantics"),
    ({"semantics": "boundary_layer"}, "layer_width"),
    ({"semantics": "boundary_layer", "layer_width": 0.0}, "layer_width"),
    ({"semantics": "sampled"}, "sample_time"),
    ({"semantics": "sampled", "sample_time": -1.0}, "sample_time"),
    ({"policies": ["corner(+,0)"]}, "unknown disturbance policy"),
    ({"policies": ["late_flip(+,+;t=2)"]}, "flip fraction"),
    ({"policies": []}, "at least one"),
    ({"horizon": 0.0}, "horizon"),
])
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(F3, [(0.1, 0.1)], S(F3, **kwargs))


def test_semantics_names():
    assert SEMANTICS == ("ideal", "boundary_layer", "sampled")


# ----------------------------------------------------------------- simulated-safe boundary


def test_safe_boundary_brackets_and_area():
    b = simulated_safe_boundary(F3, S(F3, policies=CORNERS), n_rays=8, tolerance=1e-3)
    assert b.safe_side.safe.all() and not b.fail_side.safe.any()
    assert not b.never_fails.any() and not b.start_fails
    np.testing.assert_allclose(b.safe_side.set_points, b.vertices, atol=1e-15)
    assert np.all(np.linalg.norm(b.fail_side.set_points - b.vertices, axis=1) <= 1e-3)
    assert b.area == pytest.approx(Polygon(b.vertices).area, rel=1e-12)
    assert "star-shaped" in b.star_shaped_assumption and not b.star_violations.any()
    for word in ("8 rays", "ideal", "0.001", "corner(+,+)"):
        assert word in b.method
    # an independent sweep along the first ray (θ = 0) finds the same first failure
    r = np.arange(0.0, 0.4, 0.002)
    sweep = simulate(F3, np.c_[r, np.zeros_like(r)], S(F3, policies=CORNERS))
    first = r[np.argmax(~sweep.safe)]
    assert first - 0.002 - 1e-3 <= b.radii[0] <= first + 1e-12


def test_safe_boundary_reports_rays_that_never_fail():
    b = simulated_safe_boundary(F0, S(F0, policies=CORNERS[:1]), n_rays=6, tolerance=1e-3,
                                r_max=0.05)
    assert b.never_fails.all()
    np.testing.assert_allclose(b.radii, 0.05)
    # a regular hexagon of circumradius r_max
    assert b.area == pytest.approx(1.5 * math.sqrt(3) * 0.05**2, rel=1e-12)


# ----------------------------------------------------------------- settings from the problem


def test_simulate_defaults_to_the_problem_switching_and_minimum_tension():
    """Issue #8, defect 4: simulate(problem, points) simulated ideal sliding whatever the
    problem's [certify] switching said; now the settings come from the problem."""
    layer = F3.with_switching(Switching("boundary_layer", layer_width=0.05))
    pts = [(0.1, 0.05), (-0.12, 0.15)]
    res = simulate(layer, pts)
    assert res.semantics == "boundary_layer" and res.layer_width == 0.05
    explicit = simulate(layer, pts, SimulationSettings(semantics="boundary_layer",
                                                       layer_width=0.05))
    np.testing.assert_array_equal(res.policy_min_tension, explicit.policy_min_tension)
    ideal = simulate(layer, pts, S(layer, semantics="ideal"))
    assert ideal.semantics == "ideal" and ideal.layer_width is None
    assert np.all(np.abs(res.min_tension - ideal.min_tension) > 1e-3)
    sampled = F3.with_switching(Switching("sampled", sample_time=0.1))
    assert simulate(sampled, pts[:1], S(sampled, horizon=5.0)).sample_time == 0.1
    # the threshold is the problem's minimum tension
    floor = float(np.mean(ideal.min_tension))
    strict = replace(F3, tension_limits=TensionLimits(minimum=floor))
    verdict = simulate(strict, pts)
    assert verdict.threshold == floor
    np.testing.assert_array_equal(verdict.safe, ideal.min_tension >= floor)
    assert verdict.safe.tolist() == [True, False] or verdict.safe.tolist() == [False, True]


def test_settings_are_checked_with_package_errors():
    with pytest.raises(SimulationError, match="unknown simulation setting 'horizn'"):
        S(F3, horizn=3.0)
    for bad in ({"termination": "never"}, {"tension_tolerance": 0.0}, {"time_cap": -1.0},
                {"n_steps": 0}, {"refine": -1}, {"chunk_size": 0}, {"seed": 1.5},
                {"threshold": math.nan}, {"decision_interval": math.inf}):
        with pytest.raises(SimulationError) as err:
            S(F3, **bad)
        assert isinstance(err.value, CertifyError) and isinstance(err.value, ValueError)
        assert next(iter(bad)) in str(err.value)
    with pytest.raises(SimulationError, match="time_cap"):
        simulate(F3, [(0.1, 0.1)], S(F3, horizon=60.0, time_cap=30.0))
    with pytest.raises(SimulationError, match="settings must be a SimulationSettings"):
        simulate(F3, [(0.1, 0.1)], {"semantics": "ideal"})
    # a semantics override keeps the problem's parameter only for the same kind
    layer = F3.with_switching(Switching("boundary_layer", layer_width=0.05))
    assert S(layer, semantics="ideal").layer_width is None
    assert S(layer, semantics="sampled", sample_time=0.1).layer_width is None
    assert S(layer).replace(seed=3) == SimulationSettings(
        semantics="boundary_layer", layer_width=0.05, seed=3)
    with pytest.raises(AttributeError):
        S(F3).seed = 2  # frozen


# ----------------------------------------------------------------- the limit t -> inf

#: Issue #8: y_d 0.3 mm beyond the true boundary of Table I (F = 3 N), x_d = x_0.
JUST_OUTSIDE = (0.0, 0.2102176 + 0.0003)


def test_a_set_point_failing_only_near_rest_is_unsafe():
    """Issue #8, defect 5: under the constant corner (+F, -F) this set-point's cable 2 goes
    slack at t = 65.7 s, after the 6/lambda = 60 s horizon at which the simulator used to
    stop (it reported +0.022 N, safe); at rest it carries -0.0295 N."""
    res = simulate(F3, [JUST_OUTSIDE])
    assert not res.safe[0]
    assert res.policy == ("corner(+,-)",) and res.cable[0] == 2
    assert res.min_tension[0] == pytest.approx(-0.0294546, abs=1e-6)
    assert res.time[0] == math.inf and res.settled.all()
    # the trajectory does go slack, after the horizon
    tr = trajectory(F3, JUST_OUTSIDE, "corner(+,-)", times=np.linspace(60.0, 70.0, 1001))
    first = tr.times[np.argmax(tr.tension[:, 1] < 0)]
    assert tr.tension[0, 1] > 0 and 65.0 < first < 67.0
    # judged over the window alone it looks safe
    assert simulate(F3, [JUST_OUTSIDE], S(F3, termination="horizon")).safe[0]


@pytest.mark.slow
def test_settled_minimum_matches_a_long_solve_ivp_reference():
    """The settled minimum is the minimum over all time: a solve_ivp reference over 300 s
    (by then at rest to 1e-13 m), the static tensions at rest included."""
    for point, policy in (((0.1, 0.05), "corner(+,+)"), (JUST_OUTSIDE, "corner(+,-)")):
        res = simulate(F3, [point], S(F3, policies=[policy]))
        ref = Reference(F3, point, "ideal", values=_signs(policy) * 3.0, horizon=300.0)
        val, _, _ = _min_of_reference(ref, dt=0.25)
        d = np.r_[_signs(policy) * 3.0, 0.0]
        rest = tensions_numeric(F3.robot, np.r_[point, 1.0],
                                -d - [0.0, 0.0, F3.robot.mass * F3.robot.gravity]).min()
        assert res.min_tension[0] == pytest.approx(min(val, rest), abs=1e-8)
        assert res.min_tension[0] <= min(val, rest) + 1e-9


@pytest.mark.parametrize("semantics, phi", [("ideal", None), ("boundary_layer", 0.05)])
def test_the_limit_is_the_statics_at_rest(semantics, phi):
    """The limit t -> inf under a constant corner: rest at the set-point (ideal) or at the
    boundary layer's steady offset u = d phi/(m k lambda) per simulated axis, the cables
    carrying the disturbance: the 6x6 statics W t = -d - m g e_z (robot.tensions_numeric)."""
    kw = {} if phi is None else {"layer_width": phi}
    rng = np.random.default_rng(4)
    cases = ((BENT, CORNERS, rng.uniform(-0.2, 0.2, (3, 2))),
             (XYZ, CORNERS3, np.c_[rng.uniform(-0.2, 0.2, (3, 2)), rng.uniform(0.6, 1.6, 3)]),
             (Z3, CORNERS3, rng.uniform(0.6, 1.6, (3, 1))))
    for problem, corners, pts in cases:
        settings = S(problem, semantics=semantics, policies=corners, **kw)
        res = simulate(problem, pts, settings)
        m, g = problem.robot.mass, problem.robot.gravity
        force = np.array(problem.disturbance.force)
        lam = np.array(problem.controller.surface_slope[:3])
        k = force / m + np.array(problem.controller.reaching_rate[:3])
        for i, point in enumerate(pts):
            for j, corner in enumerate(corners):
                signs = _signs(corner)
                d = np.r_[signs, np.zeros(3 - len(signs))] * force
                rest = _full(problem, point) + (0.0 if phi is None else d / m * phi / (k * lam))
                want = tensions_numeric(problem.robot, rest, -d - [0.0, 0.0, m * g])
                assert res.terminal_min_tension[i, j] == pytest.approx(want.min(), abs=1e-9)
                assert res.policy_min_tension[i, j] <= want.min() + 1e-12
                assert res.policy_max_tension[i, j] >= want.max() - 1e-12
        tr = trajectory(problem, pts[0], corners[-1], settings, times=[0.0])
        d = np.r_[_signs(corners[-1]), 0.0][:3] * force
        rest = _full(problem, pts[0]) + (0.0 if phi is None else d / m * phi / (k * lam))
        np.testing.assert_allclose(tr.terminal_tension, tensions_numeric(
            problem.robot, rest, -d - [0.0, 0.0, m * g]), rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(tr.terminal_position_xyz, rest, atol=1e-15)
        np.testing.assert_allclose(tr.terminal_command_xyz, -d / m, atol=1e-15)


@pytest.mark.parametrize("semantics, phi", [("ideal", None), ("boundary_layer", 0.01)])
def test_nothing_after_the_stop_goes_beyond_the_extremes(semantics, phi):
    """A run stops only when its remaining transient provably cannot move a tension extreme
    by more than the tolerance: a dense look far beyond the stop finds nothing beyond."""
    kw = {} if phi is None else {"layer_width": phi}
    pts = [(0.022, 0.218), (0.115, -0.162), (-0.082, -0.175), JUST_OUTSIDE]
    settings = S(BENT, semantics=semantics, policies=CORNERS, **kw)
    res = simulate(BENT, pts, settings)
    assert res.settled.all() and np.all(res.stop_time < res.time_cap)
    assert np.all(res.stop_time >= res.horizon)
    tol = settings.tension_tolerance
    for i, point in enumerate(pts):
        for j, corner in enumerate(CORNERS):
            stop = res.stop_time[i, j]
            tr = trajectory(BENT, point, corner, settings, times=np.linspace(stop, 3 * stop, 801))
            assert tr.tension.min() >= res.policy_min_tension[i, j] - tol
            assert tr.tension.max() <= res.policy_max_tension[i, j] + tol


def test_sampled_runs_on_until_the_drift_has_died_out():
    """Sampled switching chatters for ever: after the window the run goes on, under the
    held disturbance, until the decaying drift can no longer move a tension by the
    tolerance; what it finds beyond the window only lowers the minimum."""
    settings = S(F3, semantics="sampled", sample_time=0.05, policies=CORNERS)
    pts = [(0.0, 0.2), (0.1, 0.05), JUST_OUTSIDE]
    res = simulate(F3, pts, settings)
    window = simulate(F3, pts, settings.replace(termination="horizon"))
    assert np.all(res.stop_time > res.horizon + 10.0) and res.settled.all()
    assert np.all(res.policy_min_tension <= window.policy_min_tension + 1e-12)
    assert np.isnan(res.terminal_min_tension).all()  # no closed form
    assert (res.min_tension < window.min_tension - 1e-3).any()


# ================================================================= other motion kinds


def _problem(kind, force=(3.0, 3.0, 3.0), start=(0.0, 0.0, 1.0), lam=None, eta=None,
             base=F3):
    """Table I with another motion, force bounds and (optionally) per-axis λ and η."""
    c = base.controller
    controller = replace(c, surface_slope=c.surface_slope if lam is None else
                         (*lam, *c.surface_slope[3:]),
                         reaching_rate=c.reaching_rate if eta is None else
                         (*eta, *c.reaching_rate[3:]))
    return replace(base, motion=Motion(kind, start), disturbance=Disturbance(force),
                   controller=controller)


CORNERS3 = tuple(f"corner({a},{b},{c})" for a in "+-" for b in "+-" for c in "+-")
#: x-y-z motion with three different slopes: the path bends in all three axes.
XYZ = _problem("xyz", lam=(0.1, 0.5, 0.2), eta=(0.5, 0.5, 0.5))
Z3 = _problem("z")                           # F = (3, 3, 3): x and y held against d
ZF = _problem("z", force=(0.0, 0.0, 3.0))    # pure z: x, y not disturbed


class Reference3(Reference):
    """solve_ivp of the closed loop on all three axes, axis by axis; held axes have
    x_d = x_0.  Tensions from the 6x6 statics at the varying depth, with the force
    m (a_cmd,x, a_cmd,y, a_cmd,z − g) (since G = g − z̈ + d_z/m = g − a_cmd,z)."""

    def __init__(self, problem, set_point3, semantics, switches=(), values=None, *,
                 phi=None, T=None, horizon=None):
        self.p = problem
        r = problem.robot
        self.m, self.g = r.mass, r.gravity
        self.lam = np.array(problem.controller.surface_slope[:3])
        F = np.array(problem.disturbance.force)
        self.k = F / self.m + np.array(problem.controller.reaching_rate[:3])
        self.pd = np.asarray(set_point3, float)
        self.x0 = np.array(problem.motion.start)
        moving = list(problem.motion.axes)
        self.H = 6.0 / self.lam[moving].min() if horizon is None else horizon
        self.switches = np.asarray(switches, float)
        self.values = np.asarray(values, float).reshape(-1, 3)
        self.sem, self.phi, self.T = semantics, phi, T
        self.pieces = [self._axis(j) for j in range(3)]

    def tensions(self, t, side="right"):
        st = [self.state(t, j, side) for j in range(3)]
        pos = np.array([s[0] for s in st])
        acc = np.array([s[2] for s in st])
        return tensions_numeric(self.p.robot, pos, self.m * (acc - [0.0, 0.0, self.g]))

    def breakpoints(self):
        pts = {0.0, self.H, *self.switches.tolist()}
        for j in range(3):
            pts.update(p[0] for p in self.pieces[j])
        return np.array(sorted(pts))


def _full(problem, point):
    """The (x, y, z) target of a set-point of ``problem``'s motion."""
    full = np.array(problem.motion.start, float)
    full[list(problem.motion.axes)] = point
    return full


def _reference(problem, point, policy, semantics, *, phi=None, T=None, horizon=None):
    F = np.array(problem.disturbance.force)
    signs = _signs(policy)
    H = (6.0 / np.array(problem.controller.surface_slope)[list(problem.motion.axes)].min()
         if horizon is None else horizon)
    kw = {"phi": phi, "T": T, "horizon": horizon}
    if policy.startswith("late_flip"):
        f = float(policy.split("t=")[1].rstrip(")"))
        return Reference3(problem, _full(problem, point), semantics, [f * H],
                          [signs * F, -signs * F], **kw)
    return Reference3(problem, _full(problem, point), semantics, values=signs * F, **kw)


@pytest.mark.parametrize("problem, point, policy, semantics, par", slow_after(3, [
    (Z3, 1.6, "corner(+,-,-)", "ideal", None),
    (XYZ, (-0.12, 0.1, 0.7), "late_flip(+,+,-;t=0.5)", "boundary_layer", 0.01),
    (Z3, 1.5, "corner(+,+,-)", "sampled", 0.05),
    (ZF, 0.4, "corner(+,+,+)", "ideal", None),             # upward
    (Z3, 2.0, "late_flip(-,+,-;t=0.5)", "boundary_layer", 0.01),
    (XYZ, (0.1, -0.08, 1.3), "corner(+,-,-)", "ideal", None),
    (XYZ, (0.15, 0.1, 1.4), "corner(-,+,+)", "sampled", 0.05),
]))
def test_z_and_xyz_motion_match_solve_ivp(problem, point, policy, semantics, par):
    """The vertical axis moves (and is disturbed): states, commands and the minimum
    tension (6x6 statics at the varying depth) against an independent solve_ivp."""
    kw = {"ideal": {}, "boundary_layer": {"layer_width": par},
          "sampled": {"sample_time": par}}[semantics]
    horizon = None if semantics == "ideal" else 8.0 if semantics == "sampled" else 20.0
    ref = _reference(problem, point, policy, semantics, phi=par if semantics ==
                     "boundary_layer" else None, T=par if semantics == "sampled" else None,
                     horizon=horizon)
    # the reference stops at its horizon: so does this run
    res = simulate(problem, [point], S(problem, semantics=semantics, policies=[policy],
                                       horizon=horizon, termination="horizon", **kw))
    dt = par / 4 if semantics == "sampled" else 0.02
    val, cable, _ = _min_of_reference(ref, dt=dt, zoom=0.2, fine=5e-4)
    assert res.min_tension[0] == pytest.approx(val, abs=1e-6)
    assert res.min_tension[0] <= val + 1e-9
    # the reported cable carries the minimum at the reported time (pure z: all six tie;
    # the time may be a reaching instant, which solve_ivp's event locates to ~1e-10 s)
    at = [ref.tensions(res.time[0] + dt, side)[res.cable[0] - 1]
          for side in ("left", "right") for dt in (-1e-7, 0.0, 1e-7)]
    assert min(abs(t - res.min_tension[0]) for t in at) < 1e-5
    if problem is not ZF:
        assert res.cable[0] == cable
    times = np.linspace(0.0, ref.H, 9)[:-1] + 0.013
    tr = trajectory(problem, point, policy, S(problem, semantics=semantics, horizon=horizon,
                                              **kw), times=times)
    for j in range(3):
        want = np.array([ref.state(t, j) for t in times])
        np.testing.assert_allclose(tr.position_xyz[:, j], want[:, 0], atol=1e-9)
        np.testing.assert_allclose(tr.velocity_xyz[:, j], want[:, 1], atol=1e-9)
        np.testing.assert_allclose(tr.command_xyz[:, j], want[:, 2], atol=1e-7)
    np.testing.assert_allclose(tr.position, tr.position_xyz[:, list(problem.motion.axes)])


@settings(max_examples=12, deadline=None, derandomize=True)
@given(x=st.floats(-0.3, 0.3), y=st.floats(-0.3, 0.3), z=st.floats(0.2, 3.0),
       policy=st.sampled_from([*CORNERS3, "late_flip(+,-,-;t=0.5)", "random(1)", "greedy"]),
       semantics=st.sampled_from(SEMANTICS))
def test_xyz_tensions_match_the_6x6_statics_and_the_closed_form(x, y, z, policy, semantics):
    """At sampled states of x-y-z runs: the simulator's tensions are the 6x6 statics
    with the force m (a_cmd − g e_z), and tensions_closed_form with e = (a_x, a_y),
    G = g − a_z; ideal sliding never overshoots on any axis."""
    kw = {"ideal": {}, "boundary_layer": {"layer_width": 0.01},
          "sampled": {"sample_time": 0.1}}[semantics]
    tr = trajectory(XYZ, (x, y, z), policy, S(XYZ, n_steps=40, **kw),
                    times=np.linspace(0.0, 60.0, 13))
    m, g = XYZ.robot.mass, XYZ.robot.gravity
    for i in range(len(tr.times)):
        p, a = tr.position_xyz[i], tr.command_xyz[i]
        want = tensions_numeric(XYZ.robot, p, m * (a - [0.0, 0.0, g]))
        np.testing.assert_allclose(tr.tension[i], want, rtol=1e-9, atol=1e-8)
        np.testing.assert_allclose(tr.tension[i],
                                   tensions_closed_form(XYZ.robot, p, a[:2], g - a[2]),
                                   rtol=1e-12, atol=1e-10)
    if semantics == "ideal":
        start = np.array(XYZ.motion.start)
        for j, xd in enumerate((x, y, z)):
            e = tr.position_xyz[:, j] - xd
            assert np.all(e * np.sign(start[j] - xd) >= -1e-12)
            assert np.all(np.abs(e) <= abs(start[j] - xd) + 1e-12)


def test_vertical_disturbance_lowers_the_minimum_tension():
    """G = g − z̈ + d_z/m: with z held (ideal sliding, a_cmd,z = −d_z/m) G = g + d_z/m, so
    d_z = −F_z lowers, and d_z = +F_z raises, every tension N_i = z n_i·e + (n_i·p + a) G
    while p stays inside the hexagon n_i·p + a > 0 (inradius a/2; outside it the sign of
    the G weight flips).  The three-sign corners cover it; the two-sign x-y names keep
    d_z = 0."""
    p = _problem("xy", force=(3.0, 3.0, 3.0))
    assert default_policies(problem=p)[:8] == CORNERS3
    assert default_policies(problem=F3) == default_policies()  # F_z = 0: the x-y names
    rng = np.random.default_rng(5)
    angle, radius = rng.uniform(0, 2 * np.pi, 12), 0.9 * F3.robot.base_half_edge / 2
    pts = radius * np.sqrt(rng.uniform(0, 1, 12))[:, None] * np.c_[np.cos(angle), np.sin(angle)]
    two = simulate(p, pts, S(p, policies=CORNERS))
    three = simulate(p, pts, S(p, policies=[c.replace(")", ",+)") for c in CORNERS]
                     + [c.replace(")", ",-)") for c in CORNERS]))
    planar = simulate(F3, pts, S(F3, policies=CORNERS))  # F_z = 0
    np.testing.assert_allclose(two.policy_min_tension, planar.policy_min_tension, atol=1e-12)
    up, down = three.policy_min_tension[:, :4], three.policy_min_tension[:, 4:]
    assert np.all(down < two.policy_min_tension - 1e-3)
    assert np.all(up > two.policy_min_tension + 1e-3)
    default = simulate(p, pts)
    assert np.all(default.min_tension <= three.min_tension + 1e-12)
    assert np.all(default.min_tension < planar.min_tension - 1e-3)
    # at the start every axis is held: constant tensions, d = corner, the 6x6 statics
    at = simulate(p, [(0.0, 0.0)], S(p, policies=CORNERS3))
    m, g = p.robot.mass, p.robot.gravity
    want = [tensions_numeric(p.robot, np.array([0.0, 0.0, 1.0]),
                             -_signs(c) * 3.0 - [0.0, 0.0, m * g]).min() for c in CORNERS3]
    np.testing.assert_allclose(at.policy_min_tension[0], want, rtol=1e-12)


@pytest.mark.parametrize("semantics, kw", slow_after(2, [
    ("ideal", {}), ("boundary_layer", {"layer_width": 0.01}), ("sampled", {"sample_time": 0.02})]))
def test_paper_eq33_pure_z_motion_down(semantics, kw):
    """Eq. 33: pure z motion from (0, 0, 1), F_x = F_y = 0: every N_i = a G, and the
    paper finds every depth safe for η ≤ g − 3F_z/m.  True here.  The exact condition is
    looser: while reaching downward a_cmd,z = −λż + k, so G = g − k + λż ≥ g − F_z/m − η at
    t = 0+, and on s = 0, G = g + λż + d_z/m ≥ g − F_z/m.  So η between g − 3F_z/m and
    g − F_z/m is still safe (the paper's bound is conservative), and η above g − F_z/m
    fails at once under every policy."""
    m, g, F = ZF.robot.mass, ZF.robot.gravity, 3.0
    paper, exact = g - 3 * F / m, g - F / m
    depths = [1.2, 2.0, 5.0, 10.0]
    for eta, safe in ((0.1, True), (0.98 * paper, True), (0.5 * (paper + exact), True),
                      (exact + 0.1, False)):
        p = _problem("z", force=(0.0, 0.0, F), eta=(0.1, 0.1, eta))
        res = simulate(p, depths, S(p, semantics=semantics, horizon=30.0, **kw))
        assert res.safe.all() == safe and (~res.safe).all() == (not safe), (eta, res.min_tension)
        if not safe:  # it fails at t = 0+ already: a_cmd,z = k, G = g − k < 0
            assert np.all(res.policy_min_tension < 0)
            k = F / m + eta
            for depth in depths:
                t0 = trajectory(p, depth, None, S(p, semantics=semantics, horizon=30.0, **kw),
                                times=[0.0]).tension[0]
                np.testing.assert_allclose(t0, tensions_numeric(
                    p.robot, np.array([0.0, 0.0, 1.0]), m * np.array([0.0, 0.0, k - g])),
                    rtol=1e-12)
                assert np.all(t0 < 0)
    # with F_x, F_y > 0 the held x, y axes are pushed, and deep set-points fail
    assert not simulate(Z3, [12.0]).safe[0]


@pytest.mark.parametrize("force", slow_after(1, [(3.0, 3.0, 3.0), (3.0, 3.0, 0.0),
                                                 (3.0, 0.0, 0.0)], one_argument=True))
@pytest.mark.parametrize("semantics, kw", [
    ("ideal", {}), ("boundary_layer", {"layer_width": 0.002}), ("sampled", {"sample_time": 0.1})])
def test_one_axis_motions_agree_with_xy_motion_on_the_axis(force, semantics, kw):
    """An x (y) set-point is the x-y set-point (x_d, y_0) ((x_0, y_d)): same policies, same
    tensions, whether the held axis is simulated (F > 0) or not."""
    lam, eta = (0.1, 0.4, 0.2), (0.3, 0.1, 0.2)
    xy = _problem("xy", force, lam=lam, eta=eta)
    H = 40.0 if semantics == "sampled" else 60.0
    vals = np.array([-0.25, -0.1, 0.05, 0.2])
    pts = np.r_[np.c_[vals, np.zeros(4)], np.c_[np.zeros(4), vals]]
    base = simulate(xy, pts, S(xy, semantics=semantics, horizon=H, **kw))
    for kind, rows in (("x", slice(0, 4)), ("y", slice(4, 8))):
        problem = _problem(kind, force, lam=lam, eta=eta)
        names = default_policies(problem=problem)
        if len(names) != len(base.policies):  # F_y = F_z = 0: the x-y names repeat corners
            base = simulate(xy, pts, S(xy, semantics=semantics, horizon=H, policies=names, **kw))
        one = simulate(problem, vals, S(problem, semantics=semantics, horizon=H, **kw))
        assert one.set_points.shape == (4, 1) and one.kind == kind and one.policies == names
        np.testing.assert_allclose(one.policy_min_tension, base.policy_min_tension[rows],
                                   atol=1e-9)
        np.testing.assert_allclose(one.policy_max_tension, base.policy_max_tension[rows],
                                   atol=1e-9)
        assert one.cable.tolist() == base.cable[rows].tolist()


@pytest.mark.slow
def test_xyz_slice_at_the_start_depth_is_the_xy_boundary():
    xy = F3
    xyz = _problem("xyz", force=(3.0, 3.0, 0.0))
    a = simulated_safe_boundary(xy, S(xy, policies=CORNERS), n_rays=8, tolerance=1e-3)
    b = simulated_safe_boundary(xyz, n_rays=8, tolerance=1e-3)
    np.testing.assert_allclose(b.radii, a.radii, atol=1e-12)
    assert b.depth == 1.0 and a.depth == 1.0 and b.safe_side.set_points.shape == (8, 3)
    xyz3 = _problem("xyz")
    deep = simulated_safe_boundary(xyz3, S(xyz3, policies=CORNERS3), n_rays=6, tolerance=1e-3,
                                   depth=1.8)
    assert deep.safe_side.safe.all() and not deep.fail_side.safe.any()
    np.testing.assert_allclose(deep.safe_side.set_points[:, 2], 1.8)
    assert "z_d = 1.8" in deep.method and deep.area > 0


@pytest.mark.slow
def test_safe_interval_of_x_motion_is_the_xy_boundary_on_the_axis():
    b = simulated_safe_boundary(F3, n_rays=4, tolerance=1e-3)
    iv = simulated_safe_interval(_problem("x", force=(3.0, 3.0, 0.0)), tolerance=1e-3)
    assert iv.axis == 0 and iv.axis_name == "x" and iv.start == 0.0
    assert iv.upper == pytest.approx(b.radii[0], abs=1e-12)
    assert iv.lower == pytest.approx(-b.radii[2], abs=1e-12)
    assert iv.length == pytest.approx(iv.upper - iv.lower)
    assert not (iv.lower_never_fails or iv.upper_never_fails or iv.start_fails)
    assert iv.safe_side.safe.all() and not iv.fail_side.safe.any()
    assert 0 < iv.upper_fail - iv.upper <= 1e-3 and 0 < iv.lower - iv.lower_fail <= 1e-3
    assert not iv.interval_violations.any() and "interval" in iv.interval_assumption


@pytest.mark.slow
def test_safe_interval_of_z_motion():
    # pure z, eta well below Eq. 33's bound: no failure on either side up to the caps
    iv = simulated_safe_interval(ZF, tolerance=1e-3)
    assert iv.lower_never_fails and iv.upper_never_fails
    assert iv.lower == pytest.approx(1e-3) and iv.upper == pytest.approx(11.0)
    assert "Eq. 33" in iv.method and "never failed" in iv.method and "it holds" in iv.method
    # F_x = F_y = 3 N push the held x, y: as t grows N_i -> -z_d n_i·d/m + a(g + d_z/m),
    # zero at z* = a (g − F_z/m) m / (√3 F_x + F_y) for the worst cable; the limit t -> inf
    # is part of every run, so the first failing set-point is z* itself (a finite horizon
    # used to leave z a little short of z_d and put it a little deeper)
    iv = simulated_safe_interval(Z3, tolerance=1e-3)
    m, g, a = Z3.robot.mass, Z3.robot.gravity, Z3.robot.base_half_edge
    z_star = a * (g - 3.0 / m) * m / (math.sqrt(3) * 3.0 + 3.0)
    assert z_star - 1e-3 <= iv.upper <= z_star <= iv.upper_fail and not iv.upper_never_fails
    assert iv.lower_never_fails and iv.lower == pytest.approx(1e-3)
    assert not simulate(Z3, [iv.upper_fail]).safe[0] and simulate(Z3, [iv.upper]).safe[0]
    capped = simulated_safe_interval(Z3, tolerance=1e-2, max_distance=(0.5, 2.0))
    assert capped.lower_cap == 0.5 and capped.upper_cap == 3.0 and capped.upper_never_fails


def test_api_of_the_other_kinds():
    r = simulate(ZF, np.array([1.5, 2.5]), S(ZF, policies=["corner(+,+,-)"]))
    assert r.set_points.shape == (2, 1) and r.axes == (2,) and r.kind == "z"
    assert default_policies(problem=ZF)[:2] == ("corner(+,+,+)", "corner(+,+,-)")
    tr = trajectory(ZF, 1.5, times=[0.0, 30.0])
    assert tr.position.shape == (2, 1) and tr.position_xyz.shape == (2, 3)
    assert tr.policy == "corner(+,+,+)" and tr.axes == (2,)
    assert tr.reaching_time.shape == (1,) and tr.reaching_time_xyz[:2].tolist() == [0.0, 0.0]
    with pytest.raises(ValueError, match="three signs"):
        simulate(ZF, [1.5], S(ZF, policies=["corner(+,-)"]))
    with pytest.raises(ValueError, match="three signs"):
        simulate(F3, [(0.1, 0.1)], S(F3, policies=["corner(+,-,+,-)"]))
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        simulate(XYZ, [(0.1, 0.1)])
    with pytest.raises(ValueError, match="> 0"):
        simulate(ZF, [-0.5])
    with pytest.raises(ValueError, match="simulated_safe_interval"):
        simulated_safe_boundary(ZF)
    with pytest.raises(ValueError, match="simulated_safe_boundary"):
        simulated_safe_interval(F3)
    with pytest.raises(ValueError, match="depth"):
        simulated_safe_boundary(F3, depth=1.2)


# --------------------------------------------------------------------------- switch(±)


def _sampled_switch_loop(problem, set_point, sense: float, horizon: float) -> float:
    """The smallest tension of a sampled run under d_j = sense F_j sgn(s_j), written out
    here: per sample the held command and the disturbance give an exact parabola, and the
    6×6 statics (:func:`certify.robot.tensions_numeric`) give the tensions at every sample
    instant under the held command and the next one (the held one only at the horizon)."""
    from certify.robot import tensions_numeric

    r, c = problem.robot, problem.controller
    T = problem.switching.sample_time
    lam = np.array(c.surface_slope[:2])
    f = np.array(problem.disturbance.force[:2]) / r.mass
    k = f + np.array(c.reaching_rate[:2])
    z = problem.motion.start[2]
    u = np.array(problem.motion.start[:2]) - np.asarray(set_point)
    v = np.zeros(2)

    def command(u, v):
        return -lam * v - k * np.sign(v + lam * u)

    def tension(u, a):
        pos = np.array([*(np.asarray(set_point) + u), z])
        return tensions_numeric(r, pos, r.mass * np.array([a[0], a[1], -r.gravity])).min()

    a = command(u, v)
    worst = tension(u, a)
    samples = round(horizon / T)
    for i in range(samples):
        w = a + sense * f * np.sign(v + lam * u)
        u, v = u + v * T + 0.5 * w * T * T, v + w * T
        nxt = command(u, v)
        worst = min(worst, tension(u, a))
        if i < samples - 1:  # at the horizon the next command no longer acts
            worst = min(worst, tension(u, nxt))
        a = nxt
    return worst


@pytest.mark.parametrize("sense", [1.0, -1.0])
def test_switch_policies_match_a_hand_written_sampled_loop(sense: float) -> None:
    problem = load_problem("problems/acc2004-table1-xy-F3.toml").with_switching(
        Switching("sampled", sample_time=0.05))
    name = "switch(+)" if sense > 0 else "switch(-)"
    settings = SimulationSettings.from_problem(problem, policies=(name,), horizon=6.0,
                                               termination="horizon", refine=0)
    point = (0.12, -0.07)
    result = simulate(problem, [point], settings)
    expected = _sampled_switch_loop(problem, point, sense, 6.0)
    assert result.min_tension[0] == pytest.approx(expected, abs=1e-9)


def test_switch_policy_names_are_checked() -> None:
    from certify.simulate.policies import parse_policy

    assert parse_policy("switch(+)").kind == "switch"
    assert parse_policy("drift(+,-)") == parse_policy("drift( +,- )")
    assert parse_policy("drift(+,-)").signs == (1.0, -1.0)
    with pytest.raises(SimulationError, match="unknown disturbance policy 'switch"):
        parse_policy("switch(+,-)")
    with pytest.raises(SimulationError, match="a corner has three signs"):
        parse_policy("drift(+)")


def test_drift_policies_are_in_the_sampled_default_set_only() -> None:
    sampled = F3.with_switching(Switching("sampled", sample_time=0.01))
    layer = F3.with_switching(Switching("boundary_layer", layer_width=0.01))
    assert {"drift(+,+)", "drift(-,-)", "switch(+)"} <= set(default_policies(problem=sampled))
    assert "switch(+)" in default_policies(problem=layer)
    assert not any(p.startswith("drift") for p in default_policies(problem=layer))
    assert not any(p.startswith(("drift", "switch")) for p in default_policies(problem=F3))


# --------------------------------------------------------------------------- sampled loop


@pytest.mark.parametrize("termination", ["settled", "horizon"])
def test_sampled_block_loop_matches_the_general_loop(termination: str) -> None:
    """The sampled semantics' own loop (one step per sample, tensions by the block) gives
    the general loop's extremes, cables, times and stops: both step the same exact
    parabolas, and the general loop's refinement inside a sample moves nothing here."""
    from certify.simulate.integrate import make_schedule, run
    from certify.simulate.kernels import make_kernel
    from certify.simulate.model import ClosedLoopModel
    from certify.simulate.policies import PolicySigns
    from certify.simulate.sampled import run_sampled

    problem = F3.with_switching(Switching("sampled", sample_time=0.05))
    settings = SimulationSettings.from_problem(problem, termination=termination,
                                               horizon=20.0).resolve(problem)
    model = ClosedLoopModel(problem)
    kernel = make_kernel(model, "sampled", None, 0.05)
    schedule = make_schedule(settings)
    points = np.random.default_rng(4).uniform(-0.2, 0.2, (7, 2))
    targets = model.targets(points)

    def outcome(loop):
        signs = PolicySigns(settings.policies, model, model.start - targets, settings.seed,
                            int(schedule.decision.max()) + 1, schedule.grid)
        return loop(model, kernel, targets, signs, schedule, settings)

    fast, general = outcome(run_sampled), outcome(run)
    for a, b in ((fast.low, general.low), (fast.high, general.high)):
        np.testing.assert_allclose(a.tension, b.tension, rtol=0, atol=1e-9)
        assert np.array_equal(a.cable, b.cable)
        np.testing.assert_allclose(a.time, b.time, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.stop_time, general.stop_time, rtol=0, atol=1e-9)
    assert np.array_equal(fast.settled, general.settled)
