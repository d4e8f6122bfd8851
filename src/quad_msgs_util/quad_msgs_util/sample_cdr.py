"""The messages a loop publishes at every sample, written in their serialized form (CDR) from a
template, without building the Python message: rclpy's conversion of a message class costs
more than the control law of a sample (docs/results.md, where a sample's time goes). rclpy's
deserializer reads them as the same message, and they are the bytes rclpy's serializer writes
up to alignment padding, which it leaves uninitialised, and trailing bytes it may add
(src/quad_msgs_util/test/test_sample_cdr.py): readers, the recorder and bags see no
difference. The readers take the fields a node checks and uses from such bytes, and refuse
bytes that are not the message. ROS-free, like odometry_cdr.

Layout (little-endian CDR, offsets counted after the 4-byte encapsulation header): a uint32 or
int32 aligned to 4, a float64 to 8; a string is its uint32 length counting the closing NUL, the
bytes and the NUL; a sequence is its uint32 length, then its elements."""

from __future__ import annotations

import struct
from collections.abc import Sequence

from quad_msgs_util.odometry_cdr import LITTLE_ENDIAN_CDR, read_header, read_string, split_stamp

_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
_SIX = struct.Struct('<6d')
_SEVEN = struct.Struct('<7d')
NS_PER_S = 1_000_000_000


class _Layout:
    """Builds a template: fields appended in message order, the offsets of the ones a sample
    overwrites remembered."""

    def __init__(self) -> None:
        self.payload = bytearray()

    def align(self, n: int) -> None:
        self.payload += bytes(-len(self.payload) % n)

    def u32(self, v: int) -> None:
        self.align(4)
        self.payload += _U32.pack(v)

    def string(self, s: str) -> None:
        data = s.encode('utf-8') + b'\x00'
        self.u32(len(data))
        self.payload += data

    def strings(self, names: Sequence[str]) -> None:
        self.u32(len(names))
        for n in names:
            self.string(n)

    def stamp(self) -> int:
        """Room for a builtin_interfaces Time or Duration (int32 sec, uint32 nanosec); its offset."""
        self.align(4)
        at = len(self.payload) + 4
        self.payload += bytes(8)
        return at

    def doubles(self, n: int) -> int:
        """Room for n float64; their offset in the finished buffer."""
        if n:
            self.align(8)
        at = len(self.payload) + 4
        self.payload += bytes(8 * n)
        return at

    def double_sequence(self, n: int) -> int:
        self.u32(n)
        return self.doubles(n)

    def header(self, frame_id: str) -> int:
        at = self.stamp()
        self.string(frame_id)
        return at

    def template(self) -> bytes:
        return LITTLE_ENDIAN_CDR + b'\x00\x00' + bytes(self.payload)


def _fill(template: bytes, stamp_at: int, t: float, doubles: struct.Struct, at: int, values: Sequence[float]) -> bytes:
    """template with stamp t and the values packed by doubles at offset at (a wrong count raises)."""
    buf = bytearray(template)
    _STAMP.pack_into(buf, stamp_at, *split_stamp(t))
    doubles.pack_into(buf, at, *values)
    return bytes(buf)


class WrenchStampedEncoder:
    """geometry_msgs/WrenchStamped: header, force x y z, torque x y z."""

    def __init__(self, frame_id: str) -> None:
        lay = _Layout()
        self._stamp_at = lay.header(frame_id)
        self._wrench_at = lay.doubles(6)
        self._template = lay.template()

    def encode(self, t: float, force: Sequence[float], torque: Sequence[float]) -> bytes:
        return _fill(self._template, self._stamp_at, t, _SIX, self._wrench_at, (*force, *torque))


class JointStateEncoder:
    """sensor_msgs/JointState with fixed names whose values sit in one of position, velocity or
    effort (the other two empty)."""

    FIELDS = ('position', 'velocity', 'effort')

    def __init__(self, frame_id: str, names: Sequence[str], field: str) -> None:
        if field not in self.FIELDS:
            raise ValueError(f'field must be one of {", ".join(self.FIELDS)}, got {field!r}')
        lay = _Layout()
        self._stamp_at = lay.header(frame_id)
        lay.strings(names)
        self._values = struct.Struct(f'<{len(names)}d')
        for f in self.FIELDS:
            at = lay.double_sequence(len(names) if f == field else 0)
            if f == field:
                self._values_at = at
        self._template = lay.template()

    def encode(self, t: float, values: Sequence[float]) -> bytes:
        return _fill(self._template, self._stamp_at, t, self._values, self._values_at, values)


