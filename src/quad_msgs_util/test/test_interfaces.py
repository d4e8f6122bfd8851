"""Message conversions against frames worked out by hand (REP 103: pose in the world frame, twist
in the body frame), at non-zero yaw and tilt, where a body/world mix-up would show."""

import math

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from quad_core.rotations import euler_to_quat
from quad_core.state import Measurement, RefSample
from quad_msgs_util import interfaces


def _measurement(euler, velocity_world, omega_body):
    q = euler_to_quat(np.array([euler]))
    return Measurement(12.5, np.array([[1.0, -2.0, 3.0]]), np.array([velocity_world]), q, np.array([omega_body]))


def test_odometry_twist_is_in_the_body_frame():
    # Yawed 90 deg: flying north (world +y) is flying forward (body +x).
    m = _measurement([0.0, 0.0, math.pi / 2], [0.0, 2.0, 0.0], [0.1, 0.2, 0.3])
    msg = interfaces.odom_to_msg(m, 12.5)
    lin = msg.twist.twist.linear
    assert (lin.x, lin.y, lin.z) == pytest.approx((2.0, 0.0, 0.0), abs=1e-12)
    assert msg.header.frame_id == 'odom' and msg.child_frame_id == 'base_link'
    assert (msg.pose.pose.position.x, msg.pose.pose.position.z) == (1.0, 3.0)


def test_odometry_round_trip_at_yaw_and_tilt():
    m = _measurement([0.3, -0.2, 2.5], [0.4, -1.1, 0.7], [0.5, -0.25, 1.5])
    back = interfaces.odom_from_msg(interfaces.odom_to_msg(m, m.t))
    assert back.t == pytest.approx(12.5)
    for field in ('position', 'velocity', 'quat', 'omega'):
        assert np.allclose(getattr(back, field), getattr(m, field), atol=1e-12), field
    assert np.allclose(back.euler, [[0.3, -0.2, 2.5]])


def test_malformed_odometry_is_refused():
    m = _measurement([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    msg = interfaces.odom_to_msg(m, 1.0)
    msg.pose.pose.orientation.w = 2.0  # not a unit quaternion
    assert interfaces.odom_from_msg(msg) is None
    msg = interfaces.odom_to_msg(m, 1.0)
    msg.twist.twist.angular.y = float('nan')
    assert interfaces.odom_from_msg(msg) is None


def test_setpoint_by_name_in_any_order_and_refusals():
    sp = np.array([[0.1, -0.2, 3.0, 15.5]])
    msg = interfaces.setpoint_to_msg(sp, 2.0)
    assert list(msg.name) == ['roll', 'pitch', 'yaw', 'thrust']
    assert np.array_equal(interfaces.setpoint_from_msg(msg), sp)
    shuffled = JointState(name=['thrust', 'yaw', 'roll', 'pitch'], position=[15.5, 3.0, 0.1, -0.2])
    assert np.array_equal(interfaces.setpoint_from_msg(shuffled), sp)
    for bad in (
        JointState(name=['roll', 'pitch', 'yaw'], position=[0.0, 0.0, 0.0]),
        JointState(name=['roll', 'pitch', 'yaw', 'thrust'], position=[0.0, 0.0, 0.0, -1.0]),
        JointState(name=['roll', 'pitch', 'yaw', 'thrust'], position=[0.0, math.inf, 0.0, 1.0]),
        JointState(name=['roll', 'pitch', 'yaw', 'thrust'], position=[0.0, 0.0]),
    ):
        assert interfaces.setpoint_from_msg(bad) is None


def test_wrench_carries_thrust_on_body_z_and_refuses_negative_thrust():
    u = np.array([[14.0, 0.01, -0.02, 0.003]])
    msg = interfaces.wrench_to_msg(u, 3.25)
    assert msg.wrench.force.z == 14.0 and msg.wrench.force.x == 0.0 and msg.header.frame_id == 'base_link'
    assert interfaces.stamp_to_sec(msg.header.stamp) == pytest.approx(3.25)
    assert np.array_equal(interfaces.wrench_from_msg(msg), u)
    bad = WrenchStamped()
    bad.wrench.force.z = -1.0
    assert interfaces.wrench_from_msg(bad) is None


def test_reference_round_trip_with_prescribed_attitude():
    ref = RefSample(
        4.0,
        np.array([1.0, 2.0, 3.0]),
        np.array([0.1, 0.2, 0.3]),
        np.array([-0.1, 0.0, 0.05]),
        yaw=-2.8,
        yaw_rate=0.4,
        yaw_acceleration=-0.1,
        roll=0.2,
        pitch=-0.3,
    )
    back = interfaces.reference_from_msg(interfaces.reference_to_msg(ref, 100.0))
    assert back.t == pytest.approx(100.0)
    for field in ('position', 'velocity', 'acceleration'):
        assert np.allclose(getattr(back, field), getattr(ref, field)), field
    assert (back.yaw, back.roll, back.pitch) == pytest.approx((-2.8, 0.2, -0.3))
    assert (back.yaw_rate, back.yaw_acceleration) == pytest.approx((0.4, -0.1))


def test_stamps_round_trip_to_the_nanosecond():
    msg = WrenchStamped()
    interfaces.sec_to_stamp(1797212983.123456789, msg.header.stamp)
    assert msg.header.stamp.sec == 1797212983 and abs(msg.header.stamp.nanosec - 123456789) <= 256


def test_stamps_too_old_or_ahead_of_the_clock_are_named():
    assert interfaces.stamp_problem(10.0, 10.2, 0.25) is None
    assert interfaces.stamp_problem(10.0, 10.3, 0.25) == 'stale'
    assert interfaces.stamp_problem(10.0, 1e6, None) is None  # no age limit
    assert interfaces.stamp_problem(10.0 + interfaces.FUTURE_TOLERANCE_S + 0.01, 10.0, 0.25) == 'future'
    assert interfaces.stamp_problem(10.0 + interfaces.FUTURE_TOLERANCE_S - 0.01, 10.0, 0.25) is None


def test_values_beyond_any_quadrotor_are_malformed():
    w = interfaces.wrench_to_msg(np.array([[15.0, 0.0, 0.0, 0.0]]), 1.0)
    w.wrench.torque.y = 2 * interfaces.MAX_MAGNITUDE
    assert interfaces.wrench_from_msg(w) is None
    w.wrench.torque.y = -math.inf
    assert interfaces.wrench_from_msg(w) is None
