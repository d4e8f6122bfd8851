"""Re-drive an attitude controller and trigger from a recorded flight, open loop.

The recorded odometry and setpoints are fed to the inner controller at its sampling rate; its
trigger decides what it would have sent. Reports how many messages, when, and how far the
command the plant would have held differs from the one it really held. This is how a trigger
threshold is tuned on one periodic flight without flying again (open loop: the vehicle does not
react to the replayed commands, so it shows the trigger's cost in command error, not in
tracking).

Which inputs each sample sees (``alignment`` in the result): with a command at every sample
stamped at its sampling instant (the attitude node's ``command_stamp:=sample``, its default),
each command's stamp is a sample, which takes the latest odometry and setpoint logged before it;
with commands stamped by the odometry they came from (``command_stamp:=odom``), each odometry
message is a sample. The replayed command then equals the recorded one up to which of two
messages arrived first. Otherwise (an event-triggered bag stamped at sampling) samples fall on
a grid at the sampling rate from the first command, by log time.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from quad_attitude_ctl.core.base import make_inner
from quad_attitude_ctl.core.inner_loop import InnerLoop
from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, make_trigger
from quad_bag.report import find_topic
from quad_bag.store import Bag, BagError, iter_decoded
from quad_core import metrics
from quad_core.state import Measurement
from quad_core.vehicles import get_vehicle
from quad_msgs_util import interfaces


def _series(bag: Bag, rel: str, convert: Any) -> tuple[np.ndarray, np.ndarray, list]:
    """(log times s, header stamps ns, converted messages) of a topic's valid messages."""
    topic = find_topic(bag, rel)
    if topic is None:
        raise BagError(f'{bag.path}: no {rel} topic: replay needs odom, attitude_setpoint and control')
    t, stamps, rows = [], [], []
    for rec, msg in iter_decoded(bag, topic):
        v = convert(msg)
        if v is not None:
            t.append(rec.log_ns / 1e9)
            stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
            rows.append(v)
    return np.array(t), np.array(stamps, np.int64), rows


def _latest(times: np.ndarray, t: float) -> int:
    """Index of the last of the sorted times at or before t (0 before the first)."""
    return max(int(np.searchsorted(times, t, side='right')) - 1, 0)


def _regular(ns: np.ndarray, period: float) -> bool:
    """The stamps come once per period (the loop sent, or the plant published, every sample)."""
    return len(ns) > 2 and abs(np.median(np.diff(ns)) / 1e9 - period) <= 0.05 * period


def _plan(odom: tuple, ctl: tuple, sp_t: np.ndarray, period: float) -> tuple[str, list, list]:
    """Per sample (odometry index, sample time, setpoint index) and the recorded command held
    then, sample times relative to the first command; and which alignment made them. Samples
    before the bag holds both an odometry and a setpoint are left out (the live loop had inputs
    there that the recorder had not yet subscribed to)."""
    alignment, samples = _samples(odom, ctl, period)
    ready = max(odom[0][0], sp_t[0])
    kept = [(i, t, logged, c) for i, t, logged, c in samples if logged >= ready]
    return alignment, [(i, t, _latest(sp_t, logged)) for i, t, logged, _ in kept], [c for *_, c in kept]


