"""What ``./quad bag`` prints: info, traffic, flight metrics, compare, CSV export, plots.

Everything reads the MCAP file alone (no ROS graph); messages are decoded with rclpy's CDR
serializer and scored by the same flight_report as live flights.
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from quad_bag.flight_report import TOPICS, TRANSMISSIONS_TOPIC, flight_report, message_row, transmissions_counters
from quad_bag.store import Bag, BagError, iter_decoded
from quad_core import metrics

DEFAULT_TRANSIENT_S = 5.0


def info(bag: Bag) -> dict[str, Any]:
    span = (bag.end_ns - bag.start_ns) / 1e9
    return {
        'path': str(bag.path),
        'file': str(bag.mcap_path),
        'complete': bag.complete,
        'problem': bag.problem or None,
        'has_metadata': bag.has_metadata,
        'messages': len(bag.messages),
        'duration_s': span,
        'start_ns': bag.start_ns,
        'end_ns': bag.end_ns,
        'vehicles': vehicles(bag),
        'topics': [
            {'name': t.name, 'type': t.type, 'count': t.count, 'rate_hz': t.count / span if span > 0 else 0.0}
            for t in bag.topics.values()
        ],
    }


def vehicles(bag: Bag) -> list[str]:
    """The namespaces of the vehicles in a bag (one per control topic; '' for none)."""
    return sorted(t.removesuffix('/control') for t in bag.topics if t == '/control' or t.endswith('/control'))


def vehicle_view(bag: Bag, namespace: str) -> Bag:
    """The bag as one vehicle's: only its topics (under namespace) and the global ones."""
    ns = '/' + namespace.strip('/')
    known = vehicles(bag)
    if ns not in known:
        raise ValueError(f'no vehicle {ns} in {bag.path} (vehicles: {", ".join(known) or "none"})')
    others = [v for v in known if v != ns and v]
    keep = {
        t: i for t, i in bag.topics.items() if t.startswith(ns + '/') or not any(t.startswith(v + '/') for v in others)
    }
    return dataclasses.replace(bag, topics=keep, messages=[m for m in bag.messages if m.topic in keep])


def find_topic(bag: Bag, relative: str) -> str | None:
    """The bag topic that is `relative` under some namespace ('/uav1/odom' for 'odom')."""
    matches = sorted(t for t in bag.topics if t == '/' + relative or t.endswith('/' + relative))
    return matches[0] if matches else None


def _transmissions(bag: Bag) -> dict[str, int]:
    topic = find_topic(bag, TRANSMISSIONS_TOPIC)
    last: dict[str, int] = {}
    if topic:
        for _, msg in iter_decoded(bag, topic):
            last = transmissions_counters(msg)
    return last


def mode_segments(bag: Bag, control_topic: str) -> list[dict[str, Any]]:
    """The attitude loop's mode over the bag (the ``mode`` key of its transmissions, published at
    once on a live switch) and the control rate within each stretch; bag log times (s from the
    bag's start). Empty when the bag has no mode (recorded before it was published)."""
    topic = find_topic(bag, TRANSMISSIONS_TOPIC)
    changes: list[tuple[float, str]] = []
    for record, msg in iter_decoded(bag, topic) if topic else ():
        mode = next((kv.value for kv in msg.values if kv.key == 'mode'), None)
        if mode is not None and (not changes or changes[-1][1] != mode):
            changes.append(((record.log_ns - bag.start_ns) / 1e9, mode))
    if not changes:
        return []
    arrivals = np.array([(m.log_ns - bag.start_ns) / 1e9 for m in bag.of(control_topic)])
    span = (bag.end_ns - bag.start_ns) / 1e9
    bounds = [0.0] + [t for t, _ in changes[1:]] + [span]
    out = []
    for (_, mode), lo, hi in zip(changes, bounds[:-1], bounds[1:]):
        n = int(np.sum((arrivals >= lo) & (arrivals < hi)))
        out.append({'mode': mode, 'from_s': lo, 'to_s': hi, 'control': n, 'rate_hz': n / (hi - lo) if hi > lo else 0.0})
    return out


