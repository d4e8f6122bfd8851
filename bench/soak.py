"""Long flights of the demo cascade with the recorder: every process's memory and every message.

    ./quad python bench/soak.py [--minutes 10] [--mode periodic] [--out bench/soak.json]

Resident memory (VmRSS) of the recorder, plant and both controllers every 5 s; the growth after
the first minute (target: under 5 MB each); the bag's counts of /control, /attitude_setpoint and
/odom, with what the recorder counted as sent but never received, against the senders' counters
(equal). The 2-minute version runs in make test
(tests/test_soak.py). Results: docs/reliability.md.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from run_all import machine

from quad_testkit.soak import RSS_GROWTH_LIMIT_B, fly_soak


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--minutes', type=float, default=10.0)
    ap.add_argument('--mode', default='periodic', choices=('periodic', 'event'))
    ap.add_argument('--out', default=str(Path(__file__).with_name('soak.json')))
    args = ap.parse_args()
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix='quad-soak-') as tmp:
        soak = fly_soak(args.mode, 60.0 * args.minutes, Path(tmp))
    out = {
        **soak.summary(),
        'wall_s': time.monotonic() - t0,
        'growth_ok': all(g < RSS_GROWTH_LIMIT_B for g in soak.growth_after_warm_up().values()),
        'rss_samples': {n: [(round(t, 1), b) for t, b in s] for n, s in soak.rss.items()},
        'machine': machine(),
    }
    print(json.dumps({k: v for k, v in out.items() if k != 'rss_samples'}, indent=1))
    path = Path(args.out)
    results = json.loads(path.read_text()) if path.exists() else {}
    results[f'{args.mode}_{args.minutes:g}min'] = out
    path.write_text(json.dumps(results, indent=1) + '\n')
    return 0 if out['growth_ok'] else 1


if __name__ == '__main__':
    raise SystemExit(main())
