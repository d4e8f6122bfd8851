"""A monitor node that receives every message of a vehicle's topics with its arrival time.

It runs inside ``./quad fly`` (and the tests); ``flight_report`` turns what it received into the
same metrics as the headless simulator, from the topics alone."""
from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import MultiDOFJointTrajectory

from quad_msgs_util import interfaces as io
from quad_msgs_util.core import metrics

TOPICS = (io.ODOM, io.REFERENCE, io.ATTITUDE_SETPOINT, io.CONTROL)
STATS_TOPIC = 'attitude_controller/transmissions'


class Monitor(Node):
    """Records (arrival time, stamp, values) per topic; thread-safe snapshot()."""

    def __init__(self, namespace: str = '', context: Any = None, use_sim_time: bool = False) -> None:
        from rclpy.parameter import Parameter
        super().__init__('quad_monitor', namespace=namespace or '', context=context,
                         parameter_overrides=[Parameter('use_sim_time', Parameter.Type.BOOL, use_sim_time)])
        self.lock = threading.Lock()
        self.rows: dict[str, list] = {t: [] for t in TOPICS}
        self.transmissions: dict[str, int] = {}
        qos = io.MONITOR_QOS
        self.create_subscription(Odometry, io.ODOM, lambda m: self._odom(m), qos)
        self.create_subscription(MultiDOFJointTrajectory, io.REFERENCE, lambda m: self._ref(m), qos)
        self.create_subscription(JointState, io.ATTITUDE_SETPOINT, lambda m: self._sp(m), qos)
        self.create_subscription(WrenchStamped, io.CONTROL, lambda m: self._ctl(m), qos)
        self.create_subscription(DiagnosticStatus, STATS_TOPIC, lambda m: self._stats(m), qos)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _add(self, topic: str, stamp: float, values: Any) -> None:
        with self.lock:
            self.rows[topic].append((self._now(), time.monotonic(), stamp, values))

    def _odom(self, msg: Odometry) -> None:
        m = io.odom_from_msg(msg)
        if m is not None:
            self._add(io.ODOM, m.t, np.concatenate([m.position[0], m.euler[0]]))

    def _ref(self, msg: MultiDOFJointTrajectory) -> None:
        r = io.reference_from_msg(msg)
        if r is not None:
            self._add(io.REFERENCE, r.t, np.append(r.position, r.yaw))

    def _sp(self, msg: JointState) -> None:
        sp = io.setpoint_from_msg(msg)
        if sp is not None:
            self._add(io.ATTITUDE_SETPOINT, io.stamp_to_sec(msg.header.stamp), sp[0])

    def _ctl(self, msg: WrenchStamped) -> None:
        u = io.wrench_from_msg(msg)
        if u is not None:
            self._add(io.CONTROL, io.stamp_to_sec(msg.header.stamp), u[0])

    def _stats(self, msg: DiagnosticStatus) -> None:
        with self.lock:
            self.transmissions = {kv.key: int(kv.value) for kv in msg.values if kv.value.lstrip('-').isdigit()}

    def recorder_ready(self, topics: list[str]) -> bool:
        """Whether a node named recorder subscribes to every one of topics."""
        for t in topics:
            name = self.resolve_topic_name(t)
            if not any(i.node_name == 'recorder' for i in self.get_subscriptions_info_by_topic(name)):
                return False
        return True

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


def flight_report(data: dict, transmissions: dict, transient_s: float, mode: str,
                  t_start: float, t_end: float) -> dict[str, Any]:
    """Metrics (README: JSON keys) from monitor data between t_start and t_end (arrival times)."""
    duration = t_end - t_start
    topics = {}
    for topic, (arrival, _, _, _) in data.items():
        n = int(np.sum((arrival >= t_start) & (arrival <= t_end)))
        topics[topic] = {'count': n, 'rate_hz': float(n / duration) if duration > 0 else 0.0}
    odom_arr, odom_wall, odom_t, odom = data[io.ODOM]
    _, _, ref_t, ref = data[io.REFERENCE]
    inside = (odom_arr >= t_start) & (odom_arr <= t_end)
    if len(ref_t) >= 2:
        inside &= (odom_t >= ref_t[0]) & (odom_t <= ref_t[-1])
    tracking: dict[str, Any] = {}
    attitude: dict[str, Any] = {}
    if np.sum(inside) >= 2 and len(ref_t) >= 2:
        t = odom_t[inside]
        pos = odom[inside, :3]
        ref_pos = np.stack([np.interp(t, ref_t, ref[:, k]) for k in range(3)], axis=1)
        tracking = metrics.tracking_metrics(t, pos, ref_pos, transient_s)
        sp_t, sp = data[io.ATTITUDE_SETPOINT][2], data[io.ATTITUDE_SETPOINT][3]
        if len(sp_t):
            idx = np.clip(np.searchsorted(sp_t, t, side='right') - 1, 0, len(sp_t) - 1)
            attitude = metrics.attitude_metrics(t, odom[inside, 3:6], sp[idx, :3])
    ctl_arr, _, ctl_t, ctl = data[io.CONTROL]
    in_ctl = (ctl_arr >= t_start) & (ctl_arr <= t_end)
    # Inter-event times from the stamps (the sampling instants the trigger chose); the same from
    # arrival times shows what the transport added (queueing on a busy machine bunches arrivals).
    control = metrics.transmission_metrics(
        ctl_t[in_ctl], heartbeats=transmissions.get('heartbeats'), events=transmissions.get('events'))
    arrival = metrics.transmission_metrics(ctl_arr[in_ctl])
    control.update({f'arrival_{k}': arrival[k] for k in
                    ('min_inter_event_s', 'mean_inter_event_s', 'max_inter_event_s')})
    control['sender_sent'] = transmissions.get('sent')
    # Achieved real-time factor: simulated seconds the odometry stamps advanced per wall second.
    wall = odom_wall[inside]
    rtf = None
    if len(wall) >= 2 and wall[-1] > wall[0]:
        rtf = float((odom_t[inside][-1] - odom_t[inside][0]) / (wall[-1] - wall[0]))
    return {
        'mode': mode,
        'duration_s': float(duration),
        'rtf': rtf,
        'topics': topics,
        'control': control,
        'tracking': tracking,
        'attitude': attitude,
        'iadu': dict(zip(metrics.INPUTS, metrics.iadu(ctl[in_ctl]))) if np.any(in_ctl) else {},
    }
