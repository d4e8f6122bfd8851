"""``./quad montecarlo``: the chunks of core.montecarlo on a Dask cluster or worker processes,
a progress bar, the summary table, JSON and box plots."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from quad_lab.chunk_backends import run_chunks
from quad_lab.core import montecarlo as mc
from quad_lab.core.scenarios import Scenario
from quad_lab.progress import RunsProgress


def fly_chunk(args: tuple, report: Any) -> dict[str, np.ndarray]:
    """One chunk of one controller pair: the per-run arrays of core.montecarlo.run_chunk."""
    s, outer, inner, draws, seed, first_run, mode, duration_s = args
    duration = s.duration_s if duration_s is None else duration_s
    return mc.run_chunk(s, outer, inner, draws, seed, first_run, mode, duration_s, lambda t: report(t / duration))


def run(
    s: Scenario,
    controllers: list[tuple[str, str, str]],
    runs: int,
    seed: int,
    mode: str = 'periodic',
    duration_s: float | None = None,
    workers: int | None = None,
    progress: bool | None = None,
    backend: str = 'dask',
    scheduler: str | None = None,
    chunk_runs: int | None = None,
) -> dict[str, Any]:
    """Fly runs draws with every controller; the result dictionary of ``--json``. The chunks go
    to the backend (chunk_backends); a run's result is the same whichever runs it."""
    draws = mc.draw(runs, seed)
    spans = mc.chunks(runs, chunk_runs)
    duration = s.duration_s if duration_s is None else duration_s
    jobs = [
        (s, outer, inner, draws.rows(lo, hi), seed, lo, mode, duration_s)
        for _, outer, inner in controllers
        for lo, hi in spans
    ]
    weights = [hi - lo for _ in controllers for lo, hi in spans]
    started = time.perf_counter()
    with RunsProgress(runs * len(controllers), 'runs', 'Monte Carlo', progress) as bar:
        flown, ran = run_chunks(fly_chunk, jobs, weights, backend, workers, scheduler, bar.fraction)
    wall = time.perf_counter() - started
    out: dict[str, Any] = {
        'scenario': s.name,
        'runs': runs,
        'seed': seed,
        'mode': mode,
        'duration_s': duration,
        'backend': ran['backend'],
        'workers': ran['workers'],
        'chunk_runs': spans[0][1] - spans[0][0],
        'wall_s': wall,
        'peak_worker_rss_mb': ran['peak_worker_rss_mb'],
        'spec': {
            'position_m': mc.DrawSpec().position_spec_m,
            'attitude_deg': mc.DrawSpec().attitude_spec_deg,
            'transient_s': s.transient_s,
        },
        'controllers': {},
    }
    per_run: dict[str, dict[str, np.ndarray]] = {}
    for ci, (label, outer, inner) in enumerate(controllers):
        arrays = mc.merge(flown[len(spans) * ci : len(spans) * (ci + 1)])
        per_run[label] = arrays
        out['controllers'][label] = {'outer': outer, 'inner': inner, **mc.summarise(arrays)}
    first = controllers[0][0]
    out['share_within_spec'] = out['controllers'][first]['share_within_spec']
    out['_per_run'] = per_run
    return out


def _fmt(v: float | None) -> str:
    return '-' if v is None else f'{v:.4f}'


def table(result: dict[str, Any]) -> str:
    """The comparison table: mean (std) of ISE per state and IADU per input, share within spec."""
    names = list(result['controllers'])
    width = max(12, *(len(n) + 2 for n in names))
    lines = [
        f'Monte Carlo: scenario {result["scenario"]}, {result["runs"]} runs, seed {result["seed"]}, '
        f'{result["wall_s"]:.1f} s wall on {result["workers"]} worker(s) ({result["backend"]}), '
        f'peak worker memory {result["peak_worker_rss_mb"]:.0f} MB',
        f'steady state (t >= {result["spec"]["transient_s"]:g} s): max position error < '
        f'{100 * result["spec"]["position_m"]:g} cm and mean attitude error < {result["spec"]["attitude_deg"]:g} deg',
        '',
        'metric'.ljust(14) + ''.join(n.rjust(width) for n in names),
    ]

    def row(label: str, values: list[str]) -> None:
        lines.append(label.ljust(14) + ''.join(v.rjust(width) for v in values))

    def pct(v: float | None) -> str:
        return '-' if v is None else f'{100 * v:.1f} %'

    row('within spec', [pct(result['controllers'][n]['share_within_spec']) for n in names])
    row('control sent', [str(result['controllers'][n]['control']['sent']) for n in names])
    row('control saved', [f'{result["controllers"][n]["control"]["saving_pct"]:.1f} %' for n in names])
    for state in mc.STATES:
        row(f'ISE {state}', [f'{result["controllers"][n]["ise"][state]["mean"]:.4g}' for n in names])
    for inp in mc.INPUTS:
        row(f'IADU {inp}', [f'{result["controllers"][n]["iadu"][inp]["mean"]:.4g}' for n in names])
    row('pos err p95 m', [_fmt(result['controllers'][n]['steady_state']['position_max_m']['p95']) for n in names])
    lines.append('(ISE and IADU: mean over runs; --json has std and percentiles 5/25/50/75/95)')
    return '\n'.join(lines)


def box_plots(result: dict[str, Any], path: str) -> None:
    """ISE per state and IADU per input, one box per controller (paper 001 Figs. 5-7)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    per_run = result['_per_run']
    names = list(per_run)
    fig, axes = plt.subplots(2, 6, figsize=(18, 7))
    panels = (
        [('ise', j, f'ISE {s}') for j, s in enumerate(mc.STATES)]
        + [('iadu', j, f'IADU {u}') for j, u in enumerate(mc.INPUTS)]
        + [
            ('steady_position_m', None, 'steady max |e_pos| (m)'),
            ('steady_attitude_deg', None, 'steady mean |e_att| (deg)'),
        ]
    )
    for ax, (key, j, title) in zip(axes.flat, panels):
        data = [
            per_run[n][key][:, j]
            if j is not None
            else (per_run[n][key] if per_run[n][key].ndim == 1 else per_run[n][key].max(axis=1))
            for n in names
        ]
        ax.set_title(title, fontsize=9)
        if not all(np.all(np.isfinite(x)) for x in data):
            ax.text(
                0.5,
                0.5,
                'runs ended before\nthe steady state',
                ha='center',
                va='center',
                transform=ax.transAxes,
                fontsize=8,
            )
            continue
        ax.boxplot(data, showfliers=True, flierprops={'markersize': 2})
        ax.set_xticks(range(1, len(names) + 1), names, rotation=20, fontsize=8)
        if all(np.all(x > 0) for x in data):
            ax.set_yscale('log')
    fig.suptitle(f'{result["scenario"]}: {result["runs"]} Monte Carlo runs, seed {result["seed"]}')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
