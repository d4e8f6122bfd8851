"""Re-drive an attitude controller and trigger from a recorded flight, open loop.

The recorded odometry and setpoints are fed to the inner controller at its sampling rate; its
trigger decides what it would have sent. Reports how many messages, when, and how far the
command the plant would have held differs from the one it really held. This is how a trigger
threshold is tuned on one periodic flight without flying again (open loop: the vehicle does not
react to the replayed commands, so it shows the trigger's cost in command error, not in
tracking).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from quad_attitude_ctl.core.base import make_inner
from quad_attitude_ctl.core.inner_loop import InnerLoop
from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, make_trigger
from quad_core import metrics
from quad_core.state import Measurement
from quad_core.vehicles import get_vehicle
from quad_msgs_util import interfaces
from quad_msgs_util.bag.report import find_topic
from quad_msgs_util.bag.store import Bag, BagError, iter_decoded


def _series(bag: Bag, rel: str, convert: Any) -> tuple[np.ndarray, list]:
    topic = find_topic(bag, rel)
    if topic is None:
        raise BagError(f'{bag.path}: no {rel} topic: replay needs odom, attitude_setpoint and control')
    t, rows = [], []
    for rec, msg in iter_decoded(bag, topic):
        v = convert(msg)
        if v is not None:
            t.append(rec.log_ns / 1e9)
            rows.append(v)
    return np.array(t), rows


def replay(
    bag: Bag,
    controller: str,
    trigger: str,
    vehicle: str = 'paper002',
    rate_hz: float = 100.0,
    controller_params: dict | None = None,
    trigger_params: dict | None = None,
) -> dict[str, Any]:
    odom_t, odom = _series(bag, interfaces.ODOM, interfaces.odom_from_msg)
    sp_t, sps = _series(bag, interfaces.ATTITUDE_SETPOINT, interfaces.setpoint_from_msg)
    ctl_t, ctls = _series(bag, interfaces.CONTROL, interfaces.wrench_from_msg)
    if not len(odom_t) or not len(sp_t) or not len(ctl_t):
        raise BagError(f'{bag.path}: odom, attitude_setpoint and control must all hold messages')
    period = 1.0 / rate_hz
    loop = InnerLoop(
        make_inner(controller, get_vehicle(vehicle), controller_params, period),
        make_trigger(trigger, trigger_params, period),
    )
    recorded = np.vstack(ctls)
    # Sample times relative to the first command: epoch seconds in float64 would round the
    # inter-event times at the 1e-7 s level.
    t0 = ctl_t[0]
    n = int(np.floor((min(ctl_t[-1], odom_t[-1]) - t0) / period + 1e-9)) + 1
    samples = np.arange(n) * period
    odom_t, sp_t, ctl_t = odom_t - t0, sp_t - t0, ctl_t - t0
    held_replay = np.zeros((len(samples), 4))
    held_recorded = np.zeros((len(samples), 4))
    reasons = np.zeros(len(samples), int)
    for k, t in enumerate(samples):
        i = max(int(np.searchsorted(odom_t, t, side='right')) - 1, 0)
        j = max(int(np.searchsorted(sp_t, t, side='right')) - 1, 0)
        c = max(int(np.searchsorted(ctl_t, t, side='right')) - 1, 0)
        m: Measurement = odom[i]
        sp = sps[j]
        if k == 0:
            loop.reset(m, sp)
        reasons[k] = loop.step(t, m, sp)[0]
        held_replay[k] = loop.held[0]
        held_recorded[k] = recorded[c]
    sends = samples[reasons != 0]
    diff = held_replay - held_recorded
    recorded_gaps = metrics.transmission_metrics(ctl_t)
    return {
        'bag': str(bag.path),
        'controller': controller,
        'trigger': trigger,
        'rate_hz': rate_hz,
        'samples': int(len(samples)),
        'would_send': metrics.transmission_metrics(
            sends, heartbeats=int(np.sum(reasons == HEARTBEAT)), events=int(np.sum(reasons == EVENT))
        ),
        'recorded': {'sent': int(len(ctl_t)), 'mean_inter_event_s': recorded_gaps['mean_inter_event_s']},
        'send_times_s': [float(v) for v in sends],
        'command_difference': {
            'rms': dict(zip(metrics.INPUTS, (float(v) for v in np.sqrt(np.mean(diff**2, axis=0))))),
            'max': dict(zip(metrics.INPUTS, (float(v) for v in np.max(np.abs(diff), axis=0)))),
        },
    }
