"""Filters the loop controllers share: yaw continuity, a complementary angle filter, the one
setpoint-derivative estimator (filtered finite differences), and a second-order command filter
for loops that track a smoothed reference.

Each works on (B, n) rows, one row per vehicle of a batch.
"""

from __future__ import annotations

import numpy as np

from .rotations import wrap_angle


class YawUnwrapper:
    """Continuous yaw from wrapped measurements, so filters never see a 2 pi jump."""

    def __init__(self, yaw: np.ndarray) -> None:
        self.value = np.array(yaw, float)

    def __call__(self, yaw: np.ndarray) -> np.ndarray:
        self.value = self.value + wrap_angle(yaw - self.value)
        return self.value

    def angles(self, euler: np.ndarray) -> np.ndarray:
        """Measured (roll, pitch, yaw) rows with the yaw made continuous (advances the unwrapper)."""
        eta = euler.copy()
        eta[:, 2] = self(euler[:, 2])
        return eta

    def setpoint(self, setpoint: np.ndarray) -> np.ndarray:
        """The setpoint's (roll, pitch, yaw) with the yaw on the branch nearest the unwrapped
        measured yaw."""
        sp = setpoint[:, 0:3].copy()
        sp[:, 2] = self.value + wrap_angle(sp[:, 2] - self.value)
        return sp


class AngleFilter:
    """Complementary filter of measured Euler angles with the angle rates: the rates (gyro)
    carry the fast part, the angles correct drift with time constant tau. Without it, a
    high-gain inner loop turns white angle noise straight into torque noise (paper 001's K_P is
    about 6000 s^-2). The estimate follows the true angle without lag when the rates are exact;
    only the angle noise above 1/tau is cut. tau = 0 passes the angles through.

    Each sample predicts with the rates of the previous one (``rate``, set by the controller
    once it has converted this sample's body rates with the filtered angles)."""

    def __init__(self, eta: np.ndarray, period: float, tau: float) -> None:
        self.value = np.array(eta, float)
        self.rate = np.zeros_like(self.value)
        self.period = period
        self.set_tau(tau)

    def set_tau(self, tau: float) -> None:
        """A new time constant from the next sample on (the estimate is kept)."""
        self.blend = 1.0 if tau <= 0 else self.period / (tau + self.period)

    def __call__(self, eta: np.ndarray) -> np.ndarray:
        """The filtered (B, 3) angles; eta with a continuous yaw (YawUnwrapper.angles)."""
        if self.blend < 1.0:
            predicted = self.value + self.period * self.rate
            self.value = predicted + self.blend * (eta - predicted)
        else:
            self.value = eta
        return self.value


class SetpointDerivatives:
    """Rate and acceleration of a setpoint from finite differences, each through a first-order
    filter of time constant tau (tau = 0: raw differences). The attitude loops get no setpoint
    rates over the topic; this is how papers 000, 002 and 003 obtain them (docs/papers.md §3.3,
    §4.4)."""

    def __init__(self, setpoint: np.ndarray, period: float, tau: float) -> None:
        self.last = setpoint
        self.rate = np.zeros_like(setpoint)
        self.accel = np.zeros_like(setpoint)
        self.period = period
        self.set_tau(tau)

    def set_tau(self, tau: float) -> None:
        """A new time constant from the next sample on (rate and acceleration are kept)."""
        self.blend = 1.0 if tau <= 0 else min(1.0, self.period / tau)

    def update(self, setpoint: np.ndarray) -> None:
        dt, a = self.period, self.blend
        rate = self.rate + a * ((setpoint - self.last) / dt - self.rate)
        self.accel = self.accel + a * ((rate - self.rate) / dt - self.accel)
        self.rate, self.last = rate, setpoint


class CommandFilter:
    """Critically damped second-order reference model: x_ddot = wn^2 (r - x) - 2 wn x_dot, by
    forward Euler at the loop period. The loop tracks x, and gets x_dot and x_ddot exactly
    consistent with it (paper 001's inner loop, docs/papers.md §2.4). Unlike
    SetpointDerivatives, it shapes the reference itself."""

    def __init__(self, setpoint: np.ndarray, period: float, wn: float) -> None:
        self.value = np.array(setpoint, float)
        self.rate = np.zeros_like(self.value)
        self.accel = np.zeros_like(self.value)
        self.period = period
        self.wn = wn

    def update(self, setpoint: np.ndarray) -> None:
        wn, dt = self.wn, self.period
        self.accel = wn * wn * (setpoint - self.value) - 2 * wn * self.rate
        self.rate = self.rate + dt * self.accel
        self.value = self.value + dt * self.rate
