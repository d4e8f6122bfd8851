"""The traffic/tracking trade-off of a trigger (docs/triggers.md, "Sweeping and tuning").

A sweep flies one scenario headless with every point of a grid over trigger parameters, each
point on the same RUNS realisations of noise and wind (rows of one batch: the plant draws the
same numbers for a row whatever the commands, so a row is the same experiment under every
trigger), and the periodic loop on those rows as the baseline. A point's score, per row and
then over the rows: the share of ``control`` messages saved against sending every sample, and
the tracking RMS and max of the position error relative to the periodic row. With ``draws``
the rows also get the Monte Carlo's vehicle and step-disturbance draws (core/montecarlo.py).

Pure numpy and the lockstep; the worker processes are sweep_runner.py's.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from quad_attitude_ctl.core.triggers import TRIGGERS, make_trigger
from quad_core.params import ParameterError
from quad_lab.core import montecarlo as mc
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import Scenario

# By default a run may be worse than the mean bound by this factor (the demo's target: mean <=
# 1.10x, no run above 1.2x).
ROW_BOUND_FACTOR = 1.2 / 1.1


@dataclass(frozen=True)
class Axis:
    """One swept parameter of one trigger: 'relative.margin_thrust' over values."""

    trigger: str
    name: str
    values: tuple[float, ...]


def parse_axis(text: str) -> Axis:
    """'TRIGGER.PARAM=v1,v2,...' or 'TRIGGER.PARAM=lo:hi:n' (n values spaced geometrically,
    or linearly when lo is 0)."""
    key, sep, spec = text.partition('=')
    trigger, dot, name = key.strip().partition('.')
    if not sep or not dot or not spec.strip():
        raise ParameterError(f'expected TRIGGER.PARAM=v1,v2 or TRIGGER.PARAM=lo:hi:n, got {text!r}')
    known = [f.name for f in dataclasses.fields(TRIGGERS.get_class(trigger).Params)]
    if name not in known:
        raise ParameterError(f'trigger {trigger!r} has no parameter {name!r} (known: {", ".join(known)})')
    try:
        if ':' in spec:
            lo, hi, n = spec.split(':')
            values = _spaced(float(lo), float(hi), int(n))
        else:
            values = tuple(float(v) for v in spec.split(','))
    except ValueError:
        raise ParameterError(f'{key}: values must be numbers (v1,v2 or lo:hi:n), got {spec!r}') from None
    if not all(math.isfinite(v) for v in values):
        raise ParameterError(f'{key}: values must be finite, got {spec!r}')
    return Axis(trigger, name, values)


def _spaced(lo: float, hi: float, n: int) -> tuple[float, ...]:
    if n < 1:
        raise ValueError('n < 1')
    if n == 1:
        return (lo,)
    if lo > 0 and hi > 0:
        return tuple(float(v) for v in np.geomspace(lo, hi, n))
    return tuple(float(v) for v in np.linspace(lo, hi, n))


# The grid a trigger gets when the command line gives none for it, sized for the demo's vehicle
# (paper 002's, hover thrust 15.7 N; the plain PD attitude loop diverges when every command is
# held 0.2 s, docs/results.md): thresholds around the ones that matter there and heartbeats of
# 0.25-0.3 s, below the 0.5 s after which the Crazyflie's commander levels the vehicle. No zero torque
# margin: without sensor noise a zero band fires on rounding and never lets the heartbeat speak.
DEFAULT_AXES = {
    'relative': {
        'delta': (0.0,),
        'margin_thrust': (0.25,),
        'margin_torque': (0.01, 0.02, 0.03),
        'min_inter_event_s': (0.02, 0.08, 0.13, 0.16),
        'max_silence_s': (0.3,),
    },
    'noise_aware': {
        'margin_torque': (0.002, 0.01),
        'k_sigma': (2.0, 3.0, 4.0),
        'min_inter_event_s': (0.02, 0.1, 0.15),
        'max_silence_s': (0.3,),
    },
    'dynamic': {
        'margin_torque': (0.015, 0.025),
        'theta': (0.3, 1.0),
        'beta': (1.0, 5.0),
        'min_inter_event_s': (0.04, 0.1),
        'max_silence_s': (0.3,),
    },
    'lowpass': {
        'tau_s': (0.035, 0.04, 0.05, 0.06),
        'margin_thrust': (0.5,),
        'margin_torque': (0.0075, 0.01, 0.0125, 0.015, 0.0175, 0.025),
        'theta': (0.3, 1.0),
        'beta': (5.0,),
        'max_silence_s': (0.25, 0.3),
    },
    'state_error': {'sigma0': (1e-4, 3e-4, 1e-3, 3e-3), 'max_silence_s': (0.3,)},
    'adaptive': {'sigma0': (1e-5, 5e-5, 2e-4, 1e-3), 'max_silence_s': (0.3,)},
}


def default_axes(trigger: str) -> list[Axis]:
    return [Axis(trigger, name, values) for name, values in DEFAULT_AXES.get(trigger, {}).items()]


@dataclass(frozen=True)
class Point:
    """One trigger configuration: its name and parameter values (the rest take its defaults)."""

    trigger: str
    values: dict = field(default_factory=dict)


def base_values(s: Scenario, trigger: str) -> dict[str, float]:
    """The scenario's parameters when it flies this trigger, else the trigger's defaults."""
    return dict(s.trigger_params) if trigger == s.trigger else {}


def grid(s: Scenario, axes: list[Axis], triggers: list[str]) -> list[Point]:
    """Every combination of the axes of each trigger, over the scenario's (or the default)
    parameters; a trigger without axes is one point. Points that the trigger refuses (e.g. a
    heartbeat shorter than the minimum inter-event time) are left out."""
    points = []
    for trigger in triggers:
        own = [a for a in axes if a.trigger == trigger]
        for combo in itertools.product(*(a.values for a in own)):
            values = {**base_values(s, trigger), **{a.name: v for a, v in zip(own, combo)}}
            try:
                make_trigger(trigger, values, 1.0 / s.inner_rate_hz)
            except ParameterError:
                continue
            points.append(Point(trigger, values))
    stray = {a.trigger for a in axes} - set(triggers)
    if stray:
        raise ParameterError(f'--grid names trigger(s) not swept: {", ".join(sorted(stray))} (add --trigger)')
    return points


def fly_rows(
    s: Scenario,
    point: Point | None,
    runs: int,
    seed: int,
    duration_s: float | None = None,
    draws: bool = False,
) -> dict[str, np.ndarray]:
    """Per-row metrics of RUNS rows flown with the trigger of point (None: periodic)."""
    mode = 'periodic' if point is None else 'event'
    flown = s if point is None else s.with_changes(trigger=point.trigger, trigger_params=dict(point.values))
    if draws:
        # The Monte Carlo's draws and per-run seeds: a point equals ``./quad montecarlo`` with its trigger.
        drawn = mc.draw(runs, seed)
        parts = [
            mc.run_chunk(flown, s.outer, s.inner, drawn.rows(lo, hi), seed, lo, mode, duration_s)
            for lo, hi in mc.chunks(runs)
        ]
        return mc.merge(parts)
    sink = mc.MetricsSink(s.transient_s, 1.0 / s.inner_rate_hz)
    simulate(flown, mode, seed=seed, duration_s=duration_s, batch=runs, sink=sink)
    return sink.arrays()


def score(rows: dict[str, np.ndarray], periodic: dict[str, np.ndarray]) -> dict[str, Any]:
    """A point against the periodic rows: saving and ratios per row, their mean and worst."""
    saving = 100.0 * (1.0 - rows['sent'] / rows['samples'])
    rms_ratio = rows['tracking_rms_m'] / periodic['tracking_rms_m']
    max_ratio = rows['tracking_max_m'] / periodic['tracking_max_m']
    gaps = rows['min_inter_event_s'][np.isfinite(rows['min_inter_event_s'])]
    steady = rows['steady_xyz_m']
    within = mc.within_spec(rows)
    return {
        'saving_pct': float(np.mean(saving)),
        'saving_pct_min': float(np.min(saving)),
        'sent_per_run': float(np.mean(rows['sent'])),
        'events_per_run': float(np.mean(rows['events'])),
        'heartbeats_per_run': float(np.mean(rows['heartbeats'])),
        'samples_per_run': int(rows['samples'][0]),
        'rms_ratio': float(np.mean(rms_ratio)),
        'rms_ratio_max': float(np.max(rms_ratio)),
        'max_ratio': float(np.mean(max_ratio)),
        'max_ratio_max': float(np.max(max_ratio)),
        'rms_m': float(np.mean(rows['tracking_rms_m'])),
        'min_inter_event_s': float(np.min(gaps)) if len(gaps) else None,
        'steady_xyz_m_max': None if not np.all(np.isfinite(steady)) else [float(v) for v in steady.max(axis=0)],
        'share_within_spec': None if within is None else float(np.mean(within)),
        'rms_ratio_per_run': [float(v) for v in rms_ratio],
    }


def pareto(scores: list[dict[str, Any]]) -> list[int]:
    """Indices of the points no other point beats on both saving (higher) and RMS ratio
    (lower), by increasing saving."""
    order = sorted(range(len(scores)), key=lambda i: (-scores[i]['saving_pct'], scores[i]['rms_ratio']))
    front, best_ratio = [], math.inf
    for i in order:
        if scores[i]['rms_ratio'] < best_ratio:
            front.append(i)
            best_ratio = scores[i]['rms_ratio']
    return front[::-1]


@dataclass(frozen=True)
class Bounds:
    """What the chosen point must keep: the mean and every run's tracking RMS ratio to periodic,
    and optionally the scenario's own spec (steady-state mean |e| per axis, share of runs within
    the Monte Carlo's 5 cm / 2 deg)."""

    max_rms_ratio: float = 1.1
    max_row_rms_ratio: float = 1.2
    max_steady_xyz_m: tuple[float, float, float] | None = None
    min_within_spec: float | None = None

    def met(self, sc: dict[str, Any]) -> bool:
        ok = sc['rms_ratio'] <= self.max_rms_ratio and sc['rms_ratio_max'] <= self.max_row_rms_ratio
        if self.max_steady_xyz_m is not None:
            steady = sc['steady_xyz_m_max']
            ok = ok and isinstance(steady, (list, tuple)) and all(v <= b for v, b in zip(steady, self.max_steady_xyz_m))
        if self.min_within_spec is not None:
            ok = ok and sc['share_within_spec'] is not None and sc['share_within_spec'] >= self.min_within_spec
        return bool(ok)


def choose(scores: list[dict[str, Any]], bounds: Bounds) -> int | None:
    """The point that saves most within bounds (ties: the lower RMS ratio); None if none does."""
    feasible = [i for i, sc in enumerate(scores) if bounds.met(sc)]
    if not feasible:
        return None
    return max(feasible, key=lambda i: (scores[i]['saving_pct'], -scores[i]['rms_ratio']))
