"""A monitor node that receives every message of a vehicle's topics with its arrival time.

It runs inside ``./quad fly`` (and the tests); ``quad_bag.flight_report`` turns what it
received into the same metrics as the headless simulator, from the topics alone."""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Header
from trajectory_msgs.msg import MultiDOFJointTrajectory

from quad_bag.flight_report import TOPICS, TRANSMISSIONS_TOPIC, message_row, transmissions_counters
from quad_msgs_util import interfaces

# On wall and paced time a message this much older than the monitor's clock is no part of the flight.
MAX_AGE_S = 30.0


class Monitor(Node):
    """Records (arrival time, stamp, values) per topic; thread-safe snapshot()."""

    def __init__(
        self, namespace: str = '', context: Any = None, use_sim_time: bool = False, sync: bool = False
    ) -> None:
        """sync: a flight on synchronous time. Odometry is then subscribed only once every other
        topic's publisher is matched (the plant starts when its odometry has every subscriber, so
        the monitor misses nothing), and every subscription queues SYNC_HISTORY samples (the
        flight does not wait for the monitor)."""
        super().__init__(
            'quad_monitor',
            namespace=namespace or '',
            context=context,
            parameter_overrides=[Parameter('use_sim_time', Parameter.Type.BOOL, use_sim_time)],
        )
        self.lock = threading.Lock()
        self.rows: dict[str, list] = {t: [] for t in (*TOPICS, interfaces.GROUND_TRUTH)}
        self.transmissions: dict[str, int] = {}
        qos = interfaces.output_qos(interfaces.MONITOR_QOS, sync)
        self.others = [
            self.create_subscription(cls, topic, lambda m, t=topic: self._on(t, m), qos)
            for topic, cls in (
                (interfaces.REFERENCE, MultiDOFJointTrajectory),
                (interfaces.ATTITUDE_SETPOINT, JointState),
                (interfaces.CONTROL, WrenchStamped),
                (interfaces.GROUND_TRUTH, Odometry),
            )
        ]
        self.create_subscription(DiagnosticStatus, TRANSMISSIONS_TOPIC, lambda m: self._stats(m), qos)
        self.recorder_name = self.get_namespace().rstrip('/') + '/recorder'
        self.recorder_status: dict[str, str] = {}  # the recorder's latest /diagnostics values
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 50)
        self.odom_sub = None
        self.sync = sync
        self.plant_received: int | None = None  # on sync: the plant's "plant N" on sync/done
        if sync:
            self.create_subscription(Header, interfaces.SYNC_DONE, self._on_sync_done, interfaces.SYNC_QOS)
            self.matched_at: float | None = None

            # A steady clock: on simulated time there is no /clock before the plant starts.
            steady = Clock(clock_type=ClockType.STEADY_TIME)
            self.odom_timer = self.create_timer(0.05, self._subscribe_odom_when_matched, clock=steady)
        else:
            self._subscribe_odom()

    def _subscribe_odom(self) -> None:
        qos = interfaces.output_qos(interfaces.MONITOR_QOS, self.sync)
        self.odom_sub = self.create_subscription(Odometry, interfaces.ODOM, lambda m: self._on(interfaces.ODOM, m), qos)

    def _subscribe_odom_when_matched(self) -> None:
        # The writers match a moment after this reader does: a few tenths of a second of margin.
        if not all(s.get_publisher_count() > 0 for s in self.others):
            return
        now = time.monotonic()
        self.matched_at = self.matched_at or now
        if now - self.matched_at >= 0.3:
            self.odom_timer.cancel()
            self._subscribe_odom()

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _add(self, topic: str, stamp: float, values: Any) -> None:
        with self.lock:
            self.rows[topic].append((self._now(), time.monotonic(), stamp, values))

    def _on(self, topic: str, msg: Any) -> None:
        if not self._plausible(topic, msg.header):
            return
        # The true state is an Odometry like the measured one.
        row = message_row(interfaces.ODOM if topic == interfaces.GROUND_TRUTH else topic, msg)
        if row is not None:
            self._add(topic, *row)

    def _plausible(self, topic: str, header: Any) -> bool:
        """What the nodes would drop is not flown (docs/reliability.md: a second publisher may
        send anything): commands outside the body frame, states and references outside the
        plant's world frame, stamps far from the monitor's clock."""
        if topic in (interfaces.CONTROL, interfaces.ATTITUDE_SETPOINT):
            frame = interfaces.BODY_FRAME
        else:
            frame = interfaces.WORLD_FRAME  # the plant's
        if header.frame_id != frame:
            return False
        max_age = None if self.sync else MAX_AGE_S  # on sync a monitor may lag its flight by any amount
        return interfaces.stamp_problem(interfaces.stamp_to_sec(header.stamp), self._now(), max_age) is None

    def _stats(self, msg: DiagnosticStatus) -> None:
        with self.lock:
            self.transmissions = transmissions_counters(msg)

    def recorder_ready(self, topics: list[str]) -> bool:
        """Whether a node named recorder subscribes to every one of topics."""
        for t in topics:
            name = self.resolve_topic_name(t)
            if not any(i.node_name == 'recorder' for i in self.get_subscriptions_info_by_topic(name)):
                return False
        return True

    def _on_diagnostics(self, msg: Any) -> None:
        for status in msg.status:
            if status.name == self.recorder_name:
                with self.lock:
                    self.recorder_status = {kv.key: kv.value for kv in status.values}

    def recorder_matched(self, topics: list[str]) -> bool:
        """Whether the recorder says its subscription to each of topics has matched a publisher:
        a reader matches a new writer after the writer matched it, and gets nothing sent before."""
        with self.lock:
            status = dict(self.recorder_status)
        return all(int(status.get(f'publishers {self.resolve_topic_name(t)}', '0')) > 0 for t in topics)

    def recorder_recorded(self, topic: str) -> int:
        """How many messages of topic the recorder said (on /diagnostics) it has recorded."""
        with self.lock:
            status = dict(self.recorder_status)
        return int(status.get(f'recorded {self.resolve_topic_name(topic)}', '0'))

    def _on_sync_done(self, msg: Any) -> None:
        done = interfaces.sync_done_from_msg(msg)
        if done is not None and done[1] == 'plant':  # the loops' own counts are the plant's business
            with self.lock:
                self.plant_received = done[2]

    def commands_of_the_flight(self) -> int | None:
        """On sync: the commands the plant received in all, which it says once the last instant
        is complete ("plant N" on sync/done); None before."""
        with self.lock:
            return self.plant_received

    def count(self, topic: str) -> int:
        with self.lock:
            return len(self.rows[topic])

    def snapshot(self) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """Per topic: (arrival on the node clock, arrival on the steady wall clock, stamp, values)."""
        out = {}
        with self.lock:
            for topic, rows in self.rows.items():
                if rows:
                    arrival = np.array([r[0] for r in rows])
                    wall = np.array([r[1] for r in rows])
                    stamp = np.array([r[2] for r in rows])
                    values = np.array([r[3] for r in rows])
                else:
                    arrival = wall = stamp = np.zeros(0)
                    values = np.zeros((0, 4))
                out[topic] = (arrival, wall, stamp, values)
        return out
