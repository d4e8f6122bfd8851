"""position_controller: the outer loop as a ROS 2 node.

Subscribes ``odom``; tracks a built-in reference chosen by the ``reference`` parameter (and then
publishes what it tracks on ``reference``), or with ``reference:=topic`` the latest message on
``reference`` from a planner; publishes one ``attitude_setpoint`` (JointState roll, pitch, yaw,
thrust) per period. A built-in reference holds its t = 0 sample until the vehicle is flying --
the plant says so on ``vehicle_state`` once it integrates the first command -- so the nodes may
come up in any order and at any speed.

Failsafes (docs/failsafes.md): odometry older than ``odom_timeout_s`` -> no setpoints (so the
attitude loop's own failsafe engages) until it is back, then the controller is re-initialised;
a planner's reference older than ``reference_timeout_s`` -> hold its last position.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import MultiDOFJointTrajectory

from quad_core.params import ParameterError
from quad_core.state import RefSample
from quad_core.timing import LoopTiming
from quad_core.vehicles import get_vehicle
from quad_msgs_util import interfaces
from quad_node_framework.node_support import QuadNode, StartupError, declare_schema, declare_settings, run_node
from quad_node_framework.sampling import SampledLoop

from .core.base import outer_registry
from .core.failsafe import ODOM_LOST, REFERENCE_HELD, PositionFailsafe, on_the_ground
from .core.references import REFERENCES
from .core.settings import FOLLOW_TOPIC, PositionSettings
from .planner_inputs import GOAL, PlannerInputs
from .visualization import FlightVisuals


class PositionNode(PlannerInputs, FlightVisuals, SampledLoop, QuadNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__('position_controller', **node_options)
        self.start_managed()

    def configure(self) -> None:
        """Parameters, publishers, subscriptions and timers (at construction, or on a managed
        node's configure transition)."""
        name, ref_name = self._declare_settings()
        self._build_controller(name)
        self._create_entities(ref_name)
        self._reset_loop_state()
        self.get_logger().info(f'controller {name} at {self.rate:g} Hz, reference {ref_name}')

    def _declare_settings(self) -> tuple[str, str]:
        """The loop's settings (core/settings.py), three of them live: (controller name, reference name)."""
        s = declare_settings(
            self,
            PositionSettings,
            choices={
                'controller': tuple(sorted(outer_registry())),
                'reference': tuple(sorted(REFERENCES)) + (FOLLOW_TOPIC,),
            },
            live={
                'odom_timeout_s': lambda v: setattr(self, 'odom_timeout', v),
                'reference_timeout_s': lambda v: setattr(self, 'reference_timeout', v),
                'reference_offset': self.set_reference_offset,
            },
        )
        self.vehicle, self.rate, self.stats_path = get_vehicle(s.vehicle), s.rate_hz, s.stats_path
        self.odom_timeout, self.reference_timeout = s.odom_timeout_s, s.reference_timeout_s
        self.reference_offset = np.array(s.reference_offset)
        return s.controller, s.reference

    def _build_controller(self, name: str) -> None:
        """The controller from its schema's parameters, and the failsafe state machine."""
        self.failsafe = PositionFailsafe()
        cls = outer_registry().get_class(name)
        params = declare_schema(self, cls.Params, f'{name}.', on_change=self.retune_controller)
        try:
            self.controller = cls(self.vehicle, params, 1.0 / self.rate)
        except (ValueError, ParameterError) as e:
            raise StartupError(str(e)) from None

    def _create_entities(self, ref_name: str) -> None:
        """The reference (published, or followed), attitude_setpoint, the inputs, the planner's
        inputs and services, the visuals and the sampling timer."""
        self.start_sampling(1.0 / self.rate)
        self.builtin = None
        self.ref_pub = None
        if ref_name != FOLLOW_TOPIC:
            ref_cls = REFERENCES.get_class(ref_name)
            self.builtin = ref_cls(
                declare_schema(self, ref_cls.Params, f'{ref_name}.', on_change=self.retune_reference)
            )
            ref_qos = interfaces.output_qos(interfaces.STATE_QOS, self.sync)
            self.ref_pub = self.create_publisher(MultiDOFJointTrajectory, interfaces.REFERENCE, ref_qos)
        else:
            self.create_subscription(
                MultiDOFJointTrajectory, interfaces.REFERENCE, self.on_reference, interfaces.INPUT_QOS
            )
        setpoint_qos = interfaces.output_qos(interfaces.COMMAND_PUB_QOS, self.sync)
        self.setpoint_pub = self.create_publisher(JointState, interfaces.ATTITUDE_SETPOINT, setpoint_qos)
        self.declare_wait_readers()
        self.subscribe_odometry(self.on_instant_odometry if self.sync else None, self.sync)
        self.create_subscription(String, interfaces.VEHICLE_STATE, self.on_vehicle_state, interfaces.VEHICLE_STATE_QOS)
        self.declare_planner_inputs()
        self.declare_visuals()

    def _reset_loop_state(self) -> None:
        """No vehicle state, reference or sample yet."""
        self.vehicle_state: str | None = None  # the plant's, from vehicle_state
        self.topic_ref: RefSample | None = None
        self.reference_rx = -float('inf')
        self.t_start: float | None = None
        self.clock_fields += ['reference_rx', 't_start']
        self.published = 0
        self.source = FOLLOW_TOPIC if self.builtin is None else 'builtin'
        self.timing = LoopTiming(1.0 / self.rate)

    def retune_controller(self, params: object) -> None:
        self.controller.retune(params)

    def retune_reference(self, params: object) -> None:
        self.builtin.retune(params)

    def set_reference_offset(self, offset: tuple) -> None:
        self.reference_offset = np.array(offset)

    def on_vehicle_state(self, msg: String) -> None:
        """The plant's state: a built-in reference starts when the vehicle first flies (off
        sync; on sync it starts at the first instant), and the services refuse what it cannot do."""
        if msg.data not in interfaces.VEHICLE_STATES:
            self.drop(
                'vehicle_state', f'vehicle_state {msg.data[:40]!r} is none of {", ".join(interfaces.VEHICLE_STATES)}:'
            )
            return
        self.take('vehicle_state')
        self.vehicle_state = msg.data
        if self.builtin is not None and not self.sync and self.t_start is None and msg.data != interfaces.HELD:
            self.t_start = self.get_clock().now().nanoseconds * 1e-9
            self.get_logger().info('vehicle flying: reference clock started')

    def on_clock_jump(self, delta_s: float) -> None:
        self.failsafe.needs_reset = True  # the next sample re-initialises the controller

    def odom_max_age_s(self) -> float | None:
        return self.odom_timeout

    def on_reference(self, msg: MultiDOFJointTrajectory) -> None:
        # A trajectory's stamp may be its start (time_from_start counts from it): no age limit here,
        # its arrival is what reference_timeout_s watches.
        if not self.admit('reference', msg.header, self.odom_frame, None):
            return
        r = interfaces.reference_from_msg(msg)
        if r is None:
            self.drop('reference')
            return
        self.take('reference')
        self.topic_ref = r
        self.reference_rx = self.clock_s()
        if self.source == GOAL:
            self.source = FOLLOW_TOPIC
            self.failsafe.follow_topic()
            self.get_logger().info('following the reference topic again')

    def current_reference(self, t: float) -> RefSample:
        if self.source == GOAL:
            return self.follower.step(t)
        if self.builtin is not None:
            ref = self.builtin.sample(t)
            if self.reference_offset.any():
                ref.position = ref.position + self.reference_offset
            return ref
        if self.topic_ref is not None:
            change = self.failsafe.watch_reference(self.clock_s() - self.reference_rx, self.reference_timeout)
            # One severity per call site: rclpy refuses a logging call that changes it.
            if change == REFERENCE_HELD:
                self.get_logger().warning('reference lost: holding its last position')
            elif change is not None:
                self.get_logger().info('reference back')
            if self.failsafe.reference_held:
                z = np.zeros(3)
                return RefSample(t, self.topic_ref.position.copy(), z, z.copy(), self.topic_ref.yaw)
            return self.topic_ref
        # No planner yet: hold where the vehicle is.
        z = np.zeros(3)
        return RefSample(t, self.meas.position[0].copy(), z, z.copy(), float(self.meas.euler[0, 2]))

    def outputs(self) -> list:
        # The setpoint's readers (the attitude loop and the observers) are the ones to wait for:
        # an observer subscribes to the reference from the same participant at the same time.
        return [self.setpoint_pub]

    def output_count(self) -> int:
        return self.published

    def on_activated(self) -> None:
        self.failsafe.needs_reset = True  # the controller starts afresh from here

    def watchdogs_pass(self, now: float) -> bool:
        return not self.odometry_lost(now)

    def odometry_lost(self, now: float) -> bool:
        """Failsafe: stale odometry stops the setpoints; fresh again, the controller restarts."""
        change = self.failsafe.watch_odometry(now - self.odom_rx, self.odom_timeout)
        if change == ODOM_LOST:
            self.get_logger().warning(f'odometry lost ({now - self.odom_rx:.2f} s old): no setpoints')
        elif change is not None:
            self.get_logger().info('odometry back: controller re-initialised')
        return self.failsafe.odom_lost

    def health(self) -> tuple[int, str]:
        if self.failsafe.odom_lost:
            return DiagnosticStatus.ERROR, 'odometry lost: no setpoints'
        if self.failsafe.reference_held:
            return DiagnosticStatus.WARN, 'reference lost: holding its last position'
        return super().health()

    def sample(self, now: float) -> None:
        """One outer-loop sample at clock time now: setpoint (and a built-in reference) out."""
        if self.t_start is None and (self.builtin is None or self.sync):
            # A planner's flight starts at its first sample; a built-in reference's when the
            # vehicle first flies (on_vehicle_state), or on sync at the first instant.
            self.t_start = now
        ref = self.current_reference(0.0 if self.t_start is None else now - self.t_start)
        self.last_ref = ref
        self.keep_poses(now, self.meas, ref)
        first_without_planner = self.published == 0 and self.source == FOLLOW_TOPIC
        if first_without_planner and self.failsafe.idle_before_planner(on_the_ground(self.meas)):
            self.get_logger().info('on the ground: motors idle until ~/takeoff or a goal')
        self.check_landed()
        if self.failsafe.landed:
            sp = self.idle_setpoint()
        else:
            if self.failsafe.controller_reset():
                self.controller.reset(self.meas, ref)
            sp = self.controller.update(self.meas, ref)
        self.publish_counted(self.setpoint_pub, interfaces.setpoint_to_cdr(sp, self.meas.t))
        self.published += 1
        if self.ref_pub is not None:
            self.publish_counted(self.ref_pub, interfaces.reference_to_cdr(ref, now))

    def diagnostic_values(self) -> dict:
        source = self.source if self.source != 'builtin' else self.builtin.name
        return {
            'reference': source,
            'landed': self.failsafe.landed,
            'setpoints published': self.published,
            'odom lost (times)': self.failsafe.counts[ODOM_LOST],
            'reference held (times)': self.failsafe.counts[REFERENCE_HELD],
            **super().diagnostic_values(),
        }

    def close(self) -> None:
        report = {
            'published': self.published,
            'dropped': dict(self.dropped),
            'failsafe': dict(self.failsafe.counts),
            'reference_started_at_s': self.t_start,
            'loop': self.timing.report(),
        }
        self.get_logger().info('position loop ' + json.dumps(report))
        if self.stats_path:
            with open(self.stats_path, 'w') as fh:
                json.dump(report, fh)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(PositionNode, args))


if __name__ == '__main__':
    main()
