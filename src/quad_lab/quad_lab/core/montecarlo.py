"""Monte Carlo over parameter, disturbance and noise draws (docs/papers.md §2.6, paper 001 section 6).

Every run draws mass, the three principal inertias, the three linear and three angular drag
coefficients uniformly within +-spread of nominal, a step on each force and torque component
(random magnitude and sign, random onset), and fresh random forces, moments and sensor noise
(the plant's seeded generators, one stream per row). The controllers always get the nominal
vehicle. All runs of a chunk fly in one vectorised lockstep loop over the batch axis: the same
``simulate``, plant and controller code as a single run, with a streaming sink instead of full
logs. Chunks have a fixed size, so the result for a seed does not depend on how many worker
processes share the chunks; every controller in a comparison flies the same draws.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from quad_attitude_ctl.core.base import inner_registry
from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, NONE
from quad_core.compiled import kernel
from quad_core.params import ParameterError
from quad_core.rotations import euler_of, wrapped
from quad_core.state import Measurement, RefSample
from quad_core.vehicles import get_vehicle
from quad_lab.core.lockstep import Sink, simulate
from quad_lab.core.scenarios import Scenario
from quad_position_ctl.core.base import outer_registry

CHUNK_RUNS = 500
STATES = ('x', 'y', 'z', 'roll', 'pitch', 'yaw')
INPUTS = ('thrust', 'tau_x', 'tau_y', 'tau_z')
PERCENTILES = (5, 25, 50, 75, 95)


@dataclass(frozen=True)
class DrawSpec:
    """What a run draws (docs/papers.md §2.6; magnitudes [S] there)."""

    spread: float = 0.5  # parameters uniform in nominal x [1 - spread, 1 + spread]
    step_force: tuple = (0.1, 0.5)  # N, magnitude range per world axis, random sign
    step_torque: tuple = (0.005, 0.02)  # N m, per body axis, random sign
    step_onset: tuple = (5.0, 50.0)  # s, per component
    position_spec_m: float = 0.05  # steady state: max |e| per axis below this
    attitude_spec_deg: float = 2.0  # steady state: mean |e| per angle below this


@dataclass
class Draws:
    mass: np.ndarray  # (N,) factors
    inertia: np.ndarray  # (N, 3)
    drag_linear: np.ndarray  # (N, 3)
    drag_angular: np.ndarray  # (N, 3)
    step_force: np.ndarray  # (N, 3) N
    step_force_time: np.ndarray
    step_torque: np.ndarray  # (N, 3) N m
    step_torque_time: np.ndarray

    def rows(self, lo: int, hi: int) -> Draws:
        return Draws(**{f.name: getattr(self, f.name)[lo:hi] for f in dataclasses.fields(self)})

    def __len__(self) -> int:
        return len(self.mass)


def draw(runs: int, seed: int, spec: DrawSpec = DrawSpec()) -> Draws:
    """The per-run draws for runs runs, reproducible from seed."""
    if runs < 1:
        raise ParameterError(f'runs must be at least 1, got {runs}')
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
    lo, hi = 1.0 - spec.spread, 1.0 + spec.spread

    def factors(*shape: int) -> np.ndarray:
        return rng.uniform(lo, hi, (runs, *shape))

    def steps(bounds: tuple) -> np.ndarray:
        return rng.uniform(*bounds, (runs, 3)) * rng.choice([-1.0, 1.0], (runs, 3))

    return Draws(
        mass=factors(),
        inertia=factors(3),
        drag_linear=factors(3),
        drag_angular=factors(3),
        step_force=steps(spec.step_force),
        step_force_time=rng.uniform(*spec.step_onset, (runs, 3)),
        step_torque=steps(spec.step_torque),
        step_torque_time=rng.uniform(*spec.step_onset, (runs, 3)),
    )


class MetricsSink(Sink):
    """Streams per-run metrics: ISE per state, IADU per input, and the steady-state errors.

    ISE_i = sum e_i^2 dt over every inner sample (e = truth - reference for x, y, z; truth -
    setpoint for the angles, as attitude_metrics); IADU_j = sum |u_k - u_{k-1}| of the applied
    command (docs/papers.md §2.6). Steady state (t >= transient_s): the largest per-axis position error
    and the mean absolute error per angle. Every sample counts: the attitude error against a
    setpoint that carries sensor noise is not smooth (sampled at 100 Hz its ISE moved by up to
    10 %). Per run also the tracking RMS and max of the position error norm over the whole
    flight (as ``./quad sim`` reports them), the steady-state mean |e| per axis, and the
    ``control`` traffic: sends, rule events, heartbeats and the shortest time between sends."""

    def __init__(self, transient_s: float, sample_dt: float) -> None:
        self.transient_s = transient_s
        self.dt = sample_dt

    def start(self, rows: int, batch: int) -> None:
        self.squares = np.zeros((batch, 6))  # sum of e^2 over the samples
        self.iadu = np.zeros((batch, 4))
        self.last_command = np.zeros((batch, 4))
        self.steady_position = np.zeros(batch)
        self.steady_attitude_sum = np.zeros((batch, 3))
        self.steady_samples = 0
        self.steady_abs_sum = np.zeros((batch, 3))
        self.norm_sq_sum = np.zeros(batch)
        self.norm_sq_max = np.zeros(batch)
        self.samples = 0
        self.sends = {'sent': np.zeros(batch, int), 'events': np.zeros(batch, int), 'heartbeats': np.zeros(batch, int)}
        self.last_send = np.full(batch, -np.inf)
        self.min_gap = np.full(batch, np.inf)

    def _count(self, t: float, reason: np.ndarray) -> None:
        sent = reason != NONE
        self.sends['sent'] += sent
        self.sends['events'] += reason == EVENT
        self.sends['heartbeats'] += reason == HEARTBEAT
        if sent.all():  # periodic: no masks (a 1000-run Monte Carlo calls this 65,000 times)
            np.minimum(self.min_gap, t - self.last_send, out=self.min_gap)
            self.last_send.fill(t)
            return
        self.min_gap = np.where(sent, np.minimum(self.min_gap, t - self.last_send), self.min_gap)
        self.last_send = np.where(sent, t, self.last_send)

    def sample(
        self,
        t: float,
        truth: Measurement,
        ref: RefSample,
        setpoint: np.ndarray,
        command: np.ndarray,
        reason: np.ndarray,
    ) -> None:
        steady = t >= self.transient_s - 1e-9
        accumulate_errors(
            truth.position, np.asarray(ref.position, float).reshape(-1, 3), truth.quat, setpoint, command,
            self.last_command, self.samples > 0, steady, self.squares, self.iadu, self.norm_sq_sum,
            self.norm_sq_max, self.steady_abs_sum, self.steady_position, self.steady_attitude_sum,
        )  # fmt: skip
        self.samples += 1
        self._count(t, reason)
        if steady:
            self.steady_samples += 1

    @property
    def ise(self) -> np.ndarray:
        """ISE per run and state so far (B, 6)."""
        return self.squares * self.dt

    def arrays(self) -> dict[str, np.ndarray]:
        """Per-run arrays; the steady-state ones are NaN when the run ended before transient_s."""
        rows = len(self.ise)
        out = {
            'ise': self.ise,
            'iadu': self.iadu,
            'tracking_rms_m': np.sqrt(self.norm_sq_sum / max(1, self.samples)),
            'tracking_max_m': np.sqrt(self.norm_sq_max),
            'samples': np.full(rows, self.samples),
            **{key: count.copy() for key, count in self.sends.items()},
            'min_inter_event_s': self.min_gap.copy(),
        }
        if self.steady_samples == 0:
            out['steady_position_m'] = np.full(rows, np.nan)
            out['steady_attitude_deg'] = np.full((rows, 3), np.nan)
            out['steady_xyz_m'] = np.full((rows, 3), np.nan)
            return out
        out['steady_position_m'] = self.steady_position
        out['steady_attitude_deg'] = np.degrees(self.steady_attitude_sum / self.steady_samples)
        out['steady_xyz_m'] = self.steady_abs_sum / self.steady_samples
        return out


@kernel(
    signature='void('
    + ', '.join(
        ['f8[:, :]'] * 6 + ['b1', 'b1'] + ['f8[:, :]', 'f8[:, :]', 'f8[:]', 'f8[:]', 'f8[:, :]', 'f8[:]', 'f8[:, :]']
    )
    + ')'
)
def accumulate_errors(
    position: np.ndarray,
    ref_position: np.ndarray,
    quat: np.ndarray,
    setpoint: np.ndarray,
    command: np.ndarray,
    last_command: np.ndarray,
    has_last: bool,
    steady: bool,
    squares: np.ndarray,
    iadu: np.ndarray,
    norm_sq_sum: np.ndarray,
    norm_sq_max: np.ndarray,
    steady_abs_sum: np.ndarray,
    steady_position: np.ndarray,
    steady_attitude_sum: np.ndarray,
) -> None:
    """One sample of MetricsSink, row by row, in place: the squared position and wrapped attitude
    errors (e = true - reference; the attitude against the setpoint roll, pitch, yaw), |du| of
    the command since last_command (then last_command = command), the squared error norm's sum
    and max and, after the transient (steady), |e| per axis, the largest |e| and |e_att|.
    ref_position is one row for all or one per row."""
    shared_ref = ref_position.shape[0] == 1
    for i in range(position.shape[0]):
        r = 0 if shared_ref else i
        e0, e1, e2 = (
            position[i, 0] - ref_position[r, 0],
            position[i, 1] - ref_position[r, 1],
            position[i, 2] - ref_position[r, 2],
        )
        roll, pitch, yaw = euler_of(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3])
        a0, a1, a2 = wrapped(roll - setpoint[i, 0]), wrapped(pitch - setpoint[i, 1]), wrapped(yaw - setpoint[i, 2])
        for k in range(4):
            if has_last:
                iadu[i, k] += abs(command[i, k] - last_command[i, k])
            last_command[i, k] = command[i, k]
        squares[i, 0] += e0 * e0
        squares[i, 1] += e1 * e1
        squares[i, 2] += e2 * e2
        squares[i, 3] += a0 * a0
        squares[i, 4] += a1 * a1
        squares[i, 5] += a2 * a2
        norm_sq = e0 * e0 + e1 * e1 + e2 * e2
        norm_sq_sum[i] += norm_sq
        norm_sq_max[i] = max(norm_sq_max[i], norm_sq)
        if steady:
            steady_abs_sum[i, 0] += abs(e0)
            steady_abs_sum[i, 1] += abs(e1)
            steady_abs_sum[i, 2] += abs(e2)
            steady_position[i] = max(steady_position[i], abs(e0), abs(e1), abs(e2))
            steady_attitude_sum[i, 0] += abs(a0)
            steady_attitude_sum[i, 1] += abs(a1)
            steady_attitude_sum[i, 2] += abs(a2)


def parse_controllers(spec: str, scenario: Scenario) -> list[tuple[str, str, str]]:
    """'hinf001,rct002,pd' or 'outer/inner' items -> [(label, outer, inner)]; '' = the scenario's."""
    outers, inners = outer_registry(), inner_registry()
    items = [c.strip() for c in spec.split(',') if c.strip()] if spec else []
    if not items:
        return [
            (
                scenario.outer if scenario.outer == scenario.inner else f'{scenario.outer}/{scenario.inner}',
                scenario.outer,
                scenario.inner,
            )
        ]
    out = []
    for item in items:
        outer, _, inner = item.partition('/')
        inner = inner or outer
        for name, known, what in ((outer, outers, 'outer'), (inner, inners, 'inner')):
            if name not in known:
                raise ParameterError(
                    f'unknown {what} controller {name!r} in --controllers (known: {", ".join(sorted(known))})'
                )
        out.append((item, outer, inner))
    if len({label for label, _, _ in out}) != len(out):
        raise ParameterError(f'--controllers names a controller twice: {spec}')
    return out


