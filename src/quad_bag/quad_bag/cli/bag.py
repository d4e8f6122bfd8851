"""``quad bag``: read rosbag2 MCAP bags without a ROS graph (docs/bags.md)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from quad_lab.cli.common import fmt

SUBCOMMANDS = (
    ('info', 'topics, types, counts, duration, rates'),
    ('traffic', 'per topic count, rate and bytes; control split and inter-event times'),
    ('plot', 'PNG figures: position, attitude, control with send instants, inter-event histogram'),
    ('export', 'one CSV per topic'),
    ('repair', 'write a finished copy of an unfinished bag beside it (never over it)'),
    ('compare', 'two bags side by side: counts, reduction, tracking RMS'),
)


def register(sub: Any) -> None:
    bag = sub.add_parser(
        'bag',
        help='read rosbag2 MCAP bags (no ROS graph needed)',
        description='Inspect, count, compare, plot, export and repair bags.',
    )
    bag_sub = bag.add_subparsers(dest='bag_command', metavar='SUBCOMMAND', required=True)
    for name, help_ in SUBCOMMANDS:
        p = bag_sub.add_parser(name, help=help_, description=help_)
        p.add_argument('bag', help='bag folder or .mcap file')
        if name == 'compare':
            p.add_argument('other', help='the second bag (the reduction is of B against A)')
            p.add_argument(
                '--transient',
                type=float,
                default=5.0,
                metavar='S',
                help='steady state starts this long after the first command (default 5)',
            )
        if name in ('plot', 'export'):
            p.add_argument('--out', metavar='DIR', help='new folder for the files (default: BAG_plots / BAG_csv)')
        if name in ('traffic', 'compare', 'plot', 'export'):
            p.add_argument(
                '--vehicle', metavar='NS', help='the vehicle under namespace NS, in a bag of several (info lists them)'
            )
        p.add_argument('--json', action='store_true', help='print one JSON object')
        p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from quad_bag.store import BagError, read_bag

    try:
        if args.bag_command == 'info':
            return _info(args, read_bag(args.bag))
        out, text = _finished_bag_command(args)
    except (BagError, OSError, ValueError) as e:
        print(f'quad: {e}', file=sys.stderr)
        return 2
    print(json.dumps(out) if args.json else text)
    return 0


def _info(args: argparse.Namespace, bag: Any) -> int:
    """info reports what even an unfinished bag holds, and says so on stderr (exit 1)."""
    from quad_bag import report

    out = report.info(bag)
    print(json.dumps(out) if args.json else info_text(out))
    if not bag.complete:
        print(
            f'quad: {bag.mcap_path} is unfinished ({bag.problem or "no summary"}): '
            f'./quad bag repair {args.bag} writes a finished copy',
            file=sys.stderr,
        )
        return 1
    return 0


def _finished_bag_command(args: argparse.Namespace) -> tuple[Any, str]:
    from quad_bag import report
    from quad_bag.store import read_bag, repair

    cmd = args.bag_command
    if cmd == 'repair':
        target = repair(args.bag)
        n = len(read_bag(target).messages)
        return {'repaired': str(target), 'messages': n}, f'wrote a finished copy: {target} ({n} messages)'
    bag = read_bag(args.bag, allow_incomplete=False)
    if args.vehicle:
        bag = report.vehicle_view(bag, args.vehicle)
    if cmd == 'compare':
        other = read_bag(args.other, allow_incomplete=False)
        other = report.vehicle_view(other, args.vehicle) if args.vehicle else other
        out = report.compare(bag, other, args.transient)
        return out, compare_text(out)
    if cmd == 'traffic':
        out = report.traffic(bag)
        return out, traffic_text(out)
    if cmd == 'export':
        out = report.export(bag, Path(args.out or f'{bag.path}_csv'))
    else:
        out = report.plot(bag, Path(args.out or f'{bag.path}_plots'))
    return out, '\n'.join(f'{k}: {f}' for k, f in out.items())


def info_text(i: dict) -> str:
    state = 'finished' if i['complete'] else f'UNFINISHED ({i["problem"] or "no summary"}; ./quad bag repair)'
    rows = [
        f'bag {i["path"]}  ({state})',
        f'file {i["file"]}',
        f'duration {i["duration_s"]:.3f} s, {i["messages"]} messages',
    ]
    if len(i.get('vehicles') or []) > 1:
        rows.append(f'vehicles {", ".join(i["vehicles"])} (--vehicle NS for traffic, compare, plot, export)')
    for t in i['topics']:
        rows.append(f'  {t["name"]:<40} {t["type"]:<45} {t["count"]:>8}  {t["rate_hz"]:8.1f} Hz')
    return '\n'.join(rows)


def traffic_text(tr: dict) -> str:
    rows = [f'bag {tr["path"]}, {tr["duration_s"]:.2f} s']
    for name, t in tr['topics'].items():
        rows.append(f'  {name:<40} {t["count"]:>8} msgs {t["rate_hz"]:8.1f} Hz {t["bytes"]:>10} bytes')
    c = tr['control']
    if c:
        rows.append(
            f'  control: {c["sent"]} sent (trigger {fmt(c["events"])}, heartbeat {fmt(c["heartbeats"])}), '
            f'inter-event min/mean/max {fmt(c["min_inter_event_s"])}/{fmt(c["mean_inter_event_s"])}/'
            f'{fmt(c["max_inter_event_s"])} s'
        )
        modes = c.get('modes') or []
        if len(modes) > 1:
            rows += [
                f'  mode {m["mode"]:<8} {m["from_s"]:8.2f}-{m["to_s"]:.2f} s: '
                f'{m["control"]} control, {m["rate_hz"]:.1f} Hz'
                for m in modes
            ]
    loop = tr.get('attitude_loop')
    if loop and 'samples_missed' in loop:
        rows.append(
            f'  attitude loop: {loop.get("samples")} samples, missed {loop["samples_missed"]}, '
            f'late {loop.get("samples_late")}, '
            f'jitter p50/p99 {loop.get("jitter_p50_us")}/{loop.get("jitter_p99_us")} us'
        )
    return '\n'.join(rows)


def compare_text(c: dict) -> str:
    a, b = c['a'], c['b']

    def row(label: str, x: Any, y: Any) -> str:
        return f'{label:<28}{x:>14}{y:>14}'

    rows = [f'A = {a["bag"]} ({a["mode"]})', f'B = {b["bag"]} ({b["mode"]})', '', row('', 'A', 'B')]
    rows += [row('msgs on ' + t, a['topics'][t]['count'], b['topics'][t]['count']) for t in a['topics']]
    rows.append(row('tracking RMS (m)', fmt(a['tracking'].get('rms_m'), 4), fmt(b['tracking'].get('rms_m'), 4)))
    rows.append(
        row('min inter-event (s)', fmt(a['control']['min_inter_event_s']), fmt(b['control']['min_inter_event_s']))
    )
    rows.append(row('heartbeats', fmt(a['control']['heartbeats']), fmt(b['control']['heartbeats'])))
    rows += ['', f'control messages: B sends {c["reduction_pct"]:.1f} % fewer than A']
    return '\n'.join(rows)
