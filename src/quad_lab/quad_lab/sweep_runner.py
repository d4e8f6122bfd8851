"""``./quad sweep`` and ``./quad tune-trigger``: the points of core.sweep on a Dask cluster or
worker processes, a progress bar, the table, JSON and the Pareto plot."""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from typing import Any

import numpy as np

from quad_core.params import ParameterError
from quad_lab.chunk_backends import run_chunks
from quad_lab.core import sweep
from quad_lab.core.scenarios import Scenario
from quad_lab.progress import RunsProgress


def fly_point(args: tuple, report: Any) -> dict[str, np.ndarray]:
    """The per-row metrics of one point (a chunk for chunk_backends)."""
    s, point, runs, seed, duration_s, draws = args
    return sweep.fly_rows(s, point, runs, seed, duration_s, draws)


def fly_points(
    s: Scenario,
    points: list[sweep.Point | None],
    runs: int,
    seed: int,
    duration_s: float | None,
    draws: bool,
    workers: int | None,
    progress: bool,
    backend: str = 'dask',
    scheduler: str | None = None,
) -> list[dict[str, np.ndarray]]:
    """Per-row metrics of every point (None: periodic), flown on the backend's workers."""
    jobs = [(s, p, runs, seed, duration_s, draws) for p in points]
    with RunsProgress(len(jobs), 'points', 'sweep', progress) as bar:
        flown, _ = run_chunks(fly_point, jobs, [1.0] * len(jobs), backend, workers, scheduler, bar.fraction)
    return flown


def run(
    s: Scenario,
    points: list[sweep.Point],
    runs: int,
    seed: int,
    duration_s: float | None = None,
    draws: bool = False,
    workers: int | None = None,
    progress: bool | None = None,
    bounds: sweep.Bounds | None = None,
    backend: str = 'dask',
    scheduler: str | None = None,
) -> dict[str, Any]:
    """Fly the periodic baseline and every point; the result dictionary of ``--json``."""
    if not points:
        raise ParameterError('the grid has no point the triggers accept')
    bounds = bounds or sweep.Bounds()
    show = sys.stderr.isatty() if progress is None else progress
    started = time.perf_counter()
    flown = fly_points(s, [None, *points], runs, seed, duration_s, draws, workers, show, backend, scheduler)
    periodic, rows = flown[0], flown[1:]
    scores = [sweep.score(r, periodic) for r in rows]
    chosen = sweep.choose(scores, bounds)
    triggers = list(dict.fromkeys(p.trigger for p in points))
    fronts = {}
    for trigger in triggers:
        own = [i for i, p in enumerate(points) if p.trigger == trigger]
        fronts[trigger] = [own[j] for j in sweep.pareto([scores[i] for i in own])]
    return {
        'scenario': s.name,
        'outer': s.outer,
        'inner': s.inner,
        'runs': runs,
        'seed': seed,
        'draws': draws,
        'duration_s': s.duration_s if duration_s is None else duration_s,
        'wall_s': time.perf_counter() - started,
        'periodic': sweep.score(periodic, periodic) | {'sent_per_run': float(np.mean(periodic['sent']))},
        'bounds': dataclasses.asdict(bounds),
        'points': [{'trigger': p.trigger, 'values': p.values, **sc} for p, sc in zip(points, scores)],
        'pareto': fronts,
        'chosen': chosen,
    }


def bounds_text(b: dict[str, Any]) -> str:
    text = ''
    if b['max_steady_xyz_m'] is not None:
        text += ', steady mean |e| xyz <= ' + '/'.join(f'{v:g}' for v in b['max_steady_xyz_m']) + ' m'
    if b['min_within_spec'] is not None:
        text += f', share within spec >= {b["min_within_spec"]:g}'
    return text


