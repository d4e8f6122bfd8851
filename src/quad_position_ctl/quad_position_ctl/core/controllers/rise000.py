"""Paper 000 height channel: fuzzy-tuned RISE on z (docs/papers.md §1.2-1.3, paper eq. 6-7, 14).

z'' = -g + (cos(theta) cos(phi) / m) u1 + d: mu_z = g0,1(x) u1 follows the RISE law of
quad_core.rise with mu_z(0) = g (hover feed-forward), and u1 = m mu_z / (c_phi c_theta)
with the measured angles and the nominal mass, limited to [0, max_thrust] with anti-windup.
Paper 000 does not control x and y: the attitude setpoint passes the reference's own roll,
pitch and yaw (eq. 16) to the attitude loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.rise import RiseChannels, RiseParams
from quad_core.state import Measurement, RefSample

from ..base import OUTER_CONTROLLERS, OuterController


@OUTER_CONTROLLERS.register
class RiseHeight(OuterController):
    name = 'rise000'
    description = 'paper 000 fuzzy-tuned RISE on height; roll, pitch, yaw from the reference'

    @dataclass
    class Params(RiseParams):
        beta_levels: tuple = param((0.5, 1.0, 2.0), 'fuzzy singletons small/medium/big of beta (m/s^3)', 0.0, 1e4)
        error_scale: float = param(1.0, 'error normalising the tuner input (m)', 1e-6, 1e3)
        rate_scale: float = param(1.0, 'error rate normalising the tuner input (m/s)', 1e-6, 1e3)
        max_thrust: float = param(125.0, 'collective thrust limit (N)', 1e-3, 1e5)

    def reset(self, meas: Measurement, ref: RefSample) -> None:
        self.rise = RiseChannels.from_params(self.p, 1, self.period)
        e1, e1_dot = self._errors(meas, ref)
        self.rise.reset(e1, e1_dot, np.full((self.batch, 1), self.vehicle.gravity))

    def retuned(self) -> None:
        if hasattr(self, 'rise'):
            self.rise.retune(self.p)

    @staticmethod
    def _errors(meas: Measurement, ref: RefSample) -> tuple[np.ndarray, np.ndarray]:
        return (meas.position[:, 2:3] - ref.position[2], meas.velocity[:, 2:3] - ref.velocity[2])

    def update(self, meas: Measurement, ref: RefSample) -> np.ndarray:
        mu = self.rise.update(*self._errors(meas, ref))
        tilt = np.cos(meas.euler[:, 0:1]) * np.cos(meas.euler[:, 1:2])
        thrust = self.vehicle.mass * mu / np.maximum(tilt, 0.1)
        high, low = thrust > self.p.max_thrust, thrust < 0.0
        self.rise.saturated(high, low)
        thrust = np.clip(thrust, 0.0, self.p.max_thrust)
        b = self.batch
        return np.concatenate(
            [np.full((b, 1), ref.roll), np.full((b, 1), ref.pitch), np.full((b, 1), ref.yaw), thrust], axis=1
        )
