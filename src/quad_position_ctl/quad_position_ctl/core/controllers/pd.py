"""Baseline PD (optionally PID) position cascade: every later controller is compared with it.

a_d = r_ddot - Kp (p - r) - Kd (v - r_dot) - Ki int(p - r);  f = m (a_d + g e3);
the force goes through paper 001's eq.6 to roll, pitch and thrust.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import Measurement, RefSample

from ..base import MIN_THRUST_RATIO, OUTER_CONTROLLERS, OuterController, attitude_from_force


@OUTER_CONTROLLERS.register
class PDPosition(OuterController):
    name = 'pd'
    description = 'PD position loop with acceleration feed-forward (baseline)'

    @dataclass
    class Params:
        kp_xy: float = param(2.0, 'horizontal position gain (1/s^2)', 0.0, 1e4)
        kd_xy: float = param(2.5, 'horizontal velocity gain (1/s)', 0.0, 1e4)
        kp_z: float = param(4.0, 'vertical position gain (1/s^2)', 0.0, 1e4)
        kd_z: float = param(4.0, 'vertical velocity gain (1/s)', 0.0, 1e4)
        ki: float = param(0.0, 'integral gain on the position error, every axis (1/s^3)', 0.0, 1e4)
        max_tilt: float = param(0.6, 'largest roll/pitch setpoint (rad)', 0.01, 1.5)
        min_thrust_ratio: float = MIN_THRUST_RATIO

    def reset(self, meas: Measurement, ref: RefSample) -> None:
        self.integral = np.zeros((self.batch, 3))

    def update(self, meas: Measurement, ref: RefSample) -> np.ndarray:
        p = self.p
        kp = np.array([p.kp_xy, p.kp_xy, p.kp_z])
        kd = np.array([p.kd_xy, p.kd_xy, p.kd_z])
        e = meas.position - ref.position
        self.integral += e * self.period
        acc = ref.acceleration - kp * e - kd * (meas.velocity - ref.velocity) - p.ki * self.integral
        acc[:, 2] += self.vehicle.gravity
        return attitude_from_force(
            self.vehicle.mass * acc, ref.yaw, p.max_tilt, p.min_thrust_ratio * self.vehicle.hover_thrust
        )
