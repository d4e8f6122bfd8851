"""Paper 001 (Rekabi et al. 2020) inner loop: nonlinear H-infinity of the Raffo type with integral
action, in Euler coordinates (papers.md 2.1 and 2.4, eq. 37-53):

tau = J(eta) eta_ddot_d + C(eta, eta_dot) eta_dot - J(eta) (K_D e_dot + K_P e + K_I int e)
K_D = a I + J^-1 (C + I/r^2),  K_P = (w3/w1) I + a J^-1 (C + I/r^2),  K_I = (w3/w1) J^-1 (C + I/r^2)
a = sqrt(w2^2 + 2 w1 w3)/w1; e = eta - eta_d. J = W^T I W with W the ZYX rate matrix (the entries
of papers.md 2.1), C as Raffo's matrix. The Euler-coordinate torque goes to the body as
tau_B = W^-T tau. eta_dot_d and eta_ddot_d come from a second-order command filter on the
setpoint (omega_n = 50 rad/s, zeta = 1; papers.md 2.4). Gains come from Table 1's weights at
every sample (they depend on eta and eta_dot), never typed in. Needs a fast loop: the -111 rad/s
pole wants 500 Hz-1 kHz.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_msgs_util.core.params import param
from quad_msgs_util.core.rotations import wrap_angle
from quad_msgs_util.core.state import Measurement

from ..base import INNER_CONTROLLERS, InnerController, YawUnwrapper


def rate_matrix(eta: np.ndarray) -> np.ndarray:
    """W(eta) with omega = W eta_dot for ZYX angles (B, 3, 3)."""
    phi, theta = eta[:, 0], eta[:, 1]
    sp, cp, st, ct = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
    w = np.zeros((len(phi), 3, 3))
    w[:, 0, 0] = 1.0
    w[:, 0, 2] = -st
    w[:, 1, 1] = cp
    w[:, 1, 2] = sp * ct
    w[:, 2, 1] = -sp
    w[:, 2, 2] = cp * ct
    return w


def coriolis(eta: np.ndarray, eta_dot: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """Raffo's C(eta, eta_dot) (papers.md 2.1), (B, 3, 3)."""
    ixx, iyy, izz = inertia
    phi, theta = eta[:, 0], eta[:, 1]
    dphi, dth, dpsi = eta_dot[:, 0], eta_dot[:, 1], eta_dot[:, 2]
    sp, cp, st, ct = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
    c = np.zeros((len(phi), 3, 3))
    c[:, 0, 1] = (iyy - izz) * (dth * cp * sp + dpsi * sp ** 2 * ct) + (izz - iyy) * dpsi * cp ** 2 * ct \
        - ixx * dpsi * ct
    c[:, 0, 2] = (izz - iyy) * dpsi * cp * sp * ct ** 2
    c[:, 1, 0] = (izz - iyy) * (dth * cp * sp + dpsi * sp ** 2 * ct) + (iyy - izz) * dpsi * cp ** 2 * ct \
        + ixx * dpsi * ct
    c[:, 1, 1] = (izz - iyy) * dphi * cp * sp
    c[:, 1, 2] = -ixx * dpsi * st * ct + iyy * dpsi * sp ** 2 * st * ct + izz * dpsi * cp ** 2 * st * ct
    c[:, 2, 0] = (iyy - izz) * dpsi * ct ** 2 * sp * cp - ixx * dth * ct
    c[:, 2, 1] = (izz - iyy) * (dth * cp * sp * st + dphi * sp ** 2 * ct) + (iyy - izz) * dphi * cp ** 2 * ct \
        + ixx * dpsi * st * ct - iyy * dpsi * sp ** 2 * st * ct - izz * dpsi * cp ** 2 * st * ct
    c[:, 2, 2] = (iyy - izz) * dphi * cp * sp * ct ** 2 - iyy * dth * sp ** 2 * ct * st \
        - izz * dth * cp ** 2 * ct * st + ixx * dth * ct * st
    return c


@INNER_CONTROLLERS.register
class HInfinityAttitude(InnerController):
    name = 'hinf001'
    description = 'paper 001 nonlinear H-infinity attitude loop (Raffo type) with integral action'

    @dataclass
    class Params:
        r: float = param(1.5, 'control weight r', 1e-6, 1e6)
        w1: float = param(0.1, 'weight omega_1 on the rate error', 1e-6, 1e6)
        w2: float = param(5.0, 'weight omega_2 on the angle error', 0.0, 1e6)
        w3: float = param(15.0, 'weight omega_3 on the integral error', 0.0, 1e6)
        filter_wn: float = param(50.0, 'natural frequency of the setpoint command filter (rad/s)', 0.1, 1e4)

    def reset(self, meas: Measurement, setpoint: np.ndarray) -> None:
        self.unwrap = YawUnwrapper(meas.euler[:, 2])
        self.ref = self._setpoint(setpoint)
        self.ref_rate = np.zeros_like(self.ref)
        self.ref_accel = np.zeros_like(self.ref)
        self.integral = np.zeros((self.batch, 3))

    def _setpoint(self, setpoint: np.ndarray) -> np.ndarray:
        sp = setpoint[:, 0:3].copy()
        sp[:, 2] = self.unwrap.value + wrap_angle(sp[:, 2] - self.unwrap.value)
        return sp

    def update(self, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        p, dt = self.p, self.period
        # Second-order command filter (zeta = 1) gives eta_d, eta_dot_d, eta_ddot_d.
        wn = p.filter_wn
        self.ref_accel = wn * wn * (self._setpoint(setpoint) - self.ref) - 2 * wn * self.ref_rate
        self.ref_rate = self.ref_rate + dt * self.ref_accel
        self.ref = self.ref + dt * self.ref_rate
        eta = meas.euler.copy()
        eta[:, 2] = self.unwrap(meas.euler[:, 2])
        eta_dot = meas.euler_rates
        e = eta - self.ref
        e_dot = eta_dot - self.ref_rate
        self.integral += e * dt
        w = rate_matrix(eta)
        inertia = np.diag(self.inertia_diag)
        j = np.einsum('bki,kl,blj->bij', w, inertia, w)
        c = coriolis(eta, eta_dot, self.inertia_diag)
        a = np.sqrt(p.w2 ** 2 + 2 * p.w1 * p.w3) / p.w1
        b = p.w3 / p.w1
        m = c + np.eye(3) / p.r ** 2            # C + I/r^2
        # J (K_D e_dot + K_P e + K_I int e) with K = scalar I + J^-1 m (...):
        feedback = np.einsum('bij,bj->bi', j, a * e_dot + b * e) \
            + np.einsum('bij,bj->bi', m, e_dot + a * e + b * self.integral)
        tau = np.einsum('bij,bj->bi', j, self.ref_accel) + np.einsum('bij,bj->bi', c, eta_dot) - feedback
        tau_body = np.linalg.solve(np.transpose(w, (0, 2, 1)), tau[:, :, None])[:, :, 0]
        return np.concatenate([setpoint[:, 3:4], tau_body], axis=1)
