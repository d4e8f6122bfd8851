"""Benchmark (not a test): this revision against a baseline revision, side by side on the same
machine in one run (docs/scaling.md, "Speed"): the 1000-run Monte Carlo of paper 001's mission
and the demo scenario headless (20 s, periodic and event).

    ./quad python bench/speed_vs_baseline.py [--baseline 8d94431] [--repeat 3] [--runs 1000]

The baseline is checked out into a temporary git worktree and run from its own sources (its
pure core needs no build); each repeat runs the baseline, then this revision on its default
backend (the embedded Dask cluster), then on forked workers (--backend processes), so that a
machine that slows down part-way slows all of them. Ratios are baseline time / this time, of
the medians. Writes bench/speed_vs_baseline.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_all import machine

ROOT = Path(__file__).resolve().parent.parent
DEMO = """
import json, statistics, time
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario
s = get_scenario('demo')
simulate(s, 'periodic', duration_s=0.1)  # imports and compilations are not what is measured
out = {}
for mode in ('periodic', 'event'):
    walls = []
    for _ in range(5):
        t = time.perf_counter()
        simulate(s, mode)
        walls.append(time.perf_counter() - t)
    out[mode] = statistics.median(walls)
print(json.dumps(out))
"""


def python_of(root: Path) -> tuple[str, dict]:
    """The interpreter and environment that run root's sources (its packages on PYTHONPATH)."""
    paths = [str(p) for p in sorted((root / 'src').iterdir()) if p.is_dir()]
    return sys.executable, dict(os.environ, PYTHONPATH=os.pathsep.join(paths))


def montecarlo(root: Path, runs: int, backend: str | None) -> float:
    exe, env = python_of(root)
    with tempfile.NamedTemporaryFile(suffix='.json') as f:
        argv = [exe, str(root / 'bench' / 'montecarlo.py'), '--runs', str(runs), '--repeat', '1', '--out', f.name]
        if backend:
            argv += ['--backend', backend]
        subprocess.run(argv, check=True, cwd=root, env=env, capture_output=True, text=True)
        return float(json.loads(Path(f.name).read_text())['wall_s'][0])


def demo(root: Path) -> dict[str, float]:
    exe, env = python_of(root)
    out = subprocess.run([exe, '-c', DEMO], check=True, cwd=root, env=env, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--baseline', default='8d94431', help='git revision to compare with (default 8d94431)')
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--runs', type=int, default=1000)
    ap.add_argument('--out', default=str(ROOT / 'bench' / 'speed_vs_baseline.json'))
    args = ap.parse_args()
    head = subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=ROOT, capture_output=True, text=True).stdout
    walls: dict[str, list[float]] = {'baseline': [], 'dask': [], 'processes': []}
    demos: dict[str, list[dict]] = {'baseline': [], 'this': []}
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / 'baseline'
        subprocess.run(['git', 'worktree', 'add', '-q', '--detach', str(base), args.baseline], cwd=ROOT, check=True)
        try:
            for k in range(args.repeat):
                walls['baseline'].append(montecarlo(base, args.runs, None))
                walls['dask'].append(montecarlo(ROOT, args.runs, 'dask'))
                walls['processes'].append(montecarlo(ROOT, args.runs, 'processes'))
                demos['baseline'].append(demo(base))
                demos['this'].append(demo(ROOT))
                print(f'repeat {k + 1}: {json.dumps(walls)} {json.dumps(demos)}', file=sys.stderr, flush=True)
        finally:
            subprocess.run(['git', 'worktree', 'remove', '--force', str(base)], cwd=ROOT, check=False)
    med = {k: statistics.median(v) for k, v in walls.items()}
    demo_med = {
        who: {mode: statistics.median(d[mode] for d in runs) for mode in ('periodic', 'event')}
        for who, runs in demos.items()
    }
    out = {
        'machine': machine(),
        'baseline': args.baseline,
        'revision': head.strip(),
        'runs': args.runs,
        'montecarlo_wall_s': walls,
        'montecarlo_median_s': med,
        'montecarlo_ratio': {k: med['baseline'] / med[k] for k in ('dask', 'processes')},
        'demo_wall_s': demos,
        'demo_median_s': demo_med,
        'demo_ratio': {m: demo_med['baseline'][m] / demo_med['this'][m] for m in ('periodic', 'event')},
        'targets': {'montecarlo_ratio': 1.8, 'demo_ratio': 3.5},
    }
    Path(args.out).write_text(json.dumps(out, indent=1) + '\n')
    r, d = out['montecarlo_ratio'], out['demo_ratio']
    print(
        f'| Monte Carlo, {args.runs} runs of paper 001, median of {args.repeat} | baseline {med["baseline"]:.1f} s | '
        f'dask {med["dask"]:.1f} s ({r["dask"]:.2f}x) | processes {med["processes"]:.1f} s ({r["processes"]:.2f}x) |'
    )
    print(f'| demo headless 20 s | periodic {d["periodic"]:.2f}x | event {d["event"]:.2f}x | (target 3.5x) |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
