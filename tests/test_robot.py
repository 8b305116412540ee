"""Tests of the robot's geometry and statics, ``certify.robot``.

Every expected value comes from outside the package: a 6x6 statics solve built
here from the attachment points of the reference page, the rotation matrix of
Eq. 1 as printed in the seed paper, and the paper's closed forms (Eqs. 30, 31,
35 and the c_xy,i after Eq. 35, with the documented misprints corrected).
"""

from __future__ import annotations

import numpy as np
import pytest
from factories import table1_robot
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.problem import Robot
from certify.robot import (
    cable_lengths,
    rotation,
    structure_matrix,
    tension_numerators,
    tensions_closed_form,
    tensions_numeric,
)

S3 = np.sqrt(3.0)

# --------------------------------------------------------------------------- independent model


def attachment_points(a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """Base points A1..A3 and body-frame platform points B1..B3 (reference page)."""
    A = np.array([[a / S3, -a, 0.0], [a / S3, a, 0.0], [-2 * a / S3, 0.0, 0.0]])
    B = np.array([[2 * b / S3, 0.0, 0.0], [-b / S3, b, 0.0], [-b / S3, -b, 0.0]])
    return A, B


#: Cable i joins A[CABLE_ENDS[i][0]] to B[CABLE_ENDS[i][1]]: 1 A1-B3, 2 A1-B1, 3 A2-B1, ...
CABLE_ENDS = ((0, 2), (0, 0), (1, 0), (1, 1), (2, 1), (2, 2))


def eq1_rotation(psi: float, theta: float, phi: float) -> np.ndarray:
    """N R_B exactly as printed in Eq. 1 of the seed paper."""
    Cp, Sp = np.cos(psi), np.sin(psi)
    Ct, St = np.cos(theta), np.sin(theta)
    Cf, Sf = np.cos(phi), np.sin(phi)
    return np.array([
        [Ct * Cf, Sp * St * Cf - Sf * Cp, Cp * St * Cf + Sf * Sp],
        [Ct * Sf, Sp * St * Sf + Cf * Cp, Cp * St * Sf - Cf * Sp],
        [-St, Sp * Ct, Cp * Ct],
    ])


def my_structure_matrix(a: float, b: float, p: np.ndarray,
                        R: np.ndarray | None = None) -> np.ndarray:
    """Columns (u_i, r_i x u_i): unit vector from the platform point to the base point,
    and its moment about the end-effector centre (inertial frame)."""
    A, B = attachment_points(a, b)
    R = np.eye(3) if R is None else R
    W = np.zeros((6, 6))
    for k, (i, j) in enumerate(CABLE_ENDS):
        r = R @ B[j]
        v = A[i] - (p + r)
        u = v / np.linalg.norm(v)
        W[:3, k] = u
        W[3:, k] = np.cross(r, u)
    return W


def my_lengths(a: float, b: float, p: np.ndarray) -> np.ndarray:
    A, B = attachment_points(a, b)
    return np.array([np.linalg.norm(A[i] - B[j] - p) for i, j in CABLE_ENDS])


def statics_tensions(robot: Robot, p: np.ndarray, e: np.ndarray, G: float) -> np.ndarray:
    """Solve W t = m (e_x, e_y, -G, 0, 0, 0) with the independent W."""
    W = my_structure_matrix(robot.base_half_edge, robot.platform_half_edge, p)
    w = robot.mass * np.array([e[0], e[1], -G, 0.0, 0.0, 0.0])
    return np.linalg.solve(W, w)


make_robot = table1_robot


TABLE1 = make_robot()

# --------------------------------------------------------------------------- strategies

finite = {"allow_nan": False, "allow_infinity": False}
poses = st.tuples(st.floats(-0.3, 0.3, **finite), st.floats(-0.3, 0.3, **finite),
                  st.floats(0.3, 3.0, **finite))
robots = st.builds(
    lambda a, ratio, m, g: make_robot(a, ratio * a, m, g),
    st.floats(0.2, 1.5, **finite), st.floats(0.05, 0.8, **finite),
    st.floats(0.5, 100.0, **finite), st.floats(1.0, 20.0, **finite))
loads = st.tuples(st.floats(-5.0, 5.0, **finite), st.floats(-5.0, 5.0, **finite),
                  st.floats(-10.0, 30.0, **finite))
angles = st.floats(-0.4, 0.4, **finite)


def scale_of(t: np.ndarray) -> float:
    return 1.0 + float(np.max(np.abs(t)))


# --------------------------------------------------------------------------- closed form vs statics


@settings(derandomize=True, max_examples=300, deadline=None)
@given(robot=robots, pose=poses, load=loads)
def test_closed_form_matches_independent_6x6_statics(robot, pose, load):
    p = np.array(pose)
    e = np.array(load[:2])
    G = load[2]
    W = my_structure_matrix(robot.base_half_edge, robot.platform_half_edge, p)
    if np.linalg.cond(W) > 1e8:  # pragma: no cover - ill-posed poses are not a test of the formula
        return
    expected = statics_tensions(robot, p, e, G)
    got = tensions_closed_form(robot, p, e, G)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8 * scale_of(expected))


