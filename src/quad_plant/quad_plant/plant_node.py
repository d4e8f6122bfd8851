"""plant: the simulated quadrotor as a ROS 2 node.

Subscribes ``control`` (WrenchStamped: force.z thrust, torques, body frame) and holds the last
command (zero-order hold); integrates the core plant at ``physics_dt`` paced to the node clock;
publishes ``odom`` at ``odom_rate_hz``. With ``use_sim_time`` it is the clock authority: it
publishes ``/clock`` and runs at ``real_time_factor`` times wall time.

The vehicle stays where it was put (held, not falling) until the first command arrives, so a
graph can come up in any order. With ``ground.enabled`` (default) it flies above a ground at z = 0
and a hard touchdown is reported as a crash. Standing in for a vehicle's own firmware, when no
``control`` came for ``command_timeout_s`` it brakes, levels and lands the vehicle
(``fallback.on_command_loss``, default ``level_descend``; ``motors_off`` cuts the motors), and
gives control back with the next command (docs/failsafes.md).
"""

from __future__ import annotations

import json
import time
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Header, String

from quad_core.params import ParameterError
from quad_core.timing import DurationHistogram
from quad_core.vehicles import PER_AXIS_SCALES, SCALABLE, Vehicle, get_vehicle
from quad_msgs_util import interfaces
from quad_msgs_util.odometry_cdr import OdometryEncoder
from quad_node_framework.node_support import QuadNode, StartupError, declare, declare_schema, declare_settings, run_node

from .core.disturbances import DisturbanceParams, NoiseParams
from .core.dynamics import QuadrotorPlant
from .core.fallback import LEVEL_DESCEND, FallbackParams, fallback_command
from .core.ground import GroundParams
from .core.settings import BEST_EFFORT, PlantSettings
from .core.sync import SyncDigest, SyncSchedule

# Longest stretch of physics one tick may integrate: if the process is starved, simulated time
# falls behind (the achieved real-time factor reports it) instead of jumping.
MAX_CATCH_UP_S = 0.05
FINAL_CLOCK_REPEAT_S = 0.1  # wall time between repeats of the held clock after a sync flight


