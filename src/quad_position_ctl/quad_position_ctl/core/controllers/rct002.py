"""Paper 002 (Liu, Xi, Zhong 2014) position loop: nominal PD + robust filter compensator (RCT).

Per channel (docs/papers.md §3.2, eq.4-6), with x and y written as world-frame tilts u (a = b u):
    u^N   = -[k1 (xi - r) + k2 (xi_dot - r_dot) - r_ddot (- g for z)] / b^N
    u^RC  = -F(s) q,   F(s) = f g / ((s + f)(s + g)),  q = xi_ddot / b^N - u
realised without accelerations by quad_core.robust_filter (docs/papers.md §3.3; for z,
b^N u is replaced by b_z^N u_z - g). The tilts become roll/pitch through the yaw,
which for yaw = 0 is the paper's theta_hat = u_x, phi_hat = -u_y (its lateral sign, docs/papers.md §3.1).
Thrust = m^N u_z (b_z^N = 1: u_z is specific thrust). Table 1 gains are the defaults.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.robust_filter import RobustFilter
from quad_core.state import Measurement, RefSample

from ..base import MIN_THRUST_RATIO, OUTER_CONTROLLERS, OuterController


@OUTER_CONTROLLERS.register
class RobustCompensationPosition(OuterController):
    name = 'rct002'
    description = 'paper 002 robust compensation: nominal PD + robust filter (Table 1 gains)'

    @dataclass
    class Params:
        k1: tuple = param((0.05, 0.05, 2.5), 'k_x1, k_y1, k_z1: position-error gains (1/s^2)', 0.0, 1e4)
        k2: tuple = param((0.5, 0.5, 45.0), 'k_x2, k_y2, k_z2: velocity-error gains (1/s)', 0.0, 1e4)
        f: tuple = param((2.0, 2.0, 3.0), 'f_x, f_y, f_z: robust filter corner 1 (rad/s)', 1e-3, 1e4)
        g: tuple = param((0.4, 0.4, 0.6), 'g_x, g_y, g_z: robust filter corner 2 (rad/s)', 1e-3, 1e4)
        b: tuple = param((9.81, 9.81, 1.0), 'b_x^N, b_y^N, b_z^N: nominal input gains', 1e-6, 1e4)
        robust: bool = param(True, 'add the robust compensator (false: nominal PD only, the paper comparison)')
        velocity_lpf_hz: float = param(12.0, 'low-pass corner on measured velocity for the PD (Hz); 0 = off', 0.0, 1e4)
        max_tilt: float = param(0.6, 'largest roll/pitch setpoint (rad)', 0.01, 1.5)
        min_thrust_ratio: float = MIN_THRUST_RATIO

    def _arrays(self) -> tuple[np.ndarray, ...]:
        p = self.p
        return tuple(np.array(v, float) for v in (p.k1, p.k2, p.f, p.g, p.b))

    def reset(self, meas: Measurement, ref: RefSample) -> None:
        _k1, _k2, f, g, b = self._arrays()
        self.filter = RobustFilter(f, g, b, self.period)
        # Hover: no tilt, and b_z u_z - g = 0.
        self.filter.reset(meas.position.copy(), np.zeros_like(meas.position))
        self.velocity = meas.velocity.copy()

    def retuned(self) -> None:
        if hasattr(self, 'filter'):
            _k1, _k2, self.filter.f, self.filter.g, self.filter.b = self._arrays()

    def update(self, meas: Measurement, ref: RefSample) -> np.ndarray:
        k1, k2, _f, _g, b = self._arrays()
        p, veh = self.p, self.vehicle
        if p.velocity_lpf_hz > 0:
            a = self.period / (self.period + 1.0 / (2 * np.pi * p.velocity_lpf_hz))
            self.velocity += a * (meas.velocity - self.velocity)
        else:
            self.velocity = meas.velocity.copy()
        y = meas.position
        drive = ref.acceleration.copy()
        drive[2] += veh.gravity
        u = (drive - k1 * (y - ref.position) - k2 * (self.velocity - ref.velocity)) / b
        if p.robust:
            u = u + self.filter.output(y)
        # The tilt limit is part of the plant input: the filter sees the limited command. u_x and
        # u_y become pitch and roll as they are (paper 002's small-angle theta = u_x), so the
        # limit on them is max_tilt itself.
        u[:, :2] = np.clip(u[:, :2], -p.max_tilt, p.max_tilt)
        u[:, 2] = np.maximum(u[:, 2], p.min_thrust_ratio * veh.gravity / b[2])
        bu = b * u
        bu[:, 2] -= veh.gravity
        self.filter.step(y, bu)
        psi = meas.euler[:, 2]
        cy, sy = np.cos(psi), np.sin(psi)
        pitch = u[:, 0] * cy + u[:, 1] * sy
        roll = u[:, 0] * sy - u[:, 1] * cy
        yaw = np.full(self.batch, ref.yaw)
        return np.stack([roll, pitch, yaw, veh.mass * u[:, 2]], axis=1)


@OUTER_CONTROLLERS.register
class NominalPosition002(RobustCompensationPosition):
    name = 'rct002_nominal'
    description = 'paper 002 nominal PD only (its comparison case: the RCT without the robust filter)'

    @dataclass
    class Params(RobustCompensationPosition.Params):
        robust: bool = param(False, 'add the robust compensator (false: nominal PD only)')
