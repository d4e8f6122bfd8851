"""``./quad reproduce``: each paper's scenario, its headline figure next to ours, and PNG figures
like the paper's. The targets are the table of docs/papers.md §7 (how ./quad reproduce checks each paper)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from quad_core import metrics
from quad_core.rotations import wrap_angle
from quad_lab import mc_runner
from quad_lab.core.lockstep import SimResult, simulate
from quad_lab.core.montecarlo import STATES, parse_controllers
from quad_lab.core.scenarios import get_scenario

PAPERS = ('000', '001', '002', '003')
MC_CONTROLLERS = 'hinf001,rct002,pd'


def _row(paper: str, metric: str, paper_value: Any, ours: Any, met: bool, **extra: Any) -> dict[str, Any]:
    return {'paper': paper, 'metric': metric, 'paper_value': paper_value, 'ours': ours, 'met': bool(met), **extra}


def _plt():
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    return plt


def outputs_000(r: SimResult) -> tuple[np.ndarray, np.ndarray]:
    """Paper 000's four outputs z, roll, pitch, yaw: (actual, desired), each (N, 4)."""
    actual = np.column_stack([r.position[:, 0, 2], r.euler[:, 0]])
    desired = np.column_stack([r.reference[:, 2], r.setpoint[:, 0, :3]])
    return actual, desired


def settling_000(r: SimResult, band_ratio: float = 0.02) -> list[float | None]:
    """Settling time of z, roll, pitch, yaw into a 2 % band of the initial error; an output that
    starts on its reference (roll) uses 2 % of the reference amplitude (docs/papers.md §1.4)."""
    actual, desired = outputs_000(r)
    err = actual - desired
    err[:, 1:] = wrap_angle(err[:, 1:])
    scale = np.abs(err[0]).copy()
    amplitude = np.max(np.abs(desired[:, 1:] - desired[0, 1:]), axis=0)
    scale[1:] = np.where(scale[1:] < 1e-9, np.maximum(amplitude, 1e-9), scale[1:])
    return [metrics.settling_time(r.t, err[:, j], band_ratio * scale[j])[0] for j in range(4)]


def _figure_000(results: dict[str, SimResult], path: str) -> None:
    plt = _plt()
    fig, axes = plt.subplots(3, 4, figsize=(16, 9))
    names = ('z (m)', 'roll (rad)', 'pitch (rad)', 'yaw (rad)')
    for label, r in results.items():
        actual, desired = outputs_000(r)
        for j in range(4):
            axes[0, j].plot(r.t, actual[:, j], label=label)
            axes[1, j].plot(r.t, actual[:, j] - desired[:, j], label=label)
            axes[2, j].plot(r.t, r.command[:, 0, j], label=label, lw=0.5)
    for j in range(4):
        axes[0, j].plot(r.t, desired[:, j], 'k--', lw=0.8, label='reference')
        axes[0, j].set_title(names[j])
        axes[1, j].set_title('error ' + names[j])
        axes[2, j].set_title(('u1 thrust (N)', 'tau_x (N m)', 'tau_y (N m)', 'tau_z (N m)')[j])
        for i in range(3):
            axes[i, j].set_xlim(0, 10)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle('paper 000: fuzzy-tuned RISE, without and with input uncertainty (first 10 s)')
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def reproduce_000(out: str, **_: Any) -> tuple[list[dict], list[str]]:
    results = {'no uncertainty': simulate(get_scenario('paper000')), 'Delta g': simulate(get_scenario('paper000_dg'))}
    rows = []
    for (label, r), bound, paper_value in zip(results.items(), (2.0, 3.0), ('< 2 s', 'about 1 s longer (< 3 s)')):
        settle = settling_000(r)
        worst = None if any(v is None for v in settle) else max(settle)
        rows.append(
            _row(
                '000',
                f'settling time, 2 % band, worst of z/roll/pitch/yaw ({label}, noise on), s',
                paper_value,
                worst,
                worst is not None and worst < bound,
                detail={'z': settle[0], 'roll': settle[1], 'pitch': settle[2], 'yaw': settle[3]},
            )
        )
    for label, r in results.items():
        actual, desired = outputs_000(r)
        late = r.t >= r.scenario.transient_s
        err = np.abs(actual[late] - desired[late])
        mean_err = float(np.max(np.mean(err, axis=0)))
        rows.append(
            _row(
                '000',
                f'steady-state error, largest mean |e| after {r.scenario.transient_s:g} s ({label}), m or rad',
                'about 0',
                mean_err,
                mean_err < 1e-2,
            )
        )
    path = os.path.join(out, 'paper000.png')
    _figure_000(results, path)
    return rows, [path]


