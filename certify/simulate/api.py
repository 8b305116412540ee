"""The simulator's entry points: :func:`simulate` (a batch) and :func:`trajectory` (one run).

A set-point *fails* if some cable's tension goes below the threshold at some
time under some policy (the limit t → ∞ included).  A simulation can only find
failures: a set-point reported safe is safe for the policies tried, not
certified.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from certify.errors import SimulationError
from certify.problem import Problem
from certify.simulate.integrate import RunOutcome, Schedule, make_schedule, run
from certify.simulate.kernels import RIGHT, Kernel, Sampled, make_kernel
from certify.simulate.model import ClosedLoopModel
from certify.simulate.policies import PolicySigns, default_policies
from certify.simulate.results import (
    ASSUMPTIONS,
    HORIZON_ASSUMPTIONS,
    SimulationResult,
    Trajectory,
)
from certify.simulate.sampled import run_sampled
from certify.simulate.settings import SimulationSettings

#: Relative rounding of an evaluated tension: a set-point is safe when its minimum
#: tension is at least the threshold less ROUNDING × max(1 N, its largest tension), so
#: that a tension exactly at the threshold (at rest on the edge of the statically
#: feasible set, say, where it is 0 and evaluates to ±1e-14 N) is no failure.
ROUNDING = 1e-12


def _prepared(problem: Problem, settings: SimulationSettings | None,
              **changes: Any) -> tuple[SimulationSettings, ClosedLoopModel, Kernel]:
    """Resolved settings, the model and the kernel of a simulation of ``problem``."""
    if settings is None:
        settings = SimulationSettings.from_problem(problem)
    elif not isinstance(settings, SimulationSettings):
        raise SimulationError(f"settings must be a SimulationSettings, got "
                              f"{type(settings).__name__}")
    if changes:
        settings = settings.replace(**changes)
    settings = settings.resolve(problem)
    model = ClosedLoopModel(problem)
    if np.any(model.F / model.m >= model.k):  # pragma: no cover - k = F/m + eta, eta > 0
        raise SimulationError("the switching gain k must exceed F/m")
    kernel = make_kernel(model, settings.semantics, settings.layer_width, settings.sample_time)
    return settings, model, kernel


def as_set_points(model: ClosedLoopModel, set_points: Any) -> np.ndarray:
    """Set-points as an (n, d) array; (n,) is accepted for one-axis motions.

    Raises
    ------
    SimulationError
        On a wrong shape, a non-finite coordinate or a depth z_d <= 0.
    """
    d = model.dimension
    arr = np.asarray(set_points, dtype=float)
    if d == 1 and arr.ndim <= 1:
        arr = arr.reshape(-1, 1)
    elif arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != d:
        also = " or (n,)" if d == 1 else ""
        raise SimulationError(f"set_points must have shape (n, {d}){also} for motion.kind "
                              f"{model.kind!r}, got {np.shape(set_points)}")
    if not np.all(np.isfinite(arr)):
        raise SimulationError("set_points must be finite")
    if 2 in model.axes and np.any(arr[:, model.axes.index(2)] <= 0):
        raise SimulationError("depth set-points z_d must be > 0 (z points down from the base "
                              "plane)")
    return arr


def _run_block(model: ClosedLoopModel, kernel: Kernel, targets: np.ndarray,
               settings: SimulationSettings, schedule: Schedule, **kw: Any) -> RunOutcome:
    """One run of the set-points whose targets are ``targets`` (n, A)."""
    signs = PolicySigns(settings.policies, model, model.start - targets,  # type: ignore[arg-type]
                        settings.seed, int(schedule.decision.max()) + 1, schedule.grid,
                        settings.sample_time if settings.semantics == "sampled" else None)
    if isinstance(kernel, Sampled) and not kw:
        return run_sampled(model, kernel, targets, signs, schedule, settings)
    return run(model, kernel, targets, signs, schedule, settings, **kw)


def simulate(problem: Problem, set_points: Any,
             settings: SimulationSettings | None = None) -> SimulationResult:
    """Simulate the closed loop to each set-point under every policy; report the worst tensions.

    Parameters
    ----------
    problem : Problem
        Robot, controller (λ, η per axis), force bounds and motion (any kind).
    set_points : array_like (n, d)
        Set-points of the motion, one coordinate per moving axis
        (``problem.motion.axes``; d = ``problem.motion.dimension``): (x_d, y_d) for
        ``"xy"`` (at the start depth), (x_d, y_d, z_d) for ``"xyz"``, x_d, y_d or z_d
        for the one-axis kinds, for which shape (n,) is accepted too (m).  Depths must
        be > 0.
    settings : SimulationSettings, optional
        Default ``SimulationSettings.from_problem(problem)``: the problem's own
        switching semantics and minimum tension, the standard policies, termination
        ``"settled"`` (the limit t → ∞ included; :mod:`certify.simulate.termination`).

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationError
        On set-points of the wrong shape or a depth <= 0, or settings that do not fit
        the problem (e.g. two-sign corners for a motion with z).
    """
    settings, model, kernel = _prepared(problem, settings)
    pts = as_set_points(model, set_points)
    names: tuple[str, ...] = settings.policies  # type: ignore[assignment]
    targets = model.targets(pts)
    schedule = make_schedule(settings)
    parts = []
    for first in range(0, pts.shape[0], settings.chunk_size):
        # set-points are independent (the random signals are shared): chunks only keep
        # the working arrays small
        out = _run_block(model, kernel, targets[first:first + settings.chunk_size], settings,
                         schedule)
        limit = (np.full(out.stop_time.shape, np.nan) if out.limit_tension is None
                 else out.limit_tension.min(axis=0))
        parts.append((out.low.tension, out.low.cable, out.low.time, out.high.tension,
                      out.high.cable, out.high.time, limit, out.stop_time, out.settled))
    empty = np.zeros((0, len(names)))
    pmin, cmin, tmin, pmax, cmax, tmax, plim, stop, settled = (
        np.concatenate([p[i] for p in parts]) if parts else empty for i in range(9))
    rows = np.arange(pts.shape[0])
    jmin = pmin.argmin(axis=1).astype(int)
    jmax = pmax.argmax(axis=1).astype(int)
    min_t = pmin[rows, jmin]
    return SimulationResult(
        set_points=pts, min_tension=min_t, cable=cmin[rows, jmin].astype(int) + 1,
        time=tmin[rows, jmin], policy=tuple(names[j] for j in jmin),
        max_tension=pmax[rows, jmax], max_cable=cmax[rows, jmax].astype(int) + 1,
        max_time=tmax[rows, jmax], max_policy=tuple(names[j] for j in jmax),
        safe=min_t >= settings.threshold - ROUNDING * np.maximum(1.0, np.abs(pmax).max(axis=1)),
        policy_min_tension=pmin, policy_max_tension=pmax,
        terminal_min_tension=plim, stop_time=stop, settled=settled.astype(bool),
        semantics=settings.semantics, layer_width=settings.layer_width,
        sample_time=settings.sample_time, horizon=float(settings.horizon),  # type: ignore[arg-type]
        termination=settings.termination, tension_tolerance=settings.tension_tolerance,
        time_cap=float(settings.time_cap), policies=names,  # type: ignore[arg-type]
        seed=settings.seed, threshold=settings.threshold, n_steps=len(schedule.grid) - 1,
        decision_interval=schedule.interval,
        refine=settings.refine, kind=model.kind,
        assumptions=HORIZON_ASSUMPTIONS if settings.termination == "horizon" else ASSUMPTIONS)


def trajectory(problem: Problem, set_point: Any, policy: str | None = None,
               settings: SimulationSettings | None = None, *,
               times: Any = None) -> Trajectory:
    """One closed-loop run of :func:`simulate`'s integrator, sampled at ``times``.

    Parameters
    ----------
    problem : Problem
    set_point : array_like (d,)
        One set-point of the motion (a number for the one-axis kinds) (m).
    policy : str, optional
        One disturbance policy name; default the first corner of
        ``default_policies(problem=problem)`` (``"corner(+,+)"`` for x-y motion
        without F_z).  Its ``policies`` setting is ignored.
    settings : SimulationSettings, optional
        As for :func:`simulate`.
    times : array_like, optional
        Times >= 0 (s); within [0, horizon] for termination ``"horizon"``.  The run is
        integrated as far as the last of them, past its own stop if need be.  Default
        2001 equally spaced times from 0 to the run's stop.

    Returns
    -------
    Trajectory
    """
    name = default_policies(problem=problem)[0] if policy is None else policy
    settings, model, kernel = _prepared(problem, settings, policies=(name,))
    hz = float(settings.horizon)  # type: ignore[arg-type]
    point = np.asarray(set_point, dtype=float)
    if point.size != model.dimension:
        raise SimulationError(f"set_point must have {model.dimension} coordinate(s) for "
                              f"motion.kind {model.kind!r}, got {np.shape(set_point)}")
    pd = model.targets(as_set_points(model, point.reshape(1, -1)))
    fixed = settings.termination == "horizon"
    quick = settings.replace(refine=0)
    schedule = make_schedule(quick)
    if times is None:
        end = hz if fixed else float(_run_block(model, kernel, pd, quick,
                                                schedule).stop_time[0, 0])
        ts = np.linspace(0.0, end, 2001)
    else:
        ts = np.sort(np.asarray(times, float).reshape(-1))
    if ts.size and (ts[0] < 0 or (fixed and ts[-1] > hz * (1 + 1e-12))):
        raise SimulationError("times must lie in [0, horizon]" if fixed else
                              "times must be >= 0")
    T = ts.size
    A = len(model.active)
    out = {key: np.full((T, A), np.nan) for key in ("u", "v", "a", "d", "s")}
    reach = np.full(A, np.nan)
    s_init = kernel.lam * (model.start - pd[0])
    reach[s_init == 0.0] = 0.0
    last: list[tuple[float, dict[str, Any], np.ndarray]] = []

    def fill(sel: np.ndarray, t0: float, ctx: dict[str, Any], signs: np.ndarray) -> None:
        for i in np.flatnonzero(sel):
            uu, vv, ss, (aa,) = kernel.evaluate(ctx, np.array(ts[i] - t0), (RIGHT,))
            for key, val in zip("uvas", (uu, vv, aa, ss), strict=True):
                out[key][i] = val[0, 0]
            out["d"][i] = signs[0, 0] * model.F

    def observe(step: int, t0: float, h: float, ctx: dict[str, Any], signs: np.ndarray) -> None:
        fill((ts >= t0) & (ts < t0 + h), t0, ctx, signs)
        last[:] = [(t0, ctx, signs)]
        if isinstance(kernel, Sampled):
            s_now = ctx["v"][0, 0] + kernel.lam * ctx["u"][0, 0]
            new = np.isnan(reach) & (np.sign(s_now) != np.sign(s_init))
            reach[new] = t0
        elif ctx["te"] is not None:
            te = ctx["te"][0, 0]
            new = np.isnan(reach) & (te <= h)
            reach[new] = t0 + te[new]

    outcome = _run_block(model, kernel, pd, quick, schedule, observer=observe,
                         until=None if fixed else float(ts[-1]) if ts.size else 0.0)
    if last:  # times at the very end of the run: from the last step, at its end
        t0, ctx, signs = last[0]
        fill(np.isnan(out["u"][:, 0]) & (ts >= t0), t0, ctx, signs)
    pos = pd[0] + out["u"]
    tension = model.tensions(pos[:, None, :], out["a"][:, None, :])[:, :, 0].T
    nan3 = np.full(3, np.nan)
    if outcome.limit_u is not None:
        p_inf = pd[0] + outcome.limit_u[0, 0]
        e_inf = outcome.limit_e[0, 0]  # type: ignore[index]
        limit = (model.full(p_inf, model.start3), model.full(e_inf, 0.0),
                 outcome.limit_tension[:, 0, 0])  # type: ignore[index]
    else:
        limit = (nan3, nan3.copy(), np.full(6, np.nan))
    return Trajectory(times=ts, position_xyz=model.full(pos, model.start3),
                      velocity_xyz=model.full(out["v"], 0.0),
                      command_xyz=model.full(out["a"], 0.0),
                      disturbance_xyz=model.full(out["d"], 0.0),
                      surface_xyz=model.full(out["s"], 0.0), tension=tension,
                      reaching_time_xyz=model.full(reach, 0.0),
                      terminal_position_xyz=limit[0], terminal_command_xyz=limit[1],
                      terminal_tension=limit[2], stop_time=float(outcome.stop_time[0, 0]),
                      settled=bool(outcome.settled[0, 0]), policy=name,
                      semantics=settings.semantics, layer_width=settings.layer_width,
                      sample_time=settings.sample_time, horizon=hz, kind=model.kind)
