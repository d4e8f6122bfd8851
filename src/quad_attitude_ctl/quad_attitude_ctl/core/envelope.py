"""The vehicle's envelope at the inner loop's input (docs/reliability.md, envelope): whatever
sends attitude setpoints (the cascade's position loop, a planner, a rogue), the inner
controller sees roll and pitch within +-max_tilt_rad, a collective thrust within [0, 4
rotor_max] (what the rotors can give; the plant clips there too), and a yaw beyond +-pi
wrapped into [-pi, pi). A clamped row is counted, never passed on raw."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.compiled import kernel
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
        inside = np.empty_like(setpoint, dtype=float)
        clamped = np.empty(len(setpoint), bool)
        clamp_rows(np.asarray(setpoint, float), self.p.max_tilt_rad, self.max_thrust, inside, clamped)
        return inside, clamped


@kernel(signature='void(f8[:, :], f8, f8, f8[:, :], b1[:])')
def clamp_rows(setpoint: np.ndarray, tilt: float, max_thrust: float, inside: np.ndarray, clamped: np.ndarray) -> None:
    """Envelope.clamp row by row: roll and pitch to [-tilt, tilt], thrust to [0, max_thrust]
    (clamped[i] says whether row i changed), a yaw beyond +-pi wrapped into [-pi, pi) (which
    does not count as clamped: it is the same heading)."""
    for i in range(setpoint.shape[0]):
        roll, pitch, yaw, thrust = setpoint[i, 0], setpoint[i, 1], setpoint[i, 2], setpoint[i, 3]
        r, p, f = min(max(roll, -tilt), tilt), min(max(pitch, -tilt), tilt), min(max(thrust, 0.0), max_thrust)
        # != rather than a comparison of bounds: a NaN is never inside (it compares unequal).
        clamped[i] = r != roll or p != pitch or f != thrust or yaw != yaw
        inside[i, 0], inside[i, 1], inside[i, 3] = r, p, f
        inside[i, 2] = (yaw + np.pi) % (2.0 * np.pi) - np.pi if abs(yaw) > np.pi else yaw
