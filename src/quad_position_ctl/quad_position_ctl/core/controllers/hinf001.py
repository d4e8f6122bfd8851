"""Paper 001 (Rekabi, Shirazi, Sadigh 2020) outer loop: nonlinear H-infinity with integral action.

f_c = m xi_ddot_d + K_xi xi_dot + m G - m (K_D e_dot + K_P e + K_I int e),  e = xi - xi_d
(docs/papers.md §2.3, eq. 34 and 36), with the gains computed from the weights of Table 1, never typed:
    K_D = sqrt(w2^2 + 2 w1 w3)/w1 + (K_xi + 1/r^2)/m
    K_P = w3/w1 + sqrt(w2^2 + 2 w1 w3)/w1 (K_xi + 1/r^2)/m
    K_I = w3/w1 (K_xi + 1/r^2)/m
(independent of gamma, as the paper states). The force becomes roll, pitch and thrust by eq. 6.
m and K_xi are the nominal vehicle's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import Measurement, RefSample

from ..base import MIN_THRUST_RATIO, OUTER_CONTROLLERS, OuterController, attitude_from_force


def hinf_gains(
    w1: float, w2: float, w3: float, r: float, mass: float, drag: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K_D, K_P, K_I) per axis of docs/papers.md §2.3 from the H-infinity weights."""
    c = (np.asarray(drag, float) + 1.0 / r**2) / mass
    a = np.sqrt(w2**2 + 2 * w1 * w3) / w1
    return a + c, w3 / w1 + a * c, w3 / w1 * c


@OUTER_CONTROLLERS.register
class HInfinityPosition(OuterController):
    name = 'hinf001'
    description = 'paper 001 nonlinear H-infinity position loop with integral action (Table 1 weights)'

    @dataclass
    class Params:
        r: float = param(1.0, 'control weight r', 1e-6, 1e6)
        w1: float = param(1.2, 'weight omega_1 on the velocity error', 1e-6, 1e6)
        w2: float = param(5.0, 'weight omega_2 on the position error', 0.0, 1e6)
        w3: float = param(2.0, 'weight omega_3 on the integral error', 0.0, 1e6)
        max_tilt: float = param(0.6, 'largest roll/pitch setpoint (rad)', 0.01, 1.5)
        min_thrust_ratio: float = MIN_THRUST_RATIO

    def reset(self, meas: Measurement, ref: RefSample) -> None:
        self.retuned()
        self.integral = np.zeros((self.batch, 3))

    def retuned(self) -> None:
        p, v = self.p, self.vehicle
        self.drag = np.array(v.drag_linear, float)
        self.kd, self.kp, self.ki = hinf_gains(p.w1, p.w2, p.w3, p.r, v.mass, self.drag)

    def update(self, meas: Measurement, ref: RefSample) -> np.ndarray:
        v = self.vehicle
        e = meas.position - ref.position
        e_dot = meas.velocity - ref.velocity
        self.integral += e * self.period
        force = (
            v.mass * (ref.acceleration - (self.kd * e_dot + self.kp * e + self.ki * self.integral))
            + self.drag * meas.velocity
        )
        force[:, 2] += v.mass * v.gravity
        floor = self.p.min_thrust_ratio * v.hover_thrust
        # Conditional integration: at the thrust floor the height integral would only wind up.
        self.integral[:, 2] -= np.where(force[:, 2] < floor, e[:, 2] * self.period, 0.0)
        return attitude_from_force(force, ref.yaw, self.p.max_tilt, floor)
