"""Input storms on wall time: tracking, missed samples and command latency beside a clean flight.

    ./quad python bench/storm.py [--rates 300,1000] [--repeats 3] [--mode periodic] [--out bench/storm.json]

For each rate, --repeats pairs of 12 s demo flights: one clean, one with quad_testkit.faults'
InputStorm (NaN, Inf, huge values, wrong frames and names, stale and future stamps) on
control, attitude_setpoint, odom and reference at RATE messages/s each, from 3 s to 8 s. Per
flight: tracking RMS on the true state, the attitude and position loops' missed samples,
the plant's command latency p99, failsafe engagements, what the nodes dropped. The storm's
target (the flight within 10 % of a clean one): docs/reliability.md.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from run_all import machine

from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import fly
from quad_testkit.faults import InputStorm


def one(mode: str, rate_hz: float | None) -> dict:
    storms = []
    actions = []
    if rate_hz:
        actions = [(3.0, lambda v: storms.append(InputStorm(v.domain, rate_hz, 5.0, False).start()))]
    f = fly(get_scenario('demo'), mode, 12.0, actions=actions)
    sent = storms[0].join(60) if storms else {}
    att, pos, plant = (f.node_stats[k] for k in ('attitude_controller', 'position_controller', 'plant'))
    return {
        'storm_hz': rate_hz or 0,
        'storm_sent': sent,
        'rms_m': f.report['tracking']['rms_m'],
        'attitude_missed_share': att['loop']['missed_share'],
        'position_missed_share': pos['loop']['missed_share'],
        'latency_p99_s': plant['latency_p99_s'],
        'failsafe': {k: v for k, v in att.items() if k.startswith('failsafe_') and isinstance(v, int) and v},
        'motors_off': plant['motors_off'],
        'crashed': plant['crashed'],
        'dropped': {
            'plant': sum(plant['dropped'].values()),
            'attitude': sum(v for k, v in att.items() if k.startswith('dropped_')),
            'position': sum(pos['dropped'].values()),
        },
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--rates', default='300,1000')
    ap.add_argument('--repeats', type=int, default=3)
    ap.add_argument('--mode', default='periodic', choices=('periodic', 'event'))
    ap.add_argument('--out', default=str(Path(__file__).with_name('storm.json')))
    args = ap.parse_args()
    rows = []
    columns = ('storm (msg/s per topic)', 'clean RMS (m)', 'storm RMS (m)', 'ratio', 'attitude missed')
    print('| ' + ' | '.join((*columns, 'latency p99 (ms)', 'failsafes')) + ' |')
    print('|---|---|---|---|---|---|---|')
    for rate in (float(r) for r in args.rates.split(',')):
        for _ in range(args.repeats):
            clean, stormy = one(args.mode, None), one(args.mode, rate)
            rows.append({'clean': clean, 'storm': stormy})
            print(
                f'| {rate:g} | {clean["rms_m"]:.4f} | {stormy["rms_m"]:.4f} | {stormy["rms_m"] / clean["rms_m"]:.2f} | '
                f'{100 * clean["attitude_missed_share"]:.1f} % -> {100 * stormy["attitude_missed_share"]:.1f} % | '
                f'{1e3 * clean["latency_p99_s"]:.1f} -> {1e3 * stormy["latency_p99_s"]:.1f} | '
                f'{stormy["failsafe"] or "none"}{", crashed" if stormy["crashed"] else ""} |',
                flush=True,
            )
    Path(args.out).write_text(json.dumps({'mode': args.mode, 'machine': machine(), 'rows': rows}, indent=1) + '\n')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
