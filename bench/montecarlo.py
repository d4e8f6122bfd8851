"""Benchmark (not a test): the 1000-run Monte Carlo of paper 001's mission, its wall time and
peak memory (docs/results.md: at most 60 s and under 2 GB on the 2-core machine).

    ./quad python bench/montecarlo.py [--runs 1000] [--controllers hinf001] [--backend dask|processes]
        [--repeat 3] [--out bench/montecarlo.json]

The whole Monte Carlo is repeated (wall time on this VM varies by 10-20 % between identical
runs); the result keeps every wall time, the median and the slowest. Peak memory is the largest
resident set of the parent and of any worker process (getrusage).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import sys
from pathlib import Path

from quad_lab import mc_runner
from quad_lab.core.montecarlo import parse_controllers
from quad_lab.core.scenarios import get_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_all import machine


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--runs', type=int, default=1000)
    ap.add_argument('--controllers', default='hinf001')
    ap.add_argument('--backend', default='dask', choices=('dask', 'processes'))
    ap.add_argument('--repeat', type=int, default=3, help='times to run the whole Monte Carlo (default 3)')
    ap.add_argument('--out', default=str(Path(__file__).resolve().parent / 'montecarlo.json'))
    args = ap.parse_args()
    s = get_scenario('paper001')
    walls = []
    for _ in range(max(1, args.repeat)):
        result = mc_runner.run(
            s, parse_controllers(args.controllers, s), args.runs, seed=1, progress=False, backend=args.backend
        )
        result.pop('_per_run')
        walls.append(round(result['wall_s'], 1))
    parent_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    children_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    out = {
        'machine': machine(),
        'runs': args.runs,
        'controllers': args.controllers,
        'wall_s': walls,
        'wall_s_median': statistics.median(walls),
        'wall_s_max': max(walls),
        'peak_rss_mb': round(max(parent_mb, children_mb), 1),
        'share_within_spec': {k: v['share_within_spec'] for k, v in result['controllers'].items()},
        'bound': {'wall_s': 60.0, 'peak_rss_mb': 2048.0},
    }
    Path(args.out).write_text(json.dumps(out, indent=1) + '\n')
    print(
        f'| Monte Carlo, paper 001 mission, {args.runs} runs of {args.controllers} | {out["wall_s_median"]:.1f} s '
        f'wall (median of {walls}) '
        f'| peak {out["peak_rss_mb"]:.0f} MB | within spec {out["share_within_spec"]} |'
    )
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
