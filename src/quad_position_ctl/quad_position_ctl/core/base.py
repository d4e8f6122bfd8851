"""The outer-loop (position) controller interface and its registry.

An outer controller turns a measured state and a reference sample into an attitude setpoint:
roll, pitch, yaw (rad, ZYX) and collective thrust (N). One file per controller in
``quad_position_ctl.core.controllers``; every file there is imported, so registering a new one
is writing that file.
"""

from __future__ import annotations

import numpy as np

from quad_core.compiled import kernel
from quad_core.controller import SampledController
from quad_core.params import Registry, build, param
from quad_core.state import Measurement, RefSample
from quad_core.vehicles import Vehicle

OUTER_CONTROLLERS = Registry(
    'outer controller',
    plugins='quad_position_ctl.core.controllers',
    entry_group='quad_cascade.outer_controllers',
)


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
    f = np.asarray(force, float)
    f = f if f.flags.writeable else f.copy()  # numba types a read-only array apart from the signature's
    yaw_rows = np.empty(len(f))
    yaw_rows[:] = yaw
    out = np.empty((len(f), 4))
    attitude_rows(f, yaw_rows, float(np.tan(max_tilt)), max(min_thrust, 1e-3), out)
    return out


@kernel(signature='void(f8[:, :], f8[:], f8, f8, f8[:, :])')
def attitude_rows(force: np.ndarray, yaw: np.ndarray, tan_tilt: float, floor: float, out: np.ndarray) -> None:
    """attitude_from_force for every row of force (B, 3) and yaw (B,), into out (B, 4). The
    comparisons are written so that a NaN passes through, as numpy's maximum and clip pass it."""
    for i in range(force.shape[0]):
        fx, fy, fz = force[i, 0], force[i, 1], force[i, 2]
        if fz < floor:
            fz = floor
        horizontal = np.sqrt(fx * fx + fy * fy)
        limit = fz * tan_tilt
        if horizontal > limit:
            scale = limit / max(horizontal, 1e-12)
            fx, fy = fx * scale, fy * scale
        thrust = np.sqrt(fx * fx + fy * fy + fz * fz)
        cy, sy = np.cos(yaw[i]), np.sin(yaw[i])
        sin_roll = (fx * sy - fy * cy) / thrust
        if sin_roll > 1.0:
            sin_roll = 1.0
        elif sin_roll < -1.0:
            sin_roll = -1.0
        out[i, 0] = np.arcsin(sin_roll)
        out[i, 1] = np.arctan((fx * cy + fy * sy) / fz)
        out[i, 2] = yaw[i]
        out[i, 3] = thrust


def make_outer(
    name: str, vehicle: Vehicle, values: dict | None = None, period: float = 0.02, batch: int = 1
) -> OuterController:
    """The outer controller registered as name, with its parameters validated."""
    cls = OUTER_CONTROLLERS.get_class(name)
    return cls(vehicle, build(cls.Params, values, prefix=f'{name}.'), period, batch)


def outer_registry() -> Registry:
    return OUTER_CONTROLLERS.load()
