"""Geometry and statics of a six-cable suspended robot with a planar base and platform.

Frame (``shared/reference/robot-model.md``): base plane horizontal, **z pointing
down**, so gravity is +g along z and the platform hangs below the base.  Cable i
joins base point A_i (world frame) to platform point B_i (platform frame); the
seed's layout (:mod:`certify.layout`) is one such robot.  Cable i pulls the
platform toward A_i with tension t_i ≥ 0.

At zero orientation, with c_i = A_i − (p + B_i), L_i = |c_i| and τ_i = t_i/L_i,
the statics read K(p) τ = w with K = [c_1 … c_6; B_1 × c_1 … B_6 × c_6] and
w = (f, r_c × f), f = m (e_x, e_y, −G), r_c the centre of mass (platform frame),
e = (ẍ − d_x/m, ÿ − d_y/m) and G = g − z̈ + d_z/m.  When the base points share
one height z_A, the platform points one height h (platform frame) and the
centre of mass lies in that plane (r_c,z = h), the solution has the form

.. math::

    t_i = \\frac{m L_i}{s\\, d}\\, N_i, \\qquad
    N_i = d\\, (g_i \\cdot e) + (ν_i \\cdot (x, y) + a_i)\\, G,
    \\qquad d = z + h − z_A > 0,

with per-cable constants g_i, ν_i ∈ ℝ², a_i ∈ ℝ and a scale s > 0
(:class:`TensionModel`): N_i is bilinear in the state, position multiplying G
only, exactly as in the seed, whose closed form is the case g_i = ν_i = n_i,
a_i = a, s = 6a, d = z (:data:`NORMALS`): N_i is then the paper's u_xy,i
(Eq. 35) for x-y motion, and every N_i equals a G (Eq. 31) for z motion.  For
any other layout the constants are read off the statics once
(:func:`tension_model`), and checked there.  Off one plane, or with the centre
of mass off the platform's plane, the horizontal force multiplies the position
and no linear condition in the set-point is exact: such layouts are refused.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from certify.errors import GeometryError
from certify.layout import SQRT3

if TYPE_CHECKING:
    from certify.problem import Robot

#: n_i of the seed's tension numerators (reference page); its static workspace is the
#: hexagon {v : n_i·v ≥ −a}.
NORMALS = np.array([[SQRT3, -1.0], [0.0, -2.0], [0.0, 2.0],
                    [SQRT3, 1.0], [-SQRT3, -1.0], [-SQRT3, 1.0]])

#: Relative spread of heights below which points count as one plane (the planarity
#: the exact conditions need is checked again on the fitted model, to 1e-9).
PLANE_TOL = 1e-12
#: Largest relative residual of the fitted model over the check poses.
FIT_TOL = 1e-9
#: Largest condition number of the statics at the fitting poses.
CONDITION_LIMIT = 1e10


def cable_points(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """(A, B): base point (world frame) and platform point (platform frame) of each
    cable, as (6, 3) arrays in cable order."""
    base, platform = robot.cable_points
    return np.array(base, dtype=float), np.array(platform, dtype=float)


def rotation(psi: float, theta: float, phi: float) -> np.ndarray:
    """ᴺR_B of Eq. 1: the space-three sequence ψ about n1, θ about n2, φ about n3."""
    cp, sp = np.cos(psi), np.sin(psi)
    ct, st = np.cos(theta), np.sin(theta)
    cf, sf = np.cos(phi), np.sin(phi)
    return np.array([
        [ct * cf, sp * st * cf - sf * cp, cp * st * cf + sf * sp],
        [ct * sf, sp * st * sf + cf * cp, cp * st * sf - cf * sp],
        [-st, sp * ct, cp * ct],
    ])


def cable_offsets(robot: Robot) -> np.ndarray:
    """A_i − B_i at zero orientation, one row per cable: the cable vector is this minus p."""
    A, B = cable_points(robot)
    return A - B


def cable_lengths(robot: Robot, position: np.ndarray) -> np.ndarray:
    """L_i at zero orientation, for positions of shape (..., 3); returns (..., 6)."""
    p = np.asarray(position, dtype=float)[..., None, :]
    return np.linalg.norm(cable_offsets(robot) - p, axis=-1)


def structure_matrix(robot: Robot, position: np.ndarray,
                     orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """W(p, R): column i is (u_i, r_i × u_i), u_i the unit vector along cable i toward
    its base point, r_i the platform point relative to the platform frame's origin."""
    A, B = cable_points(robot)
    r = B @ rotation(*orientation).T
    v = A - (np.asarray(position, dtype=float) + r)
    u = v / np.linalg.norm(v, axis=1, keepdims=True)
    return np.vstack([u.T, np.cross(r, u).T])


