"""Rotations against identities and hand-computed cases (REP 103: ENU world, FLU body, x-y-z-w
quaternions, ZYX Euler angles stored as roll, pitch, yaw)."""

import numpy as np
import pytest

from quad_core.rotations import (
    body_rates_to_euler_rates,
    euler_to_quat,
    euler_to_rotmat,
    quat_to_euler,
    quat_to_rotmat,
    rotate_one,
    rotmat_to_euler,
    wrap_angle,
)


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@pytest.fixture
def angles():
    rng = np.random.default_rng(3)
    e = rng.uniform(-np.pi, np.pi, (200, 3))
    e[:, 1] = rng.uniform(-1.5, 1.5, 200)  # away from the gimbal singularity at +-pi/2
    return e


def test_rotation_matrix_is_rz_ry_rx_built_by_hand(angles):
    r = euler_to_rotmat(angles)
    for k in range(0, 200, 17):
        roll, pitch, yaw = angles[k]
        assert np.allclose(r[k], _rz(yaw) @ _ry(pitch) @ _rx(roll), atol=1e-12)


def test_matrices_are_proper_rotations(angles):
    r = euler_to_rotmat(angles)
    assert np.allclose(r @ np.swapaxes(r, -1, -2), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(r), 1.0)


def test_euler_round_trips_through_quaternion_and_matrix(angles):
    assert np.allclose(quat_to_euler(euler_to_quat(angles)), angles, atol=1e-10)
    assert np.allclose(rotmat_to_euler(euler_to_rotmat(angles)), angles, atol=1e-10)


def test_quaternion_and_its_negative_give_one_rotation(angles):
    q = euler_to_quat(angles)
    assert np.allclose(np.linalg.norm(q, axis=-1), 1.0)
    assert np.allclose(quat_to_rotmat(q), quat_to_rotmat(-q))


def test_known_quaternions():
    # 90 deg yaw: body x (forward) points to world y (north in ENU).
    q = euler_to_quat(np.array([0.0, 0.0, np.pi / 2]))
    assert np.allclose(q, [0, 0, np.sqrt(0.5), np.sqrt(0.5)])
    assert np.allclose(quat_to_rotmat(q) @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    # Positive pitch (nose down in FLU) tilts the thrust axis towards +x.
    r = euler_to_rotmat(np.array([0.0, 0.3, 0.0]))
    assert np.allclose(r @ [0, 0, 1], [np.sin(0.3), 0, np.cos(0.3)])
    # Positive roll tilts the thrust axis towards -y.
    r = euler_to_rotmat(np.array([0.3, 0.0, 0.0]))
    assert np.allclose(r @ [0, 0, 1], [0, -np.sin(0.3), np.cos(0.3)])


def test_gimbal_neighbourhood_keeps_the_rotation():
    e = np.array([[0.4, np.pi / 2 - 1e-7, -0.3]])
    back = quat_to_euler(euler_to_quat(e))
    # Near the singularity roll and yaw are not separable; the rotation itself must survive.
    assert np.allclose(euler_to_rotmat(back), euler_to_rotmat(e), atol=1e-6)
    assert np.all(np.isfinite(back))


def test_euler_rates_match_finite_differences_of_a_rotating_body():
    rng = np.random.default_rng(5)
    e0 = np.array([0.2, -0.4, 1.0])
    omega = rng.normal(0, 1, 3)
    h = 1e-6
    # R(t+h) = R(t) exp([omega] h) for a body rate omega (body frame).
    w = np.array([[0, -omega[2], omega[1]], [omega[2], 0, -omega[0]], [-omega[1], omega[0], 0]])
    r1 = euler_to_rotmat(e0) @ (np.eye(3) + w * h + w @ w * h * h / 2)
    numeric = (rotmat_to_euler(r1) - e0) / h
    assert np.allclose(body_rates_to_euler_rates(e0[None], omega[None])[0], numeric, atol=1e-4)


def test_wrap_angle_lands_in_half_open_interval():
    a = np.array([-3 * np.pi, -np.pi, 0.0, np.pi, 2.5 * np.pi, 7.0])
    w = wrap_angle(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    assert np.allclose(np.cos(w), np.cos(a)) and np.allclose(np.sin(w), np.sin(a))
    assert w[3] == pytest.approx(-np.pi)


def test_rotate_one_is_the_rotation_matrix_times_the_vector_and_its_conjugate_the_transpose(angles):
    q = euler_to_quat(angles)
    r = quat_to_rotmat(q)
    v = np.random.default_rng(4).normal(size=(len(q), 3))
    for qi, ri, vi in zip(q, r, v):
        x, y, z, w = qi.tolist()
        assert np.allclose(rotate_one((x, y, z, w), vi.tolist()), ri @ vi, rtol=0, atol=1e-14)
        assert np.allclose(rotate_one((-x, -y, -z, w), vi.tolist()), ri.T @ vi, rtol=0, atol=1e-14)
