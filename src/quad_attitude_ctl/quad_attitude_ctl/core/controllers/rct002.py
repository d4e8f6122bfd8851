"""Paper 002 (Liu, Xi, Zhong 2014) attitude loop: nominal PD + robust filter compensator (RCT).

Per angle i (docs/papers.md §3.3, eq.7-9; internal order roll, pitch, yaw, where the paper orders
pitch first):
    u_i^N  = -[k_i1 (i - r_i) + k_i2 (i_dot - r_i_dot) - r_i_ddot] / b_i^N
    u_i^RC = -F(s) q_i, realised by quad_core.robust_filter (docs/papers.md §3.3), driven by
the input the plant really holds (the last *sent* command in event mode).
The torque is tau_i = I_i b_i^N u_i (docs/papers.md §3.7: the normalised input scaled by the nominal
inertia). r_dot, r_ddot are "estimated by the change rates of r_i" [P]: filtered finite
differences of the setpoint (SetpointDerivatives, time constant ref_filter_s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.filters import SetpointDerivatives, YawUnwrapper
from quad_core.params import param
from quad_core.robust_filter import RobustFilter
from quad_core.state import Measurement

from ..base import INNER_CONTROLLERS, InnerController


@INNER_CONTROLLERS.register
class RobustCompensationAttitude(InnerController):
    name = 'rct002'
    description = 'paper 002 robust compensation: nominal PD + robust filter (Table 1 gains)'

    @dataclass
    class Params:
        k1: tuple = param((6.0, 6.0, 4.0), 'k_phi1, k_theta1, k_psi1: angle gains (1/s^2)', 0.0, 1e5)
        k2: tuple = param((2.0, 2.0, 2.0), 'k_phi2, k_theta2, k_psi2: rate gains (1/s)', 0.0, 1e4)
        f: tuple = param((20.0, 20.0, 30.0), 'f_phi, f_theta, f_psi: robust filter corner 1 (rad/s)', 1e-3, 1e4)
        g: tuple = param((4.0, 5.0, 8.0), 'g_phi, g_theta, g_psi: robust filter corner 2 (rad/s)', 1e-3, 1e4)
        b: tuple = param((9.2, 9.7, 15.99), 'b_phi^N, b_theta^N, b_psi^N: nominal input gains', 1e-6, 1e5)
        robust: bool = param(True, 'add the robust compensator (false: nominal PD only, the paper comparison)')
        ref_filter_s: float = param(0.05, 'time constant of the setpoint-derivative filters (s)', 0.0, 10.0)

    def _arrays(self) -> tuple[np.ndarray, ...]:
        p = self.p
        return tuple(np.array(v, float) for v in (p.k1, p.k2, p.f, p.g, p.b))

    def reset(self, meas: Measurement, setpoint: np.ndarray) -> None:
        _k1, _k2, f, g, b = self._arrays()
        self.unwrap = YawUnwrapper(meas.euler[:, 2])
        y = self.unwrap.angles(meas.euler)
        self.filter = RobustFilter(f, g, b, self.period)
        self.filter.reset(y, np.zeros_like(y))
        self.y = y
        self.derivatives = SetpointDerivatives(self.unwrap.setpoint(setpoint), self.period, self.p.ref_filter_s)

    def retuned(self) -> None:
        if hasattr(self, 'filter'):
            _k1, _k2, self.filter.f, self.filter.g, self.filter.b = self._arrays()
            self.derivatives.set_tau(self.p.ref_filter_s)

    def update(self, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        k1, k2, _f, _g, b = self._arrays()
        y = self.unwrap.angles(meas.euler)
        self.y = y
        sp = self.unwrap.setpoint(setpoint)
        d = self.derivatives
        d.update(sp)
        u = -(k1 * (y - sp) + k2 * (meas.euler_rates - d.rate) - d.accel) / b
        if self.p.robust:
            u = u + self.filter.output(y)
        tau = self.inertia_diag * b * u
        return np.concatenate([setpoint[:, 3:4], tau], axis=1)

    def applied(self, command: np.ndarray, sent: np.ndarray) -> None:
        # b^N u of the held command (tau = I b^N u).
        self.filter.step(self.y, command[:, 1:4] / self.inertia_diag)


@INNER_CONTROLLERS.register
class NominalAttitude002(RobustCompensationAttitude):
    name = 'rct002_nominal'
    description = 'paper 002 nominal PD only (its comparison case: the RCT without the robust filter)'

    @dataclass
    class Params(RobustCompensationAttitude.Params):
        robust: bool = param(False, 'add the robust compensator (false: nominal PD only)')
