"""Golden flights: every scenario in both modes, headless and over the graph on synchronous time,
through the command line only (so the same script measures the tree before and after a re-layout).

    ./quad python tools/golden_flights.py --out before.json
    ./quad python tools/golden_flights.py --out after.json --compare before.json

Headless: the whole JSON report of ``./quad sim`` at the scenario's full duration. Graph: the
plant's synchronous digest (instants, summed true positions, the commands' count, stamps and
values) and the control count of ``./quad fly --sync`` over the first GRAPH_S seconds. Compared
for exact equality, leaving out only what the wall clock measured (how long an instant took): a
re-layout that keeps every behaviour changes no bit of either.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODES = ('periodic', 'event')
GRAPH_S = {'paper000': 1.0, 'paper000_dg': 1.0, 'paper001': 1.0, 'paper003': 1.0}  # 1 kHz loops
DEFAULT_GRAPH_S = 3.0


def quad(*args: str) -> dict:
    env = dict(os.environ, QUAD_SKIP_SETUP='1')
    out = subprocess.run([str(ROOT / 'quad'), *args, '--json'], capture_output=True, text=True, env=env, timeout=900)
    if out.returncode != 0:
        raise SystemExit(f'./quad {" ".join(args)} failed ({out.returncode}):\n{out.stderr[-2000:]}')
    return json.loads(out.stdout.strip().splitlines()[-1])


def scenarios() -> list[str]:
    env = dict(os.environ, QUAD_SKIP_SETUP='1')
    out = subprocess.run([str(ROOT / 'quad'), 'scenarios'], capture_output=True, text=True, env=env, check=True)
    return [line.split()[0] for line in out.stdout.splitlines() if line.startswith('  ')]


def graph_digest(report: dict) -> dict:
    return {'sync': report.get('sync'), 'control_sent': report['control']['sent']}


def measure(names: list[str], graph: bool) -> dict:
    out: dict = {}
    for name in names:
        for mode in MODES:
            key = f'{name}/{mode}'
            headless = quad('sim', '--scenario', name, '--mode', mode)
            out[key] = {'headless': headless}
            if graph:
                seconds = str(GRAPH_S.get(name, DEFAULT_GRAPH_S))
                fly = quad('fly', '--sync', '--scenario', name, '--mode', mode, '--duration', seconds)
                out[key]['graph'] = graph_digest(fly)
            print(f'{key}: sent {headless["control"]["sent"]} headless', file=sys.stderr)
    return out


def behaviour(value):
    """value without what the wall clock measured (keys naming ``wall``: how long an instant
    took on this machine), which no re-layout controls."""
    if isinstance(value, dict):
        return {k: behaviour(v) for k, v in value.items() if 'wall' not in k}
    return value


def differences(before: dict, after: dict) -> list[str]:
    said = []
    for key in sorted(set(before) | set(after)):
        a, b = before.get(key), after.get(key)
        if a is None or b is None:
            said.append(f'{key}: only in {"after" if a is None else "before"}')
            continue
        for part in ('headless', 'graph'):
            if part in a and part in b and behaviour(a[part]) != behaviour(b[part]):
                said.append(f'{key} {part}: {json.dumps(a[part])[:300]} != {json.dumps(b[part])[:300]}')
    return said


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--out', required=True, help='write the measurements here (JSON)')
    ap.add_argument('--compare', help='an earlier --out to compare with, exactly')
    ap.add_argument('--scenario', action='append', help='only these scenarios (default: every one)')
    ap.add_argument('--headless-only', action='store_true', help='skip the graph flights')
    args = ap.parse_args()
    result = measure(args.scenario or scenarios(), not args.headless_only)
    Path(args.out).write_text(json.dumps(result, indent=1, sort_keys=True))
    if args.compare:
        said = differences(json.loads(Path(args.compare).read_text()), result)
        for line in said:
            print(line)
        print(f'{len(result)} flights compared: {len(said)} differ')
        return 1 if said else 0
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
