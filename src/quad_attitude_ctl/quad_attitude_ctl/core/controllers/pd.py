"""Baseline PD attitude loop: tau = I (Kp wrap(eta_d - eta) - Kd eta_dot) + omega x I omega.

With a lookahead h > 0 the law is evaluated at the state predicted h ahead under the torque it
commands (docs/triggers.md, "A PD law that knows its torque is held"), which gives the same law
with gains Kp / D and (Kd + Kp h) / D, D = 1 + Kd h + Kp h^2 / 2. The thrust of the setpoint
passes through unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.compiled import kernel
from quad_core.params import param
from quad_core.rotations import wrapped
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
        lookahead_s: float = param(
            0.0, 'evaluate the law this far ahead under the torque it commands (s), 0 = plain PD', 0.0, 1.0
        )

    def update(self, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        p = self.p
        gains = np.array([*held_gains(p.kp_rp, p.kd_rp, p.lookahead_s), *held_gains(p.kp_yaw, p.kd_yaw, p.lookahead_s)])
        out = np.empty((len(setpoint), 4))
        pd_attitude_rows(setpoint, meas.euler, meas.euler_rates, meas.omega, self.inertia_diag, gains, out)
        return out


def held_gains(kp: float, kd: float, lookahead_s: float) -> tuple[float, float]:
    """(Kp, Kd) of the PD law evaluated lookahead_s ahead under its own constant torque: solving
    a = Kp (e - w h - a h^2 / 2) - Kd (w + a h) for the angular acceleration a (module docstring)."""
    h = lookahead_s
    d = 1.0 + kd * h + 0.5 * kp * h * h
    return kp / d, (kd + kp * h) / d


@kernel(signature='void(f8[:, :], f8[:, :], f8[:, :], f8[:, :], f8[:], f8[:], f8[:, :])')
def pd_attitude_rows(
    setpoint: np.ndarray,
    euler: np.ndarray,
    euler_rates: np.ndarray,
    omega: np.ndarray,
    inertia: np.ndarray,
    gains: np.ndarray,
    out: np.ndarray,
) -> None:
    """[thrust, tau] of the module docstring for every row (B, 4) into out; gains = (kp_rp, kd_rp,
    kp_yaw, kd_yaw), inertia the principal moments (3,)."""
    ix, iy, iz = inertia[0], inertia[1], inertia[2]
    for i in range(setpoint.shape[0]):
        wx, wy, wz = omega[i, 0], omega[i, 1], omega[i, 2]
        ex = wrapped(setpoint[i, 0] - euler[i, 0])
        ey = wrapped(setpoint[i, 1] - euler[i, 1])
        ez = wrapped(setpoint[i, 2] - euler[i, 2])
        out[i, 0] = setpoint[i, 3]
        # omega x (I omega), the gyroscopic term.
        out[i, 1] = ix * (gains[0] * ex - gains[1] * euler_rates[i, 0]) + (wy * iz * wz - wz * iy * wy)
        out[i, 2] = iy * (gains[0] * ey - gains[1] * euler_rates[i, 1]) + (wz * ix * wx - wx * iz * wz)
        out[i, 3] = iz * (gains[2] * ez - gains[3] * euler_rates[i, 2]) + (wx * iy * wy - wy * ix * wx)
