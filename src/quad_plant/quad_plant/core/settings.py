"""The plant node's own settings (docs/parameters.md, `plant`): one schema, declared field by
field in this order; the model-uncertainty scales and the disturbance, noise, ground and
fallback schemas follow under their prefixes. Pure, no ROS."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import ParameterError, param
from quad_core.vehicles import VEHICLES
from quad_core.watchdog import COMMAND_TIMEOUT_S

RELIABLE, BEST_EFFORT = 'reliable', 'best_effort'


@dataclass(frozen=True)
class PlantSettings:
    vehicle: str = param('paper002', 'vehicle parameter set', choices=tuple(sorted(VEHICLES)))
    physics_dt: float = param(0.001, 'fixed RK4 step (s)', 1e-5, 0.1)
    odom_rate_hz: float = param(100.0, 'odometry publish rate (Hz)', 0.1, 10000.0)
    real_time_factor: float = param(1.0, 'simulated seconds per wall second, with use_sim_time only', 0.001, 100.0)
    tick_rate_hz: float = param(250.0, 'how often physics catches up with the clock (Hz)', 1.0, 10000.0)
    initial_position: tuple[float, float, float] = param((0.0, 0.0, 1.0), 'start position (m, world ENU)')
    initial_yaw: float = param(0.0, 'start yaw (rad)', -np.pi, np.pi)
    seed: int = param(1, 'seed of the disturbance and noise generators', 0, 2**31 - 1)
    command_timeout_s: float = param(
        COMMAND_TIMEOUT_S,
        'motors off when no control came for this long (s of the node clock; 0: never); '
        "longer than the attitude loop's heartbeat",
        0.0,
        3600.0,
    )
    stats_path: str = param('', 'write counters and latencies as JSON here on exit')
    control_reliability: str = param(
        RELIABLE,
        'QoS of the control subscription; best_effort: a command lost on the network is not resent',
        choices=(RELIABLE, BEST_EFFORT),
    )
    sync: bool = param(False, 'synchronous simulated time: advance when every due loop is done')
    sync_loops: tuple[str, ...] = param(
        ('position_controller', 'attitude_controller'),
        'with sync: the loops, outermost first; the last one sends the commands the plant integrates',
        any_length=True,
    )
    sync_rates_hz: tuple[float, ...] = param(
        (50.0, 100.0), 'with sync: their rates (Hz)', 0.1, 10000.0, any_length=True
    )
    sync_subscribers: int = param(2, 'with sync: odometry subscribers to wait for before t = 0', 0, 1000)
    sync_stop_s: float = param(0.0, 'with sync: hold the clock at this time (s; 0: run until stopped)', 0.0, 1e6)

    def check(self, prefix: str = '') -> None:
        """The rules between settings (quad_core.params.validate calls this)."""
        if self.sync and len(self.sync_loops) != len(self.sync_rates_hz):
            raise ParameterError(
                f'{prefix}sync_loops has {len(self.sync_loops)} names but sync_rates_hz {len(self.sync_rates_hz)} rates'
            )
        if self.sync and self.control_reliability == BEST_EFFORT:
            raise ParameterError(
                'control_reliability:=best_effort cannot fly on sync (every instant waits for its command)'
            )
