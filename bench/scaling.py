"""Benchmark (not a test): what the Monte Carlo costs as the work grows, per backend (docs/scaling.md).

    ./quad python bench/scaling.py [--runs 100,1000,10000] [--duration 10] [--out bench/scaling.json]

For each run count, paper 001's cascade flown on local worker processes (1 and 2) and on the
embedded local Dask cluster (2 workers x 1 thread): wall time and peak memory (the parent's and
the largest worker's resident set). --duration shortens each run (the mission is 65 s); every
configuration of one bench run flies the same runs, so the rows compare as ratios.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
from pathlib import Path

from quad_lab import mc_runner
from quad_lab.core.montecarlo import parse_controllers
from quad_lab.core.scenarios import get_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_all import machine

CONFIGS = (('processes', 1), ('processes', 2), ('dask', 2))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--runs', default='100,1000,10000', help='run counts, comma-separated')
    ap.add_argument('--duration', type=float, default=10.0, help='simulated seconds per run (default 10)')
    ap.add_argument('--out', default=str(Path(__file__).resolve().parent / 'scaling.json'))
    args = ap.parse_args()
    s = get_scenario('paper001')
    rows = []
    print('| runs | backend | workers | wall (s) | wall per run (ms) | parent peak (MB) | worker peak (MB) |')
    print('|---:|---|---:|---:|---:|---:|---:|')
    for runs in (int(r) for r in args.runs.split(',')):
        for backend, workers in CONFIGS:
            result = mc_runner.run(
                s,
                parse_controllers('hinf001', s),
                runs,
                seed=1,
                duration_s=args.duration,
                workers=workers,
                progress=False,
                backend=backend,
            )
            result.pop('_per_run')
            row = {
                'runs': runs,
                'backend': backend,
                'workers': result['workers'],
                'wall_s': round(result['wall_s'], 2),
                'parent_peak_mb': round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1),
                'worker_peak_mb': round(result['peak_worker_rss_mb'], 1),
            }
            rows.append(row)
            print(
                f'| {runs} | {backend} | {row["workers"]} | {row["wall_s"]:.1f} | {1000 * row["wall_s"] / runs:.1f} '
                f'| {row["parent_peak_mb"]:.0f} | {row["worker_peak_mb"]:.0f} |',
                flush=True,
            )
    out = {'machine': machine(), 'scenario': 'paper001', 'duration_s': args.duration, 'rows': rows}
    Path(args.out).write_text(json.dumps(out, indent=1) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
