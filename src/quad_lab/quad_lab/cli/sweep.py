"""``quad sweep``: the traffic/tracking trade-off of triggers over a grid of their parameters."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from quad_core.params import ParameterError
from quad_lab.cli.common import add_backend_options, add_command, positive_float, positive_int
from quad_lab.cli.montecarlo import short_scenario
from quad_lab.core.scenarios import SCENARIOS, Scenario, get_scenario


def add_sweep_options(p: argparse.ArgumentParser) -> None:
    """The options ``sweep`` and ``tune-trigger`` share."""
    p.add_argument(
        '--scenario',
        default='demo',
        type=short_scenario,
        choices=list(SCENARIOS),
        metavar='NAME',
        help='scenario (default demo; 001 is short for paper001)',
    )
    p.add_argument(
        '--controllers',
        default='',
        metavar='OUTER/INNER',
        help="the cascade (a name flies it in both loops; default: the scenario's)",
    )
    p.add_argument(
        '--trigger', action='append', metavar='NAME', help="a trigger to sweep, repeatable (default: the scenario's)"
    )
    p.add_argument(
        '--grid',
        action='append',
        metavar='TRIGGER.PARAM=V1,V2|LO:HI:N',
        help='values of one parameter, repeatable; a trigger without --grid gets its default grid '
        "(docs/triggers.md); other parameters keep the scenario's or the trigger's defaults",
    )
    p.add_argument(
        '--runs', type=positive_int, default=10, help='noise and wind realisations per point, one batch (default 10)'
    )
    p.add_argument('--seed', type=int, default=1, help='seed of the realisations (default 1)')
    p.add_argument(
        '--draws',
        action='store_true',
        help="also draw each run's vehicle and step disturbances as ./quad montecarlo does",
    )
    p.add_argument(
        '--duration', type=positive_float, default=None, metavar='S', help="seconds per run (default: the scenario's)"
    )
    add_backend_options(p, chunks=False)
    add_bound_options(p)
    p.add_argument('--plot', metavar='FILE.png', help='write the Pareto front')
    p.add_argument('--json', action='store_true', help='print one JSON object')


def add_bound_options(p: argparse.ArgumentParser) -> None:
    """The bounds a chosen point must meet (``sweep`` and ``tune-trigger``)."""
    p.add_argument(
        '--max-rms-ratio',
        type=positive_float,
        default=1.1,
        metavar='R',
        help='bound on the mean tracking RMS ratio to periodic for the chosen point (default 1.1)',
    )
    p.add_argument(
        '--max-run-ratio',
        type=positive_float,
        default=None,
        metavar='R',
        help="bound on every run's RMS ratio (default 1.2/1.1 x --max-rms-ratio)",
    )
    p.add_argument(
        '--max-steady',
        type=steady_bounds,
        default=None,
        metavar='X,Y,Z',
        help='also bound the steady-state mean |e| per axis (m, every run; e.g. 0.2,0.3,0.04 for paper 002)',
    )
    p.add_argument(
        '--min-within-spec',
        type=share,
        default=None,
        metavar='P',
        help='also require this share of runs within 5 cm / 2 deg at steady state (e.g. 0.99 for paper 001)',
    )


def steady_bounds(text: str) -> tuple[float, float, float]:
    """argparse type: three positive numbers X,Y,Z."""
    values = [positive_float(v) for v in text.split(',')]
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f'expected X,Y,Z, got {text!r}')
    return (values[0], values[1], values[2])


def share(text: str) -> float:
    """argparse type: a share in (0, 1]."""
    value = positive_float(text)
    if value > 1:
        raise argparse.ArgumentTypeError(f'a share is at most 1, got {text}')
    return value


def bounds_from(args: argparse.Namespace) -> Any:
    from quad_lab.core.sweep import ROW_BOUND_FACTOR, Bounds

    row = args.max_run_ratio if args.max_run_ratio is not None else args.max_rms_ratio * ROW_BOUND_FACTOR
    return Bounds(args.max_rms_ratio, row, args.max_steady, args.min_within_spec)


def register(sub: Any) -> None:
    p = add_command(
        sub,
        'sweep',
        'trade control traffic against tracking over a grid of trigger parameters',
        run,
        'Fly the scenario headless with every point of a grid over trigger parameters, each on the same '
        'RUNS realisations of noise and wind as the periodic loop, and print per point the share of '
        'control messages saved, the tracking RMS and max relative to periodic (mean and worst run), '
        "heartbeats and the shortest time between sends; mark each trigger's Pareto front and the "
        'point that saves most within --max-rms-ratio. Example:\n'
        '  ./quad sweep --trigger relative --grid relative.margin_torque=0.01:0.04:4 '
        '--grid relative.min_inter_event_s=0.02,0.1 --plot front.png',
    )
    add_sweep_options(p)
    p.add_argument('--front', action='store_true', help='list only the points on a Pareto front')


def sweep_scenario(args: argparse.Namespace) -> Scenario:
    from quad_lab.core.montecarlo import parse_controllers

    s = get_scenario(args.scenario)
    if args.controllers:
        cascades = parse_controllers(args.controllers, s)
        if len(cascades) != 1:
            raise ParameterError('--controllers takes one cascade here (OUTER/INNER)')
        _, outer, inner = cascades[0]
        if (outer, inner) != (s.outer, s.inner):
            s = s.with_changes(outer=outer, inner=inner, outer_params={}, inner_params={})
    return s


def sweep(args: argparse.Namespace) -> dict[str, Any]:
    """Parse the grid and fly it: the result of sweep_runner.run."""
    from quad_lab import sweep_runner
    from quad_lab.core import sweep as core

    s = sweep_scenario(args)
    triggers = args.trigger or [s.trigger]
    axes = [core.parse_axis(text) for text in args.grid or []]
    for trigger in triggers:
        if not any(a.trigger == trigger for a in axes):
            axes += core.default_axes(trigger)
    points = core.grid(s, axes, triggers)
    return sweep_runner.run(
        s,
        points,
        args.runs,
        args.seed,
        args.duration,
        args.draws,
        args.workers,
        progress=False if args.json else None,
        bounds=bounds_from(args),
        backend=args.backend,
        scheduler=args.scheduler,
    )


def finite(obj: Any) -> Any:
    """obj with every non-finite float as None (a diverged run), so the JSON stays standard."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [finite(v) for v in obj]
    return obj


def run(args: argparse.Namespace) -> int:
    from quad_lab import sweep_runner

    result = sweep(args)
    if args.plot:
        sweep_runner.pareto_plot(result, args.plot)
    if args.json:
        print(json.dumps(finite(result)))
        return 0
    print(sweep_runner.table(result, only_front=args.front))
    if args.plot:
        print(f'Pareto front: {args.plot}')
    return 0