def flight_data(bag: Bag) -> dict[str, tuple]:
    """Per vehicle topic the monitor's table layout, from the bag (log time = arrival)."""
    out = {}
    for rel in TOPICS:
        topic = find_topic(bag, rel)
        arrival, stamp, values = [], [], []
        if topic:
            for rec, msg in iter_decoded(bag, topic):
                row = message_row(rel, msg)
                if row is not None:
                    arrival.append(rec.log_ns / 1e9)
                    stamp.append(row[0])
                    values.append(row[1])
        a = np.array(arrival)
        out[rel] = (a, a, np.array(stamp), np.array(values) if values else np.zeros((0, 4)))
    return out


def flight(bag: Bag, transient_s: float = DEFAULT_TRANSIENT_S, start_s: float | None = None) -> dict[str, Any]:
    """The flight metrics of ``./quad fly`` from a recorded flight.

    Window: from the first control message (or start_s, a log time, if later: the instant the
    plant took its first command) to the last reference message (the runner stops the attitude
    loop, then the position loop), or the last control message if it was logged later: on
    synchronous time log times are the recorder's clock, which can lag the stamps by a sample."""
    data = flight_data(bag)
    ctl = data['control'][0]
    ref = data['reference'][0]
    if len(ctl) == 0:
        raise BagError(f'{bag.path}: no control messages: not a recorded flight')
    t_start = max(float(ctl[0]), start_s if start_s is not None else -float('inf'))
    t_end = float(max(ref[-1], ctl[-1])) if len(ref) and ref[-1] > t_start else float(bag.end_ns / 1e9)
    tx = _transmissions(bag)
    mode = 'periodic' if tx and tx.get('sent') == tx.get('samples') else ('event' if tx else 'unknown')
    report = flight_report(data, tx, transient_s, mode, t_start, t_end)
    report['bag'] = str(bag.path)
    return report


# The attitude loop's own sampling counters, as it published them on ~/transmissions.
LOOP_COUNTERS = ('samples', 'samples_missed', 'samples_late', 'jitter_p50_us', 'jitter_p99_us')


def traffic(bag: Bag) -> dict[str, Any]:
    """Per topic count, mean rate and bytes; for control the split into trigger sends and
    heartbeats (the sender's counters recorded in the bag) and inter-event times (stamps)."""
    span = (bag.end_ns - bag.start_ns) / 1e9
    topics = {
        t.name: {'count': t.count, 'rate_hz': t.count / span if span > 0 else 0.0, 'bytes': t.bytes}
        for t in bag.topics.values()
    }
    out: dict[str, Any] = {'path': str(bag.path), 'duration_s': span, 'topics': topics, 'control': None}
    topic = find_topic(bag, 'control')
    if topic:
        stamps = [row[0] for _, msg in iter_decoded(bag, topic) if (row := message_row('control', msg))]
        tx = _transmissions(bag)
        out['control'] = metrics.transmission_metrics(
            np.array(stamps), heartbeats=tx.get('heartbeats'), events=tx.get('events')
        )
        out['control']['topic'] = topic
        out['control']['modes'] = mode_segments(bag, topic)
        out['attitude_loop'] = {k: tx[k] for k in LOOP_COUNTERS if k in tx} or None
    return out


def compare(a: Bag, b: Bag, transient_s: float = DEFAULT_TRANSIENT_S) -> dict[str, Any]:
    fa, fb = flight(a, transient_s), flight(b, transient_s)
    return {
        'a': fa,
        'b': fb,
        'reduction_pct': metrics.reduction_pct(fa['topics']['control']['count'], fb['topics']['control']['count']),
    }


def _flatten(prefix: str, value: Any, out: dict[str, Any]) -> None:
    if hasattr(value, 'get_fields_and_field_types'):
        for name in value.get_fields_and_field_types():
            _flatten(f'{prefix}.{name}' if prefix else name, getattr(value, name), out)
    elif isinstance(value, (list, tuple, np.ndarray)) or type(value).__name__ == 'array':
        items = list(value)
        if items and hasattr(items[0], 'get_fields_and_field_types'):
            for i, item in enumerate(items):
                _flatten(f'{prefix}[{i}]', item, out)
        else:
            out[prefix] = ' '.join(str(v) for v in items)
    else:
        out[prefix] = value


