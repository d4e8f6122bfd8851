"""Odometry read and written as bytes agrees with rclpy's own serializer, for frames of every
length modulo the CDR alignment, and refuses bytes that are not an Odometry."""

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message

from quad_msgs_util import interfaces
from quad_msgs_util.odometry_cdr import OdometryEncoder, parse_odometry

FRAMES = ['', 'a', 'od', 'odo', 'odom', 'world', 'map_ned', 'base_link', 'très_long_frame_name_é']


def _message(rng, frame, child, stamp):
    msg = Odometry()
    interfaces.sec_to_stamp(stamp, msg.header.stamp)
    msg.header.frame_id, msg.child_frame_id = frame, child
    pose = rng.normal(size=7)
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = (float(v) for v in pose)
    twist = rng.normal(size=6)
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    lin.x, lin.y, lin.z, ang.x, ang.y, ang.z = (float(v) for v in twist)
    msg.pose.covariance = [float(v) for v in rng.normal(size=36)]
    msg.twist.covariance = [float(v) for v in rng.normal(size=36)]
    return msg, pose, twist


@pytest.mark.parametrize('frame', FRAMES)
@pytest.mark.parametrize('child', ['', 'base_link', 'fcu'])
def test_parse_reads_what_rclpy_wrote(frame, child):
    rng = np.random.default_rng(len(frame) * 7 + len(child))
    msg, pose, twist = _message(rng, frame, child, 1234.567891234)
    fields = parse_odometry(serialize_message(msg))
    assert fields is not None
    assert (fields.frame_id, fields.child_frame_id) == (frame, child)
    assert fields.stamp_s == interfaces.stamp_to_sec(msg.header.stamp)
    assert np.array_equal(fields.pose, pose) and np.array_equal(fields.twist, twist)


@pytest.mark.parametrize('frame', FRAMES)
def test_encoded_bytes_are_the_message_rclpy_reads(frame):
    rng = np.random.default_rng(len(frame))
    pose, twist = rng.normal(size=7), rng.normal(size=6)
    for stamp in (0.0, 12.5, 99.9999999996, 1797584860.959154466):
        raw = OdometryEncoder(frame, 'base_link').encode(stamp, pose, twist)
        msg = deserialize_message(raw, Odometry)
        expected = Odometry().header.stamp
        interfaces.sec_to_stamp(stamp, expected)
        assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (expected.sec, expected.nanosec)
        assert (msg.header.frame_id, msg.child_frame_id) == (frame, 'base_link')
        p, o = msg.pose.pose.position, msg.pose.pose.orientation
        assert [p.x, p.y, p.z, o.x, o.y, o.z, o.w] == list(pose)
        lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
        assert [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z] == list(twist)
        assert list(msg.pose.covariance) == [0.0] * 36 and list(msg.twist.covariance) == [0.0] * 36
        assert len(raw) == len(serialize_message(msg))


def test_the_measurement_from_bytes_equals_the_one_from_the_message():
    rng = np.random.default_rng(5)
    msg, _, _ = _message(rng, 'odom', 'base_link', 3.25)
    q = rng.normal(size=4)
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in q / np.linalg.norm(q))
    f = parse_odometry(serialize_message(msg))
    a, b = interfaces.odom_from_msg(msg), interfaces.measurement_of(f.stamp_s, f.pose, f.twist)
    for name in ('position', 'quat', 'omega'):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    # The world velocity, rotated from the body frame, against the core's rotation matrix.
    assert np.allclose(b.velocity, b.rotmat @ twist_of(msg)[:3], rtol=0, atol=1e-15)
    assert a.t == b.t


def twist_of(msg):
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return np.array([lin.x, lin.y, lin.z, ang.x, ang.y, ang.z])


def test_bytes_that_are_not_a_little_endian_odometry_are_refused():
    raw = serialize_message(_message(np.random.default_rng(1), 'odom', 'base_link', 1.0)[0])
    for n in (0, 3, 11, 20, 40, len(raw) - 1):
        assert parse_odometry(raw[:n]) is None, n
    assert parse_odometry(b'\x00\x00' + raw[2:]) is None  # big-endian encapsulation
    broken = bytearray(raw)
    broken[12:16] = (10_000).to_bytes(4, 'little')  # frame_id longer than the buffer
    assert parse_odometry(bytes(broken)) is None
    no_nul = bytearray(raw)
    no_nul[20] = ord('x')  # 'odom' without its closing NUL
    assert parse_odometry(bytes(no_nul)) is None


@pytest.mark.parametrize('bad', [float('nan'), float('inf'), 2e6])
def test_a_measurement_with_a_bad_value_is_refused(bad):
    pose, twist = np.array([0, 0, 1, 0, 0, 0, 1.0]), np.zeros(6)
    assert interfaces.measurement_of(1.0, pose, twist) is not None
    for arr in (pose, twist):
        arr[1] = bad
        assert interfaces.measurement_of(1.0, pose, twist) is None
        arr[1] = 0.0
    assert interfaces.measurement_of(1.0, np.array([0, 0, 1, 0, 0, 0, 2.0]), twist) is None  # |q| = 2


def test_the_general_path_reads_the_same_fields_as_the_fast_one():
    from quad_msgs_util.interfaces import odometry_fields_of

    msg, pose, twist = _message(np.random.default_rng(9), 'odom', 'base_link', 7.5)
    raw = serialize_message(msg)
    fast, general = parse_odometry(raw), odometry_fields_of(raw)
    assert (general.stamp_s, general.frame_id, general.child_frame_id) == (fast.stamp_s, 'odom', 'base_link')
    assert np.array_equal(general.pose, pose) and np.array_equal(general.twist, twist)
    assert odometry_fields_of(b'\x00\x01\x00\x00') is None
