"""The per-sample messages written as bytes read back, through rclpy's own deserializer, as the
same message built as a Python class, over random values, stamps and loop names; and their bytes
are rclpy's up to the padding (rclpy's serializer leaves alignment padding uninitialised and may
add trailing bytes): so readers, the recorder and bags cannot tell them apart
(quad_msgs_util.sample_cdr)."""

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from quad_core.state import RefSample
from quad_msgs_util import interfaces, sample_cdr

RNG = np.random.default_rng(7)
STAMPS = [0.0, 1e-9, 0.999999999, 2.5, 12.345678901, 65.0 + 1e-4, 1.7e9 + 0.123456]


def _same(cdr: bytes, msg) -> None:
    assert deserialize_message(cdr, type(msg)) == msg
    ours, theirs = np.frombuffer(cdr, np.uint8), np.frombuffer(serialize_message(msg), np.uint8)
    assert len(theirs) >= len(ours)
    differ = np.flatnonzero(ours != theirs[: len(ours)])
    assert not np.any(ours[differ]), 'a byte that is not padding differs'


@pytest.mark.parametrize('t', STAMPS)
def test_setpoint_wrench_and_rotor_bytes_read_back_as_the_message(t):
    for _ in range(20):
        u = RNG.normal(size=(1, 4)) * [10, 0.1, 0.1, 0.01]
        _same(interfaces.setpoint_to_cdr(u, t), interfaces.setpoint_to_msg(u, t))
        _same(interfaces.wrench_to_cdr(u, t), interfaces.wrench_to_msg(u, t))
        f = RNG.uniform(0, 8, size=4)
        _same(interfaces.rotor_thrusts_to_cdr(f, t), interfaces.rotor_thrusts_to_msg(f, t))


@pytest.mark.parametrize('t', STAMPS)
def test_reference_bytes_read_back_as_the_message(t):
    for ref_t in (-1.0, 0.0, 0.3, t, 64.999999999):
        v = RNG.normal(size=(3, 3))
        ref = RefSample(ref_t, v[0], v[1], v[2], *RNG.normal(size=5))
        _same(interfaces.reference_to_cdr(ref, t), interfaces.reference_to_msg(ref, t))


@pytest.mark.parametrize('loop', ['a', 'ab', 'abc', 'plant', 'attitude_controller', 'position_controller'])
def test_sync_done_and_clock_bytes_read_back_as_the_message(loop):
    for t in STAMPS:
        for published in (0, 7, 123456):
            _same(interfaces.sync_done_to_cdr(t, loop, published), interfaces.sync_done_to_msg(t, loop, published))
        c = Clock()
        interfaces.sec_to_stamp(t, c.clock)
        _same(interfaces.clock_to_cdr(t), c)


def test_a_joint_state_field_must_be_one_of_the_three():
    with pytest.raises(ValueError, match='position, velocity, effort'):
        sample_cdr.JointStateEncoder('base_link', ['a'], 'torque')


@pytest.mark.parametrize('t', STAMPS)
def test_commands_and_sync_done_read_from_bytes_as_from_the_message(t):
    for _ in range(20):
        u = RNG.normal(size=(1, 4)) * [10, 0.1, 0.1, 0.01]
        u[0, 0] = abs(u[0, 0])
        msg = interfaces.wrench_to_msg(u, t)
        for raw in (serialize_message(msg), interfaces.wrench_to_cdr(u, t)):
            stamp, frame, wrench = sample_cdr.read_wrench_stamped(raw)
            assert (stamp, frame) == (interfaces.stamp_to_sec(msg.header.stamp), 'base_link')
            assert np.array_equal(interfaces.wrench_from_values(wrench), interfaces.wrench_from_msg(msg))
    done = interfaces.sync_done_to_msg(t, 'attitude_controller', 42)
    assert interfaces.sync_done_from_cdr(serialize_message(done)) == interfaces.sync_done_from_msg(done)