@settings(derandomize=True, max_examples=200, deadline=None)
@given(robot=robots, pose=poses, load=loads)
def test_tensions_numeric_matches_independent_6x6_statics(robot, pose, load):
    p = np.array(pose)
    force = robot.mass * np.array([load[0], load[1], -load[2]])
    W = my_structure_matrix(robot.base_half_edge, robot.platform_half_edge, p)
    if np.linalg.cond(W) > 1e8:  # pragma: no cover
        return
    expected = np.linalg.solve(W, np.concatenate([force, np.zeros(3)]))
    got = tensions_numeric(robot, p, force)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8 * scale_of(expected))


@settings(derandomize=True, max_examples=200, deadline=None)
@given(robot=robots, pose=poses, load=loads)
def test_numeric_tensions_balance_the_requested_wrench(robot, pose, load):
    """Sum t_i u_i equals the requested force, and the moments vanish (independent W)."""
    p = np.array(pose)
    force = robot.mass * np.array([load[0], load[1], -load[2]])
    t = tensions_numeric(robot, p, force)
    W = my_structure_matrix(robot.base_half_edge, robot.platform_half_edge, p)
    if np.linalg.cond(W) > 1e8:  # pragma: no cover
        return
    wrench = W @ t
    tol = 1e-8 * (1 + np.abs(t).max())
    np.testing.assert_allclose(wrench[:3], force, rtol=0, atol=tol)
    np.testing.assert_allclose(wrench[3:], 0.0, rtol=0, atol=tol)


def test_closed_form_is_vectorised_over_leading_axes():
    rng = np.random.default_rng(0)
    p = np.column_stack([rng.uniform(-0.3, 0.3, (50, 2)), rng.uniform(0.3, 3.0, 50)])
    e = rng.uniform(-3, 3, (50, 2))
    G = rng.uniform(0, 20, 50)
    got = tensions_closed_form(TABLE1, p, e, G)
    assert got.shape == (50, 6)
    expected = np.array([statics_tensions(TABLE1, p[k], e[k], G[k]) for k in range(50)])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8 * scale_of(expected))


def test_closed_form_at_rest_is_positive_and_carries_the_weight():
    """Hanging at rest below the centre: every cable pulls, the verticals sum to m g."""
    p = np.array([0.0, 0.0, 1.0])
    t = tensions_closed_form(TABLE1, p, np.zeros(2), TABLE1.gravity)
    assert np.all(t > 0)
    W = my_structure_matrix(TABLE1.base_half_edge, TABLE1.platform_half_edge, p)
    # z points down: the cables pull up (-z) with total m g.
    assert (W[:3] @ t)[2] == pytest.approx(-TABLE1.mass * TABLE1.gravity, rel=1e-12)


def test_a_strong_sideways_pull_slackens_the_opposite_cables():
    """Independent check of the sign convention: a large +x force needs the cables
    toward +x (1, 2, 3, 4 attach at A1, A2 with x > 0) and slackens 5 and 6 (at A3)."""
    p = np.array([0.0, 0.0, 1.0])
    t = tensions_closed_form(TABLE1, p, np.array([50.0, 0.0]), TABLE1.gravity)
    expected = statics_tensions(TABLE1, p, np.array([50.0, 0.0]), TABLE1.gravity)
    np.testing.assert_allclose(t, expected, atol=1e-8 * scale_of(expected))
    assert np.all(t[4:] < 0)


# --------------------------------------------------------------------------- pure z motion (Eq. 31)


def c_z(a: float, b: float, z: float) -> float:
    """c_z of Eq. 31."""
    return np.sqrt(4 * b**2 - 4 * b * a + 4 * a**2 + 3 * z**2) / (6 * S3 * z)


@settings(derandomize=True, max_examples=150, deadline=None)
@given(robot=robots, z=st.floats(0.3, 3.0, **finite), zdd=st.floats(-5, 5, **finite),
       dz=st.floats(-20, 20, **finite))