def _samples(odom: tuple, ctl: tuple, period: float) -> tuple[str, list]:
    """(odometry index, sample time from the first command, log time the inputs are read at,
    index of the recorded command held) per sample."""
    (odom_t, odom_ns, _), (ctl_t, ctl_ns, _) = odom, ctl
    t0, ns0 = ctl_t[0], int(ctl_ns[0])
    index = {int(ns): i for i, ns in enumerate(odom_ns)}
    if _regular(odom_ns, period) and np.mean([int(ns) in index for ns in ctl_ns]) >= 0.95:
        # command_stamp:=odom: a command names the odometry it came from; every odometry message
        # was a sample, and the setpoint is the one logged before that sample's command.
        sent_at = {int(ns): t for ns, t in zip(ctl_ns, ctl_t)}
        return 'odom_stamps', [
            (i, (int(ns) - ns0) / 1e9, sent_at.get(int(ns), odom_t[i]), _latest(ctl_ns, int(ns)))
            for i, ns in enumerate(odom_ns)
            if ns >= ns0
        ]
    if _regular(ctl_ns, period) and len(ctl_ns) >= 0.95 * ((ctl_ns[-1] - ns0) / 1e9 / period + 1):
        # command_stamp:=sample and a command at every sample: each command's stamp is the
        # instant the loop sampled the latest odometry and setpoint it had received. That
        # instant in log time: the stamp plus the quickest any command reached the recorder
        # (the first command alone may have come late, and would shift every sample).
        lag = np.min((ctl_t - t0) - (ctl_ns - ns0) / 1e9)
        sampled = t0 + lag + (ctl_ns - ns0) / 1e9
        return 'sample_stamps', [
            (_latest(odom_t, w), (int(ns) - ns0) / 1e9, w, k) for k, (ns, w) in enumerate(zip(ctl_ns, sampled))
        ]
    n = int(np.floor((min(ctl_t[-1], odom_t[-1]) - t0) / period + 1e-9)) + 1
    grid = t0 + np.arange(n) * period
    return 'log_time', [(_latest(odom_t, w), w - t0, w, _latest(ctl_t, w)) for w in grid]


def replay(
    bag: Bag,
    controller: str,
    trigger: str,
    vehicle: str = 'paper002',
    rate_hz: float = 100.0,
    controller_params: dict | None = None,
    trigger_params: dict | None = None,
) -> dict[str, Any]:
    odom = _series(bag, interfaces.ODOM, interfaces.odom_from_msg)
    sp_t, _, sps = _series(bag, interfaces.ATTITUDE_SETPOINT, interfaces.setpoint_from_msg)
    ctl = _series(bag, interfaces.CONTROL, interfaces.wrench_from_msg)
    if not len(odom[0]) or not len(sp_t) or not len(ctl[0]):
        raise BagError(f'{bag.path}: odom, attitude_setpoint and control must all hold messages')
    period = 1.0 / rate_hz
    loop = InnerLoop(
        make_inner(controller, get_vehicle(vehicle), controller_params, period),
        make_trigger(trigger, trigger_params, period),
    )
    recorded = np.vstack(ctl[2])
    alignment, plan, held_index = _plan(odom, ctl, sp_t, period)
    # Times relative to the first command: epoch seconds in float64 would round the
    # inter-event times at the 1e-7 s level.
    samples = np.array([t for _, t, _ in plan])
    held_replay = np.zeros((len(plan), 4))
    reasons = np.zeros(len(plan), int)
    for k, (i, t, j) in enumerate(plan):
        m: Measurement = odom[2][i]
        if k == 0:
            loop.reset(m, sps[j])
        reasons[k] = loop.step(t, m, sps[j])[0]
        held_replay[k] = loop.held[0]
    sends = samples[reasons != 0]
    diff = held_replay - recorded[held_index]
    recorded_gaps = metrics.transmission_metrics(ctl[0] - ctl[0][0])
    return {
        'bag': str(bag.path),
        'controller': controller,
        'trigger': trigger,
        'rate_hz': rate_hz,
        'alignment': alignment,
        'samples': int(len(samples)),
        'would_send': metrics.transmission_metrics(
            sends, heartbeats=int(np.sum(reasons == HEARTBEAT)), events=int(np.sum(reasons == EVENT))
        ),
        'recorded': {'sent': int(len(ctl[0])), 'mean_inter_event_s': recorded_gaps['mean_inter_event_s']},
        'send_times_s': [float(v) for v in sends],
        'command_difference': {
            # Samples whose replayed command equals the recorded one (to 1e-9 in every input).
            'identical_samples': int(np.sum(np.all(np.abs(diff) <= 1e-9, axis=1))),
            'rms': dict(zip(metrics.INPUTS, (float(v) for v in np.sqrt(np.mean(diff**2, axis=0))))),
            'max': dict(zip(metrics.INPUTS, (float(v) for v in np.max(np.abs(diff), axis=0)))),
        },
    }
