"""The attitude loop's failsafe: what it flies when its inputs stop (docs/failsafes.md).

    nominal --setpoint older than setpoint_timeout_s--> descend
    descend --below landed_height_m, slower than landed_speed_m_s--> landed (motors idle)
    any     --odometry older than odom_timeout_s--> odom_lost (level thrust, no torque, then idle)
    descend, landed --setpoints fresh for recovery_s--> nominal (controller re-initialised)
    odom_lost --odometry fresh again--> descend (landed if resting on the ground), or nominal
              once setpoints are fresh too

Descend: level (roll = pitch = 0), the yaw held from when it engaged, and a thrust that tracks
a descent speed from the odometry's vertical velocity,
    T = m (g + k_v (v_d - v_z)) / (cos roll cos pitch),  v_d = -descent_speed_m_s,
through the attitude controller as an ordinary setpoint. Pure: no ROS, time in seconds of the
node clock.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.descent import DescentParams, descent_thrust
from quad_core.params import param
from quad_core.state import Measurement
from quad_core.vehicles import Vehicle

NOMINAL, DESCEND, LANDED, ODOM_LOST = 'nominal', 'descend', 'landed', 'odom_lost'
STATES = (NOMINAL, DESCEND, LANDED, ODOM_LOST)


@dataclass
class FailsafeParams(DescentParams):
    setpoint_timeout_s: float = param(
        0.5, 'no attitude_setpoint for this long: level, hold yaw, descend (s; 0: never)', 0.0, 3600.0
    )
    odom_timeout_s: float = param(0.25, 'no odom for this long: level thrust, no torque, then idle (s)', 0.0, 3600.0)
    recovery_s: float = param(0.2, 'setpoints fresh for this long before control is given back (s)', 0.0, 60.0)
    odom_lost_thrust_ratio: float = param(
        0.9, 'thrust without odometry, as a share of hover: a slow open-loop sink', 0.0, 1.0
    )
    odom_lost_idle_s: float = param(3.0, 'without odometry this long: motors idle (s)', 0.0, 3600.0)


class Failsafe:
    """The state of one vehicle's attitude failsafe and the setpoint it flies."""

    def __init__(self, params: FailsafeParams, vehicle: Vehicle) -> None:
        self.p = params
        self.vehicle = vehicle
        self.state = NOMINAL
        self.since = 0.0  # when the current state began
        self.fresh_since: float | None = None  # setpoints fresh again since
        self.yaw_hold = 0.0
        self.transitions: dict[str, int] = dict.fromkeys(STATES, 0)

    def shift_clock(self, delta_s: float) -> None:
        """The node clock jumped by delta_s: the times kept here move with it."""
        self.since += delta_s
        if self.fresh_since is not None:
            self.fresh_since += delta_s

    def update(self, now: float, setpoint_t: float, odom_t: float, meas: Measurement | None) -> str | None:
        """The state at now from the inputs' arrival times; returns the new state on a change."""
        p = self.p
        odom_stale = p.odom_timeout_s > 0 and now - odom_t > p.odom_timeout_s
        sp_stale = p.setpoint_timeout_s > 0 and now - setpoint_t > p.setpoint_timeout_s
        if sp_stale:
            self.fresh_since = None
        elif self.fresh_since is None:
            self.fresh_since = now
        recovered = not sp_stale and now - self.fresh_since >= p.recovery_s
        state = self.state
        if odom_stale:
            target = ODOM_LOST
        elif state == NOMINAL:
            target = DESCEND if sp_stale else NOMINAL
        elif recovered:
            target = NOMINAL
        elif state == ODOM_LOST:
            # Resting on the ground when odometry returns (a late odometry on a loaded machine):
            # stay landed rather than spin up a descent that would only land again.
            target = LANDED if self.on_ground(meas) else DESCEND
        elif state == DESCEND and self.on_ground(meas):
            target = LANDED
        else:
            target = state
        if target == state:
            return None
        return self.enter(target, now, meas)

    def enter(self, state: str, now: float, meas: Measurement | None) -> str:
        if state == DESCEND and self.state != ODOM_LOST and meas is not None:
            self.yaw_hold = float(meas.euler[0, 2])
        self.state, self.since = state, now
        self.transitions[state] += 1
        return state

    def on_ground(self, meas: Measurement | None) -> bool:
        return self.p.landed(meas)

    def descent_setpoint(self, meas: Measurement) -> np.ndarray:
        """The (1, 4) setpoint of the descent: level, yaw held, thrust on the vertical speed."""
        roll, pitch = meas.euler[0, 0], meas.euler[0, 1]
        cos_tilt = float(np.cos(roll) * np.cos(pitch))
        thrust = descent_thrust(self.vehicle, float(meas.velocity[0, 2]), cos_tilt, self.p)
        return np.array([[0.0, 0.0, self.yaw_hold, thrust]])

    def fixed_command(self, now: float) -> np.ndarray:
        """The (1, 4) command of the states that do not run the controller: idle when landed,
        the open-loop sink without odometry."""
        return np.zeros((1, 4)) if self.state == LANDED else self.open_loop_command(now)

    def open_loop_command(self, now: float) -> np.ndarray:
        """The (1, 4) command without odometry: a level sinking thrust, then idle."""
        if now - self.since >= self.p.odom_lost_idle_s:
            return np.zeros((1, 4))
        return np.array([[self.p.odom_lost_thrust_ratio * self.vehicle.hover_thrust, 0.0, 0.0, 0.0]])
