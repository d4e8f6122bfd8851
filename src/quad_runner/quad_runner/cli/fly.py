"""``quad fly``: the nodes as separate processes over real ROS 2 topics."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from quad_lab.cli.common import add_command, add_scenario_options, flight_text, positive_float, scenario_from


def register(sub: Any) -> None:
    p = add_command(
        sub,
        'fly',
        'fly a scenario over real ROS 2 topics',
        run,
        'Start plant, position_controller and attitude_controller as separate processes on a '
        'fresh ROS_DOMAIN_ID (localhost only), fly, stop them with SIGINT, and report what '
        'crossed the topics.',
    )
    add_scenario_options(p)
    p.add_argument('--workdir', help='keep parameter file, node logs and stats here (default: a temp dir)')
    p.add_argument(
        '--rtf',
        type=positive_float,
        metavar='F',
        help='run on simulated time (use_sim_time), the plant publishing /clock at F x real time '
        "(default: the scenario's; the 1 kHz paper scenarios fly at 0.25)",
    )
    p.add_argument(
        '--sync',
        action='store_true',
        help='synchronous simulated time: the plant advances when every due loop has finished its sample, '
        'as fast as the nodes go; the flight is then the headless run, sample for sample',
    )
    p.add_argument(
        '--wall-clock',
        action='store_true',
        help="fly on wall time even where the scenario flies on simulated time (the 1 kHz papers' 0.25 x)",
    )
    p.add_argument(
        '--one-process',
        action='store_true',
        help='the three nodes in one process with one executor (composition; ros2 run quad_cascade vehicle)',
    )
    p.add_argument('--namespace', default='', metavar='NS', help='push the whole vehicle into namespace NS')
    p.add_argument('--record', metavar='DIR', help='record the flight into the bag folder DIR (must not exist)')
    p.add_argument(
        '--vehicles',
        type=int,
        default=1,
        metavar='N',
        help='N namespaced cascades /uav1.. /uavN on one domain and the wall clock, one recorder for all',
    )
    p.add_argument(
        '--spacing',
        type=positive_float,
        default=2.0,
        metavar='M',
        help='with --vehicles: vehicle k starts and flies its reference M x (k - 1) m along x (default 2)',
    )


def run(args: argparse.Namespace) -> int:
    from quad_lab.progress import RunsProgress
    from quad_runner.graph import fly

    clocks = [
        flag
        for flag, on in (('--rtf', args.rtf is not None), ('--sync', args.sync), ('--wall-clock', args.wall_clock))
        if on
    ]
    if len(clocks) > 1:
        print(f'quad fly: {" and ".join(clocks)} exclude each other (one clock per flight)', file=sys.stderr)
        return 2
    s = scenario_from(args)
    duration = args.duration if args.duration is not None else s.duration_s
    if args.vehicles != 1:
        return run_fleet(args, s, duration)
    rtf = None if args.wall_clock else args.rtf if args.rtf is not None else s.graph_rtf
    if not args.json:
        clock = f'simulated time at {rtf:g} x real time' if rtf else 'wall time'
        clock = 'synchronous simulated time' if args.sync else clock
        print(f'flying {s.name} in {args.mode} mode for {duration:g} s over ROS 2 on {clock} ...', file=sys.stderr)
    with RunsProgress(duration, 's', 'flight', False if args.json else None) as bar:
        flight = fly(
            s,
            args.mode,
            duration,
            workdir=args.workdir,
            rtf=rtf,
            namespace=args.namespace,
            record=args.record,
            sync=args.sync,
            one_process=args.one_process,
            progress=bar.fraction,
        )
    print(json.dumps(flight.report) if args.json else flight_text(flight.report))
    for line in missed_sample_warnings(flight.report):
        print(f'quad: warning: {line}', file=sys.stderr)
    return 0 if all(c == 0 for c in flight.exit_codes.values()) else 1


def run_fleet(args: argparse.Namespace, s: Any, duration: float) -> int:
    from quad_runner.fleet import fly_fleet

    clashes = [f for f, on in (('--sync', args.sync), ('--rtf', args.rtf), ('--one-process', args.one_process)) if on]
    clashes += ['--namespace'] if args.namespace else []
    if args.vehicles < 1 or clashes or (s.graph_rtf and not args.wall_clock):
        why = (
            f'--vehicles {args.vehicles}: at least 1'
            if args.vehicles < 1
            else f'--vehicles flies on the wall clock under /uav1.. and excludes {", ".join(clashes)}'
            if clashes
            else f'--vehicles flies on the wall clock; {s.name} flies on simulated time (add --wall-clock to insist)'
        )
        print(f'quad fly: {why}', file=sys.stderr)
        return 2
    if not args.json:
        print(
            f'flying {args.vehicles} x {s.name} in {args.mode} mode for {duration:g} s on wall time ...',
            file=sys.stderr,
        )
    flight = fly_fleet(s, args.mode, duration, args.vehicles, args.workdir, args.record, args.spacing)
    out = fleet_report(flight)
    print(json.dumps(out) if args.json else fleet_text(out))
    for ns, v in out['vehicles'].items():
        for line in missed_sample_warnings({'loops': v['loops']}):
            print(f'quad: warning: {ns}: {line}', file=sys.stderr)
    return 0 if all(c == 0 for c in flight.exit_codes.values()) else 1


def fleet_report(flight: Any) -> dict[str, Any]:
    """Per vehicle: its loops' counters and, with a bag, its traffic and tracking from the bag."""
    vehicles = {}
    bag = None
    if flight.bag is not None:
        from quad_bag.store import read_bag

        bag = read_bag(flight.bag)
    for ns in flight.namespaces:
        stats = flight.node_stats[ns]
        att = stats.get('attitude_controller') or {}
        v = {
            'control_sent': att.get('sent'),
            'loops': {n: (stats.get(n) or {}).get('loop') for n in ('position_controller', 'attitude_controller')},
            'plant_state': (stats.get('plant') or {}).get('state'),
        }
        if bag is not None:
            from quad_bag import report

            f = report.flight(report.vehicle_view(bag, ns))
            v['tracking_rms_m'] = f['tracking'].get('rms_m')
            v['bag_control'] = f['topics']['control']['count']
        vehicles[ns] = v
    return {'vehicles': vehicles, 'exit_codes': flight.exit_codes, 'bag': str(flight.bag) if flight.bag else None}


