"""attitude_controller: the inner loop as a ROS 2 node, periodic or event-triggered.

Samples at ``rate_hz`` from the latest ``odom`` and ``attitude_setpoint``. ``mode:=periodic``
publishes ``control`` at every sample; ``mode:=event`` publishes only when the ``trigger`` fires
or its heartbeat is due. Counts what it sent and why, publishes the counters on
``~/transmissions`` once a second and at exit. A command's header stamp is its
sampling instant (``command_stamp:=odom``: the stamp of the odometry it was computed from,
so the plant measures the end-to-end latency).
"""

from __future__ import annotations

import json

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from quad_core.params import ParameterError
from quad_core.timing import LoopTiming
from quad_core.vehicles import VEHICLES, get_vehicle
from quad_msgs_util import interfaces
from quad_msgs_util.node_support import QuadNode, StartupError, declare, declare_schema, run_node

from .core.base import inner_registry
from .core.inner_loop import InnerLoop
from .core.triggers import TRIGGERS

MODES = ('periodic', 'event')


class AttitudeNode(QuadNode):
    def __init__(self) -> None:
        super().__init__('attitude_controller')
        registry = inner_registry()
        name = declare(self, 'controller', 'rct002', 'inner-loop controller', choices=tuple(sorted(registry)))
        vehicle = declare(
            self, 'vehicle', 'paper002', 'nominal vehicle the controller assumes', choices=tuple(sorted(VEHICLES))
        )
        self.rate = declare(self, 'rate_hz', 100.0, 'sampling rate of the attitude loop (Hz)', 0.1, 10000.0)
        self.mode = declare(
            self,
            'mode',
            'periodic',
            'periodic: send every sample; event: send on trigger (live: switches at the next sample)',
            choices=MODES,
            on_change=self.set_mode,
        )
        event_triggers = tuple(sorted(n for n in TRIGGERS if n != 'periodic'))
        trigger_name = declare(self, 'trigger', 'relative', 'event rule used in mode event', choices=event_triggers)
        self.command_stamp = declare(
            self,
            'command_stamp',
            'sample',
            'header stamp of control: sample = when the loop sampled and '
            'sent it; odom = stamp of the odometry it was computed from (end-to-end latency at the plant)',
            choices=('sample', 'odom'),
        )
        self.stats_path = declare(self, 'stats_path', '', 'write the transmission counters as JSON here on exit')
        self.outer_rate = declare(
            self,
            'sync_outer_rate_hz',
            0.0,
            'with sync: rate of the outer loop whose setpoint an instant waits for (0: none)',
            0.0,
            10000.0,
        )
        cls = registry.get_class(name)
        params = declare_schema(self, cls.Params, f'{name}.', on_change=self.retune_controller)
        trig_cls = TRIGGERS.get_class(trigger_name)
        trig_params = declare_schema(self, trig_cls.Params, f'{trigger_name}.', on_change=self.retune_trigger)
        period = 1.0 / self.rate
        try:
            controller = cls(get_vehicle(vehicle), params, period)
            periodic = TRIGGERS.get_class('periodic')
            self.triggers = {'periodic': periodic(periodic.Params(), period), 'event': trig_cls(trig_params, period)}
            self.loop = InnerLoop(controller, self.triggers[self.mode])
        except (ValueError, ParameterError) as e:
            raise StartupError(str(e)) from None
        self.sync = self.declare_sync(period)
        control_qos = interfaces.output_qos(interfaces.COMMAND_PUB_QOS, self.sync)
        self.control_pub = self.create_publisher(WrenchStamped, interfaces.CONTROL, control_qos)
        self.stats_pub = self.create_publisher(DiagnosticStatus, interfaces.TRANSMISSIONS, interfaces.STATE_QOS)
        self.declare_wait_readers()
        self.subscribe_odometry(self.on_sync_odometry if self.sync else None)
        self.create_subscription(JointState, interfaces.ATTITUDE_SETPOINT, self.on_setpoint, interfaces.COMMAND_QOS)
        self.setpoint = None
        self.setpoint_t = -float('inf')
        self.pending_t: float | None = None
        self.sent = 0
        self.t_start: float | None = None
        self.timing = LoopTiming(period)
        if not self.sync:
            self.create_timer(period, self.on_sample)
        self.create_timer(1.0, self.publish_stats)
        self.get_logger().info(
            f'controller {name} at {self.rate:g} Hz, mode {self.mode}'
            + (f' (trigger {trigger_name})' if self.mode == 'event' else '')
        )

    def set_mode(self, mode: str) -> None:
        """Live mode switch: the next sample is decided by the other trigger (an event trigger
        starts afresh, so its first sample sends); the counters say when (~/transmissions)."""
        if mode == self.mode:
            return
        self.mode = mode
        trigger = self.triggers[mode]
        trigger.reset()
        self.loop.trigger = trigger
        self.get_logger().info(f'mode {mode} from the next sample')
        self.publish_stats()

    def retune_controller(self, params: object) -> None:
        self.loop.controller.retune(params)

    def retune_trigger(self, params: object) -> None:
        self.triggers['event'].retune(params)

    def on_setpoint(self, msg: JointState) -> None:
        sp = interfaces.setpoint_from_msg(msg)
        if sp is None:
            self.drop('setpoint')
            return
        self.setpoint = sp
        self.setpoint_t = interfaces.stamp_to_sec(msg.header.stamp)
        self.try_sync_sample()

    def on_sync_odometry(self) -> None:
        """Synchronous simulated time: odometry stamped at one of this loop's instants is its
        sample; at an instant the outer loop shares, only once that instant's setpoint is here
        (outer before inner, as in the lockstep)."""
        t = self.meas.t
        if not self.is_instant(t, 1.0 / self.rate):
            return
        self.pending_t = t
        self.try_sync_sample()

    def try_sync_sample(self) -> None:
        """Sample the pending instant once its setpoint is here and every observer of control listens."""
        t = self.pending_t
        if t is None or self.setpoint is None:
            return
        if not self.outputs_matched(self.control_pub):
            self.sync_wait_timer.reset()  # look again shortly (a steady-clock timer)
            return
        outer_due = self.outer_rate > 0 and self.is_instant(t, 1.0 / self.outer_rate)
        if not outer_due or self.setpoint_t >= t - 1e-6:
            self.sync_sample()

    def on_sync_wait(self) -> None:
        self.try_sync_sample()

    def sync_sample(self) -> None:
        t, self.pending_t = self.pending_t, None
        if self.new_instant(t):
            self.sample(t)
        self.sync_done(t, self.sent)

    def all_counters(self) -> dict[str, int]:
        """Transmissions, dropped input and the loop's timing, as integers (jitter in us)."""
        timing = self.timing.report()
        p50, p99 = timing['jitter_p50_s'], timing['jitter_p99_s']
        return {
            **self.loop.counters(),
            'samples_missed': timing['missed'],
            'samples_late': timing['late'],
            'jitter_p50_us': -1 if p50 is None else round(1e6 * p50),
            'jitter_p99_us': -1 if p99 is None else round(1e6 * p99),
            'dropped_odom': self.dropped.get('odom', 0),
            'dropped_setpoint': self.dropped.get('setpoint', 0),
        }

    def on_sample(self) -> None:
        if self.meas is None or self.setpoint is None or not self.outputs_matched(self.control_pub):
            return
        now = self.get_clock().now().nanoseconds * 1e-9
        if not self.new_instant(now):
            return
        self.sample(now)

    def sample(self, now: float) -> None:
        """One inner-loop step at clock time now; control out when the trigger sends."""
        if self.t_start is None:
            self.t_start = now
            self.loop.reset(self.meas, self.setpoint)
        reason = self.loop.step(now - self.t_start, self.meas, self.setpoint)
        if reason[0]:
            stamp = self.meas.t if self.command_stamp == 'odom' else now
            self.control_pub.publish(interfaces.wrench_to_msg(self.loop.held, stamp))
            self.sent += 1

    def publish_stats(self) -> None:
        counters = {**self.all_counters(), 'mode': self.mode}
        self.stats_pub.publish(interfaces.transmissions_to_msg(self.get_fully_qualified_name(), counters))

    def close(self) -> None:
        self.publish_stats()
        counters = self.all_counters()
        self.get_logger().info('transmissions ' + json.dumps(counters))
        if self.stats_path:
            with open(self.stats_path, 'w') as fh:
                json.dump({'mode': self.mode, **counters, 'loop': self.timing.report()}, fh)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(AttitudeNode, args))


if __name__ == '__main__':
    main()
