"""The inner-loop (attitude) controller interface and its registry.

An inner controller turns a measured state and an attitude setpoint (roll, pitch, yaw rad,
thrust N) into a command u = [thrust N, tau_x, tau_y, tau_z N m] in the body frame. It runs at
every sample; what reaches the plant is decided by a trigger (triggers.py), and the controller is
told afterwards what the plant really holds (``applied``) -- in event mode that is the last sent
command, which is what the paper-002 filters and paper-003's impulsive update must integrate.
"""
from __future__ import annotations

import numpy as np

from quad_msgs_util.core.controller import SampledController
from quad_msgs_util.core.params import Registry, build
from quad_msgs_util.core.rotations import wrap_angle
from quad_msgs_util.core.state import Measurement
from quad_plant.core.vehicles import Vehicle

INNER_CONTROLLERS = Registry('inner controller', plugins='quad_attitude_ctl.core.controllers')
COMMAND_FIELDS = ('thrust', 'tau_x', 'tau_y', 'tau_z')


class InnerController(SampledController):
    def __init__(self, vehicle: Vehicle, params: object, period: float, batch: int = 1) -> None:
        super().__init__(vehicle, params, period, batch)
        self.inertia_diag = np.array(vehicle.inertia[:3], float)

    def reset(self, meas: Measurement, setpoint: np.ndarray) -> None:
        """Start from the given state and setpoint rows (B, 4)."""

    def update(self, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        """One sample: command rows (B, 4). Must not assume the command will be sent."""
        raise NotImplementedError

    def trigger_terms(self) -> dict[str, np.ndarray] | None:
        """What an adaptive trigger may weigh, from the last ``update`` (B,) each:
        ``error_sq`` (squared tracking error) and ``weights_sq`` (squared norm of the adaptive
        parameters). None: the controller has none, and triggers use the setpoint error."""
        return None

    def applied(self, command: np.ndarray, sent: np.ndarray) -> None:
        """After the trigger: command (B, 4) is what the plant now holds; sent (B,) marks rows
        where this sample's command was transmitted."""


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
        self.blend = 1.0 if tau <= 0 else period / (tau + period)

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
    filter of time constant tau (papers.md 4.4: "filtered finite differences"; paper 000's
    and 003's attitude loops get no setpoint rates over the topic)."""

    def __init__(self, setpoint: np.ndarray, period: float, tau: float) -> None:
        self.last = setpoint
        self.rate = np.zeros_like(setpoint)
        self.accel = np.zeros_like(setpoint)
        self.period = period
        self.blend = min(1.0, period / tau)

    def update(self, setpoint: np.ndarray) -> None:
        dt, a = self.period, self.blend
        rate = self.rate + a * ((setpoint - self.last) / dt - self.rate)
        self.accel = self.accel + a * ((rate - self.rate) / dt - self.accel)
        self.rate, self.last = rate, setpoint


def make_inner(name: str, vehicle: Vehicle, values: dict | None = None, period: float = 0.01,
               batch: int = 1) -> InnerController:
    """The inner controller registered as name, with its parameters validated."""
    cls = INNER_CONTROLLERS.get_class(name)
    return cls(vehicle, build(cls.Params, values, prefix=f'{name}.'), period, batch)


def inner_registry() -> Registry:
    return INNER_CONTROLLERS.load()