def required_wrench(robot: Robot, force: np.ndarray) -> np.ndarray:
    """w = (f, r_c × f): the force f (N) the cables must exert on the platform and
    the moment about the frame origin that the load at the centre of mass r_c needs."""
    f = np.asarray(force, dtype=float)
    return np.concatenate([f, np.cross(np.asarray(robot.center_of_mass, float), f)])


def tensions_numeric(robot: Robot, position: np.ndarray, force: np.ndarray,
                     moment: np.ndarray | None = None,
                     orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """Solve the statics W t = w for the six tensions (N).

    Parameters
    ----------
    force : array of 3
        The force the cables must exert on the platform, m(ẍ − d/m) − m g e_z.
    moment : array of 3, optional
        The moment about the platform frame's origin they must exert; default the
        moment r_c × f of that force applied at the centre of mass.
    """
    w = required_wrench(robot, force)
    if moment is not None:
        w[3:] = np.asarray(moment, float)
    return np.linalg.solve(structure_matrix(robot, position, orientation), w)


@dataclass(frozen=True, eq=False)
class TensionModel:
    """t_i = m L_i/(s d) N_i with N_i = d (g_i · e) + (ν_i · (x, y) + a_i) G and
    d = z + depth_offset (the module docstring).

    Attributes
    ----------
    force_gain : array (6, 2)
        g_i, the coefficient of the horizontal force per unit mass e.
    position_gain : array (6, 2)
        ν_i, the coefficient of the horizontal position times G.
    offset : array (6,)
        a_i.
    depth_offset : float
        h − z_A (m): d = z + depth_offset is the depth of the platform's plane
        below the base's.
    scale : float
        s > 0.
    """

    force_gain: np.ndarray
    position_gain: np.ndarray
    offset: np.ndarray
    depth_offset: float
    scale: float

    def numerators(self, position: np.ndarray, e: np.ndarray,
                   G: np.ndarray | float) -> np.ndarray:
        """N_i at positions (..., 3), forces per unit mass e (..., 2) and G (...);
        returns (..., 6)."""
        p = np.asarray(position, dtype=float)
        e = np.asarray(e, dtype=float)
        d = p[..., 2:3] + self.depth_offset
        return d * (e @ self.force_gain.T) + (p[..., :2] @ self.position_gain.T
                                              + self.offset) * np.asarray(G, float)[..., None]

    def rest_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """The static workspace {v : ν_i · v + a_i ≥ 0} (rest feasible with every
        cable in tension) as rows A v ≤ b."""
        return -self.position_gain, self.offset.copy()


def seed_model(a: float) -> TensionModel:
    """The seed's closed form: g_i = ν_i = n_i, a_i = a, s = 6a, d = z."""
    return TensionModel(NORMALS, NORMALS, np.full(6, float(a)), 0.0, 6.0 * a)


@functools.lru_cache(maxsize=512)
def tension_model(robot: Robot) -> TensionModel:
    """The constants of :class:`TensionModel` for ``robot``'s layout.

    The seed's shortcut (half-edges, centre of mass at the origin) gives the
    closed form.  Any other layout is read off the statics: with m = 1, s = 1
    and d_0 the base's size, N_i = d τ_i, so at depth d_0

    - g_i = τ_i(f = (1, 0, 0)) and τ_i(f = (0, 1, 0)) at one position,
    - ν_i · (x, y) + a_i = d_0 τ_i(f = (0, 0, −1)) at three positions,

    and the model is then checked against the statics at a further position and
    depth (relative residual ≤ :data:`FIT_TOL`).

    Raises
    ------
    GeometryError
        Base points not at one height, platform points not at one height, the
        centre of mass off the platform's plane, no unique tensions (collinear
        or coincident points), or a model the statics do not confirm.
    """
    if robot.base is None and not any(robot.center_of_mass):
        return seed_model(float(robot.base_half_edge))  # type: ignore[arg-type]
    A, B = cable_points(robot)
    size = robot.size
    if not size > 0:
        raise GeometryError("the base points coincide in plan: no cable can pull sideways",
                            "robot.base")
    if np.ptp(A[:, 2]) > PLANE_TOL * size:
        raise GeometryError("the base points are not at one height (the tension "
                            "conditions are linear in the set-point only when they are)",
                            "robot.base")
    if np.ptp(B[:, 2]) > PLANE_TOL * size:
        raise GeometryError("the platform points are not at one height in the platform "
                            "frame (the tension conditions are linear in the set-point "
                            "only when they are)", "robot.platform")
    h, z_A = float(B[0, 2]), float(A[0, 2])
    if abs(robot.center_of_mass[2] - h) > PLANE_TOL * size:
        raise GeometryError(f"center_of_mass[2] must be {h:g}, the height of the platform "
                            "points: a centre of mass off their plane makes the moment of "
                            "a sideways force depend on the position, and the conditions "
                            "non-linear", "robot.center_of_mass")
    depth_offset = h - z_A
    centre = A[:, :2].mean(axis=0)
    d0 = size

    def tau(xy: np.ndarray, d: float, f: np.ndarray) -> np.ndarray:
        p = np.array([xy[0], xy[1], d - depth_offset])
        K = _scaled_statics(robot, p)
        if not np.all(np.isfinite(K)) or np.linalg.cond(K) > CONDITION_LIMIT:
            raise GeometryError("the statics have no unique tensions (collinear or "
                                "coincident attachment points)")
        return np.linalg.solve(K, required_wrench(robot, f))

    ex, ey, up = np.eye(3)[0], np.eye(3)[1], -np.eye(3)[2]
    poses = [centre, centre + np.array([0.5 * size, 0.0]), centre + np.array([0.0, 0.5 * size])]
    force_gain = np.column_stack([tau(poses[0], d0, ex), tau(poses[0], d0, ey)])
    G_part = np.array([d0 * tau(xy, d0, up) for xy in poses])            # (3, 6)
    position_gain = np.column_stack([G_part[1] - G_part[0], G_part[2] - G_part[0]]) / (
        0.5 * size)
    offset = G_part[0] - position_gain @ centre
    model = TensionModel(force_gain, position_gain, offset, depth_offset, 1.0)
    # The check: another position and depth, every force direction.
    xy, d = centre + np.array([-0.3, 0.2]) * size, 1.7 * d0
    for f, e, G in ((ex, (1.0, 0.0), 0.0), (ey, (0.0, 1.0), 0.0), (up, (0.0, 0.0), 1.0)):
        want = d * tau(xy, d, f)
        got = model.numerators(np.array([xy[0], xy[1], d - depth_offset]), np.array(e), G)
        if np.max(np.abs(got - want)) > FIT_TOL * max(1.0, float(np.max(np.abs(want)))):
            raise GeometryError("the statics of this layout are not of the planar form "
                                "the exact conditions need")
    return model


def _scaled_statics(robot: Robot, position: np.ndarray) -> np.ndarray:
    """K(p) = [c_i; B_i × c_i] (columns not normalised): K τ = w with τ_i = t_i/L_i."""
    A, B = cable_points(robot)
    c = A - (np.asarray(position, dtype=float) + B)
    return np.vstack([c.T, np.cross(B, c).T])


def tension_numerators(robot: Robot, position: np.ndarray, e: np.ndarray,
                       G: np.ndarray | float) -> np.ndarray:
    """N_i = d (g_i · e) + (ν_i · (x, y) + a_i) G, vectorised over leading axes
    (for the seed: z n_i·e + (n_i·(x, y) + a) G).

    Parameters
    ----------
    position : array (..., 3)
    e : array (..., 2)
        Horizontal force per unit mass the cables supply: ẍ − d/m.
    G : array (...) or float
        Vertical force per unit mass the cables supply upward: g − z̈ + d_z/m.
    """
    return tension_model(robot).numerators(position, e, G)


def tensions_closed_form(robot: Robot, position: np.ndarray, e: np.ndarray,
                         G: np.ndarray | float) -> np.ndarray:
    """t_i = m L_i/(s d) N_i at zero orientation, vectorised; returns (..., 6) (N)."""
    model = tension_model(robot)
    p = np.asarray(position, dtype=float)
    factor = robot.mass * cable_lengths(robot, p) / (
        model.scale * (p[..., 2:3] + model.depth_offset))
    return factor * model.numerators(p, e, G)