class PlantNode(QuadNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__('plant', **node_options)
        self.start_managed()

    def configure(self) -> None:
        """Parameters, publishers, subscriptions and timers (at construction, or on a managed
        node's configure transition)."""
        vehicle = self._declare_plant()
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._reset_flight_state()
        self._create_entities()
        self.announce_state()
        self.get_logger().info(
            f'vehicle {vehicle.name} ({vehicle.mass:.3g} kg), physics {1 / self.dt:.0f} Hz, odom '
            f'{self.odom_rate:g} Hz, {"sim time x" + format(self.rtf, "g") if self.use_sim_time else "wall time"};'
            ' holding until the first control command'
        )

    def _declare_plant(self) -> Vehicle:
        """Every setting (core/settings.py, then the scales and the schemas), and the core plant
        they make, held at its start pose; the true vehicle."""
        s = declare_settings(self, PlantSettings)
        self.dt, self.odom_rate, self.tick_rate = s.physics_dt, s.odom_rate_hz, s.tick_rate_hz
        self.rtf, self.command_timeout = s.real_time_factor, s.command_timeout_s
        self.stats_path, self.control_reliability = s.stats_path, s.control_reliability
        self.sync_subscribers, self.sync_stop_s = s.sync_subscribers, s.sync_stop_s
        scales = {k: self._declare_scale(k) for k in SCALABLE}
        disturbance = declare_schema(self, DisturbanceParams, 'disturbance.')
        noise = declare_schema(self, NoiseParams, 'noise.')
        ground = declare_schema(self, GroundParams, 'ground.')
        self.fallback = declare_schema(self, FallbackParams, 'fallback.', on_change=self._set_fallback)
        self.use_sim_time = self.get_parameter('use_sim_time').value
        self.schedule = self._sync_schedule(s)
        try:
            vehicle = get_vehicle(s.vehicle).scaled(**{k: v for k, v in scales.items() if v != 1.0})
        except ParameterError as e:
            raise StartupError(str(e)) from None
        self.plant = QuadrotorPlant(
            vehicle, dt=self.dt, disturbance=disturbance, noise=noise, seed=s.seed, ground=ground
        )
        self.plant.reset(np.array(s.initial_position), s.initial_yaw)
        self.vehicle = vehicle
        return vehicle

    def _create_entities(self) -> None:
        """odom, ground_truth/odom, /clock, vehicle_state; control (and sync/done); the tick."""
        sync = self.schedule is not None
        # Serialized directly (odometry_cdr): at 1 kHz building the Python message costs more than the physics.
        self.odom_cdr = OdometryEncoder(interfaces.WORLD_FRAME, interfaces.BODY_FRAME)
        state_qos = interfaces.output_qos(interfaces.STATE_QOS, sync)
        self.odom_pub = self.create_publisher(Odometry, interfaces.ODOM, state_qos)
        self.truth_pub = self.create_publisher(Odometry, interfaces.GROUND_TRUTH, state_qos)
        clock_qos = state_qos if sync else 10
        self.clock_pub = self.create_publisher(ClockMsg, '/clock', clock_qos) if self.use_sim_time else None
        self.state_pub = self.create_publisher(String, interfaces.VEHICLE_STATE, interfaces.VEHICLE_STATE_QOS)
        control_qos = interfaces.output_qos(interfaces.INPUT_QOS, sync)
        if self.control_reliability == BEST_EFFORT:
            control_qos = interfaces.best_effort(control_qos)
        # Commands and sync/done are read from their bytes (sample_cdr): they arrive every sample.
        self.create_subscription(WrenchStamped, interfaces.CONTROL, self.on_control, control_qos, raw=True)
        self.single_publisher_topics = [interfaces.CONTROL]
        if sync:
            self.create_subscription(Header, interfaces.SYNC_DONE, self.on_sync_done, interfaces.SYNC_QOS, raw=True)
            # At the end of the flight: how many commands arrived (observers wait for as many).
            self.sync_done_pub = self.create_publisher(Header, interfaces.SYNC_DONE, interfaces.SYNC_QOS)
            self.sync_start_timer = self.create_timer(0.05, self.on_sync_start, clock=self.wall)
        else:
            self.create_timer(1.0 / self.tick_rate, self.on_tick, clock=self.wall)

    def _reset_flight_state(self) -> None:
        """Held, nothing received, nothing published, no watchdog engaged."""
        self.t0_ros = self.get_clock().now().nanoseconds * 1e-9 if not self.use_sim_time else 0.0
        self.started = False
        self.wall_start = 0.0
        self.sim_at_start = 0.0
        self.wall_anchor = time.monotonic()
        self.next_odom = 0.0
        self.next_idle_odom = 0.0
        self.received = 0
        self.last_command_t = 0.0
        self.motors_off = False  # the watchdog engaged: no control for command_timeout_s
        self.motors_off_count = 0
        self.levelling = False  # the vehicle-side fallback flies (fallback.on_command_loss)
        self.levelled_count = 0
        self.set_down = False  # the fallback landed the vehicle (its last centimetres fall)
        self.crash_reported = False
        self.odom_published = 0
        self.odom_published_idle = 0  # before the first control command (a recorder may not have matched yet)
        self.started_at: float | None = None  # node clock (s) at the first integrated command
        # Constant memory over any flight length (docs/reliability.md, soak); the first command's
        # latency includes discovery and is left out.
        self.latency = DurationHistogram()
        self.announced: str | None = None

    def stamp_now(self) -> float:
        """Clock time of the current physics state."""
        return self.t0_ros + self.plant.t

    def advance(self) -> None:
        """Bring physics up to the pacing clock (at most MAX_CATCH_UP_S per call).

        Wall time: the node clock. Simulated time: real_time_factor x the steady wall clock
        since start; if the process was starved, the anchor moves, so the achieved factor drops
        instead of time jumping. Before the first command the state is held; on simulated time
        the clock still runs (the controllers' timers need it to send that first command)."""
        if self.use_sim_time:
            target = self.rtf * (time.monotonic() - self.wall_anchor)
        elif self.started:
            target = self.get_clock().now().nanoseconds * 1e-9 - self.t0_ros
        else:
            return
        n = int((target - self.plant.t) / self.dt + 1e-9)
        limit = int(MAX_CATCH_UP_S / self.dt)
        if n > limit:
            if self.use_sim_time:
                self.wall_anchor += (target - self.plant.t - limit * self.dt) / self.rtf
            n = limit
        if n <= 0:
            return
        if self.started:
            self.plant.step(n)
        else:
            self.plant.t += n * self.dt

    def _sync_schedule(self, s: PlantSettings) -> SyncSchedule | None:
        """The schedule of synchronous time from the sync settings, or None off sync."""
        if not s.sync:
            return None
        if not self.use_sim_time:
            raise StartupError('sync needs use_sim_time:=true (the plant publishes /clock)')
        loops = s.sync_loops
        try:
            schedule = SyncSchedule(dict(zip(loops, s.sync_rates_hz)), self.dt, commander=loops[-1] if loops else None)
        except ValueError as e:
            raise StartupError(str(e)) from None
        self.digest = SyncDigest()
        self.sync_finished = False
        self.instant_gaps = DurationHistogram()  # steady time from one published instant to the next
        self.last_instant_wall: float | None = None
        return schedule

    def on_sync_start(self) -> None:
        """t = 0 once every loop and observer listens (so nothing of the flight is missed)."""
        if self.odom_pub.get_subscription_count() < self.sync_subscribers:
            return
        if self.count_publishers(interfaces.SYNC_DONE) < len(self.schedule.steps) + 1:  # the loops', and ours
            return
        self.sync_start_timer.cancel()
        self.started = True
        self.wall_start = time.monotonic()
        self.get_logger().info('synchronous simulated time: every loop is here, t = 0')
        self.publish_instant()

    def publish_instant(self) -> None:
        now = time.monotonic()
        if self.last_instant_wall is not None:
            self.instant_gaps.add(now - self.last_instant_wall)
        self.last_instant_wall = now
        self.digest.instant(self.plant.true_state().position[0])
        self.publish_counted(self.clock_pub, interfaces.clock_to_cdr(self.plant.t))
        self.publish_state(self.plant.t)
        self.announce_state()

    def finish_sync(self) -> None:
        """The last instant is complete: the plant says on sync/done how many commands arrived
        ("plant N"), and the clock moves one step past it (the physics holds), which tells
        observers that every command of the flight has arrived."""
        if not self.sync_finished:
            self.sync_finished = True
            self.publish_counted(self.sync_done_pub, interfaces.sync_done_to_cdr(self.plant.t, 'plant', self.received))
            self.publish_final_clock()
            # rclpy's and rclcpp's time sources take /clock best effort, keep last 1: a busy
            # machine can drop the last messages, and with the clock held no later one would
            # ever replace them. Repeat the final reading until the plant is stopped.
            self.create_timer(FINAL_CLOCK_REPEAT_S, self.publish_final_clock, clock=self.wall)
            self.get_logger().info(f'synchronous flight complete at t = {self.plant.t:.3f} s')

    def publish_final_clock(self) -> None:
        self.publish_counted(self.clock_pub, interfaces.clock_to_cdr(self.plant.t + self.dt))

    def on_sync_done(self, raw: bytes) -> None:
        done = interfaces.sync_done_from_cdr(raw)
        if done is None:
            self.drop('sync_done')
            return
        self.schedule.done(*done)
        self.sync_advance()

    def sync_advance(self) -> None:
        """Integrate to the next instant once the current one is complete (and hold at sync_stop_s)."""
        if not self.started or not self.schedule.complete(self.received):
            return
        if self.sync_stop_s and self.plant.t >= self.sync_stop_s - 0.5 * self.dt:
            self.finish_sync()
            return
        self.plant.step(self.schedule.advance())
        self.publish_instant()

    def _declare_scale(self, key: str) -> float | tuple[float, ...]:
        """scale.<key>: one factor, or for a per-axis parameter one factor or one per axis."""
        if key not in PER_AXIS_SCALES:
            return declare(self, f'scale.{key}', 1.0, f'true {key} / nominal {key} (model uncertainty)', 1e-3, 1e3)
        factors = declare(
            self, f'scale.{key}', (1.0,), f'true {key} / nominal {key}: one factor, or one per axis', 1e-3, 1e3
        )
        if len(factors) not in (1, 3):
            raise StartupError(f'parameter scale.{key} needs 1 or 3 factors, got {len(factors)}')
        return factors if len(factors) == 3 else factors[0]

    def on_control(self, raw: bytes) -> None:
        if not self.active:
            self.drop('control_inactive', 'control while the plant is inactive:')
            return
        fields = interfaces.wrench_fields(raw)
        if fields is None:
            self.drop('control')
            return
        stamp, frame_id, wrench = fields
        if not self.admit_control(frame_id, stamp):
            return
        u = interfaces.wrench_from_values(wrench)
        if u is None:
            self.drop('control')
            return
        self.take('control')
        if not self.started and self.schedule is None:
            self.started = True
            self.next_odom = self.plant.t
            if not self.use_sim_time:
                self.t0_ros = self.get_clock().now().nanoseconds * 1e-9
            self.wall_start = time.monotonic()
            self.sim_at_start = self.plant.t
            self.odom_published_idle = self.odom_published
            self.started_at = self.clock_s()
            self.get_logger().info('first control command: integrating')
        if self.schedule is not None:
            self.received += 1
            self.digest.command(stamp, u[0])
            self.plant.command(u)
            self.schedule.command_arrived(stamp, self.received)
            self.sync_advance()
            return
        self.advance()
        self.received += 1
        self.last_command_t = self.plant.t
        if self.motors_off:
            self.motors_off = self.levelling = self.set_down = False
            self.get_logger().info(f'control back at t = {self.plant.t:.3f} s: motors on')
        arrival = self.get_clock().now().nanoseconds * 1e-9
        if self.received > 1:
            self.latency.add(arrival - stamp)
        self.plant.command(u)

    def admit_control(self, frame_id: str, stamp: float) -> bool:
        """In the body frame and stamped now (docs/reliability.md): on synchronous time exactly the
        current instant, else within the motor watchdog's timeout of the node clock."""
        if self.schedule is None:
            return self.admit_stamped('control', frame_id, stamp, interfaces.BODY_FRAME, self.command_timeout or None)
        if frame_id != interfaces.BODY_FRAME:
            self.drop('control_frame', f'control in frame {frame_id!r}:')
            return False
        offset = stamp - self.plant.t
        if abs(offset) > 0.5 * self.dt:
            why = 'future' if offset > 0 else 'stale'
            self.drop(f'control_{why}', f'control stamped {offset:+.6f} s off the instant:')
            return False
        return True

    def on_activated(self) -> None:
        """Physics resumes where it paused: the pacing clocks are anchored again, so the pause is
        not integrated in one catch-up."""
        if self.use_sim_time:
            self.wall_anchor = time.monotonic() - self.plant.t / self.rtf
        elif self.started:
            self.t0_ros = self.get_clock().now().nanoseconds * 1e-9 - self.plant.t

    def on_tick(self) -> None:
        if not self.active:
            return  # a managed plant held inactive: the simulation pauses
        self.advance()
        self.watch()
        if self.clock_pub is not None:
            self.publish_counted(self.clock_pub, interfaces.clock_to_cdr(self.plant.t))
        if self.started:
            due = self.plant.t + 1e-9 >= self.next_odom
            if due:
                self.next_odom += 1.0 / self.odom_rate
                if self.next_odom < self.plant.t:
                    self.next_odom = self.plant.t + 1.0 / self.odom_rate
        elif self.use_sim_time:
            due = self.plant.t + 1e-9 >= self.next_odom
            if due:
                self.next_odom = self.plant.t + 1.0 / self.odom_rate
        else:
            # Held before the first command: report the resting state at the odometry rate.
            now = time.monotonic()
            due = now >= self.next_idle_odom
            if due:
                self.next_idle_odom = now + 1.0 / self.odom_rate
                if not self.use_sim_time:
                    self.t0_ros = self.get_clock().now().nanoseconds * 1e-9
        if due:
            self.publish_state(self.stamp_now())
        self.announce_state()

    def announce_state(self) -> None:
        """Say the vehicle's state on vehicle_state when it changed (latched: a late listener
        learns the current one), so no loop has to infer it from another loop's output."""
        state = self.state()
        if state != self.announced:
            self.announced = state
            self.publish_counted(self.state_pub, String(data=state))

    def publish_state(self, stamp: float) -> None:
        """The true state on ground_truth/odom and the measured one on odom, both stamped with
        the same instant. The truth costs a conversion: on wall and paced time only while
        someone listens (on sync always, as a reader that matched late would miss instants)."""
        if self.schedule is not None or self.truth_pub.get_subscription_count():
            self.publish_counted(self.truth_pub, interfaces.odom_to_cdr(self.plant.true_state(), stamp, self.odom_cdr))
        self.publish_counted(self.odom_pub, interfaces.odom_to_cdr(self.plant.measure(), stamp, self.odom_cdr))
        self.odom_published += 1

    def watch(self) -> None:
        """The motor watchdog and the crash report, once per tick (docs/failsafes.md)."""
        if not self.started:
            return
        silent = self.plant.t - self.last_command_t
        if self.command_timeout and not self.motors_off and silent >= self.command_timeout:
            self.motors_off = True
            self.motors_off_count += 1
            self.plant.command(np.zeros((1, 4)))
            self.levelling = self.fallback.on_command_loss == LEVEL_DESCEND
            action = 'levelling and descending' if self.levelling else 'motors off'
            self.get_logger().warning(f'no control for {silent:.2f} s at t = {self.plant.t:.3f} s: {action}')
            if self.levelling:
                self.levelled_count += 1
        if self.levelling:
            self.fly_fallback()
        ground = self.plant.ground
        if ground is not None and ground.crashes and not self.crash_reported:
            self.crash_reported = True
            c = ground.crashes[0]
            self.get_logger().error(
                f'crashed at t = {c.t:.3f} s: touchdown at {c.speed:.2f} m/s, tilt {c.tilt:.2f} rad; '
                'no longer integrated'
            )

    def fly_fallback(self) -> None:
        """The vehicle-side level descent until it rests on the ground, then motors off."""
        ground = self.plant.ground
        if ground is not None and ground.crashed[0]:
            self.levelling = False
            return
        u, landed = fallback_command(self.plant.true_state(), self.vehicle, self.fallback)
        self.plant.command(u)
        if landed:
            self.levelling = False
            self.set_down = True
            self.get_logger().warning(f'fallback landed at t = {self.plant.t:.3f} s: motors off')

    def _set_fallback(self, params: FallbackParams) -> None:
        self.fallback = params
        if self.levelling and params.on_command_loss != LEVEL_DESCEND:
            self.levelling = False
            self.plant.command(np.zeros((1, 4)))

    def state(self) -> str:
        """held (before the first command), flying, levelling (the fallback descends), motors_off
        (in the air), landed (on the ground, motors idle or off: a vehicle at rest there is not in
        trouble; or set down by the fallback, which cuts the motors a few centimetres up) or crashed."""
        ground = self.plant.ground
        if ground is not None and ground.crashed[0]:
            return interfaces.CRASHED
        if not self.started:
            return interfaces.HELD
        if ground is not None and (self.plant.x[0, 2] <= 0.0 or self.set_down):
            return interfaces.LANDED
        if self.levelling:
            return interfaces.LEVELLING
        return interfaces.MOTORS_OFF if self.motors_off else interfaces.FLYING

    def health(self) -> tuple[int, str]:
        state = self.state()
        if state == 'crashed':
            return DiagnosticStatus.ERROR, 'crashed'
        if state == 'motors_off':
            return DiagnosticStatus.WARN, f'no control for {self.command_timeout:g} s: motors off'
        if state == 'levelling':
            return DiagnosticStatus.WARN, f'no control for {self.command_timeout:g} s: levelling and descending'
        return super().health()

    def crash_report(self) -> dict | None:
        ground = self.plant.ground
        if ground is None or not ground.crashes:
            return None
        c = ground.crashes[0]
        return {'t_s': c.t, 'speed_m_s': c.speed, 'tilt_rad': c.tilt}

    def diagnostic_values(self) -> dict:
        return {
            'state': self.state(),
            'motors off (times)': self.motors_off_count,
            'fallback descents (times)': self.levelled_count,
            'sim time (s)': f'{self.plant.t:.3f}',
            'control received': self.received,
            'odom published': self.odom_published,
        }

    def close(self) -> None:
        wall = time.monotonic() - self.wall_start if self.started else 0.0
        flown = self.plant.t - self.sim_at_start
        stats = {
            'control_received': self.received,
            'control_dropped': self.dropped.get('control', 0),
            'dropped': dict(self.dropped),
            'second_publisher_episodes': sum(self.publisher_conflicts.values()),
            'state': self.state(),
            'motors_off': self.motors_off_count,
            'fallback_descents': self.levelled_count,
            'crashed': self.crash_report(),
            # Physics time of the last command taken (wall and paced time), on the clock of crashed.t_s.
            'last_command_t_s': self.last_command_t if self.received else None,
            'odom_published': self.odom_published,
            'odom_published_idle': self.odom_published_idle,
            'started_at_s': self.started_at,
            'sim_time_s': flown,
            'wall_time_s': wall,
            'rtf': flown / wall if wall > 0 else None,
            'latency_p50_s': self.latency.percentile(50),
            'latency_p99_s': self.latency.percentile(99),
        }
        if self.schedule is not None:
            stats['sync'] = {**self.digest.report(), **self._instant_wall_times()}
        self.get_logger().info('stats ' + json.dumps(stats))
        if self.stats_path:
            with open(self.stats_path, 'w') as fh:
                json.dump(stats, fh)

    def _instant_wall_times(self) -> dict:
        """Wall time from one instant to the next on synchronous time: mean, p50, p99, max (s)."""
        gaps = self.instant_gaps
        if not gaps.count:
            return {}
        values = (gaps.mean, gaps.percentile(50), gaps.percentile(99), gaps.maximum)
        return {f'instant_wall_{k}_s': float(v) for k, v in zip(('mean', 'p50', 'p99', 'max'), values)}


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(PlantNode, args))


if __name__ == '__main__':
    main()
