"""Paper 003 attitude loop: event-triggered adaptive fuzzy backstepping with a zero-order hold
(docs/papers.md §4.4, paper section 4, eq. 24-40). Per angle i, evaluated from the sample x(t_k):

    z3 = eta - eta_d                                   (30)
    alpha3 = -K3 z3 + eta_d'                           (32)
    alpha3' = -K3 (eta' - eta_d') + eta_d''            (33)
    z4 = eta' - alpha3                                 (35)
    tau_i = (J_i / L_i)(-K4 z4 - z3 - Theta_i^T S(Z_i) + alpha3'),  L = (l, l, 1)   (37)
    Z_i = [eta_i, eta_i']

The body torque the plant takes is L_i tau_i. Between events the command and the fuzzy weights
are both held (eq. 50: the controller "remains unchanged"). The weights jump only at an event,
by the Euler step of the adaptive law over the elapsed inter-event time (docs/papers.md §4.4's
substitute for the lost eq. 40; causal):

    Theta(t_k) = Theta(t_{k-1}) + (t_k - t_{k-1}) Gamma (S(Z(t_k)) z4(t_k) - sigma Theta(t_{k-1}))

so ``update`` computes the candidate jump, and ``applied`` keeps it only on rows that sent. In
periodic mode every sample is an event and this is the ordinary time-triggered adaptive law.
eta_d' and eta_d'' are filtered finite differences of the setpoint (docs/papers.md §4.4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.filters import SetpointDerivatives, YawUnwrapper
from quad_core.fuzzy import fuzzy_basis
from quad_core.params import param
from quad_core.state import Measurement

from ..base import INNER_CONTROLLERS, InnerController


@INNER_CONTROLLERS.register
class EventTriggeredAdaptiveFuzzyAttitude(InnerController):
    name = 'aetfc003'
    description = 'paper 003 event-triggered adaptive fuzzy attitude loop (impulsive weight update, ZOH)'

    @dataclass
    class Params:
        k3: float = param(8.0, 'angle error gain K3 (1/s)', 1e-3, 1e4)
        k4: float = param(12.0, 'rate error gain K4 (1/s)', 1e-3, 1e4)
        gamma: float = param(2.0, 'adaptation gain Gamma_eta', 0.0, 1e4)
        sigma: float = param(0.1, 'sigma-modification of the adaptive law', 0.0, 1e3)
        rate_filter_s: float = param(0.02, 'time constant of the setpoint-derivative filters (s)', 1e-4, 10.0)

    def reset(self, meas: Measurement, setpoint: np.ndarray) -> None:
        b = self.batch
        self.weights = np.zeros((b, 3, 5))
        self.candidate = self.weights
        self.unwrap = YawUnwrapper(meas.euler[:, 2])
        self.derivatives = SetpointDerivatives(self.unwrap.setpoint(setpoint), self.period, self.p.rate_filter_s)
        self.since_event = np.zeros(b)
        self.error_sq = np.zeros(b)

    def retuned(self) -> None:
        if hasattr(self, 'derivatives'):
            self.derivatives.set_tau(self.p.rate_filter_s)

    def update(self, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        p, dt = self.p, self.period
        sp = self.unwrap.setpoint(setpoint)
        d = self.derivatives
        d.update(sp)
        eta = self.unwrap.angles(meas.euler)
        eta_dot = meas.euler_rates
        z3 = eta - sp
        alpha3 = -p.k3 * z3 + d.rate
        alpha3_dot = -p.k3 * (eta_dot - d.rate) + d.accel
        z4 = eta_dot - alpha3
        basis = fuzzy_basis(np.stack([eta, eta_dot], axis=-1))  # (B, 3 angles, 5 rules)
        self.since_event = self.since_event + dt
        elapsed = self.since_event[:, None, None]
        self.candidate = self.weights + elapsed * p.gamma * (basis * z4[:, :, None] - p.sigma * self.weights)
        estimate = np.sum(self.candidate * basis, axis=-1)
        torque = self.inertia_diag * (-p.k4 * z4 - z3 - estimate + alpha3_dot)
        self.error_sq = np.sum(z3 * z3 + z4 * z4, axis=1)
        return np.concatenate([setpoint[:, 3:4], torque], axis=1)

    def trigger_terms(self) -> dict[str, np.ndarray]:
        return {'error_sq': self.error_sq, 'weights_sq': np.sum(self.candidate**2, axis=(1, 2))}

    def applied(self, command: np.ndarray, sent: np.ndarray) -> None:
        self.weights = np.where(sent[:, None, None], self.candidate, self.weights)
        self.since_event = np.where(sent, 0.0, self.since_event)
