"""attitude_controller: the inner loop as a ROS 2 node, periodic or event-triggered.

Samples at ``rate_hz`` from the latest ``odom`` and ``attitude_setpoint``. ``mode:=periodic``
publishes ``control`` at every sample; ``mode:=event`` publishes only when the ``trigger`` fires
or its heartbeat is due. Counts what it sent and why, publishes the counters on
``~/transmissions`` once a second and at exit. A command's header stamp is its
sampling instant (``command_stamp:=odom``: the stamp of the odometry it was computed from,
so the plant measures the end-to-end latency).

When its inputs stop, the loop flies its failsafe (docs/failsafes.md): no setpoint for
``failsafe.setpoint_timeout_s`` -> level, hold yaw, descend, idle on the ground; no odometry for
``failsafe.odom_timeout_s`` -> level thrust without torque, then idle. Fresh setpoints for
``failsafe.recovery_s`` give control back to the controller, re-initialised.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from quad_core.mixer import Mixer
from quad_core.params import ParameterError
from quad_core.timing import LoopTiming
from quad_core.vehicles import Vehicle, get_vehicle
from quad_core.watchdog import heartbeat_problem
from quad_msgs_util import interfaces
from quad_node_framework.node_support import QuadNode, StartupError, declare_schema, declare_settings, run_node
from quad_node_framework.sampling import SampledLoop

from .core.base import inner_registry
from .core.envelope import EnvelopeParams
from .core.failsafe import DESCEND, NOMINAL, ODOM_LOST, Failsafe, FailsafeParams
from .core.inner_loop import InnerLoop
from .core.settings import AttitudeSettings
from .core.triggers import TRIGGERS

FIXED_COMMAND_PERIOD_S = 0.1  # landed or without odometry: the fixed command at 10 Hz


class AttitudeNode(SampledLoop, QuadNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__('attitude_controller', **node_options)
        self.start_managed()

    def configure(self) -> None:
        """Parameters, publishers, subscriptions and timers (at construction, or on a managed
        node's configure transition)."""
        name, vehicle, trigger_name = self._declare_settings()
        self._build_loop(name, vehicle, trigger_name)
        self._create_entities(vehicle)
        self._reset_loop_state()
        self.get_logger().info(
            f'controller {name} at {self.rate:g} Hz, mode {self.mode}'
            + (f' (trigger {trigger_name})' if self.mode == 'event' else '')
        )

    def _declare_settings(self) -> tuple[str, Vehicle, str]:
        """The loop's settings (core/settings.py), the live mode and plant timeout under the
        heartbeat rule: (controller name, nominal vehicle, event trigger name)."""
        self.mode: str | None = None  # the heartbeat rule reads mode, trigger and timeout: none yet
        self.event_params = None
        self.plant_timeout = None
        s = declare_settings(
            self,
            AttitudeSettings,
            choices={
                'controller': tuple(sorted(inner_registry())),
                'trigger': tuple(sorted(n for n in TRIGGERS if n != 'periodic')),
            },
            live={'plant_command_timeout_s': lambda v: setattr(self, 'plant_timeout', v), 'mode': self.set_mode},
            checks={
                'plant_command_timeout_s': lambda timeout: self.check_heartbeat(timeout=timeout),
                'mode': lambda mode: self.check_heartbeat(mode=mode),
            },
        )
        self.rate, self.mode, self.plant_timeout = s.rate_hz, s.mode, s.plant_command_timeout_s
        self.command_stamp, self.stats_path = s.command_stamp, s.stats_path
        self.rotor_output, self.outer_rate = s.rotor_output, s.sync_outer_rate_hz
        return s.controller, get_vehicle(s.vehicle), s.trigger

    def _build_loop(self, name: str, vehicle: Vehicle, trigger_name: str) -> None:
        """Controller, both triggers, envelope and failsafe, each from its schema's parameters."""
        cls = inner_registry().get_class(name)
        trig_cls = TRIGGERS.get_class(trigger_name)
        params = declare_schema(self, cls.Params, f'{name}.', on_change=self.retune_controller)
        trig_params = declare_schema(
            self,
            trig_cls.Params,
            f'{trigger_name}.',
            on_change=self.retune_trigger,
            check=lambda p: self.check_heartbeat(trigger=p),
        )
        self.event_params = trig_params
        period = 1.0 / self.rate
        envelope = declare_schema(self, EnvelopeParams, 'envelope.', on_change=self.retune_envelope)
        try:
            controller = cls(vehicle, params, period)
            periodic = TRIGGERS.get_class('periodic')
            self.triggers = {'periodic': periodic(periodic.Params(), period), 'event': trig_cls(trig_params, period)}
            self.loop = InnerLoop(controller, self.triggers[self.mode], envelope)
        except (ValueError, ParameterError) as e:
            raise StartupError(str(e)) from None
        self.failsafe = Failsafe(
            declare_schema(self, FailsafeParams, 'failsafe.', on_change=self.retune_failsafe), vehicle
        )

    def _create_entities(self, vehicle: Vehicle) -> None:
        """control (and rotor_thrusts), ~/transmissions, the two inputs, and the timers."""
        period = 1.0 / self.rate
        self.start_sampling(period)
        control_qos = interfaces.output_qos(interfaces.COMMAND_PUB_QOS, self.sync)
        self.control_pub = self.create_publisher(WrenchStamped, interfaces.CONTROL, control_qos)
        self.mixer = Mixer([vehicle]) if self.rotor_output else None
        if self.mixer is not None:
            self.rotor_pub = self.create_publisher(JointState, interfaces.ROTOR_THRUSTS, control_qos)
        self.stats_pub = self.create_publisher(DiagnosticStatus, interfaces.TRANSMISSIONS, interfaces.STATE_QOS)
        self.declare_wait_readers()
        self.subscribe_odometry(self.on_instant_odometry if self.sync else None, self.sync)
        setpoint_qos = interfaces.output_qos(interfaces.INPUT_QOS, self.sync)
        # Read from its bytes (sample_cdr): a setpoint arrives at every outer sample.
        self.create_subscription(JointState, interfaces.ATTITUDE_SETPOINT, self.on_setpoint, setpoint_qos, raw=True)
        self.single_publisher_topics = [interfaces.ATTITUDE_SETPOINT]
        self.create_timer(1.0, self.publish_stats)

    def _reset_loop_state(self) -> None:
        """No setpoint, no sample and nothing sent yet."""
        self.failsafe_sent = 0
        self.fixed_last_t = -float('inf')
        self.setpoint = None
        self.setpoint_t = -float('inf')
        self.setpoint_rx = -float('inf')  # node clock at the last valid setpoint
        self.clock_fields += ['setpoint_rx', 't_start', 'fixed_last_t']
        self.restart_pending = False
        self.sent = 0
        self.t_start: float | None = None
        self.timing = LoopTiming(1.0 / self.rate)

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

    def on_clock_jump(self, delta_s: float) -> None:
        self.failsafe.shift_clock(delta_s)
        self.restart_pending = True

    def retune_envelope(self, params: EnvelopeParams) -> None:
        self.loop.envelope.p = params

    def retune_failsafe(self, params: FailsafeParams) -> None:
        self.failsafe.p = params

    def retune_trigger(self, params: object) -> None:
        self.event_params = params
        self.triggers['event'].retune(params)

    def check_heartbeat(self, mode: str | None = None, trigger: Any = None, timeout: float | None = None) -> None:
        """ParameterError (one line) when, with these values in place of the current ones, the
        event trigger's heartbeat would not be shorter than the plant's command timeout: the
        rule the launch checks hold at start, held live too (docs/failsafes.md)."""
        mode = self.mode if mode is None else mode
        trigger = self.event_params if trigger is None else trigger
        timeout = self.plant_timeout if timeout is None else timeout
        if mode != 'event' or trigger is None:
            return
        problem = heartbeat_problem(trigger.max_silence_s, timeout)
        if problem:
            raise ParameterError(problem)

    def odom_max_age_s(self) -> float | None:
        return self.failsafe.p.odom_timeout_s

    def on_setpoint(self, raw: bytes) -> None:
        fields = interfaces.setpoint_fields(raw)
        if fields is None:
            self.drop('setpoint')
            return
        stamp, frame_id, names, positions = fields
        if not self.admit_stamped(
            'setpoint', frame_id, stamp, interfaces.BODY_FRAME, self.failsafe.p.setpoint_timeout_s
        ):
            return
        sp = interfaces.setpoint_from_values(names, positions)
        if sp is None:
            self.drop('setpoint')
            return
        self.take('setpoint')
        self.setpoint = sp
        self.setpoint_t = stamp
        self.setpoint_rx = self.clock_s()
        self.try_instant()

    done_by_output = True  # the plant takes a command stamped t as this loop's done at t

    def inputs_ready(self) -> bool:
        return self.meas is not None and self.setpoint is not None

    def instant_complete(self, t: float) -> bool:
        """At an instant the outer loop shares, only once that instant's setpoint is here (outer
        before inner, as in the lockstep)."""
        outer_due = self.outer_rate > 0 and self.is_instant(t, 1.0 / self.outer_rate)
        return not outer_due or self.setpoint_t >= t - 1e-6

    def outputs(self) -> list:
        return [self.control_pub]

    def output_count(self) -> int:
        return self.sent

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
            **{f'dropped_{k}': n for k, n in self.dropped.items()},
            'second_publisher_episodes': sum(self.publisher_conflicts.values()),
            'control_publish_refused': self.publish_failed.get(self.control_pub.topic_name, 0),
            'failsafe_sent': self.failsafe_sent,
            **{f'failsafe_{s}': n for s, n in self.failsafe.transitions.items()},
        }

    def on_activated(self) -> None:
        self.restart_pending = self.t_start is not None  # the controller starts afresh from here

    def sample(self, now: float) -> None:
        """One inner-loop step at clock time now; control out when the trigger sends. Off sync,
        the failsafe first looks at how old the inputs are (on sync the plant waits for every
        input, so none can go stale)."""
        if self.t_start is None:
            self.t_start = now
            self.loop.reset(self.meas, self.setpoint)
        elif self.restart_pending:
            self.loop.restart(self.meas, self.setpoint)
        self.restart_pending = False
        if not self.sync:
            change = self.failsafe.update(now, self.setpoint_rx, self.odom_rx, self.meas)
            if change is not None:
                self.on_failsafe(change, now)
        state = self.failsafe.state
        if state in (NOMINAL, DESCEND):
            sp = self.setpoint if state == NOMINAL else self.failsafe.descent_setpoint(self.meas)
            if self.loop.step(now - self.t_start, self.meas, sp)[0]:
                self.publish_command(self.loop.held, now)
        elif now - self.fixed_last_t >= FIXED_COMMAND_PERIOD_S - 1e-9:
            # Landed or without odometry: a fixed command, repeated so the motor watchdog knows.
            self.fixed_last_t = now
            self.failsafe_sent += 1
            self.publish_command(self.failsafe.fixed_command(now), now)

    def publish_command(self, u: np.ndarray, now: float) -> None:
        stamp = self.meas.t if self.command_stamp == 'odom' else now
        if self.publish_counted(self.control_pub, interfaces.wrench_to_cdr(u, stamp)):
            self.sent += 1  # what sync/done reports: a refused command never arrives
        if self.mixer is not None:
            self.publish_counted(self.rotor_pub, interfaces.rotor_thrusts_to_cdr(self.mixer.rotor_thrusts(u)[0], stamp))

    def on_failsafe(self, state: str, now: float) -> None:
        """One log line per transition; back to nominal re-initialises controller and trigger."""
        ages = f'setpoint {now - self.setpoint_rx:.2f} s old, odom {now - self.odom_rx:.2f} s old'
        if state == NOMINAL:
            self.loop.restart(self.meas, self.setpoint)
            self.get_logger().info(f'failsafe: inputs back ({ages}): nominal, controller re-initialised')
        else:
            self.get_logger().warning(f'failsafe: {state} ({ages})')
        self.publish_stats()

    def health(self) -> tuple[int, str]:
        state = self.failsafe.state
        if state != NOMINAL:
            return DiagnosticStatus.ERROR if state == ODOM_LOST else DiagnosticStatus.WARN, f'failsafe: {state}'
        return super().health()

    def diagnostic_values(self) -> dict:
        return {'mode': self.mode, 'failsafe': self.failsafe.state, **self.all_counters()}

    def publish_stats(self) -> None:
        counters = {**self.all_counters(), 'mode': self.mode, 'failsafe': self.failsafe.state}
        self.publish_counted(self.stats_pub, interfaces.transmissions_to_msg(self.get_fully_qualified_name(), counters))

    def close(self) -> None:
        self.publish_stats()
        counters = self.all_counters()
        self.get_logger().info('transmissions ' + json.dumps(counters))
        if self.stats_path:
            with open(self.stats_path, 'w') as fh:
                record = {'mode': self.mode, 'failsafe_state': self.failsafe.state, **counters}
                json.dump({**record, 'loop': self.timing.report()}, fh)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(AttitudeNode, args))


if __name__ == '__main__':
    main()
