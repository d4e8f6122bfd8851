"""Benchmark (not a test): what the PD attitude law's lookahead buys the demo (docs/triggers.md,
"A PD law that knows its torque is held").

    ./quad python bench/lookahead.py [--runs 360] [--seed 2] [--out FILE.json]

For each lookahead h, on the same RUNS realisations of the demo's noise and wind: the periodic
loop's tracking RMS relative to the plain PD's (h = 0), and the demo's shipped trigger in event
mode against the periodic loop with the same h (saving, mean and worst run RMS ratio). Also the
spectral radius of one axis of the PD law on a double integrator whose torque is held 0.2 s
(above 1: the loop diverges when every command is held that long).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from quad_attitude_ctl.core.controllers.pd import PDAttitude, held_gains
from quad_lab.core import sweep
from quad_lab.core.scenarios import get_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_all import machine

LOOKAHEADS = (0.0, 0.025, 0.05, 0.075, 0.1)


def held_spectral_radius(kp: float, kd: float, hold_s: float) -> float:
    """|largest eigenvalue| of x+ = A x for e'' = -(kp e + kd e') with the torque held hold_s."""
    t = hold_s
    a = np.array([[1 - kp * t * t / 2, t - kd * t * t / 2], [-kp * t, 1 - kd * t]])
    return float(max(abs(np.linalg.eigvals(a))))


def measure(h: float, runs: int, seed: int, plain_rms: np.ndarray) -> dict:
    s = get_scenario('demo')
    s = s.with_changes(inner_params={**s.inner_params, 'lookahead_s': h})
    periodic = sweep.fly_rows(s, None, runs, seed)
    event = sweep.score(sweep.fly_rows(s, sweep.Point(s.trigger, dict(s.trigger_params)), runs, seed), periodic)
    defaults = PDAttitude.Params()
    kp, kd = held_gains(defaults.kp_rp, defaults.kd_rp, h)
    return {
        'lookahead_s': h,
        'kp_rp': kp,
        'kd_rp': kd,
        'spectral_radius_held_0.2s': held_spectral_radius(kp, kd, 0.2),
        'periodic_rms_vs_plain': float(np.mean(periodic['tracking_rms_m'] / plain_rms)),
        'event_saving_pct': event['saving_pct'],
        'event_rms_ratio': event['rms_ratio'],
        'event_rms_ratio_max': event['rms_ratio_max'],
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--runs', type=int, default=360)
    ap.add_argument('--seed', type=int, default=2, help='not the seed the trigger was tuned on (1)')
    ap.add_argument('--out', default=str(Path(__file__).resolve().parent / 'lookahead.json'))
    args = ap.parse_args()
    s = get_scenario('demo')
    plain = s.with_changes(inner_params={**s.inner_params, 'lookahead_s': 0.0})
    plain_rms = sweep.fly_rows(plain, None, args.runs, args.seed)['tracking_rms_m']
    rows = [measure(h, args.runs, args.seed, plain_rms) for h in LOOKAHEADS]
    out = {'machine': machine(), 'runs': args.runs, 'seed': args.seed, 'trigger_params': s.trigger_params, 'rows': rows}
    Path(args.out).write_text(json.dumps(out, indent=1) + '\n')
    print('| lookahead h | Kp, Kd (roll/pitch) | radius, 0.2 s hold | periodic RMS vs h = 0 ', end='')
    print('| event: saved | RMS ratio | worst run |')
    print('|---|---|---|---|---|---|---|')
    for r in rows:
        radius = r['spectral_radius_held_0.2s']
        print(
            f'| {r["lookahead_s"] * 1000:.0f} ms | {r["kp_rp"]:.1f}, {r["kd_rp"]:.2f} | {radius:.2f} '
            f'| {r["periodic_rms_vs_plain"]:.3f} | {r["event_saving_pct"]:.2f} % | {r["event_rms_ratio"]:.3f} '
            f'| {r["event_rms_ratio_max"]:.3f} |'
        )
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
