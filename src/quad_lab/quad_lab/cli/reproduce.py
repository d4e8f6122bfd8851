"""``quad reproduce``: each paper's headline result next to ours, with figures (docs/papers.md §7)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from quad_core.params import ParameterError
from quad_lab.cli.common import add_backend_options


def register(sub: Any) -> None:
    p = sub.add_parser(
        'reproduce',
        help="each paper's headline result next to ours, with figures",
        description="Run each paper's scenario headless and print one table: the paper's "
        "reported figure, ours, and whether we meet it; write PNG figures like the paper's. "
        'Exit status 1 when a target is missed. 001 runs the 1000-run Monte Carlo of three '
        'cascades (a few minutes).',
    )
    p.add_argument('papers', nargs='*', metavar='PAPER', help='000 001 002 003 (default: all)')
    p.add_argument('--runs', type=int, default=1000, help='Monte Carlo runs for 001 (default 1000)')
    add_backend_options(p, chunks=False)
    p.add_argument('--out', metavar='DIR', help='folder for the figures (default out/reproduce_<time>)')
    p.add_argument('--json', action='store_true', help='print {"rows": [...], ...}')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from quad_lab import reproduce

    papers = args.papers or list(reproduce.PAPERS)
    for paper in papers:
        if paper not in reproduce.PAPERS:
            raise ParameterError(f'unknown paper {paper!r} (known: {", ".join(reproduce.PAPERS)})')
    if args.runs < 1:
        raise ParameterError(f'--runs must be at least 1, got {args.runs}')
    out = args.out or f'out/reproduce_{time.strftime("%Y%m%d_%H%M%S")}'
    if not args.json:
        print(f'reproducing paper(s) {", ".join(papers)}; figures in {out} ...', file=sys.stderr)
    result = reproduce.reproduce(
        papers,
        out,
        runs=args.runs,
        workers=args.workers,
        progress=sys.stderr.isatty() and not args.json,
        backend=args.backend,
        scheduler=args.scheduler,
    )
    if args.json:
        print(json.dumps(result))
    else:
        print(reproduce.table(result))
        print(f'figures: {", ".join(result["figures"])}')
    return 0 if result['all_met'] else 1
