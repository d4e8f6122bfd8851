"""Baseline PD attitude loop: tau = I (Kp wrap(eta_d - eta) - Kd eta_dot) + omega x I omega.

The thrust of the setpoint passes through unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.rotations import wrap_angle
from quad_core.state import Measurement

from ..base import INNER_CONTROLLERS, InnerController


@INNER_CONTROLLERS.register
class PDAttitude(InnerController):
    name = 'pd'
    description = 'PD attitude loop with gyroscopic compensation (baseline)'

    @dataclass
    class Params:
        kp_rp: float = param(60.0, 'roll/pitch angle gain (1/s^2)', 0.0, 1e5)
        kd_rp: float = param(12.0, 'roll/pitch rate gain (1/s)', 0.0, 1e4)
        kp_yaw: float = param(16.0, 'yaw angle gain (1/s^2)', 0.0, 1e5)
        kd_yaw: float = param(8.0, 'yaw rate gain (1/s)', 0.0, 1e4)

    def update(self, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        p = self.p
        kp = np.array([p.kp_rp, p.kp_rp, p.kp_yaw])
        kd = np.array([p.kd_rp, p.kd_rp, p.kd_yaw])
        err = wrap_angle(setpoint[:, 0:3] - meas.euler)
        w = meas.omega
        iw = self.inertia_diag * w
        tau = self.inertia_diag * (kp * err - kd * meas.euler_rates) + np.cross(w, iw)
        return np.concatenate([setpoint[:, 3:4], tau], axis=1)
