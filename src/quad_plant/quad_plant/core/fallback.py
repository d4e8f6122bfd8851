"""The vehicle-side fallback (docs/failsafes.md, "The plant"): what the vehicle's own firmware
flies when no ``control`` came for ``command_timeout_s`` and ``fallback.on_command_loss`` is
``level_descend``, as a flight controller levels on a lost command stream before it disarms.

From the vehicle's own state (its onboard estimate; here the true state), with e3 the world up
axis, b3 the body's up axis in the world and R the attitude:

    tilt error  e = R^T (b3 x e3)                   (body frame; |e| = sin of the tilt)
    torque      tau = J (w_n^2 e - 2 zeta w_n omega)  (roll and pitch levelled, yaw rate damped)
    thrust      T = descent_thrust(...)              (quad_core.descent: sinks at the descent speed)

and the motors off once it rests on the ground (below landed_height_m, slower than
landed_speed_m_s), until a command comes again. Pure numpy, no ROS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.descent import DescentParams, descent_thrust
from quad_core.params import param
from quad_core.rotations import quat_to_rotmat
from quad_core.state import Measurement
from quad_core.vehicles import Vehicle

MOTORS_OFF, LEVEL_DESCEND = 'motors_off', 'level_descend'


@dataclass
class FallbackParams(DescentParams):
    on_command_loss: str = param(
        MOTORS_OFF,
        'no control for command_timeout_s: motors_off, or level_descend (the vehicle levels itself, '
        'sinks at descent_speed_m_s and turns the motors off once landed)',
        choices=(MOTORS_OFF, LEVEL_DESCEND),
    )
    level_frequency_rad_s: float = param(8.0, 'natural frequency of the levelling (rad/s)', 0.5, 100.0)
    level_damping: float = param(0.8, 'damping ratio of the levelling', 0.1, 5.0)


def fallback_command(state: Measurement, vehicle: Vehicle, p: FallbackParams) -> tuple[np.ndarray, bool]:
    """The (1, 4) command [T, tau_x, tau_y, tau_z] of the level descent from the first vehicle
    of state, and whether it has landed (the command is then zero)."""
    if p.landed(state):
        return np.zeros((1, 4)), True
    r = quat_to_rotmat(state.quat[0])
    tilt_axis = r.T @ np.cross(r[:, 2], (0.0, 0.0, 1.0))
    w_n, zeta = p.level_frequency_rad_s, p.level_damping
    torque = np.array(vehicle.inertia[:3]) * (w_n**2 * tilt_axis - 2.0 * zeta * w_n * state.omega[0])
    thrust = descent_thrust(vehicle, float(state.velocity[0, 2]), float(r[2, 2]), p)
    return np.array([[thrust, *torque]]), False
