"""Time-triggered: every sample is sent."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import Measurement

from .base import EVENT, TRIGGERS, Trigger, TriggerParams


@TRIGGERS.register
class Periodic(Trigger):
    name = 'periodic'
    description = 'send at every sample (time-triggered)'

    @dataclass
    class Params(TriggerParams):
        min_inter_event_s: float = param(0.0, 'unused by periodic (every sample is sent)', 0.0, 0.0)
        max_silence_s: float = param(0.0, 'unused by periodic (every sample is sent)', 0.0, 0.0)

    def fires(self, u: np.ndarray, held: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        return np.ones(self.batch, bool)

    def decide(
        self,
        t: float,
        u: np.ndarray,
        held: np.ndarray,
        meas: Measurement,
        setpoint: np.ndarray,
        terms: dict[str, np.ndarray] | None = None,
    ) -> np.ndarray:
        """Every sample is sent, without evaluating a rule or keeping the base's bookkeeping,
        which only timing bounds read (a 1000-run Monte Carlo calls this 65,000 times)."""
        return np.full(self.batch, EVENT)
