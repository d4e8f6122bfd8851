"""Mixed relative/absolute threshold on the command (docs/triggers.md):
send when |u_i - u_held,i| >= delta |u_i| + m_i for any of thrust and the three torques."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param

from .base import TRIGGERS, Trigger, TriggerParams, command_band


@TRIGGERS.register
class RelativeThreshold(Trigger):
    name = 'relative'
    description = 'send when |u - u_held| >= delta |u| + margin in any component'

    @dataclass
    class Params(TriggerParams):
        delta: float = param(0.05, 'relative threshold on each command component', 0.0, 10.0)
        margin_thrust: float = param(0.1, 'absolute threshold on thrust (N)', 0.0, 1e4)
        margin_torque: float = param(0.005, 'absolute threshold on each torque (N m)', 0.0, 1e4)
        min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
        max_silence_s: float = param(0.3, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def fires(self, u: np.ndarray, held: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        p = self.p
        margin = command_band(p.margin_thrust, p.margin_torque)
        return np.any(np.abs(u - held) >= p.delta * np.abs(u) + margin, axis=1)
