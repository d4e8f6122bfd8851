"""Synchronous time and the 1 kHz loop, each next to the transport floor measured in the same run.

    ./quad python bench/sync.py [--out bench/sync.json]

1. A back-to-back ping-pong (bench/pingpong.py --back-to-back): Odometry out, WrenchStamped back,
   the nodes' executor and QoS, the next ping sent from the callback of the answer. Its round
   trip is the floor of one synchronous instant; its one-way time the floor of a command's trip.
2. Paper 001 on synchronous time (1 kHz inner, 100 Hz outer): wall time per 1 ms instant, as a
   ratio to that round trip (target <= 3). The demo (100 Hz) on synchronous time: its real-time
   factor (target >= 10).
3. Paper 001 on wall time, separate processes and one process (composition): the share of the
   1 kHz attitude loop's samples missed (target <= 1 % in at least one configuration).
4. The sample-to-plant latency of a wall-clock demo (the attitude node stamps each command with
   its sampling instant; the plant measures arrival minus stamp): p99 as a ratio to the
   ping-pong's one-way p99 (target <= 2).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import fly

HERE = Path(__file__).resolve().parent


def pingpong(seconds: float) -> dict:
    out = subprocess.run(
        [sys.executable, str(HERE / 'pingpong.py'), '--back-to-back', '--seconds', str(seconds)],
        capture_output=True,
        text=True,
        timeout=seconds + 120,
    )
    if out.returncode:
        raise SystemExit(out.stderr)
    return json.loads(out.stdout.strip().splitlines()[-1])


def sync_cost(name: str, seconds: float, one_process: bool = False) -> dict:
    s = get_scenario(name)
    t0 = time.monotonic()
    f = fly(s, 'periodic', seconds, sync=True, one_process=one_process)
    wall = time.monotonic() - t0
    rtf = f.report['plant_rtf']
    instants = f.report['sync']['instants']
    return {
        'scenario': name,
        'one_process': one_process,
        'sim_s': seconds,
        'instants': instants,
        'rtf': rtf,
        'wall_per_instant_s': seconds / rtf / instants if rtf else None,
        'wall_total_s': wall,
    }


def wall_clock(name: str, seconds: float, one_process: bool) -> dict:
    f = fly(get_scenario(name), 'periodic', seconds, rtf=None, one_process=one_process)
    loops = f.report['loops']
    return {
        'scenario': name,
        'one_process': one_process,
        'attitude_missed_share': loops['attitude_controller']['missed_share'],
        'position_missed_share': loops['position_controller']['missed_share'],
        'attitude_jitter_p99_s': loops['attitude_controller']['jitter_p99_s'],
        'latency_p50_s': f.report['latency_s']['p50'],
        'latency_p99_s': f.report['latency_s']['p99'],
        'rtf': f.report['rtf'],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', type=Path, default=HERE / 'sync.json')
    ap.add_argument('--seconds', type=float, default=5.0, help='simulated seconds per sync flight (default 5)')
    a = ap.parse_args()
    res: dict = {'pingpong': pingpong(10.0)}
    res['sync'] = [
        sync_cost('paper001', a.seconds),
        sync_cost('paper001', a.seconds, one_process=True),
        sync_cost('demo', 20.0),
        sync_cost('demo', 20.0, one_process=True),
    ]
    res['wall'] = [
        wall_clock('paper001', 10.0, False),
        wall_clock('paper001', 10.0, True),
        wall_clock('demo', 10.0, False),
        wall_clock('demo', 10.0, True),
    ]
    res['pingpong_after'] = pingpong(10.0)  # the floor again: the machine's load may have changed
    rtt = min(res['pingpong']['rtt_mean_s'], res['pingpong_after']['rtt_mean_s'])
    one_way = min(res['pingpong']['one_way_p99_s'], res['pingpong_after']['one_way_p99_s'])
    for r in res['sync']:
        r['per_instant_over_rtt'] = r['wall_per_instant_s'] / rtt if r['wall_per_instant_s'] else None
    for r in res['wall']:
        r['latency_p99_over_one_way_p99'] = r['latency_p99_s'] / one_way if r['latency_p99_s'] else None
    a.out.write_text(json.dumps(res, indent=1))
    print(table(res))


def table(res: dict) -> str:
    pp, pp2 = res['pingpong'], res['pingpong_after']
    lines = [
        f'back-to-back ping-pong: round trip mean {pp["rtt_mean_s"] * 1e6:.0f} / {pp2["rtt_mean_s"] * 1e6:.0f} us '
        f'(before / after), one-way p99 {pp["one_way_p99_s"] * 1e6:.0f} / {pp2["one_way_p99_s"] * 1e6:.0f} us',
        '',
        '| synchronous flight | processes | real-time factor | wall per instant | per instant / round trip |',
        '|---|---|---:|---:|---:|',
    ]
    for r in res['sync']:
        procs = 'one' if r['one_process'] else 'three'
        lines.append(
            f'| {r["scenario"]} ({r["sim_s"]:g} s) | {procs} | {r["rtf"]:.2f} | {r["wall_per_instant_s"] * 1e6:.0f} us '
            f'| {r["per_instant_over_rtt"]:.1f} |'
        )
    lines += [
        '',
        '| wall-clock flight | processes | attitude missed | position missed | latency p99 | p99 / one-way p99 |',
        '|---|---|---:|---:|---:|---:|',
    ]
    for r in res['wall']:
        procs = 'one' if r['one_process'] else 'three'
        lines.append(
            f'| {r["scenario"]} | {procs} | {100 * r["attitude_missed_share"]:.1f} % '
            f'| {100 * r["position_missed_share"]:.1f} % | {r["latency_p99_s"] * 1e3:.2f} ms '
            f'| {r["latency_p99_over_one_way_p99"]:.1f} |'
        )
    return '\n'.join(lines)


if __name__ == '__main__':
    main()
