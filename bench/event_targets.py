"""Benchmark (not a test): the traffic targets of event mode at full size, each scenario flying
the event trigger it ships with (docs/results.md, "The trade-off"; the tests check the same at
reduced size).

    ./quad python bench/event_targets.py [--runs-demo 1440] [--seed-demo 2] [--runs-001 1000]
        [--runs-002 10] [--seed-002 2] [--out FILE.json]

- demo: saving and tracking RMS ratio to periodic over RUNS realisations of noise and wind
  (mean, worst run) on a seed the trigger was not tuned on; target >= 95 % at <= 1.10x, no run
  above 1.2x.
- paper003: sends per 10,000 samples (paper: 778) and the largest position error after 3 s
  (< 0.03 m).
- paper001: the Monte Carlo in event mode, saving and share of runs within 5 cm / 2 deg
  (>= 90 %, >= 0.99).
- paper002: saving and the steady-state mean |e| per axis (>= 80 %, within 0.2 / 0.3 / 0.04 m),
  over RUNS realisations of noise on a seed the trigger was not tuned on.
- paper000: saving, and the RISE loop's steady-state height error next to periodic (no target;
  paper 000 controls height and attitude, x and y drift).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from quad_lab.core import sweep
from quad_lab.core.scenarios import get_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_all import machine


def measure(name: str, runs: int, draws: bool = False, seed: int | None = None) -> dict:
    """The shipped event trigger of scenario name against periodic on the same runs."""
    s = get_scenario(name)
    seed = s.seed if seed is None else seed
    started = time.perf_counter()
    periodic = sweep.fly_rows(s, None, runs, seed, draws=draws)
    event = sweep.fly_rows(s, sweep.Point(s.trigger, dict(s.trigger_params)), runs, seed, draws=draws)
    sc = sweep.score(event, periodic)
    sc.pop('rms_ratio_per_run')
    baseline = sweep.score(periodic, periodic)
    return {
        'scenario': name,
        'trigger': s.trigger,
        'trigger_params': dict(s.trigger_params),
        'runs': runs,
        'seed': seed,
        'draws': draws,
        'wall_s': round(time.perf_counter() - started, 1),
        'event': sc,
        'periodic': {
            'steady_xyz_m_max': baseline['steady_xyz_m_max'],
            'share_within_spec': baseline['share_within_spec'],
            'steady_position_max_m': float(periodic['steady_position_m'].max()),
        },
        'event_steady_position_max_m': float(event['steady_position_m'].max()),
    }


def table(results: dict, args: argparse.Namespace) -> list[str]:
    """The Markdown rows of docs/results.md, "The trade-off"."""
    d, p3, p1, p2, p0 = (results[k]['event'] for k in ('demo', 'paper003', 'paper001', 'paper002', 'paper000'))
    per10k = 10_000 * p3['sent_per_run'] / p3['samples_per_run']
    after3 = results['paper003']['event_steady_position_max_m']
    within = f'{p1["share_within_spec"]:.3f} (periodic {results["paper001"]["periodic"]["share_within_spec"]:.3f})'
    steady2 = '/'.join(f'{v:.3f}' for v in p2['steady_xyz_m_max'])
    z0, z0_periodic = p0['steady_xyz_m_max'][2], results['paper000']['periodic']['steady_xyz_m_max'][2]
    return [
        '| case | saving of `control` messages | tracking | target |',
        '|---|---|---|---|',
        f'| demo, {args.runs_demo} runs of seed {args.seed_demo} '
        f'| {d["saving_pct"]:.1f} % (worst run {d["saving_pct_min"]:.1f} %) '
        f'| RMS {d["rms_ratio"]:.3f}x periodic (worst run {d["rms_ratio_max"]:.3f}x) '
        '| >= 95 %, <= 1.10x, no run > 1.2x |',
        f'| paper003 | {p3["sent_per_run"]:.0f} of {p3["samples_per_run"]} samples ({per10k:.0f} per 10,000) '
        f'| largest error after 3 s {after3:.4f} m | < 778 per 10,000, < 0.03 m |',
        f'| paper001 Monte Carlo, {args.runs_001} runs | {p1["saving_pct"]:.1f} % | within 5 cm / 2 deg: {within} '
        '| >= 90 %, >= 0.99 |',
        f'| paper002, {args.runs_002} runs of seed {args.seed_002} '
        f'| {p2["saving_pct"]:.1f} % (worst run {p2["saving_pct_min"]:.1f} %) '
        f'| steady mean abs e xyz (worst run) {steady2} m '
        '| >= 80 %, within 0.2/0.3/0.04 m |',
        f'| paper000 (height and attitude only) | {p0["saving_pct"]:.1f} % | steady mean abs e z {z0:.4f} m '
        f'(periodic {z0_periodic:.4f} m) | - |',
    ]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--runs-demo', type=int, default=1440)
    ap.add_argument('--seed-demo', type=int, default=2, help='not the seed the trigger was tuned on (1)')
    ap.add_argument('--runs-001', type=int, default=1000)
    ap.add_argument('--runs-002', type=int, default=10)
    ap.add_argument('--seed-002', type=int, default=2, help='not the seed the trigger was tuned on (1)')
    ap.add_argument('--out', default=str(Path(__file__).resolve().parent / 'event_targets.json'))
    args = ap.parse_args()
    results = {
        'machine': machine(),
        'demo': measure('demo', args.runs_demo, seed=args.seed_demo),
        'paper003': measure('paper003', 1),
        'paper001': measure('paper001', args.runs_001, draws=True),
        'paper002': measure('paper002', args.runs_002, seed=args.seed_002),
        'paper000': measure('paper000', 1),
    }
    Path(args.out).write_text(json.dumps(results, indent=1) + '\n')
    for row in table(results, args):
        print(row)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