def test_bytes_that_are_not_the_message_are_refused():
    good = interfaces.wrench_to_cdr(np.array([[9.0, 0.1, 0.2, 0.3]]), 1.0)
    for bad in (b'', good[:8], good[:30], good[:-1], b'\x01\x00' + good[2:], good[:8] + b'\xff' * 40):
        assert sample_cdr.read_wrench_stamped(bad) is None, bad
    assert interfaces.sync_done_from_cdr(interfaces.sync_done_to_cdr(1.0, 'a', 1)[:-2]) is None
    assert interfaces.sync_done_from_cdr(sample_cdr.header_cdr(1.0, 'no-count')) is None
    nan = interfaces.wrench_to_cdr(np.array([[np.nan, 0.0, 0.0, 0.0]]), 1.0)
    assert interfaces.wrench_from_values(sample_cdr.read_wrench_stamped(nan)[2]) is None
    negative = interfaces.wrench_to_cdr(np.array([[-1.0, 0.0, 0.0, 0.0]]), 1.0)
    assert interfaces.wrench_from_values(sample_cdr.read_wrench_stamped(negative)[2]) is None


def test_setpoints_read_from_bytes_as_from_the_message_in_any_order():
    from sensor_msgs.msg import JointState

    sp = np.array([[0.1, -0.2, 3.0, 15.5]])
    shuffled = JointState(name=['thrust', 'yaw', 'roll', 'pitch'], position=[15.5, 3.0, 0.1, -0.2])
    shuffled.header.frame_id = 'base_link'
    with_more = JointState(name=['roll', 'pitch', 'yaw', 'thrust'], position=[0.1, -0.2, 3.0, 15.5], effort=[1.0] * 4)
    for raw in (interfaces.setpoint_to_cdr(sp, 2.0), serialize_message(shuffled), serialize_message(with_more)):
        _, _, names, positions = sample_cdr.read_joint_positions(raw)
        assert np.array_equal(interfaces.setpoint_from_values(names, positions), sp)
    stamp, frame, _, _ = sample_cdr.read_joint_positions(interfaces.setpoint_to_cdr(sp, 2.5))
    assert (stamp, frame) == (2.5, 'base_link')
    empty = serialize_message(JointState())
    assert sample_cdr.read_joint_positions(empty)[2:] == ([], ())
    good = interfaces.setpoint_to_cdr(sp, 2.0)
    for bad in (good[:20], good[:40], good[:-9], good[:12] + b'\xff\xff\xff\xff' + good[16:]):
        assert sample_cdr.read_joint_positions(bad) is None, bad


def test_bytes_the_readers_do_not_take_go_through_rclpys_deserializer(monkeypatch):
    # Another encoding (big-endian CDR from another machine) is what the fast readers refuse.
    u = np.array([[9.5, 0.01, -0.02, 0.003]])
    sp = np.array([[0.1, -0.2, 3.0, 15.5]])
    raw_wrench, raw_setpoint = interfaces.wrench_to_cdr(u, 4.5), interfaces.setpoint_to_cdr(sp, 4.5)
    raw_done = interfaces.sync_done_to_cdr(4.5, 'position_controller', 12)
    fast = interfaces.wrench_fields(raw_wrench), interfaces.setpoint_fields(raw_setpoint)
    fast_done = interfaces.sync_done_from_cdr(raw_done)
    for name in ('read_wrench_stamped', 'read_joint_positions', 'read_header'):
        monkeypatch.setattr(sample_cdr, name, lambda raw: None)
    assert interfaces.wrench_fields(raw_wrench) == fast[0]
    assert interfaces.setpoint_fields(raw_setpoint) == fast[1]
    assert interfaces.sync_done_from_cdr(raw_done) == fast_done == (4.5, 'position_controller', 12)
    assert interfaces.wrench_fields(b'\x00\x01\x00\x00\x01') is None
    assert interfaces.setpoint_fields(b'') is None and interfaces.sync_done_from_cdr(b'\x00') is None


def test_a_wrong_number_of_values_is_an_error_not_a_message_of_zeros():
    import struct

    with pytest.raises(struct.error):
        interfaces.rotor_thrusts_to_cdr(np.ones(3), 1.0)
