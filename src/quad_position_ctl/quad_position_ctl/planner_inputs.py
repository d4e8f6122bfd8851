"""What a planner or an operator tells the position controller (docs/planners.md): a goal
(``goal_pose``, geometry_msgs/PoseStamped), waypoints (``path``, nav_msgs/Path) and the services
``~/takeoff``, ``~/land`` and ``~/hold`` (std_srvs/Trigger), which refuse, with the reason,
what the vehicle cannot do (no odometry, crashed, motors off). Each becomes waypoints of the
core's GoalFollower, flown as a smooth reference within the ``goal.*`` limits. A message in another
frame than the odometry's is dropped, logged and counted (``dropped goal_pose_frame``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from std_srvs.srv import Trigger

from quad_core.state import RefSample
from quad_msgs_util import interfaces
from quad_node_framework.node_support import declare_schema

from .core.failsafe import on_the_ground, service_refusal
from .core.goals import GoalFollower, GoalLimits

GOAL = 'goal'


class PlannerInputs:
    """Mixin of the position node: goals, paths, take-off and landing."""

    def declare_planner_inputs(self) -> None:
        limits = declare_schema(self, GoalLimits, 'goal.', on_change=self.retune_goals)
        self.follower = GoalFollower(limits, 1.0 / self.rate)
        self.last_ref: RefSample | None = None
        self.create_subscription(PoseStamped, interfaces.GOAL_POSE, self.on_goal_pose, interfaces.STATE_QOS)
        self.create_subscription(Path, interfaces.PATH, self.on_path, interfaces.STATE_QOS)
        for name, handler in (('~/takeoff', self.on_takeoff), ('~/land', self.on_land), ('~/hold', self.on_hold)):
            self.create_service(Trigger, name, handler)

    def retune_goals(self, limits: GoalLimits) -> None:
        self.follower.p = limits

    def in_odom_frame(self, msg: Any, what: str) -> bool:
        frame = self.odom_frame
        if msg.header.frame_id == frame:
            return True
        self.drop(f'{what}_frame', f'{what} in frame {msg.header.frame_id!r}, not the odometry frame {frame!r}:')
        return False

    def on_goal_pose(self, msg: PoseStamped) -> None:
        if not self.in_odom_frame(msg, 'goal_pose'):
            return
        goal = interfaces.pose_from_msg(msg.pose)
        if goal is None:
            self.drop('goal_pose')
            return
        self.take('goal_pose')
        self.fly_waypoints([goal], 'goal')

    def on_path(self, msg: Path) -> None:
        if not self.in_odom_frame(msg, 'path'):
            return
        points = interfaces.path_from_msg(msg)
        if points is None:
            self.drop('path')
            return
        self.take('path')
        self.fly_waypoints(points, f'path of {len(points)} waypoints')

    def fly_waypoints(self, points: list, what: str, landing: bool = False) -> None:
        """Fly points from where the reference is now (the vehicle, before any reference)."""
        if self.source != GOAL:
            if self.last_ref is not None:
                self.follower.start(self.last_ref.position, self.last_ref.yaw, self.last_ref.velocity)
            else:
                self.follower.start(self.meas.position[0], float(self.meas.euler[0, 2]))
        self.follower.fly_to(points)
        self.source = GOAL
        self.failsafe.fly(landing)
        self.get_logger().info(f'flying {what} to {np.round(points[-1][0], 3).tolist()}')

    def _here(self) -> tuple[np.ndarray, float] | None:
        if self.meas is None:
            return None
        return self.meas.position[0].copy(), float(self.meas.euler[0, 2])

    def on_takeoff(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        height = self.follower.p.takeoff_height_m
        return self._straight_to(height, 'take-off', f'taking off to {height:g} m', response)

    def on_land(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        return self._straight_to(0.0, 'landing', 'landing; motors idle on the ground', response, landing=True)

    def _straight_to(
        self, z: float, what: str, said: str, response: Trigger.Response, landing: bool = False
    ) -> Trigger.Response:
        """Fly straight up or down to height z from where the vehicle is, heading kept."""
        refused = self.refusal()
        if refused:
            response.success, response.message = False, refused
            return response
        (x, y, _), yaw = self._here()
        self.fly_waypoints([((x, y, z), yaw)], what, landing=landing)
        response.success, response.message = True, said
        return response

    def on_hold(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        refused = self.refusal()
        if refused:
            response.success, response.message = False, refused
            return response
        ref = self.last_ref
        start = self.meas.position[0] if ref is None else ref.position
        speed = np.zeros(3) if ref is None else ref.velocity
        # Where the reference can stop at the acceleration limit from its current speed.
        stop = start + speed * np.linalg.norm(speed) / (2.0 * self.follower.p.max_accel_m_s2)
        yaw = float(self.meas.euler[0, 2]) if ref is None else ref.yaw
        self.fly_waypoints([(stop, yaw)], 'hold')
        response.success, response.message = True, f'holding at {np.round(stop, 3).tolist()}'
        return response

    def refusal(self) -> str | None:
        """Why a service cannot be done now (one line), or None."""
        if not self.active:
            return f'{self.get_name()} is {self.lifecycle_state()}: activate it first'
        return service_refusal(self.vehicle_state, self.meas is not None)

    def check_landed(self) -> None:
        """A landing ends once the reference is down and the vehicle rests: motors idle."""
        # The follower knows whether it arrived only once it flies waypoints: ask during a landing.
        if not self.failsafe.awaiting_touchdown:
            return
        if self.failsafe.check_landed(self.follower.arrived, on_the_ground(self.meas)):
            self.get_logger().info('landed: motors idle')

    def idle_setpoint(self) -> np.ndarray:
        """Level, heading kept, no thrust: what a landed vehicle is sent."""
        return np.array([[0.0, 0.0, float(self.meas.euler[0, 2]), 0.0]])
