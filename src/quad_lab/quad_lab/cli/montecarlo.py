"""``quad montecarlo``: many headless runs over parameter, disturbance and noise draws."""

from __future__ import annotations

import argparse
import json
from typing import Any

from quad_lab.cli.common import (
    MODES,
    add_backend_options,
    add_command,
    add_trigger_file_option,
    positive_float,
    positive_int,
    with_trigger_file,
)
from quad_lab.core.scenarios import SCENARIOS, get_scenario


def short_scenario(name: str) -> str:
    """'001' names the scenario 'paper001'."""
    return f'paper{name}' if name.isdigit() else name


def register(sub: Any) -> None:
    p = add_command(
        sub,
        'montecarlo',
        'many headless runs over parameter, disturbance and noise draws',
        run,
        'Fly RUNS draws of the scenario (mass, inertias and drag uniform within +-50 % of nominal, '
        'random step disturbances and onsets, fresh noise; docs/papers.md §2.6) in one vectorised '
        'loop per chunk of 500 runs, chunks spread over a Dask cluster or worker processes, every controller on the '
        'same draws. Prints ISE per state, IADU per input and the share of runs within the '
        'steady-state spec.',
    )
    p.add_argument(
        '--scenario',
        default='paper001',
        type=short_scenario,
        choices=list(SCENARIOS),
        metavar='NAME',
        help='scenario (default paper001; 001 is short for paper001)',
    )
    p.add_argument('--runs', type=positive_int, default=1000, help='number of draws (default 1000)')
    p.add_argument(
        '--controllers',
        default='',
        metavar='A,B,...',
        help='cascades to compare on the same draws: a name flies it in both loops, '
        "OUTER/INNER mixes (default: the scenario's; e.g. hinf001,rct002,pd)",
    )
    p.add_argument('--seed', type=int, default=1, help='seed of the draws (default 1)')
    p.add_argument('--mode', default='periodic', choices=MODES, help='attitude-loop transmissions (default periodic)')
    add_trigger_file_option(p)
    p.add_argument(
        '--duration', type=positive_float, default=None, metavar='S', help="seconds per run (default: the scenario's)"
    )
    add_backend_options(p)
    p.add_argument('--plot', metavar='FILE.png', help='write box plots of ISE, IADU and steady-state errors')
    p.add_argument('--json', action='store_true', help='print one JSON object')


def run(args: argparse.Namespace) -> int:
    from quad_lab import mc_runner
    from quad_lab.core.montecarlo import parse_controllers

    s = with_trigger_file(get_scenario(args.scenario), args.trigger_file)
    result = mc_runner.run(
        s,
        parse_controllers(args.controllers, s),
        args.runs,
        args.seed,
        args.mode,
        args.duration,
        args.workers,
        progress=None if not args.json else False,
        backend=args.backend,
        scheduler=args.scheduler,
        chunk_runs=args.chunk_runs,
    )
    if args.plot:
        mc_runner.box_plots(result, args.plot)
    result.pop('_per_run')
    if args.json:
        print(json.dumps(result))
        return 0
    print(mc_runner.table(result))
    if args.plot:
        print(f'box plots: {args.plot}')
    return 0
