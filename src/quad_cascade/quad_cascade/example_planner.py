"""example_planner: a stand-in for a stack's planner (docs/lifecycle.md, the stack example).

    ros2 run quad_cascade example_planner --ros-args -p waypoints:="[1.0, 0.0, 1.5, 1.0, 1.0, 1.5]"

Once the plant says the vehicle flies (``vehicle_state``) and the position controller listens,
it sends ``waypoints`` (x, y, z triplets, m, in ``frame_id``) once as a nav_msgs/Path on
``path``, every heading ``yaw``, and logs it; then it only listens. A position controller
with ``reference:=topic`` flies the path.
"""

from __future__ import annotations

from typing import Any

from nav_msgs.msg import Path
from rclpy.node import Node
from std_msgs.msg import String

from quad_cascade.settings import ExamplePlannerSettings
from quad_msgs_util import interfaces
from quad_node_framework.node_support import declare_settings, run_node

CHECK_PERIOD_S = 0.2  # how often it looks whether it may send


class ExamplePlanner(Node):
    def __init__(self, **node_options: Any) -> None:
        super().__init__('example_planner', **node_options)
        settings = declare_settings(self, ExamplePlannerSettings)
        w = settings.waypoints
        self.waypoints = [tuple(w[i : i + 3]) for i in range(0, len(w), 3)]
        self.yaw, self.frame_id = settings.yaw, settings.frame_id
        self.flying = False
        self.sent = False
        self.path_pub = self.create_publisher(Path, interfaces.PATH, interfaces.STATE_QOS)
        self.create_subscription(String, interfaces.VEHICLE_STATE, self.on_vehicle_state, interfaces.VEHICLE_STATE_QOS)
        self.create_timer(CHECK_PERIOD_S, self.maybe_send)
        self.get_logger().info(f'a path of {len(self.waypoints)} waypoints, sent once the vehicle flies')

    def on_vehicle_state(self, msg: String) -> None:
        self.flying = self.flying or msg.data == interfaces.FLYING

    def maybe_send(self) -> None:
        if self.sent or not self.flying or self.path_pub.get_subscription_count() == 0:
            return
        points = [(p, self.yaw) for p in self.waypoints]
        self.path_pub.publish(interfaces.path_to_msg(points, self.frame_id, self.get_clock().now().nanoseconds * 1e-9))
        self.sent = True
        self.get_logger().info(f'path of {len(points)} waypoints sent, ending at {list(self.waypoints[-1])} m')

    def close(self) -> None:
        """Nothing to flush."""


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(ExamplePlanner, args))


if __name__ == '__main__':
    main()