class TrajectoryPointEncoder:
    """trajectory_msgs/MultiDOFJointTrajectory of one joint and one point: a transform
    (translation, rotation x y z w), a velocity and an acceleration twist, time_from_start."""

    def __init__(self, frame_id: str, joint: str) -> None:
        lay = _Layout()
        self._stamp_at = lay.header(frame_id)
        lay.strings([joint])
        lay.u32(1)  # points
        lay.u32(1)  # transforms
        self._transform_at = lay.doubles(7)
        lay.u32(1)  # velocities
        self._velocity_at = lay.doubles(6)
        lay.u32(1)  # accelerations
        self._acceleration_at = lay.doubles(6)
        self._from_start_at = lay.stamp()
        self._template = lay.template()

    def encode(
        self,
        t: float,
        transform: Sequence[float],
        velocity: Sequence[float],
        acceleration: Sequence[float],
        from_start_s: float,
    ) -> bytes:
        """transform (7,): translation, quaternion; velocity and acceleration (6,): linear, angular."""
        buf = bytearray(self._template)
        _STAMP.pack_into(buf, self._stamp_at, *split_stamp(t))
        _SEVEN.pack_into(buf, self._transform_at, *transform)
        _SIX.pack_into(buf, self._velocity_at, *velocity)
        _SIX.pack_into(buf, self._acceleration_at, *acceleration)
        # As rclpy's Duration(seconds=...).to_msg() splits it, to the same nanosecond.
        ns = int(from_start_s * NS_PER_S)
        _STAMP.pack_into(buf, self._from_start_at, ns // NS_PER_S, ns % NS_PER_S)
        return bytes(buf)


def header_cdr(t: float, frame_id: str) -> bytes:
    """std_msgs/Header: stamp, frame_id."""
    lay = _Layout()
    at = lay.header(frame_id)
    buf = bytearray(lay.template())
    _STAMP.pack_into(buf, at, *split_stamp(t))
    return bytes(buf)


def clock_cdr(t: float) -> bytes:
    """rosgraph_msgs/Clock."""
    return LITTLE_ENDIAN_CDR + b'\x00\x00' + _STAMP.pack(*split_stamp(t))


def read_wrench_stamped(raw: bytes) -> tuple[float, str, tuple[float, ...]] | None:
    """(stamp in s, frame_id, (force x y z, torque x y z)) of a serialized WrenchStamped; None if
    the bytes are not one."""
    header = read_header(raw)
    if header is None:
        return None
    at = 4 + ((header[2] + 7) & ~7)
    if at + 48 > len(raw):
        return None
    return header[0], header[1], _SIX.unpack_from(raw, at)


MAX_NAMES = 1024  # more joints than any message of this suite; a larger count is a corrupt message


def read_joint_positions(raw: bytes) -> tuple[float, str, list[str], tuple[float, ...]] | None:
    """(stamp in s, frame_id, names, positions) of a serialized sensor_msgs/JointState (its
    velocities and efforts unread); None if the bytes are not one."""
    header = read_header(raw)
    if header is None:
        return None
    at = header[2]
    counted = _count(raw, at)
    if counted is None:
        return None
    n, at = counted
    names = []
    for _ in range(n):
        name = read_string(raw, at)
        if name is None:
            return None
        names.append(name[0])
        at = name[1]
    counted = _count(raw, at)
    if counted is None:
        return None
    n, at = counted
    if n:
        at = (at + 7) & ~7
    if 4 + at + 8 * n > len(raw):
        return None
    return header[0], header[1], names, struct.unpack_from(f'<{n}d', raw, 4 + at)


def _count(raw: bytes, at: int) -> tuple[int, int] | None:
    """The uint32 sequence length at payload offset `at` and the offset after it; None if it does
    not fit or exceeds MAX_NAMES."""
    at = (at + 3) & ~3
    if 4 + at + 4 > len(raw):
        return None
    (n,) = _U32.unpack_from(raw, 4 + at)
    return (n, at + 4) if n <= MAX_NAMES else None
