"""``quad demo`` (``make demo``): periodic and event flights recorded to bags, compared from the bags."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from quad_lab.cli.common import MODES, add_command, add_scenario_options, fmt, scenario_from


def register(sub: Any) -> None:
    p = add_command(
        sub,
        'demo',
        'fly periodic then event mode, record both, compare the bags',
        run,
        'Fly the scenario over ROS 2 twice, attitude loop periodic then event-triggered, record '
        'each flight to a bag, and print from the two bags: messages per topic, the reduction on '
        'control, tracking RMS and inter-event times.',
    )
    add_scenario_options(p, mode=False)
    p.add_argument('--out', metavar='DIR', help='new folder for the two bags (default: out/demo_<time>)')
    p.add_argument(
        '--sync',
        action='store_true',
        help='both flights on synchronous simulated time: each is then the headless run of the '
        'scenario, sample for sample, whatever the machine (default: wall time)',
    )


def demo_table(periodic: dict[str, Any], event: dict[str, Any]) -> str:
    """The two flights side by side, and the saving of event mode."""

    def row(label: str, a: Any, b: Any, spec: str = '>14') -> str:
        return f'{label:<28}{a:{spec}}{b:{spec}}'

    p, e = periodic, event
    rows = [row('', 'periodic', 'event')]
    rows += [row('msgs on ' + t, p['topics'][t]['count'], e['topics'][t]['count']) for t in p['topics']]
    rows.append(
        row('control rate (Hz)', p['topics']['control']['rate_hz'], e['topics']['control']['rate_hz'], '>14.1f')
    )
    rows.append(row('  of which heartbeats', fmt(p['control']['heartbeats']), fmt(e['control']['heartbeats'])))
    rows.append(row('tracking RMS (m)', p['tracking']['rms_m'], e['tracking']['rms_m'], '>14.4f'))
    rows.append(row('tracking max (m)', p['tracking']['max_m'], e['tracking']['max_m'], '>14.4f'))
    for key, label in (('min_inter_event_s', 'min inter-event (s)'), ('mean_inter_event_s', 'mean inter-event (s)')):
        rows.append(row(label, fmt(p['control'][key]), fmt(e['control'][key])))
    rows.append(row('real-time factor', fmt(p['rtf']), fmt(e['rtf'])))
    red = _reduction_pct(p['control']['sent'], e['control']['sent'])
    ratio = e['tracking']['rms_m'] / p['tracking']['rms_m'] if p['tracking']['rms_m'] else float('nan')
    rows += ['', f'control messages saved by event mode: {red:.1f} %   (tracking RMS ratio event/periodic {ratio:.2f})']
    return '\n'.join(rows)


def report_failed_nodes(mode: str, flight: Any) -> bool:
    """True if every node of the flight exited 0; otherwise each failed one, its code and the
    end of its log, on stderr (the bags are still read: the table is printed regardless)."""
    failed = flight.failed_nodes()
    if failed:
        print(f'quad demo: {mode} flight: {failed}', file=sys.stderr)
    return not failed


def _reduction_pct(periodic_count: int, event_count: int) -> float:
    # Imported here: quad_core.metrics loads the compiled kernels (0.8 s), and every ./quad
    # command, --help included, imports this module to register it (docs/results.md, start-up).
    from quad_core.metrics import reduction_pct

    return reduction_pct(periodic_count, event_count)


def run(args: argparse.Namespace) -> int:
    import time
    from pathlib import Path

    from quad_bag.report import flight as bag_flight
    from quad_bag.store import read_bag
    from quad_lab.progress import RunsProgress
    from quad_runner.graph import fly, recorder_missed

    s = scenario_from(args)
    duration = args.duration if args.duration is not None else s.duration_s
    out = Path(args.out or time.strftime('out/demo_%Y%m%d_%H%M%S'))
    if out.exists():
        print(f'quad: {out} already exists (nothing is overwritten)', file=sys.stderr)
        return 2
    results, codes_ok = {}, True
    for mode in MODES:
        if not args.json:
            clock = 'synchronous simulated time' if args.sync else 'wall time'
            print(
                f'[demo] flying {s.name} over ROS 2 on {clock}, attitude loop {mode}, {duration:g} s, '
                f'recording {out / mode} ...',
                file=sys.stderr,
            )
        with RunsProgress(duration, 's', f'{mode} flight', False if args.json else None) as bar:
            flight = fly(s, mode, duration, record=out / mode, sync=args.sync, progress=bar.fraction)
        codes_ok &= report_failed_nodes(mode, flight)
        results[mode] = bag_flight(read_bag(out / mode, allow_incomplete=False), s.transient_s)
        results[mode].update(scenario=s.name, mode=mode)
        # Commands sent while the machine starved the recorder are in no bag, but it counts them.
        results[mode]['control']['recorder_missed'] = recorder_missed(flight.node_stats, '/control')
    if args.json:
        red = _reduction_pct(results['periodic']['control']['sent'], results['event']['control']['sent'])
        print(json.dumps({**results, 'reduction_pct': red, 'bags': {m: str(out / m) for m in MODES}}))
    else:
        print(f'\nscenario {s.name}: {s.description}\n')
        print(demo_table(results['periodic'], results['event']))
        print(
            f'\nfrom the bags {out / "periodic"} and {out / "event"} '
            f'(./quad bag compare {out / "periodic"} {out / "event"})'
        )
    return 0 if codes_ok else 1
