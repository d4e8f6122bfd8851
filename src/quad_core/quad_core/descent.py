"""The thrust of a failsafe descent (docs/failsafes.md, "Descend"), shared by the attitude loop's
failsafe and the plant's vehicle-side fallback:

    T = m (g + k_v (v_d - v_z)) / max(c, 0.5),  v_d = -descent speed,

c the cosine of the tilt (the z component of the body's up axis in the world), so that the
vertical share of the thrust tracks the descent speed; never below zero.
"""

from __future__ import annotations

from .vehicles import Vehicle


def descent_thrust(vehicle: Vehicle, v_z: float, cos_tilt: float, speed_m_s: float, gain: float) -> float:
    """Collective thrust (N) that sinks at speed_m_s from the vertical speed v_z (m/s, world up)."""
    accel = vehicle.gravity + gain * (-speed_m_s - v_z)
    return max(vehicle.mass * accel / max(cos_tilt, 0.5), 0.0)