def _new_dir(path: Path) -> Path:
    if path.exists():
        raise BagError(f'{path} already exists; give another --out (nothing is overwritten)')
    path.mkdir(parents=True)
    return path


def export(bag: Bag, out_dir: Path) -> dict[str, str]:
    """One CSV per topic: log_time_ns, publish_time_ns, then every field flattened."""
    out_dir = _new_dir(Path(out_dir))
    written = {}
    for topic in bag.topics:
        rows = []
        for rec, msg in iter_decoded(bag, topic):
            row = {'log_time_ns': rec.log_ns, 'publish_time_ns': rec.publish_ns}
            _flatten('', msg, row)
            rows.append(row)
        name = topic.strip('/').replace('/', '__') + '.csv'
        with open(out_dir / name, 'w', newline='') as fh:
            fields = list(rows[0]) if rows else ['log_time_ns', 'publish_time_ns']
            w = csv.DictWriter(fh, fieldnames=fields, extrasaction='ignore')
            w.writeheader()
            w.writerows(rows)
        written[topic] = str(out_dir / name)
    return written


def plot(bag: Bag, out_dir: Path) -> dict[str, str]:
    """PNG figures: position vs reference, attitude vs setpoint, control with its send instants,
    and a histogram of the inter-event times."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    data = flight_data(bag)
    if len(data['odom'][0]) == 0:
        raise BagError(f'{bag.path}: no odometry to plot')
    out_dir = _new_dir(Path(out_dir))
    t0 = data['control'][0][0] if len(data['control'][0]) else data['odom'][0][0]
    files = {}
    odom_t, odom = data['odom'][2] - t0, data['odom'][3]
    ref_t, ref = data['reference'][2] - t0, data['reference'][3]
    sp_t, sp = data['attitude_setpoint'][2] - t0, data['attitude_setpoint'][3]
    ctl_t, ctl = data['control'][2] - t0, data['control'][3]

    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for k, name in enumerate('xyz'):
        axes[k].plot(odom_t, odom[:, k], label='odom')
        if len(ref):
            axes[k].plot(ref_t, ref[:, k], '--', label='reference')
        axes[k].set_ylabel(f'{name} (m)')
    axes[0].legend(loc='upper right')
    axes[-1].set_xlabel('time since the first command (s)')
    fig.suptitle(f'position: {bag.path.name}')
    files['position'] = _save(fig, out_dir / 'position.png')

    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for k, name in enumerate(('roll', 'pitch', 'yaw')):
        axes[k].plot(odom_t, np.degrees(odom[:, 3 + k]), label='odom')
        if len(sp):
            axes[k].step(sp_t, np.degrees(sp[:, k]), where='post', label='setpoint')
        axes[k].set_ylabel(f'{name} (deg)')
    axes[0].legend(loc='upper right')
    axes[-1].set_xlabel('time since the first command (s)')
    fig.suptitle(f'attitude: {bag.path.name}')
    files['attitude'] = _save(fig, out_dir / 'attitude.png')

    fig, axes = plt.subplots(4, 1, figsize=(9, 8), sharex=True)
    for k, name in enumerate(('thrust (N)', 'tau_x (N m)', 'tau_y (N m)', 'tau_z (N m)')):
        if len(ctl):
            axes[k].step(ctl_t, ctl[:, k], where='post')
            axes[k].plot(ctl_t, ctl[:, k], '.', markersize=3, label='sent')
        axes[k].set_ylabel(name)
    axes[0].legend(loc='upper right')
    axes[-1].set_xlabel('time since the first command (s)')
    fig.suptitle(f'control held by the plant, dots = transmissions ({len(ctl)}): {bag.path.name}')
    files['control'] = _save(fig, out_dir / 'control.png')

    fig, ax = plt.subplots(figsize=(7, 4))
    gaps = np.diff(ctl_t) if len(ctl_t) > 1 else np.zeros(0)
    ax.hist(gaps * 1e3, bins=50)
    ax.set_xlabel('inter-event time (ms)')
    ax.set_ylabel('transmissions')
    ax.set_title(f'inter-event times of control ({len(gaps)} gaps)')
    files['inter_event'] = _save(fig, out_dir / 'inter_event.png')
    return files


def _save(fig: Any, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return str(path)
