"""Paper 003's adaptive trigger (docs/papers.md §4.4, eq. 62-63; docs/triggers.md): send when
||x - x_held||^2 >= sigma0 + sigma1 ||z(t_k)||^2 + sigma2 ||Theta(t_k)||^2, with the controller's
tracking errors z and adaptive weights Theta as they were at the last send t_k. Controllers
without weights give the setpoint error and 0."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.rotations import wrap_angle
from quad_core.state import Measurement

from .base import NONE, TRIGGERS, Trigger, TriggerParams


@TRIGGERS.register
class AdaptiveStateError(Trigger):
    name = 'adaptive'
    description = 'send when ||x - x_held||^2 >= sigma0 + sigma1 ||z_held||^2 + sigma2 ||Theta_held||^2 (paper 003)'

    @dataclass
    class Params(TriggerParams):
        sigma0: float = param(5e-5, 'absolute threshold (rad^2, (rad/s)^2)', 0.0, 1e4)
        sigma1: float = param(0.0, 'weight of the squared tracking errors at the last send', 0.0, 1e4)
        sigma2: float = param(0.0, 'weight of the squared adaptive weights at the last send', 0.0, 1e4)
        min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
        max_silence_s: float = param(0.5, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def reset(self) -> None:
        super().reset()
        self.held_terms = {'error_sq': np.zeros(self.batch), 'weights_sq': np.zeros(self.batch)}

    def decide(
        self,
        t: float,
        u: np.ndarray,
        held: np.ndarray,
        meas: Measurement,
        setpoint: np.ndarray,
        terms: dict[str, np.ndarray] | None = None,
    ) -> np.ndarray:
        """As every trigger; then, on the rows that sent, hold this sample's terms (the rule
        compares against the terms of the last send)."""
        if terms is None:
            error = wrap_angle(meas.euler - setpoint[:, 0:3])
            terms = {'error_sq': np.sum(error**2, axis=1), 'weights_sq': np.zeros(self.batch)}
        reason = super().decide(t, u, held, meas, setpoint, terms)
        sent = reason != NONE
        for key, held in self.held_terms.items():
            self.held_terms[key] = np.where(sent, terms[key], held)
        return reason

    def fires(self, u: np.ndarray, held: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        p, terms = self.p, self.held_terms
        gap = np.sum((x - self.held_x) ** 2, axis=1)
        return gap >= p.sigma0 + p.sigma1 * terms['error_sq'] + p.sigma2 * terms['weights_sq']
