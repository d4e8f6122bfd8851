"""How many vehicles at 100 Hz keep real time on this machine (./quad fly --vehicles N).

    ./quad python bench/fleet.py [--max 6] [--seconds 10] [--mode periodic] [--out bench/fleet.json]

For N = 1, 2, ... the demo cascade N times on one domain and the wall clock (three processes per
vehicle, 100 Hz attitude loops, 50 Hz position loops, 1 kHz physics), each vehicle's share of
missed attitude and position samples from the loops' own counters. A count keeps real time when
no vehicle misses more than 1 % of its attitude samples; the bench stops after the first count
that does not (or at --max).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

from quad_lab.core.scenarios import get_scenario
from quad_runner.fleet import fly_fleet

KEEPS_UP = 0.01


def one(n: int, seconds: float, mode: str) -> dict:
    f = fly_fleet(get_scenario('demo'), mode, seconds, n)
    rows = {}
    for ns in f.namespaces:
        loops = {
            k: (f.node_stats[ns].get(k) or {}).get('loop') or {} for k in ('attitude_controller', 'position_controller')
        }
        rows[ns] = {
            'attitude_missed_share': loops['attitude_controller'].get('missed_share'),
            'position_missed_share': loops['position_controller'].get('missed_share'),
            'attitude_samples': loops['attitude_controller'].get('samples'),
            'plant_rtf': (f.node_stats[ns].get('plant') or {}).get('rtf'),
        }
    worst = max((r['attitude_missed_share'] or 0.0) for r in rows.values())
    return {'vehicles': n, 'worst_attitude_missed_share': worst, 'keeps_up': worst <= KEEPS_UP, 'per_vehicle': rows}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--max', type=int, default=6)
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--mode', default='periodic', choices=('periodic', 'event'))
    ap.add_argument('--out', default=str(Path(__file__).with_name('fleet.json')))
    args = ap.parse_args()
    results = []
    print('| vehicles | worst attitude missed | worst position missed | plant RTF (min) | keeps real time |')
    print('|---|---|---|---|---|')
    for n in range(1, args.max + 1):
        r = one(n, args.seconds, args.mode)
        results.append(r)
        pos = max((v['position_missed_share'] or 0.0) for v in r['per_vehicle'].values())
        rtf = min((v['plant_rtf'] or 0.0) for v in r['per_vehicle'].values())
        print(
            f'| {n} | {100 * r["worst_attitude_missed_share"]:.2f} % | {100 * pos:.2f} % | {rtf:.3f} | '
            f'{"yes" if r["keeps_up"] else "no"} |',
            flush=True,
        )
        if not r['keeps_up']:
            break
    machine = {'cpus': os.cpu_count(), 'python': platform.python_version(), 'processor': platform.processor()}
    Path(args.out).write_text(
        json.dumps({'mode': args.mode, 'seconds': args.seconds, 'machine': machine, 'runs': results}, indent=1)
    )
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
