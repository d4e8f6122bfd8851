"""The outer-loop (position) controller interface and its registry.

An outer controller turns a measured state and a reference sample into an attitude setpoint:
roll, pitch, yaw (rad, ZYX) and collective thrust (N). One file per controller in
``quad_position_ctl.core.controllers``; every file there is imported, so registering a new one
is writing that file.
"""

from __future__ import annotations

import numpy as np

from quad_core.controller import SampledController
from quad_core.params import Registry, build, param
from quad_core.state import Measurement, RefSample
from quad_core.vehicles import Vehicle

OUTER_CONTROLLERS = Registry('outer controller', plugins='quad_position_ctl.core.controllers')


class OuterController(SampledController):
    """Position loop. Subclasses set name, description, Params and implement update()."""

    def reset(self, meas: Measurement, ref: RefSample) -> None:
        """Start from the given state (initialise integrators and filters)."""

    def update(self, meas: Measurement, ref: RefSample) -> np.ndarray:
        """One sample: the setpoint rows (B, 4) = roll, pitch, yaw, thrust."""
        raise NotImplementedError


MIN_THRUST_RATIO = param(
    0.3,
    'collective thrust floor as a fraction of nominal hover: the rotors keep '
    'authority for attitude while the position loop asks to fall (PX4 MPC_THR_MIN)',
    0.0,
    1.0,
)


def attitude_from_force(
    force: np.ndarray, yaw: np.ndarray | float, max_tilt: float, min_thrust: float = 1e-3
) -> np.ndarray:
    """Roll, pitch and thrust that point the body z axis along the desired force (paper 001 eq.6).

    u_t = |f|, phi_d = asin((f_x s_psi - f_y c_psi)/u_t), theta_d = atan((f_x c_psi + f_y s_psi)/f_z),
    with the tilt limited to max_tilt and f_z kept at or above min_thrust (N): the vehicle cannot
    push down, and with every rotor at zero it cannot hold its attitude either (seen in the
    paper 001 Monte Carlo: a 40 % lighter vehicle climbing on the nominal feed-forward, the
    loop cutting thrust to zero, and the vehicle tumbling)."""
    f = np.array(force, float)
    f[:, 2] = np.maximum(f[:, 2], max(min_thrust, 1e-3))
    horizontal = np.linalg.norm(f[:, :2], axis=1)
    limit = f[:, 2] * np.tan(max_tilt)
    scale = np.where(horizontal > limit, limit / np.maximum(horizontal, 1e-12), 1.0)
    f[:, :2] *= scale[:, None]
    thrust = np.linalg.norm(f, axis=1)
    cy, sy = np.cos(yaw), np.sin(yaw)
    roll = np.arcsin(np.clip((f[:, 0] * sy - f[:, 1] * cy) / thrust, -1.0, 1.0))
    pitch = np.arctan((f[:, 0] * cy + f[:, 1] * sy) / f[:, 2])
    return np.stack([roll, pitch, np.broadcast_to(yaw, roll.shape), thrust], axis=1)


def make_outer(
    name: str, vehicle: Vehicle, values: dict | None = None, period: float = 0.02, batch: int = 1
) -> OuterController:
    """The outer controller registered as name, with its parameters validated."""
    cls = OUTER_CONTROLLERS.get_class(name)
    return cls(vehicle, build(cls.Params, values, prefix=f'{name}.'), period, batch)


def outer_registry() -> Registry:
    return OUTER_CONTROLLERS.load()
