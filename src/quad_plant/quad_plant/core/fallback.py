"""The vehicle-side fallback (docs/failsafes.md, "The plant"): what the vehicle's own firmware
flies when no ``control`` came for ``command_timeout_s`` and ``fallback.on_command_loss`` is
``level_descend``, as a flight controller levels on a lost command stream before it disarms.

From the vehicle's own state (its onboard estimate; here the true state), with g the gravity,
v_h the horizontal velocity, b3 the body's up axis in the world and R the attitude:

    braking     a_h = -k_b v_h, at most g tan(max_brake_tilt_rad)   (world, horizontal)
    up axis     d = (a_h, g) / |(a_h, g)|            (the thrust direction that brakes)
    tilt error  e = R^T (b3 x d)                     (body frame)
    torque      tau = J (w_n^2 e - 2 zeta w_n omega)  (b3 turned to d, yaw rate damped)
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
        LEVEL_DESCEND,
        'no control for command_timeout_s: level_descend (the vehicle brakes, levels itself, sinks at '
        'descent_speed_m_s and turns the motors off once landed), or motors_off (it falls)',
        choices=(LEVEL_DESCEND, MOTORS_OFF),
    )
    level_frequency_rad_s: float = param(8.0, 'natural frequency of the levelling (rad/s)', 0.5, 100.0)
    level_damping: float = param(0.8, 'damping ratio of the levelling', 0.1, 5.0)
    brake_gain: float = param(
        2.0, 'horizontal braking: deceleration per unit of horizontal speed (1/s; 0: level only)', 0.0, 20.0
    )
    max_brake_tilt_rad: float = param(0.35, 'the most the braking tilts the vehicle (rad)', 0.0, 0.8)


def fallback_command(state: Measurement, vehicle: Vehicle, p: FallbackParams) -> tuple[np.ndarray, bool]:
    """The (1, 4) command [T, tau_x, tau_y, tau_z] of the level descent from the first vehicle
    of state, and whether it has landed (the command is then zero)."""
    if p.landed(state):
        return np.zeros((1, 4)), True
    r = quat_to_rotmat(state.quat[0])
    tilt_axis = r.T @ np.cross(r[:, 2], braking_up_axis(state.velocity[0, :2], vehicle.gravity, p))
    w_n, zeta = p.level_frequency_rad_s, p.level_damping
    torque = np.array(vehicle.inertia[:3]) * (w_n**2 * tilt_axis - 2.0 * zeta * w_n * state.omega[0])
    thrust = descent_thrust(vehicle, float(state.velocity[0, 2]), float(r[2, 2]), p)
    return np.array([[thrust, *torque]]), False


def braking_up_axis(v_h: np.ndarray, gravity: float, p: FallbackParams) -> np.ndarray:
    """The unit thrust direction d that decelerates the horizontal velocity v_h (m/s, world) at
    brake_gain v_h, limited to max_brake_tilt_rad from the vertical (module docstring)."""
    accel = -p.brake_gain * np.asarray(v_h, float)
    limit = gravity * np.tan(p.max_brake_tilt_rad)
    size = float(np.hypot(*accel))
    if size > limit:
        accel = accel * (limit / size)
    up = np.array([accel[0], accel[1], gravity])
    return up / np.linalg.norm(up)
