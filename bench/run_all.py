"""Benchmarks (not tests): headless speed, graph real-time factor and CPU per node, control-loop
latency next to a bare rclpy ping-pong measured in the same run, recorder throughput.

    make bench          # or: ./quad python bench/run_all.py [--out bench/results.json]

Prints a Markdown table (the tables of docs/results.md) and writes the raw numbers as JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from quad_core.vehicles import PAPER002
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario
from quad_plant.core.dynamics import QuadrotorPlant
from quad_runner.graph import fly

HERE = Path(__file__).resolve().parent


def machine() -> dict:
    model = ''
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                model = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    return {
        'cpu': model,
        'cores': os.cpu_count(),
        'python': platform.python_version(),
        'os': platform.platform(),
        'numpy': np.__version__,
    }


def headless() -> dict:
    out = {}
    for name, mode in (('demo', 'periodic'), ('demo', 'event'), ('paper002', 'periodic')):
        s = get_scenario(name)
        t0 = time.perf_counter()
        simulate(s, mode)
        wall = time.perf_counter() - t0
        steps = s.duration_s / s.physics_dt
        out[f'{name}/{mode}'] = {
            'sim_s': s.duration_s,
            'wall_s': wall,
            'physics_steps_per_s': steps / wall,
            'x_real_time': s.duration_s / wall,
        }
    for batch in (1, 100, 1000):
        p = QuadrotorPlant(PAPER002, batch=batch)
        p.reset([0.0, 0.0, 1.0])
        p.command(np.tile([PAPER002.hover_thrust, 0.01, 0.0, 0.0], (batch, 1)))
        n = 20000 if batch == 1 else 2000
        t0 = time.perf_counter()
        p.step(n)
        wall = time.perf_counter() - t0
        out[f'plant_rk4_batch{batch}'] = {'vehicle_steps_per_s': batch * n / wall, 'us_per_step': 1e6 * wall / n}
    return out


def graph(duration: float) -> dict:
    s = get_scenario('demo')
    out = {}
    for mode in ('periodic', 'event'):
        r = fly(s, mode, duration).report
        out[mode] = {
            'rtf': r['rtf'],
            'cpu_pct': r['timings']['cpu_pct'],
            'control_msgs': r['topics']['control']['count'],
            'rms_m': r['tracking']['rms_m'],
        }
    lat = fly(s, 'periodic', duration, extra_params={'attitude_controller': {'command_stamp': 'odom'}}).report
    out['latency_odom_to_plant_s'] = lat['latency_s']
    ping = subprocess.run(
        [sys.executable, str(HERE / 'pingpong.py'), '--seconds', str(duration)],
        capture_output=True,
        text=True,
        check=True,
    )
    out['pingpong'] = json.loads(ping.stdout.strip().splitlines()[-1])
    return out


def recorder(seconds: float) -> list:
    r = subprocess.run(
        [sys.executable, str(HERE / 'recorder_throughput.py'), '--rates', '1000,5000,8000', '--seconds', str(seconds)],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(r.stdout.strip().splitlines()[-1])


def table(res: dict) -> str:
    h, g, m = res['headless'], res['graph'], res['machine']
    rows = [
        f'Machine: {m["cpu"]}, {m["cores"]} cores, Python {m["python"]}, numpy {m["numpy"]} ({res["date"]}).',
        '',
        '| what | measured |',
        '|---|---|',
    ]
    for k in ('demo/periodic', 'demo/event', 'paper002/periodic'):
        rows.append(
            f'| headless `{k}` ({h[k]["sim_s"]:g} s simulated, 1 kHz RK4) | {h[k]["wall_s"]:.2f} s wall: '
            f'{h[k]["x_real_time"]:.1f}x real time, {h[k]["physics_steps_per_s"]:,.0f} physics steps/s |'
        )
    for b in (1, 100, 1000):
        r = h[f'plant_rk4_batch{b}']
        rows.append(
            f'| plant RK4 alone, batch {b} | {r["us_per_step"]:.1f} us per step, '
            f'{r["vehicle_steps_per_s"]:,.0f} vehicle-steps/s |'
        )
    for mode in ('periodic', 'event'):
        c = g[mode]['cpu_pct']
        rows.append(f'| graph, demo {mode}: achieved real-time factor | {g[mode]["rtf"]:.3f} |')
        rows.append(
            f'| graph, demo {mode}: CPU per process (% of one core) | plant {c["plant"]:.0f}, '
            f'position {c["position_controller"]:.0f}, attitude {c["attitude_controller"]:.0f}, '
            f'monitor {c["monitor"]:.0f} |'
        )
    lat, pp = g['latency_odom_to_plant_s'], g['pingpong']
    rows.append(
        f'| control loop: odom stamp to command arrival at the plant, p50 / p99 | '
        f'{1e3 * lat["p50"]:.2f} / {1e3 * lat["p99"]:.2f} ms |'
    )
    rows.append(
        f'| bare rclpy ping-pong, same run: one way (RTT/2) p50 / p99 | '
        f'{1e3 * pp["one_way_p50_s"]:.2f} / {1e3 * pp["one_way_p99_s"]:.2f} ms '
        f'(RTT {1e3 * pp["rtt_p50_s"]:.2f} / {1e3 * pp["rtt_p99_s"]:.2f} ms) |'
    )
    for r in res.get('recorder', []):
        rows.append(
            f'| recorder, {r["rate_hz"]:,.0f} msg/s over 4 topics for {r["seconds"]:g} s | '
            f'{r["recorded"]:,} of {r["sent"]:,} recorded (lost {r["lost"]}), '
            f'{r["recorder_cpu_pct"]:.0f} % of one core |'
        )
    return '\n'.join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', default=str(HERE / 'results.json'))
    ap.add_argument('--duration', type=float, default=20.0, help='seconds per graph flight')
    a = ap.parse_args()
    res = {
        'date': time.strftime('%Y-%m-%d'),
        'machine': machine(),
        'headless': headless(),
        'graph': graph(a.duration),
        'recorder': recorder(10.0),
    }
    Path(a.out).write_text(json.dumps(res, indent=2))
    print(table(res))


if __name__ == '__main__':
    main()
