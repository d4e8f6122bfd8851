"""Paper 000 attitude channels: fuzzy-tuned RISE on roll, pitch and yaw (docs/papers.md §1.2-1.3,
paper eq. 6-7, 14).

phi'' = f_phi + (l / J_x) u2 + d (likewise theta, psi with l / J_y, l / J_z as printed): each
mu_i = (l / J_i) u_i follows the RISE law of quad_core.rise with mu(0) = 0; the force
differences u_i = J_i mu_i / l are limited to +-max_force_difference with anti-windup, and the
body torque is l u_i. The setpoint rates come from a filtered finite difference of the setpoint
(time constant rate_filter_s; docs/papers.md §4.4 uses the same for 003). The thrust passes through.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.filters import SetpointDerivatives, YawUnwrapper
from quad_core.params import param
from quad_core.rise import RiseChannels, RiseParams
from quad_core.state import Measurement

from ..base import INNER_CONTROLLERS, InnerController


@INNER_CONTROLLERS.register
class RiseAttitude(InnerController):
    name = 'rise000'
    description = 'paper 000 fuzzy-tuned RISE on roll, pitch and yaw'

    @dataclass
    class Params(RiseParams):
        beta_levels: tuple = param((0.5, 1.0, 2.0), 'fuzzy singletons small/medium/big of beta (rad/s^3)', 0.0, 1e4)
        error_scale: float = param(0.35, 'angle error normalising the tuner input (rad)', 1e-6, 10.0)
        rate_scale: float = param(1.0, 'rate error normalising the tuner input (rad/s)', 1e-6, 1e3)
        max_force_difference: float = param(38.0, 'limit of each force difference u2, u3, u4 (N)', 1e-3, 1e5)
        rate_filter_s: float = param(0.02, 'time constant of the setpoint-rate filter (s)', 1e-4, 10.0)

    def reset(self, meas: Measurement, setpoint: np.ndarray) -> None:
        p = self.p
        self.rise = RiseChannels.from_params(p, 3, self.period)
        self.unwrap = YawUnwrapper(meas.euler[:, 2])
        sp = self.unwrap.setpoint(setpoint)
        self.derivatives = SetpointDerivatives(sp, self.period, p.rate_filter_s)
        self.rise.reset(*self._errors(meas, sp), np.zeros((self.batch, 3)))

    def retuned(self) -> None:
        if hasattr(self, 'rise'):
            self.rise.retune(self.p)
            self.derivatives.set_tau(self.p.rate_filter_s)

    def _errors(self, meas: Measurement, sp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.unwrap.angles(meas.euler) - sp, meas.euler_rates - self.derivatives.rate

    def update(self, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        p = self.p
        sp = self.unwrap.setpoint(setpoint)
        self.derivatives.update(sp)
        mu = self.rise.update(*self._errors(meas, sp))
        force_difference = self.inertia_diag * mu / self.vehicle.arm
        limit = p.max_force_difference
        self.rise.saturated(force_difference > limit, force_difference < -limit)
        torque = self.vehicle.arm * np.clip(force_difference, -limit, limit)
        return np.concatenate([setpoint[:, 3:4], torque], axis=1)
