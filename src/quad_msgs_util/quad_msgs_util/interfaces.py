"""The topics of a vehicle, their QoS, and conversions between messages and core arrays.

Every topic name is relative, so a namespace (``--ros-args -r __ns:=/uav1``) moves the vehicle.
Units SI, frames REP 103 (world ENU, body FLU), quaternions x, y, z, w.

| topic              | type                                  | QoS                        |
|--------------------|---------------------------------------|----------------------------|
| odom               | nav_msgs/Odometry                     | reliable, pub 10 / sub 100 |
| reference          | trajectory_msgs/MultiDOFJointTrajectory | reliable, pub 10 / sub 100 |
| attitude_setpoint  | sensor_msgs/JointState (roll, pitch, yaw, thrust) | reliable, pub 20 / sub 100 |
| control            | geometry_msgs/WrenchStamped           | reliable, pub 20 / sub 100 |
| ~/transmissions    | diagnostic_msgs/DiagnosticStatus      | reliable, depth 10         |
| goal_pose          | geometry_msgs/PoseStamped (a goal)    | reliable, keep last 10     |
| path               | nav_msgs/Path (waypoints)             | reliable, keep last 10     |

A converter that returns None has found the message malformed (wrong names, NaN, a value beyond
MAX_MAGNITUDE, not a unit quaternion); the node drops it and counts it, and never integrates
it. A well-formed input in the wrong frame or stamped too old or ahead of the node's clock is
dropped and counted too (QuadNode.admit, docs/reliability.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Transform, Twist, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Header
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from quad_core.rotations import euler_to_quat, rotate_one
from quad_core.state import Measurement, RefSample
from quad_msgs_util import sample_cdr
from quad_msgs_util.odometry_cdr import OdometryEncoder, OdometryFields, split_stamp

ODOM = 'odom'
# The simulated plant's true state, without sensor noise (what a flight is scored on).
GROUND_TRUTH = 'ground_truth/odom'
REFERENCE = 'reference'
ATTITUDE_SETPOINT = 'attitude_setpoint'
CONTROL = 'control'
TRANSMISSIONS = '~/transmissions'
GOAL_POSE = 'goal_pose'
ROTOR_THRUSTS = 'rotor_thrusts'  # with the attitude node's rotor_output:=true
ROTOR_NAMES = ('rotor_0', 'rotor_1', 'rotor_2', 'rotor_3')
PATH = 'path'
# The plant's state (std_msgs/String, one of VEHICLE_STATES), sent when it changes and latched:
# what the loops and a stack learn whether the vehicle flies from (docs/failsafes.md).
VEHICLE_STATE = 'vehicle_state'
HELD, FLYING, LEVELLING, MOTORS_OFF, LANDED, CRASHED = 'held', 'flying', 'levelling', 'motors_off', 'landed', 'crashed'
VEHICLE_STATES = (HELD, FLYING, LEVELLING, MOTORS_OFF, LANDED, CRASHED)
# Synchronous simulated time only (docs/architecture.md): each loop says it finished an instant.
SYNC_DONE = 'sync/done'
SETPOINT_NAMES = ['roll', 'pitch', 'yaw', 'thrust']
WORLD_FRAME = 'odom'
BODY_FRAME = 'base_link'
# The per-sample messages go out as bytes (sample_cdr: the Python classes cost more than a sample).
_SETPOINT_CDR = sample_cdr.JointStateEncoder(BODY_FRAME, SETPOINT_NAMES, 'position')
_WRENCH_CDR = sample_cdr.WrenchStampedEncoder(BODY_FRAME)
_ROTORS_CDR = sample_cdr.JointStateEncoder(BODY_FRAME, ROTOR_NAMES, 'effort')
_REFERENCE_CDR = sample_cdr.TrajectoryPointEncoder(WORLD_FRAME, BODY_FRAME)


def _reliable(depth: int, durability: DurabilityPolicy = DurabilityPolicy.VOLATILE) -> QoSProfile:
    """Reliable, keep the last `depth` samples: every profile of the suite."""
    return QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=depth, durability=durability
    )


# What an adapter subscribes commands with: reliable, the newest sample (docs/adapter.md).
COMMAND_QOS = _reliable(1)
# The command publishers keep a few more: a reliable writer that keeps one sample replaces it
# before a slow reader (a recorder on a busy machine) acknowledged it, and that reader loses it.
# Keeping more does not help a reader that matched late: it gets nothing sent before its match
# (docs/bags.md, what a bag misses). More would also hold back a lossy link's repairs longer.
COMMAND_PUB_QOS = _reliable(20)
# The cascade's own input queues (control, attitude_setpoint, odom, reference): deep enough that
# a flood from another publisher on the topic (a rogue controller, an input storm at 1 kHz)
# cannot push the cascade's own message out before the node takes it; taking a backlog in
# order ends on the newest sample, so nothing is older than with a queue of one
# (docs/reliability.md, input storms).
INPUT_QOS = _reliable(100)
# Reliable publishers match both reliable and best-effort subscribers of other stacks.
STATE_QOS = _reliable(10)
# A loop's 'done' must reach a plant that starts later: kept for late joiners, never dropped.
SYNC_QOS = _reliable(20, DurabilityPolicy.TRANSIENT_LOCAL)
# The vehicle's state: its last value reaches a subscriber that comes later.
VEHICLE_STATE_QOS = _reliable(1, DurabilityPolicy.TRANSIENT_LOCAL)
# A recorder or monitor that must see every message queues more on its side.
MONITOR_QOS = _reliable(200)
# On synchronous time the flight runs as fast as the loops go and waits for no observer: each
# output keeps this many samples for readers that lag behind (a monitor or a recorder on a busy
# machine), so none of them loses a message to a writer that moved on.
SYNC_HISTORY = 10000


def best_effort(base: QoSProfile) -> QoSProfile:
    """base, best effort: matches reliable publishers, which then do not resend to this reader."""
    return QoSProfile(
        reliability=ReliabilityPolicy.BEST_EFFORT, history=base.history, depth=base.depth, durability=base.durability
    )


def output_qos(base: QoSProfile, sync: bool) -> QoSProfile:
    """The QoS of a vehicle output, and of a loop's input: base, or on synchronous time base with
    SYNC_HISTORY samples (a flood from another publisher cannot push an instant's own message
    out of a reader's queue, docs/reliability.md)."""
    if not sync:
        return base
    return _reliable(max(base.depth, SYNC_HISTORY), base.durability)


def stamp_to_sec(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def sec_to_stamp(t: float, stamp) -> None:
    stamp.sec, stamp.nanosec = split_stamp(t)


# No quantity of a quadrotor in SI units comes near this: a larger value is a corrupt message,
# not a command to clamp (docs/reliability.md, input storms).
MAX_MAGNITUDE = 1e6
# How far ahead of the receiving node's clock an input may be stamped (clock offsets between
# machines, a simulated clock read a little late); beyond it the stamp is wrong.
FUTURE_TOLERANCE_S = 0.5


def _finite(*values: float) -> bool:
    """Finite and plausible: |v| <= MAX_MAGNITUDE."""
    return all(math.isfinite(v) and abs(v) <= MAX_MAGNITUDE for v in values)


def stamp_problem(stamp_s: float, now_s: float, max_age_s: float | None) -> str | None:
    """'stale' when the stamp is older than max_age_s (None or 0: no limit), 'future' when it is
    more than FUTURE_TOLERANCE_S ahead of now_s, else None (docs/reliability.md)."""
    if stamp_s > now_s + FUTURE_TOLERANCE_S:
        return 'future'
    if max_age_s and now_s - stamp_s > max_age_s:
        return 'stale'
    return None


def odom_to_msg(
    m: Measurement, t: float, row: int = 0, world_frame: str = WORLD_FRAME, body_frame: str = BODY_FRAME
) -> Odometry:
    """Odometry convention: pose in the world frame, twist in the body (child) frame."""
    msg = Odometry()
    sec_to_stamp(t, msg.header.stamp)
    msg.header.frame_id = world_frame
    msg.child_frame_id = body_frame
    pose, twist = odom_pose_twist(m, row)
    pos, ori = msg.pose.pose.position, msg.pose.pose.orientation
    pos.x, pos.y, pos.z, ori.x, ori.y, ori.z, ori.w = (float(v) for v in pose)
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    lin.x, lin.y, lin.z, ang.x, ang.y, ang.z = (float(v) for v in twist)
    return msg


def odom_to_cdr(m: Measurement, t: float, encoder: OdometryEncoder, row: int = 0) -> bytes:
    """odom_to_msg, serialized by encoder (its frames): what rclpy publishes as it is."""
    pose, twist = odom_pose_twist(m, row)
    return encoder.encode(t, pose, twist)


def odom_pose_twist(m: Measurement, row: int = 0) -> tuple[list[float], list[float]]:
    """An Odometry's pose (position, quaternion x y z w) and twist (body linear, angular)."""
    x, y, z, w = m.quat[row].tolist()
    v_body = rotate_one((-x, -y, -z, w), m.velocity[row].tolist())  # the conjugate: R transposed
    return m.position[row].tolist() + [x, y, z, w], v_body + m.omega[row].tolist()


def odom_from_msg(msg: Odometry) -> Measurement | None:
    """A one-row Measurement (world velocity) from Odometry, or None if it is malformed."""
    return measurement_of(stamp_to_sec(msg.header.stamp), *pose_twist_of(msg))


def pose_twist_of(msg: Odometry) -> tuple[np.ndarray, np.ndarray]:
    """An Odometry message's pose (7,: position, quaternion x y z w) and twist (6,: body)."""
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return np.array([p.x, p.y, p.z, o.x, o.y, o.z, o.w]), np.array([lin.x, lin.y, lin.z, ang.x, ang.y, ang.z])


def measurement_of(stamp_s: float, pose: np.ndarray, twist: np.ndarray) -> Measurement | None:
    """A one-row Measurement from an Odometry's pose (7,: position, quaternion x y z w) and twist
    (6,: body linear, angular), or None if a value is not finite and plausible or the
    quaternion is not of unit norm (within 1e-3). In Python floats: numpy's per-call cost on
    13 numbers was most of a 1 kHz loop's receive time (docs/results.md)."""
    values = pose.tolist() + twist.tolist()
    if not _finite(*values):
        return None
    px, py, pz, qx, qy, qz, qw, vx, vy, vz, wx, wy, wz = values
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if abs(n - 1.0) > 1e-3:
        return None
    q = (qx / n, qy / n, qz / n, qw / n)
    return Measurement(
        stamp_s,
        np.array([[px, py, pz]]),
        np.array([rotate_one(q, (vx, vy, vz))]),
        np.array([q]),
        np.array([[wx, wy, wz]]),
    )


def setpoint_to_msg(sp: np.ndarray, t: float, row: int = 0) -> JointState:
    """roll, pitch, yaw (rad) and collective thrust (N) as named JointState positions."""
    msg = JointState()
    sec_to_stamp(t, msg.header.stamp)
    msg.header.frame_id = BODY_FRAME
    msg.name = list(SETPOINT_NAMES)
    msg.position = [float(v) for v in sp[row]]
    return msg


def setpoint_to_cdr(sp: np.ndarray, t: float, row: int = 0) -> bytes:
    """setpoint_to_msg, serialized: what rclpy publishes as it is."""
    return _SETPOINT_CDR.encode(t, [float(v) for v in sp[row]])


def setpoint_from_msg(msg: JointState) -> np.ndarray | None:
    """(1, 4) roll, pitch, yaw, thrust, looked up by name (any order); None if malformed."""
    return setpoint_from_values(msg.name, msg.position)


def setpoint_fields(raw: bytes) -> tuple[float, str, list[str], tuple[float, ...]] | None:
    """(stamp in s, frame_id, names, positions) of a serialized JointState: from the bytes
    (sample_cdr), or in another encoding through rclpy's deserializer; None if neither reads it."""
    fields = sample_cdr.read_joint_positions(raw)
    if fields is not None:
        return fields
    msg = deserialized(raw, JointState)
    if msg is None:
        return None
    return stamp_to_sec(msg.header.stamp), msg.header.frame_id, list(msg.name), tuple(msg.position)


def setpoint_from_values(names: Sequence[str], positions: Sequence[float]) -> np.ndarray | None:
    """setpoint_from_msg of a JointState's names and positions."""
    if len(names) != len(positions):
        return None
    by_name = dict(zip(names, positions))
    if any(n not in by_name for n in SETPOINT_NAMES):
        return None
    values = [float(by_name[n]) for n in SETPOINT_NAMES]
    if not _finite(*values) or values[3] < 0:
        return None
    return np.array([values])


def wrench_to_msg(u: np.ndarray, t: float, row: int = 0) -> WrenchStamped:
    """Collective thrust on force.z (N), body torques (N m), frame base_link."""
    msg = WrenchStamped()
    sec_to_stamp(t, msg.header.stamp)
    msg.header.frame_id = BODY_FRAME
    msg.wrench.force.z = float(u[row, 0])
    tq = msg.wrench.torque
    tq.x, tq.y, tq.z = float(u[row, 1]), float(u[row, 2]), float(u[row, 3])
    return msg


def wrench_to_cdr(u: np.ndarray, t: float, row: int = 0) -> bytes:
    """wrench_to_msg, serialized: what rclpy publishes as it is."""
    return _WRENCH_CDR.encode(t, (0.0, 0.0, float(u[row, 0])), (float(u[row, 1]), float(u[row, 2]), float(u[row, 3])))


def wrench_from_msg(msg: WrenchStamped) -> np.ndarray | None:
    f, tq = msg.wrench.force, msg.wrench.torque
    return wrench_from_values((f.x, f.y, f.z, tq.x, tq.y, tq.z))


def wrench_fields(raw: bytes) -> tuple[float, str, tuple[float, ...]] | None:
    """(stamp in s, frame_id, (force x y z, torque x y z)) of a serialized WrenchStamped: from
    the bytes (sample_cdr), or in another encoding through rclpy's deserializer; None if neither
    reads it."""
    fields = sample_cdr.read_wrench_stamped(raw)
    if fields is not None:
        return fields
    msg = deserialized(raw, WrenchStamped)
    if msg is None:
        return None
    f, tq = msg.wrench.force, msg.wrench.torque
    return stamp_to_sec(msg.header.stamp), msg.header.frame_id, (f.x, f.y, f.z, tq.x, tq.y, tq.z)


def deserialized(raw: bytes, cls: type) -> object | None:
    """raw read by rclpy as a cls (the slow, general path), or None."""
    try:
        return deserialize_message(raw, cls)
    except Exception:  # whatever the deserializer raises for bytes that are not a cls
        return None


def wrench_from_values(wrench: tuple[float, ...]) -> np.ndarray | None:
    """(1, 4) thrust, torques of (force x y z, torque x y z); None if not finite or thrust < 0."""
    if not _finite(*wrench) or wrench[2] < 0:
        return None
    return np.array([wrench[2:]])


def _reference_point(ref: RefSample) -> tuple[list[float], list[float], list[float], float]:
    """A reference's transform (position, quaternion), velocity and acceleration twists (world
    ENU, yaw rate and acceleration on angular z) and time from start."""
    q = euler_to_quat(np.array([ref.roll, ref.pitch, ref.yaw]))
    transform = [float(v) for v in (*ref.position, *q)]
    velocity = [*(float(v) for v in ref.velocity), 0.0, 0.0, float(ref.yaw_rate)]
    acceleration = [*(float(v) for v in ref.acceleration), 0.0, 0.0, float(ref.yaw_acceleration)]
    return transform, velocity, acceleration, max(float(ref.t), 0.0)


def reference_to_msg(ref: RefSample, stamp_t: float) -> MultiDOFJointTrajectory:
    """One trajectory point: position and attitude (yaw; roll and pitch when the reference
    prescribes them), velocity, acceleration (world ENU);
    time_from_start carries the reference's own time."""
    transform, velocity, acceleration, from_start = _reference_point(ref)
    msg = MultiDOFJointTrajectory()
    sec_to_stamp(stamp_t, msg.header.stamp)
    msg.header.frame_id = WORLD_FRAME
    msg.joint_names = [BODY_FRAME]
    point = MultiDOFJointTrajectoryPoint()
    tf = Transform()
    tf.translation.x, tf.translation.y, tf.translation.z = transform[:3]
    tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w = transform[3:]
    vel, acc = Twist(), Twist()
    vel.linear.x, vel.linear.y, vel.linear.z, _, _, vel.angular.z = velocity
    acc.linear.x, acc.linear.y, acc.linear.z, _, _, acc.angular.z = acceleration
    point.transforms, point.velocities, point.accelerations = [tf], [vel], [acc]
    point.time_from_start = Duration(seconds=from_start).to_msg()
    msg.points = [point]
    return msg


def reference_to_cdr(ref: RefSample, stamp_t: float) -> bytes:
    """reference_to_msg, serialized: what rclpy publishes as it is."""
    return _REFERENCE_CDR.encode(stamp_t, *_reference_point(ref))


def reference_from_msg(msg: MultiDOFJointTrajectory) -> RefSample | None:
    """The first point as a RefSample (velocity/acceleration zero when absent); None if malformed."""
    if not msg.points or not msg.points[0].transforms:
        return None
    pt = msg.points[0]
    tr = pt.transforms[0]
    pos = np.array([tr.translation.x, tr.translation.y, tr.translation.z])
    r = tr.rotation
    yaw = math.atan2(2 * (r.w * r.z + r.x * r.y), 1 - 2 * (r.y * r.y + r.z * r.z))
    roll = math.atan2(2 * (r.w * r.x + r.y * r.z), 1 - 2 * (r.x * r.x + r.y * r.y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (r.w * r.y - r.z * r.x))))
    vel = np.zeros(3)
    acc = np.zeros(3)
    yaw_rate = yaw_acc = 0.0
    if pt.velocities:
        v = pt.velocities[0]
        vel = np.array([v.linear.x, v.linear.y, v.linear.z])
        yaw_rate = v.angular.z
    if pt.accelerations:
        a = pt.accelerations[0]
        acc = np.array([a.linear.x, a.linear.y, a.linear.z])
        yaw_acc = a.angular.z
    ref = RefSample(stamp_to_sec(msg.header.stamp), pos, vel, acc, yaw, yaw_rate, yaw_acc, roll, pitch)
    return ref if _finite(*pos, *vel, *acc, yaw, yaw_rate, yaw_acc, roll, pitch) else None


def rotor_thrusts_to_msg(f: np.ndarray, t: float) -> JointState:
    """Per-rotor thrusts (N) as JointState efforts named rotor_0..rotor_3, in the order of the
    vehicle's allocation (docs/adapter.md)."""
    msg = JointState()
    sec_to_stamp(t, msg.header.stamp)
    msg.header.frame_id = BODY_FRAME
    msg.name = list(ROTOR_NAMES)
    msg.effort = [float(v) for v in f]
    return msg


def rotor_thrusts_to_cdr(f: np.ndarray, t: float) -> bytes:
    """rotor_thrusts_to_msg, serialized: what rclpy publishes as it is."""
    return _ROTORS_CDR.encode(t, [float(v) for v in f])


def pose_from_msg(pose) -> tuple[np.ndarray, float] | None:
    """(position, yaw) of a geometry_msgs/Pose; None if not finite or not a unit quaternion."""
    p, o = pose.position, pose.orientation
    if not _finite(p.x, p.y, p.z, o.x, o.y, o.z, o.w) or abs(math.sqrt(o.x**2 + o.y**2 + o.z**2 + o.w**2) - 1) > 1e-3:
        return None
    yaw = math.atan2(2 * (o.w * o.z + o.x * o.y), 1 - 2 * (o.y * o.y + o.z * o.z))
    return np.array([p.x, p.y, p.z]), yaw


def path_from_msg(msg) -> list[tuple[np.ndarray, float]] | None:
    """The waypoints of a nav_msgs/Path; None if empty or any pose is malformed."""
    points = [pose_from_msg(ps.pose) for ps in msg.poses]
    return points if points and all(p is not None for p in points) else None


def path_to_msg(points: list[tuple[Sequence[float], float]], frame_id: str, t: float = 0.0) -> Path:
    """nav_msgs/Path through (position (m), yaw (rad)) waypoints in frame_id, stamped t: what
    path_from_msg reads back."""
    msg = Path()
    msg.header.frame_id = frame_id
    sec_to_stamp(t, msg.header.stamp)
    for position, yaw in points:
        ps = PoseStamped()
        ps.header = msg.header
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = (float(v) for v in position)
        ps.pose.orientation.z, ps.pose.orientation.w = math.sin(0.5 * yaw), math.cos(0.5 * yaw)
        msg.poses.append(ps)
    return msg


def sync_done_to_msg(t: float, loop: str, published: int):
    """Loop `loop` finished instant t having published `published` messages in all."""
    msg = Header()
    sec_to_stamp(t, msg.stamp)
    msg.frame_id = f'{loop} {published}'
    return msg


def sync_done_to_cdr(t: float, loop: str, published: int) -> bytes:
    """sync_done_to_msg, serialized: what rclpy publishes as it is."""
    return sample_cdr.header_cdr(t, f'{loop} {published}')


def clock_to_cdr(t: float) -> bytes:
    """rosgraph_msgs/Clock at t, serialized."""
    return sample_cdr.clock_cdr(t)


def sync_done_from_msg(msg) -> tuple[float, str, int] | None:
    """(instant, loop, messages published) of a sync/done message, or None if malformed."""
    return _sync_done(stamp_to_sec(msg.stamp), msg.frame_id)


def sync_done_from_cdr(raw: bytes) -> tuple[float, str, int] | None:
    """sync_done_from_msg of the serialized message (another encoding through rclpy's
    deserializer)."""
    header = sample_cdr.read_header(raw)
    if header is not None:
        return _sync_done(header[0], header[1])
    msg = deserialized(raw, Header)
    return None if msg is None else sync_done_from_msg(msg)


def _sync_done(t: float, frame_id: str) -> tuple[float, str, int] | None:
    parts = frame_id.split()
    if len(parts) != 2 or not parts[1].isdigit():
        return None
    return t, parts[0], int(parts[1])


def transmissions_to_msg(node_name: str, counters: dict) -> DiagnosticStatus:
    msg = DiagnosticStatus()
    msg.level = DiagnosticStatus.OK
    msg.name = node_name
    msg.message = 'control transmissions'
    msg.values = [KeyValue(key=k, value=str(v)) for k, v in counters.items()]
    return msg


def odometry_fields_of(raw: bytes) -> OdometryFields | None:
    """OdometryFields of serialized Odometry in any encoding rclpy reads (the slow, general
    path beside odometry_cdr's fast one); None if it cannot be read."""
    msg = deserialized(raw, Odometry)
    if msg is None:
        return None
    return OdometryFields(stamp_to_sec(msg.header.stamp), msg.header.frame_id, msg.child_frame_id, *pose_twist_of(msg))
