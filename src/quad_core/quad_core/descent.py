"""The failsafe descent (docs/failsafes.md, "Descend"), flown by the attitude loop's failsafe and
by the plant's vehicle-side fallback alike: a thrust

    T = m (g + k_v (v_d - v_z)) / max(c, 0.5),  v_d = -descent speed,

c the cosine of the tilt (the z component of the body's up axis in the world), so that the
vertical share of the thrust tracks the descent speed, never below zero; and landed once at
rest on the ground.
"""

from __future__ import annotations

from dataclasses import dataclass

from .params import param
from .state import Measurement, resting_on_ground
from .vehicles import Vehicle


@dataclass
class DescentParams:
    """How a failsafe descends and when it has landed; the failsafes' schemas extend it."""

    descent_speed_m_s: float = param(0.5, 'vertical speed of the failsafe descent (m/s)', 0.05, 10.0)
    descent_gain: float = param(3.0, 'gain on the vertical speed error of the descent (1/s)', 0.1, 100.0)
    landed_height_m: float = param(0.05, 'at or below this height (z, m) and slow: landed, motors idle', 0.0, 10.0)
    landed_speed_m_s: float = param(0.2, 'slower than this (|v_z|, m/s) near the ground: landed', 0.0, 10.0)

    def landed(self, meas: Measurement | None) -> bool:
        """The first vehicle of meas rests on the ground (docs/failsafes.md)."""
        return meas is not None and resting_on_ground(meas, self.landed_height_m, self.landed_speed_m_s)


def descent_thrust(vehicle: Vehicle, v_z: float, cos_tilt: float, p: DescentParams) -> float:
    """Collective thrust (N) that sinks at p.descent_speed_m_s from the vertical speed v_z (m/s, up)."""
    accel = vehicle.gravity + p.descent_gain * (-p.descent_speed_m_s - v_z)
    return max(vehicle.mass * accel / max(cos_tilt, 0.5), 0.0)