def reproduce_001(
    out: str, runs: int = 1000, workers: int | None = None, progress: bool = False, **backend: Any
) -> tuple[list[dict], list[str]]:
    s = get_scenario('paper001')
    result = mc_runner.run(
        s, parse_controllers(MC_CONTROLLERS, s), runs, seed=1, workers=workers, progress=progress, **backend
    )
    path = os.path.join(out, 'paper001_montecarlo.png')
    mc_runner.box_plots(result, path)
    result.pop('_per_run')
    c = result['controllers']
    share = c['hinf001']['share_within_spec']
    rows = [
        _row(
            '001',
            f'share of {runs} Monte Carlo runs with steady-state position error < 5 cm and '
            'attitude error < 2 deg (cascade NL H-infinity)',
            'met on the mean of 1000 runs',
            share,
            share is not None and share >= 0.99,
            wall_s=result['wall_s'],
        )
    ]
    for _group, states in (('position', STATES[:3]), ('attitude', STATES[3:])):
        ise = {name: sum(c[name]['ise'][st]['mean'] for st in states) for name in c}
        rows.append(
            _row(
                '001',
                f'mean ISE summed over {"/".join(states)}: hinf001 vs rct002 vs pd (same draws)',
                'cascade far below the compared methods',
                {k: round(v, 6) for k, v in ise.items()},
                ise['hinf001'] < ise['rct002'] and ise['hinf001'] < ise['pd'],
            )
        )
    return rows, [path]


def _figure_tracking(results: dict[str, SimResult], path: str, title: str, events: SimResult | None = None) -> None:
    plt = _plt()
    panels = 4 if events is not None else 3
    fig, axes = plt.subplots(panels, 3, figsize=(15, 3.2 * panels))
    for label, r in results.items():
        err = r.position[:, 0] - r.reference
        for j in range(3):
            axes[0, j].plot(r.t, r.position[:, 0, j], label=label)
            axes[1, j].plot(r.t, err[:, j], label=label)
        axes[2, 0].plot(r.t, r.command[:, 0, 0], label=label, lw=0.6)
        axes[2, 1].plot(r.t, r.command[:, 0, 1], label=label, lw=0.6)
        axes[2, 2].plot(r.t, r.command[:, 0, 3], label=label, lw=0.6)
    for j, axis in enumerate('xyz'):
        axes[0, j].plot(r.t, r.reference[:, j], 'k--', lw=0.8, label='reference')
        axes[0, j].set_title(f'{axis} (m)')
        axes[1, j].set_title(f'error {axis} (m)')
    for j, name in enumerate(('thrust (N)', 'tau_x (N m)', 'tau_z (N m)')):
        axes[2, j].set_title(name)
    if events is not None:
        sends = events.t[events.reason[:, 0] != 0]
        gaps = np.diff(sends)
        axes[3, 0].stem(sends[1:], gaps, markerfmt=' ', basefmt=' ')
        axes[3, 0].set_title('inter-event time (s) at each event')
        axes[3, 1].hist(gaps, bins=40)
        axes[3, 1].set_title('inter-event times (s)')
        axes[3, 2].plot(sends, np.arange(1, len(sends) + 1))
        axes[3, 2].set_title('cumulative attitude-loop updates')
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def reproduce_002(out: str, **_: Any) -> tuple[list[dict], list[str]]:
    s = get_scenario('paper002')
    robust = simulate(s)
    nominal = simulate(s.with_changes(outer='rct002_nominal', inner='rct002_nominal'))
    rb, nm = (r.report()['tracking']['steady_state_xyz_m'] for r in (robust, nominal))
    paper = (0.2, 0.3, 0.04)
    rows = [
        _row(
            '002',
            'steady-state error x / y / z (mean |e| after 50 s), m',
            list(paper),
            [round(v, 4) for v in rb],
            all(o <= p for o, p in zip(rb, paper)),
        ),
        _row(
            '002',
            'robust better than nominal-only: steady-state x / y / z, m',
            'robust better',
            {'robust': [round(v, 4) for v in rb], 'nominal': [round(v, 4) for v in nm]},
            all(a < b for a, b in zip(rb, nm)),
        ),
    ]
    path = os.path.join(out, 'paper002.png')
    _figure_tracking(
        {'robust (RCT)': robust, 'nominal only': nominal}, path, 'paper 002: robust compensation vs nominal PD'
    )
    return rows, [path]


