"""Noise-aware dead band on the command (docs/triggers.md, "noise_aware"): the relative rule with
a dead band that the loop measures itself, so a command that moves only by sensor noise is not
sent.

    s_i^2   <- s_i^2 + (T / tau_noise) ((u_i,k - u_i,k-1)^2 / 2 - s_i^2)   noise variance per component
    send    when |u_i - u_held,i| >= m_i + k_sigma sqrt(2) s_i  for any component

The difference of two samples of white noise of std s has std sqrt(2) s, so a command that
only carries noise crosses the band with the normal tail beyond k_sigma (0.27 % per component
at 3); slow changes of the command hardly enter the sample-to-sample variance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param

from .base import TRIGGERS, Trigger, TriggerParams, command_band


@TRIGGERS.register
class NoiseAwareDeadBand(Trigger):
    name = 'noise_aware'
    description = 'send when |u - u_held| >= margin + k_sigma sqrt(2) s, s the measured command noise'

    @dataclass
    class Params(TriggerParams):
        margin_thrust: float = param(0.1, 'absolute threshold on thrust above the noise band (N)', 0.0, 1e4)
        margin_torque: float = param(0.005, 'absolute threshold on each torque above the noise band (N m)', 0.0, 1e4)
        k_sigma: float = param(3.0, 'width of the noise band in standard deviations', 0.0, 100.0)
        tau_noise_s: float = param(1.0, 'time constant of the noise estimate (s)', 1e-3, 1e4)
        min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
        max_silence_s: float = param(0.3, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def reset(self) -> None:
        super().reset()
        self.noise_var = np.zeros((self.batch, 4))
        self.last_u: np.ndarray | None = None

    def band(self) -> np.ndarray:
        """The threshold per row and component: margin plus the noise band."""
        p = self.p
        return command_band(p.margin_thrust, p.margin_torque) + p.k_sigma * np.sqrt(2.0 * self.noise_var)

    def fires(self, u: np.ndarray, held: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        if self.last_u is not None:
            gain = min(1.0, self.period / self.p.tau_noise_s)
            self.noise_var += gain * (0.5 * (u - self.last_u) ** 2 - self.noise_var)
        self.last_u = u.copy()
        return np.any(np.abs(u - held) >= self.band(), axis=1)
