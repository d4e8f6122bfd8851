"""Flight metrics from what crossed the topics: the monitor's arrivals or a bag's records.

Input is one table per topic: (arrival time on the node clock, arrival on a steady wall clock,
header stamp, values), the layout of ``Monitor.snapshot()`` and of ``bag_flight_data``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from quad_core import metrics
from quad_msgs_util import interfaces

# Per topic: how its messages become a row of values (None: malformed, skipped).
_ROWS = {
    interfaces.ODOM: lambda msg: (
        None if (m := interfaces.odom_from_msg(msg)) is None else (m.t, np.concatenate([m.position[0], m.euler[0]]))
    ),
    interfaces.REFERENCE: lambda msg: (
        None if (r := interfaces.reference_from_msg(msg)) is None else (r.t, np.append(r.position, r.yaw))
    ),
    interfaces.ATTITUDE_SETPOINT: lambda msg: (
        None
        if (sp := interfaces.setpoint_from_msg(msg)) is None
        else (interfaces.stamp_to_sec(msg.header.stamp), sp[0])
    ),
    interfaces.CONTROL: lambda msg: (
        None if (u := interfaces.wrench_from_msg(msg)) is None else (interfaces.stamp_to_sec(msg.header.stamp), u[0])
    ),
}
TOPICS = tuple(_ROWS)
TRANSMISSIONS_TOPIC = 'attitude_controller/transmissions'


def message_row(topic: str, msg: Any) -> tuple[float, np.ndarray] | None:
    """(stamp, values) of a message on one of TOPICS."""
    return _ROWS[topic](msg)


def transmissions_counters(msg: Any) -> dict[str, int]:
    return {kv.key: int(kv.value) for kv in msg.values if kv.value.lstrip('-').isdigit()}


def _control_metrics(ctl_arr: np.ndarray, ctl_t: np.ndarray, in_ctl: np.ndarray, transmissions: dict) -> dict:
    """Inter-event times from the stamps (the sampling instants the trigger chose); the same from
    arrival times shows what the transport added (queueing on a busy machine bunches arrivals)."""
    control = metrics.transmission_metrics(
        ctl_t[in_ctl], heartbeats=transmissions.get('heartbeats'), events=transmissions.get('events')
    )
    arrival = metrics.transmission_metrics(ctl_arr[in_ctl])
    control.update(
        {f'arrival_{k}': arrival[k] for k in ('min_inter_event_s', 'mean_inter_event_s', 'max_inter_event_s')}
    )
    control['sender_sent'] = transmissions.get('sent')
    # Every control message that arrived, in the window or not (the flight can start before the
    # window opens); equal to sender_sent when nothing was lost.
    control['received_total'] = int(len(ctl_arr))
    return control


def _scored(
    t: np.ndarray,
    states: np.ndarray,
    data: dict,
    transient_s: float,
    reference_at: Callable[[np.ndarray], np.ndarray] | None,
    source: str,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(tracking, attitude) metrics of state rows [x, y, z, roll, pitch, yaw] at times t;
    tracking says which state it scored (source)."""
    _, _, ref_t, ref = data[interfaces.REFERENCE]
    if len(t) < 2 or (reference_at is None and len(ref_t) < 2):
        return {}, {}
    if reference_at is not None:
        ref_pos = reference_at(t)
    else:
        ref_pos = np.stack([np.interp(t, ref_t, ref[:, k]) for k in range(3)], axis=1)
    tracking = {**metrics.tracking_metrics(t, states[:, :3], ref_pos, transient_s), 'source': source}
    attitude: dict[str, Any] = {}
    sp_t, sp = data[interfaces.ATTITUDE_SETPOINT][2], data[interfaces.ATTITUDE_SETPOINT][3]
    if len(sp_t):
        idx = np.clip(np.searchsorted(sp_t, t, side='right') - 1, 0, len(sp_t) - 1)
        attitude = metrics.attitude_metrics(t, states[:, 3:6], sp[idx, :3])
    return tracking, attitude


def flight_report(
    data: dict,
    transmissions: dict,
    transient_s: float,
    mode: str,
    t_start: float,
    t_end: float,
    reference_at: Callable[[np.ndarray], np.ndarray] | None = None,
) -> dict[str, Any]:
    """Metrics (docs/cli.md: JSON keys) from monitor data between t_start and t_end (arrival times).

    Tracking and attitude are scored on the plant's true state when data has ground_truth/odom
    (the monitor's), else on the odometry (a bag); ``tracking_measured`` is always the
    odometry's. reference_at(t): the reference positions (N, 3) at times t, where the caller
    knows the reference itself (else the reference topic, interpolated)."""
    data = dict(data)
    truth = data.pop(interfaces.GROUND_TRUTH, None)
    duration = t_end - t_start
    topics = {}
    for topic, (arrival, _, _, _) in data.items():
        n = int(np.sum((arrival >= t_start) & (arrival <= t_end)))
        topics[topic] = {'count': n, 'rate_hz': float(n / duration) if duration > 0 else 0.0}
    odom_arr, odom_wall, odom_t, odom = data[interfaces.ODOM]
    ref_t = data[interfaces.REFERENCE][2]
    inside = (odom_arr >= t_start) & (odom_arr <= t_end)
    if len(ref_t) >= 2 and reference_at is None:  # where the reference topic can be interpolated
        inside &= (odom_t >= ref_t[0]) & (odom_t <= ref_t[-1])
    measured = _scored(odom_t[inside], odom[inside], data, transient_s, reference_at, 'odometry')
    scored = measured
    if truth is not None and np.sum(inside) >= 2:
        # The true state at the instants of the odometry scored above.
        _, _, t_t, t_values = truth
        lo, hi = odom_t[inside][0], odom_t[inside][-1]
        keep = (t_t >= lo - 1e-9) & (t_t <= hi + 1e-9)
        if np.sum(keep) >= 2:
            scored = _scored(t_t[keep], t_values[keep], data, transient_s, reference_at, 'ground_truth')
    tracking, attitude = scored

    ctl_arr, _, ctl_t, ctl = data[interfaces.CONTROL]
    in_ctl = (ctl_arr >= t_start) & (ctl_arr <= t_end)
    control = _control_metrics(ctl_arr, ctl_t, in_ctl, transmissions)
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
        'tracking_measured': measured[0],
        'attitude': attitude,
        'iadu': dict(zip(metrics.INPUTS, metrics.iadu(ctl[in_ctl]))) if np.any(in_ctl) else {},
    }