def test_pure_z_motion_gives_equal_numerators_and_eq31_tensions(robot, z, zdd, dz):
    m, a, b, g = robot.mass, robot.base_half_edge, robot.platform_half_edge, robot.gravity
    p = np.array([0.0, 0.0, z])
    G = g - zdd + dz / m
    N = tension_numerators(robot, p, np.zeros(2), G)
    np.testing.assert_allclose(N, a * G, rtol=1e-12, atol=1e-12)
    # Eq. 31 with the mass restored (misprint 2): u = -m c_z (zdd - g - dz/m) for all six.
    u = -m * c_z(a, b, z) * (zdd - g - dz / m)
    expected = np.full(6, u)
    tol = 1e-9 * (1 + abs(u))
    np.testing.assert_allclose(statics_tensions(robot, p, np.zeros(2), G), expected, atol=tol)
    np.testing.assert_allclose(tensions_closed_form(robot, p, np.zeros(2), G), expected, atol=tol)
    force = m * np.array([0.0, 0.0, -G])
    np.testing.assert_allclose(tensions_numeric(robot, p, force), expected, atol=tol)


def test_eq31_without_the_mass_is_wrong():
    """Misprint 2 is a real misprint: the printed Eq. 31 (no m) disagrees with the statics."""
    p = np.array([0.0, 0.0, 1.0])
    printed = -c_z(0.4728, 0.1485, 1.0) * (0.0 - 9.81)
    t = statics_tensions(TABLE1, p, np.zeros(2), 9.81)
    assert not np.allclose(t, printed, rtol=1e-3)
    np.testing.assert_allclose(t, TABLE1.mass * printed, rtol=1e-12)


def test_lengths_at_the_centre_are_the_c_j_of_eq30():
    a, b, z = 0.4728, 0.1485, 1.3
    cJ1 = np.sqrt((a + b) ** 2 / 3 + (a - b) ** 2 + z**2)
    cJ2 = np.sqrt((a - 2 * b) ** 2 / 3 + a**2 + z**2)
    cJ3 = np.sqrt((2 * a - b) ** 2 / 3 + b**2 + z**2)
    q = cable_lengths(TABLE1, np.array([0.0, 0.0, z]))
    np.testing.assert_allclose(q, [cJ1, cJ2, cJ2, cJ1, cJ3, cJ3], rtol=1e-13)
    # The octahedral arrangement: all six are equal at the centre.
    np.testing.assert_allclose(q, cJ1, rtol=1e-13)


# --------------------------------------------------------------------------- x-y motion (Eq. 35)


def paper_c_xy(m: float, a: float, b: float, x: float, y: float, z: float) -> np.ndarray:
    """c_xy,1..6 after Eq. 35, misprint 1 corrected (c_xy4 uses y - a + b)."""
    k = S3 * m / (18 * a * z)
    terms = [
        (S3 * x - a - b) ** 2 + 3 * (y + a - b) ** 2,
        (S3 * x - a + 2 * b) ** 2 + 3 * (y + a) ** 2,
        (S3 * x - a + 2 * b) ** 2 + 3 * (y - a) ** 2,
        (S3 * x - a - b) ** 2 + 3 * (y - a + b) ** 2,
        (S3 * x + 2 * a - b) ** 2 + 3 * (y + b) ** 2,
        (S3 * x + 2 * a - b) ** 2 + 3 * (y - b) ** 2,
    ]
    return k * np.sqrt(np.array(terms) + 3 * z**2)


def paper_u_xy(a: float, g: float, m: float, x: float, y: float, z: float, xdd: float,
               ydd: float, dx: float, dy: float) -> np.ndarray:
    """u_xy,1..6 of Eq. 35 as printed."""
    return np.array([
        S3 * z * xdd - z * ydd + (S3 * x - y + a) * g - S3 * z * dx / m + z * dy / m,
        -2 * z * ydd + (-2 * y + a) * g + 2 * z * dy / m,
        2 * z * ydd + (2 * y + a) * g - 2 * z * dy / m,
        S3 * z * xdd + z * ydd + (S3 * x + y + a) * g - S3 * z * dx / m - z * dy / m,
        -S3 * z * xdd - z * ydd + (-S3 * x - y + a) * g + S3 * z * dx / m + z * dy / m,
        -S3 * z * xdd + z * ydd + (-S3 * x + y + a) * g + S3 * z * dx / m - z * dy / m,
    ])


@settings(derandomize=True, max_examples=200, deadline=None)
@given(robot=robots, pose=poses)
def test_paper_c_xy_equals_m_q_over_6az(robot, pose):
    x, y, z = pose
    m, a, b = robot.mass, robot.base_half_edge, robot.platform_half_edge
    expected = paper_c_xy(m, a, b, x, y, z)
    np.testing.assert_allclose(m * my_lengths(a, b, np.array(pose)) / (6 * a * z), expected,
                               rtol=1e-12)
    np.testing.assert_allclose(m * cable_lengths(robot, np.array(pose)) / (6 * a * z), expected,
                               rtol=1e-12)


