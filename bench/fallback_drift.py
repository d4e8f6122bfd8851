"""How far the vehicle-side fallback lets the vehicle drift once its commands stop.

    ./quad python bench/fallback_drift.py [--brake-gain K] [--restart] [--out bench/fallback_drift.json]

The demo in event mode under its shipped parameters (the fallback on, ``level_descend``), the
attitude loop SIGKILLed 3 s into a 12 s flight (and restarted at once with --restart). From the
plant's log: when the fallback engaged; the commands stopped ``command_timeout_s`` before. From the
recorded odometry: where the vehicle was then, where it first touched the ground, how far apart
(horizontally) and how long after; and its highest point from 5 s after the kill (a restarted
loop flies the 1 m circle again). docs/reliability.md, row 1.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
from run_all import machine

from quad_bag import report
from quad_bag.store import iter_decoded, read_bag
from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import fly

ROOT = Path(__file__).resolve().parents[1]
COMMAND_TIMEOUT_S = 1.0  # the plant's default, which the shipped file keeps


def kill(name: str):
    def action(view):
        view.launch.kill(name)
        return view.now()

    return action


def restart(name: str):
    def action(view):
        view.launch.restart(name, [])
        return view.now()

    return action


def measure(brake_gain: float | None, restart_at_once: bool) -> dict:
    work = Path(tempfile.mkdtemp(prefix='fallback-drift-'))
    actions = [(3.0, kill('attitude_controller'))] + (
        [(3.05, restart('attitude_controller'))] if restart_at_once else []
    )
    extra = {'plant': {'fallback.brake_gain': brake_gain}} if brake_gain is not None else None
    f = fly(
        get_scenario('demo'),
        'event',
        12.0,
        workdir=work / 'run',
        record=work / 'bag',
        actions=actions,
        extra_params=extra,
    )
    log = (work / 'run' / 'plant.log').read_text()
    engaged = float(re.search(r'\[WARN\] \[(\d+\.\d+)\] \[plant\]: no control for', log).group(1))
    stopped = engaged - COMMAND_TIMEOUT_S
    bag = read_bag(work / 'bag')
    rows = [(r.log_ns * 1e-9, m.pose.pose.position) for r, m in iter_decoded(bag, report.find_topic(bag, 'odom'))]
    t = np.array([s for s, _ in rows])
    p = np.array([(q.x, q.y, q.z) for _, q in rows])
    at_stop = p[np.searchsorted(t, stopped)]
    down = np.flatnonzero((t > stopped) & (p[:, 2] <= 0.0))
    landed = int(down[0]) if down.size else None
    later = t > t[np.searchsorted(t, stopped)] + 5.0
    return {
        'brake_gain': brake_gain,
        'restarted': restart_at_once,
        'landed_after_s': float(t[landed] - stopped) if landed is not None else None,
        'drift_m': float(np.hypot(*(p[landed, :2] - at_stop[:2]))) if landed is not None else None,
        'highest_later_m': float(p[later, 2].max()) if later.any() else None,
        'plant': f.report['failsafe']['plant'],
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--brake-gain', type=float, default=None, help="fallback.brake_gain (default: the plant's)")
    ap.add_argument('--restart', action='store_true', help='restart the attitude loop at once')
    ap.add_argument('--out', default=None)
    args = ap.parse_args()
    result = {'machine': machine(), 'command': ' '.join(['./quad python bench/fallback_drift.py', *sys.argv[1:]])}
    result.update(measure(args.brake_gain, args.restart))
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=2) + '\n')
    print(json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
