"""Designs as arrays, their states and their tension conditions, many at once.

:class:`Designs` holds what the bounds read of each design; :class:`StackedBounds`
is :class:`certify.bounds.QuadrantBounds` with a leading design axis, each phase a
union of boxes of states affine in the set-point; :func:`condition_rows` are
:mod:`certify.conditions`' rows A p ≤ b, from the corners where each cable's
numerator N_ij(p) = α_ij · p + β_ij can bind (:func:`binding_numerators`).  The
formulas are those of the single-problem path; the tests compare the two.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from certify.bounds import Orthant
from certify.bounds.core import static_workspace_corners
from certify.overrides import scalar_override
from certify.problem import Problem, shallowest_depth
from certify.robot import cable_offsets, tension_model

#: How close (relative to a design's largest coefficient) to 0 the constant of a row
#: without a set-point term may be before the design is left to the single path.
TRIVIAL_MARGIN = 1e-11
#: The requirements :class:`Designs` carries.
REQUIRED = ("min_tension", "disturbance_scale", "reaching_rate", "area")


@dataclass(frozen=True)
class Designs:
    """What the bounds and conditions read of each design, one row per design.

    Attributes
    ----------
    mass, gravity : ndarray (n,)
    surface_slope, reaching_rate, force : ndarray (n, 3)
        λ, η and F of the x, y, z axes.
    start : ndarray (n, 3)
    depths : ndarray (n, 2)
        The set-point depths a vertical motion may reach (z_min, z_max; z_max may be
        infinite): its ``depth_range``, never above the shallowest depth the layout
        hangs at (:func:`certify.bounds.axis_reach`).
    depth_range : ndarray (n, 2)
        The motion's ``depth_range`` as given (an x-y-z set's witness depths span it).
    eta_uniform : ndarray (n,) of int
        1 where η is one value on all six axes, 0 where it is not, −1 where that is
        not known here (a rotational axis's η overridden alone).
    min_tension, max_tension : ndarray (n,)
        The tension limits (max NaN where none is set).
    layer_width, sample_time : ndarray (n,)
        φ of a boundary layer, T of sampled switching (NaN under the other semantics).
    force_gain, position_gain : ndarray (n, 6, 2)
    offset : ndarray (n, 6)
    depth_offset, scale : ndarray (n,)
        The layout's :class:`~certify.robot.TensionModel`.
    cable_offset : ndarray (n, 6, 2)
        A_i − B_i, horizontally.
    required : dict of str to ndarray (n,)
        The requirements ``min_tension``, ``disturbance_scale``, ``reaching_rate`` and
        ``area`` (NaN where none is set).
    layout : ndarray (n,) of int
        Which of ``corners`` is each design's.
    corners : tuple of ndarray
        Each layout's static workspace corners (k, 2).
    """

    mass: np.ndarray
    gravity: np.ndarray
    surface_slope: np.ndarray
    reaching_rate: np.ndarray
    force: np.ndarray
    start: np.ndarray
    depths: np.ndarray
    depth_range: np.ndarray
    eta_uniform: np.ndarray
    min_tension: np.ndarray
    max_tension: np.ndarray
    layer_width: np.ndarray
    sample_time: np.ndarray
    force_gain: np.ndarray
    position_gain: np.ndarray
    offset: np.ndarray
    depth_offset: np.ndarray
    scale: np.ndarray
    cable_offset: np.ndarray
    required: dict[str, np.ndarray]
    layout: np.ndarray
    corners: tuple[np.ndarray, ...]

    def __len__(self) -> int:
        return len(self.mass)

    @property
    def ideal(self) -> np.ndarray:
        """(n,): under ideal sliding."""
        return np.isnan(self.layer_width) & np.isnan(self.sample_time)

    @classmethod
    def of(cls, problems: Sequence[Problem]) -> Designs:
        """The arrays of ``problems`` (layouts read once each)."""
        # the layout, not the mass, fixes the tension model and the workspace
        layouts: dict[object, int] = {}
        read: list[tuple[object, np.ndarray, np.ndarray, float]] = []
        which = np.zeros(len(problems), dtype=int)
        for i, p in enumerate(problems):
            r = p.robot
            key = (r.base_half_edge, r.platform_half_edge, r.base, r.platform, r.center_of_mass)
            if key not in layouts:
                layouts[key] = len(read)
                read.append((tension_model(r), cable_offsets(r)[:, :2],
                             static_workspace_corners(p), shallowest_depth(r)))
            which[i] = layouts[key]
        models = [read[k][0] for k in which]
        offsets = [read[k][1] for k in which]
        return cls(
            mass=np.array([p.robot.mass for p in problems]),
            gravity=np.array([p.robot.gravity for p in problems]),
            surface_slope=np.array([p.controller.surface_slope[:3] for p in problems]),
            reaching_rate=np.array([p.controller.reaching_rate[:3] for p in problems]),
            force=np.array([p.disturbance.force[:3] for p in problems]),
            start=np.array([p.motion.start for p in problems], dtype=float).reshape(-1, 3),
            depths=np.array([(max(p.motion.depth_range[0], read[k][3]), p.motion.depth_range[1])
                             for p, k in zip(problems, which, strict=True)], dtype=float),
            depth_range=np.array([p.motion.depth_range for p in problems], dtype=float),
            eta_uniform=np.array([len(set(p.controller.reaching_rate)) == 1
                                  for p in problems], dtype=int),
            min_tension=np.array([p.tension_limits.minimum for p in problems]),
            max_tension=np.array([np.nan if p.tension_limits.maximum is None
                                  else p.tension_limits.maximum for p in problems]),
            layer_width=np.array([np.nan if p.switching.layer_width is None
                                  or p.switching.kind != "boundary_layer"
                                  else p.switching.layer_width for p in problems]),
            sample_time=np.array([np.nan if p.switching.sample_time is None
                                  or p.switching.kind != "sampled"
                                  else p.switching.sample_time for p in problems]),
            force_gain=np.array([m.force_gain for m in models]),
            position_gain=np.array([m.position_gain for m in models]),
            offset=np.array([m.offset for m in models]),
            depth_offset=np.array([m.depth_offset for m in models]),
            scale=np.array([m.scale for m in models]),
            cable_offset=np.array(offsets),
            required={key: np.array([np.nan if getattr(p.requirements, key) is None
                                     else getattr(p.requirements, key) for p in problems],
                                    dtype=float) for key in REQUIRED},
            layout=which,
            corners=tuple(r[2] for r in read),
        )

    def with_columns(self, columns: Mapping[str, np.ndarray]) -> Designs:
        """This one design, once per row of ``columns``, with the self-contained fields
        they name set (``robot.mass``; ``controller.lambda``, ``controller.eta``,
        for every axis or one; ``disturbance.force[i]``), checked already
        (:func:`certify.overrides.checked_columns`)."""
        n = len(next(iter(columns.values())))
        out = self._per_design(lambda a: np.repeat(a[:1], n, axis=0))
        for path, values in columns.items():
            override = scalar_override(path)
            assert override is not None, path   # checked_columns took only these
            # the fields here are named as the problem's attributes are
            target = out[override.attribute]
            if target.ndim == 1:
                target[:] = values
            elif override.index is None:
                target[:] = values[:, None]
            elif override.index < target.shape[1]:      # rotational gains enter nothing here
                target[:, override.index] = values
            if override.attribute == "reaching_rate":
                # one value on every axis, or one axis changed (whether the six are then
                # equal is not known from the three kept here)
                out["eta_uniform"][:] = 1 if override.index is None else -1
        return Designs(**out)

    def subset(self, rows: np.ndarray) -> Designs:
        """The designs ``rows``."""
        return Designs(**self._per_design(lambda a: a[rows]))

    def with_force(self, force: np.ndarray) -> Designs:
        """These designs with the disturbance bounds ``force`` (n, 3)."""
        return replace(self, force=np.asarray(force, dtype=float))

    def with_reaching_rate(self, eta: np.ndarray) -> Designs:
        """These designs with the reaching rate ``eta`` (n,) on every axis."""
        eta = np.asarray(eta, dtype=float)
        return replace(self, reaching_rate=np.repeat(eta[:, None], 3, axis=1),
                       eta_uniform=np.ones(len(eta), dtype=int))

    def _per_design(self, take: Callable[[np.ndarray], np.ndarray]) -> dict[str, Any]:
        """The fields, ``take`` applied to every per-design array."""
        out: dict[str, Any] = {}
        for item in fields(self):
            value = getattr(self, item.name)
            if isinstance(value, np.ndarray):
                value = take(value).copy()
            elif isinstance(value, dict):
                value = {k: take(v).copy() for k, v in value.items()}
            out[item.name] = value
        return out

    def reach(self, sigma: Orthant, axes: tuple[int, ...] = (0, 1)) -> np.ndarray:
        """(n, len(axes)): how far each design's set-points may lie from the start
        along each moving axis toward σ (:func:`certify.bounds.axis_reach`): within
        its static workspace for x and y (:func:`certify.bounds.static_axis_reach`),
        within :attr:`depths` for z (infinite downward when they are)."""
        s = np.asarray(sigma, dtype=float)
        out = np.zeros((len(self), len(axes)))
        flat = [col for col, j in enumerate(axes) if j < 2]
        for layout, corner in enumerate(self.corners):
            mine = slice(None) if len(self.corners) == 1 else self.layout == layout
            if not (flat and len(corner)):
                continue
            for col in flat:
                # max_k σ_j (corner_kj − start_j), as the single path rounds it: the
                # rounded difference grows with the corner, so the farthest corner's
                j = axes[col]
                far = corner[:, j].max() if s[col] > 0 else corner[:, j].min()
                out[mine, col] = np.maximum(s[col] * (far - self.start[mine, j]), 0.0)
        if 2 in axes:
            col = axes.index(2)
            z0 = self.start[:, 2]
            out[:, col] = (self.depths[:, 1] - z0 if s[col] > 0
                           else np.maximum(z0 - self.depths[:, 0], 0.0))
        return out


#: An affine function of the set-point per design: (row (n, d), constant (n,)).
Affine = tuple[np.ndarray, np.ndarray]


#: A box of states: per component of :data:`certify.bounds.STATE`, its lower and
#: upper end, each affine in the set-point.
Box = tuple[tuple[Affine, Affine], ...]


@dataclass(frozen=True)
class StackedPhase:
    """One phase of a bound method (:class:`certify.bounds.Phase`) for n designs: its
    vertices are the corners of one or more boxes of states.

    Attributes
    ----------
    boxes : tuple of Box
        Each component's (lower, upper) end as (row (n, d), constant (n,)); the ends
        of an interval are ordered over the whole orthant.
    """

    boxes: tuple[Box, ...]

    def numerators(self, designs: Designs, lower: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """N_i as α · p + β at the corners where it can be smallest (``lower``) or
        largest: (n, 6, W, d), (n, 6, W) (:func:`binding_numerators`)."""
        parts = [binding_numerators(designs, box, lower) for box in self.boxes]
        return (np.concatenate([a for a, _ in parts], axis=2),
                np.concatenate([b for _, b in parts], axis=2))

    def positions(self, set_points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The box (n, 3) lo, hi of the positions this phase's states take for the
        set-points (T, d)."""
        lows, highs = [], []
        for box in self.boxes:
            ends = [[row @ set_points.T + const[:, None] for row, const in interval]
                    for interval in box[:3]]
            lows.append(np.stack([np.minimum(*e).min(axis=1) for e in ends], axis=1))
            highs.append(np.stack([np.maximum(*e).max(axis=1) for e in ends], axis=1))
        return np.min(lows, axis=0), np.max(highs, axis=0)


@dataclass(frozen=True)
class StackedBounds:
    """:class:`certify.bounds.QuadrantBounds` of one quadrant for n designs.

    Attributes
    ----------
    start : ndarray (n, d)
        The start, as a set-point.
    phases : tuple of StackedPhase
    A_extra, b_extra : ndarray (n, d, d), (n, d)
        The reach rows D_j ≤ D̄_j of the d moving axes.
    position_lo, position_hi : ndarray (n, 3)
    reach : ndarray (n, d)
    unsettled : ndarray (n,) of bool
        Designs not decided here: the single path refuses to bound them (a sample
        time too long for a sound band), or one of its choices between formulas is
        within rounding of its threshold.
    """

    quadrant: Orthant
    start: np.ndarray
    phases: tuple[StackedPhase, ...]
    A_extra: np.ndarray
    b_extra: np.ndarray
    position_lo: np.ndarray
    position_hi: np.ndarray
    reach: np.ndarray
    unsettled: np.ndarray

    def at_depth(self, depth: float) -> StackedBounds:
        """The bounds of an x-y-z octant with z_d = ``depth`` fixed, over (x_d, y_d)
        (:meth:`certify.bounds.QuadrantBounds.at_depth`): each affine end
        r · p + c becomes (r_x, r_y) · (x_d, y_d) + (c + r_z z_d)."""
        fixed: dict[int, Affine] = {}
        boxes: dict[int, Box] = {}

        def at(end: Affine) -> Affine:
            # an end shared by two intervals (a held component) stays shared, and a
            # box repeated stays one object: binding_numerators and condition_rows
            # tell repeats by identity
            if id(end) not in fixed:
                row, const = end
                fixed[id(end)] = (row[:, :2], const + row[:, 2] * depth)
            return fixed[id(end)]

        def box_at(box: Box) -> Box:
            if id(box) not in boxes:
                boxes[id(box)] = tuple((at(lo), at(hi)) for lo, hi in box)
            return boxes[id(box)]

        return replace(self, quadrant=self.quadrant[:2], start=self.start[:, :2],
                       phases=tuple(StackedPhase(tuple(box_at(b) for b in phase.boxes))
                                    for phase in self.phases),
                       A_extra=self.A_extra[:, :, :2],
                       b_extra=self.b_extra - self.A_extra[:, :, 2] * depth,
                       reach=self.reach[:, :2])


def binding_numerators(designs: Designs, box: Box,
                       lower: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """N_i, as α · p + β, at the corners of the box of states where it can be
    smallest (``lower``) or largest: shapes (n, 6, W, d) and (n, 6, W).

    .. math::  N_i = d\\,(g_{ix} e_x + g_{iy} e_y) + (ν_{ix} x + ν_{iy} y + a_i)\\, G

    is linear in each of e_x, e_y (coefficient d g_ik, d = z + δ > 0, the depth
    held: constant, or between a band's ends) and x, y (coefficient ν_ik G), and
    each lies between ends that are ordered over the whole orthant (x between
    start and set-point, widened by the band; the lower end of σe below the
    upper).  So the smallest N_i over the box is at the end the coefficient's
    sign picks, for e always and for x, y when G keeps one sign; only G's two
    ends and d's (and x, y's when G changes sign) are branched on.  Every other
    corner's row is implied by one of these over the orthant, so the rows
    describe the same set as :func:`certify.conditions.tension_rows`' over all
    corners, with 2 to 16 rows per cable instead of 2^6.  When z moves (alone: x, y
    and e held), d and G are affine in the set-point and N is linear in each: their
    ends are the corners, four rows per cable.  The caller makes sure d > 0.

    Raises
    ------
    ValueError
        When z moves with x, y or e (N would be quadratic in the set-point).
    """
    x, y, z, e_x, e_y, G = box
    fg, pg = designs.force_gain, designs.position_gain          # (n, 6, 2)
    sign = 1.0 if lower else -1.0

    # Computed with the design axis last, (d, 6, n) and (6, n), so that numpy's inner
    # loops run over the designs, not over 2 components or 6 cables.
    # (contiguous: strided views make every product below several times slower)
    fg_t = np.ascontiguousarray(fg.transpose(2, 1, 0))                    # (2, 6, n)
    pg_t = np.ascontiguousarray(pg.transpose(2, 1, 0))
    offset_t = np.ascontiguousarray(designs.offset.T)                     # (6, n)

    def held(interval: tuple[Affine, Affine]) -> bool:
        # a component held at one value (phase's late positions, a held axis)
        (row_lo, c_lo), (row_hi, c_hi) = interval
        return interval[0] is interval[1] or (np.array_equal(row_lo, row_hi)
                                              and np.array_equal(c_lo, c_hi))

    def pick(interval: tuple[Affine, Affine], use_high: np.ndarray | None) -> Affine:
        """The end ``use_high`` (6, n) picks per cable: rows (d, 6, n), constants (6, n);
        None: the upper end."""
        (row_lo, c_lo), (row_hi, c_hi) = interval
        if use_high is None or held(interval):
            row, c = (row_hi, c_hi) if use_high is None else (row_lo, c_lo)
            shape = (6, len(c))
            return (np.broadcast_to(np.ascontiguousarray(row.T)[:, None, :],
                                    (row.shape[1], *shape)),
                    np.broadcast_to(c[None, :], shape))
        # (contiguous rows: np.where is faster over unit strides)
        high, low = np.ascontiguousarray(row_hi.T), np.ascontiguousarray(row_lo.T)
        return (np.where(use_high[None], high[:, None, :], low[:, None, :]),
                np.where(use_high, c_hi[None, :], c_lo[None, :]))

    # the depth d = z + δ > 0 is held (a constant, or a band's two ends): N falls with
    # e_k where g_ik < 0, so the upper end is then the smaller N, whatever d is
    carried = [pick(e, sign * fg_t[k] < 0) for k, e in enumerate((e_x, e_y))]
    alpha_g = fg_t[0][None] * carried[0][0] + fg_t[1][None] * carried[1][0]
    beta_g = fg_t[0] * carried[0][1] + fg_t[1] * carried[1][1]
    depth_ends = [z[0], z[1]]
    if held(z):
        depth_ends = depth_ends[:1]
    G_ends = (G[0], G[1])
    # a moving z (the depth's and G's rows): N stays affine only while e and x, y
    # do not move (held, or wobbling between constant ends), as when z moves alone
    depth_moves = any(np.any(row) for row, _ in depth_ends)
    G_moves = any(np.any(row) for row, _ in G_ends)
    xy_moves = any(np.any(row) for q in (x, y) for row, _ in q)
    if (depth_moves and np.any(alpha_g)) or (G_moves and xy_moves):
        raise ValueError("N is not affine in the set-point: z moves with x, y or e")
    # G's sign over the orthant is known only from constant ends; a moving G takes
    # both ends of x and y (constants then)
    one_sign = not G_moves and bool(np.all(G_ends[0][1] >= 0) or np.all(G_ends[1][1] <= 0))
    alphas, betas = [], []
    for depth_row, depth_end in depth_ends:
        depth = (depth_end + designs.depth_offset)[None, :]
        alpha_e, beta_e = depth[None] * alpha_g, depth * beta_g
        if depth_moves:
            alpha_e = alpha_e + depth_row.T[:, None, :] * beta_g[None]
        for G_row, G_value in G_ends:
            Gv = G_value[None, :]
            if one_sign:
                choices = [[pick(q, sign * Gv * pg_t[k] < 0)] for k, q in enumerate((x, y))]
            else:
                # both ends where G's sign is not known (one, for a held component)
                choices = [[pick(q, np.zeros(pg_t[k].shape, dtype=bool))]
                           + ([] if held(q) else [pick(q, None)])
                           for k, q in enumerate((x, y))]
            for px, py in itertools.product(*choices):
                lever = pg_t[0] * px[1] + pg_t[1] * py[1] + offset_t        # ν·(x, y) + a
                alpha = alpha_e + Gv[None] * (pg_t[0][None] * px[0] + pg_t[1][None] * py[0])
                if G_moves:
                    alpha = alpha + G_row.T[:, None, :] * lever[None]
                alphas.append(alpha)
                betas.append(beta_e + Gv * lever)
    # (d, 6, n, W) and (6, n, W) back to (n, 6, W, d) and (n, 6, W)
    return (np.stack(alphas, axis=-1).transpose(2, 1, 3, 0),
            np.stack(betas, axis=-1).transpose(1, 0, 2))


def length_over_depth(designs: Designs, lo: np.ndarray,
                      hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest L_i/d over each design's box [lo, hi] (n, 3): (n, 6) each
    (:func:`certify.conditions.length_over_depth`)."""
    offsets = designs.cable_offset
    near = np.clip(offsets, lo[:, None, :2], hi[:, None, :2])
    h_min = np.hypot(*(offsets - near).transpose(2, 0, 1))
    # the farthest corner of the box is the farther end on each axis
    far = np.maximum(np.abs(offsets - lo[:, None, :2]), np.abs(offsets - hi[:, None, :2]))
    h_max = np.hypot(far[..., 0], far[..., 1])
    delta = designs.depth_offset[:, None]
    with np.errstate(divide="ignore"):
        low = np.sqrt(1.0 + (h_min / (hi[:, 2:3] + delta)) ** 2)
        high = np.sqrt(1.0 + (h_max / (lo[:, 2:3] + delta)) ** 2)
    return low, high


@dataclass(frozen=True)
class StackedRows:
    """Each design's conditions of one quadrant, unit rows A p ≤ b (the method's rows
    first, then the tension rows), and whether they could be formed.

    Attributes
    ----------
    A, b : ndarray (n, R, d), (n, R)
        Rows with vanishing coefficients are zero rows with b = 1.
    defective : ndarray (n,) of bool
        A coefficient not finite, or a row without a set-point term whose constant is
        within rounding of 0: not decided here (nothing is certified from it).
    vacuous : ndarray (n,) of bool
        A row reads 0 ≤ b < 0: nothing of the quadrant is certified.
    smallest, largest : tuple of (α, β), one per phase
        :meth:`StackedPhase.numerators` for N_i's smallest and (with a maximum
        tension set; else None) largest values, which the rows came from.
    """

    A: np.ndarray
    b: np.ndarray
    defective: np.ndarray
    vacuous: np.ndarray
    smallest: tuple[tuple[np.ndarray, np.ndarray], ...]
    largest: tuple[tuple[np.ndarray, np.ndarray], ...] | None


def condition_rows(designs: Designs, bounds: StackedBounds) -> StackedRows:
    """The rows of :func:`certify.conditions.condition_rows`, every design at once."""
    # each distinct phase's numerators, (boxes' ids, lower) → (α, β): a phase repeated
    # (its boxes the same objects, a shape repeated into another's) is computed once,
    # and its rows are written once
    known: dict[tuple[Any, ...], tuple[np.ndarray, np.ndarray]] = {}

    def numerators(phase: StackedPhase, lower: bool) -> tuple[np.ndarray, np.ndarray]:
        key = (*map(id, phase.boxes), lower)
        if key not in known:
            known[key] = phase.numerators(designs, lower)
        return known[key]

    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        smallest = tuple(numerators(phase, True) for phase in bounds.phases)
        largest = None
        ratio_lo, ratio_hi = length_over_depth(designs, bounds.position_lo, bounds.position_hi)
        per_newton = (designs.scale / designs.mass)[:, None]
        tau_lo = per_newton * designs.min_tension[:, None] / ratio_lo
        n, d = len(designs), bounds.A_extra.shape[2]
        has_max = ~np.isnan(designs.max_tension)
        if has_max.any():
            largest = tuple(numerators(phase, False) for phase in bounds.phases)
            tau_hi = per_newton * np.where(has_max, designs.max_tension, np.inf)[:, None] / ratio_hi
        # the smallest values' rows first, then the largest's (the order they were asked)
        blocks = [(alpha, beta, key[-1]) for key, (alpha, beta) in known.items()]
        # every row written once into its place (no parts to concatenate)
        extra = bounds.A_extra.shape[1]
        widths = [int(np.prod(beta.shape[1:])) for _, beta, _ in blocks]
        A = np.empty((n, extra + sum(widths), d))
        b = np.empty(A.shape[:2])
        A[:, :extra], b[:, :extra] = bounds.A_extra, bounds.b_extra
        at = extra
        for (alpha, beta, lower), width in zip(blocks, widths, strict=True):
            # views (splitting one axis never copies), checked: a copy would leave the
            # rows unwritten
            rows_A = A[:, at:at + width].reshape(alpha.shape)
            rows_b = b[:, at:at + width].reshape(beta.shape)
            if not (np.shares_memory(rows_A, A) and np.shares_memory(rows_b, b)):
                raise RuntimeError("condition_rows: a block of rows is not a view")
            if lower:       # N_i ≥ τ_lo:  −α · p ≤ β − τ_lo
                np.negative(alpha, out=rows_A)
                np.subtract(beta, tau_lo[:, :, None], out=rows_b)
            else:           # N_i ≤ τ_hi:  α · p ≤ τ_hi − β, where a maximum is set
                rows_A[...] = np.where(has_max[:, None, None, None], alpha, 0.0)
                rows_b[...] = np.where(has_max[:, None, None], tau_hi[:, :, None] - beta, 1.0)
            at += width
        # a non-finite coefficient, or one whose square overflows, makes its row's norm
        # non-finite: the design is defective, whatever its size below
        norms = np.sqrt(np.einsum("nrd,nrd->nr", A, A))
        finite = np.isfinite(norms).all(axis=1) & np.isfinite(b).all(axis=1)
        size = np.maximum(np.maximum(norms.max(axis=1), np.abs(b).max(axis=1)), 1.0)
        trivial = norms <= 1e-14 * size[:, None]
        vacuous = np.any(trivial & (b < 0), axis=1)
        # a row without a set-point term decides the whole piece by the sign of its
        # constant: within rounding of 0 (formulas summed in another order than the
        # single path's) it is the single path's to decide
        finite &= ~np.any(trivial & (np.abs(b) <= TRIVIAL_MARGIN * size[:, None]), axis=1)
        safe = np.where(trivial, 1.0, norms)
        # in place: A is this function's own (allocated above)
        A /= safe[..., None]
        np.multiply(A, ~trivial[..., None], out=A)
        b = np.where(trivial, 1.0, b / safe)
    return StackedRows(A, b, ~finite, vacuous & finite, smallest, largest)