def test_printed_c_xy4_is_a_misprint():
    """Misprint 1: with (y + a + b) the printed c_xy4 is not cable 4's length factor."""
    m, a, b, x, y, z = 11.68, 0.4728, 0.1485, 0.05, 0.1, 1.0
    printed = S3 * m / (18 * a * z) * np.sqrt((S3 * x - a - b) ** 2 + 3 * (y + a + b) ** 2
                                              + 3 * z**2)
    q4 = my_lengths(a, b, np.array([x, y, z]))[3]
    assert printed != pytest.approx(m * q4 / (6 * a * z), rel=1e-3)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(robot=robots, pose=poses, acc=st.tuples(*[st.floats(-3, 3, **finite)] * 2),
       dist=st.tuples(*[st.floats(-20, 20, **finite)] * 2))
def test_eq35_numerators_and_tensions(robot, pose, acc, dist):
    """N_i at G = g is u_xy,i, and c_xy,i u_xy,i is the statics tension (Eq. 34)."""
    x, y, z = pose
    m, a, b, g = robot.mass, robot.base_half_edge, robot.platform_half_edge, robot.gravity
    u = paper_u_xy(a, g, m, x, y, z, acc[0], acc[1], dist[0], dist[1])
    e = np.array([acc[0] - dist[0] / m, acc[1] - dist[1] / m])
    p = np.array(pose)
    N = tension_numerators(robot, p, e, g)
    np.testing.assert_allclose(N, u, rtol=0, atol=1e-10 * (1 + np.abs(u).max()))
    t = paper_c_xy(m, a, b, x, y, z) * u
    W = my_structure_matrix(a, b, p)
    if np.linalg.cond(W) > 1e8:  # pragma: no cover
        return
    np.testing.assert_allclose(statics_tensions(robot, p, e, g), t, rtol=0,
                               atol=1e-8 * scale_of(t))


# --------------------------------------------------------------------------- orientation (Eq. 1)


@settings(derandomize=True, max_examples=100, deadline=None)
@given(psi=angles, theta=angles, phi=angles)
def test_rotation_is_eq1(psi, theta, phi):
    R = rotation(psi, theta, phi)
    np.testing.assert_allclose(R, eq1_rotation(psi, theta, phi), atol=1e-15)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)


def test_rotation_is_the_space_three_sequence():
    """Eq. 1 is psi about n1, then theta about n2, then phi about n3 (fixed axes)."""
    psi, theta, phi = 0.3, -0.2, 0.7

    def rx(t):
        return np.array([[1, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])

    def ry(t):
        return np.array([[np.cos(t), 0, np.sin(t)], [0, 1, 0], [-np.sin(t), 0, np.cos(t)]])

    def rz(t):
        return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])

    np.testing.assert_allclose(rotation(psi, theta, phi), rz(phi) @ ry(theta) @ rx(psi),
                               atol=1e-15)


@settings(derandomize=True, max_examples=150, deadline=None)
@given(robot=robots, pose=poses, psi=angles, theta=angles, phi=angles,
       force=st.tuples(*[st.floats(-30, 30, **finite)] * 3),
       moment=st.tuples(*[st.floats(-2, 2, **finite)] * 3))
def test_structure_matrix_at_an_orientation_uses_eq1(robot, pose, psi, theta, phi, force,
                                                     moment):
    p = np.array(pose)
    R = eq1_rotation(psi, theta, phi)
    W_mine = my_structure_matrix(robot.base_half_edge, robot.platform_half_edge, p, R)
    W = structure_matrix(robot, p, (psi, theta, phi))
    np.testing.assert_allclose(W, W_mine, atol=1e-12)
    if np.linalg.cond(W_mine) > 1e8:  # pragma: no cover
        return
    w = np.concatenate([force, moment])
    t = tensions_numeric(robot, p, np.array(force), np.array(moment), (psi, theta, phi))
    np.testing.assert_allclose(W_mine @ t, w, atol=1e-8 * (1 + np.abs(t).max()))


def test_rotating_the_platform_changes_the_tensions():
    """The orientation is not ignored: a yawed platform needs other tensions."""
    p = np.array([0.05, -0.02, 1.0])
    force = np.array([0.0, 0.0, -TABLE1.mass * TABLE1.gravity])
    t0 = tensions_numeric(TABLE1, p, force)
    t1 = tensions_numeric(TABLE1, p, force, orientation=(0.0, 0.0, 0.3))
    R = eq1_rotation(0.0, 0.0, 0.3)
    W = my_structure_matrix(TABLE1.base_half_edge, TABLE1.platform_half_edge, p, R)
    np.testing.assert_allclose(t1, np.linalg.solve(W, np.concatenate([force, np.zeros(3)])),
                               atol=1e-9)
    assert not np.allclose(t0, t1, atol=1e-3)
