"""What RViz or Foxglove show of a flight, from the position controller (it sees both the
odometry and the reference): ``~/flown_path`` and ``~/reference_path`` (nav_msgs/Path) and
``~/vehicle_marker`` (visualization_msgs/Marker, an arrow along the body x axis), all in the
odometry frame, so a viewer with that frame fixed needs no tf. Poses are kept at
POSE_RATE_HZ for the last HISTORY_S seconds (memory stays flat however long the flight)."""

from __future__ import annotations

import math
from collections import deque

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from rclpy.clock import Clock, ClockType
from visualization_msgs.msg import Marker

from quad_core.state import Measurement, RefSample
from quad_msgs_util import interfaces
from quad_node_framework.node_support import declare

POSE_RATE_HZ = 10.0
HISTORY_S = 120.0


class FlightVisuals:
    """Mixin of the position node: the flown and the reference path, and the vehicle marker."""

    def declare_visuals(self) -> None:
        self.viz_rate = declare(
            self,
            'viz_rate_hz',
            2.0,
            'how often flown_path, reference_path and vehicle_marker are published (Hz; 0: never)',
            0.0,
            100.0,
        )
        n = int(POSE_RATE_HZ * HISTORY_S)
        self.flown: deque[PoseStamped] = deque(maxlen=n)
        self.planned: deque[PoseStamped] = deque(maxlen=n)
        self.next_pose_t = -float('inf')
        if self.viz_rate <= 0:
            return
        qos = interfaces.STATE_QOS
        self.flown_pub = self.create_publisher(Path, '~/flown_path', qos)
        self.planned_pub = self.create_publisher(Path, '~/reference_path', qos)
        self.marker_pub = self.create_publisher(Marker, '~/vehicle_marker', qos)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0 / self.viz_rate, self.publish_visuals, clock=steady)

    def keep_poses(self, now: float, meas: Measurement, ref: RefSample) -> None:
        """Keep the vehicle's and the reference's pose at POSE_RATE_HZ of the node clock."""
        if self.viz_rate <= 0 or now < self.next_pose_t:
            return
        self.next_pose_t = now + 1.0 / POSE_RATE_HZ
        frame = self.odom_frame
        self.flown.append(_pose(frame, meas.t, meas.position[0], meas.quat[0]))
        self.planned.append(_pose(frame, now, ref.position, _yaw_quat(ref.yaw)))

    def publish_visuals(self) -> None:
        if not self.flown or not self.active:
            return
        frame = self.flown[-1].header.frame_id
        for pub, poses in ((self.flown_pub, self.flown), (self.planned_pub, self.planned)):
            path = Path()
            path.header = poses[-1].header
            path.header.frame_id = frame
            path.poses = list(poses)
            self.publish_counted(pub, path)
        last = self.flown[-1]
        marker = Marker(header=last.header, ns=self.get_namespace(), id=0, type=Marker.ARROW, action=Marker.ADD)
        marker.pose = last.pose
        marker.scale.x, marker.scale.y, marker.scale.z = 0.4, 0.08, 0.08
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = 0.1, 0.5, 1.0, 1.0
        self.publish_counted(self.marker_pub, marker)


def _yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    return 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)


def _pose(frame: str, t: float, position, quat) -> PoseStamped:
    ps = PoseStamped()
    ps.header.frame_id = frame
    interfaces.sec_to_stamp(t, ps.header.stamp)
    p, q = ps.pose.position, ps.pose.orientation
    p.x, p.y, p.z = (float(v) for v in position)
    q.x, q.y, q.z, q.w = (float(v) for v in quat)
    return ps