def reproduce_003(out: str, **_: Any) -> tuple[list[dict], list[str]]:
    s = get_scenario('paper003')
    periodic = simulate(s, 'periodic')
    event = simulate(s, 'event')
    rep = event.report()
    samples = len(event.t) - 1  # 10,000 sampling periods
    sends = rep['control']['sent']
    per_10k = sends * 10000.0 / samples
    late = event.t >= s.transient_s
    worst = float(np.max(np.abs(event.position[late, 0] - event.reference[late])))
    min_gap = rep['control']['min_inter_event_s']
    sample = 1.0 / s.inner_rate_hz
    rows = [
        _row(
            '003',
            'attitude-loop updates (transmissions) per 10,000 samples, event-triggered',
            778,
            round(per_10k, 1),
            per_10k <= 778,
            periodic=periodic.report()['control']['sent'],
            heartbeats=rep['control']['heartbeats'],
        ),
        _row(
            '003',
            f'largest position error after the transient (t >= {s.transient_s:g} s), m',
            '< 0.03',
            round(worst, 5),
            worst < 0.03,
        ),
        _row(
            '003',
            'minimum inter-event time (no Zeno behaviour), s',
            '> 0 (Theorem 5.4)',
            min_gap,
            min_gap is not None and min_gap >= sample - 1e-9,
        ),
    ]
    path = os.path.join(out, 'paper003.png')
    _figure_tracking(
        {'time-triggered': periodic, 'event-triggered': event},
        path,
        'paper 003: event-triggered adaptive fuzzy control',
        events=event,
    )
    return rows, [path]


REPRODUCERS: dict[str, Callable[..., tuple[list[dict], list[str]]]] = {
    '000': reproduce_000,
    '001': reproduce_001,
    '002': reproduce_002,
    '003': reproduce_003,
}


def reproduce(
    papers: list[str],
    out: str,
    runs: int = 1000,
    workers: int | None = None,
    progress: bool = False,
    backend: str = 'dask',
    scheduler: str | None = None,
) -> dict[str, Any]:
    os.makedirs(out, exist_ok=True)
    rows: list[dict] = []
    figures: list[str] = []
    timing = {}
    for paper in papers:
        started = time.perf_counter()
        r, f = REPRODUCERS[paper](
            out, runs=runs, workers=workers, progress=progress, backend=backend, scheduler=scheduler
        )
        timing[paper] = round(time.perf_counter() - started, 1)
        rows += r
        figures += f
    return {'rows': rows, 'figures': figures, 'wall_s': timing, 'all_met': all(r['met'] for r in rows)}


def table(result: dict[str, Any]) -> str:
    def show(v: Any) -> str:
        if isinstance(v, float):
            return f'{v:.4g}'
        if isinstance(v, dict):
            return ', '.join(f'{k} {show(x)}' for k, x in v.items())
        if isinstance(v, list):
            return ' / '.join(show(x) for x in v)
        return '-' if v is None else str(v)

    lines = ['| paper | metric | paper | ours | met |', '|---|---|---|---|---|']
    for r in result['rows']:
        lines.append(
            f'| {r["paper"]} | {r["metric"]} | {show(r["paper_value"])} | {show(r["ours"])} | '
            f'{"yes" if r["met"] else "NO"} |'
        )
    return '\n'.join(lines)
