"""Paper 003 position loop: adaptive fuzzy backstepping with a first-order filter (dynamic
surface control), docs/papers.md §4.3, paper steps 3.1-3.2, eq. 13-23 and 27-29. Per axis i:

    z1 = xi1 - xi_d                                   (13)
    alpha = -K1 z1 + xi_d'                            (15)
    eps alpha_bar' + alpha_bar = alpha,  alpha_bar(0) = alpha(0)      (16)
    z2 = xi2 - alpha_bar                              (20)
    U = -K2 z2 - z1 - W^T S(Z) + alpha_bar',  alpha_bar' = (alpha - alpha_bar) / eps   (22)
    W' = Gamma (S(Z) z2 - sigma W),  Z = [xi2_i]     (23)

The fuzzy term learns the unknown drag and disturbance. The virtual control becomes thrust and
desired roll and pitch by eq. 27-29: u1 = m |U + g e3|, which is attitude_from_force of
m (U + g e3) (paper 001's eq. 6, identical). The loop is time-triggered.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.fuzzy import fuzzy_basis
from quad_core.params import param
from quad_core.state import Measurement, RefSample

from ..base import MIN_THRUST_RATIO, OUTER_CONTROLLERS, OuterController, attitude_from_force


@OUTER_CONTROLLERS.register
class AdaptiveFuzzyPosition(OuterController):
    name = 'afdsc003'
    description = 'paper 003 adaptive fuzzy backstepping position loop with a first-order filter'

    @dataclass
    class Params:
        k1: float = param(2.0, 'position error gain K1 (1/s)', 1e-3, 1e3)
        k2: float = param(5.0, 'velocity error gain K2 (1/s)', 1e-3, 1e3)
        filter_s: float = param(0.05, 'time constant eps of the first-order filter (s)', 1e-4, 10.0)
        gamma: float = param(5.0, 'adaptation gain Gamma', 0.0, 1e4)
        sigma: float = param(0.1, 'sigma-modification of the adaptive law', 0.0, 1e3)
        max_tilt: float = param(0.6, 'largest roll/pitch setpoint (rad)', 0.01, 1.5)
        min_thrust_ratio: float = MIN_THRUST_RATIO

    def reset(self, meas: Measurement, ref: RefSample) -> None:
        self.weights = np.zeros((self.batch, 3, 5))
        self.alpha_bar = self._virtual(meas, ref)

    def _virtual(self, meas: Measurement, ref: RefSample) -> np.ndarray:
        return -self.p.k1 * (meas.position - ref.position) + ref.velocity

    def update(self, meas: Measurement, ref: RefSample) -> np.ndarray:
        p, v = self.p, self.vehicle
        z1 = meas.position - ref.position
        alpha = self._virtual(meas, ref)
        alpha_bar_rate = (alpha - self.alpha_bar) / p.filter_s
        z2 = meas.velocity - self.alpha_bar
        basis = fuzzy_basis(meas.velocity[:, :, None])  # (B, 3 axes, 5 rules)
        estimate = np.sum(self.weights * basis, axis=-1)
        u = -p.k2 * z2 - z1 - estimate + alpha_bar_rate
        self.weights += self.period * p.gamma * (basis * z2[:, :, None] - p.sigma * self.weights)
        self.alpha_bar = self.alpha_bar + self.period * alpha_bar_rate
        force = v.mass * u
        force[:, 2] += v.mass * v.gravity
        return attitude_from_force(force, ref.yaw, p.max_tilt, p.min_thrust_ratio * v.hover_thrust)
