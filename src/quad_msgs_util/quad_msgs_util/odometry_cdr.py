"""nav_msgs/Odometry read from and written to its serialized form (CDR) with numpy, without
building the Python message: at 1 kHz the message class costs more than the control law
(docs/results.md, where a sample's time goes). ROS-free (docs/architecture.md, odometry on
the wire).

A serialized Odometry is a 4-byte encapsulation header, then header.stamp (int32 sec, uint32
nanosec), header.frame_id and child_frame_id (each a uint32 length counting the closing NUL,
the bytes, the NUL, aligned to 4), and from the next multiple of 8 the 85 float64 of the pose
(position 3, orientation 4, covariance 36) and the twist (linear 3, angular 3, covariance 36)."""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

LITTLE_ENDIAN_CDR = b'\x00\x01'  # the encapsulation Fast DDS writes on x86 (others: the slow path)
N_DOUBLES = 85
# Where the 13 values of a measurement sit among the 85 doubles.
POSE = slice(0, 7)  # position x y z, orientation x y z w
TWIST = slice(43, 49)  # linear x y z, angular x y z (body frame)
_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
_POSE = struct.Struct('<7d')
_TWIST = struct.Struct('<6d')


@dataclass(frozen=True)
class OdometryFields:
    """What a node uses of one Odometry: stamp (s), frames, and pose/twist as read."""

    stamp_s: float
    frame_id: str
    child_frame_id: str
    pose: np.ndarray  # (7,) position, orientation quaternion (x y z w)
    twist: np.ndarray  # (6,) linear, angular velocity in the child frame


def split_stamp(t: float) -> tuple[int, int]:
    """(sec, nanosec) of a time in seconds, as builtin_interfaces/Time holds it."""
    sec = math.floor(t)
    return int(sec), min(int(round((t - sec) * 1e9)), 999_999_999)


def read_string(raw: bytes, at: int) -> tuple[str, int] | None:
    """The CDR string at offset `at` of the payload (after the encapsulation header), and the
    offset just after it; None if it runs past the buffer or lacks its NUL."""
    at = (at + 3) & ~3
    if at + 4 > len(raw) - 4:
        return None
    (n,) = _U32.unpack_from(raw, 4 + at)
    start, end = 4 + at + 4, 4 + at + 4 + n
    if n == 0 or end > len(raw) or raw[end - 1] != 0:
        return None
    try:
        return raw[start : end - 1].decode('utf-8'), at + 4 + n
    except UnicodeDecodeError:
        return None


def parse_odometry(raw: bytes) -> OdometryFields | None:
    """The fields of a serialized little-endian Odometry, or None if the bytes are not one
    (too short, a string that does not fit, big-endian: the caller then drops the message)."""
    header = read_header(raw)
    if header is None:
        return None
    stamp_s, frame_id, after = header
    child = read_string(raw, after)
    if child is None:
        return None
    at = (child[1] + 7) & ~7
    if 4 + at + 8 * N_DOUBLES > len(raw):
        return None
    doubles = np.frombuffer(raw, '<f8', count=N_DOUBLES, offset=4 + at)
    return OdometryFields(stamp_s, frame_id, child[0], doubles[POSE].copy(), doubles[TWIST].copy())


def read_header(raw: bytes) -> tuple[float, str, int] | None:
    """(stamp in s, frame_id, payload offset after it) of a serialized message that begins with a
    std_msgs/Header, or None if the bytes are not one (too short, a string that does not fit,
    big-endian: the caller drops the message)."""
    if len(raw) < 4 + 8 or raw[:2] != LITTLE_ENDIAN_CDR:
        return None
    sec, nanosec = _STAMP.unpack_from(raw, 4)
    frame = read_string(raw, 8)
    if frame is None:
        return None
    return sec + nanosec * 1e-9, frame[0], frame[1]


class OdometryEncoder:
    """Serialized Odometry for fixed frames, zero covariances: a template whose stamp and 13
    values are overwritten, the same bytes rclpy's serializer writes for the same message."""

    def __init__(self, frame_id: str, child_frame_id: str) -> None:
        head = bytearray(LITTLE_ENDIAN_CDR + b'\x00\x00' + bytes(8))
        for name in (frame_id, child_frame_id):
            data = name.encode('utf-8') + b'\x00'
            head += bytes(-(len(head) - 4) % 4) + _U32.pack(len(data)) + data
        head += bytes(-(len(head) - 4) % 8)
        self._doubles_at = len(head)
        self._template = bytes(head) + bytes(8 * N_DOUBLES)

    def encode(self, stamp_s: float, pose: Sequence[float], twist: Sequence[float]) -> bytes:
        """pose (7,): position, quaternion x y z w; twist (6,): linear, angular (child frame)."""
        buf = bytearray(self._template)
        _STAMP.pack_into(buf, 4, *split_stamp(stamp_s))
        _POSE.pack_into(buf, self._doubles_at + 8 * POSE.start, *pose)
        _TWIST.pack_into(buf, self._doubles_at + 8 * TWIST.start, *twist)
        return bytes(buf)