def table(result: dict[str, Any], only_front: bool = False) -> str:
    """Every point (or the Pareto points) by trigger and saving; the chosen one marked."""
    b = result['bounds']
    lines = [
        f'sweep: scenario {result["scenario"]} ({result["outer"]}/{result["inner"]}), {result["runs"]} runs, '
        f'seed {result["seed"]}, {result["duration_s"]:g} s each, {len(result["points"])} points, '
        f'{result["wall_s"]:.1f} s wall',
        f'periodic: {result["periodic"]["sent_per_run"]:.0f} sends per run, tracking RMS '
        f'{result["periodic"]["rms_m"]:.4f} m (mean over runs); ratios below are per run, then mean / worst',
        f'chosen (*): most saving with RMS ratio <= {b["max_rms_ratio"]:g} (mean) and <= '
        f"{b['max_row_rms_ratio']:.3g} (every run){bounds_text(b)}; P: on its trigger's Pareto front",
        '',
        f'{"":2}{"saved %":>8}{"RMS x":>8}{"worst":>8}{"max x":>8}{"heartb.":>8}{"min gap s":>10}  parameters',
    ]
    front = {i for idx in result['pareto'].values() for i in idx}
    order = sorted(
        range(len(result['points'])), key=lambda i: (result['points'][i]['trigger'], -result['points'][i]['saving_pct'])
    )
    for i in order:
        if only_front and i not in front:
            continue
        pt = result['points'][i]
        mark = ('*' if i == result['chosen'] else ' ') + ('P' if i in front else ' ')
        gap = '-' if pt['min_inter_event_s'] is None else f'{pt["min_inter_event_s"]:.3f}'
        values = ' '.join(f'{k}={v:.4g}' for k, v in pt['values'].items())
        lines.append(
            f'{mark}{pt["saving_pct"]:8.2f}{pt["rms_ratio"]:8.3f}{pt["rms_ratio_max"]:8.3f}{pt["max_ratio"]:8.3f}'
            f'{pt["heartbeats_per_run"]:8.1f}{gap:>10}  {pt["trigger"]} {values}'
        )
    if result['chosen'] is None:
        lines.append('no point meets the bounds: see the front above for what the trigger can reach')
    return '\n'.join(lines)


def pareto_plot(result: dict[str, Any], path: str) -> None:
    """Saving against RMS ratio: every point faint, each trigger's front as a line, the periodic
    point and the chosen point marked."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5))
    points = [{k: (math.nan if v is None else v) for k, v in p.items()} for p in result['points']]
    _draw_fronts(ax, points, result)
    _mark_chosen(ax, points, result)
    ax.axhline(result['bounds']['max_rms_ratio'], color='grey', linestyle=':', linewidth=1)
    # A diverged point's ratio is inf (None in JSON): the axis stops at 3x the bound.
    ratios = [p['rms_ratio'] for p in points if p['rms_ratio'] is not None and math.isfinite(p['rms_ratio'])]
    top = min(max(ratios, default=1.0), 3.0 * result['bounds']['max_rms_ratio'])
    ax.set_ylim(0.95, max(1.05, top * 1.02))
    ax.set_xlabel('control messages saved against periodic (%)')
    ax.set_ylabel('tracking RMS / periodic (mean over runs)')
    ax.set_title(
        f'{result["scenario"]} ({result["outer"]}/{result["inner"]}): {result["runs"]} runs, seed {result["seed"]}'
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc='upper left')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _draw_fronts(ax: Any, points: list[dict[str, Any]], result: dict[str, Any]) -> None:
    """Every point of each trigger faint, its Pareto front as a line."""
    for n, (trigger, front) in enumerate(result['pareto'].items()):
        colour = f'C{n}'
        own = [p for p in points if p['trigger'] == trigger]
        ax.scatter([p['saving_pct'] for p in own], [p['rms_ratio'] for p in own], s=10, color=colour, alpha=0.3)
        ax.plot(
            [points[i]['saving_pct'] for i in front],
            [points[i]['rms_ratio'] for i in front],
            '-o',
            color=colour,
            markersize=4,
            label=f'{trigger} (front)',
        )


def _mark_chosen(ax: Any, points: list[dict[str, Any]], result: dict[str, Any]) -> None:
    """The points within every bound circled, the periodic point and the chosen one marked."""
    bounds = sweep.Bounds(**{k: tuple(v) if isinstance(v, list) else v for k, v in result['bounds'].items()})
    ok = [p for p in points if p['rms_ratio'] is not None and p['rms_ratio_max'] is not None and bounds.met(p)]
    ax.scatter(
        [p['saving_pct'] for p in ok],
        [p['rms_ratio'] for p in ok],
        s=40,
        facecolors='none',
        edgecolors='k',
        linewidths=0.8,
        label='within every bound',
        zorder=3,
    )
    ax.scatter([0.0], [1.0], marker='s', s=50, color='k', label='periodic', zorder=3)
    if result['chosen'] is not None:
        c = points[result['chosen']]
        ax.scatter(
            [c['saving_pct']],
            [c['rms_ratio']],
            marker='*',
            s=220,
            color='gold',
            edgecolor='k',
            zorder=4,
            label=f'chosen: {c["saving_pct"]:.1f} % at {c["rms_ratio"]:.3f}x',
        )
