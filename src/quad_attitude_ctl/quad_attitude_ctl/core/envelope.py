"""The vehicle's envelope at the inner loop's input (docs/reliability.md, envelope): whatever
sends attitude setpoints (the cascade's position loop, a planner, a rogue), the inner
controller sees roll and pitch within +-max_tilt_rad, a collective thrust within [0, 4
rotor_max] (what the rotors can give; the plant clips there too), and a yaw beyond +-pi
wrapped into [-pi, pi). A clamped row is counted, never passed on raw."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.vehicles import Vehicle


@dataclass
class EnvelopeParams:
    max_tilt_rad: float = param(1.0, 'roll and pitch setpoints beyond +-this are clamped and counted (rad)', 0.05, 1.5)


class Envelope:
    def __init__(self, vehicle: Vehicle, params: EnvelopeParams | None = None) -> None:
        self.p = params or EnvelopeParams()
        self.max_thrust = 4.0 * vehicle.rotor_max

    def clamp(self, setpoint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(setpoint within the envelope, rows that were outside it) for rows (B, 4) of roll,
        pitch, yaw, thrust."""
        tilt = self.p.max_tilt_rad
        low = np.array([-tilt, -tilt, -np.inf, 0.0])
        high = np.array([tilt, tilt, np.inf, self.max_thrust])
        inside = np.clip(setpoint, low, high)
        clamped = np.any(inside != setpoint, axis=1)
        yaw = inside[:, 2]
        inside[:, 2] = np.where(np.abs(yaw) > np.pi, (yaw + np.pi) % (2.0 * np.pi) - np.pi, yaw)
        return inside, clamped
