"""Headless lockstep simulator: plant, outer loop, inner loop, trigger and zero-order hold.

One loop over physics steps; the outer loop runs every outer period, the inner loop and its
trigger every inner period, and the plant holds the last *sent* command. Deterministic for a
seed. Used by ``./quad sim``, ``./quad reproduce``, the tests, and (batched, with a streaming
Sink) by the Monte Carlo (core/montecarlo.py).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from quad_attitude_ctl.core.base import make_inner
from quad_attitude_ctl.core.inner_loop import InnerLoop
from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, make_trigger
from quad_core import metrics
from quad_core.params import ParameterError, build
from quad_core.state import Measurement, RefSample
from quad_core.vehicles import Vehicle, get_vehicle
from quad_lab.core.scenarios import Scenario
from quad_plant.core.disturbances import DisturbanceParams, NoiseParams
from quad_plant.core.dynamics import QuadrotorPlant
from quad_plant.core.ground import GroundParams
from quad_position_ctl.core.base import OuterController, make_outer
from quad_position_ctl.core.references import make_reference


@dataclass
class SimResult:
    """Logs at every inner-loop sample (N rows; batch axis B second)."""

    scenario: Scenario
    mode: str
    t: np.ndarray  # (N,)
    position: np.ndarray  # (N, B, 3) true
    reference: np.ndarray  # (N, 3)
    euler: np.ndarray  # (N, B, 3) true
    setpoint: np.ndarray  # (N, B, 4) roll, pitch, yaw, thrust
    command: np.ndarray  # (N, B, 4) held by the plant (thrust, torques)
    reason: np.ndarray  # (N, B) NONE / EVENT / HEARTBEAT

    def report(self, row: int = 0) -> dict[str, Any]:
        """The metrics keys shared with ``./quad fly`` (docs/cli.md: JSON keys)."""
        s = self.scenario
        sends = self.reason[:, row] != 0
        out = {
            'scenario': s.name,
            'mode': self.mode,
            'duration_s': float(self.t[-1] - self.t[0]),
            'tracking': metrics.tracking_metrics(self.t, self.position[:, row], self.reference, s.transient_s),
            'attitude': metrics.attitude_metrics(self.t, self.euler[:, row], self.setpoint[:, row, :3]),
            'control': metrics.transmission_metrics(
                self.t[sends],
                heartbeats=int(np.sum(self.reason[:, row] == HEARTBEAT)),
                events=int(np.sum(self.reason[:, row] == EVENT)),
            ),
            'iadu': dict(zip(metrics.INPUTS, metrics.iadu(self.command[:, row]))),
            'samples': int(len(self.t)),
        }
        return out


def _steps(period: float, dt: float, what: str) -> int:
    n = int(round(period / dt))
    if n < 1 or abs(n * dt - period) > 1e-9 + 0.02 * period:
        raise ParameterError(f'{what} period {period:g} s is not a whole number of physics steps of {dt:g} s')
    return n


def build_plant(
    s: Scenario,
    batch: int = 1,
    seed: int | None = None,
    vehicles: Sequence[Vehicle] | None = None,
    disturbance_overrides: dict | None = None,
) -> QuadrotorPlant:
    """The plant of scenario s: its vehicle with the scenario's uncertainty, or one vehicle per
    row (a Monte Carlo's draws), with per-row step disturbances when given."""
    if vehicles is None:
        vehicles = get_vehicle(s.vehicle).scaled(**s.uncertainty)
    return QuadrotorPlant(
        vehicles,
        batch=batch,
        dt=s.physics_dt,
        disturbance=build(DisturbanceParams, s.disturbance, 'disturbance.'),
        noise=build(NoiseParams, s.noise, 'noise.'),
        seed=s.seed if seed is None else seed,
        disturbance_overrides=disturbance_overrides,
        ground=build(GroundParams, s.ground, 'ground.'),
    )


class Sink:
    """Receives every inner-loop sample of a lockstep run (the plant's truth, not its noise)."""

    def start(self, rows: int, batch: int) -> None:
        """Before the first sample: at most rows samples of batch vehicles will come."""

    def sample(
        self,
        t: float,
        truth: Measurement,
        ref: RefSample,
        setpoint: np.ndarray,
        command: np.ndarray,
        reason: np.ndarray,
    ) -> None:
        raise NotImplementedError


class FullLog(Sink):
    """Keeps every sample: the SimResult of a single run (memory grows with rows x batch)."""

    def start(self, rows: int, batch: int) -> None:
        self.n = 0
        self.t = np.zeros(rows)
        self.position = np.zeros((rows, batch, 3))
        self.reference = np.zeros((rows, 3))
        self.euler = np.zeros((rows, batch, 3))
        self.setpoint = np.zeros((rows, batch, 4))
        self.command = np.zeros((rows, batch, 4))
        self.reason = np.zeros((rows, batch), np.int8)

    def sample(
        self,
        t: float,
        truth: Measurement,
        ref: RefSample,
        setpoint: np.ndarray,
        command: np.ndarray,
        reason: np.ndarray,
    ) -> None:
        k = self.n
        self.t[k] = t
        self.position[k] = truth.position
        self.reference[k] = ref.position
        self.euler[k] = truth.euler
        self.setpoint[k] = setpoint
        self.command[k] = command
        self.reason[k] = reason
        self.n += 1

    def result(self, s: Scenario, mode: str) -> SimResult:
        n = self.n
        return SimResult(
            s,
            mode,
            self.t[:n],
            self.position[:n],
            self.reference[:n],
            self.euler[:n],
            self.setpoint[:n],
            self.command[:n],
            self.reason[:n],
        )


def build_loops(s: Scenario, mode: str, batch: int = 1) -> tuple[OuterController, InnerLoop]:
    """The scenario's outer controller and inner loop (controller and the mode's trigger), both
    on the nominal vehicle, for batch rows."""
    nominal = get_vehicle(s.vehicle)
    trigger_name, trigger_values = s.trigger_for(mode)
    outer_period, inner_period = 1.0 / s.outer_rate_hz, 1.0 / s.inner_rate_hz
    outer = make_outer(s.outer, nominal, s.outer_params, outer_period, batch)
    inner = InnerLoop(
        make_inner(s.inner, nominal, s.inner_params, inner_period, batch),
        make_trigger(trigger_name, trigger_values, inner_period, batch),
    )
    return outer, inner


def simulate(
    s: Scenario,
    mode: str = 'periodic',
    seed: int | None = None,
    duration_s: float | None = None,
    batch: int = 1,
    vehicles: Sequence[Vehicle] | None = None,
    disturbance_overrides: dict | None = None,
    sink: Sink | None = None,
    progress: Callable[[float], None] | None = None,
) -> Any:
    """Fly scenario s headless; mode 'periodic' sends every inner sample, 'event' uses its trigger.

    Returns the SimResult of every sample, or, with a sink, the sink after the run (a Monte
    Carlo streams its metrics instead of keeping 1000 runs of logs). vehicles: one true vehicle
    per row (the controllers still get the scenario's nominal one). progress(t) is called about
    once per simulated second."""
    if vehicles is not None:
        batch = len(vehicles)
    plant = build_plant(s, batch, seed, vehicles, disturbance_overrides)
    reference = make_reference(s.reference, s.reference_params)
    outer, inner = build_loops(s, mode, batch)
    n_outer = _steps(1.0 / s.outer_rate_hz, s.physics_dt, 'outer loop')
    n_inner = _steps(1.0 / s.inner_rate_hz, s.physics_dt, 'inner loop')
    duration = s.duration_s if duration_s is None else duration_s
    n_total = int(round(duration / s.physics_dt))
    n_progress = max(1, int(round(1.0 / s.physics_dt)))

    plant.reset(np.array(s.initial_position, float), s.initial_yaw)
    log = FullLog() if sink is None else sink
    log.start(n_total // n_inner + 1, batch)
    k = 0
    while k <= n_total:
        t = k * s.physics_dt
        # One odometry sample per instant, shared by both loops as over the graph (both nodes
        # hear the same message); the first one also starts both controllers, as a node starts
        # from the first odometry it receives.
        meas = plant.measure() if k % n_outer == 0 or k % n_inner == 0 else None
        if k % n_outer == 0:
            ref = reference.sample(t)
            if k == 0:
                outer.reset(meas, ref)
            setpoint = outer.update(meas, ref)
            if k == 0:
                inner.reset(meas, setpoint)
        if k % n_inner == 0:
            reason = inner.step(t, meas, setpoint)
            plant.command(inner.held)
            sample_ref = ref if k % n_outer == 0 else reference.sample(t)
            log.sample(t, plant.true_state(), sample_ref, setpoint, plant.applied_wrench, reason)
        if progress is not None and k % n_progress == 0:
            progress(t)
        # Integrate in one call up to the next loop instant (the plant is held in between).
        n = min(n_outer - k % n_outer, n_inner - k % n_inner, n_total - k)
        if n <= 0:
            break
        plant.step(n)
        k += n
    return log.result(s, mode) if sink is None else log