def run_seed(seed: int, run: int) -> int:
    """The plant's seed of run number run (from 0) of a Monte Carlo of seed seed: per run, so a
    run flies the same whichever chunk, worker or backend it lands in."""
    return int(np.random.SeedSequence([seed, 2, run]).generate_state(1)[0])


def run_chunk(
    s: Scenario,
    outer: str,
    inner: str,
    draws: Draws,
    seed: int,
    first_run: int,
    mode: str = 'periodic',
    duration_s: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> dict[str, np.ndarray]:
    """Fly one chunk of draws, runs first_run, first_run + 1, ... of the Monte Carlo, in one
    batch with the given cascade; per-run arrays."""
    nominal = get_vehicle(s.vehicle)
    vehicles = [
        nominal.scaled(
            mass=float(draws.mass[i]),
            inertia=tuple(draws.inertia[i]),
            drag_linear=tuple(draws.drag_linear[i]),
            drag_angular=tuple(draws.drag_angular[i]),
        )
        for i in range(len(draws))
    ]
    overrides = {
        'step_force': draws.step_force,
        'step_force_time': draws.step_force_time,
        'step_torque': draws.step_torque,
        'step_torque_time': draws.step_torque_time,
    }
    sink = MetricsSink(s.transient_s, 1.0 / s.inner_rate_hz)
    simulate(
        s.with_changes(
            outer=outer,
            inner=inner,
            # A scenario's controller parameters are its own controllers'; another law gets its defaults.
            outer_params=s.outer_params if outer == s.outer else {},
            inner_params=s.inner_params if inner == s.inner else {},
        ),
        mode,
        seed=[run_seed(seed, first_run + i) for i in range(len(draws))],
        duration_s=duration_s,
        vehicles=vehicles,
        disturbance_overrides=overrides,
        sink=sink,
        progress=progress,
    )
    return sink.arrays()


def chunks(runs: int, size: int | None = None) -> list[tuple[int, int]]:
    """[lo, hi) spans of at most size runs (default CHUNK_RUNS)."""
    size = CHUNK_RUNS if size is None else size
    if size < 1:
        raise ParameterError(f'a chunk needs at least 1 run, got {size}')
    return [(lo, min(lo + size, runs)) for lo in range(0, runs, size)]


def _stats(values: np.ndarray) -> dict[str, float | None]:
    if not np.all(np.isfinite(values)):
        return {'mean': None, 'std': None, **{f'p{q}': None for q in PERCENTILES}}
    out = {'mean': float(np.mean(values)), 'std': float(np.std(values))}
    for q, v in zip(PERCENTILES, np.percentile(values, PERCENTILES)):
        out[f'p{q}'] = float(v)
    return out


def within_spec(arrays: dict[str, np.ndarray], spec: DrawSpec = DrawSpec()) -> np.ndarray | None:
    """Per run: within the steady-state spec; None when the runs ended before its window."""
    if not np.all(np.isfinite(arrays['steady_position_m'])):
        return None
    return (arrays['steady_position_m'] < spec.position_spec_m) & np.all(
        arrays['steady_attitude_deg'] < spec.attitude_spec_deg, axis=1
    )


def summarise(arrays: dict[str, np.ndarray], spec: DrawSpec = DrawSpec()) -> dict[str, Any]:
    """Statistics over runs, and the share of runs within the steady-state spec."""
    within = within_spec(arrays, spec)
    evaluated = within is not None
    return {
        # None when the runs ended before the steady-state window (a shortened --duration).
        'share_within_spec': float(np.mean(within)) if evaluated else None,
        'runs_within_spec': int(np.sum(within)) if evaluated else None,
        'control': traffic(arrays),
        'ise': {name: _stats(arrays['ise'][:, j]) for j, name in enumerate(STATES)},
        'iadu': {name: _stats(arrays['iadu'][:, j]) for j, name in enumerate(INPUTS)},
        'steady_state': {
            'position_max_m': _stats(arrays['steady_position_m']),
            'attitude_mean_deg': {
                name: _stats(arrays['steady_attitude_deg'][:, j]) for j, name in enumerate(STATES[3:])
            },
        },
    }


def traffic(arrays: dict[str, np.ndarray]) -> dict[str, Any]:
    """The ``control`` messages over the runs: totals, the saving against sending every sample
    (what periodic mode sends) and the shortest time between two sends of any run."""
    samples, sent = int(np.sum(arrays['samples'])), int(np.sum(arrays['sent']))
    gaps = arrays['min_inter_event_s'][np.isfinite(arrays['min_inter_event_s'])]
    return {
        'samples': samples,
        'sent': sent,
        'events': int(np.sum(arrays['events'])),
        'heartbeats': int(np.sum(arrays['heartbeats'])),
        'saving_pct': 100.0 * (1.0 - sent / samples) if samples else 0.0,
        'min_inter_event_s': float(np.min(gaps)) if len(gaps) else None,
    }


def merge(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
