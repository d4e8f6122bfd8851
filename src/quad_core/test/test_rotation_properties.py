"""Property-based tests of the rotations over random attitudes (hypothesis, pinned in
requirements.txt). Each property is an identity of rotation groups, so the oracle is the
algebra, not the code under test."""

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from quad_core.rotations import (
    body_rates_to_euler_rates,
    columns,
    euler_to_quat,
    euler_to_rotmat,
    quat_to_euler,
    quat_to_rotmat,
    rotmat_to_euler,
    wrap_angle,
)

ANGLE = st.floats(-np.pi, np.pi, allow_nan=False)
# Pitch 1e-3 rad away from +-pi/2, where ZYX angles stop being unique.
PITCH = st.floats(-np.pi / 2 + 1e-3, np.pi / 2 - 1e-3, allow_nan=False)
EULER = st.tuples(ANGLE, PITCH, ANGLE).map(np.array)
UNIT = st.floats(-1.0, 1.0, allow_nan=False)
QUAT = (
    st.tuples(UNIT, UNIT, UNIT, UNIT)
    .filter(lambda q: np.linalg.norm(q) > 0.1)
    .map(lambda q: np.array(q) / np.linalg.norm(q))
)
RATE = st.tuples(*[st.floats(-10, 10, allow_nan=False)] * 3).map(np.array)
# Derandomized: the same examples on every run and machine, no example database on disk.
PROPERTY = settings(max_examples=150, deadline=None, derandomize=True, database=None)


def _angles_equal(a, b, atol=1e-8):
    return np.allclose(wrap_angle(np.asarray(a) - np.asarray(b)), 0.0, atol=atol)


@PROPERTY
@given(QUAT)
def test_matrix_of_a_unit_quaternion_is_a_proper_rotation(q):
    r = quat_to_rotmat(q)
    assert np.allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(r), 1.0)


@PROPERTY
@given(QUAT)
def test_quaternion_rotates_like_its_sandwich_product(q):
    # v' = q v q*, written out with the Hamilton product: an independent second implementation.
    def hamilton(a, b):
        (ax, ay, az, aw), (bx, by, bz, bw) = a, b
        return np.array(
            [
                aw * bx + ax * bw + ay * bz - az * by,
                aw * by - ax * bz + ay * bw + az * bx,
                aw * bz + ax * by - ay * bx + az * bw,
                aw * bw - ax * bx - ay * by - az * bz,
            ]
        )

    v = np.array([0.3, -1.2, 0.7])
    conj = q * [-1, -1, -1, 1]
    rotated = hamilton(hamilton(q, [*v, 0.0]), conj)[:3]
    assert np.allclose(quat_to_rotmat(q) @ v, rotated, atol=1e-12)


@PROPERTY
@given(QUAT, QUAT)
def test_composition_of_quaternions_is_the_product_of_matrices(q1, q2):
    x1, y1, z1, w1 = q1
    x2, y2, z2, w2 = q2
    product = np.array(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ]
    )
    assert np.allclose(quat_to_rotmat(product), quat_to_rotmat(q1) @ quat_to_rotmat(q2), atol=1e-12)


@PROPERTY
@given(EULER)
def test_euler_round_trips_away_from_the_gimbal_singularity(e):
    assert _angles_equal(quat_to_euler(euler_to_quat(e)), e)
    assert _angles_equal(rotmat_to_euler(euler_to_rotmat(e)), e)


@PROPERTY
@given(QUAT)
def test_any_quaternion_survives_euler_and_back_as_a_rotation(q):
    # Exactly at pitch +-pi/2 roll and yaw are both atan2(0, 0) and the split between them is
    # lost (docs/papers.md, conventions); everywhere else the matrix comes back.
    assume(abs(quat_to_rotmat(q)[2, 0]) < 1 - 1e-9)
    assert np.allclose(euler_to_rotmat(quat_to_euler(q)), quat_to_rotmat(q), atol=1e-6)


@PROPERTY
@given(QUAT)
def test_quat_to_euler_reads_the_matrix_as_rotmat_to_euler_does(q):
    assert _angles_equal(quat_to_euler(q), rotmat_to_euler(quat_to_rotmat(q)), atol=1e-9)


@PROPERTY
@given(EULER, RATE)
def test_euler_rates_integrate_to_the_body_rotation(e, omega):
    # Over a short step, R(eta + eta_dot dt) = R(eta) expm([omega]x dt) to first order in dt.
    dt = 1e-6
    eta_dot = body_rates_to_euler_rates(e, omega)
    wx = np.array([[0, -omega[2], omega[1]], [omega[2], 0, -omega[0]], [-omega[1], omega[0], 0]])
    predicted = euler_to_rotmat(e) @ (np.eye(3) + wx * dt)
    tolerance = 1e-9 * (1 + np.linalg.norm(eta_dot)) / np.cos(e[1]) ** 2
    assert np.allclose(euler_to_rotmat(e + eta_dot * dt), predicted, atol=tolerance)


@PROPERTY
@given(EULER, RATE)
def test_given_trigonometry_equals_computed(e, omega):
    trig = np.sin(e[0]), np.cos(e[0]), np.sin(e[1]), np.cos(e[1])
    assert np.allclose(body_rates_to_euler_rates(e, omega, trig), body_rates_to_euler_rates(e, omega))


@PROPERTY
@given(st.floats(-1e4, 1e4, allow_nan=False))
def test_wrap_angle_lands_in_half_open_interval_and_keeps_the_angle(a):
    w = wrap_angle(a)
    assert -np.pi <= w < np.pi
    assert np.isclose(np.cos(w), np.cos(a), atol=1e-9) and np.isclose(np.sin(w), np.sin(a), atol=1e-9)


@PROPERTY
@given(st.lists(st.floats(-5, 5, allow_nan=False), min_size=1, max_size=6))
def test_columns_stacks_like_numpy(values):
    cols = [np.full((2, 3), v) for v in values]
    assert np.array_equal(columns(*cols), np.stack(cols, -1))
