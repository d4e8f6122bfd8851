"""Paper 001 (Rekabi et al. 2020) inner loop: nonlinear H-infinity of the Raffo type with integral
action, in Euler coordinates (docs/papers.md §2.1 and 2.4, eq. 37-53):

tau = J(eta) eta_ddot_d + C(eta, eta_dot) eta_dot - J(eta) (K_D e_dot + K_P e + K_I int e)
K_D = a I + J^-1 (C + I/r^2),  K_P = (w3/w1) I + a J^-1 (C + I/r^2),  K_I = (w3/w1) J^-1 (C + I/r^2)
a = sqrt(w2^2 + 2 w1 w3)/w1; e = eta - eta_d. J = W^T I W with W the ZYX rate matrix (the entries
of docs/papers.md §2.1), C as Raffo's matrix; both applied to vectors without forming them
(tests/test_paper001.py checks them against the matrices as printed). The Euler-coordinate
torque goes to the body as
tau_B = W^-T tau. Gains come from Table 1's weights at every sample (they depend on eta and
eta_dot), never typed in. Needs a fast loop: the -111 rad/s pole wants 500 Hz-1 kHz.

Two measurement choices the paper leaves open (docs/papers.md §2.4). eta_d, eta_dot_d and
eta_ddot_d come from a second-order command filter on the setpoint (CommandFilter, zeta = 1) at
omega_n = 30 rad/s: the outer loop's setpoint carries its sensor noise (0.9 deg at 100 Hz), and
J eta_ddot_d passes it on as omega_n^2 times that; at 50 rad/s this torque noise saturated the
rotors of light Monte Carlo draws, and 30 of 1000 runs tumbled or chattered at the rotor limits
(22 of them with the angle filter too; none at 30 rad/s). The measured angles go through a
complementary filter with the measured rates (AngleFilter, 50 ms), and the body rates become
eta_dot with the filtered angles: K_P turns white angle noise into torque noise, and the filter
cuts the Monte Carlo's mean torque IADU 6.7x on roll and pitch (4.9x on yaw) without adding lag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.compiled import kernel
from quad_core.filters import AngleFilter, CommandFilter, YawUnwrapper
from quad_core.params import param
from quad_core.rotations import euler_rates_of
from quad_core.state import Measurement

from ..base import INNER_CONTROLLERS, InnerController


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
        filter_wn: float = param(30.0, 'natural frequency of the setpoint command filter (rad/s)', 0.1, 1e4)
        angle_filter_s: float = param(
            0.05, 'time constant of the complementary filter on the measured angles (s), 0 = raw angles', 0.0, 10.0
        )

    def reset(self, meas: Measurement, setpoint: np.ndarray) -> None:
        self.unwrap = YawUnwrapper(meas.euler[:, 2])
        self.command = CommandFilter(self.unwrap.setpoint(setpoint), self.period, self.p.filter_wn)
        self.integral = np.zeros((self.batch, 3))
        self.angles = AngleFilter(self.unwrap.angles(meas.euler), self.period, self.p.angle_filter_s)

    def retuned(self) -> None:
        if hasattr(self, 'command'):
            self.command.wn = self.p.filter_wn
            self.angles.set_tau(self.p.angle_filter_s)

    def update(self, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        p = self.p
        # The command filter gives eta_d, eta_dot_d, eta_ddot_d.
        ref = self.command
        ref.update(self.unwrap.setpoint(setpoint))
        eta = self.angles(self.unwrap.angles(meas.euler))
        a = np.sqrt(p.w2**2 + 2 * p.w1 * p.w3) / p.w1
        eta_dot = np.empty((self.batch, 3))
        out = np.empty((self.batch, 4))
        out[:, 0] = setpoint[:, 3]
        hinf_torques(
            eta, meas.omega, ref.value, ref.rate, ref.accel, self.integral, self.inertia_diag,
            a, p.w3 / p.w1, p.r**2, self.period, eta_dot, out,
        )  # fmt: skip
        self.angles.rate = eta_dot
        return out


@kernel
def euler_inertia_times(
    sp: float, cp: float, st: float, ct: float, ixx: float, iyy: float, izz: float, v0: float, v1: float, v2: float
) -> tuple:
    """J(eta) v = W^T I W v without forming J (W has five non-zero entries); sp, cp, st, ct are
    sin and cos of roll and pitch. On floats or on arrays of one shape, elementwise."""
    y0 = ixx * (v0 - st * v2)
    y1 = iyy * (cp * v1 + sp * ct * v2)
    y2 = izz * (cp * ct * v2 - sp * v1)
    return y0, cp * y1 - sp * y2, -st * y0 + ct * (sp * y1 + cp * y2)


@kernel
def coriolis_times(
    sp: float, cp: float, st: float, ct: float, dphi: float, dth: float, dpsi: float,
    ixx: float, iyy: float, izz: float, v0: float, v1: float, v2: float,
) -> tuple:  # fmt: skip
    """C(eta, eta_dot) v, row by row from the entries of Raffo's C (docs/papers.md §2.1) with their
    common factors taken once; on floats or on arrays of one shape, elementwise."""
    d = iyy - izz
    spcp, sp2, cp2 = sp * cp, sp * sp, cp * cp
    dpsi_ct = dpsi * ct
    mix = d * (dth * spcp + dpsi_ct * (sp2 - cp2))  # (Iyy - Izz)(...) of c01 and -c10
    inertia_s = iyy * sp2 + izz * cp2 - ixx  # common bracket of c12 and c21
    c01 = mix - ixx * dpsi_ct
    c02 = -d * dpsi_ct * spcp * ct
    c10 = -mix + ixx * dpsi_ct
    c11 = -d * dphi * spcp
    c12 = dpsi * st * ct * inertia_s
    c20 = d * dpsi_ct * ct * spcp - ixx * dth * ct
    c21 = -d * (dth * spcp * st + dphi * ct * (sp2 - cp2)) - dpsi * st * ct * inertia_s
    c22 = d * dphi * spcp * ct * ct - dth * ct * st * inertia_s
    return c01 * v1 + c02 * v2, c10 * v0 + c11 * v1 + c12 * v2, c20 * v0 + c21 * v1 + c22 * v2


@kernel
def euler_torque_to_body(sp: float, cp: float, st: float, ct: float, t1: float, t2: float, t3: float) -> tuple:
    """tau_B = W^-T tau (docs/papers.md §5), with W^-1 written out for ZYX angles (|theta| < pi/2):
    W^-1 = [[1, s_phi t_theta, c_phi t_theta], [0, c_phi, -s_phi], [0, s_phi / c_theta, c_phi / c_theta]].
    Rows 2 and 3 of W^-T tau: s_phi (t_theta t1 + t3 / c_theta) + c_phi t2, and c_phi (...) - s_phi t2."""
    g = (st * t1 + t3) / ct
    return t1, sp * g + cp * t2, cp * g - sp * t2


@kernel(signature='void(' + ', '.join(['f8[:, :]'] * 6 + ['f8[:]'] + ['f8'] * 4 + ['f8[:, :]'] * 2) + ')')
def hinf_torques(
    eta: np.ndarray,
    omega: np.ndarray,
    eta_d: np.ndarray,
    eta_dot_d: np.ndarray,
    eta_ddot_d: np.ndarray,
    integral: np.ndarray,
    inertia: np.ndarray,
    a: float,
    b: float,
    r2: float,
    dt: float,
    eta_dot: np.ndarray,
    out: np.ndarray,
) -> None:
    """The law of the module docstring row by row: the body torques into out[:, 1:] (B, 4), the
    Euler rates of the body rates omega at the filtered angles eta into eta_dot, the integral of
    e = eta - eta_d advanced by dt in place. Every K = scalar I + J^-1 (C + I/r^2)(...), gathered
    so that J^-1 never has to be formed:
        tau = J (eta_ddot_d - a e_dot - b e) + C (eta_dot - v) - v / r^2,  v = e_dot + a e + b int e
    with a = sqrt(w2^2 + 2 w1 w3)/w1, b = w3/w1 and r2 = r^2."""
    ixx, iyy, izz = inertia[0], inertia[1], inertia[2]
    for i in range(eta.shape[0]):
        sp, cp, st, ct = np.sin(eta[i, 0]), np.cos(eta[i, 0]), np.sin(eta[i, 1]), np.cos(eta[i, 1])
        d0, d1, d2 = euler_rates_of(sp, cp, st, ct, omega[i, 0], omega[i, 1], omega[i, 2])
        eta_dot[i, 0], eta_dot[i, 1], eta_dot[i, 2] = d0, d1, d2
        e0, e1, e2 = eta[i, 0] - eta_d[i, 0], eta[i, 1] - eta_d[i, 1], eta[i, 2] - eta_d[i, 2]
        f0, f1, f2 = d0 - eta_dot_d[i, 0], d1 - eta_dot_d[i, 1], d2 - eta_dot_d[i, 2]
        integral[i, 0] += e0 * dt
        integral[i, 1] += e1 * dt
        integral[i, 2] += e2 * dt
        v0 = f0 + a * e0 + b * integral[i, 0]
        v1 = f1 + a * e1 + b * integral[i, 1]
        v2 = f2 + a * e2 + b * integral[i, 2]
        j0, j1, j2 = euler_inertia_times(
            sp, cp, st, ct, ixx, iyy, izz,
            eta_ddot_d[i, 0] - a * f0 - b * e0, eta_ddot_d[i, 1] - a * f1 - b * e1, eta_ddot_d[i, 2] - a * f2 - b * e2,
        )  # fmt: skip
        c0, c1, c2 = coriolis_times(sp, cp, st, ct, d0, d1, d2, ixx, iyy, izz, d0 - v0, d1 - v1, d2 - v2)
        out[i, 1], out[i, 2], out[i, 3] = euler_torque_to_body(
            sp, cp, st, ct, j0 + c0 - v0 / r2, j1 + c1 - v1 / r2, j2 + c2 - v2 / r2
        )
