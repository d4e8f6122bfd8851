"""State-dependent threshold (docs/triggers.md): send when
||x - x_held||^2 >= sigma0 + sigma1 ||e||^2, x = [eta, omega], e the attitude error now."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param

from .base import TRIGGERS, Trigger, TriggerParams


@TRIGGERS.register
class StateErrorThreshold(Trigger):
    name = 'state_error'
    description = 'send when ||x - x_held||^2 >= sigma0 + sigma1 ||e||^2 (x = attitude and rates)'

    @dataclass
    class Params(TriggerParams):
        sigma0: float = param(5e-5, 'absolute threshold (rad^2, (rad/s)^2)', 0.0, 1e4)
        sigma1: float = param(0.0, 'relative threshold on the squared tracking error', 0.0, 1e4)
        min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
        max_silence_s: float = param(0.3, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def fires(self, u: np.ndarray, held: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        gap = np.sum((x - self.held_x) ** 2, axis=1)
        return gap >= self.p.sigma0 + self.p.sigma1 * np.sum(error**2, axis=1)
