"""The inner-loop (attitude) controller interface and its registry.

An inner controller turns a measured state and an attitude setpoint (roll, pitch, yaw rad,
thrust N) into a command u = [thrust N, tau_x, tau_y, tau_z N m] in the body frame. It runs at
every sample; what reaches the plant is decided by a trigger (triggers.py), and the controller is
told afterwards what the plant really holds (``applied``) -- in event mode that is the last sent
command, which is what the paper-002 filters and paper-003's impulsive update must integrate.
"""

from __future__ import annotations

import numpy as np

from quad_core.controller import SampledController
from quad_core.params import Registry, build
from quad_core.state import Measurement
from quad_core.vehicles import Vehicle

INNER_CONTROLLERS = Registry(
    'inner controller',
    plugins='quad_attitude_ctl.core.controllers',
    entry_group='quad_cascade.inner_controllers',
)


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


def make_inner(
    name: str, vehicle: Vehicle, values: dict | None = None, period: float = 0.01, batch: int = 1
) -> InnerController:
    """The inner controller registered as name, with its parameters validated."""
    cls = INNER_CONTROLLERS.get_class(name)
    return cls(vehicle, build(cls.Params, values, prefix=f'{name}.'), period, batch)


def inner_registry() -> Registry:
    return INNER_CONTROLLERS.load()