def fleet_text(out: dict[str, Any]) -> str:
    rows = []
    for ns, v in out['vehicles'].items():
        att = v['loops'].get('attitude_controller') or {}
        line = f'{ns}: control sent {v["control_sent"]}, attitude samples {att.get("samples")}'
        line += f' (missed {att.get("missed")}), plant {v["plant_state"]}'
        if 'tracking_rms_m' in v:
            line += f', tracking rms {v["tracking_rms_m"]:.4f} m (bag: {v["bag_control"]} control)'
        rows.append(line)
    if out['bag']:
        rows.append(f'bag {out["bag"]}: ./quad bag traffic {out["bag"]} --vehicle /uav1')
    return '\n'.join(rows)


MISSED_WARNING_SHARE = 0.01


def missed_sample_warnings(report: dict[str, Any]) -> list[str]:
    """One line per loop that missed more than 1 % of its sampling instants."""
    lines = []
    for name, loop in (report.get('loops') or {}).items():
        if loop and loop['missed_share'] > MISSED_WARNING_SHARE:
            due = loop['samples'] + loop['missed']
            lines.append(
                f'{name} missed {100 * loop["missed_share"]:.1f} % of its samples ({loop["missed"]} of {due}): '
                'the machine did not keep up, so this flight is not the experiment it claims to be'
            )
    return lines
