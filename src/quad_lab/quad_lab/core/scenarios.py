"""Named scenarios: everything a flight needs, used alike by the lockstep simulator and the graph.

A scenario is data. ``node_parameters`` turns it into the ROS parameters of each node, so
``./quad sim`` and ``./quad fly`` run the same configuration.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from quad_core.params import ParameterError

DEFAULT_SCENARIO = 'demo'


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    vehicle: str
    reference: str
    outer: str
    inner: str
    trigger: str
    duration_s: float
    transient_s: float
    outer_rate_hz: float = 50.0
    inner_rate_hz: float = 100.0
    physics_dt: float = 0.001
    odom_rate_hz: float = 100.0
    initial_position: tuple = (0.0, 0.0, 1.0)
    initial_yaw: float = 0.0
    uncertainty: dict = field(default_factory=dict)
    disturbance: dict = field(default_factory=dict)
    noise: dict = field(default_factory=dict)
    ground: dict = field(default_factory=dict)  # GroundParams values (quad_plant.core.ground)
    reference_params: dict = field(default_factory=dict)
    outer_params: dict = field(default_factory=dict)
    inner_params: dict = field(default_factory=dict)
    trigger_params: dict = field(default_factory=dict)
    seed: int = 1
    # Over the ROS graph: None flies on wall time; a factor below 1 flies on simulated time at
    # that real-time factor (1 kHz loops in Python nodes do not keep up with the wall clock).
    graph_rtf: float | None = None

    def with_changes(self, **changes: Any) -> Scenario:
        return dataclasses.replace(self, **changes)

    def trigger_for(self, mode: str) -> tuple[str, dict]:
        if mode == 'periodic':
            return 'periodic', {}
        if mode == 'event':
            return self.trigger, dict(self.trigger_params)
        raise ParameterError(f"mode must be 'periodic' or 'event', got {mode!r}")


# A 1 cm / 0.2 deg class sensor and a light random wind: the demo shows the saving under noise.
_LIGHT_NOISE = {'position_std': (0.005, 0.005, 0.005), 'velocity_std': 0.01, 'angle_std': 0.002, 'rate_std': 0.005}

SCENARIOS: dict[str, Scenario] = {}


def _add(s: Scenario) -> None:
    SCENARIOS[s.name] = s


# The demo's PD attitude law looks 50 ms ahead under the torque it commands (docs/triggers.md, "A
# PD law that knows its torque is held"): in event mode the plant holds a torque 0.07-0.25 s, and
# the plain law (60 s^-2, 12 s^-1) diverges when every torque is held 0.2 s. Periodic mode flies
# the same law (its RMS is 2.5 % below the plain PD's), so a ratio to periodic compares one law.
_DEMO_PD = {'lookahead_s': 0.05}
_CIRCLE = {'start': (0.0, 0.0, 1.0), 'radius': 1.0, 'period': 20.0, 'ramp_s': 4.0}
# The demo's trigger is what ./quad tune-trigger chose over 1440 runs of seed 1 with every run
# within 1.18x periodic (docs/results.md, "The trade-off"): a band of 0.5 N of thrust and
# 0.0125 N m per torque on the command low-passed with 60 ms, heartbeat after 0.25 s (below the
# 0.5 s after which a Crazyflie levels itself). The filter keeps the sensor noise the PD law
# passes to its torque inside the band; the PD's lookahead (_DEMO_PD) keeps the loop stable
# while a torque is held.
_DEMO_TRIGGER = {
    'tau_s': 0.06,
    'delta': 0.0,
    'margin_thrust': 0.5,
    'margin_torque': 0.0125,
    'theta': 1.0,
    'beta': 5.0,
    'eta0': 0.0,
    'min_inter_event_s': 0.0,
    'max_silence_s': 0.25,
}
# Paper 002's RCT cascade: the point ./quad tune-trigger chose within paper 002's steady-state
# bounds over 10 runs (docs/results.md, "The trade-off"). Its robust filter passes the angle
# noise to the torque with a gain of f g, so only a long low-pass (0.2 s) lets it skip samples
# without losing x/y accuracy; the 1.5 N thrust band keeps z within its 4 cm.
_TRIGGER_002 = {
    'tau_s': 0.2,
    'delta': 0.0,
    'margin_thrust': 1.5,
    'margin_torque': 0.08,
    'theta': 0.3,
    'beta': 5.0,
    'eta0': 0.0,
    'min_inter_event_s': 0.0,
    'max_silence_s': 0.3,
}
# Paper 001's H-infinity cascade at 1 kHz: what ./quad tune-trigger chose over 100 Monte Carlo
# draws with 99 % of the runs kept within 5 cm / 2 deg (docs/results.md, "The trade-off"):
# Girard's dynamic rule on a 0.15 N / 0.3 N m band, wider than the torque noise (sample-to-sample
# std about 0.02 N m, as large as the torque the loop needs), at most one send per 4 ms.
_TRIGGER_001 = {
    'delta': 0.0,
    'margin_thrust': 0.15,
    'margin_torque': 0.3,
    'theta': 0.3,
    'beta': 2.0,
    'eta0': 0.0,
    'min_inter_event_s': 0.004,
    'max_silence_s': 0.05,
}

_add(
    Scenario(
        name='demo',
        description='PD cascade on a 1 m circle of 20 s at 1 m height (paper-002 vehicle), light noise and wind',
        vehicle='paper002',
        reference='helix',
        outer='pd',
        inner='pd',
        trigger='lowpass',
        duration_s=20.0,
        transient_s=5.0,
        outer_rate_hz=50.0,
        inner_rate_hz=100.0,
        initial_position=(0.0, 0.0, 1.0),
        noise=_LIGHT_NOISE,
        disturbance={'force_std': 0.05, 'hold_s': 0.05},
        reference_params=_CIRCLE,
        inner_params=_DEMO_PD,
        trigger_params=_DEMO_TRIGGER,
    )
)

_add(
    SCENARIOS['demo'].with_changes(
        name='rct002_circle',
        outer='rct002',
        inner='rct002',
        inner_params={},
        description='paper-002 RCT cascade (both loops) on the demo circle, same noise and wind',
        # The demo's former hand-set threshold on the command (0.25 N, 1.6 % of hover; 0.02 N m
        # per torque, at most one send per 0.02 s), kept for the comparison of docs/results.md.
        trigger='relative',
        trigger_params={
            'delta': 0.0,
            'margin_thrust': 0.25,
            'margin_torque': 0.02,
            'min_inter_event_s': 0.02,
            'max_silence_s': 0.3,
        },
    )
)

_add(
    Scenario(
        name='hover',
        description='paper-002 vehicle holding (0, 0, 1) with the PD cascade, no noise',
        vehicle='paper002',
        reference='hover',
        outer='pd',
        inner='pd',
        trigger='relative',
        duration_s=10.0,
        transient_s=2.0,
        initial_position=(0.0, 0.0, 1.0),
        reference_params={'position': (0.0, 0.0, 1.0)},
    )
)

# docs/papers.md §3.5-3.7: 33 Hz position / 100 Hz attitude, 200 s, amplitudes 2/2/0.5 m, start in
# hover at (0, 0, 0.5); actuator gain errors within +-30 % (fixed draw here, so the scenario is
# one deterministic case), a 0.5 N step force in x and y at 60 s, and the sensor noise listed.
_add(
    Scenario(
        name='paper002',
        description=(
            'paper 002 experiment substitute: 200 s of the 2/2/0.5 m reference, 33/100 Hz loops, '
            'gain errors, 0.5 N steps at 60 s, sensor noise (docs/papers.md §3.5-3.7)'
        ),
        vehicle='paper002',
        reference='paper002',
        outer='rct002',
        inner='rct002',
        trigger='lowpass',
        duration_s=200.0,
        transient_s=50.0,
        outer_rate_hz=100.0 / 3.0,
        inner_rate_hz=100.0,
        initial_position=(0.0, 0.0, 0.5),
        uncertainty={'thrust_gain': 0.8, 'torque_gain': 1.25, 'mass': 1.1, 'inertia': 0.9},
        disturbance={'step_force': (0.5, 0.5, 0.0), 'step_force_time': 60.0},
        noise={
            'position_std': (0.02, 0.02, 0.01),
            'velocity_std': 0.02,
            'angle_std': 0.0034906585,
            'rate_std': 0.0087266463,
        },
        trigger_params=_TRIGGER_002,
    )
)


# docs/papers.md §2.2 and 2.6: Raffo's vehicle, Table 1 weights, inner loop 1 kHz (its -111 rad/s pole),
# outer 100 Hz; random forces/moments held at 100 Hz, one fixed draw of the step disturbances
# (the Monte Carlo draws them per run), the listed sensor noise, nominal parameters.
_add(
    Scenario(
        name='paper001',
        description=(
            'paper 001 mission substitute: curved climb, semi-rectangle, descent (65 s), cascade '
            'NL H-infinity at 100 Hz / 1 kHz, random and step disturbances, sensor noise (docs/papers.md §2.6)'
        ),
        vehicle='paper001',
        reference='paper001',
        outer='hinf001',
        inner='hinf001',
        trigger='dynamic',
        trigger_params=_TRIGGER_001,
        duration_s=65.0,
        transient_s=60.0,
        outer_rate_hz=100.0,
        inner_rate_hz=1000.0,
        odom_rate_hz=1000.0,
        initial_position=(0.0, 0.0, 0.5),
        graph_rtf=0.25,
        disturbance={
            'force_std': 0.1,
            'torque_std': 0.005,
            'hold_s': 0.01,
            'step_force': (0.3, -0.2, 0.4),
            'step_force_time': 12.0,
            'step_torque': (0.01, -0.01, 0.005),
            'step_torque_time': 30.0,
        },
        noise={'position_std': (0.01, 0.01, 0.01), 'velocity_std': 0.02, 'angle_std': 0.0034906585, 'rate_std': 0.01},
    )
)


# docs/papers.md §1.1 and 1.4: Qball-X4, ground start, eq. 16 references, both RISE loops at 1 kHz
# (a continuous-time law), d(t) = N(0, 1) on z'' and N(0, 0.5) on the angular accelerations,
# resampled every 1 ms; paper000_dg adds the input uncertainty Delta g = diag(0.8, 0.5, 0.7, 0.6).
_PAPER000 = {
    'vehicle': 'paper000',
    'reference': 'paper000',
    'outer': 'rise000',
    'inner': 'rise000',
    'trigger': 'relative',
    'duration_s': 60.0,
    'transient_s': 10.0,
    'outer_rate_hz': 1000.0,
    'inner_rate_hz': 1000.0,
    'odom_rate_hz': 1000.0,
    'initial_position': (0.0, 0.0, 0.0),
    # The paper flies from the origin in free space (its z noise would press a ground).
    'ground': {'enabled': False},
    'graph_rtf': 0.25,
    'disturbance': {'accel_std': (0.0, 0.0, 1.0), 'angular_accel_std': (0.5**0.5,) * 3, 'hold_s': 0.001},
    'trigger_params': {
        'delta': 0.0,
        'margin_thrust': 0.5,
        'margin_torque': 0.01,
        'min_inter_event_s': 0.002,
        'max_silence_s': 0.1,
    },
}
_add(
    Scenario(
        name='paper000',
        description=(
            'paper 000: fuzzy-tuned RISE on z, roll, pitch, yaw (eq. 16 references from the ground), '
            '1 kHz, Gaussian d(t), no input uncertainty (docs/papers.md §1.4)'
        ),
        **_PAPER000,
    )
)
_add(
    Scenario(
        name='paper000_dg',
        description='paper 000 with the input uncertainty Delta g = diag(0.8, 0.5, 0.7, 0.6) (docs/papers.md §1.1)',
        uncertainty={'thrust_gain': 0.8, 'torque_gain': (0.5, 0.7, 0.6)},
        **_PAPER000,
    )
)


# docs/papers.md §4.1 and 4.5: the Zuo/Wang model family, from rest at the origin onto the climbing
# circle, T = 10 s at Ts = 1 ms (the paper's 10,000 time-triggered updates), both loops at Ts,
# the sinusoidal disturbances of docs/papers.md §4.1, no sensor noise (the paper states none).
# Trigger: docs/papers.md §4.4's sigma0 = 5e-5 (tuned there to ~750 events), heartbeat after 0.5 s.
_add(
    Scenario(
        name='paper003',
        description=(
            'paper 003: adaptive fuzzy DSC position loop, event-triggered adaptive fuzzy attitude loop '
            '(impulsive update), 10 s at 1 kHz, sinusoidal disturbances (docs/papers.md §4.5)'
        ),
        vehicle='paper003',
        reference='paper003',
        outer='afdsc003',
        inner='aetfc003',
        trigger='adaptive',
        duration_s=10.0,
        transient_s=3.0,
        outer_rate_hz=1000.0,
        inner_rate_hz=1000.0,
        odom_rate_hz=1000.0,
        initial_position=(0.0, 0.0, 0.0),
        ground={'enabled': False},  # the paper flies from the origin in free space
        graph_rtf=0.25,
        disturbance={'sine_accel': (0.2, 0.2, 0.2), 'sine_angular_accel': (0.05, 0.05, 0.05), 'sine_omega': 1.0},
        trigger_params={'sigma0': 5e-5, 'sigma1': 0.0, 'sigma2': 0.0, 'min_inter_event_s': 0.0, 'max_silence_s': 0.5},
    )
)


def get_scenario(name: str) -> Scenario:
    if name not in SCENARIOS:
        raise ParameterError(f'unknown scenario {name!r} (known: {", ".join(SCENARIOS)})')
    return SCENARIOS[name]
