"""Dynamic event trigger on the command, after Girard (IEEE TAC 60(7), 2015) (docs/triggers.md,
"dynamic"): the relative rule's margin feeds an internal variable eta that banks the time the
rule was quiet, and the loop sends only when eta can no longer pay for a violation.

    m_k     = 1 - max_i |u_i - u_held,i| / (delta |u_i| + m_i)     (>= 0: the static rule is quiet)
    send    when eta_k + theta m_k < 0
    eta_k+1 = max(0, eta_k + T (m_k - beta eta_k)),   eta_0 = eta0 (held until the first send)

Girard's eta stays >= 0 in continuous time; the max keeps the sampled one there too. With
beta = 1/T eta is emptied at every sample and the rule is the static one (relative).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param

from .base import TRIGGERS, Trigger, TriggerParams, command_band


@TRIGGERS.register
class DynamicThreshold(Trigger):
    name = 'dynamic'
    description = "Girard's dynamic rule on the relative margin: send when eta + theta m < 0"

    @dataclass
    class Params(TriggerParams):
        delta: float = param(0.0, 'relative threshold on each command component', 0.0, 10.0)
        margin_thrust: float = param(0.25, 'absolute threshold on thrust (N)', 1e-9, 1e4)
        margin_torque: float = param(0.02, 'absolute threshold on each torque (N m)', 1e-9, 1e4)
        theta: float = param(1.0, 'weight of the margin now against the banked eta (dimensionless)', 1e-6, 1e6)
        beta: float = param(5.0, 'decay rate of eta (1/s); large = forgets fast, the static rule', 0.0, 1e6)
        eta0: float = param(0.0, 'eta at the start (s)', 0.0, 1e6)
        min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
        max_silence_s: float = param(0.3, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def reset(self) -> None:
        super().reset()
        self.eta = np.full(self.batch, float(self.p.eta0))

    def margin(self, u: np.ndarray, held: np.ndarray) -> np.ndarray:
        """m per row: 1 minus the largest deviation as a share of its threshold."""
        p = self.p
        band = p.delta * np.abs(u) + command_band(p.margin_thrust, p.margin_torque)
        return 1.0 - np.max(np.abs(u - held) / band, axis=1)

    def fires(self, u: np.ndarray, held: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        m = self.margin(u, held)
        fire = self.eta + self.p.theta * m < 0.0
        # Before the first send nothing is held, and that gap is no violation to pay for.
        started = np.isfinite(self.last_send)
        updated = np.maximum(0.0, self.eta + self.period * (m - self.p.beta * self.eta))
        self.eta = np.where(started, updated, self.eta)
        return fire
