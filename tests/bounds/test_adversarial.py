"""Adversarial soundness of the x-y certificates, with an integrator and an optimiser of our own.

``tests/bounds/test_soundness.py`` asks :mod:`certify.simulate` (fixed policies) whether
certified set-points fail.  This file does not rely on it:

* :class:`Loop` integrates the closed loop (paper Eq. 15, zero orientation, the z
  axis held on its surface but simulated too) *exactly* for a disturbance that is
  piecewise constant on an arbitrary grid, for the three switching semantics, with
  formulas derived here (per axis u = x − x_d, s = u̇ + λu, u̇ = −λu + s):
  reaching/outside the layer ṡ = −k sgn s + δ (constant); ideal sliding
  u = u_s e^{−λt}, e = λ²u − δ; inside the layer ṡ = −(k/φ)(s − φδ/k), solved in
  closed form; sampled: the command held over a sample, a parabola.  It is checked
  against :mod:`certify.simulate` and against ``scipy.integrate.solve_ivp`` with
  the 6×6 statics (:func:`certify.robot.tensions_numeric`).
* :func:`worst_margin` minimises the smallest tension (minus t_min; or t_max minus
  the largest) over disturbance signals: a library of corners and one/two-switch
  signals per axis (the disturbance may also change *between* samples), refined by
  a batch differential evolution on bang-bang signals (pinned seeds).

Set-points are taken on the boundary of each certified piece (vertices and edge
points nudged 1e-7 m inward).  Tests that pass assert that nothing certified fails;
the boundary-layer regression tests replay counterexamples a review found, now fixed.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
from factories import slow_after

from certify.bounds import axis_band, static_reach, tight_bounds
from certify.errors import ProblemError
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
from certify.robot import NORMALS, cable_offsets, tensions_numeric
from certify.sets import PlanarSet as CertifiedRegion
from certify.simulate import SimulationSettings, simulate
from certify.workspace import certified_set as certified_region

QUADS = ((1, 1), (-1, 1), (-1, -1), (1, -1))


# --------------------------------------------------------------------------- integrator


def _phi1(lam, t):
    return -np.expm1(-lam * t) / lam


def _phi2(lam, t):
    x = lam * t
    return (x + np.expm1(-x)) / (lam * lam)


class Loop:
    """Exact closed loop of x, y and z (set-point depth = start depth), vectorised over a
    batch of (set-point, disturbance) columns.  Disturbance signs in [-1, 1] scale F."""

    def __init__(self, problem: Problem) -> None:
        r, c = problem.robot, problem.controller
        self.problem = problem
        self.m, self.g, self.a = r.mass, r.gravity, r.base_half_edge
        self.off = cable_offsets(r)
        self.lam = np.array(c.surface_slope[:3], float)
        self.f = np.array(problem.disturbance.force, float) / self.m
        self.k = self.f + np.array(c.reaching_rate[:3], float)
        self.start = np.array(problem.motion.start, float)
        sw = problem.switching
        self.kind = sw.kind
        self.phi = sw.layer_width
        self.T = sw.sample_time

    def tensions(self, pos: np.ndarray, e: np.ndarray) -> np.ndarray:
        """(B, 6) from positions (B, 3) and commands e (B, 3); G = g − e_z."""
        z, G = pos[:, 2:3], self.g - e[:, 2:3]
        N = z * (e[:, :2] @ NORMALS.T) + (pos[:, :2] @ NORMALS.T + self.a) * G
        q = np.linalg.norm(self.off[None] - pos[:, None, :], axis=2)
        return self.m * q / (6 * self.a * z) * N

    # one step with constant delta; returns u, s, flag, e at offset tau (and the event time)
    def _propagate(self, u, s, flag, delta, tau):
        lam, k = self.lam, self.k
        sg = np.sign(s)
        c = -k * sg + delta
        width = 0.0 if self.kind == "ideal" else self.phi
        te = np.where(flag, 0.0, np.maximum(np.abs(s) - width, 0.0) / (k - sg * delta))
        t1 = np.minimum(te, tau)
        ur = u * np.exp(-lam * t1) + s * _phi1(lam, t1) + c * _phi2(lam, t1)
        sr = s + c * t1
        rest = np.maximum(tau - te, 0.0)
        after = te <= tau
        if self.kind == "ideal":
            u2 = np.where(after, ur * np.exp(-lam * rest), ur)
            s2 = np.where(after, 0.0, sr)
            e2 = np.where(after, lam * lam * u2 - delta, -lam * (s2 - lam * u2) - k * sg)
        else:
            beta = k / self.phi
            s0 = np.where(after & ~flag, sg * self.phi, sr)
            sinf = delta / beta
            ds = s0 - sinf
            dl = lam - beta
            small = np.abs(dl * rest) < 1e-9
            psi = np.where(small, rest * np.exp(-lam * rest),
                           (np.exp(-beta * rest) - np.exp(-lam * rest)) / np.where(small, 1.0, dl))
            ui = ur * np.exp(-lam * rest) + sinf * _phi1(lam, rest) + ds * psi
            u2 = np.where(after, ui, ur)
            s2 = np.where(after, sinf + ds * np.exp(-beta * rest), sr)
            e2 = -lam * (s2 - lam * u2) - k * np.clip(s2 / self.phi, -1.0, 1.0)
        return u2, s2, flag | after, e2, te

    def run(self, set_points: np.ndarray, signs: np.ndarray, horizon: float, sub: int = 2,
            trace: bool = False):
        """signs (B, K, 2 or 3) piecewise constant on K equal intervals.  Returns the
        (B,) smallest margin min(t − t_min, t_max − t) over cables and evaluation times,
        and, with ``trace``, a list of (t, u, v, s, e, tensions) records."""
        lim = self.problem.tension_limits
        signs = np.asarray(signs, float)
        B, K, nd = signs.shape
        if nd == 2:
            signs = np.concatenate([signs, np.zeros((B, K, 1))], axis=2)
        pd = np.column_stack([np.broadcast_to(np.asarray(set_points, float), (B, 2)),
                              np.full(B, self.start[2])])
        lam, k, f = self.lam, self.k, self.f
        h = horizon / K
        u = self.start - pd
        v = np.zeros((B, 3))
        worst = np.full(B, np.inf)
        rec = []

        def fold(t, uu, vv, ss, ee):
            nonlocal worst
            ten = self.tensions(pd + uu, ee)
            mg = (ten - lim.minimum).min(axis=1)
            if lim.maximum is not None:
                mg = np.minimum(mg, (lim.maximum - ten).min(axis=1))
            worst = np.minimum(worst, mg)
            if trace:
                rec.append((t, uu.copy(), vv.copy(), ss.copy(), ee.copy(), ten))

        if self.kind == "sampled":
            T = self.T
            n_samp = int(np.ceil(horizon / T - 1e-9))
            cuts = np.unique(np.concatenate([np.arange(n_samp + 1) * T, np.arange(K + 1) * h]))
            cuts = cuts[cuts <= horizon * (1 + 1e-12)]
            a_cmd = -lam * v - k * np.sign(v + lam * u)
            fold(0.0, u, v, v + lam * u, a_cmd)
            for t0, t1 in itertools.pairwise(cuts):
                if t1 - t0 < 1e-12:
                    continue
                if t0 > 0 and abs(t0 / T - round(t0 / T)) < 1e-9:
                    a_cmd = -lam * v - k * np.sign(v + lam * u)
                    fold(t0, u, v, v + lam * u, a_cmd)
                w = a_cmd + signs[:, min(int(t0 / h + 1e-9), K - 1), :] * f
                dt = t1 - t0
                for tau in np.linspace(0.0, dt, sub + 1)[1:]:
                    uu, vv = u + v * tau + 0.5 * w * tau * tau, v + w * tau
                    fold(t0 + tau, uu, vv, vv + lam * uu, a_cmd)
                u, v = u + v * dt + 0.5 * w * dt * dt, v + w * dt
            return (worst, rec) if trace else worst

        s = lam * u
        flag = (s == 0) if self.kind == "ideal" else (np.abs(s) <= self.phi)
        for j in range(K):
            delta = signs[:, j, :] * f
            t0 = j * h
            taus = list(np.linspace(0.0, h, sub + 1))
            if self.kind == "boundary_layer":  # the layer transient after a change of d
                taus += [c_ * self.phi / kk for c_ in (0.5, 2.0) for kk in k[:2]
                         if c_ * self.phi / kk < h]
            for tau in sorted(taus):
                uu, ss, _, ee, _ = self._propagate(u, s, flag, delta, tau)
                fold(t0 + tau, uu, ss - lam * uu, ss, ee)
            # both one-sided commands at each reaching instant inside the step
            te = self._propagate(u, s, flag, delta, h)[4]
            for ax in range(3):
                hit = ~flag[:, ax] & (te[:, ax] <= h)
                if hit.any():
                    tau = np.repeat(np.where(hit, te[:, ax], h)[:, None], 3, axis=1)
                    uu, ss, _, ee, _ = self._propagate(u, s, flag, delta, tau)
                    fold(t0 + tau[:, 0], uu, ss - lam * uu, ss, ee)
                    if self.kind == "ideal":
                        el = ee.copy()
                        vl = ss[:, ax] - lam[ax] * uu[:, ax]
                        el[:, ax] = -lam[ax] * vl - k[ax] * np.sign(s[:, ax])
                        fold(t0 + tau[:, 0], uu, ss - lam * uu, ss, el)
            u, s, flag, _, _ = self._propagate(u, s, flag, delta, h)
        return (worst, rec) if trace else worst


# --------------------------------------------------------------------------- optimiser


def library(K: int, n_times: int = 5) -> np.ndarray:
    """(L, K, 3): the four corners, and each corner with one or both horizontal axes
    flipped at one of n_times instants (independently per axis); d_z = −F_z."""
    times = np.unique(np.round(np.linspace(0, K, n_times + 2)[1:-1]).astype(int))
    out = []
    for c in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        base = np.broadcast_to(np.array([c[0], c[1], -1.0]), (K, 3))
        out.append(base)
        for i in times:
            for ax in (0, 1):
                s = base.copy()
                s[i:, ax] *= -1
                out.append(s)
            for j in times:
                s = base.copy()
                s[i:, 0] *= -1
                s[j:, 1] *= -1
                out.append(s)
    return np.array(out)


def horizon_for(problem: Problem, pts: np.ndarray) -> float:
    c = problem.controller
    lam = np.array(c.surface_slope[:2])
    eta = np.array(c.reaching_rate[:2])
    D = np.abs(pts - np.array(problem.motion.start[:2])).max(axis=0)
    return float(np.max(lam * D / eta)) + 7.0 / float(lam.min())


def margins(loop: Loop, pts: np.ndarray, sig: np.ndarray, horizon: float, rep: int) -> np.ndarray:
    """pts (n, 2), sig (n, L, K, 3) -> (n, L); each interval integrated in ``rep`` steps."""
    n, L = sig.shape[:2]
    S = np.repeat(sig, rep, axis=2).reshape(n * L, -1, 3)
    P = np.repeat(pts, L, axis=0)
    out = np.concatenate([loop.run(P[i:i + 4096], S[i:i + 4096], horizon)
                          for i in range(0, n * L, 4096)])
    return out.reshape(n, L)


def worst_margin(problem: Problem, pts: np.ndarray, *, K: int = 16, rep: int = 6,
                 n_times: int = 5, top: int = 3, pop: int = 16, gens: int = 8,
                 seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(margin per point (n,), the worst signal per point (n, K, 3)): the library on every
    point, then differential evolution (bang-bang, pinned seed) on the ``top`` worst."""
    loop = Loop(problem)
    hz = horizon_for(problem, pts)
    lib = library(K, n_times)
    m = margins(loop, pts, np.broadcast_to(lib, (len(pts), *lib.shape)), hz, rep)
    best = m.min(axis=1)
    best_sig = lib[m.argmin(axis=1)]
    if gens and top:
        rng = np.random.default_rng(seed)
        idx = np.argsort(best)[:top]
        n = len(idx)
        X = rng.choice([-1.0, 1.0], size=(n, pop, K, 3))
        X[:, :, :, 2] = -1.0
        seeds = lib[np.argsort(m[idx], axis=1)[:, :pop // 2]]
        X[:, :pop // 2] = seeds
        fit = margins(loop, pts[idx], X, hz, rep)
        rows = np.arange(n)[:, None]
        for _ in range(gens):
            a, b, c = (rng.integers(0, pop, size=(n, pop)) for _ in range(3))
            elite = X[rows, np.repeat(fit.argmin(axis=1)[:, None], pop, 1)]
            mut = np.where(rng.random((n, pop, 1, 1)) < 0.5, X[rows, a], elite) \
                + rng.uniform(0.5, 1.0, (n, pop, 1, 1)) * (X[rows, b] - X[rows, c])
            cross = rng.random((n, pop, K, 3)) < rng.uniform(0.1, 0.9, (n, pop, 1, 1))
            trial = np.where(np.where(cross, mut, X) >= 0, 1.0, -1.0)
            ft = margins(loop, pts[idx], trial, hz, rep)
            better = ft < fit
            X = np.where(better[..., None, None], trial, X)
            fit = np.where(better, ft, fit)
        j = fit.argmin(axis=1)
        improved = fit[np.arange(n), j] < best[idx]
        best[idx] = np.minimum(best[idx], fit[np.arange(n), j])
        best_sig[idx[improved]] = X[np.arange(n), j][improved]
    return best, best_sig


def boundary_points(region: CertifiedRegion, per_edge: int = 3, nudge: float = 1e-7) -> np.ndarray:
    """Vertices and edge points of every piece, nudged inward."""
    pts = []
    for piece in region.nonempty_pieces:
        V = piece.vertices
        centre = V.mean(axis=0)
        for i in range(len(V)):
            for t in np.linspace(0.0, 1.0, per_edge, endpoint=False):
                q = (1 - t) * V[i] + t * V[(i + 1) % len(V)]
                d = centre - q
                pts.append(q + nudge * d / max(np.linalg.norm(d), 1e-15))
    pts = np.array(pts)
    assert region.contains_points(pts).all()
    return pts


def assert_no_certified_failure(problem: Problem, method: str, *, allow_empty: bool = False,
                                **kw) -> float:
    """Optimise the disturbance at every boundary point of the region; assert none fails.
    ``allow_empty`` (for the regression tests): an empty region passes, since a fix may
    stop certifying the counterexample altogether."""
    region = certified_region(problem, method)
    if allow_empty and not region.area:
        return float("inf")
    if not (region.area and region.area > 0):
        raise RuntimeError("nothing certified: the test would be vacuous")
    pts = boundary_points(region)
    worst, _ = worst_margin(problem, pts, **kw)
    i = int(worst.argmin())
    assert worst[i] >= -1e-9, (f"{method} certifies {pts[i]} but an optimised disturbance "
                               f"takes a tension {worst[i]:.4g} N past its limit")
    return float(worst.min())


# --------------------------------------------------------------------------- problems


def table1(force: int) -> Problem:
    return load_problem(f"problems/acc2004-table1-xy-F{force}.toml")


def make_problem(*, a=0.4728, b=0.1485, m=11.68, lam=(0.1, 0.1), eta=(0.1, 0.1),
                 F=(3.0, 3.0, 0.0), start=(0.0, 0.0, 1.0), limits=None,
                 switching=None) -> Problem:
    pr = Problem(name="adversarial", source="tests/bounds/test_adversarial.py",
                 robot=Robot(m, (0.58, 0.58, 1.16), a, b, 9.81),
                 controller=Controller((lam[0], lam[1], lam[0], lam[0], lam[0], lam[0]),
                                       (eta[0], eta[1], eta[0], 0.1, 0.1, 0.1)),
                 disturbance=Disturbance(tuple(float(v) for v in F)),  # type: ignore[arg-type]
                 motion=Motion("xy", tuple(float(v) for v in start)))  # type: ignore[arg-type]
    if limits is not None:
        pr = replace(pr, tension_limits=TensionLimits(*limits))
    if switching is not None:
        pr = pr.with_switching(switching)
    return pr


def t_bar(problem: Problem) -> float:
    lam = np.array(problem.controller.surface_slope[:2])
    eta = np.array(problem.controller.reaching_rate[:2])
    return max(float(np.max(lam * static_reach(problem, q) / eta)) for q in QUADS)


def largest_sample_time(problem: Problem, method: str) -> Problem:
    """The problem under sampled switching with the largest T (of a geometric ladder below
    the largest T certify accepts) whose region is non-empty."""
    lo, hi = 0.0, 1.0 / max(problem.controller.surface_slope[:3])
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        try:
            certified_region(problem.with_switching(Switching("sampled", sample_time=mid)), method)
            lo = mid
        except ProblemError:
            hi = mid
    for frac in (0.98, 0.9, 0.8, 0.65, 0.5, 0.35, 0.2):
        pr = problem.with_switching(Switching("sampled", sample_time=frac * lo))
        if certified_region(pr, method).area:
            return pr
    raise AssertionError("no sample time certifies anything")


# --------------------------------------------------------------------------- the integrator itself


@pytest.mark.parametrize(("kind", "value"), [("ideal", None), ("boundary_layer", 0.05),
                                             ("sampled", 0.05)])
def test_integrator_agrees_with_certify_simulate(kind: str, value: float | None) -> None:
    sw = (Switching() if kind == "ideal" else Switching("boundary_layer", layer_width=value)
          if kind == "boundary_layer" else Switching("sampled", sample_time=value))
    pr = make_problem(lam=(0.5, 0.5), eta=(0.3, 0.3), switching=sw)
    pts = np.random.default_rng(1).uniform(-0.2, 0.2, size=(5, 2))
    loop = Loop(pr)
    for policy, signs, flip in [("corner(+,-)", (1, -1), None), ("corner(-,-)", (-1, -1), None),
                                ("late_flip(+,-;t=0.5)", (1, -1), 30)]:
        # this file's integrator runs 12 s: so does certify.simulate
        settings = SimulationSettings.from_problem(pr, policies=[policy], horizon=12.0,
                                                   termination="horizon")
        ref = simulate(pr, pts, settings).min_tension
        sig = np.broadcast_to(np.array(signs, float), (len(pts), 60, 2)).copy()
        if flip:
            sig[:, flip:] *= -1
        mine = loop.run(pts, sig, 12.0, sub=8)
        assert np.allclose(mine, ref, atol=2e-3), (policy, mine, ref)


def _ivp_min_tension(problem: Problem, set_point, switch: float, before, after,
                     horizon: float) -> float:
    """Smallest tension by solve_ivp (DOP853, tight tolerances) and the 6×6 statics, for a
    disturbance ``before`` then ``after`` (signs, 3 components) from t = switch."""
    from scipy.integrate import solve_ivp

    r, c = problem.robot, problem.controller
    lam = np.array(c.surface_slope[:3])
    f = np.array(problem.disturbance.force) / r.mass
    k = f + np.array(c.reaching_rate[:3])
    pd = np.array([set_point[0], set_point[1], problem.motion.start[2]])
    sw = problem.switching
    slide = np.zeros(3, bool)
    y = np.concatenate([np.array(problem.motion.start, float), np.zeros(3)])
    slide |= (y[3:] + lam * (y[:3] - pd)) == 0
    worst = np.inf
    held = None

    def command(x, v, dm):
        s = v + lam * (x - pd)
        if sw.kind == "ideal":
            return np.where(slide, -lam * v - dm, -lam * v - k * np.sign(s))
        if sw.kind == "boundary_layer":
            return -lam * v - k * np.clip(s / sw.layer_width, -1, 1)
        return held

    cuts = [0.0, switch, horizon]
    if sw.kind == "sampled":
        cuts = sorted(set(np.round(np.arange(0, horizon + 1e-12, sw.sample_time), 12)) | {switch})
    for t0, t1 in itertools.pairwise(cuts):
        dm = (np.asarray(before) if t0 < switch else np.asarray(after)) * f
        if sw.kind == "sampled":
            if abs(t0 / sw.sample_time - round(t0 / sw.sample_time)) < 1e-9:
                held = -lam * y[3:] - k * np.sign(y[3:] + lam * (y[:3] - pd))
        t = t0
        while t1 - t > 1e-12:
            events = []
            if sw.kind == "ideal":
                for j in np.flatnonzero(~slide):
                    def ev(tt, yy, j=j):
                        return yy[3 + j] + lam[j] * (yy[j] - pd[j])
                    ev.terminal = True  # type: ignore[attr-defined]
                    events.append((j, ev))

            def rhs(tt, yy, dm=dm):
                return np.concatenate([yy[3:], command(yy[:3], yy[3:], dm) + dm])

            sol = solve_ivp(rhs, (t, t1), y, method="DOP853", rtol=1e-11, atol=1e-13,
                            events=[e for _, e in events] or None, dense_output=True)
            for tt in np.linspace(t, sol.t[-1], max(6, int(600 * (sol.t[-1] - t) / horizon))):
                yy = sol.sol(tt)
                e = command(yy[:3], yy[3:], dm)
                ten = tensions_numeric(r, yy[:3], r.mass * np.array([e[0], e[1], e[2] - r.gravity]))
                worst = min(worst, float(ten.min()))
            y = sol.y[:, -1].copy()
            if sol.status == 1:
                for n, (j, _) in enumerate(events):
                    if len(sol.t_events[n]):
                        slide[j] = True
            t = sol.t[-1]
    return worst


@pytest.mark.parametrize(("kind", "value"), [("ideal", None), ("boundary_layer", 0.05),
                                             ("sampled", 0.1)])
def test_integrator_agrees_with_solve_ivp_and_statics(kind: str, value: float | None) -> None:
    sw = (Switching() if kind == "ideal" else Switching("boundary_layer", layer_width=value)
          if kind == "boundary_layer" else Switching("sampled", sample_time=value))
    pr = make_problem(lam=(0.5, 0.5), eta=(0.3, 0.3), F=(3.0, 3.0, 2.0), switching=sw)
    pt = np.array([0.12, -0.07])
    ref = _ivp_min_tension(pr, pt, 4.0, (1, -1, -1), (-1, 1, 1), 8.0)
    sig = np.zeros((1, 80, 3))
    sig[0, :40] = (1, -1, -1)
    sig[0, 40:] = (-1, 1, 1)
    mine = Loop(pr).run(pt[None], sig, 8.0, sub=6)[0]
    assert mine == pytest.approx(ref, abs=5e-3)


# --------------------------------------------------------------------------- soundness (pass)


@pytest.mark.parametrize("method", ["paper", "tight", "phase"])
@pytest.mark.parametrize("force", slow_after(1, [3, 0]))
def test_table1_boundary_survives_optimised_disturbances(force: int, method: str) -> None:
    assert_no_certified_failure(table1(force), method)


#: Ideal-sliding problems aimed at the weak spots of the derivations.
IDEAL_CASES = {
    # tiny eta: long reaching, T̄ large, the wedge is off (λT̄ > 1)
    "tiny-eta-offcentre": dict(lam=(0.3, 0.3), eta=(0.004, 0.004), F=(4.0, 2.0, 0.0),
                               start=(0.08, -0.1, 1.2)),
    # λT̄ just below 1: the wedge is on and as wide as it gets
    "lambda-T-near-1": dict(lam=(1.0, 1.0), eta=(0.3, 0.3), F=(3.0, 3.0, 0.0)),
    # λ_x ≠ λ_y, pretension and winch limit, start far off centre
    "unequal-lambda-limits": dict(lam=(0.2, 0.5), eta=(0.1, 0.05), F=(5.0, 1.0, 0.0),
                                  start=(-0.12, 0.06, 0.8), limits=(3.0, 60.0)),
    # another robot, a vertical disturbance bound, large η
    "vertical-force-large-eta": dict(a=0.6, b=0.1, m=25.0, lam=(0.15, 0.15), eta=(0.8, 0.8),
                                     F=(10.0, 10.0, 20.0), start=(0.03, 0.02, 1.5)),
}


@pytest.mark.parametrize("method", ["paper", "tight", "phase"])
@pytest.mark.parametrize("case", slow_after(1, list(IDEAL_CASES)))
def test_ideal_problems_survive_optimised_disturbances(case: str, method: str) -> None:
    pr = make_problem(**IDEAL_CASES[case])
    if case == "lambda-T-near-1":
        assert 0.8 < pr.controller.surface_slope[0] * t_bar(pr) < 1.0
    if certified_region(pr, method).area:
        assert_no_certified_failure(pr, method)


@pytest.mark.slow
def test_sampled_switching_at_the_largest_certifying_period_survives() -> None:
    """Sampled switching with T as large as still certifies something (a fraction of the
    largest T certify accepts); the disturbance may change between samples."""
    base = make_problem(lam=(1.0, 1.0), eta=(0.2, 0.2), F=(3.0, 2.0, 0.0), start=(0.02, -0.03, 1.0))
    for method in ("tight", "phase"):
        pr = largest_sample_time(base, method)
        assert_no_certified_failure(pr, method, K=16, rep=4, n_times=4, gens=5)


@pytest.mark.slow
def test_sampled_switching_unequal_slopes_and_limits_survive() -> None:
    pr = make_problem(lam=(0.8, 1.6), eta=(0.3, 0.3), F=(4.0, 4.0, 3.0), start=(-0.05, 0.04, 0.9),
                      limits=(2.0, 80.0))
    pr = largest_sample_time(pr, "tight")
    assert_no_certified_failure(pr, "tight", K=16, rep=4, n_times=4, gens=5)


def test_boundary_layer_phase_survives_off_centre() -> None:
    """phase under a boundary layer: its late window's ε box (up to s̄/λ + φ²/k) covers the
    drift behind the start that the band's position claim once missed (regression tests below)."""
    pr = make_problem(lam=(0.5, 0.5), eta=(0.1, 0.1), F=(2.0, 1.5, 0.0), start=(0.1, -0.08, 1.0),
                      switching=Switching("boundary_layer", layer_width=0.02))
    assert 0.8 < 0.5 * t_bar(pr) < 1.0  # the wedge is on, and the early window long
    assert_no_certified_failure(pr, "phase")


# --------------------------------------------------------------------------- derivations


def _trajectories(problem: Problem, pts: np.ndarray, n_random: int = 6, K: int = 16,
                  seed: int = 3) -> tuple[np.ndarray, list]:
    """Every point under a library subset and random bang-bang signals: (set-points, trace)."""
    rng = np.random.default_rng(seed)
    lib = library(K, 3)
    sig = np.concatenate([lib, rng.choice([-1.0, 1.0], size=(n_random, K, 3))])
    P = np.repeat(pts, len(sig), axis=0)
    S = np.repeat(np.tile(sig, (len(pts), 1, 1)), 6, axis=1)
    _, rec = Loop(problem).run(P, S, horizon_for(problem, pts), sub=3, trace=True)
    return P, rec


def _claims(problem: Problem, quadrant):
    """Per axis (D̄, λ, η, f, k, Band) of the quadrant, and T̄, as certify.bounds derives them."""
    reach = static_reach(problem, quadrant)
    lam = np.array(problem.controller.surface_slope[:2])
    first = [axis_band(problem, j, float(reach[j])) for j in range(2)]
    tb = float(np.max(lam * reach / np.array([b.rate for b in first])))
    bands = [axis_band(problem, j, float(reach[j]), tb) for j in range(2)]
    return bands, tb


def check_state_claims(problem: Problem, P: np.ndarray, rec: list, *, only: str | None = None):
    """Assert the simulated states lie in the sets every method's derivation claims.

    Per axis, σ = sign D, r = σ(x_d − x): σ(x − x_0) ∈ [−undershoot, D + overshoot];
    σẋ ≤ λD + speed; σe ∈ [−λ²D − f − e_low, k + e_high] (tight, phase early);
    ideal: σe ≤ 3f + η (paper); t ≤ T̄: σ(x − x_0) ≤ (λD + speed)T̄ (phase early);
    t ≥ T̄ + settle: σe + λ²r ∈ [β_lo, β_hi];
    t ≥ T̄: r ∈ [ρ_lo D e^{−λt} + ε_lo, ρ_hi D e^{−λt} + ε_hi]
    with ρ ∈ [1 − λT̄, e^{λT̄}]; one λ and ideal sliding: the fractions r_j/D_j within a
    factor κ = e^{λT̄}/(1 − λT̄) of each other (the wedge)."""
    start = np.array(problem.motion.start[:2])
    lam = np.array(problem.controller.surface_slope[:2])
    eta = np.array(problem.controller.reaching_rate[:2])
    f = np.array(problem.disturbance.force[:2]) / problem.robot.mass
    k = f + eta
    sig = np.where(P - start >= 0, 1.0, -1.0)
    D = np.abs(P - start)
    tol = 1e-9
    per_q = {}
    for q in QUADS:
        per_q[q] = _claims(problem, q)
    qs = [tuple(int(v) for v in row) for row in sig]
    B = np.array([[[per_q[q][0][j].__getattribute__(n) for n in
                    ("undershoot", "overshoot", "speed", "e_low", "e_high", "beta_low",
                     "beta_high", "eps_low", "eps_high", "settle")] for j in range(2)]
                  for q in qs])
    tb = np.array([per_q[q][1] for q in qs])
    under, over, speed, e_low, e_high, b_lo, b_hi, eps_lo, eps_hi, settle = np.moveaxis(B, 2, 0)
    t_late = tb + settle.max(axis=1)
    ideal = problem.switching.kind == "ideal"
    boxes = {q: tight_bounds(problem, q).position_box() for q in QUADS}
    # the held z axis: its wobble (box) and G = g − e_z (tight's vertices; G is constant in p)
    whole = tight_bounds(problem, (1, 1)).phases[0]
    assert not np.any(whole.M[:, 5, :]) and not np.any(whole.M[:, 2, :])
    G_lo, G_hi = whole.c[:, 5].min(), whole.c[:, 5].max()
    z_wobble = 0.5 * (boxes[(1, 1)][1][2] - boxes[(1, 1)][0][2])
    box_lo = np.array([boxes[q][0][:2] for q in qs])
    box_hi = np.array([boxes[q][1][:2] for q in qs])

    def rec_z(u3, e3):
        return u3[:, 2], e3[:, 2]

    for t, u, v, _s, e, _ in rec:
        t = np.broadcast_to(np.asarray(t, float), (len(P),))[:, None]
        u_full, e_full = u, e
        u, v, e = u[:, :2], v[:, :2], e[:, :2]
        r = -sig * u                         # σ(x_d − x)
        prog = D - r                         # σ(x − x_0)
        se = sig * e
        checks = {
            "position": (prog >= -under - tol) & (prog <= D + over + tol),
            "speed": sig * v <= lam * D + speed + tol,
            "force": (se >= -lam**2 * D - f - e_low - tol) & (se <= k + e_high + tol),
        }
        if ideal:
            checks["paper"] = (se <= 3 * f + eta + tol) & (se >= -lam**2 * D - f - tol)
        early = t <= t_late[:, None]
        checks["early"] = ~early | (prog <= (lam * D + speed) * t_late[:, None] + tol)
        late = t >= tb[:, None]
        settled = t >= t_late[:, None]
        rho_lo, rho_hi = 1 - lam * tb[:, None], np.exp(lam * tb[:, None])
        decay = D * np.exp(-lam * t)
        checks["late"] = ((~settled | ((se + lam**2 * r >= b_lo - tol)
                                       & (se + lam**2 * r <= b_hi + tol)))
                          & (~late | ((r >= np.minimum(rho_lo, 0) * decay + eps_lo - tol)
                                      & (r <= rho_hi * decay + eps_hi + tol))))
        if ideal and np.isclose(lam[0], lam[1]):
            kap = np.exp(lam[0] * tb) / (1 - lam[0] * tb)
            frac = np.where(D > 1e-6, r / np.maximum(D, 1e-300), np.nan)
            both = late[:, 0] & np.all(D > 1e-6, axis=1) & (1 - lam[0] * tb > 0)
            lo_f, hi_f = frac.min(axis=1), frac.max(axis=1)
            ok = ~both | (hi_f <= kap * lo_f + tol)
            checks["wedge"] = np.repeat(ok[:, None], 2, axis=1)
        # the vertical (with_vertical / vertical_at_rest) and the box of positions that the
        # tension limits' cable-length ranges are taken over
        uz, ez = rec_z(u_full, e_full)
        G = problem.robot.gravity - ez
        vertical = (np.abs(uz) <= z_wobble + tol) & (G >= G_lo - tol) & (G <= G_hi + tol)
        checks["vertical"] = np.repeat(vertical[:, None], 2, axis=1)
        pos = P + u
        checks["box"] = (pos >= box_lo - tol) & (pos <= box_hi + tol)
        for name, ok in checks.items():
            if only is not None and name != only:
                continue
            bad = (~np.asarray(ok)).any(axis=1)
            assert not bad.any(), (f"claim {name!r} fails at t = {float(t[bad][0, 0]):.4g} s "
                                   f"for set-point {P[bad][0]}")


def _claim_points(problem: Problem) -> np.ndarray:
    """Set-points inside the hexagon: random, on the axes through the start (D = 0), tiny D."""
    rng = np.random.default_rng(5)
    p0 = np.array(problem.motion.start[:2])
    a = problem.robot.base_half_edge
    pts = [p0, p0 + np.array([1e-4, 0.0]), p0 + np.array([0.0, -1e-4])]
    for ang in rng.uniform(0, 2 * np.pi, 6):
        pts.append(p0 + rng.uniform(0.05, 0.45) * a * np.array([np.cos(ang), np.sin(ang)]))
    pts += [p0 + np.array(d) for d in ((0.1 * a, 0.0), (0.0, -0.1 * a), (-0.2 * a, 1e-3))]
    pts = np.array(pts)
    # only set-points inside the hexagon: the others are certified by no method (and the
    # reach rows, hence T̄, do not cover them)
    return pts[np.all(pts @ NORMALS.T + a >= 0, axis=1)]


@pytest.mark.parametrize("case", ["table1-F3", "lambda-T-near-1", "unequal-lambda-limits",
                                  "tiny-eta-offcentre", "vertical-force-large-eta", "sampled"])
def test_simulated_states_lie_in_the_claimed_sets(case: str) -> None:
    """Every intermediate claim of bounds.py (Eq. 28, tight's interval, phase's early and
    late windows, ρ, the wedge, the sampled Band) holds on simulated trajectories."""
    if case == "table1-F3":
        pr = table1(3)
    elif case == "sampled":
        pr = make_problem(lam=(0.5, 0.5), eta=(0.3, 0.3), F=(3.0, 3.0, 2.0),
                          switching=Switching("sampled", sample_time=0.1))
    else:
        pr = make_problem(**IDEAL_CASES[case])
    P, rec = _trajectories(pr, _claim_points(pr))
    check_state_claims(pr, P, rec)


# --------------------------------------------------------------------------- counterexamples

def _face_problem(y0: float, lam: float, phi: float) -> Problem:
    """Table I robot and 3 N, start near the bottom face of the hexagon (cable 3 binds)."""
    return make_problem(lam=(lam, lam), eta=(0.1, 0.1), F=(3.0, 3.0, 0.0), start=(0.0, y0, 1.0),
                        switching=Switching("boundary_layer", layer_width=phi))


def _hold_then_flip(n: int, K: int, flip: int, ax: int = 1, sign: float = -1.0) -> np.ndarray:
    sig = np.zeros((n, K, 3))
    sig[:, :flip, ax] = sign
    sig[:, flip:, ax] = -sign
    return sig


# Regression: tight under a boundary layer once certified this start, which a disturbance
# holding s at -s̄ drives 4.3 cm behind the start and cable 3 to -3.37 N (the band's
# undershoot was 0 for D < s̄/λ; now s̄/λ, with speed 2s̄ and e_low 2λs̄).
def test_boundary_layer_tight_start_point_stays_in_tension() -> None:
    pr = _face_problem(-0.2086, lam=0.5, phi=0.03)
    start = np.array([[0.0, -0.2086]])
    if not certified_region(pr, "tight").contains_points(start).all():
        return  # not certified any more: nothing to survive
    # three witnesses: this file's integrator, solve_ivp + 6x6 statics, certify.simulate
    mine = Loop(pr).run(start, _hold_then_flip(1, 160, 120), 16.0, sub=4)[0]
    ivp = _ivp_min_tension(pr, start[0], 12.0, (0, -1, 0), (0, 1, 0), 16.0)
    sim = simulate(pr, start, SimulationSettings.from_problem(
        pr, semantics="boundary_layer", layer_width=0.03,
        policies=["late_flip(-,-;t=0.9)"])).min_tension[0]
    if not (abs(mine - ivp) < 2e-2 and abs(sim - ivp) < 2e-2):  # not an AssertionError
        raise RuntimeError(f"witnesses disagree: {mine}, {ivp}, {sim}")
    assert min(mine, ivp, sim) >= 0, f"certified start point: min tension {ivp:.3f} N"


# Regression: this problem's whole tight region lay in the strip D_y < s̄/λ where the old
# band was wrong; every probed edge failed (worst -1.83 N).
def test_boundary_layer_tight_boundary_survives_optimised_disturbance() -> None:
    pr = _face_problem(-0.2047, lam=1.0, phi=0.05)
    assert_no_certified_failure(pr, "tight", allow_empty=True, gens=4)


# Regression: for D < s̄/λ the band's position, speed, force and position-box claims
# must cover the axis settling s̄/λ behind its start.
@pytest.mark.parametrize("claim", ["position", "speed", "force", "box"])
def test_boundary_layer_band_claims_hold_for_short_moves(claim: str) -> None:
    pr = _face_problem(-0.2047, lam=1.0, phi=0.05)
    P = np.array([[0.0, -0.2047], [0.02, -0.2047 + 0.01]])
    K = 200
    sig = np.concatenate([_hold_then_flip(2, K, 150), _hold_then_flip(2, K, 150, ax=0, sign=1.0)])
    P = np.concatenate([P, P])
    _, rec = Loop(pr).run(P, sig, 20.0, sub=3, trace=True)
    check_state_claims(pr, P, rec, only=claim)


@pytest.mark.parametrize("switching", [Switching(), Switching("boundary_layer", layer_width=0.05),
                                       Switching("sampled", sample_time=0.02)])
@pytest.mark.parametrize("method", ["paper", "tight", "phase"])
def test_every_method_contains_rest_at_the_set_point(method: str, switching: Switching) -> None:
    """static_reach's "excludes nothing certifiable": every method's states include the
    rest at the set-point (e = 0, z = z_c, G = g), so certified set-points lie in the
    hexagon n_i·p + a ≥ 0, inside the reach box."""
    from certify.bounds import get_method
    from certify.conditions import numerator_at, numerator_lower_bound

    if method == "paper" and switching.kind != "ideal":
        pytest.skip("paper covers ideal sliding only")
    pr = make_problem(lam=(0.5, 0.8), eta=(0.3, 0.3), F=(3.0, 2.0, 1.0), start=(0.05, -0.04, 1.1),
                      switching=switching)
    rng = np.random.default_rng(2)
    start = np.array(pr.motion.start[:2])
    for q in QUADS:
        bounds = get_method(method)(pr, q)
        reach = static_reach(pr, q)
        p = start + rng.uniform(0, 1, size=(50, 2)) * reach * np.array(q)
        rest = np.column_stack([p, np.full(len(p), pr.motion.depth), np.zeros((len(p), 2)),
                                np.full(len(p), pr.robot.gravity)])
        assert np.all(numerator_lower_bound(pr, bounds, p) <= numerator_at(pr, rest) + 1e-12)
        assert np.all(bounds.A_extra @ p.T <= bounds.b_extra[:, None] + 1e-12)
    for pc in certified_region(pr, method).nonempty_pieces:
        assert np.all(pc.vertices @ NORMALS.T + pr.robot.base_half_edge >= -1e-9)


def test_boundary_layer_vertical_and_late_claims_hold() -> None:
    """Under a boundary layer the held z axis (F_z > 0) stays in its wobble and G interval,
    and the late window (β, ε boxes) holds even for short moves: only the whole-motion
    position/speed/force claims once broke (regression tests above)."""
    pr = make_problem(lam=(1.0, 1.0), eta=(0.1, 0.1), F=(3.0, 3.0, 2.0), start=(0.0, -0.2047, 1.0),
                      switching=Switching("boundary_layer", layer_width=0.05))
    P, rec = _trajectories(pr, _claim_points(pr))
    for claim in ("vertical", "late"):
        check_state_claims(pr, P, rec, only=claim)
