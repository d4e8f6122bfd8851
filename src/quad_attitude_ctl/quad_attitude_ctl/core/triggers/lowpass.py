"""Dynamic rule on a low-passed command (docs/triggers.md, "lowpass"): the loop judges and
transmits a first-order low-pass of the controller's command instead of the raw sample, so the
sensor noise that the controller passes through neither crosses the band nor is what the
actuator holds; Girard's dynamic rule (dynamic.py) decides on the filtered command.

    a       = 1 - exp(-T / tau)                                        exact for a held input
    v_k     = v_k-1 + a (u_k - v_k-1),   v_0 = u_0                     the transmitted command
    v_k     = u_k  where |u_k - v_k| <= 1e-9                           reaches a steady command
    m_k     = 1 - max_i |v_i - u_held,i| / (delta |v_i| + m_i)
    send v  when eta_k + theta m_k < 0;  eta as in dynamic.py

tau adds about tau of lag to the command. tau = 0 is the dynamic rule; with beta = 1/T as well,
the relative rule. The snap makes a constant command (zero thrust on the ground) arrive exactly,
not as an exponential tail that never ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quad_core.params import param

from .base import TRIGGERS
from .dynamic import DynamicThreshold

SNAP = 1e-9  # N or N m: far below any band, far above rounding


@TRIGGERS.register
class LowPassDynamic(DynamicThreshold):
    """The dynamic rule (its fires()) on the low-passed command."""

    name = 'lowpass'
    description = 'dynamic rule on the low-passed command v, which is what it sends'

    @dataclass
    class Params(DynamicThreshold.Params):
        """The dynamic rule's parameters, its band measured on the low-passed command, and tau."""

        margin_thrust: float = param(0.5, 'absolute threshold on thrust (N)', 1e-9, 1e4)
        tau_s: float = param(0.03, 'time constant of the low-pass on the command (s); 0 = none', 0.0, 10.0)

    def reset(self) -> None:
        super().reset()
        self.filtered: np.ndarray | None = None

    def smoothing(self) -> float:
        """a of the module docstring for the current tau (1: the raw command)."""
        tau = self.p.tau_s
        return 1.0 if tau <= 0 else -math.expm1(-self.period / tau)

    def transmitted(self, u: np.ndarray) -> np.ndarray:
        if self.filtered is None:
            self.filtered = np.array(u, float)
        else:
            v = self.filtered + self.smoothing() * (u - self.filtered)
            self.filtered = np.where(np.abs(u - v) <= SNAP, u, v)
        return self.filtered
