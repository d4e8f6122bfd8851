"""``./quad montecarlo``: the chunks of core.montecarlo on worker processes, a progress bar,
the summary table, JSON and box plots."""

from __future__ import annotations

import concurrent.futures as futures
import multiprocessing
import os
import resource
import sys
import time
from typing import Any, TextIO

import numpy as np

from .core import montecarlo as mc
from .core.scenarios import Scenario

_progress: Any = None


def _init_worker(progress: Any) -> None:
    global _progress
    _progress = progress


def _job(args: tuple) -> tuple[int, int, dict[str, np.ndarray], float]:
    job, s, outer, inner, draws, seed, chunk, mode, duration = args

    def report(t: float) -> None:
        if _progress is not None:
            _progress[job] = t

    arrays = mc.run_chunk(s, outer, inner, draws, seed, chunk, mode, duration, report)
    report(duration if duration is not None else s.duration_s)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return job, chunk, arrays, peak_mb


def progress_bar(done: float, elapsed: float, out: TextIO) -> None:
    width = 30
    filled = int(round(width * done))
    eta = elapsed / done - elapsed if done > 0.01 else float('nan')
    out.write(
        f'\r[{"#" * filled}{"." * (width - filled)}] {100 * done:5.1f} %  {elapsed:5.0f} s'
        + (f'  ~{eta:.0f} s left' if eta == eta else '')
        + '   '
    )
    out.flush()


def run(
    s: Scenario,
    controllers: list[tuple[str, str, str]],
    runs: int,
    seed: int,
    mode: str = 'periodic',
    duration_s: float | None = None,
    workers: int | None = None,
    progress: bool | None = None,
) -> dict[str, Any]:
    """Fly runs draws with every controller; the result dictionary of ``--json``."""
    draws = mc.draw(runs, seed)
    spans = mc.chunks(runs)
    duration = s.duration_s if duration_s is None else duration_s
    jobs = [
        (len(spans) * ci + k, s, outer, inner, draws.rows(lo, hi), seed, k, mode, duration_s)
        for ci, (_, outer, inner) in enumerate(controllers)
        for k, (lo, hi) in enumerate(spans)
    ]
    workers = max(1, min(workers or os.cpu_count() or 1, len(jobs)))
    show = sys.stderr.isatty() if progress is None else progress
    ctx = multiprocessing.get_context('fork')
    shared = ctx.Array('d', len(jobs), lock=False)
    weights = np.array([hi - lo for _ in controllers for lo, hi in spans], float)
    started = time.perf_counter()
    results: dict[int, tuple[int, dict[str, np.ndarray]]] = {}
    peak_mb = 0.0
    with futures.ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker, initargs=(shared,)) as pool:
        pending = {pool.submit(_job, job) for job in jobs}
        while pending:
            done, pending = futures.wait(pending, timeout=0.5)
            for f in done:
                job, chunk, arrays, mb = f.result()
                results[job] = (chunk, arrays)
                peak_mb = max(peak_mb, mb)
            if show:
                fraction = float(np.sum(weights * np.minimum(np.array(shared[:]) / duration, 1.0)) / np.sum(weights))
                progress_bar(fraction, time.perf_counter() - started, sys.stderr)
    wall = time.perf_counter() - started
    if show:
        sys.stderr.write('\n')
    out: dict[str, Any] = {
        'scenario': s.name,
        'runs': runs,
        'seed': seed,
        'mode': mode,
        'duration_s': duration,
        'workers': workers,
        'chunk_runs': mc.CHUNK_RUNS,
        'wall_s': wall,
        'peak_worker_rss_mb': peak_mb,
        'spec': {
            'position_m': mc.DrawSpec().position_spec_m,
            'attitude_deg': mc.DrawSpec().attitude_spec_deg,
            'transient_s': s.transient_s,
        },
        'controllers': {},
    }
    per_run: dict[str, dict[str, np.ndarray]] = {}
    for ci, (label, outer, inner) in enumerate(controllers):
        parts = [results[len(spans) * ci + k][1] for k in range(len(spans))]
        arrays = mc.merge(parts)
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
        f'{result["wall_s"]:.1f} s wall on {result["workers"]} worker(s), '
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
