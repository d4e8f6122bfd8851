"""``quad fly``: the nodes as separate processes over real ROS 2 topics."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from .common import add_command, add_scenario_options, flight_text, positive_float, scenario_from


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
        help='the three nodes in one process with one executor (composition; ros2 run quad_bringup vehicle)',
    )
    p.add_argument('--namespace', default='', metavar='NS', help='push the whole vehicle into namespace NS')
    p.add_argument('--record', metavar='DIR', help='record the flight into the bag folder DIR (must not exist)')


def run(args: argparse.Namespace) -> int:
    from ..graph import fly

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
    rtf = None if args.wall_clock else args.rtf if args.rtf is not None else s.graph_rtf
    if not args.json:
        clock = f'simulated time at {rtf:g} x real time' if rtf else 'wall time'
        clock = 'synchronous simulated time' if args.sync else clock
        print(f'flying {s.name} in {args.mode} mode for {duration:g} s over ROS 2 on {clock} ...', file=sys.stderr)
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
    )
    print(json.dumps(flight.report) if args.json else flight_text(flight.report))
    for line in missed_sample_warnings(flight.report):
        print(f'quad: warning: {line}', file=sys.stderr)
    return 0 if all(c == 0 for c in flight.exit_codes.values()) else 1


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
